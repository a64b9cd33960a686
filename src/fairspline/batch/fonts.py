"""Whole fonts for the clients: glyph selection, fairing glyph by glyph, writing, on Dask or here.

What ``fairspline font`` and the font mode of ``fairspline batch`` share, built on the public
names of :mod:`fairspline.fonts` (:func:`~fairspline.fonts.read_font`,
:func:`~fairspline.fonts.fair_glyph`, the writers).  A glyph is one task: :func:`fair_glyph_row`
fairs it and returns its report row and the faired glyph; the caller records the faired
glyphs in the font (``Font.replace``) and writes it once, atomically, at the end.

Output kinds: a UFO can be written as UFO, TTF or OTF (compiled); a TTF as TTF or UFO, an OTF
as OTF or UFO (a binary font becomes a UFO through :func:`fairspline.fonts.ttf_to_ufo` before
it is faired).  TTF to OTF and back would change the outline format of every glyph and is
refused.
"""

from __future__ import annotations

import math
import os
import statistics
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Callable, Iterable, Sequence

from ..errors import FormatError, InvalidInputError

__all__ = ["FONT_SUFFIXES", "FONT_FORMATS", "FONT_ROW_FIELDS", "api", "output_kinds", "check_font_output", "open_font",
           "select_glyphs", "fair_glyph_row", "write_font", "summarize", "summary_text", "run_font", "fair_masters_rows", "kind_of",
           "write_verified", "g2_joins",
           "font_sources", "batch_row", "run_family"]

#: Suffixes read as fonts by the font command and by batch's font mode.
FONT_SUFFIXES = (".ufo", ".ttf", ".otf")
#: Output formats of the font mode.
FONT_FORMATS = ("ufo", "ttf", "otf")
#: The columns of a per-glyph report (CSV and JSON), in order.
FONT_ROW_FIELDS = (
    "font", "glyph", "status", "error", "contours", "nodes_before", "nodes_after", "extrema_before", "extrema_after",
    "extrema_off_nodes_before", "extrema_off_nodes_after", "deviation", "tolerance", "smooth_nodes", "g2_nodes", "max_curvature_jump", "corners", "corner_angle_change",
    "kept_contours", "harmonize_skipped", "time", "notes",
)  # fmt: skip

#: Output kinds each input kind can be written as.
_OUTPUT_KINDS = {"ufo": ("ufo", "ttf", "otf"), "ttf": ("ttf", "ufo"), "otf": ("otf", "ufo")}


# ------------------------------------------------------------------------------- the library
def api() -> SimpleNamespace:
    """The names of :mod:`fairspline.fonts` the clients use, imported when first needed (so
    that importing this module, and the command line, needs no font library)."""
    import importlib

    fonts = importlib.import_module("fairspline.fonts")
    names = ("read_font", "font_from_ufo", "ttf_to_ufo", "fair_glyph", "measure_deviation", "count_curvature_extrema",
             "write_ufo", "write_ttf", "write_otf", "fair_masters")  # fmt: skip
    ns = {n: getattr(fonts, n) for n in names}
    ns["extrema_off_nodes"] = importlib.import_module("fairspline.fonts.measure").extrema_off_nodes
    return SimpleNamespace(**ns)


# ------------------------------------------------------------------------------- inputs / outputs
def kind_of(path: str | os.PathLike) -> str:
    """``"ufo"``, ``"ttf"`` or ``"otf"`` from a path's suffix (FormatError otherwise)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FONT_SUFFIXES:
        raise FormatError(f"font must be a .ufo, .ttf or .otf; got {Path(path).name!r}", path=path)
    return suffix[1:]


def output_kinds(kind: str) -> tuple[str, ...]:
    """The output kinds an input of ``kind`` can be written as."""
    return _OUTPUT_KINDS[kind]


def check_font_output(inp: str | os.PathLike, out: str | os.PathLike, force: bool, *, in_kind: str | None = None) -> str:
    """Refuse, before any work, an output of the wrong kind or one that exists without ``force``.

    Returns the output kind.
    """
    src_kind = in_kind or kind_of(inp)
    suffix = Path(out).suffix.lower()
    allowed = output_kinds(src_kind)
    if suffix[1:] not in allowed:
        names = " or ".join("." + k for k in allowed)
        raise InvalidInputError(f"--output must end in {names} for a .{src_kind} input; got {Path(out).name!r}")
    p = Path(out)
    if p.exists() and not force:
        raise InvalidInputError(f"output must not exist already (overwrite with --force); got {str(p)!r}")
    if not p.parent.exists():
        raise InvalidInputError(f"output must be in an existing directory; got {str(p)!r}")
    return suffix[1:]


def open_font(path: str | os.PathLike, out_kind: str | None = None) -> Any:
    """The :class:`fairspline.fonts.Font` of ``path``; a binary font written as UFO is converted first."""
    F = api()
    font = F.read_font(path)
    if out_kind == "ufo" and font.kind != "ufo":
        font = F.font_from_ufo(F.ttf_to_ufo(font.source))
    return font


def _cmap(font: Any) -> dict[int, str]:
    if font.kind == "ufo":
        out: dict[int, str] = {}
        for name in font.glyph_order:
            for u in font.source[name].unicodes:
                out.setdefault(int(u), name)
        return out
    return dict(font.source["cmap"].getBestCmap() or {}) if "cmap" in font.source else {}


def select_glyphs(font: Any, names: Sequence[str] | None = None, chars: str | None = None) -> list[str]:
    """The glyphs to fair: ``names`` and the glyphs of the characters ``chars``, in the font's
    order; neither: every glyph with contours.

    Raises
    ------
    InvalidInputError
        A name that is not a glyph of the font, or a character the font does not map.
    """
    if not names and not chars:
        return [n for n in font.glyph_order if font[n].contours]
    wanted: set[str] = set()
    for n in names or ():
        if n not in font:
            raise InvalidInputError(f"--glyphs must name glyphs of the font; got {n!r}")
        wanted.add(n)
    if chars:
        cmap = _cmap(font)
        for ch in chars:
            if ord(ch) not in cmap:
                raise InvalidInputError(f"--chars must be characters of the font; got {ch!r} (U+{ord(ch):04X})")
            wanted.add(cmap[ord(ch)])
    return [n for n in font.glyph_order if n in wanted]


# ------------------------------------------------------------------------------- one glyph
def fair_glyph_row(glyph: Any, tolerance: float, nodes: str = "free", harmonize_only: bool = False,
                   angle: float | None = None, font: str = "") -> tuple[dict, Any]:
    """Fair one glyph; returns (its report row, the faired glyph or None when unchanged or failed).

    The Dask task of the font mode.  An error is the glyph's (status ``"failed"``), never the
    batch's; so is a result whose measured deviation exceeds the tolerance (the glyph is kept).
    """
    F = api()
    t0 = time.perf_counter()
    row: dict[str, Any] = {k: None for k in FONT_ROW_FIELDS}
    row.update(font=font, glyph=glyph.name, tolerance=float(tolerance))
    try:
        kwargs: dict[str, Any] = {"nodes": nodes, "harmonize_only": harmonize_only}
        if angle is not None:
            kwargs["angle"] = angle
        res = F.fair_glyph(glyph, tolerance, **kwargs)
        row.update({k: v for k, v in res.report.to_dict().items() if k in FONT_ROW_FIELDS and k != "glyph"})
        if res.changed and not (float(res.report.deviation) <= tolerance):
            row.update(status="failed", error=f"deviation {float(res.report.deviation):.4g} exceeds the tolerance; glyph kept")
            return row, None
        if not res.changed and row["status"] in ("faired", "harmonized"):
            row["status"] = "unchanged"
        return row, (res.glyph if res.changed else None)
    except Exception as exc:  # the glyph's failure: recorded in its row
        row.update(status="failed", error=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        return row, None
    finally:
        row["time"] = time.perf_counter() - t0


# ------------------------------------------------------------------------------- writing
def write_font(font: Any, path: str | os.PathLike, force: bool = False, max_error: float | None = None) -> Path:
    """Write ``font`` (with its replaced glyphs) as the kind of ``path``'s suffix, atomically;
    ``max_error``: of the quadratic conversion of a TTF, in font units."""
    F = api()
    kind = kind_of(path)
    if kind == "ttf":
        return Path(F.write_ttf(font, path, max_error=max_error, force=force))
    writer = {"ufo": F.write_ufo, "otf": F.write_otf}[kind]
    return Path(writer(font, path, force=force))


def write_verified(font: Any, path: str | os.PathLike, rows: Sequence[dict], force: bool = False, *,
                   keep_max: bool = False, written_glyphs: dict | None = None) -> Path:
    """Write ``font``, then read the file back and measure every changed glyph against the glyph
    as read (:func:`fairspline.fonts.measure_deviation`): the rows' ``deviation`` becomes that of
    the file (a TTF's quadratics included).  A glyph found beyond its row's tolerance is put back
    as read, its row marked failed, and the font written again.  ``keep_max``: the rows already
    hold the deviation of another file of the same glyphs; the larger is kept.

    The rows' ``nodes_after``, ``extrema_after``, ``extrema_off_nodes_after``, ``smooth_nodes``, ``g2_nodes`` and
    ``max_curvature_jump`` become those of the file too (:func:`g2_joins`: every join of two
    curved pieces, a TrueType segment's implied on-curve points included).  The quadratic
    conversion of a TTF gets what the fairing left of the tolerance (at least a hundredth of it).
    ``written_glyphs``: filled with the changed glyphs as read back.
    """
    F = api()
    by_name = {r["glyph"]: r for r in rows}
    changed = [n for n in font.changed if n in by_name]
    budget = min((float(by_name[n]["tolerance"]) - float(by_name[n]["deviation"] or 0.0) for n in changed), default=None)
    tol_min = min((float(by_name[n]["tolerance"]) for n in changed), default=1.0)
    max_error = None if budget is None else max(0.9 * budget, 0.01 * tol_min)
    out = write_font(font, path, force, max_error)
    if not changed:
        return out
    written = F.read_font(out)
    reverted = []
    for n in changed:
        row = by_name[n]
        glyph = written[n]
        dev = float(F.measure_deviation(font.original(n), glyph))
        row["deviation"] = max(dev, float(row["deviation"] or 0.0)) if keep_max else dev
        joins, g2, jump = g2_joins(glyph)
        if keep_max and row.get("smooth_nodes") is not None:  # the worse of the files
            g2 = min(g2, int(row["g2_nodes"])) if joins == int(row["smooth_nodes"]) else g2
            jump = max(jump, float(row["max_curvature_jump"] or 0.0))
        if written_glyphs is not None:
            written_glyphs[n] = glyph
        row.update(nodes_after=glyph.n_nodes, smooth_nodes=joins, g2_nodes=g2, max_curvature_jump=jump,
                   extrema_after=sum(int(F.count_curvature_extrema(c)) for c in glyph.contours),
                   extrema_off_nodes_after=sum(int(F.extrema_off_nodes(c)) for c in glyph.contours))
        if not dev <= float(row["tolerance"]):
            reverted.append(n)
            row.update(status="failed", error=f"deviation {dev:.4g} in the written font exceeds the tolerance; glyph kept")
    if reverted:
        for n in reverted:
            font.changed.pop(n, None)
            if written_glyphs is not None:
                written_glyphs.pop(n, None)
        out = write_font(font, out, True, max_error)
    return out


def g2_joins(glyph: Any, angle: float = 2.0, rtol: float = 1e-3) -> tuple[int, int, float]:
    """(smooth joins, of which G2, the largest relative curvature jump) of a glyph as written.

    Every join of two curved Bézier pieces whose tangents turn by at most ``angle`` degrees
    counts, the implied on-curve points inside a TrueType segment included; G2 when
    |κ₋ − κ₊| / max(|κ₋|, |κ₊|, 1/size) <= ``rtol`` (size: the glyph's bounding-box diagonal),
    with κ from the pieces' control points (:func:`.font_gallery.piece_curvature`).
    """
    import numpy as np

    from .font_gallery import glyph_pieces, piece_curvature

    pcs = glyph_pieces(glyph)
    allxy = [p for c in pcs for p in c]
    if not allxy:
        return 0, 0, 0.0
    xy = np.vstack(allxy)
    size = float(np.hypot(*np.ptp(xy, axis=0))) or 1.0
    joins = g2 = 0
    worst = 0.0
    end, start = np.array([1.0]), np.array([0.0])
    for contour in pcs:
        for a, b in zip(contour, contour[1:] + contour[:1]):
            if len(a) < 3 or len(b) < 3:
                continue
            _, na, ka = piece_curvature(a, end)
            _, nb, kb = piece_curvature(b, start)
            turn = float(np.degrees(np.arccos(np.clip(float(na[0] @ nb[0]), -1.0, 1.0))))
            if turn > angle:
                continue
            jump = abs(float(ka[0]) - float(kb[0])) / max(abs(float(ka[0])), abs(float(kb[0])), 1.0 / size)
            joins += 1
            g2 += jump <= rtol
            worst = max(worst, jump)
    return joins, g2, worst


# ------------------------------------------------------------------------------- summary
def _median(xs: list[float]) -> float:
    return float(statistics.median(xs)) if xs else float("nan")


def summarize(rows: Iterable[dict]) -> dict:
    """Counts and totals over report rows: only what was measured (failed glyphs count as failed,
    their numbers are left out)."""
    rows = list(rows)
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    measured = [r for r in rows if r["status"] not in ("failed",) and r.get("deviation") is not None]
    devs = [float(r["deviation"]) for r in measured if r["status"] in ("faired", "harmonized")]  # of the glyphs changed
    tol = max((float(r["tolerance"]) for r in rows if r.get("tolerance") is not None), default=float("nan"))
    s = {
        "glyphs": len(rows),
        "faired": counts.get("faired", 0) + counts.get("harmonized", 0),
        "unchanged": sum(n for k, n in counts.items() if k not in ("faired", "harmonized", "failed")),
        "failed": counts.get("failed", 0),
        "statuses": counts,
        "tolerance": tol,
        "deviation_median": _median(devs),
        "deviation_max": max(devs) if devs else float("nan"),
        "within_tolerance": sum(1 for r in measured if float(r["deviation"]) <= float(r["tolerance"])),
        "measured": len(measured),
    }
    for key in ("nodes", "extrema", "extrema_off_nodes"):
        s[f"{key}_before"] = sum(int(r[f"{key}_before"] or 0) for r in measured)
        s[f"{key}_after"] = sum(int(r[f"{key}_after"] or 0) for r in measured)
    s["smooth_nodes"] = sum(int(r["smooth_nodes"] or 0) for r in measured)
    s["g2_nodes"] = sum(int(r["g2_nodes"] or 0) for r in measured)
    s["time"] = sum(float(r["time"] or 0) for r in rows)
    return s


def _num(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.3g}"


def summary_text(s: dict) -> str:
    """One line: glyphs faired, unchanged, failed; deviation median and worst against the
    tolerance; nodes and curvature extrema before -> after; smooth joins that are G2 (as measured
    in the written file when the rows come from :func:`write_verified`)."""
    line = f"{s['glyphs']} glyph{'s' if s['glyphs'] != 1 else ''}: {s['faired']} faired, {s['unchanged']} unchanged, {s['failed']} failed"
    if s["measured"]:
        line += (f"; faired glyphs' deviation median {_num(s['deviation_median'])}, worst {_num(s['deviation_max'])} "
                 f"(tolerance {_num(s['tolerance'])}, {s['within_tolerance']}/{s['measured']} within)"
                 f"; nodes {s['nodes_before']} -> {s['nodes_after']}"
                 f"; curvature extrema {s['extrema_before']} -> {s['extrema_after']}"
                 f"; x/y extrema off nodes {s['extrema_off_nodes_before']} -> {s['extrema_off_nodes_after']}"
                 f"; G2 at {s['g2_nodes']}/{s['smooth_nodes']} smooth joins")  # fmt: skip
    return line


# ------------------------------------------------------------------------------- a whole font
def run_font(font: Any, names: Sequence[str], tolerance: float, *, nodes: str = "free", harmonize_only: bool = False,
             angle: float | None = None, label: str = "", progress: Callable[[int, int, str], Any] | None = None,
             client: Any = None) -> tuple[list[dict], dict[str, Any]]:
    """Fair the glyphs ``names`` of ``font`` (here, or one Dask task per glyph on ``client``);
    the faired glyphs are recorded in ``font`` (``Font.replace``).

    Returns (the rows in the order of ``names``, the originals of the changed glyphs by name).
    """
    rows: dict[str, dict] = {}
    before: dict[str, Any] = {}
    total = len(names)

    def take(row: dict, glyph: Any) -> None:
        rows[row["glyph"]] = row
        if glyph is not None:
            before[row["glyph"]] = font[row["glyph"]]
            font.replace(glyph)
        if progress is not None:
            progress(len(rows), total, row["glyph"])

    if client is None:
        for n in names:
            take(*fair_glyph_row(font[n], tolerance, nodes, harmonize_only, angle, label))
    else:
        from dask.distributed import as_completed

        futures = [client.submit(fair_glyph_row, font[n], tolerance, nodes, harmonize_only, angle, label, pure=False)
                   for n in names]  # fmt: skip
        for fut in as_completed(futures):
            take(*fut.result())
            fut.release()
    return [rows[n] for n in names], before


# ------------------------------------------------------------------------------- masters
def fair_masters_rows(fonts: Sequence[Any], names: Sequence[str], tolerance: float, *, harmonize_only: bool = False,
                      angle: float | None = None, labels: Sequence[str] = (),
                      progress: Callable[[int, int, str], Any] | None = None) -> tuple[list[list[dict]], list[dict]]:
    """Fair the glyphs ``names`` of masters of one design so that they still interpolate.

    :func:`fairspline.fonts.fair_masters`: every glyph is faired with its nodes fixed (or
    harmonized) in each master; a glyph it keeps as read so that the masters still interpolate
    (``incompatible``, ``kept``) counts as failed here.  Progress is reported per master as
    its rows come back (the library fairs all masters in one call).

    Returns (per master its rows, per master the originals of its changed glyphs).
    """
    labels = list(labels) or [f"master{i}" for i in range(len(fonts))]
    F = api()
    kwargs: dict[str, Any] = {"glyphs": list(names), "harmonize_only": harmonize_only}
    if angle is not None:
        kwargs["angle"] = angle
    reports = F.fair_masters(list(fonts), tolerance, **kwargs)
    rows_all: list[list[dict]] = []
    befores: list[dict] = []
    for font, rep, label in zip(fonts, reports, labels):
        rows = []
        for r in rep.rows:
            row = {k: r.get(k) for k in FONT_ROW_FIELDS}
            row.update(font=label, tolerance=float(tolerance))
            if row["status"] in ("incompatible", "kept") and r.get("contours"):
                row.update(status="failed", error=row.get("error") or row.get("notes")
                           or f"{row['status']}: kept as read so that the masters interpolate")  # fmt: skip
            rows.append(row)
            if progress is not None:
                progress(len(rows) + len(names) * len(rows_all), len(names) * len(fonts), str(row["glyph"]))
        rows_all.append(rows)
        if rep.font is not font:
            font.changed.update(rep.font.changed)
        befores.append({n: font.original(n) for n in names if n in font.changed})
    return rows_all, befores


# ------------------------------------------------------------------------------- batch: families
def font_sources(sources: Iterable[str | os.PathLike]) -> tuple[list[Path], list[str]]:
    """Split batch sources into fonts (``.ufo`` folders, ``.ttf``, ``.otf``: given, or found in a
    directory searched recursively) and the rest."""
    fonts: list[Path] = []
    rest: list[str] = []
    for src in sources:
        p = Path(src)
        if p.suffix.lower() in FONT_SUFFIXES:
            fonts.append(p)
        elif p.is_dir():
            found = sorted(f for f in p.rglob("*") if f.suffix.lower() in FONT_SUFFIXES
                           and not any(parent.suffix.lower() == ".ufo" for parent in f.parents))  # fmt: skip
            fonts.extend(found)
            if any(f.is_file() and f.suffix.lower() not in FONT_SUFFIXES and not any(q.suffix.lower() == ".ufo" for q in f.parents)
                   for f in p.rglob("*")):  # fmt: skip
                rest.append(os.fspath(src))
        else:
            rest.append(os.fspath(src))
    return list(dict.fromkeys(fonts)), rest


def batch_row(row: dict, path: Path, key: str) -> dict:
    """A glyph's row in the batch report's columns (:data:`fairspline.batch.ROW_FIELDS`): the
    outline is the glyph, ``points`` its on-curve nodes before fairing."""
    from .report import ROW_FIELDS

    out: dict[str, Any] = {k: None for k in ROW_FIELDS}
    nodes = "" if row.get("nodes_before") is None else f"nodes {row['nodes_before']} -> {row['nodes_after']}"
    g2 = "" if row.get("smooth_nodes") is None else f", G2 at {row['g2_nodes']}/{row['smooth_nodes']} smooth nodes"
    out.update(key=key, source=str(path), outline=key, run=0, runs=1, points=row.get("nodes_before"), closed=True,
               ends="font", status=row["status"], reason=(nodes + g2) or None, error=row.get("error"),
               deviation=row.get("deviation"), tolerance=row.get("tolerance"), extrema_before=row.get("extrema_before"),
               extrema_after=row.get("extrema_after"), time=row.get("time"), resumed=False, warnings=row.get("notes") or "")  # fmt: skip
    if out["extrema_before"] is not None and out["extrema_after"] is not None:
        out["improvement"] = int(out["extrema_before"]) - int(out["extrema_after"])
    return out


def run_family(paths: Sequence[Path], out: Path, formats: Sequence[str], *, tolerance: float | None,
               relative_tolerance: float, chars: str | None = None, nodes: str = "free", harmonize_only: bool = False,
               client: Any = None, thumbnails: bool = True,
               progress: Callable[[int, int, str], Any] | None = None) -> tuple[list[dict], list[dict], list[dict]]:
    """Fair every glyph (or the glyphs of ``chars``) of each font, one task per glyph on
    ``client`` (None: here), and write each font as ``out/fonts/STEM.FMT`` for each format.

    The tolerance is ``tolerance`` font units, or ``relative_tolerance`` of the font's em.
    Returns (the batch report rows, the full per-glyph rows, the source errors).
    """
    from .font_gallery import glyph_thumbnail_svg
    from .sources import safe_name

    rows: list[dict] = []
    full: list[dict] = []
    errors: list[dict] = []
    fontdir = out / "fonts"
    opened = []
    for path in paths:
        try:
            font = open_font(path)
            for fmt in formats:
                if fmt not in output_kinds(font.kind):
                    raise InvalidInputError(f"--to must list kinds a .{font.kind} can be written as "
                                            f"({', '.join(output_kinds(font.kind))}); got {fmt}")  # fmt: skip
            names = select_glyphs(font)
            if chars:  # the characters the font maps (others are skipped, as batch does for polylines)
                have = "".join(ch for ch in chars if ord(ch) in _cmap(font))
                names = select_glyphs(font, None, have) if have else []
            opened.append((path, font, names))
        except Exception as exc:
            errors.append({"source": str(path), "error": " ".join(str(exc).split())})
    total = sum(len(n) for _, _, n in opened)
    done = [0]

    def tick(d: int, t: int, name: str) -> None:
        done[0] += 1
        if progress is not None:
            progress(done[0], total, name)

    # every glyph of every font is sent before any result is awaited: the cluster sees the whole family
    jobs: list[tuple[Path, Any, float, list | None, list[str]]] = []
    for path, font, names in opened:
        tol = tolerance if tolerance is not None else relative_tolerance * font.units_per_em
        if client is None:
            jobs.append((path, font, tol, None, names))
        else:
            sent = [client.submit(fair_glyph_row, font[n], tol, nodes, harmonize_only, None, path.name, pure=False) for n in names]
            jobs.append((path, font, tol, sent, names))
    seen: dict[str, int] = {}
    for path, font, tol, futs, names in jobs:
        stem = path.stem or path.name
        seen[stem] = seen.get(stem, 0) + 1
        if seen[stem] > 1:  # Regular.ttf beside Regular.ufo: DIR/fonts/Regular_2.*
            stem = f"{stem}_{seen[stem]}"
        results = []
        for i, n in enumerate(names):
            row, glyph = fair_glyph_row(font[n], tol, nodes, harmonize_only, None, path.name) if futs is None else futs[i].result()
            results.append((row, glyph))
            tick(0, 0, n)
        befores = {row["glyph"]: font[row["glyph"]] for row, _ in results}
        for row, glyph in results:
            if glyph is not None:
                font.replace(glyph)
        frows = [row for row, _ in results]
        written: dict[str, Any] = {}  # the glyphs as read back from the last file written
        try:
            fontdir.mkdir(parents=True, exist_ok=True)
            for k, fmt in enumerate(formats):
                target = fontdir / f"{stem}.{fmt}"
                if fmt == "ufo" and font.kind != "ufo":
                    conv = open_font(path, "ufo")
                    for g in font.changed.values():
                        conv.replace(g)
                    write_verified(conv, target, frows, force=True, keep_max=k > 0, written_glyphs=written)
                    for n in [n for n in font.changed if n not in conv.changed]:  # put back in the other formats too
                        font.changed.pop(n)
                else:
                    write_verified(font, target, frows, force=True, keep_max=k > 0, written_glyphs=written)
        except Exception as exc:
            errors.append({"source": str(path), "error": f"not written: {type(exc).__name__}: {' '.join(str(exc).split())}"})
            for row in frows:
                row.update(status="failed", error=row.get("error") or "the font was not written")
        for row in frows:
            key = f"{safe_name(stem)}/{safe_name(row['glyph'])}"
            before = befores[row["glyph"]]
            if thumbnails and row["status"] != "failed" and before.contours:
                from ..io import atomic_write

                thumb = out / "thumbs" / f"{key}.svg"
                thumb.parent.mkdir(parents=True, exist_ok=True)
                atomic_write(thumb, glyph_thumbnail_svg(before, written.get(row["glyph"], font[row["glyph"]])), force=True)
            rows.append(batch_row(row, path, key))
            full.append(row)
    return rows, full, errors

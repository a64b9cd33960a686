"""The batch report: Parquet and CSV tables, reassembled outlines, and the ``index.html`` gallery.

Every file is written atomically (temporary file, then rename), so a reader never sees half a
report.  The gallery shows one row per curve with a small before/after thumbnail: the curve
and its curvature comb (the curvature vector, Eq. (8), drawn from the curve, on the side of
the centre of curvature), the input on the left and the faired curve on the right.  Clicking a
column heading sorts by it (deviation, improvement = curvature extrema removed, ...).  The
curves that failed come first, then the curved runs; the straight runs (segments between
corners, straight sides), which have no comb to look at, are listed after them in a folded
table without thumbnails, a line each.
"""

from __future__ import annotations

import csv
import html
import io as _io
import json
import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..errors import InvalidInputError
from ..io import atomic_write, atomic_write_with, write_curves

__all__ = ["ROW_FIELDS", "thumbnail_svg", "write_report", "write_outlines", "read_report", "GALLERY_LIMIT", "plan_view"]

#: The report's columns, in order (``time`` is the only one that differs between equal runs,
#: with ``resumed``, which says the row was read back from an earlier run).
ROW_FIELDS = (
    "key", "source", "outline", "run", "runs", "points", "closed", "ends", "status", "reason", "error",
    "deviation", "tolerance", "extrema_before", "extrema_after", "inflections_before", "inflections_after",
    "improvement", "perimeter_before", "perimeter_after", "iterations", "warnings", "time", "resumed",
)  # fmt: skip

#: The gallery lists at most this many curves (the worst first by deviation beyond it).
GALLERY_LIMIT = 20_000
#: The gallery shows at most this many reassembled outlines.
OUTLINE_LIMIT = 2_000
#: Thumbnail size in pixels (each of its two panels is half as wide).
THUMB_W, THUMB_H = 200, 90
_COMB_SAMPLES = 60


def _samples(curve: Any, m: int = _COMB_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    from ..geometry import curvature_vector

    a, b = curve.domain
    t = np.linspace(a, b, m)
    p = np.asarray(curve.evaluate(t), dtype=float)[:, :2]
    with np.errstate(all="ignore"):
        k = np.asarray(curvature_vector(curve, t), dtype=float)[:, :2]
    return p, np.where(np.isfinite(k), k, 0.0)


def thumbnail_svg(before: Any, after: Any) -> str:
    """A small SVG: ``before`` and ``after`` side by side, each with its curvature comb.

    Both panels share one scale, and the combs one length scale, so the two can be compared by
    eye: the 90th percentile of the teeth of both is a fifth of the curve's size, and longer
    teeth are cut at 1.5 times that.  (Scaled by the longest tooth, one spike at a tight turn -- a
    serif's end -- flattened the rest of both combs to nothing.)
    """
    pb, kb = _samples(before)
    pa, ka = _samples(after)
    allp = np.r_[pb, pa]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    size = float(np.linalg.norm(hi - lo)) or 1.0
    mags = np.r_[np.linalg.norm(kb, axis=1), np.linalg.norm(ka, axis=1)]
    kref = float(np.percentile(mags, 90)) if mags.size else 0.0
    # comb teeth point away from the centre of curvature (the usual porcupine display); a
    # straight line's curvature is rounding noise (kref * size ~ 1e-15): no comb, not noise blown up
    scale = -0.2 * size / kref if kref * size > 1e-9 else 0.0

    def tooth_vectors(k: np.ndarray) -> np.ndarray:
        t = scale * k
        n = np.linalg.norm(t, axis=1)
        cap = 0.3 * size
        return t * np.where(n > cap, cap / np.where(n > 0, n, 1.0), 1.0)[:, None]

    tips_b, tips_a = pb + tooth_vectors(kb), pa + tooth_vectors(ka)
    ext = np.r_[allp, tips_b, tips_a]
    lo, hi = ext.min(axis=0), ext.max(axis=0)
    w, h = THUMB_W / 2, THUMB_H
    span = np.maximum(hi - lo, 1e-12 * size)
    s = 0.9 * min(w / span[0], h / span[1])
    off = np.array([(w - s * span[0]) / 2, (h - s * span[1]) / 2])

    def xy(p: np.ndarray, dx: float) -> np.ndarray:
        q = (p - lo) * s + off
        return np.c_[q[:, 0] + dx, h - q[:, 1]]  # y up

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{THUMB_W}" height="{THUMB_H}" viewBox="0 0 {THUMB_W} {THUMB_H}">',
             f'<rect width="{THUMB_W}" height="{THUMB_H}" fill="white"/>',
             f'<line x1="{w:.1f}" y1="0" x2="{w:.1f}" y2="{h}" stroke="#ddd"/>']  # fmt: skip
    for (p, tips, colour), dx in (((pb, tips_b, "#888"), 0.0), ((pa, tips_a, "#1565c0"), w)):
        a, b = xy(p, dx), xy(tips, dx)
        teeth = " ".join(f"M{x0:.1f} {y0:.1f}L{x1:.1f} {y1:.1f}" for (x0, y0), (x1, y1) in zip(a, b))
        parts.append(f'<path d="{teeth}" stroke="#e57373" stroke-width="0.5" fill="none"/>')
        parts.append('<polyline points="' + " ".join(f"{x:.1f},{y:.1f}" for x, y in b) + '" stroke="#e57373" stroke-width="0.5" fill="none"/>')
        parts.append('<polyline points="' + " ".join(f"{x:.1f},{y:.1f}" for x, y in a) + f'" stroke="{colour}" stroke-width="1.2" fill="none"/>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------------------------ the outlines
def _load_curve(out: Path, key: str) -> Any:
    from ..io import json_

    path = out / "curves" / f"{key}.json"
    return json_.read_curve_json(path) if path.is_file() else None


def plan_view(curve: Any) -> Any:
    """A space curve's plan view: its projection onto the x, y plane, exactly (a B-spline's
    projection is the B-spline of its projected control points).  A planar curve as it is.
    SVG is planar: a space run's SVG and its outline's are this view (the run's row says so)."""
    if curve.dimension == 2:
        return curve
    from ..bspline import BSpline

    return BSpline(curve.knots, np.asarray(curve.control_points)[:, :2], curve.degree)


def write_outlines(out: Path, items: Iterable[Any], outlines: set[str], formats: tuple[str, ...]) -> int:
    """One reassembled file per source outline (its runs in order, :func:`fairspline.io.write_curves`):
    SVG always, DXF and STEP when chosen, and for a curve split at its breaks the curve itself again (JSON, :func:`fairspline.runs.join_runs`).

    Only ``outlines`` (those with a run redone) are rewritten, and those whose file is missing.
    An outline with a failed run is left out.  Returns the number written.
    """
    groups: dict[str, list[Any]] = {}
    for it in items:
        groups.setdefault(it.outline, []).append(it)
    n = 0
    for name, its in groups.items():
        svg_path = out / "outlines" / f"{name}.svg"
        if name not in outlines and svg_path.is_file():
            continue
        curves = [_load_curve(out, it.key) for it in its]
        if any(c is None for c in curves):
            continue
        svg_path.parent.mkdir(parents=True, exist_ok=True)
        write_curves([plan_view(c) for c in curves], svg_path, force=True)
        for fmt in (f for f in ("dxf", "step") if f in formats):
            write_curves(curves, svg_path.with_suffix("." + fmt), force=True)
        if len(its) > 1 and all(it.curve is not None for it in its) and len({it.entity for it in its}) == 1:
            # the runs of one split curve: reassembled into one curve again, on its own parameter
            from ..io import json_
            from ..runs import join_runs

            try:
                joined = join_runs(curves)
            except InvalidInputError:
                joined = None  # runs that no longer meet end to end: only the runs themselves are written
            if joined is not None:
                atomic_write(svg_path.with_suffix(".json"), json.dumps(json_.curve_to_dict(joined)), force=True)
        n += 1
    return n


# ---------------------------------------------------------------------------------- the tables
def _csv_text(rows: list[dict], fields: tuple[str, ...]) -> str:
    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in fields})
    return buf.getvalue()


def _parquet(rows: list[dict], fields: tuple[str, ...], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    types = {"run": pa.int64(), "runs": pa.int64(), "points": pa.int64(), "closed": pa.bool_(), "resumed": pa.bool_(),
             "extrema_before": pa.int64(), "extrema_after": pa.int64(), "inflections_before": pa.int64(),
             "inflections_after": pa.int64(), "improvement": pa.int64(), "iterations": pa.int64(), "deviation": pa.float64(),
             "tolerance": pa.float64(), "perimeter_before": pa.float64(), "perimeter_after": pa.float64(), "time": pa.float64()}  # fmt: skip
    schema = pa.schema([(f, types.get(f, pa.string())) for f in fields])
    table = pa.Table.from_pylist([{k: r.get(k) for k in fields} for r in rows], schema=schema)
    atomic_write_with(path, lambda tmp: pq.write_table(table, tmp), force=True)


def read_report(out: str | os.PathLike) -> list[dict]:
    """The rows of ``out/report.parquet``."""
    import pyarrow.parquet as pq

    return pq.read_table(str(Path(out) / "report.parquet")).to_pylist()


def _view_height(path: Path) -> float | None:
    """The height of an outline SVG's viewBox (its outline's height plus the margin), if readable."""
    try:
        head = path.read_text(encoding="utf-8")[:2000]
        box = head.split('viewBox="', 1)[1].split('"', 1)[0].split()
        return float(box[3])
    except (OSError, IndexError, ValueError):
        return None


def outline_heights(out: Path, rows: list[dict]) -> list[tuple[str, int]]:
    """The outlines written for ``rows``, each with its height in the gallery's strip, in pixels.

    The outlines of one source share one scale (the tallest is 64 px, none below 8 px): each SVG
    is cropped to its own outline, so at one fixed height a hyphen came out as large as an M.
    """
    source = {r["outline"]: r["source"] for r in rows}
    found = {o: _view_height(out / "outlines" / f"{o}.svg") for o in dict.fromkeys(r["outline"] for r in rows)
             if (out / "outlines" / f"{o}.svg").is_file()}  # fmt: skip
    tallest: dict[str, float] = {}
    for o, h in found.items():
        if h:
            tallest[source[o]] = max(tallest.get(source[o], 0.0), h)
    out_list = []
    for o, h in found.items():
        ref = tallest.get(source[o])
        out_list.append((o, 64 if not h or not ref else int(round(max(8.0, 64.0 * h / ref)))))
    return out_list


def _outline_strip(outlines: list[tuple[str, int]]) -> str:
    """The reassembled outlines as small images, each a link to its SVG (at most OUTLINE_LIMIT)."""
    if not outlines:
        return ""
    shown = outlines[:OUTLINE_LIMIT]
    imgs = "".join(f'<a href="outlines/{html.escape(o)}.svg" title="{html.escape(o)}"><img loading="lazy" '
                   f'src="outlines/{html.escape(o)}.svg" height="{h}" alt="{html.escape(o)}"></a>' for o, h in shown)  # fmt: skip
    more = "" if len(shown) == len(outlines) else f", the first {len(shown)} shown"
    opened = " open" if len(outlines) <= 200 else ""
    return (f'<details id="outlines"{opened}><summary>Reassembled outlines ({len(outlines)}{more}): each source outline '
            f"from its faired runs</summary><div class=\"strip\">{imgs}</div></details>")


def _row_html(r: dict, thumb_on: bool = True) -> str:
    def num(x: Any, f: str = ".4g") -> str:
        return "" if x is None else format(x, f)

    src = f'thumbs/{html.escape(r["key"])}.svg'
    # a folded straight row links its thumbnail instead of showing it (a line and no comb)
    thumb = ("" if r["status"] == "failed" else f'<a href="{src}">thumbnail</a>' if not thumb_on else
             f'<img loading="lazy" src="{src}" width="200" height="90" alt="">')
    err = html.escape(r.get("error") or r.get("reason") or "")
    return (
        f'<tr><td title="{html.escape(r["source"])}">{html.escape(r["key"])}</td><td title="{err}">{r["status"]}</td>'
        f'<td data-v="{num(r["deviation"], ".17g")}">{num(r["deviation"])}</td><td>{num(r["tolerance"])}</td>'
        f'<td data-v="{num(r["improvement"], "d")}">{num(r["improvement"], "d")}</td>'
        f'<td>{num(r["extrema_before"], "d")} → {num(r["extrema_after"], "d")}</td>'
        f'<td>{num(r["inflections_before"], "d")} → {num(r["inflections_after"], "d")}</td>'
        f'<td>{num(r["perimeter_before"])} → {num(r["perimeter_after"])}</td><td>{num(r["iterations"], "d")}</td>'
        f'<td data-v="{num(r["time"], ".6g")}">{num(r["time"], ".3f")}</td><td>{thumb}</td></tr>'
    )


def _gallery(rows: list[dict], source_errors: list[dict], outlines: list[tuple[str, int]] | None = None,
             splits: list[dict] | None = None) -> str:
    shown = rows
    if len(rows) > GALLERY_LIMIT:
        shown = sorted(rows, key=lambda r: -(r.get("deviation") or 0.0))[:GALLERY_LIMIT]
    failed = sum(r["status"] == "failed" for r in rows)
    head = ["curve", "status", "deviation", "tolerance", "improvement", "extrema", "inflections", "perimeter", "iterations",
            "time (s)", "before | after"]  # fmt: skip
    # failed first, then the curved runs, each in batch order; the straight ones folded away below
    curved = [r for r in shown if r["status"] == "failed"] + [r for r in shown if r["status"] not in ("failed", "straight")]
    straight = [r for r in shown if r["status"] == "straight"]
    trs = [_row_html(r) for r in curved]
    straight_html = ""
    if straight:
        straight_html = (f'<details id="straight"><summary>{len(straight)} straight run{"s" if len(straight) != 1 else ""} '
                         f'(segments between corners, straight sides: kept as they are)</summary>'
                         f'<table id="straight-runs"><tbody>{"".join(_row_html(r, False) for r in straight)}</tbody></table></details>')
    warn = "".join(f"<li>{html.escape(x['source'])}: {html.escape(x['warning'])}</li>" for x in (splits or []) if x.get("warning"))
    errs = "".join(f"<li>{html.escape(e['source'])}: {html.escape(e['error'])}</li>" for e in source_errors)
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>fairspline batch</title>
<style>
body {{ font: 13px system-ui, sans-serif; margin: 1em; }}
table {{ border-collapse: collapse; }} td, th {{ border-bottom: 1px solid #eee; padding: 2px 6px; text-align: left; }}
th {{ cursor: pointer; background: #f5f5f5; position: sticky; top: 0; }} th.sorted {{ background: #dde; }}
details#outlines {{ margin: 0.5em 0 1em; }} .strip img {{ margin: 2px 6px 2px 0; vertical-align: bottom; }}
.strip {{ line-height: 70px; }}
</style></head><body>
<h1>fairspline batch</h1>
<p>{len(rows)} curves, {failed} failed{'' if len(shown) == len(rows) else f', {len(shown)} shown (largest deviation first)'}.
Left: the input curve and its curvature comb; right: the faired curve. Click a heading to sort.</p>
{f'<h2>Sources not read</h2><ul id="source-errors">{errs}</ul>' if errs else ''}
{f'<h2>Splits to check</h2><ul id="split-warnings">{warn}</ul>' if warn else ''}
{_outline_strip(outlines or [])}
<table id="report"><thead><tr>{''.join(f'<th>{h}</th>' for h in head)}</tr></thead>
<tbody>
{chr(10).join(trs)}
</tbody></table>
{straight_html}
<script>
// sort by a column: numbers where the cell has data-v or reads as a number, text otherwise
document.querySelectorAll('#report th').forEach((th, col) => th.addEventListener('click', () => {{
  const body = document.querySelector('#report tbody');
  const rows = Array.from(body.rows);
  const key = r => {{ const c = r.cells[col]; const v = c.dataset.v ?? c.textContent; const n = parseFloat(v); return isNaN(n) ? v : n; }};
  const down = th.dataset.dir !== 'down';
  rows.sort((a, b) => {{ const x = key(a), y = key(b); const s = x < y ? -1 : x > y ? 1 : 0; return down ? -s : s; }});
  document.querySelectorAll('#report th').forEach(h => {{ h.classList.remove('sorted'); delete h.dataset.dir; }});
  th.classList.add('sorted'); th.dataset.dir = down ? 'down' : 'up';
  rows.forEach(r => body.appendChild(r));
}}));
</script>
</body></html>
"""


def write_report(out: Path, rows: list[dict], source_errors: list[dict], splits: list[dict] | None = None) -> None:
    """``report.parquet``, ``report.csv``, ``sources.json`` (the sources not read), ``splits.json``
    (how each source was split, :func:`.runs.split_summary`) and ``index.html``."""
    _parquet(rows, ROW_FIELDS, out / "report.parquet")
    atomic_write(out / "report.csv", _csv_text(rows, ROW_FIELDS), force=True)
    atomic_write(out / "sources.json", json.dumps(source_errors, indent=1) + "\n", force=True)
    atomic_write(out / "splits.json", json.dumps(splits or [], indent=1) + "\n", force=True)
    atomic_write(out / "index.html", _gallery(rows, source_errors, outline_heights(out, rows), splits), force=True)

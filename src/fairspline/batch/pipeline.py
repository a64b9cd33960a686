"""The batch pipeline: interpolate, fair, export and analyze each curve; on Dask or in one process.

:func:`run` reads the sources (:mod:`.sources`), splits them into runs (:mod:`.runs`), skips the
curves whose outputs are already there for the same input and options (resume), sends the rest
to Dask in chunks of many curves per task (:func:`process_chunk`), and writes the report
(:mod:`.report`).  Every output file is written atomically (a temporary file renamed into
place), and a curve's JSON file -- the marker that resume looks for -- is written last, so an
interrupted or killed worker leaves either nothing or the complete set for a curve.
"""

from __future__ import annotations

import itertools
import json
import logging
import math
import os
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import InvalidInputError
from .report import ROW_FIELDS
from .runs import Item, input_hash, items_from_entities, split_summary

__all__ = ["Options", "BatchResult", "run", "process_chunk", "process_task", "default_chunk_size", "ROW_FIELDS",
           "ProgressLine", "FORMATS"]


#: Chunks submitted per worker at a time (more are sent as these complete).
IN_FLIGHT_PER_WORKER = 8

#: Formats a run can be exported in (besides the JSON curve that is always written).
FORMATS = ("json", "step", "iges", "dxf", "3dm", "svg")
#: Knot spacings of the interpolation of point runs; "auto" picks per run (:func:`run_parametrization`).
PARAMETRIZATIONS = ("auto", "chord", "uniform", "centripetal")
#: The knot spacing "auto" gives the samples of an exact outline (fonts, SVG paths): their
#: samples crowd at serifs and tight turns between long edges, where chord spacing loops (a
#: serif of cmr10's S: 118 font units off its polyline, centripetal 0.7).
PARAMETRIZATION_OF_SAMPLES = "centripetal"


@dataclass
class Options:
    """What is done to every curve; mirrors ``fairspline fair`` (and ``interpolate``).

    Attributes
    ----------
    tolerance : float, optional
        Largest distance the faired curve may have from its input, in curve units.  Without
        it, ``relative_tolerance`` times the bounding-box diagonal of the curve's outline.
    relative_tolerance : float, default 1e-3
    target : dict, optional
        A target recipe, ``{"kind": "smoothed", "window": 5}`` and so on, built per curve with
        :func:`fairspline.targets.from_options`; None: automatic fairing within the tolerance.
    ends : str, default "G0"
        Ends of whole curves; runs that meet another run at a corner use ``"G1"``.
    parametrization : str, default "auto"
        Of the interpolation of point runs.  ``"auto"``: chord length for the points of point
        files, GeoJSON and DXF (as :func:`fairspline.interpolate`), centripetal for the samples
        of exact outlines (fonts, SVG paths; :data:`PARAMETRIZATION_OF_SAMPLES`), where chord
        spacing loops at a tight turn next to long edges.  Or one of "chord", "uniform",
        "centripetal" for every run.
    formats : tuple of str
        Export formats of each run and of each reassembled outline (svg, dxf).
    angle : float, optional
        Corner angle in degrees: every polyline is split where it turns by more
        (:func:`fairspline.runs.split_at_corners`).  None (the default): the samples of exact
        outlines (fonts, SVG paths) at turns above 10 degrees, the points of point files,
        GeoJSON and DXF polylines at the corners the data shows
        (:func:`fairspline.runs.data_corner_indices`; :mod:`.runs`).
    curve_angle : float, default 1
        Corner angle of the breaks of curves (:func:`fairspline.runs.split_curve`).
    max_iterations, samples, target_rtol
        As :func:`fairspline.fair`; None: its defaults.
    thumbnails : bool, default True
        Write the gallery's comb thumbnail of each curve.
    """

    tolerance: float | None = None
    relative_tolerance: float = 1e-3
    target: dict | None = None
    ends: str = "G0"
    parametrization: str = "auto"
    formats: tuple[str, ...] = ()
    angle: float | None = None
    curve_angle: float = 1.0
    max_iterations: int | None = None
    samples: int | None = None
    target_rtol: float | None = None
    thumbnails: bool = True

    def check(self) -> "Options":
        from .fonts import FONT_FORMATS

        bad = [f for f in self.formats if f not in FORMATS + FONT_FORMATS]
        if bad:
            raise InvalidInputError(f"formats must be among {', '.join(FORMATS + FONT_FORMATS)}; got {', '.join(bad)}")
        if self.tolerance is not None and not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise InvalidInputError(f"tolerance must be a positive finite number; got {self.tolerance!r}")
        if not (self.relative_tolerance > 0):
            raise InvalidInputError(f"relative_tolerance must be positive; got {self.relative_tolerance!r}")
        if self.angle is not None and not (0.0 <= float(self.angle) < 180.0):
            raise InvalidInputError(f"angle must be a number of degrees in [0, 180); got {self.angle!r}")
        if self.parametrization not in PARAMETRIZATIONS:
            raise InvalidInputError(f"parametrization must be one of {', '.join(PARAMETRIZATIONS)}; got {self.parametrization!r}")
        if self.target is not None and (not isinstance(self.target, dict) or "kind" not in self.target):
            raise InvalidInputError(f"target must be a recipe dict with a 'kind'; got {self.target!r}")
        self.formats = tuple(dict.fromkeys(self.formats))
        return self

    def fingerprint(self) -> dict:
        """The options that change a curve's result (the thumbnails do not)."""
        d = asdict(self)
        d.pop("thumbnails")
        d["formats"] = list(self.formats)
        return d


def run_parametrization(opts: "Options", task: dict) -> str:
    """The knot spacing of a point run: the options' own, or under "auto" chord length for data
    points (as :func:`fairspline.interpolate`) and :data:`PARAMETRIZATION_OF_SAMPLES` for the
    samples of an exact outline."""
    if opts.parametrization != "auto":
        return opts.parametrization
    return PARAMETRIZATION_OF_SAMPLES if task.get("sampled") else "chord"


@dataclass
class BatchResult:
    """What :func:`run` did: the report rows, the source problems and the figures."""

    rows: list[dict]
    source_errors: list[dict]
    out: Path
    elapsed: float
    done: int
    resumed: int
    tasks: int
    chunk_size: int
    workers: int
    stats: dict = field(default_factory=dict)
    #: How each source was split into runs (:func:`.runs.split_summary`), with a warning where
    #: most of a source's runs are straight segments between corners.
    splits: list[dict] = field(default_factory=list)

    @property
    def split_warnings(self) -> list[dict]:
        return [s for s in self.splits if s.get("warning")]

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r["status"] == "failed"]

    @property
    def rate(self) -> float:
        """Curves per second over the curves actually processed."""
        return self.done / self.elapsed if self.elapsed > 0 else float("nan")


# ---------------------------------------------------------------------------------- the worker
def _paths(out: Path, key: str) -> tuple[Path, Path, Path]:
    base = out / "curves" / key
    return base.with_name(base.name + ".json"), base.with_name(base.name + ".failed.json"), out / "thumbs" / f"{key}.svg"


def _straight(pts: np.ndarray) -> bool:
    """Two points, or points in order on the segment between the first and the last (within
    1e-9 of its length)."""
    if len(pts) == 2:
        return True
    d = pts[-1] - pts[0]
    n = float(np.linalg.norm(d))
    if n == 0.0:
        return False
    u = d / n
    rel = pts - pts[0]
    along = rel @ u
    off = np.linalg.norm(rel - along[:, None] * u[None, :], axis=1)
    return bool(np.all(off <= 1e-9 * n) and np.all(np.diff(along) > 0))


def _int(x: Any) -> int | None:
    return None if x is None else int(x)


def _float(x: Any) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def process_task(task: dict, options: dict, out: str) -> tuple[dict, dict | None]:
    """Interpolate (or take) one curve, fair it, write its outputs; returns (row, curve dict).

    Any error of this curve is caught and recorded in its row (status ``"failed"``).
    """
    from .. import fairing, targets
    from ..generation import interpolate
    from ..io import atomic_write, json_, write_curve
    from .report import plan_view, thumbnail_svg

    opts = Options(**{**options, "formats": tuple(options["formats"])})
    outdir = Path(out)
    h = input_hash(task, opts.fingerprint())
    ok_path, fail_path, thumb_path = _paths(outdir, task["key"])
    row: dict[str, Any] = {k: None for k in ROW_FIELDS}
    row.update(key=task["key"], source=task["source"], outline=task["outline"], run=task["run"], runs=task["runs"],
               closed=bool(task["closed"]), resumed=False, warnings="")  # fmt: skip
    t0 = time.perf_counter()
    curve_doc = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if task["points"] is not None:
                pts = np.asarray(task["points"], dtype=float)
                row["points"] = len(pts)
                curve = interpolate(pts, closed=task["closed"], parametrization=run_parametrization(opts, task)).curve
            else:
                curve = json_.curve_from_dict(task["curve"])
                pts = None
                row["points"] = int(curve.n_control_points) if hasattr(curve, "n_control_points") else len(curve.control_points)
            ends = task["ends"] or opts.ends
            row["ends"] = "periodic" if task["closed"] else ends
            tol = opts.tolerance if opts.tolerance is not None else opts.relative_tolerance * float(task.get("size") or curve.size())
            row["tolerance"] = tol
            if pts is not None and not task["closed"] and _straight(pts):
                # a straight run (a segment between corners, a straight side) is already fair: nothing to move
                faired = curve
                length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
                row.update(status="straight", reason="a straight segment is kept", deviation=0.0, extrema_before=0,
                           extrema_after=0, inflections_before=0, inflections_after=0, perimeter_before=length,
                           perimeter_after=length, iterations=0)  # fmt: skip
            else:
                kwargs: dict[str, Any] = {"ends": ends, "tolerance": tol}
                for name in ("max_iterations", "samples", "target_rtol"):
                    if getattr(opts, name) is not None:
                        kwargs[name] = getattr(opts, name)
                target = None
                if opts.target is not None:
                    recipe = dict(opts.target)
                    target = targets.from_options(recipe.pop("kind"), curve, **recipe)
                res = fairing.fair(curve, target, points=pts, **kwargs)
                faired = res.curve
                row.update(status=res.status, reason=res.reason, deviation=_float(res.max_deviation),
                           extrema_before=_int(res.extrema_before), extrema_after=_int(res.extrema_after),
                           inflections_before=_int(res.inflections_before), inflections_after=_int(res.inflections_after),
                           perimeter_before=_float(res.perimeter_before), perimeter_after=_float(res.perimeter_after),
                           iterations=int(res.iterations))  # fmt: skip
            if row["extrema_before"] is not None and row["extrema_after"] is not None:
                row["improvement"] = row["extrema_before"] - row["extrema_after"]
            ok_path.parent.mkdir(parents=True, exist_ok=True)
            for fmt in opts.formats:
                if fmt == "svg" and faired.dimension != 2:
                    # SVG is planar: the plan view, said in the row (the other formats keep z)
                    warnings.warn("the SVG is the plan view (x, y) of a space curve; JSON, STEP, IGES, DXF and 3dm keep z",
                                  UserWarning, stacklevel=1)
                    write_curve(plan_view(faired), ok_path.with_suffix(".svg"), force=True)
                elif fmt != "json":
                    write_curve(faired, ok_path.with_name(ok_path.name[: -len(".json")] + "." + fmt), force=True)
            if opts.thumbnails:
                thumb_path.parent.mkdir(parents=True, exist_ok=True)
                atomic_write(thumb_path, thumbnail_svg(curve, faired), force=True)
            curve_doc = json_.curve_to_dict(faired)
        except Exception as exc:  # any error of this curve (a singular system, a library bug) is its row's, not the batch's
            row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
        row["warnings"] = "; ".join(dict.fromkeys(str(w.message).split("\n")[0] for w in caught))
    row["time"] = time.perf_counter() - t0
    record = {"hash": h, "row": row}
    ok_path.parent.mkdir(parents=True, exist_ok=True)
    if curve_doc is not None:
        doc = dict(curve_doc)
        doc["meta"] = {**(doc.get("meta") or {}), "batch": record}
        if fail_path.exists():
            fail_path.unlink()
        atomic_write(ok_path, json.dumps(doc), force=True)  # last: the resume marker
    else:
        if ok_path.exists():
            ok_path.unlink()
        atomic_write(fail_path, json.dumps(record), force=True)
    return row, curve_doc


def process_chunk(tasks: list[dict], options: dict, out: str) -> list[dict]:
    """The Dask task: :func:`process_task` for each of many curves; returns their rows."""
    return [process_task(t, options, out)[0] for t in tasks]


# ---------------------------------------------------------------------------------- the client
def previous_row(out: Path, task: dict, fingerprint: dict) -> dict | None:
    """The row of an earlier run of this task with the same input and options, if its output is there."""
    ok_path, fail_path, _ = _paths(out, task["key"])
    h = None
    for path in (ok_path, fail_path):
        if not path.is_file():
            continue
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            record = doc["meta"]["batch"] if path is ok_path else doc
        except (OSError, ValueError, KeyError, TypeError):
            return None
        h = h or input_hash(task, fingerprint)
        if record.get("hash") == h:
            return {**record["row"], "resumed": True, "time": 0.0}
    return None


def default_chunk_size(todo: int, workers: int) -> int:
    """Curves per task: about 4 tasks per worker (so a lost worker's share is small), 1 to 64."""
    return max(1, min(64, math.ceil(todo / max(1, 4 * workers))))


class ProgressLine:
    """``batch: 120/500 curves, 35.2 curves/s, 11 s left`` on stderr (a terminal: one line redrawn).

    The rate is the curves done over the time since the first curve was sent (three significant
    digits: a slow automatic fairing shows 0.104 curves/s, not 0.1); the time left assumes it
    holds.  Redrawn at most every 0.2 s on a terminal, printed at most every 2 s otherwise; the
    final call prints the last count once (it is skipped when that exact line was just printed).
    """

    def __init__(self, total: int, mode: Any, stream: Any = None, clock: Callable[[], float] = time.perf_counter,
                 unit: str = "curves") -> None:
        self.stream = stream or sys.stderr
        self.unit = unit
        tty = getattr(self.stream, "isatty", lambda: False)()
        self.enabled = mode is True or mode == "always" or (mode in ("auto", None) and tty)
        self.tty = tty
        self.clock = clock
        self.total, self.start, self.last = total, clock(), -math.inf
        self.shown: int | None = None

    def text(self, done: int, now: float) -> str:
        rate = done / (now - self.start) if now > self.start else 0.0
        left = f", {(self.total - done) / rate:.0f} s left" if 0 < done < self.total and rate > 0 else ""
        return f"batch: {done}/{self.total} {self.unit}, {rate:.3g} {self.unit}/s{left}"

    def __call__(self, done: int, final: bool = False) -> None:
        if not self.enabled or self.total == 0:  # (everything resumed: nothing to count)
            return
        now = self.clock()
        if not final and now - self.last < (0.2 if self.tty else 2.0):
            return
        if final and self.shown == done and not self.tty:
            return
        self.last, self.shown = now, done
        text = self.text(done, now)
        self.stream.write(("\r" + text + "   ") if self.tty else text + "\n")
        if final and self.tty:
            self.stream.write("\n")
        self.stream.flush()


def _client(client: Any, scheduler: str | None, workers: int | None) -> tuple[Any, Any, int]:
    """(client, cluster to close or None, number of workers); client None: serial in this process."""
    if client is not None:
        n = len(client.scheduler_info().get("workers", {})) or 1
        return client, None, n
    if workers == 0 and scheduler is None:
        return None, None, 1
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        from ..errors import MissingDependencyError

        raise MissingDependencyError("batch runs on Dask: pip install 'fairspline[batch]' (or workers=0 for one process)") from exc
    if scheduler is not None:
        c = Client(scheduler)
        return c, None, len(c.scheduler_info().get("workers", {})) or 1
    n = workers or os.cpu_count() or 1
    # silence_logs: the nanny's "still alive after 4 s, killing" at shutdown is not the user's concern
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster, n


def run(
    sources: Sequence[str | os.PathLike],
    out: str | os.PathLike,
    *,
    options: Options | None = None,
    client: Any = None,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    chars: str | None = None,
    progress: Any = "auto",
    resume: bool = True,
    report: bool = True,
    on_progress: Callable[[int, int], Any] | None = None,
    font_nodes: str = "free",
    harmonize_only: bool = False,
) -> BatchResult:
    """Fair every curve of ``sources`` into ``out``, on Dask or in this process.

    Parameters
    ----------
    sources : list of str or path-like
        Files, directories (searched recursively) and globs (:func:`.sources.expand`).
    out : str or path-like
        Output directory: ``curves/SOURCE/rK.json`` (one JSON per run K, plus the chosen
        formats beside it; SOURCE is the source file's path without its suffix, folders kept,
        followed by ``/ENTITY`` when the file holds several outlines or curves:
        :func:`.sources.expand`), ``outlines/SOURCE.svg`` (one SVG, and DXF and STEP when
        chosen, per source outline), ``thumbs/SOURCE/rK.svg``, ``report.parquet``,
        ``report.csv``, ``splits.json`` (how each source was split) and ``index.html``.
    options : Options, optional
        What is done to each curve (default: automatic fairing within 1e-3 of each outline's size).
    client : dask.distributed.Client, optional
        Run on this client's cluster.  Otherwise ``scheduler`` (an address such as
        ``tcp://10.0.0.5:8786``) or a LocalCluster of ``workers`` processes (default: one per
        core); ``workers=0`` runs serially in this process without Dask.
    chunk_size : int, optional
        Curves per Dask task (default :func:`default_chunk_size`).
    chars : str, optional
        Fonts: only the glyphs of these characters.
    progress : "auto", "always", "never", True or False
        The progress line (curves per second) on stderr; "auto": when stderr is a terminal.
    resume : bool, default True
        Skip curves whose output is there for the same input and options.
    font_nodes, harmonize_only
        The font mode's ``nodes`` and ``harmonize_only`` (:func:`fairspline.fonts.fair_glyph`).

    Font mode: when ``options.formats`` names a font format (``ufo``, ``ttf``, ``otf``), every
    font source (``.ufo``, ``.ttf``, ``.otf``, given or found in a directory) is faired glyph
    by glyph -- one Dask task per glyph -- within ``options.tolerance`` font units (default
    ``relative_tolerance`` of the em) and written to ``out/fonts/STEM.FMT`` in each font format
    (:func:`.fonts.run_family`); its rows (one per glyph) join the report, and
    ``out/fonts/report.csv`` holds the full per-glyph rows.  The other sources and formats go
    through the curve pipeline.  Font mode does not resume: its glyphs are faired every run.

    Returns
    -------
    BatchResult
    """
    from .fonts import FONT_FORMATS
    from .report import write_outlines, write_report
    from .sources import expand

    opts = (options or Options()).check()
    font_formats = tuple(f for f in opts.formats if f in FONT_FORMATS)
    font_paths: list[Path] = []
    if font_formats:
        from .fonts import font_sources

        font_paths, rest = font_sources(sources)
        sources = rest
        opts.formats = tuple(f for f in opts.formats if f not in FONT_FORMATS)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    entities, errors = expand(sources, chars) if (sources or not font_paths) else ([], [])
    items = items_from_entities(entities, angle=opts.angle, curve_angle=opts.curve_angle, ends=opts.ends)
    tasks = _tasks(items)
    rows, todo = _resumed(outdir, tasks, opts.fingerprint(), resume)
    cl, cluster, n_workers = _client(client, scheduler, workers) if (todo or font_paths) else (None, None, 1)
    size = chunk_size or default_chunk_size(len(todo), n_workers)
    chunks = [todo[i : i + size] for i in range(0, len(todo), size)]
    bar = ProgressLine(len(todo), progress)
    tally = _Tally(rows, len(todo), bar, on_progress)
    options_doc = {**asdict(opts), "formats": list(opts.formats)}
    t0 = time.perf_counter()
    try:
        if cl is None:
            for chunk in chunks:
                tally.add(process_chunk(chunk, options_doc, str(outdir)))
        else:
            _on_dask(cl, n_workers, chunks, options_doc, str(outdir), tally.add)
        if font_paths:
            font_rows, font_full, font_errors = _fonts(font_paths, outdir, font_formats, opts, chars, font_nodes,
                                                       harmonize_only, cl, progress)  # fmt: skip
        elapsed = time.perf_counter() - t0
        bar(tally.done, final=True)  # (before the cluster is closed: its shutdown is not the batch's rate)
    finally:
        _close(cl, cluster, client)
    ordered = [rows[t["key"]] for t in tasks]
    source_errors = [{"source": e.source, "error": e.error} for e in errors]
    done = tally.done
    if font_paths:
        ordered += font_rows
        source_errors += font_errors
        done += len(font_rows)
        _font_report(outdir, font_full)
    result = BatchResult(ordered, source_errors, outdir, elapsed, done, len(tasks) - len(todo), len(chunks), size,
                         n_workers, splits=split_summary(items, opts.angle))
    if report:
        redone = {r["outline"] for r in ordered if not r["resumed"]}
        write_outlines(outdir, items, redone, opts.formats)
        write_report(outdir, ordered, source_errors, result.splits)
    return result


def _fonts(paths: list[Path], out: Path, formats: tuple[str, ...], opts: Options, chars: str | None, nodes: str,
           harmonize_only: bool, cl: Any, progress: Any) -> tuple[list[dict], list[dict], list[dict]]:
    """The font mode (:func:`.fonts.run_family`) with the batch's progress line."""
    from .fonts import run_family

    bar = ProgressLine(0, progress, unit="glyphs")

    def tick(done: int, total: int, name: str) -> None:
        bar.total = total
        bar(done, final=done == total)

    return run_family(paths, out, formats, tolerance=opts.tolerance, relative_tolerance=opts.relative_tolerance,
                      chars=chars, nodes=nodes, harmonize_only=harmonize_only, client=cl, thumbnails=opts.thumbnails,
                      progress=tick)  # fmt: skip


def _font_report(out: Path, rows: list[dict]) -> None:
    """``out/fonts/report.csv``: the font mode's full per-glyph rows."""
    import csv
    import io as _io

    from ..io import atomic_write
    from .fonts import FONT_ROW_FIELDS

    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FONT_ROW_FIELDS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: "" if r.get(k) is None else r.get(k) for k in FONT_ROW_FIELDS})
    (out / "fonts").mkdir(parents=True, exist_ok=True)
    atomic_write(out / "fonts" / "report.csv", buf.getvalue(), force=True)


def _tasks(items: list[Item]) -> list[dict]:
    """The task of each run, with the size of its outline (the scale of the default tolerance)."""
    sizes = _outline_sizes(items)
    tasks = []
    for it in items:
        t = it.to_task()
        t["size"] = sizes[it.outline]
        tasks.append(t)
    return tasks


def _resumed(out: Path, tasks: list[dict], fingerprint: dict, resume: bool) -> tuple[dict[str, dict], list[dict]]:
    """(key -> row of the tasks done before with the same input and options, the tasks to do)."""
    rows: dict[str, dict] = {}
    todo = []
    for t in tasks:
        prev = previous_row(out, t, fingerprint) if resume else None
        if prev is not None:
            rows[t["key"]] = prev
        else:
            todo.append(t)
    return rows, todo


class _Tally:
    """Collects the rows of finished chunks and reports the count (progress line, callback)."""

    def __init__(self, rows: dict[str, dict], total: int, bar: ProgressLine,
                 on_progress: Callable[[int, int], Any] | None) -> None:
        self.rows, self.total, self.bar, self.on_progress = rows, total, bar, on_progress
        self.done = 0

    def add(self, chunk_rows: list[dict]) -> None:
        for r in chunk_rows:
            self.rows[r["key"]] = r
            self.done += 1
        self.bar(self.done)
        if self.on_progress:
            self.on_progress(self.done, self.total)


def _on_dask(cl: Any, n_workers: int, chunks: list[list[dict]], options_doc: dict, out: str,
             add: Callable[[list[dict]], None]) -> None:
    """Run the chunks on the cluster, handing each chunk's rows to ``add`` as it completes."""
    from dask.distributed import as_completed

    # at most IN_FLIGHT_PER_WORKER chunks per worker are submitted at a time, so the
    # client and scheduler hold a bounded share of a large batch's points
    pending = iter(chunks)
    limit = IN_FLIGHT_PER_WORKER * max(1, n_workers)
    first = [cl.submit(process_chunk, c, options_doc, out, pure=False) for c in itertools.islice(pending, limit)]
    flow = as_completed(first)
    for fut in flow:
        nxt = next(pending, None)
        if nxt is not None:
            flow.add(cl.submit(process_chunk, nxt, options_doc, out, pure=False))
        add(fut.result())
        fut.release()


def _close(cl: Any, cluster: Any, given: Any) -> None:
    """Close the cluster started for this run, or the client made for it (never a ``given`` client)."""
    if cluster is not None:
        if cl is not None:
            cl.close()
        cluster.close()
    elif cl is not None and given is None:
        cl.close()


def _outline_sizes(items: list[Item]) -> dict[str, float]:
    """Bounding-box diagonal of each outline (over its runs' points, or control points), the scale
    of the default tolerance: the runs of one split curve share their curve's size."""
    lo: dict[str, np.ndarray] = {}
    hi: dict[str, np.ndarray] = {}
    for it in items:
        pts = it.points if it.points is not None else np.asarray(it.curve["control_points"], dtype=float) if it.curve else None
        if pts is None or len(pts) == 0:
            continue
        a, b = pts.min(axis=0), pts.max(axis=0)
        lo[it.outline] = np.minimum(lo[it.outline], a) if it.outline in lo else a
        hi[it.outline] = np.maximum(hi[it.outline], b) if it.outline in hi else b
    out = {o: float(np.linalg.norm(hi[o] - lo[o])) for o in lo}
    return {it.outline: out.get(it.outline, 0.0) for it in items}

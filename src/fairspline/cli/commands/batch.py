"""``fairspline batch``: fair every curve of files, directories, fonts, GeoJSON and SVG, on Dask."""

from __future__ import annotations

import argparse
import sys

from .._parser import EXIT_ERROR, EXIT_OK, int_option, positive
from .._registry import Command, register
from .._shared import add_target_options, target_recipe

__all__ = ["Batch", "recipe_from_args"]

#: Sources whose split is told in the summary (the rest: DIR/splits.json).
SPLIT_LINES = 20


def recipe_from_args(args: argparse.Namespace) -> dict | None:
    """The target recipe (``{"kind": ..., options}``) the target options describe; None: automatic."""
    recipe = target_recipe(args, command="batch")
    if recipe is None:
        return None
    kind, options = recipe
    return {"kind": kind, **{name: value for name, value in options.items() if value is not None}}


def _formats(text: str) -> tuple[str, ...]:
    from ...batch.fonts import FONT_FORMATS
    from ...batch.pipeline import FORMATS

    fmts = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    aliases = {"stp": "step", "igs": "iges", "rhino": "3dm"}
    fmts = tuple(aliases.get(f, f) for f in fmts)
    bad = [f for f in fmts if f not in FORMATS + FONT_FORMATS]
    if bad:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of {', '.join(FORMATS + FONT_FORMATS)}; got {text!r}")
    return fmts


@register
class Batch(Command):
    NAME = "batch"
    HELP = "fair every curve of files, directories, fonts (TTF/OTF), GeoJSON and SVG, on this machine or a Dask cluster"
    EXAMPLES = """examples:
  fairspline batch airfoils/ --out faired --tolerance 0.001
  fairspline batch 'contours/*.geojson' --out faired --to dxf,svg --workers 2
  fairspline batch DejaVuSans.ttf --chars ABCabc --out glyphs --to svg
  fairspline batch sections.step --out faired --scheduler tcp://10.0.0.5:8786
  fairspline batch Regular.ufo Bold.ttf --out family --to ufo,ttf --tolerance 2   # font mode

Each outline is split at its corners into smooth runs: a font's or an SVG path's at its
outline's corners, a point file's (and GeoJSON's, a DXF polyline's) at the corners its points
show -- a turn of 45 degrees or more that is 4 times its neighbours' turns, or a point given
twice -- not wherever two chords meet at an angle (--angle DEG: at every turn above DEG, for
every polyline).  The summary says how each source was split, and warns when most of a
source's runs are straight segments between corners.  Each run is interpolated
(points) or taken as it is (curves), faired -- automatically within --tolerance (default 1e-3
of the outline's size), or toward a target given by the target options, built per curve -- and
written to DIR/curves/SOURCE/rK.json (SOURCE: the file's path without suffix, folders kept,
then /ENTITY when it holds several outlines or curves; the --to formats beside it).  Runs meeting at a corner keep their
end tangents (G1), so the corner's angle stays.  A curve (STEP, IGES, 3dm, DXF SPLINE, JSON)
is split at its breaks (knots of multiplicity degree - 1 or more) and each run faired with ends
that keep its joins (G2, G1, a corner's angle).  Each outline is reassembled in DIR/outlines/SOURCE
(SVG, DXF with --to dxf, STEP with --to step; a split curve also as one JSON curve).
DIR/report.parquet and DIR/report.csv hold one row per curve; DIR/index.html is a gallery
with before/after curvature combs, sortable by deviation and improvement.  A second run over
the same DIR skips every curve whose output is there for the same input and options; a curve
that fails is recorded with its error and the batch goes on.  The exit status is 1 when a
source or a curve failed.

Font mode (--to naming ufo, ttf or otf): every font source (.ufo, .ttf, .otf) is faired as
'fairspline font' does, one Dask task per glyph, within --tolerance font units (default
--relative-tolerance of the em), with --nodes and --harmonize-only, and written to
DIR/fonts/STEM.ufo|.ttf|.otf (a UFO as any of them; a TTF as ttf or ufo; an OTF as otf or
ufo).  Each glyph is one row of the report (DIR/fonts/report.csv has the full per-glyph
columns); fonts are faired anew on every run (no resume)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("sources", metavar="SOURCES", nargs="+", help="files, directories (searched recursively) or globs")
        p.add_argument("--out", required=True, metavar="DIR", help="output directory (created; resumed when it holds an earlier run)")
        p.add_argument("--tolerance", type=positive, default=None, metavar="D",
                       help="largest distance a faired curve may have from its input, in curve units "
                            "(default: --relative-tolerance of each outline's size)")
        p.add_argument("--relative-tolerance", type=positive, default=1e-3, metavar="R",
                       help="the tolerance as a fraction of the outline's bounding-box diagonal when --tolerance is not given (default 0.001)")
        p.add_argument("--to", type=_formats, default=(), metavar="FORMATS", help="export formats of each run: step,iges,dxf,3dm,svg,json")
        where = p.add_mutually_exclusive_group()
        where.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None, help="a running Dask scheduler")
        where.add_argument("--workers", type=int_option(0), default=None, metavar="N",
                           help="worker processes of the local cluster (default: one per core; 0: serial, without Dask)")
        p.add_argument("--chunk-size", type=int_option(1), default=None, metavar="K", help="curves per Dask task (default: about 4 tasks per worker, at most 64)")
        p.add_argument("--chars", default=None, metavar="TEXT", help="fonts: only the glyphs of these characters")
        p.add_argument("--angle", type=positive, default=None, metavar="DEG",
                       help="corner angle: every polyline is split where it turns by more (default: a font's or SVG path's "
                            "corners, and the corners the data shows in point files)")
        p.add_argument("--ends", default="G0", metavar="G0|G1|G2|fixed-control-points", help="ends of whole open curves (runs between corners use G1)")
        p.add_argument("--parametrization", choices=("auto", "chord", "uniform", "centripetal"), default="auto",
                       help="knot spacing of the interpolation of points (default auto: chord length for point files, "
                            "as interpolate; centripetal for the samples of font outlines and SVG paths, where chord "
                            "spacing loops at serifs)")
        p.add_argument("--max-iterations", type=int_option(0), default=None, metavar="N", help="iteration limit with a target (default 100)")
        p.add_argument("--target-rtol", type=positive, default=None, metavar="R", help="rms relative radius error at which a target counts as met")
        add_target_options(p, required=False)
        p.add_argument("--nodes", choices=("free", "fixed"), default="free", help="font mode: nodes placed anew (free) or every on-curve node kept (fixed)")
        p.add_argument("--harmonize-only", action="store_true", help="font mode: no fairing, only make smooth nodes G2 within the tolerance")
        p.add_argument("--no-resume", action="store_true", help="redo every curve, even those whose output is there")
        p.add_argument("--no-thumbnails", action="store_true", help="no gallery thumbnails")
        p.add_argument("--progress", choices=("auto", "always", "never"), default="auto", help="progress line (curves per second) on stderr; auto: on a terminal")
        p.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        from ... import batch

        opts = batch.Options(
            tolerance=args.tolerance, relative_tolerance=args.relative_tolerance, target=recipe_from_args(args), ends=args.ends,
            parametrization=args.parametrization, formats=args.to, angle=args.angle, max_iterations=args.max_iterations,
            samples=args.samples, target_rtol=args.target_rtol, thumbnails=not args.no_thumbnails,
        )  # fmt: skip
        res = batch.run(args.sources, args.out, options=opts, scheduler=args.scheduler, workers=args.workers,
                        chunk_size=args.chunk_size, chars=args.chars, progress=args.progress, resume=not args.no_resume,
                        font_nodes=args.nodes, harmonize_only=args.harmonize_only)  # fmt: skip
        if not args.quiet:
            counts: dict[str, int] = {}
            for r in res.rows:
                counts[r["status"]] = counts.get(r["status"], 0) + 1
            statuses = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
            rate = f", {res.rate:.3g} curves/s" if res.done else ""
            print(f"batch: {len(res.rows)} curves ({statuses}); {res.done} done in {res.elapsed:.1f} s on {res.workers} worker(s)"
                  f"{rate}, {res.resumed} resumed; report in {res.out / 'index.html'}", file=sys.stderr)  # fmt: skip
            for sp in res.splits[:SPLIT_LINES]:
                print(f"batch: {sp['source']}: {sp['text']}", file=sys.stderr)
            if len(res.splits) > SPLIT_LINES:
                print(f"batch: ... and {len(res.splits) - SPLIT_LINES} more sources (see splits.json)", file=sys.stderr)
            for sp in res.split_warnings:
                print(f"batch: WARNING: {sp['source']}: {sp['warning']}", file=sys.stderr)
            for e in res.source_errors:
                print(f"batch: source not read: {e['source']}: {e['error']}", file=sys.stderr)
            for r in res.failed[:20]:
                print(f"batch: failed: {r['key']}: {r['error']}", file=sys.stderr)
            if len(res.failed) > 20:
                print(f"batch: ... and {len(res.failed) - 20} more failed (see report.csv)", file=sys.stderr)
        return EXIT_ERROR if res.source_errors or res.failed else EXIT_OK

"""``fairspline font``: fair the glyphs of a UFO, TTF or OTF font within a tolerance and write it back."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import shutil
import sys
from pathlib import Path
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_ERROR, EXIT_OK, float_option, positive
from .._registry import Command, register
from .._shared import info, is_terminal

__all__ = ["Font", "font_progress"]

#: Corner angle limits of --angle (degrees), as :func:`fairspline.fonts.fair_glyph` takes it.
_ANGLE = float_option("a number of degrees in (0, 90)", lambda v: 0 < v < 90)


def _names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of glyph names; got {text!r}")
    return names


class font_progress:  # noqa: N801 - a callable, named as the function it stands for
    """``font: glyph 3/40 S`` on stderr: redrawn on a terminal (auto, always), one line per glyph
    elsewhere (always only)."""

    def __init__(self, mode: str, label: str = "font", stream: Any = None) -> None:
        self.stream = stream or sys.stderr
        self.tty = is_terminal(self.stream)
        self.enabled = mode == "always" or (mode == "auto" and self.tty)
        self.label = label
        self.shown = False

    def __call__(self, done: int, total: int, name: str) -> None:
        if not self.enabled:
            return
        text = f"{self.label}: glyph {done}/{total} {name}"
        self.stream.write(("\r" + text + "\x1b[K") if self.tty else text + "\n")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()


@register
class Font(Command):
    NAME = "font"
    HELP = "fair the glyph outlines of a UFO, TTF or OTF font within a tolerance in font units and write the font back"
    EXAMPLES = """examples:
  fairspline font DejaVuSans.ttf -o faired.ttf --tolerance 2
  fairspline font MyFont.ufo -o faired.ufo --tolerance 1 --glyphs S,a,six --nodes fixed --report report.csv
  fairspline font DejaVuSans.ttf -o faired.ufo --tolerance 2 --chars "Sa6" --gallery gallery
  fairspline font Light.ufo Bold.ufo -o faired/ --tolerance 1        # masters: one output per master

Each contour is split at its corner nodes (kept in place with their angle) and its lines; each
smooth run is faired within --tolerance font units and written back as few cubic Béziers with
G2 joins (a TTF gets quadratics through cu2qu: G1 joins, as the summary's G2 count shows).
--nodes fixed keeps every on-curve node and moves only the handles; --harmonize-only does no
fairing, it only makes smooth nodes G2 (moving them along their handles by at most the
tolerance).  The written file is read back and every faired glyph measured against the input
(two-sided distance between the outlines, nodes, curvature extrema, G2 joins); a glyph found
farther than the tolerance is put back as it was and counted as failed.  Anchors, components, advance widths,
kerning and every other table or field pass through untouched.  Input and output kinds: a UFO
writes .ufo, .ttf or .otf; a TTF .ttf or .ufo; an OTF .otf or .ufo.  Several input fonts (or
--masters) are masters of one design: every glyph is faired with its nodes fixed so that the
masters still interpolate, and -o is a folder receiving one font per master.  The exit status
is 1 when a glyph failed (it is kept unchanged in the output)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("inputs", metavar="IN", nargs="*", help="the font: .ufo folder, .ttf or .otf (several: masters)")
        p.add_argument("--masters", metavar="MASTER", nargs="+", default=None,
                       help="masters of one design (.ufo, .ttf, .otf), faired compatibly; -o is then a folder")
        p.add_argument("-o", "--output", required=True, metavar="OUT", help="output font (.ufo, .ttf, .otf), or folder for masters")
        p.add_argument("--tolerance", type=positive, required=True, metavar="U",
                       help="largest distance a faired outline may have from the input, in font units")
        p.add_argument("--glyphs", type=_names, default=None, metavar="A,B,...", help="only these glyphs (by glyph name)")
        p.add_argument("--chars", default=None, metavar="TEXT", help="only the glyphs of these characters, e.g. \"Sa6\"")
        p.add_argument("--nodes", choices=("free", "fixed"), default="free",
                       help="free: nodes placed anew (fewest segments, nodes at extremes); fixed: every on-curve node kept, handles moved")
        p.add_argument("--harmonize-only", action="store_true", help="no fairing: only make smooth nodes G2, within the tolerance")
        p.add_argument("--angle", type=_ANGLE, default=None, metavar="DEG",
                       help="corner angle: a node whose tangents differ by more is a corner (default 5, fairspline.fonts' own)")
        p.add_argument("--report", default=None, metavar="REPORT.csv|.json", help="per-glyph report (CSV or JSON)")
        p.add_argument("--gallery", default=None, metavar="DIR", help="HTML gallery of before/after pictures with curvature combs")
        p.add_argument("--json", action="store_true", help="the summary and the per-glyph rows as JSON on stdout")
        p.add_argument("--progress", choices=("auto", "always", "never"), default="auto",
                       help="glyph i/n on stderr: auto = on a terminal (default)")
        p.add_argument("--force", action="store_true", help="replace existing outputs (font, report, gallery)")
        p.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        from ...batch import fonts as bf

        sources = list(args.inputs) + list(args.masters or [])
        if not sources:
            raise InvalidInputError("IN must be given (a .ufo, .ttf or .otf font); got none")
        if args.masters is not None and len(sources) < 2:
            raise InvalidInputError(f"--masters must name at least two fonts; got {len(sources)}")
        for s in sources:
            bf.kind_of(s)
            if not Path(s).exists():
                raise InvalidInputError(f"IN must be an existing font; got {s!r}")
        _check_side_outputs(args)
        if len(sources) > 1:
            return _masters(args, sources)
        out_kind = bf.check_font_output(sources[0], args.output, args.force)
        font = bf.open_font(sources[0], out_kind)
        names = bf.select_glyphs(font, args.glyphs, args.chars)
        bar = font_progress(args.progress)
        try:
            rows, before = bf.run_font(font, names, args.tolerance, nodes=args.nodes, harmonize_only=args.harmonize_only,
                                       angle=args.angle, label=Path(sources[0]).name, progress=bar)  # fmt: skip
        finally:
            bar.close()
        written: dict[str, Any] = {}
        with _Outputs() as outs:
            outs.add(Path(args.output), lambda: bf.write_verified(font, args.output, rows, force=args.force,
                                                                  written_glyphs=written))  # fmt: skip
            pairs = [(before[r["glyph"]], written[r["glyph"]], r) for r in rows if r["glyph"] in written]
            _write_side_outputs(args, outs, rows, pairs)
        return _finish(args, rows, [args.output])


def _check_side_outputs(args: argparse.Namespace) -> None:
    if args.report is not None:
        if Path(args.report).suffix.lower() not in (".csv", ".json"):
            raise InvalidInputError(f"--report must end in .csv or .json; got {Path(args.report).name!r}")
        if Path(args.report).exists() and not args.force:
            raise InvalidInputError(f"--report must not exist already (overwrite with --force); got {args.report!r}")
    if args.gallery is not None and Path(args.gallery).exists() and not args.force:
        raise InvalidInputError(f"--gallery must not exist already (overwrite with --force); got {args.gallery!r}")
    for option, value in (("--report", args.report), ("--gallery", args.gallery)):
        if value is not None and not Path(value).absolute().parent.is_dir():
            raise InvalidInputError(f"{option} must be in an existing directory; got {value!r}")


class _Outputs:
    """The outputs of one run, written in turn; when one fails, those already written are removed
    (so a failed run leaves no output of its own)."""

    def __init__(self) -> None:
        self.written: list[Path] = []

    def __enter__(self) -> "_Outputs":
        return self

    def add(self, path: Path, write: Any) -> None:
        write()
        self.written.append(path)

    def __exit__(self, kind: Any, exc: Any, tb: Any) -> None:
        if exc is not None:
            for p in self.written:
                shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)


def _write_side_outputs(args: argparse.Namespace, outs: _Outputs, rows: list[dict], pairs: list) -> None:
    from ...batch import fonts as bf

    if args.report is not None:
        outs.add(Path(args.report), lambda: _write_report(args.report, rows, bf.summarize(rows), args.force))
    if args.gallery is not None:
        from ...batch.font_gallery import write_gallery

        pairs = [(b, a, r) for b, a, r in pairs if r["status"] != "failed"]  # (a glyph put back after writing)

        outs.add(Path(args.gallery), lambda: write_gallery(args.gallery, pairs, force=args.force,
                                                           title=f"fairspline font: {', '.join(args.inputs or args.masters)}"))


def _clean(v: Any) -> Any:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _write_report(path: str, rows: list[dict], summary: dict, force: bool) -> None:
    from ...batch.fonts import FONT_ROW_FIELDS
    from ...io import atomic_write

    if Path(path).suffix.lower() == ".json":
        doc = {"summary": {k: _clean(v) for k, v in summary.items()}, "glyphs": [{k: _clean(r.get(k)) for k in FONT_ROW_FIELDS} for r in rows]}
        atomic_write(path, json.dumps(doc, indent=1, allow_nan=False) + "\n", force=force)
        return
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FONT_ROW_FIELDS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in FONT_ROW_FIELDS})
    atomic_write(path, buf.getvalue(), force=force)


def _finish(args: argparse.Namespace, rows: list[dict], written: list[str]) -> int:
    from ...batch import fonts as bf

    s = bf.summarize(rows)
    if args.json:
        doc = {"summary": {k: _clean(v) for k, v in s.items()}, "outputs": written,
               "glyphs": [{k: _clean(r.get(k)) for k in bf.FONT_ROW_FIELDS} for r in rows]}
        sys.stdout.write(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    info(args, f"font: {bf.summary_text(s)}; {s['time']:.1f} s; wrote {', '.join(written)}")
    if not args.quiet:
        for r in [r for r in rows if r["status"] == "failed"][:20]:
            print(f"font: failed: {r['font']} {r['glyph']}: {r['error']}", file=sys.stderr)
    return EXIT_ERROR if s["failed"] else EXIT_OK


# ------------------------------------------------------------------------------------ masters
def _masters(args: argparse.Namespace, sources: list[str]) -> int:
    from ...batch import fonts as bf

    outdir = Path(args.output)
    if outdir.exists() and not outdir.is_dir():
        raise InvalidInputError(f"--output must be a folder for masters; got the file {str(outdir)!r}")
    if not outdir.parent.exists():
        raise InvalidInputError(f"--output must be in an existing directory; got {str(outdir)!r}")
    if args.nodes == "free":
        args.nodes = "fixed"  # masters keep their nodes so that they interpolate
    targets = [outdir / Path(s).name for s in sources]
    if len({t.name for t in targets}) != len(targets):
        raise InvalidInputError("--masters must have distinct file names (one output each in the folder); got duplicates")
    for t in targets:
        if t.exists() and not args.force:
            raise InvalidInputError(f"output must not exist already (overwrite with --force); got {str(t)!r}")
    fonts = [bf.open_font(s) for s in sources]
    names = bf.select_glyphs(fonts[0], args.glyphs, args.chars)
    for s, f in zip(sources[1:], fonts[1:]):
        missing = [n for n in names if n not in f]
        if missing:
            raise InvalidInputError(f"--masters must all have the glyphs faired; got {s!r} without {missing[0]!r}")
    rows, befores = bf.fair_masters_rows(fonts, names, args.tolerance, harmonize_only=args.harmonize_only,
                                         angle=args.angle, labels=[Path(s).name for s in sources],
                                         progress=font_progress(args.progress))  # fmt: skip
    created = not outdir.exists()
    outdir.mkdir(exist_ok=True)
    flat = [r for rs in rows for r in rs]
    written: list[dict[str, Any]] = [{} for _ in fonts]
    try:
        with _Outputs() as outs:
            for f, t, rs, w in zip(fonts, targets, rows, written):
                outs.add(t, lambda f=f, t=t, rs=rs, w=w: bf.write_verified(f, t, rs, force=args.force, written_glyphs=w))
            put_back = {r["glyph"] for rs in rows for r in rs if r["status"] == "failed"}
            again = [(f, t) for f, t in zip(fonts, targets) if put_back & set(f.changed)]
            for f, t in again:  # a glyph put back in one master is put back in all: they still interpolate
                for n in put_back:
                    f.changed.pop(n, None)
                bf.write_font(f, t, force=True)
            for rs in rows:
                for r in rs:
                    if r["glyph"] in put_back and r["status"] != "failed":
                        r.update(status="failed", error="put back as read: it failed in another master")
            pairs = [(b[r["glyph"]], w[r["glyph"]], r) for b, w, rs in zip(befores, written, rows) for r in rs
                     if r["glyph"] in b and r["glyph"] in w and r["status"] != "failed"]  # fmt: skip
            _write_side_outputs(args, outs, flat, pairs)
    except BaseException:
        if created:
            shutil.rmtree(outdir, ignore_errors=True)
        raise
    return _finish(args, flat, [str(t) for t in targets])

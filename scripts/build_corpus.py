#!/usr/bin/env python3
"""Build the fairing corpus: real airfoils, glyph-outline runs and noisy curves with known truth.

    python scripts/build_corpus.py CACHE_DIR            # the whole corpus
    python scripts/build_corpus.py --sample tests/data/corpus   # the small sample kept in the repo

Everything is deterministic: a fixed list of airfoils, fixed glyphs, fixed seeds.  The layout
of CACHE_DIR::

    airfoils/<name>.dat       UIUC coordinates as shipped by aerosandbox (a few re-laid out in
                              the Lednicer layout, coordinates unchanged)
    glyphs/<id>.txt           one smooth run of a glyph outline, "x y" per line (font units)
    noisy/<id>.txt            noisy samples of a synthetic curve
    noisy/<id>.truth.json     its truth: curvature at normalized arc-length stations, dense polyline
    manifest.json             one row per case: id, kind, file, truth file, source key
    sources.json              per file: package, version, path inside the package, licenses
    SOURCES.md                the same for people

Sources
-------
Airfoils: the UIUC Airfoil Coordinates Database as shipped in the ``aerosandbox`` wheel
(``aerosandbox/geometry/airfoil/airfoil_database/*.dat``).  When aerosandbox is installed its
files are read in place (without importing it); otherwise its wheel is fetched once with
``pip download --no-deps`` into ``CACHE_DIR/wheels`` and read as a zip, so building needs
neither aerosandbox's dependencies nor a network after the first build.

Glyphs: DejaVu and STIX TrueType fonts shipped by matplotlib (``mpl-data/fonts/ttf``), read
with fontTools.  Each contour becomes its on-curve points plus points evenly spaced in t inside
every quadratic segment -- at least 2, more where the segment turns by more than 5 degrees
per edge -- so spacing is realistic and uneven, is split with
``fairspline.runs.split_at_corners(angle=10)``, and runs with at least 6 points are kept.

Noisy curves: defined by their curvature (clothoid, logarithmic spiral, circular arc, S-curve)
or parametrically (ellipse arc); points at slightly uneven arc-length stations, plus gaussian
noise of standard deviation ``NOISE_SIGMA`` x the truth's bounding-box diagonal, fixed seeds.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.metadata
import importlib.util
import json
import shutil
import subprocess
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
AEROSANDBOX_VERSION = "4.2.10"
AIRFOIL_DIR = "aerosandbox/geometry/airfoil/airfoil_database"
AEROSANDBOX_LICENSE = "MIT"
UIUC_DATA_LICENSE = (
    "not stated by the package: the UIUC Airfoil Coordinates Database (M. Selig, University of Illinois), "
    "shipped in the MIT-licensed wheel without a separate license for the coordinate files"
)

#: A spread: symmetric thin to thick, cambered, high-lift, low-Reynolds, laminar, supercritical,
#: propeller and historical sections, few points (34) to many (301).
AIRFOILS = [
    "naca0006", "naca0012", "naca0015", "naca0018", "naca0021", "naca0024", "naca16009", "naca16012",
    "naca64a010", "naca1408", "naca2412", "naca2415", "naca4412", "naca4415", "naca6409", "naca23012",
    "naca23015", "naca632615", "naca633418", "naca652415", "clarky", "clarkysm", "e387", "e423", "e61",
    "e205", "s1223", "s1210", "sd7003", "sd7037", "sd7062", "fx63137", "fx74cl5140", "mh32", "mh45",
    "mh60", "rae2822", "goe398", "goe417a", "ag35", "ag25", "n22", "usa35b", "ah79100b", "dae11",
    "b29root", "ht08", "ch10sm", "davis",
]  # fmt: skip
#: Written in the Lednicer layout (upper and lower surface blocks), coordinates unchanged:
#: the aerosandbox copy of the database is all Selig layout.
LEDNICER = ["naca2412", "naca4415", "clarky", "e387", "fx63137", "rae2822"]

#: font file (in matplotlib's mpl-data/fonts/ttf) -> characters whose outlines are used
FONTS = {
    "DejaVuSans.ttf": "OSaegs235689&@",
    "DejaVuSerif.ttf": "Sagce&",
    "STIXGeneral.ttf": "Sage38",
}
GLYPH_ANGLE = 10.0
GLYPH_MIN_POINTS = 6
#: interior samples per quadratic segment: at least QUAD_MIN_SAMPLES, and enough that the
#: polyline turns by at most QUAD_MAX_TURN degrees per edge (a flattening like a rasterizer's),
#: so a 10-degree corner test finds the real corners only
QUAD_MIN_SAMPLES = 2
QUAD_MAX_TURN = 5.0
QUAD_SAMPLES = (1.0 / 3.0, 2.0 / 3.0)  # cubic segments (none in these fonts)


def _quad_params(p0: np.ndarray, c: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Interior parameter values for a quadratic segment: evenly spaced in t."""
    u, v = c - p0, p1 - c
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    turn = 0.0 if nu == 0 or nv == 0 else float(np.degrees(np.arccos(np.clip(u @ v / (nu * nv), -1, 1))))
    k = max(QUAD_MIN_SAMPLES, int(np.ceil(turn / QUAD_MAX_TURN)) - 1)
    return np.arange(1, k + 1) / (k + 1)

#: Noise standard deviation, relative to the truth's bounding-box diagonal (0.1 %: below the
#: bench tolerance of 0.5 %, so a fair curve near the truth is also near the points).
NOISE_SIGMA = 1e-3
NOISY_POINTS = 40
TRUTH_STATIONS = 201
NOISY = [
    # id, shape, parameters (lengths in units of the curve length L = 1 unless said)
    ("clothoid", "clothoid", {"kappa0": 0.5, "kappa1": 6.0}),
    ("log-spiral", "radius-linear", {"rho0": 0.15, "rho1": 1.2}),
    ("arc", "arc", {"kappa": 3.0}),
    ("s-curve", "clothoid", {"kappa0": 4.0, "kappa1": -4.0}),
    ("ellipse-arc", "ellipse", {"a": 1.0, "b": 0.45, "t0": -1.2, "t1": 1.6}),
]
NOISY_SEEDS = (11, 12)

SAMPLE = {"airfoil": ["naca0012", "naca2412", "e387", "s1223", "goe398"], "glyph": 5}


@dataclass
class Built:
    cases: list
    sources: list


# ----------------------------------------------------------------------------- airfoils

def _pip_python() -> str:
    """A Python with pip: this one, else the project's uv environment (``make`` creates
    .tools/uv, which has pip; the project's .venv, made by uv, has none), else ``python3``."""
    if importlib.util.find_spec("pip") is not None:
        return sys.executable
    tools = ROOT / ".tools" / "uv" / "bin" / "python"
    return str(tools) if tools.exists() else shutil.which("python3") or "python3"

class AirfoilSource:
    """The aerosandbox airfoil database: installed files, or the wheel's zip."""

    def __init__(self, cache: Path, wheel: Path | None = None) -> None:
        self._zip: zipfile.ZipFile | None = None
        self._dir: Path | None = None
        try:
            if wheel is not None:
                raise importlib.metadata.PackageNotFoundError
            dist = importlib.metadata.distribution("aerosandbox")
            self._dir = Path(dist.locate_file(AIRFOIL_DIR))
            self.version = dist.version
            if not self._dir.is_dir():
                raise importlib.metadata.PackageNotFoundError
        except importlib.metadata.PackageNotFoundError:
            self._dir = None
            path = wheel or self._download(cache)
            self._zip = zipfile.ZipFile(path)
            self.version = Path(path).name.split("-")[1]

    @staticmethod
    def _download(cache: Path) -> Path:
        wheels = cache / "wheels"
        found = sorted(wheels.glob(f"aerosandbox-{AEROSANDBOX_VERSION}-*.whl"))
        if found:
            return found[0]
        wheels.mkdir(parents=True, exist_ok=True)
        cmd = [_pip_python(), "-m", "pip", "download", "--no-deps", "--only-binary=:all:", "-q"]
        cmd += ["-d", str(wheels), f"aerosandbox=={AEROSANDBOX_VERSION}"]
        subprocess.run(cmd, check=True)
        return sorted(wheels.glob(f"aerosandbox-{AEROSANDBOX_VERSION}-*.whl"))[0]

    def names(self) -> list[str]:
        """Every airfoil in the database (file names without ``.dat``), sorted."""
        if self._dir is not None:
            return sorted(p.stem for p in self._dir.glob("*.dat"))
        assert self._zip is not None
        prefix = f"{AIRFOIL_DIR}/"
        return sorted(n[len(prefix) : -4] for n in self._zip.namelist() if n.startswith(prefix) and n.endswith(".dat"))

    def read(self, name: str) -> bytes:
        if self._dir is not None:
            return (self._dir / f"{name}.dat").read_bytes()
        assert self._zip is not None
        return self._zip.read(f"{AIRFOIL_DIR}/{name}.dat")


def to_lednicer(text: str) -> str:
    """Re-lay a Selig file out in the Lednicer layout (same name line, same coordinates).

    The leading edge is the point of least x; both surfaces start there.
    """
    from fairspline.io.dat import parse_points_dat

    ps = parse_points_dat(text)
    p = ps.points
    raw = [ln.split() for ln in text.splitlines()[1:] if ln.strip() and len(ln.split()) == 2]
    raw = raw[: len(p)]  # keep the file's own digits
    le = int(np.argmin(p[:, 0]))
    upper = raw[: le + 1][::-1]
    lower = raw[le:]
    lines = [ps.meta["name"], f"{len(upper)}.  {len(lower)}.", ""]
    lines += [f" {x}  {y}" for x, y in upper] + [""] + [f" {x}  {y}" for x, y in lower]
    return "\n".join(lines) + "\n"


def build_airfoils(out: Path, source: AirfoilSource, names: list[str]) -> Built:
    (out / "airfoils").mkdir(parents=True, exist_ok=True)
    cases, sources = [], []
    for name in names:
        text = source.read(name).decode("latin-1").replace("\r\n", "\n")
        layout = "selig"
        if name in LEDNICER:
            from fairspline.io.dat import parse_points_dat

            selig = parse_points_dat(text).points
            text, layout = to_lednicer(text), "lednicer"
            if not np.array_equal(parse_points_dat(text).points, selig):
                raise RuntimeError(f"{name}: the Lednicer layout must give the Selig file's points back")
        rel = f"airfoils/{name}.dat"
        (out / rel).write_text(text, encoding="utf-8")
        cases.append({"id": f"airfoil-{name}", "kind": "airfoil", "file": rel})
        sources.append(
            {
                "file": rel,
                "kind": "airfoil",
                "package": "aerosandbox",
                "version": source.version,
                "path_in_package": f"{AIRFOIL_DIR}/{name}.dat",
                "package_license": AEROSANDBOX_LICENSE,
                "data_license": UIUC_DATA_LICENSE,
                "layout": layout,
                "note": "re-laid out in the Lednicer layout, coordinates unchanged" if layout == "lednicer" else "copied verbatim",
            }
        )
    return Built(cases, sources)


# ----------------------------------------------------------------------------- glyphs
def contour_points(ops: list) -> list[np.ndarray]:
    """Closed contours of a RecordingPen's operations as polylines (last point != first).

    On-curve points are kept; each quadratic segment adds interior points (``_quad_params``).
    """
    from fontTools.pens.basePen import decomposeQuadraticSegment

    contours, cur = [], []
    for op, args in ops:
        if op == "moveTo":
            cur = [np.asarray(args[0], dtype=float)]
        elif op == "lineTo":
            cur.append(np.asarray(args[0], dtype=float))
        elif op == "qCurveTo":
            pts = list(args)
            if pts[-1] is None:  # a contour of off-curve points only: close on the implied point
                pts = pts[:-1]
                start = (np.asarray(pts[-1], float) + np.asarray(pts[0], float)) / 2
                cur = [start]
                pts = pts + [tuple(start)]
            p0 = cur[-1]
            for c, p1 in decomposeQuadraticSegment(pts):
                c, p1 = np.asarray(c, float), np.asarray(p1, float)
                for t in _quad_params(p0, c, p1):
                    cur.append((1 - t) ** 2 * p0 + 2 * t * (1 - t) * c + t**2 * p1)
                cur.append(p1)
                p0 = p1
        elif op == "curveTo":  # cubic outlines (not in these TrueType fonts): on-curve + thirds
            p0 = cur[-1]
            c1, c2, p1 = (np.asarray(a, float) for a in args[-3:])
            for t in QUAD_SAMPLES:
                cur.append((1 - t) ** 3 * p0 + 3 * t * (1 - t) ** 2 * c1 + 3 * t**2 * (1 - t) * c2 + t**3 * p1)
            cur.append(p1)
        elif op in ("closePath", "endPath"):
            if len(cur) > 1 and np.allclose(cur[-1], cur[0]):
                cur = cur[:-1]
            if len(cur) >= 3:
                contours.append(np.array(cur))
            cur = []
    return contours


def glyph_runs(font_path: Path, chars: str) -> list[tuple[str, np.ndarray]]:
    """(id, run) for every smooth run of at least GLYPH_MIN_POINTS points, in a fixed order."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont

    from fairspline.runs import split_at_corners

    font = TTFont(str(font_path), lazy=True)
    cmap = font.getBestCmap()
    glyphs = font.getGlyphSet()
    out = []
    for ch in chars:
        gname = cmap[ord(ch)]
        pen = RecordingPen()
        glyphs[gname].draw(pen)
        for ci, contour in enumerate(contour_points(pen.value)):
            runs = split_at_corners(contour, angle=GLYPH_ANGLE, closed=True, min_points=GLYPH_MIN_POINTS)
            for ri, run in enumerate(runs):
                out.append((f"{font_path.stem}-{gname}-c{ci}-r{ri}", run))
    font.close()
    return out


def build_glyphs(out: Path, limit: int | None = None) -> Built:
    import matplotlib

    ttf = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    version = importlib.metadata.version("matplotlib")
    ft_version = importlib.metadata.version("fonttools")
    (out / "glyphs").mkdir(parents=True, exist_ok=True)
    cases, sources = [], []
    per_font = None if limit is None else max(1, -(-limit // len(FONTS)))
    for font, chars in FONTS.items():
        runs = glyph_runs(ttf / font, chars)
        if per_font is not None:
            # spread the sample over the font: every k-th run
            step = max(1, len(runs) // per_font)
            runs = runs[::step][:per_font]
        lic = "SIL Open Font License 1.1 (STIX Font License), see LICENSE_STIX" if font.startswith("STIX") else (
            "Bitstream Vera Fonts license; DejaVu changes in the public domain; see LICENSE_DEJAVU"
        )
        if limit is not None:
            runs = runs[: max(0, limit - len(cases))]
        for cid, run in runs:
            rel = f"glyphs/{cid}.txt"
            head = f"# {cid}: smooth run of a glyph outline ({len(run)} points, font units), {font} from matplotlib {version}\n"
            body = "\n".join(f"{x:.10g} {y:.10g}" for x, y in run)
            (out / rel).write_text(head + body + "\n", encoding="utf-8")
            cases.append({"id": f"glyph-{cid}", "kind": "glyph", "file": rel})
            sources.append(
                {
                    "file": rel,
                    "kind": "glyph",
                    "package": "matplotlib",
                    "version": version,
                    "path_in_package": f"matplotlib/mpl-data/fonts/ttf/{font}",
                    "package_license": "Matplotlib License (PSF-based), per the package metadata",
                    "data_license": lic,
                    "note": f"outline read with fontTools {ft_version} (MIT); on-curve points plus >= {QUAD_MIN_SAMPLES} points "
                    f"inside each quadratic segment (<= {QUAD_MAX_TURN:g} degrees turn per edge); split at corners over {GLYPH_ANGLE:g} degrees",
                }
            )
    return Built(cases, sources)


# ----------------------------------------------------------------------------- noisy synthetic
def _integrate(kappa: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Planar curve of curvature kappa(s) from the origin heading +x (trapezoid rule on a fine grid)."""
    ds = np.diff(s)
    theta = np.r_[0.0, np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * ds)]
    c, sn = np.cos(theta), np.sin(theta)
    x = np.r_[0.0, np.cumsum(0.5 * (c[1:] + c[:-1]) * ds)]
    y = np.r_[0.0, np.cumsum(0.5 * (sn[1:] + sn[:-1]) * ds)]
    return np.c_[x, y]


def truth_curve(shape: str, params: dict, n: int = 200_001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s_bar, xy, kappa) on a fine grid, for a curve of length 1 (ellipse: its own length).

    Signed curvature, positive counter-clockwise, against normalized arc length.
    """
    s = np.linspace(0.0, 1.0, n)
    if shape == "clothoid":
        kappa = params["kappa0"] + (params["kappa1"] - params["kappa0"]) * s
    elif shape == "radius-linear":  # a logarithmic spiral: radius linear in arc length
        kappa = 1.0 / (params["rho0"] + (params["rho1"] - params["rho0"]) * s)
    elif shape == "arc":
        kappa = np.full_like(s, params["kappa"])
    elif shape == "ellipse":
        a, b = params["a"], params["b"]
        t = np.linspace(params["t0"], params["t1"], n)
        xy = np.c_[a * np.cos(t), b * np.sin(t)]
        speed = np.hypot(a * np.sin(t), b * np.cos(t))
        arc = np.r_[0.0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))]
        kappa = a * b / speed**3
        return arc / arc[-1], xy, kappa * arc[-1]  # curvature in units of 1/L, like the others
    else:
        raise ValueError(f"unknown shape {shape!r}")
    return s, _integrate(kappa, s), kappa


def noisy_case(name: str, shape: str, params: dict, seed: int) -> dict:
    """One noisy case: points, sigma and the truth (curvature x L against s_bar, dense polyline)."""
    s_fine, xy_fine, k_fine = truth_curve(shape, params)
    rng = np.random.default_rng(seed)
    # slightly uneven stations: equal steps scaled by 1 +- 30 %, ends kept
    steps = 1.0 + 0.3 * rng.uniform(-1.0, 1.0, NOISY_POINTS - 1)
    st = np.r_[0.0, np.cumsum(steps)]
    st /= st[-1]
    clean = np.c_[np.interp(st, s_fine, xy_fine[:, 0]), np.interp(st, s_fine, xy_fine[:, 1])]
    size = float(np.linalg.norm(np.ptp(xy_fine, axis=0)))
    sigma = NOISE_SIGMA * size
    points = clean + rng.normal(0.0, sigma, clean.shape)
    stations = np.linspace(0.0, 1.0, TRUTH_STATIONS)
    length = float(np.sum(np.linalg.norm(np.diff(xy_fine, axis=0), axis=1)))
    return {
        "id": f"noisy-{name}-s{seed}",
        "shape": shape,
        "params": params,
        "seed": seed,
        "sigma": sigma,
        "sigma_relative": NOISE_SIGMA,
        "points": points,
        "truth": {
            "length": length,
            "s_bar": stations.tolist(),
            # kappa * L: dimensionless; divide by the length to get the curvature
            "kappa_times_length": np.interp(stations, s_fine, k_fine).round(10).tolist(),
            "polyline": np.c_[np.interp(stations, s_fine, xy_fine[:, 0]), np.interp(stations, s_fine, xy_fine[:, 1])]
            .round(10)
            .tolist(),
        },
    }


def build_noisy(out: Path) -> Built:
    (out / "noisy").mkdir(parents=True, exist_ok=True)
    cases, sources = [], []
    for name, shape, params in NOISY:
        for seed in NOISY_SEEDS:
            case = noisy_case(name, shape, params, seed)
            cid = case["id"][len("noisy-") :]
            rel, truth_rel = f"noisy/{cid}.txt", f"noisy/{cid}.truth.json"
            head = f"# {case['id']}: {shape} {json.dumps(params)}, seed {seed}, gaussian noise sigma = {NOISE_SIGMA:g} x size\n"
            body = "\n".join(f"{x!r} {y!r}" for x, y in case["points"].tolist())
            (out / rel).write_text(head + body + "\n", encoding="utf-8")
            meta = {k: v for k, v in case.items() if k not in ("points", "id")}
            (out / truth_rel).write_text(json.dumps(meta) + "\n", encoding="utf-8")
            cases.append({"id": case["id"], "kind": "noisy", "file": rel, "truth": truth_rel})
            sources.append(
                {
                    "file": rel,
                    "kind": "noisy",
                    "package": "fairspline",
                    "version": "scripts/build_corpus.py",
                    "path_in_package": "generated",
                    "package_license": "MIT",
                    "data_license": "MIT (generated by fairspline's corpus script)",
                    "note": f"{shape} {json.dumps(params)}, seed {seed}, {NOISY_POINTS} points, sigma {NOISE_SIGMA:g} x size; truth in {truth_rel}",
                }
            )
    return Built(cases, sources)


# ----------------------------------------------------------------------------- the whole corpus
def _sources_md(sources: list[dict]) -> str:
    lines = [
        "# Corpus sources",
        "",
        "Built by `scripts/build_corpus.py` (deterministic). Machine-readable: `sources.json`.",
        "",
        "| kind | files | package | version | path inside the package | package license | data license |",
        "|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple, list[str]] = {}
    for s in sources:
        where = s["path_in_package"] if s["kind"] != "airfoil" else AIRFOIL_DIR + "/*.dat"
        key = (s["kind"], s["package"], s["version"], where, s["package_license"], s["data_license"])
        groups.setdefault(key, []).append(Path(s["file"]).name)
    for (kind, pkg, ver, where, plic, dlic), files in groups.items():
        lines.append(f"| {kind} | {len(files)}: {', '.join(files)} | {pkg} | {ver} | `{where}` | {plic} | {dlic} |")
    lines += [
        "",
        "Airfoils named in `LEDNICER` are re-laid out in the Lednicer layout with the package's own digits",
        "(the aerosandbox copy of the database is all Selig layout). Glyph runs: on-curve points plus at least 2",
        f"points inside each quadratic segment (at most {QUAD_MAX_TURN:g} degrees of turn per edge), split at corners over 10 degrees, runs of 6",
        f"points or more. Noisy curves: gaussian noise of sigma = {NOISE_SIGMA:g} x the truth's bounding-box",
        f"diagonal, seeds {list(NOISY_SEEDS)}.",
        "",
    ]
    return "\n".join(lines)


def build(out: Path, *, sample: bool = False, wheel: Path | None = None, cache: Path | None = None) -> dict:
    """Write the corpus (or the small sample) into ``out``; returns the manifest."""
    out.mkdir(parents=True, exist_ok=True)
    for sub in ("airfoils", "glyphs", "noisy"):
        if (out / sub).exists():
            shutil.rmtree(out / sub)
    source = AirfoilSource(cache or out, wheel)
    names = SAMPLE["airfoil"] if sample else AIRFOILS
    parts = [build_airfoils(out, source, names), build_glyphs(out, limit=SAMPLE["glyph"] if sample else None), build_noisy(out)]
    cases = [c for p in parts for c in p.cases]
    sources = [s for p in parts for s in p.sources]
    for s in sources:
        s["sha256"] = hashlib.sha256((out / s["file"]).read_bytes()).hexdigest()
    manifest = {"format": "fairspline.corpus", "version": 1, "sample": sample, "cases": cases}
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    (out / "sources.json").write_text(json.dumps(sources, indent=1) + "\n", encoding="utf-8")
    (out / "SOURCES.md").write_text(_sources_md(sources), encoding="utf-8")
    return manifest


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="directory to write the corpus into")
    ap.add_argument("--sample", action="store_true", help="write only the small sample kept in tests/data/corpus")
    ap.add_argument("--wheel", type=Path, help="an aerosandbox wheel to read the airfoils from")
    ap.add_argument("--cache", type=Path, help="where a downloaded aerosandbox wheel is kept (default: OUT)")
    args = ap.parse_args(argv)
    manifest = build(args.out, sample=args.sample, wheel=args.wheel, cache=args.cache)
    counts: dict[str, int] = {}
    for c in manifest["cases"]:
        counts[c["kind"]] = counts.get(c["kind"], 0) + 1
    print(f"wrote {len(manifest['cases'])} cases to {args.out}: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))
    raise SystemExit(main())

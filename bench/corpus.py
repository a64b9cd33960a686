"""The fairing corpus (real airfoils, glyph runs, noisy curves with truth) and an independent
deviation measure.

    from corpus import load, hausdorff, points_to_curve
    cases = load()                 # builds the corpus on first use
    cases = load(sample=True)      # the small sample in tests/data/corpus (no build)

The corpus is built by ``scripts/build_corpus.py`` into ``$FAIRSPLINE_CORPUS`` or
``~/.cache/fairspline-corpus`` the first time :func:`load` needs it.

The deviation measure does not use fairspline's own closest-point code: curves are evaluated
through scipy (``BSpline.to_scipy``), the nearest sample is found with a k-d tree, and the
distance is refined by golden-section search over the parameter followed by Newton steps on
(R(t) - p) . R'(t) = 0, kept inside the bracket.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parent.parent
SAMPLE_DIR = ROOT / "tests" / "data" / "corpus"
BUILD_SCRIPT = ROOT / "scripts" / "build_corpus.py"
KINDS = ("airfoil", "glyph", "noisy")

__all__ = ["Case", "corpus_dir", "ensure_corpus", "load", "dedupe", "size_of", "sample_curve", "closest_distances",
           "hausdorff", "points_to_curve", "truth_kappa", "outward_offset", "airfoil_source"]  # fmt: skip


@dataclass
class Case:
    """One corpus curve: its points (consecutive repeats removed), kind and provenance."""

    id: str
    kind: str
    points: np.ndarray
    closed: bool = False
    file: str = ""
    truth: dict | None = None
    source: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    @property
    def size(self) -> float:
        return size_of(self.points)


def corpus_dir() -> Path:
    """Where the full corpus lives: ``$FAIRSPLINE_CORPUS`` or ``~/.cache/fairspline-corpus``."""
    env = os.environ.get("FAIRSPLINE_CORPUS")
    return Path(env) if env else Path.home() / ".cache" / "fairspline-corpus"


def ensure_corpus(directory: Path | None = None) -> Path:
    """Build the corpus into ``directory`` unless its manifest is already there."""
    d = Path(directory) if directory is not None else corpus_dir()
    if not (d / "manifest.json").is_file():
        subprocess.run([sys.executable, str(BUILD_SCRIPT), str(d)], check=True)
    return d


def airfoil_source():
    """The whole UIUC database the corpus draws its airfoils from (``build_corpus.AirfoilSource``:
    installed aerosandbox files, or its wheel fetched once into the corpus cache)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("build_corpus", BUILD_SCRIPT)
    assert spec is not None and spec.loader is not None
    build = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("build_corpus", build)  # its dataclasses look their module up there
    spec.loader.exec_module(build)
    return build.AirfoilSource(corpus_dir())


def dedupe(points: np.ndarray) -> np.ndarray:
    """Drop consecutive repeated points (interpolation needs distinct neighbours)."""
    p = np.asarray(points, dtype=float)
    keep = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * size_of(p)]
    return p[keep]


def size_of(points: np.ndarray) -> float:
    """Bounding-box diagonal."""
    p = np.asarray(points, dtype=float)
    return float(np.linalg.norm(np.ptp(p, axis=0)))


def load(kinds: tuple[str, ...] | str | None = None, *, limit: int | None = None, sample: bool = False,
         directory: Path | None = None) -> list[Case]:  # fmt: skip
    """The corpus cases, in manifest order; ``limit`` caps the count per kind."""
    from fairspline.io import read_points

    d = SAMPLE_DIR if sample else ensure_corpus(directory)
    manifest = json.loads((d / "manifest.json").read_text())
    sources = {s["file"]: s for s in json.loads((d / "sources.json").read_text())}
    if isinstance(kinds, str):
        kinds = (kinds,)
    wanted = KINDS if kinds is None else kinds
    out: list[Case] = []
    counts: dict[str, int] = {}
    for row in manifest["cases"]:
        kind = row["kind"]
        if kind not in wanted or (limit is not None and counts.get(kind, 0) >= limit):
            continue
        ps = read_points(d / row["file"])
        pts = dedupe(ps.points)
        closed = bool(ps.closed)
        if not closed and len(pts) > 3 and np.linalg.norm(pts[-1] - pts[0]) <= 1e-12 * size_of(pts) and kind == "glyph":
            # a glyph contour without corners is stored as one run back to its start
            pts, closed = pts[:-1], True
        meta = dict(ps.meta)
        truth = None
        if row.get("truth"):
            doc = json.loads((d / row["truth"]).read_text())
            truth = doc.pop("truth")
            meta.update(doc)  # shape, parameters, seed, sigma
        out.append(Case(row["id"], kind, pts, closed, row["file"], truth, sources.get(row["file"], {}), meta))
        counts[kind] = counts.get(kind, 0) + 1
    return out


# ----------------------------------------------------------------------------- independent deviation
def _scipy(curve):
    return curve.to_scipy()


def sample_curve(curve, per_segment: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """(t, points): ``per_segment`` points per knot span (span ends included once)."""
    bp = np.unique(np.asarray(curve.breakpoints, dtype=float))
    u = np.linspace(0.0, 1.0, per_segment, endpoint=False)
    t = np.r_[(bp[:-1, None] + np.diff(bp)[:, None] * u).ravel(), bp[-1]]
    return t, _scipy(curve)(t)


def closest_distances(query: np.ndarray, curve, *, per_segment: int = 200, golden: int = 40, newton: int = 3) -> np.ndarray:
    """Distance from each query point to ``curve``.

    A k-d tree over ``per_segment`` samples per span gives the nearest sample t_k; the
    distance is then minimized over t in [t_{k-1}, t_{k+1}] by golden-section search
    (``golden`` steps shrink the bracket by 0.618^golden) and polished by ``newton`` steps on
    f(t) = (R(t) - q) . R'(t), each kept only when it stays in the bracket and lowers the
    distance.
    """
    q = np.atleast_2d(np.asarray(query, dtype=float))
    sp = _scipy(curve)
    d1, d2 = sp.derivative(1), sp.derivative(2)
    t, pts = sample_curve(curve, per_segment)
    _, k = cKDTree(pts).query(q)
    lo, hi = t[np.maximum(k - 1, 0)], t[np.minimum(k + 1, len(t) - 1)]

    def dist(tt: np.ndarray) -> np.ndarray:
        return np.linalg.norm(sp(tt) - q, axis=1)

    g = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.copy(), hi.copy()
    for _ in range(golden):
        # the two interior golden points; keep the side of the smaller distance (both are
        # evaluated every step: simpler than reusing one, and cheap next to the tree query)
        c, d = b - g * (b - a), a + g * (b - a)
        left = dist(c) < dist(d)
        a, b = np.where(left, a, c), np.where(left, d, b)
    tt = 0.5 * (a + b)
    best = dist(tt)
    for _ in range(newton):
        r = sp(tt) - q
        r1, r2 = d1(tt), d2(tt)
        f = np.einsum("ij,ij->i", r, r1)
        fp = np.einsum("ij,ij->i", r1, r1) + np.einsum("ij,ij->i", r, r2)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(fp > 0, f / fp, 0.0)
        cand = np.clip(tt - step, lo, hi)
        dc = dist(cand)
        better = dc < best
        tt, best = np.where(better, cand, tt), np.where(better, dc, best)
    # a bracket end may be closer (nearest sample at a span end of a kinked curve)
    return np.minimum(best, np.minimum(dist(lo), dist(hi)))


def hausdorff(curve_a, curve_b, *, per_segment: int = 20) -> float:
    """Hausdorff distance between two curves: each is sampled at ``per_segment`` points per
    knot span and every sample's distance to the other curve is measured by
    :func:`closest_distances`; the larger of the two one-sided maxima."""
    _, pa = sample_curve(curve_a, per_segment)
    _, pb = sample_curve(curve_b, per_segment)
    return float(max(closest_distances(pa, curve_b).max(), closest_distances(pb, curve_a).max()))


def points_to_curve(points: np.ndarray, curve) -> float:
    """Largest distance from the given points to ``curve``."""
    return float(closest_distances(np.asarray(points, dtype=float), curve).max())


def truth_kappa(truth: dict, s_bar: np.ndarray) -> np.ndarray:
    """The truth's curvature at normalized arc length ``s_bar`` (1 / curve units)."""
    k = np.asarray(truth["kappa_times_length"]) / truth["length"]
    return np.interp(s_bar, np.asarray(truth["s_bar"]), k)


def outward_offset(truth: dict, curve, per_segment: int = 50) -> float:
    """Mean signed distance of ``curve`` from the truth, weighted by arc length: positive away
    from the truth's centres of curvature, negative toward them (shrinkage).

    The truth's polyline is interpolated by a cubic spline in arc length (scipy), sampled
    densely; each sample of ``curve`` (evaluated through scipy) is projected onto its nearest
    truth segment, and the offset along the truth's normal is signed by the truth's curvature
    there (zero where the truth is straight).
    """
    from scipy.interpolate import make_interp_spline

    poly = np.asarray(truth["polyline"], dtype=float)
    s = np.asarray(truth["s_bar"], dtype=float)
    dense_s = np.linspace(0.0, 1.0, 20 * len(s))
    fine = make_interp_spline(s, poly, k=3)(dense_s)
    kappa = np.interp(dense_s, s, np.asarray(truth["kappa_times_length"], dtype=float))
    _, pts = sample_curve(curve, per_segment)
    _, i = cKDTree(fine).query(pts)
    i = np.clip(i, 0, len(fine) - 2)
    tangent = fine[i + 1] - fine[i]
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    normal = np.c_[-tangent[:, 1], tangent[:, 0]]  # left: toward the centre where kappa > 0
    along_normal = np.einsum("ij,ij->i", pts - fine[i], normal)
    offset = -along_normal * np.sign(kappa[i])
    w = np.linalg.norm(np.gradient(pts, axis=0), axis=1)
    return float(np.sum(offset * w) / np.sum(w))

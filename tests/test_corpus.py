"""The bundled corpus sample, its provenance, and the bench's independent deviation measure."""

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fairspline as fs
from fairspline.io import read_points

from modules import load

ROOT = Path(__file__).resolve().parent.parent
SAMPLE = ROOT / "tests" / "data" / "corpus"


corpus = load("corpus", "bench/corpus.py")
build_corpus = load("build_corpus", "scripts/build_corpus.py")


def _manifest():
    return json.loads((SAMPLE / "manifest.json").read_text())


def _sources():
    return json.loads((SAMPLE / "sources.json").read_text())


def test_the_sample_loads_with_every_kind():
    cases = corpus.load(sample=True)
    kinds = [c.kind for c in cases]
    assert {k: kinds.count(k) for k in corpus.KINDS} == {"airfoil": 5, "glyph": 5, "noisy": 10}
    for c in cases:
        assert c.points.ndim == 2 and c.points.shape[1] == 2 and len(c.points) >= 6
        assert np.all(np.linalg.norm(np.diff(c.points, axis=0), axis=1) > 0)
        assert c.source["file"] == c.file
    noisy = [c for c in cases if c.kind == "noisy"]
    assert all(c.truth is not None and len(c.truth["s_bar"]) == len(c.truth["kappa_times_length"]) for c in noisy)
    # a glyph contour without corners comes back as a closed run
    o = next(c for c in cases if c.id == "glyph-DejaVuSans-O-c0-r0")
    assert o.closed and not np.array_equal(o.points[0], o.points[-1])
    assert len(corpus.load("airfoil", sample=True, limit=2)) == 2


def test_every_file_has_its_source_recorded():
    files = {p.relative_to(SAMPLE).as_posix() for p in SAMPLE.rglob("*") if p.is_file()}
    data_files = {f for f in files if f.split("/")[0] in ("airfoils", "glyphs", "noisy") and not f.endswith(".truth.json")}
    sources = {s["file"]: s for s in _sources()}
    assert set(sources) == data_files == {c["file"] for c in _manifest()["cases"]}
    md = (SAMPLE / "SOURCES.md").read_text()
    for f, s in sources.items():
        for key in ("package", "version", "path_in_package", "package_license", "data_license"):
            assert s[key], (f, key)
        assert s["sha256"] == hashlib.sha256((SAMPLE / f).read_bytes()).hexdigest()
        assert Path(f).name in md
    airfoils = [s for s in sources.values() if s["kind"] == "airfoil"]
    assert {s["package"] for s in airfoils} == {"aerosandbox"}
    assert {s["layout"] for s in airfoils} == {"selig", "lednicer"}
    assert {s["package"] for s in sources.values() if s["kind"] == "glyph"} == {"matplotlib"}


def test_the_readers_parse_every_bundled_file():
    for row in _manifest()["cases"]:
        ps = read_points(SAMPLE / row["file"])
        assert len(ps.points) >= 6, row["file"]
        if row["kind"] == "airfoil":
            assert ps.meta["layout"] in ("selig", "lednicer") and ps.meta["name"]


def _assert_same_numbers(mine, kept, rel, abs_, where="truth"):
    """Recursive comparison of two JSON trees: equal structure and strings, numbers within rel/abs."""
    if isinstance(kept, dict):
        assert isinstance(mine, dict) and mine.keys() == kept.keys(), where
        for key in kept:
            _assert_same_numbers(mine[key], kept[key], rel, abs_, f"{where}.{key}")
    elif isinstance(kept, list):
        assert isinstance(mine, list) and len(mine) == len(kept), where
        if kept and all(isinstance(v, (int, float)) for v in kept):
            assert np.allclose(mine, kept, rtol=rel, atol=abs_), where
        else:
            for i, (m, k) in enumerate(zip(mine, kept)):
                _assert_same_numbers(m, k, rel, abs_, f"{where}[{i}]")
    elif isinstance(kept, float):
        assert mine == pytest.approx(kept, rel=rel, abs=abs_), where
    else:
        assert mine == kept, where


def test_noisy_cases_are_regenerated_from_their_seeds(tmp_path):
    # The same seeds give the same curves, to rounding: the truth is a cumulative sum and an
    # interpolation over 200,001 samples, whose last digits move with numpy's summation order
    # (1 ulp in sigma between numpy 2.3 and 2.4), so numbers are compared to 1e-12 relative.
    # The point files hold repr() (17 digits): the same bound of the curve's size.  The truth's
    # tables are rounded to 10 decimals, where a 1-ulp change can flip the last one: 1e-10.
    built = build_corpus.build_noisy(tmp_path)
    for case in built.cases:
        mine, kept = (tmp_path / case["file"]).read_text(), (SAMPLE / case["file"]).read_text()
        assert mine.splitlines()[0] == kept.splitlines()[0]  # the header: shape, parameters, seed
        a, b = np.loadtxt(tmp_path / case["file"]), np.loadtxt(SAMPLE / case["file"])
        assert a.shape == b.shape
        size = np.linalg.norm(np.ptp(b, axis=0))
        assert np.max(np.abs(a - b)) <= 1e-12 * size, case["file"]
        truth_mine = json.loads((tmp_path / case["truth"]).read_text())
        truth_kept = json.loads((SAMPLE / case["truth"]).read_text())
        _assert_same_numbers(truth_mine, truth_kept, rel=1e-12, abs_=1.5e-10)


def test_noisy_truth_is_the_curve_it_claims():
    # the clothoid's truth polyline turns as its curvature says: heading change = ∫ κ ds
    case = build_corpus.noisy_case("clothoid", "clothoid", {"kappa0": 0.5, "kappa1": 6.0}, 11)
    xy = np.asarray(case["truth"]["polyline"])
    d = np.diff(xy, axis=0)
    heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    assert heading[-1] - heading[0] == pytest.approx(0.5 + 0.5 * 5.5, rel=1e-2)
    assert case["truth"]["length"] == pytest.approx(1.0, rel=1e-4)
    assert case["points"].shape == (build_corpus.NOISY_POINTS, 2)
    # the points scatter about the truth by the stated sigma (the normal component of
    # isotropic gaussian noise has that standard deviation)
    from scipy.spatial import cKDTree

    dense = np.c_[np.interp(np.linspace(0, 1, 20001), case["truth"]["s_bar"], xy[:, 0]),
                  np.interp(np.linspace(0, 1, 20001), case["truth"]["s_bar"], xy[:, 1])]  # fmt: skip
    dist, _ = cKDTree(dense).query(case["points"])
    assert 0.6 * case["sigma"] < np.sqrt(np.mean(dist**2)) < 1.5 * case["sigma"]
    assert case["sigma"] == pytest.approx(build_corpus.NOISE_SIGMA * np.linalg.norm(np.ptp(xy, axis=0)), rel=1e-3)


def test_glyph_runs_are_rebuilt_from_the_font(tmp_path):
    pytest.importorskip("fontTools")
    pytest.importorskip("matplotlib")
    built = build_corpus.build_glyphs(tmp_path, limit=5)
    for case in built.cases:
        mine = read_points(tmp_path / case["file"]).points
        kept = read_points(SAMPLE / case["file"]).points
        # the run files hold %.10g: one unit of the 10th digit is 1e-9 of the value (1e-6 at the
        # 1,000 font units of a glyph), and a 1-ulp change can flip it
        assert np.allclose(mine, kept, rtol=2e-9, atol=1e-12)


def test_glyph_contour_sampling_keeps_on_curve_points():
    ops = [("moveTo", ((0, 0),)), ("qCurveTo", ((10, 0), (10, 10))), ("lineTo", ((0, 10),)), ("closePath", ())]
    (contour,) = build_corpus.contour_points(ops)
    assert contour[0].tolist() == [0, 0] and [10, 10] in contour.tolist() and contour[-1].tolist() == [0, 10]
    # a 90-degree quadratic turns 5 degrees at most per edge: 17 interior points
    assert len(contour) == 1 + 17 + 1 + 1


def test_deviation_of_concentric_circles_is_the_radius_difference():
    a = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    ring = np.c_[np.cos(a), np.sin(a)]
    inner = fs.interpolate(2.0 * ring, closed=True).curve
    outer = fs.interpolate(2.5 * ring, closed=True).curve
    assert corpus.hausdorff(inner, outer) == pytest.approx(0.5, abs=1e-5)
    assert corpus.points_to_curve(2.5 * ring, inner) == pytest.approx(0.5, abs=1e-9)
    assert corpus.points_to_curve(2.0 * ring, inner) < 1e-12


def test_closest_distance_is_refined_between_samples():
    # a straight segment from (0, 0) to (1, 0): the distance of (x, h) is h for every x
    line = fs.interpolate(np.c_[np.linspace(0, 1, 4), np.zeros(4)]).curve
    q = np.c_[np.linspace(0.05, 0.95, 37), np.full(37, 0.3)]
    d = corpus.closest_distances(q, line, per_segment=3)
    assert np.allclose(d, 0.3, atol=1e-12)


def test_bench_runs_on_the_sample(tmp_path):
    out = tmp_path / "rows.json"
    cmd = [sys.executable, str(ROOT / "bench" / "bench_autofair.py"), "--sample", "--limit", "1", "--json", str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    for kind in corpus.KINDS:
        assert f"\n{kind} " in res.stdout
    rows = json.loads(out.read_text())["rows"]
    assert len(rows) == 3 and all(not r["refused"] and r["within_tolerance"] for r in rows)
    noisy = next(r for r in rows if r["kind"] == "noisy")
    assert noisy["kappa_rms_after"] < noisy["kappa_rms_before"]

"""The space-curve cases of the benches (bench/space_cases.py) and the real space curves in
tests/data/space: truths checked against dense interpolants and the library's own targets,
provenance checked against the files."""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

import fairspline as fs
from fairspline import targets

from modules import load

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "space"


sc = load("space_cases", "bench/space_cases.py")
build = load("build_space_data", "scripts/build_space_data.py")

MAKERS = [sc.helix, sc.conical_spiral, sc.log_aesthetic_space, sc.road_alignment]


@pytest.mark.parametrize("make", MAKERS, ids=lambda f: f.__name__)
def test_the_truth_is_what_a_dense_interpolant_measures(make):
    # 321 clean points: the quintic interpolant's kappa and tau converge to the truth (about
    # 1e-8 here, 1e-3 at 81 points), so a wrong truth formula or arc-length map shows at once
    case = make(n=321)
    e = case.errors(fs.interpolate(case.points).curve, window=(0.1, 0.9))
    assert e["kappa_rms"] < 1e-5 and e["tau_rms"] < 1e-4 and e["tau_undefined"] == 0
    chords = np.linalg.norm(np.diff(case.points, axis=0), axis=1)
    # equal arc-length stations: chords just under L / (n - 1)
    assert np.all(chords <= case.length / 320 * (1 + 1e-9)) and np.all(chords > case.length / 320 * 0.999)


def test_helix_and_log_aesthetic_truths_match_the_library_targets():
    h = sc.helix(radius=2.0, c=0.5)
    t = targets.helix(2.0, 2 * np.pi * 0.5)
    s = np.linspace(0, 1, 7)
    assert np.allclose(h.kappa(s), t.curvature(s), rtol=1e-14) and np.allclose(h.tau(s), t.torsion(s), rtol=1e-14)
    la = sc.log_aesthetic_space(alpha=1.0, beta=-0.5, radius_start=2.0, radius_end=6.0, torsion_radius_start=4.0, torsion_radius_end=12.0)
    lt = targets.log_aesthetic_space(1.0, -0.5, 2.0, 6.0, 4.0, 12.0)
    assert np.allclose(la.kappa(s), lt.curvature(s), rtol=1e-12) and np.allclose(la.tau(s), lt.torsion(s), rtol=1e-12)
    assert la.kappa(0.0) == pytest.approx(0.5) and la.tau(1.0) == pytest.approx(1 / 12)


def test_log_aesthetic_points_follow_the_frenet_serret_integration():
    # a zero slope is the log-linear case; constant kappa and tau is a helix: the integration
    # must then close up on the helix of radius kappa / (kappa^2 + tau^2)
    c = sc.log_aesthetic_space(alpha=0.0, beta=0.0, radius_start=2.0, radius_end=2.0, torsion_radius_start=4.0,
                               torsion_radius_end=4.0, length=30.0, n=31)
    k, w = 0.5, 0.25
    r = k / (k * k + w * w)
    # every point lies at distance r from the helix axis (direction (tau T0 + kappa B0) / |.|)
    axis = np.array([w, 0.0, k]) / np.hypot(k, w)
    centre = np.array([0.0, 1.0, 0.0]) * r  # from the start along N0
    rel = c.points - centre
    dist = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
    assert np.allclose(dist, r, atol=1e-9)


def test_noise_is_seeded_and_relative_to_the_size():
    clean = sc.road_alignment()
    a, b = sc.road_alignment(noise=0.002, seed=11), sc.road_alignment(noise=0.002, seed=11)
    c = sc.road_alignment(noise=0.002, seed=12)
    assert np.array_equal(a.points, b.points) and not np.array_equal(a.points, c.points)
    assert a.sigma == pytest.approx(0.002 * clean.size)
    d = (a.points - clean.points).ravel()
    assert np.std(d) == pytest.approx(a.sigma, rel=0.2)
    assert a.id == "road-alignment-n0.002-s11" and clean.id == "road-alignment"


def test_every_real_file_has_its_source_recorded():
    sources = {s["file"]: s for s in json.loads((DATA / "sources.json").read_text())}
    manifest = json.loads((DATA / "manifest.json").read_text())
    files = {p.relative_to(DATA).as_posix() for p in DATA.rglob("*.csv")}
    assert set(sources) == files == {c["file"] for c in manifest["cases"]}
    total = 0
    for f, s in sources.items():
        data = (DATA / f).read_bytes()
        total += len(data)
        assert hashlib.sha256(data).hexdigest() == s["sha256"]
        assert s["package"] in ("gpxpy", "biopython") and s["version"] and s["path_in_package"]
        assert s["package_license"] and s["data_license"] and len(s["source_sha256"]) == 64
        assert f"{s['package']} {s['version']} {s['path_in_package']}" in data.decode().splitlines()[1]
    assert total < 40_000
    md = (DATA / "SOURCES.md").read_text()
    assert all(Path(f).name in md for f in sources)


def test_real_curves_read_as_space_curves_with_physical_spacing():
    cases = {c.id: c for c in sc.load_real()}
    assert set(cases) == {"gps-mojstrovka", "gps-korita-zbevnica", "protein-1A8O-chain-A", "protein-1A8O-helix-1"}
    for c in cases.values():
        assert c.points.shape[1] == 3 and len(c.points) >= 15 and np.all(np.isfinite(c.points))
    # consecutive C-alpha atoms are 3.8 angstrom apart: no residue is missing from the trace
    # (1A8O's selenomethionines are HETATM records)
    ca = np.linalg.norm(np.diff(cases["protein-1A8O-chain-A"].points, axis=0), axis=1)
    assert len(ca) == 69 and np.all(np.abs(ca - 3.8) < 0.1)
    # the mountain track climbs by hundreds of metres over under a kilometre
    m = cases["gps-mojstrovka"].points
    assert np.array_equal(m[0], [0, 0, 0]) and 300 < np.ptp(m[:, 2]) < 600 and np.ptp(m[:, 0]) < 1000


def test_the_helix_of_1A8O_has_the_alpha_helix_curvature_and_torsion():
    # an ideal alpha helix: C-alpha radius 2.3 angstrom, pitch 5.4 angstrom (3.6 residues per turn)
    ideal = targets.helix(2.3, 5.4)
    pts = next(c for c in sc.load_real() if c.id == "protein-1A8O-helix-1").points
    pr = fs.space_profile(fs.interpolate(pts).curve, samples=201)
    m = (pr.s_bar > 0.15) & (pr.s_bar < 0.85)
    assert np.median(pr.kappa[m]) == pytest.approx(ideal.curvature(0.5), rel=0.05)
    assert np.nanmedian(pr.tau[m]) == pytest.approx(ideal.torsion(0.5), rel=0.1)  # right-handed: tau > 0


def test_the_enu_conversion_is_exact_on_known_offsets():
    # one degree of latitude near 46 N is 111.15 km of northing (WGS84 meridian arc), up 100 m is z
    xyz = build.geodetic_to_enu(np.array([46.0, 46.001, 46.0]), np.array([14.0, 14.0, 14.0]), np.array([0.0, 0.0, 100.0]))
    assert xyz[1, 1] == pytest.approx(111.15, abs=0.01) and abs(xyz[1, 0]) < 1e-6
    assert xyz[2] == pytest.approx([0.0, 0.0, 100.0], abs=1e-6)

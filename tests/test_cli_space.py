"""The command line on space curves (SPEC.md §9): 3D input in every format, the 3D analysis,
and the torsion options of ``target`` and ``fair``; in-process through ``main([...])``."""

import json

import numpy as np
import pytest
from cli_helpers import one_line_error, run

from fairspline.io import json_
from fairspline.targets import SpaceTarget, Target

R, C = 2.0, 0.5  # helix radius and c (pitch 2 pi c): kappa = r / (r^2 + c^2), tau = c / (r^2 + c^2)
Q = R * R + C * C
KAPPA, TAU = R / Q, C / Q
T = np.linspace(0.0, 4 * np.pi, 61)
HELIX = np.c_[R * np.cos(T), R * np.sin(T), C * T]


@pytest.fixture
def helix_csv(tmp_path):
    p = tmp_path / "helix.csv"
    p.write_text("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in HELIX.tolist()))
    return p


@pytest.fixture
def helix_json(tmp_path, helix_csv, capsys):
    out = tmp_path / "helix.json"
    code, _, err = run(capsys, "interpolate", str(helix_csv), "-o", str(out))
    assert code == 0, err
    return out


@pytest.fixture
def planar_json(tmp_path, capsys):
    p = tmp_path / "flat.csv"
    a = np.linspace(0.0, 2.0, 9)
    p.write_text("x,y\n" + "".join(f"{5 * np.cos(t)},{5 * np.sin(t)}\n" for t in a))
    out = tmp_path / "flat.json"
    assert run(capsys, "interpolate", str(p), "-o", str(out))[0] == 0
    return out


def _at_points(curve):
    """The curve at its geometric knot positions R(t_i) (the interpolated points)."""
    return curve.evaluate(np.unique(np.asarray(curve.breakpoints)))


# ---------------------------------------------------------------------- 3D input
def test_a_three_column_csv_and_a_whitespace_file_make_the_same_space_curve(capsys, tmp_path, helix_json):
    curve = json_.read_curve_json(helix_json)
    assert curve.dimension == 3 and np.allclose(_at_points(curve), HELIX, atol=1e-9)
    xyz = tmp_path / "helix.xyz"
    xyz.write_text("".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in HELIX.tolist()))
    out = tmp_path / "w.json"
    code, _, err = run(capsys, "interpolate", str(xyz), "-o", str(out))
    assert code == 0, err
    assert np.array_equal(json_.read_curve_json(out).control_points, curve.control_points)
    pts = tmp_path / "helix_points.json"
    pts.write_text(json.dumps({"format": "fairspline.points", "version": 1, "points": HELIX.tolist()}))
    out2 = tmp_path / "j.json"
    assert run(capsys, "interpolate", str(pts), "-o", str(out2))[0] == 0
    assert np.allclose(json_.read_curve_json(out2).control_points, curve.control_points, atol=1e-12)


def test_a_space_curve_goes_through_a_cad_file(capsys, tmp_path, helix_json):
    # one format here (each reader runs in a child process: about a second); the io tests
    # round-trip space curves through STEP, IGES, DXF and 3dm
    fmt = "3dm"
    cad = tmp_path / f"helix.{fmt}"
    code, _, err = run(capsys, "export", str(helix_json), "--to", fmt, "-o", str(cad))
    assert code == 0, err
    back = tmp_path / "back.json"
    code, _, err = run(capsys, "import", str(cad), "-o", str(back))
    assert code == 0, err
    a, b = json_.read_curve_json(helix_json), json_.read_curve_json(back)
    assert b.dimension == 3
    # IGES keeps about 10 significant digits (SPEC §10)
    assert np.allclose(b.evaluate(np.linspace(*b.domain, 97)), a.evaluate(np.linspace(*a.domain, 97)), atol=1e-7)


# ---------------------------------------------------------------------- target: torsion options
def _target(capsys, tmp_path, curve, *opts):
    out = tmp_path / "t.json"
    code, _, err = run(capsys, "target", str(curve), *opts, "-o", str(out), "--force")
    assert code == 0, err
    doc = json.loads(out.read_text())
    return doc, Target.from_dict(doc), err


def test_torsion_fit_of_a_helix_is_its_constant_torsion(capsys, tmp_path, helix_json):
    doc, t, err = _target(capsys, tmp_path, helix_json, "--torsion-polynomial", "1")
    assert doc["kind"] == "space" and doc["curvature"] is None and doc["torsion_weight"] == 1.0
    assert isinstance(t, SpaceTarget) and t.curvature_target is None
    s = np.linspace(0.1, 0.9, 9)
    # the natural ends (kappa = 0 there) pull the fit down by 1.7 %; a symmetric curve: no slope
    assert np.allclose(t.torsion(s), TAU, rtol=0.03) and abs(t.torsion_target.parameters[1]) < 1e-9
    assert "torsion polynomial in torsion: τ̂(s̄) = " in err and "curvature free" in err


def test_helix_target_has_the_closed_form_curvature_and_torsion(capsys, tmp_path, helix_json):
    _, t, err = _target(capsys, tmp_path, helix_json, "--helix", f"{R},{2 * np.pi * C}")
    assert t.curvature(0.3) == pytest.approx(KAPPA, rel=1e-12) and t.torsion(0.7) == pytest.approx(TAU, rel=1e-12)
    assert t.radius(0.5) == pytest.approx(Q / R, rel=1e-12) and "helix radius=2" in err
    _, left, _ = _target(capsys, tmp_path, helix_json, "--helix", "2,-3")  # a negative pitch: left-handed
    assert left.torsion(0.5) == pytest.approx(-(3 / (2 * np.pi)) / (4 + (3 / (2 * np.pi)) ** 2))
    _, w, _ = _target(capsys, tmp_path, helix_json, "--helix", "2,3", "--torsion-weight", "2.5")
    assert w.torsion_weight == 2.5 and w.torsion(0.5) == pytest.approx((3 / (2 * np.pi)) / (4 + (3 / (2 * np.pi)) ** 2))


def test_curvature_and_torsion_options_combine_into_one_space_target(capsys, tmp_path, helix_json):
    doc, t, _ = _target(capsys, tmp_path, helix_json, "--polynomial", "1", "--space", "curvature", "--torsion-constant", "0.07")
    assert doc["curvature"]["space"] == "curvature" and doc["torsion"]["coefficients"] == [0.07]
    assert np.allclose(t.curvature(np.linspace(0.1, 0.9, 5)), KAPPA, rtol=0.03)  # the curve's own, fitted
    _, p, _ = _target(capsys, tmp_path, helix_json, "--planar")
    assert p.curvature_target is None and p.torsion(np.linspace(0, 1, 3)).tolist() == [0.0, 0.0, 0.0]
    _, pc, _ = _target(capsys, tmp_path, helix_json, "--arc", "8.5", "--planar")
    assert pc.radius(0.5) == 8.5 and pc.torsion(0.5) == 0.0
    _, sm, _ = _target(capsys, tmp_path, helix_json, "--torsion-smooth", "5", "--iterations", "3", "--samples", "81")
    tt = sm.torsion_target
    assert tt.kind == "samples" and tt.space == "torsion" and len(tt.values) == 81
    assert np.allclose(sm.torsion(np.linspace(0.1, 0.9, 9)), TAU, rtol=0.01)


@pytest.mark.parametrize("opts, fragments", [
    (["--planar"], ["--planar must be used with a space curve (dimension 3); got dimension 2"]),
    (["--torsion-constant", "0.1"], ["--torsion-constant must be used with a space curve (dimension 3); got dimension 2"]),
    (["--polynomial", "1", "--torsion-polynomial", "1"], ["--torsion-polynomial must be used with a space curve"]),
    (["--helix", "2,3"], ["--helix must be used with a space curve"]),
])  # fmt: skip
def test_a_torsion_option_on_a_planar_curve_is_one_line(capsys, tmp_path, planar_json, opts, fragments):
    for cmd in ("target", "fair"):
        out = tmp_path / f"{cmd}.json"
        code, stdout, err = run(capsys, cmd, str(planar_json), *opts, "-o", str(out))
        one_line_error(code, err, f"fairspline {cmd}: error: ", *fragments)
        assert stdout == "" and not out.exists()


@pytest.mark.parametrize("opts, fragments", [
    (["--helix", "2,3", "--polynomial", "1"], ["--helix must not be combined with --polynomial", "got both"]),
    (["--helix", "2"], ["--helix must be RADIUS,PITCH", "got '2'"]),
    (["--helix", "0,3"], ["--helix must be RADIUS,PITCH with RADIUS > 0"]),
    (["--helix", "-2,3"], ["--helix must be RADIUS,PITCH with RADIUS > 0", "got '-2,3'"]),  # not taken for an option
    (["--planar", "--torsion-constant", "1"], ["must not be combined with --planar"]),
    (["--polynomial", "1", "--torsion-weight", "2"], ["--torsion-weight must be used with a torsion option", "alone"]),
    (["--torsion-weight", "0", "--planar"], ["--torsion-weight must be a finite number > 0"]),
    (["--torsion-constant", "0.1", "--space", "radius"], ["--space must be used with a curvature option"]),
    (["--torsion-constant", "0.1", "--samples", "40"], ["--samples must not be given with --torsion-constant"]),
    (["--iterations", "3", "--planar"], ["--iterations must be used with --smooth or --torsion-smooth"]),
    (["--torsion-polynomial", "4"], ["--torsion-polynomial must be 1, 2 or 3"]),
    ([], ["one of --polynomial,", "--torsion-constant, --torsion-polynomial, --torsion-smooth, --planar, --helix", "must be given; got none"]),
])  # fmt: skip
def test_bad_torsion_options_are_one_line_and_write_nothing(capsys, tmp_path, helix_json, opts, fragments):
    out = tmp_path / "t.json"
    code, stdout, err = run(capsys, "target", str(helix_json), *opts, "-o", str(out))
    one_line_error(code, err, *fragments)
    assert stdout == "" and not out.exists()


def test_help_shows_the_space_options_with_examples(capsys):
    for cmd in ("target", "fair"):
        code, out, _ = run(capsys, cmd, "--help")
        assert code == 0
        for opt in ("--torsion-constant T", "--torsion-polynomial DEG", "--torsion-smooth WINDOW", "--planar",
                    "--helix RADIUS,PITCH", "--torsion-weight W"):  # fmt: skip
            assert opt in out, (cmd, opt)
        assert f"\n  fairspline {cmd} helix.json --helix 2,3 " in out
    out = run(capsys, "analyze", "--help")[1]
    assert "fairspline analyze helix.json" in out and "max_abs_torsion" in out


# ---------------------------------------------------------------------- analyze
T_DENSE = np.linspace(0.0, 4 * np.pi, 161)
HELIX_DENSE = np.c_[R * np.cos(T_DENSE), R * np.sin(T_DENSE), C * T_DENSE]


def _exact_helix_file(tmp_path, name="exact.json", points=HELIX_DENSE):
    """A quintic within about 1e-10 of the helix everywhere, ends included: scipy's not-a-knot
    interpolant (the natural ends of fairspline's interpolate make kappa = 0 at the ends)."""
    from scipy.interpolate import make_interp_spline

    from fairspline import BSpline

    sp = make_interp_spline(np.linspace(0.0, 1.0, len(points)), points, k=5)
    out = tmp_path / name
    out.write_text(json_.dumps(json_.curve_to_dict(BSpline(sp.t, sp.c, 5), {})))
    return out


def test_analyze_json_of_a_helix_reports_its_torsion(capsys, tmp_path):
    exact = _exact_helix_file(tmp_path)
    code, out, err = run(capsys, "analyze", str(exact), "--json")
    assert code == 0, err
    d = json.loads(out)
    L = 4 * np.pi * np.sqrt(Q)
    assert d["dimension"] == 3 and d["perimeter"] == pytest.approx(L, rel=1e-6)
    assert d["max_abs_torsion"] == pytest.approx(TAU, rel=1e-4)
    assert d["max_curvature"] == pytest.approx(KAPPA, rel=1e-4) and d["min_curvature"] == pytest.approx(KAPPA, rel=1e-4)
    assert d["torsion_energy"] == pytest.approx(TAU**2 * L, rel=1e-4)  # ∫ tau² ds of a constant torsion
    assert d["n_torsion_sign_changes"] == 0 and d["torsion_sign_changes_s"] == [] and d["torsion_undefined_s"] == []
    assert d["n_inflections"] == 0 and d["planarity"] > 1.0  # two turns rise 2 pi: far from any plane
    code, text, _ = run(capsys, "analyze", str(exact))
    rows = dict(line.split("  ", 1) for line in text.splitlines())
    assert rows["curve"].endswith("space curve (3D)") and rows["torsion τ"].strip() == f"max |τ| {d['max_abs_torsion']:.6g}"
    assert rows["torsion sign changes"].strip() == "0" and rows["τ undefined"].strip() == "none"
    assert rows["zeros of κ"].strip() == "0" and "inflections" not in rows


def test_analyze_of_a_tilted_circle_finds_it_planar(capsys, tmp_path):
    a = np.linspace(0.0, 3.0, 15)
    u, v = np.array([1.0, 2.0, 2.0]) / 3, np.array([2.0, 1.0, -2.0]) / 3  # orthonormal, tilted
    pts = 7.0 * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v) + [3.0, -1.0, 4.0]
    d = json.loads(run(capsys, "analyze", str(_exact_helix_file(tmp_path, "circle.json", pts)), "--json")[1])
    assert d["dimension"] == 3 and d["planarity"] < 1e-9 and d["max_abs_torsion"] < 1e-6
    assert d["max_curvature"] == pytest.approx(1 / 7.0, rel=1e-4)


def test_analyze_reads_a_space_curve_from_a_cad_file(capsys, tmp_path):
    exact = _exact_helix_file(tmp_path)
    cad = tmp_path / "helix.3dm"
    assert run(capsys, "export", str(exact), "--to", "3dm", "-o", str(cad))[0] == 0
    a = json.loads(run(capsys, "analyze", str(exact), "--json")[1])
    b = json.loads(run(capsys, "analyze", str(cad), "--json")[1])
    assert b["dimension"] == 3 and b["perimeter"] == pytest.approx(a["perimeter"], rel=1e-9)
    assert b["max_abs_torsion"] == pytest.approx(a["max_abs_torsion"], rel=1e-6)


# ---------------------------------------------------------------------- fair
@pytest.fixture
def noisy_helix_json(tmp_path, capsys):
    t = np.linspace(0.0, 4 * np.pi, 25)
    pts = np.c_[R * np.cos(t), R * np.sin(t), C * t] + np.random.default_rng(3).normal(0.0, 0.01, (25, 3))
    p = tmp_path / "noisy.csv"
    p.write_text("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in pts.tolist()))
    out = tmp_path / "noisy.json"
    assert run(capsys, "interpolate", str(p), "-o", str(out))[0] == 0
    return out


def _measured(curve):
    import fairspline as fs

    pr = fs.space_profile(curve, samples=201)
    m = (pr.s_bar > 0.1) & (pr.s_bar < 0.9)
    return pr.kappa[m], pr.tau[m]


def test_fair_toward_a_helix_gives_its_curvature_and_torsion(capsys, tmp_path, noisy_helix_json):
    before_k, before_t = _measured(json_.read_curve_json(noisy_helix_json))
    assert np.max(np.abs(before_t / TAU - 1)) > 0.5  # the noise: torsion all over the place
    out = tmp_path / "faired.json"
    code, _, err = run(capsys, "fair", str(noisy_helix_json), "--helix", f"{R},{2 * np.pi * C}", "--samples", "41",
                       "-o", str(out))  # fmt: skip
    assert code == 0, err
    assert err.startswith("fair: converged after ") and "radius and torsion error rms" in err and "zeros of κ 0 -> 0" in err
    doc = json.loads(out.read_text())
    assert doc["meta"]["target"]["kind"] == "space" and doc["meta"]["status"] == "converged"
    k, t = _measured(json_.read_curve_json(out))
    assert np.max(np.abs(k / KAPPA - 1)) < 0.01 and np.max(np.abs(t / TAU - 1)) < 0.02
    # the same target from a file: the same curve
    target = tmp_path / "helix_target.json"
    assert run(capsys, "target", str(noisy_helix_json), "--helix", f"{R},{2 * np.pi * C}", "-o", str(target))[0] == 0
    again = tmp_path / "again.json"
    assert run(capsys, "fair", str(noisy_helix_json), "--target", str(target), "--samples", "41", "-o", str(again))[0] == 0
    assert np.array_equal(json_.read_curve_json(again).control_points, json_.read_curve_json(out).control_points)


def test_fair_with_a_torsion_target_alone_leaves_the_curvature_free(capsys, tmp_path, noisy_helix_json):
    out = tmp_path / "tau.json"
    code, _, err = run(capsys, "fair", str(noisy_helix_json), "--torsion-constant", repr(TAU), "--samples", "41",
                       "-o", str(out))  # fmt: skip
    assert code == 0, err
    doc = json.loads(out.read_text())
    assert doc["meta"]["target"]["curvature"] is None and doc["meta"]["target"]["torsion"]["coefficients"] == [TAU]
    _, t = _measured(json_.read_curve_json(out))
    assert np.max(np.abs(t / TAU - 1)) < 0.03


def test_automatic_fairing_of_a_space_curve_stays_within_the_tolerance(capsys, tmp_path):
    from reference import hausdorff

    t = np.linspace(0.0, 2 * np.pi, 13)  # one turn: automatic fairing tries ~50 weights
    pts = np.c_[R * np.cos(t), R * np.sin(t), C * t] + np.random.default_rng(3).normal(0.0, 0.01, (13, 3))
    xyz = tmp_path / "turn.xyz"
    xyz.write_text("".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in pts.tolist()))
    curve, out = tmp_path / "turn.json", tmp_path / "auto.json"
    assert run(capsys, "interpolate", str(xyz), "-o", str(curve))[0] == 0
    code, _, err = run(capsys, "fair", str(curve), "--tolerance", "0.1", "--points", str(xyz), "-o", str(out))
    assert code == 0, err
    before, after = json_.read_curve_json(curve), json_.read_curve_json(out)
    assert after.dimension == 3 and hausdorff(before, after) <= 0.1 * (1 + 1e-6)  # measured independently
    doc = json.loads(out.read_text())
    assert doc["meta"]["automatic"] is True and doc["meta"]["extrema_after"] < doc["meta"]["extrema_before"]
    assert "(tolerance 0.1)" in err and "zeros of κ" in err and "inflections" not in err

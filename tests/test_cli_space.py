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

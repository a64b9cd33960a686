"""Chord-length knots by default, and what a gradient vector means on them: the knots a points
file names for its gradients (CSV, whitespace and JSON), the command line's choice and warning,
the gradient-scale warning, and the batch's choice per source."""

import json
import warnings

import numpy as np
import pytest
from cli_helpers import run
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import io as fio
from fairspline.demo._data import data_path
from fairspline.errors import FormatError, GradientScaleWarning, ParametrizationWarning
from fairspline.io.csv_ import format_points_csv, parse_points_csv

NATURAL = ([(2, 0.0), (4, 0.0)], [(2, 0.0), (4, 0.0)])
P = np.array([[0.0, 0.0], [1.0, 3.0], [2.0, 3.5], [6.0, 4.0], [7.0, 1.0], [7.5, -2.0]])


def _perimeter(path):
    doc = json.loads(path.read_text())
    c = fs.BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])
    return fs.geometry.arc_length(c)


def test_the_default_knots_are_chord_length_as_scipy_with_cumulative_chords():
    x = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))]
    ref = make_interp_spline(x, P, k=5, bc_type=NATURAL)
    r = fs.interpolate(P)
    assert r.parametrization == "chord"
    np.testing.assert_allclose(r.params, x, rtol=0, atol=1e-12)
    t = np.linspace(0, x[-1], 301)
    assert np.abs(r.curve.evaluate(t) - ref(t)).max() < 1e-12 * np.ptp(P)
    # the paper's uniform knots by name: scipy on t = i
    u = fs.interpolate(P, parametrization="uniform")
    ti = np.linspace(0, len(P) - 1, 301)
    assert np.abs(u.curve.evaluate(ti) - make_interp_spline(np.arange(len(P)), P, k=5, bc_type=NATURAL)(ti)).max() < 1e-12 * np.ptp(P)
    # fit and the gradient estimate follow the same default
    g = np.gradient(P, x, axis=0)
    assert fs.fit(P, g).parametrization == "chord"
    np.testing.assert_allclose(fs.estimate_gradients(P), fs.estimate_gradients(P, parametrization="chord"))


def test_a_points_file_names_the_knots_of_its_gradients(tmp_path):
    text = "# fairspline.points parametrization=uniform\nx,y,dx,dy\n0,0,1,0\n1,1,,\n2,0,1,-1\n"
    ps = parse_points_csv(text)
    assert ps.parametrization == "uniform"
    assert parse_points_csv("x,y\n0,0\n1,1\n").parametrization is None
    # the writers keep it: CSV, JSON, and the whitespace reader reads the same comment
    again = parse_points_csv(format_points_csv(ps))
    assert again.parametrization == "uniform" and sorted(again.gradient_dict) == [0, 2]
    from fairspline.io.json_ import write_points_json

    write_points_json(ps, tmp_path / "p.json")
    assert json.loads((tmp_path / "p.json").read_text())["parametrization"] == "uniform"
    assert fio.read_input(tmp_path / "p.json", kind="points").parametrization == "uniform"
    (tmp_path / "p.txt").write_text("# parametrization=centripetal\n0 0 1 0\n1 1 1 0\n2 0 1 -1\n")
    assert fio.read_input(tmp_path / "p.txt", kind="points").parametrization == "centripetal"
    # a name that is not a knot spacing is refused naming the file and the line
    (tmp_path / "bad.csv").write_text("x,y\n# parametrization=arc\n0,0\n1,1\n")
    with pytest.raises(FormatError, match=r"bad\.csv:2.*parametrization must be one of uniform, chord, centripetal; got 'arc'"):
        fio.read_input(tmp_path / "bad.csv", kind="points")
    # and dedupe keeps it
    dup, _ = fio.dedupe_with_index(parse_points_csv("# parametrization=uniform\nx,y\n0,0\n0,0\n1,1\n"))
    assert dup.parametrization == "uniform"


def test_the_bundled_paper_figures_keep_their_uniform_gradients(tmp_path, capsys):
    # fillet7.csv (Fig. 5a): gradients |d| = 9.425 = the point spacing, dR/dt for t = index. Read on
    # chord knots they are 9.4x the speed and the curve loops; the file names uniform knots.
    fillet = data_path("fillet7.csv")
    assert fio.read_input(fillet, kind="points").parametrization == "uniform"
    ps = fio.read_input(fillet, kind="points")
    paper = fs.interpolate(ps.points, gradients=ps.gradient_dict, parametrization="uniform")
    code, _, err = run(capsys, *["interpolate", str(fillet), "-o", str(tmp_path / "f.json")])
    assert code == 0 and "warning" not in err
    assert _perimeter(tmp_path / "f.json") == pytest.approx(paper.perimeter, rel=1e-9)
    assert paper.perimeter == pytest.approx(56.93, abs=0.01)  # a 90° fillet of radius 12 between two lines
    # the user asks for chord knots: used as given, and said
    code, _, err = run(capsys, *["interpolate", str(fillet), "--parametrization", "chord", "-o", str(tmp_path / "c.json")])
    assert code == 0 and "gives its gradients as dR/dt for uniform knots" in err
    assert _perimeter(tmp_path / "c.json") > 5 * paper.perimeter  # the loop the warning is about
    # read as directions, the same file is fair on chord knots
    code, _, err = run(capsys, *["interpolate", str(fillet), "--parametrization", "chord", "--magnitude", "natural",
                        "-o", str(tmp_path / "d.json")])
    assert code == 0 and "warning" not in err
    assert _perimeter(tmp_path / "d.json") == pytest.approx(paper.perimeter, rel=0.02)
    # fit arch5.csv (Fig. 8): the ellipse arch of perimeter 229.07 (closed form below), not a loop
    arch = data_path("arch5.csv")
    code, _, err = run(capsys, *["fit", str(arch), "-o", str(tmp_path / "a.json")])
    th = np.radians(np.linspace(200, 340, 20001))
    ellipse = np.sum(np.hypot(np.diff(110 * np.cos(th)), np.diff(60 * np.sin(th))))
    assert code == 0 and _perimeter(tmp_path / "a.json") == pytest.approx(ellipse, rel=1e-3)


def test_gradients_three_times_off_the_spacing_are_flagged():
    # a 90° fillet: gradients of the right direction at twice, and at four times, the chord speed
    th = np.radians(np.linspace(0, 90, 7))
    pts = np.c_[12 * np.cos(th), 12 * np.sin(th)]
    t = fs.generation.parameters(pts)
    speed = np.linalg.norm(np.gradient(pts, t, axis=0), axis=1)
    tangent = np.c_[-np.sin(th), np.cos(th)]
    with warnings.catch_warnings():
        warnings.simplefilter("error", GradientScaleWarning)
        ok = fs.interpolate(pts, gradients={i: 2 * speed[i] * tangent[i] for i in (0, 1, 5, 6)})
    assert ok.suspicious_gradients.size == 0
    with pytest.warns(GradientScaleWarning, match=r"more than 3x off"):
        bad = fs.interpolate(pts, gradients={i: 4 * speed[i] * tangent[i] for i in (0, 1, 5, 6)})
    assert bad.suspicious_gradients.tolist() == [0, 1, 5, 6]


def test_the_batch_uses_chord_knots_for_data_and_centripetal_for_outline_samples():
    from fairspline.batch.pipeline import Options, run_parametrization

    opts = Options()
    assert opts.parametrization == "auto"
    assert run_parametrization(opts, {"sampled": False}) == "chord"
    assert run_parametrization(opts, {"sampled": True}) == "centripetal"
    assert run_parametrization(Options(parametrization="uniform"), {"sampled": True}) == "uniform"
    with pytest.raises(fs.errors.InvalidInputError, match="parametrization must be one of auto, chord"):
        Options(parametrization="arc").check()


def test_the_cli_warns_only_where_the_file_and_the_option_differ(tmp_path, capsys):
    f = tmp_path / "u.csv"
    f.write_text("# parametrization=uniform\nx,y,dx,dy\n0,0,0,5\n4,3,,\n8,4,,\n12,3,,\n16,0,0,-5\n")
    code, _, err = run(capsys, *["interpolate", str(f), "--parametrization", "uniform", "-o", str(tmp_path / "a.json")])
    assert code == 0 and "warning" not in err
    with pytest.warns(ParametrizationWarning, match="u.csv gives its gradients as dR/dt for uniform knots"):
        from fairspline.cli._shared import knot_spacing

        class Args:
            parametrization = "centripetal"

        assert knot_spacing(Args(), fio.read_input(f, kind="points"), str(f), exact_gradients=True) == "centripetal"

"""A fairing result that is worse than its input says so, and the README's G1 example makes the
curve better.

Oracles: inflections and the sign of the curvature counted on a dense parameter grid (20,001
points, independent of :mod:`fairspline.analysis`), the README's commands run as written.
"""

from pathlib import Path

import numpy as np
import pytest
from cli_helpers import run

import fairspline as fs
from fairspline import targets

DATA = Path(fs.__file__).parent / "data"


def _dense_kappa(curve):
    return fs.curvature(curve, np.linspace(*curve.domain, 20001))


def _sign_changes(kappa):
    """Sign changes of kappa among values clearly off zero (1e-6 of the largest |kappa|)."""
    s = np.sign(kappa[np.abs(kappa) > 1e-6 * np.abs(kappa).max()])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def _readme_curve():
    """``fairspline interpolate logspiral.csv`` and ``target curve.json --polynomial 2``."""
    curve = fs.interpolate(fs.io.read_points(DATA / "logspiral.csv").points).curve
    return curve, targets.polynomial_fit(curve, 2)


def test_readme_g1_example_makes_the_curve_better_on_every_printed_measure():
    curve, target = _readme_curve()
    assert _sign_changes(_dense_kappa(curve)) == 0
    res = fs.fair(curve, target, ends="G1")
    kappa = _dense_kappa(res.curve)
    # no hook at the ends: the curvature keeps its sign (it fell to -41 with a free end speed)
    assert _sign_changes(kappa) == 0 and kappa.min() > 0
    assert res.rms_relative_error < res.initial.rms_relative_error
    assert res.max_relative_error < res.initial.max_relative_error
    assert res.extrema_after <= res.extrema_before and res.inflections_after <= res.inflections_before
    assert res.warnings == ()
    # G1 still: the end points and the tangent directions stay
    for t in curve.domain:
        assert np.allclose(res.curve.evaluate(t), curve.evaluate(t), atol=1e-9)
        d0, d1 = curve.evaluate(t, 1).ravel(), res.curve.evaluate(t, 1).ravel()
        assert abs(d0[0] * d1[1] - d0[1] * d1[0]) <= 1e-9 * np.hypot(*d0) * np.hypot(*d1) and d0 @ d1 > 0


def test_readme_commands_with_g1_exit_0_without_a_warning(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run(capsys, "demo", "--data", ".")[0] == 0
    assert run(capsys, "interpolate", "logspiral.csv", "-o", "curve.json")[0] == 0
    assert run(capsys, "target", "curve.json", "--polynomial", "2", "-o", "target.json")[0] == 0
    code, _, err = run(capsys, "fair", "curve.json", "--target", "target.json", "--ends", "G1", "-o", "faired.json")
    assert code == 0, err
    assert "warning" not in err and "inflections 0 -> 0" in err
    faired = fs.io.read_curve("faired.json")
    assert _dense_kappa(faired).min() > 0


def _spiral():
    a = np.linspace(0.0, 1.2, 10)
    r = 10 * np.exp(0.3 * a)
    return fs.interpolate(np.c_[r * np.cos(a), r * np.sin(a)], gradients="auto").curve


#: A curvature target through zero: the curve must get an inflection to follow it.
_THROUGH_ZERO = [0.08, -0.16]


def test_a_result_that_adds_an_inflection_says_so():
    curve = _spiral()
    res = fs.fair(curve, targets.polynomial(_THROUGH_ZERO, space="curvature"))
    before, after = _sign_changes(_dense_kappa(curve)), _sign_changes(_dense_kappa(res.curve))
    assert (before, after) == (0, 1)
    said = f"1 inflection added ({before} -> {after})"
    assert said in res.warnings
    assert res.message.startswith(res.reason) and f"warning: {said}" in res.message
    assert res.summary.endswith(f"warning: {'; '.join(res.warnings)}") and f"inflections {before} -> {after}" in res.summary


def test_fair_command_prints_the_warning_and_exits_0(capsys, tmp_path):
    path = tmp_path / "c.json"
    fs.io.write_curve(_spiral(), path)
    out = tmp_path / "o.json"
    code, _, err = run(capsys, "fair", path, "--coefficients", *map(str, _THROUGH_ZERO), "--space", "curvature", "-o", out)
    assert code == 0, err
    lines = err.strip().splitlines()
    assert lines[-1].startswith("fair: warning: ") and "1 inflection added (0 -> 1)" in lines[-1]
    assert _sign_changes(_dense_kappa(fs.io.read_curve(out))) == 1


@pytest.mark.parametrize("ends", ["G0", "G1"])
def test_a_better_result_has_no_warning(ends):
    curve, target = _readme_curve()
    res = fs.fair(curve, target, ends=ends)
    assert res.warnings == () and "warning" not in res.summary and res.message == res.reason

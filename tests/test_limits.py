"""Limits that hold on every path: degree, knot multiplicity (connected curves), samples,
control points and max_iterations, each checked at the entry point with one rule and one message."""

from __future__ import annotations

import numpy as np
import pytest

import fairspline as fs
from fairspline import BSpline, _backend
from fairspline.errors import FormatError, InvalidInputError


def _wave(n: int = 12) -> BSpline:
    x = np.arange(float(n))
    return BSpline.uniform(np.c_[x, np.sin(x)])


# ---------------------------------------------------------------------- degree
@pytest.mark.parametrize("backend", ["rust", "numpy"] if _backend.core is not None else ["numpy"])
@pytest.mark.parametrize("degree", [16, 25, 40])
def test_degree_above_the_supported_range_is_refused_at_construction(backend, degree):
    rng = np.random.default_rng(0)
    cp = rng.random((degree + 12, 2))
    with _backend.use(backend):
        with pytest.raises(InvalidInputError, match=rf"degree must be 1 to MAX_DEGREE = 15 .*; got {degree}$"):
            BSpline.uniform(cp, degree=degree)
        knots = np.arange(float(cp.shape[0] + degree + 1))
        with pytest.raises(InvalidInputError, match=rf"degree must be 1 to MAX_DEGREE = 15 .*; got {degree}$"):
            BSpline(knots, cp, degree)


@pytest.mark.parametrize("backend", ["rust", "numpy"] if _backend.core is not None else ["numpy"])
def test_highest_supported_degree_computes_on_both_backends(backend):
    from fairspline.bspline import MAX_DEGREE

    cp = np.random.default_rng(0).random((MAX_DEGREE + 12, 2))
    with _backend.use(backend):
        a = fs.analyze(BSpline.uniform(cp, degree=MAX_DEGREE))
    assert np.isfinite(a.perimeter)


def test_degree_zero_is_refused():
    with pytest.raises(InvalidInputError, match=r"degree must be >= 1; got 0$"):
        BSpline(np.arange(4.0), np.zeros((3, 2)), 0)


def test_json_reader_refuses_the_same_degrees():
    from fairspline.bspline import MAX_DEGREE
    from fairspline.io import json_

    assert json_.MAX_DEGREE == MAX_DEGREE == 15
    with pytest.raises(FormatError, match="degree must be at most 15; got 16"):
        json_.check_curve_numbers(np.arange(40.0), np.zeros((23, 2)), 16)


# ---------------------------------------------------------------------- connected curves
_GAP_KNOTS = np.concatenate([np.zeros(6), np.full(6, 1.0), np.full(6, 2.0)])
_GAP_CP = np.array([[0, 0], [0.2, 0.3], [0.4, 0.5], [0.6, 0.5], [0.8, 0.3], [1, 0],
                    [1, 1.05], [1.2, 1.3], [1.4, 1.5], [1.6, 1.5], [1.8, 1.3], [2, 1.05]], dtype=float)
_GAP_RULE = r"knots must repeat an interior value at most degree = 5 times .*; got 1\.0 6 times$"


@pytest.mark.parametrize("backend", ["rust", "numpy"] if _backend.core is not None else ["numpy"])
def test_interior_multiplicity_above_the_degree_is_refused(backend):
    with _backend.use(backend), pytest.raises(InvalidInputError, match=_GAP_RULE):
        BSpline(_GAP_KNOTS, _GAP_CP, 5)
    # multiplicity 5 (= degree) is a connected curve with a possible corner: accepted
    knots = np.concatenate([np.zeros(6), np.full(5, 1.0), np.full(6, 2.0)])
    BSpline(knots, _GAP_CP[:11], 5)


def test_json_curve_with_a_gap_is_refused_by_analyze(tmp_path, capsys):
    import json

    from fairspline.cli import main

    path = tmp_path / "gap.json"
    path.write_text(json.dumps({"format": "fairspline.curve", "version": 1, "degree": 5,
                                "knots": _GAP_KNOTS.tolist(), "control_points": _GAP_CP.tolist()}))
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "knots must repeat an interior value at most degree = 5 times" in err[0]


def _whole_and_part() -> tuple[BSpline, BSpline]:
    # the part is the whole's first three spans exactly (shared floating uniform knots): every
    # point of the part lies on the whole (one way 0), the whole's last spans are far from it
    x = np.arange(12.0)
    cp = np.c_[x, 0.1 * np.sin(x)]
    return BSpline.uniform(cp), BSpline.uniform(cp[:8])


def test_deviation_on_every_fairing_path_is_measured_both_ways():
    from fairspline import analysis, autofair, fairing

    whole, part = _whole_and_part()
    gap = float(np.linalg.norm(whole.evaluate(whole.domain[1]) - part.evaluate(part.domain[1])))
    assert gap > 3.5
    one_way = analysis.point_distances(part.evaluate(np.linspace(*part.domain, 50)), whole).max()
    assert one_way < 1e-9  # a one-sided measure would call the part a perfect match
    for measured in (
        analysis.deviation(part, whole),
        analysis.deviation(whole, part),
        fairing.measured_deviation(part, whole),  # the target path and FairingResult.max_deviation
        autofair._Search(whole, 0.05, "G0", None, None).measure(part, 8),  # the automatic path
    ):
        assert measured == pytest.approx(gap, rel=1e-6)


# ---------------------------------------------------------------------- samples
_TOO_MANY = r"samples must be <= (MAX_SAMPLES = 10000000 \(the sample limit\)|\d+ per span \(MAX_SAMPLES = 10000000 in all, the sample limit, over \d+ spans\)); got 1000000000$"


def _sample_paths():
    from matplotlib.figure import Figure

    from fairspline import analysis, plot, targets

    c = _wave()
    return {
        "fair with a target": lambda: fs.fair(c, targets.arc(20.0), samples=10**9),
        "fair automatic": lambda: fs.fair(c, tolerance=0.05, samples=10**9),
        "analyze": lambda: fs.analyze(c, samples=10**9),
        "profile": lambda: fs.profile(c, 10**9),
        "log_curvature_graph": lambda: analysis.log_curvature_graph(c, samples=10**9),
        "deviation": lambda: analysis.deviation(c, c, samples=10**9),
        "point_distances": lambda: analysis.point_distances([[0.0, 0.0]], c, samples=10**9),
        "polynomial_fit": lambda: targets.polynomial_fit(c, 1, samples=10**9),
        "smoothed": lambda: targets.smoothed(c, 3, samples=10**9),
        "plot_curve": lambda: plot.plot_curve(c, Figure().subplots(), samples=10**9),
        "plot_distribution": lambda: plot.plot_distribution(c, "radius", ax=Figure().subplots(), samples=10**9),
    }


@pytest.mark.parametrize("path", list(_sample_paths()))
def test_one_sample_limit_on_every_path_before_any_work(path):
    import time

    call = _sample_paths()[path]
    start = time.perf_counter()
    with pytest.raises(InvalidInputError, match=_TOO_MANY):
        call()
    assert time.perf_counter() - start < 2.0  # refused up front, not after sampling


def test_samples_per_span_count_against_the_limit_in_all():
    from fairspline._validate import MAX_SAMPLES

    c = _wave()  # 7 spans
    per_span = MAX_SAMPLES // c.n_segments
    with pytest.raises(InvalidInputError, match=rf"samples must be <= {per_span} per span .*over 7 spans\); got {per_span + 1}$"):
        fs.analyze(c, samples=per_span + 1)


def test_cli_samples_limit_exits_2_with_the_same_line(tmp_path, capsys):
    from fairspline.cli import main
    from fairspline.io import write_curve

    path = tmp_path / "c.json"
    write_curve(_wave(), path)
    for argv in (["fair", str(path), "--arc", "20", "--samples", "1000000000", "-o", str(tmp_path / "a.json")],
                 ["fair", str(path), "--tolerance", "0.05", "--samples", "1000000000", "-o", str(tmp_path / "b.json")]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "MAX_SAMPLES = 10000000 (the sample limit); got 1000000000" in err[0], err


# ---------------------------------------------------------------------- max_iterations
def test_max_iterations_zero_returns_the_input_on_both_paths():
    from fairspline import targets

    c = _wave()
    for result in (fs.fair(c, targets.arc(20.0), max_iterations=0), fs.fair(c, tolerance=0.05, max_iterations=0)):
        assert result.status == "max_iterations"
        assert result.reason.startswith("stopped after max_iterations = 0")
        assert not result.converged and result.iterations == 0
        assert np.array_equal(result.curve.control_points, c.control_points)
        assert result.max_deviation == 0.0


def test_automatic_max_iterations_bounds_the_search_rounds():
    c = _wave()
    full = fs.fair(c, tolerance=0.05)
    assert full.status == "converged"
    one = fs.fair(c, tolerance=0.05, max_iterations=1)
    assert one.status == "max_iterations" and "max_iterations = 1 rounds" in one.reason
    assert 0 < one.iterations < full.iterations and one.max_deviation <= 0.05 * (1 + 1e-9)
    # six rounds are the whole method: the budget then changes nothing
    six = fs.fair(c, tolerance=0.05, max_iterations=6)
    assert six.status == "converged" and np.array_equal(six.curve.control_points, full.curve.control_points)


# ---------------------------------------------------------------------- control points
def test_control_point_limit_is_stated_and_can_be_raised(monkeypatch):
    from fairspline.bspline import MAX_CONTROL_POINTS, curve_limits

    assert MAX_CONTROL_POINTS == curve_limits.max_control_points == 100_000
    monkeypatch.setattr(curve_limits, "max_control_points", 10)
    cp = np.c_[np.arange(11.0), np.zeros(11)]
    for backend in ["rust", "numpy"] if _backend.core is not None else ["numpy"]:
        with _backend.use(backend), pytest.raises(
            InvalidInputError,
            match=r"control_points must number at most 10 \(the control-point limit; "
                  r"fairspline\.bspline\.curve_limits\.max_control_points or --max-control-points raises it\); got 11$"):
            BSpline.uniform(cp)
    curve_limits.max_control_points = 11
    assert BSpline.uniform(cp).n_control_points == 11


def test_json_curve_over_the_default_limit_is_refused(tmp_path):
    import json

    from fairspline import io as fio

    n = 100_001
    path = tmp_path / "big.json"
    path.write_text(json.dumps({"format": "fairspline.curve", "version": 1, "degree": 5,
                                "knots": list(range(-5, n + 1)), "control_points": [[i, 0] for i in range(n)]}))
    with pytest.raises(FormatError, match=r"control_points must number at most 100000 .*--max-control-points raises it\); got 100001$"):
        fio.read_input(str(path), kind="curve", name="CURVE")


def test_cli_max_control_points_option(tmp_path, capsys, monkeypatch):
    from fairspline.bspline import curve_limits
    from fairspline.cli import main
    from fairspline.io import write_curve

    monkeypatch.setattr(curve_limits, "max_control_points", curve_limits.max_control_points)  # restored after
    path = tmp_path / "c.json"
    write_curve(_wave(), path)  # 12 control points
    for argv in (["analyze", str(path), "--max-control-points", "11"], ["--max-control-points", "11", "analyze", str(path)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "control_points must number at most 11 (the control-point limit;" in err[0], err
    assert main(["analyze", str(path), "--max-control-points", "12"]) == 0

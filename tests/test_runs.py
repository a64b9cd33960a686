"""Splitting outlines at corners, and curves at their breaks (fairspline.runs)."""

import numpy as np
import pytest

import fairspline as fs
from fairspline import BSpline, targets
from fairspline.errors import InvalidInputError
from fairspline.runs import (
    CurveRun,
    Join,
    corner_indices,
    curve_breaks,
    join_runs,
    measure_join,
    split_at_corners,
    split_curve,
    sub_curve,
    turning_angles,
)


def _square(per_side=5):
    """A square's outline, counter-clockwise from (0, 0), ``per_side`` edges per side."""
    t = np.linspace(0.0, 1.0, per_side, endpoint=False)
    sides = [np.c_[t, 0 * t], np.c_[1 + 0 * t, t], np.c_[1 - t, 1 + 0 * t], np.c_[0 * t, 1 - t]]
    return np.vstack(sides)


def _circle(m=40):
    a = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
    return np.c_[np.cos(a), np.sin(a)]


def _d_shape():
    """Half a circle (right) closed by its diameter (left): corners at (0, ±1)."""
    a = np.linspace(-np.pi / 2, np.pi / 2, 31)
    arc = np.c_[np.cos(a), np.sin(a)]
    stem = np.c_[np.zeros(9), np.linspace(1, -1, 11)[1:-1]]
    return np.vstack([arc, stem])


def _shares_corners(runs, closed):
    pairs = list(zip(runs[:-1], runs[1:])) + ([(runs[-1], runs[0])] if closed else [])
    return all(np.array_equal(a[-1], b[0]) for a, b in pairs)


def test_square_outline_gives_four_straight_runs():
    sq = _square()
    runs = split_at_corners(sq, angle=10, closed=True)
    assert len(runs) == 4
    assert [len(r) for r in runs] == [6, 6, 6, 6]
    assert _shares_corners(runs, closed=True)
    corners = {tuple(r[0]) for r in runs}
    assert corners == {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}
    for r in runs:  # each run is straight: one coordinate constant
        assert np.ptp(r[:, 0]) == 0 or np.ptp(r[:, 1]) == 0


def test_a_run_wraps_over_the_start_of_a_closed_outline():
    sq = np.roll(_square(), 2, axis=0)  # the outline now starts in the middle of a side
    runs = split_at_corners(sq, closed=True)
    assert len(runs) == 4
    wrapped = runs[-1]
    assert wrapped[0].tolist() == [0.0, 1.0] and wrapped[-1].tolist() == [0.0, 0.0]
    assert len(wrapped) == 6 and np.all(wrapped[:, 0] == 0.0)


def test_the_same_square_open_is_split_only_inside():
    runs = split_at_corners(_square(), closed=False)
    # corners at indices 5, 10, 15: the open polyline does not turn at its own ends
    assert [len(r) for r in runs] == [6, 6, 6, 5]
    assert _shares_corners(runs, closed=False)


def test_circle_polygon_is_one_closed_run():
    c = _circle(40)  # turns 9 degrees per vertex
    runs = split_at_corners(c, angle=10, closed=True)
    assert len(runs) == 1
    run = runs[0]
    assert len(run) == 41 and np.array_equal(run[0], run[-1])
    # the documented way to fit it
    curve = fs.interpolate(run[:-1], closed=True).curve
    assert np.allclose(curve.evaluate(curve.domain[0]), c[0])
    # a coarser polygon turns more than the threshold everywhere
    assert len(split_at_corners(_circle(20), angle=10, closed=True)) == 20


def test_d_shape_gives_two_runs():
    runs = split_at_corners(_d_shape(), angle=10, closed=True)
    assert len(runs) == 2
    arc, stem = runs
    assert arc[0].tolist() == pytest.approx([0.0, -1.0]) and arc[-1].tolist() == pytest.approx([0.0, 1.0])
    assert len(arc) == 31 and len(stem) == 11
    assert np.allclose(stem[:, 0], 0.0)
    assert _shares_corners(runs, closed=True)


def test_consecutive_duplicates_are_dropped():
    sq = _square()
    doubled = np.repeat(sq, 2, axis=0)  # every point twice
    runs = split_at_corners(doubled, closed=True)
    assert [len(r) for r in runs] == [6, 6, 6, 6]
    for r in runs:
        assert np.all(np.linalg.norm(np.diff(r, axis=0), axis=1) > 0)
    # a closing point equal to the first is the same vertex
    closed_again = np.vstack([sq, sq[:1]])
    assert [len(r) for r in split_at_corners(closed_again, closed=True)] == [6, 6, 6, 6]
    assert corner_indices(doubled, closed=True).tolist() == [0, 10, 20, 30]


def test_short_runs_and_min_points():
    # a rectangle with two points on its long sides and none on the short ones
    p = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]], dtype=float)
    runs = split_at_corners(p, closed=True)
    assert [len(r) for r in runs] == [3, 2, 3, 2]  # 2-point runs are straight segments
    kept = split_at_corners(p, closed=True, min_points=3)
    assert [len(r) for r in kept] == [3, 3]
    # too few distinct points
    assert split_at_corners([[1, 1], [1, 1]]) == []
    assert [r.tolist() for r in split_at_corners([[0, 0], [1, 0]], closed=True)] == [[[0, 0], [1, 0]]]


def test_turning_angles_and_threshold():
    zigzag = np.array([[0, 0], [1, 0], [2, 0.2], [3, 0]], dtype=float)
    ang = turning_angles(zigzag)
    assert ang[0] == 0 and ang[-1] == 0
    assert ang[1] == pytest.approx(np.degrees(np.arctan(0.2)))
    assert len(split_at_corners(zigzag, angle=30)) == 1
    assert len(split_at_corners(zigzag, angle=10)) == 3


@pytest.mark.parametrize("bad", [-1, 180, float("nan"), "ten"])
def test_angle_must_be_valid(bad):
    with pytest.raises(InvalidInputError, match=r"angle must be a number of degrees in \[0, 180\); got"):
        split_at_corners(_square(), angle=bad)


def test_points_must_be_valid():
    with pytest.raises(InvalidInputError, match=r"points must have shape \(m, 2\) or \(m, 3\); got \(4,\)"):
        split_at_corners([0, 1, 2, 3])
    with pytest.raises(InvalidInputError, match="points must be finite"):
        split_at_corners([[0, 0], [np.nan, 1]])
    with pytest.raises(InvalidInputError, match="min_points must be an integer >= 2; got 1"):
        split_at_corners(_square(), min_points=1)


# ------------------------------------------------------------------------ curves at their breaks


def _rot(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _joined_curve(seed=3):
    """A noisy quintic on 8 spans whose knots 2, 4, 6 have multiplicity 5 (C0 in t), built so that
    the join at 2 is G1 (the right leg lengthened: same tangent, another curvature), at 4 G2 (plain
    knot insertion: the geometry is untouched) and at 6 a 35 degree corner (the right leg turned)."""
    rng = np.random.default_rng(seed)
    k = fs.uniform_clamped_knots(8, 5)
    n = len(k) - 6
    x = np.linspace(0, 16, n)
    c = BSpline(k, np.c_[x, 3 * np.sin(x / 2.5) + rng.normal(0, 0.15, n)], 5)
    for u in (2.0, 4.0, 6.0):
        c = c.insert_knot(u, 4)
    t, p = np.asarray(c.knots), np.array(c.control_points)
    j = int(np.searchsorted(t, 2.0)) - 1  # the control point at the join
    p[j + 1] = p[j] + 1.6 * (p[j + 1] - p[j])
    j = int(np.searchsorted(t, 6.0)) - 1
    p[j + 1] = p[j] + _rot(35) @ (p[j + 1] - p[j])
    return BSpline(t, p, 5)


def _measured(curve, u, h=1e-9):
    """The join at u measured on the curve itself, independently of fairspline.runs: points,
    unit tangents and signed curvatures at u - h and u + h (h relative to the domain)."""
    a, b = curve.domain
    t = np.array([u - h * (b - a), u + h * (b - a)])
    pts, d1 = curve.evaluate(t), curve.evaluate(t, 1)
    tan = d1 / np.linalg.norm(d1, axis=1)[:, None]
    angle = np.degrees(np.arccos(np.clip(tan[0] @ tan[1], -1, 1)))
    kappa = np.asarray(fs.curvature(curve, t))
    return float(np.linalg.norm(pts[1] - pts[0])), float(angle), kappa


def test_curve_breaks_are_the_knots_of_multiplicity_at_least_degree_minus_one():
    c = _joined_curve()
    assert curve_breaks(c).tolist() == [2.0, 4.0, 6.0]
    assert curve_breaks(c.insert_knot(3.0, 2)).tolist() == [2.0, 4.0, 6.0]  # multiplicity 3, C2: not a break
    assert curve_breaks(c.insert_knot(3.0, 3)).tolist() == [2.0, 3.0, 4.0, 6.0]  # multiplicity 4, C1
    assert curve_breaks(fs.interpolate(_circle(12)).curve).tolist() == []


def test_split_curve_names_the_joins_it_was_built_with():
    c = _joined_curve()
    runs = split_curve(c)
    assert [r.curve.domain for r in runs] == [(0.0, 2.0), (2.0, 4.0), (4.0, 6.0), (6.0, 8.0)]
    assert [r.end.kind for r in runs[:-1]] == ["G1", "G2", "G0"]
    assert runs[0].start is None and runs[-1].end is None  # an open curve's free ends
    assert [r.start for r in runs[1:]] == [r.end for r in runs[:-1]]
    g1, g2, g0 = (r.end for r in runs[:-1])
    assert g1.gap < 1e-13 and g1.angle < 1e-6 and abs(g1.curvature[0] - g1.curvature[1]) > 0.05
    assert g2.angle < 1e-6 and g2.curvature[0] == pytest.approx(g2.curvature[1], rel=1e-9)
    assert g0.angle == pytest.approx(35.0, abs=1e-9)
    # the runs are exact pieces of the curve, on its own parameter
    for r in runs:
        t = np.linspace(*r.curve.domain, 17)
        assert np.allclose(r.curve.evaluate(t), c.evaluate(t), rtol=0, atol=1e-12)
    assert join_runs([r.curve for r in runs]).allclose(c, 1e-12)
    assert [r.curve.domain for r in runs] == [x.domain for x in split_at_corners(c)]
    # the angle decides what a corner is
    assert [r.end.kind for r in split_curve(c, angle=40)[:-1]] == ["G1", "G2", "G1"]


def test_fairing_ends_keep_each_join():
    c = _joined_curve()
    runs = split_curve(c)
    assert [r.fairing_ends() for r in runs] == ["G1", "G2", "G2", "G1"]
    assert [r.fairing_ends(free="G2", corner="G0") for r in runs] == ["G2", "G2", "G2", "G2"]
    assert runs[3].fairing_ends(corner="G0") == "G0"
    free = CurveRun(c, None, None)
    assert free.fairing_ends("fixed-control-points") == "fixed-control-points"


def _fair_runs(runs, corner="G1"):
    out = []
    for r in runs:
        target = targets.from_options("smoothed", r.curve, window=5)
        out.append(fs.fair(r.curve, target, ends=r.fairing_ends(corner=corner), max_iterations=5).curve)
    return out


def test_faired_runs_reassembled_keep_g0_g1_g2_joins_as_they_were():
    c = _joined_curve()
    runs = split_curve(c)
    faired = _fair_runs(runs)
    result = join_runs(faired)
    assert result.domain == c.domain
    # the fairing did move the curve (the noise is smoothed) ...
    t = np.linspace(0, 8, 400)
    moved = np.linalg.norm(result.evaluate(t) - c.evaluate(t), axis=1).max()
    assert moved > 1e-3
    # the faired runs still meet: end points within rounding
    size = c.size()
    for x, y in zip(faired[:-1], faired[1:]):
        assert np.linalg.norm(x.evaluate(x.domain[1]) - y.evaluate(y.domain[0])) < 1e-12 * size
    # ... and the joins, measured on the reassembled curve at u -/+ 1e-9, are as they were (the
    # points there are about 4e-8 apart: the distance travelled in 2e-9 of the domain)
    near = 1e-6 * c.size()
    gap, angle, kappa = _measured(result, 2.0)  # G1: tangent continuous, curvature still jumps
    assert gap < near and angle < 1e-5 and abs(kappa[0] - kappa[1]) > 0.01
    gap, angle, kappa = _measured(result, 4.0)  # G2: curvature continuous too, and kept
    before = _measured(c, 4.0)[2]
    assert gap < near and angle < 1e-5
    assert kappa[0] == pytest.approx(kappa[1], rel=1e-5) and kappa[0] == pytest.approx(before[0], rel=1e-5)
    gap, angle, kappa = _measured(result, 6.0)  # a corner: still a corner, of the same angle
    assert gap < near and angle == pytest.approx(35.0, abs=1e-5)
    # with G0 at the corner the corner stays (positions meet) but its angle is free to change
    loose = join_runs(_fair_runs(runs, corner="G0"))
    gap, angle, _ = _measured(loose, 6.0)
    assert gap < near and angle > 1.0 and abs(angle - 35.0) > 1e-3


def test_fairing_the_curve_whole_breaks_its_g1_and_g2_joins():
    """Why curves are split: fair moves control points freely, so a join at a C0 knot is lost."""
    c = _joined_curve()
    whole = fs.fair(c, targets.from_options("smoothed", c, window=5), ends="G1", max_iterations=5).curve
    _, angle_g1, _ = _measured(whole, 2.0)
    _, angle_g2, kappa = _measured(whole, 4.0)
    assert angle_g1 > 1e-3 or angle_g2 > 1e-3 or abs(kappa[0] - kappa[1]) > 1e-3 * abs(kappa[0])


def test_closed_curve_seam_and_gaps():
    # a square's outline as one cubic with corners at full-multiplicity knots, closed
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], dtype=float)
    q = [corners[0]]
    for a, b in zip(corners[:-1], corners[1:]):
        q += [a + (b - a) / 3, a + 2 * (b - a) / 3, b]
    k = [0.0] * 4 + [v for v in (1.0, 2.0, 3.0) for _ in range(3)] + [4.0] * 4
    sq = BSpline(k, np.array(q), 3)
    runs = split_curve(sq)
    assert len(runs) == 4 and runs[0].start is runs[-1].end and runs[0].start.kind == "G0"
    assert all(r.start.kind == "G0" and r.start.angle == pytest.approx(90.0) for r in runs)
    assert split_curve(sq, closed=False)[0].start is None
    # a jump inside the curve (multiplicity degree + 1) would be two pieces: no BSpline is one,
    # and runs that do not meet are not joined into one
    kg = [0.0] * 4 + [1.0] * 4 + [2.0] * 4
    with pytest.raises(InvalidInputError, match="at most degree = 3 times"):
        BSpline(kg, [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [4, 1], [5, 1], [6, 1]], 3)
    left = BSpline([0.0] * 4 + [1.0] * 4, [[0, 0], [1, 0], [2, 0], [3, 0]], 3)
    right = BSpline([1.0] * 4 + [2.0] * 4, [[3, 1], [4, 1], [5, 1], [6, 1]], 3)
    with pytest.raises(InvalidInputError, match=r"curves must meet end to end .*got 1 between the end of curve 0"):
        join_runs([left, right])


def test_one_run_without_breaks_is_the_curve_itself():
    c = fs.interpolate(_circle(12)[:7]).curve
    (run,) = split_curve(c)
    assert run.curve is c and run.start is None and run.end is None
    loop = fs.interpolate(_circle(12), closed=True).curve
    (seam,) = split_curve(loop)
    assert seam.start is seam.end and seam.start.kind == "G2"  # a periodic curve's seam


def test_join_runs_of_separately_parametrized_runs_and_errors():
    pts = _square()
    runs = [fs.interpolate(r).curve for r in split_at_corners(pts, closed=True)]
    joined = join_runs(runs)
    assert joined.domain == (0.0, sum(r.domain[1] - r.domain[0] for r in runs))
    assert np.allclose(joined.evaluate(joined.breakpoints[[0, -1]]), [[0, 0], [0, 0]])
    assert [j.kind for j in (r.end for r in split_curve(joined)[:-1])] == ["G0", "G0", "G0"]
    with pytest.raises(InvalidInputError, match="curves must hold at least one curve; got none"):
        join_runs([])
    with pytest.raises(InvalidInputError, match=r"curves must all have the same degree and dimension; got"):
        join_runs([runs[0], BSpline([0, 0, 1, 1], [[0, 0], [1, 1]], 1)])
    with pytest.raises(InvalidInputError, match="curve must be a fairspline BSpline; got list"):
        split_curve([[0, 0], [1, 1]])
    with pytest.raises(InvalidInputError, match="gap must be a non-negative number; got -1"):
        split_curve(runs[0], gap=-1)
    with pytest.raises(InvalidInputError, match="start and end must be knot values with start < end; got 0.5 and 1"):
        sub_curve(runs[0], 0.5, 1)
    assert isinstance(measure_join(runs[0], runs[1]), Join)


def test_top_level_split_at_corners():
    assert fs.split_at_corners is split_at_corners
    assert "split_at_corners" in fs.__all__
    assert len(fs.split_at_corners(_square(), closed=True)) == 4
    assert len(fs.split_at_corners(_joined_curve())) == 4

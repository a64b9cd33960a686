"""Splitting outlines at corners (fairspline.runs)."""

import numpy as np
import pytest

import fairspline as fs
from fairspline.errors import InvalidInputError
from fairspline.runs import corner_indices, split_at_corners, turning_angles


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

"""Targets (paper §4, Eq. 16): formulas, fits, smoothing and the target JSON."""

import json

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import targets
from fairspline.errors import FormatError, InvalidInputError


def natural(points):
    """Natural-end quintic interpolation via scipy (SPEC §4: equals fs.interpolate)."""
    p = np.asarray(points, float)
    sp = make_interp_spline(np.arange(len(p)), p, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def spiral_points(m=12, r0=10.0, b=0.25, span=2.0, clockwise=False):
    a = np.linspace(0.0, span, m)
    r = r0 * np.exp(b * a)
    p = np.c_[r * np.cos(a), r * np.sin(a)]
    if clockwise:
        p[:, 1] *= -1
    return p


# ---------------------------------------------------------------------- formulas
def test_polynomial_evaluates_ascending_coefficients():
    t = targets.polynomial([3.0, -1.0, 2.0])
    s = np.linspace(0, 1, 7)
    np.testing.assert_allclose(t.radius(s), 3 - s + 2 * s**2, rtol=1e-15)
    np.testing.assert_allclose(t.curvature(s), 1 / (3 - s + 2 * s**2), rtol=1e-15)
    assert isinstance(t.radius(0.25), float)


def test_curvature_space_target_has_infinite_radius_at_zero_curvature():
    t = targets.polynomial([-0.1, 0.2], space="curvature")
    assert t.radius(0.5) == np.inf
    assert t.radius(1.0) == pytest.approx(10.0)
    assert t.curvature(0.0) == pytest.approx(-0.1)


def test_arc_clothoid_log_aesthetic_closed_forms():
    assert targets.arc(-7.5).radius(0.3) == -7.5
    c = targets.clothoid(0.1, 0.3)
    np.testing.assert_allclose(c.curvature([0, 0.5, 1]), [0.1, 0.2, 0.3])
    # alpha = 1: rho linear (log spiral); alpha = -1: kappa linear (clothoid); alpha = 0: geometric
    np.testing.assert_allclose(targets.log_aesthetic(1, 10, 30).radius([0, 0.25, 1]), [10, 15, 30])
    np.testing.assert_allclose(
        targets.log_aesthetic(-1, 10, 40).curvature([0, 0.5, 1]), [0.1, 0.0625, 0.025], rtol=1e-14
    )
    np.testing.assert_allclose(targets.log_aesthetic(0, 10, 40).radius([0, 0.5, 1]), [10, 20, 40], rtol=1e-14)
    # the logarithmic curvature graph log(rho |ds/drho|) vs log(rho) has slope alpha
    t = targets.log_aesthetic(2.0, 5.0, 50.0)
    s = np.linspace(0.05, 0.95, 50)
    rho = t.radius(s)
    h = 1e-6
    drho = (t.radius(s + h) - t.radius(s - h)) / (2 * h)
    slope = np.polyfit(np.log(rho), np.log(rho / np.abs(drho)), 1)[0]
    assert slope == pytest.approx(2.0, abs=1e-3)
    assert targets.log_aesthetic(1, -10, -30).radius(0.5) == pytest.approx(-20)


def test_from_samples_interpolates_linearly():
    t = targets.from_samples([0, 0.5, 1], [10, 20, 40])
    np.testing.assert_allclose(t.radius([0.25, 0.75]), [15, 30])
    k = targets.from_samples([0, 1], curvature=[0.0, 0.2])
    assert k.space == "curvature" and k.curvature(0.5) == pytest.approx(0.1)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: targets.from_samples([0, 1], [1, 2], curvature=[1, 2]), "exactly one"),
        (lambda: targets.from_samples([0.5, 0.2], [1, 2]), "s_bar must increase"),
        (lambda: targets.arc(0), "radius must be finite and non-zero"),
        (lambda: targets.log_aesthetic(1, 10, -5), "same sign"),
        (lambda: targets.polynomial([1.0], space="area"), "space must be one of"),
        (lambda: targets.polynomial([1.0]).radius(1.5), "s_bar must lie in"),
        (lambda: targets.polynomial([np.nan]), "coefficients must be finite"),
        (lambda: targets.Target("spline"), "kind must be one of"),
    ],
    ids=["both", "decreasing", "zero-arc", "sign", "space", "s-range", "nan", "kind"],
)
def test_bad_input_raises_invalid_input(call, match):
    with pytest.raises(InvalidInputError, match=match):
        call()


# ---------------------------------------------------------------------- JSON
@pytest.mark.parametrize(
    "target",
    [
        targets.polynomial([1.0, 2.0, 3.0]),
        targets.polynomial([0.1, -0.2], space="curvature"),
        targets.arc(12.0),
        targets.clothoid(0.01, -0.02),
        targets.log_aesthetic(0.5, 3.0, 9.0),
        targets.from_samples([0.0, 0.3, 1.0], [5.0, 6.0, 9.0]),
    ],
    ids=["poly", "poly-k", "arc", "clothoid", "lac", "samples"],
)
def test_json_round_trip(target):
    d = json.loads(json.dumps(target.to_dict()))
    assert d["format"] == "fairspline.target" and d["version"] == 1 and d["kind"] == target.kind
    back = targets.Target.from_dict(d)
    s = np.linspace(0, 1, 9)
    np.testing.assert_array_equal(back.curvature(s), target.curvature(s))
    assert back.space == target.space


def test_json_round_trip_through_the_io_layer(tmp_path):
    from fairspline.io import json_

    t = targets.polynomial([4.0, 5.0])
    json_.write_target_json(t, tmp_path / "t.json")
    back = json_.read_target_json(tmp_path / "t.json")
    np.testing.assert_array_equal(back.parameters, t.parameters)


@pytest.mark.parametrize(
    "patch, field",
    [
        ({"format": "fairspline.curve"}, "format"),
        ({"version": 2}, "version"),
        ({"kind": "nurbs"}, "kind"),
        ({"coefficients": []}, "coefficients"),
        ({"coefficients": ["a"]}, "coefficients"),
        ({"space": "length"}, "space"),
    ],
    ids=["format", "future-version", "kind", "empty", "strings", "space"],
)
def test_from_dict_rejects_with_format_error_naming_the_field(patch, field):
    d = targets.polynomial([1.0, 2.0]).to_dict()
    d.update(patch)
    with pytest.raises(FormatError) as info:
        targets.Target.from_dict(d)
    assert info.value.field == field


def test_from_dict_missing_field():
    d = {"format": "fairspline.target", "version": 1, "kind": "arc"}
    with pytest.raises(FormatError, match="radius must be present") as info:
        targets.Target.from_dict(d)
    assert info.value.field == "radius"


# ---------------------------------------------------------------------- fits
@pytest.mark.parametrize("degree", [1, 2, 3])
def test_polynomial_fit_matches_numpy_lstsq_on_uncapped_stations(degree):
    c = natural(spiral_points())
    prof = fs.profile(c, 151)
    for weighting in ("uniform", "relative"):
        t = targets.polynomial_fit(c, degree, samples=151, weighting=weighting)
        keep = ~prof.capped
        x, y = prof.s_bar[keep], prof.radius[keep]
        w = np.ones_like(y) if weighting == "uniform" else 1 / np.abs(y)
        a = np.vander(x, degree + 1, increasing=True)
        coef = np.linalg.lstsq(a * w[:, None], y * w, rcond=None)[0]
        np.testing.assert_allclose(t.parameters, coef, rtol=1e-8, atol=1e-8 * np.abs(coef).max())
        assert t.kind == "polynomial" and t.space == "radius"


def test_polynomial_fit_leaves_capped_natural_ends_out():
    # kappa = 0 at natural ends: the capped stations there must not drag the fit to the cap.
    c = natural(spiral_points())
    t = targets.polynomial_fit(c, 1, weighting="uniform")
    assert np.all(np.abs(t.radius(np.linspace(0, 1, 11))) < 40)  # the curve's radii are 10..25


def test_curvature_fit_is_plain_least_squares_over_all_stations():
    a = np.linspace(0, 2.0, 15)
    c = natural(np.c_[8 * np.cos(a), 8 * np.sin(a)])
    prof = fs.profile(c, 121)
    t = targets.polynomial_fit(c, 2, space="curvature", samples=121)
    oracle = np.polyfit(prof.s_bar, prof.kappa, 2)[::-1]  # numpy orders by descending power
    np.testing.assert_allclose(t.parameters, oracle, rtol=1e-9, atol=1e-12)
    # an arc's quadratic fit is near 1 / 8 in the middle (natural ends pull the ends to 0)
    assert t.curvature(0.5) == pytest.approx(1 / 8, rel=0.1)


def test_explicit_radius_fit_across_an_inflection_is_refused_with_a_hint():
    x = np.linspace(-2, 2, 11)
    c = natural(np.c_[10 * x, 10 * np.sin(x)])  # an S curve
    with pytest.raises(InvalidInputError, match="inflection.*space='curvature'"):
        targets.polynomial_fit(c, 2, space="radius")
    with pytest.raises(InvalidInputError, match="inflection"):
        targets.smoothed(c, 3, 1, space="radius")
    t = targets.polynomial_fit(c, 3, space="curvature")
    k = t.curvature(np.array([0.1, 0.9]))
    assert k[0] * k[1] < 0  # the curvature fit keeps the sign change


def test_polynomial_fit_bad_degree():
    c = natural(spiral_points())
    with pytest.raises(InvalidInputError, match="degree must be <= 3"):
        targets.polynomial_fit(c, 4)


def test_clockwise_curve_gets_negative_radii():
    c = natural(spiral_points(clockwise=True))
    t = targets.polynomial_fit(c, 1)
    assert np.all(t.radius(np.linspace(0, 1, 5)) < 0)
    s = targets.smoothed(c, 5, 3)
    assert np.all(s.values < 0)


# ---------------------------------------------------------------------- smoothing, Eq. (16)
@pytest.mark.parametrize("window", [3, 5, 7, 9])
def test_each_window_is_the_moving_average_of_eq16(window):
    rng = np.random.default_rng(window)
    f = rng.normal(size=40)
    h = window // 2
    # Independent oracle: np.convolve of the reflected sequence with a box of width `window`.
    oracle = np.convolve(np.pad(f, h, mode="symmetric"), np.ones(window) / window, mode="valid")
    np.testing.assert_allclose(targets.smooth_values(f, window), oracle, rtol=1e-13, atol=1e-14)
    # and a literal reading of Eq. (16) at an interior index
    i = 17
    assert targets.smooth_values(f, window)[i] == pytest.approx(np.mean(f[i - h : i + h + 1]), rel=1e-13)


@pytest.mark.parametrize("window", [3, 9])
def test_many_iterations_tend_to_a_constant_the_mean(window):
    rng = np.random.default_rng(1)
    f = 10 + rng.random(25)
    g = targets.smooth_values(f, window, 4000)
    assert np.ptp(g) < 1e-9
    assert g.mean() == pytest.approx(f.mean(), rel=1e-12)  # the reflected average keeps the mean
    assert np.ptp(targets.smooth_values(f, window, 50)) < np.ptp(targets.smooth_values(f, window, 5))


def test_smoothed_target_of_a_curve():
    c = natural(spiral_points())
    prof = fs.profile(c, 101)
    t = targets.smoothed(c, 5, 2, samples=101)
    assert t.kind == "samples" and t.values.shape == (101,)
    # the natural ends are capped: those end stations take the nearest live radius, so the
    # cap does not leak into the target's ends
    assert prof.capped[0] and prof.capped[-1]
    live = np.flatnonzero(~prof.capped)
    f = prof.radius.copy()
    f[: live[0]] = f[live[0]]
    f[live[-1] + 1 :] = f[live[-1]]
    oracle = f
    for _ in range(2):
        oracle = np.convolve(np.pad(oracle, 2, mode="symmetric"), np.ones(5) / 5, mode="valid")
    np.testing.assert_allclose(t.values, oracle, rtol=1e-12)
    np.testing.assert_allclose(t.radius(prof.s_bar), oracle, rtol=1e-12)
    many = targets.smoothed(c, 9, 20000, samples=101)
    assert np.ptp(many.values) < 1e-6 * np.abs(many.values).mean()  # an arc


def test_smoothing_bad_window():
    with pytest.raises(InvalidInputError, match="window must be one of 3, 5, 7, 9"):
        targets.smooth_values([1.0, 2.0], 4)


def test_inflection_is_located_where_the_curvature_changes_sign_not_at_natural_ends():
    # a symmetric S: natural ends have kappa = 0 at s_bar = 0 and 1, the inflection is at 0.5
    x = np.linspace(-3, 3, 9)
    pts = np.c_[x, np.tanh(x)]
    curve = fs.interpolate(pts).curve
    with pytest.raises(fs.InvalidInputError, match=r"inflection near s_bar = 0\.5\b"):
        targets.polynomial_fit(curve, 1, space="radius")


def test_auto_space_is_radius_without_an_inflection_and_curvature_with_one():
    # the paper's case: a spiral has no inflection, so "auto" fits the radius
    spiral = natural(spiral_points())
    assert fs.analyze(spiral).n_inflections == 0
    for t in (targets.polynomial_fit(spiral, 2), targets.smoothed(spiral, 5, 3)):
        assert t.space == "radius"
    assert np.allclose(targets.polynomial_fit(spiral, 2).parameters,
                       targets.polynomial_fit(spiral, 2, space="radius").parameters)
    # an S curve has one: "auto" fits the curvature, and keeps its sign change
    x = np.linspace(-2, 2, 11)
    s_curve = natural(np.c_[10 * x, 10 * np.sin(x)])
    assert fs.analyze(s_curve).n_inflections == 1
    fit = targets.polynomial_fit(s_curve, 3)
    assert fit.space == "curvature"
    assert np.allclose(fit.parameters, targets.polynomial_fit(s_curve, 3, space="curvature").parameters)
    sm = targets.smoothed(s_curve, 3, 2)
    assert sm.space == "curvature"
    k = fit.curvature(np.array([0.1, 0.9]))
    assert k[0] * k[1] < 0
    # the natural ends' kappa = 0 (capped radius) is not an inflection: a natural-end arc stays radial
    a = np.linspace(0, 1.5, 9)
    arc = natural(np.c_[5 * np.cos(a), 5 * np.sin(a)])
    assert targets.polynomial_fit(arc, 1).space == "radius"


def test_smoothed_target_on_a_natural_end_curve_keeps_the_cap_out_and_is_followed():
    c = natural(spiral_points())
    prof = fs.profile(c, 201)
    assert prof.capped[0] and prof.capped[-1]
    live = prof.radius[~prof.capped]
    t = targets.smoothed(c, 3, 0)  # no pass: the filled distribution itself
    assert t.space == "radius"
    # the capped end stations ask for the nearest live radius, not the cap
    assert t.values[0] == pytest.approx(live[0]) and t.values[-1] == pytest.approx(live[-1])
    assert np.abs(t.values).max() == pytest.approx(np.abs(live).max())
    once = targets.smoothed(c, 3, 1)
    assert np.abs(once.values).max() <= np.abs(live).max() * (1 + 1e-12)
    res = fs.fair(c, once, ends="G0")
    assert res.status == "converged", res
    assert res.rms_relative_error < 1e-2


def test_relative_error_in_radius_and_in_curvature():
    # a clothoid target through zero curvature at s_bar = 0.5; radii capped at 100
    t = targets.clothoid(-0.1, 0.1)
    sb = np.array([0.0, 0.25, 0.5, 1.0])
    kappa = np.array([-0.1, -0.04, 0.0, 0.11])  # k_hat = -0.1, -0.05, 0, 0.1
    radius = t.relative_error(sb, kappa, 100.0)
    # |rho - rho_hat| / |rho_hat| with rho = 1 / kappa capped: -10, -25, 100, 1 / 0.11
    np.testing.assert_allclose(radius, [0.0, 5.0 / 20.0, 0.0, (10.0 - 1 / 0.11) / 10.0], rtol=1e-12, atol=1e-15)
    curv = t.relative_error(sb, kappa, 100.0, space="curvature")
    # |kappa - k_hat| / max(|k_hat|, 1 / 100)
    np.testing.assert_allclose(curv, [0.0, 0.01 / 0.05, 0.0, 0.01 / 0.1], rtol=1e-12, atol=1e-15)
    with pytest.raises(InvalidInputError, match=r"kappa must have one value per station \(4\); got shape \(3,\)"):
        t.relative_error(sb, kappa[:3], 100.0)
    with pytest.raises(InvalidInputError, match="radius_limit must be"):
        t.relative_error(sb, kappa, 0.0)


# ---------------------------------------------------------------------- the rules every target keeps
@pytest.mark.parametrize(
    "call, at",
    [
        (lambda: targets.polynomial([1.0, -2.0]), "0.5"),  # zero radius exactly at a station
        (lambda: targets.polynomial([1.0, -2.1]), "0.476"),  # through zero between two stations
        (lambda: targets.polynomial([0.1, 0.0, -1.0]), "0.316"),
        (lambda: targets.from_samples([0.0, 1.0], [10.0, -5.0]), "0.667"),  # linear: exactly at 2/3
        (lambda: targets.polynomial([1e308, 1e308], space="curvature"), "0.798"),  # curvature overflows
        (lambda: targets.Target.from_dict({"format": "fairspline.target", "version": 1, "kind": "polynomial",
                                           "coefficients": [0.0]}), "0"),
        (lambda: targets.from_options("polynomial", coefficients=[1.0, -2.0]), "0.5"),
    ],
    ids=["station", "between", "quadratic", "samples", "overflow", "document", "from_options"],
)
def test_every_target_has_a_finite_curvature_on_the_whole_curve(call, at):
    with pytest.raises((InvalidInputError, FormatError)) as exc:  # a document's field is wrong: FormatError
        call()
    assert str(exc.value) == ("target must have a non-zero radius (finite curvature) on 0 <= s_bar <= 1; "
                              f"got radius 0 at s_bar = {at}")


def test_curvature_targets_may_pass_through_zero_and_radius_targets_may_be_huge():
    assert targets.polynomial([0.1, -0.2], space="curvature").radius(0.5) == np.inf  # an inflection
    assert targets.clothoid(0.0, 0.0).curvature(0.3) == 0.0  # a straight line
    assert targets.polynomial([1.0, -0.999]).radius(1.0) == pytest.approx(0.001)  # small, never zero
    assert targets.from_samples([0.0, 1.0], [-10.0, -5.0]).radius(0.5) == -7.5


def test_fair_refuses_a_target_with_a_zero_radius_it_used_to_run():
    # before, fair() ran such a target (the CLI alone refused it); now the target cannot exist,
    # whichever way it is built (constructor, document, from_options: the CLI, the editor, batch)
    a = np.linspace(0, 1.5, 9)
    curve = fs.BSpline.uniform(np.c_[5 * np.cos(a), 5 * np.sin(a)])
    with pytest.raises(InvalidInputError, match=r"^target must have a non-zero radius"):
        fs.fair(curve, targets.polynomial([5.0, -10.0]))
    doc = {"format": "fairspline.target", "version": 1, "kind": "polynomial", "coefficients": [5.0, -10.0]}
    with pytest.raises(FormatError, match=r"target must have a non-zero radius .* got radius 0 at s_bar = 0\.5"):
        fs.fair(curve, targets.Target.from_dict(doc))


def test_from_options_auto_space_is_the_libraries_rule_for_each_family():
    assert targets.AUTO_SPACES == {"polynomial": "radius", "samples": "curvature"}
    assert targets.from_options("polynomial", coefficients=[10.0], space="auto").space == "radius"
    t = targets.from_options("samples", s=[0.0, 1.0], values=[0.1, -0.1], space="auto")
    assert t.space == "curvature" and t.radius(0.5) == np.inf
    assert targets.from_options("samples", s=[0.0, 1.0], values=[10.0, 20.0]).space == "radius"  # None: the default
    for kind, fixed in targets.FIXED_SPACES.items():
        with pytest.raises(InvalidInputError, match=f"^space must be '{fixed}' for a '{kind}' target"):
            targets.Target(kind, "curvature" if fixed == "radius" else "radius", [1.0] * targets.PARAMETER_COUNTS[kind])


def test_from_options_refuses_with_the_constructors_words():
    with pytest.raises(InvalidInputError, match=r"^window must be one of 3, 5, 7, 9 \(Eq\. \(16\) g1 \.\.\. g4\); got 4$"):
        targets.from_options("smoothed", fs.BSpline.uniform(np.c_[np.arange(8.0), np.arange(8.0) ** 2]), window=4)
    with pytest.raises(InvalidInputError, match=r"^radius_start and radius_end must be non-zero with the same sign; "
                                                r"got 10\.0 and -5\.0$"):
        targets.from_options("log_aesthetic", alpha=1.0, radius_start=10.0, radius_end=-5.0)
    with pytest.raises(InvalidInputError, match=r"^radius_end must be given for a log_aesthetic target; got none$"):
        targets.from_options("log_aesthetic", alpha=1.0, radius_start=10.0)

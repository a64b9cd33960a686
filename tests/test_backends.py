"""The compiled core against the numpy reference, on random curves (both in one process).

Every kernel the Rust core covers is run on both backends and compared to 1e-12 relative
(to the scale of the values compared): span search, basis functions and derivatives, de Boor
evaluation, the Taylor form, evaluation and derivatives, curvature and radius, speed,
arc-length tables, s(t), station placement t(s), and the space-curve kappa, torsion and
kappa^2 tau (the fused ``TaylorForm.kappa_torsion``; torsion is compared on well-conditioned
curves, kappa^2 tau to the rounding of its products) and the space profile's rates
(``TaylorForm.space_rates``).  Station placement gets a looser
bound, 1e-10 of the domain: the Newton iteration stops once |s(t) - s| <= 1e-13 of the
perimeter, so a last-bit difference in a quadrature sum can end it one step earlier or later,
and dividing by a small speed amplifies that into t.  The test skips when the compiled core
is not built.
"""

from contextlib import contextmanager

import numpy as np
import pytest
import scipy.interpolate
from hypothesis import given, settings
from hypothesis import strategies as st

import fairspline as fs
from fairspline import _backend, _numeric, space
from fairspline.geometry import ArcLength, cap_radius

from strategies import bsplines, params_in, uniform_quintics

core = pytest.importorskip("fairspline._core")

RTOL = 1e-12
#: station placement: see the module docstring
T_TOL = 1e-10
#: the frame at the stations: a station up to T_TOL of the domain away moves its point by up to
#: |R'| (b - a) T_TOL, a few times T_TOL of the curve's size where the speed is large
FRAME_TOL = 1e-9


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    # undefined values (curvature where R' = 0) must be undefined on both
    assert np.array_equal(np.isnan(a), np.isnan(b))
    a, b = np.nan_to_num(a), np.nan_to_num(b)
    scale = max(float(np.max(np.abs(b), initial=0.0)), 1e-300)
    err = float(np.max(np.abs(a - b), initial=0.0)) / scale
    assert err <= rtol, f"relative difference {err:.2e} > {rtol:.0e}"


@contextmanager
def both(curve):
    """Two fresh copies of the curve: one on each backend (each keeps its own Taylor form)."""
    yield (fs.BSpline(curve.knots, curve.control_points, curve.degree),
           fs.BSpline(curve.knots, curve.control_points, curve.degree))


def on(name, fn):
    with _backend.use(name):
        return fn()


any_curve = bsplines(degrees=range(1, 8), max_multiplicity=None)


@given(st.data())
def test_span_search_and_basis(data):
    curve = data.draw(any_curve)
    t = data.draw(params_in(curve, max_size=30))
    k, p, n = curve.knots, curve.degree, curve.n_control_points
    span = _numeric.find_spans(k, p, n, t)
    assert np.array_equal(core.find_spans(k, p, n, t), span)
    nd = data.draw(st.integers(0, p + 1))
    close(core.basis_function_derivatives(k, p, span, t, nd), _numeric.basis_function_derivatives(k, p, span, t, nd))
    close(core.evaluate_spline(k, curve.control_points, p, t), _numeric.evaluate_spline(k, curve.control_points, p, t))


@given(st.data())
def test_taylor_form(data):
    curve = data.draw(any_curve)
    t = data.draw(params_in(curve, max_size=30))
    ref = _numeric.PiecewisePolynomial(curve.knots, curve.control_points, curve.degree)
    got = core.TaylorForm(curve.knots, curve.control_points, curve.degree)
    assert np.array_equal(got.breaks, ref.breaks)
    for r in range(curve.degree + 1):  # each order on its own scale (h**-r)
        close(got.coefficients[:, r], ref.coefficients[:, r])
    for nu in range(curve.degree + 2):
        close(got.evaluate(t, nu), ref.evaluate(t, nu))
    nu_min = data.draw(st.integers(0, curve.degree))
    nu_max = data.draw(st.integers(nu_min, curve.degree + 1))
    close(got.derivatives(t, nu_max, nu_min), ref.derivatives(t, nu_max, nu_min))


@given(st.data())
def test_public_evaluation_and_curvature(data):
    curve = data.draw(st.one_of(any_curve, uniform_quintics(dims=(2, 3), max_segments=12)))
    t = data.draw(params_in(curve, max_size=40))
    with both(curve) as (cr, cn):
        for nu in (0, 1, 2):
            close(on("rust", lambda: cr.evaluate(t, nu)), on("numpy", lambda: cn.evaluate(t, nu)))
        close(on("rust", lambda: cr.derivatives(t, 3)), on("numpy", lambda: cn.derivatives(t, 3)))
        close(on("rust", lambda: fs.curvature(cr, t)), on("numpy", lambda: fs.curvature(cn, t)))
        close(on("rust", lambda: fs.radius_of_curvature(cr, t)), on("numpy", lambda: fs.radius_of_curvature(cn, t)))
        x = float(t[0])
        close(on("rust", lambda: cr.evaluate(x)), on("numpy", lambda: cn.evaluate(x)))
        close(on("rust", lambda: fs.curvature(cr, x)), on("numpy", lambda: fs.curvature(cn, x)))


def same_place(arc, tr, tn, width):
    """Stations placed alike: their parameters within T_TOL of the domain, or, where the speed
    vanishes (a cusp, e.g. coincident control points) and t(s) is ill-conditioned, their arc
    lengths within RTOL of the perimeter: the quantity that is placed."""
    near_t = np.abs(tr - tn) <= T_TOL * width
    near_s = np.abs(on("numpy", lambda: arc.s(tr) - arc.s(tn))) <= RTOL * arc.total
    assert np.all(near_t | near_s), (tr[~(near_t | near_s)], tn[~(near_t | near_s)])


@given(st.data())
def test_arc_length_and_stations(data):
    curve = data.draw(st.one_of(bsplines(degrees=range(2, 6), max_multiplicity=2), uniform_quintics(max_segments=12)))
    t = data.draw(params_in(curve, max_size=20))
    s_bar = np.asarray(data.draw(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=20)))
    with both(curve) as (cr, cn):
        ar = on("rust", lambda: ArcLength(cr))
        an = on("numpy", lambda: ArcLength(cn))
        # the totals agree; the adaptive tables' piece counts may not (a piece whose error
        # estimate lands on the tolerance is split on one backend and kept on the other)
        close(ar.total, an.total)
        close(on("rust", lambda: ar.s(t)), on("numpy", lambda: an.s(t)), rtol=RTOL)
        a, b = curve.domain
        tr = on("rust", lambda: ar.t_normalized(s_bar))
        tn = on("numpy", lambda: an.t_normalized(s_bar))
        same_place(an, tr, tn, b - a)
        pr = on("rust", lambda: fs.profile(cr, 50))
        pn = on("numpy", lambda: fs.profile(cn, 50))
        same_place(an, pr.t, pn.t, b - a)
        for name in ("points", "tangents", "speed", "knot_s"):
            close(getattr(pr, name), getattr(pn, name), rtol=FRAME_TOL)


def test_short_pieces_take_the_de_boor_path_on_both():
    # a piece of 1e-10 of the domain: no Taylor form, evaluation by the triangular scheme
    knots = np.r_[np.zeros(6), 0.5, 0.5 + 1e-10, np.ones(6)]
    cp = np.random.default_rng(3).normal(size=(8, 2))
    t = np.linspace(0.0, 1.0, 101)
    c = fs.BSpline(knots, cp, 5)
    with both(c) as (cr, cn):
        close(on("rust", lambda: cr.evaluate(t, 1)), on("numpy", lambda: cn.evaluate(t, 1)))
        close(on("rust", lambda: fs.curvature(cr, t)), on("numpy", lambda: fs.curvature(cn, t)))


def test_parameter_checks_are_the_same_on_both():
    c = fs.BSpline.uniform(np.c_[np.arange(7.0), np.arange(7.0) ** 2])
    for bad in (np.array([0.0, 3.0]), np.array([np.nan]), 2.5, np.array([[0.5]])):
        msgs = []
        for name in ("rust", "numpy"):
            with _backend.use(name), pytest.raises(fs.InvalidInputError) as exc:
                fs.BSpline(c.knots, c.control_points)(bad)
            msgs.append(str(exc.value))
        assert msgs[0] == msgs[1]
    # within round-off of the domain: clamped, on both
    t = np.array([-1e-14, 2.0 + 1e-14])
    with both(c) as (cr, cn):
        assert np.array_equal(on("rust", lambda: cr(t)), on("numpy", lambda: cn(t)))


@given(st.integers(2, 40), st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_banded_cholesky(n, bw, seed):
    rng = np.random.default_rng(seed)
    bw = min(bw, n - 1)
    a = np.zeros((n, n))
    for k in range(bw + 1):
        v = rng.normal(size=n - k)
        a += np.diag(v, -k) + (np.diag(v, k) if k else 0)
    a = a @ a.T + n * np.eye(n)  # SPD, band 2 * bw
    bw2 = min(2 * bw, n - 1)
    ab = np.array([np.r_[np.diag(a, -i), np.zeros(i)] for i in range(bw2 + 1)])
    b = rng.normal(size=(n, 2))
    x, rank, cond, ok = core.cholesky_banded_solve(ab, b, 1e-14)
    assert ok and rank == n
    close(x, np.linalg.solve(a, b), rtol=1e-9)
    assert cond <= np.linalg.cond(a) * (1 + 1e-9)


def test_banded_cholesky_reports_a_singular_matrix():
    ab = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # [[1, 1, 0], [1, 1, 0], [0, 0, 0]]
    x, rank, cond, ok = core.cholesky_banded_solve(ab, np.ones((3, 1)), 1e-14)
    assert not ok and np.isnan(x).all() and cond == np.inf


def test_backend_is_named():
    assert _backend.NAME in ("rust", "numpy")
    assert _backend.backend().startswith("backend " + _backend.NAME)


# ---------------------------------------------------------------------- the fairing kernel
#: The fairing kernel (fairspline._core.FairKernel) against the numpy model and step.  The
#: stations come from the antiderivative of the speed's interpolant in powers of u, whose
#: coefficients cancel heavily (the inverse Vandermonde of 10 Gauss nodes), so a different
#: summation order (BLAS against a plain loop) moves s(u) by about 1e-13 of a piece and the
#: station parameters, curvatures and residuals by up to about 1e-11 relative: the bound is
#: 1e-10 relative to the largest value compared.
FAIR_TOL = 1e-10


def _spiral(segments, wobble, seed):
    from scipy.interpolate import make_interp_spline

    rng = np.random.default_rng(seed)
    a = np.linspace(0.0, 3.0, segments + 1)
    r = 10.0 * np.exp(0.2 * a) * (1 + wobble * rng.normal(size=a.shape))
    pts = np.c_[r * np.cos(a), r * np.sin(a)]
    sp = make_interp_spline(np.arange(len(pts)), pts, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    curve = fs.BSpline.from_scipy(sp)
    return curve.clamped() if seed % 3 == 0 else curve


@given(st.integers(3, 30), st.sampled_from(["fixed-control-points", "G0", "G1", "G2"]), st.integers(0, 2**32 - 1))
def test_fairing_kernel_matches_the_numpy_model(segments, ends, seed):
    from fairspline import targets
    from fairspline._fair_model import Problem, State
    from fairspline._fair_step import CompiledLinearization, ResampledLinearization, StationLayout

    curve = _spiral(segments, 0.01, seed)
    target = targets.polynomial([10.0, 14.0, -2.0])
    m = int(np.random.default_rng(seed).integers(2 * segments + 3, 9 * segments + 2))
    probs = {}
    for name in ("rust", "numpy"):
        with _backend.use(name):
            probs[name] = Problem(curve, target, m, 1e4, ends, True)
    pr, pn = probs["rust"], probs["numpy"]
    assert pr.kernel is not None and pn.kernel is None
    z = 0.02 * np.random.default_rng(seed + 1).normal(size=pn.nz)
    sr, sn = pr.evaluate(z), pn.evaluate(z)
    assert np.isfinite(sr.cost) == np.isfinite(sn.cost)
    if not np.isfinite(sn.cost):
        return
    close(sr.cost, sn.cost, FAIR_TOL)
    for a, b in ((sr.r, sn.r), (sr.kappa, sn.kappa), (sr.d1, sn.d1), (sr.d3, sn.d3)):
        close(a, b, FAIR_TOL)
    # the radius errors: the kernel's arithmetic on its own curvature against the numpy formula's
    same = State()
    same.kappa = sr.kappa
    np.testing.assert_allclose(pr.errors(sr), pn.errors(same), rtol=RTOL, atol=0)
    e = pn.errors(same)
    np.testing.assert_allclose(pr.error_stats(sr), (np.sqrt(np.mean(e * e)), e.max()), rtol=RTOL, atol=0)
    a, b = curve.domain
    assert np.max(np.abs(sr.st.t - sn.st.t)) <= FAIR_TOL * (b - a)
    lr = CompiledLinearization(pr, sr)
    ln = ResampledLinearization(pn, sn, pn.kkt, StationLayout.for_spans(pn.kkt, pn.p, sn.st.span))
    close(lr.gradient, ln.gradient, FAIR_TOL)
    close(lr.scale, ln.scale, FAIR_TOL)
    # damping from the moderate values on: a nearly undamped step of a random residual amplifies
    # the 1e-11 differences by the condition number of J^T J.  Even at lambda = 1e-2 a random
    # residual (not the curve's own, which the step follows to FAIR_TOL) takes a few times more:
    # 1.3e-10 on a draw of 24 segments (hypothesis' dev profile), hence 10 FAIR_TOL for it.
    res = np.random.default_rng(seed + 2).normal(size=m)
    for lam in (1e-2, 1.0):
        step = ln.solve(lam)
        close(lr.solve(lam), step, FAIR_TOL)
        close(lr.solve(lam, res), ln.solve(lam, res), 10 * FAIR_TOL)
        close(lr.model_change(step), ln.model_change(step), FAIR_TOL)


def test_fair_is_the_same_on_both_backends():
    from fairspline import targets

    curve = _spiral(16, 0.003, 1)
    target = targets.polynomial_fit(curve, 2)
    out = {}
    for name in ("rust", "numpy"):
        with _backend.use(name):
            c = fs.BSpline(curve.knots, curve.control_points, curve.degree)
            out[name] = fs.fair(c, target, ends="G1")
    r, n = out["rust"], out["numpy"]
    assert r.status == n.status and r.iterations == n.iterations
    close(r.cost, n.cost, 1e-8)
    close(r.curve.control_points, n.curve.control_points, 1e-8)


def test_fairing_kernel_reports_unusable_trials():
    from fairspline import targets
    from fairspline._fair_model import Problem

    curve = _spiral(8, 0.0, 1)
    with _backend.use("rust"):
        prob = Problem(curve, targets.arc(12.0), 65, 1e4, "G1", True)
    bad = np.zeros(prob.nz)
    bad[0] = np.nan
    assert prob.evaluate(bad).cost == np.inf
    # the start tangent turned around: unusable on both backends
    with _backend.use("numpy"):
        ref = Problem(curve, targets.arc(12.0), 65, 1e4, "G1", True)
    flip = -40.0 * np.ones(prob.nz)
    assert (prob.evaluate(flip).cost == np.inf) == (ref.evaluate(flip).cost == np.inf)
    with pytest.raises(ValueError, match="cp must have shape"):
        prob.kernel.evaluate(np.zeros((3, 2)))


# ---------------------------------------------------------------------------- interpolation, profile
def _walk(seed, m, dim=2):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=(m, dim)) + np.r_[1.0, np.zeros(dim - 1)], axis=0)


@pytest.mark.filterwarnings("ignore::fairspline.errors.ParametrizationWarning")
@settings(max_examples=40)
@given(st.integers(2, 400), st.sampled_from([2, 3]), st.booleans(), st.integers(0, 2**32 - 1))
def test_point_checks_and_parameters_are_the_same_on_both(m, dim, closed, seed):
    from fairspline import generation

    P = _walk(seed, max(m, 3 if closed else 2), dim)
    for par in ("chord", "centripetal"):  # the same sums in the same order: bit for bit
        assert np.array_equal(on("rust", lambda: generation.parameters(P, par, closed=closed)),
                              on("numpy", lambda: generation.parameters(P, par, closed=closed)))
        # and those interpolate takes from the check of the points, in the same pass
        assert np.array_equal(on("rust", lambda: generation._checked_points(P, closed, par)[2]),
                              on("numpy", lambda: generation.parameters(P, par, closed=closed)))
    r = on("rust", lambda: fs.interpolate(P, closed=closed))
    n = on("numpy", lambda: fs.interpolate(P, closed=closed))
    assert r.spacing_ratio == n.spacing_ratio  # from the compiled scan on one, numpy on the other
    # the checks refuse the same inputs with the same message
    bad = P.copy()
    bad[m // 2] = bad[m // 2 - 1] if m >= 3 else np.nan
    for b in (bad, np.where(np.arange(P.shape[0])[:, None] == 1, np.inf, P)):
        msgs = []
        for name in ("rust", "numpy"):
            with _backend.use(name), pytest.raises(fs.InvalidInputError) as exc:
                fs.interpolate(b, closed=closed)
            msgs.append(str(exc.value))
        assert msgs[0] == msgs[1]


@settings(max_examples=40)
@given(st.integers(2, 9000), st.sampled_from([1, 2, 3]), st.integers(0, 2**32 - 1))
def test_natural_uniform_solve(m, dim, seed):
    from fairspline import _solve

    P = _walk(seed, m, dim) if dim > 1 else np.cumsum(np.random.default_rng(seed).normal(size=(m, 1)), axis=0)
    qr, _ = on("rust", lambda: _solve.natural_uniform(P))
    qn, _ = on("numpy", lambda: _solve.natural_uniform(P))
    close(qr, qn)


@pytest.mark.parametrize("parametrization", ["chord", "centripetal"])
@settings(max_examples=10, deadline=None)
@given(m=st.integers(297, 700), dim=st.sampled_from([2, 3]), seed=st.integers(0, 2**32 - 1))
def test_natural_banded_interpolation(parametrization, m, dim, seed):
    # N = m + 4 > DENSE_MAX_UNKNOWNS: the square banded path (compiled LU against LAPACK)
    P = _walk(seed, m, dim)
    r = on("rust", lambda: fs.interpolate(P, parametrization=parametrization))
    n = on("numpy", lambda: fs.interpolate(P, parametrization=parametrization))
    assert np.array_equal(r.curve.knots, n.curve.knots)
    close(r.curve.control_points, n.curve.control_points)
    assert (r.system, r.rank, r.n_equations) == (n.system, n.rank, n.n_equations) == ("determined", m + 4, m + 4)
    assert "banded LU" in r.method and "banded LU" in n.method
    # the compiled band is the numpy path's band, and the condition estimate (Higham's
    # randomized estimator on it, a lower bound) is within its usual factor of the exact one
    from fairspline import _banded
    from fairspline._natural import natural_rows
    from fairspline._rows import basis_derivative_rows
    from fairspline.generation import parameters

    t = parameters(P, parametrization)
    rows = natural_rows(P, t)
    knots = n.curve.knots
    band = core.square_band_solve(knots, 5, rows.params, rows.orders, rows.values, 64, False)[1]
    first, vals = basis_derivative_rows(knots, 5, rows.params, rows.orders)
    vals = vals / np.abs(vals).max(axis=1, keepdims=True)
    i, a = np.nonzero(vals)
    ref, kl, ku = _banded.to_band(i, first[i] + a, vals[i, a], m + 4)
    assert (kl, ku) == (2, 2)
    close(band, ref, rtol=1e-15)
    dense = np.zeros((m + 4, m + 4))
    dense[i, first[i] + a] = vals[i, a]
    exact = np.linalg.cond(dense, 1)
    for res in (r, n):
        assert exact / 3 <= res.condition <= exact * (1 + 1e-9)


@pytest.mark.parametrize("parametrization", ["chord", "centripetal"])
@settings(max_examples=10, deadline=None)
@given(m=st.integers(2, 1500), dim=st.sampled_from([2, 3]), seed=st.integers(0, 2**32 - 1))
def test_natural_rows_solved_without_stating_them(parametrization, m, dim, seed):
    # interpolate's natural-end solve on chord/centripetal knots evaluates the rows inside the
    # elimination: the same rows, pivots and sums as the general compiled solve, to the bit
    from fairspline._natural import knot_layout, natural_rows
    from fairspline.generation import parameters

    P = _walk(seed, m, dim)
    t = parameters(P, parametrization)
    knots = knot_layout(t, parametrization, False)[0]
    rows = natural_rows(P, t)
    x, kl, ku, lo, hi, info = core.natural_band_solve(knots, t, P)
    ref = core.square_band_solve(knots, 5, rows.params, rows.orders, rows.values, 64, True)
    assert np.array_equal(x, ref[0])
    assert (kl, ku, info) == (ref[2], ref[3], ref[5]) == (2, 2, 0)
    assert (lo, hi) == (np.abs(ref[4]).min(), np.abs(ref[4]).max())


@given(st.data())
def test_square_banded_systems_with_derivative_rows(data):
    from fairspline._rows import Rows
    from fairspline._solve import solve_constraints

    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    N = data.draw(st.integers(20, 120))
    inner = np.sort(rng.uniform(0, 10, N - 6))
    knots = np.r_[[0.0] * 6, inner, [10.0] * 6]
    t = np.r_[0.0, 0.0, 0.0, np.sort(rng.uniform(0, 10, N - 6)), 10.0, 10.0, 10.0]
    orders = np.r_[0, 2, 4, np.zeros(N - 6, int), 4, 2, 0]
    vals = rng.normal(size=(N, 2))
    rows = Rows.make(t, orders, vals, kind=0, refs=0)
    outs = {}
    for name in ("rust", "numpy"):
        with _backend.use(name):
            try:
                outs[name] = solve_constraints(knots, 5, rows, dense_max=5).control_points
            except fs.SingularSystemError as exc:
                outs[name] = str(exc)
    if isinstance(outs["numpy"], str) or isinstance(outs["rust"], str):
        # random parameters may break Schoenberg-Whitney: then both must say so
        assert isinstance(outs["numpy"], str) and isinstance(outs["rust"], str)
    else:
        close(outs["rust"], outs["numpy"], rtol=1e-9)  # random systems: condition x rounding


@given(st.data())
def test_profile_in_one_call(data):
    curve = data.draw(st.one_of(bsplines(degrees=range(2, 6), max_multiplicity=2), uniform_quintics(dims=(2, 3), max_segments=12)))
    m = data.draw(st.integers(2, 400))
    with both(curve) as (cr, cn):
        pr = on("rust", lambda: fs.profile(cr, m))
        pn = on("numpy", lambda: fs.profile(cn, m))
        a, b = curve.domain
        assert np.max(np.abs(pr.t - pn.t)) <= T_TOL * (b - a)
        assert (pr.t[0], pr.t[-1]) == (pn.t[0], pn.t[-1]) == (a, b)
        close(pr.s, pn.s)
        close(pr.perimeter, pn.perimeter)
        close(pr.knot_s, pn.knot_s)
        close(pr.knot_points, pn.knot_points)
        assert np.array_equal(pr.knot_t, pn.knot_t)
        # the frame at the compiled path's stations is the numpy formulas' frame there
        d = on("numpy", lambda: cn.derivatives(pr.t, 2))
        speed = np.linalg.norm(d[1], axis=1)
        close(pr.points, d[0])
        close(pr.speed, speed)
        with np.errstate(divide="ignore", invalid="ignore"):
            close(pr.tangents, d[1] / speed[:, None])
        kappa = on("numpy", lambda: fs.curvature(cn, pr.t))
        close(pr.kappa, kappa)
        close(pr.radius, cap_radius(kappa, pr.radius_limit))
        assert pr.radius_limit == pytest.approx(pn.radius_limit, rel=RTOL)
        # the stations are the table's own equal_stations on that backend
        tr = on("rust", lambda: ArcLength(cr).equal_stations(m))
        assert np.array_equal(pr.t, tr)


@settings(max_examples=40)
@given(st.data())
def test_profile_with_and_without_a_table(data):
    # without a table the compiled backend builds it in the same call as the stations
    # (core.profile_curve); with one it places the stations on it (core.profile_stations):
    # the same table, so the same profile, bit for bit
    curve = data.draw(st.one_of(bsplines(degrees=range(1, 8), max_multiplicity=2), uniform_quintics(dims=(2, 3), max_segments=12)))
    m = data.draw(st.integers(2, 300))
    limit = data.draw(st.none() | st.floats(0.01, 100.0))
    with both(curve) as (c1, c2):
        p1 = on("rust", lambda: fs.profile(c1, m, radius_limit=limit))
        p2 = on("rust", lambda: fs.profile(c2, m, radius_limit=limit, arc=ArcLength(c2)))
    for name in ("t", "s", "s_bar", "points", "tangents", "normals", "kappa", "radius", "speed", "knot_t", "knot_s", "knot_points"):
        np.testing.assert_array_equal(getattr(p1, name), getattr(p2, name), err_msg=name)
    assert (p1.perimeter, p1.radius_limit) == (p2.perimeter, p2.radius_limit)


def test_profile_of_an_overflowing_curve_is_refused_on_both():
    curve = fs.BSpline.uniform(np.c_[np.arange(6.0), np.arange(6.0) ** 2] * 1e300)
    for name in ("rust", "numpy"):
        with pytest.raises(fs.InvalidInputError, match="curve must have a length representable"):
            on(name, lambda: fs.profile(fs.BSpline(curve.knots, curve.control_points), 5))


def test_a_curve_used_on_one_backend_then_the_other():
    # each backend keeps its own Taylor form of the curve: switching (``_backend.use``) after a
    # first use neither fails nor hands one backend's form to the other's code
    curve = fs.BSpline.uniform(np.random.default_rng(5).normal(size=(9, 2)))
    t = np.linspace(*curve.domain, 31)
    arc = on("numpy", lambda: ArcLength(curve))
    kappa_numpy = on("numpy", lambda: fs.curvature(curve, t))
    close(on("rust", lambda: fs.curvature(curve, t)), kappa_numpy)
    close(on("rust", lambda: arc.s(t)), on("numpy", lambda: arc.s(t)))
    close(on("numpy", lambda: fs.curvature(curve, t)), kappa_numpy)


def _twisted_cubic():
    """R(t) = (t, t^2, t^3) on [-1, 1] as a quintic (scipy's interpolant reproduces cubics)."""
    t = np.linspace(-1.0, 1.0, 12)
    sp = scipy.interpolate.make_interp_spline(t, np.c_[t, t**2, t**3], k=5)
    return fs.BSpline(sp.t, sp.c, 5)


def _noisy_helix():
    u = np.linspace(0.0, 6 * np.pi, 90)
    pts = np.c_[np.cos(u), np.sin(u), 0.3 * u] + np.random.default_rng(11).normal(scale=0.01, size=(90, 3))
    return fs.interpolate(pts).curve


def _space_quantities(c, t):
    return fs.curvature(c, t), fs.torsion(c, t), space.kappa_squared_torsion(c, t)


def _close_space(got, ref, tau=True):
    """kappa and kappa^2 tau to RTOL, NaN at the same parameters (tau too).  tau itself is
    (kappa^2 tau) / kappa^2, the rounding of det(R', R'', R''') over kappa^2: with ``tau``
    False only its NaN positions are compared (curves with a small kappa somewhere)."""
    close(got[0], ref[0])
    close(got[2], ref[2])
    assert np.array_equal(np.isnan(got[1]), np.isnan(ref[1]))
    if tau:
        close(got[1], ref[1])


@pytest.mark.parametrize("make", [_twisted_cubic, _noisy_helix])
def test_space_curvature_and_torsion_are_the_same_on_both(make):
    curve = make()
    a, b = curve.domain
    t = np.r_[np.linspace(a, b, 2001), curve.breakpoints, b, a]  # unsorted at the end
    with both(curve) as (cr, cn):
        got = on("rust", lambda: _space_quantities(cr, t))
        _close_space(got, on("numpy", lambda: _space_quantities(cn, t)))
        # tau is undefined at most at the ends (the interpolant's natural ends: R'' = 0 there)
        assert np.all(np.isin(t[np.isnan(got[1])], [a, b]))
        # one scalar parameter takes the same path
        x = float(t[700])
        g1 = on("rust", lambda: _space_quantities(cr, x))
        assert all(isinstance(v, float) for v in g1)
        _close_space(g1, on("numpy", lambda: _space_quantities(cn, x)))
        # the compiled path is the fused kernel, whose kappa is fs.curvature's bit for bit
        kappa, k2tau = on("rust", lambda: cr._pp().kappa_torsion(t))
        assert np.array_equal(kappa, got[0]) and np.array_equal(k2tau, got[2])


def test_space_quantities_are_undefined_at_the_same_places_on_both():
    # six coincident control points: R' = 0 exactly on a span (kappa, tau, kappa^2 tau all
    # NaN), and a straight stretch (kappa counts as zero: tau NaN, kappa^2 tau finite).  Next
    # to the stall det(R', R'', R''') is the rounding of tiny derivatives, which no two orders
    # of operations agree on: compared where R' is exactly zero or not small.
    u = np.linspace(0.0, 2 * np.pi, 16)
    cp = np.c_[np.cos(u), np.sin(u), 0.2 * u]
    line = cp[-1] + np.outer(np.arange(1.0, 8.0), [0.0, 0.5, 0.1])
    curve = fs.BSpline.uniform(np.r_[cp[:6], np.repeat(cp[6:7], 5, axis=0), cp[6:], line])
    t = np.linspace(*curve.domain, 2001)
    speed = np.linalg.norm(on("numpy", lambda: curve.derivatives(t, 1)[1]), axis=1)
    t = t[(speed == 0) | (speed > 1e-2 * speed.max())]
    with both(curve) as (cr, cn):
        got = on("rust", lambda: _space_quantities(cr, t))
        _close_space(got, on("numpy", lambda: _space_quantities(cn, t)), tau=False)
    kappa, tau, k2tau = got
    assert np.isnan(kappa).any() and np.array_equal(np.isnan(kappa), np.isnan(k2tau))
    assert (np.isnan(tau) & np.isfinite(k2tau)).any()


@given(st.data())
def test_space_quantities_of_random_space_curves(data):
    curve = data.draw(st.one_of(uniform_quintics(dims=(3,), max_segments=12), bsplines(degrees=range(3, 8), dims=(3,), max_multiplicity=2)))
    t = data.draw(params_in(curve, max_size=40))
    with both(curve) as (cr, cn):
        got = on("rust", lambda: _space_quantities(cr, t))
        ref = on("numpy", lambda: _space_quantities(cn, t))
        close(got[0], ref[0])
        assert np.array_equal(np.isnan(got[1]), np.isnan(ref[1]))
        # kappa^2 tau = det(R', R'', R''') / |R'|^6 is zero on a planar piece, and its rounding
        # is that of the products: the scale is |R'| |R''| |R'''| / |R'|^6, not its own size
        d1, d2, d3 = np.linalg.norm(on("numpy", lambda: cn.derivatives(t, 3)[1:]), axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.nanmax(d1 * d2 * d3 / d1**6, initial=0.0)
        assert np.array_equal(np.isnan(got[2]), np.isnan(ref[2]))
        assert np.all(np.abs(np.nan_to_num(got[2] - ref[2])) <= RTOL * scale)


def test_kappa_torsion_refuses_a_planar_form():
    c = fs.BSpline.uniform(np.c_[np.arange(7.0), np.arange(7.0) ** 2])
    form = core.TaylorForm(c.knots, c.control_points, c.degree)
    with pytest.raises(ValueError, match="must have dimension 3 for kappa_torsion .*; got dimension 2"):
        form.kappa_torsion(np.array([1.0]))


@pytest.mark.parametrize("make", [_twisted_cubic, _noisy_helix])
def test_space_profile_is_the_same_on_both(make):
    curve = make()
    with both(curve) as (cr, cn):
        pr = on("rust", lambda: fs.space_profile(cr, 1001))
        pn = on("numpy", lambda: fs.space_profile(cn, 1001))
        # at the compiled path's stations (the backends place them within T_TOL): numpy's formulas
        t = pr.t
        d1, d2, d3, d4 = on("numpy", lambda: cn.derivatives(t, 4)[1:])
        fr = on("numpy", lambda: fs.frames(cn, t, "frenet"))
        tau = on("numpy", lambda: fs.torsion(cn, t))
    assert np.array_equal(pr.tau_defined, fr.defined) and np.array_equal(pr.tau_defined, pn.tau_defined)
    dk, dt = space.rates_from_derivatives(d1, d2, d3, d4, ~fr.defined)
    close(pr.kappa2_tau, on("numpy", lambda: space.kappa_squared_torsion(cn, t)))
    close(pr.tau, tau)
    close(pr.dkappa_ds, dk)
    close(pr.dtau_ds, dt)
    ok = fr.defined
    close(pr.binormals[ok], fr.binormal[ok])
    close(pr.normals[ok], fr.normal[ok])
    assert np.all(pr.binormals[~ok] == 0)
    for name in ("kappa", "tau", "kappa2_tau", "dkappa_ds", "dtau_ds", "normals", "binormals"):
        close(getattr(pr, name), getattr(pn, name), rtol=FRAME_TOL)


def test_space_rates_refuses_a_planar_form():
    c = fs.BSpline.uniform(np.c_[np.arange(7.0), np.arange(7.0) ** 2])
    form = core.TaylorForm(c.knots, c.control_points, c.degree)
    with pytest.raises(ValueError, match="must have dimension 3 for space_rates .*; got dimension 2"):
        form.space_rates(np.array([1.0]), 1e-6)

"""The stop rule and the ends of the Levenberg–Marquardt iteration (fairspline._fair_step).

The rule is a plain function of one iteration record, so every status is reached here on
synthetic records; the two ways the iteration ends by itself (a vanishing gradient, no step
that lowers the cost) are reached through fair() on a real curve.
"""

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import targets
from fairspline._fair_model import State
from fairspline._fair_step import Iteration, stop_rule


def _record(outcome, cost, previous=np.inf):
    s = State()
    s.cost = cost
    return Iteration(s, 1e-3, previous, outcome)


@pytest.mark.parametrize(
    "iteration, outcome, cost, previous, kwargs, status, words",
    [
        (0, "start", 1e-15, np.inf, {}, "converged", "input already matches"),
        (0, "start", 1.0, np.inf, {"max_iterations": 0}, "max_iterations", "max_iterations = 0"),
        (0, "start", 1.0, np.inf, {}, None, ""),
        (3, "stationary", 1.0, 1.0, {}, "converged", "gradient vanished"),
        (3, "stalled", 1.0, 1.0, {}, "stalled", "no damped step"),
        (3, "step", 1e-15, 1.0, {"cancelled": True}, "cancelled", "after iteration 3"),
        (3, "step", 1e-15, 1.0, {}, "converged", "matched to rounding"),
        (3, "step", 0.5, 0.5 + 1e-9, {}, "converged", "stopped decreasing"),
        (3, "step", 0.95e-8, 1e-8, {}, "converged", "falls only slowly"),
        (3, "step", 0.5e-8, 1e-8, {}, None, ""),
        (3, "step", 0.5, 1.0, {}, None, ""),
        (5, "step", 0.5, 1.0, {"max_iterations": 5}, "max_iterations", "max_iterations = 5"),
    ],
    ids=[
        "input-matched", "zero-iterations", "input-go-on", "stationary", "stalled", "cancelled-first",
        "matched", "ftol", "matched-slow", "matched-fast", "go-on", "max-iterations",
    ],
)
def test_stop_rule_reaches_every_status(iteration, outcome, cost, previous, kwargs, status, words):
    options = {"ftol": 1e-6, "max_iterations": 100, **kwargs}
    verdict = stop_rule(iteration, _record(outcome, cost, previous), **options)
    if status is None:
        assert verdict is None
    else:
        assert verdict[0] == status and words in verdict[1]


def _spiral():
    a = np.linspace(0.0, 3.0, 9)
    r = 10.0 * np.exp(0.2 * a) * (1 + 0.01 * np.sin(7.3 * a))
    sp = make_interp_spline(np.arange(9), np.c_[r * np.cos(a), r * np.sin(a)], k=5,
                            bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


@pytest.mark.parametrize("resample", [True, False])
def test_iteration_ends_at_a_stationary_point(resample):
    curve = _spiral()
    res = fs.fair(curve, targets.polynomial_fit(curve, 1), gtol=1e12, resample=resample)
    # a stationary point above the target's tolerance: the target is out of reach, said so
    assert res.initial.rms_relative_error > fs.fairing.DEFAULT_TARGET_RTOL
    assert res.status == "constrained" and "gradient vanished" in res.reason and "out of reach" in res.reason
    assert res.iterations == 0 and len(res.history) == 1
    met = fs.fair(curve, targets.polynomial_fit(curve, 1), gtol=1e12, resample=resample, target_rtol=1e3)
    assert met.status == "converged" and "gradient vanished" in met.reason


def test_iteration_stalls_when_no_step_can_lower_the_cost():
    # a tolerance far below the rounding of the coordinates: every trial is the input itself,
    # and the tolerance is named as what stopped it
    curve = _spiral()
    res = fs.fair(curve, targets.polynomial_fit(curve, 1), tolerance=1e-300)
    assert res.status == "constrained" and "tolerance" in res.reason and "no damped step" in res.reason
    assert res.history[0].cost == res.cost
    np.testing.assert_array_equal(res.curve.control_points, curve.control_points)


def test_the_shared_tables_serve_threads_at_once():
    # the editor server fairs in threads: the per-knot-vector caches must hand every thread
    # its tables while others insert and evict (more knot vectors than the caches keep)
    import threading

    from fairspline._cache import RecentCache

    cache: RecentCache[int] = RecentCache(3)
    errors: list[BaseException] = []

    def hammer(seed: int) -> None:
        rng = np.random.default_rng(seed)
        try:
            for _ in range(3000):
                k = int(rng.integers(0, 12))
                assert cache.get(k, lambda k=k: k * k) == k * k
        except BaseException as exc:  # noqa: BLE001 - collected for the assertion below
            errors.append(exc)

    threads = [threading.Thread(target=hammer, args=(s,)) for s in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(cache) <= 3
    # and real fairs in threads, each on its own knot vector (more than the caches keep)
    curves = [fs.interpolate(np.c_[np.linspace(0, 9, m), np.sin(np.linspace(0, 3, m))]).curve for m in range(6, 26)]
    alone = [fs.fair(c, target=targets.arc(12.0), max_iterations=5).curve.control_points for c in curves]
    together: dict[int, np.ndarray] = {}

    def run(i: int) -> None:
        together[i] = fs.fair(curves[i], target=targets.arc(12.0), max_iterations=5).curve.control_points

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(curves))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(together[i], alone[i]) for i in range(len(curves)))


@pytest.mark.parametrize("accelerate", [False, True])
@pytest.mark.parametrize("ends", ["G0", "G1", "fixed-control-points"])
def test_the_compiled_trial_loop_is_the_python_one(ends, accelerate):
    """FairStep.trials (one call) against _damped_trials' Python loop on the same linearization
    (a hull slack far beyond any move sends it there; the retraction then changes nothing)."""
    from fairspline._fair_model import Problem
    from fairspline._fair_step import CompiledLinearization, _damped_trials

    a = np.linspace(0.0, 2.0, 15)
    r = 10.0 * np.exp(0.25 * a) * (1 + 0.01 * np.sin(5 * a))
    sp = make_interp_spline(np.arange(15), np.c_[r * np.cos(a), r * np.sin(a)], k=5,
                            bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    curve = fs.BSpline.from_scipy(sp)
    prob = Problem(curve, targets.polynomial_fit(curve, 2), 121, 1e4, ends, True)
    assert prob.kernel is not None
    state = prob.evaluate(np.zeros(prob.nz))
    seen = 0
    for _ in range(12):  # nearly undamped steps: near the optimum some are rejected
        one = _damped_trials(prob, CompiledLinearization(prob, state), state, 1e-12, None, accelerate)
        two = _damped_trials(prob, CompiledLinearization(prob, state), state, 1e-12, 1e300, accelerate)
        assert one[1:] == pytest.approx(two[1:], rel=1e-12)
        assert (one[0] is None) == (two[0] is None)
        if one[0] is None:
            break
        np.testing.assert_allclose(one[0].z, two[0].z, rtol=1e-11, atol=1e-14)
        assert one[0].cost == pytest.approx(two[0].cost, rel=1e-11)
        np.testing.assert_allclose(one[0].cp, prob.constraints.control_points(one[0].z), rtol=1e-13)
        state = one[0]
        seen += one[2]
    if not accelerate:  # (with the acceleration every trial of this curve is accepted)
        assert seen > 0  # some trial was rejected: the loop itself was compared

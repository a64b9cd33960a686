"""Point drags solved in the page (static/interp.js) against the library and scipy, and the
order in which the page's curve and the server's answer are shown.

The oracle is the Python library (fairspline.interpolate, fairspline.fit) and, for natural
ends, scipy.interpolate.make_interp_spline with R'' = R'''' = 0 at both ends (SPEC §4).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from page_actions import IDLE
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline.generation import parameters
from fairspline.geometry import arc_length
from fairspline.web.convert import curve_document

pytestmark = pytest.mark.browser

RTOL = 1e-9
NATURAL = ([(2, 0.0), (4, 0.0)], [(2, 0.0), (4, 0.0)])

SOLVE = """async (cases) => {
  const { interpolateLocal, fitLocal } = await import('/static/interp.js');
  return cases.map((c) => {
    const r = c.fit ? fitLocal(c.points, c.gradients, c) : interpolateLocal(c.points, c);
    return r.doc ? { knots: r.doc.knots, cps: r.doc.control_points, system: r.system } : { why: r.why };
  });
}"""


def _points(m, closed, seed):
    rng = np.random.default_rng(seed)
    a = np.linspace(0.0, 2 * np.pi * (1 - 1 / m), m) if closed else np.linspace(0.0, 1.6 * np.pi, m)
    r = 20 * np.exp(0.25 * a)
    # uneven spacing, so chord and centripetal knots differ from uniform ones
    return np.c_[r * np.cos(a), 0.6 * r * np.sin(a)] + rng.normal(0.0, 0.4, (m, 2))


def _rel(a, b):
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


def test_page_solve_equals_the_library_and_scipy(module_page):
    cases, expected = [], []
    for m in (5, 13, 40):
        for par in ("uniform", "chord", "centripetal"):
            for closed in (False, True):
                for with_grads in (False, True):
                    P = _points(m, closed, m)
                    case = {"points": P.tolist(), "parametrization": par, "closed": closed}
                    kw = {}
                    if with_grads:
                        idx = [0, 1, m - 2, m - 1]
                        G = np.random.default_rng(m + 1).normal(0.0, 6.0, (4, 2))
                        case["gradients"] = [{"index": i, "vector": g.tolist()} for i, g in zip(idx, G)]
                        kw["gradients"] = {i: g for i, g in zip(idx, G)}
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        res = fs.interpolate(P, parametrization=par, closed=closed, **kw)
                    cases.append(case)
                    expected.append((f"interpolate m={m} {par} closed={closed} gradients={with_grads}", P, res))
            # fit (paper §3.2): a gradient at every point, least squares for m > 4
            P = _points(m, False, m + 7)
            t = parameters(P, par)
            G = np.gradient(P, t, axis=0) * (1 + 0.1 * np.random.default_rng(m).normal(size=(m, 1)))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = fs.fit(P, G, parametrization=par)
            cases.append({"fit": True, "points": P.tolist(), "gradients": G.tolist(), "parametrization": par})
            expected.append((f"fit m={m} {par}", P, res))
    got = module_page.evaluate(SOLVE, cases)
    worst = 0.0
    for (name, P, res), case, out in zip(expected, cases, got):
        assert "why" not in out, f"{name}: the page left it to the server ({out.get('why')})"
        knots, cps = np.array(out["knots"]), np.array(out["cps"])
        assert knots.shape == res.curve.knots.shape and cps.shape == res.curve.control_points.shape, name
        assert _rel(knots, res.curve.knots) <= 1e-14, name
        err = _rel(cps, res.curve.control_points)
        assert err <= RTOL, f"{name}: control points differ by {err:.2e} (relative)"
        worst = max(worst, err)
        assert out["system"] == res.system, name
        if not case.get("fit") and not case["closed"] and "gradients" not in case:
            # the independent oracle: scipy's quintic with the same natural end conditions
            t = parameters(P, case["parametrization"])
            ref = make_interp_spline(t, P, k=5, bc_type=NATURAL)
            curve = fs.BSpline(knots, cps, 5)
            u = np.linspace(t[0], t[-1], 301)
            assert _rel(curve.evaluate(u), ref(u)) <= RTOL, name
    print(f"\npage vs library control points: worst relative difference {worst:.1e} over {len(cases)} systems")


def test_the_page_leaves_to_the_server_what_it_cannot_reproduce(module_page):
    out = module_page.evaluate("""async () => {
      const { solveDesign } = await import('/static/interp.js');
      const base = { parametrization: 'chord', closed: false, grads: [], fitGrads: [] };
      return [
        solveDesign({ ...base, method: 'fit', points: [[0, 0], [1, 1], [2, 0]], fitGrads: [[1, 1], [1, 0], [1, -1]] }),
        solveDesign({ ...base, method: 'natural', points: [[0, 0, 0], [1, 1, 1], [2, 0, 1]] }),
        solveDesign({ ...base, method: 'natural', points: [[0, 0], [1, 1], [1, 1], [2, 0]] }),
        solveDesign({ ...base, method: 'natural', points: [[0, 0], [1, 1], [2, 0]] }),
      ].map((r) => r.why || null);
    }""")
    assert out[0] and "underdetermined" in out[0]  # fit with 3 points: the server's minimum-energy solve
    assert out[1] and "space" in out[1]
    assert out[2] and "repeat" in out[2]  # the library's error message comes from the server
    assert out[3] is None


def test_regenerate_shows_the_page_solve_at_once_and_drops_a_stale_server_answer(module_page):
    pg = module_page
    a = np.linspace(0.0, 1.6 * np.pi, 30)
    pts = np.c_[20 * np.exp(0.25 * a) * np.cos(a), 20 * np.exp(0.25 * a) * np.sin(a)]
    pg.evaluate("(pts) => window.fsEditor.loadDesign({name: 'live', points: pts, method: 'natural', parametrization: 'chord'})", pts.tolist())
    pg.wait_for_function("() => window.fsEditor.current && window.fsEditor.current.c.breaks.length === 30 && window.fsEditor.idle()")
    out = pg.evaluate("""async () => {
      const gen = await import('/static/generation.js');
      const { state, idle } = await import('/static/state.js');
      const { solveDesign } = await import('/static/interp.js');
      const P = state.design.points;
      state.metrics.localCheck.length = 0;
      // an edit: the page's curve at once (synchronously), the server's request under way
      P[12] = [P[12][0] + 3, P[12][1] - 2];
      const first = gen.regenerate();
      const atOnce = state.current.doc.control_points;
      const wantFirst = solveDesign(state.design).doc.control_points;
      // a drag move before that answer: a newer page solve, the server's confirmation deferred
      state.dragging = { kind: 'point', i: 12, moved: true };
      P[12] = [P[12][0] - 5, P[12][1] + 4];
      gen.regenerate();
      const wantSecond = solveDesign(state.design).doc.control_points;
      const deferred = !idle() && state.generation.confirmTimer !== null;
      await first;  // the first answer arrived: older than the curve shown, so dropped
      const afterStale = state.current.doc.control_points;
      state.dragging = null;
      gen.confirmNow();
      return { atOnce, wantFirst, wantSecond, deferred, afterStale, point: P[12] };
    }""")
    assert np.array_equal(out["atOnce"], out["wantFirst"])  # shown before any answer
    assert out["deferred"]
    assert np.array_equal(out["afterStale"], out["wantSecond"])  # the stale answer did not replace it
    pg.wait_for_function(IDLE)
    doc = pg.evaluate("() => window.fsEditor.current.doc")
    P = np.array(pg.evaluate("() => window.fsEditor.design.points"))
    assert np.allclose(P[12], out["point"])
    ref = fs.interpolate(P, parametrization="chord").curve  # the server's confirmation, shown last
    assert _rel(doc["control_points"], ref.control_points) <= 1e-12


def test_a_mouse_drag_draws_page_solves_the_server_confirms(module_page):
    pg = module_page
    pts = _points(40, False, 3)
    pg.evaluate("(pts) => window.fsEditor.loadDesign({name: 'drag', points: pts, method: 'natural', parametrization: 'centripetal'})", pts.tolist())
    pg.wait_for_function("() => window.fsEditor.current && window.fsEditor.current.c.breaks.length === 40 && window.fsEditor.idle()")
    pg.wait_for_timeout(100)
    pg.evaluate("""async () => { const { state } = await import('/static/state.js');
                   state.metrics.localCheck.length = 0; state.metrics.timings.request.length = 0; }""")
    b = pg.locator('#layer-points circle[data-index="20"]').bounding_box()
    x, y = b["x"] + b["width"] / 2, b["y"] + b["height"] / 2
    pg.mouse.move(x, y)
    pg.mouse.down()
    for k in range(12):
        pg.mouse.move(x + 2 * k, y - k)
        pg.wait_for_timeout(16)
    # mid-drag: the curve shown is the page's solve through the point where it is now
    mid = pg.evaluate("""async () => { const { state } = await import('/static/state.js');
                         const cm = await import('/static/curvemath.js');
                         const c = state.current.c, i = 20;
                         const r = cm.evaluate(c, c.breaks[i], 0)[0], p = state.design.points[i];
                         return { gap: Math.hypot(r[0] - p[0], r[1] - p[1]) }; }""")
    pg.mouse.up()
    pg.wait_for_function(IDLE)
    assert mid["gap"] <= 1e-9 * 100
    metrics = pg.evaluate("""async () => { const { state } = await import('/static/state.js');
                             return { check: state.metrics.localCheck, requests: state.metrics.timings.request.length }; }""")
    assert metrics["requests"] >= 1 and metrics["check"], "the server confirmed the drag's last curve"
    assert max(metrics["check"]) <= RTOL
    P = np.array(pg.evaluate("() => window.fsEditor.design.points"))
    doc = pg.evaluate("() => window.fsEditor.current.doc")
    ref = fs.interpolate(P, parametrization="centripetal").curve
    assert _rel(doc["control_points"], ref.control_points) <= 1e-12


def test_page_samples_match_the_library_curve(module_page):
    # curvemath.js samples from each span's power form: positions and curvature at its
    # stations' parameters against the library's evaluation of the same curve
    a = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    res = fs.interpolate(np.c_[30 * np.cos(a), 12 * np.sin(a) + 3 * np.cos(3 * a)], closed=True, parametrization="chord")
    c = fs.BSpline([0, 0, 0, 0, 1, 1, 2, 3.5, 3.5, 3.5, 3.5], [[0, 0], [1, 2], [2, -1], [3, 3], [5, 0], [6, 1], [7, 0]], 3)
    for curve in (res.curve, c):
        s = module_page.evaluate("""async (doc) => { const cm = await import('/static/curvemath.js');
                                    const s = cm.sample(cm.makeCurve(doc), 401);
                                    return { t: Array.from(s.t), x: Array.from(s.x), y: Array.from(s.y), kappa: Array.from(s.kappa),
                                             perimeter: s.perimeter }; }""", curve_document(curve))
        t = np.array(s["t"])
        R = curve.evaluate(t)
        assert _rel(np.c_[s["x"], s["y"]], R) <= 1e-12
        d1, d2 = curve.evaluate(t, 1), curve.evaluate(t, 2)
        kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3
        assert _rel(s["kappa"], kappa) <= 1e-10
        # 4-point Gauss-Legendre on 8 sub-intervals per span: about 1e-9 relative on this cubic
        assert abs(s["perimeter"] - arc_length(curve)) <= 1e-8 * s["perimeter"]
        # stations equally spaced in arc length
        gaps = np.hypot(np.diff(R[:, 0]), np.diff(R[:, 1]))
        assert np.ptp(gaps) <= 1e-3 * gaps.mean()

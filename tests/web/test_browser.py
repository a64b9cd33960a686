"""End-to-end tests of the editor in real headless Chromium (Debian chromium via Playwright).

Every step saves a screenshot under test-artifacts/web/.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from page_actions import IDLE, drag

pytestmark = pytest.mark.browser



def _state(page, expr):
    return page.evaluate(f"() => {expr}")


def _kappa(page):
    return np.array(_state(page, "Array.from(window.fsEditor.current.samples.kappa)"))


def _drag(page, start, end, steps=12):
    drag(page, start, end, steps, settle_ms=50)


def test_page_opens_with_the_example_curve_and_comb(page, artifacts, live_server):
    d_curve = page.get_attribute("#curve-path", "d")
    d_comb = page.get_attribute("#comb-path", "d")
    assert d_curve and d_curve.count("L") > 100
    assert d_comb and d_comb.count("M") > 100
    assert page.locator("#layer-points circle").count() == 10
    assert page.locator("#layer-knots circle").count() == 10
    assert page.locator("#graph-current").count() == 1
    assert page.locator("#report-system").text_content() == "determined"
    # the page's own sampling (curvemath.js) agrees with the library's profile
    doc = _state(page, "window.fsEditor.current.doc")
    m = int(_state(page, "window.fsEditor.current.samples.m"))
    import httpx

    ref = httpx.post(live_server + "/api/analyze", json={"curve": doc, "samples": m}).json()["profile"]
    k = _kappa(page)
    assert np.allclose(k, ref["kappa"], atol=1e-6 * np.abs(ref["kappa"]).max())
    assert np.isclose(_state(page, "window.fsEditor.current.samples.perimeter"), ref["perimeter"], rtol=1e-9)
    page.screenshot(path=str(artifacts / "01-example.png"))


def test_dragging_a_point_changes_the_curve_and_comb(page, artifacts):
    before_curve = page.get_attribute("#curve-path", "d")
    before_comb = page.get_attribute("#comb-path", "d")
    k0 = _kappa(page)
    p = page.locator('#layer-points circle[data-index="4"]').bounding_box()
    start = (p["x"] + p["width"] / 2, p["y"] + p["height"] / 2)
    _drag(page, start, (start[0] + 40, start[1] - 35))
    assert page.get_attribute("#curve-path", "d") != before_curve
    assert page.get_attribute("#comb-path", "d") != before_comb
    k1 = _kappa(page)
    assert np.abs(k1 - k0).max() > 0.1 * np.abs(k0).max()
    # the point is where it was dropped, and the curve still passes through it
    end = (start[0] + 40, start[1] - 35)
    assert np.allclose(page.evaluate("() => window.fsEditor.screenOf(...window.fsEditor.design.points[4])"), end, atol=1.0)
    knot4 = page.evaluate("() => { const k = window.fsEditor.current.samples.knots[4]; return window.fsEditor.screenOf(k.x, k.y); }")
    assert np.allclose(knot4, end, atol=1.0)
    assert _state(page, "window.fsEditor.current.report.max_position_error") < 1e-9
    page.screenshot(path=str(artifacts / "02-dragged-point.png"))
    page.click("#btn-undo")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(50)
    assert np.allclose(_kappa(page), k0, atol=1e-9)
    page.click("#btn-redo")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(50)
    assert np.allclose(_kappa(page), k1, atol=1e-9)
    page.click("#btn-undo")
    page.wait_for_function(IDLE)
    # a click on the curve between points 4 and 5 inserts a point there; on empty space, at the nearer end
    t_mid = _state(page, "(window.fsEditor.current.c.breaks[4] + window.fsEditor.current.c.breaks[5]) / 2")
    on_curve = page.evaluate(
        """async (t) => { const m = await import('/static/curvemath.js'); const E = window.fsEditor;
             const [p] = m.evaluate(E.current.c, t, 0); return E.screenOf(p[0], p[1]); }""", t_mid)
    page.mouse.click(*on_curve)
    page.wait_for_function("() => window.fsEditor.design.points.length === 11 && window.fsEditor.idle()")
    pts = np.array(_state(page, "window.fsEditor.design.points"))
    box = page.locator("#curve-svg").bounding_box()
    assert np.allclose(page.evaluate("(p) => window.fsEditor.screenOf(p[0], p[1])", pts[5].tolist()), on_curve, atol=1.0)
    page.mouse.click(box["x"] + box["width"] - 20, box["y"] + 30)
    page.wait_for_function("() => window.fsEditor.design.points.length === 12 && window.fsEditor.idle()")
    page.screenshot(path=str(artifacts / "02b-added-points.png"))
    page.keyboard.press("Delete")  # the new point is selected
    page.wait_for_function("() => window.fsEditor.design.points.length === 11 && window.fsEditor.idle()")


def test_four_gradients_handle_drag_changes_the_curvature(page, artifacts):
    # the paper's uniform knots, where the paper's magnitude rule is |P_{i+1} - P_{i-1}| / 3
    page.select_option("#parametrization", "uniform")
    page.wait_for_function(IDLE)
    page.wait_for_function("() => window.fsEditor.current && window.fsEditor.current.doc.knots[1] - window.fsEditor.current.doc.knots[0] === 1")
    k_natural = _kappa(page)
    page.check('input[name=method][value="gradients"]')
    page.wait_for_function(IDLE)
    # conditions, not fixed waits: a busy machine draws later than any fixed delay
    page.wait_for_function("() => document.querySelectorAll('#layer-handles circle').length === 4")
    assert page.locator("#layer-handles circle").count() == 4
    # started from the natural curve's own end derivatives: the same curve
    assert np.allclose(_kappa(page), k_natural, atol=1e-6 * np.abs(k_natural).max())
    assert "determined" in page.locator("#system-live").inner_text()
    h = page.locator('#layer-handles circle[data-grad="0"]').bounding_box()
    start = (h["x"] + h["width"] / 2, h["y"] + h["height"] / 2)
    _drag(page, start, (start[0] - 6, start[1] - 10))
    k = _kappa(page)
    assert np.abs(k - k_natural).max() > 0.2 * np.abs(k_natural).max()
    # the dragged handle is the gradient the curve now has at point 0, exactly
    g = np.array(_state(page, "window.fsEditor.design.grads[0]"))
    d1 = np.array(page.evaluate("""async () => { const m = await import('/static/curvemath.js');
        const c = window.fsEditor.current.c; return m.evaluate(c, c.breaks[0], 1)[1]; }"""))
    assert np.allclose(d1, g, rtol=1e-8, atol=1e-9 * np.hypot(*g))
    assert _state(page, "window.fsEditor.current.report.max_direction_error_deg") < 1e-6
    page.screenshot(path=str(artifacts / "03-four-gradients.png"))
    # "Paper magnitudes" keeps the directions and sets |d_i| = |P_{i+1} - P_{i-1}| / 3 (one-sided
    # |P_1 - P_0| / 3 at the first point) on the uniform knots
    before = np.array(_state(page, "window.fsEditor.design.grads"))
    page.evaluate("() => { window.__gradsBefore = JSON.stringify(window.fsEditor.design.grads); }")
    page.click("#btn-paper-magnitude")
    page.wait_for_function("() => JSON.stringify(window.fsEditor.design.grads) !== window.__gradsBefore")
    page.wait_for_function("() => window.fsEditor.idle()")
    after = np.array(_state(page, "window.fsEditor.design.grads"))
    P = np.array(_state(page, "window.fsEditor.design.points"))
    assert np.isclose(np.hypot(*after[0]), np.hypot(*(P[1] - P[0])) / 3, rtol=1e-9)
    assert np.isclose(np.hypot(*after[1]), np.hypot(*(P[2] - P[0])) / 3, rtol=1e-9)
    unit = lambda v: v / np.linalg.norm(v, axis=1)[:, None]  # noqa: E731
    assert np.allclose(unit(after), unit(before), atol=1e-12)
    page.check('input[name=method][value="fit"]')
    page.wait_for_function(IDLE)
    page.wait_for_function("() => document.querySelectorAll('#layer-handles circle').length === 10")
    assert page.locator("#layer-handles circle").count() == 10
    assert "overdetermined: 20 equations, 14 unknowns" in page.locator("#system-live").inner_text()
    assert page.locator("#report-system").text_content() == "overdetermined"
    page.screenshot(path=str(artifacts / "04-points-with-gradients.png"))
    # Table 1 live: deleting points walks the system from over- to exactly to under-determined
    for m in range(9, 2, -1):
        page.locator('#layer-points circle[data-index="1"]').click(button="right")
        page.wait_for_function(f"() => window.fsEditor.design.points.length === {m} && window.fsEditor.idle()")
        page.wait_for_timeout(30)
        if m == 4:
            assert page.locator("#system-live").inner_text() == "determined: 8 equations, 8 unknowns"
            assert page.locator("#report-system").text_content() == "determined"
    assert page.locator("#system-live").inner_text() == "underdetermined: 6 equations, 7 unknowns"
    assert page.locator("#report-system").text_content() == "underdetermined"
    assert _state(page, "window.fsEditor.current.report.exact") is True
    page.screenshot(path=str(artifacts / "04b-underdetermined.png"))


def _pct(text):
    return float(text.replace("%", "").strip())


def test_fit_target_and_modify_lowers_the_shown_error(page, artifacts):
    page.select_option("#target-kind", "polynomial_fit")
    page.select_option("#poly-degree", "1")
    page.click("#btn-fit-target")
    page.wait_for_selector("#error-rms")
    before = _pct(page.inner_text("#error-rms"))
    assert page.locator("#poly-coeffs input").count() == 2
    assert page.locator("#graph-target").count() == 1
    page.screenshot(path=str(artifacts / "05-target.png"))
    # the coefficients are editable: doubling the slope moves the target line, undo restores it
    line = page.get_attribute("#graph-target", "d")
    c1 = float(page.input_value("#coef-1"))
    page.fill("#coef-1", str(2 * c1))
    page.dispatch_event("#coef-1", "change")
    page.wait_for_function("(d) => document.querySelector('#graph-target').getAttribute('d') !== d", arg=line)
    assert np.isclose(_state(page, "window.fsEditor.target.target.coefficients[1]"), 2 * c1)
    page.click("#btn-undo")
    page.wait_for_function("(d) => document.querySelector('#graph-target').getAttribute('d') === d", arg=line)
    assert np.isclose(float(page.input_value("#coef-1")), c1)
    assert np.isclose(_pct(page.inner_text("#error-rms")), before)
    page.click("#btn-modify")
    page.wait_for_selector("#btn-accept", state="visible", timeout=30000)
    after = _pct(page.inner_text("#error-rms"))
    assert after < 0.5 * before, (before, after)
    assert page.locator("#layer-original path").count() >= 1
    assert page.locator("#graph-original").count() == 1
    assert "→" in page.inner_text("#fair-log")
    page.screenshot(path=str(artifacts / "06-modified.png"))
    modified = _kappa(page)
    page.click("#btn-revert")
    assert not np.allclose(_kappa(page), modified)
    page.click("#btn-undo")  # back before the target fit: no target
    page.wait_for_function(IDLE)


def test_export_downloads_a_dxf_that_ezdxf_reads(page, artifacts):
    import ezdxf

    page.select_option("#export-format", "dxf")
    with page.expect_download() as info:
        page.click("#btn-export")
    path = artifacts / "export.dxf"
    info.value.save_as(str(path))
    assert info.value.suggested_filename.endswith(".dxf")
    doc = ezdxf.readfile(str(path))
    (spline,) = doc.modelspace().query("SPLINE")
    assert spline.dxf.degree == 5
    cp = np.array(spline.control_points)[:, :2]
    pts = np.array(_state(page, "window.fsEditor.design.points"))
    assert np.allclose(cp[0], pts[0], atol=1e-9) and np.allclose(cp[-1], pts[-1], atol=1e-9)
    page.screenshot(path=str(artifacts / "07-exported.png"))


def test_drag_to_redrawn_comb_latency_at_100_points(page, artifacts):
    a = np.linspace(0.0, 1.6 * np.pi, 100)  # a logarithmic spiral, 100 points
    pts = np.c_[20 * np.exp(0.25 * a) * np.cos(a), 20 * np.exp(0.25 * a) * np.sin(a)]
    page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'hundred', points: pts, method: 'natural'})", pts.tolist())
    page.wait_for_function("() => window.fsEditor.current && window.fsEditor.current.c.breaks.length === 100 && window.fsEditor.idle()")
    page.wait_for_timeout(200)
    page.evaluate("() => { window.__fsLatency.length = 0; for (const k in window.__fsTimings) window.__fsTimings[k].length = 0; }")
    p = page.locator('#layer-points circle[data-index="50"]').bounding_box()
    x, y = p["x"] + p["width"] / 2, p["y"] + p["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(60):  # a 60 Hz pointer: one move per frame
        page.mouse.move(x + 3 * np.sin(k / 9), y + 0.05 * k)
        page.wait_for_timeout(16)
    page.mouse.up()
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    lat = np.array(page.evaluate("() => window.__fsLatency"))
    assert lat.size >= 30
    median, p95 = float(np.median(lat)), float(np.percentile(lat, 95))
    import os

    report = {"load_average_1min": round(os.getloadavg()[0], 2), "points": 100, "moves": int(lat.size), "median_ms": round(median, 2), "p95_ms": round(p95, 2),
              "max_ms": round(float(lat.max()), 2)}
    parts = page.evaluate("() => window.__fsTimings")
    for kind, values in parts.items():
        report[f"{kind}_median_ms"] = round(float(np.median(values)), 2) if values else None
    (artifacts / "latency.json").write_text(json.dumps(report, indent=1))
    print(f"\ndrag-to-redrawn-comb at 100 points: median {median:.1f} ms, p95 {p95:.1f} ms over {lat.size} moves "
          f"(load average {os.getloadavg()[0]:.1f}; medians: request {report['request_median_ms']} ms, "
          f"sampling {report['sample_median_ms']} ms, drawing {report['draw_median_ms']} ms)")
    assert page.locator("#layer-points circle").count() == 100
    page.screenshot(path=str(artifacts / "08-hundred-points.png"))


def test_smoothing_preview_save_load_design_and_import(page, artifacts, tmp_path):
    page.select_option("#target-kind", "smoothed")
    page.wait_for_selector("#graph-target")
    page.fill("#smooth-iterations", "0")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.target.target.kind === 'samples'")
    page.wait_for_timeout(300)
    raw = page.get_attribute("#graph-target", "d")
    page.fill("#smooth-iterations", "250")
    page.wait_for_function("(d) => document.querySelector('#graph-target').getAttribute('d') !== d", arg=raw)
    assert page.inner_text("#smooth-iterations-out") == "250"
    page.screenshot(path=str(artifacts / "09-smoothed-target.png"))
    # save the design, change it, load it back
    with page.expect_download() as info:
        page.click("#btn-save")
    saved = tmp_path / "design.json"
    info.value.save_as(str(saved))
    doc = json.loads(saved.read_text())
    assert doc["format"] == "fairspline.design" and doc["target"]["kind"] == "smoothed"
    assert doc["target"]["iterations"] == 250 and len(doc["points"]) == 10
    p = page.locator('#layer-points circle[data-index="2"]')
    p.click(button="right")  # delete a point
    page.wait_for_function("() => window.fsEditor.design.points.length === 9 && window.fsEditor.idle()")
    page.set_input_files("#file-design", str(saved))
    page.wait_for_function("() => window.fsEditor.design.points.length === 10 && window.fsEditor.idle()")
    assert page.input_value("#smooth-iterations") == "250"
    # import a CSV of points with gradients: the page switches to points-with-gradients
    csv = tmp_path / "pts.csv"
    csv.write_text("x,y,dx,dy\n0,0,10,5\n10,4,10,2.5\n20,5,10,0\n30,3,10,-2.5\n40,0,10,-4\n")
    page.set_input_files("#file-import", str(csv))
    page.wait_for_function("() => window.fsEditor.design.points.length === 5 && window.fsEditor.idle() && window.fsEditor.current")
    assert page.is_checked('input[name=method][value="fit"]')
    assert page.locator("#report-system").text_content() == "overdetermined"
    page.screenshot(path=str(artifacts / "10-imported-csv.png"))


def test_docs_page_lists_the_endpoints_and_models(browser, live_server, artifacts):
    pg = browser.new_page()
    pg.goto(live_server + "/docs")
    pg.wait_for_selector("#model-InterpolateRequest")
    text = pg.inner_text("#ops")
    for path in ("/api/interpolate", "/api/fit", "/api/analyze", "/api/target", "/api/fair", "/api/export"):
        assert path in text
    pg.screenshot(path=str(artifacts / "11-docs.png"), full_page=False)
    pg.close()


def test_display_toggles_and_comb_scale(page, artifacts):
    for box, path in (("#show-radius", "#radius-path"), ("#show-deriv", "#deriv-path"), ("#show-polygon", "#polygon-path")):
        assert not page.get_attribute(path, "d")
        page.check(box)
        assert page.get_attribute(path, "d").count("L") >= 13
    page.screenshot(path=str(artifacts / "12-all-displays.png"))
    page.uncheck("#show-comb")
    assert page.get_attribute("#comb-path", "d") == ""
    page.check("#show-comb")
    page.uncheck("#show-knots")
    assert page.locator("#layer-knots circle").count() == 0

    def tooth_length():
        d = page.get_attribute("#comb-path", "d")
        seg = d.split("M")[len(d.split("M")) // 2]
        (ax, ay), (bx, by) = [tuple(map(float, p.split())) for p in seg.split("L")]
        return np.hypot(bx - ax, by - ay)

    t1 = tooth_length()
    page.fill("#comb-scale", "1")  # 10x
    assert np.isclose(tooth_length(), 10 * t1, rtol=0.02)
    page.select_option("#graph-quantity", "curvature")
    page.screenshot(path=str(artifacts / "13-curvature-graph.png"))


def test_closed_chord_curve_and_a_family_target(page, artifacts):
    page.select_option("#parametrization", "chord")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(50)
    knots = _state(page, "window.fsEditor.current.doc.knots")
    assert not np.allclose(np.diff(knots[5:-5]), 1.0)  # chord-length knots, not uniform
    page.check("#closed")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    x = np.array(_state(page, "Array.from(window.fsEditor.current.samples.x)"))
    y = np.array(_state(page, "Array.from(window.fsEditor.current.samples.y)"))
    assert np.hypot(x[0] - x[-1], y[0] - y[-1]) < 1e-9 * np.ptp(x)  # the curve closes
    assert "determined" in page.locator("#system-live").inner_text()
    page.select_option("#target-kind", "arc")
    page.wait_for_selector("#param-radius")
    page.fill("#param-radius", "12")
    page.dispatch_event("#param-radius", "change")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.target.target.kind === 'arc' && window.fsEditor.target.target.radius === 12")
    page.select_option("#target-kind", "log_aesthetic")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.target.target.kind === 'log_aesthetic'")
    assert page.locator("#target-family input").count() == 3
    page.screenshot(path=str(artifacts / "14-closed-chord-log-aesthetic.png"))


def test_a_running_modification_can_be_cancelled_from_the_page(page, artifacts):
    a = np.linspace(0.0, 2.5, 60)
    pts = np.c_[30 * a + 3 * np.sin(7 * a), 20 * np.sin(a) + 2 * np.cos(9 * a)]
    page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'sixty', points: pts, method: 'natural'})", pts.tolist())
    page.wait_for_function("() => window.fsEditor.current && window.fsEditor.current.c.breaks.length === 60 && window.fsEditor.idle()")
    page.select_option("#target-kind", "polynomial_fit")
    page.select_option("#poly-space", "curvature")
    page.click("#btn-fit-target")
    page.wait_for_selector("#error-rms")
    page.fill("#fair-max-iter", "1000")
    page.click("#btn-modify")
    page.wait_for_function("() => /iteration <b>[1-9]/.test(document.querySelector('#fair-log').innerHTML)")
    page.click("#btn-cancel")
    page.wait_for_selector("#btn-accept", state="visible", timeout=20000)
    log = page.inner_text("#fair-log")
    assert log.startswith("cancelled after"), log
    assert int(log.split("after")[1].split("iterations")[0]) < 1000
    page.screenshot(path=str(artifacts / "15-cancelled.png"))


def test_curvemath_matches_the_library_on_other_degrees_and_knots(page):
    """The page's sampler against fairspline.profile: chord knots, a clamped cubic, a closed quintic."""
    import fairspline as fs
    from fairspline.io.json_ import curve_to_dict

    a = np.linspace(0.0, 2.0, 9)
    pts = np.c_[12 * a + np.sin(5 * a), 8 * np.sin(a) + np.cos(4 * a) * (1 + a)]
    ring = np.c_[10 * np.cos(np.linspace(0, 2 * np.pi, 11)[:-1]), 6 * np.sin(np.linspace(0, 2 * np.pi, 11)[:-1])]
    knots3 = np.r_[[0.0] * 4, [0.7, 1.1, 2.9, 3.0], [4.5] * 4]
    curves = {
        "chord": fs.interpolate(pts, parametrization="chord").curve,
        "cubic": fs.BSpline(knots3, pts[:8], 3),
        "closed": fs.interpolate(ring, closed=True).curve,
    }
    for name, curve in curves.items():
        m = 157
        got = page.evaluate(
            """async ([doc, m]) => { const cm = await import('/static/curvemath.js');
                 const s = cm.sample(cm.makeCurve(doc), m);
                 return {x: Array.from(s.x), y: Array.from(s.y), kappa: Array.from(s.kappa), L: s.perimeter,
                         knots: s.knots.map((k) => k.s)}; }""",
            [curve_to_dict(curve), m],
        )
        ref = fs.profile(curve, m)
        assert np.isclose(got["L"], ref.perimeter, rtol=1e-9), name
        assert np.allclose(np.c_[got["x"], got["y"]], ref.points, atol=1e-7 * curve.size()), name
        assert np.allclose(got["kappa"], ref.kappa, atol=1e-6 * np.abs(ref.kappa).max()), name
        assert np.allclose(got["knots"], ref.knot_s, atol=1e-9 * ref.perimeter), name


def test_server_messages_that_echo_input_are_shown_as_text(page):
    """A target parameter name the server refuses comes back in its message; the page shows it
    as text and never parses it as markup."""
    bad = '<img id="injected" src="x">'
    page.evaluate("(bad) => window.fsEditor.loadDesign({name: 'x', points: [[0, 0], [10, 6], [20, 4], [30, 0]],"
                  " method: 'natural', target: {kind: 'arc', params: {[bad]: 1}}})", bad)
    page.wait_for_function("(bad) => document.querySelector('#target-error').textContent.includes(bad)", arg=bad)
    assert "params must be among radius" in page.inner_text("#target-error")
    assert page.locator("#injected").count() == 0


def test_log_curvature_graph_of_the_example_shows_its_slope(page, artifacts, live_server):
    page.select_option("#graph-quantity", "lcg")
    page.wait_for_selector("#lcg-alpha")
    label = page.locator("#lcg-alpha").text_content()
    assert label.startswith("α = ")
    # the slope written is the server's least-squares slope for the example curve
    import httpx

    doc = _state(page, "window.fsEditor.current.doc")
    ref = httpx.post(live_server + "/api/lcg", json={"curve": doc, "samples": 201}).json()
    assert float(label.removeprefix("α = ").replace("−", "-")) == pytest.approx(ref["alpha"], abs=1e-3)
    assert page.get_attribute("#graph-lcg", "d").count("L") > 20
    assert page.locator("#graph-lcg-fit").count() == 1
    # a log-aesthetic target adds its own line and slope
    page.select_option("#target-kind", "log_aesthetic")
    page.wait_for_selector("#graph-lcg-target")
    assert page.locator("#lcg-target-alpha").text_content().startswith("target α = ")
    assert page.locator("#graph-legend").inner_text().count("log-aesthetic target") == 1
    page.screenshot(path=str(artifacts / "17-log-curvature-graph.png"))
    page.select_option("#graph-quantity", "radius")
    page.wait_for_selector("#graph-current")
    assert page.locator("#lcg-alpha").count() == 0

"""Editor usability in real headless Chromium at a 1400x900 viewport: shortcuts after a checkbox
or select was used, a one-row toolbar whatever the status says, the fairing button without
scrolling, imports fitted to the view, thinned point markers, undo steps that all change the
design, and the distribution graph's readout, cursor link with the curve view, and zoom.
Screenshots go to test-artifacts/web/.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from page_actions import IDLE, drag

from fairspline import BSpline

pytestmark = pytest.mark.browser

AIRFOIL = Path(__file__).resolve().parents[1] / "data" / "corpus" / "airfoils" / "e387.dat"  # 61 points
STATE = "(async () => (await import('/static/state.js')).state)()"


def _js(page, expr, arg=None):
    return page.evaluate(f"(arg) => {expr}", arg)


def _at_1400x900(page):
    page.set_viewport_size({"width": 1400, "height": 900})
    page.wait_for_timeout(150)
    page.click("#btn-fit-view")


def _import_airfoil(page):
    page.set_input_files("#file-import", str(AIRFOIL))
    page.wait_for_function("() => window.fsEditor.design.points.length === 61 && window.fsEditor.idle()", timeout=20000)
    page.wait_for_timeout(250)


def _svg_box(page):
    return page.locator("#curve-svg").bounding_box()


def _path_points(d):
    """The vertices of an SVG path of M/L commands."""
    out = []
    for seg in d.replace("M", "|").replace("L", "|").split("|"):
        if seg.strip():
            x, y = seg.split()
            out.append((float(x), float(y)))
    return np.array(out)


def _press_ctrl_z(page):
    page.keyboard.press("Control+z")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(120)


# ------------------------------------------------------------------ 1. keys


def test_shortcuts_work_after_a_checkbox_or_select_but_not_in_text_fields(page, artifacts):
    curve0 = _js(page, "window.fsEditor.current.doc")
    page.click("#closed")  # the checkbox keeps the focus
    page.wait_for_function("() => window.fsEditor.design.closed && window.fsEditor.idle()")
    assert _js(page, "document.activeElement.id") == "closed"
    assert _js(page, "window.fsEditor.current.doc") != curve0
    _press_ctrl_z(page)
    assert _js(page, "window.fsEditor.design.closed") is False and not page.is_checked("#closed")
    assert _js(page, "window.fsEditor.current.doc") == curve0
    # a select keeps the focus too; Ctrl+Z undoes its change
    page.focus("#parametrization")
    page.select_option("#parametrization", "uniform")
    page.wait_for_function("() => window.fsEditor.design.parametrization === 'uniform' && window.fsEditor.idle()")
    assert _js(page, "document.activeElement.id") == "parametrization"
    _press_ctrl_z(page)
    assert _js(page, "window.fsEditor.design.parametrization") == "chord"
    assert page.input_value("#parametrization") == "chord"
    # a letter shortcut on a focused checkbox: C toggles the comb
    page.focus("#show-knots")
    page.keyboard.press("c")
    assert not page.is_checked("#show-comb") and page.get_attribute("#comb-path", "d") == ""
    page.keyboard.press("c")
    assert page.is_checked("#show-comb")
    # a text field keeps its keys: the letter is typed, Ctrl+Z undoes the typing, not the design
    page.click("#closed")
    page.wait_for_function("() => window.fsEditor.design.closed && window.fsEditor.idle()")
    page.fill("#auto-tolerance", "")
    page.focus("#auto-tolerance")
    page.keyboard.type("c")
    assert page.input_value("#auto-tolerance") == "c" and page.is_checked("#show-comb")
    page.keyboard.press("Control+z")
    page.wait_for_timeout(150)
    assert _js(page, "window.fsEditor.design.closed") is True
    # Enter accepts the fairing, also with the focus on a button of the panel
    page.fill("#auto-tolerance", "0.3")
    page.click("#btn-auto-fair")
    page.wait_for_function("() => window.fsEditor.compare && window.fsEditor.idle()", timeout=30000)
    page.focus("#btn-auto-fair")
    page.keyboard.press("Enter")
    page.wait_for_function("() => window.fsEditor.design.curve && !window.fsEditor.compare && window.fsEditor.idle()")


# ------------------------------------------------------------------ 2. layout and undo


def test_a_long_warning_keeps_the_toolbar_one_row_and_fairing_needs_no_scroll(page, artifacts):
    _at_1400x900(page)
    bar0 = page.locator("header.toolbar").bounding_box()
    btn = page.locator("#btn-auto-fair").bounding_box()
    # the fairing button shows without scrolling: inside the window and the controls' visible box
    panel = page.locator("aside.controls").bounding_box()
    assert btn["y"] + btn["height"] <= min(900, panel["y"] + panel["height"]), (btn, panel)
    assert _js(page, "document.querySelector('aside.controls').scrollTop") == 0
    cx, cy = btn["x"] + btn["width"] / 2, btn["y"] + btn["height"] / 2
    assert _js(page, "document.elementFromPoint(arg[0], arg[1]).id", [cx, cy]) == "btn-auto-fair"
    # a target's options open above it: the button stays in reach (it sticks to the panel's foot)
    page.select_option("#target-kind", "polynomial_fit")
    page.wait_for_selector("#btn-fit-target", state="visible")
    btn = page.locator("#btn-auto-fair").bounding_box()
    assert btn["y"] + btn["height"] <= min(900, panel["y"] + panel["height"]), (btn, panel)
    cx, cy = btn["x"] + btn["width"] / 2, btn["y"] + btn["height"] / 2
    assert _js(page, "document.elementFromPoint(arg[0], arg[1]).id", [cx, cy]) == "btn-auto-fair"
    page.select_option("#target-kind", "none")
    _import_airfoil(page)
    page.select_option("#parametrization", "uniform")  # uniform knots on uneven points: the library warns at length
    page.wait_for_function("() => window.fsEditor.design.parametrization === 'uniform' && window.fsEditor.idle()")
    page.wait_for_function("() => document.querySelector('#status').innerText.endsWith('1 warning')")
    status = page.inner_text("#status")
    assert status.endswith("· 1 warning"), status
    bar = page.locator("header.toolbar").bounding_box()
    assert bar["height"] == bar0["height"], (bar0, bar)
    # the warning itself is on a line over the curve view (the page keeps its layout), whole in
    # its tooltip, at most two lines high
    warn = page.locator("#view-warning")
    assert warn.is_visible() and "points are very unevenly spaced for uniform knots" in warn.inner_text()
    # in the page's words: the Knots menu, not the Python keyword
    assert "chord in the Knots menu" in warn.inner_text() and "parametrization=" not in warn.inner_text()
    assert "points are very unevenly spaced" in warn.get_attribute("title")
    wb, vb = warn.bounding_box(), _svg_box(page)
    assert wb["height"] < 46 and vb["y"] <= wb["y"] and wb["x"] + wb["width"] <= vb["x"] + vb["width"]
    assert page.get_attribute("#status", "title") == status
    sb = page.locator("#status").bounding_box()
    assert sb["x"] + sb["width"] <= bar["x"] + bar["width"] and sb["height"] < 20
    tops = _js(page, "Array.from(document.querySelectorAll('header.toolbar button, header.toolbar .button')).map((e) => e.getBoundingClientRect().height)")
    assert max(tops) < 32  # no label wrapped onto a second line
    page.screenshot(path=str(artifacts / "40-ux-long-warning-toolbar.png"))
    page.click("#btn-example")  # evenly spaced points: the warning goes
    page.wait_for_function("() => window.fsEditor.design.points.length === 10 && window.fsEditor.idle()")
    assert page.is_hidden("#view-warning") and "warning" not in page.inner_text("#status")


def test_an_import_fits_the_view_comb_included(page, artifacts):
    _at_1400x900(page)
    box = _svg_box(page)
    # zoom far out first: the view before the import says nothing about the new curve
    page.mouse.move(box["x"] + 100, box["y"] + 100)
    for _ in range(6):
        page.mouse.wheel(0, 400)
    page.wait_for_timeout(100)
    _import_airfoil(page)
    box = _svg_box(page)
    w, h = box["width"], box["height"]
    curve = _path_points(page.get_attribute("#curve-path", "d"))
    env = _path_points(page.get_attribute("#comb-envelope", "d"))
    for pts in (curve, env):
        assert (pts[:, 0] >= 0).all() and (pts[:, 0] <= w).all() and (pts[:, 1] >= 0).all() and (pts[:, 1] <= h).all()
    span = curve.max(axis=0) - curve.min(axis=0)
    assert span[0] > 0.4 * w  # the airfoil's chord fills a good part of the view
    page.screenshot(path=str(artifacts / "41-ux-import-fitted.png"))


def test_crowded_points_are_thinned_and_the_hovered_one_shows(page, artifacts):
    _at_1400x900(page)
    _import_airfoil(page)
    circles = page.locator("#layer-points circle")
    assert circles.count() == 61  # every point can still be grabbed
    painted = page.locator("#layer-points circle:not(.ghost)")
    n = painted.count()
    assert n <= 31, n
    radii = np.array(_js(page, "Array.from(document.querySelectorAll('#layer-points circle:not(.ghost)')).map((c) => +c.getAttribute('r'))"))
    assert radii.max() <= 3
    # the painted marks cover a small part of the curve's length on screen
    curve = _path_points(page.get_attribute("#curve-path", "d"))
    length = np.hypot(*np.diff(curve, axis=0).T).sum()
    assert (2 * radii).sum() < 0.25 * length
    # hovering a point that is not marked shows it in full; pressing it selects it
    ghost = int(_js(page, "+document.querySelector('#layer-points circle.ghost').dataset.index"))
    b = page.locator(f'#layer-points circle[data-index="{ghost}"]').bounding_box()
    c = (b["x"] + b["width"] / 2, b["y"] + b["height"] / 2)
    page.mouse.move(*c)
    page.wait_for_timeout(50)
    cls = page.get_attribute(f'#layer-points circle[data-index="{ghost}"]', "class")
    assert "hover" in cls and "ghost" not in cls
    assert float(page.get_attribute(f'#layer-points circle[data-index="{ghost}"]', "r")) >= 5
    page.screenshot(path=str(artifacts / "42-ux-thinned-markers.png"))
    page.mouse.down()
    page.mouse.up()
    page.wait_for_function(IDLE)
    page.mouse.move(c[0] + 200, c[1] + 200)
    page.wait_for_timeout(50)
    assert "selected" in page.get_attribute(f'#layer-points circle[data-index="{ghost}"]', "class")
    assert "ghost" not in page.get_attribute(f'#layer-points circle[data-index="{ghost}"]', "class")
    # zoomed in, the points are far enough apart to be marked all
    page.mouse.move(*c)
    for _ in range(4):
        page.mouse.wheel(0, -400)
    page.wait_for_timeout(100)
    assert page.locator("#layer-points circle.ghost").count() == 0


def test_every_undo_step_changes_the_design_and_shows_it(page, artifacts):
    page.click("#btn-example")  # the example again: nothing changed, nothing to undo
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    assert page.is_disabled("#btn-undo")
    page.click("#closed")
    page.wait_for_function("() => window.fsEditor.design.closed && window.fsEditor.idle()")
    for _ in range(2):  # "Example" on the example changes nothing the second time
        page.click("#btn-example")
        page.wait_for_function("() => !window.fsEditor.design.closed && window.fsEditor.current && window.fsEditor.idle()")
        page.wait_for_timeout(100)
    page.locator("#curve-svg").focus()
    assert page.is_enabled("#btn-undo")
    _press_ctrl_z(page)
    assert _js(page, "window.fsEditor.design.closed") is True  # one step back: the closed curve
    _press_ctrl_z(page)
    assert _js(page, "window.fsEditor.design.closed") is False
    assert page.is_disabled("#btn-undo")
    # a target family chosen (no target yet), fitted, a modification accepted: two steps back to
    # the start, each one changing the design (the family choice alone changed nothing)
    start = _js(page, "JSON.stringify(window.fsEditor.design)")
    page.select_option("#target-kind", "polynomial_fit")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.design.target && window.fsEditor.idle()")
    page.click("#btn-modify")
    page.wait_for_function("() => window.fsEditor.compare && window.fsEditor.idle()", timeout=30000)
    page.click("#btn-accept")
    page.wait_for_function("() => window.fsEditor.design.curve && window.fsEditor.idle()")
    page.locator("#curve-svg").focus()
    seen = [_js(page, "JSON.stringify(window.fsEditor.design)")]
    while not page.is_disabled("#btn-undo"):
        _press_ctrl_z(page)
        seen.append(_js(page, "JSON.stringify(window.fsEditor.design)"))
        assert seen[-1] != seen[-2], f"undo step {len(seen) - 1} changed nothing"
    assert len(seen) == 3 and seen[-1] == start  # two steps: the fitted target, then none
    # undo of an import: the design before it comes back into the view
    _at_1400x900(page)
    _import_airfoil(page)
    _press_ctrl_z(page)
    assert len(_js(page, "window.fsEditor.design.points")) == 10
    w, h = _svg_box(page)["width"], _svg_box(page)["height"]
    curve = _path_points(page.get_attribute("#curve-path", "d"))
    inside = (curve[:, 0] >= 0) & (curve[:, 0] <= w) & (curve[:, 1] >= 0) & (curve[:, 1] <= h)
    assert inside.mean() > 0.95
    page.screenshot(path=str(artifacts / "43-ux-undo-import.png"))


# ------------------------------------------------------------------ 3. graph readout and zoom


def _plot_box(page):
    """The graph's plot frame (page pixels): its first rect."""
    return page.locator("#graph-svg > rect").first.bounding_box()


def _readout(page):
    text = page.text_content("#graph-readout")
    parts = [p.strip() for p in text.split("·") if p.strip()]
    return {p.rsplit(" ", 1)[0]: float(p.rsplit(" ", 1)[1]) for p in parts}


def _arc_oracle(doc):
    """Arc length, points and signed curvature along the curve, from the library's B-spline."""
    c = BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])
    k, p = np.array(doc["knots"]), doc["degree"]
    t = np.linspace(k[p], k[-p - 1], 40001)
    d1, d2 = c.evaluate(t, 1), c.evaluate(t, 2)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    s = np.r_[0, np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))]
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed**3
    return s, c.evaluate(t), kappa


def test_graph_readout_marks_the_curve_and_the_curve_marks_the_graph(page, artifacts):
    _at_1400x900(page)
    page.select_option("#graph-quantity", "curvature")
    page.wait_for_timeout(100)
    doc = _js(page, "window.fsEditor.current.doc")
    s_ref, xy_ref, k_ref = _arc_oracle(doc)
    plot = _plot_box(page)
    x = plot["x"] + 0.37 * plot["width"]
    page.mouse.move(x, plot["y"] + 0.5 * plot["height"])
    page.wait_for_timeout(50)
    assert page.locator("#graph-readout").count() == 1
    r = _readout(page)
    assert abs(r["s̄"] - 0.37) < 0.01
    assert np.isclose(r["s̄"] * s_ref[-1], r["s"], rtol=2e-3)
    # the value at that arc length, from the library's own curve
    j = np.searchsorted(s_ref, r["s"])
    assert np.isclose(r["κ"], k_ref[j], rtol=5e-3, atol=1e-4 * np.abs(k_ref).max()), (r, k_ref[j])
    # the curve view marks that point
    mark = page.locator("#curve-cursor").bounding_box()
    want = _js(page, "window.fsEditor.screenOf(arg[0], arg[1])", xy_ref[j].tolist())
    assert np.hypot(mark["x"] + mark["width"] / 2 - want[0], mark["y"] + mark["height"] / 2 - want[1]) < 2.5
    page.screenshot(path=str(artifacts / "44-ux-graph-readout.png"))
    # leaving the graph clears both
    page.mouse.move(plot["x"] - 200, plot["y"] - 60)
    page.wait_for_timeout(50)
    assert page.locator("#graph-cursor").count() == 0 and page.locator("#curve-cursor").count() == 0
    # hovering the curve near a point of it marks the graph at that point's arc length
    j2 = int(0.8 * (len(s_ref) - 1))
    px, py = _js(page, "window.fsEditor.screenOf(arg[0], arg[1])", xy_ref[j2].tolist())
    page.mouse.move(px + 3, py + 2)
    page.wait_for_timeout(50)
    r2 = _readout(page)
    assert abs(r2["s"] - s_ref[j2]) < 0.01 * s_ref[-1], (r2, s_ref[j2])
    line = page.locator("#graph-cursor line").bounding_box()
    assert abs(line["x"] - (plot["x"] + s_ref[j2] / s_ref[-1] * plot["width"])) < 0.015 * plot["width"]
    page.screenshot(path=str(artifacts / "45-ux-curve-marks-graph.png"))


def test_graph_zoom_by_wheel_and_box_reset_by_double_click_and_handles_still_drag(page, artifacts):
    _at_1400x900(page)
    page.select_option("#graph-quantity", "curvature")
    page.wait_for_timeout(100)
    plot = _plot_box(page)
    geo0 = _js(page, f"{STATE}.then((s) => [s.graphGeometry.lo, s.graphGeometry.hi])")
    page.mouse.move(plot["x"] + 0.5 * plot["width"], plot["y"] + 0.5 * plot["height"])
    page.mouse.wheel(0, -300)  # zoom in on the value axis about the value under the pointer
    page.wait_for_timeout(100)
    z = _js(page, f"{STATE}.then((s) => s.graphZoom)")
    v_mid = 0.5 * (geo0[0] + geo0[1])
    f = np.exp(-300 * 0.0015)
    assert np.isclose(z["hi"] - z["lo"], f * (geo0[1] - geo0[0]), rtol=1e-6)
    assert np.isclose(0.5 * (z["lo"] + z["hi"]), v_mid, rtol=0.02, atol=0.02 * (geo0[1] - geo0[0]))
    assert (z["s0"], z["s1"]) == (0, 1) and page.locator("#graph-zoomed").count() == 1
    page.dblclick("#graph-svg", position={"x": plot["width"] / 2 + 52, "y": plot["height"] / 2 + 8})
    page.wait_for_timeout(100)
    assert _js(page, f"{STATE}.then((s) => s.graphZoom)") is None and page.locator("#graph-zoomed").count() == 0
    # a box drawn on the background zooms to it: s̄ 0.2 to 0.6, the middle half of the values
    a = (plot["x"] + 0.2 * plot["width"], plot["y"] + 0.25 * plot["height"])
    b = (plot["x"] + 0.6 * plot["width"], plot["y"] + 0.75 * plot["height"])
    drag(page, a, b, steps=8, settle_ms=50)
    z = _js(page, f"{STATE}.then((s) => s.graphZoom)")
    lo, hi = geo0
    assert np.isclose(z["s0"], 0.2, atol=0.01) and np.isclose(z["s1"], 0.6, atol=0.01)
    assert np.isclose(z["hi"], hi - 0.25 * (hi - lo), rtol=0.02) and np.isclose(z["lo"], lo + 0.25 * (hi - lo), atol=0.02 * (hi - lo))
    # the axis follows: its s labels lie within the zoomed range
    L = _js(page, "window.fsEditor.current.samples.perimeter")
    labels = [float(t) for t in _js(page, "Array.from(document.querySelectorAll('#graph-svg text[text-anchor=middle]')).map((e) => e.textContent)")]
    assert labels and min(labels) >= 0.2 * L - 1e-6 and max(labels) <= 0.6 * L + 1e-6
    page.screenshot(path=str(artifacts / "46-ux-graph-zoomed.png"))
    page.keyboard.press("f")  # fitting the view shows the whole graph again
    assert _js(page, f"{STATE}.then((s) => s.graphZoom)") is None
    # the target's handles on the graph still take the drag (no zoom box, the target moves)
    page.select_option("#target-kind", "polynomial_fit")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.idle()")
    page.wait_for_selector('#graph-svg [data-gh="3"]')
    hb = page.locator('#graph-svg [data-gh="3"]').bounding_box()
    start = (hb["x"] + hb["width"] / 2, hb["y"] + hb["height"] / 2)
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(start[0], start[1] - 6 * k)
    assert page.locator("#graph-zoom-box").count() == 0
    page.mouse.up()
    page.wait_for_function("() => window.fsEditor.design.target.kind === 'samples' && window.fsEditor.idle()", timeout=30000)
    assert _js(page, f"{STATE}.then((s) => s.graphZoom)") is None

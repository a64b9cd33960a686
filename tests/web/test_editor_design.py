"""End-to-end tests of designing in the editor (headless Debian Chromium via Playwright):
automatic fairing and its readouts, deviation colouring, editing after fairing, numeric entry,
snapping, shortcuts, drag-and-drop import of real data, robust comb scale and the log graph,
and field validation in the page's words.  Screenshots go to test-artifacts/web/.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

import httpx
import numpy as np
import pytest
from page_actions import IDLE, drag

from fairspline import BSpline
from fairspline.io import read_points

pytestmark = pytest.mark.browser

COMPARING = "() => window.fsEditor.compare && window.fsEditor.idle()"
CORPUS = Path(__file__).resolve().parents[1] / "data" / "corpus"


def _js(page, expr, arg=None):
    return page.evaluate(f"(arg) => {expr}", arg)


def _fmt4(v):
    """The page's fmt(v, 4) for ordinary magnitudes."""
    return f"{v:.4f}"


def _auto_fair(page, tolerance):
    page.fill("#auto-tolerance", str(tolerance))
    page.click("#btn-auto-fair")
    page.wait_for_function(COMPARING, timeout=30000)


def _drag(page, start, end, steps=10):
    drag(page, start, end, steps, settle_ms=80)


def _centre(page, selector):
    b = page.locator(selector).bounding_box()
    return (b["x"] + b["width"] / 2, b["y"] + b["height"] / 2)


def test_fair_within_tolerance_shows_the_results_readouts_and_deviation(page, artifacts, live_server):
    doc = _js(page, "window.fsEditor.current.doc")
    points = _js(page, "window.fsEditor.design.points")
    assert page.input_value("#fair-ends") == "G0"  # the default; the paper's choice is in the menu
    assert "fixed control points (paper)" in page.inner_text("#fair-ends")
    _auto_fair(page, 0.3)
    r = _js(page, "window.fsEditor.compare.result")
    ref = httpx.post(live_server + "/api/fair", json={"curve": doc, "target": "auto", "tolerance": 0.3, "points": points,
                                                      "ends": "G0", "stream": False}, timeout=60).json()
    assert np.isclose(r["max_deviation"], ref["max_deviation"], rtol=1e-12)
    assert page.inner_text("#summary-status") == ref["status"]
    assert page.inner_text("#summary-reason") == ref["reason"]  # this reason has no library spellings
    assert page.inner_text("#summary-max-dev") == _fmt4(ref["max_deviation"])
    assert page.inner_text("#summary-extrema") == f"{ref['extrema_before']} → {ref['extrema_after']}"
    assert page.inner_text("#summary-inflections") == f"{ref['inflections_before']} → {ref['inflections_after']}"
    assert f"{ref['perimeter_before']:.4f} → {ref['perimeter_after']:.4f}" in page.inner_text("#fair-summary")
    assert ref["extrema_after"] < ref["extrema_before"]  # the example's wiggles are faired out
    # no target was given: the graph does not judge the result against the distribution it reached
    assert page.locator("#reachable").count() == 0 and page.locator("#graph-unreached").count() == 0
    assert "the faired curve reached" in page.inner_text("#target-error")
    # the deviation colouring: the tolerance band and the curve in colour bands, the max written
    assert page.locator("#deviation-band").count() == 1
    assert page.locator("#layer-deviation path.dev-seg").count() >= 2
    assert page.inner_text("#deviation-max") == _fmt4(ref["max_deviation"])
    page.screenshot(path=str(artifacts / "20-fair-within-tolerance.png"))


def test_modify_colours_the_deviation_and_writes_the_apis_maximum(page, artifacts, live_server):
    page.select_option("#target-kind", "polynomial_fit")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.idle()")
    page.fill("#auto-tolerance", "0.5")
    doc = _js(page, "window.fsEditor.current.doc")
    tgt = _js(page, "window.fsEditor.target.target")
    points = _js(page, "window.fsEditor.design.points")
    page.click("#btn-modify")
    page.wait_for_function(COMPARING, timeout=30000)
    ref = httpx.post(live_server + "/api/fair", json={"curve": doc, "target": tgt, "tolerance": 0.5, "points": points,
                                                      "ends": "G0", "max_iterations": 60, "stream": False}, timeout=60).json()
    shown = page.inner_text("#deviation-max")
    assert shown == _fmt4(ref["max_deviation"]) and float(shown) <= 0.5
    assert page.locator("#layer-deviation path.dev-seg").count() >= 2
    assert page.locator("#deviation-band").count() == 1
    # the status is the result's own (never "converged" unless the result says so)
    assert page.inner_text("#summary-status") == ref["status"]
    page.screenshot(path=str(artifacts / "21-modify-deviation.png"))
    page.click("#btn-revert")
    page.wait_for_function(IDLE)
    assert page.locator("#layer-deviation path").count() == 0


def test_after_accept_control_points_edit_the_curve_and_undo_walks_back(page, artifacts):
    _auto_fair(page, 0.3)
    faired = np.array(_js(page, "window.fsEditor.current.doc.control_points"))
    page.click("#btn-accept")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(300)
    assert page.is_visible("#edit-mode") and "Control-point mode" in page.inner_text("#edit-mode")
    assert page.locator("#layer-points circle").count() == 0
    n_cp = page.locator("#layer-cps rect").count()
    assert n_cp == len(faired)
    analysis_before = page.inner_text("#analysis-table")
    comb_before = page.get_attribute("#comb-path", "d")
    curve_before = page.get_attribute("#curve-path", "d")
    start = _centre(page, '#layer-cps rect[data-cp="5"]')
    _drag(page, start, (start[0] + 30, start[1] - 40))
    page.wait_for_timeout(400)  # the fairness figures follow after a short pause
    edited = np.array(_js(page, "window.fsEditor.design.curve.control_points"))
    moved = np.flatnonzero(np.abs(edited - faired).max(axis=1) > 0)
    assert moved.tolist() == [5]
    assert page.get_attribute("#curve-path", "d") != curve_before
    assert page.get_attribute("#comb-path", "d") != comb_before
    assert page.inner_text("#analysis-table") != analysis_before
    # the fairing's readouts describe the curve before the edit: visibly out of date
    assert "stale" in (page.get_attribute("#fair-summary", "class") or "")
    assert "out of date" in page.inner_text("#fair-log")
    page.screenshot(path=str(artifacts / "22-control-point-edit.png"))
    page.keyboard.press("Control+z")  # back to the accepted, faired curve
    page.wait_for_function(IDLE)
    assert np.allclose(_js(page, "window.fsEditor.current.doc.control_points"), faired)
    page.keyboard.press("Control+z")  # back to before the fairing: the curve through the points
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    assert _js(page, "window.fsEditor.design.curve") is None
    assert page.locator("#layer-points circle").count() == 10 and page.is_hidden("#edit-mode")
    page.keyboard.press("Control+Shift+Z")
    page.keyboard.press("Control+Shift+Z")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    assert np.allclose(_js(page, "window.fsEditor.current.doc.control_points"), edited)
    # point mode: points at the curve's knots, with its derivatives as gradients (§3.2 fit)
    page.click("#btn-edit-points")
    page.wait_for_function("() => !window.fsEditor.design.curve && window.fsEditor.idle()")
    page.wait_for_timeout(100)
    assert _js(page, "window.fsEditor.design.method") == "fit"
    assert page.locator("#layer-points circle").count() == len(faired) - 4


def _exported_curve(page):
    with page.expect_download() as dl:
        page.select_option("#export-format", "json")
        page.click("#btn-export")
    doc = json.loads(Path(dl.value.path()).read_text())
    return BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])


def test_typed_coordinates_move_a_point_exactly_there(page, artifacts, live_server):
    start = _centre(page, '#layer-points circle[data-index="3"]')
    page.mouse.click(*start)  # a click without a drag selects
    page.wait_for_function(IDLE)
    assert page.is_visible("#numeric") and page.inner_text("#numeric-label") == "point 3"
    page.fill("#num-x", "12.5")
    page.press("#num-x", "Enter")
    page.fill("#num-y", "-3.25")
    page.press("#num-y", "Enter")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(100)
    assert _js(page, "window.fsEditor.design.points[3]") == [12.5, -3.25]
    # through the API: the curve the server solves passes exactly through the typed point
    pts = _js(page, "window.fsEditor.design.points")
    out = httpx.post(live_server + "/api/interpolate", json={"points": pts}).json()
    assert out["report"]["max_position_error"] < 1e-9
    # and the exported curve passes through it (at its fourth knot)
    curve = _exported_curve(page)
    breaks = np.unique(curve.knots[curve.degree:-curve.degree])
    assert np.allclose(curve.evaluate(breaks[3]), [12.5, -3.25], atol=1e-9)
    # a bad value gets a message and changes nothing
    page.fill("#num-x", "abc")
    page.press("#num-x", "Enter")
    assert "x must be a number" in page.inner_text("#numeric")
    assert _js(page, "window.fsEditor.design.points[3]") == [12.5, -3.25]
    # in control-point mode the fields edit the selected control point
    _auto_fair(page, 0.3)
    page.click("#btn-accept")
    page.wait_for_function(IDLE)
    page.click("#btn-fit-view")
    box = page.locator("#curve-svg").bounding_box()
    inside = [i for i in range(page.locator("#layer-cps rect").count())
              if box["x"] + 10 < _centre(page, f'#layer-cps rect[data-cp="{i}"]')[0] < box["x"] + box["width"] - 10
              and box["y"] + 10 < _centre(page, f'#layer-cps rect[data-cp="{i}"]')[1] < box["y"] + box["height"] - 10]
    k = inside[len(inside) // 2]
    page.mouse.click(*_centre(page, f'#layer-cps rect[data-cp="{k}"]'))
    assert page.inner_text("#numeric-label") == f"control point {k}"
    page.fill("#num-y", "7.75")
    page.press("#num-y", "Enter")
    page.wait_for_function(IDLE)
    assert _js(page, f"window.fsEditor.design.curve.control_points[{k}][1]") == 7.75
    assert _exported_curve(page).control_points[k][1] == 7.75
    page.screenshot(path=str(artifacts / "23-numeric-entry.png"))


def _drop_file(page, path):
    data = base64.b64encode(path.read_bytes()).decode()
    page.evaluate(
        """([name, b64]) => {
             const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
             const dt = new DataTransfer();
             dt.items.add(new File([bytes], name));
             for (const type of ["dragenter", "dragover", "drop"])
               document.querySelector("main").dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
           }""",
        [path.name, data],
    )


def test_dropped_airfoil_comb_scale_follows_the_bulk_and_the_log_graph_renders(page, artifacts):
    path = CORPUS / "airfoils" / "naca2412.dat"
    n = len(read_points(path).points)
    _drop_file(page, path)
    page.wait_for_function(f"() => window.fsEditor.design.points.length === {n} && window.fsEditor.idle()", timeout=20000)
    page.wait_for_timeout(300)
    kappa = np.abs(np.array(_js(page, "Array.from(window.fsEditor.current.samples.kappa)")))
    ref = _js(page, "window.fsEditor.scales.combReference")
    # the leading edge's curvature is tens of times the bulk's: the scale follows the bulk
    assert kappa.max() > 10 * np.median(kappa)
    assert np.isclose(ref, np.sort(kappa)[int(0.9 * (len(kappa) - 1))], rtol=1e-12)
    assert ref < 0.2 * kappa.max()
    # the teeth beyond the clip are cut and marked
    assert _js(page, "window.fsEditor.scales.clippedTeeth") > 0
    assert page.get_attribute("#comb-clipped", "d")
    assert "teeth clipped" in page.inner_text("#curve-legend")
    page.screenshot(path=str(artifacts / "24-airfoil-robust-comb.png"))
    page.select_option("#graph-quantity", "symlog")
    d = page.get_attribute("#graph-current", "d")
    ys = np.array([float(p.split(" ")[1]) for p in d[1:].split("L")])
    assert np.all(np.isfinite(ys)) and len(ys) == len(kappa)
    assert "symmetric log" in page.text_content("#graph-svg")
    # on the log axis the bulk spreads over a good part of the height (a linear axis squashes it)
    assert np.percentile(ys, 90) - np.percentile(ys, 10) > 20
    page.screenshot(path=str(artifacts / "25-airfoil-symlog-graph.png"))


def test_bad_field_values_get_a_gui_message_and_change_nothing(page, artifacts):
    doc = _js(page, "window.fsEditor.current.doc")
    for value, words in (("-1", "Tolerance must be greater than 0; got -1"), ("", "Tolerance must be given"), ("1e999", "Tolerance must be a number")):
        page.fill("#auto-tolerance", value)
        page.click("#btn-auto-fair")
        page.wait_for_timeout(150)
        assert words in page.inner_text(".auto-fair"), value
        assert _js(page, "window.fsEditor.compare") is None and _js(page, "window.fsEditor.current.doc") == doc
    page.select_option("#target-kind", "polynomial_fit")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.idle()")
    page.fill("#auto-tolerance", "-1")
    page.click("#btn-modify")
    page.wait_for_timeout(200)
    assert "Tolerance must be greater than 0; got -1" in page.inner_text("#status")
    assert _js(page, "window.fsEditor.compare") is None
    page.fill("#auto-tolerance", "0.5")
    page.fill("#fair-max-iter", "2.5")
    page.click("#btn-modify")
    page.wait_for_timeout(200)
    assert "Max iterations must be a whole number; got 2.5" in page.inner_text("#status")
    assert _js(page, "window.fsEditor.compare") is None
    page.screenshot(path=str(artifacts / "26-field-validation.png"))
    # a library message in Python words reaches the page in the page's words
    wavy = [[x, float(np.sin(x))] for x in np.linspace(0, 6, 12)]
    page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'wavy', points: pts})", wavy)
    page.wait_for_function(IDLE)
    page.wait_for_timeout(200)
    page.select_option("#target-kind", "polynomial_fit")
    page.select_option("#poly-space", "radius")
    page.click("#btn-fit-target")
    page.wait_for_function("() => document.getElementById('target-error').innerText.includes('inflection')")
    msg = page.inner_text("#target-error")
    assert "curvature in the Space menu" in msg and "space=" not in msg
    page.select_option("#poly-space", "auto")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.target.space === 'curvature'")


def test_shortcut_overlay_lists_the_shortcuts_and_they_work(page, artifacts):
    page.locator("#curve-svg").focus()
    page.keyboard.press("?")
    assert page.is_visible("#help-overlay")
    listed = page.inner_text("#shortcut-table")
    for key in ("Ctrl+Z", "Del", "F", "C", "G", "M", "T", "?"):
        assert key in listed
    page.screenshot(path=str(artifacts / "27-shortcuts.png"))
    page.keyboard.press("Escape")
    assert page.is_hidden("#help-overlay")
    page.keyboard.press("c")
    assert not page.is_checked("#show-comb") and page.get_attribute("#comb-path", "d") == ""
    page.keyboard.press("c")
    assert page.is_checked("#show-comb") and page.get_attribute("#comb-path", "d")
    page.keyboard.press("p")
    assert page.is_checked("#show-polygon") and page.get_attribute("#polygon-path", "d")
    # pan away, F fits the view back
    view = _js(page, "window.fsEditor.screenOf(0, 0)")
    box = page.locator("#curve-svg").bounding_box()
    _drag(page, (box["x"] + box["width"] - 40, box["y"] + 40), (box["x"] + box["width"] - 240, box["y"] + 140))
    assert _js(page, "window.fsEditor.screenOf(0, 0)") != view
    page.keyboard.press("f")
    assert np.allclose(_js(page, "window.fsEditor.screenOf(0, 0)"), view, atol=0.5)
    # G: snap to grid; a dragged point lands on a grid multiple
    page.keyboard.press("g")
    assert page.is_checked("#snap")
    start = _centre(page, '#layer-points circle[data-index="6"]')
    _drag(page, start, (start[0] + 23, start[1] + 17))
    grid = _js(page, "window.fsEditor.scales && (async () => (await import('/static/state.js')).state.view.grid)()")
    p = np.array(_js(page, "window.fsEditor.design.points[6]"))
    assert np.allclose(p / grid, np.round(p / grid), atol=1e-9)
    # T runs the automatic fairing with the tolerance field's value; Enter accepts
    page.fill("#auto-tolerance", "0.3")
    page.locator("#curve-svg").focus()
    page.keyboard.press("t")
    page.wait_for_function(COMPARING, timeout=30000)
    page.keyboard.press("Enter")
    page.wait_for_function("() => window.fsEditor.design.curve && !window.fsEditor.compare")


def test_dragging_a_target_handle_on_the_graph_moves_the_curve(page, artifacts):
    a = np.linspace(0.0, 1.2, 24)  # a logarithmic spiral: curvature falls smoothly along it
    pts = np.c_[20 * np.exp(0.3 * a) * np.cos(a), 20 * np.exp(0.3 * a) * np.sin(a)]
    page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'spiral', points: pts})", pts.tolist())
    page.wait_for_function("() => window.fsEditor.design.points.length === 24 && window.fsEditor.idle()")
    page.wait_for_timeout(200)
    # a linear curvature target, met first; then its handles on the κ graph bend it
    page.select_option("#target-kind", "polynomial_fit")
    page.select_option("#poly-space", "curvature")
    page.click("#btn-fit-target")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.idle()")
    page.click("#btn-modify")
    page.wait_for_function(COMPARING, timeout=30000)
    page.click("#btn-accept")
    page.select_option("#graph-quantity", "curvature")
    page.wait_for_function(IDLE)
    page.wait_for_timeout(200)
    # a monotone distribution: handles at the ends and spread evenly between (no gap over 1/8)
    handles = _js(page, "(async () => (await import('/static/targetedit.js')).graphHandles())()")
    hs = np.array([h["s"] for h in handles])
    assert page.locator("#graph-svg circle.g-handle").count() == len(hs) == 9
    assert np.allclose(hs, np.linspace(0, 1, 9))
    before = _js(page, "window.fsEditor.current.doc.control_points")
    kappa0 = np.array(_js(page, "Array.from(window.fsEditor.current.samples.kappa)"))
    s0 = np.array(_js(page, "Array.from(window.fsEditor.current.samples.s)"))
    start = _centre(page, '#graph-svg circle.g-handle[data-gh="4"]')
    _drag_graph = [(start[0], start[1] - 3 * k) for k in range(1, 6)]
    page.mouse.move(*start)
    page.mouse.down()
    for p in _drag_graph:
        page.mouse.move(*p)
        page.wait_for_timeout(30)
    page.mouse.up()
    t_up = _js(page, "performance.now()")
    page.wait_for_function(COMPARING, timeout=10000)
    page.wait_for_function(IDLE, timeout=10000)
    done = _js(page, "performance.now()")
    t = _js(page, "window.fsEditor.design.target")
    ts, tv = np.array(t["s"]), np.array(t["values"])
    # the target: the curve's own curvature, raised near s = 1/2 only (zero change beyond the
    # neighbouring handles at 3/8 and 5/8)
    own = np.interp(ts, s0 / s0[-1], kappa0)
    out = (ts <= 0.375) | (ts >= 0.625)
    assert np.allclose(tv[out], own[out], rtol=1e-3, atol=1e-9 * np.abs(own).max())
    assert np.interp(0.5, ts, tv) > 1.02 * np.interp(0.5, ts, own)
    assert done - t_up < 2000
    r = _js(page, "window.fsEditor.compare.result")
    assert r["error"]["rms_relative_error"] <= 0.01, r["error"]
    # the result answers the handles' target: its own check of the shown curve agrees
    kappa = np.array(_js(page, "Array.from(window.fsEditor.current.samples.kappa)"))
    s = np.array(_js(page, "Array.from(window.fsEditor.current.samples.s)"))
    k_hat = np.interp(s / s[-1], ts, tv)
    assert np.sqrt(np.mean(((kappa - k_hat) / np.abs(k_hat)) ** 2)) <= 0.01
    # within the tolerance on screen, measured from the curve the drag started from
    assert r["max_deviation"] <= float(page.input_value("#auto-tolerance")) * 1.001
    assert not np.allclose(_js(page, "window.fsEditor.current.doc.control_points"), before)
    assert "target followed" in page.inner_text("#reachable")
    page.screenshot(path=str(artifacts / "28-graph-handle-drag.png"))
    # a target the curve cannot follow with G2 ends: the graph says where and by how much
    page.select_option("#fair-ends", "G2")
    end = _centre(page, '#graph-svg circle.g-handle[data-gh="0"]')
    page.mouse.move(*end)
    page.mouse.down()
    page.mouse.move(end[0], end[1] - 60)
    page.mouse.up()
    page.wait_for_timeout(300)
    page.wait_for_function(IDLE, timeout=10000)
    page.screenshot(path=str(artifacts / "29-graph-unreachable.png"))
    assert "not followed" in page.inner_text("#reachable"), (page.inner_text("#fair-log"), page.inner_text("#status"))
    assert page.locator("#graph-unreached").count() == 1
    assert "max_iterations" not in page.inner_text("#fair-summary")  # the page's words, not the library's
    page.screenshot(path=str(artifacts / "29-graph-unreachable.png"))

"""Editing the target on the curvature graph (headless Chromium): a drag bends the target only
near the dragged handle, the handles sit where the distribution needs them, and every live fair
stays within the one tolerance on screen, whose default follows the curve's size."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from page_actions import IDLE

from fairspline.analysis import deviation, extrema_count, inflection_count
from fairspline.geometry import profile
from fairspline.io.json_ import curve_from_dict

pytestmark = pytest.mark.browser

E387 = Path(__file__).resolve().parents[2] / "src" / "fairspline" / "data" / "e387.dat"
COMPARING = "() => window.fsEditor.compare && window.fsEditor.idle()"
SHOTS = Path(os.environ.get("FAIRSPLINE_SHOTS", "")) if os.environ.get("FAIRSPLINE_SHOTS") else None


def _shot(page, artifacts, name):
    page.screenshot(path=str(artifacts / name))
    if SHOTS:
        SHOTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(SHOTS / name))


def _curve(doc):
    d = dict(doc)
    d["meta"] = {}
    return curve_from_dict(d)


def _tolerance_field(page):
    """The one tolerance field: the element Modify, Fair within tolerance and the graph use."""
    return "#auto-tolerance"


def _open_e387_faired_with_smoothed_target(page, tol):
    page.set_input_files("#file-import", str(E387))
    page.wait_for_function("() => window.fsEditor.design.points.length > 50 && window.fsEditor.idle()", timeout=20000)
    page.fill(_tolerance_field(page), str(tol))
    page.click("#btn-auto-fair")
    page.wait_for_function(COMPARING, timeout=30000)
    page.click("#btn-accept")
    page.wait_for_function("() => window.fsEditor.design.curve && !window.fsEditor.compare && window.fsEditor.idle()")
    page.select_option("#target-kind", "smoothed")
    page.select_option("#graph-quantity", "curvature")
    page.wait_for_function("() => window.fsEditor.target && window.fsEditor.target.curvature && window.fsEditor.idle()")
    page.wait_for_timeout(150)


def _handles(page):
    return page.evaluate("async () => (await import('/static/targetedit.js')).graphHandles()")


def test_a_30px_drag_of_an_e387_handle_stays_within_the_tolerance_and_keeps_the_nose(page, artifacts):
    tol = 0.005
    _open_e387_faired_with_smoothed_target(page, tol)
    accepted = _curve(page.evaluate("() => window.fsEditor.current.doc"))
    kappa0 = profile(accepted, 2001).kappa
    peak0 = float(np.max(kappa0))
    ext0, inf0 = extrema_count(accepted), inflection_count(accepted)
    handles = _handles(page)
    hs = np.array([h["s"] for h in handles])
    # handles where the distribution needs them: both ends, the leading-edge peak; at most 12
    prof = profile(accepted, 4001)
    assert hs[0] == 0 and hs[-1] == 1 and len(hs) <= 12
    assert np.min(np.abs(hs - prof.s_bar[np.argmax(prof.kappa)])) < 2e-3
    assert np.max(np.diff(hs)) <= 1 / 8 + 1e-12
    # the same handles on the symmetric-log axis (where a drag is a relative change)
    page.select_option("#graph-quantity", "symlog")
    assert page.locator("#graph-svg circle.g-handle").count() == len(hs)
    page.select_option("#graph-quantity", "curvature")
    _shot(page, artifacts, "tgt-e387-before-drag.png")
    # a handle on the upper surface, between the trailing edge (s = 0) and the nose (s about 0.5)
    k = int(np.argmin([abs(h["s"] - 0.3) for h in handles]))
    box = page.locator(f'#graph-svg circle.g-handle[data-gh="{k}"]').bounding_box()
    start = (box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    # a click on a handle that moves nothing changes nothing: no undo step, the target kept
    steps = page.evaluate("() => window.fsEditor.history.undo.length")
    page.mouse.click(*start)
    page.wait_for_timeout(100)
    assert page.evaluate("() => window.fsEditor.history.undo.length") == steps
    assert page.input_value("#target-kind") == "smoothed" and page.evaluate("() => window.fsEditor.graphEdit") is None
    page.mouse.move(*start)
    page.mouse.down()
    for step in range(1, 4):
        page.mouse.move(start[0], start[1] - 10 * step)
        page.wait_for_timeout(30)
    page.mouse.up()
    page.wait_for_function(COMPARING, timeout=20000)
    page.wait_for_function(IDLE, timeout=20000)
    page.wait_for_timeout(150)
    _shot(page, artifacts, "tgt-e387-after-drag.png")
    r = page.evaluate("() => window.fsEditor.compare.result")
    result = _curve(r["curve"])
    dev = deviation(result, accepted)
    kappa1 = profile(result, 2001).kappa
    ext1, inf1 = extrema_count(result), inflection_count(result)
    tkappa = np.array(page.evaluate("() => window.fsEditor.target.curvature"), dtype=float)
    numbers = {"handles": len(handles), "handle_s": handles[k]["s"], "deviation": dev, "extrema": [ext0, ext1],
               "inflections": [inf0, inf1], "kappa_min": [float(kappa0.min()), float(kappa1.min())],
               "iterations": r["iterations"], "status": r["status"], "peak_curve": peak0,
               "peak_target": float(tkappa.max()), "reason": r["reason"]}
    print(json.dumps(numbers))
    # the target: the curve's own distribution except between the dragged handle's neighbours
    t = page.evaluate("() => window.fsEditor.design.target")
    ts, tv = np.array(t["s"]), np.array(t["values"])
    own = profile(accepted, len(ts)).kappa
    assert np.allclose(ts, np.linspace(0, 1, len(ts)))
    out = (ts <= hs[k - 1]) | (ts >= hs[k + 1])
    assert np.max(np.abs(tv[out] - own[out])) <= 1e-4 * np.max(np.abs(own)), numbers
    assert np.interp(hs[k], ts, tv) > np.interp(hs[k], ts, own) + 1.0  # raised at the handle
    # every live fair within the tolerance on screen, and the page says when it held the fair back
    assert r["tolerance"] == tol
    assert dev <= tol * 1.02, numbers
    if r["status"] == "constrained" and r["reason"].startswith("tolerance"):
        assert "by the tolerance" in page.inner_text("#fair-log")
    # a 30 px drag on this axis asks for about 70 times the curvature there: within 0.005 the curve
    # moves as far as it may toward it; what that adds is said beside the status, not hidden
    if ext1 > ext0 or inf1 > inf0:
        said = page.inner_text("#fair-warnings")
        assert ("curvature extrem" in said) == (r["extrema_after"] > r["extrema_before"]), (said, numbers)
        assert ("inflection" in said) == (r["inflections_after"] > r["inflections_before"]), (said, numbers)
    # no cusp: the curvature stays within the accepted curve's range (a cusp sends it to 1e6)
    assert np.max(np.abs(kappa1)) <= 1.5 * np.max(np.abs(kappa0)), numbers
    # the target keeps the leading-edge peak of the curve's own distribution (drawn as it is)
    assert abs(tv.max() - peak0) <= 0.03 * peak0, numbers
    assert abs(tkappa.max() - peak0) <= 0.03 * peak0, numbers


def test_the_tolerance_default_follows_the_size_of_the_curve_opened(page):
    from fairspline.io import read_points

    pts = read_points(E387).points
    for scale, name in ((1.0, "e387"), (1500.0, "glyph-sized")):
        page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'x', points: pts})", (scale * pts).tolist())
        page.wait_for_function(f"() => window.fsEditor.design.points.length === {len(pts)} && window.fsEditor.idle()")
        page.wait_for_timeout(100)
        size = _curve(page.evaluate("() => window.fsEditor.current.doc")).size()
        # 0.5 % of the curve's size (BSpline.size, the bounding-box diagonal), three digits
        assert float(page.input_value("#auto-tolerance")) == pytest.approx(0.005 * size, rel=2e-3), name
        assert "0.50 % of the size" in page.inner_text("#tolerance-scale")
        if scale == 1.0:
            # a value typed is kept for another curve of that size
            page.fill("#auto-tolerance", "0.002")
            page.dispatch_event("#auto-tolerance", "change")
            page.evaluate("(pts) => window.fsEditor.loadDesign({name: 'y', points: pts})", pts[::-1].tolist())
            page.wait_for_function("() => window.fsEditor.design.name === 'y' && window.fsEditor.idle()")
            page.wait_for_timeout(100)
            assert page.input_value("#auto-tolerance") == "0.002"
    # Modify and the graph's live fair read the same field: there is no other
    assert page.locator("#fair-tolerance").count() == 0
    assert page.locator("input[id*=tolerance]").count() == 2  # this one and the glyph panel's

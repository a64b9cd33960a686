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
    _shot(page, artifacts, "tgt-e387-before-drag.png")
    # a handle on the upper surface, between the trailing edge (s = 0) and the nose (s about 0.5)
    k = int(np.argmin([abs(h["s"] - 0.3) for h in handles]))
    box = page.locator(f'#graph-svg circle.g-handle[data-gh="{k}"]').bounding_box()
    start = (box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.move(*start)
    page.mouse.down()
    for step in range(1, 7):
        page.mouse.move(start[0], start[1] - 5 * step)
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
               "peak_target": float(tkappa.max())}
    print(json.dumps(numbers))
    if os.environ.get("DUMP_CASE"):
        Path(os.environ["DUMP_CASE"]).write_text(json.dumps({"accepted": page.evaluate("() => window.fsEditor.compare.original.doc"),
                                                            "target": page.evaluate("() => window.fsEditor.design.target")}))
    assert dev <= tol * 1.02, numbers
    assert ext1 <= ext0 + 2 and inf1 <= inf0 + 1, numbers
    # no cusp: the curvature stays within the accepted curve's range (a cusp sends it to 1e6)
    assert np.max(np.abs(kappa1)) <= 1.5 * np.max(np.abs(kappa0)), numbers
    # the target keeps the leading-edge peak of the curve's own distribution
    assert abs(tkappa.max() - peak0) <= 0.05 * peak0, numbers

"""Space curves in the editor, in real headless Chromium: the three.js 3D view (WebGL on
SwiftShader), its orbit control, and the kappa(s) and tau(s) graphs against the helix's closed
forms kappa = r / (r^2 + c^2), tau = c / (r^2 + c^2).

Screenshots go to test-artifacts/web/ (space-*.png).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from page_actions import drag

import fairspline as fs
from fairspline.io.json_ import curve_to_dict

pytestmark = pytest.mark.browser

R, C = 2.0, 0.5  # the helix (r cos t, r sin t, c t), two turns
KAPPA = R / (R**2 + C**2)
TAU = C / (R**2 + C**2)
SPACE_IDLE = "() => window.fsEditor.current && window.fsEditor.current.samples.dim === 3 && window.fsEditor.idle()"

# Pixels of the 3D canvas (full resolution) that are not the white background; `keep` stores the
# mask so a later call with `compare` counts the pixels that changed.
PIXELS = """([keep, compare]) => {
  const c = document.getElementById('view3d-canvas');
  const o = document.createElement('canvas'); o.width = c.width; o.height = c.height;
  const x = o.getContext('2d'); x.drawImage(c, 0, 0);
  const d = x.getImageData(0, 0, c.width, c.height).data;
  const mask = new Uint8Array(d.length / 4);
  let ink = 0, changed = 0;
  for (let i = 0; i < mask.length; i++) {
    mask[i] = d[4 * i] < 230 || d[4 * i + 1] < 230 || d[4 * i + 2] < 230 ? 1 : 0;
    ink += mask[i];
    if (compare && window.__fsMask) changed += mask[i] !== window.__fsMask[i] ? 1 : 0;
  }
  if (keep) window.__fsMask = mask;
  return { ink, changed, total: mask.length };
}"""

# The values a graph's line is drawn at: its path's y coordinates mapped back through the graph's
# value range (graph.js: MARGIN t 8, b 26), with the stations' s_bar from its x coordinates.
PLOTTED = """async ([id, geo]) => {
  const { state } = await import('/static/state.js');
  const { g, lo, hi } = state[geo];
  const d = document.getElementById(id).getAttribute('d');
  const nums = d.match(/-?[0-9.]+/g).map(Number);
  const out = [];
  for (let i = 0; i + 1 < nums.length; i += 2) {
    const sb = (nums[i] - 52) / (g.W - 52 - 10);
    out.push([sb, hi - (nums[i + 1] - 8) / (g.H - 8 - 26) * (hi - lo), hi - lo, g.H]);
  }
  return out;
}"""


@pytest.fixture(scope="module")
def helix_file(tmp_path_factory):
    t = np.linspace(0.0, 4.0 * np.pi, 25)
    curve = fs.interpolate(np.c_[R * np.cos(t), R * np.sin(t), C * t]).curve
    path = tmp_path_factory.mktemp("space") / "helix.json"
    path.write_text(json.dumps(curve_to_dict(curve)))
    return path


@pytest.fixture(scope="module")
def space_page(module_page, helix_file):
    """The module's page with the helix imported (as "Import…" reads a fairspline.curve file);
    its tests run in order: values, then orbit, then the planar example."""
    module_page.set_input_files("#file-import", str(helix_file))
    module_page.wait_for_function(SPACE_IDLE)
    module_page.wait_for_function("() => window.fsEditor.idle() && document.getElementById('view3d-canvas')")
    return module_page


def test_a_helix_opens_in_the_3d_view_with_kappa_and_tau_graphs(space_page, artifacts):
    page = space_page
    assert page.locator("#view3d-canvas").is_visible()
    assert page.locator("#curve-svg").is_hidden()
    assert page.locator("#tau-view").is_visible()
    px = page.evaluate(PIXELS, [True, False])
    # the curve, two combs, knots and the grid: well over 2 % of the canvas is drawn on
    assert px["ink"] > 0.02 * px["total"], px
    page.screenshot(path=str(artifacts / "space-helix.png"))

    samples = page.evaluate("""() => { const s = window.fsEditor.current.samples;
        return { s: Array.from(s.s), L: s.perimeter, kappa: Array.from(s.kappa), tau: Array.from(s.tau) }; }""")
    s_bar = np.array(samples["s"]) / samples["L"]
    middle = (s_bar > 0.25) & (s_bar < 0.75)  # away from the natural ends, where R'' = 0
    assert np.allclose(np.array(samples["kappa"])[middle], KAPPA, rtol=5e-3)
    assert np.allclose(np.array(samples["tau"])[middle], TAU, rtol=5e-3)
    assert np.isclose(samples["L"], 4 * np.pi * np.hypot(R, C), rtol=1e-3)

    # what the graphs draw: kappa(s) in the distribution graph, tau(s) in the torsion graph
    for line, geo, value in (("graph-current", "graphGeometry", KAPPA), ("graph-tau-current", "tauGeometry", TAU)):
        plotted = np.array(page.evaluate(PLOTTED, [line, geo]))
        mid = (plotted[:, 0] > 0.25) & (plotted[:, 0] < 0.75)
        assert mid.sum() > 50
        # the path is written to 0.1 px: the value read back is within a pixel's worth
        pixel = plotted[0, 2] / plotted[0, 3]
        assert np.abs(plotted[mid, 1] - value).max() < 0.005 * value + 2 * pixel, line
    assert page.locator("#graph-tau-svg .g-knot").count() >= 20


def test_orbiting_the_3d_view_by_dragging_changes_the_image(space_page, artifacts):
    page = space_page
    before = page.evaluate(PIXELS, [True, False])
    camera0 = page.evaluate("async () => (await import('/static/state.js')).state.view3d.camera.position.toArray()")
    box = page.locator("#view3d-canvas").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(cx + 18 * k, cy + 4 * k)
    page.mouse.up()
    page.wait_for_timeout(50)
    after = page.evaluate(PIXELS, [False, True])
    camera1 = page.evaluate("async () => (await import('/static/state.js')).state.view3d.camera.position.toArray()")
    target = page.evaluate("async () => (await import('/static/state.js')).state.view3d.controls.target.toArray()")
    # an orbit: the camera moved around the target, at the same distance
    assert np.linalg.norm(np.subtract(camera1, camera0)) > 0.1 * np.linalg.norm(np.subtract(camera0, target))
    assert np.isclose(np.linalg.norm(np.subtract(camera1, target)), np.linalg.norm(np.subtract(camera0, target)), rtol=1e-6)
    assert after["changed"] > 0.2 * before["ink"], (before, after)
    assert after["ink"] > 0.02 * after["total"]
    page.screenshot(path=str(artifacts / "space-orbited.png"))
    # the wheel zooms: the camera comes closer to the target
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -400)
    page.wait_for_timeout(50)
    camera2 = page.evaluate("async () => (await import('/static/state.js')).state.view3d.camera.position.toArray()")
    assert np.linalg.norm(np.subtract(camera2, target)) < 0.9 * np.linalg.norm(np.subtract(camera1, target))
    # F fits the view again: the camera where the curve opened
    page.keyboard.press("f")
    page.wait_for_timeout(50)
    camera3 = page.evaluate("async () => (await import('/static/state.js')).state.view3d.camera.position.toArray()")
    assert np.allclose(camera3, camera0, rtol=1e-9, atol=1e-9 * np.linalg.norm(camera0))


def test_dragging_a_torsion_handle_fairs_the_helix_toward_it(space_page, artifacts):
    page = space_page
    tau_mid = "() => { const s = window.fsEditor.current.samples; return s.tau[Math.round((s.m - 1) / 2)]; }"
    before = page.evaluate(tau_mid)
    page.select_option("#torsion-kind", "samples")
    page.wait_for_function("() => window.fsEditor.idle() && document.querySelectorAll('#graph-tau-svg .g-handle').length === 7")
    # the handles start at the curve's own torsion; the error shown is the torsion's
    assert page.locator("#error-t-rms").count() == 1
    # the live fair stays within the tolerance field's distance: a generous one here (its default,
    # 0.5 % of the helix's size, holds this change back)
    page.fill("#auto-tolerance", "1")
    h = page.locator('#graph-tau-svg .g-handle[data-th="3"]').bounding_box()
    start = (h["x"] + h["width"] / 2, h["y"] + h["height"] / 2)
    drag(page, start, (start[0], start[1] - 40), steps=2)
    page.wait_for_function("() => window.fsEditor.compare && window.fsEditor.idle()")
    assert page.evaluate("() => window.fsEditor.compare.result.max_deviation") <= 1.0
    wanted = page.evaluate("() => window.fsEditor.design.torsion.values[3]")
    assert wanted > 1.3 * TAU
    # the modified curve twists more at s_bar = 1/2, toward the handle; the original is kept
    after = page.evaluate(tau_mid)
    assert after > before + 0.25 * (wanted - before), (before, after, wanted)
    assert page.locator("#graph-tau-svg #graph-tau-original").count() == 1
    page.screenshot(path=str(artifacts / "space-torsion-handle.png"))
    page.click("#btn-revert")
    page.select_option("#torsion-kind", "free")
    page.wait_for_function("() => window.fsEditor.idle() && !window.fsEditor.compare")
    assert np.isclose(page.evaluate(tau_mid), before)


def test_the_torsion_comb_toggles_space_points_open_and_a_planar_curve_opens_in_the_2d_view(space_page, artifacts, tmp_path):
    page = space_page
    combs = page.evaluate("async () => Object.keys((await import('/static/state.js')).state.view3d.combs)")
    assert sorted(combs) == ["curvature", "torsion"]
    with_torsion = page.evaluate(PIXELS, [False, False])["ink"]
    page.uncheck("#show-torsion")
    page.wait_for_timeout(50)
    combs = page.evaluate("async () => Object.keys((await import('/static/state.js')).state.view3d.combs)")
    assert combs == ["curvature"]
    assert page.evaluate(PIXELS, [False, False])["ink"] < 0.9 * with_torsion
    page.check("#show-torsion")
    # space points (an x,y,z CSV): interpolated by the server (§3.1 in 3D), shown with the points
    pts = np.c_[3 * np.cos(np.linspace(0, 3 * np.pi, 13)), 2 * np.sin(np.linspace(0, 3 * np.pi, 13)), np.linspace(0, 7, 13)]
    csv = tmp_path / "points.csv"
    csv.write_text("x,y,z\n" + "\n".join(",".join(f"{v:.9f}" for v in p) for p in pts))
    page.set_input_files("#file-import", str(csv))
    page.wait_for_function("() => window.fsEditor.design.points.length === 13 && window.fsEditor.current "
                           "&& window.fsEditor.current.samples.knots.length === 13 "
                           "&& window.fsEditor.idle()")
    assert np.allclose(page.evaluate("() => window.fsEditor.design.points"), pts, atol=1e-8)
    assert page.evaluate("() => window.fsEditor.current.report.system") == "determined"
    assert page.evaluate("() => window.fsEditor.current.report.max_position_error") < 1e-9
    page.screenshot(path=str(artifacts / "space-points.png"))
    # the planar example again: the SVG view, no torsion graph, the 2D controls back
    page.click("#btn-example")
    page.wait_for_function("() => window.fsEditor.current && !window.fsEditor.current.samples.dim && window.fsEditor.idle()")
    assert page.locator("#curve-svg").is_visible()
    assert page.locator("#view3d").is_hidden()
    assert page.locator("#tau-view").is_hidden()
    assert page.locator("#show-radius").is_visible() and page.locator("#show-torsion").is_hidden()
    assert page.get_attribute("#curve-path", "d").count("L") > 100
    assert page.locator("#layer-points circle").count() == 10
    # the distribution graph shows the radius again, as it did before the space curve
    assert page.locator("#graph-quantity").input_value() == "radius"
    page.wait_for_function("() => document.getElementById('analysis-table').textContent.includes('curvature extrema')")
    page.screenshot(path=str(artifacts / "space-back-to-2d.png"))
    assert re.search(r"perimeter", page.locator("#curve-legend").inner_text())

"""The editor with a font glyph, in headless Chromium: open a glyph of the test font, fair one run
with "Fair within tolerance" and all runs with "Fair all runs", export the font, and reopen the
download with fontTools.  Screenshots go to /tmp/fontweb-shots/ (and test-artifacts/web/)."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from page_actions import IDLE
from test_fonts_api import FONT, _ttf_outline, _two_sided

pytestmark = pytest.mark.browser

SHOTS = Path("/tmp/fontweb-shots")

STATE = "async () => { window.fsState = (await import('/static/state.js')).state; }"


def _shot(page, artifacts, name):
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / name))
    page.screenshot(path=str(artifacts / f"font-{name}"))


def test_glyph_import_fair_and_export_in_the_browser(page, artifacts, tmp_path):
    from fontTools.ttLib import TTFont

    page.evaluate(STATE)
    page.set_input_files("#file-font", str(FONT))
    page.wait_for_function("() => window.fsState.glyph && window.fsState.glyph.active >= 0 && window.fsEditor.idle()")
    assert page.evaluate("() => window.fsState.glyph.name") == "six"  # the first character, not .notdef
    assert page.locator("#glyph-panel").is_visible()
    assert page.locator("#glyph-select option").count() == len(TTFont(FONT).getGlyphOrder())
    page.select_option("#glyph-select", "S")
    page.wait_for_function("() => window.fsState.glyph.name === 'S' && window.fsState.glyph.active >= 0 "
                           "&& window.fsEditor.idle()")
    page.wait_for_timeout(200)
    runs = page.evaluate("() => window.fsState.glyph.runs.map(r => r.kind)")
    assert runs.count("curve") == 4 and runs.count("line") == 4
    # the whole glyph is in view, at its real size (font units), the other runs drawn beside the curve
    assert page.locator("#layer-glyph path.glyph-run").count() == 3
    assert page.locator("#layer-glyph path.glyph-line").count() == 4
    box = page.locator("#curve-svg").bounding_box()
    info = page.evaluate("() => window.fsState.glyph.info")
    for x, y in ((info["bounds"][0], info["bounds"][1]), (info["bounds"][2], info["bounds"][3])):
        sx, sy = page.evaluate(f"() => window.fsEditor.screenOf({x}, {y})")
        assert box["x"] <= sx <= box["x"] + box["width"] and box["y"] <= sy <= box["y"] + box["height"]
    assert float(page.input_value("#glyph-tolerance")) == pytest.approx(info["tolerance"], rel=1e-2)
    assert float(page.input_value("#auto-tolerance")) == pytest.approx(info["fair_tolerance"], rel=1e-2)
    assert page.input_value("#fair-ends") == "G1"
    _shot(page, artifacts, "01-glyph-S-opened.png")

    # the editor's own "Fair within tolerance" on the active run, accepted
    page.click("#btn-auto-fair")
    page.wait_for_selector("#btn-accept:not([hidden])", timeout=120_000)
    _shot(page, artifacts, "02-run-faired-compare.png")
    page.click("#btn-accept")
    page.wait_for_function(IDLE)
    # then every run
    page.click("#btn-glyph-fair")
    page.wait_for_function("() => /runs faired/.test(document.getElementById('glyph-report').textContent)",
                           timeout=180_000)
    page.wait_for_function(IDLE)
    page.wait_for_timeout(200)
    assert page.locator("#layer-glyph path.glyph-run.faired").count() == 3
    _shot(page, artifacts, "03-glyph-S-faired.png")

    with page.expect_download(timeout=120_000) as dl:
        page.click("#btn-glyph-export")
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    assert path.name == "DejaVuSans-subset-faired.ttf"
    page.wait_for_selector("#glyph-deviation")
    _shot(page, artifacts, "04-glyph-S-exported.png")
    out, src = TTFont(io.BytesIO(path.read_bytes())), TTFont(FONT)
    dev = _two_sided(_ttf_outline(out, "S"), _ttf_outline(src, "S"))
    assert 1e-3 < dev <= info["tolerance"], dev
    shown = float(page.text_content("#glyph-deviation"))
    assert shown == pytest.approx(dev, abs=0.3)
    for name in src.getGlyphOrder():
        if name != "S":
            assert out["glyf"][name].compile(out["glyf"]) == src["glyf"][name].compile(src["glyf"])

    # another glyph of the same font: two contours, lines and curves, the view fitted to it
    page.select_option("#glyph-select", "a")
    page.wait_for_function("() => window.fsState.glyph.name === 'a' && window.fsState.glyph.active >= 0 "
                           "&& window.fsEditor.idle()")
    page.wait_for_timeout(200)
    kinds = page.evaluate("() => window.fsState.glyph.runs.map(r => r.contour)")
    assert sorted(set(kinds)) == [0, 1]
    _shot(page, artifacts, "05-glyph-a-opened.png")

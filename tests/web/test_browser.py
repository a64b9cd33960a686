"""End-to-end tests of the editor in real headless Chromium."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.browser


def test_page_opens_with_the_example_curve_and_comb(page, artifacts):
    d_curve = page.get_attribute("#curve-path", "d")
    d_comb = page.get_attribute("#comb-path", "d")
    assert d_curve and d_curve.count("L") > 100
    assert d_comb and d_comb.count("M") > 100
    assert page.locator("#layer-points circle").count() == 10
    assert page.locator("#layer-knots circle").count() == 10
    assert page.locator("#graph-current").count() == 1
    page.screenshot(path=str(artifacts / "01-example.png"))

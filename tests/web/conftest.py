"""Fixtures for the editor tests: an in-process API client, a live uvicorn server on a free
loopback port (in a thread), and a headless Debian Chromium page driven by Playwright."""

from __future__ import annotations

import os
import socket
import threading
import time
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("FAIRSPLINE_CHROMIUM", "/usr/bin/chromium")
# WebGL (the 3D view of space curves) runs on SwiftShader, Chromium's software renderer, through
# ANGLE: named explicitly, since Chromium is retiring the automatic fallback to it.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "web"

# The tests' handle on the editor, built from what the page's modules export (the same module
# instances the page runs): its state, whether it is idle, the transform to page coordinates,
# opening a design, and the drag-to-redrawn-comb timings.
EDITOR_HANDLE = """async () => {
  const [{ state, idle }, { screenOf }, { loadDesign }] = await Promise.all([
    import('/static/state.js'), import('/static/view.js'), import('/static/files.js')]);
  window.fsEditor = {
    get design() { return state.design; },
    get current() { return state.current; },
    get compare() { return state.compare; },
    get target() { return state.targetInfo; },
    get scales() { return state.scales; },
    get graphMap() { return state.graphMap; },
    get history() { return state.history; },
    get graphEdit() { return state.graphEdit; },
    idle, screenOf, loadDesign,
  };
  window.__fsLatency = state.metrics.latency;
  window.__fsTimings = state.metrics.timings;
}"""


@pytest.fixture(scope="session")
def app():
    from fairspline.web.api import create_app

    return create_app()


@pytest.fixture(scope="session")
def client(app):
    from fastapi.testclient import TestClient

    with TestClient(app, base_url="http://127.0.0.1") as c:  # the Host guard serves loopback names
        yield c


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def live_server(app):
    """Base URL of the app served by uvicorn on 127.0.0.1 (shut down after the session)."""
    import uvicorn

    port = _free_port()
    config = uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning", lifespan="off")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, name="uvicorn-test", daemon=True)
    thread.start()
    deadline = time.monotonic() + 15
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("uvicorn did not start")
        time.sleep(0.02)
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=10)


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium.  Missing Chromium is a failure, never a skip."""
    from playwright.sync_api import sync_playwright

    if not Path(CHROMIUM).exists():
        pytest.fail(f"Chromium must be installed at {CHROMIUM} for the browser tests (scripts/ensure-chromium)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        yield b
        b.close()


def _editor_page(browser, live_server):
    ctx = browser.new_context(viewport={"width": 1440, "height": 860}, accept_downloads=True)
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(live_server + "/")
    pg.evaluate(EDITOR_HANDLE)
    pg.wait_for_function("() => window.fsEditor && window.fsEditor.current && window.fsEditor.idle()")
    pg.js_errors = errors  # type: ignore[attr-defined]
    yield pg
    ctx.close()
    assert not errors, f"JavaScript errors on the page: {errors}"


@pytest.fixture
def page(browser, live_server):
    yield from _editor_page(browser, live_server)


@pytest.fixture(scope="module")
def module_page(browser, live_server):
    """One editor page shared by a module's tests, which run in order on it."""
    yield from _editor_page(browser, live_server)


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS

"""Responsiveness of the browser editor (``fairspline serve``) in headless Chromium.

A plain script (not a test; nothing here is asserted).  It serves the editor on a free
loopback port, opens it in Debian Chromium through Playwright and measures

* drag-to-redrawn-comb at 100 points: the time from a pointer move to the frame after the comb
  that reflects it is drawn (the page's own ``drag-to-comb`` performance measures), in point
  mode (the page solves the curve itself, ``static/interp.js``, and the server's answer
  confirms it once the pointer rests) and in control-point mode after a fairing (the page
  samples the edited curve itself); after each, the medians of the parts of a redraw (solve,
  sample, draw; ``request`` is the server's confirmation) and the largest relative difference
  between the page's control points and the server's;
* graph-handle drag: the time from moving a target handle on the κ graph to the first curve
  redrawn from a fairing toward the new target, and to the last one (the run converged or
  stopped, no run left).

Measured on the project's 2-core machine, 100 points, 120 moves at 60 Hz, p50 / p95 in ms;
runs of the editor before (waiting for the server) and after (solved in the page) alternated,
so that both rows saw the same load (1-minute load average from other work on the machine):

================================  ====================  ====================  =================
                                  load 1.1-3.7 --pin    load 3.3-3.9          load 6-9 --pin
================================  ====================  ====================  =================
point, waiting for the server     36-50 / 79-103        41.6 / 66.1           57-76 / 83-135
point, solved in the page         8.3-8.7 / 14.7-18.2   7.2 / 10.1            8-11 / 15-24
control points, before            13-15 / 23-30         10.8 / 16.6           16-20 / 24-32
control points, after             5.9-6.3 / 10.3-11.1   5.7 / 8.5             7-12 / 12-23
================================  ====================  ====================  =================

With the graph's readout, zoom and handles added, the distribution graph took 4 ms of a
drag's redraw (p95 19 ms at load 1.3); it is now drawn just after the frame that shows the
moved curve and comb, and the same run reads point 5.2 / 11.5, control points 4.3 / 7.3 ms
at load 0.9 --pin.

(``--pin``: this script and the server on CPU 0, Chromium on CPU 1.)  The page's solve takes
0.3-0.4 ms at 100 points and sampling 0.8-1.2 ms (4-9 ms before the span polynomials); the
rest is drawing (SVG paths, the κ graph) and Chromium's own style, layout and paint, which the
load on the machine stretches.  The page's control points differ from the server's by 6.4e-16
relative.

Run:  .venv/bin/python bench/bench_editor.py [--repeat N] [--pin]
"""

from __future__ import annotations

import os
import socket
import sys
import threading
import time

import numpy as np

CHROMIUM = os.environ.get("FAIRSPLINE_CHROMIUM", "/usr/bin/chromium")
HANDLE = """async () => {
  const [{ state, idle }] = await Promise.all([import('/static/state.js')]);
  window.B = { state, idle };
}"""
IDLE = "() => window.B.idle()"


def serve() -> tuple[str, object]:
    import uvicorn

    from fairspline.web import create_app

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(create_app(), host="127.0.0.1", port=port, log_level="warning", lifespan="off"))
    threading.Thread(target=server.run, daemon=True).start()
    while not server.started:
        time.sleep(0.02)
    return f"http://127.0.0.1:{port}/", server


def centre(page, selector):
    b = page.locator(selector).bounding_box()
    return b["x"] + b["width"] / 2, b["y"] + b["height"] / 2


def drag_latency(page, selector, moves=120):
    page.evaluate("""() => { const m = window.B.state.metrics; m.latency.length = 0; m.localCheck.length = 0;
                             for (const k in m.timings) m.timings[k].length = 0; }""")
    x, y = centre(page, selector)
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(moves):  # a 60 Hz pointer
        page.mouse.move(x + 3 * np.sin(k / 9), y + 0.05 * k)
        page.wait_for_timeout(16)
    page.mouse.up()
    page.wait_for_function(IDLE)
    page.wait_for_timeout(150)
    return np.array(page.evaluate("() => Array.from(window.B.state.metrics.latency)"))


def parts(page):
    """Medians of the parts of a redraw during the last drag, and the page's check on itself."""
    m = page.evaluate("() => window.B.state.metrics")
    out = "   medians: " + ", ".join(f"{k} {np.median(v):.2f} ms" for k, v in m["timings"].items() if v)
    if m["localCheck"]:
        out += f"; page vs server control points: max relative difference {max(m['localCheck']):.1e}"
    print(out)


def stats(name, ms):
    print(f"{name:<44} n={ms.size:<4} p50 {np.median(ms):7.1f} ms   p95 {np.percentile(ms, 95):7.1f} ms   max {ms.max():7.1f} ms")


def pinned_chromium(cpu: int) -> str:
    """A wrapper that starts Chromium (and so all its processes) on one CPU."""
    import tempfile

    path = os.path.join(tempfile.mkdtemp(prefix="bench-editor-"), "chromium")
    with open(path, "w") as f:
        f.write(f'#!/bin/sh\nexec taskset -c {cpu} "{CHROMIUM}" "$@"\n')
    os.chmod(path, 0o755)
    return path


def main() -> None:
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 8
    from playwright.sync_api import sync_playwright

    executable = CHROMIUM
    if "--pin" in sys.argv and (os.cpu_count() or 1) >= 2:
        os.sched_setaffinity(0, {0})  # this script and the server (its thread) on CPU 0
        executable = pinned_chromium(1)
    url, server = serve()
    print(f"load average (1 min) {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs"
          + (", Chromium on CPU 1, the server on CPU 0" if executable != CHROMIUM else ""))
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=executable, headless=True, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1440, "height": 860})
        page.goto(url)
        page.evaluate(HANDLE)
        page.wait_for_function("() => window.B.state.current && window.B.idle()")
        # --- 100 points, point mode
        a = np.linspace(0.0, 1.6 * np.pi, 100)
        pts = np.c_[20 * np.exp(0.25 * a) * np.cos(a), 20 * np.exp(0.25 * a) * np.sin(a)]
        page.evaluate("""async (pts) => { const f = await import('/static/files.js');
                         f.loadDesign({name: 'hundred', points: pts, method: 'natural'}); }""", pts.tolist())
        page.wait_for_function("() => window.B.state.current && window.B.state.current.c.breaks.length === 100 && window.B.idle()")
        page.wait_for_timeout(300)
        stats("drag-to-redrawn-comb, 100 points", drag_latency(page, '#layer-points circle[data-index="50"]'))
        parts(page)
        # --- control-point mode after a fairing
        page.fill("#auto-tolerance", "0.5")
        page.click("#btn-auto-fair")
        page.wait_for_function("() => window.B.state.compare && window.B.idle()", timeout=60000)
        page.click("#btn-accept")
        page.wait_for_function(IDLE)
        page.click("#btn-fit-view")
        stats("drag-to-redrawn-comb, 104 control points", drag_latency(page, '#layer-cps rect[data-cp="52"]'))
        parts(page)
        # --- graph-handle drag on a spiral with a met linear curvature target
        a = np.linspace(0.0, 1.2, 24)
        pts = np.c_[20 * np.exp(0.3 * a) * np.cos(a), 20 * np.exp(0.3 * a) * np.sin(a)]
        page.evaluate("""async (pts) => { const f = await import('/static/files.js');
                         f.loadDesign({name: 'spiral', points: pts}); }""", pts.tolist())
        page.wait_for_function("() => window.B.state.design.points.length === 24 && window.B.idle()")
        page.wait_for_timeout(300)
        page.select_option("#target-kind", "polynomial_fit")
        page.select_option("#poly-space", "curvature")
        page.click("#btn-fit-target")
        page.wait_for_function("() => window.B.state.targetInfo && window.B.idle()")
        page.click("#btn-modify")
        page.wait_for_function("() => window.B.state.compare && window.B.idle()", timeout=60000)
        page.click("#btn-accept")
        page.select_option("#graph-quantity", "curvature")
        page.wait_for_function(IDLE)
        page.wait_for_timeout(300)
        first, last, rms = [], [], []
        for k in range(repeat):
            page.evaluate("() => { window.B.state.metrics.graphEdit.length = 0; }")
            x, y = centre(page, f'#graph-svg circle.g-handle[data-gh="{1 + k % 5}"]')
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x, y + (6 if k % 2 else -6))
            page.mouse.up()
            page.wait_for_timeout(100)
            page.wait_for_function(IDLE, timeout=30000)
            ev = page.evaluate("() => window.B.state.metrics.graphEdit")
            t0 = [e["t"] for e in ev if e["kind"] == "move"][-1]
            res = [e for e in ev if e["kind"] == "result" and e["t"] > t0]
            idle = [e["t"] for e in ev if e["kind"] == "idle" and e["t"] > t0]
            first.append(res[0]["t"] - t0)
            last.append(res[-1]["t"] - t0)
            rms.append(res[-1]["rms"])
            page.wait_for_timeout(100)
            _ = idle
        stats("graph-handle drag -> first updated curve", np.array(first))
        stats("graph-handle drag -> converged curve", np.array(last))
        print(f"rms relative radius error of the final curves: max {100 * max(rms):.3f} %")
        browser.close()
    server.should_exit = True
    print(f"load average (1 min) at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

"""Pointer actions shared by the browser tests (tests/web/test_*.py) and bench/bench_editor.py."""

from __future__ import annotations

#: True once the editor has no request in flight and no redraw pending.
IDLE = "() => window.fsEditor.idle()"


def drag(page, start, end, steps=10, settle_ms=80):
    """Drag with the mouse from ``start`` to ``end`` (page pixels) in ``steps`` moves, then wait
    until the editor is idle and ``settle_ms`` more for the redraw."""
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(start[0] + (end[0] - start[0]) * k / steps, start[1] + (end[1] - start[1]) * k / steps)
    page.mouse.up()
    page.wait_for_function(IDLE)
    page.wait_for_timeout(settle_ms)

"""The interactive editor in the browser (``fairspline serve``, SPEC.md §9).

:func:`create_app` (in :mod:`fairspline.web.app`) builds the FastAPI application: a JSON API
documented at ``/docs`` and a static front end (``static/``, plain files, no build step) that
opens with a bundled example.  :func:`serve` runs it on uvicorn.  FastAPI and uvicorn are the
``web`` extra and are imported only here, on use.
"""

from __future__ import annotations

from ..errors import MissingDependencyError

__all__ = ["serve", "create_app", "open_in_browser"]


def open_in_browser(url: str) -> bool:
    """Open ``url`` in the default web browser; when none can be opened (a headless machine, no
    browser installed, ``BROWSER`` naming nothing that runs), say so on stderr with the URL to
    open by hand.  Returns whether a browser was opened."""
    import sys
    import webbrowser

    try:
        opened = bool(webbrowser.open(url))
    except webbrowser.Error:
        opened = False
    if not opened:
        print(f"fairspline serve: warning: no web browser could be opened on this machine (--open); "
              f"open {url} by hand", file=sys.stderr, flush=True)
    return opened


def create_app(*, max_fair_jobs: int | None = None, allowed_hosts: tuple[str, ...] = ()):  # noqa: ANN201 - FastAPI is optional
    """The editor's FastAPI application (see :func:`fairspline.web.app.create_app`)."""
    try:
        from .app import create_app as _create_app
        from .jobs import MAX_FAIR_JOBS
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise MissingDependencyError(
            f"the web editor must have fastapi and pydantic installed (pip install 'fairspline[web]'); got {exc}"
        ) from exc
    return _create_app(max_fair_jobs=MAX_FAIR_JOBS if max_fair_jobs is None else max_fair_jobs, allowed_hosts=allowed_hosts)


def serve(host: str = "127.0.0.1", port: int = 8765, open_browser: bool = False,
          allow_hosts: tuple[str, ...] = ()) -> None:
    """Run the editor on uvicorn at ``http://host:port/`` and block until interrupted.

    Parameters
    ----------
    host : str, default "127.0.0.1"
        Loopback by default; the API has no authentication, so bind elsewhere knowingly.
    port : int, default 8765
    open_browser : bool, default False
        Open the page in the default web browser once the server is listening; where no
        browser can be opened, a warning on stderr says so and repeats the URL
        (:func:`open_in_browser`).
    allow_hosts : tuple of str, optional
        ``Host`` names served besides ``host`` itself, localhost, 127.0.0.1 and [::1]
        (DNS-rebinding guard; see :data:`fairspline.web.app.DEFAULT_ALLOWED_HOSTS`).

    The editor's URL is printed first, so that it can be opened by hand.
    """
    try:
        import uvicorn
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise MissingDependencyError(
            f"fairspline serve must have uvicorn installed (pip install 'fairspline[web]'); got {exc}"
        ) from exc
    bound = () if host in ("0.0.0.0", "::") else (host,)
    app = create_app(allowed_hosts=(*bound, *allow_hosts))
    # a wildcard address listens everywhere; the page is reached through loopback
    url_host = "127.0.0.1" if host in ("0.0.0.0", "::", "") else host
    if ":" in url_host:
        url_host = f"[{url_host}]"
    url = f"http://{url_host}:{port}/"
    print(f"fairspline editor: {url}  (Ctrl+C stops it)", flush=True)
    if open_browser:
        import threading

        threading.Timer(1.0, open_in_browser, args=(url,)).start()
    uvicorn.run(app, host=host, port=port, log_level="warning")

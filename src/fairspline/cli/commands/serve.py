"""``fairspline serve``: the interactive curve editor in the browser."""

from __future__ import annotations

import argparse

from ...errors import InvalidInputError, MissingDependencyError
from .._parser import EXIT_OK, int_option
from .._registry import Command, register

__all__ = ["Serve"]


def _check_listen(host: str, port: int) -> None:
    """Bind once before uvicorn does, so that an unknown host or a busy port is one line, exit 2."""
    import socket

    try:
        family, kind, proto, _, addr = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except socket.gaierror as exc:
        raise InvalidInputError(f"--host must be an address or name of this machine; got {host!r} ({exc.strerror})") from None
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            raise InvalidInputError(f"--port must be free to listen on at {host}; got {port} ({exc.strerror})") from None


@register
class Serve(Command):
    NAME = "serve"
    HELP = "interactive curve editor in the browser"
    EXAMPLES = """examples:
  fairspline serve --open
  fairspline serve --host 0.0.0.0 --port 9000"""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only; the API has no authentication)")
        p.add_argument("--port", type=int_option(1, 65535), default=8765, help="TCP port (default 8765)")
        p.add_argument("--open", action="store_true", help="open the editor in the default web browser")
        p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                       help="also serve requests whose Host header is NAME (repeatable); by default only the bound "
                            "host, localhost, 127.0.0.1 and [::1] are served (a guard against DNS rebinding)")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        try:
            from ... import web
        except ImportError as exc:
            raise MissingDependencyError(f"serve must have the web extra installed (pip install 'fairspline[web]'); got {exc}") from exc
        _check_listen(args.host, args.port)
        web.serve(host=args.host, port=args.port, open_browser=args.open, allow_hosts=tuple(args.allow_host))
        return EXIT_OK

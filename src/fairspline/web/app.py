"""JSON API and static front end of the browser editor (``fairspline serve``).

Every endpoint takes and returns JSON described by the pydantic models of
:mod:`fairspline.web.models` (OpenAPI at ``/docs``); curves travel as the native
``fairspline.curve`` document (SPEC.md §8) and targets as ``fairspline.target`` documents.

========================  ==============================================================
``GET  /api/example``     the bundled design the page opens with
``POST /api/interpolate`` §3.1: natural ends, or given points plus gradients (four: determined)
``POST /api/fit``         §3.2: every point with a gradient (under-, exactly or over-determined)
``POST /api/analyze``     curvature profile at equal arc-length stations + fairness figures; for a
                          space curve also torsion and the Frenet normals and binormals
``POST /api/lcg``         logarithmic curvature graph, its fitted slope alpha (+ a log-aesthetic target's line)
``POST /api/target``      a radius-of-curvature target (§4) sampled, with its error on a curve
``POST /api/fair``        shape modification (Eqs. 17–20), or with no target the fairest curve
                          within ``tolerance``; progress as server-sent events
``POST /api/fair/{job}/cancel``  stop a running modification (the best iterate is kept)
``POST /api/export``      the curve as a file download, through the real writers
``POST /api/import``      read an uploaded points or curve file
``POST /api/font/glyphs`` the glyphs of an uploaded font (name, unicodes, contours)
``POST /api/font/glyph``  one glyph as curves: its smooth runs between corner nodes, and its lines
``POST /api/font/export`` the font with the glyph replaced (edited curves or fair_glyph), as a download
========================  ==============================================================

Bad input always gets a 4xx with a one-line ``detail`` message.  The request-validation
handler never echoes the raw input back: a NaN in it cannot be written as JSON, and FastAPI's
default handler would turn the 422 into a 500 (SPEC.md §10).  Every number written is finite
(non-finite values become ``null``).
"""

from __future__ import annotations

import base64
import ipaddress
import json
import re
import threading
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from fastapi import APIRouter, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .. import __version__, targets
from .. import io as fs_io
from ..analysis import analyze as analyze_curve
from ..analysis import log_aesthetic_line, log_curvature_graph
from ..bspline import BSpline
from ..errors import (
    ConvergenceError,
    FairsplineError,
    FairsplineWarning,
    InvalidInputError,
    MissingDependencyError,
    SingularSystemError,
)
from ..generation import FitResult, estimate_gradients
from ..generation import fit as fit_curve
from ..generation import interpolate as interpolate_curve
from ..geometry import ArcLength, profile
from ..io.json_ import target_to_dict
from .convert import (
    SafeJSONResponse,
    curve_document,
    curve_from_model,
    error_response,
    first_line,
    target_error,
    target_from_document,
)
from .files import EXPORT_FORMATS, MEDIA_TYPES, SUFFIXES, ReadersBusy, clean_stale_uploads, export_bytes, import_bytes
from .glyphs import export_glyph, glyph_runs, list_glyphs, open_font
from .jobs import MAX_FAIR_JOBS, FairJobs, FairRun, fair_answer, fair_stream
from .models import (
    ERROR_RESPONSES,
    MAX_BODY_BYTES,
    MAX_CONTROL_POINTS,
    MAX_ITERATIONS,
    MAX_POINTS,
    MAX_SAMPLES,
    AnalyzeRequest,
    AnalyzeResponse,
    CurveResponse,
    ErrorResponse,
    ExportRequest,
    FairRequest,
    FairResponse,
    FitReport,
    FitRequest,
    FontExportRequest,
    FontGlyphRequest,
    FontRequest,
    GradientIn,
    GradientsRequest,
    ImportRequest,
    InterpolateRequest,
    LcgRequest,
    LcgResponse,
    TargetRequest,
    TargetResponse,
)

__all__ = ["create_app", "STATIC_DIR", "DEFAULT_ALLOWED_HOSTS"]

#: Host headers served without ``--allow-host``: this machine's loopback names.  Any other
#: name is refused (400), so a DNS-rebinding page cannot drive the API through the browser.
DEFAULT_ALLOWED_HOSTS = ("localhost", "127.0.0.1", "[::1]")

STATIC_DIR = Path(__file__).with_name("static")

#: One server-sent event of a streamed /api/fair (each ``event:`` / ``data:`` pair), as
#: /openapi.json declares it; ``data`` is a JSON document.
FAIR_EVENT_SCHEMA = {
    "type": "object",
    "description": "one server-sent event: `event` names it, `data` is its JSON document",
    "properties": {
        "event": {"type": "string", "enum": ["start", "progress", "result", "error"]},
        "data": {"type": "string", "description": "JSON: {job, max_iterations} / progress / the FairResponse / {detail, status}"},
    },
    "required": ["event", "data"],
}

#: The keyword arguments of each target family the ``params`` field carries, in their order.
FAMILY_PARAMS = {
    "arc": ("radius",),
    "clothoid": ("curvature_start", "curvature_end"),
    "log_aesthetic": ("alpha", "radius_start", "radius_end"),
}


def create_app(*, max_fair_jobs: int = MAX_FAIR_JOBS, allowed_hosts: Sequence[str] = ()) -> FastAPI:
    """Build the editor's FastAPI application (API under ``/api``, page at ``/``).

    Parameters
    ----------
    max_fair_jobs : int, default MAX_FAIR_JOBS
        Modifications (streamed or not) allowed to run at once; further requests get 429.
    allowed_hosts : sequence of str, optional
        Host names (or addresses) served besides :data:`DEFAULT_ALLOWED_HOSTS`: the address the
        server is bound to and each ``--allow-host``.  Requests naming any other ``Host`` get 400.
    """
    app = FastAPI(
        title="fairspline editor API",
        version=__version__,
        description="Fair quintic B-splines: generation from points and gradients, curvature analysis, "
        "radius-of-curvature targets and shape modification (Kuragano & Kasono).",
        default_response_class=SafeJSONResponse,
        # Swagger UI and ReDoc load their scripts from a CDN; the editor works offline, so
        # /docs is a local page rendering /openapi.json.
        docs_url=None,
        redoc_url=None,
    )
    app.state.fair_jobs = FairJobs(max_fair_jobs)
    app.state.allowed_hosts = frozenset(_host_name(h) for h in (*DEFAULT_ALLOWED_HOSTS, *allowed_hosts))
    clean_stale_uploads()
    app.add_middleware(BodyLimit)
    app.middleware("http")(check_host)  # added last: runs first
    app.add_exception_handler(RequestValidationError, validation_handler)
    app.add_exception_handler(RecursionError, recursion_handler)
    app.add_exception_handler(FairsplineError, fairspline_handler)
    app.add_exception_handler(ValueError, value_handler)
    app.include_router(pages)
    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    app.include_router(api)
    return app


# ---------------------------------------------------------------------- middleware, errors
def _host_name(host: str) -> str:
    """``host[:port]`` -> the lower-case name or address; IPv6 keeps its brackets."""
    host = host.strip().lower()
    if host.startswith("["):
        return host[: host.find("]") + 1] if "]" in host else host
    if host.count(":") > 1:  # a bare IPv6 address (an --allow-host value)
        return f"[{host}]"
    return host.split(":", 1)[0]


#: A request's ``Host`` header (RFC 9110 §7.2, RFC 3986 §3.2.2): a name of letters, digits,
#: '-', '.' and '_', or a bracketed IPv6 address, then optionally ':' and a port of digits.
#: Userinfo ('@') and anything else after the name make no match.
_HOST_HEADER = re.compile(r"(?P<host>[a-z0-9._-]+|\[[0-9a-f:.]+\])(?::(?P<port>[0-9]{1,5}))?")


def _request_host(value: str) -> str | None:
    """The lower-case name or address of a ``Host`` value ``host[:port]`` (IPv6 keeps its
    brackets), or None when it is malformed: a port not in 1..65535, userinfo, an invalid
    IPv6 address, stray characters."""
    match = _HOST_HEADER.fullmatch(value.lower())
    if match is None:
        return None
    port = match["port"]
    if port is not None and not 1 <= int(port) <= 65535:
        return None
    host = match["host"]
    if host.startswith("["):
        try:
            ipaddress.IPv6Address(host[1:-1])
        except ValueError:
            return None
    return host


async def check_host(request: Request, call_next):  # noqa: ANN001, ANN201 - Starlette's middleware signature
    """Refuse (400) a request whose ``Host`` is malformed, repeated or not allowed: the
    DNS-rebinding guard."""
    values = request.headers.getlist("host")
    value = values[0] if len(values) == 1 else ", ".join(values)
    host = _request_host(value) if len(values) == 1 else None
    if host is None or host not in request.app.state.allowed_hosts:
        shown = value if len(value) <= 80 else value[:77] + "..."
        allowed = ", ".join(sorted(request.app.state.allowed_hosts))
        return error_response(400, f"Host must be one of {allowed} (serve --allow-host adds one), with a port in "
                                   f"1..65535 if any; got {shown!r}")
    return await call_next(request)


def _closing(response: SafeJSONResponse) -> SafeJSONResponse:
    """``response`` ending the connection: the unread rest of a refused body is never read (RFC 9112 §6.1)."""
    response.headers["connection"] = "close"
    return response


class BodyLimit:
    """ASGI middleware: a request body is at most ``limit`` bytes, counted as it arrives.

    Refused before any of the body is read: ``Transfer-Encoding`` together with
    ``Content-Length`` (400: the two disagree on where the body ends, RFC 9112 §6.1, and a
    server trusting the length would read the whole chunked body), ``Transfer-Encoding``
    alone (411: the limit is checked against a declared length), a malformed or repeated
    ``Content-Length`` (400) and one over ``limit`` (413).  Whatever is let through is
    counted again on the bytes actually received: once they pass ``limit`` (or the declared
    length) the answer is 413 and the application is told the client went away, so it never
    parses the body.  Any method: a body the route ignores is still refused.
    """

    def __init__(self, app: ASGIApp, limit: int = MAX_BODY_BYTES) -> None:
        self.app = app
        self.limit = limit

    def _refusal(self, headers: Sequence[tuple[bytes, bytes]]) -> SafeJSONResponse | int:
        """The answer refusing the request from its headers, or the most bytes its body may have."""
        lengths = [v for k, v in headers if k.lower() == b"content-length"]
        if any(k.lower() == b"transfer-encoding" for k, _ in headers):
            if lengths:
                return error_response(400, "request must carry Content-Length or Transfer-Encoding, not both; got both")
            return error_response(411, "request must carry a Content-Length header; got a chunked body")
        if not lengths:
            return self.limit  # none in HTTP/1.1 means no body; HTTP/2 need not declare one
        if len(lengths) > 1:
            return error_response(400, f"request must carry one Content-Length header; got {len(lengths)}")
        value = lengths[0].strip()
        if not (value.isdigit() and len(value) <= 20):  # isdigit on bytes: ASCII digits only
            return error_response(400, "Content-Length must be an integer; got an invalid header")
        n = int(value)
        if n > self.limit:
            return error_response(413, f"request body must be at most {self.limit} bytes; got {n}")
        return n

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        allowed = self._refusal(scope["headers"])
        if not isinstance(allowed, int):
            await _closing(allowed)(scope, receive, send)
            return
        received = 0
        refused = False  # our 413 is sent (or the answer had started): drop the application's
        started = False

        async def counted_receive() -> Message:
            nonlocal received, refused, started
            if refused:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > allowed:
                    refused = True
                    if not started:
                        started = True
                        rule = f"at most {self.limit} bytes" if allowed >= self.limit else \
                            f"at most its Content-Length ({allowed} bytes)"
                        await _closing(error_response(413, f"request body must be {rule}; got more"))(scope, receive, send)
                    return {"type": "http.disconnect"}
            return message

        async def guarded_send(message: Message) -> None:
            nonlocal started
            if refused:
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counted_receive, guarded_send)
        except Exception:
            if not refused:
                raise


async def validation_handler(request: Request, exc: Exception) -> SafeJSONResponse:
    """422 naming the fields at fault; never echoes the input (it may hold NaN or megabytes of points)."""
    assert isinstance(exc, RequestValidationError)
    errors = []
    for e in exc.errors()[:10]:
        loc = ".".join(str(p) for p in e.get("loc", ()) if p != "body") or "body"
        if e.get("type") == "json_invalid":
            loc = "body"
        errors.append({"loc": loc, "msg": str(e.get("msg", "invalid")), "type": str(e.get("type", ""))})
    msg = "; ".join(f"{e['loc']}: {e['msg']}" for e in errors[:3])
    return SafeJSONResponse({"detail": f"request must be valid; got {msg}", "errors": errors}, status_code=422)


async def fairspline_handler(request: Request, exc: Exception) -> SafeJSONResponse:
    """The library's message: 501 for a missing extra, 422 for a failed solve, else 400."""
    assert isinstance(exc, FairsplineError)
    if isinstance(exc, MissingDependencyError):
        return error_response(501, first_line(exc))
    if isinstance(exc, (SingularSystemError, ConvergenceError)):
        return error_response(422, first_line(exc))
    return error_response(400, first_line(exc))


async def value_handler(request: Request, exc: Exception) -> SafeJSONResponse:
    return error_response(400, first_line(exc))


async def recursion_handler(request: Request, exc: Exception) -> SafeJSONResponse:
    """Nesting deep enough to exhaust the recursion limit is bad input, not a server error."""
    return error_response(400, "request must nest arrays and objects at most 64 deep; got far deeper")


# ---------------------------------------------------------------------- page
pages = APIRouter(include_in_schema=False)


@pages.get("/")
async def index() -> FileResponse:
    return FileResponse(STATIC_DIR / "index.html", media_type="text/html")


@pages.get("/docs")
async def docs() -> FileResponse:
    return FileResponse(STATIC_DIR / "docs.html", media_type="text/html")


@pages.get("/favicon.ico")
async def favicon() -> RedirectResponse:
    return RedirectResponse("/static/favicon.svg")


# ---------------------------------------------------------------------- API
api = APIRouter(responses=ERROR_RESPONSES)


@api.get("/api/info", summary="Server version, limits and available features")
def info() -> dict:
    return {
        "version": __version__,
        "limits": {
            "max_body_bytes": MAX_BODY_BYTES,
            "max_points": MAX_POINTS,
            "max_control_points": MAX_CONTROL_POINTS,
            "max_samples": MAX_SAMPLES,
            "max_iterations": MAX_ITERATIONS,
        },
        "features": {
            "generation": True,
            "targets": True,
            "fairing": True,
            "analysis": True,
            "export": list(fs_io.EXPORT_FORMATS),
        },
        "export_formats": list(EXPORT_FORMATS),
    }


@api.get("/api/example", summary="The bundled example design the page opens with")
def example() -> dict:
    return json.loads((STATIC_DIR / "example.json").read_text(encoding="utf-8"))


# ------------------------------------------------------------ generation
_WARNINGS_LOCK = threading.Lock()


def _curve_answer(make: Callable[[], FitResult]) -> SafeJSONResponse:
    """The curve ``make()`` builds, its report, and the library's warnings about the input.

    The warnings (uneven spacing for uniform knots, gradient magnitudes far from the spacing)
    go to the client that sent the input, not to the server's console, where nobody editing
    the curve would read them.
    """
    # catch_warnings swaps process-wide state: requests run in a thread pool, so one at a time
    with _WARNINGS_LOCK, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FairsplineWarning)
        result = make()
    said = list(dict.fromkeys(str(w.message) for w in caught if issubclass(w.category, FairsplineWarning)))
    for w in caught:  # anything else is not ours to answer: shown as it would have been
        if not issubclass(w.category, FairsplineWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    report = {name: getattr(result, name) for name in FitReport.model_fields}
    return SafeJSONResponse({"curve": curve_document(result.curve), "report": report, "warnings": said})


def _gradient_vectors(gradients: list[GradientIn], m: int) -> dict[int, np.ndarray]:
    out: dict[int, np.ndarray] = {}
    for g in gradients:
        if g.index >= m:
            raise InvalidInputError(f"gradients[].index must be < the number of points {m}; got {g.index}")
        if g.index in out:
            raise InvalidInputError(f"gradients[].index must be unique; got {g.index} twice")
        out[g.index] = np.asarray(g.vector, dtype=float)
    return out


@api.post("/api/interpolate", response_model=CurveResponse, summary="Quintic through given points (paper §3.1)")
def interpolate(req: InterpolateRequest) -> SafeJSONResponse:
    points = np.asarray(req.points, dtype=float)
    if req.method == "natural" and req.gradients:
        raise InvalidInputError(
            f"gradients must be empty for method 'natural' (use method 'gradients'); got {len(req.gradients)} gradients"
        )
    if req.method == "gradients" and not req.gradients:
        raise InvalidInputError("gradients must be given for method 'gradients' (four make the system determined); got none")
    grads = _gradient_vectors(req.gradients, len(points))
    kwargs: dict[str, Any] = {"gradients": grads} if grads else {}
    return _curve_answer(lambda: interpolate_curve(points, parametrization=req.parametrization, closed=req.closed, **kwargs))


@api.post("/api/fit", response_model=CurveResponse, summary="Quintic from points with gradients (paper §3.2)")
def fit(req: FitRequest) -> SafeJSONResponse:
    points = np.asarray(req.points, dtype=float)
    if len(req.gradients) != len(points):
        raise InvalidInputError(f"gradients must have one vector per point ({len(points)}); got {len(req.gradients)}")
    return _curve_answer(lambda: fit_curve(points, np.asarray(req.gradients, dtype=float), parametrization=req.parametrization))


@api.post("/api/gradients", summary="Estimated gradients at every point (Bessel directions, a magnitude rule)")
def gradients(req: GradientsRequest) -> SafeJSONResponse:
    g = estimate_gradients(
        np.asarray(req.points, dtype=float), magnitude=req.magnitude, parametrization=req.parametrization, closed=req.closed
    )
    return SafeJSONResponse({"gradients": g.tolist()})


# ------------------------------------------------------------ analysis
def _profile_dict(curve: BSpline, samples: int, radius_limit: float | None) -> dict:
    p = profile(curve, samples, radius_limit=radius_limit)
    names = ("s", "s_bar", "t", "points", "normals", "kappa", "radius", "speed", "perimeter", "radius_limit",
             "knot_s", "knot_points", "capped")
    out = {name: getattr(p, name) for name in names}
    out.update(dimension=curve.dimension, tau=None, binormals=None)
    if p.tau is not None and p.binormals is not None:
        # a space curve's profile has its torsion and Frenet frame (fs.space_profile's); where
        # kappa counts as zero tau is NaN and the frame has no direction: written as null
        undefined = ~np.isfinite(p.tau)
        normals, binormals = p.normals.copy(), p.binormals.copy()
        normals[undefined] = np.nan
        binormals[undefined] = np.nan
        out.update(normals=normals, binormals=binormals, tau=p.tau)
    return out


def _analysis(curve: BSpline) -> tuple[dict | None, str | None]:
    """fs.analyze's figures, or (space curves only) None and the library's reason it has none."""
    try:
        return analyze_curve(curve).to_dict(), None
    except InvalidInputError as exc:
        if curve.dimension == 2:
            raise
        return None, first_line(exc)


@api.post("/api/analyze", response_model=AnalyzeResponse,
          summary="Curvature (and, for a space curve, torsion) profile at equal arc-length stations and fairness figures")
def analyze(req: AnalyzeRequest) -> SafeJSONResponse:
    curve = curve_from_model(req.curve)
    profile_out = _profile_dict(curve, req.samples, req.radius_limit)
    figures, why = _analysis(curve) if req.analysis else (None, None)
    return SafeJSONResponse({"profile": profile_out, "analysis": figures, "analysis_error": why})


@api.post("/api/lcg", response_model=LcgResponse, summary="Logarithmic curvature graph: log rho against log(ds / d(log rho)), slope alpha")
def lcg(req: LcgRequest) -> SafeJSONResponse:
    curve = curve_from_model(req.curve)
    log_rho, log_v, alpha, intercept = log_curvature_graph(curve, samples=req.samples, radius_limit=req.radius_limit)
    line = None
    tgt = None if req.target is None else target_from_document(req.target)
    if tgt is not None and tgt.kind == "log_aesthetic":
        a, c, r0, r1 = log_aesthetic_line(tgt, ArcLength(curve).total)
        line = {"alpha": a, "intercept": c, "log_rho_start": r0, "log_rho_end": r1}
    return SafeJSONResponse({"log_rho": log_rho, "log_ds_dlogrho": log_v, "alpha": alpha, "intercept": intercept, "target": line})


# ------------------------------------------------------------ targets
#: The request fields each family of /api/target passes to :func:`fairspline.targets.from_options`
#: (the fixed families pass ``params``); unset fields (None) are left out.
REQUEST_OPTIONS = {
    "polynomial_fit": ("degree", "space"),
    "polynomial": ("coefficients", "space"),
    "samples": ("s", "values", "space"),
    "smoothed": ("window", "iterations", "space"),
}


def _family_options(kind: str, params: dict[str, float]) -> dict[str, float]:
    # The API's ``params`` are the family's keyword arguments; a name it does not carry is the
    # API's to refuse (from_options has no such keyword); a missing one is the library's.
    names = FAMILY_PARAMS[kind]
    unknown = sorted(set(params) - set(names))
    if unknown:
        raise InvalidInputError(f"params must be among {', '.join(names)} for {kind}; got {', '.join(unknown)}")
    return params


def _target_for(req: TargetRequest, curve: BSpline) -> targets.Target | targets.SpaceTarget:
    """The request's target, through :func:`fairspline.targets.from_options` (the CLI's path too):
    the library holds every rule (windows, what ``space="auto"`` means for each family, zero radii).
    With a torsion target, the space target of the two (:func:`fairspline.targets.space`)."""
    curvature = None if req.kind == "none" else _curvature_target_for(req, curve)
    if req.torsion is None:
        if curvature is None:
            raise InvalidInputError("kind must name a target family when no torsion target is given; got 'none'")
        return curvature
    if curve.dimension != 3:
        raise InvalidInputError(f"torsion must be null for a planar curve (its torsion is zero); got a torsion target "
                                f"for a curve of dimension {curve.dimension}")
    if isinstance(curvature, targets.SpaceTarget):
        raise InvalidInputError("torsion must be null when the document is a space target (it has its own torsion); got both")
    torsion = target_from_document(req.torsion)
    if not isinstance(torsion, targets.Target) or torsion.space != "torsion":
        raise InvalidInputError(f"torsion must be a torsion target document (space 'torsion'); got kind "
                                f"{req.torsion.get('kind')!r} with space {req.torsion.get('space')!r}")
    return targets.space(curvature=curvature, torsion=torsion, torsion_weight=req.torsion_weight)


def _curvature_target_for(req: TargetRequest, curve: BSpline) -> targets.Target | targets.SpaceTarget:
    if req.kind == "document":
        if req.document is None:
            raise InvalidInputError("document must be given for kind 'document'; got none")
        return target_from_document(req.document)
    if req.kind in REQUEST_OPTIONS:
        options = {name: getattr(req, name) for name in REQUEST_OPTIONS[req.kind]}
    else:
        options = _family_options(req.kind, req.params)
    return targets.from_options(req.kind, curve, **options)


@api.post("/api/target", response_model=TargetResponse, summary="A radius-of-curvature target (paper §4), sampled, with its error on the curve")
def target(req: TargetRequest) -> SafeJSONResponse:
    curve = curve_from_model(req.curve)
    tgt = _target_for(req, curve)
    doc = target_to_dict(tgt)
    err = target_error(curve, tgt, req.samples)
    return SafeJSONResponse({"target": doc, "coefficients": doc.get("coefficients"), "space": doc.get("space"), **err})


# ------------------------------------------------------------ fairing
@api.post(
    "/api/fair",
    response_model=FairResponse,
    summary="Modify the curve toward the target (Eqs. 17–20); progress as server-sent events",
    responses={200: {"content": {"text/event-stream": {"schema": FAIR_EVENT_SCHEMA}}}},
    description="With stream=true the answer is text/event-stream: an event `start` {job}, then `progress` "
    "{iteration, cost, rms_relative_error, max_relative_error} per iteration, then `result` (the modified curve, "
    "status, history, errors before and after) or `error` {detail}. POST /api/fair/{job}/cancel, or closing "
    "the connection, stops it; the best iterate so far is returned.",
)
async def fair(req: FairRequest, request: Request) -> Response:
    curve = curve_from_model(req.curve)
    tgt = None if req.target is None or req.target == "auto" else target_from_document(req.target)
    if tgt is None and req.tolerance is None:
        raise InvalidInputError("tolerance must be given for automatic fairing (no target); got none")
    options: dict[str, Any] = {"max_iterations": req.max_iterations}
    if req.points is not None:
        options["points"] = np.asarray(req.points, dtype=float)
    if req.ends is not None:
        options["ends"] = req.ends
    if req.tolerance is not None:
        options["tolerance"] = req.tolerance
    run = FairRun(curve, tgt, options, req.samples)
    if not req.stream:
        return await fair_answer(run, request.app.state.fair_jobs, request)
    return fair_stream(run, request.app.state.fair_jobs, request)


@api.post("/api/fair/{job}/cancel", summary="Cancel a running modification",
          responses={404: {"model": ErrorResponse, "description": "no such running modification"}})
def cancel_fair(job: str, request: Request) -> SafeJSONResponse:
    if not request.app.state.fair_jobs.cancel(job):
        return error_response(404, "job must be a running modification; got an unknown or finished job id")
    return SafeJSONResponse({"job": job, "cancelled": True})


# ------------------------------------------------------------ files
@api.post("/api/export", summary="The curve as a file download (json, step, iges, dxf, 3dm, svg)", response_class=Response)
def export(req: ExportRequest) -> Response:
    curve = curve_from_model(req.curve)
    if req.comb and req.format != "svg":
        raise InvalidInputError(f"comb must be false for format {req.format!r} (only SVG draws a comb); got true")
    data = export_bytes(curve, req.format, req.tolerance, req.comb, units=req.units)
    stem = (req.filename or "curve").rsplit(".", 1)[0] or "curve"
    return Response(
        content=data,
        media_type=MEDIA_TYPES[req.format],
        headers={"Content-Disposition": f'attachment; filename="{stem}{SUFFIXES[req.format]}"'},
    )


@api.post("/api/import", summary="Read an uploaded points file (JSON/CSV) or curve file (any readable format)")
def import_file(req: ImportRequest) -> SafeJSONResponse:
    try:
        data = base64.b64decode(req.content_base64, validate=True)
    except ValueError as exc:
        raise InvalidInputError("content_base64 must be base64; got undecodable text") from exc
    try:
        return SafeJSONResponse(import_bytes(req.filename, data))
    except ReadersBusy as exc:
        return error_response(429, str(exc))


# ------------------------------------------------------------ font glyphs
def _font_bytes(req: FontRequest) -> bytes:
    try:
        return base64.b64decode(req.content_base64, validate=True)
    except ValueError as exc:
        raise InvalidInputError("content_base64 must be base64; got undecodable text") from exc


@api.post("/api/font/glyphs", summary="The glyphs of an uploaded font (.ttf, .otf, zipped .ufo): name, unicodes, contours")
def font_glyphs(req: FontRequest) -> SafeJSONResponse:
    with open_font(req.filename, _font_bytes(req)) as (font, _name, _suffix):
        return SafeJSONResponse(list_glyphs(font))


@api.post("/api/font/glyph", summary="One glyph as curves: its smooth runs between corner nodes (quintics) and its lines")
def font_glyph(req: FontGlyphRequest) -> SafeJSONResponse:
    with open_font(req.filename, _font_bytes(req)) as (font, _name, _suffix):
        return SafeJSONResponse(glyph_runs(font, req.glyph))


@api.post("/api/font/export", response_class=Response,
          summary="The uploaded font with the glyph replaced (edited curves or fair_glyph), or the glyph as .glif")
def font_export(req: FontExportRequest) -> Response:
    curves = None if req.curves is None else [None if c is None else curve_from_model(c) for c in req.curves]
    with open_font(req.filename, _font_bytes(req)) as (font, name, _suffix):
        data, filename, media, report = export_glyph(font, name, req.glyph, req.tolerance, mode=req.mode,
                                                     fmt=req.format, curves=curves)
    return Response(content=data, media_type=media, headers={
        "Content-Disposition": f'attachment; filename="{_safe_filename(filename)}"',
        "X-Fairspline-Report": json.dumps(report, separators=(",", ":")),
    })


def _safe_filename(name: str) -> str:
    """A Content-Disposition file name: ASCII letters, digits, ``._-`` only."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", name)[:120] or "font"

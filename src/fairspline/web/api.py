"""JSON API and static front end of the browser editor (``fairspline serve``).

Every endpoint takes and returns JSON described by the pydantic models below (OpenAPI at
``/docs``); curves travel as the native ``fairspline.curve`` document (SPEC.md §8) and targets
as ``fairspline.target`` documents.

========================  ==============================================================
``GET  /api/example``     the bundled design the page opens with
``POST /api/interpolate`` §3.1: natural ends, or given points plus gradients (four: determined)
``POST /api/fit``         §3.2: every point with a gradient (under-, exactly or over-determined)
``POST /api/analyze``     curvature profile at equal arc-length stations + fairness figures
``POST /api/target``      a radius-of-curvature target (§4) sampled, with its error on a curve
``POST /api/fair``        shape modification (Eqs. 17–20); progress as server-sent events
``POST /api/fair/{job}/cancel``  stop a running modification (the best iterate is kept)
``POST /api/export``      the curve as a file download, through the real writers
``POST /api/import``      read an uploaded points or curve file
========================  ==============================================================

Bad input always gets a 4xx with a one-line ``detail`` message.  The request-validation
handler never echoes the raw input back: a NaN in it cannot be written as JSON, and FastAPI's
default handler would turn the 422 into a 500 (SPEC.md §10).  Every number written is finite
(non-finite values become ``null``).
"""

from __future__ import annotations

import asyncio
import base64
import inspect
import json
import math
import queue
import tempfile
import threading
import uuid
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, RedirectResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field

from .. import __version__
from ..bspline import BSpline
from ..errors import (
    ConvergenceError,
    FairsplineError,
    FormatError,
    InvalidInputError,
    MissingDependencyError,
    SingularSystemError,
)
from ..geometry import ArcLength, cap_radius, profile

__all__ = ["create_app", "MAX_FAIR_JOBS", "MAX_COORDINATE", "MAX_BODY_BYTES", "MAX_POINTS", "MAX_CONTROL_POINTS", "MAX_SAMPLES", "MAX_ITERATIONS"]

STATIC_DIR = Path(__file__).with_name("static")

#: Largest request body accepted (bytes); bigger requests get 413 before they are parsed.
MAX_BODY_BYTES = 4 * 1024 * 1024
#: Most given points per request.  The solves are banded, but every response carries the
#: curve and the editor redraws it on each drag, so the cap keeps a request interactive.
MAX_POINTS = 2000
#: Most control points of an uploaded curve (points + 4 for the paper's curves, with room).
MAX_CONTROL_POINTS = 4000
#: Most stations of a sampled profile or target.
MAX_SAMPLES = 10001
#: Most fairing iterations per request.
MAX_ITERATIONS = 1000
#: Formats the export endpoint offers, in the order of ``fairspline.io.EXPORT_FORMATS``.
EXPORT_FORMATS = ("json", "step", "iges", "dxf", "3dm", "svg")
_MEDIA_TYPES = {
    "json": "application/json",
    "step": "model/step",
    "iges": "model/iges",
    "dxf": "image/vnd.dxf",
    "3dm": "application/octet-stream",
    "svg": "image/svg+xml",
}
_SUFFIX = {"json": ".json", "step": ".step", "iges": ".iges", "dxf": ".dxf", "3dm": ".3dm", "svg": ".svg"}

# ---------------------------------------------------------------------- models
#: Largest coordinate magnitude accepted.  Squares of coordinates must stay far from float
#: overflow: curves with coordinates near 1e300 make the arc-length quadrature hang.
MAX_COORDINATE = 1e9
Finite = Annotated[float, Field(allow_inf_nan=False, ge=-1e12, le=1e12)]
Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
Vec2 = Annotated[list[Coordinate], Field(min_length=2, max_length=2, description="[x, y], |x|, |y| <= 1e9")]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class CurveDoc(_Model):
    """A ``fairspline.curve`` document (SPEC.md §8), planar."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    format: Literal["fairspline.curve"] = "fairspline.curve"
    version: Literal[1] = 1
    degree: int = Field(5, ge=1, le=15)
    knots: list[Coordinate] = Field(..., max_length=MAX_CONTROL_POINTS + 16)
    control_points: list[Vec2] = Field(..., min_length=2, max_length=MAX_CONTROL_POINTS)
    closed: bool = False
    meta: dict[str, Any] = Field(default_factory=dict)


class GradientIn(_Model):
    """A gradient dR/dt given at point ``index`` (used exactly as given)."""

    index: int = Field(..., ge=0)
    vector: Vec2


class InterpolateRequest(_Model):
    """Paper §3.1: a quintic through the given points."""

    points: list[Vec2] = Field(..., min_length=2, max_length=MAX_POINTS)
    method: Literal["natural", "gradients"] = Field(
        "natural", description="natural: R'' = R'''' = 0 at both ends (Eqs. 12–14); gradients: Eq. (15) at the given indices"
    )
    gradients: list[GradientIn] = Field(default_factory=list, max_length=MAX_POINTS)
    parametrization: Literal["uniform", "chord", "centripetal"] = "uniform"
    closed: bool = False


class FitRequest(_Model):
    """Paper §3.2: every point has a gradient; 2m equations, m + 4 unknowns."""

    points: list[Vec2] = Field(..., min_length=1, max_length=MAX_POINTS)
    gradients: list[Vec2] = Field(..., min_length=1, max_length=MAX_POINTS)
    parametrization: Literal["uniform", "chord", "centripetal"] = "uniform"


class GradientsRequest(_Model):
    """Estimated gradients dR/dt at every given point, as :func:`fairspline.estimate_gradients`."""

    points: list[Vec2] = Field(..., min_length=2, max_length=MAX_POINTS)
    magnitude: Literal["paper", "bessel", "natural"] = Field(
        "paper", description="paper: one third of the distance between the adjacent given points (§3.1)"
    )
    parametrization: Literal["uniform", "chord", "centripetal"] = "uniform"
    closed: bool = False


class FitReport(BaseModel):
    """The linear system and the paper's §5 figures."""

    system: str
    n_equations: int | None = None
    n_unknowns: int | None = None
    rank: int | None = None
    condition: float | None = None
    exact: bool | None = None
    passes_through: bool | None = None
    max_position_error: float | None = None
    mean_position_error: float | None = None
    max_direction_error_deg: float | None = None
    mean_direction_error_deg: float | None = None
    perimeter: float | None = None


class CurveResponse(BaseModel):
    curve: dict[str, Any]
    report: FitReport


OptFloat = float | None  # non-finite numbers are written as null


class ProfileOut(BaseModel):
    """Stations equally spaced in arc length (fairspline.profile)."""

    s: list[OptFloat]
    s_bar: list[OptFloat]
    t: list[OptFloat]
    points: list[list[OptFloat]]
    normals: list[list[OptFloat]] = Field(..., description="unit tangent turned counter-clockwise")
    kappa: list[OptFloat] = Field(..., description="signed curvature, counter-clockwise positive")
    radius: list[OptFloat] = Field(..., description="signed radius, |radius| capped at radius_limit")
    speed: list[OptFloat] = Field(..., description="|R'(t)|")
    perimeter: float
    radius_limit: float
    knot_s: list[OptFloat]
    knot_points: list[list[OptFloat]]
    capped: list[bool]


class AnalyzeResponse(BaseModel):
    profile: ProfileOut
    analysis: dict[str, Any] | None = Field(None, description="fairspline.analyze: extrema, inflections, radii, energy")


class TargetResponse(BaseModel):
    target: dict[str, Any] = Field(..., description="the fairspline.target document (pass it to /api/fair)")
    coefficients: list[float] | None = None
    space: str | None = None
    s_bar: list[OptFloat]
    radius: list[OptFloat] = Field(..., description="target radius at s_bar, capped at the curve's radius limit")
    curvature: list[OptFloat]
    rms_relative_error: OptFloat = Field(None, description="|rho - rho_hat| / |rho_hat| of the curve against the target, rms")
    max_relative_error: OptFloat = None
    rms_curvature_error: OptFloat = Field(None, description="|kappa - kappa_hat| / max(|kappa_hat|, 1 / radius_limit), rms")
    max_curvature_error: OptFloat = None


class FairResponse(BaseModel):
    """The answer with stream=false (with stream=true, the payload of the `result` event)."""

    curve: dict[str, Any]
    status: str | None
    converged: bool | None
    iterations: int | None
    rms_relative_error: OptFloat
    max_relative_error: OptFloat
    history: list[dict[str, Any]]
    message: str | None
    max_deviation: OptFloat
    error: dict[str, Any] = Field(..., description="the modified curve against the target, as /api/target reports it")
    original_error: dict[str, Any]
    cancelled: bool
    progress: list[dict[str, Any]] = Field(default_factory=list)


class AnalyzeRequest(_Model):
    curve: CurveDoc
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)
    radius_limit: Finite | None = Field(None, gt=0)


class TargetRequest(_Model):
    """A target distribution (paper §4) for ``curve``; ``kind`` picks the family."""

    curve: CurveDoc
    kind: Literal["polynomial_fit", "polynomial", "smoothed", "arc", "clothoid", "log_aesthetic", "document"]
    degree: int = Field(1, ge=1, le=3, description="polynomial_fit: 1 linear, 2 quadratic, 3 cubic")
    space: Literal["radius", "curvature"] = "radius"
    coefficients: list[Finite] | None = Field(None, min_length=1, max_length=4, description="polynomial: c0 + c1 s + ...")
    window: int = Field(5, ge=3, le=9, description="smoothed: moving-average window 3, 5, 7 or 9 (Eq. 16)")
    iterations: int = Field(10, ge=0, le=10000, description="smoothed: how many times Eq. (16) is applied")
    params: dict[str, Finite] = Field(default_factory=dict, description="keyword arguments of arc / clothoid / log_aesthetic")
    document: dict[str, Any] | None = Field(None, description="kind=document: a fairspline.target document")
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)


class FairRequest(_Model):
    """Modify ``curve`` so its radius of curvature follows ``target`` (Eqs. 17–20)."""

    curve: CurveDoc
    target: dict[str, Any] = Field(..., description="a fairspline.target document (as /api/target returns)")
    ends: str | None = Field(None, max_length=40)
    tolerance: Finite | None = Field(None, gt=0)
    max_iterations: int = Field(50, ge=1, le=MAX_ITERATIONS)
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)
    stream: bool = Field(True, description="true: text/event-stream of progress events; false: one JSON answer")


class ExportRequest(_Model):
    curve: CurveDoc
    format: Literal["json", "step", "iges", "dxf", "3dm", "svg"]
    tolerance: Finite | None = Field(None, gt=0, description="SVG: bound on the cubic approximation error (curve units)")
    comb: bool = Field(False, description="SVG: draw the curvature comb too")
    filename: str | None = Field(None, max_length=120, pattern=r"^[A-Za-z0-9_.\- ]+$")


class ImportRequest(_Model):
    filename: str = Field(..., min_length=1, max_length=255)
    content_base64: str = Field(..., max_length=MAX_BODY_BYTES)


# ---------------------------------------------------------------------- JSON out
def _clean(value: Any) -> Any:
    """Plain JSON values: arrays to lists, non-finite floats to None."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            arr = value.astype(float)
            out = arr.tolist()
            if not np.all(np.isfinite(arr)):
                return _clean(out)
            return out
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f if math.isfinite(f) else None
    return value


class SafeJSONResponse(Response):
    """JSON that is always valid: non-finite numbers are written as null."""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        return json.dumps(_clean(content), allow_nan=False, separators=(",", ":")).encode("utf-8")


def _error(status: int, message: str) -> SafeJSONResponse:
    return SafeJSONResponse({"detail": message}, status_code=status)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0][:500]


# ---------------------------------------------------------------------- helpers
def _curve_from(doc: CurveDoc) -> BSpline:
    from ..io.json_ import curve_from_dict

    d = doc.model_dump()
    d["meta"] = {}
    return curve_from_dict(d)


def _curve_doc(curve: BSpline) -> dict:
    from ..io.json_ import curve_to_dict

    return curve_to_dict(curve)


def _profile_dict(curve: BSpline, samples: int, radius_limit: float | None = None) -> dict:
    p = profile(curve, samples, radius_limit=radius_limit)
    return {
        "s": p.s,
        "s_bar": p.s_bar,
        "t": p.t,
        "points": p.points,
        "normals": p.normals,
        "kappa": p.kappa,
        "radius": p.radius,
        "speed": p.speed,
        "perimeter": p.perimeter,
        "radius_limit": p.radius_limit,
        "knot_s": p.knot_s,
        "knot_points": p.knot_points,
        "capped": p.capped,
    }


def _have(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(f"fairspline.{module}") is not None


def _report(result: Any, curve: BSpline) -> dict:
    keys = list(FitReport.model_fields)
    out: dict[str, Any] = {}
    for k in keys:
        v = getattr(result, k, None)
        if callable(v):
            v = v()
        out[k] = v
    if out.get("perimeter") is None:
        out["perimeter"] = ArcLength(curve).total
    return out


def _check_indices(gradients: list[GradientIn], m: int) -> dict[int, np.ndarray]:
    out: dict[int, np.ndarray] = {}
    for g in gradients:
        if g.index >= m:
            raise InvalidInputError(f"gradients[].index must be < the number of points {m}; got {g.index}")
        if g.index in out:
            raise InvalidInputError(f"gradients[].index must be unique; got {g.index} twice")
        out[g.index] = np.asarray(g.vector, dtype=float)
    return out


def _interpolate(req: InterpolateRequest) -> Any:
    import fairspline as fs

    points = np.asarray(req.points, dtype=float)
    if req.method == "natural" and req.gradients:
        raise InvalidInputError(
            f"gradients must be empty for method 'natural' (use method 'gradients'); got {len(req.gradients)} gradients"
        )
    if req.method == "gradients" and not req.gradients:
        raise InvalidInputError("gradients must be given for method 'gradients' (four make the system determined); got none")
    grads = _check_indices(req.gradients, len(points))
    kwargs: dict[str, Any] = {"parametrization": req.parametrization, "closed": req.closed}
    if grads:
        kwargs["gradients"] = grads
    return fs.interpolate(points, **kwargs)


def _fit(req: FitRequest) -> Any:
    import fairspline as fs

    points = np.asarray(req.points, dtype=float)
    if len(req.gradients) != len(points):
        raise InvalidInputError(f"gradients must have one vector per point ({len(points)}); got {len(req.gradients)}")
    return fs.fit(points, np.asarray(req.gradients, dtype=float), parametrization=req.parametrization)


def _check_finite_document(value: Any, name: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise InvalidInputError(f"{name} must contain only finite numbers; got a non-finite value")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_finite_document(v, f"{name}.{k}")
    elif isinstance(value, list):
        for v in value:
            _check_finite_document(v, name)


def _targets_module() -> Any:
    if not _have("targets"):
        raise MissingDependencyError("targets must be available (fairspline.targets is not installed yet); got none")
    import fairspline.targets as targets

    return targets


def _target_from_document(doc: dict[str, Any]) -> Any:
    from ..io.json_ import target_from_dict

    _check_finite_document(doc, "target")
    d = dict(doc)
    d.setdefault("format", "fairspline.target")
    d.setdefault("version", 1)
    _targets_module()
    return target_from_dict(d)


def _call_family(fn: Any, params: dict[str, float], kind: str) -> Any:
    sig = inspect.signature(fn)
    names = [p.name for p in sig.parameters.values() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    unknown = sorted(set(params) - set(names))
    if unknown:
        raise InvalidInputError(f"params must be among {', '.join(names)} for {kind}; got {', '.join(unknown)}")
    try:
        sig.bind(**params)
    except TypeError as exc:
        raise InvalidInputError(f"params must complete the arguments of {kind}({', '.join(names)}); got {sorted(params)}") from exc
    return fn(**params)


def _make_target(req: TargetRequest, curve: BSpline) -> Any:
    targets = _targets_module()
    if req.kind == "polynomial_fit":
        return targets.polynomial_fit(curve, req.degree, space=req.space)
    if req.kind == "polynomial":
        if not req.coefficients:
            raise InvalidInputError("coefficients must be given for kind 'polynomial'; got none")
        return targets.polynomial(req.coefficients, space=req.space)
    if req.kind == "smoothed":
        if req.window not in (3, 5, 7, 9):
            raise InvalidInputError(f"window must be 3, 5, 7 or 9 (Eq. 16); got {req.window}")
        return targets.smoothed(curve, req.window, req.iterations, space=req.space)
    if req.kind == "document":
        if req.document is None:
            raise InvalidInputError("document must be given for kind 'document'; got none")
        return _target_from_document(req.document)
    return _call_family(getattr(targets, req.kind), req.params, req.kind)


def _target_document(target: Any) -> dict:
    from ..io.json_ import target_to_dict

    return target_to_dict(target)


def target_error(curve: BSpline, target: Any, samples: int = 201) -> dict:
    """Relative radius error of ``curve`` against ``target`` at equal arc-length stations.

    Both radii are capped at the curve's radius limit; the error at a station is
    |ρ - ρ̂| / |ρ̂| (the figure ``fair`` reports).  Radius errors explode across inflections,
    so the curvature error |κ - κ̂| / max(|κ̂|, 1 / radius_limit) (the fairing cost's
    residual) is given too.  Returns the stations, the target's radius and curvature there,
    and the rms and max of both errors.
    """
    p = profile(curve, samples)
    s_bar = p.s_bar
    k_hat = np.asarray(target.curvature(s_bar), dtype=float)
    r_hat = cap_radius(k_hat, p.radius_limit)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(p.radius - r_hat) / np.abs(r_hat)
        rel_k = np.abs(p.kappa - k_hat) / np.maximum(np.abs(k_hat), 1.0 / p.radius_limit)
    rel = rel[np.isfinite(rel)]
    rel_k = rel_k[np.isfinite(rel_k)]

    def rms(x: np.ndarray) -> float | None:
        return float(np.sqrt(np.mean(x**2))) if x.size else None

    return {
        "s_bar": s_bar,
        "radius": r_hat,
        "curvature": k_hat,
        "rms_relative_error": rms(rel),
        "max_relative_error": float(rel.max()) if rel.size else None,
        "rms_curvature_error": rms(rel_k),
        "max_curvature_error": float(rel_k.max()) if rel_k.size else None,
    }


def _info(info: Any) -> dict:
    keys = ("iteration", "cost", "rms_relative_error", "max_relative_error", "step", "damping")
    to_dict = getattr(info, "to_dict", None)
    if callable(to_dict):
        info = to_dict()
    if isinstance(info, dict):
        return {k: info[k] for k in info if isinstance(info[k], (int, float, np.number, bool, str))}
    return {k: getattr(info, k) for k in keys if hasattr(info, k)}


def _fair_result(result: Any, original: BSpline, target: Any, samples: int) -> dict:
    curve = result.curve
    history = [_info(h) for h in (getattr(result, "history", None) or [])]
    return {
        "curve": _curve_doc(curve),
        "status": getattr(result, "status", None),
        "converged": getattr(result, "converged", None),
        "iterations": getattr(result, "iterations", None),
        "rms_relative_error": getattr(result, "rms_relative_error", None),
        "max_relative_error": getattr(result, "max_relative_error", None),
        "history": history,
        "message": getattr(result, "message", None),
        "max_deviation": getattr(result, "max_deviation", None),
        "error": target_error(curve, target, samples),
        "original_error": target_error(original, target, samples),
    }


# ---------------------------------------------------------------------- app
#: Modifications allowed to run at once; more get 429 (each one keeps a CPU core busy).
MAX_FAIR_JOBS = 4


def create_app(*, max_fair_jobs: int = MAX_FAIR_JOBS) -> FastAPI:
    """Build the editor's FastAPI application (API under ``/api``, page at ``/``).

    Parameters
    ----------
    max_fair_jobs : int, default MAX_FAIR_JOBS
        Streaming modifications allowed to run at once; further requests get 429.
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
    jobs: dict[str, threading.Event] = {}
    jobs_lock = threading.Lock()

    @app.middleware("http")
    async def limit_body(request: Request, call_next):  # noqa: ANN001, ANN202
        if request.method in ("POST", "PUT", "PATCH"):
            length = request.headers.get("content-length")
            if length is None:
                if request.headers.get("transfer-encoding"):
                    return _error(411, "request must carry a Content-Length header; got a chunked body")
            else:
                try:
                    n = int(length)
                except ValueError:
                    return _error(400, "Content-Length must be an integer; got an invalid header")
                if n > MAX_BODY_BYTES:
                    return _error(413, f"request body must be at most {MAX_BODY_BYTES} bytes; got {n}")
        return await call_next(request)

    @app.exception_handler(RequestValidationError)
    async def validation_handler(request: Request, exc: RequestValidationError) -> SafeJSONResponse:
        # Never echo the input: it may hold NaN or megabytes of points.
        errors = []
        for e in exc.errors()[:10]:
            loc = ".".join(str(p) for p in e.get("loc", ()) if p != "body") or "body"
            if e.get("type") == "json_invalid":
                loc = "body"
            errors.append({"loc": loc, "msg": str(e.get("msg", "invalid")), "type": str(e.get("type", ""))})
        msg = "; ".join(f"{e['loc']}: {e['msg']}" for e in errors[:3])
        return SafeJSONResponse({"detail": f"request must be valid; got {msg}", "errors": errors}, status_code=422)

    @app.exception_handler(FairsplineError)
    async def fairspline_handler(request: Request, exc: FairsplineError) -> SafeJSONResponse:
        if isinstance(exc, MissingDependencyError):
            return _error(501, _first_line(exc))
        if isinstance(exc, (SingularSystemError, ConvergenceError)):
            return _error(422, _first_line(exc))
        return _error(400, _first_line(exc))

    @app.exception_handler(ValueError)
    async def value_handler(request: Request, exc: ValueError) -> SafeJSONResponse:
        return _error(400, _first_line(exc))

    # ------------------------------------------------------------ page
    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC_DIR / "index.html", media_type="text/html")

    @app.get("/docs", include_in_schema=False)
    async def docs() -> FileResponse:
        return FileResponse(STATIC_DIR / "docs.html", media_type="text/html")

    @app.get("/favicon.ico", include_in_schema=False)
    async def favicon() -> RedirectResponse:
        return RedirectResponse("/static/favicon.svg")

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")

    @app.get("/api/info", summary="Server version, limits and available features")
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
                "generation": _have("generation"),
                "targets": _have("targets"),
                "fairing": _have("fairing"),
                "analysis": _have("analysis"),
                "export": _export_formats_available(),
            },
            "export_formats": list(EXPORT_FORMATS),
        }

    @app.get("/api/example", summary="The bundled example design the page opens with")
    def example() -> dict:
        return json.loads((STATIC_DIR / "example.json").read_text(encoding="utf-8"))

    # ------------------------------------------------------------ generation
    @app.post("/api/interpolate", response_model=CurveResponse, summary="Quintic through given points (paper §3.1)")
    def interpolate(req: InterpolateRequest) -> SafeJSONResponse:
        result = _interpolate(req)
        return SafeJSONResponse({"curve": _curve_doc(result.curve), "report": _report(result, result.curve)})

    @app.post("/api/fit", response_model=CurveResponse, summary="Quintic from points with gradients (paper §3.2)")
    def fit(req: FitRequest) -> SafeJSONResponse:
        result = _fit(req)
        return SafeJSONResponse({"curve": _curve_doc(result.curve), "report": _report(result, result.curve)})

    @app.post("/api/gradients", summary="Estimated gradients at every point (Bessel directions, a magnitude rule)")
    def gradients(req: GradientsRequest) -> SafeJSONResponse:
        import fairspline as fs

        g = fs.estimate_gradients(
            np.asarray(req.points, dtype=float),
            magnitude=req.magnitude,
            parametrization=req.parametrization,
            closed=req.closed,
        )
        return SafeJSONResponse({"gradients": g.tolist()})

    # ------------------------------------------------------------ analysis
    @app.post("/api/analyze", response_model=AnalyzeResponse, summary="Curvature profile at equal arc-length stations and fairness figures")
    def analyze(req: AnalyzeRequest) -> SafeJSONResponse:
        curve = _curve_from(req.curve)
        out: dict[str, Any] = {"profile": _profile_dict(curve, req.samples, req.radius_limit)}
        if _have("analysis"):
            import fairspline as fs

            a = fs.analyze(curve)
            to_dict = getattr(a, "to_dict", None)
            out["analysis"] = to_dict() if callable(to_dict) else {
                k: getattr(a, k) for k in dir(a) if not k.startswith("_") and not callable(getattr(a, k))
            }
        else:
            out["analysis"] = None
        return SafeJSONResponse(out)

    # ------------------------------------------------------------ targets
    @app.post("/api/target", response_model=TargetResponse, summary="A radius-of-curvature target (paper §4), sampled, with its error on the curve")
    def target(req: TargetRequest) -> SafeJSONResponse:
        curve = _curve_from(req.curve)
        t = _make_target(req, curve)
        doc = _target_document(t)
        err = target_error(curve, t, req.samples)
        coeffs = doc.get("coefficients")
        return SafeJSONResponse({"target": doc, "coefficients": coeffs, "space": doc.get("space"), **err})

    # ------------------------------------------------------------ fairing
    @app.post(
        "/api/fair",
        response_model=FairResponse,
        summary="Modify the curve toward the target (Eqs. 17–20); progress as server-sent events",
        description="With stream=true the answer is text/event-stream: an event `start` {job}, then `progress` "
        "{iteration, cost, rms_relative_error, max_relative_error} per iteration, then `result` (the modified curve, "
        "status, history, errors before and after) or `error` {detail}. POST /api/fair/{job}/cancel, or closing "
        "the connection, stops it; the best iterate so far is returned.",
    )
    async def fair(req: FairRequest, request: Request) -> Response:
        if not _have("fairing"):
            raise MissingDependencyError("fair must be available (fairspline.fairing is not installed yet); got none")
        curve = _curve_from(req.curve)
        tgt = _target_from_document(req.target)
        import fairspline as fs

        kwargs: dict[str, Any] = {"max_iterations": req.max_iterations}
        if req.ends is not None:
            kwargs["ends"] = req.ends
        if req.tolerance is not None:
            kwargs["tolerance"] = req.tolerance
        job = uuid.uuid4().hex
        cancel = threading.Event()
        events: queue.Queue = queue.Queue()

        def callback(info: Any) -> bool:
            events.put(("progress", _info(info)))
            return not cancel.is_set()

        def work() -> None:
            try:
                result = fs.fair(curve, tgt, callback=callback, **kwargs)
                payload = _fair_result(result, curve, tgt, req.samples)
                payload["cancelled"] = cancel.is_set()
                events.put(("result", payload))
            except ConvergenceError as exc:
                if exc.result is not None and getattr(exc.result, "curve", None) is not None:
                    payload = _fair_result(exc.result, curve, tgt, req.samples)
                    payload["cancelled"] = cancel.is_set()
                    payload["warning"] = _first_line(exc)
                    events.put(("result", payload))
                else:
                    events.put(("error", {"detail": _first_line(exc), "status": 422}))
            except (FairsplineError, ValueError) as exc:
                events.put(("error", {"detail": _first_line(exc), "status": 400}))
            except Exception as exc:  # noqa: BLE001 - reported to the client, not swallowed
                events.put(("error", {"detail": f"fairing failed: {type(exc).__name__}: {_first_line(exc)}", "status": 500}))
            finally:
                events.put(None)

        if not req.stream:
            await asyncio.to_thread(work)
            items = []
            while True:
                item = events.get()
                if item is None:
                    break
                items.append(item)
            progress = [p for kind, p in items if kind == "progress"]
            final = items[-1] if items else ("error", {"detail": "fairing gave no result", "status": 500})
            if final[0] == "error":
                return _error(final[1]["status"], final[1]["detail"])
            return SafeJSONResponse({**final[1], "progress": progress})

        with jobs_lock:
            if len(jobs) >= max_fair_jobs:
                return _error(429, f"running modifications must be at most {max_fair_jobs}; got another while {len(jobs)} run")
            jobs[job] = cancel
        thread = threading.Thread(target=work, name=f"fair-{job[:8]}", daemon=True)

        def sse(kind: str, data: Any) -> str:
            return f"event: {kind}\ndata: {json.dumps(_clean(data), allow_nan=False)}\n\n"

        async def stream():  # noqa: ANN202
            thread.start()
            try:
                yield sse("start", {"job": job, "max_iterations": req.max_iterations})
                while True:
                    try:
                        item = events.get_nowait()
                    except queue.Empty:
                        if await request.is_disconnected():
                            cancel.set()
                        await asyncio.sleep(0.01)
                        continue
                    if item is None:
                        break
                    yield sse(*item)
            finally:
                cancel.set()
                with jobs_lock:
                    jobs.pop(job, None)

        return StreamingResponse(
            stream(), media_type="text/event-stream", headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"}
        )

    @app.post("/api/fair/{job}/cancel", summary="Cancel a running modification")
    def cancel_fair(job: str) -> SafeJSONResponse:
        with jobs_lock:
            ev = jobs.get(job)
        if ev is None:
            return _error(404, "job must be a running modification; got an unknown or finished job id")
        ev.set()
        return SafeJSONResponse({"job": job, "cancelled": True})

    # ------------------------------------------------------------ files
    @app.post("/api/export", summary="The curve as a file download (json, step, iges, dxf, 3dm, svg)",
              response_class=Response)
    def export(req: ExportRequest) -> Response:
        curve = _curve_from(req.curve)
        if req.comb and req.format != "svg":
            raise InvalidInputError(f"comb must be false for format {req.format!r} (only SVG draws a comb); got true")
        data = _export_bytes(curve, req.format, req.tolerance, req.comb)
        stem = (req.filename or "curve").rsplit(".", 1)[0] or "curve"
        name = f"{stem}{_SUFFIX[req.format]}"
        return Response(
            content=data,
            media_type=_MEDIA_TYPES[req.format],
            headers={"Content-Disposition": f'attachment; filename="{name}"'},
        )

    @app.post("/api/import", summary="Read an uploaded points file (JSON/CSV) or curve file (any readable format)")
    def import_file(req: ImportRequest) -> SafeJSONResponse:
        try:
            data = base64.b64decode(req.content_base64, validate=True)
        except ValueError as exc:
            raise InvalidInputError("content_base64 must be base64; got undecodable text") from exc
        return SafeJSONResponse(_import_bytes(req.filename, data))

    return app


def _export_formats_available() -> list[str]:
    from ..io import EXPORT_FORMATS as formats

    return list(formats)


def _export_bytes(curve: BSpline, fmt: str, tolerance: float | None, comb: bool = False) -> bytes:
    from ..io import write_curve

    with tempfile.TemporaryDirectory(prefix="fairspline-export-") as tmp:
        path = Path(tmp) / f"curve{_SUFFIX[fmt]}"
        kwargs: dict[str, Any] = {"format": fmt, "force": True}
        if tolerance is not None:
            kwargs["tolerance"] = tolerance
        if comb:
            kwargs["comb"] = True
        write_curve(curve, path, **kwargs)
        return path.read_bytes()


def _import_bytes(filename: str, data: bytes) -> dict:
    from ..io import read_curve, read_points

    name = Path(filename).name or "upload"
    suffix = Path(name).suffix.lower()
    if not suffix:
        raise InvalidInputError(f"filename must have an extension naming its format; got {name!r}")
    with tempfile.TemporaryDirectory(prefix="fairspline-import-") as tmp:
        path = Path(tmp) / f"upload{suffix}"
        path.write_bytes(data)
        kind = "curve"
        if suffix == ".csv":
            kind = "points"
        elif suffix == ".json":
            try:
                head = json.loads(data.decode("utf-8"), parse_constant=lambda c: None)
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise FormatError(f"file must be JSON; got {type(exc).__name__}", path=name) from exc
            fmt = head.get("format") if isinstance(head, dict) else None
            if fmt == "fairspline.points":
                kind = "points"
            elif fmt == "fairspline.design":
                return {"kind": "design", "design": head}
            elif fmt != "fairspline.curve":
                raise FormatError(
                    f"format must be 'fairspline.points', 'fairspline.curve' or 'fairspline.design'; got {fmt!r}", path=name
                )
        try:
            if kind == "points":
                ps = read_points(path)
                grads = None if ps.gradients is None else [None if g is None else np.asarray(g).tolist() for g in ps.gradients]
                if ps.points.shape[1] != 2:
                    raise InvalidInputError(f"points must be planar for the editor; got dimension {ps.points.shape[1]}")
                return {"kind": "points", "points": ps.points, "gradients": grads, "closed": ps.closed}
            curve = read_curve(path)
        except FormatError as exc:
            raise FormatError(_first_line(exc).replace(str(path), name)) from exc
        if curve.dimension != 2:
            raise InvalidInputError(f"curve must be planar for the editor; got dimension {curve.dimension}")
        return {"kind": "curve", "curve": _curve_doc(curve)}

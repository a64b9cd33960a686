"""Request and response models of the editor's JSON API, and the limits they enforce.

Every endpoint of :mod:`fairspline.web.app` takes one of the request models below; pydantic
refuses malformed input (422) before any solve runs.  Coordinates are bounded: squares of
coordinates near 1e300 overflow, and the arc-length quadrature would never finish (SPEC.md §10).
The response models document the answers at ``/docs``; the routes write the answers themselves
through :class:`fairspline.web.convert.SafeJSONResponse`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict, StrictBool, field_validator
from pydantic.json_schema import JsonDict, JsonValue

__all__ = [
    "MAX_BODY_BYTES", "MAX_POINTS", "MAX_CONTROL_POINTS", "MAX_SAMPLES", "MAX_ITERATIONS", "MAX_COORDINATE",
    "CurveDoc", "GradientIn", "InterpolateRequest", "FitRequest", "GradientsRequest", "FitReport", "CurveResponse",
    "ProfileOut", "AnalyzeResponse", "TargetResponse", "FairResponse", "AnalyzeRequest", "TargetRequest",
    "FairRequest", "ExportRequest", "ImportRequest", "FontRequest", "FontGlyphRequest", "FontExportRequest",
    "LcgRequest", "LcgLine", "LcgResponse",
    "ErrorResponse", "ERROR_RESPONSES",
]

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
#: Largest coordinate magnitude accepted.  Squares of coordinates must stay far from float
#: overflow: curves with coordinates near 1e300 make the arc-length quadrature hang.
MAX_COORDINATE = 1e9

# Booleans and numbers are strict, as /openapi.json declares them: 0 is not false and false
# is not 0.0 (pydantic's lax mode accepts both); a JSON integer is still a number, and 9.0 is
# still an integer (JSON Schema says so, and integer fields stay lax).
Bool = StrictBool
Finite = Annotated[float, Strict(), Field(allow_inf_nan=False, ge=-1e12, le=1e12)]
Coordinate = Annotated[float, Strict(), Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
#: A point or vector of a planar or a space curve; the points of one request share one dimension.
Vec = Annotated[list[Coordinate], Field(min_length=2, max_length=3, description="[x, y] or [x, y, z], each |.| <= 1e9")]
OptFloat = float | None  # non-finite numbers are written as null
Parametrization = Literal["uniform", "chord", "centripetal"]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


def one_dimension(name: str, vectors: list[list[float]] | None) -> None:
    """ValueError (pydantic's 422 naming ``name``) unless all ``vectors`` have the length of the
    first (2 or 3): a curve is planar or spatial, never both."""
    if vectors:
        dim = len(vectors[0])
        for i, v in enumerate(vectors):
            if len(v) != dim:
                raise ValueError(f"{name} must all have the dimension of the first ({dim}); got {len(v)} at index {i}")


# ---------------------------------------------------------------------- requests
#: A valid planar quintic (the OpenAPI example: API testers such as schemathesis start from it,
#: since random knot vectors almost never satisfy the rules JSON Schema cannot express).
EXAMPLE_CURVE: JsonDict = {
    "format": "fairspline.curve", "version": 1, "degree": 5,
    "knots": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0],
    "control_points": [[0.0, 0.0], [1.0, 0.8], [2.0, 1.2], [3.0, 1.0], [4.0, 0.4], [5.0, -0.2], [6.0, -0.4], [7.0, 0.0]],
    "closed": False, "meta": {},
}
#: Given points of the OpenAPI examples.
EXAMPLE_POINTS: list[JsonValue] = [[0.0, 0.0], [1.0, 0.8], [2.0, 1.1], [3.0, 0.9], [4.0, 0.3], [5.0, -0.1]]


class CurveDoc(_Model):
    """A ``fairspline.curve`` document (SPEC.md §8), planar or a space curve."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True, json_schema_extra={"examples": [EXAMPLE_CURVE]})
    format: Literal["fairspline.curve"] = "fairspline.curve"
    version: Literal[1] = 1
    degree: int = Field(5, ge=1, le=15)
    knots: list[Coordinate] = Field(
        ..., max_length=MAX_CONTROL_POINTS + 16,
        description="n + degree + 1 non-decreasing values (n control points) with a domain of positive length "
        "(spans >= 1e-20); breaking this rule, which JSON Schema cannot express, is a 400",
    )
    control_points: list[Vec] = Field(
        ..., min_length=2, max_length=MAX_CONTROL_POINTS,
        description="n >= degree + 1 points, all [x, y] (planar) or all [x, y, z] (a space curve); fewer is a 400 "
        "(a rule JSON Schema cannot express)",
    )
    closed: Bool = False
    meta: dict[str, Any] = Field(default_factory=dict)

    @field_validator("control_points")
    @classmethod
    def _one_dimension(cls, v: list[list[float]]) -> list[list[float]]:
        one_dimension("control_points", v)
        return v


class GradientIn(_Model):
    """A gradient dR/dt given at point ``index`` (used exactly as given)."""

    index: int = Field(..., ge=0)
    vector: Vec = Field(..., description="of the points' dimension")


class InterpolateRequest(_Model):
    """Paper §3.1: a quintic through the given points."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"points": EXAMPLE_POINTS}]})
    points: list[Vec] = Field(..., min_length=2, max_length=MAX_POINTS, description="all [x, y] or all [x, y, z]")
    method: Literal["natural", "gradients"] = Field(
        "natural", description="natural: R'' = R'''' = 0 at both ends (Eqs. 12–14); gradients: Eq. (15) at the given indices"
    )
    gradients: list[GradientIn] = Field(default_factory=list, max_length=MAX_POINTS)
    parametrization: Parametrization = Field("chord", description="knot spacing: chord length (the default), uniform (the paper) or centripetal")
    closed: Bool = Field(False, description="a periodic curve; it needs >= 3 points (fewer is a 400)")

    @field_validator("points")
    @classmethod
    def _one_dimension(cls, v: list[list[float]]) -> list[list[float]]:
        one_dimension("points", v)
        return v


class FitRequest(_Model):
    """Paper §3.2: every point has a gradient; 2m equations, m + 4 unknowns."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={
        "examples": [{"points": EXAMPLE_POINTS, "gradients": [[1.0, 0.8], [1.0, 0.5], [1.0, 0.0], [1.0, -0.4], [1.0, -0.5], [1.0, -0.3]]}]})
    points: list[Vec] = Field(..., min_length=2, max_length=MAX_POINTS, description="all [x, y] or all [x, y, z]")
    gradients: list[Vec] = Field(..., min_length=1, max_length=MAX_POINTS, description="one per point (else a 400)")
    parametrization: Parametrization = Field("chord", description="knot spacing: chord length (the default), uniform (the paper) or centripetal")

    @field_validator("points")
    @classmethod
    def _one_dimension(cls, v: list[list[float]]) -> list[list[float]]:
        one_dimension("points", v)
        return v


class GradientsRequest(_Model):
    """Estimated gradients dR/dt at every given point, as :func:`fairspline.estimate_gradients`."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"points": EXAMPLE_POINTS}]})
    points: list[Vec] = Field(..., min_length=2, max_length=MAX_POINTS, description="all [x, y] or all [x, y, z]")
    magnitude: Literal["paper", "bessel", "natural"] = Field(
        "paper", description="paper: one third of the distance between the adjacent given points (§3.1)"
    )
    parametrization: Parametrization = Field("chord", description="knot spacing: chord length (the default), uniform (the paper) or centripetal")
    closed: Bool = Field(False, description="a periodic curve; it needs >= 3 points (fewer is a 400)")

    @field_validator("points")
    @classmethod
    def _one_dimension(cls, v: list[list[float]] | None) -> list[list[float]] | None:
        one_dimension("points", v)
        return v


class AnalyzeRequest(_Model):
    curve: CurveDoc
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)
    radius_limit: Finite | None = Field(None, gt=0)
    analysis: Bool = Field(True, description="false: the profile only (analysis is null)")


class LcgRequest(_Model):
    """The logarithmic curvature graph of ``curve`` (fairspline.analysis.log_curvature_graph)."""

    curve: CurveDoc
    samples: int = Field(201, ge=3, le=MAX_SAMPLES)
    radius_limit: Finite | None = Field(None, gt=0)
    target: dict[str, Any] | None = Field(
        None, description="a fairspline.target document; a log_aesthetic one adds its line (slope alpha) to the answer"
    )


class TargetRequest(_Model):
    """A target distribution (paper §4) for ``curve``; ``kind`` picks the family."""

    curve: CurveDoc
    kind: Literal["polynomial_fit", "polynomial", "smoothed", "arc", "clothoid", "log_aesthetic", "samples", "document", "none"] = Field(
        ..., description="none: no curvature target (the curvature is left free), only with a torsion target"
    )
    degree: int = Field(1, ge=1, le=3, description="polynomial_fit: 1 linear, 2 quadratic, 3 cubic")
    space: Literal["auto", "radius", "curvature"] = Field(
        "auto", description="auto: radius, unless the curve has an inflection (then curvature); polynomial takes radius or curvature"
    )
    coefficients: list[Finite] | None = Field(None, min_length=1, max_length=4, description="polynomial: c0 + c1 s + ...")
    window: int = Field(5, ge=3, le=9, description="smoothed: moving-average window 3, 5, 7 or 9 (Eq. 16)")
    iterations: int = Field(10, ge=0, le=10000, description="smoothed: how many times Eq. (16) is applied")
    params: dict[str, Finite] = Field(default_factory=dict, description="keyword arguments of arc / clothoid / log_aesthetic")
    document: dict[str, Any] | None = Field(None, description="kind=document: a fairspline.target document")
    torsion: dict[str, Any] | None = Field(
        None, description="space curves: a torsion target document (space 'torsion'); the answer's target is then a "
        "space target (kind 'space') of the curvature target (or none) and this one"
    )
    torsion_weight: Finite = Field(1.0, gt=0, description="the torsion residuals' weight against the curvature's (with torsion)")
    s: list[Annotated[float, Strict(), Field(allow_inf_nan=False, ge=0, le=1)]] | None = Field(
        None, min_length=2, max_length=MAX_SAMPLES, description="samples: increasing stations s_bar in [0, 1]"
    )
    values: list[Finite] | None = Field(
        None, min_length=2, max_length=MAX_SAMPLES, description="samples: the radius (space radius) or curvature (space curvature) at s"
    )
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)


class FairRequest(_Model):
    """Modify ``curve`` so its radius of curvature follows ``target`` (Eqs. 17–20).

    With no ``target`` (or ``target="auto"``) and a ``tolerance``: automatic fairing, the
    fairest curve within the tolerance (:func:`fairspline.fair` without a target).
    """

    curve: CurveDoc
    target: dict[str, Any] | Literal["auto"] | None = Field(
        None, description='a fairspline.target document (as /api/target returns); "auto" or none: automatic fairing (needs tolerance)'
    )
    ends: str | None = Field(None, max_length=40, description="G0 (default: the end points stay), G1, G2 or fixed-control-points (the paper's)")
    points: list[Vec] | None = Field(
        None, min_length=1, max_length=MAX_POINTS, description="the given points; their distance to the result counts against tolerance"
    )
    tolerance: Finite | None = Field(None, gt=0)
    max_iterations: int = Field(50, ge=1, le=MAX_ITERATIONS)
    samples: int = Field(201, ge=2, le=MAX_SAMPLES)
    stream: Bool = Field(True, description="true: text/event-stream of progress events; false: one JSON answer")

    @field_validator("points")
    @classmethod
    def _one_dimension(cls, v: list[list[float]] | None) -> list[list[float]] | None:
        one_dimension("points", v)
        return v


class ExportRequest(_Model):
    curve: CurveDoc
    format: Literal["json", "step", "iges", "dxf", "3dm", "svg"]
    tolerance: Finite | None = Field(None, gt=0, description="SVG: bound on the cubic approximation error (curve units)")
    comb: Bool = Field(False, description="SVG: draw the curvature comb too")
    units: Literal["mm", "cm", "m", "in", "ft"] = Field("mm", description="STEP, IGES, DXF, 3dm: the declared length unit")
    filename: str | None = Field(None, max_length=120, pattern=r"^[A-Za-z0-9_.\- ]+$")


class ImportRequest(_Model):
    filename: str = Field(..., min_length=1, max_length=255)
    content_base64: str = Field(..., max_length=MAX_BODY_BYTES)


class FontRequest(_Model):
    """An uploaded font: .ttf, .otf, or a UFO zipped (.ufoz, or a .zip of one .ufo folder)."""

    filename: str = Field(..., min_length=1, max_length=255, description="its name (only its extension is used)")
    content_base64: str = Field(..., max_length=MAX_BODY_BYTES)


class FontGlyphRequest(FontRequest):
    glyph: str = Field(..., min_length=1, max_length=255, description="a glyph name of the font")


class FontExportRequest(FontGlyphRequest):
    tolerance: Finite = Field(..., gt=0, description="font units: mode 'curves' converts the curves within a share of it "
                              "(the rest is for the fairing), mode 'fair' fairs the glyph within it")
    mode: Literal["curves", "fair"] = Field("curves", description="curves: the edited curves, one per run as "
                                            "/api/font/glyph listed them; fair: fairspline.fonts.fair_glyph")
    format: Literal["font", "ufoz", "glif"] = Field("font", description="font: the input's kind (.ttf, .otf, zipped UFO); "
                                                    "ufoz: a zipped UFO; glif: the glyph alone")
    curves: list[CurveDoc | None] | None = Field(None, max_length=2000, description="mode 'curves': one per run, null for a line")


# ---------------------------------------------------------------------- responses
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
    warnings: list[str] = Field(
        default_factory=list,
        description="the library's warnings about this input (e.g. points unevenly spaced for uniform knots); the curve is built anyway",
    )


class ProfileOut(BaseModel):
    """Stations equally spaced in arc length (fairspline.profile; for a space curve with
    fairspline.space_profile's torsion and Frenet frame)."""

    dimension: int = Field(2, description="2: a planar curve; 3: a space curve (then tau and binormals are given)")
    s: list[OptFloat]
    s_bar: list[OptFloat]
    t: list[OptFloat]
    points: list[list[OptFloat]]
    normals: list[list[OptFloat]] = Field(..., description="planar: the unit tangent turned counter-clockwise; space: the "
                                          "Frenet principal normal, toward the centre of curvature (null where kappa counts as zero)")
    binormals: list[list[OptFloat]] | None = Field(None, description="space: the Frenet binormal T x N (null where kappa counts as zero)")
    kappa: list[OptFloat] = Field(..., description="planar: signed curvature, counter-clockwise positive; space: |R' x R''| / |R'|^3")
    tau: list[OptFloat] | None = Field(None, description="space: the torsion det(R', R'', R''') / |R' x R''|^2 (null where kappa counts as zero)")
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
    analysis_error: str | None = Field(None, description="a space curve the library cannot analyze (yet): why, and analysis is null")


class LcgLine(BaseModel):
    """A log-aesthetic target's graph: log_ds_dlogrho = alpha log_rho + intercept between the ends."""

    alpha: OptFloat
    intercept: OptFloat
    log_rho_start: OptFloat
    log_rho_end: OptFloat


class LcgResponse(BaseModel):
    log_rho: list[OptFloat] = Field(..., description="log |rho| at the stations kept (natural log)")
    log_ds_dlogrho: list[OptFloat] = Field(..., description="log(rho |ds/drho|) = log(ds / d(log rho)) there")
    alpha: OptFloat = Field(None, description="slope of the least-squares line (null: fewer than two stations)")
    intercept: OptFloat = None
    target: LcgLine | None = Field(None, description="the log_aesthetic target's line, when one was given")


class TargetResponse(BaseModel):
    target: dict[str, Any] = Field(..., description="the fairspline.target document (pass it to /api/fair)")
    coefficients: list[float] | None = None
    space: str | None = None
    s_bar: list[OptFloat]
    radius: list[OptFloat] | None = Field(..., description="target radius at s_bar, capped at the curve's radius limit "
                                          "(null: a space target leaving the curvature free)")
    curvature: list[OptFloat] | None
    torsion: list[OptFloat] | None = Field(None, description="space curves: the target torsion at s_bar (null: none given)")
    rms_relative_error: OptFloat = Field(None, description="|rho - rho_hat| / |rho_hat| of the curve against the target, rms")
    max_relative_error: OptFloat = None
    rms_curvature_error: OptFloat = Field(None, description="|kappa - kappa_hat| / max(|kappa_hat|, 1 / radius_limit), rms")
    max_curvature_error: OptFloat = None
    rms_torsion_error: OptFloat = Field(None, description="|tau - tau_hat| / max(|tau_hat|, k) where tau is defined, rms "
                                        "(k: the curvature scale, as fs.fair's torsion residual)")
    max_torsion_error: OptFloat = None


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
    reason: str | None = None
    automatic: bool = False
    tolerance: OptFloat = None
    ends: str | None = None
    max_deviation: OptFloat
    perimeter_before: OptFloat = None
    perimeter_after: OptFloat = None
    extrema_before: int | None = None
    extrema_after: int | None = None
    inflections_before: int | None = None
    inflections_after: int | None = None
    warnings: list[str] = Field(default_factory=list, description="where the result is worse than the input "
                                "(added inflections or curvature extrema, a higher target error): FairingResult.warnings")
    target: dict[str, Any] | None = Field(None, description="the target met (automatic fairing: the result's own distribution)")
    error: dict[str, Any] = Field(..., description="the modified curve against the target, as /api/target reports it")
    original_error: dict[str, Any]
    cancelled: bool
    progress: list[dict[str, Any]] = Field(default_factory=list)


# ---------------------------------------------------------------------- errors
class ErrorResponse(BaseModel):
    """Every 4xx and 5xx answer: one line saying what must change (``<name> must <rule>; got <actual>``)."""

    detail: str
    errors: list[dict[str, str]] | None = Field(None, description="422 only: the fields at fault, at most 10")


#: The error answers every API route may give, for the OpenAPI document.
ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    status: {"model": ErrorResponse, "description": text}
    for status, text in (
        (400, "bad input: a value breaks a documented rule the schema cannot express (knots non-decreasing and "
              "n + degree + 1 of them, enough points for the degree or a closed curve, one gradient per point, "
              "a file name with a known extension), an unreadable file, or a Host not allowed"),
        (411, "a chunked body without Content-Length"),
        (413, "the body is larger than max_body_bytes"),
        (422, "the request does not match the schema, or a solve failed"),
        (429, "too many modifications (or, for /api/import, CAD file reads) running"),
        (501, "an optional dependency is not installed"),
    )
}

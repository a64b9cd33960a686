"""An independent structural check of STEP and IGES B-spline curves, next to OpenCASCADE's reader.

OCCT's readers are lenient by design: a truncated IGES file gives control points 0, a STEP
knot list out of order cuts the curve short, a string or an entity reference where a
coordinate belongs shifts the coordinates that follow, a point with five coordinates is cut
to three.  :func:`check_step` and :func:`check_iges` read the B-spline entities from the text
themselves (``B_SPLINE_CURVE_WITH_KNOTS`` and its ``CARTESIAN_POINT`` references; IGES
entity 126 and the section counts of the terminate line) and raise a one-line
:class:`~fairspline.errors.FormatError` naming the file when the data do not agree with
themselves.  They return what each entity declares (:class:`Declared`), which
:mod:`fairspline.io.occ` compares with the curve OCCT hands back.

Internal to :mod:`fairspline.io`; tests/fuzz/test_fuzz_cad_structure.py uses it as the oracle.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import FormatError

__all__ = ["Declared", "check_step", "check_iges"]


@dataclass(frozen=True)
class Declared:
    """One B-spline curve as the file declares it: degree, full knot vector, poles (n x 3)."""

    label: str
    degree: int
    knots: np.ndarray
    poles: np.ndarray
    weights: np.ndarray | None = None


def _short(text: str, limit: int = 40) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


# --------------------------------------------------------------------------- STEP

_RECORD = re.compile(r"\s*#(\d+)\s*=\s*(.*)\Z", re.S)


_SPECIAL = re.compile(r"['/;]")


class _Enum(str):
    """A STEP enumeration (``.T.``)."""


class _Ref(int):
    """A STEP entity reference (``#12``)."""


class _Typed(tuple):
    """A typed parameter ``NAME(...)``: (name, params)."""


def _records(text: str) -> dict[int, str]:
    """``#id`` -> body of every instance in the DATA section (strings and comments respected)."""
    start = text.find("DATA;")
    if start < 0:
        return {}
    out: dict[int, str] = {}
    i, n, begin = start + 5, len(text), start + 5
    buf: list[str] = []
    first = _SPECIAL.search(text, i)
    i = first.start() if first else n
    while i < n:
        c = text[i]
        if c == "'":
            j = i + 1
            while j < n:
                if text[j] == "'":
                    if j + 1 < n and text[j + 1] == "'":
                        j += 2
                        continue
                    break
                j += 1
            buf.append(text[begin : j + 1])
            i = begin = j + 1
            continue
        if c == "/" and text.startswith("/*", i):
            buf.append(text[begin:i])
            j = text.find("*/", i + 2)
            i = begin = n if j < 0 else j + 2
            continue
        if c == ";":
            buf.append(text[begin:i])
            record = "".join(buf).strip()
            buf = []
            i = begin = i + 1
            if record.startswith("ENDSEC"):
                break
            m = _RECORD.match(record)
            if m:
                out[int(m.group(1))] = m.group(2)
            continue
        nxt = _SPECIAL.search(text, i + 1)
        i = nxt.start() if nxt else n
    return out  # (an unterminated last instance is left out: OCCT has read the file already)


_TOKEN = re.compile(
    r"\s*(?:(?P<str>'(?:[^']|'')*')|(?P<ref>#\d+)|(?P<enum>\.[A-Za-z_0-9]+\.)"
    r"|(?P<num>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<kw>[A-Za-z_][A-Za-z_0-9]*)|(?P<p>[(),$*]))"
)


def _parse_params(body: str) -> Any:
    """The parameters of ``NAME(...)`` or of a complex instance ``( A(...) B(...) )``.

    Returns a dict name -> list of parameters.  Raises ValueError on a syntax error.
    """
    pos = 0

    def token() -> tuple[str, str]:
        nonlocal pos
        m = _TOKEN.match(body, pos)
        if not m or m.end() == pos:
            rest = body[pos:].strip()
            if not rest:
                return "end", ""
            raise ValueError(f"unexpected {_short(rest, 20)!r}")
        pos = m.end()
        kind = m.lastgroup or "p"
        return kind, m.group(kind)

    def peek() -> tuple[str, str]:
        nonlocal pos
        save = pos
        t = token()
        pos = save
        return t

    def value() -> Any:
        kind, text = token()
        if kind == "str":
            return text[1:-1].replace("''", "'")
        if kind == "ref":
            return _Ref(int(text[1:]))
        if kind == "enum":
            return _Enum(text)
        if kind == "num":
            return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)
        if kind == "kw":
            if peek() != ("p", "("):
                raise ValueError(f"{text} without parameters")
            token()
            return _Typed((text, items()))
        if text == "(":
            return items()
        if text in "$*":
            return None
        raise ValueError(f"unexpected {text!r}")

    def items() -> list[Any]:
        # after '(' : values separated by ',' up to ')'
        out: list[Any] = []
        if peek() == ("p", ")"):
            token()
            return out
        while True:
            out.append(value())
            kind, text = token()
            if text == ")":
                return out
            if text != ",":
                raise ValueError(f"expected ',' or ')'; got {text!r}")

    kind, text = token()
    entities: dict[str, list[Any]] = {}
    if kind == "kw":
        if token() != ("p", "("):
            raise ValueError("expected '('")
        entities[text.upper()] = items()
    elif text == "(":
        while peek() != ("p", ")"):
            kind, name = token()
            if kind != "kw" or token() != ("p", "("):
                raise ValueError("malformed complex instance")
            entities[name.upper()] = items()
        token()
    else:
        raise ValueError("expected an entity name")
    if token()[0] != "end":
        raise ValueError("text after the instance")
    return entities


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, (_Ref, bool)) and math.isfinite(v)


def _show(v: Any) -> str:
    if isinstance(v, _Ref):
        return f"#{int(v)}"
    if isinstance(v, str) and not isinstance(v, _Enum):
        return repr(_short(v, 20))
    if isinstance(v, list):
        return "a list"
    if isinstance(v, _Typed):
        return f"{v[0]}(...)"
    if v is None:
        return "$"
    return _short(str(v), 20)


def check_step(data: bytes, path: Any = None) -> list[Declared]:
    """Check every ``B_SPLINE_CURVE_WITH_KNOTS`` of a STEP file; return what each declares."""
    text = data.decode("latin-1")
    records = _records(text)
    found: list[Declared] = []
    points: dict[int, np.ndarray] = {}
    dims_of: dict[int, int] = {}

    def fail(message: str) -> FormatError:
        return FormatError(message, path=path)

    def point(ref: Any, owner: str) -> np.ndarray:
        if not isinstance(ref, _Ref):
            raise fail(f"{owner} control points must be references to CARTESIAN_POINT; got {_show(ref)}")
        if int(ref) in points:
            return points[int(ref)]
        body = records.get(int(ref))
        if body is None:
            raise fail(f"{owner} refers to #{int(ref)}, which the file does not define")
        try:
            params = _parse_params(body)
        except ValueError as exc:
            raise fail(f"#{int(ref)} must be a well-formed STEP instance; {exc}") from None
        if "CARTESIAN_POINT" not in params:
            raise fail(f"{owner} control point #{int(ref)} must be a CARTESIAN_POINT; got {_short(body.split('(')[0])}")
        args = params["CARTESIAN_POINT"]
        coords = args[1] if len(args) == 2 else None
        if not isinstance(coords, list):
            raise fail(f"CARTESIAN_POINT #{int(ref)} must have a name and a list of coordinates")
        for c in coords:
            if not _is_number(c):
                raise fail(f"CARTESIAN_POINT #{int(ref)} coordinates must be finite numbers; got {_show(c)}")
        if not 1 <= len(coords) <= 3:
            raise fail(f"CARTESIAN_POINT #{int(ref)} must have 1 to 3 coordinates; got {len(coords)}")
        p = np.zeros(3)
        p[: len(coords)] = coords
        points[int(ref)] = p
        dims_of[int(ref)] = len(coords)
        return p

    for ident, body in records.items():
        head = body.lstrip()[:16].upper()
        if head.startswith(("CARTESIAN_POINT", "DIRECTION")):
            # every point and direction, placements included: OCCT cuts five coordinates to three
            _check_coordinates(ident, body, fail)
        if "B_SPLINE_CURVE_WITH_KNOTS" not in body.upper():
            continue
        owner = f"B_SPLINE_CURVE_WITH_KNOTS #{ident}"
        try:
            params = _parse_params(body)
        except ValueError as exc:
            raise fail(f"{owner} must be a well-formed STEP instance; {exc}") from None
        if "B_SPLINE_CURVE_WITH_KNOTS" not in params:
            continue
        with_knots = params["B_SPLINE_CURVE_WITH_KNOTS"]
        if "B_SPLINE_CURVE" in params:  # complex instance (rational curves)
            name = ""
            curve = params["B_SPLINE_CURVE"]
            knot_args = with_knots
        else:
            if len(with_knots) != 9:
                raise fail(f"{owner} must have 9 parameters; got {len(with_knots)}")
            name = with_knots[0] if isinstance(with_knots[0], str) else ""
            curve, knot_args = with_knots[1:6], with_knots[6:]
        if len(curve) != 5 or len(knot_args) != 3:
            raise fail(f"{owner} must have degree, control points, form, closed, self-intersect, "
                       "multiplicities, knots and knot type")
        degree, cps, mults, knots = curve[0], curve[1], knot_args[0], knot_args[1]
        if not (isinstance(degree, int) and not isinstance(degree, _Ref) and degree >= 1):
            raise fail(f"{owner} degree must be a positive integer; got {_show(degree)}")
        if not isinstance(cps, list) or len(cps) < 2:
            raise fail(f"{owner} must have a list of at least 2 control points; got {_show(cps)}")
        poles = np.array([point(r, owner) for r in cps])
        dims = {dims_of[int(r)] for r in cps}
        if len(dims) > 1:
            raise fail(f"{owner} control points must all have the same number of coordinates; got {sorted(dims)}")
        if not isinstance(mults, list) or not isinstance(knots, list):
            raise fail(f"{owner} knot multiplicities and knots must be lists")
        for m in mults:
            if not (isinstance(m, int) and not isinstance(m, _Ref) and m >= 1):
                raise fail(f"{owner} knot multiplicities must be positive integers; got {_show(m)}")
        for k in knots:
            if not _is_number(k):
                raise fail(f"{owner} knots must be finite numbers; got {_show(k)}")
        if len(mults) != len(knots):
            raise fail(f"{owner} must have one multiplicity per knot; got {len(mults)} multiplicities "
                       f"and {len(knots)} knots")
        for i in range(1, len(knots)):
            if knots[i] < knots[i - 1]:
                raise fail(f"{owner} knots must be in increasing order; got {knots[i - 1]!r} before {knots[i]!r}")
        n = len(cps)
        if sum(mults) != n + degree + 1:
            raise fail(f"{owner} multiplicities must sum to control points + degree + 1 = {n + degree + 1}; "
                       f"got {sum(mults)}")
        weights = None
        rational = params.get("RATIONAL_B_SPLINE_CURVE")
        if rational and isinstance(rational[0], list):
            weights = np.array([float(w) if _is_number(w) else np.nan for w in rational[0]])
        full = np.repeat(np.asarray(knots, dtype=float), mults)
        found.append(Declared(f"#{ident} {name}".strip(), degree, full, poles, weights))
    return found


def _check_coordinates(ident: int, body: str, fail: Any) -> None:
    """A ``CARTESIAN_POINT`` or ``DIRECTION`` must have a name and 1 to 3 finite numbers."""
    try:
        params = _parse_params(body)
    except ValueError as exc:
        raise fail(f"#{ident} must be a well-formed STEP instance; {exc}") from None
    ((kind, args),) = params.items()
    coords = args[1] if len(args) == 2 else None
    if not isinstance(coords, list):
        raise fail(f"{kind} #{ident} must have a name and a list of coordinates")
    for c in coords:
        if not _is_number(c):
            raise fail(f"{kind} #{ident} coordinates must be finite numbers; got {_show(c)}")
    if not 1 <= len(coords) <= 3:
        raise fail(f"{kind} #{ident} must have 1 to 3 coordinates; got {len(coords)}")


# --------------------------------------------------------------------------- IGES

_SECTIONS = {"S": "start", "G": "global", "D": "directory entry", "P": "parameter data", "T": "terminate"}


def _iges_lines(data: bytes, path: Any) -> dict[str, list[str]]:
    text = data.decode("latin-1")
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    while lines and not lines[-1].strip():
        lines.pop()
    sections: dict[str, list[str]] = {k: [] for k in _SECTIONS}
    order = "SGDPT"
    last = 0
    for row, line in enumerate(lines, start=1):
        letter = line[72:73] if len(line) >= 73 else ""
        if letter not in _SECTIONS:
            raise FormatError(
                f"line {row} must be an 80-column IGES line with a section letter S, G, D, P or T in "
                f"column 73; got {_short(line, 30)!r}",
                path=path,
            )
        if order.index(letter) < last:
            raise FormatError(f"line {row} must not be a {_SECTIONS[letter]} line after the "
                              f"{_SECTIONS[order[last]]} section", path=path)
        last = order.index(letter)
        sections[letter].append(line)
    if not sections["T"]:
        have = ", ".join(f"{len(v)} {k}" for k, v in sections.items() if v) or "no lines"
        raise FormatError(f"is truncated: the terminate (T) line is missing (the file has {have} lines)", path=path)
    term = sections["T"][0]
    for i, letter in enumerate("SGDP"):
        field = term[8 * i : 8 * i + 8]
        if field[:1] != letter or not field[1:].strip().isdigit():
            raise FormatError(f"the terminate line must give the {_SECTIONS[letter]} ({letter}) line count in "
                              f"columns {8 * i + 1}-{8 * i + 8}; got {field!r}", path=path)
        declared, count = int(field[1:]), len(sections[letter])
        if declared != count:
            raise FormatError(f"is truncated or damaged: the terminate line declares {declared} "
                              f"{_SECTIONS[letter]} ({letter}) lines; the file has {count}", path=path)
    if len(sections["D"]) % 2:
        raise FormatError(f"directory entry (D) lines must come in pairs; got {len(sections['D'])}", path=path)
    return sections


def _delimiters(g: list[str]) -> tuple[str, str]:
    text = "".join(line[:72] for line in g)
    param, record = ",", ";"
    if text.startswith("1H") and len(text) > 2:
        param = text[2]
        rest = text[3:]
        if rest.startswith(param):
            rest = rest[1:]
        elif rest.startswith("1H") and len(rest) > 2:
            record = rest[2]
            return param, record
    return param, record


def _field(line: str, i: int) -> str:
    return line[8 * i : 8 * i + 8].strip()


def _iges_real(text: str) -> float:
    t = text.strip().upper().replace("D", "E")
    if not t:
        return 0.0  # a defaulted parameter
    return float(t)


def check_iges(data: bytes, path: Any = None) -> list[Declared]:
    """Check the sections of an IGES file and every entity 126; return what each declares."""
    sections = _iges_lines(data, path)
    param, record = _delimiters(sections["G"])
    plines = sections["P"]
    dlines = sections["D"]
    found: list[Declared] = []

    def fail(message: str) -> FormatError:
        return FormatError(message, path=path)

    for j in range(0, len(dlines), 2):
        d1, d2 = dlines[j], dlines[j + 1]
        if _field(d1, 0) != "126":
            continue
        de = 2 * (j // 2) + 1
        owner = f"entity 126 (directory entry {de})"
        try:
            pointer, count = int(_field(d1, 1)), int(_field(d2, 3))
        except ValueError:
            raise fail(f"{owner} must give its parameter data line and line count as integers; got "
                       f"{_field(d1, 1)!r} and {_field(d2, 3)!r}") from None
        if pointer < 1 or count < 1 or pointer + count - 1 > len(plines):
            raise fail(f"{owner} parameter data (lines {pointer} to {pointer + count - 1}) must lie within "
                       f"the {len(plines)} parameter data (P) lines")
        chunk = plines[pointer - 1 : pointer - 1 + count]
        for number, line in enumerate(chunk, start=pointer):
            back = line[64:72].strip()
            if not back.isdigit() or int(back) != de:
                raise fail(f"{owner} parameter line {number} must point back to directory entry {de}; got {back!r}")
        text = "".join(line[:64] for line in chunk)
        end = text.find(record)
        if end < 0:
            raise fail(f"{owner} parameter data must end with {record!r}; it is cut short")
        tokens = text[:end].split(param)
        try:
            k, m = int(tokens[1]), int(tokens[2])
        except (IndexError, ValueError):
            raise fail(f"{owner} must begin with 126, K and M as integers; got {_short(text[:end], 30)!r}") from None
        if k < 1 or m < 1:
            raise fail(f"{owner} K and M must be positive; got K = {k}, M = {m}")
        need = 7 + (k + m + 2) + (k + 1) + 3 * (k + 1) + 2
        if len(tokens) < need:
            raise fail(f"{owner} must have {need} parameters for K = {k}, M = {m}; got {len(tokens)}")
        try:
            values = [_iges_real(t) for t in tokens[7:need]]
        except ValueError:
            bad = next(t for t in tokens[7:need] if not _is_real(t))
            raise fail(f"{owner} parameters must be numbers; got {_short(bad.strip(), 20)!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise fail(f"{owner} parameters must be finite numbers")
        nk = k + m + 2
        knots = np.array(values[:nk])
        weights = np.array(values[nk : nk + k + 1])
        poles = np.array(values[nk + k + 1 : nk + 4 * (k + 1)]).reshape(k + 1, 3)
        if np.any(np.diff(knots) < 0):
            i = int(np.argmax(np.diff(knots) < 0))
            raise fail(f"{owner} knots must be non-decreasing; got {float(knots[i])!r} before {float(knots[i + 1])!r}")
        found.append(Declared(f"D{de}", m, knots, poles, weights))
    return found


def _is_real(text: str) -> bool:
    try:
        _iges_real(text)
    except ValueError:
        return False
    return True

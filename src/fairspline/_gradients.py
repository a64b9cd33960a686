"""The gradient rules of curve generation (paper Eq. 15): what each accepted form of a gradient
means, the default direction estimate and the magnitude rules.

Internal to :mod:`fairspline.generation`, where :class:`Gradient` is public and whose docstring
lists the cases (1-5) and the magnitude rules implemented here.  A gradient specification is
read in two steps:

1. its *form* gives (index, entry) pairs: an (m, d) array of numbers (the vectorized path,
   :func:`_array_gradients`), ``"auto"`` (the paper's 0, 1, m-2, m-1, Fig. 4), a mapping
   ``{i: entry}``, a sequence of :class:`Gradient` records and bare indices, or a sequence of
   one entry per point (:func:`_entries`);
2. each entry becomes one :class:`_Rule` (:func:`_rule`): an exact vector (cases 1, 2 and 4
   without a magnitude rule), or a direction, given or estimated, whose length is given or
   comes from the magnitude rule (cases 3, 4 with a rule, and 5).

:func:`resolve` then estimates the missing directions and lengths, all at once.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple, Sequence

import numpy as np

from . import _validate
from ._natural import natural_solve
from .errors import InvalidInputError

__all__ = [
    "DEFAULT_MAGNITUDE",
    "MAGNITUDE_RULES",
    "Gradient",
    "bessel",
    "check_magnitude",
    "magnitudes",
    "resolve",
]

#: Magnitude rules for direction-only gradients (see fairspline.generation's docstring).
MAGNITUDE_RULES = ("paper", "bessel", "natural")
#: Measured default for direction-only gradients (docs/generation.md).
DEFAULT_MAGNITUDE = "natural"


@dataclass(frozen=True, slots=True, eq=False)
class Gradient:
    """A gradient dR/dt at given point ``index`` (Eq. 15).

    Parameters
    ----------
    index : int
        Index of the given point (negative indices count from the end).
    vector : array_like, shape (d,), optional
        The exact derivative dR/dt.
    direction : array_like, shape (d,), optional
        A direction only; its length comes from ``magnitude`` or the magnitude rule.
    magnitude : float, optional
        Length for ``direction`` (or for the estimated direction when neither is given).

    Give at most one of ``vector`` and ``direction``; with neither, the direction is estimated
    (see :func:`estimate_gradients`).

    Examples
    --------
    >>> Gradient(0, [1.0, 0.0]).vector.tolist()
    [1.0, 0.0]
    >>> Gradient(3, direction=[0.0, 2.0], magnitude=0.5).direction.tolist()
    [0.0, 1.0]
    """

    index: int
    vector: np.ndarray | None = None
    direction: np.ndarray | None = None
    magnitude: float | None = None

    def __post_init__(self) -> None:
        index = _validate.as_int(self.index, "gradient index")
        if self.vector is not None and self.direction is not None:
            raise InvalidInputError(f"gradient {index} must give a vector or a direction, not both; got both")
        if self.vector is not None and self.magnitude is not None:
            raise InvalidInputError(f"gradient {index} must not give a magnitude with an exact vector; got {self.magnitude!r}")
        vec = None if self.vector is None else _vector(self.vector, f"gradient {index}")
        direc = None
        if self.direction is not None:
            direc = _vector(self.direction, f"gradient {index} direction")
            direc = direc / np.linalg.norm(direc)
        mag = None if self.magnitude is None else _validate.as_positive_float(self.magnitude, f"gradient {index} magnitude")
        for a in (vec, direc):
            if a is not None:
                a.setflags(write=False)
        object.__setattr__(self, "index", index)
        object.__setattr__(self, "vector", vec)
        object.__setattr__(self, "direction", direc)
        object.__setattr__(self, "magnitude", mag)


def _vector(value: Any, name: str, dim: int | None = None) -> np.ndarray:
    v = _validate.as_vector(value, name, dim=dim)
    if v.shape[0] not in (2, 3):
        raise InvalidInputError(f"{name} must be a vector of length 2 or 3; got shape {v.shape}")
    if not np.any(v):
        raise InvalidInputError(f"{name} must have non-zero length; got {v.tolist()}")
    return v


# ---------------------------------------------------------------------------- direction and magnitude rules
def bessel(P: np.ndarray, t: np.ndarray, closed: bool) -> np.ndarray:
    """Derivative at t_i of the parabola through the neighbouring points (Bessel's estimate)."""
    m = P.shape[0]
    if closed:
        Q = np.vstack([P[-1:], P, P[:1]])
        T = np.concatenate([[t[0] - (t[m] - t[m - 1])], t[: m + 1]])
        h0 = (T[1:-1] - T[:-2])[:, None]
        h1 = (T[2:] - T[1:-1])[:, None]
        s0 = (Q[1:-1] - Q[:-2]) / h0
        s1 = (Q[2:] - Q[1:-1]) / h1
        return (h1 * s0 + h0 * s1) / (h0 + h1)
    if m == 2:
        s = (P[1] - P[0]) / (t[1] - t[0])
        return np.vstack([s, s])
    h = np.diff(t)[:, None]
    s = np.diff(P, axis=0) / h
    d = np.empty_like(P)
    d[1:-1] = (h[1:] * s[:-1] + h[:-1] * s[1:]) / (h[:-1] + h[1:])
    d[0] = ((2 * h[0] + h[1]) * s[0] - h[0] * s[1]) / (h[0] + h[1])
    d[-1] = ((2 * h[-1] + h[-2]) * s[-1] - h[-1] * s[-2]) / (h[-1] + h[-2])
    return d


def _paper_magnitude(P: np.ndarray, t: np.ndarray, closed: bool) -> np.ndarray:
    m = P.shape[0]
    if closed:
        nxt, prv = np.roll(P, -1, axis=0), np.roll(P, 1, axis=0)
        tt = t[: m + 1]
        dt = np.diff(tt)
        mean_dt = 0.5 * (dt + np.roll(dt, 1))
        return np.linalg.norm(nxt - prv, axis=1) / 3.0 / mean_dt
    mag = np.empty(m)
    if m > 2:
        mag[1:-1] = np.linalg.norm(P[2:] - P[:-2], axis=1) / 3.0 / (0.5 * (t[2:] - t[:-2]))
    mag[0] = np.linalg.norm(P[1] - P[0]) / 3.0 / (t[1] - t[0])
    mag[-1] = np.linalg.norm(P[-1] - P[-2]) / 3.0 / (t[-1] - t[-2])
    return mag


def check_magnitude(magnitude: Any) -> str | float | None:
    """None, one of MAGNITUDE_RULES, or a positive number."""
    if magnitude is None:
        return None
    if isinstance(magnitude, str):
        return _validate.as_choice(magnitude, "magnitude", MAGNITUDE_RULES)
    return _validate.as_positive_float(magnitude, "magnitude")


def magnitudes(
    P: np.ndarray, t: np.ndarray, closed: bool, parametrization: str, rule: Any, idx: np.ndarray,
    bessel_norm: np.ndarray | None = None,
) -> np.ndarray:
    """Lengths by ``rule`` (a name of MAGNITUDE_RULES or a number) of the gradients at ``idx``."""
    if not isinstance(rule, str):
        return np.full(idx.shape, _validate.as_positive_float(rule, "magnitude"))
    rule = _validate.as_choice(rule, "magnitude", MAGNITUDE_RULES)
    if rule == "paper":
        return _paper_magnitude(P, t, closed)[idx]
    if rule == "bessel":
        if bessel_norm is None:
            bessel_norm = np.linalg.norm(bessel(P, t, closed), axis=1)
        return bessel_norm[idx]
    curve = natural_solve(P, t, parametrization, closed)[0]
    return np.linalg.norm(curve._evaluate(t[idx], 1), axis=1)


# ---------------------------------------------------------------------------- one specification
def _array_gradients(
    spec: Any, P: np.ndarray, t: np.ndarray, closed: bool, parametrization: str, magnitude: Any
) -> tuple[np.ndarray, np.ndarray] | None:
    """Vectorized path for one numeric gradient per point (an (m, d) array or nested lists)."""
    if isinstance(spec, (str, Mapping)) or spec is None:
        return None
    try:
        arr = np.array(spec, dtype=float)
    except (TypeError, ValueError):
        return None
    m, dim = P.shape
    if arr.ndim != 2:
        return None  # indices, Gradient records, or something the general path reports
    if arr.shape[0] != m:
        raise InvalidInputError(f"gradients must have one entry per point ({m}) as a sequence; got {arr.shape[0]}")
    if arr.shape[1] != dim:
        raise InvalidInputError(f"gradient 0 must have dimension {dim} like the points; got {arr.shape[1]}")
    finite = np.all(np.isfinite(arr), axis=1)
    if not np.all(finite):
        i = int(np.argmin(finite))
        raise InvalidInputError(f"gradient {i} must be finite; got {arr[i].tolist()}")
    norm = np.sqrt(np.einsum("ij,ij->i", arr, arr))
    if np.any(norm == 0):
        i = int(np.argmax(norm == 0))
        raise InvalidInputError(f"gradient {i} must have non-zero length; got {arr[i].tolist()}")
    idx = np.arange(m, dtype=np.int64)
    if magnitude is None:
        return idx, arr
    return idx, arr / norm[:, None] * magnitudes(P, t, closed, parametrization, magnitude, idx)[:, None]


def resolve(
    spec: Any, P: np.ndarray, t: np.ndarray, closed: bool, parametrization: str, magnitude: Any, *, every: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(indices, vectors) from the accepted gradient forms (fairspline.generation, cases 1-5);
    ``every``: a gradient must be given at every point (:func:`fairspline.generation.fit`)."""
    fast = _array_gradients(spec, P, t, closed, parametrization, magnitude)
    if fast is not None:
        return fast
    m, dim = P.shape
    idx, rules = _rules(_entries(spec, m), m, dim, magnitude)
    if every:
        missing = sorted(set(range(m)) - set(idx.tolist()))
        if missing:
            raise InvalidInputError(f"gradients must be given at every point for fit; got none at {missing[:5]}")
    if idx.size == 0:
        return idx, np.empty((0, dim))
    return idx, _vectors(idx, rules, P, t, closed, parametrization, magnitude)


# ---------------------------------------------------------------------------- reading the forms
def _entries(spec: Any, m: int) -> list[tuple[Any, Any]]:
    """(index, entry) pairs of a gradient specification, by its form."""
    if isinstance(spec, str):
        if spec != "auto":
            raise InvalidInputError(f"gradients must be 'auto', a mapping, a sequence or an array; got {spec!r}")
        return [(i, None) for i in sorted({0, 1, m - 2, m - 1} if m >= 2 else {0})]
    if isinstance(spec, Mapping):
        return _mapping_entries(spec)
    return _sequence_entries(_as_sequence(spec), m)


def _sequence_entries(seq: Sequence[Any], m: int) -> list[tuple[Any, Any]]:
    """:class:`Gradient` records and bare indices (estimated there) in any mix, or else one entry
    per point."""
    if seq and all(isinstance(g, Gradient) or _is_index(g) for g in seq):
        return [(g.index, g) if isinstance(g, Gradient) else (int(g), None) for g in seq]
    if len(seq) != m:
        raise InvalidInputError(f"gradients must have one entry per point ({m}) as a sequence; got {len(seq)}")
    return list(enumerate(seq))


def _mapping_entries(spec: Mapping) -> list[tuple[Any, Any]]:
    """``{i: entry}``; a :class:`Gradient` entry must carry its key as its index."""
    entries = []
    for key, val in spec.items():
        if isinstance(val, Gradient) and _validate.as_int(key, "gradient index") != val.index:
            raise InvalidInputError(f"gradient index must match its key; got key {key!r} for Gradient({val.index})")
        entries.append((key, val))
    return entries


def _as_sequence(spec: Any) -> Sequence[Any]:
    """The entries of an array (one row each; a numeric array must be (m, d)) or an iterable."""
    if isinstance(spec, np.ndarray) and spec.dtype != object:
        arr = np.asarray(spec, dtype=float)
        if arr.ndim != 2:
            raise InvalidInputError(f"gradients must have shape (m, d) as an array; got {arr.shape}")
        return list(arr)
    try:
        return list(spec)
    except TypeError:
        raise InvalidInputError(f"gradients must be a mapping, a sequence or an array; got {type(spec).__name__}") from None


def _is_index(g: Any) -> bool:
    return isinstance(g, (int, np.integer)) and not isinstance(g, bool)


# ---------------------------------------------------------------------------- one rule per entry
class _Rule(NamedTuple):
    """What one entry says: an exact ``vector``, or a ``direction`` (a unit vector, or None to
    estimate it) whose length is ``magnitude`` (or None: by the magnitude rule)."""

    vector: np.ndarray | None
    direction: np.ndarray | None
    magnitude: float | None

    @property
    def estimates_direction(self) -> bool:
        return self.vector is None and self.direction is None

    @property
    def takes_rule_magnitude(self) -> bool:
        return self.vector is None and self.magnitude is None

    def scaled(self, estimated: np.ndarray | None, rule_length: float | None) -> np.ndarray:
        """The direction (given, else ``estimated``) times the length (given, else ``rule_length``)."""
        u = estimated if self.direction is None else self.direction
        length = self.magnitude if self.magnitude is not None else rule_length
        assert u is not None and length is not None  # _vectors gives both where the rule needs them
        return u * length


def _rules(entries: list[tuple[Any, Any]], m: int, dim: int, magnitude: Any) -> tuple[np.ndarray, list[_Rule]]:
    """The checked indices of ``entries`` (in 0 ... m-1, none repeated) and their rules, entry by entry."""
    idx_list: list[int] = []
    seen: set[int] = set()
    rules: list[_Rule] = []
    for key, val in entries:
        i = _index(key, m, seen)
        idx_list.append(i)
        rules.append(_rule(i, val, dim, magnitude))
    return np.asarray(idx_list, dtype=np.int64), rules


def _index(key: Any, m: int, seen: set[int]) -> int:
    """``key`` as a point index in 0 ... m-1 (negative ones count from the end), not in ``seen``
    (to which it is added)."""
    i = _validate.as_int(key, "gradient index")
    if not -m <= i < m:
        raise InvalidInputError(f"gradient index must be in 0 ... {m - 1} (or -{m} ... -1); got {i}")
    i %= m
    if i in seen:
        raise InvalidInputError(f"gradient index must not repeat; got {i} twice")
    seen.add(i)
    return i


def _rule(i: int, val: Any, dim: int, magnitude: Any) -> _Rule:
    """The rule of entry ``val`` at point ``i``: a :class:`Gradient` (cases 1-3), None (case 5)
    or a plain vector (case 4: exact, or a direction when ``magnitude`` names a rule)."""
    if isinstance(val, Gradient):
        for a in (val.vector, val.direction):
            if a is not None and a.shape[0] != dim:
                raise InvalidInputError(f"gradient {i} must have dimension {dim} like the points; got {a.shape[0]}")
        if val.vector is not None:
            return _Rule(val.vector, None, None)
        return _Rule(None, val.direction, val.magnitude)
    if val is None:
        return _Rule(None, None, None)
    v = _vector(val, f"gradient {i}")
    if v.shape[0] != dim:
        raise InvalidInputError(f"gradient {i} must have dimension {dim} like the points; got {v.shape[0]}")
    if magnitude is None:
        return _Rule(v, None, None)
    return _Rule(None, v / np.linalg.norm(v), None)


# ---------------------------------------------------------------------------- the vectors
def _vectors(
    idx: np.ndarray, rules: list[_Rule], P: np.ndarray, t: np.ndarray, closed: bool, parametrization: str,
    magnitude: Any,
) -> np.ndarray:
    """The gradient vectors of ``rules`` at ``idx``: missing directions estimated (Bessel),
    missing lengths by the magnitude rule (``magnitude``, else DEFAULT_MAGNITUDE), all at once."""
    vectors = np.empty((idx.size, P.shape[1]))
    est_of = _estimated_directions(P, t, closed, idx, [r for r, k in enumerate(rules) if k.estimates_direction])
    rule = DEFAULT_MAGNITUDE if magnitude is None else magnitude
    need_mag = [r for r, k in enumerate(rules) if k.takes_rule_magnitude]
    mags = magnitudes(P, t, closed, parametrization, rule, idx[need_mag]) if need_mag else np.empty(0)
    mag_of = dict(zip(need_mag, mags))
    for r, k in enumerate(rules):
        vectors[r] = k.vector if k.vector is not None else k.scaled(est_of.get(r), mag_of.get(r))
    return vectors


def _estimated_directions(
    P: np.ndarray, t: np.ndarray, closed: bool, idx: np.ndarray, need: list[int]
) -> dict[int, np.ndarray]:
    """Unit Bessel directions at ``idx[need]``, by position in ``idx``."""
    if not need:
        return {}
    est = bessel(P, t, closed)[idx[need]]
    nrm = np.linalg.norm(est, axis=1)
    if np.any(nrm == 0):
        i = int(idx[need][int(np.argmax(nrm == 0))])
        raise InvalidInputError(f"points must allow a tangent estimate at point {i}; got a zero Bessel derivative")
    return dict(zip(need, est / nrm[:, None]))

"""Work items of a batch: the smooth runs of each outline, and how they join.

A polyline with corners is split by :func:`fairspline.runs.split_at_corners` into runs that
share their corner points.  Which vertices are corners depends on where the polyline comes from
(:func:`corners_of`): the samples of an exact outline (a font's or an SVG path's segments) turn
by more than :data:`SAMPLED_ANGLE` degrees only at the outline's own corners, so that test finds
them; the points of a point file (or GeoJSON, DXF polylines) sample a curve whose corners are
not known, and a sparse or noisy file turns by tens of degrees between almost any two chords,
so there a corner is a turn that stands out of its neighbours' or a repeated point
(:func:`fairspline.runs.data_corner_indices`).  An explicit ``angle`` applies the turning-angle
test to every polyline.  Each run is interpolated and faired on its own, with ends that keep
its joins: ``"G1"`` at a corner (the end point and the end tangent stay, so the turning angle
between the two runs at the corner is the one they had before fairing) and the batch's own
``ends`` where the run is a whole open polyline.  A polyline without corners is one run (a
closed one is fitted as a closed curve, whose seam fairing keeps).  A curve is split at its
breaks by :func:`fairspline.runs.split_curve` (knots of multiplicity degree - 1 or more); each
of its runs is faired with :meth:`~fairspline.runs.CurveRun.fairing_ends`, which keep its joins
as they were (G2, G1, a corner's angle), and a curve without breaks is one item, faired whole.
The runs of an outline are reassembled afterwards (:func:`fairspline.batch.report.write_outlines`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..runs import CURVE_ANGLE, corner_indices, data_corner_indices, split_at_corners, split_curve
from .sources import Entity

__all__ = ["Item", "items_from_entities", "input_hash", "JOIN_ENDS", "SAMPLED_ANGLE", "corners_of", "split_summary"]

#: The ends a run is faired with where it meets the next run at a corner.
JOIN_ENDS = "G1"
#: Corner angle of the polylines that sample an exact outline (fonts, SVG paths), degrees: their
#: curved segments are sampled at most 5 degrees per edge (:mod:`.sources`).
SAMPLED_ANGLE = 10.0


@dataclass
class Item:
    """One curve of the batch: a run of an outline, or a curve taken as it is."""

    key: str
    source: str
    outline: str
    run: int
    runs: int
    points: np.ndarray | None
    curve: dict | None
    closed: bool
    ends: str | None  # None: the batch's own ends
    #: The source entity (a glyph's contour, one curve of a CAD file) the run belongs to.
    entity: str = ""
    #: How the entity was split: "data", "sampled", "angle" (an explicit angle) or "breaks" (a curve).
    rule: str = ""
    #: The corners (polylines) or breaks (curves) the entity was split at.
    cuts: int = 0
    #: The points sample an exact outline (a font's or an SVG path's segments), not data.
    sampled: bool = False

    def to_task(self) -> dict:
        """A plain, picklable description sent to the workers."""
        return {
            "key": self.key, "source": self.source, "outline": self.outline, "run": self.run, "runs": self.runs,
            "points": None if self.points is None else self.points.tolist(), "curve": self.curve,
            "closed": self.closed, "ends": self.ends, "sampled": self.sampled,
        }  # fmt: skip


def _dedupe_closed(p: np.ndarray) -> np.ndarray:
    """Drop consecutive repeats (interpolation needs distinct neighbours), keep order."""
    if len(p) < 2:
        return p
    size = float(np.linalg.norm(np.ptp(p, axis=0))) or 1.0
    keep = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * size]
    return p[keep]


def corners_of(entity: Entity, points: np.ndarray, angle: float | None) -> tuple[np.ndarray, str]:
    """The corner indices of a polyline entity's ``points``, and the rule that found them
    (module docstring): ``"angle"`` with an explicit ``angle``, ``"sampled"`` for the samples of
    an exact outline, ``"data"`` otherwise."""
    if angle is not None:
        return corner_indices(points, angle, closed=entity.closed), "angle"
    if entity.sampled:
        return corner_indices(points, SAMPLED_ANGLE, closed=entity.closed), "sampled"
    return data_corner_indices(points, closed=entity.closed), "data"


def items_from_entities(entities: list[Entity], *, angle: float | None = None, curve_angle: float = CURVE_ANGLE,
                        ends: str = "G0") -> list[Item]:
    """Split every polyline entity at its corners (:func:`corners_of`; ``angle``: the
    turning-angle test at that angle for every polyline) and every curve at its breaks into
    runs (module docstring).  ``ends``: the batch's ends, which a run's free ends get.

    Every run is keyed ``ENTITY/rK`` (K from 0), a whole outline too: ``ENTITY/r0``.
    """
    from ..io import json_

    items: list[Item] = []
    for e in entities:
        if e.curve is not None:
            cruns = split_curve(e.curve, curve_angle)
            if len(cruns) == 1:
                items.append(Item(f"{e.name}/r0", e.source, e.outline, 0, 1, None, json_.curve_to_dict(e.curve), False, None,
                                  e.name, "breaks", 0))  # fmt: skip
                continue
            for r, cr in enumerate(cruns):
                items.append(Item(f"{e.name}/r{r}", e.source, e.outline, r, len(cruns), None, json_.curve_to_dict(cr.curve),
                                  False, cr.fairing_ends(free=ends), e.name, "breaks", len(cruns) - 1))  # fmt: skip
            continue
        # (the points as read: a point given twice marks a corner; split_at_corners drops the repeat)
        pts = np.asarray(e.points, dtype=float)
        if len(_dedupe_closed(pts)) < 2:
            continue
        corners, rule = corners_of(e, pts, angle)
        runs = split_at_corners(pts, closed=e.closed, corners=corners)
        if not runs:
            continue
        # no corner: one run (a closed one comes back with its first point repeated)
        whole = len(runs) == 1 and len(corners) == 0
        for r, run in enumerate(runs):
            if whole:
                pts_r, closed_r, run_ends = (run[:-1], True, None) if e.closed else (run, False, None)
            else:
                # a run with a corner at either end: G1 at both (a free end of an open
                # polyline keeps its tangent too, the simpler rule)
                pts_r, closed_r, run_ends = run, False, JOIN_ENDS
            items.append(Item(f"{e.name}/r{r}", e.source, e.outline, r, len(runs), pts_r, None, closed_r, run_ends, e.name,
                              rule, len(corners), bool(e.sampled)))  # fmt: skip
    return items


#: How a source was split, in the batch summary: (split at N ..., not split: ...).
_RULES = {
    "data": ("corner{s} in the data (turns of {floor:g} degrees or more standing out of their neighbours', "
             "repeated points)", "no corner in the data"),
    "sampled": ("corner{s} of the outline (turns above {sampled:g} degrees)", "no corner"),
    "angle": ("turn{s} above {angle:g} degrees (--angle)", "no turn above {angle:g} degrees (--angle)"),
    "breaks": ("break{s} of the curve", "no break"),
}


def split_summary(items: list[Item], angle: float | None = None) -> list[dict]:
    """How each source was split: one dict per source, in order, with ``source``, ``entities``,
    ``runs``, ``cuts`` (corners or breaks), ``segments`` (2-point runs: straight lines between
    two corners), ``closed``, ``rule`` (the rules used), ``text`` and ``warning`` (None, or why
    the split looks wrong: most runs are straight segments, which a corner test firing between
    the chords of sampled points gives)."""
    from ..runs import CORNER_FLOOR

    by: dict[str, list[Item]] = {}
    for it in items:
        by.setdefault(it.source, []).append(it)
    out = []
    for source, its in by.items():
        entities: dict[str, Item] = {}
        for it in its:
            entities.setdefault(it.entity, it)
        cuts = sum(it.cuts for it in entities.values())
        rules = list(dict.fromkeys(it.rule for it in its))
        segments = sum(it.points is not None and len(it.points) == 2 for it in its)
        closed = sum(it.closed for it in its)
        n = len(its)
        what = f"{n} run{'s' if n != 1 else ''}"
        if len(entities) > 1:
            what += f" of {len(entities)} {'curves' if rules == ['breaks'] else 'outlines'}"
        if closed:
            what += f" ({closed} closed)"
        fmt = {"floor": CORNER_FLOOR, "sampled": SAMPLED_ANGLE, "angle": angle or 0.0, "s": "s" if cuts != 1 else ""}
        if cuts:
            text = f"{what}, split at {cuts} " + " or ".join(_RULES[r][0].format(**fmt) for r in rules)
        else:
            text = f"{what}, not split: " + "; ".join(_RULES[r][1].format(**fmt) for r in rules)
        warning = None
        if n >= 3 and segments > n / 2:
            hint = ("; --angle makes every turn above it a corner: leave it out to find the corners from the data"
                    if "angle" in rules else "")
            warning = (f"{segments} of {n} runs are straight segments between two corners: a polyline of points "
                       f"sampling a smooth curve has no corner between every two chords{hint}")
        out.append({"source": source, "entities": len(entities), "runs": n, "cuts": cuts, "segments": segments,
                    "closed": closed, "rule": ",".join(rules), "text": text, "warning": warning})
    return out


def input_hash(task: dict, options: dict) -> str:
    """SHA-256 of a task's input (points or curve, closed, ends, the outline's size when the
    tolerance is relative to it) and the batch options."""
    h = hashlib.sha256()
    if task["points"] is not None:
        h.update(np.asarray(task["points"], dtype=np.float64).tobytes())
    else:
        h.update(json.dumps(task["curve"], sort_keys=True).encode())
    # the outline's size sets the default tolerance: it counts only when no tolerance is given
    size = task.get("size") if options.get("tolerance") is None else None
    h.update(json.dumps({"closed": task["closed"], "ends": task["ends"], "size": size, "options": options},
                        sort_keys=True, default=str).encode())  # fmt: skip
    return h.hexdigest()


def open_run_ends(task: dict, default: Any) -> Any:
    """The ends to fair a task's curve with: the join's ends, or the batch's default."""
    return task["ends"] if task["ends"] is not None else default

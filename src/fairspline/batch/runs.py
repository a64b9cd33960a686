"""Work items of a batch: the smooth runs of each outline, and how they join.

A polyline with corners is split by :func:`fairspline.runs.split_at_corners` into runs that
share their corner points.  Each run is interpolated and faired on its own, with ends that keep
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

from ..runs import CURVE_ANGLE, corner_indices, split_at_corners, split_curve
from .sources import Entity

__all__ = ["Item", "items_from_entities", "input_hash", "JOIN_ENDS"]

#: The ends a run is faired with where it meets the next run at a corner.
JOIN_ENDS = "G1"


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

    def to_task(self) -> dict:
        """A plain, picklable description sent to the workers."""
        return {
            "key": self.key, "source": self.source, "outline": self.outline, "run": self.run, "runs": self.runs,
            "points": None if self.points is None else self.points.tolist(), "curve": self.curve,
            "closed": self.closed, "ends": self.ends,
        }  # fmt: skip


def _dedupe_closed(p: np.ndarray) -> np.ndarray:
    """Drop consecutive repeats (interpolation needs distinct neighbours), keep order."""
    if len(p) < 2:
        return p
    size = float(np.linalg.norm(np.ptp(p, axis=0))) or 1.0
    keep = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * size]
    return p[keep]


def items_from_entities(entities: list[Entity], *, angle: float = 10.0, curve_angle: float = CURVE_ANGLE,
                        ends: str = "G0") -> list[Item]:
    """Split every polyline entity at its corners and every curve at its breaks into runs
    (module docstring).  ``ends``: the batch's ends, which a run's free ends get."""
    from ..io import json_

    items: list[Item] = []
    for e in entities:
        if e.curve is not None:
            cruns = split_curve(e.curve, curve_angle)
            if len(cruns) == 1:
                items.append(Item(e.name, e.source, e.outline, 0, 1, None, json_.curve_to_dict(e.curve), False, None, e.name))
                continue
            for r, cr in enumerate(cruns):
                items.append(Item(f"{e.name}/r{r}", e.source, e.outline, r, len(cruns), None, json_.curve_to_dict(cr.curve),
                                  False, cr.fairing_ends(free=ends), e.name))  # fmt: skip
            continue
        pts = _dedupe_closed(np.asarray(e.points, dtype=float))
        runs = split_at_corners(pts, angle=angle, closed=e.closed)
        if not runs:
            continue
        # no corner: one run (a closed one comes back with its first point repeated)
        whole = len(runs) == 1 and len(corner_indices(pts, angle, closed=e.closed)) == 0
        for r, run in enumerate(runs):
            if whole:
                pts_r, closed_r, run_ends = (run[:-1], True, None) if e.closed else (run, False, None)
            else:
                # a run with a corner at either end: G1 at both (a free end of an open
                # polyline keeps its tangent too, the simpler rule)
                pts_r, closed_r, run_ends = run, False, JOIN_ENDS
            key = e.name if len(runs) == 1 else f"{e.name}/r{r}"
            items.append(Item(key, e.source, e.outline, r, len(runs), pts_r, None, closed_r, run_ends, e.name))
    return items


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

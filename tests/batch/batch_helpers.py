"""Batch test helpers: small cheap sources and options (a unique module name: tests/conftest.py is ``conftest``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def house_outlines(n: int, seed: int = 0) -> dict:
    """A GeoJSON FeatureCollection of ``n`` closed outlines, 4 runs each between their 4 corners
    (three straight sides sampled by a point or two between the corners, and a bowed one of 5
    noisy points), so 4n curves, n of them faired and 3n straight."""
    rng = np.random.default_rng(seed)
    features = []
    for i in range(n):
        w, h = 1.0 + 0.5 * rng.random(), 0.6 + 0.4 * rng.random()
        s = np.linspace(0, 1, 5)[1:-1]
        top = np.c_[(1 - s) * w, h + 0.04 * np.sin(np.pi * s) + rng.normal(0, 2e-3, 3)]
        bottom = [[0, 0], [w / 3, 0], [2 * w / 3, 0]]
        ring = np.r_[bottom, [[w, 0]], [[w, h / 2]], [[w, h]], top, [[0, h]], [[0, h / 2]], [[0, 0]]] + [3 * i, 0]
        features.append({"type": "Feature", "properties": {"name": f"house{i:04d}"},
                         "geometry": {"type": "Polygon", "coordinates": [ring.tolist()]}})  # fmt: skip
    return {"type": "FeatureCollection", "features": features}


def write_houses(path: Path, n: int, seed: int = 0) -> Path:
    path.write_text(json.dumps(house_outlines(n, seed)))
    return path


#: Cheap options: one iteration toward a smoothed target on few stations, within a tolerance.
def cheap_options(**kw):
    from fairspline.batch import Options

    base = dict(tolerance=0.02, target={"kind": "smoothed", "window": 3, "samples": 21}, samples=21, max_iterations=1)
    base.update(kw)
    return Options(**base)


def joined_curve(seed: int = 3):
    """A noisy quintic on 8 spans, C0 in t at its knots 2, 4, 6 (multiplicity 5), built with a G1
    join at 2 (the right leg lengthened), a G2 join at 4 (knot insertion only) and a 35 degree
    corner at 6 (the right leg turned); the same construction as tests/test_runs.py."""
    import fairspline as fs

    rng = np.random.default_rng(seed)
    k = fs.uniform_clamped_knots(8, 5)
    n = len(k) - 6
    x = np.linspace(0, 16, n)
    c = fs.BSpline(k, np.c_[x, 3 * np.sin(x / 2.5) + rng.normal(0, 0.15, n)], 5)
    for u in (2.0, 4.0, 6.0):
        c = c.insert_knot(u, 4)
    t, p = np.asarray(c.knots), np.array(c.control_points)
    j = int(np.searchsorted(t, 2.0)) - 1
    p[j + 1] = p[j] + 1.6 * (p[j + 1] - p[j])
    j = int(np.searchsorted(t, 6.0)) - 1
    a = np.radians(35.0)
    p[j + 1] = p[j] + np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ (p[j + 1] - p[j])
    return fs.BSpline(t, p, 5)


def one_sided(curve, u: float, h: float = 1e-9):
    """Unit tangents and signed curvatures of ``curve`` at u - h and u + h (h relative to the domain)."""
    import fairspline as fs

    a, b = curve.domain
    t = np.array([u - h * (b - a), u + h * (b - a)])
    d1 = curve.evaluate(t, 1)
    tan = d1 / np.linalg.norm(d1, axis=1)[:, None]
    return float(np.degrees(np.arccos(np.clip(tan[0] @ tan[1], -1, 1)))), np.asarray(fs.curvature(curve, t))

"""Batch test helpers: small cheap sources and options (a unique module name: tests/conftest.py is ``conftest``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def house_outlines(n: int, seed: int = 0) -> dict:
    """A GeoJSON FeatureCollection of ``n`` closed outlines, 4 runs each between their 4 corners
    (three straight sides and a bowed one of 5 noisy points), so 4n curves, n of them faired."""
    rng = np.random.default_rng(seed)
    features = []
    for i in range(n):
        w, h = 1.0 + 0.5 * rng.random(), 0.6 + 0.4 * rng.random()
        s = np.linspace(0, 1, 5)[1:-1]
        top = np.c_[(1 - s) * w, h + 0.04 * np.sin(np.pi * s) + rng.normal(0, 2e-3, 3)]
        ring = np.r_[[[0, 0]], [[w, 0]], [[w, h]], top, [[0, h]], [[0, 0]]] + [3 * i, 0]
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

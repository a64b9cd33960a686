"""The fuzz harness's budget and fixtures: a few examples in ``make test``, many in ``make fuzz``.

``FAIRSPLINE_FUZZ_EXAMPLES`` sets the examples per reader (default 25; CAD readers, each a
child process, get a fifth of it); ``make fuzz`` sets it to 1000.  Seeds are fixed by the
deterministic hypothesis profile of tests/conftest.py, so a failure reproduces.
"""

import os

import numpy as np
import pytest

EXAMPLES = int(os.environ.get("FAIRSPLINE_FUZZ_EXAMPLES", "25"))
CAD_EXAMPLES = max(2, EXAMPLES // 5)


@pytest.fixture(scope="session")
def seed_files(tmp_path_factory):
    """One good file per readable format, written by fairspline: the fuzzer mutates these."""
    import fairspline as fs
    from fairspline.io import PointSet, write_curve
    from fairspline.io.json_ import write_points_json

    root = tmp_path_factory.mktemp("fuzz-seeds")
    x = np.linspace(0, 10, 10)
    pts = np.c_[x, np.sin(x)]
    curve = fs.interpolate(pts).curve
    files = {}
    write_points_json(PointSet(pts), root / "points.json")
    files["points.json"] = root / "points.json"
    (root / "p.csv").write_text("x,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in pts))
    files["csv"] = root / "p.csv"
    (root / "p.dat").write_text("SEED\n" + "".join(f" {a:.6f} {b:.6f}\n" for a, b in pts))
    files["dat"] = root / "p.dat"
    (root / "p.txt").write_text("".join(f"{float(a)!r} {float(b)!r}\n" for a, b in pts))
    files["txt"] = root / "p.txt"
    for suffix in (".json", ".dxf", ".step", ".iges", ".3dm"):
        files["curve" + suffix] = write_curve(curve, root / f"c{suffix}")
    return {k: (v, v.read_bytes()) for k, v in files.items()}


@pytest.fixture(scope="session")
def client():
    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from fairspline.web.app import create_app

    with TestClient(create_app(), base_url="http://127.0.0.1") as c:
        yield c

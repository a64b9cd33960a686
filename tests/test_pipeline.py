"""The whole paper from the shell: CSV points -> interpolate -> target -> fair -> plot -> PNG."""

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib.image import imread

from fairspline.cli import main
from fairspline.io import json_

# 12 points of the logarithmic spiral r = 10 exp(0.18 theta): its radius of curvature grows
# linearly with arc length, so a linear radius target suits it.
TH = np.linspace(0, 1.6 * np.pi, 12)
SPIRAL = np.c_[10 * np.exp(0.18 * TH) * np.cos(TH), 10 * np.exp(0.18 * TH) * np.sin(TH)]


def brute_force_radius(curve, m):
    """Radius at m stations equally spaced in arc length, from a dense polyline (independent of
    fairspline's arc-length tables) and the derivatives of the curve (Eq. 10)."""
    t = np.linspace(*curve.domain, 400001)
    p = curve.evaluate(t)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    ts = np.interp(np.linspace(0, s[-1], m), s, t)
    d1, d2 = curve.evaluate(ts, 1), curve.evaluate(ts, 2)
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    return np.linspace(0, 1, m), 1 / kappa


def test_csv_to_faired_png(tmp_path, capsys):
    pts = tmp_path / "spiral.csv"
    pts.write_text("x,y\n" + "".join(f"{x:.17g},{y:.17g}\n" for x, y in SPIRAL))
    curve, target, faired, png = (tmp_path / n for n in ("curve.json", "target.json", "faired.json", "faired.png"))

    assert main(["interpolate", str(pts), "-o", str(curve)]) == 0
    # the limit value 40 leaves out the natural ends (where rho -> infinity) from the fit
    assert main(["target", str(curve), "--polynomial", "1", "--radius-limit", "40", "-o", str(target)]) == 0
    assert main(["fair", str(curve), "--target", str(target), "--ends", "G0", "--max-iterations", "30", "-o", str(faired)]) == 0
    assert main(["plot", str(faired), "--comb", "both", "--distribution", "--target", str(target), "--original", str(curve),
                 "-o", str(png)]) == 0
    err = capsys.readouterr().err
    assert "fair:" in err and "plot: wrote" in err

    # the target is a straight line rho = c0 + c1 s_bar, with a radius close to the spiral's own
    # (rho = sqrt(1 + 0.18^2) r, from 10.2 at the start to 25.1 at the end)
    doc = json.loads(target.read_text())
    assert doc["kind"] == "polynomial" and len(doc["coefficients"]) == 2
    c0, c1 = doc["coefficients"]
    assert 8 < c0 < 13 and 22 < c0 + c1 < 28

    # the faired curve meets its target: relative radius error at 101 stations
    out = json_.read_curve_json(faired)
    s_bar, rho = brute_force_radius(out, 101)
    err = np.abs(rho - (c0 + c1 * s_bar)) / (c0 + c1 * s_bar)
    assert err.max() < 0.01
    meta = json.loads(faired.read_text())["meta"]
    assert meta["rms_relative_error"] < 0.005 and meta["target"]["coefficients"] == [c0, c1]
    # ... and keeps its end points (G0)
    before = json_.read_curve_json(curve)
    assert np.allclose(out.evaluate(list(out.domain)), before.evaluate(list(before.domain)), atol=1e-9)

    # the figure: a real image, not blank, with the comb colour in it
    img = imread(png)
    assert img.shape[0] > 400 and img.shape[1] > 1000
    rgb = img[..., :3]
    assert np.mean(np.any(rgb < 0.9, axis=2)) > 0.03
    assert np.any((rgb[..., 2] > 0.6) & (rgb[..., 0] < 0.15))  # radius-plot blue

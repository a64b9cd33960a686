"""From points to a curve whose radius of curvature runs linearly along its length.

Run: python examples/quickstart.py  (writes quickstart.png and quickstart.step beside it)
"""

from pathlib import Path

import numpy as np

import fairspline as fs
from fairspline import targets

here = Path(__file__).resolve().parent

# Twelve points on a logarithmic spiral, slightly perturbed (digitized data).
a = np.linspace(0.0, 4.0, 12)
rng = np.random.default_rng(7)
points = np.c_[10 * np.exp(0.25 * a) * np.cos(a), 10 * np.exp(0.25 * a) * np.sin(a)] + rng.normal(0, 0.05, (12, 2))

# Paper §3.1: a quintic through the points with zero curvature at both ends.
result = fs.interpolate(points)
print(f"{result.system} system, passes {'through' if result.passes_through else 'close to'} the points,"
      f" perimeter {result.perimeter:.3f}")

# Paper §4: a linear radius-of-curvature target fitted to the current distribution, then fairing.
curve = result.curve
target = targets.polynomial_fit(curve, 1)
faired = fs.fair(curve, target)  # ends="G0" by default: the end points stay where they are
print(f"fair: {faired.status} after {faired.iterations} iterations, "
      f"rms radius error {100 * faired.rms_relative_error:.2g} %")
print(f"moved at most {faired.max_deviation:.3f}, perimeter {faired.perimeter_before:.2f} -> "
      f"{faired.perimeter_after:.2f}, curvature extrema {faired.extrema_before} -> {faired.extrema_after}")

# No target in mind: the fairest curve within 0.5 units of the interpolant (and of the points).
auto = fs.fair(curve, tolerance=0.5, points=points)
print(f"automatic: {auto.status}, moved at most {auto.max_deviation:.3f}, "
      f"curvature extrema {auto.extrema_before} -> {auto.extrema_after}")

# Look at it, and take it to CAD.
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from fairspline.plot import plot_curve, plot_distribution

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
plot_curve(faired.curve, ax=ax1, comb="both")
plot_distribution(faired.curve, kind="radius", target=target, original=curve, ax=ax2)
fig.savefig(here / "quickstart.png", dpi=100, bbox_inches="tight")
fs.io.write_curve(faired.curve, here / "quickstart.step", force=True)
print("wrote quickstart.png and quickstart.step")

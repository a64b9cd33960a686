"""Curvature display (SPEC.md §7): comb directions, lengths, stations, distributions, files."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.image import imread

from fairspline import BSpline, InvalidInputError
from fairspline.plot import figure_summary, plot_curve, plot_distribution, save_figure

ANG = np.linspace(0.0, 2.2 * np.pi / 2, 11)


def ccw_arc():
    """Control points on a circle of radius 5 about (1, 2), counter-clockwise: a near-circular
    curve whose centres of curvature all lie near (1, 2)."""
    return BSpline.uniform(np.c_[1 + 5 * np.cos(ANG), 2 + 5 * np.sin(ANG)])


def segments(ax, color):
    (coll,) = [c for c in ax.collections if isinstance(c, LineCollection) and matplotlib.colors.to_hex(c.get_colors()[0]) == color]
    return np.asarray(coll.get_segments())


def centres_of_curvature(curve, t):
    """Independent oracle: C = R + |R'|^2 / (R' x R'') * perp(R'), straight from derivatives."""
    d = curve.derivatives(t, 2)
    r, d1, d2 = d[0], d[1], d[2]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    perp = np.c_[-d1[:, 1], d1[:, 0]]
    return r + (np.einsum("ij,ij->i", d1, d1) / cross)[:, None] * perp


@pytest.mark.parametrize("flip", [False, True], ids=["ccw", "cw"])
def test_curvature_comb_outward_radius_plot_inward(flip):
    curve = ccw_arc().reversed() if flip else ccw_arc()
    ax = plot_curve(curve, Figure().subplots(), comb="both", samples=41, radius_scale=1.0, radius_limit=1e6)
    comb = segments(ax, "#d55e00")
    rad = segments(ax, "#0072b2")
    assert comb.shape == rad.shape == (41, 2, 2)
    centre = np.array([1.0, 2.0])
    base, tip = comb[:, 0], comb[:, 1]
    # outward: every comb tip is farther from the centre than its base, and perpendicular
    assert np.all(np.linalg.norm(tip - centre, axis=1) > np.linalg.norm(base - centre, axis=1))
    tangent = curve.evaluate(ax_t := _station_params(curve, 41), 1)
    assert np.allclose(np.einsum("ij,ij->i", tip - base, tangent), 0.0, atol=1e-9)
    # radius plot with radius_scale = 1: each tip is the centre of curvature (the evolute)
    assert np.allclose(rad[:, 0], base)
    assert np.allclose(rad[:, 1], centres_of_curvature(curve, ax_t), atol=1e-8)


def _station_params(curve, m):
    """Stations equally spaced in arc length, from a brute-force polyline (independent of ArcLength)."""
    t = np.linspace(*curve.domain, 200001)
    p = curve.evaluate(t)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    return np.interp(np.linspace(0, s[-1], m), s, t)


def test_comb_length_proportional_to_curvature_and_scale_override():
    curve = BSpline.uniform(np.array([[0, 0], [1, 2], [3, 3], [5, 3], [7, 2], [8, 0], [9, -1.0], [11, -1], [13, 0.5]]))
    ax = plot_curve(curve, Figure().subplots(), comb="curvature", samples=31, scale=2.0)
    comb = segments(ax, "#d55e00")
    t = _station_params(curve, 31)
    d = curve.derivatives(t, 2)
    kappa = (d[1][:, 0] * d[2][:, 1] - d[1][:, 1] * d[2][:, 0]) / np.linalg.norm(d[1], axis=1) ** 3
    assert np.allclose(np.linalg.norm(comb[:, 1] - comb[:, 0], axis=1), 2.0 * np.abs(kappa), rtol=1e-6, atol=1e-9)
    # automatic scale: the longest line is a quarter of the diagonal of the curve's own box
    ax = plot_curve(curve, Figure().subplots(), comb="curvature", samples=31)
    lengths = np.linalg.norm(np.diff(segments(ax, "#d55e00"), axis=1)[:, 0], axis=1)
    pts = curve.evaluate(np.linspace(*curve.domain, 20001))
    diag = np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))
    assert lengths.max() == pytest.approx(0.25 * diag, rel=1e-4)


def test_a_curvature_spike_does_not_set_the_scale():
    # a nearly cusped curve: |kappa| peaks far above its 90 % quantile
    cp = np.array([[0, 0], [2, 0], [4, 0], [6, 0], [6.2, 1.0], [6.0, 0.0], [8, 0], [10, 0], [12, 0], [14, 0.0]])
    curve = BSpline.uniform(cp)
    ax = plot_curve(curve, Figure().subplots(), comb="curvature", samples=101)
    lengths = np.linalg.norm(np.diff(segments(ax, "#d55e00"), axis=1)[:, 0], axis=1)
    pts = curve.evaluate(np.linspace(*curve.domain, 20001))
    diag = np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))
    assert lengths.max() > 0.5 * diag  # the spike is drawn in full ...
    # ... but the smaller of 3 x q90 and 4 x the median sets the scale
    reference = min(3 * np.quantile(lengths, 0.9), 4 * np.median(lengths))
    assert reference == pytest.approx(0.25 * diag, rel=1e-6)
    x0, x1 = ax.get_xlim()
    assert x1 - x0 < 2 * diag  # and the view stays on the curve


def test_derivative_vectors_perpendicular_with_length_of_speed_and_gradient_arrows():
    curve = ccw_arc()
    pts = curve.knot_points()
    grads = {0: curve.evaluate(0.0, 1), 3: curve.evaluate(3.0, 1)}
    ax = plot_curve(curve, Figure().subplots(), comb=None, derivative=True, derivative_scale=0.5, samples=25,
                    points=pts, gradients=grads)
    seg = segments(ax, "#009e73")
    t = _station_params(curve, 25)
    d1 = curve.evaluate(t, 1)
    v = seg[:, 1] - seg[:, 0]
    assert np.allclose(np.einsum("ij,ij->i", v, d1), 0.0, atol=1e-8)
    assert np.allclose(np.linalg.norm(v, axis=1), 0.5 * np.linalg.norm(d1, axis=1), rtol=1e-6)
    # turned outward, away from the centre of curvature (the ccw arc's centre is near (1, 2))
    centre = np.array([1.0, 2.0])
    assert np.all(np.linalg.norm(seg[:, 1] - centre, axis=1) > np.linalg.norm(seg[:, 0] - centre, axis=1))
    (quiver,) = [c for c in ax.collections if type(c).__name__ == "Quiver"]
    assert np.allclose(quiver.U, 0.5 * np.array([grads[0][0], grads[3][0]]))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "given points" in labels and "knots R(tᵢ)" in labels
    assert ax.get_aspect() == 1.0 and ax.get_xlabel() == "x [units]"


def test_distribution_against_perimeter_with_target_and_original():
    class LinearRadius:  # a stand-in target with the documented two methods, rho = 4 + 2 s
        def radius(self, s):
            return 4 + 2 * np.asarray(s)

        def curvature(self, s):
            return 1 / self.radius(s)

    curve = ccw_arc()
    other = BSpline.uniform(curve.control_points * 1.5)
    ax = plot_distribution(curve, "radius", target=LinearRadius(), original=other, ax=Figure().subplots(), samples=51)
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    t = np.linspace(*curve.domain, 200001)
    p = curve.evaluate(t)
    L = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
    x = lines["radius of curvature ρ"].get_xdata()
    assert x[0] == 0 and x[-1] == pytest.approx(L, rel=1e-8)
    target = lines["target ρ"]
    assert target.get_linestyle() == ":"
    assert np.allclose(target.get_ydata(), 4 + 2 * x / x[-1])
    assert lines["original ρ"].get_xdata()[-1] == pytest.approx(1.5 * L, rel=1e-6)
    assert len(lines["ρ at knots"].get_xdata()) == curve.n_segments + 1
    assert ax.get_xlabel() == "arc length s [units]" and "ρ [units]" in ax.get_ylabel()


def test_bad_input_messages():
    curve = ccw_arc()
    ax = Figure().subplots()
    with pytest.raises(InvalidInputError, match="comb must be one of"):
        plot_curve(curve, ax, comb="hair")
    with pytest.raises(InvalidInputError, match="scale must be a finite number > 0"):
        plot_curve(curve, ax, scale=-1)
    with pytest.raises(InvalidInputError, match="gradients must come with points"):
        plot_curve(curve, ax, gradients={0: [1, 0]})
    with pytest.raises(InvalidInputError, match="kind must be one of"):
        plot_distribution(curve, "torsion", ax=ax)
    with pytest.raises(InvalidInputError, match="curve must be a fairspline.BSpline"):
        plot_distribution([[0, 0]], ax=ax)


def test_summary_figure_file_is_a_real_picture(tmp_path):
    fig = figure_summary(ccw_arc(), comb="both", distribution="both", title="arc")
    path = tmp_path / "f.png"
    save_figure(fig, path)
    img = imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 800
    assert len(fig.axes) == 3  # the curve, the curvature graph and its radius twin
    # not blank: a good share of non-white pixels, and the comb colour (orange) is present
    rgb = img[..., :3]
    assert np.mean(np.any(rgb < 0.9, axis=2)) > 0.02
    assert np.any((rgb[..., 0] > 0.75) & (rgb[..., 2] < 0.15) & (rgb[..., 1] > 0.25) & (rgb[..., 1] < 0.5))
    with pytest.raises(InvalidInputError, match="must not exist"):
        save_figure(fig, path)
    with pytest.raises(InvalidInputError, match=r"must end in \.png"):
        save_figure(fig, tmp_path / "f.bmp")
    save_figure(fig, tmp_path / "f.svg")
    assert (tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")


def test_derivative_vectors_outward_on_a_clockwise_curve_too():
    curve = ccw_arc().reversed()
    ax = plot_curve(curve, Figure().subplots(), comb=None, derivative=True, samples=25)
    seg = segments(ax, "#009e73")
    centre = np.array([1.0, 2.0])
    assert np.all(np.linalg.norm(seg[:, 1] - centre, axis=1) > np.linalg.norm(seg[:, 0] - centre, axis=1))


def test_two_curves_on_one_axes_both_stay_in_view():
    ax = Figure().subplots()
    a = ccw_arc()
    b = BSpline.uniform(a.control_points + [40.0, 0.0])
    plot_curve(a, ax, comb="curvature")
    plot_curve(b, ax, comb="curvature")
    x0, x1 = ax.get_xlim()
    pa, pb = a.evaluate(np.linspace(*a.domain, 50)), b.evaluate(np.linspace(*b.domain, 50))
    assert x0 <= pa[:, 0].min() and x1 >= pb[:, 0].max()


def test_capped_radius_lines_stay_inward_and_pale_at_natural_ends():
    """Natural ends make kappa = 0 at both ends, where rounding gives it either sign: the capped
    radius lines there must still point inward (towards the centres of their neighbours), and
    be told apart from the true radius by colour and legend."""
    from fairspline import interpolate
    from fairspline.demo import load_points

    curve = interpolate(load_points("logspiral.csv").points).curve  # counter-clockwise, kappa >= 0
    ax = plot_curve(curve, Figure().subplots(), comb="radius", samples=121)
    true, capped = segments(ax, "#0072b2"), segments(ax, "#9cc3de")
    assert len(capped) >= 2 and len(true) + len(capped) == 121
    t = np.linspace(*curve.domain, 20001)
    dense, d1 = curve.evaluate(t), curve.evaluate(t, 1)
    for b, e in np.r_[true, capped]:
        i = np.argmin(np.linalg.norm(dense - b, axis=1))  # the station's parameter, to 1e-3
        left = np.array([-d1[i, 1], d1[i, 0]])  # R' turned +90°: towards the centre of a ccw curve
        assert np.dot(e - b, left) > 0, b
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("capped at the limit" in s for s in labels)


def test_axis_labels_carry_the_unit_or_none():
    c = ccw_arc()
    ax = plot_curve(c, Figure().subplots(), units="mm")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [mm]", "y [mm]")
    ax = plot_curve(c, Figure().subplots(), units="")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x", "y")  # no empty brackets
    ax = plot_distribution(c, "curvature", ax=Figure().subplots(), units="")
    assert ax.get_xlabel() == "arc length s" and ax.get_ylabel() == "curvature κ [1/length]"
    ax = plot_distribution(c, "radius", ax=Figure().subplots(), units="mm")
    assert ax.get_ylabel() == "radius of curvature ρ [mm]"


def test_radius_graph_does_not_jump_across_the_cap_at_a_natural_end():
    """The S-curve's natural ends have kappa = 0, computed as -0 at one end and +4e-18 at the
    other: the capped radius there must stay on the side of its neighbours (no vertical line
    from -limit to +limit at the end of the graph)."""
    from fairspline import interpolate
    from fairspline.demo import load_points

    curve = interpolate(load_points("scurve.csv").points).curve
    ax = plot_distribution(curve, "radius", ax=Figure().subplots())
    y = ax.get_lines()[0].get_ydata()
    assert y[0] > 0 and y[-1] < 0  # positive before the one inflection, negative after it
    assert np.count_nonzero(np.diff(np.sign(y))) == 1
    knot_y = [ln for ln in ax.get_lines() if ln.get_label() == "ρ at knots"][0].get_ydata()
    assert knot_y[0] > 0 and knot_y[-1] < 0


# ---------------------------------------------------------------------- real curves: stations, scale, clipping
AIRFOIL = __import__("pathlib").Path(__file__).parent / "data" / "corpus" / "airfoils" / "naca2412.dat"


def airfoil_curve():
    from fairspline import interpolate
    from fairspline.io import read_points

    return interpolate(read_points(AIRFOIL).points, parametrization="chord").curve


def test_airfoil_comb_scale_is_set_by_the_bulk_not_the_leading_edge():
    from fairspline import profile
    from fairspline.geometry import curve_extent
    from fairspline.plot import COMB_FRACTION, auto_comb_scale, default_stations

    curve = airfoil_curve()
    n = default_stations(curve)
    assert n == 4 * curve.n_segments + 1 > 121  # more stations than spans
    k = np.abs(profile(curve, n).kappa)
    size = curve_extent(curve)
    scale = auto_comb_scale(k, size)
    assert k.max() > 100 * np.median(k)  # the leading-edge spike
    # the median line is a quarter of the reference: the bulk sets the scale ...
    assert scale * np.median(k) == pytest.approx(COMB_FRACTION * size / 4, rel=1e-9)
    # ... not the spike, whose lines are many times the automatic length
    assert scale * k.max() > 20 * COMB_FRACTION * size
    ax = plot_curve(curve, Figure().subplots(), comb="curvature", samples=n)
    assert any(f"{scale:.3g} × κ" in t.get_text() for t in ax.get_legend().get_texts())


def test_tooth_clipping_cuts_long_lines_to_the_clip_length_and_counts_them():
    from fairspline.geometry import curve_extent
    from fairspline.plot import COMB_FRACTION

    curve = airfoil_curve()
    ax = plot_curve(curve, Figure().subplots(), comb="curvature", samples=281, clip=1.5)
    combs = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(combs) == 2  # full lines and clipped (pale) ones
    seg = np.concatenate([np.asarray(c.get_segments()) for c in combs])
    lengths = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    cap = 1.5 * COMB_FRACTION * curve_extent(curve)
    assert len(seg) == 281 and lengths.max() == pytest.approx(cap, rel=1e-4)  # size from the drawn curve
    clipped = np.asarray(combs[1].get_segments())
    assert combs[1].get_label().startswith(f"{len(clipped)} comb lines clipped") and 0 < len(clipped) < 281
    x0, x1 = ax.get_xlim()
    assert x1 - x0 < 2.0 * curve_extent(curve)
    with pytest.raises(InvalidInputError, match="clip must"):
        plot_curve(curve, Figure().subplots(), clip=0)


def test_cli_plot_samples_scale_no_knots_and_clip(tmp_path, monkeypatch, capsys):
    from fairspline import plot
    from fairspline.cli import main
    from fairspline.io import write_curve

    seen = []
    real = plot.plot_curve

    def spy(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(plot, "plot_curve", spy)
    path = tmp_path / "airfoil.json"
    write_curve(airfoil_curve(), path)
    out = tmp_path / "a.png"
    assert main(["plot", str(path), "--samples", "57", "--scale", "0.5", "--no-knots", "--no-clip", "-o", str(out)]) == 0
    ax = seen[-1]
    (comb,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(comb.get_segments()) == 57
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("0.5 × κ" in t for t in labels) and not any("knots" in t for t in labels)
    assert imread(out).shape[0] > 100
    # the defaults: 4 stations per segment on a long curve, knots marked; --clip F sets the clipping
    assert main(["plot", str(path), "--clip", "2", "-o", str(tmp_path / "b.png"), "--force"]) == 0
    ax = seen[-1]
    combs = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert sum(len(c.get_segments()) for c in combs) == plot.default_stations(airfoil_curve()) and len(combs) == 2
    assert any("knots" in t.get_text() for t in ax.get_legend().get_texts())
    capsys.readouterr()
    assert main(["plot", str(path), "--samples", "1", "-o", str(tmp_path / "c.png")]) == 2
    assert "--samples must" in capsys.readouterr().err


def test_airfoil_curvature_graph_is_symmetric_log_and_a_smooth_one_linear():
    curve = airfoil_curve()
    ax = plot_distribution(curve, "curvature", ax=Figure().subplots(), knots=False)
    k = np.abs(ax.get_lines()[0].get_ydata())
    med = np.median(k)
    assert k.max() > 100 * med  # the leading edge
    assert ax.get_yscale() == "symlog"
    assert ax.yaxis.get_transform().linthresh == 10.0 ** np.ceil(np.log10(3 * med))
    lo, hi = ax.get_ylim()
    y = ax.get_lines()[0].get_ydata()
    assert lo <= y.min() and hi >= y.max()  # the spike in view
    # the radius graph and a curve without a spike stay linear
    assert plot_distribution(curve, "radius", ax=Figure().subplots()).get_yscale() == "linear"
    assert plot_distribution(ccw_arc(), "curvature", ax=Figure().subplots()).get_yscale() == "linear"

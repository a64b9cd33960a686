"""Space-curve figures (SPEC.md §7): combs along the principal normal and the binormal, in a 3D
view and three projections; curvature and torsion against arc length; the plot command."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from cli_helpers import one_line_error, run
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.image import imread
from mpl_toolkits.mplot3d.art3d import Line3DCollection

import fairspline as fs
from fairspline import BSpline, InvalidInputError
from fairspline.plot import COMB_FRACTION, SPACE_CLIP, figure_summary, plot_curve, plot_distribution

COMB, TORSION = "#d55e00", "#009e73"
R, C = 2.0, 0.5  # helix radius and pitch / 2 pi: kappa = R / (R² + C²), tau = C / (R² + C²)


def helix(c=C, turns=2.0, n=81):
    th = np.linspace(0.0, 2 * np.pi * turns, n)
    return fs.interpolate(np.c_[R * np.cos(th), R * np.sin(th), c * th], parametrization="chord").curve


def station_params(curve, m):
    """Stations equally spaced in arc length, from a brute-force polyline (independent of ArcLength)."""
    t = np.linspace(*curve.domain, 200001)
    p = curve.evaluate(t)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    return np.interp(np.linspace(0, s[-1], m), s, t)


def frenet(curve, t):
    """Independent oracle straight from R', R'', R''': T, N, B, kappa, tau."""
    d = curve.derivatives(t, 3)
    a, b, c = d[1], d[2], d[3]
    T = a / np.linalg.norm(a, axis=1)[:, None]
    n = b - np.einsum("ij,ij->i", b, T)[:, None] * T
    N = n / np.linalg.norm(n, axis=1)[:, None]
    ab = np.cross(a, b)
    kappa = np.linalg.norm(ab, axis=1) / np.linalg.norm(a, axis=1) ** 3
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.einsum("ij,ij->i", ab, c) / np.einsum("ij,ij->i", ab, ab)
    tau[kappa < 1e-6 / curve.size()] = np.nan  # the natural ends, where kappa = 0
    return T, N, np.cross(T, N), kappa, tau


def panels(fig):
    """The 3D view and the projections of a space-curve figure, by their axis labels."""
    out = {}
    for ax in fig.axes:
        if ax.name == "3d":
            out["3d"] = ax
        else:
            out[ax.get_xlabel()[0] + ax.get_ylabel()[0]] = ax
    return out


def teeth(ax, colour, alpha=None):
    """Segments of the comb collections of one colour (3D ones as drawn in 3D)."""
    out = []
    for c in ax.collections:
        if not isinstance(c, LineCollection) or matplotlib.colors.to_hex(c.get_colors()[0]) != colour:
            continue
        if alpha is not None and c.get_alpha() != alpha:
            continue
        seg = c._segments3d if isinstance(c, Line3DCollection) else c.get_segments()
        out.append(np.asarray(seg, dtype=float).reshape(-1, 2, 3 if isinstance(c, Line3DCollection) else 2))
    return np.concatenate(out)


@pytest.mark.parametrize("c", [C, -C], ids=["right-handed", "left-handed"])
def test_helix_combs_lie_along_the_normal_and_the_signed_binormal(c):
    curve = helix(c)
    fig = Figure()
    view = plot_curve(curve, fig, samples=41, scale=1.0, torsion_scale=3.0)
    assert view.name == "3d"
    t = station_params(curve, 41)
    T, N, B, kappa, tau = frenet(curve, t)
    comb = teeth(view, COMB)
    assert comb.shape == (41, 2, 3)
    assert np.allclose(comb[:, 0], curve.evaluate(t), atol=1e-6)
    v = comb[:, 1] - comb[:, 0]
    # outward: along -N, away from the centre of curvature, kappa long (scale 1)
    assert np.allclose(np.einsum("ij,ij->i", v, N), -kappa, atol=1e-6)
    assert np.allclose(np.einsum("ij,ij->i", v, T), 0.0, atol=1e-6)
    assert np.allclose(np.linalg.norm(v, axis=1), kappa, atol=1e-6)
    inner = slice(8, 33)  # away from the natural ends, the interpolant is the helix
    assert np.allclose(kappa[inner], R / (R**2 + c**2), rtol=2e-3)
    # the torsion comb: along B with its sign, 3 tau long; none at the natural ends (kappa = 0)
    tor = teeth(view, TORSION)
    assert len(tor) == np.count_nonzero(np.isfinite(tau)) == 39
    T, N, B, tau = T[1:-1], N[1:-1], B[1:-1], tau[1:-1]
    w = tor[:, 1] - tor[:, 0]
    assert np.allclose(np.einsum("ij,ij->i", w, B), 3.0 * tau, atol=1e-5)
    assert np.allclose(np.einsum("ij,ij->i", w, T), 0.0, atol=1e-6)
    assert np.allclose(np.einsum("ij,ij->i", w, N), 0.0, atol=1e-6)
    inner = slice(7, 32)
    assert np.allclose(tau[inner], c / (R**2 + c**2), rtol=2e-2)
    assert np.all(np.sign(w[inner, 2]) == np.sign(c))  # B leans along +z, the teeth along ±B by tau's sign
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "curvature comb (outward, −N, 1 × κ)" in labels and "torsion comb (±B, 3 × τ)" in labels
    assert "knots R(tᵢ)" in labels


def test_radius_plot_of_a_space_curve_reaches_the_centres_of_curvature():
    curve = helix()
    view = plot_curve(curve, Figure(), comb="radius", samples=31, radius_scale=1.0, radius_limit=1e6, torsion=False)
    rad = teeth(view, "#0072b2")
    t = station_params(curve, 31)
    _, N, _, kappa, _ = frenet(curve, t)
    # kappa = 0 at the natural ends: the radius there is capped, drawn pale
    assert len(rad) == 29 and len(teeth(view, "#9cc3de")) == 2
    inner = slice(1, -1)
    assert np.allclose(rad[:, 1], curve.evaluate(t)[inner] + N[inner] / kappa[inner, None], atol=1e-6)
    colours = {matplotlib.colors.to_hex(c.get_colors()[0]) for c in view.collections}
    assert TORSION not in colours and COMB not in colours  # torsion=False, comb="radius"


def test_projections_draw_the_projected_3d_data_at_equal_aspect():
    curve = helix()
    fig = Figure()
    plot_curve(curve, fig, comb="both", samples=31, units="mm")
    p = panels(fig)
    assert set(p) == {"3d", "xy", "xz", "yz"}
    (line3d,) = [ln for ln in p["3d"].get_lines() if ln.get_label() == "curve"]
    xyz = np.array(line3d.get_data_3d())
    for name, dims in (("xy", [0, 1]), ("xz", [0, 2]), ("yz", [1, 2])):
        ax = p[name]
        (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "curve"]
        assert np.allclose(np.array(line.get_data()), xyz[dims])
        for colour in (COMB, TORSION, "#0072b2"):
            assert np.allclose(teeth(ax, colour), teeth(p["3d"], colour)[..., dims])
        assert ax.get_aspect() == 1.0
        assert ax.get_xlabel() == f"{'xyz'[dims[0]]} [mm]" and ax.get_ylabel() == f"{'xyz'[dims[1]]} [mm]"
    assert [p[k].get_title() for k in ("xy", "xz", "yz")] == ["top view (x, y)", "front view (x, z)", "side view (y, z)"]
    # equal aspect in 3D: the box's sides are in proportion to the view's ranges
    lims = np.array([p["3d"].get_xlim(), p["3d"].get_ylim(), p["3d"].get_zlim()])
    box = p["3d"].get_box_aspect()
    assert np.allclose(box / box[0], np.ptp(lims, axis=1) / np.ptp(lims[0]), rtol=1e-6)


def straight_middle():
    """A quintic with seven collinear control points in the middle: two spans are straight, so
    kappa = 0 and the torsion is undefined there."""
    bend = np.array([[-4, -2, 1.0], [-3, -1, -1], [-2, 0.5, 0.5], [-1, 0, 0]])
    line = np.c_[np.arange(0.0, 7.0), np.zeros(7), np.zeros(7)]
    return BSpline.uniform(np.r_[bend, line, bend[::-1] * [-1, 1, 1] + [6, 0, 0]])


def test_stations_with_undefined_torsion_have_no_torsion_line_and_are_marked():
    curve = straight_middle()
    fig = Figure()
    view = plot_curve(curve, fig, samples=61)
    t = station_params(curve, 61)
    d = curve.derivatives(t, 2)
    kappa = np.linalg.norm(np.cross(d[1], d[2]), axis=1) / np.linalg.norm(d[1], axis=1) ** 3
    flat = kappa < 1e-6 / curve.size()
    assert 5 < flat.sum() < 40
    bases = np.concatenate([teeth(view, TORSION)[:, 0]])
    pts = curve.evaluate(t)
    has_line = np.array([np.min(np.linalg.norm(bases - q, axis=1)) < 1e-9 for q in pts])
    assert np.array_equal(has_line, ~flat)
    (marks,) = [ln for ln in view.get_lines() if ln.get_label().startswith("τ undefined")]
    assert np.allclose(np.array(marks.get_data_3d()).T, pts[flat], atol=1e-9)
    assert marks.get_label() == f"τ undefined (κ ≈ 0): {flat.sum()} stations, no torsion line"
    for name in ("xy", "xz", "yz"):  # and in every projection
        assert any(ln.get_label().startswith("τ undefined") for ln in panels(fig)[name].get_lines())


def test_spike_teeth_are_clipped_pale_and_counted_by_default():
    # a nearly cusped space curve: kappa peaks far above the bulk
    cp = np.array([[0, 0, 0], [2, 0, 0.3], [4, 0, 0], [6, 0, 0.3], [6.2, 1.0, 0.5], [6.0, 0.0, 0.2], [8, 0, 0],
                   [10, 0, 0.3], [12, 0, 0], [14, 0, 0.3]])
    curve = BSpline.uniform(cp)
    view = plot_curve(curve, Figure(), samples=101, torsion=False)
    full, pale = teeth(view, COMB, alpha=0.8), teeth(view, COMB, alpha=0.3)
    pts = curve.evaluate(np.linspace(*curve.domain, 20001))
    cap = SPACE_CLIP * COMB_FRACTION * np.linalg.norm(np.ptp(pts, axis=0))
    lengths = np.linalg.norm(np.diff(np.r_[full, pale], axis=1)[:, 0], axis=1)
    assert len(lengths) == 101 and 0 < len(pale) < 10
    assert lengths.max() == pytest.approx(cap, rel=1e-3)
    assert np.allclose(np.linalg.norm(pale[:, 1] - pale[:, 0], axis=1), lengths.max())
    # the clipped teeth are the stations whose kappa exceeds the cap at the automatic scale
    kappa = frenet(curve, station_params(curve, 101))[3]
    scale = float(next(t.get_text() for t in view.figure.legends[0].get_texts() if "× κ" in t.get_text())
                  .split(", ")[-1].split(" × ")[0])
    assert np.count_nonzero(scale * kappa > cap * 1.001) <= len(pale) <= np.count_nonzero(scale * kappa > cap * 0.999)
    labels = [t.get_text() for t in view.figure.legends[0].get_texts()]
    assert f"{len(pale)} curvature line{'s' if len(pale) > 1 else ''} clipped at {SPACE_CLIP:g} × the automatic length" in labels


def test_distribution_stacks_curvature_above_torsion_with_target_and_original():
    curve = helix()
    other = helix(c=0.8)
    fig = Figure()
    top = plot_distribution(curve, target=fs.targets.arc((R**2 + C**2) / R), original=other, ax=fig, samples=61)
    (bottom,) = [a for a in fig.axes if a is not top]
    lines = {ln.get_label(): ln for ln in top.get_lines()}
    t = station_params(curve, 61)
    _, _, _, _, tau = frenet(curve, t)
    arc = fs.ArcLength(curve)
    s = np.linspace(0.0, arc.total, 61)
    # the curvature graph's stations (refined where kappa changes fast), checked where they are
    sk = lines["curvature κ"].get_xdata()
    _, _, _, kappa, _ = frenet(curve, arc.t(sk))
    assert np.allclose(lines["curvature κ"].get_ydata(), kappa, rtol=1e-6) and np.all(np.isin(np.round(s, 9), np.round(sk, 9)))
    assert np.allclose(lines["target κ"].get_ydata(), R / (R**2 + C**2)) and lines["target κ"].get_linestyle() == ":"
    assert lines["original κ"].get_linestyle() == "--"
    lower = {ln.get_label(): ln for ln in bottom.get_lines()}
    assert np.allclose(lower["torsion τ"].get_xdata(), s)
    assert np.allclose(lower["torsion τ"].get_ydata(), tau, rtol=1e-6, atol=1e-9, equal_nan=True)
    assert lower["original τ"].get_linestyle() == "--"
    assert lower["original τ"].get_xdata()[-1] == pytest.approx(fs.ArcLength(other).total, rel=1e-9)
    inner = slice(10, 51)
    assert np.allclose(lower["original τ"].get_ydata()[inner], 0.8 / (R**2 + 0.64), rtol=2e-2)
    assert len(lower["τ at knots"].get_xdata()) == curve.n_segments + 1
    assert "target τ" not in lower  # a curvature target has no torsion part
    assert bottom.get_xlabel() == "arc length s [units]" and bottom.get_ylabel() == "torsion τ [1/units]"
    assert top.get_ylabel() == "curvature κ [1/units]"
    assert bottom.get_xlim()[1] == pytest.approx(max(s[-1], fs.ArcLength(other).total))
    assert top.get_yscale() == bottom.get_yscale() == "linear"


def test_a_torsion_target_is_drawn_in_the_torsion_graph_only():
    class LinearTorsion:  # a stand-in with the documented method: tau_hat(s_bar) = 0.1 + 0.2 s_bar
        def torsion(self, s_bar):
            return 0.1 + 0.2 * np.asarray(s_bar)

    fig = Figure()
    top = plot_distribution(helix(), target=LinearTorsion(), ax=fig, samples=41)
    (bottom,) = [a for a in fig.axes if a is not top]
    (tgt,) = [ln for ln in bottom.get_lines() if ln.get_label() == "target τ"]
    x = tgt.get_xdata()
    assert np.allclose(tgt.get_ydata(), 0.1 + 0.2 * x / x[-1])
    assert not any(ln.get_label().startswith("target") for ln in top.get_lines())


def test_torsion_spikes_get_a_symmetric_log_graph():
    # a planar S-curve lifted slightly out of its plane: tau spikes where kappa nearly vanishes
    x = np.linspace(0, 3 * np.pi, 31)
    curve = fs.interpolate(np.c_[x, np.sin(x), 0.002 * x**2], parametrization="chord").curve
    fig = Figure()
    top = plot_distribution(curve, ax=fig, samples=301)
    (bottom,) = [a for a in fig.axes if a is not top]
    tau = np.abs(fs.space_profile(curve, 301).tau)
    tau = tau[np.isfinite(tau)]
    assert tau.max() > 1000 * np.median(tau)
    assert bottom.get_yscale() == "symlog"
    # linear up to the power of ten at or above 3 x the median, and the spike in view
    thr = bottom.yaxis.get_transform().linthresh
    assert thr == 10.0 ** np.ceil(np.log10(3 * np.median(tau)))
    lo, hi = bottom.get_ylim()
    y = bottom.get_lines()[0].get_ydata()
    assert lo <= np.nanmin(y) and hi >= np.nanmax(y)
    assert top.get_yscale() == "linear"  # kappa has no spike


def test_space_figure_bad_input():
    curve = helix()
    with pytest.raises(InvalidInputError, match="ax must be a Figure, a SubFigure or a 3D Axes"):
        plot_curve(curve, Figure().subplots())
    with pytest.raises(InvalidInputError, match="derivative must be False for a space curve"):
        plot_curve(curve, Figure(), derivative=True)
    with pytest.raises(InvalidInputError, match="gradients must be None for a space curve"):
        plot_curve(curve, Figure(), points=curve.knot_points(), gradients={0: [1, 0, 0]})
    with pytest.raises(InvalidInputError, match="torsion_scale must be a finite number > 0"):
        plot_curve(curve, Figure(), torsion_scale=0)
    with pytest.raises(InvalidInputError, match=r"original must be a space curve \(dimension 3\)"):
        plot_distribution(curve, original=BSpline.uniform(np.random.default_rng(0).normal(size=(8, 2))), ax=Figure())
    with pytest.raises(InvalidInputError, match="ax must be a Figure, a SubFigure or two Axes"):
        plot_distribution(curve, ax=Figure().subplots())


def test_a_3d_axes_alone_gets_the_3d_view_only():
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    assert plot_curve(helix(), ax, samples=21) is ax
    assert len(fig.axes) == 1 and ax.get_legend() is not None


def test_cli_plots_a_space_curve_with_a_space_target_file(tmp_path, capsys, monkeypatch):
    from fairspline import plot, targets
    from fairspline.io import write_curve

    figures = []
    real = plot.figure_summary
    monkeypatch.setattr(plot, "figure_summary", lambda *a, **k: figures.append(real(*a, **k)) or figures[-1])
    path, tpath = tmp_path / "helix.json", tmp_path / "target.json"
    write_curve(helix(), path)
    tpath.write_text(__import__("json").dumps(targets.helix(R, 2 * np.pi * C).to_dict()))
    code, _, err = run(capsys, "plot", path, "--target", tpath, "--samples", "21", "--dpi", "30", "-o", tmp_path / "h.png")
    assert code == 0, err
    img = imread(tmp_path / "h.png")
    assert img.shape[:2] == (int(9.5 * 30), 17 * 30)  # the 3D view, the projections and the graphs' column
    rgb = img[..., :3]
    assert np.mean(np.any(rgb < 0.9, axis=2)) > 0.03  # not blank
    orange = (rgb[..., 0] > 0.75) & (rgb[..., 2] < 0.15) & (rgb[..., 1] > 0.25) & (rgb[..., 1] < 0.5)
    assert np.mean(orange) > 0.001  # the curvature comb and graph (#d55e00) are there
    # the target file implies the graphs, and both of its parts are drawn
    lines = {ln.get_label(): ln for ax in figures[-1].axes for ln in ax.get_lines()}
    assert np.allclose(lines["target τ"].get_ydata(), C / (R**2 + C**2))
    assert np.allclose(lines["target κ"].get_ydata(), R / (R**2 + C**2))


def test_cli_torsion_scale_and_bad_input_for_a_space_curve(tmp_path, capsys):
    from fairspline.io import write_curve

    path = tmp_path / "helix.json"
    write_curve(helix(), path)
    code, _, err = run(capsys, "plot", path, "--torsion-scale", "0.5", "--samples", "21", "-o", tmp_path / "t.svg")
    assert code == 0, err
    assert "torsion comb (±B, 0.5 × τ)" in (tmp_path / "t.svg").read_text()
    code, _, err = run(capsys, "plot", path, "--derivative", "-o", tmp_path / "d.png")
    one_line_error(code, err, "derivative must be False for a space curve")
    assert not (tmp_path / "d.png").exists()


def test_summary_figure_of_a_space_curve_without_graphs():
    fig = figure_summary(helix(), comb="curvature", distribution=None, samples=31, title="helix")
    assert sorted(panels(fig)) == ["3d", "xy", "xz", "yz"]
    assert fig.get_suptitle() == "helix"


@pytest.mark.parametrize("which", ["helix", "planar", "torsion"])
def test_space_and_torsion_targets_draw_their_parts(which):
    from fairspline import targets

    target = {"helix": targets.helix(R, 2 * np.pi * C), "planar": targets.planar(),
              "torsion": targets.polynomial([0.05, 0.1], quantity="torsion")}[which]
    fig = Figure()
    top = plot_distribution(helix(), target=target, ax=fig, samples=41)
    (bottom,) = [a for a in fig.axes if a is not top]
    upper = {ln.get_label(): ln for ln in top.get_lines()}
    lower = {ln.get_label(): ln for ln in bottom.get_lines()}
    x = lower["target τ"].get_xdata()
    expected_tau = {"helix": np.full(41, C / (R**2 + C**2)), "planar": np.zeros(41), "torsion": 0.05 + 0.1 * x / x[-1]}
    assert np.allclose(lower["target τ"].get_ydata(), expected_tau[which], atol=1e-12)
    if which == "helix":
        assert np.allclose(upper["target κ"].get_ydata(), R / (R**2 + C**2))
    else:  # the curvature is left free: no curvature target is drawn
        assert "target κ" not in upper

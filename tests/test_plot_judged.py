"""Plots that show what matters on real data: the graph's range from the curve judged, graph
stations that catch an end hook, the symmetric-log option, one radius cap, comb clipping by
default, thinned knot dots, the SVG comb's robust scale and the notebook figures."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

import fairspline as fs
from fairspline.plot import DEFAULT_CLIP, KNOT_DOTS_MAX, figure_summary, plot_curve, plot_distribution

E387 = Path(__file__).parent / "data" / "corpus" / "airfoils" / "e387.dat"


def e387_curve():
    from fairspline.io import read_points

    return fs.interpolate(read_points(E387).points, parametrization="centripetal").curve


def ellipse(n=200, noise=0.0, seed=3):
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    p = np.c_[50 * np.cos(t), 25 * np.sin(t)]
    p += np.random.default_rng(seed).normal(0.0, noise, p.shape) if noise else 0.0
    return fs.interpolate(p, closed=True, parametrization="chord").curve


def dense_kappa(curve, n=200_001):
    """The curvature at many parameters: an oracle independent of the graph's stations."""
    return np.asarray(fs.curvature(curve, np.linspace(*curve.domain, n)))


def lines_of(ax):
    return {ln.get_label(): ln for ln in ax.get_lines()}


def test_graph_range_is_the_judged_curves_and_the_original_is_marked_where_it_leaves_it():
    judged, noisy = ellipse(), ellipse(noise=0.22)
    kj, kn = dense_kappa(judged), dense_kappa(noisy)
    assert np.ptp(kn) > 50 * np.ptp(kj)  # the noisy scan's spikes dwarf the curve judged
    ax = plot_distribution(judged, "curvature", original=noisy, ax=Figure().subplots(), knots=False)
    lo, hi = ax.get_ylim()
    assert lo <= kj.min() and kj.max() <= hi  # the judged curve is all in view
    assert hi - lo < 3 * np.ptp(kj)  # and fills it (not the original's 100x wider range)
    marks = [ln for ln in ax.get_lines() if "beyond the axis" in ln.get_label()]
    assert {ln.get_marker() for ln in marks} == {"^", "v"}
    arc = fs.ArcLength(noisy)
    for ln in marks:  # each triangle sits where the original really is beyond that edge
        k = np.asarray(fs.curvature(noisy, arc.t(np.clip(ln.get_xdata(), 0, arc.total))))
        assert np.all(k > hi) if ln.get_marker() == "^" else np.all(k < lo)
        assert np.all(ln.get_ydata() == (1.0 if ln.get_marker() == "^" else 0.0))  # at the axis edge
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("original κ beyond the axis") for t in labels)


def test_graph_samples_an_end_hook_that_equal_arc_length_stations_step_over():
    # a gentle arc whose last point nearly repeats the one before: a hook in the last span
    x = np.linspace(0, 10, 11)
    p = np.c_[x, 0.02 * x**2]
    curve = fs.interpolate(np.vstack([p, p[-1] + [0.003, -0.003]]), parametrization="centripetal").curve
    true_peak = np.abs(dense_kappa(curve, 400_001)).max()
    assert np.abs(fs.profile(curve, 301).kappa).max() < 0.1 * true_peak  # what equal stations see
    ax = plot_distribution(curve, "curvature", ax=Figure().subplots(), samples=301)
    drawn = np.abs(lines_of(ax)["curvature κ"].get_ydata())
    assert drawn.max() >= 0.97 * true_peak
    lo, hi = ax.get_ylim()
    assert lo < -0.97 * true_peak  # the hook (negative curvature) is inside the axis


@pytest.mark.parametrize("kind", ["curvature", "both"])
def test_kappa_scale_chooses_the_curvature_axis(kind):
    curve = e387_curve()
    for scale, want in (("symlog", "symlog"), ("linear", "linear")):
        ax = plot_distribution(curve, kind, ax=Figure().subplots(), kappa_scale=scale, knots=False)
        assert ax.get_yscale() == want
    ax = plot_distribution(curve, kind, ax=Figure().subplots(), knots=False)
    assert ax.get_yscale() == ("symlog" if kind == "curvature" else "linear")  # auto: the spike alone
    with pytest.raises(fs.InvalidInputError, match="kappa_scale must be one of"):
        plot_distribution(curve, kind, ax=Figure().subplots(), kappa_scale="log")


def test_cli_symlog_option(tmp_path, monkeypatch):
    from fairspline import plot
    from fairspline.cli import main
    from fairspline.io import write_curve

    seen = []
    real = plot.plot_distribution
    monkeypatch.setattr(plot, "plot_distribution", lambda *a, **k: seen.append(real(*a, **k)) or seen[-1])
    monkeypatch.setattr(plot, "save_figure", lambda *a, **k: None)  # the axes are checked, not the pixels
    path = write_curve(e387_curve(), tmp_path / "e387.json")
    for flag in (["--symlog"], ["--kappa-scale", "symlog"]):
        assert main(["plot", str(path), "--distribution", "both", *flag, "-o", str(tmp_path / "a.png"), "--force", "-q"]) == 0
        assert seen[-1].get_yscale() == "symlog"
    assert main(["plot", str(path), "--distribution", "both", "-o", str(tmp_path / "b.png"), "-q"]) == 0
    assert seen[-1].get_yscale() == "linear"


def test_radius_cap_in_the_legend_is_the_cap_drawn():
    fig = figure_summary(e387_curve(), comb="both", distribution="both", knots=False)
    curve_ax, graph_ax = fig.axes[0], fig.axes[1]
    legend = [t.get_text() for t in curve_ax.get_legend().get_texts()]
    (said,) = [float(re.search(r"\|ρ\| = ([\d.e+-]+)", t).group(1)) for t in legend if "radius capped" in t]
    (twin,) = [a for a in fig.axes[2:] if any(ln.get_label() == "radius of curvature ρ" for ln in a.get_lines())]
    drawn = np.abs(lines_of(twin)["radius of curvature ρ"].get_ydata())
    assert drawn.max() == pytest.approx(said, rel=5e-3)  # the plateaus are at the cap the legend gives
    graph_legend = [t.get_text() for t in graph_ax.get_legend().get_texts()]
    assert f"ρ capped at the limit |ρ| = {said:.3g}" in graph_legend


def _comb_lengths(ax):
    segs = np.concatenate([c.get_segments() for c in ax.collections if isinstance(c, LineCollection)])
    return np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)


def test_cli_clips_comb_teeth_by_default_and_no_clip_turns_it_off(tmp_path, monkeypatch):
    from fairspline import plot
    from fairspline.cli import main
    from fairspline.io import write_curve

    seen = []
    real = plot.plot_curve
    monkeypatch.setattr(plot, "plot_curve", lambda *a, **k: seen.append(real(*a, **k)) or seen[-1])
    monkeypatch.setattr(plot, "save_figure", lambda *a, **k: None)  # the axes are checked, not the pixels
    curve = e387_curve()
    path = write_curve(curve, tmp_path / "e387.json")
    size = np.hypot.reduce(np.ptp(curve.evaluate(np.linspace(*curve.domain, 20001)), axis=0))
    assert main(["plot", str(path), "-o", str(tmp_path / "a.png"), "-q"]) == 0
    lengths = _comb_lengths(seen[-1])
    assert lengths.max() <= DEFAULT_CLIP * plot.COMB_FRACTION * size * 1.001  # the leading edge's teeth are cut
    labels = [t.get_text() for t in seen[-1].get_legend().get_texts()]
    assert any(f"clipped at {DEFAULT_CLIP:g} × the automatic length" in t for t in labels)
    assert main(["plot", str(path), "--no-clip", "-o", str(tmp_path / "b.png"), "-q"]) == 0
    assert _comb_lengths(seen[-1]).max() > 2 * DEFAULT_CLIP * plot.COMB_FRACTION * size  # they run off in full
    assert main(["plot", str(path), "--no-clip", "--clip", "2", "-o", str(tmp_path / "c.png"), "-q"]) == 2


def test_knot_dots_are_thinned_on_a_curve_with_many_knots():
    curve = ellipse(n=200)
    ax = plot_curve(curve, Figure().subplots(), comb=None)
    (dots,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("knots R(tᵢ)")]
    knots = curve.evaluate(curve.breakpoints)
    xy = np.c_[dots.get_xdata(), dots.get_ydata()]
    assert len(xy) <= KNOT_DOTS_MAX + 1 and len(xy) > 20
    assert np.all(np.min(np.linalg.norm(xy[:, None] - knots[None], axis=2), axis=1) < 1e-9)  # real knots
    assert f"of {len(knots)})" in dots.get_label()
    ax = plot_curve(curve, Figure().subplots(), comb=None, knots="all")
    (dots,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("knots R(tᵢ)")]
    assert len(dots.get_xdata()) == len(knots)
    ax = plot_distribution(curve, ax=Figure().subplots())
    assert len(lines_of(ax)[next(k for k in lines_of(ax) if k.startswith("κ at knots"))].get_xdata()) <= KNOT_DOTS_MAX + 1


def test_svg_comb_scale_is_robust_on_an_airfoil():
    from fairspline.io.svg import svg_document

    curve = e387_curve()
    text = svg_document(curve, comb=True)
    teeth = []
    for cls in ("comb", "comb-clipped"):
        m = re.search(rf'class="{cls}" d="([^"]*)"', text)
        if m:
            teeth.append(np.array(re.findall(r"M (\S+) (\S+) L (\S+) (\S+)", m.group(1)), dtype=float))
    segs = np.concatenate(teeth)
    length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    mid = (segs[:, 0] > 0.3) & (segs[:, 0] < 0.7)  # mid-chord stations (x is not flipped)
    kappa_mid = np.abs(fs.curvature(curve, np.linspace(*curve.domain, 20001)))
    assert kappa_mid.max() > 100 * np.median(kappa_mid)  # a real leading-edge spike
    assert np.median(length[mid]) >= 0.03 * length.max()
    assert 'class="comb-clipped"' in text


def test_notebook_figures_are_png_and_leave_no_figure_open():
    import io

    import matplotlib.pyplot as plt
    from matplotlib.image import imread

    before = plt.get_fignums()
    x = np.linspace(0, 10, 11)
    fit = fs.interpolate(np.c_[x, np.sin(x / 3)])
    faired = fs.fair(fit.curve, tolerance=0.01)
    for obj in (fit.curve, fit, faired):
        png = obj._repr_png_()
        assert isinstance(png, bytes) and png.startswith(b"\x89PNG\r\n\x1a\n")
        h, w = imread(io.BytesIO(png)).shape[:2]
        assert 200 <= h < w <= 1000  # a small, wide figure
    assert plt.get_fignums() == before

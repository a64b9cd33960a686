"""``fairspline demo --out DIR``: figures, index.html and report.json with real content."""

import json
import re

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.image import imread

from fairspline import demo
from fairspline.cli import main
from fairspline.demo._common import prepare, shared_legend, shared_scales

# Table 1 of the paper: (points with gradients, control points, system, solution, passes)
TABLE1 = [
    (2, 6, "underdetermined", "exact", "thru"),
    (3, 7, "underdetermined", "exact", "thru"),
    (4, 8, "determined", "exact", "thru"),
    (5, 9, "overdetermined", "approximation", "close"),
    (6, 10, "overdetermined", "approximation", "close"),
    (7, 11, "overdetermined", "approximation", "close"),
    (8, 12, "overdetermined", "approximation", "close"),
]


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    code = main(["demo", "--out", str(out), "-q"])
    assert code == 0
    return out, None


def test_demo_writes_every_figure_as_a_real_image(demo_dir):
    out = demo_dir[0]
    report = json.loads((out / "report.json").read_text())
    files = [f["file"] for f in report["figures"]]
    for name in ["fig01_curve.png", "fig02_modified.png", "fig05_fillets.png", "fig07_underdetermined.png",
                 "fig08_overdetermined.png", "fig10_generation.png", "fig11_distributions.png", "fig12_modified.png",
                 "fig13_modified_distributions.png", "fig14_radius_vs_original.png"]:
        assert name in files
    for name in files:
        img = imread(out / name)
        assert img.shape[0] > 300 and img.shape[1] > 600, name
        assert np.mean(np.any(img[..., :3] < 0.9, axis=2)) > 0.02, name  # not blank


def test_report_has_table1_exactly_as_the_paper(demo_dir):
    report = json.loads((demo_dir[0] / "report.json").read_text())
    assert report["format"] == "fairspline.demo" and report["version"] == 1
    rows = [(r["points_with_gradients"], r["control_points"], r["system"], r["solution"], r["passes"]) for r in report["table1"]]
    assert rows == TABLE1
    for r in report["table1"]:
        if r["passes"] == "thru":
            assert r["max_position_error"] < 1e-9
        else:
            assert r["max_position_error"] > 1e-9


def test_report_has_section5_metrics_and_fairing_results(demo_dir):
    ex = json.loads((demo_dir[0] / "report.json").read_text())["examples"]
    for name in ["logspiral", "fillet7", "fillet7_wide", "fillet5", "arch3", "arch5", "arch6_a", "arch6_b", "arch6_c",
                 "scurve", "closed_profile"]:
        g = ex[name]["generation"]
        for key in ["max_position_error", "mean_position_error", "max_direction_error_deg", "mean_direction_error_deg", "perimeter"]:
            assert key in g, (name, key)
        assert g["perimeter"] > 0
    assert ex["arch3"]["generation"]["system"] == "underdetermined"
    assert ex["arch5"]["generation"]["system"] == "overdetermined"
    assert ex["arch6_c"]["generation"]["passes_through"] is False
    # the fillets of Fig. 5 use the paper's placements
    assert ex["fillet7"]["method"].endswith("[0, 2, 4, 6] (Eq. 15)")
    assert ex["fillet5"]["method"].endswith("[0, 1, 3, 4] (Eq. 15)")
    # every modified curve gets much closer to its target than the curve it started from
    for name in ["logspiral", "arch6_a", "arch6_b", "arch6_c", "scurve"]:
        f = ex[name]["fairing"]
        assert f["rms_relative_error"] < 0.01 and f["rms_relative_error"] < 0.2 * f["initial_rms_relative_error"], name
    # Figs. 1-2: the modified spiral has a monotone curvature (no interior extremum left) and a
    # much smaller curvature variation energy
    before, after = ex["logspiral"]["analysis_before"], ex["logspiral"]["analysis_after"]
    assert before["n_curvature_extrema"] >= 3 and after["n_curvature_extrema"] == 0
    assert after["curvature_variation_energy"] < 0.1 * before["curvature_variation_energy"]
    # one quadratic target for all three curves (Figs. 12-14)
    targets = [ex[f"arch6_{x}"]["fairing"]["target"] for x in "abc"]
    assert targets[0] == targets[1] == targets[2] and len(targets[0]["coefficients"]) == 3


def test_index_html_shows_every_figure_with_a_caption_and_table1(demo_dir):
    out = demo_dir[0]
    page = (out / "index.html").read_text()
    report = json.loads((out / "report.json").read_text())
    for f in report["figures"]:
        assert f"<img src='{f['file']}'" in page
    assert page.count("<figcaption>") == len(report["figures"])
    assert page.index("<h2 id='table1'>Table 1</h2>") > page.index("fig08_overdetermined.png")
    # a table of contents whose every link lands on a heading of the page
    links = re.findall(r"<li><a href='#([\w-]+)'>", page)
    assert len(links) >= 6 and "table1" in links and "metrics" in links
    for name in links:
        assert f"<h2 id='{name}'>" in page, name
    rows = re.findall(r"<tr(?: class='det')?><td>(\d)</td><td>(\d+)</td><td>(\w+)</td><td>(\w+)</td><td>(\w+)</td>", page)
    assert [(int(a), int(b), c, d, e) for a, b, c, d, e in rows] == TABLE1


def test_demo_reuses_its_own_directory_but_not_a_foreign_one(demo_dir, tmp_path, capsys):
    prepare(demo_dir[0], force=False)  # an earlier demo: accepted
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    assert main(["demo", "--out", str(foreign)]) == 2
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1
    assert (foreign / "thesis.tex").read_text() == "precious" and len(list(foreign.iterdir())) == 1


def test_bundled_data_files_are_readable():
    for name in demo.EXAMPLES:
        ps = demo.load_points(name)
        assert len(ps.points) >= 3
    assert demo.load_points("closed_profile.csv").closed is True
    assert demo.load_points("arch6.json").has_all_gradients
    P, d = demo.arch_points(6)
    assert np.allclose(demo.load_points("arch6.json").points, P)
    with pytest.raises(ValueError, match="name must be one of"):
        demo.data_path("nope.csv")


def test_demo_data_copies_the_bundled_points_once_and_never_over_other_files(tmp_path, capsys):
    from fairspline.cli import main
    from fairspline.demo import EXAMPLES, data_path

    assert main(["demo", "--data", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(EXAMPLES)
    assert (tmp_path / "logspiral.csv").read_bytes() == data_path("logspiral.csv").read_bytes()
    assert main(["demo", "--data", str(tmp_path)]) == 0  # the same files again: nothing to do
    (tmp_path / "arch5.csv").write_text("x,y\n0,0\n1,1\n")  # the user's own file of that name
    capsys.readouterr()
    assert main(["demo", "--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "arch5.csv" in err and "--force" in err
    assert (tmp_path / "arch5.csv").read_text() == "x,y\n0,0\n1,1\n"
    assert main(["demo", "--data", str(tmp_path), "--force"]) == 0
    assert (tmp_path / "arch5.csv").read_bytes() == data_path("arch5.csv").read_bytes()
    assert main(["demo", "--data", str(tmp_path / "missing")]) == 2


def test_multi_panel_figures_share_one_scale_and_one_legend_outside_the_panels():
    """Panels meant to be compared (Figs. 5, 10, 12) draw their combs to one scale, so the one
    legend below the figure states the scale of every panel and covers no data."""
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    from fairspline import fit, interpolate
    from fairspline.geometry import curve_extent
    from fairspline.plot import COMB_FRACTION, plot_curve

    ps = demo.load_points("arch6.json")
    g = [ps.gradient_dict[i] for i in range(len(ps.points))]
    curves = [interpolate(ps.points, parametrization="uniform").curve, fit(ps.points, g, parametrization="uniform").curve]
    scales = shared_scales(curves)
    fig = Figure(layout="constrained")
    axes = fig.subplots(1, 2)
    lengths = []
    for ax, c in zip(axes, curves):
        plot_curve(c, ax, comb="curvature", legend=ax is axes[0], **scales)
        (comb,) = [x for x in ax.collections if isinstance(x, LineCollection)]
        seg = np.asarray(comb.get_segments())
        lengths.append(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).max() / curve_extent(c))
    # one scale, and it is the one that fits the larger comb: no panel's lines exceed the fraction
    assert max(lengths) == pytest.approx(COMB_FRACTION, rel=0.35) and all(x <= 1.35 * COMB_FRACTION for x in lengths)
    shared_legend(fig, axes[0])
    assert axes[0].get_legend() is None and len(fig.legends) == 1
    assert any(f"{scales['scale']:.3g} × κ" in t.get_text() for t in fig.legends[0].get_texts())


def test_demo_checks_its_extras_before_the_first_step(tmp_path, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # "import matplotlib" now fails
    out = tmp_path / "out"
    assert main(["demo", "--out", str(out)]) != 0
    err = capsys.readouterr().err
    assert "matplotlib" in err and "[1/" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_demo_writes_the_added_figures(demo_dir):
    files = [f["file"] for f in json.loads((demo_dir[0] / "report.json").read_text())["figures"]]
    for name in ["fig05b_clean_fillet.png", "fig09_smoothing.png", "table1_section5.png",
                 "fig_real_airfoil_e387.png", "fig_real_glyph_S.png"]:
        assert name in files


def test_fig5_pair_shows_the_four_gradient_ringing_and_a_clean_fillet(demo_dir):
    ex = json.loads((demo_dir[0] / "report.json").read_text())["examples"]
    assert ex["fillet7"]["analysis"]["n_inflections"] == 6
    clean = ex["fillet7_faired"]
    assert clean["analysis_before"]["n_inflections"] == 6 and clean["end_curvature_over_fillet"] > 2
    assert clean["analysis_after"]["n_inflections"] == 0 and clean["analysis_after"]["n_curvature_extrema"] == 1


def test_fig8_direction_error_is_visible(demo_dir):
    report = json.loads((demo_dir[0] / "report.json").read_text())
    arch5 = report["examples"]["arch5"]
    assert arch5["direction_error_at_p2_deg"] > 2  # degrees, not 1e-4
    assert arch5["generation"]["max_direction_error_deg"] == pytest.approx(arch5["direction_error_at_p2_deg"], rel=1e-6)
    caption = next(f["caption"] for f in report["figures"] if f["file"] == "fig08_overdetermined.png")
    assert f"{arch5['direction_error_at_p2_deg']:.2g}°" in caption


def test_table1_reproduces_the_papers_behaviour_and_prints_its_numbers(demo_dir):
    out = demo_dir[0]
    report = json.loads((out / "report.json").read_text())
    over = [r for r in report["table1"] if r["system"] == "overdetermined"]
    assert [r["points_with_gradients"] for r in over] == [5, 6, 7, 8]
    for key in ["max_position_error", "mean_position_error", "max_direction_error_deg", "mean_direction_error_deg"]:
        worse = [r["inconsistent"][key] for r in over]
        assert all(b > a for a, b in zip(worse, worse[1:])), key  # the approximation worsens as m grows
        assert all(r["exact_gradients"][key] < 1e-3 for r in over), key  # consistent equations: nearly exact
    page = (out / "index.html").read_text()
    section5 = page[page.index("<table id='section5'>"):]
    for text in ["0.2709", "0.1081", "0.02814", "0.01292", "244.39814", "not published"]:
        assert text in page, text
    assert section5.index("0.2709") < section5.index("</table>")


def test_fig9_smoothed_target_keeps_the_cap_out_of_natural_ends_and_the_fair_converges(demo_dir):
    ex = json.loads((demo_dir[0] / "report.json").read_text())["examples"]["logspiral_smoothed"]
    assert ex["capped_end_stations"] >= 1
    # g1 once: the target's end radii are the curve's last live radii, far below the cap
    assert ex["g1_once_end_radii"] == pytest.approx(ex["live_end_radii"], rel=1e-9)
    assert max(ex["g1_once_end_radii"]) < 0.6 * ex["radius_limit"]
    f = ex["fairing"]
    assert f["status"] == "converged" and f["rms_relative_error"] < 1e-4
    assert ex["analysis_before"]["n_curvature_extrema"] >= 3 and ex["analysis_after"]["n_curvature_extrema"] == 1


def test_smoothed_radius_target_on_natural_ends_fairs_to_convergence():
    from fairspline import fair, interpolate, profile
    from fairspline import targets as T

    spiral = interpolate(demo.load_points("logspiral.csv").points, parametrization="uniform").curve  # natural ends: kappa = 0 there
    prof = profile(spiral, T.DEFAULT_SAMPLES)
    live = np.flatnonzero(~prof.capped)
    assert prof.capped[0] and prof.capped[-1]
    once = T.smoothed(spiral, 3, 1)
    ends = [float(once.radius(0.0)), float(once.radius(1.0))]
    assert ends == pytest.approx([prof.radius[live[0]], prof.radius[live[-1]]], rel=1e-9)
    res = fair(spiral, once)
    assert res.status == "converged" and res.iterations < 100 and res.rms_relative_error < 1e-2


def test_fig12a_reaches_the_target_with_one_curvature_extremum(demo_dir):
    report = json.loads((demo_dir[0] / "report.json").read_text())
    a = report["examples"]["arch6_a"]
    assert a["fairing"]["rms_relative_error"] <= 1e-4 and a["analysis_after"]["n_curvature_extrema"] <= 1
    # started directly it stops in a local minimum: the caption gives that measured reason
    direct = a["fairing"]["direct"]
    assert direct["rms_relative_error"] > 1e-3 and direct["n_curvature_extrema"] > 1
    caption = next(f["caption"] for f in report["figures"] if f["file"] == "fig12_modified.png")
    assert "local minimum" in caption and f"{direct['n_curvature_extrema']} curvature extrema" in caption


def test_real_curves_are_faired_within_their_tolerance(demo_dir):
    report = json.loads((demo_dir[0] / "report.json").read_text())
    for key in ["airfoil_e387", "glyph_S"]:
        f = report["examples"][key]["fairing"]
        assert 0 < f["max_deviation"] <= f["tolerance"] * (1 + 1e-9), key
        assert f["extrema_after"] < f["extrema_before"] and f["inflections_after"] <= f["inflections_before"], key
        caption = next(x["caption"] for x in report["figures"] if x["file"] == f"fig_real_{key}.png")
        assert f"{f['extrema_before']} → {f['extrema_after']}" in caption
        assert f"{f['inflections_before']} → {f['inflections_after']}" in caption


def test_max_deviation_is_the_librarys_two_sided_curve_distance(demo_dir):
    """report.json's ``max_deviation`` is what the name means everywhere else in fairspline
    (FairingResult.max_deviation, SPEC §6): fs.analysis.deviation between the curves, not the
    distance at equal parameters, which is larger when the fair slides the curve along itself."""
    from fairspline import fair, interpolate
    from fairspline import targets as T
    from fairspline.analysis import deviation

    ex = json.loads((demo_dir[0] / "report.json").read_text())["examples"]
    ps = demo.load_points("fillet7.csv")
    before = interpolate(ps.points, gradients=ps.gradient_dict, parametrization="uniform").curve
    after = fair(before, T.smoothed(before, 9, 100, space="curvature"), ends="G1").curve
    assert ex["fillet7_faired"]["max_deviation"] == deviation(after, before)
    # never more than the distance at equal parameters (up to the 400-point sampling of it); with
    # G1 ends keeping R' this fair barely slides the curve along itself, so the two are close here
    t = np.linspace(*before.domain, 400)
    assert deviation(after, before) <= np.linalg.norm(after.evaluate(t) - before.evaluate(t), axis=1).max() * (1 + 1e-5)
    for x in "abc":
        f = ex[f"arch6_{x}"]["fairing"]
        assert 0 < f["max_deviation"] < f["paper_ends"]["max_deviation"], x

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
    demo._prepare(demo_dir[0], force=False)  # an earlier demo: accepted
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
    curves = [interpolate(ps.points).curve, fit(ps.points, g).curve]
    scales = demo._shared_scales(curves)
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
    demo._shared_legend(fig, axes[0])
    assert axes[0].get_legend() is None and len(fig.legends) == 1
    assert any(f"{scales['scale']:.3g} × κ" in t.get_text() for t in fig.legends[0].get_texts())

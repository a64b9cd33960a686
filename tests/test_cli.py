"""The ``fairspline`` command line, in-process through ``main([...])`` (SPEC.md §9)."""

import io
import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from cli_helpers import one_line_error, run
from scipy.interpolate import make_interp_spline
from scipy.spatial import cKDTree

from fairspline import BSpline
from fairspline.cli import main
from fairspline.io import json_

from reference import hausdorff

COMMANDS = ["interpolate", "fit", "analyze", "target", "fair", "plot", "export", "import", "demo", "serve"]

POINTS = np.array([[0, 0], [3, 2], [7, 3], [12, 3.5], [16, 2], [19, -1], [21, -5.0]])


@pytest.fixture
def points_csv(tmp_path):
    p = tmp_path / "points.csv"
    p.write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in POINTS))
    return p


@pytest.fixture
def curve_json(tmp_path, points_csv, capsys):
    out = tmp_path / "curve.json"
    assert run(capsys, "interpolate", str(points_csv), "-o", str(out))[0] == 0
    return out


# ---------------------------------------------------------------------- general
def test_version_and_help_on_every_command(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.startswith("fairspline ")
    for cmd in COMMANDS:
        code, out, _ = run(capsys, cmd, "--help")
        assert code == 0, cmd
        assert "examples" in out and f"\n  fairspline {cmd} " in out, cmd


def test_no_command_and_unknown_command(capsys):
    code, _, err = run(capsys)
    assert code == 2 and "interpolate" in err
    one_line_error(*run(capsys, "frobnicate")[::2], "COMMAND must be one of interpolate,", "got 'frobnicate'")


# ---------------------------------------------------------------------- interpolate / fit
def test_interpolate_matches_scipy_natural_quintic(capsys, points_csv, tmp_path):
    out = tmp_path / "c.json"
    code, _, err = run(capsys, "interpolate", str(points_csv), "-o", str(out))
    assert code == 0 and "determined" in err
    doc = json.loads(out.read_text())
    assert doc["format"] == "fairspline.curve" and doc["meta"]["system"] == "determined"
    curve = json_.read_curve_json(out)
    # chord-length knots by default: scipy with x = the cumulative chord length
    x = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(POINTS, axis=0), axis=1))]
    ref = make_interp_spline(x, POINTS, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    t = np.linspace(0, x[-1], 57)
    assert np.allclose(curve.evaluate(t), ref(t), atol=1e-9)
    # the paper's uniform knots by name: scipy with x = the point index
    code, _, err = run(capsys, "interpolate", str(points_csv), "--parametrization", "uniform", "-o", str(tmp_path / "u.json"))
    ref = make_interp_spline(np.arange(len(POINTS)), POINTS, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    t = np.linspace(0, len(POINTS) - 1, 57)
    assert code == 0 and np.allclose(json_.read_curve_json(tmp_path / "u.json").evaluate(t), ref(t), atol=1e-9)


def test_interpolate_with_gradient_vectors_from_options(capsys, points_csv, tmp_path):
    out = tmp_path / "g.json"
    grads = {0: (3, 2), 1: (4, 1), 5: (2, -4), 6: (1, -4)}
    opts = [f"--gradient-vector={i}:{dx},{dy}" for i, (dx, dy) in grads.items()]
    code, _, err = run(capsys, "interpolate", str(points_csv), *opts, "--parametrization", "uniform", "-o", str(out))
    assert code == 0, err
    curve = json_.read_curve_json(out)
    for i, d in grads.items():  # Eq. (15): the gradient is dR/dt at the point, used exactly
        assert np.allclose(curve.evaluate(float(i), 1), d, atol=1e-9)
    assert np.allclose(curve.evaluate(np.arange(7.0)), POINTS, atol=1e-9)


def test_unit_gradients_are_directions_and_vectors_get_a_warning(capsys, tmp_path):
    # unit directions at points about 30-50 units apart: as directions the lengths come from the
    # magnitude rule; as exact dR/dt they are 30x too short, and the CLI says so in its own words
    points_csv = tmp_path / "p.csv"
    points_csv.write_text("x,y\n" + "".join(f"{10 * x},{10 * y}\n" for x, y in POINTS))
    unit = {0: (1, 0), 1: (1, 0), 5: (0.6, -0.8), 6: (0.2, -0.98)}
    as_dirs = [f"--gradient={i}:{dx},{dy}" for i, (dx, dy) in unit.items()]
    code, _, err = run(capsys, "interpolate", str(points_csv), *as_dirs, "--parametrization", "uniform", "-o", str(tmp_path / "d.json"))
    assert code == 0 and "warning" not in err, err
    curve = json_.read_curve_json(tmp_path / "d.json")
    for i, d in unit.items():
        d1 = curve.evaluate(float(i), 1)
        assert np.isclose(d1[0] * d[1] - d1[1] * d[0], 0.0, atol=1e-9 * np.linalg.norm(d1)) and d1 @ d > 0  # the direction
        assert np.linalg.norm(d1) > 15  # its length from the rule, not 1
    as_vecs = [f"--gradient-vector={i}:{dx},{dy}" for i, (dx, dy) in unit.items()]
    code, _, err = run(capsys, "interpolate", str(points_csv), *as_vecs, "--parametrization", "uniform", "-o", str(tmp_path / "v.json"))
    assert code == 0
    lines = [line for line in err.splitlines() if "warning" in line]
    assert len(lines) == 1 and "times the local point spacing" in lines[0] and "--gradient I:DX,DY" in lines[0]
    assert "Gradient(" not in err


def test_interpolate_stdin_to_stdout(capsys, monkeypatch):
    doc = {"format": "fairspline.points", "version": 1, "points": POINTS.tolist()}
    monkeypatch.setattr("sys.stdin", io.StringIO(json.dumps(doc)))
    code, out, _ = run(capsys, "interpolate", "-", "-q")
    assert code == 0
    curve = json_.curve_from_dict(json.loads(out))
    chords = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(POINTS, axis=0), axis=1))]
    assert np.allclose(curve.evaluate(chords), POINTS, atol=1e-9)
    monkeypatch.setattr("sys.stdin", io.StringIO("x,y\n0,0\n1,1\n2,0\n"))
    code, out, _ = run(capsys, "interpolate", "-", "--closed", "-q")
    assert code == 0 and json.loads(out)["closed"] is True


def _arch_csv(tmp_path, m):
    """Points and exact gradients of R(t) = (h t, 30 sin(pi h t / 200)), t = 0 .. m - 1: the file
    names the uniform knots (t = point index) its gradients are dR/dt for."""
    h = 200 / (m - 1)
    t = np.arange(m)
    P = np.c_[h * t, 30 * np.sin(np.pi * h * t / 200)]
    d = np.c_[np.full(m, h), 30 * np.pi * h / 200 * np.cos(np.pi * h * t / 200)]
    p = tmp_path / f"arch{m}.csv"
    p.write_text("# fairspline.points parametrization=uniform\nx,y,dx,dy\n"
                 + "".join(f"{a},{b},{c},{e}\n" for (a, b), (c, e) in zip(P, d)))
    return p, P, d


@pytest.mark.parametrize("m, system", [(3, "underdetermined"), (4, "determined"), (6, "overdetermined")])
def test_fit_reports_table1_system(capsys, tmp_path, m, system):
    path, P, d = _arch_csv(tmp_path, m)
    out = tmp_path / "f.json"
    code, _, err = run(capsys, "fit", str(path), "-o", str(out))
    assert code == 0 and system in err
    meta = json.loads(out.read_text())["meta"]
    assert meta["system"] == system
    curve = json_.read_curve_json(out)
    assert curve.n_control_points == m + 4  # Table 1, column (II)
    gap = np.abs(curve.evaluate(np.arange(float(m))) - P).max()
    if m <= 4:
        assert gap < 1e-8 and meta["exact"] is True
    else:  # passes close, not through
        assert 1e-8 < gap < 2.0 and meta["exact"] is False


def test_fit_needs_every_gradient(capsys, points_csv, tmp_path):
    one_line_error(*run(capsys, "fit", str(points_csv), "-o", str(tmp_path / "x.json"))[::2], "must all have a gradient")
    assert not (tmp_path / "x.json").exists()


# ---------------------------------------------------------------------- bad input, shared by every command
def test_missing_file(capsys, tmp_path):
    for cmd in ["interpolate", "fit", "analyze", "target", "fair", "plot", "export", "import"]:
        extra = {"target": ["--arc", "5"], "fair": ["--arc", "5"], "export": ["--to", "json"], "plot": []}.get(cmd, [])
        out = str(tmp_path / ("o.png" if cmd == "plot" else "o.json"))
        code, _, err = run(capsys, cmd, str(tmp_path / "nope.json"), *extra, "-o", out)
        one_line_error(code, err, "nope.json")


def test_malformed_json_and_wrong_format(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "fairspline.curve", "version": 1, "degree": ')
    one_line_error(*run(capsys, "plot", str(bad), "-o", str(tmp_path / "x.png"))[::2], "bad.json", "valid JSON")
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"format": "fairspline.points", "version": 1, "points": [[0, 0]]}))
    one_line_error(*run(capsys, "analyze", str(wrong))[::2], "format must be 'fairspline.curve'")
    future = tmp_path / "future.json"
    future.write_text(json.dumps({"format": "fairspline.points", "version": 7, "points": [[0, 0], [1, 1]]}))
    one_line_error(*run(capsys, "interpolate", str(future))[::2], "version must be 1 (this fairspline reads version 1)")


def test_nan_in_points(capsys, tmp_path):
    p = tmp_path / "nan.csv"
    p.write_text("x,y\n0,0\n1,nan\n2,0\n")
    one_line_error(*run(capsys, "interpolate", str(p))[::2], "nan.csv", "y must be finite")
    q = tmp_path / "nan.json"
    q.write_text('{"format": "fairspline.points", "version": 1, "points": [[0, 0], [NaN, 1]]}')
    one_line_error(*run(capsys, "interpolate", str(q))[::2], "finite")


def test_wrong_format_name_and_bad_values(capsys, curve_json, tmp_path):
    one_line_error(*run(capsys, "export", str(curve_json), "--to", "stl", "-o", str(tmp_path / "x.stl"))[::2], "--to must be one of json, step, iges, dxf, 3dm, svg; got 'stl'")
    one_line_error(*run(capsys, "plot", str(curve_json), "-o", str(tmp_path / "x.gif"))[::2], ".png, .svg or .pdf")
    one_line_error(*run(capsys, "interpolate", str(curve_json), "--gradient", "zero:1,0")[::2], "I:DX,DY")
    one_line_error(*run(capsys, "target", str(curve_json), "--polynomial", "7")[::2], "--polynomial must be 1, 2 or 3", "got '7'")
    one_line_error(*run(capsys, "serve", "--port", "http")[::2], "--port must be an integer from 1 to 65535; got 'http'")


def test_no_overwrite_without_force(capsys, points_csv, curve_json):
    before = curve_json.read_text()
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--closed", "-o", str(curve_json))[::2], "--force")
    assert curve_json.read_text() == before
    assert run(capsys, "interpolate", str(points_csv), "--closed", "-o", str(curve_json), "--force")[0] == 0
    assert curve_json.read_text() != before


def test_debug_shows_traceback(capsys, tmp_path):
    code, _, err = run(capsys, "--debug", "analyze", str(tmp_path / "nope.json"))
    assert code == 2 and "Traceback" in err and "FileNotFoundError" in err


# ---------------------------------------------------------------------- target / fair / plot
def test_target_commands(capsys, curve_json, tmp_path):
    out = tmp_path / "t.json"
    assert run(capsys, "target", str(curve_json), "--arc", "12.5", "-o", str(out))[0] == 0
    doc = json.loads(out.read_text())
    assert doc["format"] == "fairspline.target" and doc["kind"] == "arc"
    t = json_.read_target_json(out)
    assert np.allclose(t.radius(np.linspace(0, 1, 5)), 12.5)
    code, stdout, _ = run(capsys, "target", str(curve_json), "--polynomial", "2", "--space", "curvature", "-q")
    assert code == 0 and json.loads(stdout)["kind"] == "polynomial"
    code, stdout, _ = run(capsys, "target", str(curve_json), "--coefficients", "0.1", "-0.05", "--space", "curvature", "-q")
    assert np.allclose(json_.target_from_dict(json.loads(stdout)).curvature([0.0, 1.0]), [0.1, 0.05])
    one_line_error(*run(capsys, "target", str(curve_json))[::2], "one of --polynomial, --coefficients, --smooth", "must be given; got none")


def test_fair_rejects_missing_or_double_target(capsys, curve_json, tmp_path):
    one_line_error(*run(capsys, "fair", str(curve_json))[::2], "must have a target")
    t = tmp_path / "t.json"
    run(capsys, "target", str(curve_json), "--arc", "9", "-o", str(t))
    one_line_error(*run(capsys, "fair", str(curve_json), "--target", str(t), "--arc", "9")[::2], "must not be combined")


def test_fair_progress_bar_only_when_asked_or_on_a_terminal(capsys, tmp_path):
    # a smooth arc-like curve faired toward a constant radius
    ang = np.linspace(0.3, 2.0, 8)
    p = tmp_path / "arc.csv"
    p.write_text("x,y\n" + "".join(f"{20 * np.cos(a)},{20 * np.sin(a)}\n" for a in ang))
    c = tmp_path / "c.json"
    run(capsys, "interpolate", str(p), "-o", str(c))
    code, _, err = run(capsys, "fair", str(c), "--arc", "20", "--max-iterations", "5", "-o", str(tmp_path / "f.json"))
    # stderr is not a terminal: the summary only (the run's line, what moved and changed, and a
    # warning line if the result added curvature extrema)
    assert code == 0 and "fair [" not in err and err.count("\n") == 2 + ("\nfair: warning: " in err) and "moved at most" in err
    code, _, err = run(capsys, "fair", str(c), "--arc", "20", "--max-iterations", "5", "--progress", "always", "-o", "-", "-q")
    assert code == 0 and "fair [" in err and "iteration 1/5" in err and "rms" in err


def test_plot_png_to_stdout_and_svg(capsys, curve_json, tmp_path, monkeypatch):
    buf = io.BytesIO()

    class Out:
        buffer = buf

        def write(self, s):
            pass

        def flush(self):
            pass

    monkeypatch.setattr("sys.stdout", Out())
    assert main(["plot", str(curve_json), "-o", "-"]) == 0
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"
    monkeypatch.undo()
    svg = tmp_path / "c.svg"
    pts = tmp_path / "p.csv"
    pts.write_text("x,y,dx,dy\n0,0,3,2\n7,3,,\n21,-5,1,-4\n")
    code, _, err = run(capsys, "plot", str(curve_json), "--comb", "radius", "--distribution", "radius", "--points", str(pts),
                       "--derivative", "-o", str(svg))
    assert code == 0, err
    text = svg.read_text()
    assert "<svg" in text and "radius plot" in text and "given gradients" in text


# ---------------------------------------------------------------------- export / import
def test_export_and_import_round_trip(capsys, curve_json, tmp_path):
    original = json_.read_curve_json(curve_json)
    dxf = tmp_path / "c.dxf"
    code, _, err = run(capsys, "export", str(curve_json), "--to", "dxf", "-o", str(dxf))
    assert code == 0, err
    back = tmp_path / "back.json"
    code, _, err = run(capsys, "import", str(dxf), "-o", str(back))
    assert code == 0, err
    imported = json_.read_curve_json(back)
    t = np.linspace(*original.domain, 41)
    assert np.allclose(imported.evaluate(t), original.evaluate(t), atol=1e-9)
    svg = tmp_path / "c.svg"
    assert run(capsys, "export", str(curve_json), "--to", "svg", "--comb", "-o", str(svg))[0] == 0
    assert "<svg" in svg.read_text()
    one_line_error(*run(capsys, "export", str(curve_json), "--to", "dxf", "-o", str(dxf))[::2], "--force")
    fewest = tmp_path / "fewest.svg"
    assert run(capsys, "export", str(curve_json), "--fewest", "--tolerance", "0.01", "-o", str(fewest))[0] == 0
    assert "data-max-deviation" in fewest.read_text()
    one_line_error(*run(capsys, "export", str(curve_json), "--fewest", "-o", str(tmp_path / "x.dxf"))[::2], "--fewest")
    assert not (tmp_path / "x.dxf").exists()
    cubic = tmp_path / "cubic.json"
    code, _, err = run(capsys, "export", str(curve_json), "--degree", "3", "--tolerance", "0.001", "-o", str(cubic))
    assert code == 0, err
    reduced = json_.read_curve_json(cubic)
    assert reduced.degree == 3
    dense = original.evaluate(np.linspace(*original.domain, 4001))
    assert cKDTree(reduced.evaluate(np.linspace(*reduced.domain, 40001))).query(dense)[0].max() <= 0.001 * 1.01
    one_line_error(*run(capsys, "export", str(curve_json), "--degree", "3", "-o", str(tmp_path / "y.svg"))[::2], "--degree")


# ---------------------------------------------------------------------- analyze
def test_analyze_table_and_json(capsys, tmp_path):
    x = np.linspace(0, 120, 10)
    p = tmp_path / "s.csv"
    p.write_text("x,y\n" + "".join(f"{a},{25 * np.tanh((a - 60) / 25)}\n" for a in x))
    c = tmp_path / "s.json"
    run(capsys, "interpolate", str(p), "-o", str(c))
    curve = json_.read_curve_json(c)
    # independent oracles: a dense polyline for the perimeter, sign changes of kappa for inflections
    t = np.linspace(*curve.domain, 200001)
    pts = curve.evaluate(t)
    length = np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    d1, d2 = curve.evaluate(t, 1), curve.evaluate(t, 2)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    inner = cross[100:-100]  # natural ends: kappa = 0 exactly at the ends is no inflection
    n_infl = int(np.sum(np.sign(inner[1:]) != np.sign(inner[:-1])))
    assert n_infl == 1

    code, out, _ = run(capsys, "analyze", str(c))
    assert code == 0
    rows = dict(line.split("  ", 1) for line in out.splitlines())
    assert float(rows["perimeter (arc length)"].strip()) == pytest.approx(length, rel=1e-6)
    assert rows["inflections"].strip().startswith("1 at s = ")

    code, out, _ = run(capsys, "analyze", str(c), "--json")
    d = json.loads(out)
    assert d["perimeter"] == pytest.approx(length, rel=1e-8)
    assert d["n_inflections"] == 1 and len(d["inflections_s"]) == 1
    assert d["max_curvature"] == pytest.approx(np.max(cross / np.linalg.norm(d1, axis=1) ** 3), rel=1e-6)
    one_line_error(*run(capsys, "analyze", str(c), "--radius-limit", "-3")[::2], "--radius-limit must be a finite number > 0; got '-3'")


def test_progress_auto_waits_one_second_and_needs_a_terminal():
    import os

    from fairspline.cli._shared import Progress as _Progress
    from fairspline.fairing import IterationInfo

    info = IterationInfo(iteration=3, cost=1e-4, rms_relative_error=0.0123, max_relative_error=0.05, damping=1e-3)
    master, slave = os.openpty()
    with os.fdopen(slave, "w") as tty:
        bar = _Progress(10, "auto", tty)
        bar(info)  # a fast run: nothing is shown
        assert not bar.shown
        bar.start -= 2.0  # the run has now lasted two seconds
        bar(info)
        bar.close()
        text = os.read(master, 4096).decode()
    os.close(master)
    assert "fair [#######" in text and "iteration 3/10" in text and "rms 1.230e-02" in text and "max 5.000e-02" in text
    pipe = io.StringIO()
    quiet = _Progress(10, "auto", pipe)
    quiet.start -= 2.0
    quiet(info)
    assert pipe.getvalue() == ""  # not a terminal: quiet


def test_progress_names_the_coarse_to_fine_start():
    from fairspline.cli._shared import Progress as _Progress
    from fairspline.fairing import IterationInfo

    out = io.StringIO()
    bar = _Progress(10, "always", out)
    bar(IterationInfo(1, 1e-4, 0.0123, 0.05, 1e-9, status="coarse"))
    bar(IterationInfo(2, 1e-5, 0.0023, 0.01, 1e-11))
    first, second = out.getvalue().split("\r")[1:]
    assert "iteration 1/10" in first and "(from a coarser curve)" in first
    assert "iteration 2/10" in second and "coarser" not in second


def test_malformed_and_nan_json_for_every_reading_command(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "fairspline.curve", "version": 1, "knots": [0, 0, 1, 1], "control_points": [[0, NaN], [1, 1]], "degree": 1}')
    trunc = tmp_path / "trunc.json"
    trunc.write_text('{"format": "fairspline.curve", "version": 1, "knots": [0, 0,')
    for cmd in ["interpolate", "fit", "analyze", "target", "fair", "plot", "export", "import"]:
        extra = {"target": ["--arc", "5"], "fair": ["--arc", "5"], "export": ["--to", "json"]}.get(cmd, [])
        out = str(tmp_path / ("o.png" if cmd == "plot" else "o.json"))
        one_line_error(*run(capsys, cmd, str(bad), *extra, "-o", out)[::2], "bad.json", "finite")
        one_line_error(*run(capsys, cmd, str(trunc), *extra, "-o", out)[::2], "trunc.json", "valid JSON")
    target = tmp_path / "t.json"
    target.write_text('{"format": "fairspline.target", "version": 1, "kind": "spline"}')
    curve = tmp_path / "c.json"
    curve.write_text(json.dumps({"format": "fairspline.curve", "version": 1, "degree": 1, "knots": [0, 0, 1, 1],
                                 "control_points": [[0, 0], [1, 1]]}))
    one_line_error(*run(capsys, "fair", str(curve), "--target", str(target))[::2], "t.json", "kind must be one of")


def test_serve_answers_http(tmp_path):
    import socket
    import subprocess
    import sys
    import time
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "fairspline", "serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as r:
                    body = r.read().decode()
                    status = r.status
                break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise
                time.sleep(0.2)
        assert status == 200 and "<html" in body.lower()
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_serve_open_without_a_browser_says_so_with_the_url():
    """``serve --open`` where no browser can be opened (webbrowser.open returns False, as on a
    headless machine): the real server runs, and stderr says so and gives the URL."""
    import queue
    import socket
    import subprocess
    import sys
    import threading
    import time
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = ("import webbrowser, sys; webbrowser.open = lambda *a, **k: False; "
            "from fairspline.cli import main; sys.exit(main(sys.argv[1:]))")
    proc = subprocess.Popen([sys.executable, "-c", code, "serve", "--open", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in proc.stderr], daemon=True).start()
    try:
        deadline = time.monotonic() + 30
        said = ""
        while "browser" not in said and time.monotonic() < deadline:
            try:
                said = lines.get(timeout=0.5)
            except queue.Empty:
                assert proc.poll() is None, proc.stderr
        url = f"http://127.0.0.1:{port}/"
        assert said.startswith("fairspline serve: warning: no web browser could be opened") and url in said, said
        with urllib.request.urlopen(url, timeout=10) as r:  # the URL said is the editor's
            assert r.status == 200
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_interpolate_estimated_gradients_and_magnitude(capsys, points_csv, tmp_path):
    out = tmp_path / "a.json"
    code, _, err = run(capsys, "interpolate", str(points_csv), "--auto-gradients", "--magnitude", "paper", "--parametrization", "uniform",
                       "-o", str(out))
    assert code == 0, err
    meta = json.loads(out.read_text())["meta"]
    assert meta["n_gradients"] == 4 and meta["system"] == "determined"
    curve = json_.read_curve_json(out)
    assert np.allclose(curve.evaluate(np.arange(7.0)), POINTS, atol=1e-9)
    # the paper's magnitude: one third of the distance between the two neighbours of point 1
    assert np.linalg.norm(curve.evaluate(1.0, 1)) == pytest.approx(np.linalg.norm(POINTS[2] - POINTS[0]) / 3, rel=1e-9)
    # an explicit magnitude rescales given directions: |dR/dt| = 2.5 at the four points
    out2 = tmp_path / "b.json"
    opts = ["--gradient=0:1,1", "--gradient=1:1,0", "--gradient=-2:1,-1", "--gradient=-1:0,-1"]
    assert run(capsys, "interpolate", str(points_csv), *opts, "--magnitude", "2.5", "--parametrization", "uniform", "-o", str(out2))[0] == 0
    c2 = json_.read_curve_json(out2)
    for t, d in [(0.0, (1, 1)), (6.0, (0, -1))]:
        v = c2.evaluate(t, 1)
        assert np.linalg.norm(v) == pytest.approx(2.5, rel=1e-9)
        assert np.allclose(v / 2.5, np.array(d) / np.linalg.norm(d), atol=1e-9)
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--auto-gradients", "--gradient=0:1,0")[::2], "must not be combined")


def test_curve_from_stdin(capsys, curve_json, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO(curve_json.read_text()))
    code, out, _ = run(capsys, "analyze", "-", "--json")
    assert code == 0 and json.loads(out)["perimeter"] > 0
    monkeypatch.setattr("sys.stdin", io.StringIO('{"format": "fairspline.curve", "version": 1}'))
    one_line_error(*run(capsys, "analyze", "-")[::2], "<stdin>", "degree must be present")


def test_target_smooth_clothoid_and_log_aesthetic(capsys, curve_json):
    # Eq. (16) iterated many times: "a straight line with no gradient ... an arc" (constant radius)
    code, out, err = run(capsys, "target", str(curve_json), "--smooth", "9", "--iterations", "3000", "--space", "curvature", "-q")
    assert code == 0, err
    t = json_.target_from_dict(json.loads(out))
    k = t.curvature(np.linspace(0, 1, 101))
    assert np.ptp(k) < 0.02 * np.abs(k).mean()
    code, out, _ = run(capsys, "target", str(curve_json), "--clothoid", "0.1", "0.3", "-q")
    t = json_.target_from_dict(json.loads(out))
    assert np.allclose(t.curvature([0.0, 0.25, 1.0]), [0.1, 0.15, 0.3])
    code, out, _ = run(capsys, "target", str(curve_json), "--log-aesthetic", "1", "5", "15", "-q")
    t = json_.target_from_dict(json.loads(out))
    assert np.allclose(t.radius([0.0, 0.5, 1.0]), [5, 10, 15])  # alpha = 1: radius linear in s


def test_target_options_that_would_be_ignored_are_refused(capsys, curve_json):
    one_line_error(*run(capsys, "target", str(curve_json), "--polynomial", "1", "--iterations", "5")[::2], "--iterations must be used with --smooth")
    one_line_error(*run(capsys, "target", str(curve_json), "--arc", "5", "--space", "curvature")[::2], "--space must not be given with --arc")
    one_line_error(*run(capsys, "target", str(curve_json), "--clothoid", "0", "1", "--samples", "50")[::2], "--samples must not be given")


def test_magnitude_without_gradients_is_refused(capsys, points_csv):
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--magnitude", "paper")[::2], "--magnitude must be used with gradients")


def test_fair_tolerance_bounds_the_deviation(capsys, curve_json, tmp_path):
    out = tmp_path / "f.json"
    code, _, err = run(capsys, "fair", str(curve_json), "--polynomial", "1", "--space", "curvature", "--tolerance", "0.25",
                       "--max-iterations", "20", "-o", str(out))
    assert code == 0, err
    a, b = json_.read_curve_json(curve_json), json_.read_curve_json(out)
    # the measured distance between the curves (both ways), not a parametric one
    assert hausdorff(a, b) <= 0.25 * (1 + 1e-6)
    assert not np.allclose(b.control_points, a.control_points)  # it did move


# ---------------------------------------------------------------------- first-time user checks
def test_usage_errors_read_name_must_rule_got_actual(capsys, curve_json, points_csv):
    """argparse's own wording is rewritten, and the prefix is the same as for every other error."""
    cases = [
        (("interpolate",), "fairspline interpolate: error: POINTS must be given"),
        (("interpolate", str(points_csv), "--bogus"), "got unrecognized '--bogus'"),
        (("interpolate", str(points_csv), "-o"), "-o/--output must be followed by a value; got none"),
        (("interpolate", str(points_csv), "--parametrization", "foo"), "--parametrization must be one of chord, uniform, centripetal; got 'foo'"),
        (("target", str(curve_json), "--polynomial", "two"), "--polynomial must be 1, 2 or 3"),
        (("target", str(curve_json), "--smooth", "4"), "window must be one of 3, 5, 7, 9 (Eq. (16) g1 ... g4); got 4"),
        (("target", str(curve_json), "--smooth", "5", "--iterations", "-1"), "--iterations must be an integer >= 0; got '-1'"),
        (("target", str(curve_json), "--arc", "nan"), "--arc must be a finite non-zero number; got 'nan'"),
        (("target", str(curve_json), "--arc", "5", "--polynomial", "1"), "--polynomial must not be combined with --arc"),
        (("target", str(curve_json), "--log-aesthetic", "1", "-10", "40"), "radius_start and radius_end must be non-zero with the same sign; got -10.0 and 40.0"),
        (("fair", str(curve_json), "--arc", "5", "--tolerance", "inf"), "--tolerance must be a finite number > 0; got 'inf'"),
        (("fair", str(curve_json), "--arc", "5", "--max-iterations", "1.5"), "--max-iterations must be an integer >= 0; got '1.5'"),
        (("fair", str(curve_json), "--arc", "5", "--ends", "G3"), "--ends must be one of"),
        (("plot", str(curve_json), "--comb", "banana"), "--comb must be one of curvature, radius, both, none; got 'banana'"),
        (("plot", str(curve_json), "--dpi", "0"), "--dpi must be an integer from 20 to 600; got '0'"),
        (("serve", "--port", "99999"), "--port must be an integer from 1 to 65535; got '99999'"),
    ]
    for argv, fragment in cases:
        line = one_line_error(*run(capsys, *argv)[::2], fragment)
        assert line.startswith(f"fairspline {argv[0]}: error: "), line


def test_plot_dpi_out_of_range_is_bad_input_not_an_internal_error(capsys, curve_json, tmp_path):
    for dpi in ("-5", "100000"):
        one_line_error(*run(capsys, "plot", str(curve_json), "--dpi", dpi, "-o", str(tmp_path / "x.png"))[::2], "--dpi")
    assert not (tmp_path / "x.png").exists()


def test_negative_gradient_index_without_equals_sign(capsys, points_csv, tmp_path):
    out = tmp_path / "g.json"
    code, _, err = run(capsys, "interpolate", str(points_csv), "--gradient-vector", "-1:1,-4", "--gradient", "0:3,2",
                       "--parametrization", "uniform", "-o", str(out))
    assert code == 0, err
    curve = json_.read_curve_json(out)
    assert np.allclose(curve.evaluate(6.0, 1), [1, -4], atol=1e-9)
    d0 = curve.evaluate(0.0, 1)  # a direction: parallel to (3, 2)
    assert np.isclose(d0[0] * 2 - d0[1] * 3, 0.0, atol=1e-9 * np.linalg.norm(d0))


def test_a_gradient_given_twice_is_refused(capsys, points_csv, tmp_path):
    out = tmp_path / "g.json"
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--gradient=0:1,0", "--gradient=0:2,0", "-o", str(out))[::2],
                   "--gradient must name each point once; got point 0 twice")
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--gradient=6:1,0", "--gradient=-1:2,0")[::2], "point 6 twice (as 6 and -1)")
    assert not out.exists()


def test_a_zero_radius_target_is_refused_without_warnings(capsys, curve_json, tmp_path):
    out = tmp_path / "f.json"
    line = one_line_error(*run(capsys, "fair", str(curve_json), "--coefficients", "0", "-o", str(out))[::2],
                          "target must have a non-zero radius")
    assert "Warning" not in line and not out.exists()
    one_line_error(*run(capsys, "target", str(curve_json), "--coefficients", "0", "0", "1")[::2], "got radius 0 at s_bar = 0")
    # a straight-line target in curvature space is fine (zero curvature, infinite radius)
    assert run(capsys, "target", str(curve_json), "--clothoid", "0", "0", "-q")[0] == 0


def test_points_where_a_curve_is_expected_say_what_to_do(capsys, points_csv, tmp_path):
    for cmd, extra in [("analyze", []), ("target", ["--arc", "5"]), ("fair", ["--arc", "5"]), ("plot", ["-o", str(tmp_path / "p.png")])]:
        one_line_error(*run(capsys, cmd, str(points_csv), *extra)[::2], "CURVE must be a curve file", "fairspline interpolate")
    pts = tmp_path / "p.json"
    pts.write_text(json.dumps({"format": "fairspline.points", "version": 1, "points": POINTS.tolist()}))
    one_line_error(*run(capsys, "analyze", str(pts))[::2], "format must be 'fairspline.curve'", "fairspline interpolate")


def test_library_parameter_names_read_as_options(capsys, points_csv, curve_json):
    one_line_error(*run(capsys, "interpolate", str(points_csv), "--auto-gradients", "--magnitude", "banana")[::2],
                   "--magnitude must be one of")
    s_curve = np.c_[np.linspace(0, 120, 10), 25 * np.tanh((np.linspace(0, 120, 10) - 60) / 25)]
    p = points_csv.parent / "s.csv"
    p.write_text("x,y\n" + "".join(f"{a},{b}\n" for a, b in s_curve))
    c = points_csv.parent / "s.json"
    run(capsys, "interpolate", str(p), "-o", str(c))
    one_line_error(*run(capsys, "target", str(c), "--polynomial", "1", "--space", "radius")[::2], "--space curvature")
    # by default the space follows the curve: curvature across the inflection, said in the summary
    code, _, err = run(capsys, "target", str(c), "--polynomial", "1", "-o", str(points_csv.parent / "t.json"))
    assert code == 0 and "in curvature" in err


def test_summaries_are_readable(capsys, curve_json, tmp_path):
    code, _, err = run(capsys, "target", str(curve_json), "--coefficients", "10", "-2.5", "0.5", "-o", str(tmp_path / "t.json"))
    assert code == 0 and err.strip() == "target: polynomial in radius: ρ̂(s̄) = 10 - 2.5 s̄ + 0.5 s̄²"
    code, _, err = run(capsys, "fair", str(curve_json), "--polynomial", "1", "--space", "curvature", "--max-iterations", "3",
                       "-o", str(tmp_path / "f.json"))
    assert code == 0 and "radius error rms" in err and "(from " in err


def test_device_outputs_are_written_in_place_not_replaced(capsys, curve_json, points_csv, tmp_path):
    """-o /dev/null (or a named pipe) is written to, never renamed over: as root, an atomic
    rename would turn /dev/null into a plain file."""
    import os
    import stat
    import threading

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for argv in (["interpolate", str(points_csv)], ["analyze", str(curve_json)], ["plot", str(curve_json)],
                 ["export", str(curve_json), "--to", "dxf"]):
        got = {}

        def reader():
            with open(fifo, "rb") as fh:
                got["data"] = fh.read()

        th = threading.Thread(target=reader)
        th.start()
        code, _, err = run(capsys, *argv, "-o", str(fifo))
        th.join(timeout=30)
        assert code == 0, err
        assert stat.S_ISFIFO(os.stat(fifo).st_mode), argv  # still the pipe
        assert len(got["data"]) > 100, argv
    assert got["data"].lstrip()[:1] in (b"0", b" ")  # DXF text went through the pipe


def test_every_help_example_runs_as_printed(capsys, tmp_path, monkeypatch):
    """After 'fairspline demo --data .', the quick start of 'fairspline --help' runs as printed,
    and so does each example line of every command's --help, in the order of the commands
    (later examples use the files of earlier ones)."""
    import re
    import shlex

    def examples(*argv):
        out = run(capsys, *argv, "--help")[1]
        return re.findall(r"^  (fairspline [^#]*?)\s*(?:#.*)?$", out, re.M)

    def run_all(lines, where):
        where.mkdir()
        monkeypatch.chdir(where)
        ran = 0
        for line in lines:
            if "demo --out" in line or " serve" in line or "drawing.dxf" in line:
                continue  # slow (tests/test_demo.py), blocking, or a user's own file
            code, _, err = run(capsys, *shlex.split(line)[1:])
            assert code == 0, f"{line}: {err}"
            ran += 1
        return ran

    quick = examples()
    assert quick[0] == "fairspline demo --data ."
    assert run_all(quick, tmp_path / "quick") == 5
    assert (tmp_path / "quick" / "faired.png").stat().st_size > 10_000
    per_command = ["fairspline demo --data ."] + [line for cmd in COMMANDS for line in examples(cmd)]
    assert run_all(per_command, tmp_path / "commands") >= 25


def test_plot_target_is_never_silently_dropped(capsys, curve_json, tmp_path):
    t = tmp_path / "t.json"
    run(capsys, "target", str(curve_json), "--polynomial", "1", "--space", "curvature", "-o", str(t))
    svg = tmp_path / "p.svg"
    code, _, err = run(capsys, "plot", str(curve_json), "--target", str(t), "-o", str(svg))
    assert code == 0, err
    assert "target κ" in svg.read_text()  # the distribution graph came with the target


def test_plot_refuses_to_write_png_bytes_to_a_terminal(capsys, curve_json, monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr("sys.stdout", Terminal())
    code = main(["plot", str(curve_json)])
    assert code == 2 and sys_stdout_text() == ""
    err = capsys.readouterr().err
    one_line_error(code, err, "-o must name a figure file", "terminal")


def sys_stdout_text():
    import sys

    return sys.stdout.getvalue()


def test_analyze_says_when_the_maximum_radius_is_only_the_cap(capsys, curve_json):
    code, out, _ = run(capsys, "analyze", str(curve_json))  # natural ends: kappa = 0 at both ends
    rows = dict(line.split("  ", 1) for line in out.splitlines())
    assert "max ≥" in rows["radius ρ = 1/|κ|"] and "capped at the limit value" in rows["radius ρ = 1/|κ|"]


def test_summary_counts_read_as_english(capsys, tmp_path):
    p = tmp_path / "two.csv"
    p.write_text("x,y\n0,0\n1,0\n")
    code, _, err = run(capsys, "interpolate", str(p), "-o", str(tmp_path / "c.json"))
    assert code == 0 and "6 control points, 1 segment," in err
    code, out, _ = run(capsys, "analyze", str(tmp_path / "c.json"))
    assert code == 0 and "6 control points, 1 segment," in out


def test_fair_summary_says_before_and_after_and_flags_a_worse_result():
    import fairspline as fs
    from fairspline import targets
    from fairspline.cli.commands.fair import fair_summary

    ang = np.linspace(0.3, 2.0, 8)
    curve = fs.interpolate(np.c_[20 * np.cos(ang), 20 * np.sin(ang)]).curve
    good = fs.fair(curve, targets.arc(20.0))
    first, second, *warning = fair_summary(good).splitlines()
    assert warning == ([f"fair: warning: {'; '.join(good.warnings)}"] if good.warnings else [])
    assert first.startswith(f"fair: converged after {good.iterations} iterations, radius error rms ")
    assert f"(from {good.initial.rms_relative_error:.3%})" in first and "worse" not in first
    assert second.startswith(f"fair: moved at most {good.max_deviation:.4g}, perimeter {good.perimeter_before:.6g} -> ")
    assert f"curvature extrema {good.extrema_before} -> {good.extrema_after}" in second
    a = np.linspace(0.0, 3.0, 12)
    spiral = fs.interpolate(10 * np.exp(0.3 * a)[:, None] * np.c_[np.cos(a), np.sin(a)]).curve
    bad = fs.fair(spiral, targets.arc(-25.0), max_iterations=5)  # the opposite turning sense
    line = fair_summary(bad).splitlines()[0]
    assert bad.rms_relative_error > bad.initial.rms_relative_error
    assert bad.status != "converged" and "worse than the input" in line and "--space curvature" in line
    auto = fs.fair(curve, tolerance=0.05)
    assert fair_summary(auto).splitlines()[0] == f"fair: {auto.status} ({auto.reason})"
    assert "(tolerance 0.05)" in fair_summary(auto)

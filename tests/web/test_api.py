"""The editor's JSON API, in process (FastAPI TestClient): happy paths and bad input -> 4xx."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from fairspline import BSpline, curvature
from fairspline.web.api import MAX_BODY_BYTES, MAX_POINTS

SPIRAL_A = np.linspace(0.0, 1.2, 10)
SPIRAL = np.c_[10 * np.exp(0.3 * SPIRAL_A) * np.cos(SPIRAL_A), 10 * np.exp(0.3 * SPIRAL_A) * np.sin(SPIRAL_A)]


def _points():
    return SPIRAL.tolist()


def _curve(client, points=None):
    r = client.post("/api/interpolate", json={"points": points or _points()})
    assert r.status_code == 200, r.text
    return r.json()["curve"]


def _as_bspline(doc):
    return BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])


def _assert_4xx(r, status=None, fragment=None):
    assert 400 <= r.status_code < 500, (r.status_code, r.text)
    if status is not None:
        assert r.status_code == status, r.text
    body = r.json()
    assert isinstance(body["detail"], str) and body["detail"]
    if fragment is not None:
        assert fragment in body["detail"], body["detail"]
    return body


# ---------------------------------------------------------------------- page and docs
def test_page_static_files_and_openapi_are_served(client):
    r = client.get("/")
    assert r.status_code == 200 and "<svg id=\"curve-svg\"" in r.text
    for name in ("app.js", "curvemath.js", "style.css", "example.json"):
        assert client.get(f"/static/{name}").status_code == 200
    spec = client.get("/openapi.json").json()
    for path in ("/api/interpolate", "/api/fit", "/api/analyze", "/api/target", "/api/fair", "/api/export", "/api/import"):
        assert path in spec["paths"]
    assert "InterpolateRequest" in spec["components"]["schemas"]
    assert client.get("/docs").status_code == 200


def test_example_is_a_design_the_api_accepts(client):
    ex = client.get("/api/example").json()
    assert ex["format"] == "fairspline.design" and len(ex["points"]) >= 5
    assert client.post("/api/interpolate", json={"points": ex["points"]}).status_code == 200


# ---------------------------------------------------------------------- interpolate / fit
def test_natural_interpolation_matches_scipy_and_reports_a_determined_system(client):
    r = client.post("/api/interpolate", json={"points": _points(), "method": "natural", "parametrization": "uniform"})
    assert r.status_code == 200
    out = r.json()
    rep = out["report"]
    assert rep["system"] == "determined" and rep["exact"] and rep["passes_through"]
    assert rep["n_equations"] == rep["n_unknowns"] == 14
    assert rep["max_position_error"] < 1e-9
    curve = _as_bspline(out["curve"])
    ref = make_interp_spline(np.arange(10), SPIRAL, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    t = np.linspace(0, 9, 37)
    assert np.allclose(curve.evaluate(t), ref(t), atol=1e-9)
    # the default knots: chord length, scipy with x = the cumulative chord length
    chord = _as_bspline(client.post("/api/interpolate", json={"points": _points()}).json()["curve"])
    x = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(SPIRAL, axis=0), axis=1))]
    ref = make_interp_spline(x, SPIRAL, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    t = np.linspace(0, x[-1], 37)
    assert np.allclose(chord.evaluate(t), ref(t), atol=1e-9)


def test_four_gradients_are_used_exactly_and_change_the_curve(client):
    natural = _as_bspline(_curve(client))
    grads = [{"index": i, "vector": [float(-3 * np.sin(a) * 4), float(3 * np.cos(a) * 4)]}
             for i, a in zip((0, 1, 8, 9), SPIRAL_A[[0, 1, 8, 9]])]
    r = client.post("/api/interpolate", json={"points": _points(), "method": "gradients", "gradients": grads,
                                              "parametrization": "uniform"})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["report"]["system"] == "determined"
    curve = _as_bspline(out["curve"])
    for g in grads:
        assert np.allclose(curve.evaluate(float(g["index"]), 1), g["vector"], atol=1e-8)
    assert np.allclose(curve.evaluate(np.arange(10.0)), SPIRAL, atol=1e-8)
    assert not np.allclose(curvature(curve, 0.5), curvature(natural, 0.5), rtol=1e-3)


@pytest.mark.parametrize("m, system", [(2, "underdetermined"), (3, "underdetermined"), (4, "determined"), (6, "overdetermined")])
def test_fit_classifies_the_system_as_in_table_1(client, m, system):
    pts = SPIRAL[:m]
    d = np.gradient(SPIRAL, axis=0)[:m]
    r = client.post("/api/fit", json={"points": pts.tolist(), "gradients": d.tolist()})
    assert r.status_code == 200, r.text
    rep = r.json()["report"]
    assert rep["system"] == system
    assert rep["n_unknowns"] == m + 4 and rep["n_equations"] == 2 * m
    assert rep["exact"] is (system != "overdetermined")


# ---------------------------------------------------------------------- bad input
def test_malformed_json_is_a_422_with_a_message(client):
    r = client.post("/api/interpolate", content=b'{"points": [[0, 1], [1, 2]', headers={"content-type": "application/json"})
    _assert_4xx(r, 422, "JSON")


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_numbers_are_a_422_that_does_not_echo_them(client, literal):
    body = '{"points": [[0, 0], [1, %s], [2, 0]]}' % literal
    r = client.post("/api/interpolate", content=body.encode(), headers={"content-type": "application/json"})
    b = _assert_4xx(r, 422, "points.1.1")
    assert literal not in r.text and "input" not in json.dumps(b["errors"])


def test_nan_inside_a_curve_or_target_document_is_refused(client):
    curve = _curve(client)
    text = json.dumps({"curve": curve, "samples": 11}).replace(str(curve["control_points"][3][0]), "NaN", 1)
    r = client.post("/api/analyze", content=text.encode(), headers={"content-type": "application/json"})
    _assert_4xx(r, 422)
    target = {"format": "fairspline.target", "version": 1, "kind": "polynomial", "space": "radius", "coefficients": [1.0, 2.0]}
    text = json.dumps({"curve": curve, "target": target, "stream": False}).replace("2.0]", "NaN]")
    r = client.post("/api/fair", content=text.encode(), headers={"content-type": "application/json"})
    _assert_4xx(r, 400, "finite")


def test_too_many_points_and_samples_are_refused(client):
    pts = [[float(i), float(np.sin(i))] for i in range(MAX_POINTS + 1)]
    _assert_4xx(client.post("/api/interpolate", json={"points": pts}), 422, "points")
    _assert_4xx(client.post("/api/analyze", json={"curve": _curve(client), "samples": 10**7}), 422, "samples")


def test_coordinates_beyond_the_limit_are_refused(client):
    # squares of such coordinates overflow, and the arc-length quadrature would never finish
    r = client.post("/api/interpolate", json={"points": [[1e300, 0], [-1e300, 1e300], [3, 4]]})
    _assert_4xx(r, 422, "points.0.0")


def test_a_body_over_the_limit_is_a_413(client):
    blob = b'{"points": [' + b"[0.0, 0.0]," * (MAX_BODY_BYTES // 10) + b"[1, 1]]}"
    _assert_4xx(client.post("/api/interpolate", content=blob, headers={"content-type": "application/json"}), 413)


@pytest.mark.parametrize(
    "body, fragment",
    [
        ({"points": [[0, 0], [1, 1], [2, 0]], "method": "bezier"}, "method"),
        ({"points": [[0, 0], [1, 1], [2, 0]], "parametrization": "random"}, "parametrization"),
        ({"points": [[0, 0], [1, 1], [2, 0]], "colour": "red"}, "colour"),
        ({"points": [[0, 0, 0, 0], [1, 1], [2, 0]]}, "points.0"),
        ({"points": [[0, 0]]}, "points"),
        ({"points": "many"}, "points"),
    ],
)
def test_unknown_method_and_malformed_fields_are_422(client, body, fragment):
    _assert_4xx(client.post("/api/interpolate", json=body), 422, fragment)


def test_library_rule_violations_are_400_with_the_library_message(client):
    pts = _points()
    r = client.post("/api/interpolate", json={"points": pts, "method": "gradients",
                                               "gradients": [{"index": 42, "vector": [1, 0]}]})
    _assert_4xx(r, 400, "index")
    r = client.post("/api/interpolate", json={"points": pts, "method": "gradients"})
    _assert_4xx(r, 400, "gradients")
    r = client.post("/api/fit", json={"points": pts, "gradients": [[1, 0]]})
    _assert_4xx(r, 400, "gradients")
    bad = _curve(client)
    bad["knots"] = bad["knots"][::-1]
    _assert_4xx(client.post("/api/analyze", json={"curve": bad}), 400, "knots")


# ---------------------------------------------------------------------- analyze / target / fair
def test_analyze_returns_the_profile_at_equal_arc_length(client):
    curve = _curve(client)
    r = client.post("/api/analyze", json={"curve": curve, "samples": 51})
    assert r.status_code == 200
    p = r.json()["profile"]
    s = np.array(p["s"])
    assert len(s) == 51 and np.allclose(np.diff(s), s[-1] / 50)
    pts = np.array(p["points"])
    chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert np.all(chord <= s[-1] / 50 * (1 + 1e-9)) and chord.min() > 0.99 * s[-1] / 50
    # a counter-clockwise spiral: positive curvature away from the natural (kappa = 0) ends
    assert np.all(np.array(p["kappa"])[5:-5] > 0)


def test_polynomial_fit_target_and_its_editable_coefficients(client):
    curve = _curve(client)
    r = client.post("/api/target", json={"curve": curve, "kind": "polynomial_fit", "degree": 1, "space": "radius"})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["target"]["kind"] == "polynomial" and len(out["coefficients"]) == 2
    # the spiral's radius grows along the arc: a rising line
    assert out["coefficients"][1] > 0
    assert len(out["s_bar"]) == 201 and out["rms_relative_error"] > 0
    edited = [out["coefficients"][0], 2 * out["coefficients"][1]]
    r2 = client.post("/api/target", json={"curve": curve, "kind": "polynomial", "coefficients": edited})
    assert r2.status_code == 200
    assert np.allclose(r2.json()["radius"][-1], edited[0] + edited[1])


def test_smoothed_and_family_targets(client):
    curve = _curve(client)
    r = client.post("/api/target", json={"curve": curve, "kind": "smoothed", "window": 5, "iterations": 20})
    assert r.status_code == 200, r.text
    r = client.post("/api/target", json={"curve": curve, "kind": "arc", "params": {"radius": 12.5}})
    assert r.status_code == 200 and np.allclose(r.json()["radius"], 12.5)
    r = client.post("/api/target", json={"curve": curve, "kind": "clothoid", "params": {"curvature_start": 0.01, "curvature_end": 0.05}})
    assert r.status_code == 200 and np.isclose(r.json()["curvature"][-1], 0.05)
    r = client.post("/api/target", json={"curve": curve, "kind": "log_aesthetic",
                                         "params": {"alpha": 1.0, "radius_start": 10.0, "radius_end": 40.0}})
    assert r.status_code == 200, r.text
    assert np.allclose([r.json()["radius"][0], r.json()["radius"][-1]], [10.0, 40.0])
    _assert_4xx(client.post("/api/target", json={"curve": curve, "kind": "log_aesthetic", "params": {"alpha": 1.0}}), 400,
                "radius_end, radius_start must be given for a log_aesthetic target; got none")
    _assert_4xx(client.post("/api/target", json={"curve": curve, "kind": "arc", "params": {"diameter": 3}}), 400, "params")
    _assert_4xx(client.post("/api/target", json={"curve": curve, "kind": "smoothed", "window": 4}), 400, "window")
    _assert_4xx(client.post("/api/target", json={"curve": curve, "kind": "fourier"}), 422, "kind")


def _target_doc(client, curve):
    return client.post("/api/target", json={"curve": curve, "kind": "polynomial_fit", "degree": 1}).json()["target"]


def test_fair_without_streaming_lowers_the_error(client):
    curve = _curve(client)
    r = client.post("/api/fair", json={"curve": curve, "target": _target_doc(client, curve), "stream": False, "max_iterations": 30})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["error"]["rms_relative_error"] < 0.5 * out["original_error"]["rms_relative_error"]
    assert out["error"]["rms_curvature_error"] < out["original_error"]["rms_curvature_error"]
    assert len(out["progress"]) >= 1 and out["progress"][-1]["iteration"] == out["iterations"]
    assert _as_bspline(out["curve"]).n_control_points == len(curve["control_points"])


def _events(lines):
    kind = None
    for line in lines:
        if line.startswith("event: "):
            kind = line[7:]
        elif line.startswith("data: "):
            yield kind, json.loads(line[6:])


def test_fair_streams_progress_events_then_the_result(client):
    curve = _curve(client)
    body = {"curve": curve, "target": _target_doc(client, curve), "max_iterations": 20}
    with client.stream("POST", "/api/fair", json=body) as r:
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/event-stream")
        events = list(_events(r.iter_lines()))
    kinds = [k for k, _ in events]
    assert kinds[0] == "start" and kinds[-1] == "result" and kinds.count("progress") >= 2
    iters = [d["iteration"] for k, d in events if k == "progress"]
    assert iters == sorted(iters)
    assert events[-1][1]["iterations"] <= 20


def test_a_running_fair_can_be_cancelled(client):
    # a long wiggly curve: every iteration takes long enough that the run is still going when
    # the cancel request arrives, however fast the machine
    a = np.linspace(0.0, 6.0, 800)
    wiggly = np.c_[40 * a + 3 * np.sin(9 * a), 30 * np.sin(a) + 2 * np.cos(13 * a)]
    curve = _curve(client, wiggly.tolist())
    t = client.post("/api/target", json={"curve": curve, "kind": "polynomial_fit", "degree": 1, "space": "curvature"})
    assert t.status_code == 200, t.text
    body = {"curve": curve, "target": t.json()["target"], "max_iterations": 1000, "tolerance": None}
    with client.stream("POST", "/api/fair", json=body) as r:
        lines = r.iter_lines()
        events = _events(lines)
        kind, start = next(events)
        assert kind == "start"
        kind, _ = next(events)
        assert kind == "progress"
        c = client.post(f"/api/fair/{start['job']}/cancel")
        assert c.status_code == 200 and c.json()["cancelled"]
        rest = list(events)
    result = rest[-1]
    assert result[0] == "result" and result[1]["cancelled"] is True
    assert result[1]["status"] == "cancelled" and result[1]["iterations"] < 1000
    _assert_4xx(client.post("/api/fair/nonexistent/cancel"), 404)


def test_fair_refuses_a_bad_target_document(client):
    curve = _curve(client)
    r = client.post("/api/fair", json={"curve": curve, "target": {"kind": "spline"}, "stream": False})
    _assert_4xx(r, 400)


# ---------------------------------------------------------------------- export / import
def test_export_dxf_is_a_download_that_ezdxf_reads(client):
    import ezdxf
    curve = _curve(client)
    r = client.post("/api/export", json={"curve": curve, "format": "dxf", "filename": "fender"})
    assert r.status_code == 200, r.text
    assert r.headers["content-disposition"] == 'attachment; filename="fender.dxf"'
    doc = ezdxf.read(io.StringIO(r.content.decode("utf-8", errors="replace")))
    splines = doc.modelspace().query("SPLINE")
    assert len(splines) == 1 and splines[0].dxf.degree == 5
    fit = np.array(splines[0].control_points)[:, :2]
    assert np.allclose(fit[0], _as_bspline(curve).clamped().control_points[0], atol=1e-9)


@pytest.mark.parametrize("fmt", ["json", "step", "iges", "3dm", "svg"])
def test_export_every_format(client, fmt):
    r = client.post("/api/export", json={"curve": _curve(client), "format": fmt})
    assert r.status_code == 200, r.text
    assert len(r.content) > 100
    assert r.headers["content-disposition"].endswith(f'.{fmt}"')


def test_export_unknown_format_is_422(client):
    _assert_4xx(client.post("/api/export", json={"curve": _curve(client), "format": "pdf"}), 422, "format")


def test_import_points_csv_and_curve_json(client):
    csv = "x,y\n0,0\n1,2\n3,3\n5,2\n"
    r = client.post("/api/import", json={"filename": "p.csv", "content_base64": base64.b64encode(csv.encode()).decode()})
    assert r.status_code == 200, r.text
    assert r.json()["kind"] == "points" and r.json()["points"][1] == [1.0, 2.0]
    assert r.json()["parametrization"] is None  # the file names no knots: the editor uses chord length
    # a file that names the knots its gradients are for (the bundled paper figures): the editor opens it with those
    named = "# fairspline.points parametrization=uniform\nx,y,dx,dy\n0,0,1,0\n1,2,1,1\n3,3,1,0\n"
    r = client.post("/api/import", json={"filename": "u.csv", "content_base64": base64.b64encode(named.encode()).decode()})
    assert r.status_code == 200 and r.json()["parametrization"] == "uniform" and r.json()["gradients"][1] == [1.0, 1.0]
    curve = _curve(client)
    blob = base64.b64encode(json.dumps(curve).encode()).decode()
    r = client.post("/api/import", json={"filename": "c.json", "content_base64": blob})
    assert r.status_code == 200 and r.json()["kind"] == "curve"
    assert np.allclose(r.json()["curve"]["control_points"], curve["control_points"])


def test_import_bad_files_are_400(client):
    def up(name, data):
        return client.post("/api/import", json={"filename": name, "content_base64": base64.b64encode(data).decode()})

    _assert_4xx(up("p.csv", b"x,y\n0,zero\n"), 400)
    _assert_4xx(up("c.json", b'{"format": "fairspline.curve", "version": 99}'), 400, "version")
    _assert_4xx(up("c.json", b"{not json"), 400, "JSON")
    _assert_4xx(up("noext", b"1,2"), 400, "extension")
    _assert_4xx(client.post("/api/import", json={"filename": "a.csv", "content_base64": "***"}), 400, "base64")


def test_serve_runs_the_editor_until_stopped():
    """``fairspline serve`` (web.serve) listens on loopback and serves the page and the API."""
    import socket
    import subprocess
    import sys
    import time

    import httpx

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = f"from fairspline.web import serve; serve(port={port})"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 20
        while True:
            try:
                r = httpx.get(f"http://127.0.0.1:{port}/", timeout=1)
                break
            except httpx.TransportError:
                assert proc.poll() is None, proc.stderr.read().decode()
                assert time.monotonic() < deadline, "server did not start"
                time.sleep(0.1)
        assert r.status_code == 200 and "fairspline" in r.text
        ex = httpx.get(f"http://127.0.0.1:{port}/api/example").json()
        assert httpx.post(f"http://127.0.0.1:{port}/api/interpolate", json={"points": ex["points"]}).status_code == 200
        assert proc.poll() is None  # still serving: serve() blocks
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.mark.parametrize("fmt", ["step", "iges", "dxf", "3dm"])
def test_exported_cad_files_import_back_as_the_same_curve(client, fmt):
    doc = _curve(client)
    r = client.post("/api/export", json={"curve": doc, "format": fmt})
    assert r.status_code == 200, r.text
    up = client.post("/api/import", json={"filename": f"part.{fmt}", "content_base64": base64.b64encode(r.content).decode()})
    assert up.status_code == 200, up.text
    assert up.json()["kind"] == "curve"
    back = _as_bspline(up.json()["curve"])
    t = np.linspace(*_as_bspline(doc).domain, 41)
    a, b = back.domain
    s = a + (b - a) * (t - t[0]) / (t[-1] - t[0])  # the same parameter range up to an affine map
    assert np.allclose(back.evaluate(s), _as_bspline(doc).evaluate(t), atol=1e-7 * _as_bspline(doc).size())


def test_concurrent_modifications_are_limited_and_a_disconnect_stops_one():
    from fastapi.testclient import TestClient

    from fairspline.web.api import create_app

    with TestClient(create_app(max_fair_jobs=1), base_url="http://127.0.0.1") as c:
        curve = _curve(c)
        body = {"curve": curve, "target": _target_doc(c, curve), "max_iterations": 1000}
        with c.stream("POST", "/api/fair", json=body) as r:
            kind, start = next(_events(r.iter_lines()))
            assert kind == "start"
            _assert_4xx(c.post("/api/fair", json=body), 429, "at most 1")
        # leaving the stream closes the connection: the job ends (at its next iteration, so allow
        # the worker a moment on a loaded machine) and a new one may start
        import time

        deadline = time.monotonic() + 10
        while True:
            with c.stream("POST", "/api/fair", json={**body, "max_iterations": 3}) as r:
                status = r.status_code
                events = list(_events(r.iter_lines())) if status == 200 else []
            if status != 429 or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        assert status == 200
        assert events[-1][0] == "result" and events[-1][1]["iterations"] <= 3


def test_target_errors_on_a_circle_against_arc_targets(client):
    a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    pts = np.c_[10 * np.cos(a), 10 * np.sin(a)]
    r = client.post("/api/interpolate", json={"points": pts.tolist(), "closed": True})
    assert r.status_code == 200, r.text
    circle = r.json()["curve"]
    exact = client.post("/api/target", json={"curve": circle, "kind": "arc", "params": {"radius": 10.0}}).json()
    assert exact["rms_relative_error"] < 1e-3 and exact["rms_curvature_error"] < 1e-3
    double = client.post("/api/target", json={"curve": circle, "kind": "arc", "params": {"radius": 20.0}}).json()
    # rho = 10 against rho_hat = 20: |10 - 20| / 20 = 0.5; kappa 0.1 against 0.05: 1.0
    assert np.isclose(double["rms_relative_error"], 0.5, rtol=1e-3)
    assert np.isclose(double["rms_curvature_error"], 1.0, rtol=1e-3)


def test_svg_export_with_the_comb_and_comb_refused_elsewhere(client):
    curve = _curve(client)
    plain = client.post("/api/export", json={"curve": curve, "format": "svg"})
    combed = client.post("/api/export", json={"curve": curve, "format": "svg", "comb": True})
    assert plain.status_code == combed.status_code == 200
    assert len(combed.content) > len(plain.content) and combed.content.startswith((b"<?xml", b"<svg"))
    _assert_4xx(client.post("/api/export", json={"curve": curve, "format": "dxf", "comb": True}), 400, "comb")


def test_gradient_estimates_follow_the_paper_magnitude_rule(client):
    # uniform parameters: |d_i| = |P_{i+1} - P_{i-1}| / 3 inside, one-sided at the ends (§3.1)
    pts = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [6.0, 0.0]]
    r = client.post("/api/gradients", json={"points": pts, "magnitude": "paper", "parametrization": "uniform"})
    assert r.status_code == 200, r.text
    g = np.array(r.json()["gradients"])
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), [1 / 3, 1.0, 5 / 3, 1.0], rtol=1e-12)
    np.testing.assert_allclose(g[:, 1], 0.0, atol=1e-15)
    assert np.all(g[:, 0] > 0)
    _assert_4xx(client.post("/api/gradients", json={"points": pts, "magnitude": "huge"}), 422)


# ---------------------------------------------------------------------- automatic fairing, targets from samples
def test_fair_without_a_target_fairs_within_the_tolerance(client):
    """No target + tolerance: the library's automatic fairing, reported as fs.fair reports it."""
    import fairspline as fs

    curve = _curve(client)
    body = {"curve": curve, "target": "auto", "tolerance": 0.2, "points": _points(), "stream": False}
    r = client.post("/api/fair", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    ref = fs.fair(_as_bspline(curve), tolerance=0.2, points=SPIRAL)
    assert out["automatic"] is True and out["ends"] == "G0" and out["tolerance"] == 0.2
    assert out["status"] == ref.status and out["reason"] == ref.reason
    assert np.isclose(out["max_deviation"], ref.max_deviation, rtol=1e-9)
    assert 0 < out["max_deviation"] <= 0.2
    for key in ("perimeter_before", "perimeter_after", "extrema_before", "extrema_after", "inflections_before", "inflections_after"):
        assert out[key] == pytest.approx(getattr(ref, key)), key
    # the distribution met is the target reported, and the result meets it
    assert out["target"]["format"] == "fairspline.target" and out["error"]["rms_curvature_error"] < 1e-3
    # no target field at all is the same request
    body.pop("target")
    assert np.isclose(client.post("/api/fair", json=body).json()["max_deviation"], out["max_deviation"], rtol=1e-9)
    # streamed: trials as progress events, then the result
    with client.stream("POST", "/api/fair", json={**body, "stream": True}) as s:
        events = list(_events(s.iter_lines()))
    assert events[0][0] == "start" and events[-1][0] == "result" and events[-1][1]["automatic"]
    assert any(k == "progress" and d["status"] == "searching" for k, d in events)


def test_automatic_fairing_needs_a_tolerance_and_points_count_against_it(client):
    curve = _curve(client)
    _assert_4xx(client.post("/api/fair", json={"curve": curve, "stream": False}), 400, "tolerance must be given")
    _assert_4xx(client.post("/api/fair", json={"curve": curve, "tolerance": -1, "stream": False}), 422)
    far = (SPIRAL + [0.0, 0.5]).tolist()  # given points 0.5 away: already beyond a 0.2 tolerance
    out = client.post("/api/fair", json={"curve": curve, "tolerance": 0.6, "points": far, "stream": False}).json()
    near = client.post("/api/fair", json={"curve": curve, "tolerance": 0.6, "stream": False}).json()
    assert out["max_deviation"] >= 0.5 - 1e-9 and out["max_deviation"] <= 0.6 + 1e-9
    assert near["max_deviation"] > 0  # without the points, the slack is the whole tolerance


def test_the_default_ends_are_g0_and_the_papers_choice_stays_available(client):
    curve = _curve(client)
    tgt = _target_doc(client, curve)
    out = client.post("/api/fair", json={"curve": curve, "target": tgt, "stream": False, "max_iterations": 10}).json()
    assert out["ends"] == "G0"
    b0, b1 = _as_bspline(curve), _as_bspline(out["curve"])
    assert np.allclose(b1.evaluate(b1.domain[0]), b0.evaluate(b0.domain[0]), atol=1e-9)
    paper = client.post("/api/fair", json={"curve": curve, "target": tgt, "stream": False, "max_iterations": 10,
                                          "ends": "fixed-control-points"}).json()
    assert paper["ends"] == "fixed-control-points"
    assert np.allclose(paper["curve"]["control_points"][0], curve["control_points"][0])


def test_space_is_auto_by_default_and_sampled_targets_are_built(client):
    wavy = [[x, np.sin(x)] for x in np.linspace(0, 6, 12)]  # inflections: auto picks curvature
    curve = _curve(client, wavy)
    out = client.post("/api/target", json={"curve": curve, "kind": "polynomial_fit"}).json()
    assert out["space"] == "curvature"
    body = _assert_4xx(client.post("/api/target", json={"curve": curve, "kind": "polynomial_fit", "space": "radius"}), 400)
    assert "space='curvature'" in body["detail"]  # the library's words; the page maps them (api.js guiWords)
    arch = _curve(client)
    assert client.post("/api/target", json={"curve": arch, "kind": "smoothed"}).json()["space"] == "radius"
    r = client.post("/api/target", json={"curve": arch, "kind": "samples", "s": [0, 0.5, 1], "values": [0.05, 0.08, 0.05]})
    assert r.status_code == 200, r.text
    s = r.json()
    assert s["space"] == "curvature" and s["target"]["kind"] == "samples"
    assert np.isclose(np.interp(0.25, s["s_bar"], s["curvature"]), 0.065, rtol=1e-3)
    _assert_4xx(client.post("/api/target", json={"curve": arch, "kind": "samples", "s": [0, 0.5, 1], "values": [1.0, 2.0]}), 400,
                "s_bar and values must have the same length >= 2; got 3 and 2")


def test_serve_prints_its_url_and_open_opens_it(monkeypatch, capsys):
    """``fairspline serve`` prints the URL; ``--open`` hands that URL to the web browser."""
    import threading

    import uvicorn

    import fairspline.web as web

    opened: list[str] = []
    ran: list[tuple] = []
    monkeypatch.setattr(uvicorn, "run", lambda app, host, port, log_level: ran.append((host, port)))
    monkeypatch.setattr("webbrowser.open", lambda url: opened.append(url))

    class Now:
        def __init__(self, delay, fn, args):
            self.fn, self.args = fn, args

        def start(self):
            self.fn(*self.args)

    monkeypatch.setattr(threading, "Timer", Now)
    web.serve(host="0.0.0.0", port=9123, open_browser=True)
    assert "http://127.0.0.1:9123/" in capsys.readouterr().out
    assert opened == ["http://127.0.0.1:9123/"] and ran == [("0.0.0.0", 9123)]
    web.serve(host="127.0.0.1", port=9124)
    assert "http://127.0.0.1:9124/" in capsys.readouterr().out and len(opened) == 1


def test_lcg_gives_the_graph_its_slope_and_a_log_aesthetic_target_line(client):
    from fairspline.analysis import log_aesthetic_line, log_curvature_graph
    from fairspline.targets import log_aesthetic

    doc = _curve(client)
    r = client.post("/api/lcg", json={"curve": doc, "samples": 101})
    assert r.status_code == 200, r.text
    out = r.json()
    log_rho, log_v, alpha, intercept = log_curvature_graph(_as_bspline(doc), samples=101)
    assert np.allclose(out["log_rho"], log_rho) and np.allclose(out["log_ds_dlogrho"], log_v)
    assert out["alpha"] == pytest.approx(alpha) and out["intercept"] == pytest.approx(intercept)
    assert out["target"] is None
    assert len(out["log_rho"]) > 50 and np.isfinite(out["alpha"])
    tdoc = client.post("/api/target", json={"curve": doc, "kind": "log_aesthetic", "params": {"alpha": -1.0, "radius_start": 20.0, "radius_end": 40.0}}).json()["target"]
    line = client.post("/api/lcg", json={"curve": doc, "target": tdoc}).json()["target"]
    perimeter = client.post("/api/analyze", json={"curve": doc, "samples": 2}).json()["profile"]["perimeter"]
    a, c, x0, x1 = log_aesthetic_line(log_aesthetic(-1.0, 20.0, 40.0), perimeter)
    assert line == pytest.approx({"alpha": a, "intercept": c, "log_rho_start": x0, "log_rho_end": x1})
    # a target of another kind adds no line; bad input is a 4xx
    arc = client.post("/api/target", json={"curve": doc, "kind": "arc", "params": {"radius": 12.0}}).json()["target"]
    assert client.post("/api/lcg", json={"curve": doc, "target": arc}).json()["target"] is None
    assert client.post("/api/lcg", json={"curve": doc, "samples": 2}).status_code == 422


@pytest.mark.parametrize("host", ["evil.example", "evil.example:8765", "127.0.0.1.evil.example", "localhost.evil.example", ""])
def test_a_host_not_allowed_is_refused_before_any_work(client, host):
    # the DNS-rebinding guard (issue 12): a page at evil.example resolving to 127.0.0.1 sends
    # "Host: evil.example"; nothing may be served to it, the page included
    for method, path, body in (("GET", "/api/info", None), ("POST", "/api/interpolate", {"points": _points()}), ("GET", "/", None)):
        r = client.request(method, path, json=body, headers={"Host": host})
        assert r.status_code == 400, (path, r.status_code)
        assert r.json()["detail"].startswith("Host must be one of 127.0.0.1, [::1], localhost")


@pytest.mark.parametrize("host", ["localhost", "localhost:8765", "127.0.0.1:1", "[::1]:8765", "LOCALHOST"])
def test_loopback_hosts_are_served(client, host):
    assert client.get("/api/info", headers={"Host": host}).status_code == 200


def test_allow_host_adds_exactly_the_names_given():
    from fastapi.testclient import TestClient

    from fairspline.web.api import create_app

    with TestClient(create_app(allowed_hosts=("editor.lan", "::2")), base_url="http://editor.lan:8765") as c:
        assert c.get("/api/info").status_code == 200
        assert c.get("/api/info", headers={"Host": "[::2]:80"}).status_code == 200
        assert c.get("/api/info", headers={"Host": "evil.example"}).status_code == 400


def test_a_rebinding_request_over_a_real_socket_is_refused(live_server):
    import http.client
    from urllib.parse import urlparse

    u = urlparse(live_server)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=10)
    conn.request("GET", "/api/info", headers={"Host": "evil.example"})
    r = conn.getresponse()
    body = json.loads(r.read())
    conn.close()
    assert r.status == 400 and "got 'evil.example'" in body["detail"]


def _upload(name, data):
    return {"filename": name, "content_base64": base64.b64encode(data).decode()}


def test_the_server_answers_while_an_uploaded_file_hangs_the_cad_reader(live_server, monkeypatch):
    # the 3dm file that hangs openNURBS (tests/io/data): the upload is a 400 at the reader's
    # time limit, and /api/info answers within 1 s all the while
    import http.client
    import threading
    import time
    from pathlib import Path
    from urllib.parse import urlparse

    from fairspline.io import reader_limits

    monkeypatch.setattr(reader_limits, "time", 4.0)
    u = urlparse(live_server)
    data = (Path(__file__).parents[1] / "io" / "data" / "hang-opennurbs.3dm").read_bytes()
    answer = {}

    def upload():
        conn = http.client.HTTPConnection(u.hostname, u.port, timeout=60)
        conn.request("POST", "/api/import", body=json.dumps(_upload("hang.3dm", data)), headers={"Content-Type": "application/json"})
        r = conn.getresponse()
        answer["status"], answer["body"] = r.status, json.loads(r.read())
        conn.close()

    thread = threading.Thread(target=upload)
    thread.start()
    slowest, polls = 0.0, 0
    while thread.is_alive():
        conn = http.client.HTTPConnection(u.hostname, u.port, timeout=1.0)
        start = time.perf_counter()
        conn.request("GET", "/api/info")
        assert conn.getresponse().status == 200
        slowest = max(slowest, time.perf_counter() - start)
        polls += 1
        conn.close()
        time.sleep(0.2)
    thread.join()
    assert answer["status"] == 400
    assert answer["body"]["detail"] == "hang.3dm: could not be read: the reader ran out of time (limit 4 s)"
    assert polls >= 5 and slowest < 1.0


def test_cad_reads_beyond_the_limit_get_429_and_other_imports_go_on(client):
    from fairspline.web import files

    doc = _curve(client)
    taken = [files._cad_reads.acquire(blocking=False) for _ in range(files.MAX_CAD_READS)]
    try:
        assert all(taken)
        r = client.post("/api/import", json=_upload("c.3dm", b"3D Geometry File Format"))
        _assert_4xx(r, 429, "CAD file reads must be at most 2")
        r = client.post("/api/import", json=_upload("c.json", json.dumps(doc).encode()))
        assert r.status_code == 200 and r.json()["kind"] == "curve"
    finally:
        for _ in taken:
            files._cad_reads.release()
    r = client.post("/api/import", json=_upload("c.3dm", b"3D Geometry File Format"))
    _assert_4xx(r, 400, "c.3dm")


def test_library_warnings_go_to_the_client_not_the_console(client, recwarn):
    # points bunched at one end, uniform knots: the curve is built, and the warning comes back
    x = np.r_[np.linspace(0.0, 0.1, 8), 1.0, 3.0, 9.0]
    uneven = np.c_[x, np.sin(x)].tolist()
    r = client.post("/api/interpolate", json={"points": uneven, "parametrization": "uniform"})
    assert r.status_code == 200, r.text
    (said,) = r.json()["warnings"]
    assert "unevenly spaced" in said and r.json()["curve"]["control_points"]
    assert client.post("/api/interpolate", json={"points": uneven, "parametrization": "chord"}).json()["warnings"] == []
    assert client.post("/api/interpolate", json={"points": _points()}).json()["warnings"] == []
    assert not [w for w in recwarn if "unevenly spaced" in str(w.message)]  # nothing left for the console


def test_each_answer_carries_its_own_warnings_under_concurrent_requests(client):
    # the API runs requests in a thread pool; a warning must reach the request that caused it
    from concurrent.futures import ThreadPoolExecutor

    x = np.r_[np.linspace(0.0, 0.1, 8), 1.0, 3.0, 9.0]
    uneven = {"points": np.c_[x, np.sin(x)].tolist(), "parametrization": "uniform"}
    even = {"points": _points()}

    def ask(i):
        body = uneven if i % 2 else even
        return i % 2, client.post("/api/interpolate", json=body).json()["warnings"]

    with ThreadPoolExecutor(6) as pool:
        answers = list(pool.map(ask, range(120)))
    assert all((len(w) == 1) == bool(odd) for odd, w in answers), [w for _, w in answers]


# ---------------------------------------------------------------------- one set of target rules
#: The same bad target three ways: the library's from_options, the editor's /api/target request
#: and the command line (the CLI's options become the same from_options call).
SAME_RULE = [
    ("log-aesthetic radii of opposite signs",
     ("log_aesthetic", {"alpha": 1.0, "radius_start": -10.0, "radius_end": 40.0}),
     {"kind": "log_aesthetic", "params": {"alpha": 1.0, "radius_start": -10.0, "radius_end": 40.0}},
     ("--log-aesthetic", "1", "-10", "40"),
     "radius_start and radius_end must be non-zero with the same sign; got -10.0 and 40.0"),
    ("a radius through zero (infinite curvature)",
     ("polynomial", {"coefficients": [1.0, -2.0]}),
     {"kind": "polynomial", "coefficients": [1.0, -2.0]},
     ("--coefficients", "1", "-2"),
     "target must have a non-zero radius (finite curvature) on 0 <= s_bar <= 1; got radius 0 at s_bar = 0.5"),
    ("a smoothing window Eq. (16) does not have",
     ("smoothed", {"window": 4}),
     {"kind": "smoothed", "window": 4},
     ("--smooth", "4"),
     "window must be one of 3, 5, 7, 9 (Eq. (16) g1 ... g4); got 4"),
]


@pytest.mark.parametrize("what, library, request_fields, cli_options, message", SAME_RULE, ids=[c[0] for c in SAME_RULE])
def test_the_library_the_editor_and_the_cli_refuse_a_bad_target_with_the_same_words(
        client, tmp_path, capsys, what, library, request_fields, cli_options, message):
    from fairspline import targets
    from fairspline.cli import main
    from fairspline.errors import InvalidInputError

    doc = _curve(client)
    kind, options = library
    with pytest.raises(InvalidInputError) as exc:
        targets.from_options(kind, _as_bspline(doc), **options)
    assert str(exc.value) == message
    body = _assert_4xx(client.post("/api/target", json={"curve": doc, **request_fields}), 400)
    assert body["detail"] == message
    path = tmp_path / "curve.json"
    path.write_text(json.dumps(doc))
    for command in ("target", "fair"):
        assert main([command, str(path), *cli_options, "-o", str(tmp_path / "out.json")]) == 2
        assert capsys.readouterr().err.strip() == f"fairspline {command}: error: {message}"
    assert not (tmp_path / "out.json").exists()


def test_a_target_document_with_a_zero_radius_is_refused_by_fair_with_the_same_words(client):
    # /api/fair used to run such a target (no check on this path): now the document cannot be read
    doc = _curve(client)
    target = {"kind": "polynomial", "space": "radius", "coefficients": [1.0, -2.0]}
    body = _assert_4xx(client.post("/api/fair", json={"curve": doc, "target": target, "stream": False}), 400)
    assert body["detail"].endswith("target must have a non-zero radius (finite curvature) on 0 <= s_bar <= 1; "
                                   "got radius 0 at s_bar = 0.5"), body["detail"]

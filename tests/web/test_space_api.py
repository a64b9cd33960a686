"""The editor's API with space curves: [x, y, z] points and curves in, and for a space curve
/api/analyze's torsion and Frenet frame, against the helix's closed forms.

The helix (r cos t, r sin t, c t): kappa = r / (r^2 + c^2), tau = c / (r^2 + c^2), the principal
normal N = -(cos t, sin t, 0) (toward the axis) and the binormal B = (c sin t, -c cos t, r) /
sqrt(r^2 + c^2).
"""

from __future__ import annotations

import base64

import numpy as np
import pytest

R, C = 2.0, 0.5


def _helix_points(n=25, turns=2.0):
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    return np.c_[R * np.cos(t), R * np.sin(t), C * t]


@pytest.fixture(scope="module")
def helix(client):
    r = client.post("/api/interpolate", json={"points": _helix_points().tolist()})
    assert r.status_code == 200, r.text
    return r.json()


def test_interpolate_takes_space_points_and_gives_a_space_curve(helix):
    cps = helix["curve"]["control_points"]
    assert {len(p) for p in cps} == {3}
    assert helix["report"]["system"] == "determined"
    assert helix["report"]["max_position_error"] < 1e-9
    # the perimeter of two turns, 4 pi sqrt(r^2 + c^2), to the interpolation's accuracy
    assert np.isclose(helix["report"]["perimeter"], 4 * np.pi * np.hypot(R, C), rtol=1e-3)


def test_analyze_gives_a_space_curve_its_torsion_and_frenet_frame(client, helix):
    r = client.post("/api/analyze", json={"curve": helix["curve"], "samples": 201})
    assert r.status_code == 200, r.text
    p = r.json()["profile"]
    assert p["dimension"] == 3
    s_bar = np.array(p["s_bar"])
    mid = (s_bar > 0.25) & (s_bar < 0.75)  # away from the natural ends (R'' = 0 there)
    kappa, tau = np.array(p["kappa"], dtype=float), np.array(p["tau"], dtype=float)
    assert np.allclose(kappa[mid], R / (R**2 + C**2), rtol=5e-3)
    assert np.allclose(tau[mid], C / (R**2 + C**2), rtol=5e-3)
    pts, n, b = (np.array(p[k], dtype=float)[mid] for k in ("points", "normals", "binormals"))
    radial = pts[:, :2] / np.linalg.norm(pts[:, :2], axis=1, keepdims=True)
    assert np.allclose(n[:, :2], -radial, atol=5e-3) and np.allclose(n[:, 2], 0, atol=5e-3)
    assert np.allclose(b[:, 2], R / np.hypot(R, C), atol=5e-3)
    assert np.allclose(b[:, 0] * radial[:, 1] - b[:, 1] * radial[:, 0], C / np.hypot(R, C), atol=5e-3)
    # knots of the space curve, with their points
    assert len(p["knot_points"]) == 25 and {len(q) for q in p["knot_points"]} == {3}


def test_analyze_writes_undefined_torsion_as_null(client):
    # a straight line in space: kappa = 0 everywhere, so tau and the Frenet frame are undefined
    pts = np.outer(np.linspace(0, 1, 8), [1.0, 2.0, 2.0])
    curve = client.post("/api/interpolate", json={"points": pts.tolist()}).json()["curve"]
    p = client.post("/api/analyze", json={"curve": curve, "samples": 11, "analysis": False}).json()["profile"]
    assert p["tau"] == [None] * 11
    assert p["normals"] == [[None] * 3] * 11 and p["binormals"] == [[None] * 3] * 11
    assert np.allclose(p["kappa"], 0, atol=1e-9)


def test_a_planar_profile_is_unchanged(client):
    pts = [[0, 0], [1, 0.8], [2, 1.1], [3, 0.9], [4, 0.3], [5, -0.1]]
    curve = client.post("/api/interpolate", json={"points": pts}).json()["curve"]
    out = client.post("/api/analyze", json={"curve": curve, "samples": 5}).json()
    assert out["profile"]["dimension"] == 2
    assert out["profile"]["tau"] is None and out["profile"]["binormals"] is None
    assert out["analysis"]["n_inflections"] >= 0 and out["analysis_error"] is None


@pytest.mark.parametrize("route, body", [
    ("/api/interpolate", {"points": [[0, 0], [1, 1, 1], [2, 0]]}),
    ("/api/gradients", {"points": [[0, 0, 0], [1, 1], [2, 0, 1]]}),
    ("/api/analyze", {"curve": {"degree": 1, "knots": [0, 0, 1, 1], "control_points": [[0, 0], [1, 1, 1]]}}),
])
def test_points_of_mixed_dimension_are_refused(client, route, body):
    r = client.post(route, json=body)
    assert r.status_code == 422
    assert "must all have the dimension of the first" in r.json()["detail"]


def test_import_reads_space_points_and_space_curves(client, helix):
    csv = "x,y,z\n" + "\n".join(",".join(f"{v:.12g}" for v in p) for p in _helix_points(9))
    r = client.post("/api/import", json={"filename": "helix.csv", "content_base64": base64.b64encode(csv.encode()).decode()})
    assert r.status_code == 200, r.text
    assert r.json()["kind"] == "points" and np.allclose(r.json()["points"], _helix_points(9), atol=1e-10)
    import json

    doc = json.dumps(helix["curve"]).encode()
    r = client.post("/api/import", json={"filename": "helix.json", "content_base64": base64.b64encode(doc).decode()})
    assert r.status_code == 200, r.text
    assert r.json()["kind"] == "curve" and r.json()["curve"]["control_points"] == helix["curve"]["control_points"]


TORSION = {"format": "fairspline.target", "version": 1, "kind": "polynomial", "space": "torsion",
           "coefficients": [C / (R**2 + C**2)], "meta": {}}
PLANAR = {**TORSION, "coefficients": [0.0]}


def test_a_torsion_target_with_an_arc_makes_the_helix_target(client, helix):
    kappa, tau = R / (R**2 + C**2), C / (R**2 + C**2)
    r = client.post("/api/target", json={"curve": helix["curve"], "kind": "arc", "params": {"radius": 1 / kappa},
                                         "torsion": TORSION, "torsion_weight": 2.0})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["target"]["kind"] == "space" and out["target"]["torsion_weight"] == 2.0
    assert out["target"]["curvature"]["kind"] == "arc" and out["target"]["torsion"]["coefficients"] == [tau]
    assert np.allclose(out["curvature"], kappa) and np.allclose(out["torsion"], tau)
    # curvature free (kind none): only the torsion is prescribed
    r = client.post("/api/target", json={"curve": helix["curve"], "kind": "none", "torsion": TORSION})
    assert r.status_code == 200, r.text
    assert r.json()["curvature"] is None and r.json()["radius"] is None and r.json()["rms_curvature_error"] is None


def test_the_planar_targets_torsion_error_is_tau_over_kappa(client, helix):
    # with the arc's curvature as the scale k = kappa_hat, |tau - 0| / max(0, k) = tau / kappa = c / r
    # on the helix; the stations near the natural ends (tau large or undefined) make the rms larger
    kappa = R / (R**2 + C**2)
    out = client.post("/api/target", json={"curve": helix["curve"], "kind": "arc", "params": {"radius": 1 / kappa},
                                           "torsion": PLANAR, "samples": 401}).json()
    assert C / R - 0.02 < out["rms_torsion_error"] < C / R + 0.1
    assert out["max_torsion_error"] >= out["rms_torsion_error"]
    # per station the error is the larger of the radius and torsion errors
    assert out["rms_relative_error"] >= max(out["rms_torsion_error"] - 1e-12, 0)


@pytest.mark.parametrize("target", [{"format": "fairspline.target", "version": 1, "kind": "space", "curvature": None,
                                     "torsion": PLANAR, "torsion_weight": 1.0, "meta": {}}, TORSION])
def test_the_fair_answers_errors_agree_with_the_librarys_own(client, helix, target):
    # the web's error of the modified curve is the figure fs.fair reports for space curves, on the
    # fairing's own stations
    from fairspline.fairing import default_samples
    from fairspline.io.json_ import curve_from_dict

    m = default_samples(curve_from_dict(helix["curve"]))
    r = client.post("/api/fair", json={"curve": helix["curve"], "target": target, "stream": False, "max_iterations": 4,
                                       "samples": m})
    assert r.status_code == 200, r.text
    out = r.json()
    assert {len(p) for p in out["curve"]["control_points"]} == {3}
    assert np.isclose(out["error"]["rms_relative_error"], out["rms_relative_error"], rtol=1e-6)
    assert out["error"]["torsion"] is not None


def test_a_torsion_target_is_refused_for_a_planar_curve_and_must_be_a_torsion_target(client, helix):
    pts = [[0, 0], [1, 0.8], [2, 1.1], [3, 0.9], [4, 0.3]]
    planar = client.post("/api/interpolate", json={"points": pts}).json()["curve"]
    r = client.post("/api/target", json={"curve": planar, "kind": "arc", "params": {"radius": 2.0}, "torsion": TORSION})
    assert r.status_code == 400 and r.json()["detail"].startswith("torsion must be null for a planar curve")
    arc = {"format": "fairspline.target", "version": 1, "kind": "arc", "space": "radius", "radius": 2.0, "meta": {}}
    r = client.post("/api/target", json={"curve": helix["curve"], "kind": "none", "torsion": arc})
    assert r.status_code == 400 and r.json()["detail"].startswith("torsion must be a torsion target document")
    r = client.post("/api/target", json={"curve": helix["curve"], "kind": "none"})
    assert r.status_code == 400 and r.json()["detail"].startswith("kind must name a target family")

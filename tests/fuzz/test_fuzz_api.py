"""Fuzz the editor's API: any JSON body to any route is answered, never a 5xx, detail one line.

Bodies are drawn from a grammar near the real requests (curves, points, targets with hostile
numbers, wrong types, deep nesting, extra fields) and from free JSON, and also sent as raw
bytes.  Uploads of mutated files go through ``/api/import``.
"""

import base64
import json

import pytest
from fuzz_support import EXAMPLES, client  # noqa: F401 - a fixture
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("fastapi")

ROUTES = ["/api/interpolate", "/api/fit", "/api/gradients", "/api/analyze", "/api/target", "/api/fair", "/api/export",
          "/api/import"]

numbers = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64),
    st.sampled_from([0.0, -0.0, 1e-320, 1e-300, 1e9, -1e9, 1e12, 5e-324]),
    st.integers(-(10**20), 10**20),
)
point = st.lists(numbers, min_size=0, max_size=3)
points = st.lists(point, min_size=0, max_size=12)
knots = st.lists(numbers, min_size=0, max_size=24)
curve = st.fixed_dictionaries(
    {"degree": st.one_of(st.integers(-2, 30), numbers), "knots": knots, "control_points": points},
    optional={"format": st.sampled_from(["fairspline.curve", "x"]), "closed": st.booleans(),
              "meta": st.dictionaries(st.text(max_size=5), st.integers(), max_size=3)},
)
target = st.fixed_dictionaries(
    {"kind": st.sampled_from(["polynomial", "arc", "clothoid", "smoothed", "x"])},
    optional={"coefficients": st.lists(numbers, max_size=5), "radius": numbers, "space": st.sampled_from(["radius", "curvature"])},
)
json_values = st.recursive(st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=8)),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
                           max_leaves=20)
body = st.fixed_dictionaries(
    {},
    optional={
        "points": points, "curve": curve, "target": target, "gradients": st.lists(point, max_size=6),
        "method": st.sampled_from(["natural", "gradients", "x"]), "samples": st.integers(-5, 20000),
        "max_iterations": st.integers(-1, 3), "stream": st.booleans(), "format": st.sampled_from(["json", "step", "dxf", "svg", "x"]),
        "kind": st.sampled_from(["polynomial_fit", "arc", "document", "smoothed"]), "radius_limit": numbers,
        "filename": st.sampled_from(["a.json", "a.csv", "a.dxf", "a.step", "a", "../x.json"]),
        "content_base64": st.binary(max_size=200).map(lambda b: base64.b64encode(b).decode()),
        "extra": json_values,
    },
)


def _check(response) -> None:
    assert response.status_code < 500, response.text[:500]
    if response.status_code >= 400:
        detail = response.json()["detail"]
        assert isinstance(detail, str) and "\n" not in detail and len(detail) <= 500


@settings(max_examples=EXAMPLES * 4, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(route=st.sampled_from(ROUTES), payload=st.one_of(body, json_values))
def test_any_json_body_gets_an_answer_below_500(client, route, payload):  # noqa: F811 - the fixture imported above
    if isinstance(payload, dict) and route == "/api/fair":
        payload = {**payload, "stream": False, "max_iterations": 2}
    _check(client.post(route, json=payload))


@settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow])
@given(route=st.sampled_from(ROUTES), raw=st.one_of(st.binary(max_size=300), st.just(b"[" * 100_000), st.just(b'{"a":' * 5000)))
def test_any_bytes_get_an_answer_below_500(client, route, raw):  # noqa: F811 - the fixture imported above
    _check(client.post(route, content=raw, headers={"content-type": "application/json"}))


@settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow])
@given(depth=st.integers(60, 3000), suffix=st.sampled_from([".json"]))
def test_deeply_nested_uploads_are_refused(client, depth, suffix):  # noqa: F811 - the fixture imported above
    doc = '{"format": "fairspline.design", "x": ' + "[" * depth + "]" * depth + "}"
    r = client.post("/api/import", json={"filename": "d" + suffix, "content_base64": base64.b64encode(doc.encode()).decode()})
    _check(r)
    if depth > 64:
        assert r.status_code == 400
    else:
        json.loads(r.text)

"""Fuzz every reader with mutated files: a bad file is a FairsplineError, never anything else.

Mutations of a good seed file (tests/fuzz/conftest.py): truncation, byte changes, insertions,
deletions, duplicated chunks and hostile numbers.  A reader may accept a mutant (it is still
a valid file) or refuse it with a FairsplineError whose message is one short line; any other
exception -- RecursionError, ZeroDivisionError, IndexError, a crash of the CAD library -- is a
bug.  CAD files are read the way the command line and the server read them: in a child
process (fairspline.io._isolate).
"""

import pytest
from fuzz_support import CAD_EXAMPLES, EXAMPLES, seed_files  # noqa: F401 - a fixture
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fairspline.errors import FairsplineError
from fairspline.io import read_curve, read_input

HOSTILE = [b"1e308", b"-1e308", b"1e-320", b"NaN", b"Infinity", b"[" * 2000, b"9" * 400, b"\x00", b"\xff\xfe", b"\r"]


@st.composite
def mutants(draw, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["truncate", "set", "insert", "delete", "dup", "hostile"]))
        i = draw(st.integers(0, max(len(b) - 1, 0)))
        if op == "truncate":
            b = b[:i]
        elif op == "set" and b:
            b[i] = draw(st.integers(0, 255))
        elif op == "insert":
            b[i:i] = draw(st.binary(min_size=1, max_size=32))
        elif op == "delete":
            del b[i : i + draw(st.integers(1, 200))]
        elif op == "dup":
            j = draw(st.integers(0, max(len(b) - 1, 0)))
            b[i:i] = b[min(i, j) : max(i, j)][:2048] * draw(st.integers(1, 4))
        else:
            b[i:i] = draw(st.sampled_from(HOSTILE))
    return bytes(b)


def _read(kind: str, path) -> None:
    try:
        if kind == "curve":
            read_curve(path) if path.suffix != ".json" else read_input(str(path), kind="curve")
        else:
            read_input(str(path), kind="points")
    except FairsplineError as exc:
        text = str(exc)
        assert "\n" not in text.strip() and len(text) < 1000, text[:2000]


CASES = [
    ("curve.json", "curve", EXAMPLES),
    ("points.json", "points", EXAMPLES),
    ("csv", "points", EXAMPLES),
    ("dat", "points", EXAMPLES),
    ("txt", "points", EXAMPLES),
    ("curve.dxf", "curve", EXAMPLES),
    ("curve.step", "curve", CAD_EXAMPLES),
    ("curve.iges", "curve", CAD_EXAMPLES),
    ("curve.3dm", "curve", CAD_EXAMPLES),
]


@pytest.mark.parametrize(("name", "kind", "examples"), CASES, ids=[c[0] for c in CASES])
def test_a_mutated_file_is_read_or_refused_with_one_line(seed_files, tmp_path_factory, name, kind, examples):  # noqa: F811 - the fixture imported above
    if name.endswith((".step", ".iges")):
        pytest.importorskip("OCP")
    if name.endswith(".3dm"):
        pytest.importorskip("rhino3dm")
    if name.endswith(".dxf"):
        pytest.importorskip("ezdxf")
    seed_path, data = seed_files[name]
    tmp = tmp_path_factory.mktemp("fuzz")
    target = tmp / seed_path.name

    @settings(max_examples=examples, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(mutants(data))
    def run(mutant: bytes) -> None:
        target.write_bytes(mutant)
        _read(kind, target)

    run()

"""Structure-aware fuzzing of the STEP and IGES readers: each mutant is refused or read correctly.

Mutations know the formats: STEP entity references (in the control-point list and inside
points), knot lists (order, multiplicities, a knot dropped or repeated) and coordinate types
(strings, references, ``$``, enumerations, too many or too few); IGES truncation at section
and line boundaries, parameter counts (K, M, a parameter dropped or added) and the terminate
line's counts.  Each read (in the child process, as the command line reads) must either
raise a FormatError (exit 2) or give a curve that agrees with the entity the mutant declares
(fairspline.io._cadcheck, evaluated independently with scipy).  Anything else -- another
exception, or a curve OCCT "repaired" into something the file does not say -- fails.

``FAIRSPLINE_FUZZ_EXAMPLES`` scales the cases (a fifth of it per format; ``make fuzz``: 200).
The tally is printed: ``FAIRSPLINE_FUZZ_EXAMPLES=1000 pytest -s tests/fuzz/test_fuzz_cad_structure.py``.
"""

import re

import numpy as np
import pytest
from fuzz_support import CAD_EXAMPLES, seed_files  # noqa: F401 - a fixture
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fairspline.errors import FormatError
from fairspline.io import read_curve

COORDINATES = ["'abc'", "#{self}", "#{other}", "$", ".T.", "*", "1.0,2.0", "", "1E400", "(1.0)"]


@st.composite
def step_mutants(draw, text: str) -> str:
    for _ in range(draw(st.integers(1, 2))):
        op = draw(st.sampled_from(["reference", "knots", "multiplicity", "coordinate"]))
        if op == "reference":  # a control point reference changed: to itself, another or nothing
            refs = list(re.finditer(r"#\d+", text[text.find("B_SPLINE_CURVE_WITH_KNOTS") :].split(".UNSPECIFIED.")[0]))
            if not refs:
                continue
            m = refs[draw(st.integers(1, len(refs) - 1))] if len(refs) > 1 else refs[0]
            start = text.find("B_SPLINE_CURVE_WITH_KNOTS") + m.start()
            new = draw(st.sampled_from(["#17", "#18", "#1", "#999", "#16", "#12", "#13"]))
            text = text[:start] + new + text[start + len(m.group()) :]
        elif op in ("knots", "multiplicity"):
            m = re.search(r"\),\(([^()]*)\),\(([^()]*)\),\.[A-Z_]+\.\);", text, re.S)
            if not m:
                continue
            group = 1 if op == "multiplicity" else 2
            items = m.group(group).split(",")
            i = draw(st.integers(0, len(items) - 1))
            how = draw(st.sampled_from(["swap", "drop", "dup", "bump", "float"]))
            if how == "swap" and len(items) > 1:
                j = draw(st.integers(0, len(items) - 1))
                items[i], items[j] = items[j], items[i]
            elif how == "drop" and len(items) > 1:
                del items[i]
            elif how == "dup":
                items.insert(i, items[i])
            elif how == "bump":
                items[i] = str(int(items[i]) + draw(st.sampled_from([-1, 1, 5]))) if group == 1 else "1.05E+00"
            else:
                items[i] = items[i].strip() + ".5" if group == 1 else "'x'"
            text = text[: m.start(group)] + ",".join(items) + text[m.end(group) :]
        else:  # a coordinate of one point replaced, added or removed
            points = list(re.finditer(r"#(\d+) = CARTESIAN_POINT\('',\(([^()]*)\)\)", text))
            m = points[draw(st.integers(0, len(points) - 1))]
            coords = m.group(2).split(",")
            i = draw(st.integers(0, len(coords) - 1))
            coords[i] = draw(st.sampled_from(COORDINATES)).format(self=m.group(1), other=int(m.group(1)) + 1)
            text = text[: m.start(2)] + ",".join(c for c in coords if c or len(coords) > 1) + text[m.end(2) :]
    return text


@st.composite
def iges_mutants(draw, text: str) -> str:
    lines = text.splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 2))):
        op = draw(st.sampled_from(["section", "line", "k", "m", "drop", "add", "terminate"]))
        if op == "section":  # cut at a section boundary (just before S, G, D, P or T)
            letter = draw(st.sampled_from("GDPT"))
            first = next((i for i, ln in enumerate(lines) if ln[72:73] == letter), len(lines))
            lines = lines[:first]
        elif op == "line" and lines:  # cut after any line, or inside one
            i = draw(st.integers(1, len(lines)))
            lines = lines[:i]
            if draw(st.booleans()):
                lines[-1] = lines[-1][: draw(st.integers(0, 79))]
        elif op in ("k", "m", "drop", "add"):
            i = next((i for i, ln in enumerate(lines) if ln.startswith("126,")), None)
            if i is None:
                continue
            data = lines[i][:64].rstrip().split(",")
            if op in ("k", "m"):
                j = 1 if op == "k" else 2
                data[j] = str(max(0, int(data[j]) + draw(st.sampled_from([-2, -1, 1, 3]))))
            elif op == "drop":
                del data[draw(st.integers(3, len(data) - 2))]
            else:
                data.insert(draw(st.integers(3, len(data) - 1)), draw(st.sampled_from(["0.5", "", "1.0D0", "X"])))
            lines[i] = ",".join(data).ljust(64)[:64] + lines[i][64:]
        elif op == "terminate" and lines and lines[-1][72:73] == "T":
            f = draw(st.integers(0, 3))
            field = lines[-1][8 * f : 8 * f + 8]
            value = int(field[1:]) + draw(st.sampled_from([-1, 1, 10]))
            lines[-1] = lines[-1][: 8 * f] + field[0] + str(value).rjust(7) + lines[-1][8 * f + 8 :]
    return "".join(lines)


def _agrees(curve, declared) -> bool:
    """The curve read equals the declared entity where it is defined (trimming allowed)."""
    from scipy.interpolate import BSpline as SciBSpline

    d = declared
    dim = curve.control_points.shape[1]
    if d.degree != curve.degree or (dim == 2 and np.any(d.poles[:, 2] != 0)):
        return False
    entity = SciBSpline(d.knots, d.poles[:, :dim], d.degree)
    t = np.linspace(*curve.domain, 200)
    scale = max(1.0, float(np.abs(d.poles).max()))
    return bool(np.abs(curve.evaluate(t) - entity(t)).max() <= 1e-9 * scale)


TALLY: dict[str, dict[str, int]] = {}


@pytest.mark.parametrize("suffix", [".step", ".iges"])
def test_a_structurally_mutated_cad_file_is_refused_or_read_as_declared(seed_files, tmp_path_factory, suffix):  # noqa: F811
    pytest.importorskip("OCP")
    pytest.importorskip("scipy")
    from fairspline.io._cadcheck import check_iges, check_step

    check = check_step if suffix == ".step" else check_iges
    seed_path, data = seed_files["curve" + suffix]
    target = tmp_path_factory.mktemp("fuzz-cad") / seed_path.name
    tally = TALLY.setdefault(suffix, {"exit 2": 0, "exit 0, agrees": 0, "anything else": 0})
    strategy = step_mutants if suffix == ".step" else iges_mutants
    other: list[str] = []

    @settings(max_examples=CAD_EXAMPLES, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
              deadline=None)
    @given(strategy(data.decode("latin-1")))
    def run(mutant: str) -> None:
        target.write_bytes(mutant.encode("latin-1"))
        try:
            curve = read_curve(target)
        except FormatError as exc:
            assert "\n" not in str(exc).strip() and len(str(exc)) < 1000
            tally["exit 2"] += 1
            return
        except Exception as exc:  # noqa: BLE001 - counted, then failed below
            tally["anything else"] += 1
            other.append(f"{type(exc).__name__}: {exc}")
            raise
        declared = check(target.read_bytes(), target)
        if declared and any(_agrees(curve, d) for d in declared):
            tally["exit 0, agrees"] += 1
        else:
            tally["anything else"] += 1
            other.append("accepted a curve that disagrees with the file")
            raise AssertionError(f"read a curve that disagrees with the entity: {mutant[:4000]}")

    run()
    print(f"\nfuzz {suffix}: {sum(tally.values())} cases: " + ", ".join(f"{k} {v}" for k, v in tally.items()))
    assert not other, other[:3]

"""Structure-aware fuzzing: mutations that keep a file's framing and break its meaning.

- DXF: the group codes and values of the SPLINE entity (degree, flags, counts, knots, control
  points, weights) are changed, deleted, duplicated or renumbered.  A mutant must be refused
  (a FairsplineError: exit 2 on the command line) or read as the curve that ezdxf itself
  parses from the entity (its knots and control points evaluated by ezdxf's own B-spline).
- 3dm: the file is cut at or near a chunk boundary of its tables (top-level chunks and the
  records inside tables).  A truncated file must be refused or give the original curve.
- .dat: the counts line of a Lednicer file is rewritten (other counts, negative, fractional)
  and the blocks lose or repeat lines.  A file whose counts disagree with its blocks must be
  refused; one whose counts agree must read as its blocks reassembled.

Each test tallies its cases as ``exit 2`` (refused), ``exit 0 agreeing`` or ``other`` and
fails on any ``other``; ``pytest -s`` prints the tally.  ``FAIRSPLINE_FUZZ_EXAMPLES`` scales the
run like the other fuzz tests (DXF and .dat get that many cases, 3dm -- a child process per
read -- a fifth of it).
"""

import collections
import re
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
from fuzz_support import CAD_EXAMPLES, EXAMPLES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fairspline as fs
from fairspline.errors import FairsplineError
from fairspline.io import read_curve, read_points, write_curve

CORPUS = Path(__file__).resolve().parent.parent / "data" / "corpus" / "airfoils"
OUTCOMES = ("exit 2", "exit 0 agreeing", "other")


def _curve():
    x = np.linspace(0, 10, 10)
    return fs.interpolate(np.c_[x, np.sin(x)]).curve


def _settings(examples):
    return settings(max_examples=examples, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _report(name, tally, others):
    counts = ", ".join(f"{k}: {tally[k]}" for k in OUTCOMES)
    print(f"\n{name}: {sum(tally.values())} cases ({counts})")
    assert not others, f"{name}: {len(others)} cases neither refused nor read as they should be; first: {others[0]}"


# --- DXF: group codes of the SPLINE entity --------------------------------------------------

SPLINE_CODES = ["70", "71", "72", "73", "74", "40", "41", "42", "43", "10", "20", "30"]
HOSTILE_VALUES = ["0", "-1", "1", "2", "5", "6", "99", "100000", "1e308", "-1e308", "nan", "inf", "3.5", "", "abc", "1e-320"]


def _pairs(text):
    lines = text.split("\n")
    return [(lines[i], lines[i + 1]) for i in range(0, len(lines) - 1, 2)], lines[len(lines) - len(lines) % 2 :]


def _spline_span(pairs):
    start = next(i for i, (c, v) in enumerate(pairs) if c.strip() == "0" and v.strip() == "SPLINE")
    end = next(i for i in range(start + 1, len(pairs)) if pairs[i][0].strip() == "0")
    return start + 1, end  # the SPLINE's own pairs, after "0 SPLINE"


@st.composite
def dxf_mutants(draw, text: str) -> str:
    pairs, tail = _pairs(text)
    for _ in range(draw(st.integers(1, 3))):
        lo, hi = _spline_span(pairs)
        codes = [i for i in range(lo, hi) if pairs[i][0].strip() in SPLINE_CODES]
        if not codes:
            break
        i = draw(st.sampled_from(codes))
        code, value = pairs[i]
        op = draw(st.sampled_from(["value", "nudge", "delete", "duplicate", "renumber", "swap"]))
        if op == "value":
            pairs[i] = (code, draw(st.sampled_from(HOSTILE_VALUES)))
        elif op == "nudge":
            try:
                v = float(value)
            except ValueError:
                v = 0.0
            v = v if abs(v) < 1e300 else 0.0  # (nan and inf too)
            step = draw(st.sampled_from([-1, 1, -2, 2])) if code.strip() in ("70", "71", "72", "73", "74") else draw(st.sampled_from([-0.5, 0.5, 1e-9, 10.0]))
            nv = v + step
            pairs[i] = (code, str(int(nv)) if code.strip() in ("70", "71", "72", "73", "74") else repr(nv))
        elif op == "delete":
            del pairs[i]
        elif op == "duplicate":
            pairs.insert(i, pairs[i])
        elif op == "renumber":
            pairs[i] = (code[: len(code) - len(code.lstrip())] + draw(st.sampled_from(SPLINE_CODES + ["11", "21", "31", "12", "999"])), value)
        else:
            j = draw(st.sampled_from(codes))
            pairs[i], pairs[j] = pairs[j], pairs[i]
    return "\n".join(f"{c}\n{v}" for c, v in pairs) + ("\n" + "\n".join(tail) if tail else "")


def _ezdxf_curve_agrees(path, curve):
    """Whether ezdxf's own reading of the first SPLINE with control points is ``curve``."""
    import ezdxf
    from ezdxf.math import BSpline as EzBSpline

    doc = ezdxf.readfile(str(path))
    spline = next(e for e in doc.modelspace() if e.dxftype() == "SPLINE" and e.control_point_count() > 0)
    k = np.asarray(spline.knots, dtype=float)
    weights = list(spline.weights) or None
    tool = EzBSpline(spline.control_points, int(spline.dxf.degree) + 1, k.tolist(), weights)
    t = np.linspace(*curve.domain, 57)
    u = t if k[0] == 0.0 else (t - k[0]) / (k[-1] - k[0])
    theirs = np.asarray([tuple(p) for p in tool.points(u.tolist())], dtype=float)
    ours = np.asarray(curve.evaluate(t), dtype=float)
    ours = ours if ours.shape[1] == 3 else np.c_[ours, np.zeros(len(ours))]
    scale = max(float(np.ptp(theirs, axis=0).max()), 1e-300)
    return bool(np.all(np.isfinite(theirs)) and np.abs(ours - theirs).max() <= 1e-9 * scale)


def test_dxf_group_code_mutants_are_refused_or_read_as_ezdxf_reads_them(tmp_path):
    pytest.importorskip("ezdxf")
    seed = write_curve(_curve(), tmp_path / "seed.dxf").read_text()
    target = tmp_path / "m.dxf"
    tally: collections.Counter = collections.Counter()
    others: list[str] = []

    @_settings(EXAMPLES)
    @given(dxf_mutants(seed))
    def run(mutant: str) -> None:
        target.write_text(mutant)
        try:
            curve = read_curve(target)
        except FairsplineError as exc:
            assert "\n" not in str(exc).strip()
            tally["exit 2"] += 1
            return
        except Exception as exc:  # noqa: BLE001 - the tally names it
            tally["other"] += 1
            others.append(f"{type(exc).__name__}: {exc}")
            return
        try:
            agrees = _ezdxf_curve_agrees(target, curve)
        except Exception as exc:  # noqa: BLE001 - ezdxf cannot evaluate what we accepted
            agrees, why = False, f"accepted, but ezdxf's evaluation fails: {type(exc).__name__}: {exc}"
        else:
            why = "accepted a curve that differs from ezdxf's reading"
        tally["exit 0 agreeing" if agrees else "other"] += 1
        if not agrees:
            others.append(why)

    run()
    _report("DXF group codes", tally, others)


# --- 3dm: truncation at table boundaries ---------------------------------------------------


def _chunk_boundaries(data: bytes) -> list[int]:
    """Offsets where a top-level chunk of a 3dm file (version 5 and later: 4-byte type code and
    8-byte length) or a record inside a table chunk starts or ends."""
    out = {32, len(data)}

    def walk(pos: int, end: int, depth: int) -> bool:
        found = []
        while pos + 12 <= end:
            tc, value = struct.unpack_from("<Iq", data, pos)
            short = bool(tc & 0x80000000)
            nxt = pos + 12 + (0 if short or value < 0 else value)
            if nxt > end:
                return False
            found.append((pos, tc, value, short, nxt))
            pos = nxt
        if pos != end:
            return False
        for start, tc, value, short, nxt in found:
            out.update((start, start + 12, nxt))
            if depth == 0 and not short and tc & 0x10000000 and value > 12:
                walk(start + 12, nxt, depth + 1)
        return True

    walk(32, len(data), 0)
    return sorted(out)


def test_3dm_truncated_at_table_boundaries_is_refused_or_the_original_curve(tmp_path):
    pytest.importorskip("rhino3dm")
    seed = write_curve(_curve(), tmp_path / "seed.3dm")
    original = read_curve(seed)
    data = seed.read_bytes()
    cuts = sorted({min(max(b + d, 0), len(data) - 1) for b in _chunk_boundaries(data) for d in (-1, 0, 1, 4, 8)})
    target = tmp_path / "m.3dm"
    tally: collections.Counter = collections.Counter()
    others: list[str] = []

    @_settings(CAD_EXAMPLES)
    @given(st.sampled_from(cuts))
    def run(cut: int) -> None:
        target.write_bytes(data[:cut])
        try:
            curve = read_curve(target)  # in a child process (fairspline.io._isolate)
        except FairsplineError as exc:
            assert "\n" not in str(exc).strip()
            tally["exit 2"] += 1
            return
        except Exception as exc:  # noqa: BLE001 - the tally names it
            tally["other"] += 1
            others.append(f"cut at {cut}: {type(exc).__name__}: {exc}")
            return
        same = (
            curve.degree == original.degree
            and np.array_equal(curve.knots, original.knots)
            and np.array_equal(curve.control_points, original.control_points)
        )
        tally["exit 0 agreeing" if same else "other"] += 1
        if not same:
            others.append(f"cut at {cut} of {len(data)} bytes: read a curve that is not the original")

    run()
    _report("3dm truncation", tally, others)


# --- .dat: Lednicer counts ------------------------------------------------------------------


def _lednicer_blocks(text: str):
    lines = text.splitlines()
    name, counts_line = lines[0], lines[1]
    blocks, current = [], []
    for s in lines[2:]:
        if s.strip():
            current.append(s)
        elif current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    return name, counts_line, blocks


COUNT_FORMS = [lambda n: f"{n}.", lambda n: f"{n}", lambda n: f"{n}.0", lambda n: f"{n + 0.5}", lambda n: f"{-n}."]


@st.composite
def dat_mutants(draw, text: str):
    name, _, (upper, lower) = _lednicer_blocks(text)
    upper, lower = list(upper), list(lower)
    for _ in range(draw(st.integers(0, 2))):
        block = draw(st.sampled_from([upper, lower]))
        i = draw(st.integers(1, len(block) - 1))  # the leading edge (first line) stays
        if draw(st.booleans()):
            del block[i]
        else:
            block.insert(i, block[i])
    counts = []
    for n in (len(upper), len(lower)):
        shift = draw(st.sampled_from([0, 0, 0, -1, 1, -n, 2, 17]))
        form = draw(st.sampled_from(COUNT_FORMS if shift or draw(st.booleans()) else COUNT_FORMS[:3]))
        counts.append(form(n + shift))
    gap = draw(st.sampled_from(["  ", " ", "\t"]))
    body = f"{name}\n{gap}{counts[0]}{gap}{counts[1]}\n\n" + "\n".join(upper) + "\n\n" + "\n".join(lower) + "\n"
    return body, counts, upper, lower


def _whole(cell: str) -> int | None:
    return int(float(cell)) if re.fullmatch(r"[0-9]+(\.0*)?", cell) else None


def test_dat_files_whose_counts_disagree_are_refused(tmp_path):
    seed = (CORPUS / "naca2412.dat").read_text()
    target = tmp_path / "m.dat"
    tally: collections.Counter = collections.Counter()
    others: list[str] = []

    @_settings(EXAMPLES)
    @given(dat_mutants(seed))
    def run(case) -> None:
        text, counts, upper, lower = case
        target.write_text(text)
        agree = [_whole(c) for c in counts] == [len(upper), len(lower)]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                ps = read_points(target)
        except FairsplineError as exc:
            assert "\n" not in str(exc).strip()
            tally["exit 2"] += 1
            if agree:
                others.append(f"counts {counts} agree with blocks of {len(upper)} and {len(lower)}, refused: {exc}")
                tally["exit 2"] -= 1
                tally["other"] += 1
            return
        except Exception as exc:  # noqa: BLE001 - the tally names it
            tally["other"] += 1
            others.append(f"counts {counts}: {type(exc).__name__}: {exc}")
            return
        up = np.array([[float(v) for v in s.split()] for s in upper])
        lo = np.array([[float(v) for v in s.split()] for s in lower])
        expected = np.r_[up[::-1], lo[1:]]
        ok = agree and ps.meta["layout"] == "lednicer" and np.array_equal(ps.points, expected)
        tally["exit 0 agreeing" if ok else "other"] += 1
        if not ok:
            others.append(f"counts {counts} for blocks of {len(upper)} and {len(lower)} lines: read as {ps.meta['layout']}")

    run()
    _report(".dat counts", tally, others)

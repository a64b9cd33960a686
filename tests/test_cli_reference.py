"""docs/cli.md's option lists are the parser's: rendered from it and checked here, so the page
and ``--help`` cannot say different things (scripts/cli_reference.py rewrites the page)."""

import re
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import run

import fairspline
from fairspline.cli import build_parser
from fairspline.cli._reference import COMMON, render
from fairspline.io import json_

PAGE = Path(__file__).resolve().parent.parent / "docs" / "cli.md"
BLOCK = re.compile(r"<!-- options: ([a-z ]+) -->\n(.*?)<!-- end options -->", re.DOTALL)


def _commands():
    return sorted(next(a for a in build_parser()._actions if hasattr(a, "choices") and isinstance(a.choices, dict)).choices)


def test_docs_cli_md_is_what_the_parser_renders():
    text = PAGE.read_text(encoding="utf-8")
    assert render(text) == text, "docs/cli.md is out of date: run python scripts/cli_reference.py"


def test_every_command_has_one_options_list():
    names = [m[1] for m in BLOCK.finditer(PAGE.read_text(encoding="utf-8"))]
    assert sorted(names) == sorted([*_commands(), COMMON])


@pytest.mark.parametrize("command", _commands())
def test_each_listed_option_reads_as_in_help(capsys, command):
    """Every entry of the page's list, name and text, is in ``fairspline COMMAND --help`` as
    argparse prints it (whitespace aside: argparse wraps lines, also at hyphens)."""
    blocks = {m[1]: m[2] for m in BLOCK.finditer(PAGE.read_text(encoding="utf-8"))}
    code, out, _ = run(capsys, command, "--help")
    assert code == 0
    flat = re.sub(r"\s+", "", out)
    entries = re.findall(r"^\s*- `([^`]+)`(?:: (.*))?$", blocks[command] + blocks[COMMON], re.MULTILINE)
    assert entries
    for spelling, text in entries:
        for name in re.findall(r"--?[a-z][a-z0-9-]*", spelling):
            assert name in out, (command, name)
        assert re.sub(r"\s+", "", text) in flat, (command, spelling)


def test_gradient_is_a_direction_and_gradient_vector_exact(capsys, tmp_path):
    """What the page and --help say of the two options is what they do: --gradient-vector gives
    R'(0) exactly, --gradient only its direction (so the curves differ)."""
    vec = ["--gradient-vector", "0:0,5", "--gradient-vector", "1:-1.5,5", "--gradient-vector=-2:10,-3", "--gradient-vector=-1:11,0"]
    points = Path(fairspline.__file__).parent / "data" / "logspiral.csv"
    assert run(capsys, "interpolate", points, *vec, "-o", tmp_path / "v.json")[0] == 0
    direction = [a.replace("--gradient-vector", "--gradient") for a in vec]
    assert run(capsys, "interpolate", points, *direction, "-o", tmp_path / "d.json")[0] == 0
    v, d = json_.read_curve_json(tmp_path / "v.json"), json_.read_curve_json(tmp_path / "d.json")
    assert np.allclose(v.evaluate(0.0, 1).ravel(), [0, 5], atol=1e-9)
    dd = d.evaluate(0.0, 1).ravel()
    assert abs(dd[0]) < 1e-9 * abs(dd[1]) and dd[1] > 0 and abs(dd[1] - 5) > 1e-3
    page = PAGE.read_text(encoding="utf-8")
    entry = re.search(r"^- `--gradient I:DX,DY`: (.*)$", page, re.MULTILINE)[1]
    assert "DIRECTION" in entry and "not dR/dt" in entry
    assert "exact gradient dR/dt" in re.search(r"^- `--gradient-vector I:DX,DY`: (.*)$", page, re.MULTILINE)[1]

"""Every shell example in README.md and docs/*.md runs as written (in-process, through main).

Each document's shell blocks (```sh, ```bash, ```shell, ```console) run line by line, in
order, in one temporary directory per document into which ``fairspline demo --data .`` has
copied the bundled point sets, as the documents say.  A line may be a pipeline
(``a | b | c``) with ``> FILE`` at the end; every stage is ``fairspline ...`` run through
:func:`fairspline.cli.main` with the previous stage's output as stdin.  Each must exit 0, and
the files it names (``-o``, ``--out``, ``--data``, ``>``) must exist afterwards.  Synopsis
notation (``[--x]``, ``A|B``, ``...``) belongs in ```text blocks, never in runnable ones.
"""

from __future__ import annotations

import io
import re
import shlex
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from fairspline.cli import build_parser, main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = {"sh", "bash", "shell", "console"}
FENCE = re.compile(r"^( *)```(\S*)[^\n]*\n(.*?)^\1```", re.M | re.S)
#: Options whose value is a file or directory the command creates.
OUTPUT_OPTIONS = {"-o", "--output", "--out", "--data"}


def blocks(path: Path) -> list[tuple[str, str]]:
    """(language, body) of every fenced code block of a Markdown file."""
    return [(m[2], m[3]) for m in FENCE.finditer(path.read_text(encoding="utf-8"))]


def shell_lines(path: Path) -> list[str]:
    """The command lines of the shell blocks, comments and blank lines left out."""
    lines = []
    for lang, body in blocks(path):
        if lang in SHELL:
            lines += [line for line in body.splitlines() if line.split("#", 1)[0].strip()]
    return lines


def make_targets() -> set[str]:
    return set(re.findall(r"^([A-Za-z][\w-]*):", (ROOT / "Makefile").read_text(), re.M))


def stages(line: str) -> tuple[list[list[str]], str | None]:
    """A command line as the argv of each pipeline stage, and the file of a final ``> FILE``."""
    lexer = shlex.shlex(line, posix=True, punctuation_chars="|&;<>()")
    lexer.whitespace_split = True
    lexer.commenters = "#"
    tokens = list(lexer)
    other = [t for t in tokens if t and set(t) <= set("|&;<>()") and t not in ("|", ">")]
    assert not other, f"{line}: only pipes and a final '> FILE' are run here; got {other}"
    redirect = None
    if ">" in tokens:
        i = tokens.index(">")
        assert i == len(tokens) - 2, f"{line}: '>' must be followed by exactly one file"
        redirect, tokens = tokens[-1], tokens[:i]
    argvs: list[list[str]] = [[]]
    for token in tokens:
        if token == "|":
            argvs.append([])
        else:
            argvs[-1].append(token)
    return argvs, redirect


def outputs(argv: list[str]) -> list[str]:
    """The files and directories a fairspline command line says it creates."""
    named = [value for option, value in zip(argv, argv[1:]) if option in OUTPUT_OPTIONS]
    named += [a.split("=", 1)[1] for a in argv if a.split("=", 1)[0] in OUTPUT_OPTIONS and "=" in a]
    return [n for n in named if n != "-"]


def run_stage(argv: list[str], stdin: bytes, monkeypatch: pytest.MonkeyPatch) -> tuple[int, bytes, str]:
    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8")
    err = io.StringIO()
    with monkeypatch.context() as m:
        m.setattr(sys, "stdin", io.StringIO(stdin.decode("utf-8")))
        m.setattr(sys, "stdout", out)
        m.setattr(sys, "stderr", err)
        code = main(argv)
        out.flush()
    return code, out.buffer.getvalue(), err.getvalue()


def test_runnable_blocks_hold_no_synopsis_notation():
    for doc in DOCUMENTS:
        for lang, body in blocks(doc):
            assert lang, f"{doc.name}: every code block must name its language (text for synopses and output):\n{body}"
        for line in shell_lines(doc):
            argvs, _ = stages(line)
            for argv in argvs:
                code = " ".join(argv)
                assert not re.search(r"[\[\]]|\.\.\.|[A-Za-z0-9]\|[A-Za-z-]", code), f"{doc.name}: synopsis notation in {line!r}"


WITH_EXAMPLES = [d for d in DOCUMENTS if shell_lines(d)]


def test_the_readme_and_the_cli_guide_have_shell_examples():
    assert {"README.md", "cli.md"} <= {d.name for d in WITH_EXAMPLES}


@pytest.mark.parametrize("doc", WITH_EXAMPLES, ids=[d.name for d in WITH_EXAMPLES])
def test_every_shell_example_runs_as_written(doc, tmp_path, monkeypatch):
    lines = shell_lines(doc)
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--data", ".", "-q"]) == 0  # the documents' premise: the bundled point sets are here
    ran = 0
    for line in lines:
        argvs, redirect = stages(line)
        if argvs[0][0] == "make":
            assert len(argvs) == 1 and argvs[0][1] in make_targets(), f"{doc.name}: {line!r} names no Makefile target"
            continue  # installs a virtual environment: not run here
        data = b""
        for argv in argvs:
            assert argv[0] == "fairspline", f"{doc.name}: {line!r} must run fairspline commands only"
            if argv[1] == "serve":
                # it would block serving the editor; the suite starts it in test_cli.py
                build_parser().parse_args(argv[1:])
                continue
            code, data, err = run_stage(argv[1:], data, monkeypatch)
            assert code == 0, f"{doc.name}: {line!r} exited {code}: {err}"
            for name in outputs(argv):
                assert (tmp_path / name).exists(), f"{doc.name}: {line!r} did not write {name}"
        if redirect is not None:
            (tmp_path / redirect).write_bytes(data)
        ran += 1
    assert ran >= 1

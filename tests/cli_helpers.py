"""Running the command line in-process from a test, and the shape of its errors."""

from fairspline.cli import main


def run(capsys, *argv):
    """``fairspline ARGV...`` through :func:`fairspline.cli.main`: (exit code, stdout, stderr)."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err, *fragments):
    """A user mistake: exit 2, one line on stderr holding every fragment, no traceback."""
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for f in fragments:
        assert f in lines[0], lines[0]
    assert "Traceback" not in err
    return lines[0]

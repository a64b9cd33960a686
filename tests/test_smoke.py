"""The installed command works, and works with only the core dependencies (SPEC.md §9)."""

import subprocess
import sys
import textwrap

BLOCK = "import sys\nfor m in ('matplotlib', 'fastapi', 'uvicorn', 'pydantic', 'ezdxf', 'OCP', 'rhino3dm'):\n    sys.modules[m] = None\n"


def python(code, cwd=None):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=120)


def test_version_runs_with_core_only():
    out = subprocess.run([sys.executable, "-m", "fairspline", "--version"], capture_output=True, text=True)
    assert out.returncode == 0
    assert out.stdout.startswith("fairspline ")


def test_version_imports_no_optional_dependency():
    out = python(textwrap.dedent("""
        import sys
        from fairspline.cli import main
        assert main(["--version"]) == 0
        heavy = [m for m in ("matplotlib", "fastapi", "uvicorn", "ezdxf", "OCP", "rhino3dm") if m in sys.modules]
        print("HEAVY", heavy)
    """))
    assert out.returncode == 0, out.stderr
    assert "HEAVY []" in out.stdout


def test_without_extras_commands_name_the_extra_to_install(tmp_path):
    code = BLOCK + textwrap.dedent(f"""
        from fairspline.cli import main
        pts = r"{tmp_path / 'p.csv'}"
        open(pts, "w").write("x,y\\n0,0\\n1,1\\n2,0\\n3,1\\n")
        assert main(["--version"]) == 0
        assert main(["interpolate", pts, "-o", r"{tmp_path / 'c.json'}", "-q"]) == 0   # core only
        print("PLOT", main(["plot", r"{tmp_path / 'c.json'}", "-o", r"{tmp_path / 'c.png'}"]))
        print("SERVE", main(["serve", "--port", "1"]))
    """)
    out = python(code)
    assert out.returncode == 0, out.stderr
    assert "PLOT 2" in out.stdout and "SERVE 2" in out.stdout
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 2 and "Traceback" not in out.stderr
    assert "pip install 'fairspline[plot]'" in lines[0]
    assert "pip install 'fairspline[web]'" in lines[1]

import subprocess
import sys


def test_version_runs_with_core_only():
    out = subprocess.run([sys.executable, "-m", "fairspline", "--version"], capture_output=True, text=True)
    assert out.returncode == 0
    assert out.stdout.startswith("fairspline ")

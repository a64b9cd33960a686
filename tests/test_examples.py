"""The scripts in examples/ run as documented (the README quotes them)."""

import runpy
import shutil
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np

import fairspline as fs

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_quickstart_runs_and_writes_a_faired_curve_a_cad_system_reads(tmp_path, capsys):
    script = tmp_path / "quickstart.py"
    shutil.copy(EXAMPLES / "quickstart.py", script)
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    assert "determined system, passes through the points" in out
    assert "fair: converged" in out
    img = mpimg.imread(tmp_path / "quickstart.png")
    assert img.shape[0] > 200 and np.std(img[..., :3]) > 0.05  # a drawn figure, not a blank canvas
    from OCP.STEPControl import STEPControl_Reader  # OpenCASCADE reads the exported file

    reader = STEPControl_Reader()
    assert int(reader.ReadFile(str(tmp_path / "quickstart.step"))) == 1  # IFSelect_RetDone
    assert reader.TransferRoots() >= 1
    assert fs.io.read_curve(tmp_path / "quickstart.step").degree == 5

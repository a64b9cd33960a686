"""bench/bench_batch.py still runs (tiny sizes; its numbers are read by people, not asserted)."""

import json
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_batch.py"


def test_bench_batch_prints_its_tables(tmp_path):
    out = subprocess.run([sys.executable, str(BENCH), "--outlines", "3", "--workers", "1", "--chunks", "2,12",
                          "--json", str(tmp_path / "b.json")], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "serial (one process)" in out.stdout and "per-task overhead" in out.stdout and "curves per task" in out.stdout
    doc = json.loads((tmp_path / "b.json").read_text())
    assert doc["curves"] == 12 and set(doc["chunks"]) == {"2", "12"} and doc["overhead_ms"] > 0

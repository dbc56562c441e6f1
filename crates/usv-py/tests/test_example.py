"""examples/plan_and_plot.py runs and writes a PNG of the crossing's plan."""

from __future__ import annotations

import struct
import subprocess
import sys

from conftest import PY_ROOT

EXAMPLE = PY_ROOT / "examples" / "plan_and_plot.py"


def test_plan_and_plot_writes_a_png(tmp_path):
    out = tmp_path / "sub" / "plan.png"
    r = subprocess.run(
        [sys.executable, str(EXAMPLE), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "483.4 m" in r.stdout, r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    assert width > 400 and height > 400
    assert len(data) > 20_000  # a picture, not an empty canvas
    # Nothing was written to the default place.
    assert not (tmp_path / "out").exists()

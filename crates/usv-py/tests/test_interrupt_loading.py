"""Ctrl-C stops the loading phases and the potential field from Python: a sweep's maps,
an SBPL problem's grid and the APF descent raise KeyboardInterrupt while they run (the
GIL released, the engine polling the flag), and work whole afterwards."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import usv
from conftest import interrupted

PR2 = Path(__file__).resolve().parents[2] / "usv-lattice" / "tests" / "data" / "sbpl_pr2.mprim"


def test_ctrl_c_interrupts_loading_a_sweep(tmp_path):
    # a sweep naming an 8000 × 8000 PGM (64 MB): its reading takes far longer than 20 ms
    side = 8000
    cells = np.full((side, side), 254, dtype=np.uint8)
    cells[::9, :] = 0
    with open(tmp_path / "large.pgm", "wb") as f:
        f.write(f"P5\n{side} {side}\n255\n".encode())
        f.write(cells.tobytes())
    del cells
    text = (
        'name = "large"\nseed = 1\n[[map]]\npath = "large.pgm"\nresolution_m = 1.0\n'
        "[scenarios.random]\npairs_per_map = 1\nseparation_m = 100.0\n"
    )
    (tmp_path / "s.toml").write_text(text)
    assert interrupted(lambda: usv.Sweep.load(tmp_path / "s.toml")), "load returned first"
    assert interrupted(lambda: usv.Sweep.from_toml(text, tmp_path)), "from_toml returned first"
    # nothing left broken: a small sweep loads whole afterwards
    small = usv.Sweep.from_toml(
        'name = "small"\nseed = 1\n[[map]]\nbundled = "canal"\n'
        "[scenarios.random]\npairs_per_map = 1\nseparation_m = 100.0\n"
    )
    assert small.job_count == 1


def test_ctrl_c_interrupts_reading_an_sbpl_problem(tmp_path):
    n = 3000  # 9 M grid values, 18 MB of text
    header = (
        f"discretization(cells): {n} {n}\nobsthresh: 1\ncost_inscribed_thresh: 1\n"
        "cost_possibly_circumscribed_thresh: 0\ncellsize(meters): 0.025\n"
        "nominalvel(mpersecs): 1.0\ntimetoturn45degsinplace(secs): 2.0\n"
        "start(meters,rads): 0.11 0.11 0\nend(meters,rads): 9.5 9.5 0\nenvironment:\n"
    )
    cfg = tmp_path / "large.cfg"
    cfg.write_text(header + ("0 " * n + "\n") * n)
    assert interrupted(lambda: usv.SbplProblem.load(cfg, PR2)), "load returned first"
    small = tmp_path / "small.cfg"
    small.write_text(header.replace(f"{n} {n}", "400 400") + ("0 " * 400 + "\n") * 400)
    p = usv.SbplProblem.load(small, PR2)
    assert (p.map.width, p.map.height) == (400, 400)


def test_ctrl_c_interrupts_the_potential_field_descent():
    # an open 3 km square crossed in 1 mm steps: millions of steps, far over 20 ms
    water = usv.Map.from_array(np.zeros((3000, 3000), dtype=bool), 1.0)
    far = dict(step_m=0.001, max_steps=10_000_000, stuck_window=10_000_000, stuck_progress_m=0.0)
    assert interrupted(
        lambda: usv.apf(water, (1.0, 1.0), (2999.0, 2999.0), **far)
    ), "apf returned first"
    path = usv.apf(water, (1.0, 1.0), (60.0, 60.0))
    assert path.reached


def test_ctrl_c_interrupts_the_passes_over_a_large_map():
    # 6000 × 6000 cells: each distance field and inflation takes far longer than 20 ms
    cells = np.zeros((6000, 6000), dtype=bool)
    cells[::50, ::3] = True
    big = usv.Map.from_array(cells, 1.0)
    assert interrupted(big.distance_field), "distance_field returned first"
    assert interrupted(lambda: big.inflate(3.0)), "inflate returned first"
    assert interrupted(lambda: big.inflate_clearance(3.0)), "inflate_clearance returned first"
    assert interrupted(lambda: big.inflate_costs(1.0, 5.0)), "inflate_costs returned first"
    # the map is unchanged and the passes work whole on a small one
    assert not big.is_free(0.5, 5999.5) and big.is_free(1.5, 5999.5)
    small = usv.Map.from_array(cells[:100, :100], 1.0)
    assert small.inflate(1.0) != small
    assert small.distance_field().shape == (100, 100)

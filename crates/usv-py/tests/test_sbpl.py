"""SBPL's own environment and primitives through `usv.SbplProblem`: the same cost the CLI's
`usv plan --sbpl-env` gives (the engine test checks it against SBPL's rule), typed errors."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest
import usv

DATA = Path(__file__).resolve().parents[2] / "usv-lattice" / "tests" / "data"
ENV1 = DATA / "sbpl_env1.cfg"
PR2 = DATA / "sbpl_pr2.mprim"


def _plan(problem: usv.SbplProblem) -> usv.Path:
    planner = usv.Planner(problem.map, problem.primitives, sbpl_cost_t45_s=problem.sbpl_cost_t45_s)
    return planner.plan(problem.start, problem.goal, goal_tolerance_m=0.0)


def test_env1_plans_with_the_cost_the_cli_gives(tmp_path: Path) -> None:
    problem = usv.SbplProblem.load(ENV1, PR2)
    assert problem.sbpl_cost_t45_s == 2.0
    # env1's start (0.11, 0.11) is cell (4, 4); its centre is (0.1125, 0.1125).
    assert problem.start[:2] == pytest.approx((0.1125, 0.1125))
    path = _plan(problem)
    out = tmp_path / "plan.json"
    cli = os.environ.get("USV_CLI", "usv")
    subprocess.run(
        [cli, "plan", "--sbpl-env", str(ENV1), "--primitives", str(PR2), "--json", str(out)],
        check=True,
        capture_output=True,
    )
    assert json.loads(out.read_text())["cost"] == path.cost
    # A point slips where a polygon does not: the polygon's path costs at least as much.
    square = [(0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01), (0.01, -0.01)]
    assert _plan(usv.SbplProblem.load(ENV1, PR2, footprint=square)).cost >= path.cost


def test_bad_files_are_typed_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.cfg"
    bad.write_text(ENV1.read_text().replace("obsthresh: 1", "obsthresh: x"))
    with pytest.raises(usv.FileFormatError, match="obsthresh"):
        usv.SbplProblem.load(bad, PR2)
    with pytest.raises(usv.FileFormatError):
        usv.SbplProblem.load(PR2, PR2)
    with pytest.raises(usv.FileFormatError, match="polygon"):
        usv.SbplProblem.load(ENV1, PR2, footprint=[(0.0, 0.0)])


def _corridor(tmp_path: Path, circumscribed: int) -> Path:
    """A graded SBPL grid: a corridor of cells costing 5 between walls (60) that a
    4 cm square overlaps, start and goal 20 cells apart on it."""
    rows = [" ".join(["5" if y == 3 else "60"] * 30) for y in range(7)]
    cfg = tmp_path / f"corridor{circumscribed}.cfg"
    cfg.write_text(
        "discretization(cells): 30 7\nobsthresh: 50\ncost_inscribed_thresh: 50\n"
        f"cost_possibly_circumscribed_thresh: {circumscribed}\ncellsize(meters): 0.025\n"
        "nominalvel(mpersecs): 1.0\ntimetoturn45degsinplace(secs): 2.0\n"
        "start(meters,rads): 0.0625 0.0875 0\nend(meters,rads): 0.5625 0.0875 0\n"
        "environment:\n" + "\n".join(rows) + "\n"
    )
    return cfg


def test_a_polygon_on_a_graded_grid_plans_as_sbpl_plans(tmp_path: Path) -> None:
    # SBPL checks the footprint only where the centre cells reach
    # cost_possibly_circumscribed_thresh: at 6 the corridor (cells of 5) plans, two 8-cell
    # and four 1-cell moves at 500 ms × 6; at 5 the walls refuse every move.
    square = [(0.02, 0.02), (-0.02, 0.02), (-0.02, -0.02), (0.02, -0.02)]
    path = _plan(usv.SbplProblem.load(_corridor(tmp_path, 6), PR2, footprint=square))
    assert path.cost == 3000.0
    with pytest.raises(usv.NoPathError):
        _plan(usv.SbplProblem.load(_corridor(tmp_path, 5), PR2, footprint=square))

"""Sweeps from Python: the local backend, the CLI and the Ray backend give the same table
(all columns but the wall time), a killed worker's task is retried, files read back, and
the summary picture draws the worst runs first."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import usv
from usv import _sweep

SMALL = """
name = "pytest"
seed = 5
[[map]]
bundled = "limfjord_crossing"
name = "crossing"
[[map]]
bundled = "harbour"
[scenarios.random]
pairs_per_map = 2
separation_m = 100.0
[[scenarios.pairs]]
map = "crossing"
start = [0.0, 0.0, 0.0]
goal = [300.0, 300.0, 0.0]
[plan]
max_expansions = 200000
[follow]
[environment]
wind_m_s = [0.0, 10.0]
wind_from_deg = [90.0]
"""


def deterministic(table: pa.Table) -> pa.Table:
    return table.drop(["planning_time_s"])


@pytest.fixture(scope="module")
def small() -> usv.Sweep:
    return usv.Sweep.from_toml(SMALL)


@pytest.fixture(scope="module")
def local(small: usv.Sweep) -> pa.Table:
    return usv.sweep(small, threads=2)


@pytest.fixture(scope="module")
def ray_session() -> Iterator[Any]:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_local_table_has_a_row_per_run_failures_included(small: usv.Sweep, local: pa.Table) -> None:
    assert small.job_count == 5 and small.row_count == 10
    assert local.num_rows == 10
    ids = local.column("run_id").to_pylist()
    assert ids == sorted(ids) and len(set(ids)) == 10
    # the explicit pair starts on land: both its rows say so
    bad = [r for r in local.to_pylist() if r["error_stage"]]
    assert [r["case"] for r in bad] == [0, 0]
    assert {r["error_kind"] for r in bad} == {"invalid_input"}
    good = [r for r in local.to_pylist() if not r["error_stage"]]
    assert all(r["found"] and r["sailed"] and r["cross_track_rms_m"] is not None for r in good)
    # one thread gives the same table
    assert deterministic(usv.sweep(small, threads=1)).equals(deterministic(local))
    # without pyarrow's help: the same rows as dicts
    assert usv.sweep(small, table="dicts", threads=2)[3]["run_id"] == ids[3]


def test_the_cli_writes_the_same_table_and_resumes(tmp_path: Path, small: usv.Sweep, local: pa.Table) -> None:
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL)
    out, csv = tmp_path / "r.parquet", tmp_path / "r.csv"
    cli = os.environ["USV_CLI"]
    run = subprocess.run([cli, "sweep", str(spec), "-o", str(out), "--csv", str(csv), "--quiet"],
                         capture_output=True, text=True, check=True)
    assert "10 of 10 rows" in run.stdout
    written = pq.read_table(out)
    assert deterministic(written).equals(deterministic(local))
    assert usv.read_table(csv).equals(written)
    again = subprocess.run([cli, "sweep", str(spec), "-o", str(out), "--quiet"],
                           capture_output=True, text=True, check=True)
    assert "5 plans skipped" in again.stdout
    assert pq.read_table(out).equals(written)  # nothing re-run: even the wall times are kept
    # a file of another sweep is not taken over
    other = tmp_path / "other.toml"
    other.write_text(SMALL.replace("seed = 5", "seed = 6"))
    refused = subprocess.run([cli, "sweep", str(other), "-o", str(out), "--quiet"], capture_output=True, text=True)
    assert refused.returncode == 4 and "--force" in refused.stderr


def test_ray_gives_the_same_table_as_local(ray_session: Any, small: usv.Sweep, local: pa.Table) -> None:
    remote = usv.sweep(small, backend="ray", chunk_jobs=2)
    assert deterministic(remote).equals(deterministic(local))


def test_a_killed_workers_task_is_retried(ray_session: Any, tmp_path: Path, small: usv.Sweep,
                                          local: pa.Table) -> None:
    marker = tmp_path / "killed"
    rows = _sweep._ray_rows(small, 1, 3, False, str(marker))
    assert marker.exists(), "no worker was killed"
    assert int(marker.read_text()) != os.getpid()
    remote = _sweep._table(small.columns(), rows, "arrow")
    assert deterministic(remote).equals(deterministic(local))


def test_the_sweep_travels_as_bytes(small: usv.Sweep) -> None:
    import pickle

    again = pickle.loads(pickle.dumps(small))
    assert again.job_count == small.job_count
    a = [r[:24] + r[25:] for r in small.run([4, 1], 1)]
    b = [r[:24] + r[25:] for r in usv.Sweep.from_bytes(small.to_bytes()).run([4, 1], 1)]
    assert a == b and len(a) == 4


def test_bad_sweeps_raise_the_packages_errors(tmp_path: Path) -> None:
    with pytest.raises(usv.FileFormatError, match="atlantis"):
        usv.Sweep.from_toml('[[map]]\nbundled = "atlantis"\n[scenarios.random]\npairs_per_map = 1\n')
    with pytest.raises(usv.FileFormatError, match="traffic"):
        usv.Sweep.from_toml('[[map]]\nbundled = "canal"\n[scenarios.random]\npairs_per_map = 1\n[traffic]\na = 1\n')
    with pytest.raises(ValueError, match="backend"):
        usv.sweep(SMALL, backend="spark")


def test_the_summary_draws_the_failures_first(tmp_path: Path, small: usv.Sweep, local: pa.Table) -> None:
    png = tmp_path / "summary.png"
    drawn = usv.plot_sweep(local, png, sweep=small, worst=3)
    assert png.stat().st_size > 10_000
    assert drawn["worst"][:2] == [r["run_id"] for r in local.to_pylist() if r["error_stage"]]
    rates = drawn["success_rate"]
    assert rates["harbour"] == pytest.approx(
        sum(1 for r in local.to_pylist() if r["map"] == "harbour" and not r["error_stage"]) / 4
    )
    assert rates["crossing"] < 1.0


def test_the_worst_runs_are_drawn_with_their_planned_and_sailed_paths(
    tmp_path: Path, small: usv.Sweep, local: pa.Table, monkeypatch: pytest.MonkeyPatch
) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    figures: list[Any] = []
    close = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: (figures.append(fig), close(fig))[1])
    drawn = usv.plot_sweep(local, tmp_path / "summary.png", sweep=small, worst=3)
    assert len(figures) == 1
    rows = {r["run_id"]: r for r in local.to_pylist()}
    lines = [ln for ax in figures[0].axes for ln in ax.get_lines() if isinstance(ln, Line2D)]
    # every worst run that plans: its planned path and its sailed track, point for point
    with_paths = [i for i in drawn["worst"] if not rows[i]["error_stage"] == "plan"]
    assert with_paths, drawn
    for run_id in with_paths:
        planned, sailed = small.run_track(run_id)
        assert drawn["tracks"][run_id]["planned"] == len(planned) > 2
        assert any(len(ln.get_xdata()) == len(planned)
                   and np.allclose(ln.get_xydata(), planned) for ln in lines), run_id
        assert sailed is not None and len(sailed) > 2  # the sweep sails every plan
        assert any(len(ln.get_xdata()) == len(sailed)
                   and np.allclose(ln.get_xydata(), sailed) for ln in lines), run_id
        # the path planned again ends at the goal the row asked for
        assert np.hypot(planned[-1, 0] - rows[run_id]["goal_x_m"],
                        planned[-1, 1] - rows[run_id]["goal_y_m"]) < 10.0
    with pytest.raises(usv.InvalidInputError, match="no run"):
        small.run_track("atlantis/none/00000")

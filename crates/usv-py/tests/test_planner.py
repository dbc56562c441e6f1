"""usv.Planner and usv.Path: the same plans as the CLI, path properties, errors, outputs,
threads and Ctrl-C."""

from __future__ import annotations

import json
import math
import pickle
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import usv
from conftest import (
    GUNNERUS_USVP,
    NAV2_JSON,
    THESIS_MPRIM_FIXTURE,
    THESIS_SCENE_YAML,
    THESIS_USVP,
    cli_pose,
    enclosed_goal_map,
    gil_gap,
    pose_rad,
    run_cli,
)

MCAP_MAGIC = b"\x89MCAP0\r\n"
DIRECTIONS = ["forward", "reverse"]


def _same_report(ours: dict, cli: dict) -> None:
    """Two plan reports agree on everything but the wall time of the search."""
    assert set(ours) == set(cli)
    for key in cli:
        if key == "planning_time_s":
            assert ours[key] > 0
            continue
        a, b = ours[key], cli[key]
        if key == "poses":
            np.testing.assert_allclose(np.array(a), np.array(b), rtol=0, atol=1e-9)
        elif isinstance(b, float):
            assert a == pytest.approx(b, rel=1e-12, abs=1e-12), key
        elif key in ("start", "goal"):
            assert a == pytest.approx(b, rel=1e-12, abs=1e-12), key
        else:
            assert a == b, key


# ------------------------------------------------------------------ same as the CLI


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_crossing_equals_the_cli(direction, cli_crossing, crossing_planner):
    ref = cli_crossing[direction]
    cli = ref["json"]
    assert cli["found"] is True
    path = crossing_planner.plan(pose_rad(ref["start"]), pose_rad(ref["goal"]))
    assert path.cost == pytest.approx(cli["cost"], rel=1e-12)
    assert path.duration_s == pytest.approx(cli["duration_s"], rel=1e-12)
    assert path.length_m == pytest.approx(cli["length_m"], rel=1e-12)
    assert path.expansions == cli["expansions"]
    assert path.states_stored == cli["states_stored"]
    assert path.epsilon_bound == cli["epsilon_bound"] == 1.0
    assert path.start_snap_m == pytest.approx(tuple(cli["start_snap_m"]))
    assert path.goal_snap_m == pytest.approx(tuple(cli["goal_snap_m"]))
    assert path.primitives == [s["primitive"] for s in cli["steps"]]
    poses = path.poses
    assert poses.dtype == np.float64 and poses.shape == (len(cli["poses"]), 6)
    np.testing.assert_allclose(poses, np.array(cli["poses"]), rtol=0, atol=1e-9)
    _same_report(json.loads(path.to_json()), cli)


def test_crossing_matches_the_readme(crossing_path):
    # README: 483.4 m in 271.5 s (the expansions depend on the heuristic, not the path).
    assert crossing_path.length_m == pytest.approx(483.4, abs=0.05)
    assert crossing_path.duration_s == pytest.approx(271.5, abs=0.05)


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_svg_and_mcap_equal_the_cli(direction, cli_crossing, crossing_planner, tmp_path):
    ref = cli_crossing[direction]
    path = crossing_planner.plan(pose_rad(ref["start"]), pose_rad(ref["goal"]))
    mcap, svg = tmp_path / "plan.mcap", tmp_path / "plan.svg"
    path.to_mcap(mcap)
    path.to_svg(str(svg))
    data = mcap.read_bytes()
    assert data.startswith(MCAP_MAGIC) and data.endswith(MCAP_MAGIC)
    assert data == ref["mcap"]
    text = svg.read_text()
    assert text.lstrip().startswith(("<svg", "<?xml")) and text.rstrip().endswith("</svg>")
    assert text == ref["svg"]


def test_goal_tolerance_defaults_like_the_cli(crossing_planner, crossing_scenario, crossing_path):
    # Both faces default to half a lattice cell diagonal (5 m cells: 3.54 m).
    explicit = crossing_planner.plan(
        pose_rad(crossing_scenario["start"]),
        pose_rad(crossing_scenario["goal"]),
        goal_tolerance_m=5.0 / math.sqrt(2.0),
    )
    assert explicit.cost == crossing_path.cost
    np.testing.assert_array_equal(explicit.poses, crossing_path.poses)


def test_sbpl_cost_equals_the_cli(usv_cli, tmp_path, thesis_scene_map, thesis_scene_scenario):
    sc = thesis_scene_scenario
    mprim = usv.PrimitiveSet.load(THESIS_MPRIM_FIXTURE)
    planner = usv.Planner(thesis_scene_map, mprim, sbpl_cost_t45_s=2.0)
    path = planner.plan(pose_rad(sc["start"]), pose_rad(sc["goal"]))
    out = tmp_path / "sbpl.json"
    r = run_cli(
        usv_cli, "plan", "--map", THESIS_SCENE_YAML, "--primitives", THESIS_MPRIM_FIXTURE,
        "--start", cli_pose(sc["start"]), "--goal", cli_pose(sc["goal"]),
        "--sbpl-cost", "2", "--json", out,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    _same_report(json.loads(path.to_json()), json.loads(out.read_text()))
    # SBPL costs are integers (milliseconds times the multiplier).
    assert path.cost == round(path.cost) and path.cost > 1000
    default = usv.Planner(thesis_scene_map, mprim).plan(pose_rad(sc["start"]), pose_rad(sc["goal"]))
    assert default.cost != path.cost


# ------------------------------------------------------------------ path properties


def test_path_properties(crossing_path, crossing_map, crossing_scenario, gunnerus_set):
    p = crossing_path.poses
    start, goal = pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"])
    # Time starts at 0, increases, ends at the duration.
    assert p[0, 5] == 0.0 and p[-1, 5] == pytest.approx(crossing_path.duration_s)
    assert np.all(np.diff(p[:, 5]) > 0)
    # Continuous: no jumps in position or heading between samples.
    step = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    assert step.max() < 5.0
    dpsi = (np.diff(p[:, 2]) + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(dpsi).max() < 0.3
    # Sampled length matches the reported length.
    assert step.sum() == pytest.approx(crossing_path.length_m, rel=0.01)
    # Starts and ends where asked, at rest, within the snap and the goal tolerance.
    snap = 5.0 / math.sqrt(2.0) + 1e-9
    assert math.dist(p[0, :2], start[:2]) <= snap
    assert math.dist(p[-1, :2], goal[:2]) <= snap
    assert tuple(p[0, :2] - start[:2]) == pytest.approx(crossing_path.start_snap_m)
    assert tuple(p[-1, :2] - goal[:2]) == pytest.approx(crossing_path.goal_snap_m)
    assert p[0, 2] == pytest.approx(start[2]) and p[-1, 2] == pytest.approx(goal[2])
    assert p[0, 4] == 0.0 and p[-1, 4] == 0.0
    assert np.all(p[:, 4] >= 0) and p[:, 4].max() <= 4.5 + 1e-9
    # Inside the map, and the hull outline is in free water at every sample.
    assert np.all((p[:, 0] >= 0) & (p[:, 0] < 800) & (p[:, 1] >= 0) & (p[:, 1] < 700))
    outline = np.array(gunnerus_set.spec.to_dict()["footprint"]["polygon_m"], float)
    edges = np.concatenate(
        [np.linspace(a, b, 20, endpoint=False) for a, b in zip(outline, np.roll(outline, -1, 0))]
    ) * 0.98
    for x, y, psi, *_ in p:
        c, s = math.cos(psi), math.sin(psi)
        for bx, by in edges:
            assert crossing_map.is_free(x + c * bx - s * by, y + s * bx + c * by), (x, y, psi)
    # The primitives' durations add up.
    durations = [gunnerus_set[i].duration_s for i in crossing_path.primitives]
    assert sum(durations) == pytest.approx(crossing_path.duration_s, rel=1e-9)


def test_epsilon_bounds_the_cost(crossing_planner, crossing_scenario, crossing_path):
    s, g = pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"])
    for eps in (1.5, 3.0):
        p = crossing_planner.plan(s, g, epsilon=eps)
        assert p.epsilon_bound <= eps + 1e-12
        assert crossing_path.cost - 1e-9 <= p.cost <= eps * crossing_path.cost + 1e-9
    anytime = crossing_planner.plan(s, g, epsilon=3.0, anytime=True, time_limit=5.0)
    assert 1.0 <= anytime.epsilon_bound <= 3.0
    assert crossing_path.cost - 1e-9 <= anytime.cost <= anytime.epsilon_bound * crossing_path.cost + 1e-9


def test_planner_properties(crossing_map, gunnerus_set, crossing_planner):
    assert crossing_planner.map == crossing_map
    assert crossing_planner.primitives == gunnerus_set
    inflated = usv.Planner(crossing_map, gunnerus_set, safety_margin_m=5.0)
    assert inflated.map == crossing_map.inflate_clearance(5.0)
    # The clearance inflation blocks at least what the centre-distance one does.
    assert (inflated.map.to_array() >= crossing_map.inflate(5.0).to_array()).all()
    assert inflated.map != crossing_map


def test_path_pickle_round_trip(crossing_path):
    back = pickle.loads(pickle.dumps(crossing_path))
    assert back == crossing_path
    np.testing.assert_array_equal(back.poses, crossing_path.poses)
    assert back.primitives == crossing_path.primitives
    assert back.to_json() == crossing_path.to_json()
    assert back.cost == crossing_path.cost and back.planning_time_s == crossing_path.planning_time_s


def test_to_json_file_and_refusal(crossing_path, tmp_path):
    out = tmp_path / "plan.json"
    text = crossing_path.to_json(out)
    assert json.loads(out.read_text()) == json.loads(text)
    report = json.loads(text)
    assert report["found"] is True and report["error"] is None
    for key in ("cost", "duration_s", "length_m", "expansions", "planning_time_s", "poses", "steps"):
        assert key in report
    out.write_text("keep")
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)) as e:
        crossing_path.to_json(out)
    assert "plan.json" in str(e.value) and out.read_text() == "keep"
    for write, name in ((crossing_path.to_mcap, "p.mcap"), (crossing_path.to_svg, "p.svg")):
        target = tmp_path / name
        target.write_text("keep")
        with pytest.raises((usv.FileFormatError, usv.InvalidInputError)):
            write(target)
        assert target.read_text() == "keep"
        write(target, overwrite=True)
        assert target.read_bytes() != b"keep"
    crossing_path.to_json(out, overwrite=True)
    assert json.loads(out.read_text()) == report


# ------------------------------------------------------------------ errors


def test_budget_exhausted_carries_expansions_like_the_cli(
    usv_cli, tmp_path, thesis_scene_map, thesis_set, thesis_scene_scenario
):
    sc = thesis_scene_scenario
    planner = usv.Planner(thesis_scene_map, thesis_set)
    with pytest.raises(usv.BudgetExhaustedError) as e:
        planner.plan(pose_rad(sc["start"]), pose_rad(sc["goal"]), max_expansions=50)
    assert isinstance(e.value.expansions, int) and 50 <= e.value.expansions < 5000
    out = tmp_path / "budget.json"
    r = run_cli(
        usv_cli, "plan", "--map", THESIS_SCENE_YAML, "--primitives", THESIS_USVP,
        "--start", cli_pose(sc["start"]), "--goal", cli_pose(sc["goal"]),
        "--max-expansions", "50", "--json", out,
    )  # fmt: skip
    assert r.returncode == 3, r.stderr
    report = json.loads(out.read_text())
    assert report["found"] is False
    assert e.value.expansions == report["expansions"]
    # A time budget too.
    with pytest.raises(usv.BudgetExhaustedError):
        planner.plan(pose_rad(sc["start"]), pose_rad(sc["goal"]), time_limit=0.0)


def test_enclosed_goal_is_no_path_like_the_cli(usv_cli, tmp_path, thesis_set):
    m = enclosed_goal_map(usv)
    planner = usv.Planner(m, thesis_set)
    start, goal = (10.0, 10.0, 0.0), (45.0, 45.0, math.pi)
    assert m.is_free(45.0, 45.0) and not m.is_free(45.0 + 7.0, 45.0)
    with pytest.raises(usv.NoPathError) as e:
        planner.plan(start, goal)
    assert e.value.expansions > 0
    yaml = tmp_path / "enclosed.yaml"
    m.save_yaml(yaml)
    out = tmp_path / "no_path.json"
    r = run_cli(
        usv_cli, "plan", "--map", yaml, "--primitives", THESIS_USVP,
        "--start", "10,10,0", "--goal", "45,45,180", "--json", out,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert json.loads(out.read_text())["expansions"] == e.value.expansions
    # The same map with the wall opened has a path.
    cells = m.to_array()
    cells[60 - 48 : 60 - 42, 51:53] = 0  # a 6 m gate in the east wall, y from 42 to 48
    opened = usv.Planner(usv.Map.from_array(cells, 1.0), thesis_set).plan(start, goal)
    assert math.dist(opened.poses[-1, :2], goal[:2]) <= 1.0 / math.sqrt(2) + 1e-9


@pytest.mark.parametrize(
    "start, goal, what",
    [
        ((400.0, 2.0, 0.0), None, "start on land"),
        ((-50.0, 100.0, 0.0), None, "start off the map"),
        (None, (400.0, 698.0, 0.0), "goal on land"),
        (None, (900.0, 300.0, 0.0), "goal off the map"),
    ],
)
def test_bad_start_or_goal_is_invalid_input(start, goal, what, crossing_planner, crossing_scenario):
    s = start or pose_rad(crossing_scenario["start"])
    g = goal or pose_rad(crossing_scenario["goal"])
    with pytest.raises(usv.InvalidInputError):
        crossing_planner.plan(s, g)


def test_bad_settings_are_invalid_input(crossing_planner, crossing_scenario, crossing_map, gunnerus_set):
    s, g = pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"])
    with pytest.raises(usv.InvalidInputError) as e:
        crossing_planner.plan(s, g, epsilon=0.5)
    assert "epsilon" in str(e.value)
    with pytest.raises(usv.InvalidInputError) as e:
        crossing_planner.plan(s, g, goal_tolerance_m=-1.0)
    assert "goal_tolerance_m" in str(e.value)
    with pytest.raises((usv.InvalidInputError, TypeError, ValueError)):
        crossing_planner.plan((1.0, 2.0), g)
    with pytest.raises((usv.InvalidInputError, TypeError, ValueError)):
        crossing_planner.plan((300.0, 140.0, float("nan")), g)
    with pytest.raises(usv.InvalidInputError) as e:
        usv.Planner(crossing_map, gunnerus_set, safety_margin_m=-1.0)
    assert "safety_margin_m" in str(e.value)


@pytest.mark.parametrize(
    "argument, value",
    [("time_limit", float("nan")), ("time_limit", 1e30), ("time_limit", -1.0),
     ("epsilon", float("inf")), ("goal_tolerance_m", float("nan")),
     ("goal_heading_tolerance_rad", -0.1)],
)
def test_every_bad_number_is_refused_naming_the_argument(crossing_planner, crossing_scenario, argument, value):
    s, g = pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"])
    with pytest.raises(usv.InvalidInputError, match=argument):
        crossing_planner.plan(s, g, **{argument: value})
    with pytest.raises(usv.InvalidInputError, match=argument):
        crossing_planner.plan_many([(s, g)], **{argument: value})


@pytest.mark.parametrize("margin", [float("nan"), float("inf"), -3.0])
def test_a_bad_safety_margin_is_refused(crossing_map, gunnerus_set, margin):
    with pytest.raises(usv.InvalidInputError, match="safety_margin_m"):
        usv.Planner(crossing_map, gunnerus_set, safety_margin_m=margin)


def test_resolution_mismatch_is_invalid_input(gunnerus_set, thesis_set):
    half_metre = usv.Map.from_array(np.zeros((100, 100), dtype=bool), 0.5)
    with pytest.raises(usv.InvalidInputError) as e:
        usv.Planner(half_metre, gunnerus_set)
    assert "0.5" in str(e.value)
    with pytest.raises(usv.InvalidInputError):
        usv.Planner(half_metre, thesis_set)
    # The Nav2 set has 5 cm cells: fine on a 5 cm map.
    nav2 = usv.PrimitiveSet.load(NAV2_JSON)
    usv.Planner(usv.Map.from_array(np.zeros((40, 40), dtype=bool), 0.05), nav2)


def test_numpy_poses_are_accepted(crossing_planner, crossing_scenario, crossing_path):
    s = np.array(pose_rad(crossing_scenario["start"]))
    g = np.array(pose_rad(crossing_scenario["goal"]))
    p = crossing_planner.plan(s, g)
    np.testing.assert_array_equal(p.poses, crossing_path.poses)


# ------------------------------------------------------------------ plan_many


def test_plan_many_equals_sequential_plans(crossing_planner, cli_crossing):
    queries = [
        (pose_rad(cli_crossing[d]["start"]), pose_rad(cli_crossing[d]["goal"])) for d in DIRECTIONS
    ]
    queries.insert(1, ((400.0, 2.0, 0.0), queries[0][1]))  # start on land
    results = crossing_planner.plan_many(queries)
    assert len(results) == 3
    assert isinstance(results[1], usv.InvalidInputError)
    for i, direction in ((0, "forward"), (2, "reverse")):
        r = results[i]
        assert isinstance(r, usv.Path), r
        single = crossing_planner.plan(*queries[i])
        assert r.cost == single.cost and r.primitives == single.primitives
        np.testing.assert_array_equal(r.poses, single.poses)
        assert r.cost == pytest.approx(cli_crossing[direction]["json"]["cost"], rel=1e-12)
    assert crossing_planner.plan_many([]) == []


def test_plan_many_budget_failures_are_instances(crossing_planner, crossing_scenario):
    q = (pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"]))
    results = crossing_planner.plan_many([q, q], max_expansions=20)
    assert all(isinstance(r, usv.BudgetExhaustedError) for r in results), results
    assert all(r.expansions >= 20 for r in results)
    with pytest.raises((usv.InvalidInputError, TypeError, ValueError)):
        crossing_planner.plan_many([((1.0, 2.0), q[1])])


# ------------------------------------------------------------------ threads


def _fresh_goals(n: int, start_at: int = 0):
    """Goals off the north pier that no other plan used (no cached heuristics)."""
    return [(480.0 + 10.0 * (start_at + i), 560.0, math.pi / 2) for i in range(n)]


def test_planning_releases_the_gil(crossing_map, gunnerus_set, crossing_scenario):
    start = pose_rad(crossing_scenario["start"])

    def job():
        planner = usv.Planner(crossing_map, gunnerus_set)
        for g in _fresh_goals(3):
            planner.plan(start, g)

    total, gap = gil_gap(job)
    assert total > 0.05
    assert gap < 0.5 * total, f"this thread was blocked {gap:.3f} s of a {total:.3f} s plan"


def _wall(fns) -> float:
    """Wall time of running `fns` in one thread each."""
    threads = [threading.Thread(target=f) for f in fns]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


@pytest.fixture(scope="module")
def open_water_planner(gunnerus_set):
    """3 km × 3 km of water split by a wall with one gap at its far end: a plan from one
    side to the other floods the near side before it finds the gap (many seconds)."""
    cells = np.zeros((3000, 3000), dtype=bool)
    cells[150:, 1500:1510] = True  # rows from the top: the gap is the northernmost 150 m
    return usv.Planner(usv.Map.from_array(cells, 1.0), gunnerus_set)


@pytest.mark.parametrize("second", ["own planner", "same planner"])
def test_a_second_thread_plans_while_a_long_plan_runs(
    second, open_water_planner, crossing_planner, crossing_scenario
):
    # Thread A runs a plan that only ends with its 1.5 s time limit; thread B starts a short
    # plan 0.2 s later. B must finish while A is still running: a plan that kept the GIL,
    # or a planner that let one query at a time in, makes B wait for A.
    times: dict[str, float] = {}
    errors: list[BaseException] = []

    def long_plan():
        try:
            open_water_planner.plan((100.0, 100.0, 0.0), (2900.0, 100.0, 0.0), time_limit=1.5)
        except usv.BudgetExhaustedError:
            pass
        except BaseException as e:  # noqa: BLE001
            errors.append(e)
        times["long"] = time.perf_counter()

    def short_plan():
        time.sleep(0.2)
        try:
            if second == "own planner":
                crossing_planner.plan(pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"]))
            else:
                open_water_planner.plan((100.0, 100.0, 0.0), (160.0, 100.0, 0.0))
        except BaseException as e:  # noqa: BLE001
            errors.append(e)
        times["short"] = time.perf_counter()

    t0 = time.perf_counter()
    _wall([long_plan, short_plan])
    assert not errors, errors
    assert times["long"] - t0 >= 1.4, "the long plan ended early"
    assert times["short"] < times["long"] - 0.3, (
        f"the short plan ended {times['short'] - t0:.2f} s in, the long one {times['long'] - t0:.2f} s in"
    )


def test_two_threads_share_one_planner(crossing_map, gunnerus_set, cli_crossing):
    # One planner, two threads, the two directions at once: both results are right.
    queries = {d: (pose_rad(cli_crossing[d]["start"]), pose_rad(cli_crossing[d]["goal"])) for d in DIRECTIONS}
    shared = usv.Planner(crossing_map, gunnerus_set)
    results: dict[str, usv.Path] = {}

    def job(d):
        return lambda: results.__setitem__(d, shared.plan(*queries[d]))

    _wall([job(d) for d in DIRECTIONS])
    for d in DIRECTIONS:
        assert results[d].cost == pytest.approx(cli_crossing[d]["json"]["cost"], rel=1e-12)
        np.testing.assert_allclose(results[d].poses, cli_crossing[d]["json"]["poses"], atol=1e-9)


# ------------------------------------------------------------------ Ctrl-C

CTRL_C_CHILD = r"""
import json, math, os, signal, sys, threading, time, _thread
import numpy as np
import usv

mode = sys.argv[1]
prims = usv.PrimitiveSet.load(sys.argv[2])
# 6 km of open water: the diagonal plan takes seconds, even on an idle machine with the
# aimed heuristic (3 km took under the 0.3 s before the signal)
planner = usv.Planner(usv.Map.from_array(np.zeros((6000, 6000), dtype=bool), 1.0), prims)
out = {}

def interrupter():
    time.sleep(0.3)
    out["sent"] = time.monotonic()
    if mode == "pthread_kill":
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
    else:
        _thread.interrupt_main()

if mode != "process":
    threading.Thread(target=interrupter, daemon=True).start()
print("READY", flush=True)
out["started"] = time.monotonic()
try:
    planner.plan((100.0, 100.0, 0.0), (5900.0, 5900.0, math.pi / 2), time_limit=30.0)
    out["result"] = "finished"
except KeyboardInterrupt:
    out["result"] = "KeyboardInterrupt"
except BaseException as e:
    out["result"] = f"{type(e).__name__}: {e}"
out["caught"] = time.monotonic()
# The planner still works afterwards.
p = planner.plan((100.0, 100.0, 0.0), (160.0, 100.0, 0.0))
out["after_length_m"] = p.length_m
print(json.dumps(out), flush=True)
"""


@pytest.mark.parametrize("mode", ["process", "pthread_kill", "interrupt_main"])
def test_ctrl_c_interrupts_a_long_plan(mode, tmp_path):
    script = tmp_path / "ctrl_c.py"
    script.write_text(CTRL_C_CHILD)
    proc = subprocess.Popen(
        [sys.executable, str(script), mode, str(GUNNERUS_USVP)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.strip() == "READY", line + proc.stderr.read()
        sent = None
        if mode == "process":
            time.sleep(0.3)
            sent = time.monotonic()
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    report = json.loads(out.strip().splitlines()[-1])
    assert report["result"] == "KeyboardInterrupt", report
    sent = sent if sent is not None else report["sent"]
    latency = report["caught"] - sent
    assert report["caught"] - report["started"] > 0.25, "the plan ended before the signal"
    assert latency < 0.5, f"KeyboardInterrupt {latency:.3f} s after the signal"
    assert report["after_length_m"] > 50.0


@pytest.mark.parametrize("t45", [-1.0, float("nan"), float("inf")])
def test_a_bad_sbpl_turn_time_is_refused(crossing_map, gunnerus_set, t45):
    with pytest.raises(usv.InvalidInputError, match="45°"):
        usv.Planner(crossing_map, gunnerus_set, sbpl_cost_t45_s=t45)


def test_ctrl_c_interrupts_planner_construction():
    # The interrupt comes 20 ms into preparing a planner on a 3000 × 3000 map (its distance
    # field alone takes far longer): the constructor raises KeyboardInterrupt rather than
    # finish. `finished` tells an interrupt inside the call from one after it returned.
    import _thread

    prims = usv.PrimitiveSet.load(str(GUNNERUS_USVP))
    grid = usv.Map.from_array(np.zeros((3000, 3000), dtype=bool), 1.0)
    finished = False
    timer = threading.Timer(0.02, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            usv.Planner(grid, prims)
            finished = True
            time.sleep(5.0)  # a late interrupt lands here, not in another test
    finally:
        timer.cancel()
    assert not finished, "Planner(...) returned before the interrupt"
    # Nothing is left broken: a planner is made afterwards.
    assert usv.Planner(usv.Map.from_array(np.zeros((50, 50), dtype=bool), 1.0), prims)


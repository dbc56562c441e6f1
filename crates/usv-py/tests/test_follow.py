"""Closed-loop runs: Planner.follow, usv.sail and usv.FollowRun (metrics, arrays, errors,
pickling, threads).

The controllers' seaworthiness bounds (cross-track, heading, arrival time in wind and
current) are asserted in the Rust suite; here the bounds are generous and the tests check
that the Python face carries the engine's run faithfully.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import usv
from conftest import gil_gap

CONTROLLERS = ["alos", "ilos", "alos-current", "trolley-pid", "trolley-pid-thesis"]
VERDICTS = {"collided", "left_margin", "not_arrived", "sound"}
# A run this short stops after 0.1 × the planned duration + 60 s (~77 s on the crossing).
SHORT = {"time_limit_factor": 0.1}


@pytest.fixture(scope="module")
def calm_run(crossing_planner, crossing_path):
    """The crossing sailed in calm water with the defaults (ALOS, Gunnerus)."""
    return crossing_planner.follow(crossing_path)


@pytest.fixture(scope="module")
def footprint(crossing_planner):
    return crossing_planner.primitives.spec.to_dict()["footprint"]


# ------------------------------------------------------------------ the calm crossing


def test_the_calm_crossing_arrives(calm_run, crossing_path):
    run = calm_run
    assert isinstance(run, usv.FollowRun)
    assert run.arrived is True
    assert run.arrival_time_s == pytest.approx(run.simulated_s)
    assert run.planned_arrival_s == pytest.approx(crossing_path.duration_s)
    assert run.arrival_error == pytest.approx(
        (run.arrival_time_s - run.planned_arrival_s) / run.planned_arrival_s
    )
    # what the default follower does on the calm crossing (5.3 m, −2.6 %), with room; the
    # suite's requirements (inside the 3 m margin) are met on most calm cases, see the README
    assert run.cross_track_max_m < 8.0
    assert abs(run.arrival_error) <= 0.10
    assert 0.0 <= run.cross_track_rms_m <= run.cross_track_max_m
    assert 0.0 <= run.heading_error_rms_rad <= run.heading_error_max_rad < math.pi
    assert run.left_margin == (run.cross_track_max_m > run.margin_m)
    assert 0.0 <= run.saturation_fraction <= 1.0
    assert run.sailed_length_m > 0.9 * crossing_path.length_m
    assert run.replans == 0 and run.replan_events == []
    assert run.wall_time_s > 0.0
    assert run.verdict in VERDICTS
    assert isinstance(run.collisions, int) and isinstance(run.replans, int)


def test_the_calm_crossing_touches_nothing(calm_run):
    # in calm water the follower keeps 14 m from every obstacle on the crossing (the
    # seaworthiness suite has harder cases, with contacts: see the CHANGELOG)
    assert calm_run.min_clearance_m > 5.0
    assert calm_run.collisions == 0
    assert not calm_run.collision.any()
    assert calm_run.verdict != "collided"


def test_metrics_match_the_attributes(calm_run):
    m = calm_run.metrics
    assert set(m) == {
        "arrived", "arrival_time_s", "planned_arrival_s", "arrival_error",
        "cross_track_rms_m", "cross_track_max_m", "heading_error_rms_rad",
        "heading_error_max_rad", "min_clearance_m", "collisions", "margin_m",
        "left_margin", "saturation_fraction", "sailed_length_m", "replans",
        "simulated_s", "wall_time_s",
    }  # fmt: skip
    for key, value in m.items():
        assert getattr(calm_run, key) == value, key
    # The verdict follows from the metrics, worst first.
    expected = (
        "collided" if m["collisions"] > 0
        else "left_margin" if m["left_margin"]
        else "not_arrived" if not m["arrived"]
        else "sound"
    )  # fmt: skip
    assert calm_run.verdict == expected
    assert "FollowRun(" in repr(calm_run) and calm_run.verdict in repr(calm_run)


def test_arrays_are_consistent(calm_run, crossing_path):
    run = calm_run
    n = len(run)
    assert n > 100
    t = run.t
    assert t.dtype == np.float64 and t.shape == (n,)
    assert t[0] == 0.0
    steps = np.diff(t)
    # Every 0.1 s, the last sample at the instant of arrival (at most 0.1 s after the one before).
    np.testing.assert_allclose(steps[:-1], 0.1, atol=1e-9)
    assert 0.0 < steps[-1] <= 0.1 + 1e-9
    assert t[-1] == pytest.approx(run.simulated_s)

    for name, k in [("trajectory", 6), ("errors", 5), ("setpoints", 4)]:
        a = getattr(run, name)
        assert a.dtype == np.float64 and a.shape == (n, k), name
        np.testing.assert_array_equal(a[:, 0], t)
        assert np.isfinite(a).all(), name

    thrusters = run.thrusters
    assert thrusters and all(isinstance(s, str) for s in thrusters)
    assert len(thrusters) == usv.Vessel.preset("gunnerus").thruster_count
    commands = run.commands
    assert commands.dtype == np.float64 and commands.shape == (n, len(thrusters), 4)
    assert np.isfinite(commands).all()

    clearance = run.clearance
    assert clearance.dtype == np.float64 and clearance.shape == (n,)
    assert (clearance >= 0.0).all() and (clearance <= 50.0).all()
    # Between samples the clearance is also checked every step near obstacles.
    assert run.min_clearance_m <= clearance.min() + 1e-12
    for name in ("collision", "saturated"):
        a = getattr(run, name)
        assert a.dtype == np.bool_ and a.shape == (n,), name
    assert run.collision.any() == (run.collisions > 0)

    modes = run.modes
    assert len(modes) == n and set(modes) <= {"sailing", "pivoting", "holding"}
    assert modes[0] == "sailing" and modes[-1] == "holding"

    # The vessel starts on the plan's first pose; the plan is the path.
    traj = run.trajectory
    np.testing.assert_allclose(traj[0, 1:4], crossing_path.poses[0, :3], atol=1e-9)
    assert len(run.plans) == 1 and run.plan_starts_s == [0.0]
    np.testing.assert_array_equal(run.plans[0], crossing_path.poses)
    # Speed over ground is what the positions say (within the integration's detail).
    dist = np.hypot(np.diff(traj[:-1, 1]), np.diff(traj[:-1, 2]))
    assert dist.sum() == pytest.approx(run.sailed_length_m, rel=0.02)

    hull = run.hull
    assert hull.dtype == np.float64 and hull.ndim == 2 and hull.shape[1] == 2


def test_a_run_pickles(calm_run):
    back = pickle.loads(pickle.dumps(calm_run))
    assert back == calm_run
    assert back.metrics == calm_run.metrics
    assert back.verdict == calm_run.verdict
    for name in ("t", "trajectory", "errors", "setpoints", "commands", "clearance",
                 "collision", "saturated", "hull"):  # fmt: skip
        np.testing.assert_array_equal(getattr(back, name), getattr(calm_run, name), name)
    assert back.modes == calm_run.modes and back.thrusters == calm_run.thrusters
    for a, b in zip(back.plans, calm_run.plans):
        np.testing.assert_array_equal(a, b)


# ------------------------------------------------------------------ settings


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_controller_runs(controller, crossing_planner, crossing_path):
    run = crossing_planner.follow(crossing_path, controller=controller, **SHORT)
    assert len(run) > 100 and run.verdict in VERDICTS
    assert np.isfinite(run.trajectory).all()


def test_controllers_differ(crossing_planner, crossing_path):
    runs = {c: crossing_planner.follow(crossing_path, controller=c, **SHORT) for c in ("alos", "trolley-pid")}
    assert not np.array_equal(runs["alos"].trajectory, runs["trolley-pid"].trajectory)


def test_wind_and_current_change_the_run(crossing_planner, crossing_path):
    calm = crossing_planner.follow(crossing_path, **SHORT)
    windy = crossing_planner.follow(crossing_path, wind=(10.0, 270.0), **SHORT)
    flowing = crossing_planner.follow(crossing_path, current=[0.5, 90.0], **SHORT)
    assert not np.array_equal(calm.trajectory, windy.trajectory)
    assert not np.array_equal(calm.trajectory, flowing.trajectory)
    assert not np.array_equal(windy.trajectory, flowing.trajectory)
    # Calm is calm whichever way: zero speed, any direction.
    still = crossing_planner.follow(crossing_path, wind=(0.0, 123.0), current=(0.0, 45.0), **SHORT)
    np.testing.assert_array_equal(still.trajectory, calm.trajectory)


def test_a_vessel_object_or_a_preset_name(crossing_planner, crossing_path):
    by_name = crossing_planner.follow(crossing_path, vessel="gunnerus", **SHORT)
    by_object = crossing_planner.follow(crossing_path, vessel=usv.Vessel.preset("gunnerus"), **SHORT)
    np.testing.assert_array_equal(by_name.trajectory, by_object.trajectory)


def test_the_recording_interval(crossing_planner, crossing_path):
    run = crossing_planner.follow(crossing_path, record_interval_s=0.5, **SHORT)
    np.testing.assert_allclose(np.diff(run.t)[:-1], 0.5, atol=1e-9)


@pytest.mark.parametrize("argument", ["wind", "current"])
@pytest.mark.parametrize(
    "value", [(float("nan"), 0.0), (-1.0, 0.0), (float("inf"), 0.0), (1.0, float("nan")), (1.0, float("inf"))]
)
def test_bad_wind_or_current_is_refused(argument, value, crossing_planner, crossing_path):
    with pytest.raises(usv.InvalidInputError, match=f"^{argument}: "):
        crossing_planner.follow(crossing_path, **{argument: value})
    with pytest.raises(usv.InvalidInputError, match=f"^{argument}: "):
        usv.sail(crossing_planner.map, crossing_path, **{argument: value})


@pytest.mark.parametrize("value", [(1.0,), (1.0, 2.0, 3.0)])
def test_wind_needs_speed_and_direction(value, crossing_planner, crossing_path):
    with pytest.raises(usv.InvalidInputError, match="^wind: expected"):
        crossing_planner.follow(crossing_path, wind=value)


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        ({"controller": "pure-pursuit"}, "controller"),
        ({"vessel": "titanic"}, "vessel"),
        ({"dt_s": 0.0}, "dt_s"),
        ({"dt_s": float("nan")}, "dt_s"),
        ({"dt_s": 1e-9}, "dt_s"),
        ({"record_interval_s": 0.0}, "record_interval_s"),
        ({"time_limit_factor": 1e6}, "time_limit_factor"),
        ({"arrival_radius_m": -1.0}, "arrival_radius_m"),
        ({"time_limit_factor": float("inf")}, "time_limit_factor"),
        ({"clearance_range_m": -2.0}, "clearance_range_m"),
        ({"replan_cross_track_m": -1.0}, "replan_cross_track_m"),
        ({"replan_cross_track_m": float("nan")}, "replan_cross_track_m"),
        ({"replan_time_limit": -1.0}, "replan_time_limit"),
    ],
)
def test_bad_settings_name_their_argument(kwargs, argument, crossing_planner, crossing_path):
    with pytest.raises(usv.InvalidInputError, match=f"^{argument}"):
        crossing_planner.follow(crossing_path, **kwargs)


def test_a_bad_map_change_time_is_refused(crossing_planner, crossing_map, crossing_path):
    with pytest.raises(usv.InvalidInputError, match=r"^map_changes\[0\] t_s"):
        crossing_planner.follow(crossing_path, map_changes=[(-1.0, crossing_map)])


# ------------------------------------------------------------------ replanning


def test_a_map_change_replans(crossing_planner, crossing_map, crossing_path):
    run = crossing_planner.follow(crossing_path, map_changes=[(5.0, crossing_map)], **SHORT)
    assert run.replans == 1
    (event,) = run.replan_events
    assert set(event) == {"t_s", "reason", "start", "found", "planned_duration_s", "error"}
    assert event["reason"] == "map_changed" and event["found"] is True
    assert event["t_s"] == pytest.approx(5.0, abs=0.011)
    assert len(event["start"]) == 4 and event["error"] is None
    assert event["planned_duration_s"] > 0.0
    plans = run.plans
    assert len(plans) == 2 and all(p.ndim == 2 and p.shape[1] == 6 for p in plans)
    starts = run.plan_starts_s
    assert starts[0] == 0.0 and starts[1] > event["t_s"]
    # The replan starts ahead of the vessel, on the lattice.
    assert np.hypot(*(plans[1][0, :2] - np.array(event["start"][:2]))) < 5.0
    back = pickle.loads(pickle.dumps(run))
    assert back.replan_events == run.replan_events and back == run


# ------------------------------------------------------------------ usv.sail


def test_sail_a_path_without_the_planner(calm_run, crossing_planner, crossing_map, crossing_path, footprint):
    # The planner's map with no safety margin is the map as given.
    assert crossing_planner.map == crossing_map
    run = usv.sail(crossing_map, crossing_path)
    np.testing.assert_array_equal(run.trajectory, calm_run.trajectory)
    np.testing.assert_array_equal(run.hull, np.array(footprint["polygon_m"], dtype=float))
    assert run.margin_m == calm_run.margin_m
    # Poses as an array need the hull (and the margin: the engine's 2 m by default).
    poses = usv.sail(crossing_map, crossing_path.poses, hull=footprint["polygon_m"],
                     margin_m=footprint["margin_m"])  # fmt: skip
    np.testing.assert_array_equal(poses.trajectory, calm_run.trajectory)
    assert poses.margin_m == calm_run.margin_m


def test_sail_refuses_what_it_cannot_sail(crossing_map, crossing_path, footprint):
    with pytest.raises(usv.InvalidInputError, match="^hull"):
        usv.sail(crossing_map, crossing_path.poses)
    with pytest.raises(usv.InvalidInputError, match=r"^path\[0\]"):
        usv.sail(crossing_map, crossing_path.poses[:, :5], hull=footprint["polygon_m"])
    with pytest.raises(usv.InvalidInputError, match="^path: expected at least 2"):
        usv.sail(crossing_map, crossing_path.poses[:1], hull=footprint["polygon_m"])
    with pytest.raises(usv.InvalidInputError, match=r"^hull\[1\]"):
        usv.sail(crossing_map, crossing_path, hull=[(1.0, 0.0), (0.0,), (0.0, 1.0)])
    with pytest.raises(usv.InvalidInputError, match="^margin_m"):
        usv.sail(crossing_map, crossing_path, margin_m=-1.0)
    off_map = crossing_path.poses.copy()
    off_map[:, 0] += 1e5
    with pytest.raises(usv.InvalidInputError):
        usv.sail(crossing_map, off_map, hull=footprint["polygon_m"])


# ------------------------------------------------------------------ threads


def test_following_releases_the_gil(crossing_planner, crossing_path, crossing_map):
    def job():
        crossing_planner.follow(crossing_path)
        usv.sail(crossing_map, crossing_path)

    total, gap = gil_gap(job)
    assert total > 0.05
    assert gap < 0.5 * total, f"this thread was blocked {gap:.3f} s of a {total:.3f} s run"


def test_a_run_writes_its_outputs_and_foxglove_reads_the_log(calm_run, crossing_map, tmp_path):
    from mcap.reader import make_reader

    files = {kind: tmp_path / f"run.{kind}" for kind in ("json", "csv", "svg", "mcap")}
    calm_run.write(crossing_map, **files)
    with open(files["mcap"], "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert topics["/vessel/pose"] == "foxglove.PoseInFrame"
    assert topics["/tf"] == "foxglove.FrameTransform"
    assert topics["/plan/path"] == "foxglove.PosesInFrame"
    assert topics["/map"] == "foxglove.Grid"
    assert topics["/vessel/hull"] == "foxglove.SceneUpdate"
    assert topics["/follower/signals"] == "usv.FollowerSignals"
    counts = {summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()}
    for topic in ("/vessel/pose", "/tf", "/vessel/hull", "/follower/signals"):
        assert counts[topic] == len(calm_run), topic
    assert counts["/plan/path"] == len(calm_run.plans)
    # the CSV has a header and a row per sample; nothing is overwritten unasked
    assert len(files["csv"].read_text().splitlines()) == len(calm_run) + 1
    with pytest.raises(usv.InvalidInputError, match="exists"):
        calm_run.write(crossing_map, json=files["json"])
    calm_run.write(crossing_map, json=files["json"], overwrite=True)

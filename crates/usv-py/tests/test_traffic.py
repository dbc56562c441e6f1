"""Planning among traffic from Python: the same plan as `usv plan --traffic`, the passing
distance kept, the traffic given as a file, JSON, dicts or an array, typed errors naming the
target and field, and the Foxglove log with the targets. Small scenes (300 m of open water,
one target passing at about 100 m) keep each plan well under a second."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import usv
from conftest import GUNNERUS_USVP, REPO, require_cli, run_cli

PASSING = {
    "id": "P",
    "x_m": 260.0,
    "y_m": 290.0,
    "course_deg": 180.0,
    "speed_m_s": 2.0,
    "length_m": 31.25,
    "beam_m": 9.6,
}
START = (150.0, 30.0, math.pi / 2)
GOAL = (150.0, 270.0, math.pi / 2)


def cli_plan(pgm, traffic, folder):
    """`usv plan` from START to GOAL among `traffic` (a traffic file's object): its JSON."""
    traffic_file = folder / "traffic.json"
    traffic_file.write_text(json.dumps(traffic))
    out = folder / "cli.json"
    r = run_cli(
        require_cli(), "plan", "--map", pgm, "--resolution", "1", "--primitives", GUNNERUS_USVP,
        "--start", "150,30,90", "--goal", "150,270,90", "--traffic", traffic_file,
        "--json", out,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def sea(tmp_path_factory):
    """A 300 x 300 m open-water map at 1 m cells, as an image file and a planner."""
    folder = tmp_path_factory.mktemp("sea")
    pgm = folder / "sea.pgm"
    pgm.write_bytes(b"P5\n300 300\n255\n" + bytes([254]) * (300 * 300))
    planner = usv.Planner(usv.Map.from_image(pgm, 1.0), usv.PrimitiveSet.load(GUNNERUS_USVP))
    return folder, pgm, planner


def test_a_plan_among_traffic_keeps_the_passing_distance_and_matches_the_cli(sea, tmp_path):
    folder, pgm, planner = sea
    path = planner.plan(START, GOAL, traffic=[PASSING])
    summary = path.traffic
    assert summary is not None
    assert [t.id for t in summary.targets] == ["P"]
    assert summary.min_separation_m is not None
    assert summary.min_separation_m >= summary.min_passing_distance_m
    assert summary.targets[0].min_separation_m == summary.min_separation_m
    assert summary.waited_s >= 0.0
    assert np.all(np.diff(path.poses[:, 5]) >= 0.0)
    # the static plan has no summary
    assert planner.plan(START, GOAL).traffic is None

    # the same plan as the CLI for the same input
    cli = cli_plan(pgm, {"targets": [PASSING]}, tmp_path)
    assert np.array_equal(np.array(cli["poses"]), path.poses)
    ours = json.loads(path.to_json())
    assert ours["traffic"]["targets"] == cli["traffic"]["targets"]
    assert ours["cost"] == cli["cost"]


def test_traffic_from_a_file_json_dicts_and_an_array_plan_the_same(sea, tmp_path):
    _, _, planner = sea
    text = json.dumps({"targets": [PASSING]})
    f = tmp_path / "t.json"
    f.write_text(text)
    row = [PASSING[k] for k in ("x_m", "y_m", "course_deg", "speed_m_s", "length_m", "beam_m")]
    forms = [
        usv.Traffic.load(f),
        usv.Traffic.from_json(text),
        usv.Traffic([PASSING]),
        {"targets": [PASSING]},
        np.array([row]),
    ]
    paths = [planner.plan(START, GOAL, traffic=t) for t in forms]
    for p in paths[1:]:
        assert np.array_equal(p.poses, paths[0].poses)
    arr = usv.Traffic.from_array(np.array([row, row]) + [[0, 0, 0, 0, 0, 0], [0, 100, 0, 0, 0, 0]])
    assert arr.ids == ["T1", "T2"] and len(arr) == 2
    # compass 180 deg: south, the map's -y
    (x, y, course, speed), _ = arr.states_at(10.0)
    assert (x, y, speed) == (260.0, 270.0, 2.0)
    assert math.isclose(course, -math.pi / 2)


@pytest.mark.parametrize(
    "key,value,kind",
    [
        ("speed_m_s", float("nan"), usv.InvalidInputError),
        ("speed_m_s", -1.0, usv.InvalidInputError),
        ("length_m", -3.0, usv.InvalidInputError),
        ("beam_m", float("inf"), usv.InvalidInputError),
        ("speed_m_s", "fast", usv.FileFormatError),
    ],
)
def test_bad_targets_raise_typed_errors_naming_target_and_field(sea, key, value, kind):
    _, _, planner = sea
    bad = dict(PASSING, **{key: value})
    with pytest.raises(kind, match=rf"`P`.*{key}"):
        usv.Traffic([bad])
    with pytest.raises(kind, match=rf"`P`.*{key}"):
        planner.plan(START, GOAL, traffic=[bad])


def test_array_errors_name_the_row_and_column(sea):
    _, _, planner = sea
    row = [260.0, 290.0, 180.0, float("nan"), 31.25, 9.6]
    with pytest.raises(usv.InvalidInputError, match=r"`T1`.*speed_m_s"):
        planner.plan(START, GOAL, traffic=np.array([row]))
    with pytest.raises(usv.InvalidInputError, match="6 columns|columns, expected 6"):
        usv.Traffic.from_array(np.zeros((1, 5)))


def test_a_start_in_a_target_region_and_unapplied_options_are_refused(sea):
    _, _, planner = sea
    on_us = dict(PASSING, x_m=180.0, y_m=30.0)
    with pytest.raises(usv.InvalidInputError, match=r"start lies inside .*`P`"):
        planner.plan(START, GOAL, traffic=[on_us])
    with pytest.raises(usv.InvalidInputError, match="time_limit"):
        planner.plan(START, GOAL, traffic=[PASSING], time_limit=5.0)


def test_the_log_has_the_targets(sea, tmp_path):
    from mcap.reader import make_reader

    _, _, planner = sea
    path = planner.plan(START, GOAL, traffic=[PASSING])
    log = tmp_path / "p.mcap"
    path.to_mcap(log)
    counts: dict[str, int] = {}
    schemas: dict[str, str] = {}
    with open(log, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            schemas[channel.topic] = schema.name
            if channel.topic == "/traffic/targets":
                entities = json.loads(message.data)["entities"]
                assert [e["id"] for e in entities] == ["target-P"]
                assert len(entities[0]["lines"]) == 2  # hull and region
    assert schemas["/traffic/targets"] == "foxglove.SceneUpdate"
    # one message per second from the plan's first pose, and at its last
    t = path.poses[:, 5]
    span = t[-1] - t[0]
    assert counts["/traffic/targets"] == math.floor(span) + 1 + int(span % 1.0 > 1e-9)
    assert counts["/map"] == 1 and counts["/plan/path"] == 1


def test_the_suite_checks_its_replanning_period_in_the_engine():
    with pytest.raises(usv.InvalidInputError, match="replan_period_s"):
        usv.encounters(REPO / "scenarios" / "encounters", replan_period_s=0.0)
    with pytest.raises(usv.InvalidInputError, match="replan_period_s"):
        usv.encounters(REPO / "scenarios" / "encounters", replan_period_s=float("nan"))


def test_a_path_among_traffic_is_sailed_among_its_targets_as_the_cli_sails_it(sea, tmp_path):
    folder, pgm, planner = sea
    path = planner.plan(START, GOAL, traffic=[PASSING])
    run = planner.follow(path, replan_period_s=10.0)
    assert run.arrived and run.collisions == 0
    encounter = run.encounter
    assert encounter is not None and encounter["collisions"] == 0
    [target] = encounter["metrics"]["targets"]
    assert target["id"] == "P" and target["geometry"]["contact_s"] is None
    assert target["geometry"]["min_hull_distance_m"] > 0.8 * 50.0
    periodic = [e for e in run.replan_events if e["reason"] == "periodic"]
    assert len(periodic) >= 10 and all(e["found"] for e in periodic)
    # a run without traffic has no encounter; the explicit traffic is the path's own
    assert planner.follow(planner.plan(START, GOAL)).encounter is None
    explicit = planner.follow(path, replan_period_s=10.0, traffic=[PASSING])
    assert np.array_equal(explicit.trajectory, run.trajectory)
    assert explicit.encounter == encounter

    traffic_file = tmp_path / "traffic.json"
    traffic_file.write_text(json.dumps({"targets": [PASSING]}))
    out = tmp_path / "run.json"
    r = run_cli(
        require_cli(), "plan", "--map", pgm, "--resolution", "1", "--primitives", GUNNERUS_USVP,
        "--start", "150,30,90", "--goal", "150,270,90", "--traffic", traffic_file,
        "--follow", "--replan-period", "10", "--follow-json", out,
    )
    assert r.returncode == 0, r.stderr
    cli = json.loads(out.read_text())
    assert [(e["t_s"], e["planned_duration_s"]) for e in cli["replan_events"]] == [
        (e["t_s"], e["planned_duration_s"]) for e in run.replan_events
    ]
    assert np.allclose(np.array([[s["x_m"], s["y_m"]] for s in cli["samples"]]),
                       run.trajectory[:, 1:3])

    with pytest.raises(usv.InvalidInputError, match="traffic_start_time_s"):
        planner.follow(planner.plan(START, GOAL), traffic_start_time_s=3.0)


def test_pickled_paths_and_runs_keep_their_targets(sea, tmp_path):
    import pickle

    _, pgm, planner = sea
    path = planner.plan(START, GOAL, traffic=[PASSING])
    again = pickle.loads(pickle.dumps(path))
    path.to_svg(tmp_path / "a.svg")
    again.to_svg(tmp_path / "b.svg")
    picture = (tmp_path / "b.svg").read_text()
    assert picture == (tmp_path / "a.svg").read_text() and ">P<" in picture
    run = planner.follow(path, replan_period_s=20.0)
    run2 = pickle.loads(pickle.dumps(run))
    assert run2 == run and run2.encounter == run.encounter
    log = tmp_path / "run.mcap"
    run2.write(usv.Map.from_image(pgm, 1.0), mcap=log)
    assert b"/traffic/targets" in log.read_bytes()


def test_plan_many_among_traffic_gives_each_query_its_own_plan(sea):
    _, _, planner = sea
    other_start = (140.0, 30.0, math.pi / 2)
    on_target = (255.0, 285.0, math.pi / 2)  # inside the target's region: refused
    results = planner.plan_many(
        [(START, GOAL), (other_start, GOAL), (on_target, GOAL)], traffic=[PASSING]
    )
    assert np.array_equal(results[0].poses, planner.plan(START, GOAL, traffic=[PASSING]).poses)
    assert np.array_equal(
        results[1].poses, planner.plan(other_start, GOAL, traffic=[PASSING]).poses
    )
    assert results[0].traffic is not None and results[1].traffic is not None
    assert isinstance(results[2], usv.InvalidInputError)
    with pytest.raises(usv.InvalidInputError, match="time"):
        planner.plan_many([(START, GOAL)], traffic=[PASSING], time_limit=5.0)


@pytest.mark.parametrize("t0", [float("nan"), float("inf"), 1e300])
def test_a_bad_traffic_clock_for_a_sail_is_refused(sea, t0):
    _, _, planner = sea
    path = planner.plan(START, GOAL, traffic=[PASSING])
    with pytest.raises(usv.InvalidInputError, match="traffic_start_time_s"):
        planner.follow(path, traffic=[PASSING], traffic_start_time_s=t0)


def test_imazu_19_brakes_straight_first_as_the_cli_does(tmp_path):
    """Imazu 19: no lattice plan from cruise on a cardinal heading; the plan brakes straight
    ahead first, says so, keeps the passing distance and is the CLI's plan."""
    cases = REPO / "scenarios" / "encounters"
    case = json.loads((cases / "imazu_19.json").read_text())
    planner = usv.Planner(
        usv.Map.from_yaml(cases / "open_water.yaml"), usv.PrimitiveSet.load(GUNNERUS_USVP)
    )
    start = (700.0, 100.0, math.pi / 2, 4.5)
    goal = (700.0, 1300.0, math.pi / 2, 4.5)
    path = planner.plan(start, goal, traffic=case["traffic"]["targets"])
    summary = path.traffic
    assert summary is not None and summary.braking_s is not None
    assert 60.0 < summary.braking_s < 70.0
    assert path.primitives[0] == 2**32 - 1
    assert summary.min_separation_m >= summary.min_passing_distance_m
    # the braking stretch: straight north, slowing from 4.5 to 2 m/s
    braking = path.poses[path.poses[:, 5] <= summary.braking_s]
    assert np.allclose(braking[:, 0], 700.0) and np.allclose(braking[:, 2], math.pi / 2)
    assert np.all(np.diff(braking[:, 4]) <= 0.0) and braking[-1, 4] == 2.0

    traffic_file = tmp_path / "traffic.json"
    traffic_file.write_text(json.dumps(case["traffic"]))
    out = tmp_path / "cli.json"
    r = run_cli(
        require_cli(), "plan", "--map", cases / "open_water.yaml", "--primitives",
        GUNNERUS_USVP, "--start", "700,100,90,4.5", "--goal", "700,1300,90,4.5",
        "--traffic", traffic_file, "--json", out,
    )
    assert r.returncode == 0, r.stderr
    assert "brakes straight ahead" in r.stdout
    cli = json.loads(out.read_text())
    assert np.array_equal(np.array(cli["poses"]), path.poses)
    assert cli["traffic"]["braking_s"] == summary.braking_s


def test_the_traffic_options_reach_the_plan_as_from_the_cli(sea, tmp_path):
    _, pgm, planner = sea
    wide = {"min_passing_distance_m": 120.0, "domain": {"ahead_l": 7.0}}
    path = planner.plan(START, GOAL, traffic={"targets": [PASSING], "options": wide})
    summary = path.traffic
    assert summary.min_passing_distance_m == 120.0
    assert summary.min_separation_m >= 120.0
    assert planner.plan(START, GOAL, traffic=[PASSING]).traffic.min_separation_m < 120.0
    # the same options given to a Traffic, and read back
    traffic = usv.Traffic([PASSING]).with_options(wide)
    assert traffic.options["min_passing_distance_m"] == 120.0
    assert traffic.options["domain"]["ahead_l"] == 7.0
    assert traffic.options["port_turn_weight"] == usv.Traffic([PASSING]).options["port_turn_weight"]
    assert np.array_equal(planner.plan(START, GOAL, traffic=traffic).poses, path.poses)
    # the CLI reads them from the file and plans the same
    cli = cli_plan(pgm, {"targets": [PASSING], "options": wide}, tmp_path)
    assert np.array_equal(np.array(cli["poses"]), path.poses)


@pytest.mark.parametrize(
    "options, kind, field",
    [
        ({"port_turn_wieght": 1.0}, usv.FileFormatError, "options.port_turn_wieght"),
        ({"stand_on_weight": -1.0}, usv.InvalidInputError, "options.stand_on_weight"),
        ({"domain_weight": float("nan")}, usv.InvalidInputError, "options.domain_weight"),
        ({"domain": {"ahead_l": 0.0}}, usv.InvalidInputError, "options.domain.ahead_l"),
    ],
)
def test_bad_traffic_options_raise_naming_the_field(options, kind, field):
    with pytest.raises(kind, match=field.replace(".", r"\.")):
        usv.Traffic([PASSING]).with_options(options)
    with pytest.raises(kind, match=field.replace(".", r"\.")):
        usv.Traffic({"targets": [PASSING], "options": options})

"""Hostile values at every planning entry point: NaN, ±inf, negative, zero, huge, empty and
wrong-type arguments raise `InvalidInputError` naming the argument, or `TypeError` (never a
`pyo3_runtime.PanicException`, an `OverflowError` or a silent default). A value that means
something (a zero tolerance, a huge ε) is accepted and plans, or fails with a typed error."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import usv

NAN, INF = float("nan"), float("inf")
HOSTILE: dict[str, Any] = {
    "nan": NAN,
    "inf": INF,
    "-inf": -INF,
    "negative": -1.0,
    "zero": 0.0,
    "huge": 1e300,
    "huge_int": 2**70,
    "negative_int": -1,
    "zero_int": 0,
    "empty": "",
    "empty_list": [],
    "text": "abc",
    "object": object(),
}
NUMBERS = {"nan", "inf", "-inf", "negative", "zero", "huge"}
INTS = {"huge_int", "negative_int", "zero_int"}

START, GOAL = (20.0, 20.0, 0.0), (120.0, 80.0, 0.0)


@pytest.fixture(scope="module")
def small_map():
    cells = np.zeros((100, 150), dtype=bool)
    cells[40:60, 60:70] = True
    return usv.Map.from_array(cells, 1.0)


@pytest.fixture(scope="module")
def small_planner(small_map, thesis_set):
    return usv.Planner(small_map, thesis_set)


def outcome(call) -> str:
    """What a call did: "ok", "invalid" (InvalidInputError), "type" (TypeError), or the
    name of another engine error; anything else (a panic, OverflowError) propagates."""
    try:
        _raising(call)
    except usv.InvalidInputError:
        return "invalid"
    except TypeError:
        return "type"
    except usv.UsvError as e:
        return type(e).__name__
    return "ok"


def _raising(call):
    """`call`, raising the failure that `plan_many` returns as an instance in its list."""
    result = call()
    if isinstance(result, list) and len(result) == 1 and isinstance(result[0], BaseException):
        raise result[0]
    return result


def check(call, argument: str, name: str, accepted: set[str]) -> None:
    try:
        _raising(call)
    except usv.InvalidInputError as e:
        assert name not in accepted, f"{argument}={name}: {e}"
        assert argument in str(e), f"{argument}={name}: the message does not name it: {e}"
        return
    except TypeError as e:
        assert name not in accepted, f"{argument}={name}: {e}"
        return
    except (usv.BudgetExhaustedError, usv.NoPathError) as e:
        # a typed failure of the search the value asked for (a zero budget, say)
        assert name in accepted, f"{argument}={name}: {type(e).__name__}: {e}"
        return
    assert name in accepted, f"{argument}={name} was accepted silently"


# argument -> the hostile values it accepts (every other one must be refused)
PLAN_ARGUMENTS: dict[str, set[str]] = {
    "epsilon": {"huge", "huge_int"},
    # zero is a budget spent at once: BudgetExhaustedError, not a default
    "time_limit": {"zero", "zero_int"},
    "max_expansions": {"zero_int"},
    "max_states": set(),
    "max_memory_mib": set(),
    "goal_tolerance_m": {"zero", "huge", "zero_int", "huge_int"},
    "goal_heading_tolerance_rad": {"zero", "huge", "zero_int", "huge_int"},
    "anytime": set(),
}


@pytest.mark.parametrize("argument", sorted(PLAN_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_plan_arguments(small_planner, argument, name):
    value = HOSTILE[name]
    accepted = PLAN_ARGUMENTS[argument]
    check(lambda: small_planner.plan(START, GOAL, **{argument: value}), argument, name, accepted)
    check(
        lambda: small_planner.plan_many([(START, GOAL)], **{argument: value}),
        argument,
        name,
        accepted,
    )


def test_zero_budgets_are_budget_errors(small_planner):
    for kwargs in ({"time_limit": 0.0}, {"max_expansions": 0}):
        with pytest.raises(usv.BudgetExhaustedError, match="budget exhausted"):
            small_planner.plan(START, GOAL, **kwargs)


@pytest.mark.parametrize("which", ["start", "goal"])
@pytest.mark.parametrize(
    "pose",
    [(NAN, 20.0, 0.0), (20.0, INF, 0.0), (20.0, 20.0, -INF), (20.0, 20.0, 0.0, NAN), (), (1.0,),
     (1.0, 2.0), (1.0, 2.0, 3.0, 4.0, 5.0), "", "abc", (1e300, 1e300, 0.0), (-1e300, 20.0, 0.0),
     None, object()],
    ids=repr,
)
def test_start_and_goal(small_planner, which, pose):
    poses = {"start": START, "goal": GOAL, which: pose}
    check(lambda: small_planner.plan(poses["start"], poses["goal"]), which, repr(pose), set())
    check(lambda: small_planner.plan_many([(poses["start"], poses["goal"])]), which, repr(pose), set())


PLANNER_ARGUMENTS = {
    # a huge margin blocks every cell: the planner is built, its plans are refused
    "safety_margin_m": {"zero", "huge", "zero_int", "huge_int"},
    "sbpl_cost_t45_s": {"zero", "huge", "zero_int", "huge_int"},
}


@pytest.mark.parametrize("argument", sorted(PLANNER_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_planner_arguments(small_map, thesis_set, argument, name):
    value = HOSTILE[name]
    check(lambda: usv.Planner(small_map, thesis_set, **{argument: value}), argument, name,
          PLANNER_ARGUMENTS[argument])


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_map_resolution(name):
    value = HOSTILE[name]
    cells = np.zeros((10, 10), dtype=bool)
    # a finite positive cell size is a map, however large
    check(lambda: usv.Map.from_array(cells, value), "resolution", name, {"huge", "huge_int"})


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_map_inflation(small_map, name):
    value = HOSTILE[name]
    accepted = {"zero", "huge", "zero_int", "huge_int"}
    check(lambda: small_map.inflate(value), "margin_m", name, accepted)
    check(lambda: small_map.inflate_clearance(value), "margin_m", name, accepted)


APF_ARGUMENTS = {
    "kappa_max_rad_m": {"huge", "huge_int"},
    "step_m": {"huge", "huge_int"},
    "gain": {"zero", "huge", "zero_int", "huge_int"},
    "width_px": {"huge", "huge_int"},
    "metres_per_pixel": {"huge", "huge_int"},
    "goal_tolerance_m": {"zero", "huge", "zero_int", "huge_int"},
    "max_steps": set(),
    "stuck_window": set(),
    "stuck_progress_m": {"zero", "huge", "zero_int", "huge_int"},
}


@pytest.mark.parametrize("argument", sorted(APF_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_apf_arguments(small_map, argument, name):
    value = HOSTILE[name]
    check(lambda: usv.apf(small_map, START[:2], GOAL[:2], **{argument: value}), argument, name,
          APF_ARGUMENTS[argument])


def test_counts_are_not_overflow_errors(small_planner, small_map):
    # pyo3's unsigned conversion would raise OverflowError for these
    for kwargs in ({"max_expansions": -1}, {"max_states": -5}, {"max_states": 2**64}):
        assert outcome(lambda: small_planner.plan(START, GOAL, **kwargs)) == "invalid", kwargs
    assert outcome(lambda: usv.apf(small_map, START[:2], GOAL[:2], max_steps=-1)) == "invalid"
    assert not math.isnan(small_planner.plan(START, GOAL).cost)


# ------------------------------------------------------------------ closed- and open-loop runs


@pytest.fixture(scope="module")
def small_path(small_planner):
    return small_planner.plan(START, GOAL)


# argument -> the hostile values it accepts; a run that is accepted must finish (any verdict)
FOLLOW_ARGUMENTS: dict[str, set[str]] = {
    "dt_s": set(),
    "record_interval_s": set(),
    "arrival_radius_m": {"zero", "huge", "zero_int", "huge_int"},
    # zero is a run that ends at once, not arrived (a budget spent at once, as for plans)
    "time_limit_factor": {"zero", "zero_int"},
    "clearance_range_m": {"zero", "huge", "zero_int", "huge_int"},
    "replan_cross_track_m": {"zero", "huge", "zero_int", "huge_int"},
    "replan_time_limit": {"zero", "zero_int"},
    "replan_period_s": set(),
}


@pytest.mark.parametrize("argument", sorted(FOLLOW_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_follow_arguments(small_planner, small_path, argument, name):
    value = HOSTILE[name]
    check(lambda: small_planner.follow(small_path, **{argument: value}), argument, name,
          FOLLOW_ARGUMENTS[argument])


@pytest.mark.parametrize("argument", ["wind", "current"])
@pytest.mark.parametrize(
    "value",
    [(NAN, 0.0), (1.0, INF), (-1.0, 0.0), (1e300, 0.0), (1.0,), (), (1.0, 2.0, 3.0), "ab"],
    ids=repr,
)
def test_follow_environment(small_planner, small_path, argument, value):
    check(lambda: small_planner.follow(small_path, **{argument: value}), argument, repr(value),
          set())
    check(lambda: usv.sail(small_planner.map, small_path, **{argument: value}), argument,
          repr(value), set())


SAIL_ARGUMENTS: dict[str, set[str]] = {
    "margin_m": {"zero", "huge", "zero_int", "huge_int"},
    "dt_s": set(),
    "arrival_radius_m": {"zero", "huge", "zero_int", "huge_int"},
    "time_limit_factor": {"zero", "zero_int"},
}


@pytest.mark.parametrize("argument", sorted(SAIL_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_sail_arguments(small_map, small_path, argument, name):
    value = HOSTILE[name]
    check(lambda: usv.sail(small_map, small_path, **{argument: value}), argument, name,
          SAIL_ARGUMENTS[argument])


# A thrust or azimuth beyond a thruster's limits saturates there (any finite value is a
# command); wind and current are named by what they are.
SIMULATE_ARGUMENTS: dict[str, tuple[str, set[str]]] = {
    "duration_s": ("duration_s", {"zero", "zero_int"}),
    "thrust_n": ("thrust_n", {"negative", "zero", "huge", "huge_int", "negative_int", "zero_int"}),
    "azimuth_rad": ("azimuth_rad",
                    {"negative", "zero", "huge", "huge_int", "negative_int", "zero_int"}),
    "dt_s": ("dt_s", set()),
    "record_every": ("record_every", set()),
    "current_speed_m_s": ("current", {"zero", "zero_int"}),
    "current_direction_rad": ("current", {"negative", "zero", "huge", "huge_int",
                                          "negative_int", "zero_int"}),
    "wind_speed_m_s": ("wind", {"zero", "zero_int"}),
    "wind_direction_from_rad": ("wind", {"negative", "zero", "huge", "huge_int",
                                         "negative_int", "zero_int"}),
}


@pytest.mark.parametrize("argument", sorted(SIMULATE_ARGUMENTS))
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_simulate_arguments(argument, name):
    vessel = usv.Vessel.preset("gunnerus")
    value = HOSTILE[name]
    named, accepted = SIMULATE_ARGUMENTS[argument]
    kwargs: dict[str, Any] = {"thrust_n": 1000.0}
    if argument == "duration_s":
        call = lambda: vessel.simulate(value, **kwargs)  # noqa: E731
    else:
        kwargs[argument] = value
        call = lambda: vessel.simulate(2.0, **kwargs)  # noqa: E731
    check(call, named, name, accepted)


@pytest.mark.parametrize("argument", ["eta0", "nu0"])
@pytest.mark.parametrize(
    "value",
    [[NAN] * 6, [0.0] * 5, [0.0] * 7, [1e300, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, INF], "abcdef"],
    ids=repr,
)
def test_simulate_initial_state(argument, value):
    vessel = usv.Vessel.preset("gunnerus")
    check(lambda: vessel.simulate(2.0, thrust_n=0.0, **{argument: value}), argument, repr(value),
          set())


def test_simulate_results_stay_finite_for_accepted_extremes():
    vessel = usv.Vessel.preset("gunnerus")
    for kwargs in ({"thrust_n": 1e300}, {"thrust_n": -1e300}, {"thrust_n": 1e3, "azimuth_rad": 1e300},
                   {"thrust_n": 1e3, "nu0": [100.0, 0, 0, 0, 0, 10.0]}):
        t, eta, nu = vessel.simulate(5.0, **kwargs)
        assert np.isfinite(eta).all() and np.isfinite(nu).all(), kwargs
        assert t[-1] == pytest.approx(5.0)

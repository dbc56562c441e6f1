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

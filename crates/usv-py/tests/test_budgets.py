"""Budgets from Python (behaviour, never timing), and `plan_many` under stress: a few hundred
mixed plans on one planner give, each, the answer a single `plan` gives."""

from __future__ import annotations

import math
import random
import re

import numpy as np
import pytest

import usv

from conftest import GUNNERUS_USVP, MAPS

START, GOAL = (10.0, 10.0, 0.0), (180.0, 150.0, 0.0)


@pytest.fixture(scope="module")
def lagoon_map():
    """200 × 160 m of water with scattered islands and a walled lagoon (centre (160, 40)):
    row 0 of the array is the north row."""
    rng = np.random.default_rng(13)
    cells = np.zeros((160, 200), dtype=bool)
    for _ in range(40):
        r, c = rng.integers(0, 160), rng.integers(0, 200)
        cells[max(r - 3, 0) : r + 3, max(c - 3, 0) : c + 3] = True
    cells[-25:, :25] = False  # the start's corner, south-west (the last rows)
    cells[:25, -40:] = False  # the goal's, north-east
    south = 160 - 1 - 40  # array row of y = 40
    cells[south - 20 : south + 20, 140:180] = True
    cells[south - 8 : south + 8, 152:168] = False
    return usv.Map.from_array(cells, 1.0)


@pytest.fixture(scope="module")
def planner(lagoon_map, thesis_set):
    return usv.Planner(lagoon_map, thesis_set)


def test_a_state_budget_is_a_budget_error_naming_it(planner):
    with pytest.raises(usv.BudgetExhaustedError, match="stored-state budget") as e:
        planner.plan(START, GOAL, max_states=1)
    assert e.value.expansions == 1
    full = planner.plan(START, GOAL)
    assert full.states_stored > 10
    # the full search's own count suffices, and gives the same path
    again = planner.plan(START, GOAL, max_states=full.states_stored)
    np.testing.assert_array_equal(again.poses, full.poses)
    for n in (10, full.states_stored // 2):
        try:
            p = planner.plan(START, GOAL, max_states=n)
        except usv.BudgetExhaustedError as e:
            assert "stored-state" in str(e)
        else:
            assert p.states_stored <= n


@pytest.mark.parametrize("anytime, epsilon", [(False, 1.0), (False, 2.0), (True, 3.0)])
def test_a_zero_time_limit_is_a_time_budget_error_in_every_mode(planner, anytime, epsilon):
    with pytest.raises(usv.BudgetExhaustedError, match="time budget"):
        planner.plan(START, GOAL, time_limit=0.0, anytime=anytime, epsilon=epsilon)


def test_anytime_returns_its_best_path_so_far_when_the_budget_ends(planner):
    full = planner.plan(START, GOAL, anytime=True, epsilon=3.0)
    m = 1
    while m < full.expansions:
        try:
            p = planner.plan(START, GOAL, anytime=True, epsilon=3.0, max_expansions=m)
        except usv.BudgetExhaustedError:
            m *= 2
            continue
        assert p.expansions == m
        assert p.cost >= full.cost - 1e-9
        assert p.cost <= p.epsilon_bound * full.cost + 1e-9
        return
    pytest.fail("ARA* found no path before it finished")


def _queries(lagoon_map, n: int):
    rng = random.Random(2718)
    free = np.argwhere(~lagoon_map.to_array().astype(bool))
    blocked = np.argwhere(lagoon_map.to_array().astype(bool))
    h = lagoon_map.height

    def point(rows_cols):
        r, c = rows_cols[rng.randrange(len(rows_cols))]
        return float(c) + 0.5, float(h - 1 - r) + 0.5

    out = []
    for i in range(n):
        start = (*point(free), rng.uniform(-3.0, 3.0))
        kind = i % 6
        if kind == 0:
            goal = (160.5, 40.5, 0.0)  # in the lagoon: no path
        elif kind == 1:
            goal = (*point(blocked), 0.0)  # on an island: bad input
        else:
            goal = (*point(free), rng.uniform(-3.0, 3.0))
        out.append((start, goal, 5 if kind == 2 else 20_000))
    return out


def _same(a, b) -> bool:
    if isinstance(a, usv.Path) and isinstance(b, usv.Path):
        return a.cost == b.cost and a.primitives == b.primitives and np.array_equal(a.poses, b.poses)
    return (
        type(a) is type(b)
        and isinstance(a, usv.UsvError)
        and getattr(a, "expansions", None) == getattr(b, "expansions", None)
        and str(a) == str(b)
    )


def test_plan_many_under_stress_equals_single_plans(planner, lagoon_map):
    queries = _queries(lagoon_map, 300)
    singles = []
    for start, goal, cap in queries:
        try:
            singles.append(planner.plan(start, goal, max_expansions=cap))
        except usv.UsvError as e:
            singles.append(e)
    kinds = {t: sum(isinstance(s, t) for s in singles) for t in
             (usv.Path, usv.NoPathError, usv.InvalidInputError, usv.BudgetExhaustedError)}
    assert kinds[usv.Path] > 100 and kinds[usv.NoPathError] > 20, kinds
    assert kinds[usv.InvalidInputError] > 20 and kinds[usv.BudgetExhaustedError] > 20, kinds
    # plan_many takes one budget for the batch: group by it, twice in shuffled orders
    for round_ in range(2):
        for cap in (5, 20_000):
            idx = [i for i, q in enumerate(queries) if q[2] == cap]
            random.Random(round_).shuffle(idx)
            results = planner.plan_many([queries[i][:2] for i in idx], max_expansions=cap)
            assert len(results) == len(idx)
            for i, r in zip(idx, results):
                assert _same(r, singles[i]), (i, r, singles[i])


def test_a_memory_budget_stops_the_search_before_it_holds_more(thesis_set):
    canal = usv.Map.from_yaml(MAPS / "canal.yaml")
    planner = usv.Planner(canal, thesis_set)
    start, goal = (120.0, 100.0, math.radians(10.9)), (880.0, 150.0, math.radians(32.0))
    full = planner.plan(start, goal)
    stopped_on_the_way = 0
    for mib in (6, 8, 12):  # the full search holds about 13 MB (9.6 MB of arrays)
        with pytest.raises(usv.BudgetExhaustedError, match="memory budget") as e:
            planner.plan(start, goal, max_memory_mib=mib)
        found = re.search(r"\((\d+) bytes held, limit (\d+)", str(e.value))
        assert found, str(e.value)
        held, limit = (int(v) for v in found.groups())
        assert limit == mib * 2**20 and held <= limit
        assert e.value.expansions < full.expansions
        stopped_on_the_way += e.value.expansions > 0
    assert stopped_on_the_way >= 2
    # room for every growth: the same path
    roomy = planner.plan(start, goal, max_memory_mib=64)
    np.testing.assert_array_equal(roomy.poses, full.poses)


def test_a_map_or_set_larger_decoded_than_the_memory_budget_is_refused_at_load():
    canal = MAPS / "canal.yaml"  # 1000 x 400 cells, 8 bytes each decoded
    with pytest.raises(usv.BudgetExhaustedError, match=r"canal\.png.*3200000 bytes.*1 MiB"):
        usv.Map.from_yaml(canal, max_memory_mib=1)
    assert usv.Map.from_yaml(canal, max_memory_mib=4).width == 1000
    with pytest.raises(usv.BudgetExhaustedError, match="memory limit"):
        usv.Map.from_image(MAPS / "canal.png", 1.0, max_memory_mib=1)
    gunnerus = GUNNERUS_USVP
    with pytest.raises(usv.BudgetExhaustedError, match=r"gunnerus\.usvp: the primitive set"):
        usv.PrimitiveSet.load(gunnerus, max_memory_mib=1)
    assert len(usv.PrimitiveSet.load(gunnerus, max_memory_mib=1024)) > 0
    with pytest.raises(usv.InvalidInputError, match="max_memory_mib"):
        usv.PrimitiveSet.load(gunnerus, max_memory_mib=0)

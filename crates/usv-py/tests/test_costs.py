"""Graded cell costs: Map.from_array(semantics="costs"), Map.costs, Nav2's inflation decay
into the cost layer, and planning that prefers cheap water."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import usv
from conftest import THESIS_USVP


def _costs(h: int = 30, w: int = 40) -> np.ndarray:
    c = np.zeros((h, w), dtype=np.uint8)
    c[0, 0] = 254
    c[1, 1] = 253
    c[2, 2] = 255
    c[10:20, 15:25] = 200
    return c


def test_from_array_costs_round_trip_and_classes():
    c = _costs()
    m = usv.Map.from_array(c, 1.0, semantics="costs")
    np.testing.assert_array_equal(m.costs(), c)
    assert m.is_graded
    a = m.to_array()
    # 253 and 254 are obstacles, 255 unknown, 0..252 free at their cost.
    assert a[0, 0] == 100 and a[1, 1] == 100 and a[2, 2] == 255 and a[15, 20] == 0
    # Row 0 is north, as the image: cell (20, 15) from the top is y = 30 − 15 − 0.5.
    assert m.is_free(20.5, 30 - 15.5)
    assert not m.is_free(0.5, 29.5) and not m.is_free(1.5, 28.5)
    assert pickle.loads(pickle.dumps(m)) == m
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(m)).costs(), c)
    # The occupancy path is unchanged: 200 means occupied there.
    occ = usv.Map.from_array(c, 1.0)
    assert not occ.is_free(20.5, 30 - 15.5) and not occ.is_graded
    np.testing.assert_array_equal(occ.costs()[15], np.where(c[15] == 0, 0, 254))


def test_costs_need_uint8_and_a_known_semantics():
    with pytest.raises(TypeError, match="uint8"):
        usv.Map.from_array(np.zeros((3, 3), dtype=bool), 1.0, semantics="costs")
    with pytest.raises(usv.InvalidInputError, match="semantics"):
        usv.Map.from_array(np.zeros((3, 3), dtype=np.uint8), 1.0, semantics="nav2")  # type: ignore[arg-type]


def test_inflate_costs_is_nav2_decay():
    c = np.zeros((21, 21), dtype=np.uint8)
    c[10, 10] = 254
    m = usv.Map.from_array(c, 0.5, semantics="costs").inflate_costs(1.0, 3.0, cost_scaling_factor=2.0)
    got = m.costs()
    for r in range(21):
        for col in range(21):
            d = 0.5 * math.hypot(r - 10, col - 10)
            if d == 0:
                want = 254
            elif d <= 1.0:
                want = 253
            elif d <= 3.0:
                want = int(252 * math.exp(-2.0 * (d - 1.0)))
            else:
                want = 0
            assert got[r, col] == want, (r, col, d)
    # The distance field sees the blocked cells (254 and the 253 ring), not the graded ones.
    field = m.distance_field()
    assert field[10, 10] == 0.0 and field[10, 12] == 0.0 and field[10, 13] == pytest.approx(0.5)
    with pytest.raises(usv.InvalidInputError, match="inscribed_radius"):
        m.inflate_costs(-1.0, 2.0)


def test_planning_avoids_costly_water():
    # The thesis' set (1 m cells, 8 headings) on an open 60 × 40 map with a costly band
    # across the middle, open at the east end: with costs the path goes round, without them
    # straight through.
    primitives = usv.PrimitiveSet.load(THESIS_USVP)
    c = np.zeros((40, 60), dtype=np.uint8)
    c[16:24, 0:50] = 250
    graded = usv.Map.from_array(c, 1.0, semantics="costs")
    binary = usv.Map.from_array(np.zeros((40, 60), dtype=bool), 1.0)
    start, goal = (10.0, 5.0, math.pi / 2), (10.0, 35.0, math.pi / 2)
    plain = usv.Planner(binary, primitives).plan(start, goal)
    free = usv.Planner(graded, primitives, cost_weight=0.0).plan(start, goal)
    costly = usv.Planner(graded, primitives, cost_weight=50.0).plan(start, goal)
    assert free.cost == pytest.approx(plain.cost)
    assert costly.poses[:, 0].max() > 49.0
    assert costly.length_m > plain.length_m + 40.0
    with pytest.raises(usv.InvalidInputError, match="cost_weight"):
        usv.Planner(graded, primitives, cost_weight=-1.0)
    with pytest.raises(usv.InvalidInputError, match="cost_shape"):
        usv.Planner(graded, primitives, cost_shape="cubic")  # type: ignore[arg-type]

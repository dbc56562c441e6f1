"""The potential-field planner from Python: the thesis' scene stuck, a successful path
collision-free against the map's cells, the turning limit, and bad input raised as
`Planner.plan` raises it."""

from __future__ import annotations

import math

import numpy as np
import pytest
import usv
from conftest import CROSSING_YAML, GUNNERUS_USVP, THESIS_SCENE_YAML


def test_the_thesis_scene_is_stuck_below_the_concave_obstacle():
    scene = usv.Map.from_yaml(THESIS_SCENE_YAML)
    for polygons in (False, True):
        path = usv.apf(scene, (400.0, 150.0), (300.0, 450.0), thesis_polygons=polygons)
        assert path.outcome == "stuck" and not path.reached
        x, y = path.position
        # below the concave obstacle (its lowest vertex is at y = 215 m), far from the goal
        assert 330.0 < x < 400.0 and 180.0 < y < 215.0
        assert math.hypot(x - 300.0, y - 450.0) > 200.0
        assert path.points.shape == (len(path), 2) and path.steps == len(path) - 1


def test_a_reached_path_crosses_only_free_cells_and_the_kinematic_one_turns_within_kappa():
    grid = usv.Map.from_yaml(CROSSING_YAML)
    free = grid.to_array() == 0  # row 0 = north
    rows = free.shape[0]
    path = usv.apf(grid, (300.0, 140.0, math.pi / 2), (520.0, 560.0))
    assert path.outcome == "reached"
    assert math.hypot(*(path.points[-1] - (520.0, 560.0))) <= 1.0
    for a, b in zip(path.points[:-1], path.points[1:]):
        for t in np.linspace(0.0, 1.0, 21):
            x, y = a + t * (b - a)
            assert free[rows - 1 - int(y), int(x)], (x, y)
    kappa = 0.02
    k = usv.apf(grid, (300.0, 140.0, math.pi / 2), (520.0, 560.0), kappa_max_rad_m=kappa)
    d = np.diff(k.points, axis=0)
    directions = np.concatenate(([math.pi / 2], np.arctan2(d[:, 1], d[:, 0])))
    turns = np.angle(np.exp(1j * np.diff(directions)))
    assert np.all(np.abs(turns) <= kappa * 1.0 + 1e-9)


@pytest.mark.parametrize(
    "start, goal",
    [
        ((300.0, 5.0, 0.0), (520.0, 560.0, math.pi / 2)),  # start on land
        ((300.0, 140.0, 0.0), (300.0, 900.0, 0.0)),  # goal off the map
        ((math.nan, 140.0, 0.0), (520.0, 560.0, 0.0)),  # NaN
    ],
)
def test_bad_poses_raise_what_the_lattice_planner_raises(start, goal):
    grid = usv.Map.from_yaml(CROSSING_YAML)
    planner = usv.Planner(grid, usv.PrimitiveSet.load(GUNNERUS_USVP))
    with pytest.raises(usv.InvalidInputError) as lattice:
        planner.plan(start, goal)
    with pytest.raises(usv.InvalidInputError) as field:
        usv.apf(grid, start, goal)
    # the same words for the same fault ("start state is in collision", "goal cell", ...)
    key = str(lattice.value).split(":")[0].split(" at ")[0].split(" (")[0]
    assert key.split()[0] in str(field.value), (lattice.value, field.value)


@pytest.mark.parametrize(
    "option, value",
    [("step_m", math.nan), ("gain", -1.0), ("width_px", 0.0), ("kappa_max_rad_m", math.inf)],
)
def test_bad_options_name_their_argument(option, value):
    grid = usv.Map.from_yaml(CROSSING_YAML)
    with pytest.raises(usv.InvalidInputError, match=option):
        usv.apf(grid, (300.0, 140.0), (520.0, 560.0), **{option: value})
    with pytest.raises(usv.InvalidInputError):
        usv.apf(grid, (300.0,), (520.0, 560.0))


def test_a_descent_from_latitude_and_longitude_is_the_one_from_the_same_map_points():
    # `usv apf --start-geo`: in Python the map converts (Map.to_map_pose), apf takes the pose
    grid = usv.Map.from_yaml(CROSSING_YAML).with_crs("EPSG:25832", (552_000.0, 6_318_000.0))
    (x0, y0), (x1, y1) = (300.2, 140.2), (520.2, 560.2)
    start = grid.to_map_pose(*grid.to_lat_lon(x0, y0), 0.0)
    goal = grid.to_map_pose(*grid.to_lat_lon(x1, y1), 0.0)
    assert abs(start[0] - x0) < 1e-6 and abs(start[1] - y0) < 1e-6
    in_metres = usv.apf(grid, (x0, y0), (x1, y1))
    in_degrees = usv.apf(grid, start[:2], goal[:2])
    assert in_metres.outcome == in_degrees.outcome == "reached"
    assert in_metres.points.shape == in_degrees.points.shape
    assert np.abs(in_metres.points - in_degrees.points).max() < 1e-6

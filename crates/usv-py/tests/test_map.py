"""usv.Map: files, numpy arrays (orientation, dtypes, shapes), inflation, distance field."""

from __future__ import annotations

import pickle
import re

import numpy as np
import pytest
import usv
from conftest import CROSSING_YAML, MAPS, interrupted

SHAPE_2D = re.compile(r"2-?d|two-dim|\(height, width\)|ndim", re.IGNORECASE)


def test_from_yaml_crossing(crossing_map):
    m = crossing_map
    assert (m.width, m.height, m.resolution) == (800, 700, 1.0)
    assert m.origin == (0.0, 0.0, 0.0)
    assert m.unknown_is_occupied is True
    a = m.to_array()
    assert a.dtype == np.uint8 and a.shape == (700, 800)
    assert set(np.unique(a).tolist()) <= {0, 100, 255}
    # Land along the south and north edges, open water between (maps/README.md).
    assert not m.is_free(400.0, 2.0) and not m.is_free(400.0, 698.0)
    assert m.is_free(300.0, 140.0) and m.is_free(520.0, 560.0)
    assert a[-3, 400] == 100 and a[2, 400] == 100 and a[700 - 140 - 1, 300] == 0
    # Outside the map is not free.
    assert not m.is_free(-1.0, 350.0) and not m.is_free(400.0, 700.5)


def test_from_image_equals_from_yaml(crossing_map):
    m = usv.Map.from_image(MAPS / "limfjord_crossing.png", 1.0)
    assert m == crossing_map
    np.testing.assert_array_equal(m.to_array(), crossing_map.to_array())
    shifted = usv.Map.from_image(str(MAPS / "limfjord_crossing.png"), 2.0, origin=(-100.0, 50.0, 0.0))
    assert shifted.resolution == 2.0 and shifted.origin == (-100.0, 50.0, 0.0)
    # The same cell, seen through the other resolution and origin.
    assert shifted.is_free(-100.0 + 2.0 * 300.5, 50.0 + 2.0 * 140.5)
    assert not shifted.is_free(-100.0 + 2.0 * 400.5, 50.0 + 2.0 * 1.5)


def test_image_map_is_the_png_row_for_row():
    # The PNG's top row is the north edge: to_array() is the image, row for row, in ROS
    # trinary levels (p = (255 - v) / 255: occupied above 0.65, free below 0.196).
    from PIL import Image

    for name in ("thesis_scene", "limfjord_crossing"):
        img = np.asarray(Image.open(MAPS / f"{name}.png").convert("L")).astype(float)
        p = (255.0 - img) / 255.0
        expected = np.where(p > 0.65, 100, np.where(p < 0.196, 0, 255)).astype(np.uint8)
        m = usv.Map.from_image(MAPS / f"{name}.png", 1.0)
        np.testing.assert_array_equal(m.to_array(), expected)
        # And a pixel's cell through is_free: image row r is map y = height - 1 - r.
        r, c = np.argwhere(expected == 100)[0]
        assert not m.is_free(c + 0.5, m.height - 1 - r + 0.5)
        r, c = np.argwhere(expected == 0)[0]
        assert m.is_free(c + 0.5, m.height - 1 - r + 0.5)


def test_from_array_orientation_and_origin():
    cells = np.zeros((4, 6), dtype=bool)
    cells[0, 0] = True  # top-left: the north-west cell
    m = usv.Map.from_array(cells, 0.5, origin=(10.0, 20.0, 0.0))
    assert (m.width, m.height, m.resolution) == (6, 4, 0.5)
    assert m.origin == (10.0, 20.0, 0.0)
    north_west = (10.0 + 0.25, 20.0 + 4 * 0.5 - 0.25)
    south_west = (10.0 + 0.25, 20.0 + 0.25)
    assert not m.is_free(*north_west)
    assert m.is_free(*south_west)
    a = m.to_array()
    assert a.dtype == np.uint8 and a.shape == (4, 6)
    assert a[0, 0] == 100 and a.sum() == 100
    np.testing.assert_array_equal(a != 0, cells)


def test_from_array_uint8_levels_and_unknown():
    cells = np.array([[0, 1, 100], [255, 0, 254]], dtype=np.uint8)
    m = usv.Map.from_array(cells, 1.0)
    np.testing.assert_array_equal(m.to_array(), [[0, 100, 100], [255, 0, 100]])
    unknown = (0.5, 0.5)  # bottom row, first column: the 255 cell
    assert not m.is_free(*unknown)
    m2 = usv.Map.from_array(cells, 1.0, unknown_is_occupied=False)
    assert m2.unknown_is_occupied is False
    assert m2.is_free(*unknown)
    assert not m2.is_free(1.5, 1.5)  # the 1: occupied either way
    assert m != m2


def test_from_array_accepts_non_contiguous_views():
    rng = np.random.default_rng(7)
    big = rng.random((20, 30)) < 0.3
    for view in (big.T, big[::2, ::3], np.asfortranarray(big)):
        m = usv.Map.from_array(view, 1.0)
        np.testing.assert_array_equal(m.to_array() == 100, view)
        assert m == usv.Map.from_array(np.ascontiguousarray(view), 1.0)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int64, np.int8])
def test_from_array_wrong_dtype_names_the_expected_ones(dtype):
    with pytest.raises(TypeError) as e:
        usv.Map.from_array(np.zeros((5, 5), dtype=dtype), 1.0)
    msg = str(e.value)
    assert "bool" in msg and "uint8" in msg


@pytest.mark.parametrize("shape", [(10,), (3, 4, 5)])
def test_from_array_wrong_shape_names_2d(shape):
    with pytest.raises(ValueError) as e:
        usv.Map.from_array(np.zeros(shape, dtype=bool), 1.0)
    assert SHAPE_2D.search(str(e.value)), str(e.value)


@pytest.mark.parametrize("resolution", [0.0, -1.0, float("nan"), float("inf")])
def test_from_array_bad_resolution(resolution):
    with pytest.raises((usv.InvalidInputError, ValueError)) as e:
        usv.Map.from_array(np.zeros((3, 3), dtype=bool), resolution)
    assert "resolution" in str(e.value)


@pytest.mark.parametrize("shape", [(0, 5), (5, 0), (0, 0)])
def test_an_empty_array_is_refused(shape):
    with pytest.raises(ValueError, match="at least one row and one column"):
        usv.Map.from_array(np.zeros(shape, dtype=bool), 1.0)


def test_inflate_grows_obstacles_by_the_margin():
    cells = np.zeros((21, 21), dtype=bool)
    cells[10, 10] = True
    m = usv.Map.from_array(cells, 1.0)
    grown = m.inflate(3.0)
    a = grown.to_array() == 100
    assert a.sum() == 29  # lattice points with i² + j² ≤ 9
    rows, cols = np.nonzero(a)
    assert np.all((rows - 10) ** 2 + (cols - 10) ** 2 <= 9)
    assert np.all(a[cells])  # the obstacle stays
    assert m.inflate(0.0) == m
    assert (m.to_array() == 100).sum() == 1  # the original is unchanged
    # At 0.5 m cells the same 3 m is 6 cells.
    fine = usv.Map.from_array(cells, 0.5).inflate(3.0).to_array() == 100
    ii, jj = np.mgrid[-10:11, -10:11]
    np.testing.assert_array_equal(fine, ii**2 + jj**2 <= 36)


def test_inflate_crossing_is_a_superset(crossing_map):
    grown = crossing_map.inflate(5.0)
    a0, a1 = crossing_map.to_array(), grown.to_array()
    assert np.all(a1[a0 == 100] == 100)
    assert (a1 == 100).sum() > (a0 == 100).sum()
    assert grown.is_free(300.0, 140.0)  # 31 m of clearance at the start


def _brute_distance(blocked: np.ndarray, res: float) -> np.ndarray:
    h, w = blocked.shape
    obs = np.argwhere(blocked)
    out = np.full((h, w), np.inf)
    for r in range(h):
        for c in range(w):
            if len(obs):
                out[r, c] = np.sqrt(((obs - [r, c]) ** 2).sum(axis=1)).min() * res
    return out


def test_distance_field_equals_brute_force():
    rng = np.random.default_rng(42)
    cells = np.where(rng.random((17, 23)) < 0.06, 100, 0).astype(np.uint8)
    cells[3, 4] = 255  # one unknown cell
    for unknown_is_occupied in (True, False):
        m = usv.Map.from_array(cells, 0.5, unknown_is_occupied=unknown_is_occupied)
        d = m.distance_field()
        assert d.dtype == np.float32 and d.shape == (17, 23)
        blocked = (cells == 100) | ((cells == 255) & unknown_is_occupied)
        np.testing.assert_allclose(d, _brute_distance(blocked, 0.5), rtol=1e-6)
        assert np.all(d[blocked] == 0)


def test_distance_field_without_obstacles_is_infinite():
    d = usv.Map.from_array(np.zeros((4, 5), dtype=bool), 1.0).distance_field()
    assert np.all(np.isinf(d))


def test_distance_field_crossing_clearances(crossing_map, crossing_scenario):
    # The scenario promises ≥ 20 m of clearance at start and goal (31 and 30 m, maps/README).
    d = crossing_map.distance_field()
    for p in (crossing_scenario["start"], crossing_scenario["goal"]):
        row = crossing_map.height - 1 - int(p[1])
        assert d[row, int(p[0])] >= crossing_scenario["min_clearance_m"]


def test_save_yaml_round_trip_and_refusal(tmp_path):
    rng = np.random.default_rng(3)
    cells = rng.choice(np.array([0, 100, 255], np.uint8), size=(9, 13), p=[0.7, 0.2, 0.1])
    m = usv.Map.from_array(cells, 0.25, origin=(1.5, -2.0, 0.0))
    yaml = tmp_path / "saved.yaml"
    m.save_yaml(yaml)
    assert (tmp_path / "saved.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    back = usv.Map.from_yaml(yaml)
    np.testing.assert_array_equal(back.to_array(), m.to_array())
    assert back.resolution == 0.25 and back.origin == (1.5, -2.0, 0.0)
    assert back == m
    before = yaml.read_bytes()
    other = usv.Map.from_array(np.ones((2, 2), dtype=bool), 1.0)
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)) as e:
        other.save_yaml(yaml)
    assert "saved.yaml" in str(e.value) and "overwrite" in str(e.value)
    assert yaml.read_bytes() == before
    other.save_yaml(yaml, overwrite=True)
    assert usv.Map.from_yaml(yaml) == other


def test_bad_map_files_name_the_file(tmp_path):
    with pytest.raises(usv.FileFormatError) as e:
        usv.Map.from_yaml(tmp_path / "no_such_map.yaml")
    assert "no_such_map.yaml" in str(e.value)
    yaml = tmp_path / "lonely.yaml"
    yaml.write_text(CROSSING_YAML.read_text().replace("limfjord_crossing.png", "gone.png"))
    with pytest.raises(usv.FileFormatError) as e:
        usv.Map.from_yaml(yaml)
    assert "gone.png" in str(e.value)
    broken = tmp_path / "broken.yaml"
    broken.write_text("image: x.png\nresolution: [oops\n")
    with pytest.raises(usv.FileFormatError) as e:
        usv.Map.from_yaml(broken)
    assert "broken.yaml" in str(e.value)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 40)
    with pytest.raises(usv.FileFormatError) as e:
        usv.Map.from_image(junk, 1.0)
    assert "junk.png" in str(e.value)


def test_pickle_round_trip(crossing_map):
    back = pickle.loads(pickle.dumps(crossing_map))
    assert back == crossing_map
    np.testing.assert_array_equal(back.to_array(), crossing_map.to_array())
    m = usv.Map.from_array(np.eye(5, dtype=bool), 0.5, origin=(1.0, 2.0, 0.0), unknown_is_occupied=False)
    back = pickle.loads(pickle.dumps(m))
    assert back == m and back.origin == m.origin and back.unknown_is_occupied is False
    assert back != crossing_map


@pytest.fixture(scope="module")
def large_pgm(tmp_path_factory):
    # 8000 × 8000 cells (64 MB): reading and decoding take far longer than 20 ms
    side = 8000
    cells = np.full((side, side), 254, dtype=np.uint8)
    cells[::7, :] = 0
    path = tmp_path_factory.mktemp("large") / "large.pgm"
    with open(path, "wb") as f:
        f.write(f"P5\n{side} {side}\n255\n".encode())
        f.write(cells.tobytes())
    yaml = path.with_suffix(".yaml")
    yaml.write_text(
        "image: large.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return path, yaml


def test_ctrl_c_interrupts_reading_a_map(large_pgm):
    pgm, yaml = large_pgm
    assert interrupted(lambda: usv.Map.from_image(str(pgm), 1.0)), "from_image returned first"
    assert interrupted(lambda: usv.Map.from_yaml(str(yaml))), "from_yaml returned first"
    # Nothing is left broken: the map reads whole afterwards.
    m = usv.Map.from_yaml(str(yaml))
    assert (m.width, m.height) == (8000, 8000)
    assert not m.is_free(0.5, 7999.5) and m.is_free(0.5, 7998.5)


def test_ctrl_c_interrupts_building_a_map_from_an_array():
    cells = np.zeros((12000, 12000), dtype=bool)
    assert interrupted(lambda: usv.Map.from_array(cells, 1.0)), "from_array returned first"
    small = usv.Map.from_array(cells[:10, :10], 1.0)
    assert (small.width, small.height) == (10, 10)

"""usv.LatticeSpec, usv.generate_primitives, usv.PrimitiveSet and usv.Primitive."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
import tomllib

import numpy as np
import pytest
import usv
from conftest import (
    GUNNERUS_USVP,
    NAV2_JSON,
    PRIMITIVES,
    THESIS_MPRIM_FIXTURE,
    THESIS_TOML,
    THESIS_USVP,
    TINY_SPEC_TOML,
    gil_gap,
    run_cli,
)

# ------------------------------------------------------------------ LatticeSpec


def test_spec_from_file_text_and_keywords_agree():
    text = THESIS_TOML.read_text()
    a = usv.LatticeSpec.from_toml(THESIS_TOML)
    b = usv.LatticeSpec.from_toml_str(text)
    c = usv.LatticeSpec(**tomllib.loads(text))
    assert a == b == c
    assert (a.name, a.resolution_m, a.heading_count) == ("thesis", 1.0, 8)


@pytest.mark.parametrize("toml_file", ["thesis.toml", "gunnerus.toml"])
def test_spec_to_dict_and_to_toml_round_trip(toml_file):
    spec = usv.LatticeSpec.from_toml(PRIMITIVES / toml_file)
    d = spec.to_dict()
    assert isinstance(d, dict) and d["name"] == spec.name
    assert isinstance(d["footprint"]["polygon_m"], list)
    assert usv.LatticeSpec(**d) == spec
    assert usv.LatticeSpec.from_toml_str(spec.to_toml()) == spec
    assert pickle.loads(pickle.dumps(spec)) == spec


def test_gunnerus_spec_properties():
    spec = usv.LatticeSpec.from_toml(PRIMITIVES / "gunnerus.toml")
    assert spec.name == "gunnerus"
    assert spec.resolution_m == 5.0
    assert spec.heading_count == 16
    speeds = [s["speed_m_s"] for s in spec.to_dict()["speeds"]]
    assert speeds == [0.0, 2.0, 4.5]


@pytest.mark.parametrize(
    "edit, field",
    [
        (("resolution_m = 1.0", "resolution_m = -1.0"), "resolution_m"),
        (("heading_changes = [-1, 0, 1]", "heading_changes = [-9, 0]"), "heading_changes"),
        (("knots = 6", "knots = 1"), "generation.knots"),
        (("max_curvature_1_m = 0.2", "max_curvature_1_m = 0.0"), "speeds[0].max_curvature_1_m"),
        (("margin_m = 0.0", "margin_m = -1.0"), "footprint.margin_m"),
        (('headings = "uniform8"', 'headings = "hexagonal"'), "headings"),
    ],
)
def test_bad_spec_names_the_field(edit, field):
    old, new = edit
    assert old in TINY_SPEC_TOML
    text = TINY_SPEC_TOML.replace(old, new)
    with pytest.raises((usv.InvalidInputError, usv.FileFormatError)) as e:
        usv.LatticeSpec.from_toml_str(text)
    assert field in str(e.value)
    # The same through keywords.
    with pytest.raises((usv.InvalidInputError, TypeError, ValueError)) as e:
        usv.LatticeSpec(**tomllib.loads(text))
    assert field in str(e.value)


def test_spec_keyword_errors():
    d = tomllib.loads(TINY_SPEC_TOML)
    with pytest.raises((usv.InvalidInputError, TypeError)) as e:
        usv.LatticeSpec(**d, colour="red")  # unknown field
    assert "colour" in str(e.value)
    missing = dict(d)
    del missing["footprint"]
    with pytest.raises((usv.InvalidInputError, TypeError)) as e:
        usv.LatticeSpec(**missing)
    assert "footprint" in str(e.value)
    with pytest.raises((usv.InvalidInputError, usv.FileFormatError)):
        usv.LatticeSpec.from_toml_str("name = [unclosed")
    with pytest.raises(usv.FileFormatError) as e:
        usv.LatticeSpec.from_toml("/nonexistent/spec_xyz.toml")
    assert "spec_xyz.toml" in str(e.value)


# ------------------------------------------------------------------ generation


def test_generate_tiny_set_with_progress(tiny_spec, tmp_path, usv_cli):
    calls: list[tuple[int, int]] = []
    out = usv.generate_primitives(tiny_spec, progress=lambda done, total: calls.append((done, total)))
    assert isinstance(out, usv.PrimitiveSet)
    assert out.spec == tiny_spec
    assert len(out) == 24  # 8 headings × 3 heading changes
    assert calls, "progress was never called"
    totals = {t for _, t in calls}
    assert len(totals) == 1 and totals.pop() > 0
    dones = [d for d, _ in calls]
    assert dones == sorted(dones), "progress goes backwards"
    assert dones[-1] == calls[-1][1], "progress does not end at total"
    # Deterministic, and the same bytes as `usv primitives generate`.
    assert usv.generate_primitives(tiny_spec).to_bytes() == out.to_bytes()
    spec_file = tmp_path / "tiny.toml"
    spec_file.write_text(TINY_SPEC_TOML)
    r = run_cli(usv_cli, "primitives", "generate", spec_file, "-o", tmp_path / "tiny.usvp")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tiny.usvp").read_bytes() == out.to_bytes()


def test_generating_the_thesis_spec_reproduces_the_shipped_set(thesis_spec, thesis_set, tmp_path, usv_cli):
    generated = usv.generate_primitives(thesis_spec)
    # Byte for byte what `usv primitives generate` writes ...
    out = tmp_path / "thesis.usvp"
    r = run_cli(usv_cli, "primitives", "generate", THESIS_TOML, "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == generated.to_bytes()
    # ... and the shipped set's trajectories (the file may be of an older format version).
    assert generated.spec == thesis_set.spec and len(generated) == len(thesis_set) == 72
    for a, b in zip(generated, thesis_set):
        assert (a.start, a.end) == (b.start, b.end)
        np.testing.assert_array_equal(a.poses, b.poses)
        np.testing.assert_array_equal(a.swath, b.swath)


def test_progress_callback_errors_do_not_abort(tmp_path):
    # Run in a child: whatever the module does with the exception, the interpreter must
    # survive it (no abort, no hang) and report a Python exception.
    script = tmp_path / "raise_in_progress.py"
    script.write_text(
        "import sys, usv\n"
        f"spec = usv.LatticeSpec.from_toml_str({TINY_SPEC_TOML!r})\n"
        "def progress(done, total):\n"
        "    raise RuntimeError('stop here')\n"
        "try:\n"
        "    usv.generate_primitives(spec, progress=progress)\n"
        "except BaseException as e:\n"
        "    print('raised', type(e).__name__, e)\n"
        "else:\n"
        "    print('no exception')\n"
        "print('alive')\n"
    )
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, f"interpreter died ({r.returncode}): {r.stderr}"
    assert r.stdout.strip().endswith("alive"), r.stdout + r.stderr
    assert "raised RuntimeError stop here" in r.stdout, r.stdout + r.stderr


# ------------------------------------------------------------------ PrimitiveSet files


def test_usvp_load_save_bytes_identical(tmp_path, gunnerus_set):
    assert len(gunnerus_set) == 408
    assert gunnerus_set.spec.name == "gunnerus"
    data = GUNNERUS_USVP.read_bytes()
    assert gunnerus_set.to_bytes() == data
    assert usv.PrimitiveSet.from_bytes(data) == gunnerus_set
    out = tmp_path / "copy.usvp"
    gunnerus_set.save(out)
    assert out.read_bytes() == data
    assert usv.PrimitiveSet.load(str(out)) == gunnerus_set


def test_save_refuses_to_overwrite(tmp_path, thesis_set, gunnerus_set):
    out = tmp_path / "set.usvp"
    out.write_bytes(b"keep me")
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)) as e:
        thesis_set.save(out)
    assert "set.usvp" in str(e.value) and "overwrite" in str(e.value)
    assert out.read_bytes() == b"keep me"
    thesis_set.save(out, overwrite=True)
    assert out.read_bytes() == THESIS_USVP.read_bytes()
    mprim = tmp_path / "set.mprim"
    mprim.write_text("keep me")
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)):
        thesis_set.to_mprim(mprim)
    assert mprim.read_text() == "keep me"
    thesis_set.to_mprim(mprim, overwrite=True)
    assert mprim.read_text().startswith("resolution_m:")
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)):
        thesis_set.save(tmp_path / "set.txt")  # unknown extension


def test_bad_primitive_files_name_the_file(tmp_path):
    with pytest.raises(usv.FileFormatError) as e:
        usv.PrimitiveSet.load(tmp_path / "missing_set.usvp")
    assert "missing_set.usvp" in str(e.value)
    bad = tmp_path / "garbage_set.usvp"
    bad.write_bytes(b"\x00" * 100)
    with pytest.raises(usv.FileFormatError) as e:
        usv.PrimitiveSet.load(bad)
    assert "garbage_set.usvp" in str(e.value)
    bad_mprim = tmp_path / "garbage.mprim"
    bad_mprim.write_text("resolution_m: 1.0\nnumberofangles: banana\n")
    with pytest.raises(usv.FileFormatError):
        usv.PrimitiveSet.load(bad_mprim)


def test_truncated_usvp_bytes_raise_file_format_error():
    data = THESIS_USVP.read_bytes()
    for n in sorted({0, 1, 8, 15, 16, 17, 64, len(data) // 3, len(data) // 2, len(data) - 1}):
        with pytest.raises(usv.FileFormatError):
            usv.PrimitiveSet.from_bytes(data[:n])
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    try:
        usv.PrimitiveSet.from_bytes(bytes(flipped))
    except usv.FileFormatError:
        pass  # a corrupted file is either rejected as such or read; never a panic


def test_thesis_mprim_equals_the_cli_conversion(thesis_spec, tmp_path, usv_cli):
    mprim_path = THESIS_MPRIM_FIXTURE
    s = usv.PrimitiveSet.from_mprim(mprim_path, spec=thesis_spec)
    assert len(s) == 72
    assert s.spec.heading_count == 8 and s.spec.resolution_m == 1.0
    assert s.spec.to_dict()["footprint"] == thesis_spec.to_dict()["footprint"]
    assert usv.PrimitiveSet.load(mprim_path, spec=thesis_spec) == s
    out = tmp_path / "from_sbpl.usvp"
    r = run_cli(usv_cli, "primitives", "convert", mprim_path, out, "--spec", THESIS_TOML)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == s.to_bytes()
    # Without a spec: the default small footprint, still 72 primitives.
    assert len(usv.PrimitiveSet.from_mprim(mprim_path)) == 72


def test_to_mprim_equals_the_cli_and_reads_back(thesis_set, tmp_path, usv_cli):
    ours = tmp_path / "ours.mprim"
    thesis_set.to_mprim(ours)
    theirs = tmp_path / "theirs.mprim"
    r = run_cli(usv_cli, "primitives", "convert", THESIS_USVP, theirs)
    assert r.returncode == 0, r.stderr
    assert ours.read_text() == theirs.read_text()
    text = ours.read_text()
    assert "numberofangles: 8" in text and "totalnumberofprimitives: 72" in text
    back = usv.PrimitiveSet.from_mprim(ours, spec=thesis_set.spec)
    assert len(back) == len(thesis_set)
    for a, b in zip(back, thesis_set):
        assert a.end == b.end and a.start == b.start
    via_save = tmp_path / "via_save.mprim"
    thesis_set.save(via_save)
    assert via_save.read_text() == text


def test_nav2_json_equals_the_cli_conversion(tmp_path, usv_cli):
    s = usv.PrimitiveSet.from_nav2_json(NAV2_JSON)
    assert len(s) == 6
    assert s.spec.heading_count == 16 and s.spec.resolution_m == 0.05
    assert usv.PrimitiveSet.load(NAV2_JSON) == s
    out = tmp_path / "nav2.usvp"
    r = run_cli(usv_cli, "primitives", "convert", NAV2_JSON, out)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() == s.to_bytes()
    arc = next(p for p in s if p.start[0] == 0 and p.end[2] == 4)
    assert arc.end[:2] == (10, 10)
    assert arc.length_m == pytest.approx(0.25 * math.pi, abs=1e-4)


# ------------------------------------------------------------------ Primitive


def _heading_angles(prim_set) -> dict[int, float]:
    return {p.start[0]: float(p.poses[0, 2]) for p in prim_set}


@pytest.mark.parametrize("which", ["thesis", "gunnerus"])
def test_primitives_sequence_and_arrays(which, thesis_set, gunnerus_set):
    s = {"thesis": thesis_set, "gunnerus": gunnerus_set}[which]
    n = len(s)
    items = list(s)
    assert len(items) == n
    assert [p.index for p in items] == list(range(n))
    assert s[n - 1].index == n - 1 and s[-1].index == n - 1
    with pytest.raises(IndexError):
        s[n]
    res = s.spec.resolution_m
    swath_res = s.spec.to_dict().get("swath_resolution_m") or res
    k = round(res / swath_res)
    angles = _heading_angles(s)
    assert len(angles) == s.spec.heading_count
    for p in items:
        poses, swath = p.poses, p.swath
        assert poses.dtype == np.float64 and poses.ndim == 2 and poses.shape[1] == 6
        assert swath.dtype == np.int32 and swath.ndim == 2 and swath.shape[1] == 2
        assert poses.shape[0] >= 2 and swath.shape[0] >= 1
        assert poses[0, 0] == 0.0 and poses[0, 1] == 0.0 and poses[0, 5] == 0.0
        heading, _curv, _speed = p.start
        dx, dy, end_heading, _, _ = p.end
        assert poses[0, 2] == pytest.approx(angles[heading], abs=1e-12)
        # The end pose is exact: the end cell, at the end heading.
        assert poses[-1, 0] == pytest.approx(dx * res, abs=1e-4)
        assert poses[-1, 1] == pytest.approx(dy * res, abs=1e-4)
        turn = (poses[-1, 2] - angles[end_heading] + math.pi) % (2 * math.pi) - math.pi
        assert abs(turn) < 1e-4
        assert poses[-1, 5] == pytest.approx(p.duration_s, rel=1e-6)
        assert np.all(np.diff(poses[:, 5]) >= 0)
        # The sampled polyline is no longer than the primitive.
        chord = float(np.sum(np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))))
        assert chord <= p.length_m + 1e-6
        assert p.cost > 0 and p.duration_s > 0 and p.length_m >= 0
        # The swath holds the start and end cells (in swath cells).
        cells = {tuple(c) for c in swath.tolist()}
        assert (0, 0) in cells and (dx * k, dy * k) in cells


def test_primitive_arrays_are_copies_or_read_only(thesis_set):
    p = thesis_set[3]
    before = p.poses.copy()
    try:
        p.poses[0, 0] = 99.0
    except ValueError:
        pass  # read-only view
    np.testing.assert_array_equal(thesis_set[3].poses, before)


def test_pickle_round_trips(gunnerus_set, thesis_set):
    for s in (gunnerus_set, thesis_set, usv.PrimitiveSet.from_nav2_json(NAV2_JSON)):
        back = pickle.loads(pickle.dumps(s))
        assert back == s
        assert back.to_bytes() == s.to_bytes()
    assert thesis_set != gunnerus_set


# 16 headings, turns of ±22.5°, a curvature-rate bound: 96 solves, about 0.8 s of CPU.
MEDIUM_SPEC_TOML = (
    TINY_SPEC_TOML.replace('"uniform8"', '"uniform16"')
    .replace("max_curvature_1_m = 0.2", "max_curvature_1_m = 0.2\nmax_curvature_rate_1_m2 = 0.05")
    .replace("continuous_curvature = false", "continuous_curvature = true")
    .replace("max_ring = 8", "max_ring = 12")
)


def test_generation_releases_the_gil():
    spec = usv.LatticeSpec.from_toml_str(MEDIUM_SPEC_TOML)
    total, gap = gil_gap(lambda: usv.generate_primitives(spec))
    assert total > 0.05
    assert gap < 0.5 * total, f"this thread was blocked {gap:.3f} s of a {total:.3f} s generation"

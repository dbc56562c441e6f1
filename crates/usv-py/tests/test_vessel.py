"""usv.Vessel: presets, TOML files, simulation and the model analysis (against the CLI)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import usv
from conftest import VESSEL_TOML, gil_gap


def test_presets_are_listed_and_load():
    names = usv.Vessel.presets()
    assert {"gunnerus", "gunnerus-2019"} <= set(names)
    vessels = [usv.Vessel.preset(n) for n in names]
    assert [v.name for v in vessels] == names
    assert vessels[0] != vessels[1]
    assert usv.Vessel.preset("gunnerus").thruster_count == 2


def test_unknown_preset_names_the_known_ones():
    with pytest.raises(usv.InvalidInputError) as e:
        usv.Vessel.preset("titanic")
    assert "titanic" in str(e.value) and "gunnerus" in str(e.value)


def test_shipped_file_is_the_preset_and_toml_round_trips():
    assert usv.Vessel.from_toml(VESSEL_TOML) == usv.Vessel.preset("gunnerus")
    assert usv.Vessel.from_toml(str(VESSEL_TOML)) == usv.Vessel.preset("gunnerus")
    for name in usv.Vessel.presets():
        v = usv.Vessel.preset(name)
        text = v.to_toml()
        assert isinstance(text, str) and "[hull]" in text
        assert usv.Vessel.from_toml_str(text) == v


def test_vessel_file_edits_are_seen(tmp_path):
    text = VESSEL_TOML.read_text().replace('name = "gunnerus"', 'name = "my-ferry"', 1)
    path = tmp_path / "my_ferry.toml"
    path.write_text(text)
    v = usv.Vessel.from_toml(path)
    assert v.name == "my-ferry"
    assert v != usv.Vessel.preset("gunnerus")


@pytest.mark.parametrize(
    "old, new, field",
    [
        ("mass_kg = 418000.0", "mass_kg = -5.0", "mass.mass_kg"),
        ("beam_m = 9.6", "beam_m = 0.0", "hull.beam_m"),
        ("mass_kg = 418000.0", "", "mass_kg"),  # missing field
    ],
)
def test_bad_vessel_toml_names_the_field(old, new, field):
    text = VESSEL_TOML.read_text()
    assert old in text
    with pytest.raises((usv.InvalidInputError, usv.FileFormatError)) as e:
        usv.Vessel.from_toml_str(text.replace(old, new, 1))
    assert field in str(e.value)


def test_malformed_toml_and_missing_file():
    with pytest.raises((usv.FileFormatError, usv.InvalidInputError)):
        usv.Vessel.from_toml_str("[hull\nbeam_m = ")
    with pytest.raises(usv.FileFormatError) as e:
        usv.Vessel.from_toml("/nonexistent/vessel_xyz.toml")
    assert "vessel_xyz.toml" in str(e.value)


def test_errors_are_usv_errors():
    for cls in (
        usv.InvalidInputError,
        usv.FileFormatError,
        usv.NoPathError,
        usv.BudgetExhaustedError,
    ):
        assert issubclass(cls, usv.UsvError)
    assert issubclass(usv.UsvError, Exception)


def test_simulate_shapes_dtypes_and_time_axis():
    v = usv.Vessel.preset("gunnerus")
    t, eta, nu = v.simulate(20.0, thrust_n=10_000.0, dt_s=0.01, record_every=10)
    for a in (t, eta, nu):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64
    n = t.shape[0]
    assert t.shape == (n,) and eta.shape == (n, 6) and nu.shape == (n, 6)
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(20.0, abs=0.1 + 1e-9)
    np.testing.assert_allclose(np.diff(t), 0.1, rtol=1e-9)


def test_full_thrust_ahead_speeds_up_straight():
    v = usv.Vessel.preset("gunnerus")
    thrust = [37693.7] * v.thruster_count
    t, eta, nu = v.simulate(60.0, thrust_n=thrust, azimuth_rad=0.0)
    u = nu[:, 0]
    assert u[0] == 0.0
    assert u[-1] > 1.0  # after a minute at full thrust the ferry makes way
    assert np.all(np.diff(u) >= -1e-6), "surge speed only grows under constant full thrust"
    # Symmetric thrusters at zero azimuth: no turn, no sway; the motion is along NED x.
    assert np.max(np.abs(eta[:, 5])) < 1e-6
    assert np.max(np.abs(nu[:, 1])) < 1e-6
    assert eta[-1, 0] > 20.0 and abs(eta[-1, 1]) < 1e-6
    # The distance sailed is the integral of the surge speed.
    assert eta[-1, 0] == pytest.approx(np.trapezoid(u, t), rel=0.02)


def test_at_rest_without_thrust_stays_at_rest():
    v = usv.Vessel.preset("gunnerus")
    t, eta, nu = v.simulate(30.0, thrust_n=0.0)
    assert np.max(np.abs(eta)) < 1e-9
    assert np.max(np.abs(nu)) < 1e-9


def test_initial_state_and_current_are_used():
    v = usv.Vessel.preset("gunnerus")
    # Coasting from 3 m/s: the speed decays, never reverses.
    t, eta, nu = v.simulate(30.0, thrust_n=0.0, nu0=[3.0, 0, 0, 0, 0, 0], eta0=[10, 5, 0, 0, 0, 0])
    assert nu[0, 0] == pytest.approx(3.0) and eta[0, 0] == pytest.approx(10.0)
    assert 0.0 < nu[-1, 0] < 3.0
    assert np.all(np.diff(nu[:, 0]) <= 1e-9)
    # A current drifts the vessel at rest with it (0.5 m/s towards NED east).
    t, eta, nu = v.simulate(120.0, thrust_n=0.0, current_speed_m_s=0.5,
                            current_direction_rad=math.pi / 2)  # fmt: skip
    assert eta[-1, 1] > 10.0 and abs(eta[-1, 0]) < 0.2 * eta[-1, 1]


def test_simulate_bad_inputs():
    v = usv.Vessel.preset("gunnerus")
    with pytest.raises((ValueError, usv.InvalidInputError)) as e:
        v.simulate(10.0, thrust_n=[1.0, 2.0, 3.0])  # two thrusters
    assert "2" in str(e.value)
    with pytest.raises((ValueError, usv.InvalidInputError)):
        v.simulate(10.0, thrust_n=0.0, dt_s=0.0)
    with pytest.raises((ValueError, usv.InvalidInputError)):
        v.simulate(10.0, thrust_n=0.0, nu0=[0.0, 0.0])


def _assert_same(a, b, path="analysis"):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {set(a) ^ set(b)}"
        for k in a:
            _assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=1e-12, abs=1e-12), path
    else:
        assert a == b, path


def test_analyse_equals_the_cli(cli_analyse):
    ours = usv.Vessel.preset("gunnerus").analyse()
    cli = cli_analyse["gunnerus"]
    assert ours["top_speed_kn"] == pytest.approx(12.59, abs=0.01)
    assert ours["top_speed_m_s"] == pytest.approx(cli["top_speed_m_s"], rel=1e-12)
    assert ours["max_turn_rate_rad_s"] == pytest.approx(cli["max_turn_rate_rad_s"], rel=1e-12)
    _assert_same(cli, ours)


def test_analyse_of_a_heavier_vessel_file(cli_analyse, tmp_path):
    text = VESSEL_TOML.read_text()
    assert "mass_kg = 418000.0" in text
    path = tmp_path / "heavier.toml"
    path.write_text(text.replace("mass_kg = 418000.0", "mass_kg = 459800.0"))
    ours = usv.Vessel.from_toml(path).analyse()
    # 10 % more mass, same thrust and damping: the same top speed, slower acceleration.
    base = cli_analyse["gunnerus"]
    assert ours["top_speed_m_s"] == pytest.approx(base["top_speed_m_s"], rel=1e-3)
    assert ours["acceleration"]["max_accel_m_s2"] < base["acceleration"]["max_accel_m_s2"]


def test_pickle_round_trip():
    for name in usv.Vessel.presets():
        v = usv.Vessel.preset(name)
        back = pickle.loads(pickle.dumps(v))
        assert back == v and back.name == v.name
        assert back.to_toml() == v.to_toml()


def test_simulation_releases_the_gil():
    v = usv.Vessel.preset("gunnerus")
    total, gap = gil_gap(lambda: v.simulate(3000.0, thrust_n=20_000.0, dt_s=0.01, record_every=100))
    assert total > 0.05
    assert gap < 0.5 * total, f"this thread was blocked {gap:.3f} s of a {total:.3f} s simulation"

"""usv.LatticeSpec limits from the model: `[limits]` resolved on loading, and `check`."""

from __future__ import annotations

import pytest
import usv
from conftest import PRIMITIVES, THESIS_TOML, TINY_SPEC_TOML

LIMITS = '\n[limits]\nvessel = "gunnerus"\nfraction = {fraction}\n'
# The tiny spec's level with its curvature left to the model.
FROM_MODEL = TINY_SPEC_TOML.replace("max_curvature_1_m = 0.2\n", "") + LIMITS


def by_field(rows):
    return {r["field"]: r for r in rows}


def test_limits_resolve_to_the_fraction_of_the_model():
    spec = usv.LatticeSpec.from_toml_str(FROM_MODEL.format(fraction=0.8))
    level = spec.to_dict()["speeds"][0]
    rows = by_field(spec.check())
    curvature = rows["speeds[0].max_curvature_1_m"]
    assert curvature["limit"] == "curvature" and not curvature["exceeds"]
    assert level["max_curvature_1_m"] == pytest.approx(0.8 * curvature["model"], rel=1e-12)
    assert curvature["ratio"] == pytest.approx(0.8, rel=1e-12)
    rate = rows["speeds[0].max_curvature_rate_1_m2"]
    assert level["max_curvature_rate_1_m2"] == pytest.approx(0.8 * rate["model"], rel=1e-12)
    # the keywords form resolves too, and the stored form needs no vessel any more
    assert usv.LatticeSpec(**spec.to_dict()) == spec
    assert usv.LatticeSpec.from_toml_str(spec.to_toml()) == spec


def test_check_flags_what_exceeds_the_model():
    thesis = usv.LatticeSpec.from_toml(THESIS_TOML)
    for vessel in (None, "gunnerus", usv.Vessel.preset("gunnerus")):
        rows = thesis.check(vessel)
        flagged = [r["field"] for r in rows if r["exceeds"]]
        assert flagged == ["speeds[0].max_curvature_1_m", "speeds[0].max_curvature_rate_1_m2"]
        assert by_field(rows)["speeds[0].max_curvature_rate_1_m2"]["spec"] is None
    gunnerus = usv.LatticeSpec.from_toml(PRIMITIVES / "gunnerus.toml")
    assert not any(r["exceeds"] for r in gunnerus.check())


@pytest.mark.parametrize("fraction", ["nan", "0.0", "-0.5", "1.5", "inf"])
def test_bad_fractions_name_the_field(fraction):
    with pytest.raises(usv.UsvError, match=r"limits\.fraction"):
        usv.LatticeSpec.from_toml_str(FROM_MODEL.format(fraction=fraction))


def test_bad_vessels_name_the_field(tmp_path):
    with pytest.raises(usv.UsvError, match=r"limits\.vessel.*dinghy"):
        usv.LatticeSpec.from_toml_str(
            FROM_MODEL.format(fraction=0.8).replace('"gunnerus"', '"dinghy"')
        )
    broken = tmp_path / "broken.toml"
    broken.write_text("this is [not a vessel")
    spec = tmp_path / "spec.toml"
    spec.write_text(FROM_MODEL.format(fraction=0.8).replace('"gunnerus"', '"broken.toml"'))
    with pytest.raises(usv.UsvError, match=r"limits\.vessel"):
        usv.LatticeSpec.from_toml(spec)
    with pytest.raises(usv.InvalidInputError, match="dinghy"):
        usv.LatticeSpec.from_toml(THESIS_TOML).check("dinghy")

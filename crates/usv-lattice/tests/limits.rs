//! Limits from the model: a spec's `[limits]` resolved against the model analysis, and the
//! check of a spec's limits against the model.

use std::path::{Path, PathBuf};

use usv_dynamics::analysis::{Analysis, AnalysisConfig, analyse};
use usv_dynamics::model::Model;
use usv_dynamics::vessel::{Vessel, VesselError};
use usv_lattice::lattice::{LatticeSpec, Limit, SpecError};

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../primitives/{name}"))
}

const SPEC: &str = r#"
name = "from-model"
resolution_m = 5.0
headings = "uniform8"
heading_changes = [-1, 0, 1]

[limits]
vessel = "gunnerus"
fraction = 0.8

[[speeds]]
speed_m_s = 0.0

[[speeds]]
speed_m_s = 2.0
limits_fraction = 0.9

[[speeds]]
speed_m_s = 4.5
max_accel_m_s2 = 0.05

[footprint]
polygon_m = [[15.0, 0.0], [-15.0, 4.0], [-15.0, -4.0]]
"#;

fn gunnerus_analysis() -> Analysis {
    analyse(
        &Model::new(Vessel::gunnerus()).unwrap(),
        &AnalysisConfig::default(),
    )
}

/// Linear interpolation in the analysis table, written out here rather than through
/// `LatticeLimits`, so that the test does not share the code it checks.
fn table_at(a: &Analysis, v: f64, f: impl Fn(usize) -> Option<f64>) -> f64 {
    let rows = &a.lattice_limits.per_speed;
    let i = rows.iter().position(|r| r.speed_m_s >= v).unwrap();
    let (lo, hi) = (i - 1, i);
    let w = (v - rows[lo].speed_m_s) / (rows[hi].speed_m_s - rows[lo].speed_m_s);
    (1.0 - w) * f(lo).unwrap() + w * f(hi).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

#[test]
fn resolving_takes_the_fraction_of_the_models_figures() {
    let spec = LatticeSpec::from_toml_str(SPEC).unwrap();
    let a = gunnerus_analysis();
    let rows = &a.lattice_limits.per_speed;
    let kappa = |v| table_at(&a, v, |i| Some(rows[i].max_curvature_1_m));
    let rate = |v| table_at(&a, v, |i| rows[i].max_curvature_rate_1_m2);
    let accel = |v| {
        let up = table_at(&a, v, |i| Some(rows[i].max_accel_m_s2));
        let down = table_at(&a, v, |i| Some(rows[i].max_decel_m_s2));
        up.min(down)
    };

    // speed 0: the turn on the spot and the acceleration from rest (the row at v = 0)
    let rest = &spec.speeds[0];
    assert!(close(
        rest.turn_rate_rad_s.unwrap(),
        0.8 * a.turn_on_the_spot.turn_rate_rad_s
    ));
    assert!(close(
        rest.max_accel_m_s2.unwrap(),
        0.8 * rows[0].max_accel_m_s2.min(rows[0].max_decel_m_s2)
    ));
    // 2 m/s at its own fraction, 0.9
    let l = &spec.speeds[1];
    assert!(close(l.max_curvature_1_m, 0.9 * kappa(2.0)));
    assert!(close(l.max_curvature_rate_1_m2.unwrap(), 0.9 * rate(2.0)));
    assert!(close(l.max_accel_m_s2.unwrap(), 0.9 * accel(2.0)));
    // 4.5 m/s at 0.8, its stated acceleration kept
    let l = &spec.speeds[2];
    assert!(close(l.max_curvature_1_m, 0.8 * kappa(4.5)));
    assert!(close(l.max_curvature_rate_1_m2.unwrap(), 0.8 * rate(4.5)));
    assert_eq!(l.max_accel_m_s2, Some(0.05));

    // the figures are what `usv analyse` prints for the Gunnerus (README): a sanity anchor
    assert!((kappa(2.0) - 0.027).abs() < 0.001 && (kappa(4.5) - 0.0122).abs() < 0.0005);
}

#[test]
fn a_resolved_spec_stores_its_numbers_and_loads_without_the_vessel() {
    let spec = LatticeSpec::from_toml_str(SPEC).unwrap();
    let text = spec.to_toml_string();
    assert!(text.contains("[limits]") && text.contains("max_curvature_1_m"));
    // the vessel it names is gone: nothing is left to fill, so nothing loads it
    let moved = text.replace("vessel = \"gunnerus\"", "vessel = \"no/such/vessel.toml\"");
    let again = LatticeSpec::from_toml_str(&moved).unwrap();
    assert_eq!(again.speeds, spec.speeds);
    // an unresolved spec does not validate
    let mut raw: LatticeSpec = toml::from_str(SPEC).unwrap();
    assert!(
        matches!(raw.validate(), Err(SpecError::InvalidField { field, .. }) if field == "limits")
    );
    raw.resolve_limits_with_vessel(&Vessel::gunnerus()).unwrap();
    assert_eq!(raw, spec);
}

#[test]
fn a_vessel_file_is_relative_to_the_spec_file() {
    let dir = std::env::temp_dir().join(format!("usv-limits-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("vessels")).unwrap();
    // a Gunnerus with 70 % of the thrust: lower limits than the preset's
    let mut vessel = Vessel::gunnerus();
    vessel.name = "weak".into();
    for t in &mut vessel.thrusters {
        t.max_thrust_n *= 0.7;
        t.min_thrust_n *= 0.7;
        t.thrust_rate_n_s *= 0.7;
    }
    std::fs::write(dir.join("vessels/weak.toml"), vessel.to_toml_string()).unwrap();
    let spec_path = dir.join("spec.toml");
    std::fs::write(
        &spec_path,
        SPEC.replace("\"gunnerus\"", "\"vessels/weak.toml\""),
    )
    .unwrap();
    let weak = LatticeSpec::from_toml_file(&spec_path).unwrap();
    let preset = LatticeSpec::from_toml_str(SPEC).unwrap();
    assert!(weak.speeds[0].max_accel_m_s2 < preset.speeds[0].max_accel_m_s2);
    // checked against the vessel its [limits] names: the resolved limits are within, the
    // stated 0.05 m/s² at 4.5 m/s is not (the weaker vessel reaches 0.03 there)
    let own = weak.check_vessel(None, &dir).unwrap();
    assert_eq!(own.name, "weak");
    let check = weak.check_limits_against(&own).unwrap();
    let flagged: Vec<&str> = check.exceeding().map(|c| c.field.as_str()).collect();
    assert_eq!(flagged, ["speeds[2].max_accel_m_s2"], "{check}");
    // the preset's limits exceed the weaker vessel's model
    let check = preset.check_limits_against(&own).unwrap();
    assert!(check.exceeds());
    assert!(
        check
            .exceeding()
            .any(|c| c.field == "speeds[0].max_accel_m_s2")
    );

    // a vessel file that does not parse: a typed error naming the field and the file
    std::fs::write(dir.join("vessels/weak.toml"), "hull = 3").unwrap();
    match LatticeSpec::from_toml_file(&spec_path) {
        Err(SpecError::Vessel { field, source, .. }) => {
            assert_eq!(field, "limits.vessel");
            assert!(
                matches!(
                    source,
                    VesselError::Parse { .. } | VesselError::MissingField { .. }
                ),
                "{source:?}"
            );
        }
        other => panic!("expected a vessel error, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_limits_are_typed_errors_naming_the_field() {
    let field_of = |text: &str| match LatticeSpec::from_toml_str(text) {
        Err(SpecError::InvalidField { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    };
    for bad in ["nan", "0.0", "-0.5", "1.5", "inf"] {
        let text = SPEC.replace("fraction = 0.8", &format!("fraction = {bad}"));
        assert_eq!(field_of(&text), "limits.fraction", "{bad}");
        let text = SPEC.replace("limits_fraction = 0.9", &format!("limits_fraction = {bad}"));
        assert_eq!(field_of(&text), "speeds[1].limits_fraction", "{bad}");
    }
    // a level fraction without [limits]
    let text = SPEC.replace("[limits]\nvessel = \"gunnerus\"\nfraction = 0.8\n", "");
    assert_eq!(field_of(&text), "speeds[1].limits_fraction");
    // astern, or beyond the top speed, the analysis has no figures to fill in
    for v in ["-1.0", "7.0"] {
        let text = SPEC.replace("speed_m_s = 4.5", &format!("speed_m_s = {v}"));
        assert_eq!(field_of(&text), "speeds[2].speed_m_s", "{v}");
    }
    // an unknown vessel
    match LatticeSpec::from_toml_str(&SPEC.replace("\"gunnerus\"", "\"dinghy\"")) {
        Err(SpecError::Vessel {
            field,
            vessel,
            source,
        }) => {
            assert_eq!(
                (field.as_str(), vessel.as_str()),
                ("limits.vessel", "dinghy")
            );
            assert!(matches!(source, VesselError::UnknownVessel { .. }));
        }
        other => panic!("expected a vessel error, got {other:?}"),
    }
    // a missing vessel file
    let text = SPEC.replace("\"gunnerus\"", "\"no/such/vessel.toml\"");
    assert!(matches!(
        LatticeSpec::from_toml_str(&text),
        Err(SpecError::Vessel {
            source: VesselError::Io { .. },
            ..
        })
    ));
}

#[test]
fn the_check_flags_a_limit_above_the_model_and_names_it() {
    let spec = LatticeSpec::from_toml_str(SPEC).unwrap();
    let check = spec.check_limits_against(&Vessel::gunnerus()).unwrap();
    assert!(!check.exceeds(), "{check}");
    // resolved at 0.8 / 0.9: the ratios are the fractions
    let ratio = |field: &str| {
        check
            .checks
            .iter()
            .find(|c| c.field == field)
            .and_then(|c| c.ratio)
            .unwrap()
    };
    assert!((ratio("speeds[0].turn_rate_rad_s") - 0.8).abs() < 1e-12);
    assert!((ratio("speeds[1].max_curvature_1_m") - 0.9).abs() < 1e-12);

    // 10 % above the model at 2 m/s
    let a = gunnerus_analysis();
    let over = 1.1 * a.lattice_limits.max_curvature_at(2.0);
    let text = SPEC.replace(
        "limits_fraction = 0.9",
        &format!("max_curvature_1_m = {over}"),
    );
    let check = LatticeSpec::from_toml_str(&text)
        .unwrap()
        .check_limits_against(&Vessel::gunnerus())
        .unwrap();
    let flagged: Vec<_> = check.exceeding().collect();
    assert_eq!(flagged.len(), 1, "{check}");
    assert_eq!((flagged[0].level, flagged[0].limit), (1, Limit::Curvature));
    assert_eq!(flagged[0].field, "speeds[1].max_curvature_1_m");
    assert!((flagged[0].ratio.unwrap() - 1.1).abs() < 1e-9);
    assert!(check.to_string().contains("EXCEEDS"));
}

#[test]
fn the_shipped_specs_against_the_gunnerus_model() {
    let vessel = Vessel::gunnerus();
    // the Gunnerus spec is within the model
    let gunnerus = LatticeSpec::from_toml_file(&shipped("gunnerus.toml")).unwrap();
    let check = gunnerus.check_limits_against(&vessel).unwrap();
    assert!(!check.exceeds(), "{check}");
    assert_eq!(check.checks.len(), 2 + 4 + 4);
    // the thesis spec (its own small vessel, 0.2 1/m at 1.5 m/s and dκ/ds unbounded) is not
    // the Gunnerus: exactly its curvature and curvature rate exceed the Gunnerus model
    let thesis = LatticeSpec::from_toml_file(&shipped("thesis.toml")).unwrap();
    let check = thesis.check_limits_against(&vessel).unwrap();
    let flagged: Vec<&str> = check.exceeding().map(|c| c.field.as_str()).collect();
    assert_eq!(
        flagged,
        [
            "speeds[0].max_curvature_1_m",
            "speeds[0].max_curvature_rate_1_m2"
        ],
        "{check}"
    );
}

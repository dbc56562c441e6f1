//! A sample of the seaworthiness suite (the full suite: `cargo run --release -p usv-engine
//! --example seaworthiness`): two seeded cases on the bundled crossing, calm and in wind
//! plus current. In calm water the suite's requirements (no contact, inside the margin,
//! RMS < 1 m, arrival within 10 %) hold for 44 of its 60 cases with the shipped set, and
//! for both of this sample's: the test asserts that. In wind plus current they do not hold
//! yet (issue #10 stays open); there the sample checks the draw and the consistency of the
//! measures the suite's judgement rests on.

use usv_engine::bundled;
use usv_engine::dynamics::{Model, Vessel};
use usv_engine::seaworthiness::{SuiteOptions, draw_cases, sail_cases};

#[test]
fn sample_of_the_suite_is_drawn_deterministically_and_measured_consistently() {
    let s = bundled::crossing().unwrap();
    let maps = vec![("limfjord_crossing".to_string(), s.map)];
    let options = SuiteOptions {
        cases_per_map: 2,
        ..SuiteOptions::default()
    };
    let cases = draw_cases(&maps, &s.primitives, &options).unwrap();
    assert_eq!(cases.cases.len(), 2);
    assert_eq!(cases, draw_cases(&maps, &s.primitives, &options).unwrap());
    for c in &cases.cases {
        assert!((c.start.x_m - c.goal.x_m).hypot(c.start.y_m - c.goal.y_m) >= 150.0);
    }
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let rows = sail_cases(&model, &maps, &s.primitives, &cases, &options).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let m = &r.metrics;
        assert!(m.cross_track_rms_m.is_finite() && m.cross_track_max_m >= m.cross_track_rms_m);
        assert!(m.min_clearance_m >= 0.0 && m.min_clearance_m <= 50.0);
        // a contact is a zero clearance, and the verdict follows the measures
        assert_eq!(m.collisions > 0, m.min_clearance_m == 0.0, "{r:?}");
        assert_eq!(m.left_margin, m.cross_track_max_m > m.margin_m);
        if r.passed {
            assert!(m.arrived && m.collisions == 0 && m.cross_track_rms_m < 1.0);
        }
        if r.condition == "calm" {
            assert!(r.passed, "a calm case of the sample fails the suite: {r:?}");
        }
    }
}

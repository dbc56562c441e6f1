//! The checks of the JSON readers and writers: plan files, plan reports, scenarios.

use std::path::Path;

use arbitrary::{Result as ArbResult, Unstructured};

use crate::files::Scenario;
use crate::output::PlanReport;
use crate::planner::{MapPose, PathStep};

/// Plan JSON text (`usv plan --json`, what `usv follow` reads): parse; a report that
/// parses yields its path or a typed error, and is written and parses back equal.
pub fn plan_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz-plan.json");
    let Ok(report) = PlanReport::parse(&text, path) else {
        return;
    };
    let _ = report.planned_path(path);
    let written = report.json();
    let back = PlanReport::parse(&written, path).expect("a written plan report parses");
    assert_eq!(back, report, "parse(write(report)) != report");
}

fn finite(u: &mut Unstructured) -> ArbResult<f64> {
    let v = f64::from_bits(u.arbitrary()?);
    Ok(if v.is_finite() { v } else { 0.5 })
}

fn pose(u: &mut Unstructured) -> ArbResult<MapPose> {
    Ok(MapPose {
        x_m: finite(u)?,
        y_m: finite(u)?,
        heading_rad: finite(u)?,
        speed_m_s: finite(u)?,
    })
}

fn opt<T>(
    u: &mut Unstructured,
    f: impl FnOnce(&mut Unstructured) -> ArbResult<T>,
) -> ArbResult<Option<T>> {
    Ok(if u.arbitrary()? { Some(f(u)?) } else { None })
}

/// A plan report with arbitrary finite numbers and strings.
fn build_report(u: &mut Unstructured) -> ArbResult<PlanReport> {
    let steps = (0..u.int_in_range(0..=4)?)
        .map(|_| {
            Ok(PathStep {
                primitive: u.arbitrary()?,
                start: pose(u)?,
                start_t_s: finite(u)?,
                duration_s: finite(u)?,
                length_m: finite(u)?,
            })
        })
        .collect::<ArbResult<_>>()?;
    let poses = (0..u.int_in_range(0..=8)?)
        .map(|_| {
            let mut p = [0.0; 6];
            for v in &mut p {
                *v = finite(u)?;
            }
            Ok(p)
        })
        .collect::<ArbResult<_>>()?;
    Ok(PlanReport {
        found: u.arbitrary()?,
        error: u.arbitrary()?,
        start: pose(u)?,
        goal: pose(u)?,
        cost: opt(u, finite)?,
        duration_s: opt(u, finite)?,
        length_m: opt(u, finite)?,
        expansions: u.arbitrary()?,
        planning_time_s: opt(u, finite)?,
        states_stored: u.arbitrary()?,
        search_memory_bytes: u.arbitrary()?,
        epsilon_bound: opt(u, finite)?,
        start_snap_m: opt(u, |u| Ok([finite(u)?, finite(u)?]))?,
        goal_snap_m: opt(u, |u| Ok([finite(u)?, finite(u)?]))?,
        steps,
        poses,
        traffic: None,
    })
}

/// Structure-aware plan JSON: a report built from the bytes (any finite number, any
/// string) is written and parses back bit for bit equal: `read(write(x)) == x`.
pub fn plan_json_write(data: &[u8]) {
    let Ok(report) = build_report(&mut Unstructured::new(data)) else {
        return;
    };
    let written = report.json();
    let back = PlanReport::parse(&written, Path::new("fuzz-plan.json"))
        .unwrap_or_else(|e| panic!("written plan report does not parse: {e}\n{written}"));
    assert_eq!(back, report, "parse(write(report)) != report:\n{written}");
}

/// Scenario JSON: parse (a typed error or finite poses).
pub fn scenario_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Scenario::parse(&text, Path::new("fuzz.scenario.json")) {
        for p in [s.start, s.goal] {
            assert!(p.x_m.is_finite() && p.y_m.is_finite() && p.heading_rad.is_finite());
        }
    }
}

/// Traffic JSON (`docs/traffic-format.md`), read as a file and as the plain values the
/// faces hand over (`Traffic::from_api_value`, which also takes `"NaN"` and `"inf"`): a
/// typed error, or targets whose ground-truth states over the first hour are finite; and
/// what it reads, written back (`Traffic::to_json`), reads again as the same motion.
pub fn traffic_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(traffic) = crate::traffic::Traffic::parse(text, Path::new("fuzz.json")) {
        assert_finite_states(&traffic);
        let again = crate::traffic::Traffic::parse(&traffic.to_json(), Path::new("again.json"))
            .expect("the traffic written reads back");
        assert_same_motion(&traffic, &again);
    }
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(text)
        && let Ok(traffic) = crate::traffic::Traffic::from_api_value(&value)
    {
        assert_finite_states(&traffic);
    }
}

/// The same targets and options, the targets at the same places over the first minute (courses pass through
/// compass degrees: equal to within rounding).
fn assert_same_motion(a: &crate::traffic::Traffic, b: &crate::traffic::Traffic) {
    assert_eq!(a.ids(), b.ids());
    assert_eq!(a.options, b.options);
    for (p, q) in a.targets.iter().zip(&b.targets) {
        assert_eq!((p.length_m, p.beam_m), (q.length_m, q.beam_m));
        for t_s in [0.0, 60.0] {
            let (s, r) = (p.state_at(t_s), q.state_at(t_s));
            let tolerance = 1e-9 * (1.0 + s.x_m.abs().max(s.y_m.abs()) + 50.0 * t_s);
            assert!(
                (s.x_m - r.x_m).abs() <= tolerance && (s.y_m - r.y_m).abs() <= tolerance,
                "target {} at {t_s} s: {s:?} read back as {r:?}",
                p.id
            );
        }
    }
}

fn assert_finite_states(traffic: &crate::traffic::Traffic) {
    for target in &traffic.targets {
        for t_s in [0.0, 1.0, 60.0, 3600.0] {
            let s = target.state_at(t_s);
            assert!(
                [s.x_m, s.y_m, s.course_rad, s.speed_m_s]
                    .iter()
                    .all(|v| v.is_finite()),
                "target {} at {t_s} s: {s:?}",
                target.id
            );
        }
    }
}

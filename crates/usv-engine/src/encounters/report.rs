//! The suite from a folder of case files, and its table (markdown, CSV), for both faces.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use usv_dynamics::model::Model;
use usv_dynamics::vessel::Vessel;
use usv_lattice::cancel::Cancel;
use usv_lattice::map::{LoadOptions, OccupancyMap};
use usv_lattice::primitive::PrimitiveSet;

use crate::encounters::case::Case;
use crate::encounters::suite::{CasePlanner, CaseResult, SuiteOptions, run_suite};
use crate::error::{Error, Result};
use crate::planner::Planner;

/// Runs every case of `dir` (`*.json`, by name) with `set` on each case's map (one planner
/// per map), sailing the Gunnerus model in closed loop if `options` asks; its cancel flag
/// stops the reading of a map and the preparation of a planner too.
pub fn run_dir(
    dir: &Path,
    set: &PrimitiveSet,
    case_planner: &dyn CasePlanner,
    options: &SuiteOptions,
) -> Result<Vec<CaseResult>> {
    options.check_cancel()?;
    let cases = Case::load_dir(dir)?;
    let flag = options.cancel.as_deref();
    let planners: Mutex<BTreeMap<PathBuf, Arc<Planner>>> = Mutex::new(BTreeMap::new());
    let planner_for = |case: &Case| -> Result<Arc<Planner>> {
        let mut planners = planners.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(p) = planners.get(&case.map_path) {
            return Ok(Arc::clone(p));
        }
        let load = LoadOptions {
            cancel: Cancel::new(flag),
            ..LoadOptions::default()
        };
        let map = OccupancyMap::load_ros_yaml_with(&case.map_path, &load)?;
        let p = Planner::new_cancellable(map, set.clone(), &options.planner_options, flag)?;
        let p = Arc::new(p);
        planners.insert(case.map_path.clone(), Arc::clone(&p));
        Ok(p)
    };
    let model = Model::new(Vessel::gunnerus()).map_err(Error::from)?;
    run_suite(&cases, &planner_for, case_planner, &model, options)
}

fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".to_string()
    }
}

/// The table in markdown: per case collisions, min CPA, time to CPA, compliance score,
/// overhead, planning time, and the closed loop's collisions and min CPA.
///
/// ```
/// let table = usv_engine::encounters::markdown(&[]);
/// assert!(table.starts_with("| case |"));
/// ```
pub fn markdown(rows: &[CaseResult]) -> String {
    let mut out = String::from(
        "| case | targets (duty) | collisions | min CPA m | t CPA s | compliance | overhead % | planning ms | closed loop: collisions | min CPA m | replans |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let (cc, ccpa, rp) = match &r.closed_loop {
            Some(c) => (
                c.collisions.to_string(),
                num(c.min_cpa_m, 1),
                format!("{}/{}", c.replans, c.replans_tried),
            ),
            None => ("–".into(), "–".into(), "–".into()),
        };
        let collisions = if r.found {
            match r.braking_s {
                // the planner's fallback, said as such
                Some(t) => format!("{} (brakes ahead {t:.0} s first)", r.collisions),
                None => r.collisions.to_string(),
            }
        } else {
            format!("no plan: {}", r.error.as_deref().unwrap_or(""))
        };
        out.push_str(&format!(
            "| {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.case,
            r.targets,
            r.duties.join(", "),
            collisions,
            num(r.min_cpa_m, 1),
            num(r.time_to_cpa_s, 1),
            num(r.compliance_score, 2),
            num(100.0 * r.overhead, 1),
            num(1e3 * r.planning_time_s, 1),
            cc,
            ccpa,
            rp,
        ));
    }
    out
}

/// The table as CSV (one header line; empty fields where there is no value).
pub fn csv(rows: &[CaseResult]) -> String {
    let f = |x: f64| {
        if x.is_finite() {
            format!("{x}")
        } else {
            String::new()
        }
    };
    let mut out = String::from(
        "case,planner,targets,duties,found,collisions,min_cpa_m,time_to_cpa_s,compliance_score,duration_s,static_duration_s,overhead,planning_time_s,closed_loop_collisions,closed_loop_min_cpa_m,closed_loop_compliance_score,closed_loop_replans\n",
    );
    for r in rows {
        let (cc, ccpa, cs, rp) = match &r.closed_loop {
            Some(c) => (
                c.collisions.to_string(),
                f(c.min_cpa_m),
                f(c.compliance_score),
                c.replans.to_string(),
            ),
            None => Default::default(),
        };
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.case,
            r.planner.replace(',', ";"),
            r.targets,
            r.duties.join(" "),
            r.found,
            r.collisions,
            f(r.min_cpa_m),
            f(r.time_to_cpa_s),
            f(r.compliance_score),
            f(r.duration_s),
            f(r.static_duration_s),
            f(r.overhead),
            f(r.planning_time_s),
            cc,
            ccpa,
            cs,
            rp,
        ));
    }
    out
}

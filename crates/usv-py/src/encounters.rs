//! `usv.encounters`: the encounter suite, rows as dicts.

use std::path::PathBuf;

use pyo3::prelude::*;

use usv_engine::encounters::{
    self as suite, AmongTraffic, CasePlanner, IgnoreTraffic, SuiteOptions,
};
use usv_engine::{PlanOptions, bundled};

use crate::errors::to_py;
use crate::primitives::PyPrimitiveSet;
use crate::run::interruptible;

/// Runs the encounter suite of a folder of case files; one dict per case (the CLI's
/// `usv encounters --json` rows: collisions, min_cpa_m, time_to_cpa_s, compliance_score,
/// overhead, planning_time_s, braking_s, closed_loop, metrics per target). With `mcap_dir`, each
/// case's Foxglove logs with the targets are written there (`<case>.plan.mcap`, and with
/// `closed_loop` `<case>.closed_loop.mcap`; existing ones only with `overwrite`).
#[pyfunction]
#[pyo3(signature = (cases, *, primitives = None, closed_loop = false, replan_period_s = 5.0, baseline = false, mcap_dir = None, overwrite = false))]
#[allow(clippy::too_many_arguments)]
pub fn encounters(
    py: Python<'_>,
    cases: PathBuf,
    primitives: Option<PyRef<'_, PyPrimitiveSet>>,
    closed_loop: bool,
    replan_period_s: f64,
    baseline: bool,
    mcap_dir: Option<PathBuf>,
    overwrite: bool,
) -> PyResult<Vec<Py<PyAny>>> {
    let options = SuiteOptions {
        closed_loop,
        replan_period_s,
        mcap_dir,
        replace: overwrite,
        ..SuiteOptions::default()
    };
    // checked before the primitives load and the cases run
    options.validate().map_err(to_py)?;
    let set = match primitives {
        Some(p) => (*p.set).clone(),
        None => bundled::gunnerus_primitives().map_err(to_py)?,
    };
    // Without the GIL, and Ctrl-C stops the suite (its maps, planners, plans and sails).
    let rows = interruptible(py, move |cancel| {
        let plan = PlanOptions {
            cancel: Some(cancel.clone()),
            ..PlanOptions::default()
        };
        let among = AmongTraffic {
            options: plan.clone(),
        };
        let blind = IgnoreTraffic { options: plan };
        let planner: &dyn CasePlanner = if baseline { &blind } else { &among };
        let options = SuiteOptions {
            cancel: Some(cancel),
            ..options
        };
        suite::run_dir(&cases, &set, planner, &options)
    })?
    .map_err(to_py)?;
    let json = py.import("json")?;
    rows.iter()
        .map(|r| {
            let text = serde_json::to_string(r).unwrap_or_default();
            Ok(json.call_method1("loads", (text,))?.unbind())
        })
        .collect()
}

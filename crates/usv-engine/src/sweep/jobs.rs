//! Expanding a sweep file into its jobs: maps × primitive sets × start/goal pairs, and the
//! conditions of the environment grid each plan is sailed in.

use super::*;

/// The environment grid's conditions: (wind speed, from °), (current speed, to °); a zero
/// speed is taken at its first direction only.
pub(super) fn conditions(grid: Option<&EnvironmentGrid>) -> Vec<((f64, f64), (f64, f64))> {
    let Some(g) = grid else {
        return vec![((0.0, 0.0), (0.0, 0.0))];
    };
    let pairs = |speeds: &[f64], dirs: &[f64]| -> Vec<(f64, f64)> {
        let first = dirs.first().copied().unwrap_or(0.0);
        speeds
            .iter()
            .flat_map(|&s| {
                if s == 0.0 {
                    vec![(s, first)]
                } else {
                    dirs.iter().map(|&d| (s, d)).collect()
                }
            })
            .collect()
    };
    let winds = pairs(&g.wind_m_s, &g.wind_from_deg);
    let currents = pairs(&g.current_m_s, &g.current_to_deg);
    winds
        .iter()
        .flat_map(|&w| currents.iter().map(move |&c| (w, c)))
        .collect()
}

/// The jobs of `spec` on `inputs`; `cancel` is polled while the random pairs are drawn
/// (once a row of each map's distance field).
pub(super) fn expand_jobs(
    spec: &SweepSpec,
    inputs: &SweepInputs,
    path: &Path,
    cancel: Cancel<'_>,
) -> Result<Vec<Job>> {
    let mut per_map: Vec<Vec<(MapPose, MapPose)>> = vec![Vec::new(); inputs.maps.len()];
    for (i, p) in spec.scenarios.pairs.iter().enumerate() {
        let m = inputs
            .maps
            .iter()
            .position(|(n, _)| *n == p.map)
            .ok_or_else(|| {
                spec_error(
                    path,
                    format!("[[scenarios.pairs]] {}: no map `{}`", i + 1, p.map),
                )
            })?;
        let pose = |[x, y, h]: [f64; 3], what: &str| {
            if [x, y, h].iter().all(|v| v.is_finite()) {
                Ok(MapPose::at_rest(x, y, h.to_radians()))
            } else {
                Err(spec_error(
                    path,
                    format!("[[scenarios.pairs]] {}: `{what}` must be finite", i + 1),
                ))
            }
        };
        per_map[m].push((pose(p.start, "start")?, pose(p.goal, "goal")?));
    }
    if let Some(r) = &spec.scenarios.random {
        for (field, v) in [
            ("clearance_m", r.clearance_m),
            ("separation_m", r.separation_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(spec_error(
                    path,
                    format!("[scenarios.random] {field} = {v}: must be finite and ≥ 0"),
                ));
            }
        }
        if r.pairs_per_map > crate::compare::MAX_PAIRS {
            return Err(spec_error(
                path,
                format!(
                    "[scenarios.random] pairs_per_map = {}: at most {}",
                    r.pairs_per_map,
                    crate::compare::MAX_PAIRS
                ),
            ));
        }
        for (m, (name, map)) in inputs.maps.iter().enumerate() {
            let seed = map_seed(spec.seed, name);
            let pairs = sample_pairs_cancellable(
                map,
                r.pairs_per_map,
                seed,
                r.clearance_m,
                r.separation_m,
                cancel,
            )
            .map_err(|_| Error::Cancelled {
                during: inputs::LOADING_THE_SWEEP,
            })?;
            per_map[m].extend(pairs.into_iter().map(|p| (p.start, p.goal)));
        }
    }
    let mut jobs = Vec::new();
    for (m, pairs) in per_map.iter().enumerate() {
        for s in 0..inputs.sets.len() {
            for (case, &(start, goal)) in pairs.iter().enumerate() {
                jobs.push(Job {
                    map: m,
                    set: s,
                    case,
                    start,
                    goal,
                });
            }
        }
    }
    if jobs.is_empty() {
        return Err(spec_error(
            path,
            "no runs: give [[scenarios.pairs]] or [scenarios.random] (with pairs that fit the maps)".into(),
        ));
    }
    // run ids sort as the table does: by name, then case
    let mut keyed: Vec<(String, Job)> = jobs
        .into_iter()
        .map(|j| {
            (
                format!(
                    "{}/{}/{:05}",
                    inputs.maps[j.map].0, inputs.sets[j.set].0, j.case
                ),
                j,
            )
        })
        .collect();
    keyed.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(keyed.into_iter().map(|(_, j)| j).collect())
}

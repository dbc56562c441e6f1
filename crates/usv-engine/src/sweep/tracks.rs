//! A run of a sweep done again to draw it: the path planned and, for a sailed run, the
//! track sailed (the table records metrics only; a run is deterministic, so planning it
//! again with the sweep's own planner and options gives its path).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::error::{Error, ErrorKind, Field, Result};
use crate::follow::{environment_from_compass, sail_planned};
use crate::planner::PlannedPath;

use super::Sweep;

/// What [`Sweep::run_track`] gives: map-frame positions (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct RunTrack {
    /// The map's name (as in the table's `map` column).
    pub map: String,
    /// The planned path's poses, `[x_m, y_m]`.
    pub planned: Vec<[f64; 2]>,
    /// The positions sailed, for a run with a vessel and a controller.
    pub sailed: Option<Vec<[f64; 2]>>,
}

impl Sweep {
    /// Plans (and, for a sailed run, sails) the run `run_id` of this sweep again: its path
    /// and track, or the error the run's row records.
    ///
    /// ```
    /// let sweep = usv_engine::sweep::Sweep::parse(
    ///     "seed = 3\n[[map]]\nbundled = \"canal\"\n[scenarios.random]\npairs_per_map = 1\n",
    ///     "s.toml".as_ref(),
    /// ).unwrap();
    /// let id = sweep.run_ids(0).remove(0);
    /// let track = sweep.run_track(&id).unwrap();
    /// assert!(track.planned.len() > 2 && track.sailed.is_none());
    /// ```
    pub fn run_track(&self, run_id: &str) -> Result<RunTrack> {
        self.run_track_cancellable(run_id, None)
    }

    /// As [`Self::run_track`], stopping with the cancelled error once `cancel` is raised
    /// by another thread: in the planner's preparation (if no run built it yet), the
    /// search and the sail.
    ///
    /// ```
    /// use std::sync::{Arc, atomic::AtomicBool};
    /// let sweep = usv_engine::sweep::Sweep::parse(
    ///     "seed = 3\n[[map]]\nbundled = \"canal\"\n[scenarios.random]\npairs_per_map = 1\n",
    ///     "s.toml".as_ref(),
    /// ).unwrap();
    /// let id = sweep.run_ids(0).remove(0);
    /// let raised = Arc::new(AtomicBool::new(true));
    /// let e = sweep.run_track_cancellable(&id, Some(&raised)).unwrap_err();
    /// assert_eq!(e.kind(), usv_engine::ErrorKind::Cancelled);
    /// ```
    pub fn run_track_cancellable(
        &self,
        run_id: &str,
        cancel: Option<&Arc<AtomicBool>>,
    ) -> Result<RunTrack> {
        let (job, sail) = (0..self.jobs.len())
            .find_map(|j| {
                let ids = self.run_ids(j);
                let k = ids.iter().position(|id| id == run_id)?;
                Some((j, (!self.sails.is_empty()).then_some(k)))
            })
            .ok_or_else(|| Error::InvalidValue {
                field: Field::SweepJob,
                value: run_id.to_string(),
                reason: "no run of this sweep has this id",
            })?;
        let j = &self.jobs[job];
        let planner = self
            .planner(j, cancel)
            .map_err(|(kind, message)| match kind {
                ErrorKind::Cancelled => Error::Cancelled {
                    during: "preparing the planner",
                },
                _ => spec_error_of(message),
            })?;
        let plan_options = crate::PlanOptions {
            cancel: cancel.cloned(),
            ..self.plan_options.clone()
        };
        let plan: PlannedPath = planner.plan(&j.start, &j.goal, &plan_options)?;
        let xy = |x: f64, y: f64| [x, y];
        let planned = plan.poses.iter().map(|p| xy(p.x_m, p.y_m)).collect();
        let sailed = match sail {
            None => None,
            Some(k) => {
                let s = &self.sails[k];
                let model = self.models[s.vessel]
                    .as_ref()
                    .map_err(|m| spec_error_of(m.clone()))?;
                let mut options = self.follow_options.clone().unwrap_or_default();
                options.cancel = cancel.cloned();
                options.follower = s.controller.config(&self.inputs.vessels[s.vessel].1);
                options.environment = environment_from_compass(Some(s.wind), Some(s.current));
                let run = sail_planned(
                    model,
                    planner,
                    &self.planner_options,
                    &plan_options,
                    &plan,
                    j.goal,
                    &self.inputs.maps[j.map].1,
                    &options,
                )?;
                Some(run.samples.iter().map(|p| xy(p.x_m, p.y_m)).collect())
            }
        };
        Ok(RunTrack {
            map: self.inputs.maps[j.map].0.clone(),
            planned,
            sailed,
        })
    }
}

/// A planner or vessel of the sweep that could not be built (its rows say so too).
fn spec_error_of(message: String) -> Error {
    Error::SweepFile {
        path: "<sweep>".into(),
        message,
    }
}

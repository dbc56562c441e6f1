//! The comparison as a markdown table: per map and planner, and over all maps.

use std::fmt::Write as _;

use super::{Attempt, Comparison, PlannerKind};
use crate::follow::Verdict;

/// The figures of one planner over some pairs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Pairs tried.
    pub pairs: usize,
    /// Paths that reached the goal.
    pub reached: usize,
    /// Mean length of those (m).
    pub mean_length_m: Option<f64>,
    /// Median planning time (s).
    pub median_planning_time_s: Option<f64>,
    /// Failures by outcome name, in a fixed order.
    pub failures: Vec<(String, usize)>,
    /// Reached paths sailed.
    pub sailed: usize,
    /// Of those, runs that arrived without hull contact.
    pub arrived_clear: usize,
    /// Of those, sound runs (arrived, inside the margin, no contact).
    pub sound: usize,
    /// Mean of the runs' largest cross-track errors (m).
    pub mean_cross_track_max_m: Option<f64>,
}

const FAILURES: [&str; 6] = [
    "stuck",
    "collided",
    "out_of_steps",
    "no_path",
    "budget",
    "invalid",
];

/// The summary of `attempts`.
pub fn summarise<'a>(attempts: impl IntoIterator<Item = &'a Attempt>) -> Summary {
    let attempts: Vec<&Attempt> = attempts.into_iter().collect();
    let reached: Vec<&&Attempt> = attempts.iter().filter(|a| a.reached).collect();
    let lengths: Vec<f64> = reached.iter().filter_map(|a| a.length_m).collect();
    let mut times: Vec<f64> = attempts.iter().map(|a| a.planning_time_s).collect();
    times.sort_by(f64::total_cmp);
    let median = (!times.is_empty()).then(|| {
        let n = times.len();
        if n % 2 == 1 {
            times[n / 2]
        } else {
            (times[n / 2 - 1] + times[n / 2]) / 2.0
        }
    });
    let sailed: Vec<_> = reached.iter().filter_map(|a| a.sailed).collect();
    Summary {
        pairs: attempts.len(),
        reached: reached.len(),
        mean_length_m: (!lengths.is_empty())
            .then(|| lengths.iter().sum::<f64>() / lengths.len() as f64),
        median_planning_time_s: median,
        failures: FAILURES
            .iter()
            .map(|&f| {
                let n = attempts.iter().filter(|a| a.outcome == f).count();
                (f.to_string(), n)
            })
            .filter(|(_, n)| *n > 0)
            .collect(),
        sailed: sailed.len(),
        arrived_clear: sailed.iter().filter(|s| s.arrived_clear()).count(),
        sound: sailed
            .iter()
            .filter(|s| s.verdict == Verdict::Sound)
            .count(),
        mean_cross_track_max_m: (!sailed.is_empty())
            .then(|| sailed.iter().map(|s| s.cross_track_max_m).sum::<f64>() / sailed.len() as f64),
    }
}

impl Comparison {
    /// The planners in the comparison, in table order.
    pub fn planners(&self) -> Vec<PlannerKind> {
        let mut kinds = Vec::new();
        for r in &self.results {
            for a in &r.attempts {
                if !kinds.contains(&a.planner) {
                    kinds.push(a.planner);
                }
            }
        }
        kinds
    }

    /// The maps in the comparison, in order.
    pub fn maps(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for r in &self.results {
            if !names.contains(&r.map.as_str()) {
                names.push(&r.map);
            }
        }
        names
    }

    /// The summary of one planner on one map (`None`: every map).
    pub fn summary(&self, map: Option<&str>, planner: PlannerKind) -> Summary {
        summarise(
            self.results
                .iter()
                .filter(|r| map.is_none_or(|m| r.map == m))
                .flat_map(|r| r.attempts.iter().filter(|a| a.planner == planner)),
        )
    }

    /// The markdown table: per map and planner, then over all maps. Success is reaching the
    /// goal; lengths are over each planner's own successes; the closed-loop columns count
    /// the runs of those paths that arrived without hull contact, and those that were
    /// also sound (inside the plan's margin), with the mean largest cross-track error.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| map | planner | success | mean length (m) | median planning time (ms) | failures | sailed: arrived, no contact | sound | mean max cross-track (m) |\n\
             | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        let maps = self.maps();
        let rows = maps.iter().map(|m| Some(*m)).chain([None]);
        for map in rows {
            for planner in self.planners() {
                let sum = self.summary(map, planner);
                let failures = if sum.failures.is_empty() {
                    "–".to_string()
                } else {
                    sum.failures
                        .iter()
                        .map(|(f, n)| format!("{} {n}", f.replace('_', " ")))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {}/{} | {} | {} | {} | {} | {} | {} |",
                    map.map_or("**all**".to_string(), |m| format!("`{m}`")),
                    planner.label(),
                    sum.reached,
                    sum.pairs,
                    sum.mean_length_m.map_or("–".into(), |l| format!("{l:.1}")),
                    sum.median_planning_time_s
                        .map_or("–".into(), |t| format!("{:.1}", t * 1000.0)),
                    failures,
                    if sum.sailed == 0 {
                        "–".to_string()
                    } else {
                        format!("{}/{}", sum.arrived_clear, sum.sailed)
                    },
                    if sum.sailed == 0 {
                        "–".to_string()
                    } else {
                        format!("{}/{}", sum.sound, sum.sailed)
                    },
                    sum.mean_cross_track_max_m
                        .map_or("–".into(), |x| format!("{x:.1}")),
                );
            }
        }
        s
    }
}

//! The trajectory problem behind each primitive, solved by sequential convex programming.
//!
//! A planar path from a start pose to an end pose under the kinematic model
//! `x' = cos θ, y' = sin θ, θ' = κ` (arc length `s`), with the curvature linear between
//! `n` knots equally spaced in arc length (path length `L = (n−1)·h`). Constraints: start
//! and end curvature (the lattice's levels, or free), `|κ_i| ≤ κ_max` at every knot,
//! optionally `|κ_{i+1} − κ_i|/h ≤ σ_max` and `L ≤ L_max`, end pose exact (position within
//! 1e-6 m, heading within 1e-6 rad; the solver reaches ~1e-10). Objective: minimum length.
//!
//! The end heading is *unwrapped*: `end[2] − start[2]` is the total turning, so a half
//! turn can be asked to the left (`+π`) or to the right (`−π`).
//!
//! Method (see `scp.rs`): variables `a_i = h·κ_i` and `h`; heading, bounds and end
//! curvatures are linear in them, the rate bound is convexified by its tangent, and only
//! the end position is nonlinear. A trust-region SQP with an ℓ1 merit solves one clarabel
//! QP per iteration, from several initial guesses sampled from Dubins paths; the shortest
//! converged solution wins (deterministic: fixed order, no threads, no randomness).
//!
//! ```
//! use usv_lattice::primitive::optimise::{solve, TrajectoryProblem};
//! use std::f64::consts::FRAC_PI_2;
//!
//! // A quarter circle of radius 5 m.
//! let problem = TrajectoryProblem {
//!     start_curvature_1_m: None,
//!     end_curvature_1_m: None,
//!     ..TrajectoryProblem::new([0.0, 0.0, 0.0], [5.0, 5.0, FRAC_PI_2], 0.2)
//! };
//! let t = solve(&problem).unwrap();
//! assert!((t.length_m - 2.5 * std::f64::consts::PI).abs() < 1e-6);
//! let end = t.end_pose([0.0, 0.0, 0.0]);
//! assert!((end[0] - 5.0).abs() < 1e-6 && (end[1] - 5.0).abs() < 1e-6);
//! let poses = t.sample([0.0, 0.0, 0.0], 0.25); // [x, y, heading, curvature]
//! assert_eq!(*poses.last().unwrap(), [end[0], end[1], end[2], t.curvature_knots_1_m[9]]);
//! ```

mod clothoid;
mod dubins;
mod scp;
mod spec;
mod subproblem;

pub use dubins::dubins_length;

use thiserror::Error;

use scp::Options;
use spec::Spec;

/// Tolerance on every bound at every knot of an accepted solution.
pub const BOUND_TOLERANCE: f64 = 1e-9;
/// Tolerance on the end position of an accepted solution (metres).
pub const POSITION_TOLERANCE_M: f64 = 1e-6;
/// Tolerance on the end heading of an accepted solution (radians).
pub const HEADING_TOLERANCE_RAD: f64 = 1e-6;

/// SCP iterations allowed over all starts of one solve.
const MAX_TOTAL_ITERATIONS: usize = 300;

/// One trajectory problem. Poses are `[x_m, y_m, heading_rad]`, map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryProblem {
    /// Start pose.
    pub start: [f64; 3],
    /// Curvature at the start (1/m); `None` leaves it free.
    pub start_curvature_1_m: Option<f64>,
    /// End pose; its heading is unwrapped (`end[2] − start[2]` is the total turning).
    pub end: [f64; 3],
    /// Curvature at the end (1/m); `None` leaves it free.
    pub end_curvature_1_m: Option<f64>,
    /// Number of curvature knots (2 to 64; the lattice default is 10).
    pub knots: usize,
    /// Bound on |κ| at every knot (1/m, > 0).
    pub max_curvature_1_m: f64,
    /// Bound on |dκ/ds| (1/m², > 0); `None` for none.
    pub max_curvature_rate_1_m2: Option<f64>,
    /// Bound on the path length (m, > 0); `None` for none.
    pub max_length_m: Option<f64>,
}

impl TrajectoryProblem {
    /// A problem with zero start and end curvature, 10 knots, no rate or length bound.
    pub fn new(start: [f64; 3], end: [f64; 3], max_curvature_1_m: f64) -> Self {
        Self {
            start,
            start_curvature_1_m: Some(0.0),
            end,
            end_curvature_1_m: Some(0.0),
            knots: 10,
            max_curvature_1_m,
            max_curvature_rate_1_m2: None,
            max_length_m: None,
        }
    }
}

/// A solved trajectory: curvature knots and length (start pose not included).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Curvature at the knots, equally spaced in arc length, first at the start.
    pub curvature_knots_1_m: Vec<f64>,
    /// Path length.
    pub length_m: f64,
    /// SCP iterations spent (all starts).
    pub iterations: usize,
}

impl Trajectory {
    fn scaled_knots(&self) -> (Vec<f64>, f64) {
        let n = self.curvature_knots_1_m.len();
        let h = if n >= 2 {
            self.length_m / (n - 1) as f64
        } else {
            0.0
        };
        (self.curvature_knots_1_m.iter().map(|k| k * h).collect(), h)
    }

    /// The end pose `[x, y, heading (unwrapped)]` when started at `start`.
    pub fn end_pose(&self, start: [f64; 3]) -> [f64; 3] {
        let (a, h) = self.scaled_knots();
        if a.len() < 2 {
            return start;
        }
        *clothoid::knot_poses(start, &a, h)
            .last()
            .expect("at least two knots")
    }

    /// Samples `[x, y, heading, curvature]` from `start` to the end, equally spaced in
    /// arc length at no more than `spacing_m`; the first sample is the start, the last one
    /// is exactly [`Trajectory::end_pose`].
    pub fn sample(&self, start: [f64; 3], spacing_m: f64) -> Vec<[f64; 4]> {
        clothoid::sample(start, &self.curvature_knots_1_m, self.length_m, spacing_m)
    }
}

/// Why a trajectory problem has no accepted solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptimiseError {
    /// A field is NaN, infinite, negative or otherwise out of range.
    #[error("trajectory problem field `{field}` = {value} is invalid")]
    InvalidProblem {
        /// The field (`max_curvature_1_m`, `end.x`, ...).
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// No path satisfies the constraints (a necessary condition fails).
    #[error("trajectory problem is infeasible: {reason}")]
    Infeasible {
        /// The condition that fails.
        reason: &'static str,
    },
    /// No start converged to a solution meeting every constraint.
    #[error(
        "trajectory optimisation did not converge after {iterations} iterations \
         (best end position error {position_error_m} m, heading error {heading_error_rad} rad)"
    )]
    NotConverged {
        /// SCP iterations spent over all initial guesses.
        iterations: usize,
        /// The smallest end position error a run reached, metres (infinite if none ran).
        position_error_m: f64,
        /// The end heading error (radians; the iterates meet the heading exactly, so 0).
        heading_error_rad: f64,
    },
}

fn check_finite(field: &'static str, v: f64) -> Result<(), OptimiseError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(OptimiseError::InvalidProblem { field, value: v })
    }
}

fn check_positive(field: &'static str, v: f64) -> Result<(), OptimiseError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(OptimiseError::InvalidProblem { field, value: v })
    }
}

fn validate(p: &TrajectoryProblem) -> Result<(), OptimiseError> {
    for (field, v) in [
        ("start.x", p.start[0]),
        ("start.y", p.start[1]),
        ("start.heading", p.start[2]),
        ("end.x", p.end[0]),
        ("end.y", p.end[1]),
        ("end.heading", p.end[2]),
    ] {
        check_finite(field, v)?;
    }
    if !(2..=64).contains(&p.knots) {
        return Err(OptimiseError::InvalidProblem {
            field: "knots",
            value: p.knots as f64,
        });
    }
    check_positive("max_curvature_1_m", p.max_curvature_1_m)?;
    if let Some(k) = p.start_curvature_1_m {
        check_finite("start_curvature_1_m", k)?;
    }
    if let Some(k) = p.end_curvature_1_m {
        check_finite("end_curvature_1_m", k)?;
    }
    if let Some(r) = p.max_curvature_rate_1_m2 {
        check_positive("max_curvature_rate_1_m2", r)?;
    }
    if let Some(l) = p.max_length_m {
        check_positive("max_length_m", l)?;
    }
    Ok(())
}

/// An initial guess: curvature knots and length.
struct Start {
    kappa: Vec<f64>,
    length: f64,
    /// Length of the Dubins word it was sampled from (for pruning).
    word_length: f64,
}

/// Initial guesses: the Dubins words, each made to turn by exactly the requested
/// (unwrapped) total by adding loops where needed, sampled onto the knots (cell averages of
/// the curvature, so the trapezoidal heading equals the word's turning), shortest first;
/// then a constant-curvature arc.
fn starts(p: &TrajectoryProblem, spec: &Spec) -> Vec<Start> {
    let n = spec.n;
    let l_min = spec.h_min * (n - 1) as f64;
    let l_max = spec.h_max * (n - 1) as f64;
    let mut words: Vec<dubins::DubinsPath> =
        dubins::dubins_paths(p.start, p.end, 1.0 / p.max_curvature_1_m)
            .iter()
            .flat_map(|w| w.with_turning(spec.dtheta))
            .collect();
    // Stable sort: equal lengths keep the fixed word order.
    words.sort_by(|x, y| x.length().total_cmp(&y.length()));
    let mut out = Vec::with_capacity(words.len() + 1);
    for w in &words {
        let length = w.length().max(l_min * 1.000_001).min(l_max);
        let h = length / (n - 1) as f64;
        let kappa = (0..n)
            .map(|i| {
                let s = i as f64 * h;
                let lo = (s - 0.5 * h).max(0.0);
                let hi = (s + 0.5 * h).min(length);
                w.turning_between(lo, hi) / (hi - lo)
            })
            .collect();
        out.push(Start {
            kappa,
            length,
            word_length: w.length(),
        });
    }
    let length = (l_min * 1.2).min(l_max).max(l_min);
    out.push(Start {
        kappa: vec![spec.dtheta / length; n],
        length,
        word_length: f64::INFINITY,
    });
    out
}

/// Solves a trajectory problem: the shortest converged path over all initial guesses.
///
/// Returns [`OptimiseError::InvalidProblem`] for a NaN, infinite or non-positive bound,
/// [`OptimiseError::Infeasible`] when a necessary condition fails (length bound below the
/// Dubins distance, turning more than `κ_max·L_max`, an end curvature above `κ_max`, ...),
/// and [`OptimiseError::NotConverged`] when no start reaches a solution that meets every
/// constraint.
pub fn solve(p: &TrajectoryProblem) -> Result<Trajectory, OptimiseError> {
    validate(p)?;
    let n = p.knots;
    let kmax = p.max_curvature_1_m;
    for k in [p.start_curvature_1_m, p.end_curvature_1_m]
        .into_iter()
        .flatten()
    {
        if k.abs() > kmax {
            return Err(OptimiseError::Infeasible {
                reason: "an end curvature exceeds the curvature bound",
            });
        }
    }
    let target = [p.end[0] - p.start[0], p.end[1] - p.start[1]];
    let dtheta = p.end[2] - p.start[2];
    let euclid = target[0].hypot(target[1]);
    let dubins = dubins_length(p.start, p.end, 1.0 / kmax);
    // Lower bounds on L: Dubins (and so Euclidean) distance, and |Δθ| ≤ κ_max·L.
    let l_lower = dubins.max(euclid).max(dtheta.abs() / kmax);
    let l_upper = p.max_length_m.unwrap_or(f64::INFINITY);
    if !l_lower.is_finite() {
        return Err(OptimiseError::NotConverged {
            iterations: 0,
            position_error_m: euclid,
            heading_error_rad: 0.0,
        });
    }
    if l_lower > l_upper * (1.0 + 1e-12) {
        return Err(OptimiseError::Infeasible {
            reason: if euclid > l_upper {
                "the length bound is below the Euclidean distance"
            } else if dtheta.abs() / kmax > l_upper {
                "the turning exceeds max curvature × length bound"
            } else {
                "the length bound is below the Dubins distance"
            },
        });
    }
    if l_lower == 0.0 {
        // Start and end pose coincide, no turning: the empty path, if the curvatures agree.
        let k0 = p.start_curvature_1_m.or(p.end_curvature_1_m).unwrap_or(0.0);
        if p.end_curvature_1_m.is_some_and(|k| k != k0) {
            return Err(OptimiseError::Infeasible {
                reason: "a zero-length path cannot change curvature",
            });
        }
        return Ok(Trajectory {
            curvature_knots_1_m: vec![k0; n],
            length_m: 0.0,
            iterations: 0,
        });
    }
    let nm1 = (n - 1) as f64;
    let spec = Spec {
        n,
        theta0: p.start[2],
        dtheta,
        target,
        k0: p.start_curvature_1_m,
        kf: p.end_curvature_1_m,
        kmax,
        sigma: p.max_curvature_rate_1_m2,
        h_min: l_lower / nm1 * (1.0 - 1e-12),
        h_max: l_upper / nm1,
    };
    let opt = Options {
        position_tol: 1e-10 * (1.0 + euclid),
        ..Options::default()
    };
    let mut solver = scp::Solver::new(&spec);
    let mut best: Option<Trajectory> = None;
    let mut iterations = 0;
    let mut best_err = f64::INFINITY;
    let mut any_projected = false;
    for s in starts(p, &spec) {
        // Shortest word first: a start whose word is already longer than the best
        // solution is not expected to beat it.
        if best.as_ref().is_some_and(|b| s.word_length >= b.length_m) {
            continue;
        }
        // Bound the work on hopeless requests (the lattice generator asks many).
        if iterations >= MAX_TOTAL_ITERATIONS {
            break;
        }
        let h_g = s.length / nm1;
        let a_g: Vec<f64> = s.kappa.iter().map(|k| k * h_g).collect();
        let mut projected = if spec.sigma.is_none() {
            scp::project_without_rate(&spec, &a_g, h_g)
        } else {
            subproblem::project(&spec, &a_g, h_g)
        };
        if projected.is_none() && spec.sigma.is_some() {
            // The rate bound is linearised at the guessed h; try a longer one.
            let h_retry = if spec.h_max.is_finite() {
                spec.h_max
            } else {
                4.0 * h_g
            };
            projected = subproblem::project(&spec, &a_g, h_retry);
        }
        let Some((a0, h0)) = projected else {
            continue;
        };
        any_projected = true;
        let run = solver.run(&spec, a0, h0, opt);
        iterations += run.iterations;
        if !run.converged {
            best_err = best_err.min(run.position_error);
            continue;
        }
        match accept(p, &spec, &run.a, run.h) {
            Some(t) => {
                if best.as_ref().is_none_or(|b| t.length_m < b.length_m) {
                    best = Some(t);
                }
            }
            None => best_err = best_err.min(run.position_error),
        }
    }
    match best {
        Some(mut t) => {
            t.iterations = iterations;
            Ok(t)
        }
        // Without a rate bound the projection fails only if no h ≤ h_max admits the
        // turning with the end curvatures (a necessary condition); with one it is a
        // heuristic, so that case stays "not converged".
        None if !any_projected && spec.sigma.is_none() => Err(OptimiseError::Infeasible {
            reason: "no curvature profile meets the heading, curvature and length bounds",
        }),
        None => Err(OptimiseError::NotConverged {
            iterations,
            position_error_m: best_err,
            heading_error_rad: 0.0,
        }),
    }
}

/// Cleans a converged iterate (clamps knots onto their bounds, end curvatures onto their
/// levels) and accepts it only if every constraint holds.
fn accept(p: &TrajectoryProblem, spec: &Spec, a: &[f64], h: f64) -> Option<Trajectory> {
    let n = spec.n;
    let length = (h * (n - 1) as f64).min(spec.h_max * (n - 1) as f64);
    let mut kappa: Vec<f64> = a
        .iter()
        .map(|ai| (ai / h).clamp(-spec.kmax, spec.kmax))
        .collect();
    if let Some(k0) = spec.k0 {
        kappa[0] = k0;
    }
    if let Some(kf) = spec.kf {
        kappa[n - 1] = kf;
    }
    let t = Trajectory {
        curvature_knots_1_m: kappa,
        length_m: length,
        iterations: 0,
    };
    check(p, &t).then_some(t)
}

/// Whether `t` satisfies every constraint of `p` (end pose and bounds, with the module's
/// tolerances).
pub fn satisfies(p: &TrajectoryProblem, t: &Trajectory) -> bool {
    check(p, t)
}

fn check(p: &TrajectoryProblem, t: &Trajectory) -> bool {
    let k = &t.curvature_knots_1_m;
    let n = k.len();
    if n != p.knots || n < 2 || !t.length_m.is_finite() || t.length_m < 0.0 {
        return false;
    }
    let tol = BOUND_TOLERANCE;
    let h = t.length_m / (n - 1) as f64;
    if k.iter()
        .any(|v| !v.is_finite() || v.abs() > p.max_curvature_1_m + tol)
    {
        return false;
    }
    if p.start_curvature_1_m
        .is_some_and(|k0| (k[0] - k0).abs() > tol)
        || p.end_curvature_1_m
            .is_some_and(|kf| (k[n - 1] - kf).abs() > tol)
    {
        return false;
    }
    if let Some(sigma) = p.max_curvature_rate_1_m2
        && k.windows(2)
            .any(|w| (w[1] - w[0]).abs() > (sigma + tol) * h)
    {
        return false;
    }
    if p.max_length_m.is_some_and(|l| t.length_m > l + tol) {
        return false;
    }
    let e = t.end_pose(p.start);
    (e[0] - p.end[0]).hypot(e[1] - p.end[1]) <= POSITION_TOLERANCE_M
        && (e[2] - p.end[2]).abs() <= HEADING_TOLERANCE_RAD
}

//! Sequential convex programming: a trust-region SQP with an ℓ1 merit function (in the
//! manner of SCvx / Fletcher's Sℓ1QP) over `z = (a, h)`, `a_i = h·κ_i`.
//!
//! Every constraint except the end position is linear in `z` (heading, curvature bounds,
//! end curvatures) or replaced by its inner tangent approximation (the rate bound
//! `|Δa| ≤ σh²`, whose right-hand side is convex in `h`), so every iterate satisfies them
//! exactly; the end position `h·P(a)` is linearised and its error is penalised in ℓ1
//! through slack variables, so the step QP is always feasible (`d = 0` is a point of it).
//! The QP's quadratic term is the Hessian of the Lagrangian (exact second derivatives of
//! the clothoid chain, multipliers from the previous QP's duals), projected onto the PSD
//! cone; near the solution this gives the fast local convergence of SQP, and the trust
//! region with the merit test makes it globally convergent.

use nalgebra::{DMatrix, SymmetricEigen};

use super::clothoid::EndDerivatives;
use super::spec::Spec;
use super::subproblem::{Linearisation, StepQp};

/// Settings of the iteration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Options {
    pub max_iterations: usize,
    /// End-position tolerance the iteration aims at (metres, ∞-norm; the accepted
    /// solution must be within 1e-6 m).
    pub position_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            max_iterations: 80,
            position_tol: 1e-10,
        }
    }
}

/// A converged (or failed) run.
#[derive(Debug, Clone)]
pub(crate) struct Run {
    pub a: Vec<f64>,
    pub h: f64,
    pub iterations: usize,
    pub position_error: f64,
    pub converged: bool,
}

/// Smallest and largest ℓ1 penalty weight on the end-position error (metres of length
/// per metre of error).
const PENALTY_FLOOR: f64 = 10.0;
const PENALTY_CEILING: f64 = 1e6;

fn l1(v: [f64; 2]) -> f64 {
    v[0].abs() + v[1].abs()
}

/// Puts the fixed end knots exactly on their levels (they are equal up to QP accuracy).
fn clean(spec: &Spec, a: &mut [f64], h: f64) {
    if let Some(k0) = spec.k0 {
        a[0] = k0 * h;
    }
    if let Some(kf) = spec.kf {
        a[spec.n - 1] = kf * h;
    }
}

/// Reusable state of the iteration for one problem (the QP keeps clarabel's factorisation
/// structure between iterations and between starts).
pub(crate) struct Solver {
    qp: StepQp,
    der: EndDerivatives,
    hess: Vec<f64>,
}

impl Solver {
    pub(crate) fn new(spec: &Spec) -> Self {
        Self {
            qp: StepQp::new(spec),
            der: EndDerivatives::default(),
            hess: vec![0.0; (spec.n + 1) * (spec.n + 1)],
        }
    }

    /// Iterates from `(a, h)`, which must satisfy the linear constraints.
    pub(crate) fn run(&mut self, spec: &Spec, mut a: Vec<f64>, mut h: f64, opt: Options) -> Run {
        let n = spec.n;
        let nm1 = (n - 1) as f64;
        let mut penalty = PENALTY_FLOOR;
        let mut radius: f64 = 0.3;
        let mut mu = [0.0; 2];
        let mut rate_mu: Vec<f64> = Vec::new();
        clean(spec, &mut a, h);
        self.der.evaluate(spec.theta0, &a);
        let err_of = |p: [f64; 2], h: f64| [h * p[0] - spec.target[0], h * p[1] - spec.target[1]];
        let mut err = err_of(self.der.p, h);
        let mut iterations = 0;
        let mut converged = false;
        let mut qp_failures = 0;
        let mut last_pred = f64::INFINITY;
        while iterations < opt.max_iterations {
            iterations += 1;
            let merit = nm1 * h + penalty * l1(err);
            self.model_hessian(spec, h, mu, &rate_mu);
            let mut lin = Linearisation {
                a: &a,
                h,
                p: self.der.p,
                jac: &self.der.jac,
                hess: &self.hess,
                radius_a: radius * spec.kmax * h,
                radius_h: radius * h,
                penalty,
                position_shift: [0.0; 2],
            };
            let Some(step) = self.qp.solve(spec, &lin) else {
                qp_failures += 1;
                radius *= 0.25;
                if radius < 1e-12 || qp_failures > 10 {
                    break;
                }
                continue;
            };
            // Step size in trust-region units: knots relative to κmax·h, h relative to h.
            let step_norm = step
                .da
                .iter()
                .fold((step.dh / h).abs(), |m, v| m.max(v.abs() / (spec.kmax * h)));
            // Slack still needed although the trust region does not bind: the penalty is
            // below the multipliers (an infeasible stationary point of the merit); raise it.
            let saturated = step
                .position_dual
                .iter()
                .any(|z| z.abs() >= 0.999 * penalty);
            if saturated && step_norm < 0.5 * radius {
                if penalty < PENALTY_CEILING {
                    penalty *= 10.0;
                    continue;
                }
                if l1(err) - step.slack <= 1e-9 * (1.0 + l1(err)) {
                    // Even a pure feasibility step cannot reduce the end error: a locally
                    // infeasible point. Give up this start.
                    break;
                }
            }
            let pred = penalty * l1(err) - step.objective;
            let feasible = err[0].abs().max(err[1].abs()) <= opt.position_tol;
            last_pred = pred;
            if feasible && (pred <= 1e-10 * (1.0 + nm1 * h) || step_norm <= 1e-8) {
                converged = true;
                break;
            }
            let (mut trial, mut err_t) = self.trial(spec, &a, h, &step.da, step.dh);
            let mut merit_t = nm1 * trial.1 + penalty * l1(err_t);
            let mut rho = if pred > 0.0 {
                (merit - merit_t) / pred
            } else {
                -1.0
            };
            if rho < 0.1 && pred > 0.0 {
                // Second-order correction: re-solve with the end-position rows shifted by
                // the nonlinear remainder at the trial point (Nocedal & Wright §18.3).
                let mut jd = [self.der.p[0] * step.dh, self.der.p[1] * step.dh];
                for (k, d) in step.da.iter().enumerate() {
                    jd[0] += h * self.der.jac[k][0] * d;
                    jd[1] += h * self.der.jac[k][1] * d;
                }
                lin.position_shift = [-(err_t[0] - err[0] - jd[0]), -(err_t[1] - err[1] - jd[1])];
                if let Some(soc) = self.qp.solve(spec, &lin) {
                    let (t2, e2) = self.trial(spec, &a, h, &soc.da, soc.dh);
                    let m2 = nm1 * t2.1 + penalty * l1(e2);
                    let rho2 = (merit - m2) / pred;
                    if rho2 >= 0.1 {
                        trial = t2;
                        err_t = e2;
                        merit_t = m2;
                        rho = rho2;
                    }
                }
            }
            let ared = merit - merit_t;
            // Accept when the merit falls as predicted, or when both changes are at
            // rounding level and the step does not make feasibility worse.
            let tiny = pred.abs() <= 1e-14 * (1.0 + merit) && ared >= -1e-14 * (1.0 + merit);
            if rho >= 0.1 || tiny {
                (a, h) = trial;
                self.der.evaluate(spec.theta0, &a);
                err = err_t;
                mu = step.position_dual;
                rate_mu = step.rate_dual;
                if !saturated {
                    // Let the penalty come back down towards the multipliers.
                    let need = 3.0 * mu[0].abs().max(mu[1].abs());
                    penalty = penalty.min(need.max(PENALTY_FLOOR));
                }
                if rho > 0.75 && step_norm >= 0.9 * radius {
                    radius = (radius * 2.0).min(2.0);
                }
                // Converged when feasible and the step was tiny: the SQP steps converge
                // quadratically here, so the next one would change nothing that matters
                // (saves the confirming QP).
                let feasible = err[0].abs().max(err[1].abs()) <= opt.position_tol;
                let unconstrained = step_norm < 0.5 * radius;
                if feasible
                    && unconstrained
                    && (step_norm <= 1e-7 || pred <= 1e-10 * (1.0 + nm1 * h))
                {
                    converged = true;
                    break;
                }
            } else {
                radius = 0.25 * step_norm.min(radius);
                if radius < 1e-13 || (penalty >= PENALTY_CEILING && radius < 1e-6) {
                    break;
                }
            }
        }
        if !converged {
            // Stalled at rounding level (the trust region collapsed on steps whose
            // predicted gain is below 1e-8 relative) at a feasible point: that is a KKT
            // point to within what the QP can resolve.
            let feasible = err[0].abs().max(err[1].abs()) <= opt.position_tol;
            converged = feasible && last_pred <= 1e-8 * (1.0 + nm1 * h);
        }
        let position_error = err[0].hypot(err[1]);
        Run {
            a,
            h,
            iterations,
            position_error,
            converged,
        }
    }

    /// The point `(a + da, h + dh)` (end knots cleaned) and its end-position error.
    #[allow(clippy::type_complexity)]
    fn trial(
        &self,
        spec: &Spec,
        a: &[f64],
        h: f64,
        da: &[f64],
        dh: f64,
    ) -> ((Vec<f64>, f64), [f64; 2]) {
        let mut a_t: Vec<f64> = a.iter().zip(da).map(|(x, d)| x + d).collect();
        let h_t = (h + dh).clamp(spec.h_min, spec.h_max);
        clean(spec, &mut a_t, h_t);
        let p = super::clothoid::unit_end_offset(spec.theta0, &a_t);
        let e = [h_t * p[0] - spec.target[0], h_t * p[1] - spec.target[1]];
        ((a_t, h_t), e)
    }

    /// The QP Hessian: ∇² of the Lagrangian over (a, h), projected onto the PSD cone.
    fn model_hessian(&mut self, spec: &Spec, h: f64, mu: [f64; 2], rate_mu: &[f64]) {
        let n = spec.n;
        let m = n + 1;
        let mut hm = DMatrix::<f64>::zeros(m, m);
        let hx = &self.der.hess[0];
        let hy = &self.der.hess[1];
        for k in 0..n {
            for l in 0..n {
                hm[(k, l)] = h * (mu[0] * hx[k * n + l] + mu[1] * hy[k * n + l]);
            }
            let c = mu[0] * self.der.jac[k][0] + mu[1] * self.der.jac[k][1];
            hm[(k, n)] = c;
            hm[(n, k)] = c;
        }
        if let Some(sigma) = spec.sigma {
            // rows ±Δa − σh² ≤ 0 with duals ≥ 0: Hessian −2σ·Σz on (h, h)
            let z: f64 = rate_mu.iter().map(|z| z.max(0.0)).sum();
            hm[(n, n)] -= 2.0 * sigma * z;
        }
        let finite = hm.iter().all(|v| v.is_finite());
        let Some(eig) = finite
            .then(|| SymmetricEigen::try_new(hm, f64::EPSILON, 500))
            .flatten()
        else {
            // Not expected; fall back to a tiny multiple of the identity (a pure LP step
            // with a proximal term).
            self.hess.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..m {
                self.hess[i * m + i] = 1e-9;
            }
            return;
        };
        let scale = eig.eigenvalues.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let floor = 1e-9 * scale.max(1e-3);
        let lam = eig.eigenvalues.map(|v| v.max(floor));
        let v = &eig.eigenvectors;
        for r in 0..m {
            for c in r..m {
                let mut s = 0.0;
                for k in 0..m {
                    s += v[(r, k)] * lam[k] * v[(c, k)];
                }
                self.hess[r * m + c] = s;
                self.hess[c * m + r] = s;
            }
        }
    }
}

/// Projects a guess onto the linear constraints when there is no rate bound, without a
/// QP: `h` is the guess clamped to its bounds (raised if the turning needs it), the end
/// knots are put on their levels, and the free knots are `clamp(g_i + c·w_i)` with the
/// scalar `c` found by bisection so that the trapezoidal heading is exact (the KKT point
/// of `min ½‖a − g‖²` under the heading equality and the box). `None` if no `h` within the
/// bounds admits the turning.
pub(crate) fn project_without_rate(spec: &Spec, a_g: &[f64], h_g: f64) -> Option<(Vec<f64>, f64)> {
    let n = spec.n;
    let w = |i: usize| if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
    let fixed = |i: usize| (i == 0 && spec.k0.is_some()) || (i == n - 1 && spec.kf.is_some());
    // Heading reachable with h: |Δθ − ½(κ0 + κf)h| ≤ κmax·h·Σ_free w.
    let k_fixed = 0.5 * (spec.k0.unwrap_or(0.0) + spec.kf.unwrap_or(0.0));
    let w_free: f64 = (0..n).filter(|&i| !fixed(i)).map(w).sum();
    let reach =
        |h: f64| (spec.dtheta - k_fixed * h).abs() <= spec.kmax * h * w_free * (1.0 - 1e-12);
    let mut h = h_g.clamp(spec.h_min, spec.h_max);
    if !reach(h) {
        // (|Δθ − k h| ≤ K h) holds on an interval of h; search upwards.
        let mut hi = if spec.h_max.is_finite() {
            spec.h_max
        } else {
            h * 1e3
        };
        if !reach(hi) {
            return None;
        }
        let mut lo = h;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if reach(mid) { hi = mid } else { lo = mid }
        }
        h = hi;
    }
    let bound = spec.kmax * h;
    let mut a: Vec<f64> = a_g.iter().map(|v| v.clamp(-bound, bound)).collect();
    if let Some(k0) = spec.k0 {
        a[0] = k0 * h;
    }
    if let Some(kf) = spec.kf {
        a[n - 1] = kf * h;
    }
    let target = spec.dtheta
        - (0..n)
            .filter(|&i| fixed(i))
            .map(|i| w(i) * a[i])
            .sum::<f64>();
    let heading = |c: f64, a: &mut [f64]| {
        let mut s = 0.0;
        for i in (0..n).filter(|&i| !fixed(i)) {
            a[i] = (a_g[i] + c * w(i)).clamp(-bound, bound);
            s += w(i) * a[i];
        }
        s
    };
    let span = 2.0 * (a_g.iter().fold(0.0f64, |m, v| m.max(v.abs())) + bound) + 1.0;
    let (mut lo, mut hi) = (-span, span);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if heading(mid, &mut a) < target {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo <= 1e-16 * span {
            break;
        }
    }
    heading(0.5 * (lo + hi), &mut a);
    Some((a, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(k0: Option<f64>, kf: Option<f64>) -> Spec {
        Spec {
            n: 10,
            theta0: 0.3,
            dtheta: 1.2,
            target: [6.0, 4.0],
            k0,
            kf,
            kmax: 0.2,
            sigma: None,
            h_min: 0.5,
            h_max: 2.0,
        }
    }

    #[test]
    fn projection_meets_heading_bounds_and_end_curvatures() {
        for (k0, kf) in [
            (None, None),
            (Some(0.0), Some(0.0)),
            (Some(0.1), Some(-0.2)),
        ] {
            let s = spec(k0, kf);
            let guess = [0.3, -0.1, 0.0, 0.5, 0.2, 0.2, 0.2, -0.4, 0.0, 0.1];
            let (a, h) = project_without_rate(&s, &guess, 0.9).unwrap();
            assert!((s.h_min..=s.h_max).contains(&h));
            let heading: f64 = a.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum();
            assert!((heading - s.dtheta).abs() < 1e-12, "{heading}");
            assert!(a.iter().all(|v| v.abs() <= s.kmax * h * (1.0 + 1e-12)));
            if let Some(k0) = k0 {
                assert_eq!(a[0], k0 * h);
            }
            if let Some(kf) = kf {
                assert_eq!(a[9], kf * h);
            }
        }
        // A turning that no h ≤ h_max admits.
        let s = Spec {
            dtheta: 5.0,
            ..spec(Some(0.0), Some(0.0))
        };
        assert!(project_without_rate(&s, &[0.0; 10], 1.0).is_none());
    }

    #[test]
    fn a_straight_line_converges_from_a_bent_guess() {
        let s = Spec {
            dtheta: 0.0,
            target: [9.0, 0.0],
            theta0: 0.0,
            h_min: 1.0 - 1e-12,
            h_max: 3.0,
            ..spec(Some(0.0), Some(0.0))
        };
        let guess = [0.0, 0.1, 0.2, 0.1, 0.0, -0.1, -0.2, -0.1, 0.0, 0.0];
        let (a, h) = project_without_rate(&s, &guess, 1.2).unwrap();
        let run = Solver::new(&s).run(&s, a, h, Options::default());
        assert!(run.converged);
        assert!((run.h - 1.0).abs() < 1e-9, "{}", run.h);
        // A straight path is the only one this short: deviations are second order in
        // the end error, so the knots are ~ √1e-10.
        assert!(run.a.iter().all(|v| v.abs() < 1e-4), "{:?}", run.a);
        assert!(run.position_error < 1e-9);
    }
}

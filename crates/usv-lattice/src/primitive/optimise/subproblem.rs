//! The convex sub-problems, set up for clarabel: the trust-region QP of one SCP step and
//! the projection of an initial guess onto the linear constraints.
//!
//! Both are built from a list of triplets emitted by one function, so that the sparsity
//! pattern (fixed for a whole solve) and the values (new every iteration) cannot drift
//! apart; after the first iteration the solver's data are overwritten in place
//! (`update_P/q/A/b`), which keeps clarabel's symbolic factorisation.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
    SupportedConeT::{self, NonnegativeConeT, ZeroConeT},
};

use super::spec::Spec;

/// A CSC sparsity pattern built from triplets, and where each triplet's value goes.
#[derive(Debug, Clone)]
struct Pattern {
    rows: usize,
    cols: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    /// `perm[k]`: index into `nzval` of the k-th emitted triplet.
    perm: Vec<usize>,
}

impl Pattern {
    fn new(rows: usize, cols: usize, entries: &[(usize, usize)]) -> Self {
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_by_key(|&k| (entries[k].1, entries[k].0));
        let mut colptr = vec![0usize; cols + 1];
        let mut rowval = Vec::with_capacity(entries.len());
        let mut perm = vec![0usize; entries.len()];
        for (nz, &k) in order.iter().enumerate() {
            let (r, c) = entries[k];
            debug_assert!(r < rows && c < cols);
            colptr[c + 1] += 1;
            rowval.push(r);
            perm[k] = nz;
        }
        for c in 0..cols {
            colptr[c + 1] += colptr[c];
        }
        Self {
            rows,
            cols,
            colptr,
            rowval,
            perm,
        }
    }

    fn matrix(&self, values: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(
            self.rows,
            self.cols,
            self.colptr.clone(),
            self.rowval.clone(),
            values.to_vec(),
        )
    }
}

fn settings(tol: f64) -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .max_iter(100)
        .iterative_refinement_enable(false)
        .build()
        .expect("static clarabel settings are valid")
}

fn solved(status: SolverStatus) -> bool {
    matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
}

/// The current iterate and its linearisation, as the step QP needs it.
pub(crate) struct Linearisation<'a> {
    /// Scaled knots `a_i = h·κ_i`.
    pub a: &'a [f64],
    /// Segment length.
    pub h: f64,
    /// Unit-length end offset `P(a)` (the end point is `h·P`).
    pub p: [f64; 2],
    /// `∂P/∂a_k`.
    pub jac: &'a [[f64; 2]],
    /// Convex model Hessian over `(a, h)`, row-major (n+1)², symmetric PSD.
    pub hess: &'a [f64],
    /// Trust radius on each `a_i` (radians) and on `h` (metres).
    pub radius_a: f64,
    pub radius_h: f64,
    /// ℓ1 penalty weight on the end-position error.
    pub penalty: f64,
    /// Added to the right-hand side of the end-position rows (second-order correction).
    pub position_shift: [f64; 2],
}

/// Result of one step QP.
pub(crate) struct Step {
    /// Step in `a`.
    pub da: Vec<f64>,
    /// Step in `h`.
    pub dh: f64,
    /// Sum of the position slacks (ℓ1 norm of the linearised end error after the step).
    pub slack: f64,
    /// QP objective: `(n−1)·dh + penalty·slack + ½ dᵀHd`.
    pub objective: f64,
    /// Duals of the end-position rows (Lagrange multipliers of `h·P(a) = target`).
    pub position_dual: [f64; 2],
    /// Duals of the rate rows (`±(a_{i+1}−a_i) − σh² ≤ 0`), 2 per segment, if any.
    pub rate_dual: Vec<f64>,
}

/// Variables: `da (n)`, `dh`, slacks `ν⁺x, ν⁺y, ν⁻x, ν⁻y`.
pub(crate) struct StepQp {
    n: usize,
    rows: usize,
    row_position: usize,
    row_rate: Option<usize>,
    a_pattern: Pattern,
    p_pattern: Pattern,
    a_values: Vec<f64>,
    p_values: Vec<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
    /// Pre-permutation buffers.
    trip: Vec<f64>,
}

impl StepQp {
    pub(crate) fn new(spec: &Spec) -> Self {
        let n = spec.n;
        let nv = n + 5;
        let mut entries = Vec::new();
        let mut b = Vec::new();
        let (zero_rows, row_position, row_rate) =
            emit_step_rows(spec, None, &mut |r, c, _| entries.push((r, c)), &mut b);
        let rows = b.len();
        let a_pattern = Pattern::new(rows, nv, &entries);
        let mut p_entries = Vec::new();
        for c in 0..=n {
            for r in 0..=c {
                p_entries.push((r, c));
            }
        }
        let p_pattern = Pattern::new(nv, nv, &p_entries);
        let cones = vec![ZeroConeT(zero_rows), NonnegativeConeT(rows - zero_rows)];
        Self {
            n,
            rows,
            row_position,
            row_rate,
            a_values: vec![0.0; entries.len()],
            p_values: vec![0.0; p_entries.len()],
            trip: Vec::with_capacity(entries.len()),
            a_pattern,
            p_pattern,
            q: vec![0.0; nv],
            b,
            cones,
            solver: None,
        }
    }

    /// Solves the step QP at `lin`; `None` if clarabel does not report a solution.
    pub(crate) fn solve(&mut self, spec: &Spec, lin: &Linearisation) -> Option<Step> {
        let n = self.n;
        // A and b.
        self.trip.clear();
        self.b.clear();
        let trip = &mut self.trip;
        emit_step_rows(spec, Some(lin), &mut |_, _, v| trip.push(v), &mut self.b);
        debug_assert_eq!(self.b.len(), self.rows);
        for (k, v) in self.trip.iter().enumerate() {
            self.a_values[self.a_pattern.perm[k]] = *v;
        }
        // P (upper triangle of the model Hessian) and q.
        let mut k = 0;
        for c in 0..=n {
            for r in 0..=c {
                self.p_values[self.p_pattern.perm[k]] = lin.hess[r * (n + 1) + c];
                k += 1;
            }
        }
        self.q.iter_mut().for_each(|v| *v = 0.0);
        self.q[n] = (n - 1) as f64;
        for v in &mut self.q[n + 1..] {
            *v = lin.penalty;
        }
        let solver = match &mut self.solver {
            Some(s) => {
                s.update_P(&self.p_values).ok()?;
                s.update_q(&self.q).ok()?;
                s.update_A(&self.a_values).ok()?;
                s.update_b(&self.b).ok()?;
                s
            }
            None => {
                let p = self.p_pattern.matrix(&self.p_values);
                let a = self.a_pattern.matrix(&self.a_values);
                let s = DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, settings(1e-10))
                    .ok()?;
                self.solver.insert(s)
            }
        };
        solver.solve();
        let sol = &solver.solution;
        if !solved(sol.status) || sol.x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let x = &sol.x;
        let da = x[..n].to_vec();
        let dh = x[n];
        let slack: f64 = x[n + 1..n + 5].iter().map(|v| v.max(0.0)).sum();
        // ½ dᵀHd with d = (da, dh).
        let d = &x[..=n];
        let quad: f64 = lin
            .hess
            .chunks_exact(n + 1)
            .zip(d)
            .map(|(row, dr)| dr * row.iter().zip(d).map(|(hv, dc)| hv * dc).sum::<f64>())
            .sum();
        let objective = (n - 1) as f64 * dh + lin.penalty * slack + 0.5 * quad;
        let position_dual = [sol.z[self.row_position], sol.z[self.row_position + 1]];
        let rate_dual = match self.row_rate {
            Some(r0) => sol.z[r0..r0 + 2 * (n - 1)].to_vec(),
            None => Vec::new(),
        };
        Some(Step {
            da,
            dh,
            slack,
            objective,
            position_dual,
            rate_dual,
        })
    }
}

/// Emits the constraint rows of the step QP as `(row, col, value)` and their right-hand
/// sides; with `lin = None` only the pattern matters (values are placeholders, but every
/// structural entry is emitted). Returns (zero-cone rows, first position row, first rate
/// row).
fn emit_step_rows(
    spec: &Spec,
    lin: Option<&Linearisation>,
    put: &mut dyn FnMut(usize, usize, f64),
    b: &mut Vec<f64>,
) -> (usize, usize, Option<usize>) {
    let n = spec.n;
    let ih = n; // column of dh
    let nu = n + 1; // first slack column
    let zeros = vec![0.0; n];
    let (a, h, p, radius_a, radius_h, shift) = match lin {
        Some(l) => (l.a, l.h, l.p, l.radius_a, l.radius_h, l.position_shift),
        None => (&zeros[..], 1.0, [0.0; 2], 1.0, 1.0, [0.0; 2]),
    };
    let mut row = 0usize;
    // Heading: Σ w_i (a_i + da_i) = Δθ.
    let mut heading = 0.0;
    for (i, ai) in a.iter().enumerate() {
        let w = if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
        put(row, i, w);
        heading += w * ai;
    }
    b.push(spec.dtheta - heading);
    row += 1;
    // End curvatures: a_1 + da_1 = κ0 (h + dh).
    if let Some(k0) = spec.k0 {
        put(row, 0, 1.0);
        put(row, ih, -k0);
        b.push(k0 * h - a[0]);
        row += 1;
    }
    if let Some(kf) = spec.kf {
        put(row, n - 1, 1.0);
        put(row, ih, -kf);
        b.push(kf * h - a[n - 1]);
        row += 1;
    }
    // End position, linearised: P dh + h J da − ν⁺ + ν⁻ = target − h P.
    let row_position = row;
    for d in 0..2 {
        for i in 0..n {
            let j = lin.map_or(1.0, |l| l.jac[i][d]);
            put(row, i, h * j);
        }
        put(row, ih, if lin.is_some() { p[d] } else { 1.0 });
        put(row, nu + d, -1.0);
        put(row, nu + 2 + d, 1.0);
        b.push(spec.target[d] - h * p[d] + shift[d]);
        row += 1;
    }
    let zero_rows = row;
    // A knot pinned to a level |κ| ≤ κmax needs neither its bound nor its trust rows
    // (both follow from the pinning row and the trust region on dh).
    let pinned = |i: usize| (i == 0 && spec.k0.is_some()) || (i == n - 1 && spec.kf.is_some());
    // |a_i + da_i| ≤ κmax (h + dh).
    for (i, ai) in a.iter().enumerate() {
        if pinned(i) {
            continue;
        }
        for s in [1.0, -1.0] {
            put(row, i, s);
            put(row, ih, -spec.kmax);
            b.push(spec.kmax * h - s * ai);
            row += 1;
        }
    }
    // |Δa + Δda| ≤ σ (h² + 2h dh) (tangent of the convex h², an inner approximation).
    let row_rate = spec.sigma.map(|sigma| {
        let r0 = row;
        for i in 0..n - 1 {
            let diff = a[i + 1] - a[i];
            for s in [1.0, -1.0] {
                put(row, i + 1, s);
                put(row, i, -s);
                put(row, ih, -2.0 * sigma * h);
                b.push(sigma * h * h - s * diff);
                row += 1;
            }
        }
        r0
    });
    // Trust region on da, and on dh together with h_min ≤ h + dh ≤ h_max.
    for i in (0..n).filter(|&i| !pinned(i)) {
        for s in [1.0, -1.0] {
            put(row, i, s);
            b.push(radius_a);
            row += 1;
        }
    }
    put(row, ih, 1.0);
    b.push(radius_h.min(spec.h_max - h));
    row += 1;
    put(row, ih, -1.0);
    b.push(radius_h.min(h - spec.h_min));
    row += 1;
    // Slacks ≥ 0.
    for k in 0..4 {
        put(row, nu + k, -1.0);
        b.push(0.0);
        row += 1;
    }
    (zero_rows, row_position, row_rate)
}

/// Projects a guess `(a_g, h_g)` onto the linear constraints (heading, end curvatures,
/// curvature bounds, the rate bound linearised at `h_g`, `h_min ≤ h ≤ h_max`):
/// `min ½‖a − a_g‖² + ½·w·(h − h_g)²`. Returns `(a, h)` or `None` if clarabel finds no
/// solution.
pub(crate) fn project(spec: &Spec, a_g: &[f64], h_g: f64) -> Option<(Vec<f64>, f64)> {
    let n = spec.n;
    let nv = n + 1;
    let mut entries: Vec<(usize, usize)> = Vec::new();
    let mut vals = Vec::new();
    let mut b = Vec::new();
    let mut put = |r: usize, c: usize, v: f64| {
        entries.push((r, c));
        vals.push(v);
    };
    let mut row = 0;
    for i in 0..n {
        put(row, i, if i == 0 || i == n - 1 { 0.5 } else { 1.0 });
    }
    b.push(spec.dtheta);
    row += 1;
    if let Some(k0) = spec.k0 {
        put(row, 0, 1.0);
        put(row, n, -k0);
        b.push(0.0);
        row += 1;
    }
    if let Some(kf) = spec.kf {
        put(row, n - 1, 1.0);
        put(row, n, -kf);
        b.push(0.0);
        row += 1;
    }
    let zero_rows = row;
    for i in 0..n {
        for s in [1.0, -1.0] {
            put(row, i, s);
            put(row, n, -spec.kmax);
            b.push(0.0);
            row += 1;
        }
    }
    if let Some(sigma) = spec.sigma {
        for i in 0..n - 1 {
            for s in [1.0, -1.0] {
                put(row, i + 1, s);
                put(row, i, -s);
                put(row, n, -2.0 * sigma * h_g);
                b.push(-sigma * h_g * h_g);
                row += 1;
            }
        }
    }
    put(row, n, -1.0);
    b.push(-spec.h_min);
    row += 1;
    if spec.h_max.is_finite() {
        put(row, n, 1.0);
        b.push(spec.h_max);
        row += 1;
    }
    let a_pat = Pattern::new(row, nv, &entries);
    let mut a_vals = vec![0.0; vals.len()];
    for (k, v) in vals.iter().enumerate() {
        a_vals[a_pat.perm[k]] = *v;
    }
    let w = 10.0 / (h_g * h_g).max(1e-12);
    let p_entries: Vec<(usize, usize)> = (0..nv).map(|i| (i, i)).collect();
    let p_pat = Pattern::new(nv, nv, &p_entries);
    let mut p_vals = vec![1.0; nv];
    p_vals[n] = w;
    let mut q: Vec<f64> = a_g.iter().map(|v| -v).collect();
    q.push(-w * h_g);
    let cones = [ZeroConeT(zero_rows), NonnegativeConeT(row - zero_rows)];
    let mut solver = DefaultSolver::new(
        &p_pat.matrix(&p_vals),
        &q,
        &a_pat.matrix(&a_vals),
        &b,
        &cones,
        settings(1e-10),
    )
    .ok()?;
    solver.solve();
    let sol = &solver.solution;
    if !solved(sol.status) || sol.x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some((sol.x[..n].to_vec(), sol.x[n]))
}

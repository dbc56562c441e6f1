//! The trajectory problem in the optimiser's variables, shared by the SCP iteration
//! (`scp.rs`) and its convex sub-problems (`subproblem.rs`); kept apart so that the
//! iteration depends on the sub-problems and not the other way round.

/// The trajectory problem in the optimiser's variables (positions relative to the start).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spec {
    /// Number of knots (≥ 2).
    pub n: usize,
    /// Start heading.
    pub theta0: f64,
    /// Total turning θf − θ0 (unwrapped).
    pub dtheta: f64,
    /// End position minus start position.
    pub target: [f64; 2],
    /// Fixed start curvature (`None`: free).
    pub k0: Option<f64>,
    /// Fixed end curvature (`None`: free).
    pub kf: Option<f64>,
    /// Bound on |κ| at every knot.
    pub kmax: f64,
    /// Bound on |dκ/ds| (`None`: none).
    pub sigma: Option<f64>,
    /// Lower bound on the segment length h (from the problem's lower bound on the length).
    pub h_min: f64,
    /// Upper bound on the segment length h (may be infinite).
    pub h_max: f64,
}

//! Integration of a planar path whose curvature is linear between equally spaced knots
//! (a chain of clothoid segments), and the derivatives of its end point.
//!
//! With `n` knots, segment length `h` and scaled knots `a_i = h·κ_i`, the heading in
//! segment `j` at local parameter `t ∈ [0, 1]` (arc length `s = (j + t)·h`) is
//!
//! ```text
//! φ_j(t) = θ_j + a_j·(t − t²/2) + a_{j+1}·t²/2,   θ_j = θ_0 + Σ_{m<j} (a_m + a_{m+1})/2
//! ```
//!
//! so the end point is `h·P(a)` with `P(a) = Σ_j ∫₀¹ (cos φ_j, sin φ_j) dt`: only `P`
//! depends on the knots, and `φ_j` is linear in `a`. `P`, its Jacobian and its Hessian are
//! computed by the same Gauss–Legendre rule (8 nodes, exact for polynomials of degree 15;
//! a segment is split so that its heading changes by at most 2 rad per piece, which keeps
//! the quadrature error below 1e-17 relative).

/// Gauss–Legendre nodes on [0, 1] (8 points).
const GL_T: [f64; 8] = [
    0.019_855_071_751_231_856,
    0.101_666_761_293_186_64,
    0.237_233_795_041_835_5,
    0.408_282_678_752_175_1,
    0.591_717_321_247_825,
    0.762_766_204_958_164_5,
    0.898_333_238_706_813_4,
    0.980_144_928_248_768_2,
];

/// Gauss–Legendre weights on [0, 1] (sum 1).
const GL_W: [f64; 8] = [
    0.050_614_268_145_188_13,
    0.111_190_517_226_687_24,
    0.156_853_322_938_943_63,
    0.181_341_891_689_181,
    0.181_341_891_689_181,
    0.156_853_322_938_943_63,
    0.111_190_517_226_687_24,
    0.050_614_268_145_188_13,
];

/// Largest heading change handled by one 8-point rule before a segment is split.
const MAX_PHASE_PER_PIECE: f64 = 2.0;

/// How many pieces segment `[a0, a1]` is split into over `t ∈ [0, tmax]`.
fn pieces(a0: f64, a1: f64, tmax: f64) -> usize {
    // |φ'(t)| = |a0 + (a1 − a0)·t| ≤ max(|a0|, |a1|)
    let rate = a0.abs().max(a1.abs()) * tmax;
    if rate.is_finite() {
        ((rate / MAX_PHASE_PER_PIECE).ceil() as usize).clamp(1, 1 << 16)
    } else {
        1
    }
}

/// Local heading change of a segment at parameter t.
#[inline]
fn phase(a0: f64, a1: f64, t: f64) -> f64 {
    a0 * (t - 0.5 * t * t) + a1 * (0.5 * t * t)
}

/// `∫₀^tmax (cos, sin)(θ + phase(t)) dt` for one segment.
pub(crate) fn segment_offset(theta: f64, a0: f64, a1: f64, tmax: f64) -> [f64; 2] {
    let m = pieces(a0, a1, tmax);
    let width = tmax / m as f64;
    let mut acc = [0.0; 2];
    for k in 0..m {
        let lo = k as f64 * width;
        for q in 0..8 {
            let t = lo + GL_T[q] * width;
            let (s, c) = (theta + phase(a0, a1, t)).sin_cos();
            let w = GL_W[q] * width;
            acc[0] += w * c;
            acc[1] += w * s;
        }
    }
    acc
}

#[cfg(test)]
/// End heading `θ_0 + Σ (a_i + a_{i+1})/2`.
pub(crate) fn end_heading(theta0: f64, a: &[f64]) -> f64 {
    theta0 + a.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum::<f64>()
}

/// `P(a)`: the end point of the path with unit segment length (multiply by `h`).
pub(crate) fn unit_end_offset(theta0: f64, a: &[f64]) -> [f64; 2] {
    let mut th = theta0;
    let mut p = [0.0; 2];
    for w in a.windows(2) {
        let d = segment_offset(th, w[0], w[1], 1.0);
        p[0] += d[0];
        p[1] += d[1];
        th += 0.5 * (w[0] + w[1]);
    }
    p
}

/// Start pose of every segment and the end pose, `[x, y, heading]`, for scaled knots `a`
/// and segment length `h` (`a.len()` values; the last one is the end pose).
pub(crate) fn knot_poses(start: [f64; 3], a: &[f64], h: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(a.len());
    let [mut x, mut y, mut th] = start;
    out.push([x, y, th]);
    for w in a.windows(2) {
        let d = segment_offset(th, w[0], w[1], 1.0);
        x += h * d[0];
        y += h * d[1];
        th += 0.5 * (w[0] + w[1]);
        out.push([x, y, th]);
    }
    out
}

/// `P(a)`, its Jacobian and its Hessian, in reusable buffers.
#[derive(Debug, Clone, Default)]
pub(crate) struct EndDerivatives {
    /// `P(a)`.
    pub p: [f64; 2],
    /// `∂P/∂a_k` for every knot.
    pub jac: Vec<[f64; 2]>,
    /// `∂²P/∂a_k∂a_l`, row-major n × n, for x and y.
    pub hess: [Vec<f64>; 2],
}

impl EndDerivatives {
    /// Evaluates everything at `a` (allocation-free once the buffers have grown to `n`).
    pub(crate) fn evaluate(&mut self, theta0: f64, a: &[f64]) {
        let n = a.len();
        self.p = [0.0; 2];
        self.jac.clear();
        self.jac.resize(n, [0.0; 2]);
        for h in &mut self.hess {
            h.clear();
            h.resize(n * n, 0.0);
        }
        // Sum over earlier segments of the constant-weight moment, for the Jacobian.
        let mut th = theta0;
        for j in 0..n.saturating_sub(1) {
            let (a0, a1) = (a[j], a[j + 1]);
            // Moments of u = (cos, sin) against 1, α = t − t²/2, β = t²/2 and products.
            let mut m = [[0.0f64; 2]; 6]; // 1, α, β, αα, αβ, ββ
            let pcs = pieces(a0, a1, 1.0);
            let width = 1.0 / pcs as f64;
            for k in 0..pcs {
                let lo = k as f64 * width;
                for q in 0..8 {
                    let t = lo + GL_T[q] * width;
                    let al = t - 0.5 * t * t;
                    let be = 0.5 * t * t;
                    let (s, c) = (th + a0 * al + a1 * be).sin_cos();
                    let w = GL_W[q] * width;
                    let f = [w, w * al, w * be, w * al * al, w * al * be, w * be * be];
                    for (mi, fi) in m.iter_mut().zip(f) {
                        mi[0] += fi * c;
                        mi[1] += fi * s;
                    }
                }
            }
            self.p[0] += m[0][0];
            self.p[1] += m[0][1];
            // ∂φ_j/∂a_k = b_k + [k = j]·α + [k = j+1]·β with constant weights b_k:
            // segment 0 has none; segment j ≥ 1 has b_0 = ½, b_k = 1 (0 < k < j), b_j = ½.
            let b = |k: usize| -> f64 {
                if j == 0 || k > j {
                    0.0
                } else if k == 0 || k == j {
                    0.5
                } else {
                    1.0
                }
            };
            // g_k(t) = b_k + cα_k α + cβ_k β
            let ca = |k: usize| if k == j { 1.0 } else { 0.0 };
            let cb = |k: usize| if k == j + 1 { 1.0 } else { 0.0 };
            let last = j + 1; // g_k = 0 for k > j + 1
            for k in 0..=last {
                let (bk, ak, bek) = (b(k), ca(k), cb(k));
                // Jacobian: ∫ u⊥ g_k, u⊥ = (−sin, cos)
                let gx = bk * m[0][0] + ak * m[1][0] + bek * m[2][0];
                let gy = bk * m[0][1] + ak * m[1][1] + bek * m[2][1];
                self.jac[k][0] -= gy;
                self.jac[k][1] += gx;
                // Hessian: −∫ u g_k g_l
                for l in k..=last {
                    let (bl, al, bel) = (b(l), ca(l), cb(l));
                    for (d, hd) in self.hess.iter_mut().enumerate() {
                        let v = bk * bl * m[0][d]
                            + (bk * al + bl * ak) * m[1][d]
                            + (bk * bel + bl * bek) * m[2][d]
                            + ak * al * m[3][d]
                            + (ak * bel + bek * al) * m[4][d]
                            + bek * bel * m[5][d];
                        hd[k * n + l] -= v;
                        if l != k {
                            hd[l * n + k] -= v;
                        }
                    }
                }
            }
            th += 0.5 * (a0 + a1);
        }
    }
}

/// Samples `(x, y, heading, curvature)` along the path every `spacing` metres at most,
/// from `s = 0` to the end (both included; the last sample is the end point computed
/// exactly as [`unit_end_offset`] does).
pub(crate) fn sample(start: [f64; 3], kappa: &[f64], length: f64, spacing: f64) -> Vec<[f64; 4]> {
    let n = kappa.len();
    let k0 = kappa.first().copied().unwrap_or(0.0);
    if n < 2 || length <= 0.0 || !length.is_finite() {
        return vec![[start[0], start[1], start[2], k0]];
    }
    let h = length / (n - 1) as f64;
    let a: Vec<f64> = kappa.iter().map(|k| k * h).collect();
    let seg = knot_poses(start, &a, h);
    let count = if spacing > 0.0 && spacing.is_finite() {
        ((length / spacing).ceil() as usize).clamp(1, 10_000_000)
    } else {
        1
    };
    let mut out = Vec::with_capacity(count + 1);
    for i in 0..=count {
        if i == count {
            let e = seg[n - 1];
            out.push([e[0], e[1], e[2], kappa[n - 1]]);
            break;
        }
        let u = i as f64 / count as f64 * (n - 1) as f64;
        let j = (u.floor() as usize).min(n - 2);
        let t = (u - j as f64).clamp(0.0, 1.0);
        let s0 = seg[j];
        let (a0, a1) = (a[j], a[j + 1]);
        let d = if t == 0.0 {
            [0.0, 0.0]
        } else {
            segment_offset(s0[2], a0, a1, t)
        };
        out.push([
            s0[0] + h * d[0],
            s0[1] + h * d[1],
            s0[2] + phase(a0, a1, t),
            kappa[j] + (kappa[j + 1] - kappa[j]) * t,
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_weights_sum_to_one_and_integrate_degree_15() {
        let s: f64 = GL_W.iter().sum();
        assert!((s - 1.0).abs() < 1e-15);
        for deg in 0..=15 {
            let q: f64 = GL_T.iter().zip(GL_W).map(|(t, w)| w * t.powi(deg)).sum();
            assert!((q - 1.0 / (deg + 1) as f64).abs() < 1e-15, "degree {deg}");
        }
    }

    #[test]
    fn constant_curvature_is_a_circular_arc() {
        // κ = 0.2 over a length of 7.5 m, from heading 0.3.
        let (k, len, th0) = (0.2, 7.5, 0.3);
        let n = 10;
        let h = len / (n - 1) as f64;
        let a = vec![k * h; n];
        let p = unit_end_offset(th0, &a);
        let r = 1.0 / k;
        let th1 = th0 + k * len;
        let exact = [r * (th1.sin() - th0.sin()), -r * (th1.cos() - th0.cos())];
        assert!((h * p[0] - exact[0]).abs() < 1e-13);
        assert!((h * p[1] - exact[1]).abs() < 1e-13);
        assert!((end_heading(th0, &a) - th1).abs() < 1e-14);
    }

    #[test]
    fn long_arcs_are_split_and_stay_exact() {
        // Two full turns in one segment.
        let (k, len) = (1.0, 4.0 * std::f64::consts::PI + 1.0);
        let p = segment_offset(0.0, k * len, k * len, 1.0);
        let exact = [len.sin() / len, (1.0 - len.cos()) / len];
        assert!((p[0] - exact[0]).abs() < 1e-14 && (p[1] - exact[1]).abs() < 1e-14);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let a = [0.1, -0.3, 0.25, 0.4, -0.05, 0.0, 0.35];
        let th0 = 0.7;
        let mut d = EndDerivatives::default();
        d.evaluate(th0, &a);
        let p = unit_end_offset(th0, &a);
        assert!((p[0] - d.p[0]).abs() < 1e-15 && (p[1] - d.p[1]).abs() < 1e-15);
        let n = a.len();
        let eps = 1e-6;
        for k in 0..n {
            let mut ap = a;
            let mut am = a;
            ap[k] += eps;
            am[k] -= eps;
            let (pp, pm) = (unit_end_offset(th0, &ap), unit_end_offset(th0, &am));
            let mut dp = EndDerivatives::default();
            let mut dm = EndDerivatives::default();
            dp.evaluate(th0, &ap);
            dm.evaluate(th0, &am);
            for c in 0..2 {
                let fd = (pp[c] - pm[c]) / (2.0 * eps);
                assert!((fd - d.jac[k][c]).abs() < 1e-8, "jac {k} {c}");
                for l in 0..n {
                    let fd2 = (dp.jac[l][c] - dm.jac[l][c]) / (2.0 * eps);
                    assert!(
                        (fd2 - d.hess[c][k * n + l]).abs() < 1e-8,
                        "hess {k} {l} {c}"
                    );
                }
            }
        }
    }

    #[test]
    fn samples_end_at_the_end_point_and_respect_spacing() {
        let kappa = [0.0, 0.1, 0.2, 0.2, -0.1, 0.0];
        let len = 9.0;
        let s = sample([1.0, 2.0, 0.5], &kappa, len, 0.25);
        let h = len / 5.0;
        let a: Vec<f64> = kappa.iter().map(|k| k * h).collect();
        let e = *knot_poses([1.0, 2.0, 0.5], &a, h).last().unwrap();
        let last = s.last().unwrap();
        assert_eq!([last[0], last[1], last[2]], e);
        let p = unit_end_offset(0.5, &a);
        assert!((last[0] - 1.0 - h * p[0]).abs() < 1e-14);
        assert!((last[1] - 2.0 - h * p[1]).abs() < 1e-14);
        assert_eq!(s[0], [1.0, 2.0, 0.5, 0.0]);
        for w in s.windows(2) {
            let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            assert!(d <= 0.25 + 1e-12);
        }
    }
}

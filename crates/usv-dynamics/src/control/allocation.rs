//! Thrust allocation: generalised forces (X, Y, N) in BODY onto the vessel's azimuth
//! thrusters, with their magnitude limits (Fossen 2021, §11.2, the extended thrust
//! configuration).
//!
//! Each azimuth i at (x_i, y_i) gives a force (F_xi, F_yi) in BODY, so
//! X = Σ F_xi, Y = Σ F_yi, N = Σ (x_i F_yi − y_i F_xi): linear in u = (F_x1, F_y1, …),
//! τ = T u. The least-squares solution weighted by each thruster's size,
//! u = W⁻¹Tᵀ(T W⁻¹Tᵀ)⁻¹ τ with W = diag(1/f_max²), is computed once. Two cases:
//! - sailing, (X, N): sway is left free, as a rudder leaves it (two aft azimuths steer
//!   with their side force, 15.6 m aft, not with differential thrust, 2.7 m apart);
//! - on the spot, (X, Y, N): no net side force, so the vessel turns with differential thrust
//!   and stays where it is.
//!
//! When a thruster would exceed its limit, sailing, steering (N) keeps priority and surge is
//! reduced; on the spot, the position (X, Y) keeps priority and the yaw moment is reduced; if
//! the first alone saturates, all forces are scaled down together. Each thruster's force
//! becomes an azimuth within ±135° of ahead ([`AZIMUTH_SECTOR_RAD`]), pointing along the
//! force ahead or astern (reverse thrust), whichever the pod reaches sooner, and a thrust:
//! the force's projection on where the pod points now, so that while it turns it gives what
//! it can and never pushes the wrong way.

use nalgebra::DMatrix;
use thiserror::Error;

use crate::frames::wrap_angle;
use crate::model::{Command, State};
use crate::thruster::{ThrusterParams, ThrusterState};
use crate::vessel::MAX_THRUSTERS;

/// Which generalised forces to produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dofs {
    /// Surge force and yaw moment; sway is free.
    SurgeYaw,
    /// Surge, sway and yaw: for turning on the spot and holding a position.
    SurgeSwayYaw,
}

/// A vessel whose thrusters cannot produce what a follower needs.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AllocationError {
    /// The thrusters' geometry cannot produce these forces independently.
    #[error(
        "the vessel's {count} thruster(s) cannot produce {what} independently (turning on the \
         spot needs two thrusters apart across the hull, steering one away from the centre of \
         rotation)"
    )]
    CannotProduce {
        /// How many thrusters there are.
        count: usize,
        /// "surge force and yaw moment" or "surge, sway and yaw".
        what: &'static str,
    },
}

/// The allocation of one call: the command and whether a thruster hit its limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocated {
    /// The thruster commands.
    pub command: Command,
    /// A thruster hit its thrust limit: the forces were reduced.
    pub saturated: bool,
    /// The fraction of the surge force that was produced (1 unless saturated).
    pub surge_fraction: f64,
}

/// The precomputed allocation for one vessel.
///
/// ```
/// use usv_dynamics::control::allocation::{Allocation, Dofs};
/// use usv_dynamics::{model::State, vessel::Vessel};
/// let v = Vessel::gunnerus();
/// let a = Allocation::new(&v.thrusters).unwrap();
/// // a pure yaw moment on the spot: differential thrust, no net force
/// let out = a.allocate([0.0, 0.0, 1e5], Dofs::SurgeSwayYaw, &State::default());
/// let (p, s) = (out.command.thrusters[0], out.command.thrusters[1]);
/// assert!(p.thrust_n * p.angle_rad.cos() > 0.0 && s.thrust_n * s.angle_rad.cos() < 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct Allocation {
    thrusters: Vec<ThrusterParams>,
    /// Rows of W⁻¹Tᵀ(TW⁻¹Tᵀ)⁻¹ for (X, N): u_j = Σ_k surge_yaw[j][k] τ_k.
    surge_yaw: Vec<[f64; 2]>,
    /// The same for (X, Y, N), if the thrusters can produce them.
    surge_sway_yaw: Option<Vec<[f64; 3]>>,
    /// How far from ahead the azimuths are turned (rad; within their own limits).
    sector_rad: f64,
}

/// How far from ahead the allocation turns an azimuth, either way (rad): 135°. A pod that
/// followed its force round towards ±180° (as in a turn that brakes) has to swing the whole
/// way back when the force crosses astern: at 10°/s that is 15 s, and on the bundled
/// crossing the thrust was nil for 4 s of it while the hull drifted ashore. Within ±135°
/// (more than ±90°) every force can be pushed along, ahead or with reverse thrust, so a
/// force that swings aft is met by reversing the thrust (braking astern, as azimuth-driven
/// vessels brake) instead of by chasing it round.
pub const AZIMUTH_SECTOR_RAD: f64 = 0.75 * std::f64::consts::PI;

impl Allocation {
    /// Precomputes the allocation; refuses thrusters that cannot produce surge and yaw.
    pub fn new(thrusters: &[ThrusterParams]) -> Result<Self, AllocationError> {
        let n = thrusters.len();
        // rows X, Y, N of T; columns F_x, F_y of each thruster
        let mut t = DMatrix::<f64>::zeros(3, 2 * n);
        let mut w_inv = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for (i, th) in thrusters.iter().enumerate() {
            let [x, y, _] = th.position_m;
            t[(0, 2 * i)] = 1.0;
            t[(1, 2 * i + 1)] = 1.0;
            t[(2, 2 * i)] = -y;
            t[(2, 2 * i + 1)] = x;
            let f2 = th.max_thrust_n.max(-th.min_thrust_n).powi(2);
            w_inv[(2 * i, 2 * i)] = f2;
            w_inv[(2 * i + 1, 2 * i + 1)] = f2;
        }
        let pseudo_inverse = |rows: &[usize]| -> Option<DMatrix<f64>> {
            let tr = t.select_rows(rows);
            let gram = &tr * &w_inv * tr.transpose();
            // a well-conditioned Gram matrix, relative to its size
            let scale = gram.diagonal().max();
            let inv = gram.clone().try_inverse()?;
            (scale > 0.0 && gram.determinant().abs() > 1e-12 * scale.powi(rows.len() as i32))
                .then(|| &w_inv * tr.transpose() * inv)
        };
        let surge_yaw = pseudo_inverse(&[0, 2]).ok_or(AllocationError::CannotProduce {
            count: n,
            what: "surge force and yaw moment",
        })?;
        let surge_sway_yaw = pseudo_inverse(&[0, 1, 2]);
        Ok(Self {
            thrusters: thrusters.to_vec(),
            surge_yaw: (0..2 * n)
                .map(|j| [surge_yaw[(j, 0)], surge_yaw[(j, 1)]])
                .collect(),
            surge_sway_yaw: surge_sway_yaw.map(|p| {
                (0..2 * n)
                    .map(|j| [p[(j, 0)], p[(j, 1)], p[(j, 2)]])
                    .collect()
            }),
            sector_rad: AZIMUTH_SECTOR_RAD,
        })
    }

    /// The largest force (N) along generalised direction `dof` (0 surge, 1 sway, 2 yaw, in
    /// N·m) that the thrusters produce alone, the other two held at zero, by the on-the-spot
    /// allocation; 0 if they cannot turn on the spot. With two azimuths aft, pure sway is
    /// small: its side force also turns the hull, and only differential thrust across the
    /// hull (2.7 m off the centre line against 15.6 m aft on R/V Gunnerus) cancels that.
    pub fn max_pure_force(&self, dof: usize) -> f64 {
        let Some(p) = &self.surge_sway_yaw else {
            return 0.0;
        };
        self.thrusters
            .iter()
            .enumerate()
            .map(|(i, th)| {
                let per_unit = p[2 * i][dof].hypot(p[2 * i + 1][dof]);
                if per_unit > 0.0 {
                    th.max_thrust_n / per_unit
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether the thrusters can hold a position and turn on the spot.
    pub fn can_turn_on_the_spot(&self) -> bool {
        self.surge_sway_yaw.is_some()
    }

    /// Refuses thrusters that cannot turn on the spot (for a path that asks it).
    pub fn require_turn_on_the_spot(&self) -> Result<(), AllocationError> {
        if self.can_turn_on_the_spot() {
            Ok(())
        } else {
            Err(AllocationError::CannotProduce {
                count: self.thrusters.len(),
                what: "surge, sway and yaw",
            })
        }
    }

    /// Thruster commands for the forces `tau` = (X, Y, N) (N, N, N·m; Y is ignored under
    /// [`Dofs::SurgeYaw`], and under [`Dofs::SurgeSwayYaw`] when the thrusters cannot
    /// produce it). Allocation-free.
    pub fn allocate(&self, tau: [f64; 3], dofs: Dofs, state: &State) -> Allocated {
        let n = self.thrusters.len();
        // u = u_first + λ u_second, each thruster's (F_x, F_y): sailing, steering (N) comes
        // first and surge takes what is left; on the spot, the position (X, Y) comes first
        // and the yaw moment takes what is left, since a hull that slides off a pivot also
        // picks up a yaw moment from its sway (N_v v) that asks for still more
        let mut steer = [[0.0; 2]; MAX_THRUSTERS];
        let mut surge = [[0.0; 2]; MAX_THRUSTERS];
        for i in 0..n {
            for c in 0..2 {
                let j = 2 * i + c;
                match (&self.surge_sway_yaw, dofs) {
                    (Some(p), Dofs::SurgeSwayYaw) => {
                        steer[i][c] = p[j][0] * tau[0] + p[j][1] * tau[1];
                        surge[i][c] = p[j][2] * tau[2];
                    }
                    _ => {
                        let p = &self.surge_yaw[j];
                        steer[i][c] = p[1] * tau[2];
                        surge[i][c] = p[0] * tau[0];
                    }
                }
            }
        }
        // the largest share of steering, then of surge, that every thruster can give
        let mut steer_scale: f64 = 1.0;
        for (i, th) in self.thrusters.iter().enumerate() {
            let f = steer[i][0].hypot(steer[i][1]);
            if f > th.max_thrust_n {
                steer_scale = steer_scale.min(th.max_thrust_n / f);
            }
        }
        // steering alone beyond the limits: everything scaled together, so that the vessel
        // keeps some way on (a hull without speed cannot steer with side force)
        let mut surge_fraction: f64 = 1.0;
        if steer_scale < 1.0 {
            let mut scale: f64 = 1.0;
            for (i, th) in self.thrusters.iter().enumerate() {
                let f = (steer[i][0] + surge[i][0]).hypot(steer[i][1] + surge[i][1]);
                if f > th.max_thrust_n {
                    scale = scale.min(th.max_thrust_n / f);
                }
            }
            steer_scale = scale;
            surge_fraction = scale;
        } else {
            for (i, th) in self.thrusters.iter().enumerate() {
                surge_fraction =
                    surge_fraction.min(largest_share(steer[i], surge[i], th.max_thrust_n));
            }
        }
        let mut command = Command::default();
        for (i, th) in self.thrusters.iter().enumerate() {
            let fx = steer_scale * steer[i][0] + surge_fraction * surge[i][0];
            let fy = steer_scale * steer[i][1] + surge_fraction * surge[i][1];
            let sector = (
                th.min_angle_rad.max(-self.sector_rad),
                th.max_angle_rad.min(self.sector_rad),
            );
            command.thrusters[i] = thruster_command(th, sector, fx, fy, &state.thrusters[i]);
        }
        Allocated {
            command,
            saturated: steer_scale < 1.0 || surge_fraction < 1.0,
            surge_fraction,
        }
    }
}

/// The largest λ in [0, 1] with |a + λ b| ≤ f (|a| ≤ f).
fn largest_share(a: [f64; 2], b: [f64; 2], f: f64) -> f64 {
    let bb = b[0] * b[0] + b[1] * b[1];
    let ab = a[0] * b[0] + a[1] * b[1];
    let aa = a[0] * a[0] + a[1] * a[1];
    if aa + 2.0 * ab + bb <= f * f {
        return 1.0;
    }
    // bb > 0 here, since |a| ≤ f
    let disc = (ab * ab - bb * (aa - f * f)).max(0.0);
    ((-ab + disc.sqrt()) / bb).clamp(0.0, 1.0)
}

/// The thrust and azimuth that produce (F_x, F_y) from the pod's present state `now`.
///
/// The azimuth asked is the force's direction ahead or astern (reverse thrust), within the
/// sector, whichever the pod reaches sooner: its slew at the azimuth rate plus the change of
/// thrust at the thrust rate (a thruster whose own range leaves neither is turned to the
/// limit nearer the force). The thrust asked is the force's projection on the pod's present
/// direction: what the pod gives where it points now, reversed when it points more than 90°
/// away, so that it never pushes against the force while it turns.
fn thruster_command(
    th: &ThrusterParams,
    (lo, hi): (f64, f64),
    fx: f64,
    fy: f64,
    now: &ThrusterState,
) -> ThrusterState {
    use std::f64::consts::{PI, TAU};
    let (s, c) = now.angle_rad.sin_cos();
    let thrust_n = (fx * c + fy * s).clamp(th.min_thrust_n, th.max_thrust_n);
    let f = fx.hypot(fy);
    if f < 1e-3 * th.max_thrust_n {
        return ThrusterState {
            thrust_n,
            angle_rad: now.angle_rad,
        };
    }
    let ahead = fy.atan2(fx);
    let mut best = (f64::INFINITY, ahead.clamp(lo, hi));
    for (direction, thrust) in [(ahead, f), (wrap_angle(ahead + PI), -f)] {
        let thrust = thrust.clamp(th.min_thrust_n, th.max_thrust_n);
        for angle in [direction - TAU, direction, direction + TAU] {
            if !(lo..=hi).contains(&angle) {
                continue;
            }
            let time_s = (angle - now.angle_rad).abs() / th.angle_rate_rad_s
                + (thrust - now.thrust_n).abs() / th.thrust_rate_n_s;
            if time_s < best.0 {
                best = (time_s, angle);
            }
        }
    }
    ThrusterState {
        thrust_n,
        angle_rad: best.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel::Vessel;

    fn forces(thrusters: &[ThrusterParams], c: &Command) -> [f64; 3] {
        let mut tau = [0.0; 3];
        for (th, s) in thrusters.iter().zip(c.thrusters.iter()) {
            let f = th.force(s);
            tau[0] += f[0];
            tau[1] += f[1];
            tau[2] += f[5];
        }
        tau
    }

    /// A state whose pods already point where the command asks (no turning penalty).
    fn settled(a: &Allocation, tau: [f64; 3], dofs: Dofs) -> Allocated {
        let mut s = State::default();
        for _ in 0..3 {
            let out = a.allocate(tau, dofs, &s);
            for i in 0..a.thrusters.len() {
                s.thrusters[i].angle_rad = out.command.thrusters[i].angle_rad;
            }
        }
        a.allocate(tau, dofs, &s)
    }

    #[test]
    fn produces_the_asked_forces_within_limits() {
        let v = Vessel::gunnerus();
        let a = Allocation::new(&v.thrusters).unwrap();
        for tau in [[3e4, 0.0, 2e5], [-1e4, 0.0, -3e5], [5e4, 0.0, 0.0]] {
            let out = settled(&a, tau, Dofs::SurgeYaw);
            assert!(!out.saturated);
            let got = forces(&v.thrusters, &out.command);
            assert!((got[0] - tau[0]).abs() < 1.0 && (got[2] - tau[2]).abs() < 10.0);
        }
        let tau = [2e3, -1e3, 1e5];
        let got = forces(&v.thrusters, &settled(&a, tau, Dofs::SurgeSwayYaw).command);
        for k in 0..3 {
            assert!((got[k] - tau[k]).abs() < 1.0, "{got:?}");
        }
    }

    #[test]
    fn saturation_keeps_steering_and_cuts_surge() {
        let v = Vessel::gunnerus();
        let a = Allocation::new(&v.thrusters).unwrap();
        let out = settled(&a, [1e6, 0.0, 3e5], Dofs::SurgeYaw);
        assert!(out.saturated && out.surge_fraction < 1.0);
        let got = forces(&v.thrusters, &out.command);
        assert!((got[2] - 3e5).abs() < 10.0, "{got:?}");
        for (th, s) in v.thrusters.iter().zip(out.command.thrusters.iter()) {
            assert!(s.thrust_n.abs() <= th.max_thrust_n * (1.0 + 1e-9));
        }
    }

    #[test]
    fn pure_sway_of_aft_azimuths_is_limited_by_their_differential_thrust() {
        let v = Vessel::gunnerus();
        let a = Allocation::new(&v.thrusters).unwrap();
        let (th, [x, y, _]) = (&v.thrusters[0], v.thrusters[0].position_m);
        // Y at x aft turns the hull by x·Y; differential thrust ±F_x at ±y cancels it, so
        // the thrust F of each pod covers F_y = Y/2 and F_x = |x| Y/(2|y|) (the allocation's
        // least-squares split leaves nothing else)
        let expected = 2.0 * th.max_thrust_n / (1.0 + (x / y).powi(2)).sqrt();
        let got = a.max_pure_force(1);
        assert!(
            (got - expected).abs() < 1e-6 * expected,
            "{got} vs {expected}"
        );
        let out = settled(&a, [0.0, 0.999 * got, 0.0], Dofs::SurgeSwayYaw);
        assert!(!out.saturated);
        let f = forces(&v.thrusters, &out.command);
        assert!(
            (f[1] - 0.999 * got).abs() < 1.0 && f[2].abs() < 10.0,
            "{f:?}"
        );
        assert!(settled(&a, [0.0, 1.01 * got, 0.0], Dofs::SurgeSwayYaw).saturated);
        assert_eq!(
            Allocation::new(&v.thrusters[..1])
                .unwrap()
                .max_pure_force(1),
            0.0
        );
    }

    #[test]
    fn a_force_that_swings_aft_is_met_within_the_sector_and_never_pushed_against() {
        let th = &Vessel::gunnerus().thrusters[0];
        let sector = (-AZIMUTH_SECTOR_RAD, AZIMUTH_SECTOR_RAD);
        let f = 2e4;
        for now_deg in (-135..=135).step_by(15) {
            for thrust_n in [-f, 0.0, f] {
                let now = ThrusterState {
                    thrust_n,
                    angle_rad: f64::from(now_deg).to_radians(),
                };
                for force_deg in (-180..180).step_by(10) {
                    let (fs, fc) = f64::from(force_deg).to_radians().sin_cos();
                    let out = thruster_command(th, sector, f * fc, f * fs, &now);
                    assert!(out.angle_rad.abs() <= AZIMUTH_SECTOR_RAD + 1e-12);
                    // the thrust along where the pod points now helps the force
                    let along =
                        out.thrust_n * (now.angle_rad - f64::from(force_deg).to_radians()).cos();
                    assert!(along >= -1e-6, "{now:?} {force_deg} {out:?}");
                }
            }
        }
        // the case that ran a hull ashore: the pod at 132°, pushing ahead, and the force just
        // across astern (−166°): reverse thrust at 14°, and meanwhile the pod still pushes
        let now = ThrusterState {
            thrust_n: f,
            angle_rad: 132f64.to_radians(),
        };
        let (fs, fc) = (-166f64).to_radians().sin_cos();
        let out = thruster_command(th, sector, f * fc, f * fs, &now);
        assert!((out.angle_rad - 14f64.to_radians()).abs() < 1e-9, "{out:?}");
        assert!(out.thrust_n > 0.4 * f, "{out:?}");
    }

    #[test]
    fn one_thruster_cannot_turn_on_the_spot() {
        let v = Vessel::gunnerus();
        let a = Allocation::new(&v.thrusters[..1]).unwrap();
        assert!(a.require_turn_on_the_spot().is_err());
        let mut centred = v.thrusters[0].clone();
        centred.position_m = [0.0, 0.0, 2.0];
        assert!(Allocation::new(&[centred]).is_err());
    }
}

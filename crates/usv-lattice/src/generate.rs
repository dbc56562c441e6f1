//! Control-set generation (Pivtoraiko & Kelly, "Generating near minimal spanning control
//! sets for constrained motion planning in discrete state spaces", 2005; the thesis' fig. 5.5).
//!
//! For every start state (heading, curvature, speed) and every end target (heading change,
//! curvature, speed) allowed by the spec, search the L∞ rings around the start cell, nearest
//! first, for end cells that admit a feasible trajectory no longer than `length_factor` ×
//! the Euclidean distance. By default the cheapest such cell within `max_ring` wins (the
//! thesis' set follows this rule); [`EndCellRule::NearestRing`] takes the cheapest cell of
//! the first ring that has one, as Pivtoraiko proposed. Ties go to the first cell in ring
//! order (see [`ring_cells`]).
//!
//! Only canonical start headings are solved; the others are images under the grid's
//! symmetries ([`GridSymmetry`]), which map lattice cells to lattice cells exactly.
//!
//! The last step computes the set's free-space heuristic table with the search's lattice
//! Dijkstra ([`FreeSpaceTable::compute`]): generation sits above both [`crate::primitive`]
//! and [`crate::search`], so that neither depends on the other's caller.

use std::f64::consts::{PI, TAU};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use thiserror::Error;

use crate::lattice::heading::angle_difference;
use crate::lattice::spec::{EndCellRule, SpecError};
use crate::lattice::{HeadingSet, LatticeSpec};
use crate::primitive::footprint::Footprint;
use crate::primitive::optimise::{self, TrajectoryProblem};
use crate::primitive::speed_profile::SpeedProfile;
use crate::primitive::swath::swath;
use crate::primitive::symmetry::GridSymmetry;
use crate::primitive::{EndState, MotionState, Pose, Primitive, PrimitiveSet};
use crate::search::{CostModel, FreeSpaceTable, LatticeGraph};

/// Generation failed before any primitive was solved.
#[derive(Debug, Error)]
pub enum GenerateError {
    /// The spec is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The spec's footprint is unusable (the footprint error's message).
    #[error("footprint: {0}")]
    Footprint(String),
    /// The generated set could not be indexed for its free-space heuristic table.
    #[error("free-space heuristic table: {0}")]
    Heuristic(String),
}

/// The free-space table the spec asks for (`[heuristic] free_space_radius_cells`), computed on
/// the set's lattice as planners build it: default cost model, swaths at the spec's swath
/// resolution.
fn free_space_table(set: &PrimitiveSet) -> Result<Option<FreeSpaceTable>, GenerateError> {
    let radius = set.spec.heuristic.free_space_radius();
    if radius == 0 || set.primitives.is_empty() {
        return Ok(None);
    }
    let lattice = LatticeGraph::with_swath_resolution(
        set,
        &CostModel::default(),
        set.spec.swath_cell_size_m(),
    )
    .map_err(|e| GenerateError::Heuristic(e.to_string()))?;
    Ok(Some(FreeSpaceTable::compute(&lattice, radius)))
}

/// What generation made, and which requested connections no end cell could serve.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The primitives (and, if the spec asks for one, the free-space heuristic table).
    pub set: PrimitiveSet,
    /// (start, end heading, end curvature index, end speed index) with no feasible end cell
    /// within `max_ring`.
    pub unreachable: Vec<(MotionState, u16, u8, u8)>,
    /// Trajectory problems solved (including rejected candidates).
    pub solves: usize,
}

/// An end target of a start state: the heading change and the end levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Target {
    heading_change: i32,
    curvature: u8,
    speed: u8,
}

/// Generates the control set of `spec`. `progress(done, total)` is called from worker
/// threads as connections finish, one call at a time and with `done` rising by one each
/// call, so a progress bar or a Python callback never sees it go backwards. The result is the same, byte for byte, whatever the number
/// of rayon threads.
///
/// ```no_run
/// use usv_lattice::lattice::LatticeSpec;
/// use usv_lattice::generate::generate;
/// let spec = LatticeSpec::from_toml_file("primitives/thesis.toml".as_ref()).unwrap();
/// let generated = generate(&spec, &|_, _| {}).unwrap();
/// assert!(!generated.set.primitives.is_empty());
/// ```
pub fn generate(
    spec: &LatticeSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Generated, GenerateError> {
    spec.validate()?;
    let headings = spec.heading_set()?;
    let footprint =
        Footprint::new(&spec.footprint).map_err(|e| GenerateError::Footprint(e.to_string()))?;
    let images = canonical_images(spec, &headings);

    let mut jobs = Vec::new();
    for (heading, &(canonical, _)) in images.iter().enumerate() {
        if canonical != heading {
            continue;
        }
        for (speed, level) in spec.speeds.iter().enumerate() {
            for curvature in 0..level.curvatures_1_m.len() {
                let start = MotionState {
                    heading: heading as u16,
                    curvature: curvature as u8,
                    speed: speed as u8,
                };
                for target in targets(spec, start) {
                    jobs.push((start, target));
                }
            }
        }
    }

    // The count and the call share one lock: with an atomic count alone, two workers could
    // report 6 before 5.
    let done = Mutex::new(0usize);
    let total = jobs.len();
    let results: Vec<(Option<Primitive>, usize)> = jobs
        .par_iter()
        .map(|&(start, target)| {
            let out = connect(spec, &headings, footprint.reach_m(), start, target);
            let mut count = done.lock().unwrap_or_else(|p| p.into_inner());
            *count += 1;
            progress(*count, total);
            out
        })
        .collect();

    let solves = results.iter().map(|r| r.1).sum();
    let mut unreachable = Vec::new();
    let mut canonical_prims = Vec::new();
    for ((start, target), (prim, _)) in jobs.iter().zip(results) {
        match prim {
            Some(p) => canonical_prims.push(p),
            None => unreachable.push((
                *start,
                wrap_index(
                    i32::from(start.heading) + target.heading_change,
                    headings.len(),
                ),
                target.curvature,
                target.speed,
            )),
        }
    }

    // Every heading takes the primitives of its canonical heading through its symmetry.
    let mut primitives: Vec<Primitive> = (0..headings.len())
        .into_par_iter()
        .flat_map_iter(|heading| {
            let (canonical, symmetry) = images[heading];
            let maps = SymmetryMaps::new(spec, &headings, symmetry)
                .expect("checked when images were chosen");
            canonical_prims
                .iter()
                .filter(move |p| usize::from(p.start.heading) == canonical)
                .map(move |p| maps.apply(p))
                .collect::<Vec<_>>()
        })
        .map(|mut p| {
            p.swath = swath(&p.poses, &footprint, spec.swath_cell_size_m());
            p
        })
        .collect();
    primitives.sort_by_key(|p| (p.start, p.end));
    let mut set = PrimitiveSet::new(spec.clone(), primitives);
    set.free_space = free_space_table(&set)?.map(Arc::new);
    Ok(Generated {
        set,
        unreachable,
        solves,
    })
}

/// The end targets the spec asks of `start`.
fn targets(spec: &LatticeSpec, start: MotionState) -> Vec<Target> {
    let s0 = usize::from(start.speed);
    let v0 = spec.speeds[s0].speed_m_s;
    let mut out = Vec::new();
    for (s1, level) in spec.speeds.iter().enumerate() {
        let v1 = level.speed_m_s;
        // Neighbouring levels only, and never through a change of direction.
        if s0.abs_diff(s1) > spec.generation.max_speed_step || v0 * v1 < 0.0 {
            continue;
        }
        for &heading_change in &spec.heading_changes {
            if v0 == 0.0 && v1 == 0.0 && heading_change == 0 {
                continue;
            }
            for curvature in 0..level.curvatures_1_m.len() {
                out.push(Target {
                    heading_change,
                    curvature: curvature as u8,
                    speed: s1 as u8,
                });
            }
        }
    }
    out
}

/// The total turning of a heading change, unwrapped: positive to the left. A change of half
/// the heading count is ±π by its sign.
fn turning_rad(headings: &HeadingSet, from: usize, change: i32) -> f64 {
    let n = headings.len();
    let to = usize::from(wrap_index(from as i32 + change, n));
    if 2 * change.unsigned_abs() as usize == n {
        return PI.copysign(f64::from(change));
    }
    angle_difference(headings.angle_rad(to), headings.angle_rad(from))
}

fn wrap_index(i: i32, n: usize) -> u16 {
    i.rem_euclid(n as i32) as u16
}

/// Cells of the L∞ ring `r` in a fixed order: by dx, then dy, ascending.
pub fn ring_cells(r: i32) -> impl Iterator<Item = [i32; 2]> {
    (-r..=r).flat_map(move |dx| {
        (-r..=r)
            .filter(move |dy| dx.abs().max(dy.abs()) == r)
            .map(move |dy| [dx, dy])
    })
}

/// Finds the primitive of one (start, target) connection; returns it (if any) and the
/// number of trajectory problems solved.
fn connect(
    spec: &LatticeSpec,
    headings: &HeadingSet,
    reach_m: f64,
    start: MotionState,
    target: Target,
) -> (Option<Primitive>, usize) {
    let (s0, s1) = (usize::from(start.speed), usize::from(target.speed));
    let (l0, l1) = (&spec.speeds[s0], &spec.speeds[s1]);
    let end_heading = wrap_index(
        i32::from(start.heading) + target.heading_change,
        headings.len(),
    );
    let turning = turning_rad(headings, usize::from(start.heading), target.heading_change);
    let heading0 = headings.angle_rad(usize::from(start.heading));
    let end = EndState {
        dx_cells: 0,
        dy_cells: 0,
        heading: end_heading,
        curvature: target.curvature,
        speed: target.speed,
    };

    if l0.speed_m_s == 0.0 && l1.speed_m_s == 0.0 {
        let rate = l0
            .turn_rate_rad_s
            .expect("validated: speed 0 has a turn rate");
        return (
            Some(turn_on_the_spot(
                spec.resolution_m,
                reach_m,
                start,
                end,
                heading0,
                turning,
                rate,
            )),
            0,
        );
    }

    // Limits that hold over the whole primitive: the tighter of the moving levels.
    let moving: Vec<_> = [l0, l1]
        .into_iter()
        .filter(|l| l.speed_m_s != 0.0)
        .collect();
    let max_curvature = moving
        .iter()
        .map(|l| l.max_curvature_1_m)
        .fold(f64::INFINITY, f64::min);
    let max_rate = moving
        .iter()
        .filter_map(|l| l.max_curvature_rate_1_m2)
        .reduce(f64::min);
    let accel = [l0, l1]
        .iter()
        .filter_map(|l| l.max_accel_m_s2)
        .reduce(f64::min);
    let kappa0 = l0.curvatures_1_m[usize::from(start.curvature)];
    let kappa1 = l1.curvatures_1_m[usize::from(target.curvature)];
    if kappa0.abs() > max_curvature || kappa1.abs() > max_curvature {
        return (None, 0);
    }
    // Reversing is solved as sailing forward along the direction of travel (heading + π);
    // with ψ' = v κ and v < 0 the path's own curvature is −κ.
    let reverse = l0.speed_m_s < 0.0 || l1.speed_m_s < 0.0;
    let (travel0, path_sign) = if reverse {
        (heading0 + PI, -1.0)
    } else {
        (heading0, 1.0)
    };

    let continuous = spec.generation.continuous_curvature;
    let v_max = l0.speed_m_s.abs().max(l1.speed_m_s.abs());
    let r_m = spec.resolution_m;
    let min_radius = 1.0 / max_curvature;
    // No cell is reached in less than the turning and the change of speed take.
    let change_m = SpeedProfile::change_length(l0.speed_m_s, l1.speed_m_s, accel);
    let min_length_m = min_turning_length(
        turning,
        path_sign * kappa0,
        path_sign * kappa1,
        max_curvature,
        max_rate,
        continuous,
    )
    .max(change_m);
    if !min_length_m.is_finite() {
        return (None, 0);
    }
    let mut solves = 0;
    // Candidate end cells with a lower bound on their length: Dubins' length bounds every
    // curvature-bounded path from below, and no cell is nearer than the turning and the
    // change of speed take. Cells beyond the length factor are dropped unsolved.
    let mut candidates = Vec::new();
    for ring in 1..=spec.generation.max_ring as i32 {
        for (order, [dx, dy]) in ring_cells(ring).enumerate() {
            let (x, y) = (f64::from(dx) * r_m, f64::from(dy) * r_m);
            let max_length = spec.generation.length_factor * x.hypot(y);
            let goal = [x, y, travel0 + turning];
            let lower_bound_m =
                optimise::dubins_length([0.0, 0.0, travel0], goal, min_radius).max(min_length_m);
            if lower_bound_m <= max_length {
                candidates.push(Candidate {
                    ring,
                    order,
                    dx,
                    dy,
                    lower_bound_m,
                    max_length,
                    goal,
                });
            }
        }
    }
    // Solve the most promising first; stop when no candidate left can beat the best.
    let rule = spec.generation.end_cell;
    match rule {
        EndCellRule::Cheapest => candidates.sort_by(|a, b| {
            a.lower_bound_m
                .total_cmp(&b.lower_bound_m)
                .then((a.ring, a.order).cmp(&(b.ring, b.order)))
        }),
        EndCellRule::NearestRing => candidates.sort_by(|a, b| {
            a.ring
                .cmp(&b.ring)
                .then(a.lower_bound_m.total_cmp(&b.lower_bound_m))
                .then(a.order.cmp(&b.order))
        }),
    }
    let mut best: Option<(f64, (i32, usize), Primitive)> = None;
    for &Candidate {
        ring,
        order,
        dx,
        dy,
        lower_bound_m,
        max_length,
        goal,
    } in &candidates
    {
        let (x, y) = (goal[0], goal[1]);
        if let Some((best_cost, (best_ring, _), _)) = &best {
            let beyond_ring = rule == EndCellRule::NearestRing && ring > *best_ring;
            if beyond_ring || *best_cost < lower_bound_m / v_max {
                break;
            }
        }
        let problem = TrajectoryProblem {
            start: [0.0, 0.0, travel0],
            start_curvature_1_m: continuous.then_some(path_sign * kappa0),
            end: goal,
            end_curvature_1_m: continuous.then_some(path_sign * kappa1),
            knots: spec.generation.knots,
            max_curvature_1_m: max_curvature,
            max_curvature_rate_1_m2: max_rate,
            max_length_m: Some(max_length),
        };
        solves += 1;
        let Ok(trajectory) = optimise::solve(&problem) else {
            continue;
        };
        let Some(profile) =
            SpeedProfile::new(l0.speed_m_s, l1.speed_m_s, accel, trajectory.length_m)
        else {
            continue;
        };
        let duration = profile.duration_s();
        let curvature_cost =
            integral_of_squared_curvature(&trajectory.curvature_knots_1_m, trajectory.length_m);
        let cost = duration
            + spec.cost.curvature_weight * curvature_cost
            + if reverse {
                spec.cost.reverse_weight * duration
            } else {
                0.0
            };
        // Ties go to the first cell in (ring, ring order).
        if best
            .as_ref()
            .is_some_and(|(c, key, _)| (*c, *key) <= (cost, (ring, order)))
        {
            continue;
        }
        let spacing = r_m / 4.0;
        let samples = trajectory.sample([0.0, 0.0, travel0], spacing);
        let last = samples.len() - 1;
        let sign = if l0.speed_m_s < 0.0 || l1.speed_m_s < 0.0 {
            -1.0
        } else {
            1.0
        };
        let poses = samples
            .iter()
            .enumerate()
            .map(|(i, &[px, py, travel, kappa])| {
                let s = trajectory.length_m * i as f64 / last as f64;
                let heading = if reverse { travel - PI } else { travel };
                Pose {
                    x_m: if i == last { x } else { px },
                    y_m: if i == last { y } else { py },
                    heading_rad: if i == last {
                        heading0 + turning
                    } else {
                        heading
                    },
                    curvature_1_m: path_sign * kappa,
                    speed_m_s: sign * profile.speed_at(s),
                    t_s: profile.time_at(s),
                }
            })
            .collect();
        let end = EndState {
            dx_cells: dx,
            dy_cells: dy,
            ..end
        };
        let primitive = Primitive {
            start,
            end,
            curvature_knots_1_m: trajectory
                .curvature_knots_1_m
                .iter()
                .map(|k| path_sign * k)
                .collect(),
            length_m: trajectory.length_m,
            duration_s: duration,
            cost,
            cost_multiplier: 1,
            poses,
            swath: Vec::new(),
        };
        best = Some((cost, (ring, order), primitive));
    }
    (best.map(|(_, _, p)| p), solves)
}

/// The shortest arc length in which the heading can turn by `turning_rad` with |κ| ≤
/// `max_curvature`, |dκ/ds| ≤ `max_rate` and (if `pinned`) the curvature going from `kappa0`
/// to `kappa1`; infinite if no length can. A lower bound on every primitive of the
/// connection, so cells that cannot beat it are never solved.
pub fn min_turning_length(
    turning_rad: f64,
    kappa0: f64,
    kappa1: f64,
    max_curvature: f64,
    max_rate: Option<f64>,
    pinned: bool,
) -> f64 {
    let Some(rate) = max_rate.filter(|_| pinned) else {
        return turning_rad.abs() / max_curvature;
    };
    // Turn left without loss of generality.
    let (k0, k1, target) = if turning_rad >= 0.0 {
        (kappa0, kappa1, turning_rad)
    } else {
        (-kappa0, -kappa1, -turning_rad)
    };
    // The most turning a length L allows: curvature up at the rate limit, capped, then down
    // to the end level.
    let most_turning = |l: f64| {
        let a = (max_curvature - k0) / rate;
        let b = (max_curvature - k1) / rate;
        if a + b <= l {
            (k0 + max_curvature) / 2.0 * a
                + max_curvature * (l - a - b)
                + (k1 + max_curvature) / 2.0 * b
        } else {
            let s = ((k1 - k0) / rate + l) / 2.0;
            k0 * s + rate * s * s / 2.0 + k1 * (l - s) + rate * (l - s).powi(2) / 2.0
        }
    };
    let mut lo = (k1 - k0).abs() / rate;
    if most_turning(lo) >= target {
        return lo;
    }
    let mut hi = lo.max(1.0);
    while most_turning(hi) < target {
        hi *= 2.0;
        if hi > 1e7 {
            return f64::INFINITY;
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if most_turning(mid) >= target {
            hi = mid
        } else {
            lo = mid
        }
    }
    lo
}

/// An end cell worth solving for, with its bounds.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    ring: i32,
    order: usize,
    dx: i32,
    dy: i32,
    lower_bound_m: f64,
    max_length: f64,
    goal: [f64; 3],
}

/// ∫κ² ds of a curvature linear between equally spaced knots.
fn integral_of_squared_curvature(knots: &[f64], length_m: f64) -> f64 {
    if knots.len() < 2 {
        return 0.0;
    }
    let h = length_m / (knots.len() - 1) as f64;
    knots
        .windows(2)
        .map(|w| h * (w[0] * w[0] + w[0] * w[1] + w[1] * w[1]) / 3.0)
        .sum()
}

/// A turn on the spot at `rate_rad_s`, sampled so that the footprint's farthest point moves
/// at most a quarter cell between poses.
fn turn_on_the_spot(
    resolution_m: f64,
    reach_m: f64,
    start: MotionState,
    end: EndState,
    heading0: f64,
    turning: f64,
    rate: f64,
) -> Primitive {
    let step = (resolution_m / 4.0) / reach_m.max(1e-3);
    let n = (turning.abs() / step).ceil().max(1.0) as usize;
    let duration = turning.abs() / rate;
    let poses = (0..=n)
        .map(|i| {
            let f = i as f64 / n as f64;
            Pose {
                x_m: 0.0,
                y_m: 0.0,
                heading_rad: heading0 + f * turning,
                curvature_1_m: 0.0,
                speed_m_s: 0.0,
                t_s: f * duration,
            }
        })
        .collect();
    Primitive {
        start,
        end,
        curvature_knots_1_m: Vec::new(),
        length_m: 0.0,
        duration_s: duration,
        cost: duration,
        cost_multiplier: 1,
        poses,
        swath: Vec::new(),
    }
}

/// For each heading: its canonical heading and the symmetry that maps the canonical one onto
/// it. A heading is canonical when no earlier canonical heading maps onto it.
fn canonical_images(spec: &LatticeSpec, headings: &HeadingSet) -> Vec<(usize, GridSymmetry)> {
    let maps: Vec<SymmetryMaps> = GridSymmetry::all()
        .into_iter()
        .filter_map(|s| SymmetryMaps::new(spec, headings, s))
        .collect();
    let mut images: Vec<(usize, GridSymmetry)> = Vec::with_capacity(headings.len());
    for h in 0..headings.len() {
        let found = (0..h).filter(|&c| images[c].0 == c).find_map(|c| {
            maps.iter()
                .find(|m| m.heading[c] == h)
                .map(|m| (c, m.symmetry))
        });
        images.push(found.unwrap_or((h, GridSymmetry::IDENTITY)));
    }
    images
}

/// A grid symmetry with its action on the spec's heading and curvature indices; exists only
/// when the spec is invariant under it.
struct SymmetryMaps {
    symmetry: GridSymmetry,
    heading: Vec<usize>,
    /// Per speed level, the image of each curvature index.
    curvature: Vec<Vec<usize>>,
    resolution_m: f64,
    headings_rad: Vec<f64>,
}

impl SymmetryMaps {
    fn new(spec: &LatticeSpec, headings: &HeadingSet, symmetry: GridSymmetry) -> Option<Self> {
        let heading = (0..headings.len())
            .map(|h| {
                let d = symmetry.apply_cell(headings.direction(h));
                headings
                    .directions()
                    .iter()
                    .position(|&e| e[0] * d[1] == e[1] * d[0] && e[0] * d[0] + e[1] * d[1] > 0)
            })
            .collect::<Option<Vec<_>>>()?;
        if symmetry.mirror
            && spec
                .heading_changes
                .iter()
                .any(|c| !spec.heading_changes.contains(&-c))
        {
            return None;
        }
        let curvature = spec
            .speeds
            .iter()
            .map(|l| {
                l.curvatures_1_m
                    .iter()
                    .map(|&k| {
                        l.curvatures_1_m
                            .iter()
                            .position(|&m| m == symmetry.apply_curvature(k))
                    })
                    .collect::<Option<Vec<_>>>()
            })
            .collect::<Option<Vec<_>>>()?;
        let headings_rad = (0..headings.len()).map(|h| headings.angle_rad(h)).collect();
        Some(Self {
            symmetry,
            heading,
            curvature,
            resolution_m: spec.resolution_m,
            headings_rad,
        })
    }

    fn apply(&self, p: &Primitive) -> Primitive {
        let s = self.symmetry;
        let [dx, dy] = s.apply_cell([p.end.dx_cells, p.end.dy_cells]);
        let start = MotionState {
            heading: self.heading[usize::from(p.start.heading)] as u16,
            curvature: self.curvature[usize::from(p.start.speed)][usize::from(p.start.curvature)]
                as u8,
            speed: p.start.speed,
        };
        let end = EndState {
            dx_cells: dx,
            dy_cells: dy,
            heading: self.heading[usize::from(p.end.heading)] as u16,
            curvature: self.curvature[usize::from(p.end.speed)][usize::from(p.end.curvature)] as u8,
            speed: p.end.speed,
        };
        let last = p.poses.len().saturating_sub(1);
        // Headings stay continuous along the primitive, from the start state's own angle;
        // the last one is the end state's angle up to whole turns.
        let start_rad = self.headings_rad[usize::from(start.heading)];
        let turns = |a: f64, b: f64| ((a - b) / TAU).round() * TAU;
        let offset = p
            .poses
            .first()
            .map_or(0.0, |q| turns(start_rad, s.apply_heading(q.heading_rad)));
        let poses = p
            .poses
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let (x, y) = s.apply_point(q.x_m, q.y_m);
                let heading = s.apply_heading(q.heading_rad) + offset;
                let heading = match i {
                    0 => start_rad,
                    _ if i == last => {
                        let end_rad = self.headings_rad[usize::from(end.heading)];
                        end_rad + turns(heading, end_rad)
                    }
                    _ => heading,
                };
                Pose {
                    x_m: x,
                    y_m: y,
                    heading_rad: heading,
                    curvature_1_m: s.apply_curvature(q.curvature_1_m),
                    ..*q
                }
            })
            .collect();
        debug_assert!(self.resolution_m > 0.0);
        Primitive {
            start,
            end,
            curvature_knots_1_m: p
                .curvature_knots_1_m
                .iter()
                .map(|&k| s.apply_curvature(k))
                .collect(),
            poses,
            swath: Vec::new(),
            ..p.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_length_bounds() {
        // No rate bound: the arc at the curvature bound.
        assert!((min_turning_length(1.0, 0.0, 0.0, 0.2, None, true) - 5.0).abs() < 1e-12);
        // Rate 0.01 1/m², κ from 0 to 0.1 and back: 10 m up, 10 m down turn 1 rad exactly.
        assert!((min_turning_length(1.0, 0.0, 0.0, 0.1, Some(0.01), true) - 20.0).abs() < 1e-9);
        // A plateau: 2 rad = 1 rad of ramps + 10 m at 0.1 1/m.
        assert!((min_turning_length(2.0, 0.0, 0.0, 0.1, Some(0.01), true) - 30.0).abs() < 1e-9);
        // Right turns mirror left ones.
        let left = min_turning_length(0.5, 0.02, -0.01, 0.05, Some(0.003), true);
        let right = min_turning_length(-0.5, -0.02, 0.01, 0.05, Some(0.003), true);
        assert_eq!(left, right);
        // Going from one curvature to another takes |Δκ| / rate even without turning.
        assert!(min_turning_length(0.0, -0.01, 0.01, 0.05, Some(0.001), true) >= 20.0 - 1e-9);
    }
}

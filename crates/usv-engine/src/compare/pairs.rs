//! Seeded start and goal pairs on a map: both in open water with a clearance, far enough
//! apart to be a problem, each heading along the line between them.

use serde::{Deserialize, Serialize};

use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::map::{DistanceField, OccupancyMap, Outside};

use crate::pose::MapPose;

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed, portable sequence for a seed.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The sequence of `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next number.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A start and a goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    /// The start (at rest).
    pub start: MapPose,
    /// The goal (at rest).
    pub goal: MapPose,
}

/// A seed per map: the comparison's seed mixed with the map's name, so that adding a map
/// changes no other map's pairs.
pub fn map_seed(seed: u64, name: &str) -> u64 {
    name.bytes().fold(seed ^ 0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// Up to `count` pairs on `map` from `seed`: cell centres whose distance to every blocked
/// cell and to the map's edge is at least `clearance_m`, start and goal at least
/// `separation_m` apart; headings from start to goal. Fewer if the map has too little
/// open water (after 1000 draws per pair).
///
/// ```
/// use usv_engine::compare::sample_pairs;
/// let map = usv_engine::bundled::crossing().unwrap().map;
/// let a = sample_pairs(&map, 3, 7, 20.0, 200.0);
/// assert_eq!(a, sample_pairs(&map, 3, 7, 20.0, 200.0));
/// assert_eq!(a.len(), 3);
/// ```
pub fn sample_pairs(
    map: &OccupancyMap,
    count: usize,
    seed: u64,
    clearance_m: f64,
    separation_m: f64,
) -> Vec<Pair> {
    let field = map.distance_field(Outside::Occupied);
    pairs_in(map, &field, count, seed, clearance_m, separation_m)
}

/// As [`sample_pairs`], polling `cancel` once a row of the map's distance field (the slow
/// part on a large map: seconds on 8000 × 8000 cells); the same pairs when not cancelled.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_engine::compare::{sample_pairs, sample_pairs_cancellable};
/// use usv_engine::lattice::cancel::{Cancel, Cancelled};
/// let map = usv_engine::bundled::crossing().unwrap().map;
/// let pairs = sample_pairs_cancellable(&map, 3, 7, 20.0, 200.0, Cancel::NEVER);
/// assert_eq!(pairs, Ok(sample_pairs(&map, 3, 7, 20.0, 200.0)));
/// let raised = AtomicBool::new(true);
/// let cancel = Cancel::new(Some(&raised));
/// assert_eq!(sample_pairs_cancellable(&map, 3, 7, 20.0, 200.0, cancel), Err(Cancelled));
/// ```
pub fn sample_pairs_cancellable(
    map: &OccupancyMap,
    count: usize,
    seed: u64,
    clearance_m: f64,
    separation_m: f64,
    cancel: Cancel<'_>,
) -> Result<Vec<Pair>, Cancelled> {
    let field = DistanceField::new_cancellable(map, Outside::Occupied, cancel)?;
    Ok(pairs_in(
        map,
        &field,
        count,
        seed,
        clearance_m,
        separation_m,
    ))
}

/// The pairs of [`sample_pairs`], drawn with the map's distance field.
fn pairs_in(
    map: &OccupancyMap,
    field: &DistanceField,
    count: usize,
    seed: u64,
    clearance_m: f64,
    separation_m: f64,
) -> Vec<Pair> {
    let (w, h) = (map.width(), map.height());
    let mut rng = SplitMix64::new(seed);
    let draw = |rng: &mut SplitMix64| -> Option<(f64, f64)> {
        for _ in 0..1000 {
            let col = (rng.unit() * f64::from(w)) as i32;
            let row = (rng.unit() * f64::from(h)) as i32;
            if f64::from(field.distance(col, row)) >= clearance_m {
                return Some(map.cell_center(col, row));
            }
        }
        None
    };
    let mut pairs = Vec::with_capacity(count);
    'pairs: for _ in 0..count {
        for _ in 0..1000 {
            let (Some(s), Some(g)) = (draw(&mut rng), draw(&mut rng)) else {
                break 'pairs;
            };
            if (g.0 - s.0).hypot(g.1 - s.1) >= separation_m {
                let heading = (g.1 - s.1).atan2(g.0 - s.0);
                pairs.push(Pair {
                    start: MapPose::at_rest(s.0, s.1, heading),
                    goal: MapPose::at_rest(g.0, g.1, heading),
                });
                continue 'pairs;
            }
        }
        break;
    }
    pairs
}

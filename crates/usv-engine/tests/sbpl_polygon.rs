//! A polygon robot on graded SBPL grids: usv's A* finds the cost SBPL finds. The oracle is a
//! Dijkstra over SBPL's (x, y, θ) states that applies `GetActionCost` as SBPL's source
//! states it, recomputed here from the raw grid values and the `.mprim`'s poses (only the
//! rasterisation of the polygon at a pose, SBPL's `get_2d_footprint_cells`, is the crate's):
//! centre cells price the action and must be below `cost_inscribed_thresh`; the footprint's
//! cells over the motion (less those at its first pose) must be below `obsthresh` only
//! where the centre cells reach `cost_possibly_circumscribed_thresh`.

mod sbpl_oracle;
use sbpl_oracle::{FootprintCheck, actions, data, sbpl_optimum, usv_cost};

use std::f64::consts::TAU;

use usv_engine::lattice::format::{
    SbplEnvironment, read_mprim_file, read_sbpl_env, read_sbpl_env_file, sbpl_env_to_string,
};

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) as u32
    }
    fn below(&mut self, n: u32) -> u32 {
        self.next() % n.max(1)
    }
}

/// A graded grid with random thresholds (inscribed below, at or above obsthresh; the
/// circumscribed threshold anywhere from 0 up), values on every side of each.
fn random_env(base: &SbplEnvironment, rng: &mut Lcg) -> SbplEnvironment {
    let mut env = base.clone();
    let (w, h) = (24u32, 18u32);
    env.width = w;
    env.height = h;
    env.obsthresh = 20 + rng.below(30) as i32;
    env.cost_inscribed_thresh = env.obsthresh - 6 + rng.below(10) as i32;
    env.cost_possibly_circumscribed_thresh =
        rng.below(env.cost_inscribed_thresh as u32 + 2) as i32 - 1;
    let lo = env.obsthresh.min(env.cost_inscribed_thresh);
    let hi = env.obsthresh.max(env.cost_inscribed_thresh);
    env.cells = (0..w * h)
        .map(|_| match rng.below(100) {
            0..=54 => 0,
            55..=79 => 1 + rng.below(lo as u32 - 1) as u8,
            80..=87 if hi > lo => (lo as u32 + rng.below((hi - lo) as u32)) as u8,
            _ => (hi as u32 + rng.below(3)) as u8,
        })
        .collect();
    let r = env.cellsize_m;
    let mut cell = |rng: &mut Lcg| {
        let (x, y) = (rng.below(w), rng.below(h));
        env.cells[(y * w + x) as usize] = 0;
        let theta = f64::from(rng.below(16)) * TAU / 16.0;
        [(f64::from(x) + 0.5) * r, (f64::from(y) + 0.5) * r, theta]
    };
    let start = cell(rng);
    let goal = cell(rng);
    env.start = start;
    env.goal = goal;
    // Through the writer and reader, as a file made with these tools would be.
    read_sbpl_env(&sbpl_env_to_string(&env)).unwrap()
}

const POLYGONS: [&[[f64; 2]]; 3] = [
    // 3 × 1.6 cells, centred.
    &[
        [0.0375, 0.02],
        [-0.0375, 0.02],
        [-0.0375, -0.02],
        [0.0375, -0.02],
    ],
    // A triangle ahead of the centre.
    &[[0.05, 0.0], [-0.015, 0.025], [-0.015, -0.025]],
    // Off centre, longer to the back.
    &[[0.02, 0.015], [-0.06, 0.015], [-0.06, -0.02], [0.02, -0.02]],
];

#[test]
fn polygons_on_graded_grids_cost_what_sbpl_finds() {
    let base = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let mut rng = Lcg(0x5B_91_2C);
    let (mut found, mut condition_matters) = (0, 0);
    for case in 0..36 {
        let env = random_env(&base, &mut rng);
        let polygon = POLYGONS[case % POLYGONS.len()];
        let acts = actions(&env, &mprim, polygon);
        let oracle = sbpl_optimum(&env, &acts, FootprintCheck::Sbpl);
        let always = sbpl_optimum(&env, &acts, FootprintCheck::Always);
        let never = sbpl_optimum(&env, &acts, FootprintCheck::Never);
        let ours = usv_cost(env.clone(), &mprim, polygon);
        assert_eq!(
            ours,
            oracle.map(|c| c as f64),
            "case {case}: obsthresh {} inscribed {} circumscribed {}",
            env.obsthresh,
            env.cost_inscribed_thresh,
            env.cost_possibly_circumscribed_thresh
        );
        found += usize::from(oracle.is_some());
        condition_matters += usize::from(oracle != always || oracle != never);
    }
    assert!(found >= 12, "only {found} of 36 cases have a path");
    assert!(
        condition_matters >= 5,
        "the circumscribed condition decides only {condition_matters} of 36 cases"
    );
}

/// A point robot where `cost_inscribed_thresh` is above `obsthresh`: SBPL lets an
/// intermediate centre cell cost up to the former, the end cells only up to the latter.
#[test]
fn a_point_with_inscribed_above_obsthresh_costs_what_sbpl_finds() {
    let base = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let mut rng = Lcg(0x9E_37_79);
    let (mut found, mut between) = (0, 0);
    for case in 0..12 {
        let mut env = random_env(&base, &mut rng);
        env.cost_inscribed_thresh = env.obsthresh + 1 + rng.below(8) as i32;
        let acts = actions(&env, &mprim, &[]);
        let oracle = sbpl_optimum(&env, &acts, FootprintCheck::Sbpl);
        // What blocking every cell from obsthresh on would give.
        let mut blocked = env.clone();
        blocked.cost_inscribed_thresh = env.obsthresh;
        let strict = sbpl_optimum(&blocked, &acts, FootprintCheck::Sbpl);
        let ours = usv_cost(env, &mprim, &[]);
        assert_eq!(ours, oracle.map(|c| c as f64), "case {case}");
        found += usize::from(oracle.is_some());
        between += usize::from(oracle != strict);
    }
    assert!(found >= 4, "only {found} of 12 cases have a path");
    assert!(
        between >= 1,
        "no case passes a centre cell between the thresholds"
    );
}

/// A corridor one cell wide of value 5 between obstacles: the polygon, three cells wide,
/// overlaps the walls all along. SBPL checks the footprint only where the centre cells
/// reach `cost_possibly_circumscribed_thresh`: at 6 it plans through (over cells costing
/// 5, so × 6), at 5 it refuses every action and there is no path.
#[test]
fn the_footprint_is_checked_only_from_the_circumscribed_threshold() {
    let base = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let polygon: &[[f64; 2]] = &[[0.02, 0.02], [-0.02, 0.02], [-0.02, -0.02], [0.02, -0.02]];
    let mut env = base.clone();
    let (w, h) = (30u32, 7u32);
    env.width = w;
    env.height = h;
    env.obsthresh = 50;
    env.cost_inscribed_thresh = 50;
    env.cells = (0..w * h)
        .map(|k| if k / w == 3 { 5 } else { 60 })
        .collect();
    let r = env.cellsize_m;
    env.start = [2.5 * r, 3.5 * r, 0.0];
    env.goal = [22.5 * r, 3.5 * r, 0.0];
    for (circumscribed, plans) in [(6, true), (5, false), (0, false)] {
        env.cost_possibly_circumscribed_thresh = circumscribed;
        let acts = actions(&env, &mprim, polygon);
        let oracle = sbpl_optimum(&env, &acts, FootprintCheck::Sbpl);
        let ours = usv_cost(env.clone(), &mprim, polygon);
        assert_eq!(
            ours,
            oracle.map(|c| c as f64),
            "circumscribed {circumscribed}"
        );
        assert_eq!(ours.is_some(), plans, "circumscribed {circumscribed}");
        if let Some(cost) = ours {
            // 20 cells straight ahead at 1 m/s over cells of 5: two 8-cell moves and four
            // 1-cell moves (200 ms and 25 ms each), × 6.
            assert_eq!(cost, 6.0 * (2.0 * 200.0 + 4.0 * 25.0));
        }
    }
    // The accepted plan's footprint lies on the walls: what SBPL accepts, usv accepts.
    let acts = actions(&env, &mprim, polygon);
    let straight = acts
        .iter()
        .find(|a| a.start_angle == 0 && a.end == (1, 0, 0))
        .unwrap();
    assert!(straight.footprint.iter().any(|&(_, y)| y != 0));
}

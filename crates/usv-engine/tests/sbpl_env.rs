//! SBPL's own environment and primitives, read unchanged, give SBPL's optimal cost: usv's
//! A* against a Dijkstra that applies SBPL's `GetActionCost` (written here from SBPL's
//! source, not from usv's code) on the file's grid and the `.mprim`'s poses.

mod sbpl_oracle;
use sbpl_oracle::{FootprintCheck, actions, data, sbpl_optimum};

use std::f64::consts::FRAC_PI_4;

use usv_engine::files::SbplProblem;
use usv_engine::lattice::format::{
    MprimSet, SbplEnvironment, SbplFootprint, read_mprim_file, read_sbpl_env, read_sbpl_env_file,
    sbpl_env_to_string,
};
use usv_engine::{PlanOptions, Planner};

/// SBPL's optimum for a point robot.
fn point_optimum(env: &SbplEnvironment, mprim: &MprimSet) -> Option<u64> {
    sbpl_optimum(env, &actions(env, mprim, &[]), FootprintCheck::Sbpl)
}

/// usv's optimum for a point robot.
fn usv_cost(env: SbplEnvironment, mprim: &MprimSet) -> Option<f64> {
    sbpl_oracle::usv_cost(env, mprim, &[])
}

#[test]
fn sbpl_env1_with_pr2_mprim_reads_unchanged_and_costs_what_sbpl_finds() {
    let env = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let oracle = point_optimum(&env, &mprim).expect("SBPL finds a path on env1");
    let ours = usv_cost(env, &mprim).expect("usv finds a path on env1");
    assert_eq!(ours, oracle as f64);
}

/// Graded variants of env1 (values below obsthresh priced as SBPL prices them), and random
/// walls: usv's optimum equals SBPL's on each, and both agree on when there is no path.
#[test]
fn graded_and_random_sbpl_grids_cost_what_sbpl_finds() {
    let base = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let mut state = 0x5B_91_u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as u32
    };
    let mut found = 0;
    for case in 0..12 {
        let mut env = base.clone();
        env.width = 24;
        env.height = 20;
        env.obsthresh = 20;
        env.cost_inscribed_thresh = 20;
        env.cells = (0..24 * 20)
            .map(|_| match next() % 10 {
                0 => 20,
                1 | 2 => (next() % 19) as u8,
                _ => 0,
            })
            .collect();
        env.start = [0.0125, 0.0125, 0.0];
        env.goal = [0.5875, 0.4875, f64::from(case % 4) * FRAC_PI_4 * 2.0];
        env.cells[0] = 0;
        env.cells[24 * 20 - 24 + 23] = 0;
        // Through the writer and reader, as a file made with these tools would be.
        let env = read_sbpl_env(&sbpl_env_to_string(&env)).unwrap();
        let oracle = point_optimum(&env, &mprim);
        let ours = usv_cost(env, &mprim);
        assert_eq!(ours, oracle.map(|c| c as f64), "case {case}");
        found += usize::from(oracle.is_some());
    }
    assert!(found >= 6, "only {found} of 12 cases have a path");
}

#[test]
fn mismatched_files_are_refused_and_polygons_on_graded_grids_plan() {
    let env = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let thesis = read_mprim_file(&data("thesis_test1.mprim")).unwrap();
    let e = SbplProblem::new(env.clone(), &thesis, SbplFootprint::Point).unwrap_err();
    assert!(e.to_string().contains("resolution"), "{e}");
    let square = SbplFootprint::Polygon(vec![
        [0.01, 0.01],
        [-0.01, 0.01],
        [-0.01, -0.01],
        [0.01, -0.01],
    ]);
    let plan = |env: SbplEnvironment| {
        let problem = SbplProblem::new(env, &mprim, square.clone()).unwrap();
        let planner = Planner::new(problem.map, problem.set, &problem.planner_options).unwrap();
        let options = PlanOptions {
            goal_tolerance_m: Some(0.0),
            ..PlanOptions::default()
        };
        planner
            .plan(&problem.start, &problem.goal, &options)
            .unwrap()
            .cost
    };
    // On env1 a small polygon plans, at least at the point's cost.
    let on_env1 = plan(env.clone());
    assert!(on_env1 >= usv_cost(env.clone(), &mprim).unwrap());
    // Once refused: a graded grid (env1's walls at 5 = obsthresh, its start cell at 3, so
    // the first action costs × 4), and cost_inscribed_thresh below obsthresh (the walls
    // then only refuse centres: the footprint may lie on them, never at a higher cost).
    let mut graded = env.clone();
    graded.obsthresh = 5;
    graded.cost_inscribed_thresh = 5;
    graded.cells.iter_mut().for_each(|v| *v *= 5);
    let start = env.start_cell();
    graded.cells[(start.y * env.width + start.x) as usize] = 3;
    assert!(plan(graded) > on_env1);
    let mut inscribed = env.clone();
    inscribed.obsthresh = 2;
    assert!(plan(inscribed) <= on_env1);
}

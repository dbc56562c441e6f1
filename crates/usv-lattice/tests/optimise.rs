//! The primitive trajectory optimiser: optimality against closed forms, Dubins and the
//! thesis' CasADi/IPOPT solutions; constraints on every accepted solution; typed errors.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use proptest::prelude::*;
use usv_lattice::primitive::optimise::{
    OptimiseError, Trajectory, TrajectoryProblem, dubins_length, satisfies, solve,
};

/// Problem with free start and end curvature.
fn free(start: [f64; 3], end: [f64; 3], kmax: f64) -> TrajectoryProblem {
    TrajectoryProblem {
        start_curvature_1_m: None,
        end_curvature_1_m: None,
        ..TrajectoryProblem::new(start, end, kmax)
    }
}

/// End pose by an independent integration: composite Simpson's rule (400 panels per
/// segment) on the closed-form heading, instead of the library's Gauss–Legendre rule.
fn simpson_end(start: [f64; 3], t: &Trajectory) -> [f64; 3] {
    let k = &t.curvature_knots_1_m;
    let n = k.len();
    let h = t.length_m / (n - 1) as f64;
    let [mut x, mut y, mut th] = start;
    let m = 400;
    for j in 0..n - 1 {
        let (k0, k1) = (k[j], k[j + 1]);
        let heading = |s: f64| th + k0 * s + (k1 - k0) * s * s / (2.0 * h);
        let (mut sx, mut sy) = (0.0, 0.0);
        for i in 0..=m {
            let s = h * i as f64 / m as f64;
            let w = if i == 0 || i == m {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sx += w * heading(s).cos();
            sy += w * heading(s).sin();
        }
        x += sx * h / (3.0 * m as f64);
        y += sy * h / (3.0 * m as f64);
        th = heading(h);
    }
    [x, y, th]
}

/// Every constraint of `p`, checked here from scratch (not with the library's check).
fn assert_feasible(p: &TrajectoryProblem, t: &Trajectory) {
    let k = &t.curvature_knots_1_m;
    assert_eq!(k.len(), p.knots);
    let tol = 1e-9;
    for (i, v) in k.iter().enumerate() {
        assert!(
            v.abs() <= p.max_curvature_1_m + tol,
            "knot {i}: {v} in {p:?}"
        );
    }
    if let Some(k0) = p.start_curvature_1_m {
        assert!((k[0] - k0).abs() <= tol);
    }
    if let Some(kf) = p.end_curvature_1_m {
        assert!((k[k.len() - 1] - kf).abs() <= tol);
    }
    let h = t.length_m / (k.len() - 1) as f64;
    if let Some(sigma) = p.max_curvature_rate_1_m2 {
        for w in k.windows(2) {
            assert!((w[1] - w[0]).abs() / h <= sigma + tol, "rate in {p:?}");
        }
    }
    if let Some(l) = p.max_length_m {
        assert!(t.length_m <= l + tol);
    }
    for e in [t.end_pose(p.start), simpson_end(p.start, t)] {
        let pos = (e[0] - p.end[0]).hypot(e[1] - p.end[1]);
        assert!(pos <= 1e-6, "end position error {pos} in {p:?}");
        assert!(
            (e[2] - p.end[2]).abs() <= 1e-6,
            "end heading error in {p:?}"
        );
    }
    assert!(satisfies(p, t));
    let d = dubins_length(p.start, p.end, 1.0 / p.max_curvature_1_m);
    assert!(
        t.length_m >= d - 1e-9,
        "shorter than Dubins: {} < {d}",
        t.length_m
    );
}

#[test]
fn straight_moves_have_the_euclidean_length() {
    for (start, end) in [
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [12.0, 0.0, 0.0]),
        ([0.0, 0.0, FRAC_PI_4], [1.0, 1.0, FRAC_PI_4]),
        ([2.0, -1.0, 0.5f64.atan()], [6.0, 1.0, 0.5f64.atan()]),
        ([0.0, 0.0, -3.0 * FRAC_PI_4], [-3.0, -3.0, -3.0 * FRAC_PI_4]),
    ] {
        let p = TrajectoryProblem::new(start, end, 0.2);
        let t = solve(&p).unwrap();
        let d = (end[0] - start[0]).hypot(end[1] - start[1]);
        assert!((t.length_m - d).abs() <= 1e-9 * d, "{} vs {d}", t.length_m);
        assert_feasible(&p, &t);
    }
}

#[test]
fn quarter_circle_and_semicircle() {
    // Free start and end curvature: the arcs of radius 5 m are representable exactly.
    let p = free([0.0, 0.0, 0.0], [5.0, 5.0, FRAC_PI_2], 0.2);
    let t = solve(&p).unwrap();
    assert!((t.length_m - 7.853_981_634).abs() <= 1e-3, "{}", t.length_m);
    assert_feasible(&p, &t);
    let p = free([0.0, 0.0, 0.0], [0.0, 10.0, PI], 0.2);
    let t = solve(&p).unwrap();
    assert!(
        (t.length_m - 15.707_963_268).abs() <= 1e-3,
        "{}",
        t.length_m
    );
    assert_feasible(&p, &t);
    // The same half turn asked to the right must go the long way round.
    let p = free([0.0, 0.0, 0.0], [0.0, 10.0, -PI], 0.2);
    let t = solve(&p).unwrap();
    assert_feasible(&p, &t);
    assert!(t.length_m > 15.708 + 1.0);
    // With the start curvature pinned to 0 the quarter circle is not representable (the
    // arc needs κ = 0.2 at s = 0), and no other path of that turning reaches (5, 5) near
    // it: the solution swings out to the right first (about 47 m), but it must be found.
    let p = TrajectoryProblem {
        end_curvature_1_m: None,
        max_length_m: Some(100.0),
        ..TrajectoryProblem::new([0.0, 0.0, 0.0], [5.0, 5.0, FRAC_PI_2], 0.2)
    };
    let t = solve(&p).unwrap_or_else(|e| panic!("pinned start curvature: {e}"));
    assert_feasible(&p, &t);
    assert!(t.length_m > 7.854 + 1e-3);
    assert!(t.length_m < 100.0);
}

/// The thesis' 10 base primitives (start heading, end x, end y, end heading, length).
/// Provenance: ../shared/reference/thesis_base_primitives.json, from skaihoj/masters-thesis
/// StateLattice/MP1.p (pickle of path5.py output), the CasADi/IPOPT problem with
/// |κ| ≤ 0.2 1/m, 10 knots, length ≤ 2 × Euclidean. The headings there are rounded to 6
/// decimals (0.785398 …); they are multiples of π/4 here. Its knots show that the thesis
/// constrained neither start nor end curvature (e.g. κ = 0.2 at both ends of the quarter
/// circle, −0.2 at the end of the last one), so the comparison uses free end curvatures.
const THESIS: [(f64, f64, f64, f64, f64); 10] = [
    (0.0, 1.0, 0.0, 0.0, 1.0),
    (0.0, 5.0, 2.0, FRAC_PI_4, 5.486_545_789_254_706_5),
    (0.0, 5.0, 5.0, FRAC_PI_2, 7.854_027_142_711_407_4),
    (0.0, 4.0, 9.0, 3.0 * FRAC_PI_4, 12.441_071_826_917_291),
    (0.0, 0.0, 10.0, PI, 15.708_072_362_122_33),
    (FRAC_PI_4, 1.0, 1.0, FRAC_PI_4, 1.414_213_562_362_988_1),
    (FRAC_PI_4, 2.0, 5.0, FRAC_PI_2, 5.486_547_555_523_725_5),
    (FRAC_PI_4, 0.0, 8.0, 3.0 * FRAC_PI_4, 8.785_430_010_392_677),
    (FRAC_PI_4, -4.0, 9.0, PI, 12.441_123_817_805_979),
    (FRAC_PI_4, -8.0, 6.0, 5.0 * FRAC_PI_4, 18.767_819_194_386_43),
];

fn thesis_problem(i: usize, free_ends: bool) -> TrajectoryProblem {
    let (h0, x, y, h1, _) = THESIS[i];
    let mut p = TrajectoryProblem::new([0.0, 0.0, h0], [x, y, h1], 0.2);
    if free_ends {
        p.start_curvature_1_m = None;
        p.end_curvature_1_m = None;
    }
    p.max_length_m = Some(2.0 * x.hypot(y));
    p
}

#[test]
fn thesis_base_primitives_are_matched_or_beaten() {
    let mut worst_gap: f64 = 0.0;
    for (i, &(_, x, y, _, thesis)) in THESIS.iter().enumerate() {
        let p = thesis_problem(i, true);
        let t = solve(&p).unwrap_or_else(|e| panic!("primitive {i}: {e}"));
        assert_feasible(&p, &t);
        let d = dubins_length(p.start, p.end, 5.0);
        println!(
            "thesis {i} ({x}, {y}): ours {:.6} m, thesis {thesis:.6} m, diff {:+.3} mm, \
             Dubins {d:.6} m, {} iterations",
            t.length_m,
            (t.length_m - thesis) * 1e3,
            t.iterations
        );
        assert!(
            t.length_m <= thesis + 1e-3,
            "primitive {i}: {} > {thesis}",
            t.length_m
        );
        worst_gap = worst_gap.max(t.length_m / d - 1.0);
    }
    println!(
        "thesis set: largest gap to Dubins {:.2} %",
        worst_gap * 100.0
    );
}

#[test]
fn thesis_base_primitives_with_zero_end_curvature() {
    // The lattice's own setting (start and end on curvature level 0). Arcs of radius
    // 1/κmax are then not representable, and several of these ends cannot be reached
    // within 2 × Euclidean at all (the exact quarter circle is the only path of its
    // turning that reaches (5, 5)); whatever is accepted must be feasible and no shorter
    // than the free-end optimum.
    for i in 0..THESIS.len() {
        let p = thesis_problem(i, false);
        match solve(&p) {
            Ok(t) => {
                assert_feasible(&p, &t);
                let free = solve(&thesis_problem(i, true)).unwrap();
                assert!(t.length_m >= free.length_m - 1e-9);
                println!("zero-end {i}: {:.6} m", t.length_m);
            }
            Err(e) => {
                assert!(matches!(e, OptimiseError::NotConverged { .. }), "{e}");
                println!("zero-end {i}: {e}");
            }
        }
    }
    // The straight ones and the gentle turns must be found.
    for i in [0, 1, 5, 6, 7] {
        assert!(solve(&thesis_problem(i, false)).is_ok(), "primitive {i}");
    }
}

/// Ends on a 3 m grid 5–17 m from the origin, all 8 headings (turning in (−π, π]).
fn grid() -> Vec<([f64; 3], [f64; 3])> {
    let mut out = Vec::new();
    for h0 in [0.0, FRAC_PI_4] {
        for ix in (-12..=12).step_by(3) {
            for iy in (-12..=12).step_by(3) {
                if ix * ix + iy * iy < 25 {
                    continue;
                }
                for k in -3..=4 {
                    let end = [ix as f64, iy as f64, h0 + k as f64 * FRAC_PI_4];
                    out.push(([0.0, 0.0, h0], end));
                }
            }
        }
    }
    out
}

#[test]
fn never_shorter_than_dubins_and_close_to_it_where_representable() {
    let mut worst_gap: f64 = 0.0;
    let mut solved = 0;
    for (start, end) in grid() {
        let euclid = end[0].hypot(end[1]);
        for free_ends in [true, false] {
            let mut p = TrajectoryProblem::new(start, end, 0.2);
            if free_ends {
                p.start_curvature_1_m = None;
                p.end_curvature_1_m = None;
            }
            p.max_length_m = Some(2.0 * euclid);
            match solve(&p) {
                Ok(t) => {
                    assert_feasible(&p, &t);
                    solved += 1;
                    if free_ends {
                        let d = dubins_length(start, end, 5.0);
                        worst_gap = worst_gap.max(t.length_m / d - 1.0);
                    }
                }
                Err(e) => assert!(
                    matches!(
                        e,
                        OptimiseError::NotConverged { .. } | OptimiseError::Infeasible { .. }
                    ),
                    "{e}"
                ),
            }
        }
    }
    println!(
        "grid: {solved} of {} solved; largest gap to Dubins (free ends) {:.2} %",
        2 * grid().len(),
        worst_gap * 100.0
    );
    // Most of the grid is out of reach within 2 × Euclidean at R = 5 m (ends behind or
    // beside the start); the rest must be solved.
    assert!(solved >= 300, "{solved}");

    // Representable Dubins paths: single arcs of radius 1/κmax (free end curvature) and
    // straight lines. Within 0.1 % (in fact to solver precision).
    for deg in [10.0f64, 30.0, 45.0, 90.0, 135.0, 180.0] {
        for side in [1.0, -1.0] {
            let (r, phi) = (5.0, side * deg.to_radians());
            let end = [r * phi.abs().sin(), side * r * (1.0 - phi.cos()), phi];
            let p = free([0.0, 0.0, 0.0], end, 0.2);
            let t = solve(&p).unwrap();
            let d = dubins_length(p.start, p.end, 5.0).min(r * phi.abs());
            assert!(t.length_m <= d * 1.001, "arc {deg}°: {} vs {d}", t.length_m);
            assert!((t.length_m - r * phi.abs()).abs() < 1e-6);
            assert_feasible(&p, &t);
        }
    }
}

#[test]
fn curvature_rate_bound_is_respected() {
    let base = TrajectoryProblem {
        max_length_m: Some(30.0),
        ..TrajectoryProblem::new([0.0, 0.0, 0.0], [8.0, 8.0, FRAC_PI_2], 0.2)
    };
    let unbounded = solve(&base).unwrap();
    assert_feasible(&base, &unbounded);
    for sigma in [0.1, 0.05] {
        let p = TrajectoryProblem {
            max_curvature_rate_1_m2: Some(sigma),
            ..base.clone()
        };
        let t = solve(&p).unwrap();
        assert_feasible(&p, &t);
        assert!(t.length_m >= unbounded.length_m - 1e-9);
    }
}

#[test]
fn infeasible_and_invalid_requests_are_typed_errors() {
    let ok = TrajectoryProblem::new([0.0, 0.0, 0.0], [10.0, 2.0, 0.0], 0.2);
    let infeasible = |p: TrajectoryProblem| {
        assert!(
            matches!(solve(&p), Err(OptimiseError::Infeasible { .. })),
            "{p:?}: {:?}",
            solve(&p)
        )
    };
    infeasible(TrajectoryProblem {
        max_length_m: Some(9.0),
        ..ok.clone()
    });
    // Three half turns need at least 3π/κmax ≈ 47 m.
    infeasible(TrajectoryProblem {
        end: [10.0, 2.0, 3.0 * PI],
        max_length_m: Some(30.0),
        ..ok.clone()
    });
    // Below the Dubins distance although above the Euclidean one.
    infeasible(TrajectoryProblem {
        end: [0.0, 10.0, PI],
        max_length_m: Some(12.0),
        ..ok.clone()
    });
    infeasible(TrajectoryProblem {
        start_curvature_1_m: Some(0.3),
        ..ok.clone()
    });
    let invalid = |p: TrajectoryProblem, field: &str| match solve(&p) {
        Err(OptimiseError::InvalidProblem { field: f, .. }) => assert_eq!(f, field),
        other => panic!("{field}: {other:?}"),
    };
    invalid(
        TrajectoryProblem {
            max_curvature_1_m: f64::NAN,
            ..ok.clone()
        },
        "max_curvature_1_m",
    );
    invalid(
        TrajectoryProblem {
            max_curvature_1_m: -0.2,
            ..ok.clone()
        },
        "max_curvature_1_m",
    );
    invalid(
        TrajectoryProblem {
            max_length_m: Some(-1.0),
            ..ok.clone()
        },
        "max_length_m",
    );
    invalid(
        TrajectoryProblem {
            max_curvature_rate_1_m2: Some(f64::NAN),
            ..ok.clone()
        },
        "max_curvature_rate_1_m2",
    );
    invalid(
        TrajectoryProblem {
            end: [f64::INFINITY, 0.0, 0.0],
            ..ok.clone()
        },
        "end.x",
    );
    invalid(
        TrajectoryProblem {
            end_curvature_1_m: Some(f64::NAN),
            ..ok.clone()
        },
        "end_curvature_1_m",
    );
    invalid(
        TrajectoryProblem {
            knots: 1,
            ..ok.clone()
        },
        "knots",
    );
    // Start equals end: the empty path.
    let t = solve(&TrajectoryProblem {
        end: [0.0, 0.0, 0.0],
        ..ok.clone()
    })
    .unwrap();
    assert_eq!(t.length_m, 0.0);
}

#[test]
fn same_input_same_bits() {
    let p = TrajectoryProblem {
        max_length_m: Some(20.0),
        ..TrajectoryProblem::new([0.0, 0.0, 0.0], [10.0, 3.0, 0.0], 0.2)
    };
    let a = solve(&p).unwrap();
    let _ = solve(&thesis_problem(9, true));
    let b = solve(&p).unwrap();
    assert_eq!(a, b);
    let bits = |t: &Trajectory| {
        t.curvature_knots_1_m
            .iter()
            .map(|v| v.to_bits())
            .chain([t.length_m.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    let c = std::thread::spawn(move || solve(&p).unwrap())
        .join()
        .unwrap();
    assert_eq!(bits(&a), bits(&c));
}

#[test]
fn samples_follow_the_path() {
    let p = TrajectoryProblem {
        max_length_m: Some(20.0),
        ..TrajectoryProblem::new([1.0, 2.0, 0.3], [9.0, 6.0, 0.3 + FRAC_PI_4], 0.2)
    };
    let t = solve(&p).unwrap();
    assert_feasible(&p, &t);
    let s = t.sample(p.start, 0.25);
    assert_eq!(s[0], [1.0, 2.0, 0.3, 0.0]);
    let e = t.end_pose(p.start);
    assert_eq!(*s.last().unwrap(), [e[0], e[1], e[2], 0.0]);
    let total: f64 = s
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    assert!(total <= t.length_m + 1e-9 && total > t.length_m - 1e-3);
    assert!(
        s.windows(2)
            .all(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) <= 0.25)
    );
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        // Deterministic, and no regression files written into the source tree.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x05_u64 << 32 | 0x11a7),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A random path: `knots` curvature knots `unit · scale` over a length of up to about four
/// turning radii (or 22 m), as lattice primitives are.
fn random_path(knots: usize, scale: f64, unit: &[f64], length_scale: f64) -> Trajectory {
    Trajectory {
        curvature_knots_1_m: unit[..knots].iter().map(|u| u * scale).collect(),
        length_m: length_scale * (4.0 / scale).min(22.0),
        iterations: 0,
    }
}

proptest! {
    #![proptest_config(config(48))]

    /// Random problems with slack, feasible by construction: the end pose of a random path,
    /// each bound either dropped or loosened above the path's own value by a random factor,
    /// end curvatures pinned to the path's or free. Every one must be solved (a failure of
    /// the optimiser fails the test), no longer than the path that made it.
    #[test]
    fn random_problems_with_slack_are_solved(
        knots in 3usize..14,
        scale in 0.05f64..1.0,
        unit_knots in prop::collection::vec(-1.0f64..1.0, 14),
        length_scale in 0.1f64..1.0,
        h0 in -PI..PI,
        curvature_slack in prop::option::of(1.0f64..2.0),
        pin_start in any::<bool>(),
        pin_end in any::<bool>(),
        rate_slack in prop::option::of(1.0f64..4.0),
        length_slack in prop::option::of(1.0f64..4.0),
    ) {
        let made = random_path(knots, scale, &unit_knots, length_scale);
        let k = &made.curvature_knots_1_m;
        let length = made.length_m;
        let h = length / (knots - 1) as f64;
        let rate = k.windows(2).map(|w| (w[1] - w[0]).abs() / h).fold(0.0, f64::max);
        let largest = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let start = [0.5, -0.5, h0];
        let p = TrajectoryProblem {
            start,
            start_curvature_1_m: pin_start.then_some(k[0]),
            end: made.end_pose(start),
            end_curvature_1_m: pin_end.then_some(k[knots - 1]),
            knots,
            // Without slack: the scale, which every knot is within.
            max_curvature_1_m: curvature_slack.map_or(scale, |f| f * largest.max(1e-3)),
            max_curvature_rate_1_m2: rate_slack.map(|f| f * rate),
            max_length_m: length_slack.map(|f| f * length * (1.0 + 1e-7)),
        };
        let t = solve(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        assert_feasible(&p, &t);
        assert!(t.length_m <= length * (1.0 + 1e-7), "{} > {length}", t.length_m);
    }

    /// Random problems made infeasible by a bound that a necessary condition rules out
    /// (length below the Euclidean distance, the Dubins distance or |turning| / κmax, or an
    /// end curvature beyond κmax): each must be reported as exactly that, `Infeasible`.
    #[test]
    fn random_infeasible_problems_are_reported_infeasible(
        distance in 1.0f64..17.0,
        bearing in -PI..PI,
        h0 in -PI..PI,
        turn in -1.2 * PI..1.2 * PI,
        kmax in 0.05f64..1.0,
        k0 in prop::option::of(-1.0f64..1.0),
        kf in prop::option::of(-1.0f64..1.0),
        knots in 3usize..14,
        rate in prop::option::of(0.01f64..1.0),
        certificate in 0..4u8,
        shortfall in 0.3f64..0.999,
        excess in 1.001f64..2.0,
    ) {
        let end = [
            0.5 + distance * bearing.cos(),
            -0.5 + distance * bearing.sin(),
            h0 + turn,
        ];
        let mut p = TrajectoryProblem {
            start: [0.5, -0.5, h0],
            start_curvature_1_m: k0.map(|k| k * kmax),
            end,
            end_curvature_1_m: kf.map(|k| k * kmax),
            knots,
            max_curvature_1_m: kmax,
            max_curvature_rate_1_m2: rate,
            max_length_m: None,
        };
        let turning = turn.abs().max(0.1) / kmax;
        match certificate {
            0 => p.max_length_m = Some(shortfall * distance),
            1 => {
                p.end[2] = h0 + turn.signum() * turn.abs().max(0.1);
                p.max_length_m = Some(shortfall * turning);
            }
            2 => p.max_length_m = Some(shortfall * dubins_length(p.start, p.end, 1.0 / kmax)),
            _ => {
                let beyond = turn.signum() * excess * kmax;
                if bearing > 0.0 {
                    p.start_curvature_1_m = Some(beyond);
                } else {
                    p.end_curvature_1_m = Some(beyond);
                }
            }
        }
        match solve(&p) {
            Err(OptimiseError::Infeasible { .. }) => {}
            other => panic!("{p:?}: expected Infeasible, got {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// Problems feasible by construction (the end pose of random knots): they must be
    /// solved, and no longer than the path that made them.
    #[test]
    fn problems_feasible_by_construction_are_solved(
        knots in 3usize..14,
        kmax in 0.05f64..1.0,
        unit_knots in prop::collection::vec(-1.0f64..1.0, 14),
        length_scale in 0.1f64..1.0,
        h0 in -PI..PI,
        pin_start in any::<bool>(),
        pin_end in any::<bool>(),
        rate_slack in prop::option::of(1.0f64..2.0),
        bound_length in any::<bool>(),
    ) {
        let made = random_path(knots, kmax, &unit_knots, length_scale);
        let (k, length) = (&made.curvature_knots_1_m, made.length_m);
        let start = [1.0, -2.0, h0];
        let h = length / (knots - 1) as f64;
        let rate = k.windows(2).map(|w| (w[1] - w[0]).abs() / h).fold(0.0, f64::max);
        let p = TrajectoryProblem {
            start,
            start_curvature_1_m: pin_start.then_some(k[0]),
            end: made.end_pose(start),
            end_curvature_1_m: pin_end.then_some(k[knots - 1]),
            knots,
            max_curvature_1_m: kmax,
            max_curvature_rate_1_m2: rate_slack.map(|f| f * rate),
            max_length_m: bound_length.then_some(length * (1.0 + 1e-7)),
        };
        let t = solve(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        assert_feasible(&p, &t);
        assert!(t.length_m <= length + 1e-7 * length, "{} > {length}", t.length_m);
    }
}

//! Control-set generation on the thesis' lattice: the end cells the thesis found, exact
//! landing on the lattice, bounds, symmetry and thread-count independence.

use std::collections::BTreeSet;
use std::path::PathBuf;

use usv_lattice::generate::generate;
use usv_lattice::lattice::LatticeSpec;
use usv_lattice::primitive::PrimitiveSet;

fn thesis_spec() -> LatticeSpec {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../primitives/thesis.toml");
    LatticeSpec::from_toml_file(&path).unwrap()
}

fn generate_with_threads(spec: &LatticeSpec, threads: usize) -> PrimitiveSet {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| generate(spec, &|_, _| {}).unwrap().set)
}

/// End cells and end angle indices of start angles 0 and 1 in the thesis' SBPL file
/// (`thesis_test1.mprim`, Maad & Kaihøj 2020, via ../shared/reference/), end angle 8 read as 0.
const THESIS_END_CELLS: [(u16, [i32; 3]); 18] = [
    (0, [1, 0, 0]),
    (0, [5, 2, 1]),
    (0, [5, -2, 7]),
    (0, [5, 5, 2]),
    (0, [5, -5, 6]),
    (0, [4, 9, 3]),
    (0, [4, -9, 5]),
    (0, [0, 10, 4]),
    (0, [0, -10, 4]),
    (1, [1, 1, 1]),
    (1, [2, 5, 2]),
    (1, [5, 2, 0]),
    (1, [0, 8, 3]),
    (1, [8, 0, 7]),
    (1, [-4, 9, 4]),
    (1, [9, -4, 6]),
    (1, [-8, 6, 5]),
    (1, [6, -8, 5]),
];

/// The thesis' length of its 180° turn from heading 1 to (−8, 6) (`thesis_base_primitives.json`).
const THESIS_U_TURN_FROM_DIAGONAL_M: f64 = 18.7678;

#[test]
fn thesis_control_set_matches_the_thesis_end_cells() {
    let spec = thesis_spec();
    let generated = generate(&spec, &|_, _| {}).unwrap();
    assert!(
        generated.unreachable.is_empty(),
        "unreachable: {:?}",
        generated.unreachable
    );
    let set = generated.set;
    assert_eq!(set.primitives.len(), 72);
    for heading in 0..2u16 {
        let ours: BTreeSet<[i32; 3]> = set
            .primitives
            .iter()
            .filter(|p| p.start.heading == heading)
            .map(|p| [p.end.dx_cells, p.end.dy_cells, i32::from(p.end.heading)])
            .collect();
        let theirs: BTreeSet<[i32; 3]> = THESIS_END_CELLS
            .iter()
            .filter(|(h, _)| *h == heading)
            .map(|(_, c)| *c)
            .collect();
        let differ: Vec<_> = ours.symmetric_difference(&theirs).collect();
        if heading == 0 {
            assert!(differ.is_empty(), "start heading 0 differs in {differ:?}");
            continue;
        }
        // From the diagonal, the thesis' 180° turns end at (−8, 6) and (6, −8) with
        // 18.768 m; ours find (−8, 7) and (7, −8) with a shorter turn. Every other end cell
        // is the thesis' own.
        assert_eq!(
            differ.into_iter().copied().collect::<BTreeSet<_>>(),
            BTreeSet::from([[-8, 6, 5], [6, -8, 5], [-8, 7, 5], [7, -8, 5]])
        );
        for p in set
            .primitives
            .iter()
            .filter(|p| p.start.heading == 1 && p.end.heading == 5)
        {
            assert!(
                p.length_m < THESIS_U_TURN_FROM_DIAGONAL_M - 1.0,
                "{} m",
                p.length_m
            );
        }
    }
}

#[test]
fn primitives_land_on_the_lattice_within_their_bounds() {
    let spec = thesis_spec();
    let set = generate(&spec, &|_, _| {}).unwrap().set;
    let headings = spec.heading_set().unwrap();
    let r = spec.resolution_m;
    let kappa_max = spec.speeds[0].max_curvature_1_m;
    for p in &set.primitives {
        let first = p.poses.first().unwrap();
        let last = p.poses.last().unwrap();
        assert_eq!((first.x_m, first.y_m), (0.0, 0.0));
        assert_eq!(
            first.heading_rad,
            headings.angle_rad(usize::from(p.start.heading))
        );
        assert_eq!(
            (last.x_m, last.y_m),
            (f64::from(p.end.dx_cells) * r, f64::from(p.end.dy_cells) * r)
        );
        // Headings are continuous along a primitive: the last one is the end state's angle
        // up to whole turns.
        let end_rad = headings.angle_rad(usize::from(p.end.heading));
        let turns = ((last.heading_rad - end_rad) / std::f64::consts::TAU).round();
        assert_eq!(last.heading_rad, end_rad + turns * std::f64::consts::TAU);
        assert!((last.t_s - p.duration_s).abs() < 1e-9);
        assert!((p.duration_s - p.length_m / 1.5).abs() < 1e-9);
        let euclid = f64::from(p.end.dx_cells).hypot(f64::from(p.end.dy_cells)) * r;
        assert!(p.length_m <= 2.0 * euclid + 1e-9 && p.length_m >= euclid - 1e-9);
        assert!(
            p.curvature_knots_1_m
                .iter()
                .all(|k| k.abs() <= kappa_max + 1e-9)
        );
        for w in p.poses.windows(2) {
            let step = (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
            assert!(step <= r / 4.0 + 1e-9, "pose spacing {step}");
            // The heading follows the path: it changes by at most κ_max × step.
            assert!((w[1].heading_rad - w[0].heading_rad).abs() <= kappa_max * step * 1.01 + 1e-9);
        }
        assert!(
            !p.swath.is_empty()
                && p.swath.contains(&[0, 0])
                && p.swath.contains(&[p.end.dx_cells, p.end.dy_cells])
        );
    }
}

#[test]
fn images_under_rotation_match_their_canonical_primitive() {
    let spec = thesis_spec();
    let set = generate(&spec, &|_, _| {}).unwrap().set;
    // Heading 2 (north) is heading 0 (east) turned by 90°: (x, y) → (−y, x).
    let east: Vec<_> = set
        .primitives
        .iter()
        .filter(|p| p.start.heading == 0)
        .collect();
    for p in east {
        let image = set
            .primitives
            .iter()
            .find(|q| {
                q.start.heading == 2
                    && q.end.heading == (p.end.heading + 2) % 8
                    && [q.end.dx_cells, q.end.dy_cells] == [-p.end.dy_cells, p.end.dx_cells]
            })
            .unwrap_or_else(|| panic!("no image of {:?}", p.end));
        assert_eq!(image.length_m, p.length_m);
        assert_eq!(image.poses.len(), p.poses.len());
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let spec = thesis_spec();
    assert_eq!(
        generate_with_threads(&spec, 1),
        generate_with_threads(&spec, 2)
    );
}

#[test]
fn reverse_primitives_sail_backwards_and_obey_the_kinematic_model() {
    let spec = LatticeSpec::from_toml_str(
        r#"
name = "reverse"
resolution_m = 1.0
headings = "uniform8"
heading_changes = [-1, 0, 1]
[[speeds]]
speed_m_s = -1.0
max_curvature_1_m = 0.2
[footprint]
polygon_m = [[1.0, 0.0], [-1.0, 0.5], [-1.0, -0.5]]
"#,
    )
    .unwrap();
    let generated = generate(&spec, &|_, _| {}).unwrap();
    assert!(
        generated.unreachable.is_empty(),
        "{:?}",
        generated.unreachable
    );
    let set = generated.set;
    assert_eq!(set.primitives.len(), 8 * 3);
    let headings = spec.heading_set().unwrap();
    for p in &set.primitives {
        let h0 = headings.angle_rad(usize::from(p.start.heading));
        let last = p.poses.last().unwrap();
        // The end cell lies behind the start heading.
        let ahead = f64::from(p.end.dx_cells) * h0.cos() + f64::from(p.end.dy_cells) * h0.sin();
        assert!(ahead < 0.0, "{:?} ends ahead of its heading", p.end);
        for w in p.poses.windows(2) {
            let (dx, dy) = (w[1].x_m - w[0].x_m, w[1].y_m - w[0].y_m);
            // Sailing backwards: the motion is against the heading.
            assert!(dx * w[0].heading_rad.cos() + dy * w[0].heading_rad.sin() <= 1e-9);
            assert!(w[0].speed_m_s == -1.0);
            // ψ' = v κ step by step (the trapezoid misses the kinks at the knots, so loosely).
            let dt = w[1].t_s - w[0].t_s;
            let speed_m_s = -1.0;
            let predicted = speed_m_s * 0.5 * (w[0].curvature_1_m + w[1].curvature_1_m) * dt;
            assert!((w[1].heading_rad - w[0].heading_rad - predicted).abs() <= 0.1 * dt + 1e-9);
        }
        // ... and exactly over the whole primitive: Δψ = v/|v| · ∫κ ds from the knots.
        let k = &p.curvature_knots_1_m;
        let h = p.length_m / (k.len() - 1) as f64;
        let turning: f64 = k.windows(2).map(|w| h * (w[0] + w[1]) / 2.0).sum();
        assert!((last.heading_rad - p.poses[0].heading_rad - (-turning)).abs() < 1e-6);
        assert!((last.t_s - p.length_m).abs() < 1e-9);
    }
}

//! One primitive trajectory solve (SCP with clarabel) on typical lattice primitives:
//! κmax 0.2 1/m, 10 knots, zero start and end curvature, length ≤ 2 × Euclidean.
//! For comparison, the thesis' CasADi/IPOPT problem took 6–16 ms per primitive.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use usv_lattice::primitive::optimise::{TrajectoryProblem, solve};

fn problem(end: [f64; 3]) -> TrajectoryProblem {
    TrajectoryProblem {
        max_length_m: Some(2.0 * end[0].hypot(end[1])),
        ..TrajectoryProblem::new([0.0, 0.0, 0.0], end, 0.2)
    }
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("turn_45deg_5_2", problem([5.0, 2.0, FRAC_PI_4])),
        ("turn_45deg_6_3", problem([6.0, 3.0, FRAC_PI_4])),
        ("turn_90deg_8_8", problem([8.0, 8.0, FRAC_PI_2])),
        ("lane_change_10_2", problem([10.0, 2.0, 0.0])),
        ("lane_change_12_3", problem([12.0, 3.0, 0.0])),
        ("straight_5_0", problem([5.0, 0.0, 0.0])),
    ];
    let mut g = c.benchmark_group("primitive_solve");
    for (name, p) in &cases {
        let t = solve(p).expect("benchmark problems are feasible");
        eprintln!(
            "{name}: {:.6} m, {} SCP iterations",
            t.length_m, t.iterations
        );
        g.bench_function(*name, |b| b.iter(|| solve(black_box(p)).unwrap()));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(60).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);

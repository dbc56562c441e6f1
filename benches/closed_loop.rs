//! Closed-loop speed: the 6-DOF model, guidance, control and allocation stepped together at
//! dt = 0.01 s, one core. Target: ≥ 10 000× real time, i.e. ≤ 1 µs per step.
//!
//! - `follower_step/*`: one control step plus one RK4 step of the vessel following the
//!   bundled crossing's plan (the follower and the model only);
//! - `sail_crossing`: the whole engine run of the crossing (recording at 10 Hz, the exact
//!   hull clearance per sample, metrics), per simulated second.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use usv_dynamics::follower::{Follower, FollowerConfig, TrolleyConfig};
use usv_dynamics::simulate::{DEFAULT_DT_S, rk4_step};
use usv_engine::follow::{FollowOptions, sail_planned};
use usv_engine::{PlanOptions, PlannerOptions};

#[path = "support/crossing_loop.rs"]
mod crossing_loop;

use crossing_loop::{CrossingLoop, crossing_loop};

fn bench(c: &mut Criterion) {
    let CrossingLoop {
        planner,
        plan,
        map,
        goal,
        model,
        path,
        env,
        start,
    } = crossing_loop().expect("the bundled crossing");
    let mut g = c.benchmark_group("closed_loop");
    g.measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(1));
    for (name, config) in [
        ("alos", FollowerConfig::default()),
        (
            "trolley_pid",
            FollowerConfig::TrolleyPid(TrolleyConfig::scaled(model.vessel().hull.length_overall_m)),
        ),
    ] {
        g.bench_function(format!("follower_step/{name}"), |b| {
            let mut follower: Box<dyn Follower> = config
                .build(&model, Arc::clone(&path), DEFAULT_DT_S, &start)
                .expect("follower");
            let (mut s, mut k) = (start, 0_u64);
            b.iter(|| {
                let t = k as f64 * DEFAULT_DT_S;
                let cmd = follower.command(t, black_box(&s));
                s = rk4_step(&model, t, &s, &cmd, &env, DEFAULT_DT_S);
                k += 1;
                // restart before the end of the path (a 270 s plan)
                if k == 20_000 {
                    (s, k) = (start, 0);
                    follower = config
                        .build(&model, Arc::clone(&path), DEFAULT_DT_S, &start)
                        .expect("follower");
                }
            });
        });
    }
    let calm = FollowOptions::default();
    let sail = || {
        sail_planned(
            &model,
            &planner,
            &PlannerOptions::default(),
            &PlanOptions::default(),
            &plan,
            goal,
            &map,
            &calm,
        )
        .expect("run")
    };
    g.throughput(Throughput::Elements(
        sail().metrics.simulated_s.round() as u64
    ));
    g.sample_size(10);
    g.bench_function("sail_crossing_per_simulated_s", |b| b.iter(sail));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

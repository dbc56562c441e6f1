//! The RK4 step and the followers' steps allocate nothing: counted with a global allocator
//! wrapper, on the measuring thread only (the test harness's own threads allocate when they like, e.g. to report a
//! slow test on a busy machine).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use usv_dynamics::ballast::BallastTank;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::vessel::Vessel;

use std::sync::Arc;
use usv_dynamics::follower::{FollowerConfig, TrolleyConfig};
use usv_dynamics::guidance::path::{PathPoint, ReferencePath};

struct Counting;

thread_local! {
    // Const-initialised and without destructors: touching them never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
        // SAFETY: forwards the caller's layout to the system allocator unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, i.e. from the system allocator, with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn rk4_step_does_not_allocate() {
    let mut v = Vessel::gunnerus();
    v.ballast_tanks.push(BallastTank {
        name: "t".into(),
        volume_m3: 5.0,
        fill: 1.0,
        position_m: [5.0, 0.0, 1.0],
    });
    let model = Model::new(v).unwrap();
    let env = EnvironmentSchedule::new(vec![
        (0.0, Environment::CALM),
        (
            1.0,
            Environment {
                current: Current {
                    speed_m_s: 0.5,
                    direction_rad: 1.0,
                },
                wind: Wind {
                    speed_m_s: 12.0,
                    direction_from_rad: 0.5,
                },
            },
        ),
    ]);
    let cmd = Command::uniform(3.0e4, -0.3);
    let mut s = State::default();
    s.nu[0] = 3.0;
    COUNTING.with(|c| c.set(true));
    for k in 0..10_000 {
        s = rk4_step(&model, k as f64 * 0.01, &s, &cmd, &env, 0.01);
    }
    COUNTING.with(|c| c.set(false));
    assert!(s.nu[0].is_finite());
    assert_eq!(
        ALLOCATIONS.with(Cell::get),
        0,
        "allocations in 10 000 RK4 steps"
    );
}

/// A closed-loop step (follower command + RK4) allocates nothing, for both followers, while
/// sailing, turning on the spot and holding at the end.
#[test]
fn follower_steps_do_not_allocate() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let env = EnvironmentSchedule::constant(Environment {
        current: Current {
            speed_m_s: 0.3,
            direction_rad: 1.0,
        },
        wind: Wind {
            speed_m_s: 8.0,
            direction_from_rad: 0.5,
        },
    });
    // 60 m north at 2 m/s, slowing to rest, a pivot of 0.3 rad, then 20 m on the new heading
    let mut points: Vec<PathPoint> = (0..=60)
        .map(|i| {
            let n = i as f64;
            PathPoint {
                north_m: n,
                speed_m_s: (2.0f64).min(0.2 * (60.0 - n)).max(0.0),
                t_s: n / 1.5,
                ..PathPoint::default()
            }
        })
        .collect();
    let t_pivot = points[60].t_s;
    points.push(PathPoint {
        north_m: 60.0,
        heading_rad: 0.3,
        t_s: t_pivot + 20.0,
        ..PathPoint::default()
    });
    for i in 1..=20 {
        let d = i as f64;
        points.push(PathPoint {
            north_m: 60.0 + d * 0.3f64.cos(),
            east_m: d * 0.3f64.sin(),
            heading_rad: 0.3,
            curvature_1_m: 0.0,
            speed_m_s: 1.0,
            t_s: t_pivot + 20.0 + d,
        });
    }
    let path = Arc::new(ReferencePath::new(points, 2.0).unwrap());
    for config in [
        FollowerConfig::default(),
        FollowerConfig::TrolleyPid(TrolleyConfig::default()),
    ] {
        let start = State::default();
        let mut follower = config
            .build(&model, Arc::clone(&path), 0.01, &start)
            .unwrap();
        let mut s = start;
        ALLOCATIONS.with(|n| n.set(0));
        COUNTING.with(|c| c.set(true));
        for k in 0..15_000 {
            let t = k as f64 * 0.01;
            let cmd = follower.command(t, &s);
            s = rk4_step(&model, t, &s, &cmd, &env, 0.01);
        }
        COUNTING.with(|c| c.set(false));
        assert!(s.eta[0].is_finite() && s.eta[0] > 30.0, "{:?}", s.eta);
        assert_eq!(
            ALLOCATIONS.with(Cell::get),
            0,
            "allocations in 15 000 closed-loop steps ({config:?})"
        );
    }
}

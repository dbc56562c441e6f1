//! The RK4 step allocates nothing: counted with a global allocator wrapper, on the measuring
//! thread only (the test harness's own threads allocate when they like, e.g. to report a
//! slow test on a busy machine).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use usv_dynamics::ballast::BallastTank;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::vessel::Vessel;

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

//! The grouped swath check (probe clearances, then only the blocks near obstacles) says
//! exactly what walking every cell says, on the default set's thousand-cell ferry swaths.

use std::path::PathBuf;

use usv_lattice::format::read_usvp_file;
use usv_lattice::search::{CostModel, GridObstacles, LatticeGraph, Obstacles};

#[test]
fn grouped_check_equals_the_full_walk() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../primitives/gunnerus.usvp");
    let set = read_usvp_file(&path).unwrap();
    let lattice = LatticeGraph::with_swath_resolution(
        &set,
        &CostModel::default(),
        set.spec.swath_cell_size_m(),
    )
    .unwrap();
    let (w, h) = (400, 400);
    // A seeded scatter of small obstacles: some swaths hit them, many pass close by.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut occupied = vec![false; w * h];
    for _ in 0..60 {
        let (c, r) = ((next() % w as u64) as usize, (next() % h as u64) as usize);
        for dr in 0..3 {
            for dc in 0..3 {
                if c + dc < w && r + dr < h {
                    occupied[(r + dr) * w + c + dc] = true;
                }
            }
        }
    }
    let grid = GridObstacles::new(w as i32, h as i32, 1.0, occupied);
    let (mut free, mut blocked) = (0, 0);
    for local in 0..lattice.local_count() as u16 {
        for e in lattice.edges_from(local) {
            for (col, row) in [(200, 200), (150, 250), (250, 120), (190, 210), (230, 260)] {
                let inside = col + e.bbox[0] >= 0
                    && row + e.bbox[1] >= 0
                    && col + e.bbox[2] < w as i32
                    && row + e.bbox[3] < h as i32;
                if !inside {
                    continue;
                }
                let walk = grid.cells_free(col, row, lattice.swath(e));
                assert_eq!(
                    lattice.swath_free(&grid, col, row, e),
                    walk,
                    "edge {} at ({col}, {row})",
                    e.primitive
                );
                if walk { free += 1 } else { blocked += 1 }
            }
        }
    }
    assert!(
        free > 100 && blocked > 100,
        "the scene must test both outcomes: {free} free, {blocked} blocked"
    );
}

//! Helpers shared by the integration tests (each test binary uses some of them).
#![allow(dead_code)]

use std::path::PathBuf;

use usv_engine::lattice::map::OccupancyMap;
use usv_engine::{MapPose, PlannedPath};

/// A path inside the repository.
pub fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A map-frame pose at rest, heading in degrees (as the CLI takes it).
pub fn pose(x: f64, y: f64, heading_deg: f64) -> MapPose {
    MapPose {
        x_m: x,
        y_m: y,
        heading_rad: heading_deg.to_radians(),
        speed_m_s: 0.0,
    }
}

/// Where a dense re-check places the footprint along a path: every sample and 8 linear
/// sub-steps between each pair, as (x_m, y_m, heading_rad).
pub fn placements(path: &PlannedPath) -> Vec<(f64, f64, f64)> {
    let mut placements = Vec::new();
    for w in path.poses.windows(2) {
        for k in 0..8 {
            let f = f64::from(k) / 8.0;
            placements.push((
                w[0].x_m + f * (w[1].x_m - w[0].x_m),
                w[0].y_m + f * (w[1].y_m - w[0].y_m),
                w[0].heading_rad + f * (w[1].heading_rad - w[0].heading_rad),
            ));
        }
    }
    if let Some(last) = path.poses.last() {
        placements.push((last.x_m, last.y_m, last.heading_rad));
    }
    placements
}

/// The occupied cells of `map` within `reach_m` of the bounding box of a placed footprint
/// (`vertices` in the map frame), clamped to the map.
pub fn occupied_cells_near(
    map: &OccupancyMap,
    vertices: &[[f64; 2]],
    reach_m: f64,
) -> Vec<(i32, i32)> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for v in vertices {
        lo = [lo[0].min(v[0] - reach_m), lo[1].min(v[1] - reach_m)];
        hi = [hi[0].max(v[0] + reach_m), hi[1].max(v[1] + reach_m)];
    }
    let last = (map.width() as i32 - 1, map.height() as i32 - 1);
    let (c0, r0) = map.cell_of_point(lo[0], lo[1]).unwrap_or((0, 0));
    let (c1, r1) = map.cell_of_point(hi[0], hi[1]).unwrap_or(last);
    (c0..=c1)
        .flat_map(|col| (r0..=r1).map(move |row| (col, row)))
        .filter(|&(col, row)| map.occupied(col, row))
        .collect()
}

//! Hull clearance queries on the bundled 800 × 700 limfjord_crossing map (1 m cells) for the
//! Gunnerus hull outline (7 vertices, 31.2 m × 9.6 m, no margin), range 30 m: 1000 fixed
//! pseudo-random poses per iteration, grouped by what the query finds (nothing within
//! range, an obstacle within range, a collision); throughput is queries.
//!
//! - `hull_clearance_map/*`: `HullClearanceMap::clearance_at` (the map prepared with its
//!   distance field; `prepare` is that preparation);
//! - `hull_clearance/*`: `OccupancyMap::hull_clearance_at` (nothing prepared).
//!
//! `pair/*` compares the cost of one exact hull–cell distance: parry2d's
//! `ConvexPolygon`–`Cuboid` distance (f32) against the hand segment–box geometry (f64) the
//! query uses (copied here, as it is private).

use std::f64::consts::PI;
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, Throughput};
use usv_lattice::map::{HullClearance, HullClearanceMap, HullOutline, OccupancyMap};

const GUNNERUS: [[f64; 2]; 7] = [
    [15.6, 0.0],
    [12.6, 3.6],
    [8.6, 4.8],
    [-15.6, 4.8],
    [-15.6, -4.8],
    [8.6, -4.8],
    [12.6, -3.6],
];
const RANGE_M: f64 = 30.0;
const POSES: usize = 1000;

fn poses(map: &OccupancyMap, hull: &HullOutline) -> [Vec<(f64, f64, f64)>; 3] {
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let (w, h) = map.size_m();
    let mut groups: [Vec<(f64, f64, f64)>; 3] = Default::default();
    while groups.iter().any(|g| g.len() < POSES) {
        let pose = (next() * w, next() * h, (next() * 2.0 - 1.0) * PI);
        let c: HullClearance = map
            .hull_clearance_at(hull, pose.0, pose.1, pose.2, RANGE_M)
            .unwrap();
        let k = if c.collision {
            2
        } else if c.nearest_cell.is_some() {
            1
        } else {
            0
        };
        if groups[k].len() < POSES {
            groups[k].push(pose);
        }
    }
    groups
}

fn point_segment_d2(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (qx, qy) = (q[0] - a[0], q[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((qx * dx + qy * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (qx - t * dx, qy - t * dy);
    ex * ex + ey * ey
}

fn point_box_d2(q: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let ex = (lo[0] - q[0]).max(q[0] - hi[0]).max(0.0);
    let ey = (lo[1] - q[1]).max(q[1] - hi[1]).max(0.0);
    ex * ex + ey * ey
}

fn segment_box_d2(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let mut hits = true;
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        if d == 0.0 {
            if a[axis] < lo[axis] || a[axis] > hi[axis] {
                hits = false;
            }
        } else {
            let ta = (lo[axis] - a[axis]) / d;
            let tb = (hi[axis] - a[axis]) / d;
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    if hits && t0 <= t1 {
        return 0.0;
    }
    let mut d2 = point_box_d2(a, lo, hi).min(point_box_d2(b, lo, hi));
    for corner in [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]] {
        d2 = d2.min(point_segment_d2(corner, a, b));
    }
    d2
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("maps/limfjord_crossing.yaml");
    let map = OccupancyMap::load_ros_yaml(path).expect("bundled map");
    let hull = HullOutline::new(&GUNNERUS).unwrap();
    let groups = poses(&map, &hull);
    let prepared = HullClearanceMap::new(&map);
    let names = ["clear_30m", "obstacle_within_30m", "collision"];

    let mut g = c.benchmark_group("hull_clearance_map");
    g.bench_function("prepare", |b| {
        b.iter(|| HullClearanceMap::new(black_box(&map)))
    });
    g.throughput(Throughput::Elements(POSES as u64));
    for (name, poses) in names.iter().zip(&groups) {
        g.bench_function(*name, |b| {
            b.iter(|| {
                poses
                    .iter()
                    .map(|&(x, y, h)| {
                        prepared
                            .clearance_at(&hull, black_box(x), y, h, RANGE_M)
                            .unwrap()
                            .distance_m
                    })
                    .fold(0.0, |a, d| if d.is_finite() { a + d } else { a })
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("hull_clearance");
    g.throughput(Throughput::Elements(POSES as u64));
    for (name, poses) in names.iter().zip(&groups) {
        g.bench_function(*name, |b| {
            b.iter(|| {
                poses
                    .iter()
                    .map(|&(x, y, h)| {
                        map.hull_clearance_at(&hull, black_box(x), y, h, RANGE_M)
                            .unwrap()
                            .distance_m
                    })
                    .fold(0.0, |a, d| if d.is_finite() { a + d } else { a })
            })
        });
    }
    g.finish();

    // One hull–cell pair, the cell 3 m off the hull's beam.
    use parry2d::math::{Pose, Vector};
    use parry2d::shape::{ConvexPolygon, Cuboid};
    let parry_hull = ConvexPolygon::from_convex_polyline(
        GUNNERUS
            .iter()
            .map(|v| Vector::new(v[0] as f32, v[1] as f32))
            .collect(),
    )
    .unwrap();
    let cell = Cuboid::new(Vector::new(0.5, 0.5));
    let cell_pose = Pose::new(Vector::new(2.5, 8.3), 0.0);
    let mut g = c.benchmark_group("pair");
    g.bench_function("parry2d_convex_polygon_cuboid_f32", |b| {
        b.iter(|| {
            parry2d::query::distance(
                &Pose::identity(),
                black_box(&parry_hull),
                black_box(&cell_pose),
                &cell,
            )
            .unwrap()
            .distance
        })
    });
    g.bench_function("hand_7_segments_box_f64", |b| {
        let (lo, hi) = ([2.0, 7.8], [3.0, 8.8]);
        b.iter(|| {
            let p = black_box(&GUNNERUS);
            let mut d2 = f64::INFINITY;
            let mut a = p[p.len() - 1];
            for &v in p {
                d2 = d2.min(segment_box_d2(a, v, lo, hi));
                a = v;
            }
            d2.sqrt()
        })
    });
    g.finish();
    c.final_summary();
}

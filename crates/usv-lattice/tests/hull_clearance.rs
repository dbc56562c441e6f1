//! `OccupancyMap::hull_clearance` against a brute force over every blocked cell: the exact
//! distance, in the map frame, from the hull polygon to each blocked square (the squares of
//! cells outside the map included, over a wide ring), by independent polygon geometry.

use std::f64::consts::{FRAC_PI_2, PI};

use proptest::prelude::*;
use usv_lattice::map::{
    HullClearance, HullClearanceMap, HullOutline, MapError, Occupancy, OccupancyMap, Origin,
};

type P = [f64; 2];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(o: P, a: P, b: P) -> f64 {
    let (u, v) = (sub(a, o), sub(b, o));
    u[0] * v[1] - u[1] * v[0]
}

fn on_segment(a: P, b: P, q: P) -> bool {
    q[0] >= a[0].min(b[0])
        && q[0] <= a[0].max(b[0])
        && q[1] >= a[1].min(b[1])
        && q[1] <= a[1].max(b[1])
}

/// Whether closed segments a–b and c–d meet (orientation tests, collinear cases included).
fn segments_meet(a: P, b: P, c: P, d: P) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

fn point_segment(q: P, a: P, b: P) -> f64 {
    let (ab, aq) = (sub(b, a), sub(q, a));
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        ((aq[0] * ab[0] + aq[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (aq[0] - t * ab[0]).hypot(aq[1] - t * ab[1])
}

/// Even-odd point in polygon (boundary points may go either way: edges are tested apart).
fn inside(poly: &[P], q: P) -> bool {
    let mut odd = false;
    let mut a = poly[poly.len() - 1];
    for &b in poly {
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < a[0] + (q[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        {
            odd = !odd;
        }
        a = b;
    }
    odd
}

fn edges(poly: &[P]) -> impl Iterator<Item = (P, P)> + '_ {
    (0..poly.len()).map(move |i| (poly[i], poly[(i + 1) % poly.len()]))
}

/// Exact distance between two filled simple polygons.
fn polygon_distance(p: &[P], q: &[P]) -> f64 {
    for (a, b) in edges(p) {
        for (c, d) in edges(q) {
            if segments_meet(a, b, c, d) {
                return 0.0;
            }
        }
    }
    if inside(p, q[0]) || inside(q, p[0]) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for &v in p {
        for (c, d) in edges(q) {
            best = best.min(point_segment(v, c, d));
        }
    }
    for &v in q {
        for (a, b) in edges(p) {
            best = best.min(point_segment(v, a, b));
        }
    }
    best
}

/// The map-frame square of a cell.
fn square(map: &OccupancyMap, col: i32, row: i32) -> Vec<P> {
    let (c, r) = (col as f64, row as f64);
    [(c, r), (c + 1.0, r), (c + 1.0, r + 1.0), (c, r + 1.0)]
        .iter()
        .map(|&(gx, gy)| {
            let (x, y) = map.grid_to_point(gx, gy);
            [x, y]
        })
        .collect()
}

/// The nearest blocked cell by brute force over the map and a ring of `pad` cells around it.
fn brute(map: &OccupancyMap, hull: &[P], pad: i32) -> (f64, (i32, i32)) {
    let (w, h) = (map.width() as i32, map.height() as i32);
    let mut best = (f64::INFINITY, (0, 0));
    for row in -pad..h + pad {
        for col in -pad..w + pad {
            if map.occupied(col, row) {
                let d = polygon_distance(hull, &square(map, col, row));
                if d < best.0 {
                    best = (d, (col, row));
                }
            }
        }
    }
    best
}

/// Checks a query against the brute force (tolerance `tol` metres), and the prepared map's
/// answer against the plain one.
fn check(map: &OccupancyMap, hull: &[P], range_m: f64, pad: i32, tol: f64) -> HullClearance {
    let got = map.hull_clearance(hull, range_m).unwrap();
    let prepared = HullClearanceMap::new(map).clearance(hull, range_m).unwrap();
    assert_eq!(
        (prepared.distance_m, prepared.collision),
        (got.distance_m, got.collision),
        "prepared {prepared:?}, plain {got:?}"
    );
    if let (Some((c0, r0)), Some((c1, r1))) = (prepared.nearest_cell, got.nearest_cell) {
        let d0 = polygon_distance(hull, &square(map, c0, r0));
        let d1 = polygon_distance(hull, &square(map, c1, r1));
        assert!((d0 - d1).abs() <= tol, "{prepared:?} {got:?}");
    } else {
        assert_eq!(prepared.nearest_cell, got.nearest_cell);
    }
    let (want, _) = brute(map, hull, pad);
    assert_eq!(got.collision, got.distance_m == 0.0, "{got:?}");
    if want <= range_m - tol || (want <= range_m && tol == 0.0) {
        assert!(
            (got.distance_m - want).abs() <= tol,
            "distance {got:?}, brute force {want}, range {range_m}, hull {hull:?}"
        );
        let (col, row) = got.nearest_cell.expect("a nearest cell");
        assert!(map.occupied(col, row), "{got:?}");
        let at_cell = polygon_distance(hull, &square(map, col, row));
        assert!(
            (at_cell - got.distance_m).abs() <= tol,
            "nearest cell {col},{row} is {at_cell} away, reported {got:?}"
        );
        if want > tol {
            assert!(!got.collision);
        }
        if tol == 0.0 {
            assert_eq!(got.collision, want == 0.0);
        }
    } else if want > range_m + tol {
        assert_eq!(
            (got.distance_m, got.collision, got.nearest_cell),
            (f64::INFINITY, false, None),
            "brute force {want} beyond range {range_m}"
        );
    }
    got
}

fn map_with(w: u32, h: u32, res: f64, origin: Origin, blocked: &[(i32, i32)]) -> OccupancyMap {
    let mut cells = vec![Occupancy::Free; (w * h) as usize];
    for &(c, r) in blocked {
        cells[(r as u32 * w + c as u32) as usize] = Occupancy::Occupied;
    }
    OccupancyMap::from_cells(w, h, res, origin, cells).unwrap()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<P> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

#[test]
fn touching_and_exact_gaps() {
    for (res, ox, oy) in [(1.0, 0.0, 0.0), (0.5, 1.0, -2.0), (0.25, -3.5, 7.25)] {
        let o = Origin::new(ox, oy);
        let map = map_with(10, 10, res, o, &[(5, 5)]);
        // Map-frame point of grid coordinates (all exact in binary here).
        let g = |gx: f64, gy: f64| -> P {
            let (x, y) = map.grid_to_point(gx, gy);
            [x, y]
        };
        let poly = |pts: &[(f64, f64)]| -> Vec<P> { pts.iter().map(|&(x, y)| g(x, y)).collect() };
        // Touching the west edge along a line, touching only at a corner, a vertex on the
        // edge, an edge through the corner diagonally.
        for hull in [
            poly(&[(3.0, 5.2), (5.0, 5.2), (5.0, 5.8), (3.0, 5.8)]),
            poly(&[(3.0, 3.0), (5.0, 3.0), (5.0, 5.0), (3.0, 5.0)]),
            poly(&[(3.0, 5.0), (5.0, 5.5), (3.0, 6.0)]),
            poly(&[(4.0, 6.0), (6.0, 4.0), (3.0, 3.0)]),
        ] {
            let c = check(&map, &hull, 30.0, 3, 0.0);
            assert!(c.collision && c.distance_m == 0.0, "{hull:?} {c:?}");
            assert_eq!(c.nearest_cell, Some((5, 5)));
        }
        // Exactly one cell apart (an edge), exactly √2 (corner to corner), 0.5 below.
        for (hull, d) in [
            (
                poly(&[(2.0, 5.25), (4.0, 5.25), (4.0, 5.75), (2.0, 5.75)]),
                1.0,
            ),
            (
                poly(&[(2.0, 2.0), (4.0, 2.0), (4.0, 4.0), (2.0, 4.0)]),
                2f64.sqrt(),
            ),
            (poly(&[(4.0, 3.5), (7.0, 3.5), (7.0, 4.5), (4.0, 4.5)]), 0.5),
        ] {
            let c = check(&map, &hull, 30.0, 3, 0.0);
            assert_eq!(c.distance_m, d * res, "{hull:?}");
            assert!(!c.collision);
            assert_eq!(c.nearest_cell, Some((5, 5)));
            // The range is inclusive; just below it nothing is reported.
            let at = map.hull_clearance(&hull, d * res).unwrap();
            assert_eq!(at.distance_m, d * res);
            let below = map.hull_clearance(&hull, d * res * 0.999).unwrap();
            assert_eq!(below.distance_m, f64::INFINITY);
            assert_eq!(below.nearest_cell, None);
        }
    }
}

#[test]
fn hull_inside_an_obstacle_and_obstacle_inside_the_hull() {
    // A solid block of 6 × 6 cells: a small hull within one of its inner cells (no cell
    // centre inside, no free cell near) and a large one covering several cells.
    let block: Vec<(i32, i32)> = (2..8).flat_map(|r| (2..8).map(move |c| (c, r))).collect();
    let map = map_with(10, 10, 1.0, Origin::new(0.0, 0.0), &block);
    for hull in [
        rect(4.2, 4.2, 4.4, 4.3),
        rect(3.1, 3.1, 6.9, 6.9),
        vec![[4.5, 4.1], [4.9, 4.9], [4.1, 4.9]],
    ] {
        let c = check(&map, &hull, 30.0, 3, 0.0);
        assert!(c.collision, "{hull:?}");
    }
    // One blocked cell wholly inside a hull that touches nothing else.
    let map = map_with(20, 20, 1.0, Origin::new(0.0, 0.0), &[(10, 10)]);
    let hull = rect(7.5, 8.5, 13.5, 12.5);
    let c = check(&map, &hull, 30.0, 3, 0.0);
    assert!(c.collision);
    assert_eq!(c.nearest_cell, Some((10, 10)));
    // Counter-clockwise or clockwise, the same.
    let mut cw = hull.clone();
    cw.reverse();
    assert_eq!(map.hull_clearance(&cw, 30.0).unwrap(), c);
}

#[test]
fn non_convex_hull_measures_its_notch() {
    // A U open to the north; the blocked cell (5, 6) sits in the notch, 1 cell from each
    // arm and 1 above the bottom: the convex hull would cover it.
    let map = map_with(12, 12, 1.0, Origin::new(0.0, 0.0), &[(5, 6)]);
    let u = vec![
        [2.0, 2.0],
        [9.0, 2.0],
        [9.0, 9.0],
        [7.0, 9.0],
        [7.0, 5.0],
        [4.0, 5.0],
        [4.0, 9.0],
        [2.0, 9.0],
    ];
    let c = check(&map, &u, 30.0, 3, 0.0);
    assert!(!c.collision);
    assert_eq!(c.distance_m, 1.0);
    assert_eq!(c.nearest_cell, Some((5, 6)));
    // Closing the notch's floor onto the cell touches it.
    let mut touching = u.clone();
    touching[4] = [7.0, 6.0];
    touching[5] = [4.0, 6.0];
    assert!(check(&map, &touching, 30.0, 3, 0.0).collision);
}

#[test]
fn off_the_map_and_the_map_edge() {
    let map = map_with(20, 10, 0.5, Origin::new(100.0, 50.0), &[]);
    // Wholly off the map (west), partly off (north), touching the east edge.
    for hull in [
        rect(90.0, 51.0, 95.0, 53.0),
        rect(103.0, 53.0, 105.0, 56.0),
        rect(108.0, 51.0, 110.0, 52.0),
    ] {
        let c = check(&map, &hull, 30.0, 30, 0.0);
        assert!(c.collision, "{hull:?}");
        let (col, row) = c.nearest_cell.unwrap();
        assert!(map.index(col, row).is_none(), "{c:?}");
    }
    // Inside, 0.75 m from the south edge (the nearest): the edge counts as an obstacle.
    let c = check(&map, &rect(103.0, 50.75, 105.0, 52.0), 30.0, 3, 0.0);
    assert_eq!(c.distance_m, 0.75);
    assert_eq!(c.nearest_cell, Some((6, -1)));
    assert_eq!(
        map.hull_clearance(&rect(103.0, 50.75, 105.0, 52.0), 0.5)
            .unwrap()
            .nearest_cell,
        None
    );
}

#[test]
fn rotated_map_origin() {
    let o = Origin {
        x_m: 12.0,
        y_m: -7.0,
        yaw_rad: 0.7,
    };
    let map = map_with(30, 20, 0.5, o, &[(10, 10), (11, 10), (20, 5), (3, 15)]);
    let g = |gx: f64, gy: f64| -> P {
        let (x, y) = map.grid_to_point(gx, gy);
        [x, y]
    };
    // A grid-aligned box 1.5 cells left of the cell (10, 10): 0.75 m.
    let hull = vec![g(6.0, 10.2), g(8.5, 10.2), g(8.5, 10.8), g(6.0, 10.8)];
    let c = check(&map, &hull, 30.0, 3, 1e-9);
    assert!((c.distance_m - 0.75).abs() < 1e-9);
    assert_eq!(c.nearest_cell, Some((10, 10)));
    // A ferry-like hull at several headings against the brute force.
    let body = HullOutline::new(&[
        [3.0, 0.0],
        [2.0, 1.0],
        [-3.0, 1.0],
        [-3.0, -1.0],
        [2.0, -1.0],
    ])
    .unwrap();
    for k in 0..24 {
        let heading = k as f64 * PI / 12.0;
        let (x, y) = map.grid_to_point(8.0 + k as f64 * 0.3, 9.0 + (k % 5) as f64);
        let placed = body.placed(x, y, heading);
        let c = check(&map, &placed, 30.0, 12, 1e-9);
        assert_eq!(
            map.hull_clearance_at(&body, x, y, heading, 30.0).unwrap(),
            c
        );
    }
}

#[test]
fn unknown_cells_follow_the_map_policy() {
    let mut cells = vec![Occupancy::Free; 100];
    cells[5 * 10 + 5] = Occupancy::Unknown;
    let mut map = OccupancyMap::from_cells(10, 10, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
    let hull = rect(2.0, 5.25, 4.0, 5.75);
    assert_eq!(map.hull_clearance(&hull, 30.0).unwrap().distance_m, 1.0);
    map.set_unknown_is_occupied(false);
    // Now only the map's edges: 2 m to the west edge.
    let c = map.hull_clearance(&hull, 30.0).unwrap();
    assert_eq!(c.distance_m, 2.0);
    assert_eq!(c.nearest_cell, Some((-1, 5)));
}

#[test]
fn bad_input_is_a_typed_error() {
    let map = map_with(10, 10, 1.0, Origin::new(0.0, 0.0), &[]);
    let tri = [[1.0, 1.0], [2.0, 1.0], [1.0, 2.0]];
    assert!(matches!(
        map.hull_clearance(&[], 1.0),
        Err(MapError::OutlineTooShort { count: 0 })
    ));
    assert!(matches!(
        map.hull_clearance(&tri[..2], 1.0),
        Err(MapError::OutlineTooShort { count: 2 })
    ));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut t = tri;
        t[1][1] = bad;
        assert!(matches!(
            map.hull_clearance(&t, 1.0),
            Err(MapError::OutlineNotFinite { index: 1, .. })
        ));
        assert!(matches!(
            HullOutline::new(&t),
            Err(MapError::OutlineNotFinite { index: 1, .. })
        ));
    }
    for bad in [f64::NAN, -1.0, f64::NEG_INFINITY] {
        assert!(matches!(
            map.hull_clearance(&tri, bad),
            Err(MapError::BadClearanceRange { .. })
        ));
    }
    let hull = HullOutline::new(&tri).unwrap();
    assert!(matches!(
        map.hull_clearance_at(&hull, f64::NAN, 1.0, 0.0, 1.0),
        Err(MapError::OutlineNotFinite { index: 0, .. })
    ));
    assert!(matches!(
        map.hull_clearance_at(&hull, 1.0, 1.0, f64::INFINITY, 1.0),
        Err(MapError::OutlineNotFinite { .. })
    ));
    // A degenerate (zero-area) outline is a segment, measured as such.
    let seg = [[2.0, 2.0], [4.0, 2.0], [3.0, 2.0]];
    assert_eq!(map.hull_clearance(&seg, 30.0).unwrap().distance_m, 2.0);
    // Range 0: collisions only.
    assert_eq!(
        map.hull_clearance(&tri, 0.0).unwrap().distance_m,
        f64::INFINITY
    );
    assert!(
        map.hull_clearance(&rect(-1.0, 1.0, 2.0, 2.0), 0.0)
            .unwrap()
            .collision
    );
}

/// A star-shaped polygon about the origin (simple; usually non-convex): vertex i at the
/// angle (i + jitter_i) / n turns, so consecutive vertices are less than half a turn apart.
fn star(jitter: &[f64], radii: &[f64]) -> Vec<P> {
    let n = jitter.len() as f64;
    jitter
        .iter()
        .zip(radii)
        .enumerate()
        .map(|(i, (&j, &r))| {
            let t = (i as f64 + j) / n * 2.0 * PI;
            [r * t.cos(), r * t.sin()]
        })
        .collect()
}

fn arb_map() -> impl Strategy<Value = OccupancyMap> {
    (
        3u32..22,
        3u32..22,
        prop::sample::select(vec![0.25, 0.5, 1.0, 1.3, 2.0]),
        -50.0f64..50.0,
        -50.0f64..50.0,
        prop_oneof![Just(0.0), Just(FRAC_PI_2), -3.2f64..3.2],
        0.0f64..0.6,
        any::<bool>(),
        any::<u64>(),
    )
        .prop_map(|(w, h, res, ox, oy, yaw, density, unknown_free, seed)| {
            let mut s = seed;
            let cells = (0..w * h)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                    if u < density * 0.8 {
                        Occupancy::Occupied
                    } else if u < density {
                        Occupancy::Unknown
                    } else {
                        Occupancy::Free
                    }
                })
                .collect();
            let o = Origin {
                x_m: ox,
                y_m: oy,
                yaw_rad: yaw,
            };
            let mut m = OccupancyMap::from_cells(w, h, res, o, cells).unwrap();
            m.set_unknown_is_occupied(!unknown_free);
            m
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Random maps (rotated, sparse to dense, unknown cells either way), random simple
    /// polygons (star-shaped, mostly non-convex) up to 6 cells across, placed anywhere from
    /// 3 cells off the map to inside it, at any heading, with ranges from 0 to ∞.
    #[test]
    fn matches_brute_force(
        map in arb_map(),
        jitter in prop::collection::vec(0.0f64..0.9, 3..9),
        radii in prop::collection::vec(0.1f64..3.0, 8),
        fx in -0.2f64..1.2, fy in -0.2f64..1.2, heading in -PI..PI,
        range_cells in prop::sample::select(vec![0.0, 0.3, 1.0, 2.5, 6.0, 40.0, f64::INFINITY]),
    ) {
        let res = map.resolution();
        let body: Vec<P> = star(&jitter, &radii).iter().map(|v| [v[0] * res, v[1] * res]).collect();
        let hull = HullOutline::new(&body).unwrap();
        let (x, y) = map.grid_to_point(fx * map.width() as f64, fy * map.height() as f64);
        let placed = hull.placed(x, y, heading);
        let scale = 1.0 + x.abs().max(y.abs());
        let c = check(&map, &placed, range_cells * res, 12, 1e-9 * scale);
        prop_assert_eq!(map.hull_clearance_at(&hull, x, y, heading, range_cells * res).unwrap(), c);
    }

    /// Grid-aligned rectangles with corners on the half-cell lattice, on an unrotated map:
    /// every touch is exact, so collision must match the brute force exactly.
    #[test]
    fn exact_touches_match_brute_force(
        w in 3u32..16, h in 3u32..16, seed in any::<u64>(), density in 0.0f64..0.5,
        x0 in -4i32..36, y0 in -4i32..36, dx in 1i32..8, dy in 1i32..8,
        tri in any::<bool>(),
    ) {
        let mut s = seed;
        let blocked: Vec<(i32, i32)> = (0..w as i32 * h as i32).filter_map(|i| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 <= density).then_some((i % w as i32, i / w as i32))
        }).collect();
        let map = map_with(w, h, 1.0, Origin::new(0.0, 0.0), &blocked);
        let (a, b) = (x0 as f64 * 0.5, y0 as f64 * 0.5);
        let (c, d) = (a + dx as f64 * 0.5, b + dy as f64 * 0.5);
        let hull = if tri { vec![[a, b], [c, b], [a, d]] } else { rect(a, b, c, d) };
        // a distance to the triangle's slanted side is not exact in floating point (one
        // ulp apart from the brute force's was seen); a touch is, so collision is compared
        // exactly
        let got = check(&map, &hull, 40.0, 26, 1e-12);
        prop_assert_eq!(got.collision, brute(&map, &hull, 26).0 == 0.0, "{:?}", got);
    }

    /// The brute force's polygon distance agrees with parry2d on convex polygons (to parry2d's
    /// f32 GJK: it has been seen 1.7e-3 off at 2.5 m).
    #[test]
    fn brute_force_agrees_with_parry(
        jitter in prop::collection::vec(0.0f64..0.9, 3..9),
        cx in -4.0f64..4.0, cy in -4.0f64..4.0, yaw in -PI..PI,
    ) {
        use parry2d::math::{Pose, Vector};
        use parry2d::query::distance;
        use parry2d::shape::ConvexPolygon;
        let pts: Vec<P> = star(&jitter, &[2.0; 8]).iter().map(|v| [v[0] + cx, v[1] + cy]).collect();
        let poly = ConvexPolygon::from_convex_polyline(pts.iter().map(|v| Vector::new(v[0] as f32, v[1] as f32)).collect());
        prop_assume!(poly.is_some());
        let (s, c) = yaw.sin_cos();
        let sq: Vec<P> = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].iter().map(|v: &P| [c * v[0] - s * v[1], s * v[0] + c * v[1]]).collect();
        let sq_shape = ConvexPolygon::from_convex_polyline(sq.iter().map(|v| Vector::new(v[0] as f32, v[1] as f32)).collect()).unwrap();
        let want = distance(&Pose::identity(), &poly.unwrap(), &Pose::identity(), &sq_shape).unwrap().distance as f64;
        prop_assert!((polygon_distance(&pts, &sq) - want).abs() < 5e-3, "{} vs {}", polygon_distance(&pts, &sq), want);
    }
}

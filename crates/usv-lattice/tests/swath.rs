//! Swaths against an exact parry2d polygon–square test on densely sampled motion.
//!
//! The "truth" for a motion is the set of cells that parry2d says the footprint intersects
//! at dense placements: 1000 per pose-to-pose step for coarse pose lists (the thesis-like
//! semicircle, turns on the spot, random proptest poses), 64 per step (r/256 apart) for
//! paths already sampled every r/4. parry2d works in `f32`: to keep its rounding
//! (≈ 1e-6 m) from counting cells that are touched only by rounding, the truth's squares are
//! shrunk by 1e-5 m, and shapes are placed relative to the cell centre.

use std::collections::HashSet;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use parry2d::math::{Pose as ParryPose, Vector};
use parry2d::query::intersection_test;
use parry2d::shape::Cuboid;
use proptest::prelude::*;
use usv_lattice::primitive::Pose;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::primitive::swath::swath;

fn pose(x: f64, y: f64, h: f64, k: f64) -> Pose {
    Pose {
        x_m: x,
        y_m: y,
        heading_rad: h,
        curvature_1_m: k,
        speed_m_s: 1.0,
        t_s: 0.0,
    }
}

/// Cells that parry2d finds the footprint intersecting at each of `placements`.
fn truth(placements: &[(f64, f64, f64)], fp: &Footprint, r: f64) -> HashSet<[i32; 2]> {
    let cell = Cuboid::new(Vector::new(
        (r / 2.0 - 1e-5) as f32,
        (r / 2.0 - 1e-5) as f32,
    ));
    let reach = fp.reach_m();
    let mut found = HashSet::new();
    for &(x, y, h) in placements {
        let placed = fp.placed(x, y, h);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for v in &placed {
            lo = [lo[0].min(v[0]), lo[1].min(v[1])];
            hi = [hi[0].max(v[0]), hi[1].max(v[1])];
        }
        let (i0, i1) = (
            (lo[0] / r).round() as i32 - 1,
            (hi[0] / r).round() as i32 + 1,
        );
        let (j0, j1) = (
            (lo[1] / r).round() as i32 - 1,
            (hi[1] / r).round() as i32 + 1,
        );
        for i in i0..=i1 {
            for j in j0..=j1 {
                if found.contains(&[i, j]) {
                    continue;
                }
                let (cx, cy) = (f64::from(i) * r, f64::from(j) * r);
                if (cx - x).hypot(cy - y) > reach + r {
                    continue;
                }
                let at = ParryPose::new(Vector::new((x - cx) as f32, (y - cy) as f32), h as f32);
                if intersection_test(&at, fp.shape(), &ParryPose::IDENTITY, &cell)
                    .unwrap()
                    .intersecting
                {
                    found.insert([i, j]);
                }
            }
        }
    }
    found
}

/// Linear interpolation (x, y, θ in proportion) with `n` sub-steps per pose-to-pose step.
fn lerp_placements(poses: &[Pose], n: usize) -> Vec<(f64, f64, f64)> {
    let mut out = vec![(poses[0].x_m, poses[0].y_m, poses[0].heading_rad)];
    for w in poses.windows(2) {
        for s in 1..=n {
            let t = s as f64 / n as f64;
            out.push((
                w[0].x_m + t * (w[1].x_m - w[0].x_m),
                w[0].y_m + t * (w[1].y_m - w[0].y_m),
                w[0].heading_rad + t * (w[1].heading_rad - w[0].heading_rad),
            ));
        }
    }
    out
}

/// A path of circular arcs and straights: (length, curvature) pieces from (0, 0, θ0).
/// Returns the exact pose at arc length `s`.
fn along(pieces: &[(f64, f64)], theta0: f64, s: f64) -> (f64, f64, f64, f64) {
    let (mut x, mut y, mut h) = (0.0, 0.0, theta0);
    let mut left = s;
    for &(len, k) in pieces {
        let d = left.min(len);
        if k.abs() < 1e-12 {
            x += d * h.cos();
            y += d * h.sin();
        } else {
            let h1 = h + k * d;
            x += (h1.sin() - h.sin()) / k;
            y -= (h1.cos() - h.cos()) / k;
            h = h1;
        }
        left -= d;
        if left <= 0.0 {
            return (x, y, h, k);
        }
    }
    (x, y, h, pieces.last().map_or(0.0, |p| p.1))
}

/// Samples of the path at spacing ≤ `spacing`, and the exact dense truth placements
/// (`sub` per sample step).
fn sampled(
    pieces: &[(f64, f64)],
    theta0: f64,
    spacing: f64,
    sub: usize,
) -> (Vec<Pose>, Vec<(f64, f64, f64)>) {
    let total: f64 = pieces.iter().map(|p| p.0).sum();
    let n = (total / spacing).ceil() as usize;
    let poses: Vec<Pose> = (0..=n)
        .map(|i| {
            let (x, y, h, k) = along(pieces, theta0, total * i as f64 / n as f64);
            pose(x, y, h, k)
        })
        .collect();
    let dense = (0..=n * sub)
        .map(|i| {
            let (x, y, h, _) = along(pieces, theta0, total * i as f64 / (n * sub) as f64);
            (x, y, h)
        })
        .collect();
    (poses, dense)
}

fn footprints() -> Vec<(&'static str, Footprint, f64)> {
    vec![
        (
            "spec example at 0.25 m",
            Footprint::from_polygon(
                &[
                    [0.5, 0.0],
                    [0.2, 0.3],
                    [-0.5, 0.3],
                    [-0.5, -0.3],
                    [0.2, -0.3],
                ],
                0.1,
            )
            .unwrap(),
            0.25,
        ),
        (
            "31 m × 9.6 m ferry at 1 m",
            Footprint::from_polygon(
                &[
                    [15.6, 0.0],
                    [11.0, 4.8],
                    [-15.6, 4.8],
                    [-15.6, -4.8],
                    [11.0, -4.8],
                ],
                0.5,
            )
            .unwrap(),
            1.0,
        ),
        (
            "small boat at 1 m (footprint < cell)",
            Footprint::from_polygon(&[[0.4, 0.0], [-0.3, 0.2], [-0.3, -0.2]], 0.0).unwrap(),
            1.0,
        ),
    ]
}

/// Checks no miss and returns (swath size, truth size).
fn check(
    name: &str,
    poses: &[Pose],
    dense: &[(f64, f64, f64)],
    fp: &Footprint,
    r: f64,
) -> (usize, usize) {
    let s = swath(poses, fp, r);
    assert!(
        s.windows(2).all(|w| w[0] < w[1]),
        "{name}: not sorted/deduplicated"
    );
    let set: HashSet<[i32; 2]> = s.iter().copied().collect();
    let t = truth(dense, fp, r);
    let mut missed: Vec<_> = t.difference(&set).copied().collect();
    missed.sort_unstable();
    assert!(missed.is_empty(), "{name}: swath misses cells {missed:?}");
    (s.len(), t.len())
}

/// (length m, curvature 1/m) pieces of a path.
type Pieces = Vec<(f64, f64)>;

#[test]
fn straight_arc_and_s_shape_never_miss_and_stay_tight() {
    let paths: Vec<(&str, Pieces, f64)> = vec![
        ("straight east", vec![(5.0, 0.0)], 0.0),
        (
            "straight (2,1)",
            vec![(5f64.hypot(2.5), 0.0)],
            0.5f64.atan(),
        ),
        ("quarter circle r=5", vec![(5.0 * FRAC_PI_2, 0.2)], 0.0),
        ("right arc from 45°", vec![(3.0, -0.3)], PI / 4.0),
        ("S-shape", vec![(2.5, 0.25), (1.0, 0.0), (2.5, -0.25)], 0.0),
    ];
    let mut worst: f64 = 0.0;
    for (fname, fp, r) in footprints() {
        for (pname, pieces, theta0) in &paths {
            // Scale the paths with the footprint so the ferry gets ferry-sized motions
            // (radius 30 m instead of 5 m).
            let scale = if fp.reach_m() > 5.0 { 6.0 } else { 1.0 };
            let pieces: Vec<(f64, f64)> = pieces
                .iter()
                .map(|&(l, k)| (l * scale, k / scale))
                .collect();
            // Poses every r/4 (as generated primitives are sampled), truth every r/256.
            let (poses, dense) = sampled(&pieces, *theta0, r / 4.0, 64);
            let name = format!("{pname} / {fname}");
            let (s, t) = check(&name, &poses, &dense, &fp, r);
            let ratio = s as f64 / t as f64;
            eprintln!("{name}: swath {s} cells, dense truth {t}, ratio {ratio:.3}");
            worst = worst.max(ratio);
            assert!(ratio <= 1.3, "{name}: swath {s} vs truth {t} cells");
        }
    }
    eprintln!("worst swath/truth ratio: {worst:.3}");
}

#[test]
fn coarse_samples_of_an_arc_are_still_covered() {
    // Ten poses along a semicircle of radius 5 (like the thesis' 180° primitive):
    // 20° and 1.74 m between poses; the true motion is the arc.
    let (fname, fp, r) = footprints().swap_remove(0);
    let pieces = [(5.0 * PI, 0.2)];
    let poses: Vec<Pose> = (0..=9)
        .map(|i| {
            let (x, y, h, k) = along(&pieces, 0.0, 5.0 * PI * i as f64 / 9.0);
            pose(x, y, h, k)
        })
        .collect();
    let dense: Vec<_> = (0..=9000)
        .map(|i| {
            let (x, y, h, _) = along(&pieces, 0.0, 5.0 * PI * i as f64 / 9000.0);
            (x, y, h)
        })
        .collect();
    let (s, t) = check(
        &format!("coarse semicircle / {fname}"),
        &poses,
        &dense,
        &fp,
        r,
    );
    // The lerp model between the same poses is covered as well.
    let lerp = lerp_placements(&poses, 1000);
    check("coarse semicircle (lerp)", &poses, &lerp, &fp, r);
    eprintln!(
        "coarse semicircle: swath {s}, truth {t}, ratio {:.3}",
        s as f64 / t as f64
    );
    assert!((s as f64) <= 1.3 * t as f64);
}

#[test]
fn rotation_on_the_spot_covers_the_disc_of_the_half_diagonal() {
    for (r, a, b, centre) in [
        (1.0, 3.0, 1.0, (0.0, 0.0)),
        (0.25, 0.7, 0.3, (0.0, 0.0)),
        (0.1, 1.0, 0.45, (0.03, -0.02)),
    ] {
        let rect = [[a, b], [-a, b], [-a, -b], [a, -b]];
        let fp = Footprint::from_polygon(&rect, 0.0).unwrap();
        let reach = a.hypot(b);
        assert!((fp.reach_m() - reach).abs() < 1e-12);
        // A full turn given by only 9 poses (45° apart): the swath must sub-step.
        let poses: Vec<Pose> = (0..=8)
            .map(|k| pose(centre.0, centre.1, TAU * f64::from(k) / 8.0, 0.0))
            .collect();
        let s = swath(&poses, &fp, r);
        let set: HashSet<[i32; 2]> = s.iter().copied().collect();
        let n = (reach / r).ceil() as i32 + 3;
        let mut worst_out: f64 = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                let (cx, cy) = (f64::from(i) * r - centre.0, f64::from(j) * r - centre.1);
                // Distance from the rotation centre to the nearest point of the cell.
                let dx = (cx.abs() - r / 2.0).max(0.0);
                let dy = (cy.abs() - r / 2.0).max(0.0);
                let near = dx.hypot(dy);
                if near < reach - 1e-9 {
                    assert!(
                        set.contains(&[i, j]),
                        "r {r}: cell ({i},{j}) inside the disc is missing"
                    );
                }
                if set.contains(&[i, j]) {
                    assert!(
                        cx.hypot(cy) <= reach + r * 2f64.sqrt(),
                        "r {r}: cell ({i},{j}) beyond reach + diagonal"
                    );
                    worst_out = worst_out.max(near - reach);
                }
            }
        }
        eprintln!(
            "rotation r {r}: {} cells; farthest cell's nearest point {worst_out:.2e} m beyond reach",
            s.len()
        );
        assert!(worst_out < 0.02 * r);
    }
}

fn arb_motion() -> impl Strategy<Value = (Vec<Pose>, f64, f64, f64)> {
    (
        prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, -1.6..1.6f64), 1..4),
        0.1..1.5f64,
        0.05..0.8f64,
        prop::sample::select(vec![0.1, 0.25, 1.0]),
    )
        .prop_map(|(steps, a, b, r)| {
            let mut poses = vec![pose(0.0, 0.0, 0.0, 0.0)];
            for (x, y, dh) in steps {
                let h = poses.last().unwrap().heading_rad + dh;
                poses.push(pose(x, y, h, 0.0));
            }
            (poses, a, b, r)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_motions_never_miss((poses, a, b, r) in arb_motion(), margin in 0.0..0.2f64) {
        let fp = Footprint::from_polygon(&[[a, 0.0], [0.3 * a, b], [-a, b], [-a, -b], [0.3 * a, -b]], margin).unwrap();
        let dense = lerp_placements(&poses, 1000);
        let (s, t) = check("random", &poses, &dense, &fp, r);
        prop_assert!(s >= t);
    }
}

//! The space-time test is sound: on the shipped set's primitives against targets drawn to
//! pass close, it never calls a move clear that dense sampling sees collide, and it calls
//! clear almost every move that dense sampling keeps well clear of the region.

use std::f64::consts::PI;

use usv_engine::bundled::gunnerus_primitives;
use usv_engine::traffic::predict::{PredictedTarget, Uncertainty};
use usv_engine::traffic::spacetime::{FramedTarget, OwnMotion, Swept, primitive_clear, rest_clear};
use usv_engine::traffic::{Target, TargetMotion, Waypoint};
use usv_lattice::primitive::Pose;
use usv_lattice::primitive::footprint::Footprint;

/// SplitMix64: a small deterministic generator.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// The pose at time `t` on the chord between samples.
fn pose_at(poses: &[Pose], t: f64) -> (f64, f64, f64) {
    let k = poses
        .partition_point(|p| p.t_s <= t)
        .clamp(1, poses.len() - 1);
    let (a, b) = (&poses[k - 1], &poses[k]);
    let f = if b.t_s > a.t_s {
        ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (
        a.x_m + f * (b.x_m - a.x_m),
        a.y_m + f * (b.y_m - a.y_m),
        a.heading_rad + f * (b.heading_rad - a.heading_rad),
    )
}

/// The least clearance of our hull from the region, sampled every `dt`.
fn sampled_clearance(
    poses: &[Pose],
    depart: f64,
    hull: &Footprint,
    region: &FramedTarget<'_>,
    dt: f64,
) -> f64 {
    let end = poses.last().unwrap().t_s;
    let n = (end / dt).ceil().max(1.0) as usize;
    (0..=n)
        .map(|k| {
            let t = (k as f64 * dt).min(end);
            let (x, y, th) = pose_at(poses, t);
            let placed: Vec<(f64, f64)> =
                hull.placed(x, y, th).iter().map(|v| (v[0], v[1])).collect();
            region.capsule_at(depart + t).signed_clearance(&placed)
        })
        .fold(f64::INFINITY, f64::min)
}

fn target(rng: &mut Rng, route: bool) -> Target {
    let motion = if route {
        let mut t = -20.0;
        let (mut x, mut y) = (rng.range(-120.0, 120.0), rng.range(-120.0, 120.0));
        let points = (0..4)
            .map(|_| {
                let w = Waypoint {
                    t_s: t,
                    x_m: x,
                    y_m: y,
                };
                t += rng.range(5.0, 30.0);
                x += rng.range(-60.0, 60.0);
                y += rng.range(-60.0, 60.0);
                w
            })
            .collect();
        TargetMotion::Route(points)
    } else {
        TargetMotion::ConstantVelocity {
            x_m: rng.range(-120.0, 120.0),
            y_m: rng.range(-120.0, 120.0),
            course_rad: rng.range(-PI, PI),
            speed_m_s: rng.range(0.0, 6.0),
        }
    };
    Target {
        id: "T".into(),
        length_m: rng.range(10.0, 60.0),
        beam_m: rng.range(3.0, 12.0),
        motion,
    }
}

#[test]
fn never_clear_when_dense_sampling_collides() {
    let set = gunnerus_primitives().unwrap();
    let hull = Footprint::new(&set.spec.footprint).unwrap();
    let mut rng = Rng(11);
    let (mut collide, mut clear_far, mut far, mut checked) = (0, 0, 0, 0);
    for k in 0..250 {
        let p = &set.primitives[(rng.next() * set.primitives.len() as f64) as usize];
        let t = target(&mut rng, k % 3 == 0);
        let region = FramedTarget::new(
            PredictedTarget {
                target: &t,
                start_time_s: rng.range(-10.0, 10.0),
                clearance_m: rng.range(0.0, 20.0),
                uncertainty: Uncertainty {
                    base_m: rng.range(0.0, 3.0),
                    growth_m_per_s: rng.range(0.0, 0.2),
                },
            },
            (0.0, 0.0),
            0.0,
        );
        let depart = rng.range(0.0, 40.0);
        let own = OwnMotion {
            poses: &p.poses,
            offset: (0.0, 0.0),
            depart_s: depart,
            footprint: &hull,
        };
        let verdict = primitive_clear(&own, &region);
        // Sampling every 10 ms: a hull point moves at most a few centimetres in between.
        let sampled = sampled_clearance(&p.poses, depart, &hull, &region, 0.01);
        checked += 1;
        if sampled <= 0.0 {
            collide += 1;
            assert!(
                !verdict,
                "case {k}: clear, yet dense sampling collides ({sampled} m)"
            );
        }
        if sampled > 1.0 {
            far += 1;
            if verdict {
                clear_far += 1;
            }
        }
    }
    // The draw must exercise both sides.
    assert!(
        collide > 20 && far > 20,
        "collide {collide}, far {far} of {checked}"
    );
    // Conservative only near a graze: at least 99 % of the moves 1 m clear are clear.
    assert!(
        clear_far * 100 >= far * 99,
        "{clear_far} of {far} clear moves called clear"
    );
}

#[test]
fn rest_is_sound_against_dense_sampling() {
    let set = gunnerus_primitives().unwrap();
    let hull = Footprint::new(&set.spec.footprint).unwrap();
    let mut rng = Rng(5);
    let mut collide = 0;
    for k in 0..200 {
        let t = target(&mut rng, k % 2 == 0);
        let region = FramedTarget::new(
            PredictedTarget {
                target: &t,
                start_time_s: 0.0,
                clearance_m: 10.0,
                uncertainty: Uncertainty::default(),
            },
            (0.0, 0.0),
            0.0,
        );
        let (t0, t1) = (rng.range(0.0, 20.0), rng.range(20.0, 60.0));
        let heading = rng.range(-PI, PI);
        let verdict = rest_clear(&hull, (0.0, 0.0), heading, t0, t1, &region);
        let placed: Vec<(f64, f64)> = hull
            .placed(0.0, 0.0, heading)
            .iter()
            .map(|v| (v[0], v[1]))
            .collect();
        let n = ((t1 - t0) / 0.02) as usize;
        let sampled = (0..=n)
            .map(|i| {
                region
                    .capsule_at((t0 + i as f64 * 0.02).min(t1))
                    .signed_clearance(&placed)
            })
            .fold(f64::INFINITY, f64::min);
        if sampled <= 0.0 {
            collide += 1;
            assert!(
                !verdict,
                "case {k}: rest called clear, yet sampling collides"
            );
        }
        if sampled > 1.0 {
            assert!(verdict, "case {k}: 1 m clear at rest, yet not called clear");
        }
    }
    assert!(collide > 15, "{collide}");
}

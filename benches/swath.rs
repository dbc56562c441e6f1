//! Swath computation per primitive, and `.usvp` loading of a realistic set.
//!
//! - `swath/*`: one primitive's swath (poses every r/4 as generated primitives have them,
//!   or the thesis' 10 poses), for a 1.0 m × 0.6 m boat and the 31 m × 9.6 m ferry.
//! - `usvp_load/2000x40`: `read_usvp` of 2000 primitives with 40 poses each and ferry swaths
//!   at 1 m (the figures of the file are printed before the run).

use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

use criterion::Criterion;
use usv_lattice::format::{
    ImportOptions, mprim_to_primitive_set, read_mprim, read_usvp, write_usvp,
};
use usv_lattice::lattice::spec::FootprintSpec;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::primitive::swath::swath;
use usv_lattice::primitive::{Pose, Primitive, PrimitiveSet};

const THESIS: &str = include_str!("../crates/usv-lattice/tests/data/thesis_test1.mprim");

fn boat() -> FootprintSpec {
    FootprintSpec {
        polygon_m: vec![
            [0.5, 0.0],
            [0.2, 0.3],
            [-0.5, 0.3],
            [-0.5, -0.3],
            [0.2, -0.3],
        ],
        margin_m: 0.1,
    }
}

fn ferry() -> FootprintSpec {
    FootprintSpec {
        polygon_m: vec![
            [15.6, 0.0],
            [11.0, 4.8],
            [-15.6, 4.8],
            [-15.6, -4.8],
            [11.0, -4.8],
        ],
        margin_m: 0.5,
    }
}

/// A circular arc of `radius` turning by `turn` from heading 0, sampled every `spacing`.
fn arc(radius: f64, turn: f64, spacing: f64) -> Vec<Pose> {
    let len = radius * turn;
    let n = (len / spacing).ceil() as usize;
    (0..=n)
        .map(|i| {
            let s = len * i as f64 / n as f64;
            let h = s / radius;
            Pose {
                x_m: radius * h.sin(),
                y_m: radius * (1.0 - h.cos()),
                heading_rad: h,
                curvature_1_m: 1.0 / radius,
                speed_m_s: 1.0,
                t_s: s,
            }
        })
        .collect()
}

/// 2000 primitives of 40 poses: the thesis set's paths resampled, ferry swaths at 1 m.
fn realistic_set() -> PrimitiveSet {
    let mut opts = ImportOptions::new(ferry());
    opts.name = "bench".into();
    let thesis = mprim_to_primitive_set(&read_mprim(THESIS).unwrap(), &opts).unwrap();
    let fp = Footprint::new(&ferry()).unwrap();
    let mut primitives: Vec<Primitive> = Vec::with_capacity(2000);
    for k in 0..2000 {
        let mut p = thesis.primitives[k % thesis.primitives.len()].clone();
        let src = p.poses.clone();
        p.poses = (0..40)
            .map(|i| {
                let u = i as f64 / 39.0 * (src.len() - 1) as f64;
                let a = (u.floor() as usize).min(src.len() - 2);
                let t = u - a as f64;
                let (p0, p1) = (src[a], src[a + 1]);
                let mix = |x: f64, y: f64| x + t * (y - x);
                Pose {
                    x_m: mix(p0.x_m, p1.x_m),
                    y_m: mix(p0.y_m, p1.y_m),
                    heading_rad: mix(p0.heading_rad, p1.heading_rad),
                    curvature_1_m: mix(p0.curvature_1_m, p1.curvature_1_m),
                    speed_m_s: mix(p0.speed_m_s, p1.speed_m_s),
                    t_s: mix(p0.t_s, p1.t_s),
                }
            })
            .collect();
        p.swath = swath(&p.poses, &fp, 1.0);
        primitives.push(p);
    }
    primitives.sort_by_key(|p| (p.start, p.end));
    PrimitiveSet {
        spec: thesis.spec,
        primitives,
        free_space: None,
        sbpl_collision: None,
    }
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let boat_fp = Footprint::new(&boat()).unwrap();
    let ferry_fp = Footprint::new(&ferry()).unwrap();
    let thesis_boat =
        mprim_to_primitive_set(&read_mprim(THESIS).unwrap(), &ImportOptions::new(boat())).unwrap();
    let semicircle = thesis_boat
        .primitives
        .iter()
        .find(|p| p.start.heading == 0 && p.end.dx_cells == 0 && p.end.dy_cells == 10)
        .unwrap()
        .poses
        .clone();

    let cases: Vec<(&str, Vec<Pose>, &Footprint, f64)> = vec![
        (
            "boat_quarter_r5_1m_poses_r4",
            arc(5.0, FRAC_PI_2, 0.25),
            &boat_fp,
            1.0,
        ),
        (
            "boat_quarter_r5_0.25m_poses_r4",
            arc(5.0, FRAC_PI_2, 0.0625),
            &boat_fp,
            0.25,
        ),
        (
            "boat_thesis_semicircle_10_poses_1m",
            semicircle.clone(),
            &boat_fp,
            1.0,
        ),
        (
            "ferry_quarter_r30_1m_poses_r4",
            arc(30.0, FRAC_PI_2, 0.25),
            &ferry_fp,
            1.0,
        ),
        (
            "ferry_thesis_semicircle_10_poses_1m",
            semicircle,
            &ferry_fp,
            1.0,
        ),
    ];
    for (name, poses, fp, r) in &cases {
        let cells = swath(poses, fp, *r).len();
        eprintln!("swath/{name}: {} poses, {cells} cells", poses.len());
    }
    let mut g = c.benchmark_group("swath");
    for (name, poses, fp, r) in &cases {
        g.bench_function(*name, |b| b.iter(|| swath(black_box(poses), fp, *r)));
    }
    g.bench_function("boat_all_72_thesis_primitives_1m", |b| {
        b.iter(|| {
            thesis_boat
                .primitives
                .iter()
                .map(|p| swath(black_box(&p.poses), &boat_fp, 1.0).len())
                .sum::<usize>()
        })
    });
    g.finish();

    let set = realistic_set();
    let mut bytes = Vec::new();
    write_usvp(&set, &mut bytes).unwrap();
    let cells: usize = set.primitives.iter().map(|p| p.swath.len()).sum();
    eprintln!(
        "usvp_load/2000x40: {} primitives, {} poses, {cells} swath cells, {} bytes",
        set.primitives.len(),
        set.primitives.iter().map(|p| p.poses.len()).sum::<usize>(),
        bytes.len()
    );
    assert_eq!(read_usvp(&bytes).unwrap(), set);
    let mut g = c.benchmark_group("usvp_load");
    g.sample_size(30);
    g.bench_function("2000x40", |b| {
        b.iter(|| read_usvp(black_box(&bytes)).unwrap())
    });
    g.bench_function("write_2000x40", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(bytes.len());
            write_usvp(black_box(&set), &mut out).unwrap();
            out
        })
    });
    g.finish();
    c.final_summary();
}

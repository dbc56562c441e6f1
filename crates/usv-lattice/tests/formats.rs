//! Primitive files: `.usvp`, SBPL `.mprim`, Nav2 lattice JSON.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use proptest::prelude::*;
use usv_lattice::format::{
    FormatError, ImportOptions, MprimSet, mprim_to_primitive_set, mprim_to_string,
    nav2_to_primitive_set, primitive_set_to_mprim, read_mprim, read_nav2_json, read_usvp,
    read_usvp_contents, read_usvp_file, write_usvp, write_usvp_file, write_usvp_with_heuristic,
};
use usv_lattice::lattice::HeadingSet;
use usv_lattice::lattice::spec::{FootprintSpec, HeadingsSpec};
use usv_lattice::primitive::PrimitiveSet;

const THESIS: &str = include_str!("data/thesis_test1.mprim");
const NAV2: &str = include_str!("data/nav2_small_lattice.json");

fn footprint() -> FootprintSpec {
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

fn thesis_set() -> PrimitiveSet {
    let m = read_mprim(THESIS).unwrap();
    let mut opts = ImportOptions::new(footprint());
    opts.name = "thesis".into();
    opts.nominal_speed_m_s = 1.5;
    mprim_to_primitive_set(&m, &opts).unwrap()
}

fn usvp_bytes(set: &PrimitiveSet) -> Vec<u8> {
    let mut out = Vec::new();
    write_usvp(set, &mut out).unwrap();
    out
}

// ---------------------------------------------------------------- SBPL .mprim

#[test]
fn thesis_mprim_reads_with_its_quirks() {
    let m = read_mprim(THESIS).unwrap();
    assert_eq!(m.resolution_m, 1.0);
    assert_eq!(m.number_of_angles, 8);
    assert_eq!(m.primitives.len(), 72);
    for p in &m.primitives {
        assert!(p.end_angle < 8);
        assert_eq!(p.poses.len(), 10);
        assert_eq!(p.cost_multiplier, 1);
        assert_eq!(p.poses[0][..2], [0.0, 0.0]);
        let last = p.poses[9];
        assert_eq!(
            [last[0], last[1]],
            [f64::from(p.end_dx), f64::from(p.end_dy)],
            "end snapped"
        );
        for q in &p.poses {
            assert!((0.0..TAU).contains(&q[2]), "θ {} not in [0, 2π)", q[2]);
        }
    }
    // Primitive 0 of start angle 0: θ written as 6.2832 reads as 0.
    assert!(m.primitives[0].poses.iter().all(|q| q[2] == 0.0));
    // The five end angles written as 8 read as 0 (primID 1 of start angle 1: "5 2 8").
    let eights = THESIS
        .lines()
        .filter(|l| l.starts_with("endpose_c:") && l.ends_with(" 8"))
        .count();
    assert_eq!(eights, 5);
    let p = m
        .primitives
        .iter()
        .find(|p| p.start_angle == 1 && p.end_dx == 5 && p.end_dy == 2)
        .unwrap();
    assert_eq!(p.end_angle, 0);
}

#[test]
fn thesis_mprim_round_trips() {
    let m = read_mprim(THESIS).unwrap();
    let text = mprim_to_string(&m);
    let again = read_mprim(&text).unwrap();
    assert_eq!(m, again);
    assert_eq!(text, mprim_to_string(&again));
    // SBPL-style text: 4 decimals.
    assert!(
        text.contains("\n1.0000 0.0000 0.0000\n") || text.contains("\n1.0000 -0.0000 0.0000\n")
    );
}

#[test]
fn thesis_converts_to_a_primitive_set() {
    let set = thesis_set();
    assert_eq!(set.spec.headings, HeadingsSpec::Preset("uniform8".into()));
    assert_eq!(set.spec.heading_set().unwrap(), HeadingSet::uniform8());
    assert_eq!(set.spec.heading_changes, vec![-3, -2, -1, 0, 1, 2, 3, 4]);
    assert_eq!(set.primitives.len(), 72);
    let h = HeadingSet::uniform8();
    for w in set.primitives.windows(2) {
        assert!((w[0].start, w[0].end) <= (w[1].start, w[1].end), "sorted");
    }
    for p in &set.primitives {
        let first = p.poses[0];
        let last = p.poses[p.poses.len() - 1];
        assert_eq!(first.heading_rad, h.angle_rad(usize::from(p.start.heading)));
        let d = (last.heading_rad - h.angle_rad(usize::from(p.end.heading))) / TAU;
        assert!(
            (d - d.round()).abs() < 1e-12,
            "last heading on the end angle"
        );
        for w in p.poses.windows(2) {
            assert!(
                (w[1].heading_rad - w[0].heading_rad).abs() < PI,
                "continuous"
            );
        }
        assert!((p.duration_s - p.length_m / 1.5).abs() < 1e-12);
        assert_eq!(p.cost, p.duration_s);
        assert!(p.swath.contains(&[0, 0]));
        assert!(p.swath.contains(&[p.end.dx_cells, p.end.dy_cells]));
        assert!(p.swath.windows(2).all(|w| w[0] < w[1]));
    }
    // (0,0,0) → (5,5,π/2): a 5 m quarter circle (7.854 m), as a 10-pose polyline.
    let q = set
        .primitives
        .iter()
        .find(|p| p.start.heading == 0 && p.end.dx_cells == 5 && p.end.dy_cells == 5)
        .unwrap();
    assert_eq!(q.end.heading, 2);
    assert!(
        (q.length_m - 5.0 * FRAC_PI_2).abs() < 0.02,
        "{}",
        q.length_m
    );
    assert!((q.poses[5].curvature_1_m - 0.2).abs() < 0.01);
    // (0,0,0) → (0,10,π): a 5 m semicircle.
    let s = set
        .primitives
        .iter()
        .find(|p| p.start.heading == 0 && p.end.dx_cells == 0 && p.end.dy_cells == 10)
        .unwrap();
    assert!((s.length_m - 5.0 * PI).abs() < 0.1, "{}", s.length_m);
}

#[test]
fn primitive_set_round_trips_through_mprim() {
    let set = thesis_set();
    let m = primitive_set_to_mprim(&set).unwrap();
    let text = mprim_to_string(&m);
    let mut opts = ImportOptions::new(footprint());
    opts.name = "thesis".into();
    opts.nominal_speed_m_s = 1.5;
    let again = mprim_to_primitive_set(&read_mprim(&text).unwrap(), &opts).unwrap();
    assert_eq!(set, again);
    assert!(set.primitives.iter().all(|p| p.cost_multiplier == 1));
    // The multiplier is kept as a field (and in the time cost), and written back.
    let tripled = THESIS.replace("additionalactioncostmult: 1", "additionalactioncostmult: 3");
    let set3 = mprim_to_primitive_set(&read_mprim(&tripled).unwrap(), &opts).unwrap();
    assert!(set3.primitives.iter().all(|p| p.cost_multiplier == 3));
    assert!(set3.primitives.iter().all(|p| p.cost == 3.0 * p.duration_s));
    let m3 = primitive_set_to_mprim(&set3).unwrap();
    assert!(m3.primitives.iter().all(|p| p.cost_multiplier == 3));
}

#[test]
fn cost_multipliers_are_written_back_exactly() {
    // Different multipliers per primitive, large ones included, through .mprim and .usvp.
    let mut m = read_mprim(THESIS).unwrap();
    for (k, p) in m.primitives.iter_mut().enumerate() {
        p.cost_multiplier = [1, 2, 7, 1000, u32::MAX][k % 5];
    }
    let set = mprim_to_primitive_set(&m, &ImportOptions::new(footprint())).unwrap();
    let back = primitive_set_to_mprim(&set).unwrap();
    let sorted = |s: &MprimSet| {
        let mut v: Vec<_> = s
            .primitives
            .iter()
            .map(|p| {
                (
                    p.start_angle,
                    p.end_dx,
                    p.end_dy,
                    p.end_angle,
                    p.cost_multiplier,
                )
            })
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(sorted(&back), sorted(&m));
    let text = mprim_to_string(&back);
    assert!(text.contains("additionalactioncostmult: 4294967295\n"));
    assert_eq!(read_usvp(&usvp_bytes(&set)).unwrap(), set);
    // A weighted cost is not mistaken for a multiplier (the old rounding of cost / duration
    // made 2.6 × duration a multiplier of 3).
    let mut weighted = thesis_set();
    for p in &mut weighted.primitives {
        p.cost = 2.6 * p.duration_s;
    }
    let m = primitive_set_to_mprim(&weighted).unwrap();
    assert!(m.primitives.iter().all(|p| p.cost_multiplier == 1));
    assert_eq!(read_usvp(&usvp_bytes(&weighted)).unwrap(), weighted);
}

#[test]
fn a_zero_cost_multiplier_is_a_typed_error() {
    let mut set = thesis_set();
    set.primitives[4].cost_multiplier = 0;
    let e = write_usvp(&set, &mut Vec::new()).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Invalid {
                primitive: Some(4),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("cost multiplier 0"), "{e}");
    let e = primitive_set_to_mprim(&set).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Invalid {
                primitive: Some(4),
                ..
            }
        ),
        "{e:?}"
    );
    // In a file: primitive 0's multiplier (after states, length, duration, cost) := 0.
    let bytes = usvp_bytes(&thesis_set());
    let (start, len) = sections(&bytes)[2];
    let at = start + 4 + 40;
    let mut bad = bytes.clone();
    assert_eq!(bad[at..at + 4], 1u32.to_le_bytes());
    bad[at..at + 4].copy_from_slice(&0u32.to_le_bytes());
    let crc = crc32(&bad[start..start + len]);
    bad[start - 4..start].copy_from_slice(&crc.to_le_bytes());
    let msg = read_usvp(&bad).unwrap_err().to_string();
    assert!(
        msg.contains("PRIM") && msg.contains("primitive 0") && msg.contains("cost multiplier 0"),
        "{msg}"
    );
    let e = read_mprim(&THESIS.replacen(
        "additionalactioncostmult: 1",
        "additionalactioncostmult: 0",
        1,
    ))
    .unwrap_err();
    assert!(e.to_string().contains("additionalactioncostmult"), "{e}");
}

/// The primitives of `tests/data/thesis_heading0_v1.usvp`, as the current importer makes them
/// (see `tests/data/PROVENANCE-formats.md`).
fn heading0_set() -> PrimitiveSet {
    let mut m = read_mprim(THESIS).unwrap();
    m.primitives.retain(|p| p.start_angle == 0);
    for p in &mut m.primitives {
        p.cost_multiplier = 1 + p.id % 3;
    }
    let mut opts = ImportOptions::new(footprint());
    opts.name = "thesis-heading0".into();
    opts.nominal_speed_m_s = 1.5;
    mprim_to_primitive_set(&m, &opts).unwrap()
}

#[test]
fn usvp_v1_files_still_read() {
    let v1: &[u8] = include_bytes!("data/thesis_heading0_v1.usvp");
    let c = read_usvp_contents(v1).unwrap();
    assert_eq!(c.version, 1);
    // The multipliers, which v1 kept only in the cost (multiplier × duration, no knots),
    // are recovered exactly: the same primitives as an import today.
    let expected = heading0_set();
    assert_eq!(
        c.set
            .primitives
            .iter()
            .map(|p| p.cost_multiplier)
            .collect::<Vec<_>>(),
        expected
            .primitives
            .iter()
            .map(|p| p.cost_multiplier)
            .collect::<Vec<_>>()
    );
    assert!((1..=3).all(|m| c.set.primitives.iter().any(|p| p.cost_multiplier == m)));
    assert_eq!(c.set, expected);
    // Written again it is version 2, and reads back as the same set.
    let v2 = usvp_bytes(&c.set);
    assert_eq!(v2[4..6], 2u16.to_le_bytes());
    assert_eq!(v2.len(), v1.len() + 4 * c.set.primitives.len());
    assert_eq!(read_usvp(&v2).unwrap(), c.set);
    // A v1 record whose cost is not an exact integer multiple of its duration, or that has
    // curvature knots (a generated primitive), reads with multiplier 1.
    let of = |m: u32| {
        c.set
            .primitives
            .iter()
            .position(|p| p.cost_multiplier == m)
            .unwrap()
    };
    let (i, j) = (of(2), of(3));
    let mut weighted = c.set.clone();
    weighted.primitives[i].cost = 2.5 * weighted.primitives[i].duration_s;
    weighted.primitives[j].curvature_knots_1_m = vec![0.0; 10];
    let back = read_usvp_contents(&to_v1(&usvp_bytes(&weighted))).unwrap();
    assert_eq!(back.version, 1);
    for k in [i, j] {
        assert_eq!(back.set.primitives[k].cost_multiplier, 1);
        assert_eq!(back.set.primitives[k].cost, weighted.primitives[k].cost);
    }
}

/// A version-2 file re-encoded as version 1 (each record's multiplier dropped), checksums
/// fixed: the v1 writer's bytes for the same set.
fn to_v1(v2: &[u8]) -> Vec<u8> {
    let mut out = v2[..16].to_vec();
    out[4..6].copy_from_slice(&1u16.to_le_bytes());
    let crc = crc32(&out[..12]);
    out[12..16].copy_from_slice(&crc.to_le_bytes());
    for (start, len) in sections(v2) {
        let mut payload = v2[start..start + len].to_vec();
        if &v2[start - 20..start - 16] == b"PRIM" {
            payload = prim_to_v1(&payload);
        }
        out.extend_from_slice(&v2[start - 20..start - 12]);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
    }
    out
}

fn prim_to_v1(p: &[u8]) -> Vec<u8> {
    let u32_at = |i: usize| u32::from_le_bytes(p[i..i + 4].try_into().unwrap()) as usize;
    let mut out = p[..4].to_vec();
    let mut pos = 4;
    for _ in 0..u32_at(0) {
        out.extend_from_slice(&p[pos..pos + 40]);
        pos += 44; // the multiplier is left out
        let knots = u32_at(pos);
        let poses = u32_at(pos + 4 + 8 * knots);
        let runs = u32_at(pos + 8 + 8 * knots + 48 * poses);
        let end = pos + 12 + 8 * knots + 48 * poses + 6 * runs;
        out.extend_from_slice(&p[pos..end]);
        pos = end;
    }
    assert_eq!(pos, p.len());
    out
}

#[test]
fn v1_encoding_of_the_fixture_is_what_the_v1_writer_wrote() {
    // The test's v1 encoder agrees with the real v1 file, so `to_v1` stands for it above.
    let v1: &[u8] = include_bytes!("data/thesis_heading0_v1.usvp");
    assert_eq!(to_v1(&usvp_bytes(&heading0_set())), v1);
}

#[test]
fn shipped_v1_sets_read_and_round_trip_as_v2() {
    // The shipped sets are written by the generator (multiplier 1 throughout); whichever
    // version they are in, reading, writing (the current version) and reading back gives
    // the same set, heuristic table included.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../primitives");
    for name in ["thesis", "gunnerus"] {
        let bytes = std::fs::read(dir.join(format!("{name}.usvp"))).unwrap();
        let c = read_usvp_contents(&bytes).unwrap();
        assert!(c.set.free_space.is_some(), "{name}");
        assert!(
            c.set.primitives.iter().all(|p| p.cost_multiplier == 1),
            "{name}"
        );
        let again = usvp_bytes(&c.set);
        let back = read_usvp_contents(&again).unwrap();
        assert_eq!(back.version, 2);
        assert_eq!(back.set, c.set, "{name}");
        assert_eq!(back.heuristic, c.heuristic, "{name}");
        if c.version == 1 {
            assert_eq!(
                again.len(),
                bytes.len() + 4 * c.set.primitives.len(),
                "{name}"
            );
            assert_eq!(to_v1(&again), bytes, "{name}: v1 → v2 → v1 is the identity");
        }
    }
}

#[test]
fn mprim_sets_with_other_headings() {
    // 16 uniform angles: a straight primitive per heading.
    let mut text =
        String::from("resolution_m: 0.5\nnumberofangles: 16\ntotalnumberofprimitives: 16\n");
    for k in 0..16 {
        let a = TAU * f64::from(k) / 16.0;
        let (dx, dy) = ((2.0 * a.cos()).round(), (2.0 * a.sin()).round());
        text += &format!(
            "primID: 0\nstartangle_c: {k}\nendpose_c: {dx} {dy} {k}\nadditionalactioncostmult: 1\n\
             intermediateposes: 2\n0.0000 0.0000 {a:.4}\n{:.4} {:.4} {a:.4}\n",
            dx * 0.5,
            dy * 0.5
        );
    }
    let m = read_mprim(&text).unwrap();
    let set = mprim_to_primitive_set(&m, &ImportOptions::new(footprint())).unwrap();
    assert_eq!(set.spec.headings, HeadingsSpec::Preset("uniform16".into()));
    let back = primitive_set_to_mprim(&set).unwrap();
    let again = mprim_to_primitive_set(
        &read_mprim(&mprim_to_string(&back)).unwrap(),
        &ImportOptions::new(footprint()),
    )
    .unwrap();
    assert_eq!(set, again);
}

fn expect_line_error(text: &str, line: usize, needle: &str) {
    match read_mprim(text) {
        Err(e @ FormatError::Line { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains(&format!("line {line}")), "{msg}");
            assert!(msg.contains(needle), "{msg}");
        }
        other => panic!("expected a line error ({needle}), got {other:?}"),
    }
}

#[test]
fn mprim_errors_name_line_and_primitive() {
    // Last pose of primID 1 (start angle 0) moved 0.6 cells off its end cell (line 33).
    let bad = THESIS.replacen("5.0000 2.0000 0.7854", "5.0000 2.6000 0.7854", 1);
    expect_line_error(&bad, 33, "primitive 1");
    expect_line_error(&bad, 33, "half a cell");
    // Within half a cell is accepted and snapped.
    let ok = THESIS.replacen("5.0000 2.0000 0.7854", "5.0000 2.4000 0.7854", 1);
    assert_eq!(read_mprim(&ok).unwrap(), read_mprim(THESIS).unwrap());
    expect_line_error(
        &THESIS.replacen("numberofangles: 8", "numberofangles: x", 1),
        2,
        "integer",
    );
    expect_line_error(&THESIS.replacen("primID: 3", "primID 3", 1), 49, "primID");
    expect_line_error(
        &THESIS.replacen("0.6081 0.0371 0.1219", "0.6081 nan 0.1219", 1),
        25,
        "finite",
    );
    expect_line_error(
        &THESIS.replacen("startangle_c: 0", "startangle_c: 9", 1),
        5,
        "startangle_c",
    );
    expect_line_error(
        &THESIS.replacen(
            "totalnumberofprimitives: 72",
            "totalnumberofprimitives: 99999999",
            1,
        ),
        3,
        "exceeds",
    );
    expect_line_error(
        &THESIS.replacen(
            "totalnumberofprimitives: 72",
            "totalnumberofprimitives: 71",
            1,
        ),
        1069,
        "unexpected",
    );
    let truncated = &THESIS[..THESIS.len() / 2];
    assert!(matches!(
        read_mprim(truncated),
        Err(FormatError::Line { .. })
    ));
    assert!(read_mprim("").is_err());
    // Conversion errors name the primitive: a last heading that is not the end angle.
    let wrong = THESIS.replacen("5.0000 2.0000 0.7854", "5.0000 2.0000 1.2000", 1);
    let e = mprim_to_primitive_set(
        &read_mprim(&wrong).unwrap(),
        &ImportOptions::new(footprint()),
    )
    .unwrap_err();
    assert!(e.to_string().contains("primitive 1"), "{e}");
}

#[test]
fn mprim_writer_refuses_several_speeds() {
    let mut set = thesis_set();
    let mut s2 = set.spec.speeds[0].clone();
    s2.speed_m_s = 3.0;
    set.spec.speeds.push(s2);
    assert!(matches!(
        primitive_set_to_mprim(&set),
        Err(FormatError::Unsupported { .. })
    ));
}

// ---------------------------------------------------------------- .usvp

#[test]
fn usvp_round_trips_and_is_deterministic() {
    let set = thesis_set();
    let bytes = usvp_bytes(&set);
    assert_eq!(&bytes[..4], b"USVP");
    assert_eq!(bytes, usvp_bytes(&set.clone()), "same set, same bytes");
    assert_eq!(read_usvp(&bytes).unwrap(), set);
    let c = read_usvp_contents(&bytes).unwrap();
    assert_eq!(c.version, usv_lattice::format::usvp::VERSION);
    assert_eq!(
        u16::from_le_bytes([bytes[4], bytes[5]]),
        2,
        "writes version 2"
    );
    assert!(c.heuristic.is_none());
    assert!(c.footprint_m.len() >= 5);
    // With a heuristic table.
    let mut with = Vec::new();
    write_usvp_with_heuristic(&set, Some(&[1, 2, 3, 4, 5]), &mut with).unwrap();
    let c = read_usvp_contents(&with).unwrap();
    assert_eq!(c.heuristic.as_deref(), Some(&[1u8, 2, 3, 4, 5][..]));
    assert_eq!(c.set, set);
    // Through a file.
    let dir = std::env::temp_dir().join(format!("usvp-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("thesis.usvp");
    write_usvp_file(&set, &path).unwrap();
    assert_eq!(read_usvp_file(&path).unwrap(), set);
    let e = read_usvp_file(&dir.join("missing.usvp")).unwrap_err();
    assert!(e.to_string().contains("missing.usvp"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn usvp_round_trips_swaths_finer_than_the_lattice() {
    let mut set = thesis_set();
    set.spec.swath_resolution_m = Some(0.25);
    set.spec.validate().unwrap();
    usv_lattice::primitive::swath::recompute_swaths(&mut set).unwrap();
    let coarse = thesis_set();
    assert!(set.primitives[5].swath.len() > 4 * coarse.primitives[5].swath.len() / 2);
    assert_eq!(read_usvp(&usvp_bytes(&set)).unwrap(), set);
}

/// Appends a section (tag, flags, payload) to a valid file and fixes the section count and
/// header checksum.
fn with_extra_section(bytes: &[u8], tag: &[u8; 4], flags: u16, payload: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let n = u32::from_le_bytes(out[8..12].try_into().unwrap()) + 1;
    out[8..12].copy_from_slice(&n.to_le_bytes());
    let crc = crc32(&out[..12]);
    out[12..16].copy_from_slice(&crc.to_le_bytes());
    out.extend_from_slice(tag);
    out.extend_from_slice(&flags.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// CRC-32 (IEEE), bitwise: an independent check of the writer's checksums.
fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// (payload start, payload length) of every section.
fn sections(bytes: &[u8]) -> Vec<(usize, usize)> {
    let n = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    let mut pos = 16;
    let mut out = Vec::new();
    for _ in 0..n {
        let len = u64::from_le_bytes(bytes[pos + 8..pos + 16].try_into().unwrap()) as usize;
        out.push((pos + 20, len));
        pos += 20 + len;
    }
    out
}

#[test]
fn usvp_sections_checksums_and_versions() {
    let set = thesis_set();
    let bytes = usvp_bytes(&set);
    // Checksums agree with an independent CRC-32.
    for (start, len) in sections(&bytes) {
        let stored = u32::from_le_bytes(bytes[start - 4..start].try_into().unwrap());
        assert_eq!(stored, crc32(&bytes[start..start + len]));
    }
    // Unknown optional sections are skipped, unknown required ones rejected.
    let opt = with_extra_section(&bytes, b"XTRA", 0, b"future stuff");
    assert_eq!(read_usvp(&opt).unwrap(), set);
    let req = with_extra_section(&bytes, b"XTRA", 1, b"future stuff");
    let e = read_usvp(&req).unwrap_err();
    assert!(e.to_string().contains("unknown required section"), "{e}");
    // A flipped payload byte fails the section checksum.
    let (start, _) = sections(&bytes)[2];
    let mut bad = bytes.clone();
    bad[start + 10] ^= 0x40;
    let e = read_usvp(&bad).unwrap_err();
    assert!(
        e.to_string().contains("PRIM") && e.to_string().contains("checksum"),
        "{e}"
    );
    // Magic, version.
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert!(read_usvp(&bad).unwrap_err().to_string().contains("magic"));
    for version in [0u8, 3] {
        let mut bad = bytes.clone();
        bad[4] = version;
        let crc = crc32(&bad[..12]);
        bad[12..16].copy_from_slice(&crc.to_le_bytes());
        let msg = read_usvp(&bad).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("version {version}")) && msg.contains("versions 1 to 2"),
            "{msg}"
        );
    }
    // Trailing bytes and truncation.
    let mut bad = bytes.clone();
    bad.push(0);
    assert!(read_usvp(&bad).is_err());
    assert!(read_usvp(&bytes[..bytes.len() - 1]).is_err());
    assert!(read_usvp(&[]).is_err());
}

#[test]
fn usvp_reader_checks_indices_behind_valid_checksums() {
    let set = thesis_set();
    // A heading index out of range, written by hand (the writer refuses it).
    let mut broken = set.clone();
    broken.primitives[3].end.heading = 8;
    assert!(matches!(
        write_usvp(&broken, &mut Vec::new()),
        Err(FormatError::Invalid {
            primitive: Some(3),
            ..
        })
    ));
    let bytes = usvp_bytes(&set);
    let (start, len) = sections(&bytes)[2];
    // The first primitive's start heading (offset 4 in PRIM) := 9, checksum fixed up.
    let mut bad = bytes.clone();
    bad[start + 4] = 9;
    let crc = crc32(&bad[start..start + len]);
    bad[start - 4..start].copy_from_slice(&crc.to_le_bytes());
    let e = read_usvp(&bad).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("primitive 0") && msg.contains("heading index 9"),
        "{msg}"
    );
    // A huge pose count is caught before allocating.
    let mut bad = bytes.clone();
    let knots_at = start + 4 + 44; // states, length, duration, cost, multiplier
    let poses_at = knots_at + 4; // no knots in an SBPL import
    bad[poses_at..poses_at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    let crc = crc32(&bad[start..start + len]);
    bad[start - 4..start].copy_from_slice(&crc.to_le_bytes());
    let msg = read_usvp(&bad).unwrap_err().to_string();
    assert!(msg.contains("pose count"), "{msg}");
}

/// The file with its `SPEC` section's payload replaced (checksums and lengths fixed up).
fn with_spec(bytes: &[u8], spec: &str) -> Vec<u8> {
    let (start, len) = sections(bytes)[0];
    let mut out = bytes[..start - 20].to_vec();
    out.extend_from_slice(b"SPEC");
    out.extend_from_slice(&1u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(spec.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32(spec.as_bytes()).to_le_bytes());
    out.extend_from_slice(spec.as_bytes());
    out.extend_from_slice(&bytes[start + len..]);
    out
}

/// Regression (found building the `.usvp` fuzz targets; the input is
/// `fuzz/regressions/usvp/unresolved-limits-dev-zero.usvp`): a stored spec whose `[limits]`
/// leaves a limit out made the reader load the vessel it names — any file, relative to the
/// working directory — and run the model analysis (0.2 s a load): `/dev/zero` grew the
/// process until it was killed. A stored spec is resolved; one that is not is a
/// typed error naming `limits`, and no file is opened.
#[test]
fn usvp_spec_with_unresolved_limits_is_refused_without_loading_a_vessel() {
    let set = thesis_set();
    let bytes = usvp_bytes(&set);
    let spec = set.spec.to_toml_string();
    assert!(!spec.contains("[limits]"));
    // The import states no acceleration or curvature rate: with `[limits]` naming a vessel
    // "file" that never ends, they are left out.
    let limits = "\n[limits]\nvessel = \"/dev/zero\"\nfraction = 0.5\n";
    let unresolved = format!("{spec}{limits}");
    let bad = with_spec(&bytes, &unresolved);
    match read_usvp(&bad) {
        Err(FormatError::Spec { source, .. }) => {
            let msg = source.to_string();
            assert!(
                msg.contains("`limits`") && msg.contains("not resolved"),
                "{msg}"
            );
        }
        other => panic!("expected a spec error, got {other:?}"),
    }
    // The same spec, resolved (every limit stated), still reads.
    let resolved = format!("{spec}{limits}").replace(
        "[[speeds]]\n",
        "[[speeds]]\nmax_curvature_rate_1_m2 = 1.0\nmax_accel_m_s2 = 0.2\n",
    );
    let ok = read_usvp(&with_spec(&bytes, &resolved)).unwrap();
    assert_eq!(ok.primitives, set.primitives);
    assert_eq!(ok.spec.limits.as_ref().unwrap().vessel, "/dev/zero");
}

/// One SBPL primitive (heading 0 to 1, end cell (5, 2)) of the thesis file; `spike` moves
/// its fifth pose 60 m to the side.
fn spiked_mprim(spike: bool) -> String {
    let fifth = if spike {
        "2.3610 60.5393 0.3558"
    } else {
        "2.3610 0.5393 0.3558"
    };
    format!(
        "resolution_m: 1.000000\nnumberofangles: 8\ntotalnumberofprimitives: 1\nprimID: 0\n\
         startangle_c: 0\nendpose_c: 5 2 1\nadditionalactioncostmult: 1\nintermediateposes: 10\n\
         0.0000 0.0000 0.0000\n0.6081 0.0371 0.1219\n1.2072 0.1479 0.2438\n\
         1.7900 0.3259 0.3406\n{fifth}\n2.9345 0.7461 0.3470\n3.5016 0.9694 0.4196\n\
         4.0418 1.2510 0.5416\n4.5438 1.5963 0.6635\n5.0000 2.0000 0.7854\n"
    )
}

/// Regression (fuzz target `mprim`, `fuzz/regressions/mprim/`; `nav2` found the same): a
/// pose far from its neighbours while the heading turns gave a conservative swath reaching
/// 30 m from the poses, which the import accepted and the `.usvp` writer then refused ("swath
/// cell … farther than the footprint reach"): `usv primitives convert` failed on a set it
/// had read. The import now refuses it, naming the primitive; the same primitive without
/// the spike imports and writes.
#[test]
fn an_imported_primitive_the_usvp_writer_would_refuse_is_refused_at_import() {
    let opts = ImportOptions::new(footprint());
    let m = read_mprim(&spiked_mprim(true)).unwrap();
    match mprim_to_primitive_set(&m, &opts) {
        Err(FormatError::Invalid {
            format: ".mprim",
            primitive: Some(0),
            message,
        }) => assert!(message.contains("swath cell"), "{message}"),
        other => panic!("expected the import to refuse primitive 0, got {other:?}"),
    }
    let m = read_mprim(&spiked_mprim(false)).unwrap();
    let set = mprim_to_primitive_set(&m, &opts).unwrap();
    assert_eq!(read_usvp(&usvp_bytes(&set)).unwrap(), set);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random byte edits, truncations and insertions — with or without fixed-up checksums —
    /// give Ok or a typed error, never a panic.
    #[test]
    fn usvp_mutations_never_panic(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        mode in 0..4u8,
    ) {
        static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
        let bytes = BYTES.get_or_init(|| usvp_bytes(&thesis_set()));
        let mut b = bytes.clone();
        match mode {
            0 => b.truncate(cut.index(b.len())),
            1 => for (i, v) in &edits { let k = i.index(b.len()); b[k] = *v; },
            2 => for (i, v) in &edits { let k = i.index(b.len()); b.insert(k, *v); },
            _ => {
                // Edit inside sections and fix every checksum, so the section parsers see it.
                for (i, v) in &edits { let k = 16 + i.index(b.len() - 16); b[k] = *v; }
                let crc = crc32(&b[..12]);
                b[12..16].copy_from_slice(&crc.to_le_bytes());
                let n = (u32::from_le_bytes(b[8..12].try_into().unwrap()) as usize).min(8);
                let mut pos = 16;
                for _ in 0..n {
                    if pos + 20 > b.len() { break; }
                    let len = u64::from_le_bytes(b[pos + 8..pos + 16].try_into().unwrap());
                    let Ok(len) = usize::try_from(len) else { break };
                    let Some(end) = (pos + 20).checked_add(len) else { break };
                    if end > b.len() { break; }
                    let crc = crc32(&b[pos + 20..end]);
                    b[pos + 16..pos + 20].copy_from_slice(&crc.to_le_bytes());
                    pos = end;
                }
            }
        }
        match read_usvp(&b) {
            Ok(set) => prop_assert_eq!(set.primitives.len() <= 72 * 2, true),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Arbitrary field values (any finite bit pattern, −0.0, subnormals) round-trip exactly.
    #[test]
    fn usvp_round_trips_random_values(
        k in 0..72usize,
        vals in prop::collection::vec(prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO, 8),
        knots in prop::collection::vec(-1.0..1.0f64, 0..12),
        heuristic in prop::option::of(prop::collection::vec(any::<u8>(), 0..64)),
    ) {
        let mut set = thesis_set();
        let p = &mut set.primitives[k];
        p.length_m = vals[0].abs();
        p.duration_s = vals[1].abs();
        p.cost = vals[2].abs();
        p.curvature_knots_1_m = knots;
        let q = &mut p.poses[3];
        q.heading_rad = vals[3];
        q.curvature_1_m = vals[4];
        q.speed_m_s = vals[5];
        q.t_s = vals[6];
        q.x_m = (vals[7] % 50.0).abs();
        let mut bytes = Vec::new();
        write_usvp_with_heuristic(&set, heuristic.as_deref(), &mut bytes).unwrap();
        let c = read_usvp_contents(&bytes).unwrap();
        prop_assert_eq!(&c.set, &set);
        prop_assert_eq!(c.heuristic, heuristic);
        for (a, b) in c.set.primitives.iter().zip(&set.primitives) {
            for (x, y) in a.poses.iter().zip(&b.poses) {
                prop_assert_eq!(x.heading_rad.to_bits(), y.heading_rad.to_bits());
            }
        }
    }

    /// Random edits of the .mprim text never panic either.
    #[test]
    fn mprim_mutations_never_panic(
        edits in prop::collection::vec((any::<prop::sample::Index>(), prop::sample::select(vec!["", "-", "9", "8", " ", "\n", "1e308", "x", ".", "99999999999"])), 1..6),
    ) {
        let mut t = THESIS.to_string();
        for (i, s) in &edits {
            let mut k = i.index(t.len());
            while !t.is_char_boundary(k) { k -= 1; }
            t.replace_range(k..(k + 1).min(t.len()), s);
        }
        if let Ok(m) = read_mprim(&t) {
            let _ = mprim_to_primitive_set(&m, &ImportOptions::new(footprint()));
        }
    }
}

// ---------------------------------------------------------------- Nav2 JSON

#[test]
fn nav2_fixture_reads_and_converts() {
    let lattice = read_nav2_json(NAV2).unwrap();
    assert_eq!(lattice.lattice_metadata.num_of_headings, 16);
    assert_eq!(lattice.primitives.len(), 6);
    let set = nav2_to_primitive_set(&lattice, &ImportOptions::new(footprint())).unwrap();
    assert_eq!(
        set.spec.headings,
        HeadingsSpec::Preset("nonuniform16".into())
    );
    assert_eq!(set.spec.resolution_m, 0.05);
    assert_eq!(set.primitives.len(), 6);
    let h = HeadingSet::nonuniform16();
    for p in &set.primitives {
        assert_eq!(p.poses[0].x_m, 0.0);
        assert_eq!(
            p.poses[0].heading_rad,
            h.angle_rad(usize::from(p.start.heading))
        );
        assert!(p.swath.contains(&[p.end.dx_cells, p.end.dy_cells]));
    }
    let arc = set
        .primitives
        .iter()
        .find(|p| p.start.heading == 0 && p.end.heading == 4)
        .unwrap();
    assert_eq!((arc.end.dx_cells, arc.end.dy_cells), (10, 10));
    assert!((arc.length_m - 0.25 * PI).abs() < 1e-4);
    // Turn on the spot 0 → 15 goes clockwise through 0, at π/4 rad/s.
    let spin = set
        .primitives
        .iter()
        .find(|p| p.start.heading == 0 && p.end.heading == 15)
        .unwrap();
    assert_eq!(spin.length_m, 0.0);
    let turn = spin.poses.last().unwrap().heading_rad;
    assert!((turn + 0.5f64.atan()).abs() < 1e-12, "{turn}");
    assert!((spin.duration_s - 0.5f64.atan() / (PI / 4.0)).abs() < 1e-12);
    assert!(spin.poses.iter().all(|q| q.speed_m_s == 0.0));
    assert_eq!(set.spec.speeds[0].turn_rate_rad_s, Some(PI / 4.0));
    // And it survives .usvp.
    assert_eq!(read_usvp(&usvp_bytes(&set)).unwrap(), set);
}

#[test]
fn nav2_errors_are_typed() {
    match read_nav2_json("{ \"lattice_metadata\": { \"grid_resolution\": 0.05,\n  oops } }") {
        Err(FormatError::Json { line: 2, .. }) => {}
        other => panic!("expected a JSON error on line 2, got {other:?}"),
    }
    assert!(matches!(
        read_nav2_json("[]"),
        Err(FormatError::Json { .. })
    ));
    assert!(matches!(
        read_nav2_json(&NAV2.replace("\"num_of_headings\": 16", "\"num_of_headings\": 15")),
        Err(FormatError::Invalid { .. })
    ));
    let e = read_nav2_json(&NAV2.replacen("\"end_angle_index\": 0", "\"end_angle_index\": 16", 1))
        .unwrap_err();
    assert!(
        e.to_string().contains("primitive 0") && e.to_string().contains("end_angle_index 16"),
        "{e}"
    );
    // Renamed key is accepted.
    let renamed = NAV2.replace("num_of_headings", "number_of_headings");
    assert_eq!(
        read_nav2_json(&renamed).unwrap(),
        read_nav2_json(NAV2).unwrap()
    );
    // A last pose between cells.
    let e = read_nav2_json(&NAV2.replacen("0.15,\n          0.0,", "0.175,\n          0.0,", 1));
    assert!(e.is_err(), "{e:?}");
}

#[test]
fn mprim_set_type_is_plain_data() {
    // MprimSet is comparable and clonable (round-trip tests rely on it).
    let m: MprimSet = read_mprim(THESIS).unwrap();
    assert_eq!(m.clone(), m);
}

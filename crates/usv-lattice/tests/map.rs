//! Occupancy maps: ROS map_server semantics, frames, distance field, inflation, bad input,
//! and the bundled maps of `maps/`.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use usv_lattice::map::{
    Interpretation, LoadOptions, MapError, MapMode, Occupancy, OccupancyMap, Origin, Outside,
    RosMapYaml, scenes,
};

use Occupancy::{Free, Occupied, Unknown};

/// A fresh folder under the system temp dir for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("usv_map_test_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn pgm_p5(w: usize, h: usize, maxval: u32, rows_top_first: &[u8]) -> Vec<u8> {
    let mut v = format!("P5\n# test\n{w} {h}\n{maxval}\n").into_bytes();
    v.extend_from_slice(rows_top_first);
    v
}

fn png_bytes(w: u32, h: u32, color: png::ColorType, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, w, h);
        e.set_color(color);
        e.set_depth(png::BitDepth::Eight);
        let mut wr = e.write_header().unwrap();
        wr.write_image_data(data).unwrap();
        wr.finish().unwrap();
    }
    out
}

fn yaml(image: &str, extra: &str) -> String {
    format!(
        "image: {image}\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
    )
}

/// Writes `image` and a YAML beside it, loads the map.
fn load_with(
    dir: &Path,
    image_name: &str,
    image: &[u8],
    yaml_text: &str,
) -> Result<OccupancyMap, MapError> {
    std::fs::write(dir.join(image_name), image).unwrap();
    let y = dir.join("map.yaml");
    std::fs::write(&y, yaml_text).unwrap();
    OccupancyMap::load_ros_yaml(&y)
}

/// Cells of a map in image order (north row first), for readable expectations.
fn cost_image_order(m: &OccupancyMap) -> Vec<u8> {
    let (w, h) = (m.width() as i32, m.height() as i32);
    let mut v = Vec::new();
    for row in (0..h).rev() {
        for col in 0..w {
            v.push(m.cost(col, row).unwrap());
        }
    }
    v
}

fn image_order(m: &OccupancyMap) -> Vec<Occupancy> {
    let (w, h) = (m.width() as i32, m.height() as i32);
    let mut v = Vec::new();
    for row in (0..h).rev() {
        for col in 0..w {
            v.push(m.occupancy(col, row).unwrap());
        }
    }
    v
}

fn ros_image_order(m: &OccupancyMap) -> Vec<i8> {
    let (w, h) = (m.width() as i32, m.height() as i32);
    let mut v = Vec::new();
    for row in (0..h).rev() {
        for col in 0..w {
            v.push(m.ros_value(col, row).unwrap());
        }
    }
    v
}

// Grey levels and their map_server class with the default thresholds (0.65 / 0.196):
// p = (255 − v) / 255. 0 → 1.0 occ; 89 → 0.651 occ; 90 → 0.647 unknown; 205 → 0.196078
// unknown; 206 → 0.192 free; 254 free; 255 free.
const GREYS: [u8; 8] = [0, 89, 90, 128, 205, 206, 254, 255];

#[test]
fn trinary_thresholds_negate_and_row_flip() {
    let dir = temp_dir("trinary");
    let img = pgm_p5(4, 2, 255, &GREYS);
    let m = load_with(&dir, "m.pgm", &img, &yaml("m.pgm", "")).unwrap();
    assert_eq!((m.width(), m.height()), (4, 2));
    assert_eq!(
        image_order(&m),
        vec![
            Occupied, Occupied, Unknown, Unknown, Unknown, Free, Free, Free
        ]
    );
    // Image row 0 is the north row: pixel (0, 0) black is cell (0, height − 1).
    assert_eq!(m.occupancy(0, 1), Some(Occupied));
    assert_eq!(m.occupancy(3, 0), Some(Free));
    // negate: p = v / 255.  0 → free, 255 → occupied; 89 → 0.349 unknown; 205 → 0.804 occ.
    let n = load_with(
        &dir,
        "m.pgm",
        &img,
        &yaml("m.pgm", "").replace("negate: 0", "negate: 1"),
    )
    .unwrap();
    assert_eq!(
        image_order(&n),
        vec![
            Free, Unknown, Unknown, Unknown, Occupied, Occupied, Occupied, Occupied
        ]
    );
    // Thresholds move the boundaries.
    let t = yaml("m.pgm", "")
        .replace("occupied_thresh: 0.65", "occupied_thresh: 0.9")
        .replace("free_thresh: 0.196", "free_thresh: 0.5");
    let t = load_with(&dir, "m.pgm", &img, &t).unwrap();
    assert_eq!(
        image_order(&t),
        vec![Occupied, Unknown, Unknown, Free, Free, Free, Free, Free]
    );
    // Unknown counts as an obstacle by default, not when told otherwise.
    let mut m = m;
    assert!(m.occupied(2, 1));
    m.set_unknown_is_occupied(false);
    assert!(!m.occupied(2, 1));
    assert!(m.occupied(0, 1));
}

#[test]
fn scale_and_raw_modes_keep_values() {
    let dir = temp_dir("modes");
    let img = pgm_p5(4, 2, 255, &GREYS);
    let s = load_with(&dir, "m.pgm", &img, &yaml("m.pgm", "mode: scale\n")).unwrap();
    // Scale maps are graded: the in-between values are traversable at Nav2's static-layer
    // cost (v/100·254, truncated), so the classes follow the costs.
    assert_eq!(
        image_order(&s),
        vec![Occupied, Occupied, Free, Free, Free, Free, Free, Free]
    );
    assert!(s.is_graded());
    // map_server: value = 1 + 98·(p − free)/(occ − free), truncated.
    let val = |v: u8| {
        let p = (255.0 - v as f64) / 255.0;
        (1.0 + 98.0 * (p - 0.196) / (0.65 - 0.196)) as u8 as i8
    };
    assert_eq!(
        ros_image_order(&s),
        vec![100, 100, val(90), val(128), val(205), 0, 0, 0]
    );
    let cost = |v: i8| (f64::from(v) / 100.0 * 254.0) as u8;
    assert_eq!(
        cost_image_order(&s),
        vec![
            254,
            254,
            cost(val(90)),
            cost(val(128)),
            cost(val(205)),
            0,
            0,
            0
        ]
    );
    // raw: the grey level itself (255 reads as −1 in the int8 grid).
    let raw_img = pgm_p5(4, 2, 255, &[0, 19, 50, 65, 66, 100, 101, 255]);
    let r = load_with(&dir, "m.pgm", &raw_img, &yaml("m.pgm", "mode: raw\n")).unwrap();
    assert_eq!(ros_image_order(&r), vec![0, 19, 50, 65, 66, 100, 101, -1]);
    // Raw values are costs as Nav2's static layer reads them: ≥ 100 lethal, 255 unknown.
    assert_eq!(
        cost_image_order(&r),
        vec![0, 48, 127, 165, 167, 254, 254, 255]
    );
    assert_eq!(
        image_order(&r),
        vec![Free, Free, Free, Free, Free, Occupied, Occupied, Unknown]
    );
    // Trinary maps report the class values.
    let t = load_with(&dir, "m.pgm", &img, &yaml("m.pgm", "mode: trinary\n")).unwrap();
    assert_eq!(ros_image_order(&t), vec![100, 100, -1, -1, -1, 0, 0, 0]);
}

#[test]
fn png_channels_average_as_map_server() {
    let dir = temp_dir("png");
    // Grey PNG equals the PGM.
    let g = png_bytes(4, 2, png::ColorType::Grayscale, &GREYS);
    let m = load_with(&dir, "m.png", &g, &yaml("m.png", "")).unwrap();
    assert_eq!(
        image_order(&m),
        vec![
            Occupied, Occupied, Unknown, Unknown, Unknown, Free, Free, Free
        ]
    );
    // RGB: mean of the channels. (0, 255, 255) → 170 → p 0.333 unknown; (255,255,0) same;
    // (0, 0, 255) → 85 → 0.667 occupied; (254, 254, 254) free.
    let rgb = [0, 255, 255, 255, 255, 0, 0, 0, 255, 254, 254, 254];
    let m = load_with(
        &dir,
        "c.png",
        &png_bytes(4, 1, png::ColorType::Rgb, &rgb),
        &yaml("c.png", ""),
    )
    .unwrap();
    assert_eq!(image_order(&m), vec![Unknown, Unknown, Occupied, Free]);
    // Grey + alpha, trinary: alpha averaged in as (3·g + a) / 4.
    // (0, 255) → 63.75 → p 0.75 occupied; (255, 0) → 191.25 → 0.25 unknown;
    // (254, 255) → 254.25 free; (0, 0) → 0 occupied.
    let ga = [0, 255, 255, 0, 254, 255, 0, 0];
    let ga_png = png_bytes(4, 1, png::ColorType::GrayscaleAlpha, &ga);
    let m = load_with(&dir, "a.png", &ga_png, &yaml("a.png", "")).unwrap();
    assert_eq!(image_order(&m), vec![Occupied, Unknown, Free, Occupied]);
    // Scale: alpha not averaged; a transparent in-between pixel is −1, an opaque one keeps
    // its value. (128, 0) → unknown −1; (128, 255) → value; (255, 0) → free (decided first).
    let ga = [128, 0, 128, 255, 255, 0, 0, 0];
    let ga_png = png_bytes(4, 1, png::ColorType::GrayscaleAlpha, &ga);
    let m = load_with(&dir, "a.png", &ga_png, &yaml("a.png", "mode: scale\n")).unwrap();
    assert_eq!(image_order(&m), vec![Unknown, Free, Free, Occupied]);
    let v = ros_image_order(&m);
    assert_eq!(v[0], -1);
    assert!(v[1] > 0 && v[1] < 100, "{}", v[1]);
    assert_eq!(&v[2..], &[0, 100]);
    // RGBA, trinary: four channels averaged.
    let rgba = [0, 0, 0, 255, 255, 255, 255, 255];
    let m = load_with(
        &dir,
        "r.png",
        &png_bytes(2, 1, png::ColorType::Rgba, &rgba),
        &yaml("r.png", ""),
    )
    .unwrap();
    // (0,0,0,255) → 63.75 → occupied; white opaque → free.
    assert_eq!(image_order(&m), vec![Occupied, Free]);
}

#[test]
fn pgm_variants() {
    let dir = temp_dir("pgm");
    // Plain P2 with comments, same pixels as the binary one.
    let p2 = "P2\n# plain\n4 2\n255\n0 89 90 128\n205 206 # c\n254 255\n";
    let m = load_with(&dir, "p.pgm", p2.as_bytes(), &yaml("p.pgm", "")).unwrap();
    assert_eq!(
        image_order(&m),
        vec![
            Occupied, Occupied, Unknown, Unknown, Unknown, Free, Free, Free
        ]
    );
    // 16-bit samples, big-endian, rescaled to 8 bits: 0 → 0, 65535 → 255, 52685 → 205.
    let mut raster = Vec::new();
    for v in [0u16, 65535, 52685] {
        raster.extend_from_slice(&v.to_be_bytes());
    }
    let m = load_with(
        &dir,
        "w.pgm",
        &pgm_p5(3, 1, 65535, &raster),
        &yaml("w.pgm", ""),
    )
    .unwrap();
    assert_eq!(image_order(&m), vec![Occupied, Free, Unknown]);
    // maxval 1 (bilevel): 0 black, 1 white.
    let m = load_with(&dir, "b.pgm", &pgm_p5(2, 1, 1, &[0, 1]), &yaml("b.pgm", "")).unwrap();
    assert_eq!(image_order(&m), vec![Occupied, Free]);
}

#[test]
fn origin_yaw_and_plain_image() {
    let dir = temp_dir("origin");
    let img = pgm_p5(4, 2, 255, &GREYS);
    let y = yaml("m.pgm", "").replace("[1.0, 2.0, 0.0]", "[10.0, 20.0, 1.5707963267948966]");
    let m = load_with(&dir, "m.pgm", &img, &y).unwrap();
    assert_eq!(m.origin().yaw_rad, std::f64::consts::FRAC_PI_2);
    // Rotated a quarter turn: grid u (columns) points north, v (rows) west.
    let (x, y) = m.cell_center(0, 0);
    assert!(
        (x - 9.75).abs() < 1e-12 && (y - 20.25).abs() < 1e-12,
        "{x} {y}"
    );
    let (x, y) = m.cell_center(3, 1);
    assert!(
        (x - 9.25).abs() < 1e-12 && (y - 21.75).abs() < 1e-12,
        "{x} {y}"
    );
    assert_eq!(m.cell_of_point(9.3, 21.7), Some((3, 1)));
    assert_eq!(m.cell_of_point(10.1, 20.1), None); // east of the rotated grid
    let b = m.bounds();
    assert!((b.min_x_m - 9.0).abs() < 1e-12 && (b.max_x_m - 10.0).abs() < 1e-12);
    assert!((b.min_y_m - 20.0).abs() < 1e-12 && (b.max_y_m - 22.0).abs() < 1e-12);
    // A plain image with resolution and origin: same cells as through the YAML.
    let p = OccupancyMap::from_image(dir.join("m.pgm"), 0.5, Origin::new(1.0, 2.0)).unwrap();
    let q = load_with(&dir, "m.pgm", &img, &yaml("m.pgm", "")).unwrap();
    assert_eq!(p, q);
    assert_eq!(p.cell_of_point(1.0, 2.0), Some((0, 0)));
    assert_eq!(p.cell_of_point(2.99, 2.99), Some((3, 1)));
    assert_eq!(p.cell_of_point(3.0, 2.5), None);
    assert_eq!(p.cell_of_point(0.99, 2.5), None);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cell_of_point_round_trips(
        w in 1u32..40, h in 1u32..40, res in 0.05f64..5.0,
        ox in -1e4f64..1e4, oy in -1e4f64..1e4, yaw in -7.0f64..7.0,
        fc in 0.0f64..1.0, fr in 0.0f64..1.0, jx in -0.49f64..0.49, jy in -0.49f64..0.49,
    ) {
        let m = OccupancyMap::filled(w, h, res, Origin { x_m: ox, y_m: oy, yaw_rad: yaw }, Free).unwrap();
        let col = ((fc * w as f64) as i32).min(w as i32 - 1);
        let row = ((fr * h as f64) as i32).min(h as i32 - 1);
        let (x, y) = m.cell_center(col, row);
        prop_assert_eq!(m.cell_of_point(x, y), Some((col, row)));
        // Any point inside the cell (not on its border) maps back to it.
        let (px, py) = m.grid_to_point(col as f64 + 0.5 + jx, row as f64 + 0.5 + jy);
        prop_assert_eq!(m.cell_of_point(px, py), Some((col, row)));
        let (gx, gy) = m.point_to_grid(px, py);
        prop_assert!((gx - (col as f64 + 0.5 + jx)).abs() < 1e-6);
        prop_assert!((gy - (row as f64 + 0.5 + jy)).abs() < 1e-6);
    }

    #[test]
    fn distance_field_equals_brute_force(
        w in 1u32..24, h in 1u32..24, res in prop::sample::select(vec![0.5f64, 1.0, 2.0, 0.3]),
        seed in any::<u64>(), density in 0u64..6, outside_occ in any::<bool>(),
    ) {
        let mut s = seed;
        let cells: Vec<Occupancy> = (0..w * h).map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = (s >> 33) % 16;
            if density > 0 && r < density { Occupied } else if r == 15 { Unknown } else { Free }
        }).collect();
        let m = OccupancyMap::from_cells(w, h, res, Origin::default(), cells).unwrap();
        let outside = if outside_occ { Outside::Occupied } else { Outside::Free };
        let df = m.distance_field(outside);
        let (wi, hi) = (w as i64, h as i64);
        for r in 0..hi {
            for c in 0..wi {
                let mut best = u64::MAX;
                for rr in 0..hi {
                    for cc in 0..wi {
                        if m.occupied(cc as i32, rr as i32) {
                            best = best.min(((r - rr).pow(2) + (c - cc).pow(2)) as u64);
                        }
                    }
                }
                if outside_occ {
                    let ring = (c + 1).min(wi - c).min(r + 1).min(hi - r) as u64;
                    best = best.min(ring * ring);
                }
                let expect = if best == u64::MAX { f32::INFINITY } else { ((best as f64).sqrt() * res) as f32 };
                prop_assert_eq!(df.distance(c as i32, r as i32), expect, "cell {} {}", c, r);
            }
        }
    }

    #[test]
    fn inflation_equals_brute_force(
        w in 1u32..20, h in 1u32..20, seed in any::<u64>(), margin in 0.0f64..6.0,
    ) {
        let mut s = seed;
        let cells: Vec<Occupancy> = (0..w * h).map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            if (s >> 33) % 23 == 0 { Occupied } else { Free }
        }).collect();
        let res = 0.5;
        let m = OccupancyMap::from_cells(w, h, res, Origin::new(3.0, -2.0), cells).unwrap();
        let inf = m.inflate(margin);
        for r in 0..h as i32 {
            for c in 0..w as i32 {
                let mut near = false;
                for rr in 0..h as i32 {
                    for cc in 0..w as i32 {
                        if m.occupied(cc, rr) {
                            // Compare in cell units squared (exact integers).
                            let d2 = ((c - cc).pow(2) + (r - rr).pow(2)) as f64;
                            let lim = margin / res;
                            near |= d2 <= lim * lim;
                        }
                    }
                }
                prop_assert_eq!(inf.occupied(c, r), near, "cell {} {}", c, r);
                if near && !m.occupied(c, r) {
                    prop_assert_eq!(inf.occupancy(c, r), Some(Occupied));
                }
            }
        }
    }
}

#[test]
fn inflation_of_a_single_obstacle() {
    let mut cells = vec![Free; 21 * 21];
    cells[10 * 21 + 10] = Occupied;
    let m = OccupancyMap::from_cells(21, 21, 1.0, Origin::default(), cells).unwrap();
    let inf = m.inflate(3.0);
    let n = inf.cells().iter().filter(|&&c| c == Occupied).count();
    // Lattice points within radius 3 of the origin: 29.
    assert_eq!(n, 29);
    assert!(inf.occupied(13, 10) && !inf.occupied(13, 11) && inf.occupied(12, 12));
    assert_eq!(m.inflate(0.0), m);
    assert_eq!(m.inflate(f64::NAN), m);
    let df = m.distance_field(Outside::Free);
    assert_eq!(df.distance(13, 14), 5.0);
    assert_eq!(df.distance(10, 10), 0.0);
    assert_eq!(df.distance(-1, 0), 0.0);
    assert_eq!(df.distance_at_point(13.5, 14.5), 5.0);
    let empty = OccupancyMap::filled(3, 3, 1.0, Origin::default(), Free).unwrap();
    assert_eq!(
        empty.distance_field(Outside::Free).distance(1, 1),
        f32::INFINITY
    );
    assert_eq!(empty.distance_field(Outside::Occupied).distance(1, 1), 2.0);
}

#[test]
fn bad_files_give_named_errors() {
    let dir = temp_dir("bad");
    let good = pgm_p5(4, 2, 255, &GREYS);
    // Missing image file.
    let e = load_with(&dir, "m.pgm", &good, &yaml("nothere.pgm", "")).unwrap_err();
    assert!(matches!(e, MapError::MissingImage { .. }), "{e}");
    assert!(e.to_string().contains("nothere.pgm"));
    // Unreadable YAML (no such file).
    let e = OccupancyMap::load_ros_yaml(dir.join("absent.yaml")).unwrap_err();
    assert!(matches!(e, MapError::Io { .. }), "{e}");
    assert!(e.path().unwrap().ends_with("absent.yaml"));
    // Truncated PGM data.
    let mut short = good.clone();
    short.truncate(short.len() - 3);
    let e = load_with(&dir, "m.pgm", &short, &yaml("m.pgm", "")).unwrap_err();
    assert!(
        matches!(
            e,
            MapError::Truncated {
                expected: 8,
                actual: 5,
                ..
            }
        ),
        "{e}"
    );
    // Bad header fields.
    for (text, field) in [
        ("P5\n4\n", "height"),
        ("P5\nx 2\n255\n", "width"),
        ("P5\n4 2\n0\n", "maxval"),
        ("P5\n4 2\n70000\n", "maxval"),
        ("P54 2 255\n", "magic"),
        ("P5\n4 2\n255#c\n", "maxval"),
    ] {
        let e = load_with(&dir, "m.pgm", text.as_bytes(), &yaml("m.pgm", "")).unwrap_err();
        assert!(
            matches!(e, MapError::BadHeader { field: f, .. } if f == field),
            "{text:?}: {e}"
        );
    }
    // Sample above maxval.
    let e = load_with(
        &dir,
        "m.pgm",
        &pgm_p5(2, 1, 100, &[5, 101]),
        &yaml("m.pgm", ""),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            MapError::BadSample {
                index: 1,
                value: 101,
                ..
            }
        ),
        "{e}"
    );
    // A huge size in a tiny file: refused before allocating.
    let e = load_with(&dir, "m.pgm", b"P5 100000 100000 255\n", &yaml("m.pgm", "")).unwrap_err();
    assert!(matches!(e, MapError::BadImageSize { .. }), "{e}");
    let e = load_with(&dir, "m.pgm", b"P5 15000 15000 255\n", &yaml("m.pgm", "")).unwrap_err();
    assert!(matches!(e, MapError::BadImageSize { .. }), "{e}");
    let e = load_with(&dir, "m.pgm", b"P5 0 5 255\n", &yaml("m.pgm", "")).unwrap_err();
    assert!(matches!(e, MapError::BadImageSize { .. }), "{e}");
    // Not an image.
    let e = load_with(&dir, "m.pgm", b"GIF89a", &yaml("m.pgm", "")).unwrap_err();
    assert!(matches!(e, MapError::UnsupportedImage { .. }), "{e}");
    // Truncated PNG.
    let png = png_bytes(4, 2, png::ColorType::Grayscale, &GREYS);
    let e = load_with(&dir, "m.png", &png[..40], &yaml("m.png", "")).unwrap_err();
    assert!(
        matches!(e, MapError::Png { .. } | MapError::Truncated { .. }),
        "{e}"
    );
    // A PNG claiming 30000 × 1 is refused by size.
    let wide = png_bytes(30000, 1, png::ColorType::Grayscale, &vec![0u8; 30000]);
    let e = load_with(&dir, "m.png", &wide, &yaml("m.png", "")).unwrap_err();
    assert!(
        matches!(e, MapError::BadImageSize { width: 30000, .. }),
        "{e}"
    );
    // YAML field errors, through files.
    let cases: Vec<(String, &str)> = vec![
        (yaml("m.pgm", "mode: fuzzy\n"), "UnknownMode"),
        (
            yaml("m.pgm", "").replace("resolution: 0.5", "resolution: 0"),
            "BadResolution",
        ),
        (
            yaml("m.pgm", "").replace("resolution: 0.5", "resolution: .nan"),
            "BadResolution",
        ),
        (
            yaml("m.pgm", "").replace("free_thresh: 0.196", "free_thresh: -0.1"),
            "ThresholdOutOfRange",
        ),
        (
            yaml("m.pgm", "").replace("free_thresh: 0.196", "free_thresh: 0.65"),
            "ThresholdOrder",
        ),
        (
            yaml("m.pgm", "").replace("resolution: 0.5\n", ""),
            "MissingKey",
        ),
        (
            yaml("m.pgm", "").replace("image: m.pgm\n", ""),
            "MissingKey",
        ),
        (
            yaml("m.pgm", "").replace("[1.0, 2.0, 0.0]", "[1.0, .inf, 0.0]"),
            "BadOrigin",
        ),
        (
            yaml("m.pgm", "").replace("[1.0, 2.0, 0.0]", "here"),
            "BadValue",
        ),
        (
            yaml("m.pgm", "").replace("negate: 0", "negate: maybe"),
            "BadValue",
        ),
        ("image: [\n".to_string(), "Yaml"),
        ("- a\n- b\n".to_string(), "NotAMapping"),
    ];
    for (text, want) in cases {
        let e = load_with(&dir, "m.pgm", &good, &text).unwrap_err();
        let got = format!("{e:?}");
        assert!(got.starts_with(want), "{text:?}: got {got}");
        assert!(e.to_string().contains("map.yaml"), "{e}");
    }
    // from_image checks its own arguments.
    let e = OccupancyMap::from_image(dir.join("m.pgm"), -1.0, Origin::default()).unwrap_err();
    assert!(matches!(e, MapError::BadResolution { .. }));
}

#[test]
fn save_and_reload_round_trip() {
    let dir = temp_dir("save");
    let mut cells = vec![Free; 7 * 5];
    cells[0] = Occupied;
    cells[7 * 4 + 6] = Unknown;
    let o = Origin {
        x_m: -3.5,
        y_m: 12.25,
        yaw_rad: 0.3,
    };
    let m = OccupancyMap::from_cells(7, 5, 0.25, o, cells).unwrap();
    let y = dir.join("saved.yaml");
    m.save_ros_yaml(&y).unwrap();
    let back = OccupancyMap::load_ros_yaml(&y).unwrap();
    assert_eq!(back, m);
    let meta = RosMapYaml::load(&y).unwrap();
    assert_eq!(meta.image, PathBuf::from("saved.png"));
    assert_eq!(meta.interpretation, Interpretation::default());
    // The PNG is map_saver's: north row first, 0 / 254 / 205.
    let png = std::fs::read(dir.join("saved.png")).unwrap();
    let dec = png::Decoder::new(std::io::Cursor::new(&png[..]));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    assert_eq!(buf[6], 205); // image row 0 = map row 4
    assert_eq!(buf[4 * 7], 0); // image row 4 = map row 0
    assert_eq!(buf[1], 254);
}

/// Mutations of valid inputs: flips, insertions, deletions, truncation.
fn mutate(base: &[u8], ops: &[(u8, u16, u8)]) -> Vec<u8> {
    let mut v = base.to_vec();
    for &(kind, pos, byte) in ops {
        if v.is_empty() {
            v.push(byte);
            continue;
        }
        let p = pos as usize % v.len();
        match kind % 5 {
            0 => v[p] = byte,
            1 => v[p] ^= 1 << (byte % 8),
            2 => v.insert(p, byte),
            3 => {
                v.remove(p);
            }
            _ => v.truncate(p),
        }
    }
    v
}

fn fuzz_bases() -> Vec<Vec<u8>> {
    let pgm = pgm_p5(4, 2, 255, &GREYS);
    let p2 = b"P2\n# c\n4 2\n255\n0 89 90 128\n205 206 254 255\n".to_vec();
    let png_g = png_bytes(4, 2, png::ColorType::Grayscale, &GREYS);
    let png_ga = png_bytes(
        2,
        2,
        png::ColorType::GrayscaleAlpha,
        &[0, 255, 128, 0, 254, 255, 9, 9],
    );
    let png_rgb = png_bytes(2, 1, png::ColorType::Rgb, &[0, 255, 255, 1, 2, 3]);
    let wide = pgm_p5(300, 2, 65535, &vec![7u8; 1200]);
    vec![pgm, p2, png_g, png_ga, png_rgb, wide]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn mutated_images_never_panic(
        base in 0usize..6,
        ops in prop::collection::vec((any::<u8>(), any::<u16>(), any::<u8>()), 1..8),
        mode in prop::sample::select(vec![MapMode::Trinary, MapMode::Scale, MapMode::Raw]),
        negate in any::<bool>(),
    ) {
        let bytes = mutate(&fuzz_bases()[base], &ops);
        let interp = Interpretation { negate, mode, ..Interpretation::default() };
        let opts = LoadOptions { max_side: 4096, max_cells: 1 << 22, ..LoadOptions::default() };
        if let Ok(m) = OccupancyMap::from_image_bytes(&bytes, Path::new("fuzz"), 1.0, Origin::default(), &interp, &opts) {
            prop_assert_eq!(m.cells().len(), (m.width() * m.height()) as usize);
            prop_assert_eq!(m.blocked_cells().len(), m.cells().len());
        }
    }

    #[test]
    fn mutated_yaml_never_panics(
        ops in prop::collection::vec((any::<u8>(), any::<u16>(), any::<u8>()), 1..10),
    ) {
        let base = yaml("m.pgm", "mode: scale\n");
        let bytes = mutate(base.as_bytes(), &ops);
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(m) = RosMapYaml::parse(text, Path::new("fuzz.yaml"))
        {
            prop_assert!(m.resolution > 0.0 && m.resolution.is_finite());
            prop_assert!(m.interpretation.free_thresh < m.interpretation.occupied_thresh);
        }
    }

    #[test]
    fn random_yaml_text_never_panics(text in "[a-z_:\\[\\]{}, .0-9\\-\n#&*!|>'\"]{0,200}") {
        let _ = RosMapYaml::parse(&text, Path::new("fuzz.yaml"));
    }
}

#[test]
fn yaml_alias_bomb_is_refused() {
    let bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\nc: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\ne: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\ng: [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]\n";
    let e = RosMapYaml::parse(bomb, Path::new("bomb.yaml")).unwrap_err();
    assert!(matches!(e, MapError::Yaml { .. }), "{e}");
}

// ----- bundled maps -----

fn maps_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps")
}

/// Breadth-first search over free cells (4-neighbour).
fn connected(m: &OccupancyMap, a: (i32, i32), b: (i32, i32)) -> bool {
    let (w, h) = (m.width() as i32, m.height() as i32);
    let mut seen = vec![false; (w * h) as usize];
    let mut queue = std::collections::VecDeque::from([a]);
    seen[(a.1 * w + a.0) as usize] = true;
    while let Some((c, r)) = queue.pop_front() {
        if (c, r) == b {
            return true;
        }
        for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (nc, nr) = (c + dc, r + dr);
            if m.is_free(nc, nr) && !seen[(nr * w + nc) as usize] {
                seen[(nr * w + nc) as usize] = true;
                queue.push_back((nc, nr));
            }
        }
    }
    false
}

#[test]
fn bundled_maps_match_generators_and_scenarios_are_sound() {
    let all = scenes::all();
    assert_eq!(all.len(), 5);
    for scene in all {
        let yaml = maps_dir().join(format!("{}.yaml", scene.name));
        let m = OccupancyMap::load_ros_yaml(&yaml).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m == scene.map,
            "{}: shipped map differs from the generator; rerun make_maps",
            scene.name
        );
        assert!(m.width() as usize * m.height() as usize <= 1_000_000);
        let json_path = maps_dir().join(format!("{}.scenario.json", scene.name));
        let text = std::fs::read_to_string(&json_path).unwrap();
        assert_eq!(
            text,
            scene.scenario_json(),
            "{}: scenario file is stale",
            scene.name
        );
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let pose = |k: &str| -> [f64; 3] {
            let a = v[k].as_array().unwrap();
            assert_eq!(a.len(), 3);
            [0, 1, 2].map(|i| a[i].as_f64().unwrap())
        };
        let (start, goal) = (pose("start"), pose("goal"));
        let clearance = v["min_clearance_m"].as_f64().unwrap();
        assert!(clearance >= 20.0);
        let df = m.distance_field(Outside::Free);
        for p in [start, goal] {
            let cell = m.cell_of_point(p[0], p[1]).unwrap();
            assert!(m.is_free(cell.0, cell.1), "{}: {p:?} not free", scene.name);
            let d = df.distance_at_point(p[0], p[1]) as f64;
            assert!(d >= clearance, "{}: {p:?} has {d} m clearance", scene.name);
            assert!(p[2].is_finite() && p[2].abs() <= 180.0);
        }
        // Reachable with a margin of half the vessel's beam (9.6 m) plus a little.
        let inflated = m.inflate(5.0);
        let a = m.cell_of_point(start[0], start[1]).unwrap();
        let b = m.cell_of_point(goal[0], goal[1]).unwrap();
        assert!(
            connected(&inflated, a, b),
            "{}: start and goal not connected",
            scene.name
        );
    }
}

#[test]
fn thesis_scene_keeps_the_thesis_geometry() {
    let s = scenes::thesis_scene();
    // The first polygon's corner (64, 2) in image coordinates is near map (64, 498).
    assert_eq!(s.map.occupancy(70, 490), Some(Occupied));
    assert_eq!(s.map.occupancy(10, 490), Some(Free));
    assert_eq!(s.start, [400.0, 150.0, 90.0]);
    let v: serde_json::Value = serde_json::from_str(&s.scenario_json()).unwrap();
    assert_eq!(v["apf_goal"], serde_json::json!([300.0, 450.0]));
    assert_eq!(v["apf_start_image"], serde_json::json!([400.0, 350.0]));
    // The PNG is the thesis image itself (row 0 north = image row 0): pixel (250, 90) of
    // the image lies in the second polygon.
    let png = s.map.to_png_bytes().unwrap();
    let mut r = png::Decoder::new(std::io::Cursor::new(&png[..]))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    assert_eq!(buf[90 * 500 + 250], 0);
    assert_eq!(buf[10 * 500 + 250], 254);
}

#[test]
fn interlaced_png_reads_like_a_plain_one() {
    let (w, h) = (11usize, 9usize);
    let px: Vec<u8> = (0..w * h).map(|i| GREYS[(i * 7 + i / w) % 8]).collect();
    let interp = Interpretation::default();
    let opts = LoadOptions::default();
    let name = Path::new("adam7.png");
    let a = OccupancyMap::from_image_bytes(
        &usv_lattice::map::interlaced_png::interlaced_grey_png(w, h, &px),
        name,
        1.0,
        Origin::default(),
        &interp,
        &opts,
    )
    .unwrap();
    let b = OccupancyMap::from_image_bytes(
        &png_bytes(w as u32, h as u32, png::ColorType::Grayscale, &px),
        name,
        1.0,
        Origin::default(),
        &interp,
        &opts,
    )
    .unwrap();
    assert_eq!(a, b);
    assert_eq!(a.occupancy(0, h as i32 - 1), Some(Occupied)); // image pixel 0 is grey 0
}

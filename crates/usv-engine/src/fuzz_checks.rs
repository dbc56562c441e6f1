//! The checks of the fuzz targets (`fuzz/`), one function per target, each taking the raw
//! input bytes: the fuzz targets call them, and so does the corpus replay test
//! (`tests/fuzz_corpus.rs`), which feeds them every file of `fuzz/corpus/<target>/` and
//! `fuzz/regressions/<target>/`. Only with the `fuzzing` feature; not part of the API.
//!
//! Every check asserts the properties of its reader: bad input gives a typed error (a panic
//! anywhere is a failure, and libFuzzer's `-timeout` and `-rss_limit_mb` catch hangs and
//! unbounded allocation), and for the formats the project writes, what is read, written
//! and read again is what was read (`read(write(x)) == x`). The structure-aware checks
//! ([`usvp_structured`], [`plan_json_write`]) build their input from the bytes with
//! [`arbitrary::Unstructured`], so that random data gets past the checksums and the
//! syntax to the checks behind them.

use std::path::Path;
use std::sync::OnceLock;

use arbitrary::{Result as ArbResult, Unstructured};
use usv_dynamics::kinematic::LatticeLimits;
use usv_dynamics::model::Model;
use usv_dynamics::vessel::Vessel;
use usv_lattice::format::{
    self, mprim_to_primitive_set, mprim_to_string, nav2_to_primitive_set, primitive_set_to_mprim,
    read_mprim, read_nav2_json, read_usvp, read_usvp_contents, write_usvp_with_heuristic,
};
use usv_lattice::lattice::LatticeSpec;
use usv_lattice::lattice::spec::{LimitsSpec, SpecError};
use usv_lattice::map::{Interpretation, LoadOptions, MapMode, OccupancyMap, Origin, RosMapYaml};
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::search::{CostModel, LatticeGraph};

use crate::files::Scenario;
use crate::files::primitives::import_options;
use crate::output::PlanReport;
use crate::planner::{MapPose, PathStep};

/// A target's check: panics when the input breaks the reader's promise.
pub type Check = fn(&[u8]);

/// Every target: its name (the `fuzz/fuzz_targets/<name>.rs` file and the corpus folders)
/// and its check.
pub const TARGETS: &[(&str, Check)] = &[
    ("usvp", usvp),
    ("usvp_structured", usvp_structured),
    ("mprim", mprim),
    ("nav2", nav2),
    ("ros_yaml", ros_yaml),
    ("png", png),
    ("pgm", pgm),
    ("vessel_toml", vessel_toml),
    ("lattice_spec", lattice_spec),
    ("plan_json", plan_json),
    ("plan_json_write", plan_json_write),
    ("scenario_json", scenario_json),
];

// ------------------------------------------------------------------ primitive sets

/// `.usvp` bytes: read; a set that reads is indexed for search (with its free-space table
/// checked against the lattice), written (with the file's `HEUR` bytes) and read back to
/// the same set.
pub fn usvp(data: &[u8]) {
    let Ok(contents) = read_usvp_contents(data) else {
        return;
    };
    check_set(&contents.set);
    let mut out = Vec::new();
    // A set that reads but whose embedded spec's footprint refuses its swaths cannot be
    // written: a typed error, not a round-trip failure (the reader checks the swaths against
    // the stored FOOT, the writer against the spec's footprint).
    if write_usvp_with_heuristic(&contents.set, contents.heuristic.as_deref(), &mut out).is_err() {
        return;
    }
    let back = read_usvp_contents(&out).expect("a written .usvp reads back");
    assert_eq!(back.set, contents.set, "read(write(set)) != set");
    assert_eq!(back.heuristic, contents.heuristic, "HEUR bytes changed");
    assert_eq!(back.version, format::usvp::VERSION);
}

/// What must hold for any set a reader accepts: it can be indexed for search, and its
/// free-space table checked against that lattice, without a panic.
fn check_set(set: &PrimitiveSet) {
    if let Ok(graph) = LatticeGraph::new(set, &CostModel::default())
        && let Some(table) = &set.free_space
    {
        let _ = table.check(&graph);
    }
}

/// A set an importer made must be writable as `.usvp` and read back the same.
fn usvp_round_trip(set: &PrimitiveSet) {
    let mut out = Vec::new();
    format::write_usvp(set, &mut out).expect("an imported set writes as .usvp");
    let back = read_usvp(&out).expect("a written .usvp reads back");
    assert_eq!(&back, set, "read_usvp(write_usvp(set)) != set");
}

/// SBPL `.mprim` text: read; a file that reads is written and read back to the same file,
/// converted to a set (with the CLI's default footprint) that is indexed, round-trips
/// through `.usvp` and converts back to `.mprim` text that reads.
pub fn mprim(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(m) = read_mprim(&text) else {
        return;
    };
    let again = read_mprim(&mprim_to_string(&m)).expect("written .mprim reads back");
    assert_eq!(again, m, "read_mprim(write_mprim(m)) != m");
    let Ok(set) = mprim_to_primitive_set(&m, &import_options(None)) else {
        return;
    };
    check_set(&set);
    usvp_round_trip(&set);
    let back = primitive_set_to_mprim(&set).expect("an imported SBPL set converts back");
    read_mprim(&mprim_to_string(&back)).expect("the converted set's .mprim reads");
}

/// Nav2 lattice JSON: read; a file that reads is converted to a set (default footprint)
/// that is indexed and round-trips through `.usvp`.
pub fn nav2(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(lattice) = read_nav2_json(&text) else {
        return;
    };
    let Ok(set) = nav2_to_primitive_set(&lattice, &import_options(None)) else {
        return;
    };
    check_set(&set);
    usvp_round_trip(&set);
}

// ------------------------------------------------------------------ structured .usvp

/// Spec texts the structured `.usvp` draws from (besides arbitrary text): a thesis-like
/// 8-heading set and a 16-heading set with a turn on the spot and curvature levels.
const SPECS: [&str; 2] = [
    r#"name = "t8"
resolution_m = 1.0
headings = "uniform8"
heading_changes = [-2, -1, 0, 1, 2]
[[speeds]]
speed_m_s = 1.5
max_curvature_1_m = 0.2
[heuristic]
free_space_radius_cells = 2
[footprint]
polygon_m = [[0.5, 0.0], [-0.5, 0.3], [-0.5, -0.3]]
"#,
    r#"name = "t16"
resolution_m = 5.0
swath_resolution_m = 1.0
headings = "nonuniform16"
heading_changes = [-1, 0, 1]
[[speeds]]
speed_m_s = 0.0
turn_rate_rad_s = 0.01
[[speeds]]
speed_m_s = 2.0
curvatures_1_m = [-0.01, 0.0, 0.01]
max_curvature_1_m = 0.02
max_curvature_rate_1_m2 = 0.001
max_accel_m_s2 = 0.05
[footprint]
polygon_m = [[15.0, 0.0], [-15.0, 4.8], [-15.0, -4.8]]
margin_m = 2.0
"#,
];

/// A count as a file states it: mostly the true one, sometimes hostile.
fn count(u: &mut Unstructured, actual: usize) -> ArbResult<u32> {
    Ok(match u.int_in_range(0u8..=7)? {
        0 => u32::MAX,
        1 => u.arbitrary()?,
        2 => (actual as u32).wrapping_add(1),
        3 => (actual as u32).wrapping_sub(1),
        _ => actual as u32,
    })
}

/// A float: mostly a small multiple of 1/8, sometimes any bit pattern.
fn float(u: &mut Unstructured) -> ArbResult<f64> {
    Ok(if u.ratio(1u8, 8)? {
        f64::from_bits(u.arbitrary()?)
    } else {
        f64::from(u.int_in_range(-160i16..=160)?) / 8.0
    })
}

/// A small index (mostly in range of the specs above), sometimes anything.
fn index8(u: &mut Unstructured) -> ArbResult<u8> {
    if u.ratio(1u8, 8)? {
        u.arbitrary()
    } else {
        u.int_in_range(0..=17)
    }
}

/// As [`index8`], 16 bits.
fn index16(u: &mut Unstructured) -> ArbResult<u16> {
    if u.ratio(1u8, 8)? {
        u.arbitrary()
    } else {
        u.int_in_range(0..=17)
    }
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// FNV-1a, 64-bit (the free-space table's checksum).
fn fnv(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A `PRIM` payload: records with plausible or hostile fields, counts and swath runs.
fn prim_section(u: &mut Unstructured, v2: bool) -> ArbResult<Vec<u8>> {
    let n = u.int_in_range(0usize..=6)?;
    let mut out = Vec::new();
    put_u32(&mut out, count(u, n)?);
    for _ in 0..n {
        out.extend_from_slice(&index16(u)?.to_le_bytes());
        out.push(index8(u)?);
        out.push(index8(u)?);
        let dx: i32 = if u.ratio(1u8, 8)? {
            u.arbitrary()?
        } else {
            u.int_in_range(-4..=4)?
        };
        let dy: i32 = if u.ratio(1u8, 8)? {
            u.arbitrary()?
        } else {
            u.int_in_range(-4..=4)?
        };
        out.extend_from_slice(&dx.to_le_bytes());
        out.extend_from_slice(&dy.to_le_bytes());
        out.extend_from_slice(&index16(u)?.to_le_bytes());
        out.push(index8(u)?);
        out.push(index8(u)?);
        for _ in 0..3 {
            put_f64(&mut out, float(u)?.abs());
        }
        if v2 {
            put_u32(&mut out, if u.ratio(1u8, 8)? { u.arbitrary()? } else { 1 });
        }
        let nk = u.int_in_range(0usize..=4)?;
        put_u32(&mut out, count(u, nk)?);
        for _ in 0..nk {
            put_f64(&mut out, float(u)? / 64.0);
        }
        let np = u.int_in_range(0usize..=5)?;
        put_u32(&mut out, count(u, np)?);
        for _ in 0..np {
            for _ in 0..6 {
                put_f64(&mut out, float(u)?);
            }
        }
        let nr = u.int_in_range(0usize..=12)?;
        put_u32(&mut out, count(u, nr)?);
        let (mut i, mut j) = (u.int_in_range(-8i16..=0)?, u.int_in_range(-8i16..=0)?);
        for _ in 0..nr {
            if u.ratio(1u8, 8)? {
                out.extend_from_slice(&u.arbitrary::<[u8; 6]>()?);
                continue;
            }
            // Mostly sorted and disjoint: the next run on this row or a later one.
            if u.arbitrary()? {
                i = i.saturating_add(u.int_in_range(1..=3)?);
                j = u.int_in_range(-8..=0)?;
            }
            let len: u16 = u.int_in_range(1..=6)?;
            out.extend_from_slice(&i.to_le_bytes());
            out.extend_from_slice(&j.to_le_bytes());
            out.extend_from_slice(&len.to_le_bytes());
            j = j.saturating_add(len as i16 + u.int_in_range(0..=2)?);
        }
    }
    if u.ratio(1u8, 16)? {
        out.extend_from_slice(&u.arbitrary::<[u8; 3]>()?);
    }
    Ok(out)
}

/// A `HEUR` payload framed as a free-space table (magic, version, sizes, symmetry data,
/// values, a correct FNV-1a checksum) around plausible or hostile fields.
fn heur_section(u: &mut Unstructured) -> ArbResult<Vec<u8>> {
    let mut b = Vec::new();
    b.extend_from_slice(b"USVHTAB\0");
    let version: u32 = if u.ratio(1u8, 16)? { u.arbitrary()? } else { 2 };
    b.extend_from_slice(&version.to_le_bytes());
    let radius: u32 = if u.ratio(1u8, 8)? {
        u.arbitrary()?
    } else {
        u.int_in_range(0..=2)?
    };
    let cells: u32 = if u.ratio(1u8, 8)? {
        u.arbitrary()?
    } else {
        u.int_in_range(1..=5)?
    };
    let n_local: u32 = if u.ratio(1u8, 8)? {
        u.arbitrary()?
    } else {
        u.int_in_range(0..=8)?
    };
    let slots: u32 = if u.ratio(1u8, 8)? {
        u.arbitrary()?
    } else {
        u.int_in_range(0..=n_local.min(8))?
    };
    for v in [radius, cells, n_local, slots] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&u.arbitrary::<u64>()?.to_le_bytes());
    put_f64(&mut b, float(u)?.abs() / 16.0);
    let mask: u8 = if u.ratio(1u8, 4)? { u.arbitrary()? } else { 1 };
    b.extend_from_slice(&[mask, 0, 0, 0]);
    let n = n_local.min(64) as usize;
    for s in 0..8 {
        if mask & (1 << s) != 0 {
            for l in 0..n {
                let p = if s == 0 || !u.ratio(1u8, 4)? {
                    l as u16
                } else {
                    u.arbitrary()?
                };
                b.extend_from_slice(&p.to_le_bytes());
            }
        }
    }
    for l in 0..n {
        let slot = if u.ratio(1u8, 4)? {
            u.arbitrary()?
        } else {
            (l as u32 % slots.max(1)) as u16
        };
        b.extend_from_slice(&slot.to_le_bytes());
        b.extend_from_slice(&[if u.ratio(1u8, 4)? { u.arbitrary()? } else { 0 }, 0]);
    }
    let side = 2 * radius.min(4) as usize + 1;
    let values = (slots.min(8) as usize) * n * side * side;
    let values = if u.ratio(1u8, 8)? {
        u.int_in_range(0..=values + 2)?
    } else {
        values
    };
    for _ in 0..values {
        b.extend_from_slice(&u.arbitrary::<u16>()?.to_le_bytes());
    }
    let sum = fnv(&b);
    b.extend_from_slice(&(if u.ratio(1u8, 32)? { !sum } else { sum }).to_le_bytes());
    Ok(b)
}

/// Builds a `.usvp` with valid framing (header, section headers, CRC-32s) around
/// structured, mostly plausible and sometimes hostile content: a known or arbitrary spec, a
/// footprint with hostile counts or values, primitives with hostile counts, indices, floats
/// and swath runs, a free-space table with a valid checksum and hostile sizes, unknown
/// sections.
fn build_usvp(u: &mut Unstructured) -> ArbResult<Vec<u8>> {
    let v2 = !u.ratio(1u8, 8)?;
    let spec_text: String = match u.int_in_range(0u8..=4)? {
        0 => u.arbitrary()?,
        k => SPECS[usize::from(k) % 2].to_string(),
    };
    let mut foot = Vec::new();
    match LatticeSpec::from_stored_toml_str(&spec_text)
        .ok()
        .and_then(|s| Footprint::new(&s.footprint).ok())
    {
        Some(f) if !u.ratio(1u8, 8)? => {
            put_u32(&mut foot, count(u, f.vertices().len())?);
            for v in f.vertices() {
                put_f64(&mut foot, v[0]);
                put_f64(&mut foot, v[1]);
            }
            put_f64(
                &mut foot,
                if u.ratio(1u8, 8)? {
                    float(u)?
                } else {
                    f.reach_m()
                },
            );
        }
        _ => {
            let n = u.int_in_range(0usize..=6)?;
            put_u32(&mut foot, count(u, n)?);
            for _ in 0..2 * n + 1 {
                put_f64(&mut foot, float(u)?);
            }
        }
    }
    let prim = prim_section(u, v2)?;
    let mut sections: Vec<([u8; 4], u16, Vec<u8>)> = vec![
        (*b"SPEC", 1, spec_text.into_bytes()),
        (*b"FOOT", 1, foot),
        (*b"PRIM", 1, prim),
    ];
    if u.ratio(1u8, 3)? {
        let heur = if u.ratio(1u8, 8)? {
            u.arbitrary()?
        } else {
            heur_section(u)?
        };
        sections.push((*b"HEUR", 0, heur));
    }
    if u.ratio(1u8, 16)? {
        let tag: [u8; 4] = u.arbitrary()?;
        let flags: u16 = u.int_in_range(0..=2)?;
        sections.push((tag, flags, u.arbitrary()?));
    }
    if u.ratio(1u8, 16)? && sections.len() > 1 {
        let k = u.choose_index(sections.len())?;
        sections.swap(0, k);
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"USVP");
    out.extend_from_slice(&(if v2 { 2u16 } else { 1 }).to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    put_u32(&mut out, count(u, sections.len())?);
    let crc = crc32fast::hash(&out);
    put_u32(&mut out, crc);
    for (tag, flags, payload) in &sections {
        out.extend_from_slice(tag);
        out.extend_from_slice(&flags.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        let len = if u.ratio(1u8, 32)? {
            u.arbitrary()?
        } else {
            payload.len() as u64
        };
        out.extend_from_slice(&len.to_le_bytes());
        put_u32(&mut out, crc32fast::hash(payload));
        out.extend_from_slice(payload);
    }
    Ok(out)
}

/// Structure-aware `.usvp`: the bytes drive [`build_usvp`], whose file gets the [`usvp`]
/// checks (valid checksums, so the section parsers see hostile lengths and indices).
pub fn usvp_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    if let Ok(file) = build_usvp(&mut u) {
        usvp(&file);
    }
}

/// The file [`usvp_structured`] builds from `data` (for inspecting a corpus entry).
pub fn usvp_structured_file(data: &[u8]) -> Option<Vec<u8>> {
    build_usvp(&mut Unstructured::new(data)).ok()
}

// ------------------------------------------------------------------ maps

/// ROS map YAML text: parse; a file that parses is written ([`RosMapYaml::to_yaml_string`],
/// what `save_ros_yaml` writes) and parses back to the same contents.
pub fn ros_yaml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.yaml");
    let Ok(meta) = RosMapYaml::parse(&text, path) else {
        return;
    };
    let written = meta.to_yaml_string();
    let back = RosMapYaml::parse(&written, path)
        .unwrap_or_else(|e| panic!("written map YAML {written:?} does not parse: {e}"));
    assert_eq!(back, meta, "parse(write(yaml)) != yaml: {written:?}");
}

/// An image map: byte 0 chooses how it is read (bits 0–1 the mode, bit 2 negate, bit 3
/// unknown cells free), the rest is the file (at most 2¹⁸ cells, 4096 a side). A map that decodes is written as PNG
/// ([`OccupancyMap::to_png_bytes`]) and reads back with the same size and cells.
fn image(data: &[u8]) {
    let Some((&how, file)) = data.split_first() else {
        return;
    };
    let interpretation = Interpretation {
        negate: how & 4 != 0,
        mode: match how & 3 {
            0 | 3 => MapMode::Trinary,
            1 => MapMode::Scale,
            _ => MapMode::Raw,
        },
        ..Interpretation::default()
    };
    // Smaller size limits than the defaults (20 000 a side, 10⁸ cells), so that each input
    // decodes and re-encodes in about a millisecond: the code paths are the same, and the
    // size check itself is exercised at this limit.
    let options = LoadOptions {
        unknown_is_occupied: how & 8 == 0,
        max_side: 4096,
        max_cells: 1 << 18,
    };
    let name = Path::new("fuzz-image");
    let Ok(map) = OccupancyMap::from_image_bytes(
        file,
        name,
        0.5,
        Origin::default(),
        &interpretation,
        &options,
    ) else {
        return;
    };
    assert_eq!(
        map.cells().len(),
        map.width() as usize * map.height() as usize
    );
    let png = map.to_png_bytes().expect("a decoded map encodes as PNG");
    let back = OccupancyMap::from_image_bytes(
        &png,
        name,
        0.5,
        Origin::default(),
        &Interpretation::default(),
        &options,
    )
    .expect("a written PNG map reads back");
    assert_eq!((back.width(), back.height()), (map.width(), map.height()));
    assert_eq!(
        back.cells(),
        map.cells(),
        "read(write_png(map)) cells differ"
    );
}

/// PNG map image (byte 0: the interpretation, see [`image`]): decode, then the PNG round
/// trip.
pub fn png(data: &[u8]) {
    image(data);
}

/// PGM map image (P5 binary or P2 plain; byte 0: the interpretation): decode, then the PNG
/// round trip.
pub fn pgm(data: &[u8]) {
    image(data);
}

// ------------------------------------------------------------------ TOML

/// Vessel TOML: parse and validate; a vessel that does is written and parses back equal,
/// and its model can be built (or refused with a typed error).
pub fn vessel_toml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(vessel) = Vessel::from_toml_str(&text) else {
        return;
    };
    let written = vessel.to_toml_string();
    let back = Vessel::from_toml_str(&written)
        .unwrap_or_else(|e| panic!("written vessel TOML does not parse: {e}\n{written}"));
    assert_eq!(back, vessel, "parse(write(vessel)) != vessel");
    let _ = Model::new(vessel);
}

/// The model's figures for a preset, computed once per process (the analysis takes 0.2 s).
fn preset_limits(name: &str) -> Option<LatticeLimits> {
    static CACHE: OnceLock<Vec<(String, LatticeLimits)>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| {
        usv_dynamics::vessel::PRESETS
            .iter()
            .filter_map(|&p| {
                let v = Vessel::preset(p).ok()?;
                let l = usv_lattice::lattice::limits::model_limits(&v, "limits.vessel").ok()?;
                Some((p.to_string(), l))
            })
            .collect()
    });
    cache
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, l)| l.clone())
}

/// Lattice spec TOML: parse, resolve `[limits]` (presets from figures computed once; a
/// vessel file is refused, so no file is read) and validate; a spec that loads is written
/// and reads back as a stored spec equal to it, and its heading set is built.
pub fn lattice_spec(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let limits_of = |l: &LimitsSpec| {
        preset_limits(&l.vessel).ok_or_else(|| SpecError::InvalidField {
            field: "limits.vessel".into(),
            value: format!("{:?}", l.vessel),
            reason: "the fuzz target reads no vessel files".into(),
        })
    };
    let Ok(spec) = LatticeSpec::from_toml_str_with(&text, limits_of) else {
        return;
    };
    spec.heading_set()
        .expect("a validated spec has a heading set");
    let written = spec.to_toml_string();
    let back = LatticeSpec::from_stored_toml_str(&written)
        .unwrap_or_else(|e| panic!("written spec does not read: {e}\n{written}"));
    assert_eq!(back, spec, "read(write(spec)) != spec");
}

// ------------------------------------------------------------------ JSON

/// Plan JSON text (`usv plan --json`, what `usv follow` reads): parse; a report that
/// parses yields its path or a typed error, and is written and parses back equal.
pub fn plan_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz-plan.json");
    let Ok(report) = PlanReport::parse(&text, path) else {
        return;
    };
    let _ = report.planned_path(path);
    let written = report.json();
    let back = PlanReport::parse(&written, path).expect("a written plan report parses");
    assert_eq!(back, report, "parse(write(report)) != report");
}

fn finite(u: &mut Unstructured) -> ArbResult<f64> {
    let v = f64::from_bits(u.arbitrary()?);
    Ok(if v.is_finite() { v } else { 0.5 })
}

fn pose(u: &mut Unstructured) -> ArbResult<MapPose> {
    Ok(MapPose {
        x_m: finite(u)?,
        y_m: finite(u)?,
        heading_rad: finite(u)?,
        speed_m_s: finite(u)?,
    })
}

fn opt<T>(
    u: &mut Unstructured,
    f: impl FnOnce(&mut Unstructured) -> ArbResult<T>,
) -> ArbResult<Option<T>> {
    Ok(if u.arbitrary()? { Some(f(u)?) } else { None })
}

/// A plan report with arbitrary finite numbers and strings.
fn build_report(u: &mut Unstructured) -> ArbResult<PlanReport> {
    let steps = (0..u.int_in_range(0..=4)?)
        .map(|_| {
            Ok(PathStep {
                primitive: u.arbitrary()?,
                start: pose(u)?,
                start_t_s: finite(u)?,
                duration_s: finite(u)?,
                length_m: finite(u)?,
            })
        })
        .collect::<ArbResult<_>>()?;
    let poses = (0..u.int_in_range(0..=8)?)
        .map(|_| {
            let mut p = [0.0; 6];
            for v in &mut p {
                *v = finite(u)?;
            }
            Ok(p)
        })
        .collect::<ArbResult<_>>()?;
    Ok(PlanReport {
        found: u.arbitrary()?,
        error: u.arbitrary()?,
        start: pose(u)?,
        goal: pose(u)?,
        cost: opt(u, finite)?,
        duration_s: opt(u, finite)?,
        length_m: opt(u, finite)?,
        expansions: u.arbitrary()?,
        planning_time_s: opt(u, finite)?,
        states_stored: u.arbitrary()?,
        search_memory_bytes: u.arbitrary()?,
        epsilon_bound: opt(u, finite)?,
        start_snap_m: opt(u, |u| Ok([finite(u)?, finite(u)?]))?,
        goal_snap_m: opt(u, |u| Ok([finite(u)?, finite(u)?]))?,
        steps,
        poses,
    })
}

/// Structure-aware plan JSON: a report built from the bytes (any finite number, any
/// string) is written and parses back bit for bit equal: `read(write(x)) == x`.
pub fn plan_json_write(data: &[u8]) {
    let Ok(report) = build_report(&mut Unstructured::new(data)) else {
        return;
    };
    let written = report.json();
    let back = PlanReport::parse(&written, Path::new("fuzz-plan.json"))
        .unwrap_or_else(|e| panic!("written plan report does not parse: {e}\n{written}"));
    assert_eq!(back, report, "parse(write(report)) != report:\n{written}");
}

/// Scenario JSON: parse (a typed error or finite poses).
pub fn scenario_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Scenario::parse(&text, Path::new("fuzz.scenario.json")) {
        for p in [s.start, s.goal] {
            assert!(p.x_m.is_finite() && p.y_m.is_finite() && p.heading_rad.is_finite());
        }
    }
}

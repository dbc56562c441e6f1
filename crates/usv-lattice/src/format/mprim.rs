//! SBPL `.mprim` motion-primitive files (the thesis' format), read and written.
//!
//! ```text
//! resolution_m: 1.000000
//! numberofangles: 8
//! totalnumberofprimitives: 72
//! primID: 0
//! startangle_c: 0
//! endpose_c: 1 0 0                 # dx dy (cells) end angle index
//! additionalactioncostmult: 1
//! intermediateposes: 10
//! 0.0000 0.0000 0.0000             # x y (metres, from the start cell centre) θ (rad)
//! ...
//! ```
//!
//! Reading is token-based (as SBPL's `fscanf` reader), with line numbers in errors, and
//! canonical, so that read → write → read gives the same [`MprimSet`]:
//!
//! - the end angle is read modulo `numberofangles` (the thesis file writes `8` for 0);
//! - the first pose must lie within half a cell of the start cell centre and is snapped to
//!   (0, 0); the last pose must lie within half a cell of the stated end cell (the thesis
//!   file has 5.9999 and −0.0000) and is snapped to it where it is off (a value that only
//!   differs by rounding, SBPL's 0.3000 against 3 × 0.1, stays as written, as SBPL prices
//!   it); beyond half a cell is an error that names the primitive;
//! - θ is reduced to [0, 2π) and rounded to 4 decimals (SBPL's own precision), so 6.2832
//!   reads as 0.
//!
//! [`mprim_to_primitive_set`] turns a file into a [`PrimitiveSet`] (headings inferred from the
//! primitives' start poses: uniform `k·2π/n` or integer directions; one speed level, zero
//! curvature level, headings made continuous, first/last headings snapped to the lattice
//! angles; the last pose need only lie in its end angle's heading bin, as SBPL requires:
//! SBPL's own `pr2.mprim` ends 8 arcs 0.12 rad off). Errors of a primitive name its id
//! and its start angle (ids repeat per start angle). Each primitive keeps `additionalactioncostmult` as its
//! [`Primitive::cost_multiplier`], which [`primitive_set_to_mprim`] writes back unchanged;
//! its time cost is the multiplier × duration, so that planning on time weights the
//! primitives as SBPL does.
//!
//! [`Primitive::cost_multiplier`]: crate::primitive::Primitive::cost_multiplier

use std::f64::consts::TAU;
use std::io::Write;
use std::path::Path;

use super::FormatError;
use super::convert::{
    ImportOptions, RawPrimitive, build_set, infer_headings, nearest_winding, unwrap_from,
};
use super::sbpl_env::sbpl_heading_bin;
use super::tokens::Tokens;
use crate::cancel::Cancel;
use crate::lattice::heading::angle_difference;
use crate::primitive::PrimitiveSet;

/// Largest `.mprim` file read, bytes: far above real sets (SBPL's `pr2.mprim` is 35 kB,
/// the thesis' 72 primitives of 64 poses 130 kB), far below what would exhaust memory.
pub const MAX_MPRIM_BYTES: u64 = 64 << 20;
/// Largest `numberofangles` accepted (heading indices are `u16`).
pub const MAX_ANGLES: usize = 65535;
/// End cells and poses must lie within this many cells of the start.
pub const MAX_EXTENT_CELLS: f64 = 32767.0;
/// A Nav2 primitive's last heading more than this far (rad) from its end angle is an error
/// when converting to a [`PrimitiveSet`]. (An `.mprim` last pose need only lie in its end
/// angle's heading bin, as SBPL requires.)
pub const HEADING_TOLERANCE_RAD: f64 = 0.01;

/// A last pose within this of its end cell centre (metres) keeps the file's value.
const SNAP_EPS_M: f64 = 1e-9;

/// An SBPL primitive file, canonical (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct MprimSet {
    /// `resolution_m`: the cell size, metres.
    pub resolution_m: f64,
    /// `numberofangles`: headings of the lattice (1 to [`MAX_ANGLES`]).
    pub number_of_angles: usize,
    /// In file order.
    pub primitives: Vec<MprimPrimitive>,
}

/// One SBPL primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct MprimPrimitive {
    /// `primID` (SBPL numbers primitives per start angle).
    pub id: u32,
    /// `startangle_c`.
    pub start_angle: usize,
    /// `endpose_c` dx: end cell minus start cell along x.
    pub end_dx: i32,
    /// `endpose_c` dy: end cell minus start cell along y.
    pub end_dy: i32,
    /// `endpose_c` angle: the end angle index, reduced modulo the angle count.
    pub end_angle: usize,
    /// `additionalactioncostmult` (≥ 1): kept as [`Primitive::cost_multiplier`].
    ///
    /// [`Primitive::cost_multiplier`]: crate::primitive::Primitive::cost_multiplier
    pub cost_multiplier: u32,
    /// `intermediateposes`: (x m, y m, θ rad in [0, 2π)), first (0, 0), last on the end cell.
    pub poses: Vec<[f64; 3]>,
}

/// θ reduced to [0, 2π) and rounded to 4 decimals (2π itself becomes 0).
fn canonical_angle(theta: f64) -> f64 {
    let c = (theta.rem_euclid(TAU) * 1e4).round() / 1e4;
    if c >= (TAU * 1e4).round() / 1e4 {
        0.0
    } else {
        c
    }
}

/// Parses an SBPL `.mprim` file.
pub fn read_mprim(text: &str) -> Result<MprimSet, FormatError> {
    read_mprim_cancellable(text, Cancel::NEVER)
}

/// Poses read between two polls of the flag (a primitive is polled at its start too).
const POSES_PER_POLL: usize = 1024;

/// As [`read_mprim`], polling `cancel` once a primitive and once per 1024
/// poses ([`FormatError::Cancelled`] once it is raised).
pub fn read_mprim_cancellable(text: &str, cancel: Cancel<'_>) -> Result<MprimSet, FormatError> {
    let poll = || cancel.check().map_err(|_| FormatError::Cancelled);
    poll()?;
    let mut t = Tokens::new(".mprim", text);
    t.key("resolution_m:")?;
    let (line, resolution_m) = t.float("resolution_m")?;
    if resolution_m <= 0.0 {
        return Err(t.err(line, format!("resolution_m {resolution_m} must be > 0")));
    }
    t.key("numberofangles:")?;
    let (line, n) = t.int::<usize>("numberofangles")?;
    if !(1..=MAX_ANGLES).contains(&n) {
        return Err(t.err(
            line,
            format!("numberofangles {n} must be 1 to {MAX_ANGLES}"),
        ));
    }
    t.key("totalnumberofprimitives:")?;
    let (line, total) = t.int::<usize>("totalnumberofprimitives")?;
    // Each primitive takes at least 16 tokens (keys, values, two poses).
    if total > t.remaining() / 16 {
        return Err(t.err(
            line,
            format!("totalnumberofprimitives {total} exceeds what the rest of the file can hold"),
        ));
    }
    let limit = MAX_EXTENT_CELLS * resolution_m;
    let mut primitives = Vec::with_capacity(total);
    for k in 0..total {
        poll()?;
        t.primitive = Some(k);
        t.key("primID:")?;
        let (_, id) = t.int::<u32>("primID")?;
        t.primitive = Some(id as usize);
        t.key("startangle_c:")?;
        let (line, start_angle) = t.int::<usize>("startangle_c")?;
        if start_angle >= n {
            return Err(t.err(
                line,
                format!("startangle_c {start_angle} ≥ numberofangles {n}"),
            ));
        }
        t.key("endpose_c:")?;
        let (line, end_dx) = t.int::<i32>("endpose_c dx")?;
        let (_, end_dy) = t.int::<i32>("endpose_c dy")?;
        let (_, end_angle) = t.int::<i64>("endpose_c angle")?;
        if f64::from(end_dx).abs() > MAX_EXTENT_CELLS || f64::from(end_dy).abs() > MAX_EXTENT_CELLS
        {
            return Err(t.err(line, format!("end cell ({end_dx}, {end_dy}) is too far")));
        }
        let end_angle = end_angle.rem_euclid(n as i64) as usize;
        t.key("additionalactioncostmult:")?;
        let (line, cost_multiplier) = t.int::<u32>("additionalactioncostmult")?;
        if cost_multiplier == 0 {
            return Err(t.err(line, "additionalactioncostmult must be ≥ 1"));
        }
        t.key("intermediateposes:")?;
        let (line, np) = t.int::<usize>("intermediateposes")?;
        if np < 2 {
            return Err(t.err(
                line,
                format!("{np} intermediate poses (at least start and end)"),
            ));
        }
        if np > t.remaining() / 3 {
            return Err(t.err(
                line,
                format!("intermediateposes {np} exceeds the rest of the file"),
            ));
        }
        let mut poses = Vec::with_capacity(np);
        for i in 0..np {
            if i % POSES_PER_POLL == POSES_PER_POLL - 1 {
                poll()?;
            }
            let (line, x) = t.float("pose x")?;
            let (_, y) = t.float("pose y")?;
            let (_, th) = t.float("pose θ")?;
            if x.abs() > limit || y.abs() > limit {
                return Err(t.err(line, format!("pose ({x}, {y}) is too far from the start")));
            }
            let (mut x, mut y) = (x, y);
            let half = 0.5 * resolution_m;
            if i == 0 {
                if x.abs() > half || y.abs() > half {
                    return Err(t.err(
                        line,
                        format!("first pose ({x}, {y}) is not within half a cell of the start"),
                    ));
                }
                (x, y) = (0.0, 0.0);
            } else if i == np - 1 {
                let (ex, ey) = (
                    f64::from(end_dx) * resolution_m,
                    f64::from(end_dy) * resolution_m,
                );
                if (x - ex).abs() > half || (y - ey).abs() > half {
                    return Err(t.err(
                        line,
                        format!(
                            "last pose ({x}, {y}) is more than half a cell from the end cell \
                             ({end_dx}, {end_dy}) = ({ex}, {ey}) m"
                        ),
                    ));
                }
                // Snapped only where the file is off the cell (the thesis' 5.9999): a value
                // that only differs by rounding (0.3000 against 3 × 0.1 =
                // 0.30000000000000004) stays as written, as SBPL prices it.
                // (−0.0000 reads as 0.)
                let snap = |v: f64, e: f64| {
                    if (v - e).abs() > SNAP_EPS_M || v == 0.0 {
                        e
                    } else {
                        v
                    }
                };
                (x, y) = (snap(x, ex), snap(y, ey));
            }
            poses.push([x, y, canonical_angle(th)]);
        }
        primitives.push(MprimPrimitive {
            id,
            start_angle,
            end_dx,
            end_dy,
            end_angle,
            cost_multiplier,
            poses,
        });
    }
    t.primitive = None;
    if let Some((line, tok)) = t.next_opt() {
        return Err(t.err(
            line,
            format!("unexpected `{tok}` after the {total} primitives the header states"),
        ));
    }
    Ok(MprimSet {
        resolution_m,
        number_of_angles: n,
        primitives,
    })
}

/// Reads an `.mprim` file from disk (at most [`MAX_MPRIM_BYTES`]).
pub fn read_mprim_file(path: &Path) -> Result<MprimSet, FormatError> {
    read_mprim_file_cancellable(path, Cancel::NEVER)
}

/// As [`read_mprim_file`], polling `cancel` once per MiB read and as
/// [`read_mprim_cancellable`] does (cancelled: [`FormatError::Cancelled`] in the file).
pub fn read_mprim_file_cancellable(
    path: &Path,
    cancel: Cancel<'_>,
) -> Result<MprimSet, FormatError> {
    let text = super::read_text_capped(path, MAX_MPRIM_BYTES, ".mprim", cancel)?;
    read_mprim_cancellable(&text, cancel).map_err(|e| e.in_file(path))
}

/// A number as SBPL writes it (4 decimals) if that is exact, else in full.
fn num(v: f64) -> String {
    let s = format!("{v:.4}");
    if s.parse::<f64>() == Ok(v) {
        s
    } else {
        format!("{v}")
    }
}

/// The `.mprim` text of `set`.
pub fn mprim_to_string(set: &MprimSet) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let res = format!("{:.6}", set.resolution_m);
    let res = if res.parse::<f64>() == Ok(set.resolution_m) {
        res
    } else {
        format!("{}", set.resolution_m)
    };
    let _ = writeln!(s, "resolution_m: {res}");
    let _ = writeln!(s, "numberofangles: {}", set.number_of_angles);
    let _ = writeln!(s, "totalnumberofprimitives: {}", set.primitives.len());
    for p in &set.primitives {
        let _ = writeln!(s, "primID: {}", p.id);
        let _ = writeln!(s, "startangle_c: {}", p.start_angle);
        let _ = writeln!(s, "endpose_c: {} {} {}", p.end_dx, p.end_dy, p.end_angle);
        let _ = writeln!(s, "additionalactioncostmult: {}", p.cost_multiplier);
        let _ = writeln!(s, "intermediateposes: {}", p.poses.len());
        for q in &p.poses {
            let _ = writeln!(
                s,
                "{} {} {:.4}",
                num(q[0]),
                num(q[1]),
                canonical_angle(q[2])
            );
        }
    }
    s
}

/// Writes `set` as `.mprim` text.
pub fn write_mprim(set: &MprimSet, w: &mut impl Write) -> Result<(), FormatError> {
    w.write_all(mprim_to_string(set).as_bytes())?;
    Ok(())
}

/// Writes `set` to an `.mprim` file.
pub fn write_mprim_file(set: &MprimSet, path: &Path) -> Result<(), FormatError> {
    std::fs::write(path, mprim_to_string(set)).map_err(|e| FormatError::io(path, e))
}

/// Converts an SBPL file into a primitive set (see the module doc).
pub fn mprim_to_primitive_set(
    set: &MprimSet,
    opts: &ImportOptions,
) -> Result<PrimitiveSet, FormatError> {
    let n = set.number_of_angles;
    let mut angles: Vec<Option<f64>> = vec![None; n];
    for p in &set.primitives {
        let a = p.poses[0][2];
        match angles[p.start_angle] {
            None => angles[p.start_angle] = Some(a),
            Some(b) if angle_difference(a, b).abs() > 1e-3 => {
                return Err(FormatError::Invalid {
                    format: ".mprim",
                    primitive: Some(p.id as usize),
                    message: format!(
                        "start angle {} begins at θ = {a}, other primitives of that angle at {b}",
                        p.start_angle
                    ),
                });
            }
            Some(_) => {}
        }
    }
    // Angles without primitives: fill with the uniform angle (only uniform sets can match).
    let filled: Vec<Option<f64>> = if angles.iter().all(Option::is_some) {
        angles
    } else {
        (0..n)
            .map(|k| angles[k].or(Some(TAU * k as f64 / n as f64)))
            .collect()
    };
    let headings = infer_headings(&filled).map_err(|message| FormatError::Invalid {
        format: ".mprim",
        primitive: None,
        message,
    })?;
    let hs = &headings.1;
    let mut raws = Vec::with_capacity(set.primitives.len());
    for p in &set.primitives {
        let bad = |message: String| FormatError::Invalid {
            format: ".mprim",
            primitive: Some(p.id as usize),
            message: format!("(start angle {}) {message}", p.start_angle),
        };
        if p.start_angle >= n || p.end_angle >= n || p.poses.len() < 2 {
            return Err(bad("angle index or pose count out of range".into()));
        }
        let start = hs.angle_rad(p.start_angle);
        let thetas: Vec<f64> = p.poses.iter().map(|q| q[2]).collect();
        let mut cont = unwrap_from(start, &thetas);
        let last = cont.len() - 1;
        let target = nearest_winding(hs.angle_rad(p.end_angle), cont[last]);
        let bin = if hs.is_uniform() {
            sbpl_heading_bin(thetas[last], n)
        } else {
            hs.nearest(thetas[last])
        };
        if bin != p.end_angle {
            return Err(bad(format!(
                "last pose heading {} rad is not in the bin of end angle {} ({} rad)",
                thetas[last],
                p.end_angle,
                hs.angle_rad(p.end_angle)
            )));
        }
        cont[last] = target;
        raws.push(RawPrimitive {
            start_heading: p.start_angle,
            end_heading: p.end_angle,
            dx: p.end_dx,
            dy: p.end_dy,
            poses: p
                .poses
                .iter()
                .zip(&cont)
                .map(|(q, &th)| [q[0], q[1], th])
                .collect(),
            length_m: None,
            cost_multiplier: p.cost_multiplier,
            id: p.id as usize,
        });
    }
    build_set(".mprim", set.resolution_m, headings, raws, opts)
}

/// Converts a primitive set with one speed level and one curvature level into SBPL form
/// (primitives numbered per start heading in the set's order; each primitive's
/// `cost_multiplier` as `additionalactioncostmult`).
pub fn primitive_set_to_mprim(set: &PrimitiveSet) -> Result<MprimSet, FormatError> {
    let unsupported = |message: String| FormatError::Unsupported {
        format: ".mprim",
        message,
    };
    if set.spec.speeds.len() != 1 {
        return Err(unsupported(format!(
            "{} speed levels (SBPL primitives have one speed)",
            set.spec.speeds.len()
        )));
    }
    if set.spec.speeds[0].curvatures_1_m.len() != 1 {
        return Err(unsupported(
            "several curvature levels (SBPL states have no curvature)".into(),
        ));
    }
    let headings = set.spec.heading_set().map_err(|source| FormatError::Spec {
        format: ".mprim",
        source,
    })?;
    let n = headings.len();
    let mut next_id = vec![0u32; n];
    let mut primitives = Vec::with_capacity(set.primitives.len());
    for (k, p) in set.primitives.iter().enumerate() {
        let (s, e) = (usize::from(p.start.heading), usize::from(p.end.heading));
        if s >= n || e >= n || p.poses.len() < 2 {
            return Err(FormatError::Invalid {
                format: ".mprim",
                primitive: Some(k),
                message: "heading index or pose count out of range".into(),
            });
        }
        if p.cost_multiplier == 0 {
            return Err(FormatError::Invalid {
                format: ".mprim",
                primitive: Some(k),
                message: "cost multiplier 0 (SBPL's additionalactioncostmult is ≥ 1)".into(),
            });
        }
        primitives.push(MprimPrimitive {
            id: next_id[s],
            start_angle: s,
            end_dx: p.end.dx_cells,
            end_dy: p.end.dy_cells,
            end_angle: e,
            cost_multiplier: p.cost_multiplier,
            poses: p
                .poses
                .iter()
                .map(|q| [q.x_m, q.y_m, canonical_angle(q.heading_rad)])
                .collect(),
        });
        next_id[s] += 1;
    }
    Ok(MprimSet {
        resolution_m: set.spec.resolution_m,
        number_of_angles: n,
        primitives,
    })
}

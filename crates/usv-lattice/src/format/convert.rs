//! Shared conversion of foreign primitive files (SBPL, Nav2) into a [`PrimitiveSet`].

use std::f64::consts::TAU;

use super::FormatError;
use crate::lattice::heading::angle_difference;
use crate::lattice::spec::FootprintSpec;
use crate::lattice::{HeadingSet, LatticeSpec};
use crate::primitive::footprint::Footprint;
use crate::primitive::swath::try_swath;
use crate::primitive::{EndState, MotionState, Pose, Primitive, PrimitiveSet};

/// A foreign primitive whose poses and footprint span more cells than this (its swath's
/// bounding box, 1024 × 1024) is rejected rather than swept. SBPL's and Nav2's primitives
/// span tens of cells; at 2²⁴ cells one hostile Nav2 file took a second to sweep (found
/// by the nav2 fuzz target), and the set would not store as `.usvp` anyway.
pub const MAX_SWATH_AREA_CELLS: f64 = 1_048_576.0;

/// How a foreign primitive file becomes a [`PrimitiveSet`]: the files hold geometry only.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Name of the resulting lattice spec.
    pub name: String,
    /// The one speed level of the set (m/s): duration = length / speed.
    pub nominal_speed_m_s: f64,
    /// Turn rate for turns on the spot (rad/s): their duration = |Δθ| / rate.
    pub turn_rate_rad_s: f64,
    /// The footprint the swaths are computed with (at the file's resolution).
    pub footprint: FootprintSpec,
}

impl ImportOptions {
    /// Defaults: name `"imported"`, 1.0 m/s, π/4 rad/s on the spot.
    pub fn new(footprint: FootprintSpec) -> Self {
        Self {
            name: "imported".into(),
            nominal_speed_m_s: 1.0,
            turn_rate_rad_s: std::f64::consts::FRAC_PI_4,
            footprint,
        }
    }
}

/// One primitive as a foreign file states it, checked and canonical: `poses` start at the
/// origin with the start heading and end on the end cell with the end heading, headings
/// continuous.
pub(crate) struct RawPrimitive {
    pub start_heading: usize,
    pub end_heading: usize,
    pub dx: i32,
    pub dy: i32,
    /// (x, y, θ), metres and radians.
    pub poses: Vec<[f64; 3]>,
    /// Path length if the file states it (else the polyline length is used).
    pub length_m: Option<f64>,
    /// SBPL's `additionalactioncostmult` (1 for formats without one).
    pub cost_multiplier: u32,
    /// The primitive's id in the file (for errors).
    pub id: usize,
}

/// The heading set that the given angles (index → angle, `None` where unknown) describe:
/// uniform `k·2π/n`, or integer direction vectors (a preset if one matches).
/// Returns the spec form and the set, or a message.
pub(crate) fn infer_headings(
    angles: &[Option<f64>],
) -> Result<(crate::lattice::spec::HeadingsSpec, HeadingSet), String> {
    use crate::lattice::spec::HeadingsSpec;
    let n = angles.len();
    let tol = 1e-3;
    let matches = |set: &HeadingSet| {
        set.len() == n
            && angles
                .iter()
                .enumerate()
                .all(|(k, a)| a.is_none_or(|a| angle_difference(a, set.angle_rad(k)).abs() <= tol))
    };
    for (name, set) in [
        ("uniform8", HeadingSet::uniform8()),
        ("nonuniform16", HeadingSet::nonuniform16()),
        ("nonuniform32", HeadingSet::nonuniform32()),
    ] {
        if matches(&set) {
            return Ok((HeadingsSpec::Preset(name.into()), set));
        }
    }
    if let Some(set) = HeadingSet::uniform(n)
        && matches(&set)
    {
        return Ok((HeadingsSpec::Preset(format!("uniform{n}")), set));
    }
    // Integer direction vectors with components up to 12, smallest first.
    let mut dirs = Vec::with_capacity(n);
    for (k, a) in angles.iter().enumerate() {
        let Some(a) = *a else {
            return Err(format!(
                "heading {k} is not used by any primitive and the headings are not uniform"
            ));
        };
        let mut best: Option<[i32; 2]> = None;
        'search: for m in 1..=12i32 {
            for x in -m..=m {
                for y in -m..=m {
                    if x.abs().max(y.abs()) != m {
                        continue;
                    }
                    let b = f64::from(y).atan2(f64::from(x));
                    if angle_difference(a, b).abs() <= 1e-6 {
                        best = Some([x, y]);
                        break 'search;
                    }
                }
            }
        }
        match best {
            Some(d) => dirs.push(d),
            None => {
                return Err(format!(
                    "heading {k} ({a} rad) is neither uniform nor the direction of a small \
                     integer vector"
                ));
            }
        }
    }
    let set = HeadingSet::from_directions(dirs.clone())
        .ok_or_else(|| "two headings point the same way".to_string())?;
    Ok((HeadingsSpec::Directions(dirs), set))
}

/// Makes `thetas` continuous from `start` (the exact start heading); the result's first
/// value is `start`. Returns the continuous values.
pub(crate) fn unwrap_from(start: f64, thetas: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(thetas.len());
    let mut prev = start;
    for (k, &t) in thetas.iter().enumerate() {
        let v = if k == 0 {
            start
        } else {
            prev + angle_difference(t, prev)
        };
        out.push(v);
        prev = v;
    }
    out
}

/// `target + 2πm` nearest to `theta`.
pub(crate) fn nearest_winding(target: f64, theta: f64) -> f64 {
    target + ((theta - target) / TAU).round() * TAU
}

/// Builds the set: timing, curvature estimates, swaths, the derived spec.
pub(crate) fn build_set(
    format: &'static str,
    resolution_m: f64,
    headings: (crate::lattice::spec::HeadingsSpec, HeadingSet),
    raws: Vec<RawPrimitive>,
    opts: &ImportOptions,
) -> Result<PrimitiveSet, FormatError> {
    let bad = |message: String| FormatError::Invalid {
        format,
        primitive: None,
        message,
    };
    if !(opts.nominal_speed_m_s.is_finite() && opts.nominal_speed_m_s > 0.0) {
        return Err(bad(format!(
            "nominal speed {} m/s must be finite and > 0",
            opts.nominal_speed_m_s
        )));
    }
    if !(opts.turn_rate_rad_s.is_finite() && opts.turn_rate_rad_s > 0.0) {
        return Err(bad(format!(
            "turn rate {} rad/s must be finite and > 0",
            opts.turn_rate_rad_s
        )));
    }
    let footprint = Footprint::new(&opts.footprint)?;
    let (headings_spec, heading_set) = headings;
    let n = heading_set.len() as i64;
    let v = opts.nominal_speed_m_s;
    let mut max_curvature: f64 = 0.0;
    let mut any_rotation = false;
    let mut changes: Vec<i32> = Vec::new();
    let mut primitives = Vec::with_capacity(raws.len());
    for raw in raws {
        let p = &raw.poses;
        let seg: Vec<f64> = p
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .collect();
        let polyline: f64 = seg.iter().sum();
        // Curvature per segment; segments shorter than a thousandth of a cell (repeated
        // poses, turns on the spot) carry none rather than a meaningless huge estimate.
        let seg_k: Vec<f64> = p
            .windows(2)
            .zip(&seg)
            .map(|(w, &d)| {
                if d > 1e-3 * resolution_m {
                    (w[1][2] - w[0][2]) / d
                } else {
                    0.0
                }
            })
            .collect();
        for k in &seg_k {
            max_curvature = max_curvature.max(k.abs());
        }
        let rotation = polyline <= 1e-9;
        let turn = (p[p.len() - 1][2] - p[0][2]).abs();
        let (length_m, duration_s) = if rotation {
            any_rotation = true;
            (0.0, turn / opts.turn_rate_rad_s)
        } else {
            let len = raw.length_m.unwrap_or(polyline);
            (len, len / v)
        };
        let mut s = 0.0;
        let poses: Vec<Pose> = p
            .iter()
            .enumerate()
            .map(|(k, q)| {
                if k > 0 {
                    s += seg[k - 1];
                }
                let before = if k > 0 { seg_k[k - 1] } else { seg_k[0] };
                let after = seg_k.get(k).copied().unwrap_or(before);
                let t_s = if rotation {
                    (q[2] - p[0][2]).abs() / opts.turn_rate_rad_s
                } else {
                    duration_s * s / polyline
                };
                Pose {
                    x_m: q[0],
                    y_m: q[1],
                    heading_rad: q[2],
                    curvature_1_m: if rotation {
                        0.0
                    } else {
                        0.5 * (before + after)
                    },
                    speed_m_s: if rotation { 0.0 } else { v },
                    t_s,
                }
            })
            .collect();
        // Bound the work and memory of the swath before computing it.
        let cells =
            try_swath(&poses, &footprint, resolution_m, MAX_SWATH_AREA_CELLS).map_err(|e| {
                FormatError::Invalid {
                    format,
                    primitive: Some(raw.id),
                    message: format!("swath: {e}"),
                }
            })?;
        let change = (raw.end_heading as i64 - raw.start_heading as i64).rem_euclid(n);
        let change = if 2 * change > n { change - n } else { change };
        changes.push(change as i32);
        primitives.push((
            raw.id,
            Primitive {
                start: MotionState {
                    heading: raw.start_heading as u16,
                    curvature: 0,
                    speed: 0,
                },
                end: EndState {
                    dx_cells: raw.dx,
                    dy_cells: raw.dy,
                    heading: raw.end_heading as u16,
                    curvature: 0,
                    speed: 0,
                },
                curvature_knots_1_m: Vec::new(),
                length_m,
                duration_s,
                // The multiplier stays in the time cost too, so that planning an imported set
                // on time weights its primitives as SBPL does.
                cost: f64::from(raw.cost_multiplier) * duration_s,
                cost_multiplier: raw.cost_multiplier,
                poses,
                swath: cells,
            },
        ));
    }
    changes.sort_unstable();
    changes.dedup();
    if changes.is_empty() {
        changes.push(0);
    }

    // Built through TOML values so that fields with defaults keep their defaults.
    let mut speed = toml::Table::new();
    speed.insert("speed_m_s".into(), toml::Value::Float(v));
    speed.insert(
        "curvatures_1_m".into(),
        toml::Value::Array(vec![toml::Value::Float(0.0)]),
    );
    speed.insert(
        "max_curvature_1_m".into(),
        toml::Value::Float(max_curvature.max(1e-6)),
    );
    if any_rotation {
        speed.insert(
            "turn_rate_rad_s".into(),
            toml::Value::Float(opts.turn_rate_rad_s),
        );
    }
    let mut table = toml::Table::new();
    table.insert("name".into(), toml::Value::String(opts.name.clone()));
    table.insert("resolution_m".into(), toml::Value::Float(resolution_m));
    table.insert(
        "headings".into(),
        toml::Value::try_from(&headings_spec).map_err(|e| bad(e.to_string()))?,
    );
    table.insert(
        "heading_changes".into(),
        toml::Value::Array(
            changes
                .iter()
                .map(|&c| toml::Value::Integer(c.into()))
                .collect(),
        ),
    );
    table.insert(
        "speeds".into(),
        toml::Value::Array(vec![toml::Value::Table(speed)]),
    );
    table.insert(
        "footprint".into(),
        toml::Value::try_from(&opts.footprint).map_err(|e| bad(e.to_string()))?,
    );
    let spec: LatticeSpec = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| bad(format!("derived spec: {e}")))?;
    spec.validate()
        .map_err(|source| FormatError::Spec { format, source })?;
    // What the set could not store as `.usvp` is refused here, naming the primitive: e.g. a
    // pose far from its neighbours while the heading turns, whose conservative swath then
    // reaches farther from the poses than a set holds.
    for (id, p) in &primitives {
        super::usvp::check_storable(&spec, footprint.reach_m(), p).map_err(|e| {
            FormatError::Invalid {
                format,
                primitive: Some(*id),
                message: match e {
                    FormatError::Invalid { message, .. } => message,
                    other => other.to_string(),
                },
            }
        })?;
    }
    let mut primitives: Vec<Primitive> = primitives.into_iter().map(|(_, p)| p).collect();
    primitives.sort_by_key(|p| (p.start, p.end));
    Ok(PrimitiveSet::new(spec, primitives))
}

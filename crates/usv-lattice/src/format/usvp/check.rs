//! Checks shared by the writer and the reader: every index against the spec's sets, every
//! extent against what the format holds.

use super::*;

/// Validation shared by the writer and the reader (so that whatever is written reads back).
pub(super) struct Checker<'a> {
    spec: &'a LatticeSpec,
    headings: usize,
    reach: f64,
}

impl<'a> Checker<'a> {
    pub(super) fn new(spec: &'a LatticeSpec, reach: f64) -> Result<Self, FormatError> {
        let headings = spec
            .heading_set()
            .map_err(|source| FormatError::Spec {
                format: ".usvp",
                source,
            })?
            .len();
        Ok(Self {
            spec,
            headings,
            reach,
        })
    }

    pub(super) fn check_state(
        &self,
        what: &str,
        heading: u16,
        curvature: u8,
        speed: u8,
    ) -> Result<(), String> {
        if usize::from(heading) >= self.headings {
            return Err(format!(
                "{what} heading index {heading} outside the {} headings",
                self.headings
            ));
        }
        let Some(level) = self.spec.speeds.get(usize::from(speed)) else {
            return Err(format!(
                "{what} speed index {speed} outside the {} speed levels",
                self.spec.speeds.len()
            ));
        };
        if usize::from(curvature) >= level.curvatures_1_m.len() {
            return Err(format!(
                "{what} curvature index {curvature} outside the {} levels of speed {speed}",
                level.curvatures_1_m.len()
            ));
        }
        Ok(())
    }

    /// Everything but the swath; returns where the swath cells may lie.
    pub(super) fn check(&self, p: &Primitive) -> Result<Bbox, String> {
        let s = p.start;
        let e = p.end;
        self.check_state("start", s.heading, s.curvature, s.speed)?;
        self.check_state("end", e.heading, e.curvature, e.speed)?;
        let r = self.spec.swath_cell_size_m();
        let limit = MAX_EXTENT_CELLS * r;
        if f64::from(e.dx_cells).abs() > MAX_EXTENT_CELLS
            || f64::from(e.dy_cells).abs() > MAX_EXTENT_CELLS
        {
            return Err(format!(
                "end cell ({}, {}) beyond ±{MAX_EXTENT_CELLS} cells",
                e.dx_cells, e.dy_cells
            ));
        }
        for (name, v) in [
            ("length_m", p.length_m),
            ("duration_s", p.duration_s),
            ("cost", p.cost),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and ≥ 0"));
            }
        }
        if p.cost_multiplier == 0 {
            return Err("cost multiplier 0 (it is ≥ 1; 1 for no weighting)".into());
        }
        if p.curvature_knots_1_m.len() > MAX_KNOTS as usize {
            return Err(format!(
                "{} curvature knots (limit {MAX_KNOTS})",
                p.curvature_knots_1_m.len()
            ));
        }
        if let Some(k) = p.curvature_knots_1_m.iter().find(|k| !k.is_finite()) {
            return Err(format!("curvature knot {k} is not finite"));
        }
        if p.poses.len() < 2 {
            return Err(format!(
                "{} poses (at least 2: start and end)",
                p.poses.len()
            ));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (k, q) in p.poses.iter().enumerate() {
            let v = [
                q.x_m,
                q.y_m,
                q.heading_rad,
                q.curvature_1_m,
                q.speed_m_s,
                q.t_s,
            ];
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("pose {k} is not finite: {q:?}"));
            }
            if q.x_m.abs() > limit || q.y_m.abs() > limit {
                return Err(format!("pose {k} lies beyond ±{MAX_EXTENT_CELLS} cells"));
            }
            lo = [lo[0].min(q.x_m), lo[1].min(q.y_m)];
            hi = [hi[0].max(q.x_m), hi[1].max(q.y_m)];
        }
        // Generous: the swath's dilation for coarse poses can exceed a cell or two.
        Ok(Bbox {
            lo,
            hi,
            pad: 2.0 * self.reach + 2.0 * self.spec.resolution_m + 2.0 * r,
            r,
        })
    }

    /// The swath's cells: sorted, unique, in `i16`, near the poses.
    pub(super) fn check_cells(&self, swath: &[[i32; 2]], b: Bbox) -> Result<(), String> {
        for w in swath.windows(2) {
            if w[0] >= w[1] {
                return Err(format!("swath not sorted and unique at cell {:?}", w[1]));
            }
        }
        for c in swath {
            if i16::try_from(c[0]).is_err() || i16::try_from(c[1]).is_err() || !b.holds(c[0], c[1])
            {
                return Err(format!(
                    "swath cell {c:?} is farther than the footprint reach from every pose"
                ));
            }
        }
        Ok(())
    }
}

/// The region where a primitive's swath cells may lie.
#[derive(Clone, Copy)]
pub(super) struct Bbox {
    lo: [f64; 2],
    hi: [f64; 2],
    pad: f64,
    r: f64,
}

impl Bbox {
    pub(super) fn holds(&self, i: i32, j: i32) -> bool {
        let (x, y) = (f64::from(i) * self.r, f64::from(j) * self.r);
        x >= self.lo[0] - self.pad
            && x <= self.hi[0] + self.pad
            && y >= self.lo[1] - self.pad
            && y <= self.hi[1] + self.pad
    }
}

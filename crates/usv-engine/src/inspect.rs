//! What a primitive set holds: counts per start state, length and curvature ranges, and a
//! drawing of one start heading's primitives with their swaths.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use usv_lattice::primitive::PrimitiveSet;

use crate::error::{Error, Field, Result};

/// A summary of a primitive set.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The set's name (from its lattice spec).
    pub name: String,
    /// Lattice spacing (metres per lattice cell).
    pub resolution_m: f64,
    /// Number of discrete headings (0 if the spec's heading set is unusable).
    pub headings: usize,
    /// The speed levels (m/s through the water, signed: negative is reverse, 0 turns on the
    /// spot), in level order.
    pub speeds_m_s: Vec<f64>,
    /// Number of primitives in the set.
    pub primitives: usize,
    /// Number of distinct start states (heading, curvature, speed) with a primitive.
    pub start_states: usize,
    /// Primitives per start state, in start-state order.
    pub per_start_state: Vec<StartStateSummary>,
    /// Shortest and longest primitive (metres); `[0, 0]` for an empty set.
    pub length_m: [f64; 2],
    /// Shortest and longest primitive duration (seconds); `[0, 0]` for an empty set.
    pub duration_s: [f64; 2],
    /// Least and greatest curvature over every sampled pose (1/m, signed: positive turns
    /// counter-clockwise); `[0, 0]` for an empty set.
    pub curvature_1_m: [f64; 2],
    /// Fewest and most swath cells of a primitive; `[0, 0]` for an empty set.
    pub swath_cells: [usize; 2],
    /// The free-space heuristic table the set carries, if any.
    pub free_space_table: Option<TableSummary>,
}

/// The free-space cost-to-go table of a set.
#[derive(Debug, Clone, Serialize)]
pub struct TableSummary {
    /// Window radius, in lattice cells.
    pub radius_lattice_cells: i32,
    /// Memory the table's values hold (bytes: 2 per entry).
    pub size_bytes: usize,
}

/// The primitives leaving one start state.
#[derive(Debug, Clone, Serialize)]
pub struct StartStateSummary {
    /// Start heading index (into the set's heading set).
    pub heading: u16,
    /// Start curvature level index (into the curvature levels of its speed level).
    pub curvature: u8,
    /// Start speed level index (into [`Summary::speeds_m_s`]).
    pub speed: u8,
    /// Number of primitives leaving this start state.
    pub primitives: usize,
}

fn range<T: PartialOrd + Copy>(values: impl Iterator<Item = T>, empty: T) -> [T; 2] {
    let mut out: Option<[T; 2]> = None;
    for v in values {
        out = Some(match out {
            None => [v, v],
            Some([lo, hi]) => [if v < lo { v } else { lo }, if v > hi { v } else { hi }],
        });
    }
    out.unwrap_or([empty, empty])
}

impl Summary {
    /// Summarises `set`.
    pub fn of(set: &PrimitiveSet) -> Self {
        let mut per_start = BTreeMap::new();
        for p in &set.primitives {
            *per_start.entry(p.start).or_insert(0usize) += 1;
        }
        let prims = &set.primitives;
        Self {
            name: set.spec.name.clone(),
            resolution_m: set.spec.resolution_m,
            headings: set.spec.heading_set().map(|h| h.len()).unwrap_or(0),
            speeds_m_s: set.spec.speeds.iter().map(|s| s.speed_m_s).collect(),
            primitives: prims.len(),
            start_states: per_start.len(),
            per_start_state: per_start
                .into_iter()
                .map(|(s, n)| StartStateSummary {
                    heading: s.heading,
                    curvature: s.curvature,
                    speed: s.speed,
                    primitives: n,
                })
                .collect(),
            length_m: range(prims.iter().map(|p| p.length_m), 0.0),
            duration_s: range(prims.iter().map(|p| p.duration_s), 0.0),
            curvature_1_m: range(
                prims
                    .iter()
                    .flat_map(|p| p.poses.iter().map(|q| q.curvature_1_m)),
                0.0,
            ),
            swath_cells: range(prims.iter().map(|p| p.swath.len()), 0),
            free_space_table: set.free_space.as_ref().map(|t| TableSummary {
                radius_lattice_cells: t.radius(),
                size_bytes: t.size_bytes(),
            }),
        }
    }

    /// The summary as pretty-printed JSON.
    pub fn json(&self) -> String {
        // Numbers, strings and arrays only: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A readable table.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "primitive set  {}", self.name);
        let _ = writeln!(
            s,
            "resolution     {} m, {} headings, speeds {:?} m/s",
            self.resolution_m, self.headings, self.speeds_m_s
        );
        let _ = writeln!(
            s,
            "primitives     {} from {} start states",
            self.primitives, self.start_states
        );
        let _ = writeln!(
            s,
            "length         {:.3} – {:.3} m",
            self.length_m[0], self.length_m[1]
        );
        let _ = writeln!(
            s,
            "duration       {:.3} – {:.3} s",
            self.duration_s[0], self.duration_s[1]
        );
        let _ = writeln!(
            s,
            "curvature      {:.4} – {:.4} 1/m",
            self.curvature_1_m[0], self.curvature_1_m[1]
        );
        let _ = writeln!(
            s,
            "swath          {} – {} cells",
            self.swath_cells[0], self.swath_cells[1]
        );
        let _ = match &self.free_space_table {
            Some(t) => writeln!(
                s,
                "heuristic      free-space table, radius {} lattice cells, {:.2} MB",
                t.radius_lattice_cells,
                t.size_bytes as f64 / 1e6
            ),
            None => writeln!(s, "heuristic      no free-space table"),
        };
        let _ = writeln!(s, "\nheading curvature speed  primitives");
        for st in &self.per_start_state {
            let _ = writeln!(
                s,
                "{:>7} {:>9} {:>5}  {:>10}",
                st.heading, st.curvature, st.speed, st.primitives
            );
        }
        s
    }
}

/// An SVG drawing of the primitives leaving start heading `heading` (every curvature and
/// speed level), each with its swath cells shaded, in metres about the start lattice point.
pub fn draw_start_heading(set: &PrimitiveSet, heading: u16) -> Result<String> {
    use crate::output::svg::{Axes, Style, Svg, TextStyle};
    let prims: Vec<_> = set
        .primitives
        .iter()
        .filter(|p| p.start.heading == heading)
        .collect();
    if prims.is_empty() {
        return Err(Error::InvalidValue {
            field: Field::Heading,
            value: heading.to_string(),
            reason: "no primitive starts at this heading index",
        });
    }
    let cell = set.spec.swath_cell_size_m();
    let (mut lo, mut hi) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
    for p in &prims {
        for &[i, j] in &p.swath {
            let (x, y) = (f64::from(i) * cell, f64::from(j) * cell);
            lo = (lo.0.min(x - cell), lo.1.min(y - cell));
            hi = (hi.0.max(x + cell), hi.1.max(y + cell));
        }
        for q in &p.poses {
            lo = (lo.0.min(q.x_m), lo.1.min(q.y_m));
            hi = (hi.0.max(q.x_m), hi.1.max(q.y_m));
        }
    }
    // Equal scales on both axes.
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1.0);
    let size = 720.0;
    let mut svg = Svg::new(size + 100.0, size + 100.0);
    let axes = Axes::new(
        (70.0, 30.0, size, size),
        (lo.0, lo.0 + span),
        (lo.1, lo.1 + span),
    );
    let swath_style = Style::filled("rgba(30,120,220,0.08)", "none", 0.0);
    let half = cell / 2.0;
    for p in &prims {
        for &[i, j] in &p.swath {
            let (x, y) = (f64::from(i) * cell, f64::from(j) * cell);
            let (x0, y0) = axes.to_px(x - half, y + half);
            let (x1, y1) = axes.to_px(x + half, y - half);
            svg.rect(x0, y0, x1 - x0, y1 - y0, &swath_style);
        }
    }
    let colours = ["#c0392b", "#2471a3", "#229954", "#7d3c98", "#d68910"];
    for p in &prims {
        let path: Vec<(f64, f64)> = p.poses.iter().map(|q| (q.x_m, q.y_m)).collect();
        let colour = colours[usize::from(p.end.speed) % colours.len()];
        svg.polyline(&axes.map(&path), &Style::stroke(colour, 1.5));
    }
    axes.draw(&mut svg, "x (m)", "y (m)");
    let title = format!(
        "{}: {} primitives from heading {heading} (colour: end speed level; shaded: swaths at {cell} m)",
        set.spec.name,
        prims.len()
    );
    svg.text(70.0, 20.0, &title, &TextStyle::new(13.0));
    Ok(svg.finish())
}

//! The picture of the comparison, as the thesis' figures 6.11–6.13: the potential field
//! stuck in a local minimum where the lattice planner finds a path. The first panel is the
//! thesis' own scene, start and goal; the others are pairs of the comparison where the
//! field got stuck and the lattice planner did not.

use usv_lattice::map::OccupancyMap;

use super::{Comparison, PlannerKind};
use crate::apf::{self, ApfOptions, ApfOutcome, PolygonScene};
use crate::bundled::BundledMap;
use crate::error::Result;
use crate::options::{PlanOptions, PlannerOptions};
use crate::output::svg::{Axes, Style, Svg, TextStyle};
use crate::planner::Planner;
use crate::pose::MapPose;
use usv_lattice::primitive::PrimitiveSet;

/// One panel: a map with a lattice path and a field path.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The map's name.
    pub map: String,
    /// Start and goal of the field (the lattice's may differ, see `lattice_goal`).
    pub start: [f64; 2],
    /// The field's goal.
    pub goal: [f64; 2],
    /// The lattice planner's goal, if it differs (the thesis' goal is too close to an
    /// obstacle for the hull).
    pub lattice_goal: Option<[f64; 2]>,
    /// The lattice path's points (empty if it found none).
    pub lattice: Vec<[f64; 2]>,
    /// The field's points.
    pub field: Vec<[f64; 2]>,
    /// Where the field got stuck.
    pub stuck_at: Option<[f64; 2]>,
    /// The caption.
    pub caption: String,
}

/// The thesis' panel: its field on its polygons from (400, 350) to (300, 50) in image
/// pixels, and the lattice planner with `set` on the bundled `thesis_scene` map from the
/// same start (heading north) to the scene's suggested goal (310, 460): the thesis' goal
/// is 16 m from an obstacle, closer than the hull allows.
pub fn thesis_panel(maps: &[BundledMap], set: &PrimitiveSet) -> Result<Option<Panel>> {
    thesis_panel_cancellable(maps, set, None)
}

/// As [`thesis_panel`], stopping with the cancelled error once `cancel` is raised (in the
/// planner's preparation and its search).
pub fn thesis_panel_cancellable(
    maps: &[BundledMap],
    set: &PrimitiveSet,
    cancel: Option<&std::sync::Arc<std::sync::atomic::AtomicBool>>,
) -> Result<Option<Panel>> {
    let Some(m) = maps.iter().find(|m| m.name == "thesis_scene") else {
        return Ok(None);
    };
    let (s, g) = PolygonScene::thesis_start_goal();
    let start = MapPose::at_rest(s[0], s[1], std::f64::consts::FRAC_PI_2);
    let field = apf::plan_on_polygons_cancellable(
        &PolygonScene::thesis(),
        &start,
        &MapPose::at_rest(g[0], g[1], 0.0),
        &ApfOptions::default(),
        usv_lattice::cancel::Cancel::new(cancel.map(|c| &**c)),
    )?;
    let planner = Planner::new_cancellable(
        m.map.clone(),
        set.clone(),
        &PlannerOptions::default(),
        cancel.map(|c| &**c),
    )?;
    let options = PlanOptions {
        cancel: cancel.cloned(),
        ..PlanOptions::default()
    };
    let lattice = match planner.plan(&start, &m.scenario.goal, &options) {
        Ok(p) => p.poses.iter().map(|q| [q.x_m, q.y_m]).collect(),
        Err(e) if e.kind() == crate::ErrorKind::Cancelled => return Err(e),
        Err(_) => Vec::new(),
    };
    let stuck_at = match field.outcome {
        ApfOutcome::Stuck { x_m, y_m, .. } => Some([x_m, y_m]),
        _ => None,
    };
    Ok(Some(Panel {
        map: m.name.to_string(),
        start: s,
        goal: g,
        lattice_goal: Some([m.scenario.goal.x_m, m.scenario.goal.y_m]),
        lattice,
        caption: format!(
            "thesis scene: field {} after {} steps, lattice path found",
            field.outcome.name(),
            field.steps()
        ),
        field: field.points,
        stuck_at,
    }))
}

impl Comparison {
    /// Up to `n` panels of pairs where a field attempt got stuck and the lattice planner
    /// reached the goal, in the comparison's order.
    pub fn stuck_panels(&self, n: usize) -> Vec<Panel> {
        self.results
            .iter()
            .filter_map(|r| {
                let lattice = r
                    .attempts
                    .iter()
                    .find(|a| a.planner == PlannerKind::Lattice && a.reached)?;
                let field = r
                    .attempts
                    .iter()
                    .find(|a| a.planner == PlannerKind::Apf && a.outcome == "stuck")?;
                Some(Panel {
                    map: r.map.clone(),
                    start: [r.pair.start.x_m, r.pair.start.y_m],
                    goal: [r.pair.goal.x_m, r.pair.goal.y_m],
                    lattice_goal: None,
                    lattice: lattice.points.clone(),
                    field: field.points.clone(),
                    stuck_at: field.stuck_at,
                    caption: format!(
                        "{}: field stuck after {} steps, lattice {:.0} m",
                        r.map,
                        field.points.len().saturating_sub(1),
                        lattice.length_m.unwrap_or(0.0)
                    ),
                })
            })
            .take(n)
            .collect()
    }
}

fn draw_panel(
    svg: &mut Svg,
    map: &OccupancyMap,
    panel: &Panel,
    rect: (f64, f64, f64, f64),
) -> Result<()> {
    let (w_m, h_m) = map.size_m();
    let o = map.origin();
    let scale = (rect.2 / w_m).min(rect.3 / h_m);
    let (w, h) = (w_m * scale, h_m * scale);
    let axes = Axes::new(
        (rect.0, rect.1, w, h),
        (o.x_m, o.x_m + w_m),
        (o.y_m, o.y_m + h_m),
    );
    svg.png_image(rect.0, rect.1, w, h, &map.to_png_bytes()?);
    let pts = |p: &[[f64; 2]]| axes.map(&p.iter().map(|q| (q[0], q[1])).collect::<Vec<_>>());
    if !panel.lattice.is_empty() {
        svg.polyline(&pts(&panel.lattice), &Style::stroke("#1f618d", 2.0));
    }
    svg.polyline(&pts(&panel.field), &Style::stroke("#c0392b", 1.5));
    if let Some(p) = panel.stuck_at {
        let (x, y) = axes.to_px(p[0], p[1]);
        svg.line(
            x - 6.0,
            y - 6.0,
            x + 6.0,
            y + 6.0,
            &Style::stroke("#c0392b", 3.0),
        );
        svg.line(
            x - 6.0,
            y + 6.0,
            x + 6.0,
            y - 6.0,
            &Style::stroke("#c0392b", 3.0),
        );
    }
    let mut marks = vec![(panel.start, "#229954"), (panel.goal, "#d68910")];
    if let Some(g) = panel.lattice_goal {
        marks.push((g, "#1f618d"));
    }
    for (p, colour) in marks {
        let (x, y) = axes.to_px(p[0], p[1]);
        svg.circle(x, y, 4.0, &Style::filled(colour, "black", 1.0));
    }
    svg.text(
        rect.0,
        rect.1 + h + 18.0,
        &panel.caption,
        &TextStyle::new(12.0),
    );
    Ok(())
}

/// The panels side by side (each map drawn from `maps` by name; a panel whose map is not
/// there is left out), with a legend.
pub fn figure_svg(panels: &[Panel], maps: &[BundledMap]) -> Result<String> {
    let size = 320.0;
    let gap = 20.0;
    let drawn: Vec<(&Panel, &BundledMap)> = panels
        .iter()
        .filter_map(|p| maps.iter().find(|m| m.name == p.map).map(|m| (p, m)))
        .collect();
    let n = drawn.len().max(1) as f64;
    let mut svg = Svg::new(gap + n * (size + gap), size + 90.0);
    svg.text(
        gap,
        22.0,
        "potential field (red, × where stuck) and lattice planner (blue); start green, goal orange",
        &TextStyle::new(13.0),
    );
    for (i, (panel, m)) in drawn.iter().enumerate() {
        let x = gap + i as f64 * (size + gap);
        draw_panel(&mut svg, &m.map, panel, (x, 40.0, size, size))?;
    }
    Ok(svg.finish())
}

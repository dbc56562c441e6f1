//! The bundled scenes of `maps/`: generators for the maps and their suggested start and
//! goal. Test and bench scaffolding, compiled only with the crate's `test-support` feature:
//! `cargo run -p usv-lattice --example make_maps --features test-support --release` writes
//! them; the tests rebuild them in memory and compare with the shipped files.
//!
//! Every generator is deterministic: geometry uses only `+ − × ÷ sqrt` (correctly rounded
//! in IEEE arithmetic, so the cells are the same on every platform) and a seeded SplitMix64
//! generator; cells are set by the cell-centre-in-shape test. All maps have the origin at
//! (0, 0, 0) and 1 m cells. Headings are degrees counter-clockwise from east (map frame).

use super::{Occupancy, OccupancyMap, Origin};

/// A bundled map with a suggested planning problem.
#[derive(Debug, Clone)]
pub struct Scene {
    /// File stem in `maps/`.
    pub name: &'static str,
    /// One line on what the map is for.
    pub description: &'static str,
    /// The map, cell for cell what `maps/<name>.yaml` and its image hold.
    pub map: OccupancyMap,
    /// Start pose `[x_m, y_m, heading_deg]` in the map frame.
    pub start: [f64; 3],
    /// Goal pose `[x_m, y_m, heading_deg]`.
    pub goal: [f64; 3],
    /// Free-water clearance the start and goal have at least (metres, cell centre to the
    /// nearest obstacle cell centre).
    pub min_clearance_m: f64,
    /// Extra JSON members for the scenario file (provenance, alternative poses).
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl Scene {
    /// The scenario file `maps/<name>.scenario.json` (pretty JSON, trailing newline).
    pub fn scenario_json(&self) -> String {
        // Keys sorted whatever serde_json's `preserve_order` feature says: the bytes are fixed.
        let mut sorted = std::collections::BTreeMap::new();
        sorted.insert("map".to_string(), format!("{}.yaml", self.name).into());
        sorted.insert("description".into(), self.description.into());
        sorted.insert(
            "frame".into(),
            "map frame: x east, y north, metres; heading in degrees counter-clockwise from east"
                .into(),
        );
        sorted.insert("start".into(), serde_json::json!(self.start));
        sorted.insert("goal".into(), serde_json::json!(self.goal));
        sorted.insert("min_clearance_m".into(), self.min_clearance_m.into());
        for (k, v) in &self.extra {
            sorted.insert(k.clone(), v.clone());
        }
        let m: serde_json::Map<String, serde_json::Value> = sorted.into_iter().collect();
        let mut s = serde_json::to_string_pretty(&serde_json::Value::Object(m))
            .unwrap_or_else(|_| String::from("{}"));
        s.push('\n');
        s
    }
}

/// All bundled scenes, in README order.
pub fn all() -> Vec<Scene> {
    vec![
        limfjord_crossing(),
        harbour(),
        canal(),
        cluttered(),
        thesis_scene(),
    ]
}

/// The scene of that name, if there is one.
pub fn by_name(name: &str) -> Option<Scene> {
    match name {
        "limfjord_crossing" => Some(limfjord_crossing()),
        "harbour" => Some(harbour()),
        "canal" => Some(canal()),
        "cluttered" => Some(cluttered()),
        "thesis_scene" => Some(thesis_scene()),
        _ => None,
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): small, seeded, deterministic.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with this seed (the same seed gives the same sequence everywhere).
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// A raster under construction, 1 cell = `res` metres, origin (0, 0).
struct Canvas {
    w: usize,
    h: usize,
    res: f64,
    cells: Vec<Occupancy>,
}

impl Canvas {
    fn new(w: usize, h: usize, res: f64, fill: Occupancy) -> Self {
        Canvas {
            w,
            h,
            res,
            cells: vec![fill; w * h],
        }
    }

    fn centre(&self, c: usize, r: usize) -> (f64, f64) {
        ((c as f64 + 0.5) * self.res, (r as f64 + 0.5) * self.res)
    }

    /// Cell index range whose centres lie in [lo, hi) along one axis of `n` cells.
    fn span(&self, lo: f64, hi: f64, n: usize) -> (usize, usize) {
        let a = (lo / self.res - 0.5).ceil().max(0.0);
        let b = (hi / self.res - 0.5).ceil().max(0.0);
        ((a as usize).min(n), (b as usize).min(n))
    }

    /// Sets every cell whose centre is inside the polygon (even-odd rule).
    fn polygon(&mut self, pts: &[(f64, f64)], state: Occupancy) {
        if pts.len() < 3 {
            return;
        }
        let mut xs = Vec::new();
        for r in 0..self.h {
            let y = (r as f64 + 0.5) * self.res;
            xs.clear();
            for i in 0..pts.len() {
                let (x0, y0) = pts[i];
                let (x1, y1) = pts[(i + 1) % pts.len()];
                if (y0 > y) != (y1 > y) {
                    xs.push(x0 + (y - y0) * (x1 - x0) / (y1 - y0));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let (c0, c1) = self.span(pair[0], pair[1], self.w);
                for c in c0..c1 {
                    self.cells[r * self.w + c] = state;
                }
            }
        }
    }

    /// Sets the cells with centres in [x0, x1) × [y0, y1).
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, state: Occupancy) {
        let (c0, c1) = self.span(x0, x1, self.w);
        let (r0, r1) = self.span(y0, y1, self.h);
        for r in r0..r1 {
            for c in c0..c1 {
                self.cells[r * self.w + c] = state;
            }
        }
    }

    /// Sets the cells with centres within `radius` (inclusive) of the segment a–b.
    fn capsule(&mut self, a: (f64, f64), b: (f64, f64), radius: f64, state: Occupancy) {
        let (c0, c1) = self.span(
            a.0.min(b.0) - radius,
            a.0.max(b.0) + radius + self.res,
            self.w,
        );
        let (r0, r1) = self.span(
            a.1.min(b.1) - radius,
            a.1.max(b.1) + radius + self.res,
            self.h,
        );
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for r in r0..r1 {
            for c in c0..c1 {
                let (x, y) = self.centre(c, r);
                let t = if len2 > 0.0 {
                    (((x - a.0) * dx + (y - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (x - (a.0 + t * dx), y - (a.1 + t * dy));
                if ex * ex + ey * ey <= radius * radius {
                    self.cells[r * self.w + c] = state;
                }
            }
        }
    }

    fn circle(&mut self, centre: (f64, f64), radius: f64, state: Occupancy) {
        self.capsule(centre, centre, radius, state);
    }

    /// Sets the cells of each column below (`below`) or above the height `f(x)` of the
    /// column centre.
    fn shore(&mut self, f: impl Fn(f64) -> f64, below: bool, state: Occupancy) {
        for c in 0..self.w {
            let x = (c as f64 + 0.5) * self.res;
            let y_edge = f(x);
            for r in 0..self.h {
                let y = (r as f64 + 0.5) * self.res;
                if (below && y < y_edge) || (!below && y > y_edge) {
                    self.cells[r * self.w + c] = state;
                }
            }
        }
    }

    fn into_map(self) -> OccupancyMap {
        crate::cancel::never(OccupancyMap::build_cancellable(
            self.w as u32,
            self.h as u32,
            self.res,
            Origin::default(),
            (self.cells, None),
            true,
            crate::cancel::Cancel::NEVER,
        ))
    }
}

/// Uniform Catmull-Rom point between p1 and p2 at t ∈ [0, 1].
fn catmull_rom(p: [(f64, f64); 4], t: f64) -> (f64, f64) {
    let t2 = t * t;
    let t3 = t2 * t;
    let f = |a: f64, b: f64, c: f64, d: f64| {
        0.5 * ((2.0 * b)
            + (-a + c) * t
            + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2
            + (-a + 3.0 * b - 3.0 * c + d) * t3)
    };
    (
        f(p[0].0, p[1].0, p[2].0, p[3].0),
        f(p[0].1, p[1].1, p[2].1, p[3].1),
    )
}

/// A Catmull-Rom curve through `ctrl` (the first and last points only steer), sampled
/// with `per_segment` steps per span.
fn spline(ctrl: &[(f64, f64)], per_segment: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..ctrl.len().saturating_sub(2) {
        let p = [ctrl[i - 1], ctrl[i], ctrl[i + 1], ctrl[i + 2]];
        for k in 0..per_segment {
            out.push(catmull_rom(p, k as f64 / per_segment as f64));
        }
    }
    if ctrl.len() >= 3 {
        out.push(ctrl[ctrl.len() - 2]);
    }
    out
}

/// A smooth random profile: base + Catmull-Rom through random offsets every `step` metres.
fn profile(rng: &mut SplitMix64, x_max: f64, step: f64, base: f64, amp: f64) -> Vec<(f64, f64)> {
    let n = (x_max / step).ceil() as usize + 4;
    (0..n)
        .map(|i| (-step + i as f64 * step, base + rng.uniform(-amp, amp)))
        .collect()
}

/// The height of a piecewise Catmull-Rom profile (control points evenly spaced by `step`,
/// the first at `-step`) at x.
fn profile_at(ctrl: &[(f64, f64)], step: f64, x: f64) -> f64 {
    let s = (x + step) / step;
    let i = (s.floor() as usize).clamp(1, ctrl.len() - 3);
    let t = s - i as f64;
    catmull_rom([ctrl[i - 1], ctrl[i], ctrl[i + 1], ctrl[i + 2]], t).1
}

/// A smooth bump of the given height and half-width (a quartic, (1 − t²)²).
fn bump(x: f64, centre: f64, half_width: f64, height: f64) -> f64 {
    let t = (x - centre) / half_width;
    if t.abs() >= 1.0 {
        0.0
    } else {
        let u = 1.0 - t * t;
        height * u * u
    }
}

/// Heading in degrees of the vector (dx, dy), rounded to 0.1°.
fn heading_deg(dx: f64, dy: f64) -> f64 {
    (dy.atan2(dx).to_degrees() * 10.0).round() / 10.0
}

/// `limfjord_crossing`: a Limfjord-style ferry crossing, 800 × 700 m at 1 m.
///
/// Land along the south and north edges with irregular shorelines (about 580 m of water
/// between them), a ferry pier on each bank with a vessel moored beside it, a marked channel
/// (four pairs of buoys, 3 m across, 80 m apart across the channel) and a sandbank west of
/// the route. The default run plans from off the south pier to off the north pier: 474 m in
/// a straight line (pier head to pier head ≈ 530 m).
pub fn limfjord_crossing() -> Scene {
    use Occupancy::*;
    let (w, h) = (800usize, 700usize);
    let mut cv = Canvas::new(w, h, 1.0, Free);
    let mut rng = SplitMix64::new(LIMFJORD_SEED);
    let south = profile(&mut rng, w as f64, 40.0, 70.0, 10.0);
    let north = profile(&mut rng, w as f64, 40.0, 640.0, 10.0);
    cv.shore(
        |x| profile_at(&south, 40.0, x) + bump(x, 660.0, 90.0, 35.0) + bump(x, 90.0, 60.0, 20.0),
        true,
        Occupied,
    );
    cv.shore(
        |x| profile_at(&north, 40.0, x) - bump(x, 180.0, 110.0, 30.0),
        false,
        Occupied,
    );
    // Piers (16 m wide) and moored vessels (31 × 10 m, 2 m off the pier).
    cv.rect(292.0, 0.0, 308.0, 110.0, Occupied);
    cv.rect(310.0, 72.0, 320.0, 103.0, Occupied);
    cv.rect(512.0, 590.0, 528.0, 700.0, Occupied);
    cv.rect(500.0, 597.0, 510.0, 628.0, Occupied);
    // Marked channel: pairs of buoys either side of the pier-to-pier line.
    let (start, goal): ((f64, f64), (f64, f64)) = ((300.0, 140.0), (520.0, 560.0));
    let (dx, dy) = (goal.0 - start.0, goal.1 - start.1);
    let len = (dx * dx + dy * dy).sqrt();
    let (nx, ny) = (dy / len, -dx / len);
    for t in [0.2, 0.4, 0.6, 0.8] {
        let (px, py) = (start.0 + t * dx, start.1 + t * dy);
        for side in [-40.0, 40.0] {
            cv.circle((px + side * nx, py + side * ny), 1.5, Occupied);
        }
    }
    // A sandbank west of the channel.
    cv.polygon(
        &[
            (120.0, 300.0),
            (175.0, 285.0),
            (235.0, 320.0),
            (245.0, 385.0),
            (205.0, 430.0),
            (150.0, 420.0),
            (115.0, 365.0),
        ],
        Occupied,
    );
    Scene {
        name: "limfjord_crossing",
        description: "Limfjord-style ferry crossing: two banks ~580 m apart, a pier and a moored vessel on each, a buoyed channel, a sandbank; the default run plans pier to pier",
        map: cv.into_map(),
        start: [start.0, start.1, 90.0],
        goal: [goal.0, goal.1, 90.0],
        min_clearance_m: 20.0,
        extra: serde_json::Map::new(),
    }
}

/// Seed of the Limfjord shorelines.
pub const LIMFJORD_SEED: u64 = 0x11F1_0000_2020;

/// `harbour`: a harbour basin, 600 × 500 m at 1 m.
///
/// Quay along the south, land to the west and east, a north breakwater with a round head,
/// an east mole; the entrance (≈ 95 m) faces north-east. Four piers make three 60 m slips;
/// three moored vessels and two mooring dolphins. Start outside in open water, goal in the
/// middle slip, bow to the quay.
pub fn harbour() -> Scene {
    use Occupancy::*;
    let mut cv = Canvas::new(600, 500, 1.0, Free);
    cv.rect(0.0, 0.0, 600.0, 80.0, Occupied); // quay and hinterland
    cv.rect(0.0, 0.0, 40.0, 314.0, Occupied); // west shore
    cv.rect(520.0, 0.0, 600.0, 250.0, Occupied); // east mole and land
    cv.circle((560.0, 250.0), 40.0, Occupied); // mole head
    cv.rect(0.0, 300.0, 430.0, 314.0, Occupied); // breakwater
    cv.circle((430.0, 307.0), 10.0, Occupied); // breakwater head
    for x in [100.0, 175.0, 250.0, 325.0] {
        cv.rect(x, 80.0, x + 15.0, 200.0, Occupied); // piers
    }
    cv.rect(117.0, 120.0, 127.0, 151.0, Occupied); // vessel in slip 1
    cv.rect(313.0, 100.0, 323.0, 131.0, Occupied); // vessel in slip 3
    cv.rect(420.0, 82.0, 451.0, 92.0, Occupied); // vessel along the east quay
    cv.circle((395.0, 150.0), 2.0, Occupied); // dolphins
    cv.circle((455.0, 150.0), 2.0, Occupied);
    Scene {
        name: "harbour",
        description: "Harbour: quay with four piers and three 60 m slips, breakwater and mole, entrance to the north-east; from open water into the middle slip",
        map: cv.into_map(),
        start: [480.0, 430.0, -135.0],
        goal: [220.0, 150.0, -90.0],
        min_clearance_m: 20.0,
        extra: serde_json::Map::new(),
    }
}

/// Control points of the canal centreline (the first and last only steer the spline).
const CANAL_CTRL: [(f64, f64); 11] = [
    (-50.0, 100.0),
    (0.0, 100.0),
    (120.0, 100.0),
    (260.0, 150.0),
    (380.0, 290.0),
    (520.0, 310.0),
    (640.0, 200.0),
    (760.0, 110.0),
    (880.0, 150.0),
    (1000.0, 260.0),
    (1050.0, 290.0),
];

/// Half the canal width: 46 m of water, 4.8 beams of the 9.6 m vessel.
const CANAL_HALF_WIDTH_M: f64 = 23.0;

/// `canal`: a 46 m wide canal with S-bends through land, 1000 × 400 m at 1 m.
pub fn canal() -> Scene {
    use Occupancy::*;
    let mut cv = Canvas::new(1000, 400, 1.0, Occupied);
    let line = spline(&CANAL_CTRL, 200);
    for seg in line.windows(2) {
        cv.capsule(seg[0], seg[1], CANAL_HALF_WIDTH_M, Free);
    }
    let tangent = |i: usize| {
        let (a, b) = (CANAL_CTRL[i - 1], CANAL_CTRL[i + 1]);
        heading_deg(b.0 - a.0, b.1 - a.1)
    };
    let (s, g) = (CANAL_CTRL[2], CANAL_CTRL[8]);
    Scene {
        name: "canal",
        description: "Narrow canal (46 m, 4.8 vessel beams) with S-bends (centreline radius down to ~70 m) through land; open at both ends",
        map: cv.into_map(),
        start: [s.0, s.1, tangent(2)],
        goal: [g.0, g.1, tangent(8)],
        min_clearance_m: 20.0,
        extra: serde_json::Map::new(),
    }
}

/// Seed of the cluttered field.
pub const CLUTTERED_SEED: u64 = 0x5EED_C1C1;

/// `cluttered`: 600 × 600 m at 1 m, open water with 60 seeded random obstacles (circles,
/// rectangles, triangles), kept 50 m clear of start (50, 50) and goal (550, 550).
pub fn cluttered() -> Scene {
    use Occupancy::*;
    let (w, h) = (600.0, 600.0);
    let mut cv = Canvas::new(600, 600, 1.0, Free);
    let mut rng = SplitMix64::new(CLUTTERED_SEED);
    let start = (50.0, 50.0);
    let goal = (550.0, 550.0);
    let keep_out = 50.0;
    let mut placed = 0;
    while placed < 60 {
        let kind = rng.next_u64() % 3;
        let size = rng.uniform(6.0, 20.0);
        let (cx, cy) = (rng.uniform(0.0, w), rng.uniform(0.0, h));
        let near = |p: (f64, f64)| {
            let (dx, dy) = (cx - p.0, cy - p.1);
            // Extent bound: a triangle vertex or rectangle corner lies within size·√2.
            let reach = keep_out + size * 1.5;
            dx * dx + dy * dy < reach * reach
        };
        if near(start) || near(goal) {
            continue;
        }
        match kind {
            0 => cv.circle((cx, cy), size, Occupied),
            1 => {
                let (hx, hy) = (size, rng.uniform(0.3, 1.0) * size);
                cv.rect(cx - hx, cy - hy, cx + hx, cy + hy, Occupied);
            }
            _ => {
                let pts: Vec<(f64, f64)> = (0..3)
                    .map(|_| (cx + rng.uniform(-size, size), cy + rng.uniform(-size, size)))
                    .collect();
                cv.polygon(&pts, Occupied);
            }
        }
        placed += 1;
    }
    let mut extra = serde_json::Map::new();
    extra.insert("seed".into(), CLUTTERED_SEED.into());
    Scene {
        name: "cluttered",
        description: "Open water with 60 seeded random obstacles (circles, rectangles, triangles, 6-20 m); a diagonal crossing",
        map: cv.into_map(),
        start: [start.0, start.1, 45.0],
        goal: [goal.0, goal.1, 45.0],
        min_clearance_m: 20.0,
        extra,
    }
}

pub use super::thesis::{
    THESIS_APF_GOAL_IMAGE, THESIS_APF_START_IMAGE, THESIS_POLYGONS_IMAGE, thesis_image_to_map,
};

/// `thesis_scene`: the thesis' seven polygons at 1 m per pixel, 500 × 500 m.
///
/// The suggested start is the thesis' APF start; its APF goal, (300, 450) in map
/// coordinates, is only ≈ 16 m from the second polygon's corner, so the suggested goal is
/// moved to (310, 460) for 20 m clearance (both are in the scenario file).
pub fn thesis_scene() -> Scene {
    use Occupancy::*;
    let mut cv = Canvas::new(500, 500, 1.0, Free);
    for poly in THESIS_POLYGONS_IMAGE {
        let pts: Vec<(f64, f64)> = poly.iter().map(|&p| thesis_image_to_map(p)).collect();
        cv.polygon(&pts, Occupied);
    }
    let s = thesis_image_to_map(THESIS_APF_START_IMAGE);
    let g = thesis_image_to_map(THESIS_APF_GOAL_IMAGE);
    let mut extra = serde_json::Map::new();
    extra.insert("apf_start".into(), serde_json::json!([s.0, s.1]));
    extra.insert("apf_goal".into(), serde_json::json!([g.0, g.1]));
    extra.insert(
        "apf_start_image".into(),
        serde_json::json!([THESIS_APF_START_IMAGE.0, THESIS_APF_START_IMAGE.1]),
    );
    extra.insert(
        "apf_goal_image".into(),
        serde_json::json!([THESIS_APF_GOAL_IMAGE.0, THESIS_APF_GOAL_IMAGE.1]),
    );
    extra.insert(
        "provenance".into(),
        "skaihoj/masters-thesis APF test/APF_v2.py obstacle polygons, 500 x 500 image, 1 m per pixel, y_map = 500 - y_image; goal moved from the APF goal (300, 450) to (310, 460) for 20 m clearance".into(),
    );
    Scene {
        name: "thesis_scene",
        description: "The thesis' APF/lattice test scene: seven polygons on 500 x 500 m, start and goal where the thesis' APF gets stuck",
        map: cv.into_map(),
        start: [s.0, s.1, 90.0],
        goal: [310.0, 460.0, 90.0],
        min_clearance_m: 20.0,
        extra,
    }
}

/// A `side_m` × `side_m` chart at 1 m with seeded round islands (about one per 0.4 km²,
/// radii 15–150 m, places from a xorshift generator seeded with `seed`), none within
/// 250 m of any point of `clear_of` (the routes' ends): the benches' and examples' large
/// open-water maps.
///
/// ```
/// let chart = usv_lattice::map::scenes::seeded_chart(1000, 7, &[[100.0, 100.0]]);
/// assert_eq!((chart.width(), chart.height()), (1000, 1000));
/// assert!(!chart.occupied(100, 100));
/// ```
pub fn seeded_chart(side_m: u32, seed: u64, clear_of: &[[f64; 2]]) -> OccupancyMap {
    let n = side_m as usize;
    let mut cells = vec![Occupancy::Free; n * n];
    let mut s = seed;
    let mut next = |k: u64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s % k
    };
    for _ in 0..(u64::from(side_m) * u64::from(side_m)) / 400_000 {
        let (cx, cy) = (
            next(u64::from(side_m)) as f64,
            next(u64::from(side_m)) as f64,
        );
        let r = 15.0 + next(136) as f64;
        if clear_of
            .iter()
            .any(|e| (e[0] - cx).hypot(e[1] - cy) < r + 250.0)
        {
            continue;
        }
        let (x0, x1) = ((cx - r).max(0.0) as usize, ((cx + r) as usize).min(n - 1));
        let (y0, y1) = ((cy - r).max(0.0) as usize, ((cy + r) as usize).min(n - 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                if (x as f64 - cx).hypot(y as f64 - cy) <= r {
                    cells[y * n + x] = Occupancy::Occupied;
                }
            }
        }
    }
    OccupancyMap::from_cells(side_m, side_m, 1.0, Origin::new(0.0, 0.0), cells).expect("chart")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_fill_uses_cell_centres() {
        let mut cv = Canvas::new(10, 10, 1.0, Occupancy::Free);
        cv.polygon(
            &[(2.0, 2.0), (5.0, 2.0), (5.0, 4.0), (2.0, 4.0)],
            Occupancy::Occupied,
        );
        let n = cv
            .cells
            .iter()
            .filter(|&&c| c == Occupancy::Occupied)
            .count();
        assert_eq!(n, 6); // columns 2..5, rows 2..4
        assert_eq!(cv.cells[2 * 10 + 2], Occupancy::Occupied);
        assert_eq!(cv.cells[4 * 10 + 2], Occupancy::Free);
    }

    #[test]
    fn splitmix_is_fixed() {
        let mut r = SplitMix64::new(0);
        // Reference values of SplitMix64 with seed 0.
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }
}

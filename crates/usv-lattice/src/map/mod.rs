//! Occupancy maps for the planner: ROS map_server YAML + PGM/PNG bitmaps, plain images,
//! cells from code; inflation by a safety margin and an exact Euclidean distance field.
//!
//! # Frames and cells
//!
//! The map frame is x east, y north (as ROS maps). A map is `width × height` square cells of
//! `resolution` metres. Cell `(col, row)` has `row 0` at the bottom (south): the image row 0
//! (the top, north) is flipped when a bitmap is read, exactly as ROS map_server does. The
//! `origin` `(x, y, yaw)` is the pose of the lower-left corner of cell `(0, 0)` in the map
//! frame (ROS map_server's definition); the grid is rotated by `yaw` about that corner, so
//! the centre of cell `(col, row)` is `origin + R(yaw)·((col + ½)·res, (row + ½)·res)`.
//!
//! # Occupancy
//!
//! Each cell is [`Occupancy::Free`], [`Occupancy::Occupied`] or [`Occupancy::Unknown`]. The
//! planner's question "may the vessel be here?" is [`OccupancyMap::occupied`], answered from a
//! flat `Vec<u8>` (one byte per cell, row-major from the south-west corner) that counts
//! unknown cells as obstacles unless [`OccupancyMap::set_unknown_is_occupied`] says
//! otherwise; cells outside the map are always occupied for it.
//!
//! # Reading ROS maps
//!
//! [`OccupancyMap::load_ros_yaml`] follows ROS (1) map_server's `image_loader.cpp`:
//! the colour channels of a pixel are averaged (`avg`); with `negate` the average becomes
//! `255 − avg`; then `p = (255 − avg) / 255` and the cell is occupied if `p > occupied_thresh`,
//! free if `p < free_thresh`, unknown otherwise. Modes:
//!
//! - `trinary` (default): as above; an alpha channel is averaged in with the colour channels
//!   (map_server's "preserve existing behaviour" rule). Grey + alpha is averaged as
//!   `(3·grey + alpha) / 4`, as map_server sees it after SDL expands grey to RGB.
//! - `scale`: alpha is not averaged in; occupied/free as in trinary; in between, a fully
//!   transparent pixel (alpha 0) is unknown (value −1), any other keeps the ROS value
//!   `1 + 98·(p − free)/(occupied − free)` (truncated) while its class is
//!   [`Occupancy::Unknown`], as trinary would classify it.
//! - `raw`: the ROS value is the (negated) average itself, truncated to a byte and stored
//!   in the `int8` grid as map_server does (255 → −1). The class reads the value as an
//!   OccupancyGrid probability: `v ∈ 0..=100` is occupied if `v/100 > occupied_thresh`, free
//!   if `v/100 < free_thresh`, else unknown; −1 and the invalid 101..=254 are unknown (as
//!   Nav2's loader treats them).
//!
//! The ROS values of scale and raw maps are kept ([`OccupancyMap::ros_value`]).
//!
//! Deviations from map_server, where it has quirks nobody relies on: palette PNGs are read
//! by colour (SDL hands map_server the palette index); an RGB image without alpha is opaque
//! (map_server reads its blue channel as alpha in scale mode); 16-bit PNGs are reduced to
//! 8 bits and PGMs with maxval ≠ 255 are rescaled to 0..=255 (rounded). `negate` may be
//! omitted (false); `image`, `resolution`, `origin`, `occupied_thresh`, `free_thresh` are
//! required, as map_server requires them. Unlike map_server, the thresholds are checked
//! (in [0, 1], `free_thresh < occupied_thresh`).
//!
//! # Distances and inflation
//!
//! [`DistanceField`] holds, for every cell, the Euclidean distance in metres from its centre
//! to the nearest blocked cell centre (exact, Felzenszwalb–Huttenlocher). By default only
//! obstacles inside the map count ([`Outside::Free`]): the planner treats leaving the map as
//! a collision anyway, and distances should measure real obstacles; [`Outside::Occupied`]
//! adds the ring of cells just outside the map as obstacles. [`OccupancyMap::inflate`] marks
//! every cell whose centre lies within the margin of a blocked cell centre as occupied.
//!
//! # Hull clearance
//!
//! [`OccupancyMap::hull_clearance`] (and [`OccupancyMap::hull_clearance_at`] with a
//! [`HullOutline`]) measures the exact distance from a hull polygon to the blocked cells'
//! squares and the outside of the map, and whether the hull touches them; see
//! [`HullClearance`]. [`HullClearanceMap`] prepares a map for many such queries.

mod clearance;
mod cost;
pub(crate) mod distance;
mod error;
mod georef;
mod hull_clearance;
mod image;
mod io;
mod nearest;
mod reading;
mod ros;
pub mod thesis;
// Test and bench scaffolding (the bundled maps' generators), not part of the API.
#[cfg(feature = "test-support")]
pub mod interlaced_png;
#[cfg(feature = "test-support")]
pub mod scenes;

use std::path::Path;

use crate::cancel::Cancel;

pub use cost::{
    INSCRIBED_COST, LETHAL_COST, MAX_TRAVERSABLE_COST, UNKNOWN_COST, cost_of_ros_value,
    inflation_cost,
};
pub use distance::{DistanceField, Outside, nearest_blocked_cells};
pub use error::MapError;
pub use georef::{GeoError, Georeference, UTM_REACH_DEG};
pub use hull_clearance::{HullClearance, HullClearanceMap, HullOutline};
pub use nearest::{ClosestPoint, ObstacleComponents, first_blocked_on_segment};
pub use reading::{LoadOptions, MAX_IMAGE_FILE_BYTES, MAX_YAML_BYTES, south_first_rows};
pub(crate) use reading::{
    cancelled_in, check_interpretation, check_origin, check_resolution, read_capped,
    read_capped_cancellable,
};
pub use ros::{MAX_YAML_DEPTH, RosMapYaml};

/// The state of one map cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Occupancy {
    /// Known free water.
    Free = 0,
    /// Known obstacle.
    Occupied = 1,
    /// Not known (an obstacle for the planner unless the map says otherwise).
    Unknown = 2,
}

impl Occupancy {
    /// The ROS OccupancyGrid value of the class: 0, 100 or −1.
    pub fn ros_value(self) -> i8 {
        match self {
            Occupancy::Free => 0,
            Occupancy::Occupied => 100,
            Occupancy::Unknown => -1,
        }
    }

    /// The grey level ROS map_saver writes for the class: 254, 0 or 205.
    pub fn map_saver_grey(self) -> u8 {
        match self {
            Occupancy::Free => 254,
            Occupancy::Occupied => 0,
            Occupancy::Unknown => 205,
        }
    }
}

/// The pose of the lower-left corner of cell (0, 0) in the map frame (ROS `origin`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Origin {
    /// Metres east.
    pub x_m: f64,
    /// Metres north.
    pub y_m: f64,
    /// Rotation of the grid about the corner, counter-clockwise from east, radians.
    pub yaw_rad: f64,
}

impl Origin {
    /// An origin without rotation.
    pub fn new(x_m: f64, y_m: f64) -> Self {
        Origin {
            x_m,
            y_m,
            yaw_rad: 0.0,
        }
    }
}

/// An axis-aligned box in the map frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// West edge (smallest x).
    pub min_x_m: f64,
    /// South edge (smallest y).
    pub min_y_m: f64,
    /// East edge (largest x).
    pub max_x_m: f64,
    /// North edge (largest y).
    pub max_y_m: f64,
}

/// How grey levels become occupancy (ROS map_server `mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapMode {
    /// Occupied, free or unknown by the thresholds (the default).
    #[default]
    Trinary,
    /// As trinary, but keeps the scaled value in between the thresholds.
    Scale,
    /// The grey level is the occupancy value.
    Raw,
}

impl MapMode {
    /// The YAML spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
            MapMode::Raw => "raw",
        }
    }
}

/// How an image's pixels are read as occupancy: the ROS map YAML fields other than
/// `image`, `resolution` and `origin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interpretation {
    /// Swap the meaning of black and white.
    pub negate: bool,
    /// `p > occupied_thresh` is occupied.
    pub occupied_thresh: f64,
    /// `p < free_thresh` is free.
    pub free_thresh: f64,
    /// How the grey level between the thresholds is read.
    pub mode: MapMode,
}

impl Default for Interpretation {
    /// The values ROS map_saver writes: 0.65 and 0.196 (so grey 205 is unknown), trinary.
    fn default() -> Self {
        Interpretation {
            negate: false,
            occupied_thresh: 0.65,
            free_thresh: 0.196,
            mode: MapMode::Trinary,
        }
    }
}

/// An occupancy grid in the map frame. See the [module documentation](self).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyMap {
    width: u32,
    height: u32,
    resolution: f64,
    origin: Origin,
    cos_yaw: f64,
    sin_yaw: f64,
    cells: Vec<Occupancy>,
    /// ROS values of scale/raw maps (None: derived from the class).
    values: Option<Vec<i8>>,
    /// The cost layer (None: derived from the class); see [`cost`].
    costs: Option<Vec<u8>>,
    unknown_is_occupied: bool,
    /// 1 where the planner must not go; row-major from the south-west corner.
    blocked: Vec<u8>,
    /// The projected CRS of the map frame, if the map is tied to the Earth.
    georeference: Option<Georeference>,
}

impl OccupancyMap {
    /// A map of these cells (and ROS values), its blocked cells computed in a pass that
    /// polls `cancel` once a row.
    pub(crate) fn build_cancellable(
        width: u32,
        height: u32,
        resolution: f64,
        origin: Origin,
        (cells, values): (Vec<Occupancy>, Option<Vec<i8>>),
        unknown_is_occupied: bool,
        cancel: Cancel<'_>,
    ) -> Result<Self, crate::cancel::Cancelled> {
        let mut map = OccupancyMap {
            width,
            height,
            resolution,
            origin,
            cos_yaw: origin.yaw_rad.cos(),
            sin_yaw: origin.yaw_rad.sin(),
            cells,
            values,
            costs: None,
            unknown_is_occupied,
            blocked: Vec::new(),
            georeference: None,
        };
        map.rebuild_blocked_cancellable(cancel)?;
        Ok(map)
    }

    fn rebuild_blocked(&mut self) {
        crate::cancel::never(self.rebuild_blocked_cancellable(Cancel::NEVER));
    }

    fn rebuild_blocked_cancellable(
        &mut self,
        cancel: Cancel<'_>,
    ) -> Result<(), crate::cancel::Cancelled> {
        let unknown = self.unknown_is_occupied;
        let width = self.width as usize;
        self.blocked = crate::cancel::map_rows(&self.cells, width, cancel, |_, &c| match c {
            Occupancy::Free => 0,
            Occupancy::Occupied => 1,
            Occupancy::Unknown => u8::from(unknown),
        })?;
        Ok(())
    }

    /// A map from cells given row by row from the south-west corner (`cells[row·width + col]`).
    /// Unknown cells are obstacles (see [`Self::set_unknown_is_occupied`]).
    pub fn from_cells(
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: Origin,
        cells: Vec<Occupancy>,
    ) -> Result<Self, MapError> {
        Self::from_cells_cancellable(width, height, resolution_m, origin, cells, Cancel::NEVER)
    }

    /// As [`Self::from_cells`], the pass over the cells polling `cancel` once a row
    /// (cancelled: [`MapError::Cancelled`] about `<cells>`).
    pub fn from_cells_cancellable(
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: Origin,
        cells: Vec<Occupancy>,
        cancel: Cancel<'_>,
    ) -> Result<Self, MapError> {
        let here = Path::new("<cells>");
        check_resolution(here, resolution_m)?;
        check_origin(here, origin)?;
        if width as u64 * height as u64 != cells.len() as u64 {
            return Err(MapError::CellCount {
                width,
                height,
                len: cells.len(),
            });
        }
        let layers = (cells, None);
        Self::build_cancellable(width, height, resolution_m, origin, layers, true, cancel).map_err(
            |_| MapError::Cancelled {
                path: here.to_path_buf(),
            },
        )
    }

    /// A map of `width × height` cells, all in state `fill`.
    pub fn filled(
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: Origin,
        fill: Occupancy,
    ) -> Result<Self, MapError> {
        let n = width as usize * height as usize;
        Self::from_cells(width, height, resolution_m, origin, vec![fill; n])
    }

    /// Cells across (east, before rotation by the origin's yaw).
    #[inline]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Cells up (north, before rotation).
    #[inline]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Metres per cell.
    #[inline]
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The pose of the lower-left corner of cell (0, 0).
    #[inline]
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// The projected CRS of the map frame and the frame's offset in it (see
    /// [`Georeference`]), if the map is tied to the Earth.
    pub fn georeference(&self) -> Option<&Georeference> {
        self.georeference.as_ref()
    }

    /// Ties the map frame to a projected CRS (or unties it, with `None`); cells and origin
    /// stay as they are.
    pub fn set_georeference(&mut self, georeference: Option<Georeference>) {
        self.georeference = georeference;
    }

    /// Whether unknown cells are obstacles for [`Self::occupied`].
    pub fn unknown_is_occupied(&self) -> bool {
        self.unknown_is_occupied
    }

    /// Sets whether unknown cells are obstacles.
    pub fn set_unknown_is_occupied(&mut self, yes: bool) {
        if yes != self.unknown_is_occupied {
            self.unknown_is_occupied = yes;
            self.rebuild_blocked();
        }
    }

    /// The cell states, row-major from the south-west corner.
    pub fn cells(&self) -> &[Occupancy] {
        &self.cells
    }

    /// The planner's obstacle bytes (1 = blocked), row-major from the south-west corner,
    /// index `row·width + col`.
    #[inline]
    pub fn blocked_cells(&self) -> &[u8] {
        &self.blocked
    }

    /// The flat index of a cell, if it is inside the map.
    #[inline]
    pub fn index(&self, col: i32, row: i32) -> Option<usize> {
        if col >= 0 && row >= 0 && (col as u32) < self.width && (row as u32) < self.height {
            Some(row as usize * self.width as usize + col as usize)
        } else {
            None
        }
    }

    /// Whether the planner must not enter the cell: an obstacle, an unknown cell (unless
    /// unknown counts as free), or outside the map.
    #[inline]
    pub fn occupied(&self, col: i32, row: i32) -> bool {
        match self.index(col, row) {
            Some(i) => self.blocked[i] != 0,
            None => true,
        }
    }

    /// The opposite of [`Self::occupied`]: inside the map and not blocked.
    #[inline]
    pub fn is_free(&self, col: i32, row: i32) -> bool {
        !self.occupied(col, row)
    }

    /// The state of a cell, `None` outside the map.
    pub fn occupancy(&self, col: i32, row: i32) -> Option<Occupancy> {
        self.index(col, row).map(|i| self.cells[i])
    }

    /// The ROS OccupancyGrid value of a cell (−1, 0..=100; raw maps keep their byte as
    /// map_server stores it), `None` outside the map.
    pub fn ros_value(&self, col: i32, row: i32) -> Option<i8> {
        let i = self.index(col, row)?;
        Some(match &self.values {
            Some(v) => v[i],
            None => self.cells[i].ros_value(),
        })
    }

    /// All ROS values, in the layout of a ROS OccupancyGrid `data` (row-major, row 0 south).
    pub fn ros_values(&self) -> Vec<i8> {
        match &self.values {
            Some(v) => v.clone(),
            None => self.cells.iter().map(|c| c.ros_value()).collect(),
        }
    }

    /// Continuous grid coordinates of a map-frame point: cell `(c, r)` covers
    /// `[c, c+1) × [r, r+1)`, its centre is at `(c + ½, r + ½)`.
    #[inline]
    pub fn point_to_grid(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let dx = x_m - self.origin.x_m;
        let dy = y_m - self.origin.y_m;
        let u = self.cos_yaw * dx + self.sin_yaw * dy;
        let v = -self.sin_yaw * dx + self.cos_yaw * dy;
        (u / self.resolution, v / self.resolution)
    }

    /// The map-frame point of continuous grid coordinates (inverse of [`Self::point_to_grid`]).
    #[inline]
    pub fn grid_to_point(&self, gx: f64, gy: f64) -> (f64, f64) {
        let u = gx * self.resolution;
        let v = gy * self.resolution;
        (
            self.origin.x_m + self.cos_yaw * u - self.sin_yaw * v,
            self.origin.y_m + self.sin_yaw * u + self.cos_yaw * v,
        )
    }

    /// The cell containing a map-frame point, `None` outside the map (or for NaN).
    #[inline]
    pub fn cell_of_point(&self, x_m: f64, y_m: f64) -> Option<(i32, i32)> {
        let (gx, gy) = self.point_to_grid(x_m, y_m);
        let (c, r) = (gx.floor(), gy.floor());
        // NaN fails both comparisons.
        if c >= 0.0 && r >= 0.0 && c < self.width as f64 && r < self.height as f64 {
            Some((c as i32, r as i32))
        } else {
            None
        }
    }

    /// The map-frame centre of a cell (also for cells outside the map).
    #[inline]
    pub fn cell_center(&self, col: i32, row: i32) -> (f64, f64) {
        self.grid_to_point(col as f64 + 0.5, row as f64 + 0.5)
    }

    /// Width and height of the map in metres (before rotation).
    pub fn size_m(&self) -> (f64, f64) {
        (
            self.width as f64 * self.resolution,
            self.height as f64 * self.resolution,
        )
    }

    /// The map-frame axis-aligned box around the (possibly rotated) map.
    pub fn bounds(&self) -> Bounds {
        let (w, h) = (self.width as f64, self.height as f64);
        let corners =
            [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|(gx, gy)| self.grid_to_point(gx, gy));
        let mut b = Bounds {
            min_x_m: f64::INFINITY,
            min_y_m: f64::INFINITY,
            max_x_m: f64::NEG_INFINITY,
            max_y_m: f64::NEG_INFINITY,
        };
        for (x, y) in corners {
            b.min_x_m = b.min_x_m.min(x);
            b.min_y_m = b.min_y_m.min(y);
            b.max_x_m = b.max_x_m.max(x);
            b.max_y_m = b.max_y_m.max(y);
        }
        b
    }

    /// Whether a map-frame point lies inside the map's (rotated) rectangle.
    pub fn contains_point(&self, x_m: f64, y_m: f64) -> bool {
        self.cell_of_point(x_m, y_m).is_some()
    }

    /// The exact Euclidean distance field of the blocked cells.
    pub fn distance_field(&self, outside: Outside) -> DistanceField {
        DistanceField::new(self, outside)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_cells_checks_count_and_resolution() {
        let e = OccupancyMap::from_cells(2, 2, 1.0, Origin::default(), vec![Occupancy::Free; 3]);
        assert!(matches!(e, Err(MapError::CellCount { len: 3, .. })));
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = OccupancyMap::filled(2, 2, r, Origin::default(), Occupancy::Free);
            assert!(matches!(e, Err(MapError::BadResolution { .. })), "{r}");
        }
    }

    #[test]
    fn unknown_policy_and_outside() {
        let mut cells = vec![Occupancy::Free; 4];
        cells[1] = Occupancy::Unknown;
        cells[2] = Occupancy::Occupied;
        let mut m = OccupancyMap::from_cells(2, 2, 1.0, Origin::default(), cells).unwrap();
        assert!(m.is_free(0, 0));
        assert!(m.occupied(1, 0));
        assert!(m.occupied(0, 1));
        assert!(m.occupied(-1, 0) && m.occupied(2, 0) && m.occupied(0, 2));
        m.set_unknown_is_occupied(false);
        assert!(m.is_free(1, 0));
        assert!(m.occupied(0, 1));
        assert_eq!(m.ros_values(), vec![0, -1, 100, 0]);
    }

    #[test]
    fn rotated_origin_round_trip() {
        let o = Origin {
            x_m: 10.0,
            y_m: -5.0,
            yaw_rad: 0.7,
        };
        let m = OccupancyMap::filled(30, 20, 0.5, o, Occupancy::Free).unwrap();
        for row in 0..20 {
            for col in 0..30 {
                let (x, y) = m.cell_center(col, row);
                assert_eq!(m.cell_of_point(x, y), Some((col, row)));
            }
        }
        // The corner of cell (0,0) is the origin; a point just beside it, outside.
        let (x, y) = m.grid_to_point(-0.01, 0.5);
        assert_eq!(m.cell_of_point(x, y), None);
        assert_eq!(m.cell_of_point(f64::NAN, 0.0), None);
    }
}

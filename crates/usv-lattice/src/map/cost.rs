//! Graded cell costs with Nav2 `costmap_2d` semantics: a byte per cell, 0..=252 traversable
//! at that cost, 253 inscribed, 254 lethal, 255 unknown.
//!
//! A map without a cost layer (a trinary map, cells from code) costs 0 where it is free,
//! 254 where it is occupied and 255 where it is unknown. A map with a cost layer (ROS
//! `scale` and `raw` maps, a second cost image, [`OccupancyMap::from_costs`],
//! [`OccupancyMap::inflate_costs`]) takes its classes from it: 0..=252 free, 253 and 254
//! occupied, 255 unknown; the blocked cells follow the classes as for any map.
//!
//! ROS `scale` and `raw` maps become costs as Nav2's static layer turns an OccupancyGrid into
//! costs with `trinary_costmap: false` (its `interpretValue`, `lethal_threshold` 100,
//! `track_unknown_space` true): −1 is 255, a value ≥ 100 (the int8 grid's 101..=127 and
//! the bytes 128..=254 read as unsigned) is 254, any other `v` is `⌊254 · v / 100⌋`.

use std::path::Path;

use super::distance;
use super::{Interpretation, LoadOptions, MapError, MapMode, Occupancy, OccupancyMap, image};
use crate::cancel::{Cancel, Cancelled, map_rows};

/// Highest cost of a traversable cell (Nav2 `MAX_NON_OBSTACLE`).
pub const MAX_TRAVERSABLE_COST: u8 = 252;
/// A cell within the inscribed radius of an obstacle (Nav2 `INSCRIBED_INFLATED_OBSTACLE`).
pub const INSCRIBED_COST: u8 = 253;
/// An obstacle (Nav2 `LETHAL_OBSTACLE`).
pub const LETHAL_COST: u8 = 254;
/// No information (Nav2 `NO_INFORMATION`).
pub const UNKNOWN_COST: u8 = 255;

impl Occupancy {
    /// The class of a cost: 0..=252 free, 253 and 254 occupied, 255 unknown.
    #[inline]
    pub fn of_cost(cost: u8) -> Self {
        match cost {
            0..=MAX_TRAVERSABLE_COST => Occupancy::Free,
            INSCRIBED_COST | LETHAL_COST => Occupancy::Occupied,
            UNKNOWN_COST => Occupancy::Unknown,
        }
    }

    /// The cost of a class in a map without a cost layer: 0, 254 or 255.
    #[inline]
    pub fn cost(self) -> u8 {
        match self {
            Occupancy::Free => 0,
            Occupancy::Occupied => LETHAL_COST,
            Occupancy::Unknown => UNKNOWN_COST,
        }
    }
}

/// Nav2's static layer (`trinary_costmap: false`, `lethal_threshold` 100, unknown tracked):
/// the cost of an OccupancyGrid value.
pub fn cost_of_ros_value(value: i8) -> u8 {
    let v = value as u8;
    if v == 255 {
        UNKNOWN_COST
    } else if v >= 100 {
        LETHAL_COST
    } else {
        // `scale * LETHAL_OBSTACLE` converted to unsigned char: truncation.
        (f64::from(v) / 100.0 * f64::from(LETHAL_COST)) as u8
    }
}

/// Nav2's inflation decay: the cost at `distance_m` from the nearest obstacle cell centre
/// (`computeCost`): 254 on the obstacle, 253 within the inscribed radius, beyond it
/// `⌊252 · exp(−k (d − r_inscribed))⌋`.
pub fn inflation_cost(distance_m: f64, inscribed_radius_m: f64, cost_scaling_factor: f64) -> u8 {
    if distance_m <= 0.0 {
        LETHAL_COST
    } else if distance_m <= inscribed_radius_m {
        INSCRIBED_COST
    } else {
        let factor = (-cost_scaling_factor * (distance_m - inscribed_radius_m)).exp();
        (f64::from(MAX_TRAVERSABLE_COST) * factor) as u8
    }
}

impl OccupancyMap {
    /// A map from Nav2 costs given row by row from the south-west corner
    /// (`costs[row·width + col]`): 0..=252 traversable at that cost, 253 inscribed and 254
    /// lethal (both occupied), 255 unknown (an obstacle unless
    /// [`Self::set_unknown_is_occupied`] says otherwise).
    pub fn from_costs(
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: super::Origin,
        costs: Vec<u8>,
    ) -> Result<Self, MapError> {
        Self::from_costs_cancellable(width, height, resolution_m, origin, costs, Cancel::NEVER)
    }

    /// As [`Self::from_costs`], each pass over the cells polling `cancel` once a row
    /// (cancelled: [`MapError::Cancelled`] about `<costs>`).
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_lattice::cancel::Cancel;
    /// use usv_lattice::map::{MapError, OccupancyMap, Origin};
    /// let raised = AtomicBool::new(true);
    /// let cancel = Cancel::new(Some(&raised));
    /// let r = OccupancyMap::from_costs_cancellable(2, 1, 1.0, Origin::default(), vec![0, 254], cancel);
    /// assert!(matches!(r, Err(MapError::Cancelled { .. })));
    /// ```
    pub fn from_costs_cancellable(
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: super::Origin,
        costs: Vec<u8>,
        cancel: Cancel<'_>,
    ) -> Result<Self, MapError> {
        let here = Path::new("<costs>");
        super::check_resolution(here, resolution_m)?;
        super::check_origin(here, origin)?;
        if width as u64 * height as u64 != costs.len() as u64 {
            return Err(MapError::CellCount {
                width,
                height,
                len: costs.len(),
            });
        }
        let cancelled = |_| MapError::Cancelled {
            path: here.to_path_buf(),
        };
        let cells = map_rows(&costs, width as usize, cancel, |_, &c| {
            Occupancy::of_cost(c)
        })
        .map_err(cancelled)?;
        let layers = (cells, None);
        let mut map =
            Self::build_cancellable(width, height, resolution_m, origin, layers, true, cancel)
                .map_err(cancelled)?;
        map.costs = Some(costs);
        Ok(map)
    }

    /// Gives the map the costs of its ROS values (scale and raw maps, see the
    /// [`OccupancyMap::costs`]) and the classes of those costs.
    /// Each pass over the cells polls `cancel` once a row.
    pub(super) fn costs_from_ros_values_cancellable(
        &mut self,
        cancel: Cancel<'_>,
    ) -> Result<(), Cancelled> {
        let Some(values) = &self.values else {
            return Ok(());
        };
        let costs = map_rows(values, self.width as usize, cancel, |_, &v| {
            cost_of_ros_value(v)
        })?;
        self.set_cost_layer_cancellable(costs, cancel)
    }

    fn set_cost_layer_cancellable(
        &mut self,
        costs: Vec<u8>,
        cancel: Cancel<'_>,
    ) -> Result<(), Cancelled> {
        self.cells = map_rows(&costs, self.width as usize, cancel, |_, &c| {
            Occupancy::of_cost(c)
        })?;
        self.costs = Some(costs);
        self.rebuild_blocked_cancellable(cancel)
    }

    /// The cost of a cell (see [`OccupancyMap::costs`]), `None` outside the map.
    #[inline]
    pub fn cost(&self, col: i32, row: i32) -> Option<u8> {
        let i = self.index(col, row)?;
        Some(match &self.costs {
            Some(c) => c[i],
            None => self.cells[i].cost(),
        })
    }

    /// All cell costs, row-major from the south-west corner, with Nav2 `costmap_2d`
    /// semantics: 0..=252 traversable at that cost, 253 inscribed and 254 lethal (occupied),
    /// 255 unknown. A map without a cost layer costs 0 where free, 254 where occupied, 255
    /// where unknown; ROS scale and raw maps cost what Nav2's static layer makes of their
    /// values ([`cost_of_ros_value`]).
    pub fn costs(&self) -> Vec<u8> {
        match &self.costs {
            Some(c) => c.clone(),
            None => self.cells.iter().map(|c| c.cost()).collect(),
        }
    }

    /// Whether the map has a cost layer (its costs were given, not derived from classes).
    pub fn has_cost_layer(&self) -> bool {
        self.costs.is_some()
    }

    /// Whether some cell the planner may enter costs more than 0: only such maps price
    /// edges by cell cost (a binary map plans exactly as without costs).
    pub fn is_graded(&self) -> bool {
        self.costs.as_ref().is_some_and(|c| {
            c.iter()
                .zip(&self.blocked)
                .any(|(&c, &b)| b == 0 && (1..=MAX_TRAVERSABLE_COST).contains(&c))
        })
    }

    /// The planner's traversal cost bytes: a free cell's cost (0..=252; an unknown cell
    /// that counts as free costs 0), 255 where the planner must not go.
    pub fn traversal_costs(&self) -> Vec<u8> {
        crate::cancel::never(self.traversal_costs_cancellable(Cancel::NEVER))
    }

    /// As [`Self::traversal_costs`], polling `cancel` once a row.
    pub fn traversal_costs_cancellable(&self, cancel: Cancel<'_>) -> Result<Vec<u8>, Cancelled> {
        map_rows(&self.blocked, self.width as usize, cancel, |i, &b| {
            if b != 0 {
                UNKNOWN_COST
            } else {
                match &self.costs {
                    Some(c) if c[i] <= MAX_TRAVERSABLE_COST => c[i],
                    _ => 0,
                }
            }
        })
    }

    /// Lays a cost image over the map: an 8-bit image of the map's size whose grey level is
    /// each cell's cost (image row 0 north, as the occupancy image). The occupancy decides
    /// the class: a free cell takes the image's cost (so a level ≥ 253 blocks it), an
    /// occupied one is 253 where the image says 253 and 254 otherwise, an unknown one stays
    /// 255. What [`Self::save_ros_yaml`] writes reads back to the same costs.
    pub fn with_cost_image_bytes(
        mut self,
        bytes: &[u8],
        name: &Path,
        options: &LoadOptions,
    ) -> Result<Self, MapError> {
        let raw = Interpretation {
            negate: false,
            occupied_thresh: 1.0,
            free_thresh: 0.0,
            mode: MapMode::Raw,
        };
        let decoded = image::decode(bytes, name, &raw, options)?;
        super::cancelled_in(name, options.cancel)?;
        if decoded.width != self.width || decoded.height != self.height {
            return Err(MapError::CostImageSize {
                path: name.to_path_buf(),
                width: decoded.width,
                height: decoded.height,
                map_width: self.width,
                map_height: self.height,
            });
        }
        let layer = decoded.values.unwrap_or_default();
        let cancelled = |_: Cancelled| MapError::Cancelled {
            path: name.to_path_buf(),
        };
        let width = self.width as usize;
        let costs = map_rows(&self.cells, width, options.cancel, |i, class| {
            match (class, layer.get(i).map(|&v| v as u8)) {
                (_, None) => UNKNOWN_COST,
                (Occupancy::Free, Some(v)) => v,
                (Occupancy::Occupied, Some(INSCRIBED_COST)) => INSCRIBED_COST,
                (Occupancy::Occupied, _) => LETHAL_COST,
                (Occupancy::Unknown, _) => UNKNOWN_COST,
            }
        })
        .map_err(cancelled)?;
        self.set_cost_layer_cancellable(costs, options.cancel)
            .map_err(cancelled)?;
        Ok(self)
    }

    /// As [`Self::with_cost_image_bytes`], reading the image file.
    pub fn with_cost_image(
        self,
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Self, MapError> {
        let path = path.as_ref();
        let bytes =
            super::read_capped_cancellable(path, super::MAX_IMAGE_FILE_BYTES, options.cancel)?;
        self.with_cost_image_bytes(&bytes, path, options)
    }

    /// A copy whose cost layer holds Nav2's inflation (its inflation layer's `computeCost`
    /// over the blocked cells, as [`inflation_cost`]): 253 within `inscribed_radius_m` of a
    /// blocked cell centre, `⌊252 · exp(−k (d − r))⌋` out to `inflation_radius_m`, each cell
    /// keeping the larger of its own cost and the inflation's. Distances are between cell
    /// centres; only obstacles inside the map inflate.
    pub fn inflate_costs(
        &self,
        inscribed_radius_m: f64,
        inflation_radius_m: f64,
        cost_scaling_factor: f64,
    ) -> Result<OccupancyMap, MapError> {
        let radii = (inscribed_radius_m, inflation_radius_m);
        self.inflate_costs_cancellable(radii, cost_scaling_factor, Cancel::NEVER)
    }

    /// As [`Self::inflate_costs`] (`(inscribed, inflation)` radii), polling `cancel` once a
    /// row of each pass (cancelled: [`MapError::Cancelled`] about `<inflation>`).
    pub fn inflate_costs_cancellable(
        &self,
        (inscribed_radius_m, inflation_radius_m): (f64, f64),
        cost_scaling_factor: f64,
        cancel: Cancel<'_>,
    ) -> Result<OccupancyMap, MapError> {
        let cancelled = |_| MapError::Cancelled {
            path: Path::new("<inflation>").to_path_buf(),
        };
        for (name, v) in [
            ("inscribed_radius", inscribed_radius_m),
            ("inflation_radius", inflation_radius_m),
            ("cost_scaling_factor", cost_scaling_factor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(MapError::BadInflation { name, value: v });
            }
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let d2 = distance::squared_distance_cells_cancellable(
            &self.blocked,
            w,
            h,
            super::Outside::Free,
            cancel,
        )
        .map_err(cancelled)?;
        let mut costs = self.costs();
        for (i, &d) in d2.iter().enumerate() {
            if i % w.max(1) == 0 {
                cancel.check().map_err(cancelled)?;
            }
            if d == distance::INF_SQ || self.blocked[i] != 0 {
                continue;
            }
            let dist = (d as f64).sqrt() * self.resolution;
            if dist > inflation_radius_m {
                continue;
            }
            let c = inflation_cost(dist, inscribed_radius_m, cost_scaling_factor);
            costs[i] = costs[i].max(c);
        }
        let mut out = self.clone();
        out.set_cost_layer_cancellable(costs, cancel)
            .map_err(cancelled)?;
        Ok(out)
    }
}

//! Inflation that guarantees a clearance: after [`OccupancyMap::inflate_clearance`]`(m)`,
//! any shape that lies in free cells keeps at least `m` metres from every blocked cell's
//! square. [`OccupancyMap::inflate`] compares cell centres (as ROS costmaps do), which lets
//! a shape reaching into a free cell's corner come up to `r·√2` closer than the margin.

use super::distance::{INF_SQ, squared_cells};
use super::{Occupancy, OccupancyMap};
use crate::cancel::{Cancel, Cancelled};

impl OccupancyMap {
    /// Blocks every free cell whose square comes within `margin_m` of a blocked cell's
    /// square. The distance between the squares of cells `dx, dy` apart (in cells) is
    /// `r·hypot(max(|dx|−1, 0), max(|dy|−1, 0))`, which is the centre distance from the
    /// cell to the blocked cells grown by one cell all round (the 3 × 3 dilation): one
    /// exact distance transform of the dilated map gives it for every cell. A margin that
    /// is not positive (or NaN) changes nothing.
    ///
    /// ```
    /// use usv_lattice::map::{Occupancy, OccupancyMap, Origin};
    /// let mut cells = vec![Occupancy::Free; 100];
    /// cells[5 * 10 + 5] = Occupancy::Occupied;
    /// let map = OccupancyMap::from_cells(10, 10, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
    /// let grown = map.inflate_clearance(1.5);
    /// // Squares 1 m apart (two cells off, straight) are blocked; √2 m apart (diagonal) too;
    /// // squares 2 m apart stay free.
    /// assert!(grown.occupied(7, 5) && grown.occupied(7, 7) && !grown.occupied(8, 5));
    /// ```
    pub fn inflate_clearance(&self, margin_m: f64) -> OccupancyMap {
        crate::cancel::never(self.inflate_clearance_cancellable(margin_m, Cancel::NEVER))
    }

    /// As [`Self::inflate_clearance`], stopping with [`Cancelled`] once `cancel` is raised
    /// (polled once per row).
    pub fn inflate_clearance_cancellable(
        &self,
        margin_m: f64,
        cancel: Cancel<'_>,
    ) -> Result<OccupancyMap, Cancelled> {
        let mut out = self.clone();
        if margin_m.is_nan() || margin_m <= 0.0 {
            return Ok(out);
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let mut dilated = vec![0u8; w * h];
        for row in 0..h {
            cancel.check()?;
            for col in 0..w {
                if self.blocked[row * w + col] == 0 {
                    continue;
                }
                for r in row.saturating_sub(1)..(row + 2).min(h) {
                    for c in col.saturating_sub(1)..(col + 2).min(w) {
                        dilated[r * w + c] = 1;
                    }
                }
            }
        }
        let limit = margin_m / self.resolution;
        let limit2 = limit * limit;
        let d2 = squared_cells(&dilated, w, h, cancel)?;
        out.occupy_where(&d2, |d| (d as f64) < limit2, cancel)?;
        Ok(out)
    }

    /// A copy in which every cell whose centre lies within `margin_m` (inclusive) of a
    /// blocked cell centre is occupied. Only obstacles inside the map inflate; a margin that
    /// is ≤ 0 or NaN leaves the map as it is.
    pub fn inflate(&self, margin_m: f64) -> OccupancyMap {
        crate::cancel::never(self.inflate_cancellable(margin_m, Cancel::NEVER))
    }

    /// As [`Self::inflate`], stopping with [`Cancelled`] once
    /// `cancel` is raised (polled once a row of each pass).
    pub fn inflate_cancellable(
        &self,
        margin_m: f64,
        cancel: Cancel<'_>,
    ) -> Result<OccupancyMap, Cancelled> {
        let mut out = self.clone();
        if margin_m.is_nan() || margin_m <= 0.0 {
            return Ok(out);
        }
        let limit = margin_m / self.resolution;
        let limit2 = limit * limit;
        let (w, h) = (self.width as usize, self.height as usize);
        let d2 = super::distance::squared_distance_cells_cancellable(
            &self.blocked,
            w,
            h,
            super::Outside::Free,
            cancel,
        )?;
        out.occupy_where(&d2, |d| (d as f64) <= limit2, cancel)?;
        Ok(out)
    }

    /// Occupies every free cell whose squared distance `d2` (in cells², [`INF_SQ`] for
    /// none) passes `near` (polled once a row).
    fn occupy_where(
        &mut self,
        d2: &[u64],
        near: impl Fn(u64) -> bool,
        cancel: Cancel<'_>,
    ) -> Result<(), Cancelled> {
        let w = (self.width as usize).max(1);
        for (i, &d) in d2.iter().enumerate() {
            if i % w == 0 {
                cancel.check()?;
            }
            if d != INF_SQ && near(d) && self.blocked[i] == 0 {
                self.cells[i] = Occupancy::Occupied;
                self.blocked[i] = 1;
                if let Some(v) = &mut self.values {
                    v[i] = 100;
                }
                if let Some(c) = &mut self.costs {
                    c[i] = super::LETHAL_COST;
                }
            }
        }
        Ok(())
    }
}

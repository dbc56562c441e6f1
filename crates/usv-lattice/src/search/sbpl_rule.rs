//! SBPL's action test for a polygon robot (`EnvironmentNAVXYTHETALAT::GetActionCost`), as a
//! collision and pricing mode of the search: [`SbplCollision`] states it per primitive, the
//! lattice compiles it ([`SbplEdgeRule`]) and evaluates every edge with it.
//!
//! SBPL, for an action from cell `s` to cell `t` with centre cells `C` (`interm3DcellsV`)
//! and footprint cells `F` (`intersectingcellsV`), on the grid values `G`:
//!
//! ```text
//! s, t in the map, G[s] < obsthresh, G[t] < obsthresh, G[t] < cost_inscribed_thresh
//! every c in C in the map; m = max G[C]; m < cost_inscribed_thresh
//! if m >= cost_possibly_circumscribed_thresh:
//!     every f in F in the map and G[f] < obsthresh
//! cost = action cost × (max(m, G[s], G[t]) + 1)
//! ```
//!
//! So the price and the inscribed test read the centre cells only, and the footprint is
//! checked only where the centre cells reach the circumscribed threshold (SBPL trusts the
//! map's inflation elsewhere). The edge's swath is `C`: the 2D heuristic and the early-outs
//! work on it as for a point robot, which keeps the heuristic admissible (a blocked centre
//! cell blocks every action over it; the cheapest multiplier is 1).

use std::sync::Arc;

use super::error::SearchError;
use super::obstacles::{BLOCKED, Obstacles};
use super::swath_check::{bbox_of, reach_of};

/// SBPL's collision rule for a primitive set read from an `.mprim` with a polygon footprint:
/// the environment's thresholds (in map cell costs: the map must keep every grid value below
/// `max(obstacle, inscribed)` as its cost, see
/// [`crate::format::SbplEnvironment::cost_map`]) and, per primitive in set order, its centre
/// and footprint cells relative to its start cell. A search under SBPL's cost rule
/// ([`super::SbplCost::collision`]) tests and prices edges with it (see the module doc);
/// other cost models keep the primitives' swaths.
///
/// ```
/// use usv_lattice::search::SbplCollision;
/// let rule = SbplCollision {
///     obstacle_cost: 10,
///     inscribed_cost: 8,
///     circumscribed_cost: 5,
///     centre_cells: vec![vec![[0, 0], [1, 0]]],
///     footprint_cells: vec![vec![[2, 0], [2, 1]]],
/// };
/// assert!(rule.validate(1).is_ok() && rule.validate(2).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SbplCollision {
    /// `obsthresh`: the source and target cells, and the footprint cells when checked, must
    /// cost less.
    pub obstacle_cost: i32,
    /// `cost_inscribed_thresh`: the centre cells and the target cell must cost less.
    pub inscribed_cost: i32,
    /// `cost_possibly_circumscribed_thresh`: the footprint cells are checked when the
    /// centre cells' highest cost reaches it.
    pub circumscribed_cost: i32,
    /// Per primitive: the centre cells (`interm3DcellsV`).
    pub centre_cells: Vec<Vec<[i32; 2]>>,
    /// Per primitive: the footprint cells over the motion, less those at its first pose
    /// (`intersectingcellsV`).
    pub footprint_cells: Vec<Vec<[i32; 2]>>,
}

impl SbplCollision {
    /// Checks that it holds one centre and one footprint cell list per primitive of a set
    /// of `primitives`, and that every offset fits the search's 16 bits.
    pub fn validate(&self, primitives: usize) -> Result<(), SearchError> {
        if self.centre_cells.len() != primitives || self.footprint_cells.len() != primitives {
            return Err(SearchError::InvalidSet(format!(
                "SBPL collision rule for {} and {} primitives, the set has {primitives}",
                self.centre_cells.len(),
                self.footprint_cells.len()
            )));
        }
        for (i, cells) in self
            .centre_cells
            .iter()
            .chain(&self.footprint_cells)
            .enumerate()
        {
            if cells.iter().flatten().any(|&v| i16::try_from(v).is_err()) {
                return Err(SearchError::InvalidSet(format!(
                    "SBPL collision rule, primitive {}: an offset does not fit in 16 bits",
                    i % primitives.max(1)
                )));
            }
        }
        Ok(())
    }
}

/// A primitive's footprint cells as the lattice stores them.
#[derive(Debug, Clone, PartialEq)]
struct FootprintCells {
    /// A range (offset, length) of [`SbplEdgeRule::cells`].
    cells: (u32, u32),
    /// `[min dx, min dy, max dx, max dy]` (the origin included).
    bbox: [i32; 4],
    /// Largest distance of a cell from the start cell, padded as an edge's reach.
    reach: f64,
}

/// [`SbplCollision`] compiled for the search.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SbplEdgeRule {
    obstacle: i32,
    inscribed: i32,
    circumscribed: i32,
    cells: Vec<[i16; 2]>,
    per_primitive: Vec<FootprintCells>,
}

/// Cell offsets, sorted, as the search stores them.
type Cells = Vec<[i16; 2]>;

fn to_i16(cells: &[[i32; 2]]) -> Cells {
    // Checked by `SbplCollision::validate`.
    let mut v: Cells = cells.iter().map(|&[x, y]| [x as i16, y as i16]).collect();
    v.sort_unstable();
    v.dedup();
    v
}

impl SbplEdgeRule {
    /// Compiles `rule` for a set of `primitives`; also returns each primitive's centre
    /// cells, sorted (the edges' swaths).
    pub(crate) fn new(
        rule: &Arc<SbplCollision>,
        primitives: usize,
    ) -> Result<(Self, Vec<Cells>), SearchError> {
        rule.validate(primitives)?;
        let mut cells = Vec::new();
        let mut per_primitive = Vec::with_capacity(primitives);
        for f in &rule.footprint_cells {
            let f = to_i16(f);
            per_primitive.push(FootprintCells {
                cells: (cells.len() as u32, f.len() as u32),
                bbox: bbox_of(&f, [0, 0]),
                reach: reach_of(&f),
            });
            cells.extend(f);
        }
        let centres = rule.centre_cells.iter().map(|c| to_i16(c)).collect();
        Ok((
            Self {
                obstacle: rule.obstacle_cost,
                inscribed: rule.inscribed_cost,
                circumscribed: rule.circumscribed_cost,
                cells,
                per_primitive,
            },
            centres,
        ))
    }

    /// The largest reach of a primitive's footprint cells (compared with cost clearances).
    pub(crate) fn max_reach(&self) -> f64 {
        self.per_primitive
            .iter()
            .map(|f| f.reach)
            .fold(0.0, f64::max)
    }

    /// A map cell cost at or above `threshold` (or blocked, whatever the threshold).
    #[inline(always)]
    fn fails(c: u8, threshold: i32) -> bool {
        c == BLOCKED || i32::from(c) >= threshold
    }

    /// SBPL's test and price of an edge from `(col, row)` to `(col + dx, row + dy)` over
    /// `primitive`, given `centre_max`, the highest cost of its centre cells (its swath;
    /// [`BLOCKED`] if one is blocked): the highest cost of the centre, source and target
    /// cells, or [`BLOCKED`] where SBPL refuses the action. `cost_clearance` is the source
    /// cell's cost clearance (0 to read every cell). The centre cells and both end cells lie
    /// inside the map (the search checks the edge's bounding box).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn cost<O: Obstacles>(
        &self,
        obstacles: &O,
        col: i32,
        row: i32,
        (dx, dy): (i32, i32),
        primitive: u32,
        centre_max: u8,
        cost_clearance: f64,
    ) -> u8 {
        let s = obstacles.cell_cost(col, row);
        let t = obstacles.cell_cost(col + dx, row + dy);
        if Self::fails(s, self.obstacle)
            || Self::fails(t, self.obstacle)
            || Self::fails(t, self.inscribed)
            || Self::fails(centre_max, self.inscribed)
        {
            return BLOCKED;
        }
        if i32::from(centre_max) >= self.circumscribed {
            let f = &self.per_primitive[primitive as usize];
            let [x0, y0, x1, y1] = f.bbox;
            let inside = col + x0 >= 0
                && row + y0 >= 0
                && col + x1 < obstacles.width()
                && row + y1 < obstacles.height();
            // Within the cost clearance every cell is free of cost: below any threshold ≥ 1
            // (a threshold ≤ 0 has refused the source cell above).
            if !(inside && cost_clearance > f.reach) {
                let cells = &self.cells[f.cells.0 as usize..(f.cells.0 + f.cells.1) as usize];
                let blocked = if inside {
                    Self::fails(obstacles.cells_max_cost(col, row, cells), self.obstacle)
                } else {
                    cells.iter().any(|&[x, y]| {
                        let (c, r) = (col + i32::from(x), row + i32::from(y));
                        !obstacles.in_map(c, r)
                            || Self::fails(obstacles.cell_cost(c, r), self.obstacle)
                    })
                };
                if blocked {
                    return BLOCKED;
                }
            }
        }
        centre_max.max(s).max(t)
    }
}

//! The checks of a query's start and goal against the map, shared by the lattice search
//! and any other planner on the same map (the potential field): on the map, and free.

use super::error::SearchError;
use super::obstacles::Obstacles;

/// Which end of a query a cell belongs to (it names the error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

impl Endpoint {
    /// This end off a map of `width` × `height` cells at `cell`.
    pub fn off_map(self, cell: [i64; 2], width: i32, height: i32) -> SearchError {
        match self {
            Endpoint::Start => SearchError::StartOffMap {
                cell,
                width,
                height,
            },
            Endpoint::Goal => SearchError::GoalOffMap {
                cell,
                width,
                height,
            },
        }
    }

    /// This end in collision, at `cell`.
    pub fn in_collision(self, cell: [i32; 2]) -> SearchError {
        match self {
            Endpoint::Start => SearchError::StartInCollision { cell },
            Endpoint::Goal => SearchError::GoalInCollision { cell },
        }
    }
}

/// `cell` lies inside the map, else [`SearchError::StartOffMap`] / [`SearchError::GoalOffMap`].
///
/// ```
/// use usv_lattice::search::{check_on_map, Endpoint, GridObstacles, SearchError};
/// let grid = GridObstacles::empty(4, 4, 1.0);
/// assert!(check_on_map(&grid, Endpoint::Start, [3, 3]).is_ok());
/// assert!(matches!(check_on_map(&grid, Endpoint::Goal, [4, 0]), Err(SearchError::GoalOffMap { .. })));
/// ```
pub fn check_on_map<O: Obstacles + ?Sized>(
    obstacles: &O,
    end: Endpoint,
    cell: [i64; 2],
) -> Result<(), SearchError> {
    let inside = cell[0] >= 0
        && cell[1] >= 0
        && cell[0] < i64::from(obstacles.width())
        && cell[1] < i64::from(obstacles.height());
    if inside {
        return Ok(());
    }
    Err(end.off_map(cell, obstacles.width(), obstacles.height()))
}

/// The cells `footprint` (offsets; `&[[0, 0]]` for a point) covers at `cell` are free, else
/// [`SearchError::StartInCollision`] / [`SearchError::GoalInCollision`] with the first
/// occupied one.
///
/// ```
/// use usv_lattice::search::{check_free, Endpoint, GridObstacles, SearchError};
/// let mut cells = vec![false; 16];
/// cells[5] = true; // (1, 1)
/// let grid = GridObstacles::new(4, 4, 1.0, cells);
/// assert!(check_free(&grid, Endpoint::Start, [0, 0], &[[0, 0]]).is_ok());
/// assert_eq!(check_free(&grid, Endpoint::Start, [0, 0], &[[0, 0], [1, 1]]),
///     Err(SearchError::StartInCollision { cell: [1, 1] }));
/// ```
pub fn check_free<O: Obstacles + ?Sized>(
    obstacles: &O,
    end: Endpoint,
    cell: [i32; 2],
    footprint: &[[i16; 2]],
) -> Result<(), SearchError> {
    let hit = footprint.iter().find_map(|&[dx, dy]| {
        let c = [cell[0] + i32::from(dx), cell[1] + i32::from(dy)];
        obstacles.occupied(c[0], c[1]).then_some(c)
    });
    hit.map_or(Ok(()), |cell| Err(end.in_collision(cell)))
}

//! SBPL environment files (`.cfg` of `EnvironmentNAVXYTHETALAT`), read and written.
//!
//! ```text
//! discretization(cells): 40 30
//! NumThetaDirs: 16                          (optional; SBPL's default is 16)
//! obsthresh: 1
//! cost_inscribed_thresh: 1
//! cost_possibly_circumscribed_thresh: 0
//! cellsize(meters): 0.025
//! nominalvel(mpersecs): 1.0
//! timetoturn45degsinplace(secs): 2.0
//! start(meters,rads): 0.11 0.11 0
//! end(meters,rads): 0.5 0.6 1.57
//! environment:
//! 0 0 1 ...                                 (height rows of width values; row 0 is y = 0)
//! ```
//!
//! Reading follows SBPL's `ReadConfiguration` token by token, the same keys in the same
//! order, with line numbers in errors; where SBPL's `atoi` would silently take `12abc` as 12
//! or wrap a value above 255, this reader refuses it. Start and goal cells are SBPL's
//! (`CONTXY2DISC`, `ContTheta2Disc`); [`SbplEnvironment::cost_map`] gives the grid as a cost
//! map for the search (see there for what becomes an obstacle).

use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::Path;

use super::FormatError;
use super::tokens::Tokens;
use crate::cancel::Cancel;
use crate::map::{LETHAL_COST, LoadOptions, MAX_TRAVERSABLE_COST, MapError, OccupancyMap, Origin};

const FORMAT: &str = "SBPL .cfg";

/// Largest `.cfg` file read, bytes (a 20 000 × 20 000 grid of one-digit values is 800 MB).
pub const MAX_CFG_BYTES: u64 = 1 << 30;

/// SBPL's default heading count (`NAVXYTHETALAT_THETADIRS`).
pub const DEFAULT_THETA_DIRS: usize = 16;

/// An SBPL xytheta environment, as its file states it.
#[derive(Debug, Clone, PartialEq)]
pub struct SbplEnvironment {
    /// `discretization(cells)`: cells along x.
    pub width: u32,
    /// `discretization(cells)`: cells along y.
    pub height: u32,
    /// `NumThetaDirs` (16 when the file leaves it out).
    pub num_theta_dirs: usize,
    /// Whether the file states `NumThetaDirs` (written back only then).
    pub states_theta_dirs: bool,
    /// `obsthresh`: a cell at or above it is an obstacle for the footprint.
    pub obsthresh: i32,
    /// `cost_inscribed_thresh`: a cell at or above it cannot hold the robot's centre.
    pub cost_inscribed_thresh: i32,
    /// `cost_possibly_circumscribed_thresh`: SBPL checks the footprint's cells only on
    /// actions whose centre cells cost at least this.
    pub cost_possibly_circumscribed_thresh: i32,
    /// `cellsize(meters)`.
    pub cellsize_m: f64,
    /// `nominalvel(mpersecs)`: the speed SBPL prices straight motion with.
    pub nominal_speed_m_s: f64,
    /// `timetoturn45degsinplace(secs)`.
    pub time_to_turn_45_deg_s: f64,
    /// `start(meters,rads)`: x, y, θ as written.
    pub start: [f64; 3],
    /// `end(meters,rads)`: x, y, θ as written.
    pub goal: [f64; 3],
    /// The grid, `cells[y · width + x]` (file order: row 0 is y = 0).
    pub cells: Vec<u8>,
}

/// SBPL's `CONTXY2DISC`: the cell of a coordinate (note `(int)` truncation, so a negative
/// whole multiple of the cell lands one cell lower, as in SBPL).
pub fn sbpl_cell_of(x_m: f64, cellsize_m: f64) -> i64 {
    let q = x_m / cellsize_m;
    if x_m >= 0.0 { q as i64 } else { q as i64 - 1 }
}

/// SBPL's `ContTheta2Disc` for `n` uniform headings: the bin of `theta`.
pub fn sbpl_heading_bin(theta: f64, n: usize) -> usize {
    let bin = TAU / n as f64;
    let t = (theta + bin / 2.0).rem_euclid(TAU);
    ((t / TAU * n as f64) as usize).min(n - 1)
}

/// A lattice state of the file: cell and heading bin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SbplCell {
    /// Column (x).
    pub x: u32,
    /// Row (y).
    pub y: u32,
    /// Heading bin, `0..NumThetaDirs`.
    pub theta: usize,
}

impl SbplEnvironment {
    /// The start state, as SBPL discretises it.
    pub fn start_cell(&self) -> SbplCell {
        self.cell_of(self.start)
    }

    /// The goal state, as SBPL discretises it.
    pub fn goal_cell(&self) -> SbplCell {
        self.cell_of(self.goal)
    }

    fn cell_of(&self, [x, y, theta]: [f64; 3]) -> SbplCell {
        // Checked in range when read.
        SbplCell {
            x: sbpl_cell_of(x, self.cellsize_m) as u32,
            y: sbpl_cell_of(y, self.cellsize_m) as u32,
            theta: sbpl_heading_bin(theta, self.num_theta_dirs),
        }
    }

    /// The value from which a cell is lethal in [`Self::cost_map`]: for a set tested by
    /// swaths (a point robot: its centre cells) `min(obsthresh, cost_inscribed_thresh)`; for
    /// one tested by SBPL's rule (`sbpl_rule`: a polygon, see
    /// [`crate::format::apply_sbpl_rule`]) `max(obsthresh, cost_inscribed_thresh)`, a cell
    /// that fails both of SBPL's tests — the cells below it keep their values, which the rule
    /// ([`crate::search::SbplCollision`]) compares with each threshold.
    pub fn blocking_value(&self, sbpl_rule: bool) -> i32 {
        if sbpl_rule {
            self.obsthresh.max(self.cost_inscribed_thresh)
        } else {
            self.obsthresh.min(self.cost_inscribed_thresh)
        }
    }

    /// The grid as a cost map (origin (0, 0), cell (x, y) centred on ((x + ½)·r, (y + ½)·r),
    /// as SBPL's `DISCXY2CONT`): a cell at or above [`Self::blocking_value`] is lethal, any
    /// other keeps its value as its cost (SBPL multiplies an action's cost by the highest
    /// such value + 1). A traversable value above 252 cannot be held by the cost layer
    /// (Nav2 semantics) and is refused.
    pub fn cost_map(&self, sbpl_rule: bool) -> Result<OccupancyMap, FormatError> {
        self.cost_map_cancellable(sbpl_rule, Cancel::NEVER)
    }

    /// As [`Self::cost_map`], polling `cancel` once a row of each pass over the cells
    /// (cancelled: [`FormatError::Cancelled`]).
    pub fn cost_map_cancellable(
        &self,
        sbpl_rule: bool,
        cancel: Cancel<'_>,
    ) -> Result<OccupancyMap, FormatError> {
        let block = self.blocking_value(sbpl_rule);
        let mut costs = Vec::with_capacity(self.cells.len());
        let width = (self.width as usize).max(1);
        for (k, &v) in self.cells.iter().enumerate() {
            if k % width == 0 {
                cancel.check().map_err(|_| FormatError::Cancelled)?;
            }
            if i32::from(v) >= block {
                costs.push(LETHAL_COST);
            } else if v > MAX_TRAVERSABLE_COST {
                return Err(FormatError::Unsupported {
                    format: FORMAT,
                    message: format!(
                        "cell ({}, {}) = {v} is traversable (below {block}) but above 252, \
                         the highest traversable cost usv holds",
                        k % self.width as usize,
                        k / self.width as usize
                    ),
                });
            } else {
                costs.push(v);
            }
        }
        OccupancyMap::from_costs_cancellable(
            self.width,
            self.height,
            self.cellsize_m,
            Origin::new(0.0, 0.0),
            costs,
            cancel,
        )
        .map_err(|e| match e {
            MapError::Cancelled { .. } => FormatError::Cancelled,
            e => FormatError::Invalid {
                format: FORMAT,
                primitive: None,
                message: e.to_string(),
            },
        })
    }
}

/// Parses an SBPL environment file (limits: [`LoadOptions::default`]'s map size).
pub fn read_sbpl_env(text: &str) -> Result<SbplEnvironment, FormatError> {
    read_sbpl_env_cancellable(text, Cancel::NEVER)
}

/// As [`read_sbpl_env`], polling `cancel` once per line of the grid (and per 64 Ki values
/// of a long line): cancelled, [`FormatError::Cancelled`].
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_lattice::cancel::Cancel;
/// use usv_lattice::format::read_sbpl_env_cancellable;
/// let raised = AtomicBool::new(true);
/// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sbpl_env1.cfg")).unwrap();
/// let e = read_sbpl_env_cancellable(&text, Cancel::new(Some(&raised))).unwrap_err();
/// assert!(e.is_cancelled());
/// ```
pub fn read_sbpl_env_cancellable(
    text: &str,
    cancel: Cancel<'_>,
) -> Result<SbplEnvironment, FormatError> {
    cancel.check().map_err(|_| FormatError::Cancelled)?;
    // The header is tokenised; the grid, which may be millions of values, is streamed.
    let (header, grid, grid_line) = match text.find("environment:") {
        Some(at) => {
            let end = at + "environment:".len();
            (&text[..end], &text[end..], text[..end].lines().count())
        }
        None => (text, "", 0),
    };
    let mut t = Tokens::new(FORMAT, header);
    t.key("discretization(cells):")?;
    let limits = LoadOptions::default();
    let (line, width) = t.int::<u32>("discretization width")?;
    let (_, height) = t.int::<u32>("discretization height")?;
    if width == 0
        || height == 0
        || width > limits.max_side
        || height > limits.max_side
        || u64::from(width) * u64::from(height) > limits.max_cells as u64
    {
        return Err(t.err(
            line,
            format!(
                "discretization {width} x {height} is outside 1..={} per side or above {} cells",
                limits.max_side, limits.max_cells
            ),
        ));
    }
    let states_theta_dirs = t.peek() == Some("NumThetaDirs:");
    let num_theta_dirs = if states_theta_dirs {
        t.key("NumThetaDirs:")?;
        let (line, n) = t.int::<usize>("NumThetaDirs")?;
        if !(1..=super::mprim::MAX_ANGLES).contains(&n) {
            return Err(t.err(
                line,
                format!("NumThetaDirs {n} must be 1 to {}", super::mprim::MAX_ANGLES),
            ));
        }
        n
    } else {
        DEFAULT_THETA_DIRS
    };
    let threshold = |t: &mut Tokens, key: &'static str| -> Result<i32, FormatError> {
        t.key(key)?;
        let (line, v) = t.int::<i32>(key.trim_end_matches(':'))?;
        if !(-1..=256).contains(&v) {
            return Err(t.err(line, format!("{key} {v} must be -1 to 256")));
        }
        Ok(v)
    };
    let obsthresh = threshold(&mut t, "obsthresh:")?;
    let cost_inscribed_thresh = threshold(&mut t, "cost_inscribed_thresh:")?;
    let cost_possibly_circumscribed_thresh =
        threshold(&mut t, "cost_possibly_circumscribed_thresh:")?;
    let positive = |t: &mut Tokens, key: &'static str, zero_ok: bool| {
        t.key(key)?;
        let (line, v) = t.float(key.trim_end_matches(':'))?;
        if v < 0.0 || (v == 0.0 && !zero_ok) {
            let bound = if zero_ok { "≥ 0" } else { "> 0" };
            return Err(t.err(line, format!("{key} {v} must be {bound}")));
        }
        Ok(v)
    };
    let cellsize_m = positive(&mut t, "cellsize(meters):", false)?;
    let nominal_speed_m_s = positive(&mut t, "nominalvel(mpersecs):", false)?;
    let time_to_turn_45_deg_s = positive(&mut t, "timetoturn45degsinplace(secs):", true)?;
    let pose = |t: &mut Tokens, key: &'static str| -> Result<[f64; 3], FormatError> {
        t.key(key)?;
        let (line, x) = t.float("x")?;
        let (_, y) = t.float("y")?;
        let (_, theta) = t.float("θ")?;
        let (cx, cy) = (sbpl_cell_of(x, cellsize_m), sbpl_cell_of(y, cellsize_m));
        if !(0..i64::from(width)).contains(&cx) || !(0..i64::from(height)).contains(&cy) {
            return Err(t.err(
                line,
                format!("{key} ({x}, {y}) lies in cell ({cx}, {cy}), outside the {width} x {height} grid"),
            ));
        }
        Ok([x, y, theta])
    };
    let start = pose(&mut t, "start(meters,rads):")?;
    let goal = pose(&mut t, "end(meters,rads):")?;
    t.key("environment:")?;
    if let Some((line, extra)) = t.next_opt() {
        return Err(t.err(line, format!("unexpected `{extra}` before `environment:`")));
    }
    let cells = read_grid(grid, grid_line, (width, height), cancel)?;
    Ok(SbplEnvironment {
        width,
        height,
        num_theta_dirs,
        states_theta_dirs,
        obsthresh,
        cost_inscribed_thresh,
        cost_possibly_circumscribed_thresh,
        cellsize_m,
        nominal_speed_m_s,
        time_to_turn_45_deg_s,
        start,
        goal,
        cells,
    })
}

/// The grid values after `environment:` (`first_line`: the line that key is on).
fn read_grid(
    text: &str,
    first_line: usize,
    (width, height): (u32, u32),
    cancel: Cancel<'_>,
) -> Result<Vec<u8>, FormatError> {
    const VALUES_PER_POLL: usize = 1 << 16;
    let poll = || cancel.check().map_err(|_| FormatError::Cancelled);
    let n = width as usize * height as usize;
    // At least two bytes a value (digit and separator): refuse before allocating.
    if text.len() + 1 < 2 * n {
        return Err(FormatError::Line {
            format: FORMAT,
            line: first_line + text.lines().count().saturating_sub(1),
            primitive: None,
            message: format!("the grid needs {n} values ({width} x {height}); the file ends early"),
        });
    }
    let mut cells = Vec::with_capacity(n);
    let mut line = first_line;
    for (k, l) in text.split('\n').enumerate() {
        if k > 0 {
            line += 1;
        }
        poll()?;
        for tok in l.split_whitespace() {
            let at = cells.len();
            if at % VALUES_PER_POLL == VALUES_PER_POLL - 1 {
                poll()?;
            }
            let bad = |message: String| FormatError::Line {
                format: FORMAT,
                line,
                primitive: None,
                message,
            };
            if at == n {
                return Err(bad(format!(
                    "`{tok}` after the grid's {n} values ({width} x {height})"
                )));
            }
            let v: u8 = tok.parse().map_err(|_| {
                bad(format!(
                    "cell ({}, {}): `{tok}` is not a value 0 to 255",
                    at % width as usize,
                    at / width as usize
                ))
            })?;
            cells.push(v);
        }
    }
    if cells.len() < n {
        return Err(FormatError::Line {
            format: FORMAT,
            line,
            primitive: None,
            message: format!(
                "the grid has {} of its {n} values ({width} x {height})",
                cells.len()
            ),
        });
    }
    Ok(cells)
}

/// Reads an SBPL environment file (at most [`MAX_CFG_BYTES`]).
pub fn read_sbpl_env_file(path: &Path) -> Result<SbplEnvironment, FormatError> {
    read_sbpl_env_file_cancellable(path, Cancel::NEVER)
}

/// As [`read_sbpl_env_file`], polling `cancel` once per MiB read and as
/// [`read_sbpl_env_cancellable`] does (cancelled: [`FormatError::Cancelled`] in the file).
pub fn read_sbpl_env_file_cancellable(
    path: &Path,
    cancel: Cancel<'_>,
) -> Result<SbplEnvironment, FormatError> {
    let text = super::read_text_capped(path, MAX_CFG_BYTES, FORMAT, cancel)?;
    read_sbpl_env_cancellable(&text, cancel).map_err(|e| e.in_file(path))
}

/// Writes an environment in SBPL's format (numbers with Rust's shortest round-trip form, so
/// that reading it back gives the same [`SbplEnvironment`]).
pub fn sbpl_env_to_string(env: &SbplEnvironment) -> String {
    let mut s = String::with_capacity(64 * 8 + 2 * env.cells.len());
    let _ = writeln!(s, "discretization(cells): {} {}", env.width, env.height);
    if env.states_theta_dirs {
        let _ = writeln!(s, "NumThetaDirs: {}", env.num_theta_dirs);
    }
    let _ = writeln!(s, "obsthresh: {}", env.obsthresh);
    let _ = writeln!(s, "cost_inscribed_thresh: {}", env.cost_inscribed_thresh);
    let _ = writeln!(
        s,
        "cost_possibly_circumscribed_thresh: {}",
        env.cost_possibly_circumscribed_thresh
    );
    let _ = writeln!(s, "cellsize(meters): {:?}", env.cellsize_m);
    let _ = writeln!(s, "nominalvel(mpersecs): {:?}", env.nominal_speed_m_s);
    let _ = writeln!(
        s,
        "timetoturn45degsinplace(secs): {:?}",
        env.time_to_turn_45_deg_s
    );
    let [x, y, th] = env.start;
    let _ = writeln!(s, "start(meters,rads): {x:?} {y:?} {th:?}");
    let [x, y, th] = env.goal;
    let _ = writeln!(s, "end(meters,rads): {x:?} {y:?} {th:?}");
    s.push_str("environment:\n");
    for row in env.cells.chunks(env.width as usize) {
        for (k, v) in row.iter().enumerate() {
            if k > 0 {
                s.push(' ');
            }
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const ENV: &str = "discretization(cells): 4 3\nobsthresh: 1\ncost_inscribed_thresh: 1\n\
        cost_possibly_circumscribed_thresh: 0\ncellsize(meters): 0.025\nnominalvel(mpersecs): 1.0\n\
        timetoturn45degsinplace(secs): 2.0\nstart(meters,rads): 0.01 0.03 0\n\
        end(meters,rads): 0.09 0.06 1.5708\nenvironment:\n0 0 0 0\n0 1 1 0\n0 0 0 0\n";

    #[test]
    fn reads_the_header_the_grid_and_the_cells_of_start_and_goal() {
        let env = read_sbpl_env(ENV).unwrap();
        assert_eq!((env.width, env.height, env.num_theta_dirs), (4, 3, 16));
        assert_eq!(env.cells[4 + 1], 1);
        assert_eq!(
            env.start_cell(),
            SbplCell {
                x: 0,
                y: 1,
                theta: 0
            }
        );
        assert_eq!(
            env.goal_cell(),
            SbplCell {
                x: 3,
                y: 2,
                theta: 4
            }
        );
        let back = read_sbpl_env(&sbpl_env_to_string(&env)).unwrap();
        assert_eq!(back, env);
        let map = env.cost_map(false).unwrap();
        assert!(map.occupied(1, 1) && map.occupied(2, 1) && !map.occupied(1, 0));
    }

    #[test]
    fn sbpl_truncates_negative_whole_multiples_one_cell_low() {
        assert_eq!(sbpl_cell_of(0.3, 0.1), 2); // 0.3 / 0.1 = 2.9999999999999996
        assert_eq!(sbpl_cell_of(-0.2, 0.1), -3);
        assert_eq!(sbpl_cell_of(-0.05, 0.1), -1);
    }

    #[test]
    fn refuses_what_sbpl_would_misread() {
        for (bad, says) in [
            (ENV.replace("0 1 1 0", "0 1 300 0"), "not a value 0 to 255"),
            (ENV.replace("0 1 1 0", "0 1 1"), "values"),
            (ENV.replace("0 1 1 0", "0 1 1 0 0"), "after the grid"),
            (
                ENV.replace("0.01 0.03 0", "0.2 0.03 0"),
                "outside the 4 x 3 grid",
            ),
            (ENV.replace("4 3", "0 3"), "discretization"),
            (
                ENV.replace("cellsize(meters): 0.025", "cellsize(meters): -1"),
                "> 0",
            ),
            (
                ENV.replace("obsthresh: 1", "obsthresh 1"),
                "expected `obsthresh:`",
            ),
            (ENV.replace("environment:", ""), "environment:"),
            (
                ENV.replace("obsthresh: 1", "obsthresh: 12abc"),
                "not an integer",
            ),
        ] {
            let e = read_sbpl_env(&bad).unwrap_err().to_string();
            assert!(e.contains(says), "{e} should say {says}");
        }
    }

    #[test]
    fn a_traversable_value_above_252_is_refused_for_the_cost_layer() {
        let env = read_sbpl_env(
            &ENV.replace("obsthresh: 1", "obsthresh: 255")
                .replace("cost_inscribed_thresh: 1", "cost_inscribed_thresh: 255")
                .replace("0 1 1 0", "0 1 253 0"),
        )
        .unwrap();
        assert!(
            env.cost_map(false)
                .unwrap_err()
                .to_string()
                .contains("above 252")
        );
    }
}

//! Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance Transforms of
//! Sampled Functions", 2012): a 1D lower-envelope-of-parabolas pass along every row, then
//! along every column; O(cells). All arithmetic on squared cell distances is in integers
//! (intersections compared by cross-multiplication), so the result is exact.

use super::{OccupancyMap, Origin};
use crate::cancel::{Cancel, Cancelled};

/// Squared distance of a cell with no obstacle anywhere.
pub(crate) const INF_SQ: u64 = u64::MAX;

/// What lies outside the map, for the distance field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Outside {
    /// Only obstacles inside the map count (the default; the planner treats leaving the map
    /// as a collision by itself).
    #[default]
    Free,
    /// The ring of cells just outside the map counts as obstacles too.
    Occupied,
}

/// Metres from every cell centre to the nearest blocked cell centre (0 on blocked cells,
/// `f32::INFINITY` everywhere if nothing is blocked).
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    width: u32,
    height: u32,
    resolution: f64,
    origin: Origin,
    outside: Outside,
    dist_m: Vec<f32>,
    cos_yaw: f64,
    sin_yaw: f64,
}

impl DistanceField {
    /// The distance field of `map`'s blocked cells ([`OccupancyMap::blocked_cells`]).
    pub fn new(map: &OccupancyMap, outside: Outside) -> Self {
        crate::cancel::never(Self::new_cancellable(map, outside, Cancel::NEVER))
    }

    /// As [`Self::new`], stopping with [`Cancelled`] once `cancel` is raised (polled once
    /// per row of each pass).
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_lattice::cancel::{Cancel, Cancelled};
    /// use usv_lattice::map::{DistanceField, Occupancy, OccupancyMap, Origin, Outside};
    /// let map = OccupancyMap::from_cells(2, 2, 1.0, Origin::new(0.0, 0.0), vec![Occupancy::Free; 4]).unwrap();
    /// let raised = AtomicBool::new(true);
    /// let cancelled = DistanceField::new_cancellable(&map, Outside::Free, Cancel::new(Some(&raised)));
    /// assert_eq!(cancelled, Err(Cancelled));
    /// ```
    pub fn new_cancellable(
        map: &OccupancyMap,
        outside: Outside,
        cancel: Cancel<'_>,
    ) -> Result<Self, Cancelled> {
        let (w, h) = (map.width() as usize, map.height() as usize);
        let res = map.resolution();
        // Row by row into the field: the whole map's squared distances as u64 (8 bytes a
        // cell, 512 MB on an 8 km chart at 1 m) are never held at once.
        let mut dist_m = Vec::with_capacity(w * h);
        squared_distance_rows(map.blocked_cells(), w, h, cancel, |row, d2| {
            dist_m.extend(d2.iter().enumerate().map(|(col, &d)| {
                let d = if outside == Outside::Occupied {
                    let ring = (col + 1).min(w - col).min(row + 1).min(h - row) as u64;
                    d.min(ring * ring)
                } else {
                    d
                };
                if d == INF_SQ {
                    f32::INFINITY
                } else {
                    ((d as f64).sqrt() * res) as f32
                }
            }));
        })?;
        Ok(DistanceField {
            width: map.width(),
            height: map.height(),
            resolution: res,
            origin: map.origin(),
            outside,
            dist_m,
            cos_yaw: map.cos_yaw,
            sin_yaw: map.sin_yaw,
        })
    }

    /// Cells across (east).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Cells up (north).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Cell size (m).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The map origin the field was computed for.
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// Whether the ring outside the map counted as obstacles.
    pub fn outside(&self) -> Outside {
        self.outside
    }

    /// All distances in metres, row-major from the south-west corner.
    pub fn values(&self) -> &[f32] {
        &self.dist_m
    }

    /// Metres from the centre of cell (col, row) to the nearest obstacle; 0 outside the map.
    #[inline]
    pub fn distance(&self, col: i32, row: i32) -> f32 {
        if col >= 0 && row >= 0 && (col as u32) < self.width && (row as u32) < self.height {
            self.dist_m[row as usize * self.width as usize + col as usize]
        } else {
            0.0
        }
    }

    /// The distance of the cell containing a map-frame point; 0 outside the map.
    pub fn distance_at_point(&self, x_m: f64, y_m: f64) -> f32 {
        let (dx, dy) = (x_m - self.origin.x_m, y_m - self.origin.y_m);
        let gx = (self.cos_yaw * dx + self.sin_yaw * dy) / self.resolution;
        let gy = (-self.sin_yaw * dx + self.cos_yaw * dy) / self.resolution;
        let (c, r) = (gx.floor(), gy.floor());
        if c >= 0.0 && r >= 0.0 && c < self.width as f64 && r < self.height as f64 {
            self.distance(c as i32, r as i32)
        } else {
            0.0
        }
    }
}

/// As [`squared_distance_cells`], the ring of cells just outside the map counting as blocked
/// too if `outside` says so (the nearest ring cell lies straight across the nearest edge).
pub(crate) fn squared_distance_cells_with(
    blocked: &[u8],
    w: usize,
    h: usize,
    outside: Outside,
) -> Vec<u64> {
    crate::cancel::never(squared_distance_cells_cancellable(
        blocked,
        w,
        h,
        outside,
        Cancel::NEVER,
    ))
}

/// As [`squared_distance_cells_with`], polling `cancel` once per row of each pass.
pub(crate) fn squared_distance_cells_cancellable(
    blocked: &[u8],
    w: usize,
    h: usize,
    outside: Outside,
    cancel: Cancel<'_>,
) -> Result<Vec<u64>, Cancelled> {
    let mut d2 = squared_cells(blocked, w, h, cancel)?;
    if outside == Outside::Occupied {
        for row in 0..h {
            cancel.check()?;
            for col in 0..w {
                let ring = (col + 1).min(w - col).min(row + 1).min(h - row) as u64;
                let i = row * w + col;
                d2[i] = d2[i].min(ring * ring);
            }
        }
    }
    Ok(d2)
}

/// Squared distances, in cells², from each cell centre to the nearest cell with
/// `blocked != 0`; [`INF_SQ`] if there is none.
#[cfg(test)]
pub(crate) fn squared_distance_cells(blocked: &[u8], w: usize, h: usize) -> Vec<u64> {
    crate::cancel::never(squared_cells(blocked, w, h, Cancel::NEVER))
}

/// [`squared_distance_cells`], polling `cancel` once per row of each of its three passes.
pub(crate) fn squared_cells(
    blocked: &[u8],
    w: usize,
    h: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<u64>, Cancelled> {
    let n = w * h;
    let mut g = vec![INF_SQ; n];
    if n == 0 {
        return Ok(g);
    }
    // Columns: 1D distance to the nearest blocked cell above or below (the input is 0 / ∞),
    // by a sweep up and a sweep down, row by row so that memory is read in order.
    let mut seen = vec![usize::MAX; w];
    for row in 0..h {
        cancel.check()?;
        let b = &blocked[row * w..(row + 1) * w];
        let out = &mut g[row * w..(row + 1) * w];
        for col in 0..w {
            if b[col] != 0 {
                seen[col] = row;
            }
            if seen[col] != usize::MAX {
                let d = (row - seen[col]) as u64;
                out[col] = d * d;
            }
        }
    }
    seen.fill(usize::MAX);
    for row in (0..h).rev() {
        cancel.check()?;
        let b = &blocked[row * w..(row + 1) * w];
        let out = &mut g[row * w..(row + 1) * w];
        for col in 0..w {
            if b[col] != 0 {
                seen[col] = row;
            }
            if seen[col] != usize::MAX {
                let d = (seen[col] - row) as u64;
                out[col] = out[col].min(d * d);
            }
        }
    }
    // Rows: lower envelope of parabolas.
    let mut out = vec![0u64; w];
    let mut scratch = Envelope::with_capacity(w);
    for row in g.chunks_exact_mut(w) {
        cancel.check()?;
        scratch.transform(row, &mut out);
        row.copy_from_slice(&out);
    }
    Ok(g)
}

/// The squared distances of [`squared_distance_cells`], handed over one row at a time
/// (`each_row(row, d2)`, rows in order). The column pass runs in bands of rows (about 4 M
/// cells each) so that only one band's 1D distances are held, never the whole map's: a
/// first sweep from the top records, at each band's upper edge, the nearest blocked row
/// above it in every column; the bands then run bottom up, each sweeping up (carrying the
/// nearest blocked row below from the band before) and down (from its recorded edge), and
/// hand their rows to the row pass. Polls `cancel` once per row of each sweep.
pub(crate) fn squared_distance_rows(
    blocked: &[u8],
    w: usize,
    h: usize,
    cancel: Cancel<'_>,
    each_row: impl FnMut(usize, &[u64]),
) -> Result<(), Cancelled> {
    const BAND_CELLS: usize = 1 << 22;
    let band = (BAND_CELLS / w.max(1)).clamp(1, h.max(1));
    squared_distance_bands(blocked, w, h, band, cancel, each_row)
}

/// [`squared_distance_rows`] in bands of `band` rows (≥ 1).
fn squared_distance_bands(
    blocked: &[u8],
    w: usize,
    h: usize,
    band: usize,
    cancel: Cancel<'_>,
    mut each_row: impl FnMut(usize, &[u64]),
) -> Result<(), Cancelled> {
    const NONE: u32 = u32::MAX;
    if w == 0 || h == 0 {
        return Ok(());
    }
    let bands = h.div_ceil(band);
    // Rows fit in u32: a map has at most u32::MAX cells a side.
    let mut above_edge = vec![NONE; bands * w];
    let mut seen = vec![NONE; w];
    for row in (0..h).rev() {
        cancel.check()?;
        if (row + 1) % band == 0 && row + 1 < h {
            // Every row from `row + 1` up is swept: the edge above band `(row + 1) / band − 1`.
            let b = (row + 1) / band - 1;
            above_edge[b * w..(b + 1) * w].copy_from_slice(&seen);
        }
        let b = &blocked[row * w..(row + 1) * w];
        for col in 0..w {
            if b[col] != 0 {
                seen[col] = row as u32;
            }
        }
    }
    let mut g = vec![NONE; band * w];
    let mut below = vec![NONE; w];
    let mut f = vec![0u64; w];
    let mut out = vec![0u64; w];
    let mut scratch = Envelope::with_capacity(w);
    for b in 0..bands {
        let (r0, r1) = (b * band, ((b + 1) * band).min(h));
        for row in r0..r1 {
            cancel.check()?;
            let cells = &blocked[row * w..(row + 1) * w];
            let out = &mut g[(row - r0) * w..(row - r0 + 1) * w];
            for col in 0..w {
                if cells[col] != 0 {
                    below[col] = row as u32;
                }
                out[col] = if below[col] == NONE {
                    NONE
                } else {
                    row as u32 - below[col]
                };
            }
        }
        seen.copy_from_slice(&above_edge[b * w..(b + 1) * w]);
        if r1 == h {
            seen.fill(NONE);
        }
        for row in (r0..r1).rev() {
            cancel.check()?;
            let cells = &blocked[row * w..(row + 1) * w];
            let out = &mut g[(row - r0) * w..(row - r0 + 1) * w];
            for col in 0..w {
                if cells[col] != 0 {
                    seen[col] = row as u32;
                }
                if seen[col] != NONE {
                    out[col] = out[col].min(seen[col] - row as u32);
                }
            }
        }
        for row in r0..r1 {
            cancel.check()?;
            let g_row = &g[(row - r0) * w..(row - r0 + 1) * w];
            for (x, &d) in f.iter_mut().zip(g_row) {
                *x = if d == NONE {
                    INF_SQ
                } else {
                    u64::from(d) * u64::from(d)
                };
            }
            scratch.transform(&f, &mut out);
            each_row(row, &out);
        }
    }
    Ok(())
}

/// The feature transform: for every cell (row-major from the south-west corner), the index
/// `row * w + col` of a blocked cell whose centre is nearest to the cell's centre (ties go
/// to the lower column, then the nearer row found by the column sweeps: deterministic), or
/// `None` where no cell is blocked. The same two passes as the distance transform, keeping
/// the minimising site of each (Felzenszwalb & Huttenlocher's algorithm yields it for free).
///
/// ```
/// use usv_lattice::map::nearest_blocked_cells;
/// // 3 × 2 grid, one blocked cell at (col 2, row 1)
/// let blocked = [0, 0, 0, 0, 0, 1];
/// let nearest = nearest_blocked_cells(&blocked, 3, 2);
/// assert!(nearest.iter().all(|&n| n == Some(5)));
/// ```
pub fn nearest_blocked_cells(blocked: &[u8], w: usize, h: usize) -> Vec<Option<u32>> {
    crate::cancel::never(nearest_blocked_cells_cancellable(
        blocked,
        w,
        h,
        Cancel::NEVER,
    ))
}

/// As [`nearest_blocked_cells`], polling `cancel` once per row of each pass.
// The sweeps index the blocked cells, the distances and the rows in lock-step.
#[allow(clippy::needless_range_loop)]
pub(crate) fn nearest_blocked_cells_cancellable(
    blocked: &[u8],
    w: usize,
    h: usize,
    cancel: Cancel<'_>,
) -> Result<Vec<Option<u32>>, Cancelled> {
    let n = w * h;
    assert_eq!(blocked.len(), n, "blocked cells and dimensions disagree");
    let mut g = vec![INF_SQ; n];
    // The row of the nearest blocked cell in the same column.
    let mut nearest_row = vec![usize::MAX; n];
    let mut seen = vec![usize::MAX; w];
    for row in 0..h {
        cancel.check()?;
        for col in 0..w {
            let i = row * w + col;
            if blocked[i] != 0 {
                seen[col] = row;
            }
            if seen[col] != usize::MAX {
                let d = (row - seen[col]) as u64;
                g[i] = d * d;
                nearest_row[i] = seen[col];
            }
        }
    }
    seen.fill(usize::MAX);
    for row in (0..h).rev() {
        cancel.check()?;
        for col in 0..w {
            let i = row * w + col;
            if blocked[i] != 0 {
                seen[col] = row;
            }
            if seen[col] != usize::MAX {
                let d = (seen[col] - row) as u64;
                if d * d < g[i] {
                    g[i] = d * d;
                    nearest_row[i] = seen[col];
                }
            }
        }
    }
    let mut out = vec![0u64; w];
    let mut sites = vec![usize::MAX; w];
    let mut scratch = Envelope::with_capacity(w);
    let mut nearest = vec![None; n];
    for row in 0..h {
        cancel.check()?;
        scratch.transform_with_sites(&g[row * w..(row + 1) * w], &mut out, Some(&mut sites));
        for col in 0..w {
            let p = sites[col];
            if p != usize::MAX {
                let r = nearest_row[row * w + p];
                nearest[row * w + col] = Some((r * w + p) as u32);
            }
        }
    }
    Ok(nearest)
}

/// Work space of the 1D transform: the sites of the lower envelope and the boundaries
/// between them (as fractions num / den, den > 0).
struct Envelope {
    v: Vec<usize>,
    z_num: Vec<i128>,
    z_den: Vec<i128>,
}

impl Envelope {
    fn with_capacity(n: usize) -> Self {
        Envelope {
            v: Vec::with_capacity(n),
            z_num: Vec::with_capacity(n),
            z_den: Vec::with_capacity(n),
        }
    }

    /// Abscissa of the intersection of the parabolas rooted at sites a < b, as num / den.
    #[inline]
    fn intersection(f: &[u64], a: usize, b: usize) -> (i128, i128) {
        let (ai, bi) = (a as i128, b as i128);
        let num = (f[b] as i128 + bi * bi) - (f[a] as i128 + ai * ai);
        (num, 2 * (bi - ai))
    }

    /// `out[q] = min_p (q − p)² + f[p]` over finite f[p]; all [`INF_SQ`] if none is finite.
    fn transform(&mut self, f: &[u64], out: &mut [u64]) {
        self.transform_with_sites(f, out, None);
    }

    /// As [`Self::transform`], also writing the minimising `p` of each `q` into `sites`
    /// (`usize::MAX` where none is finite): the feature transform's row pass.
    fn transform_with_sites(
        &mut self,
        f: &[u64],
        out: &mut [u64],
        mut sites: Option<&mut [usize]>,
    ) {
        self.v.clear();
        self.z_num.clear();
        self.z_den.clear();
        for (q, &fq) in f.iter().enumerate() {
            if fq == INF_SQ {
                continue;
            }
            while let Some(&p) = self.v.last() {
                let (num, den) = Self::intersection(f, p, q);
                let k = self.v.len();
                // z_num[k-1]/z_den[k-1] is the left boundary of p's interval (k ≥ 2).
                if k >= 2 && num * self.z_den[k - 1] <= self.z_num[k - 1] * den {
                    self.v.pop();
                    self.z_num.pop();
                    self.z_den.pop();
                } else {
                    self.z_num.push(num);
                    self.z_den.push(den);
                    break;
                }
            }
            if self.v.is_empty() {
                // Placeholder boundary of the first site (−∞), never compared.
                self.z_num.push(0);
                self.z_den.push(1);
            }
            self.v.push(q);
        }
        if self.v.is_empty() {
            out.fill(INF_SQ);
            if let Some(sites) = sites {
                sites.fill(usize::MAX);
            }
            return;
        }
        let k = self.v.len();
        let mut j = 0;
        for (q, o) in out.iter_mut().enumerate() {
            let qi = q as i128;
            // Move right while the next boundary lies left of q.
            while j + 1 < k && self.z_num[j + 1] < qi * self.z_den[j + 1] {
                j += 1;
            }
            let p = self.v[j];
            let d = q.abs_diff(p) as u64;
            *o = d * d + f[p];
            if let Some(sites) = sites.as_deref_mut() {
                sites[q] = p;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(blocked: &[u8], w: usize, h: usize) -> Vec<u64> {
        let mut out = vec![INF_SQ; w * h];
        for r in 0..h {
            for c in 0..w {
                for rr in 0..h {
                    for cc in 0..w {
                        if blocked[rr * w + cc] != 0 {
                            let d = (r.abs_diff(rr).pow(2) + c.abs_diff(cc).pow(2)) as u64;
                            out[r * w + c] = out[r * w + c].min(d);
                        }
                    }
                }
            }
        }
        out
    }

    /// A pseudo-random grid up to `max_w` × `max_h` from the state drawn last (`s`), its
    /// density drawn too (0: an empty grid sometimes).
    fn random_grid(s: &mut u64, max_w: usize, max_h: usize) -> (usize, usize, Vec<u8>) {
        let w = 1 + (*s >> 59) as usize % max_w;
        let h = 1 + (*s >> 54) as usize % max_h;
        let density = (*s >> 40) % 5;
        let blocked = (0..w * h)
            .map(|_| {
                *s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                u8::from(density > 0 && (*s >> 33).is_multiple_of(2 + density * 3))
            })
            .collect();
        (w, h, blocked)
    }

    #[test]
    fn nearest_cells_are_at_the_exact_distance() {
        let mut s: u64 = 0x2545_F491_4F6C_DD1D;
        for case in 0..200 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (w, h, blocked) = random_grid(&mut s, 15, 11);
            let d2 = brute(&blocked, w, h);
            let nearest = nearest_blocked_cells(&blocked, w, h);
            for i in 0..w * h {
                match nearest[i] {
                    None => assert_eq!(d2[i], INF_SQ, "case {case} cell {i}"),
                    Some(j) => {
                        let j = j as usize;
                        assert_ne!(blocked[j], 0, "case {case}: nearest cell not blocked");
                        let (r, c, rr, cc) = (i / w, i % w, j / w, j % w);
                        let d = (r.abs_diff(rr).pow(2) + c.abs_diff(cc).pow(2)) as u64;
                        assert_eq!(d, d2[i], "case {case} cell {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn matches_brute_force_on_pseudo_random_grids() {
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for case in 0..300 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (w, h, blocked) = random_grid(&mut s, 17, 13);
            assert_eq!(
                squared_distance_cells(&blocked, w, h),
                brute(&blocked, w, h),
                "case {case} {w}x{h}"
            );
        }
    }

    #[test]
    fn rows_match_brute_force_on_pseudo_random_grids() {
        let mut s: u64 = 0x1234_5678_9ABC_DEF1;
        for case in 0..300 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (w, h, blocked) = random_grid(&mut s, 17, 13);
            let expected = brute(&blocked, w, h);
            // Bands of every height from one row to the whole grid (a chart's are ~4 M cells).
            for band in 1..=h {
                let mut rows = Vec::new();
                let mut next_row = 0;
                squared_distance_bands(&blocked, w, h, band, Cancel::NEVER, |row, d2| {
                    assert_eq!(row, next_row, "case {case}: rows in order");
                    next_row += 1;
                    rows.extend_from_slice(d2);
                })
                .unwrap();
                assert_eq!(next_row, h, "case {case}");
                assert_eq!(rows, expected, "case {case} {w}x{h}, bands of {band}");
            }
        }
    }
}

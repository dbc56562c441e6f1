//! What the swath collision check is built from: each swath's reach and bounding box, and
//! its probe groups (blocks of cells that one distance look-up can prove free), and the
//! cells every move from and to a state touches (its default footprint).

/// A block of a swath's cells and the cell nearest the block's middle (its probe): if the
/// distance field at the probe exceeds `radius_cells`, no cell of the block is occupied and
/// the block is not walked. Blocks of 8 × 8 cells turn an open-water check of a ferry's
/// thousand-cell swath into a few dozen look-ups.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwathGroup {
    /// The probe cell, relative to the edge's start cell.
    pub probe: [i16; 2],
    /// Largest distance (cells) from the probe to a cell of the block, padded like
    /// [`super::Edge::reach`].
    pub radius_cells: f64,
    /// The block's cells: a range (offset, length) of the lattice's group-ordered cells.
    pub(crate) cells: (u32, u32),
}

/// Side of a swath group's block, in cells.
const GROUP_BLOCK: i32 = 8;

/// Splits a sorted swath into blocks; returns the groups (cell ranges into `out`).
pub(crate) fn group_swath(swath: &[[i16; 2]], out: &mut Vec<[i16; 2]>) -> Vec<SwathGroup> {
    let block = |c: &[i16; 2]| {
        (
            i32::from(c[0]).div_euclid(GROUP_BLOCK),
            i32::from(c[1]).div_euclid(GROUP_BLOCK),
        )
    };
    // Sorted by (block, cell) through one packed integer key per cell: the cells are
    // distinct, so an unstable sort gives the same order, and planner set-up spends most of
    // its time here (a comparison sort computing the block in every comparison took 3×).
    let packed = |c: &[i16; 2]| {
        let (bx, by) = block(c);
        let biased = |v: i32| u64::from((v + 0x8000) as u16);
        biased(bx) << 48
            | biased(by) << 32
            | biased(i32::from(c[0])) << 16
            | biased(i32::from(c[1]))
    };
    let mut keys: Vec<u64> = swath.iter().map(packed).collect();
    keys.sort_unstable();
    let by_block: Vec<[i16; 2]> = keys
        .iter()
        .map(|k| {
            let unbias = |v: u64| ((v & 0xffff) as i32 - 0x8000) as i16;
            [unbias(k >> 16), unbias(*k)]
        })
        .collect();
    let mut groups = Vec::new();
    let mut start = 0;
    while start < by_block.len() {
        let b = block(&by_block[start]);
        let end = start
            + by_block[start..]
                .iter()
                .take_while(|c| block(c) == b)
                .count();
        let cells = &by_block[start..end];
        let middle = [
            f64::from(b.0 * GROUP_BLOCK) + f64::from(GROUP_BLOCK - 1) / 2.0,
            f64::from(b.1 * GROUP_BLOCK) + f64::from(GROUP_BLOCK - 1) / 2.0,
        ];
        let d2 = |c: &[i16; 2], p: [f64; 2]| {
            (f64::from(c[0]) - p[0]).powi(2) + (f64::from(c[1]) - p[1]).powi(2)
        };
        let probe = *cells
            .iter()
            .min_by(|a, b| d2(a, middle).total_cmp(&d2(b, middle)).then(a.cmp(b)))
            .expect("a block holds a cell");
        let p = [f64::from(probe[0]), f64::from(probe[1])];
        let radius = cells.iter().map(|c| d2(c, p)).fold(0.0, f64::max).sqrt();
        let offset = out.len() as u32;
        out.extend_from_slice(cells);
        groups.push(SwathGroup {
            probe,
            // Padded like `reach` against the f32 distance field's rounding.
            radius_cells: radius * (1.0 + 1e-6) + 1e-6,
            cells: (offset, cells.len() as u32),
        });
        start = end;
    }
    groups
}

/// The cells common to two sorted cell lists, sorted.
pub(crate) fn sorted_intersection(a: &[[i16; 2]], b: &[[i16; 2]]) -> Vec<[i16; 2]> {
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out
}

/// Largest distance of a cell centre from the origin, padded (relative 1e-6 plus 1e-6) so
/// that a clearance rounded up (e.g. through `f32`) can never skip a walk that is needed.
pub(crate) fn reach_of(cells: &[[i16; 2]]) -> f64 {
    let r = cells
        .iter()
        .map(|&[x, y]| f64::from(i32::from(x).pow(2) + i32::from(y).pow(2)))
        .fold(0.0, f64::max)
        .sqrt();
    r * (1.0 + 1e-6) + 1e-6
}

/// Bounding box `[min dx, min dy, max dx, max dy]` of `cells` and of the move's end cell
/// `end` (and its start, the origin).
pub(crate) fn bbox_of(cells: &[[i16; 2]], end: [i32; 2]) -> [i32; 4] {
    let mut b = [end[0].min(0), end[1].min(0), end[0].max(0), end[1].max(0)];
    for &[x, y] in cells {
        let (x, y) = (i32::from(x), i32::from(y));
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    b
}

/// The cells common to every swath leaving a local state (`leaving`) and to every swath
/// entering it (`entering`: a swath and its edge's end offset, shifted here to the state's
/// cell): the state's default start and goal footprint. Both contain the footprint at the
/// state (swaths are conservative); their intersection is close to it. Every move from and
/// every move to the state touches these cells, so a collision there means the state can be
/// neither left nor reached: the check never rejects a plannable query. Empty without moves.
pub(crate) fn common_cells<'a>(
    leaving: impl Iterator<Item = &'a [[i16; 2]]>,
    entering: impl Iterator<Item = (&'a [[i16; 2]], [i32; 2])>,
) -> Vec<[i16; 2]> {
    let mut acc: Option<Vec<[i16; 2]>> = None;
    let mut meet = |cells: Vec<[i16; 2]>| {
        acc = Some(match acc.take() {
            None => cells,
            Some(a) => sorted_intersection(&a, &cells),
        });
    };
    for swath in leaving {
        meet(swath.to_vec());
    }
    for (swath, [dx, dy]) in entering {
        let mut shifted: Vec<[i16; 2]> = swath
            .iter()
            .map(|&[x, y]| [x - dx as i16, y - dy as i16])
            .collect();
        shifted.sort_unstable();
        meet(shifted);
    }
    acc.unwrap_or_default()
}

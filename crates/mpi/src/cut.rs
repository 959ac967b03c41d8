//! Which rank owns which cells: the serial run's cell rows cut into slabs, and each slab's
//! columns cut into blocks — a grid of `columns × rows` ranks whose blocks need not line up
//! from one slab to the next (each slab's columns are cut for its own discs). Rank
//! `s × columns + b` owns block `b` of slab `s`, so the ranks are numbered as the serial cell
//! order visits their cells: rows first, then columns within a row. A rank holds, besides the
//! discs it owns, every disc within `band` cells (rows and columns) of one of its cells —
//! counted across the x seam too in a cell periodic in x ([`XSeam`]).

use dem2d_engine::broad_phase::CellLayout;
use dem2d_engine::Vec2;

/// How the ranks share the domain (`[mpi] grid`). The results are the serial run's bits
/// whatever the shape: only which rank computes what changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Grid {
    /// The shape of least ghost area among the factorisations `columns × rows` of the rank
    /// count (the cells within the ghost band of a cut, [`ghost_area`]), chosen anew whenever
    /// the domain is cut anew, with hysteresis: a shape is kept until another needs less than
    /// 80 % of its ghost area, and the first cut starts from slabs (so a domain about as wide
    /// as tall runs on slabs at 2 ranks, on 2 × 2 at 4); ties go to fewer columns.
    #[default]
    Auto,
    /// Slabs of whole cell rows: one column block per slab.
    Slabs,
    /// `columns` blocks in each of `rows` slabs; `columns × rows` must be the rank count.
    Shape {
        /// Column blocks per slab (≥ 1).
        columns: usize,
        /// Slabs of cell rows (≥ 1).
        rows: usize,
    },
}

impl std::fmt::Display for Grid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Grid::Auto => write!(f, "\"auto\""),
            Grid::Slabs => write!(f, "\"slabs\""),
            Grid::Shape { columns, rows } => write!(f, "[{columns}, {rows}]"),
        }
    }
}

impl std::str::FromStr for Grid {
    type Err = String;

    /// `auto`, `slabs` or `CxR` (columns × rows, e.g. `2x3`), as command lines give it.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("grid '{s}': give auto, slabs or COLUMNSxROWS (e.g. 2x2)");
        match s {
            "auto" => Ok(Grid::Auto),
            "slabs" => Ok(Grid::Slabs),
            _ => {
                let (c, r) = s.split_once('x').ok_or_else(bad)?;
                let whole = |v: &str| v.parse::<usize>().ok().filter(|&n| n >= 1);
                match (whole(c), whole(r)) {
                    (Some(columns), Some(rows)) => Ok(Grid::Shape { columns, rows }),
                    _ => Err(bad()),
                }
            }
        }
    }
}

impl From<dem2d_scenario::MpiGridFile> for Grid {
    fn from(g: dem2d_scenario::MpiGridFile) -> Self {
        match g {
            dem2d_scenario::MpiGridFile::Auto => Grid::Auto,
            dem2d_scenario::MpiGridFile::Slabs => Grid::Slabs,
            dem2d_scenario::MpiGridFile::Shape([columns, rows]) => Grid::Shape {
                columns: columns as usize,
                rows: rows as usize,
            },
        }
    }
}

/// The cells within the ghost band of every cut of a `columns × rows` grid over `nx × ny`
/// cells, per band width: (columns − 1) cuts of height ny and (rows − 1) of width nx.
pub fn ghost_area(columns: usize, rows: usize, nx: usize, ny: usize) -> usize {
    (columns - 1) * ny + (rows - 1) * nx
}

/// The grid's shape (columns, rows) for `size` ranks over `nx × ny` cells, given the one in use
/// (`current`, for [`Grid::Auto`]'s hysteresis); refused with the reason when `grid` names a
/// shape that does not make `size` ranks.
pub fn choose_shape(
    grid: Grid,
    size: usize,
    nx: usize,
    ny: usize,
    current: Option<(usize, usize)>,
) -> Result<(usize, usize), String> {
    match grid {
        Grid::Slabs => Ok((1, size)),
        Grid::Shape { columns, rows } => {
            if columns == 0 || rows == 0 || columns * rows != size {
                return Err(format!(
                    "[mpi] grid = [{columns}, {rows}] makes {} ranks, but the run has {size}: \
                     give [columns, rows] with columns × rows = {size}, \"slabs\" or \"auto\"",
                    columns * rows
                ));
            }
            Ok((columns, rows))
        }
        Grid::Auto => {
            let best = (1..=size)
                .filter(|c| size.is_multiple_of(*c))
                .map(|c| (c, size / c))
                .min_by_key(|&(c, r)| (ghost_area(c, r, nx, ny), c))
                .unwrap_or((1, size));
            let (c, r) = current.filter(|(c, r)| c * r == size).unwrap_or((1, size));
            let keep = 5 * ghost_area(best.0, best.1, nx, ny) >= 4 * ghost_area(c, r, nx, ny);
            Ok(if keep { (c, r) } else { best })
        }
    }
}

/// Boundaries over `counts` (weight per row or column) for `parts` parts: part p starts at the
/// first index where the running weight reaches p/parts of the total.
pub fn choose_cuts(counts: &[f64], parts: usize) -> Vec<usize> {
    let total: f64 = counts.iter().sum();
    let mut cuts = vec![0usize; parts + 1];
    cuts[parts] = counts.len();
    let mut run = 0.0;
    let mut r = 1;
    for (row, &c) in counts.iter().enumerate() {
        while r < parts && run >= total * r as f64 / parts as f64 {
            cuts[r] = row;
            r += 1;
        }
        run += c;
    }
    while r < parts {
        cuts[r] = counts.len();
        r += 1;
    }
    cuts
}

/// The part holding index `i` of cuts `cuts` (first index of each part, and one past the last):
/// the last p with cuts[p] ≤ i.
pub fn part_of(cuts: &[usize], i: usize) -> usize {
    let p = cuts.partition_point(|&c| c <= i);
    p.saturating_sub(1).min(cuts.len() - 2)
}

/// A cell periodic in x, in the column units of the cell layout (the layout's cell side):
/// where the cell starts (from the layout's origin), its length, and how far beyond it a disc
/// may stand between builds (the builds bring every disc back into the cell).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XSeam {
    /// The cell's lower end, (lo.x − origin.x) / C.
    pub lo: f64,
    /// The cell's length L_x / C.
    pub length: f64,
    /// How far a disc may be outside the cell (in columns): the skin, twice the most a disc
    /// moves between builds.
    pub margin: f64,
    /// In a Lees–Edwards cell, for a disc near the y seam: the offset s / C of the images
    /// across it at the coming build (their partners there sit at x ± s); 0 otherwise.
    pub shift: f64,
}

/// The cut of the cells among the ranks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cuts {
    /// Column blocks per slab.
    pub columns: usize,
    /// The first cell row of each slab, and one past the last (slabs + 1 entries).
    pub rows: Vec<usize>,
    /// Per slab, the first cell column of each block and one past the last (slabs × (columns +
    /// 1) entries).
    pub cols: Vec<usize>,
}

impl Cuts {
    /// Slabs of `rows` (first row of each, and one past the last) spanning `nx` columns.
    pub fn slabs(rows: Vec<usize>, nx: usize) -> Self {
        let cols = (0..rows.len() - 1).flat_map(|_| [0, nx]).collect();
        Cuts {
            columns: 1,
            rows,
            cols,
        }
    }

    /// The number of slabs.
    pub fn slab_count(&self) -> usize {
        self.rows.len() - 1
    }

    /// Slab `s`'s column boundaries (columns + 1 entries).
    pub fn block_cols(&self, s: usize) -> &[usize] {
        let w = self.columns + 1;
        &self.cols[s * w..(s + 1) * w]
    }

    /// The rank owning the cell at (`col`, `row`).
    pub fn owner(&self, col: usize, row: usize) -> usize {
        let s = part_of(&self.rows, row);
        s * self.columns + part_of(self.block_cols(s), col)
    }

    /// The rank owning the cell of `x` (m) in `layout`.
    pub fn owner_at(&self, layout: &CellLayout, x: Vec2) -> usize {
        let (col, row) = layout.coords(x);
        self.owner(col, row)
    }

    /// Whether rank `r`'s columns come within `band` columns of `col` (one with no column
    /// never does).
    pub fn near_columns(&self, r: usize, col: usize, band: usize) -> bool {
        let cc = self.block_cols(r / self.columns);
        let (lo, hi) = (cc[r % self.columns], cc[r % self.columns + 1]);
        lo < hi && lo <= col + band && col < hi + band
    }

    /// With x periodic: whether a disc at column coordinate `u` ((x − origin.x) / C, not
    /// clamped) comes within `band` columns of rank `r`'s discs across the x seam, its image
    /// at u ± L_x/C against the rank's columns — the edge blocks reaching to the ends of the
    /// cell (the layout clamps the discs beyond it into them) and `seam.margin` beyond — and,
    /// with a Lees–Edwards `shift`, its images across the y seam at u ± s/C (± L_x/C).
    pub fn near_across(&self, r: usize, u: f64, band: usize, seam: &XSeam) -> bool {
        let (cc, b) = (self.block_cols(r / self.columns), r % self.columns);
        let (lo, hi) = (cc[b], cc[b + 1]);
        if lo >= hi {
            return false;
        }
        let a = if lo == 0 {
            f64::NEG_INFINITY
        } else {
            lo as f64
        };
        let z = if hi == cc[self.columns] {
            f64::INFINITY
        } else {
            hi as f64
        };
        let (a, z) = (
            a.max(seam.lo - seam.margin),
            z.min(seam.lo + seam.length + seam.margin),
        );
        let near = |v: f64| (a - v).max(v - z) < band as f64;
        let (l, t) = (seam.length, seam.shift);
        near(u - l)
            || near(u + l)
            || (t != 0.0
                && [t, -t]
                    .iter()
                    .any(|&d| near(u + d) || near(u + d - l) || near(u + d + l)))
    }

    /// Whether rank `r` holds a disc of column `col` (at column coordinate `u` across an x
    /// seam, if any, [`Cuts::near_across`]) by its columns.
    pub fn near(&self, r: usize, col: usize, band: usize, across: Option<(f64, &XSeam)>) -> bool {
        self.near_columns(r, col, band)
            || across.is_some_and(|(u, seam)| self.near_across(r, u, band, seam))
    }

    /// The slab of row `row` and the first and last slab within `band` rows of it (as the
    /// serial slabs' walk finds them: an empty slab between two within reach is counted too).
    fn slabs_within(&self, row: usize, band: usize) -> (usize, usize, usize) {
        let s = part_of(&self.rows, row);
        let (mut lo, mut hi) = (s, s);
        while lo > 0 && row < self.rows[lo] + band {
            lo -= 1;
        }
        while hi + 1 < self.slab_count() && row + band >= self.rows[hi + 1] {
            hi += 1;
        }
        (s, lo, hi)
    }

    /// The columns of row `row` about `col` (first, last; inclusive) whose cells have the owner
    /// and holders of `col`'s without an x seam ([`Cuts::holders`] with `across` = `None`):
    /// between two of the column cuts of the slabs within `band` rows, each moved by ± `band`
    /// (where a block comes within reach or goes out of it), and the cuts of the row's own slab
    /// (where the owner changes); the whole row with one block per slab.
    pub fn alike_columns(&self, col: usize, row: usize, band: usize) -> (usize, usize) {
        if self.columns == 1 {
            return (0, usize::MAX);
        }
        let (s, lo, hi) = self.slabs_within(row, band);
        let (mut first, mut last) = (0, usize::MAX);
        let mut at = |e: usize| {
            if e <= col {
                first = first.max(e);
            } else {
                last = last.min(e - 1);
            }
        };
        for t in lo..=hi {
            for &c in self.block_cols(t) {
                at(c.saturating_sub(band));
                at(c + band);
            }
        }
        self.block_cols(s).iter().for_each(|&c| at(c));
        (first, last)
    }

    /// The owner of the cell at (`col`, `row`); `out` is set to the ranks holding its discs,
    /// ascending: the owner and every rank with a cell within `band` rows and `band` columns
    /// of it (with `across`, the disc's column coordinate and the x seam, counted across it
    /// too). Along the rows, the slabs within the band are those of the serial slabs' walk
    /// (an empty slab between two within reach is counted too).
    pub fn holders(
        &self,
        col: usize,
        row: usize,
        band: usize,
        across: Option<(f64, &XSeam)>,
        out: &mut Vec<usize>,
    ) -> usize {
        out.clear();
        let (s, lo, hi) = self.slabs_within(row, band);
        let owner = s * self.columns + part_of(self.block_cols(s), col);
        for t in lo..=hi {
            let base = t * self.columns;
            if self.columns == 1 {
                out.push(base);
                continue;
            }
            let cc = self.block_cols(t);
            let (first, last) = match across {
                Some(_) => (0, self.columns - 1),
                None => (
                    part_of(cc, col.saturating_sub(band)),
                    part_of(cc, col + band),
                ),
            };
            out.extend(
                (first..=last)
                    .map(|b| base + b)
                    .filter(|&r| r == owner || self.near(r, col, band, across)),
            );
        }
        owner
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 2 grid over 10 × 10 cells whose slabs meet at row 5 and whose blocks meet at
    /// column 4 below and 6 above.
    fn two_by_two() -> Cuts {
        Cuts {
            columns: 2,
            rows: vec![0, 5, 10],
            cols: vec![0, 4, 10, 0, 6, 10],
        }
    }

    /// Every column in the range `alike_columns` gives has the owner and holders of the
    /// column it was asked for (grids with column blocks, empty ones among them, and slabs,
    /// whose range is the whole row).
    #[test]
    fn alike_columns_share_owner_and_holders() {
        let mut wide = two_by_two();
        wide.cols = vec![0, 2, 10, 0, 6, 10];
        let empty = Cuts {
            columns: 3,
            rows: vec![0, 3, 6, 10],
            cols: vec![0, 3, 3, 10, 0, 5, 8, 10, 0, 1, 9, 10],
        };
        for c in [two_by_two(), wide, empty, Cuts::slabs(vec![0, 4, 10], 10)] {
            for band in 0..4 {
                for row in 0..10 {
                    let answer = |col: usize| {
                        let mut out = Vec::new();
                        let owner = c.holders(col, row, band, None, &mut out);
                        (owner, out)
                    };
                    for col in 0..10 {
                        let (a, b) = c.alike_columns(col, row, band);
                        assert!(a <= col && col <= b, "{a} {col} {b}");
                        for k in a..=b.min(9) {
                            assert_eq!(answer(k), answer(col), "{c:?} band {band} row {row}");
                        }
                        // One block per slab: the row's answer.
                        if c.columns == 1 {
                            assert_eq!((a, b), (0, usize::MAX));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn owners_follow_rows_then_columns() {
        let c = two_by_two();
        assert_eq!(c.owner(0, 0), 0);
        assert_eq!(c.owner(3, 4), 0);
        assert_eq!(c.owner(4, 4), 1);
        assert_eq!(c.owner(5, 5), 2);
        assert_eq!(c.owner(6, 5), 3);
        assert_eq!(c.owner(9, 9), 3);
    }

    /// A cell at a corner is held by the blocks around it within the band (the upper slab's
    /// column cut lies two columns to the right of the lower one's); one a band away from
    /// every cut only by its owner; one beside a column cut by the two blocks of its slab.
    #[test]
    fn a_corner_cell_is_held_by_every_block_around_it() {
        let (c, mut out) = (two_by_two(), Vec::new());
        assert_eq!(c.holders(4, 4, 1, None, &mut out), 1);
        assert_eq!(out, vec![0, 1, 2]);
        assert_eq!(c.holders(5, 4, 1, None, &mut out), 1);
        assert_eq!(out, vec![1, 2, 3]);
        assert_eq!(c.holders(4, 4, 2, None, &mut out), 1);
        assert_eq!(out, vec![0, 1, 2, 3]);
        assert_eq!(c.holders(1, 1, 1, None, &mut out), 0);
        assert_eq!(out, vec![0]);
        // Row 8, column 6: rank 3's; rank 2's columns end at 5, one column away.
        assert_eq!(c.holders(6, 8, 1, None, &mut out), 3);
        assert_eq!(out, vec![2, 3]);
        // Row 6, column 8: two rows from the lower slab with a band of 1, but not with 2.
        assert_eq!(c.holders(8, 6, 1, None, &mut out), 3);
        assert_eq!(out, vec![3]);
        assert_eq!(c.holders(8, 6, 2, None, &mut out), 3);
        assert_eq!(out, vec![1, 3]);
    }

    /// Slabs hold as the slab walk did: the slabs within `band` rows, every one of them whole.
    #[test]
    fn slabs_hold_whole_rows() {
        let (c, mut out) = (Cuts::slabs(vec![0, 3, 6, 9], 7), Vec::new());
        assert_eq!(c.holders(6, 3, 1, None, &mut out), 1);
        assert_eq!(out, vec![0, 1]);
        assert_eq!(c.holders(0, 4, 2, None, &mut out), 1);
        assert_eq!(out, vec![0, 1, 2]);
    }

    #[test]
    fn the_automatic_shape_has_the_least_ghost_area() {
        // A square of cells: 2 ranks tie (slabs), 4 make 2 × 2, 6 make 2 × 3; a little wider
        // than tall, still slabs at 2 ranks (columns save under 20 %), columns when wider.
        assert_eq!(choose_shape(Grid::Auto, 2, 110, 100, None), Ok((1, 2)));
        assert_eq!(choose_shape(Grid::Auto, 2, 130, 100, None), Ok((2, 1)));
        assert_eq!(choose_shape(Grid::Auto, 2, 100, 100, None), Ok((1, 2)));
        assert_eq!(choose_shape(Grid::Auto, 4, 100, 100, None), Ok((2, 2)));
        assert_eq!(choose_shape(Grid::Auto, 6, 100, 100, None), Ok((2, 3)));
        // A wide bed: columns; a tall tower: slabs.
        assert_eq!(choose_shape(Grid::Auto, 4, 400, 50, None), Ok((4, 1)));
        assert_eq!(choose_shape(Grid::Auto, 4, 30, 400, None), Ok((1, 4)));
        // Hysteresis: 2 × 2 kept over 4 × 1 until 4 × 1 needs under 80 % of its area.
        let kept = Some((2, 2));
        assert_eq!(choose_shape(Grid::Auto, 4, 110, 100, kept), Ok((2, 2)));
        assert_eq!(choose_shape(Grid::Auto, 4, 400, 50, kept), Ok((4, 1)));
    }

    /// Across the x seam of a cell 10 columns long starting at the layout's origin: a disc in
    /// column 9 is held by the block of columns 0–3 (its image at −0.5 is within a column of
    /// it) but a disc in column 5 is not; the layout's edge blocks reach to the cell's ends.
    #[test]
    fn the_x_seam_is_crossed_by_the_band() {
        let c = Cuts {
            columns: 3,
            rows: vec![0, 10],
            cols: vec![0, 4, 7, 10],
        };
        let seam = XSeam {
            lo: 0.0,
            length: 10.0,
            margin: 0.2,
            shift: 0.0,
        };
        let mut out = Vec::new();
        assert_eq!(c.holders(9, 0, 1, Some((9.5, &seam)), &mut out), 2);
        assert_eq!(out, vec![0, 2]);
        assert_eq!(c.holders(5, 0, 1, Some((5.5, &seam)), &mut out), 1);
        assert_eq!(out, vec![1]);
        assert_eq!(c.holders(0, 0, 1, Some((0.1, &seam)), &mut out), 0);
        assert_eq!(out, vec![0, 2]);
        // A layout narrower than the cell (the cell runs from −2 to 12 columns): a disc at
        // 11.5, clamped into column 9, is within a column of the cell's start across the seam.
        let wide = XSeam {
            lo: -2.0,
            length: 14.0,
            margin: 0.2,
            shift: 0.0,
        };
        assert_eq!(c.holders(9, 0, 1, Some((11.5, &wide)), &mut out), 2);
        assert_eq!(out, vec![0, 2]);
        assert_eq!(c.holders(9, 0, 1, Some((9.5, &wide)), &mut out), 2);
        assert_eq!(out, vec![2]);
        // A disc at 2.5 is rank 0's alone; sheared by 5.5 columns (near the y seam of a
        // Lees–Edwards cell), its partners across the y seam sit at 8 (rank 2's columns) and
        // at −3 ≡ 7 (rank 1's upper edge, within the band of 1).
        assert_eq!(c.holders(2, 0, 1, Some((2.5, &seam)), &mut out), 0);
        assert_eq!(out, vec![0]);
        let sheared = XSeam { shift: 5.5, ..seam };
        assert_eq!(c.holders(2, 0, 1, Some((2.5, &sheared)), &mut out), 0);
        assert_eq!(out, vec![0, 1, 2]);
        let slightly = XSeam { shift: 1.0, ..seam };
        assert_eq!(c.holders(2, 0, 1, Some((2.5, &slightly)), &mut out), 0);
        assert_eq!(out, vec![0, 1]);
    }

    #[test]
    fn command_lines_name_a_grid() {
        assert_eq!("auto".parse(), Ok(Grid::Auto));
        assert_eq!("slabs".parse(), Ok(Grid::Slabs));
        let shape = Grid::Shape {
            columns: 2,
            rows: 3,
        };
        assert_eq!("2x3".parse(), Ok(shape));
        for bad in ["2x0", "2", "x3", "2x3x4", "tiles"] {
            assert!(
                bad.parse::<Grid>().unwrap_err().contains("COLUMNSxROWS"),
                "{bad}"
            );
        }
    }

    #[test]
    fn a_shape_that_does_not_fit_is_refused() {
        let shape = |columns, rows| Grid::Shape { columns, rows };
        let e = choose_shape(shape(2, 3), 4, 9, 9, None);
        assert!(e.unwrap_err().contains("makes 6 ranks, but the run has 4"));
        assert_eq!(choose_shape(shape(2, 2), 4, 9, 9, None), Ok((2, 2)));
        assert_eq!(choose_shape(shape(1, 4), 4, 9, 9, None), Ok((1, 4)));
    }
}

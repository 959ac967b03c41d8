//! # dem2d-mpi
//!
//! Domain decomposition of a dem2d world over ranks (MPI with the feature `mpi`, or threads
//! in one process for tests), with results **bit-identical to the serial run** on any number
//! of ranks. The design is written out in `docs/mpi.md`; in short:
//!
//! - Each rank holds a [`World`] of the discs it owns plus ghost copies of every disc within
//!   reach of them, in ascending order of their index in the serial run's arrays (their
//!   *gid*). Its neighbour lists, built over those discs with the serial cut-off, are the
//!   serial lists restricted to them; the sweep sums each disc's forces in row order (earlier
//!   rows first, then its own row), so an owned disc, all of whose partners are present, gets
//!   exactly the serial sum and ends the step with the serial bits. Ghosts are stepped too but
//!   their (incomplete) result is overwritten from their owners after every step.
//! - Ownership: a grid of ranks over the serial run's cell layout ([`cut`], [`Grid`]): slabs of
//!   whole cell rows, each cut into blocks of columns, the boundaries chosen for equal disc
//!   counts (or equal modelled work or measured time, [`Balance`]) at every reordering (every
//!   `reorder_interval` builds). The serial reordering numbers the cells row by row, so in
//!   each row a rank's discs are a contiguous run of it, and their new gids follow from one
//!   sum over the ranks of the counts per (held, row, block) (`Part::number_owned`).
//! - Rebuilds happen at the serial steps: the skin test compares the largest displacement of
//!   any owned disc over every rank. At a rebuild the discs move to their new owner and the
//!   ghost sets are made anew, each disc carrying the history of the candidates it heads
//!   (keyed by the pair of gids) from its previous owner, which had all of them.
//! - Sources and sinks act after the ghost exchange, as the serial step ends: every rank
//!   draws every source's attempts from the same generator and one reduction per disc placed
//!   makes each spot's test the whole world's; the rank owning the spot keeps the disc (the
//!   next gid). Sinks' removals are told to every rank, counted in gid order, and the gids
//!   renumbered as the serial arrays close up.
//! - Periodic and Lees–Edwards cells: each rank's world is periodic as the serial one, and with
//!   y periodic the ghost rows are counted around the cell (`Seams`), so a rank at the seam
//!   holds the discs across it and finds their images by the serial displacement rule; the
//!   pairs across a seam migrate with their image and history. Servo walls move by their
//!   force, and that on the discs they drive (rough plates), summed over the ranks in the
//!   serial order (`Part::servo_step`).
//! - Held (fixed or driven) discs are numbered after the free ones as the serial run numbers
//!   them, at reorderings and at the builds after a change of the disc set
//!   (`Part::number_held_last`); external forces follow the discs by id on every rank.

pub mod codec;
pub mod comm;
pub mod cut;
mod migrate;
#[cfg(feature = "mpi")]
pub mod mpi_comm;
pub mod stepper;

use codec::{assemble, assemble_images, read_discs, write_disc, Reader, Records, Writer};
use comm::Comm;
pub use cut::Grid;
use cut::{choose_cuts, choose_shape, part_of, Cuts, XSeam};
use dem2d_engine::broad_phase::CellLayout;
use dem2d_engine::world::CHUNK_DISCS;
use dem2d_engine::{Boundary, BroadPhase, DiscKind, EngineError, Params, Vec2, WallMotion, World};

/// One rank's part of a distributed world.
pub struct Part<C: Comm> {
    comm: C,
    /// Owned discs and ghosts, in gid order.
    world: World,
    /// The whole world's parameters (the part's own pin the skin and turn reordering off).
    params: Params,
    /// Serial index of each local disc (ascending).
    gid: Vec<u64>,
    /// Whether this rank owns each local disc.
    owned: Vec<bool>,
    /// The cell layout rows and columns are counted in, and the cut of its cells among the
    /// ranks (slabs of rows, each cut into column blocks).
    layout: CellLayout,
    cuts: Cuts,
    /// How the cells are shared among the ranks (`[mpi] grid`).
    grid: Grid,
    /// Ghost rows (and columns) on either side of a rank's cells.
    band: usize,
    skin: f64,
    /// Whether the skin is the default, 0.2 R_max of the whole world (re-pinned at every
    /// rebuild, as sources and sinks change R_max), rather than a scenario's value.
    default_skin: bool,
    r_max: f64,
    n_global: usize,
    held_global: usize,
    /// The periodic cell, if any, and with y periodic the ghost rows of each rank
    /// ([`Seams`]).
    boundary: Option<Boundary>,
    seams: Seams,
    /// Per wall: whether it is a servo wall (its force is summed over the ranks).
    servo: Vec<bool>,
    /// Whether a servo wall drives discs (the force on them is summed over the ranks too).
    servo_driven: bool,
    /// Per rank: the local indices of owned discs it holds as ghosts, and of the ghosts it
    /// owns here, both in gid order.
    send: Vec<Vec<u32>>,
    recv: Vec<Vec<u32>>,
    sbuf: Vec<Vec<u8>>,
    rbuf: Vec<Vec<u8>>,
    /// Wall time spent redistributing at rebuilds and exchanging ghosts (s), for reports.
    pub timing: Timing,
    /// How the slabs are cut at each reordering.
    balance: Balance,
    /// Every how many builds the slabs are cut anew (`[mpi] rebalance_every`; `None`: at the
    /// serial reorderings, [`Part::set_rebalance_every`]).
    rebalance_every: Option<u64>,
    /// The height (m) of each slab's lower boundary when the cells were last cut (slab 0's
    /// unused), and per slab the abscissa (m) of each column block's left boundary and of
    /// the slab's right end: where a reordering that does not cut them anew puts them back.
    cut_y: Vec<f64>,
    cut_x: Vec<f64>,
    /// The gids of the local discs when `send` and `recv` were made: while the local discs
    /// start with them, the lists still say which ranks hold each disc (sinks renumber);
    /// `None` when the lists were dropped (the held discs numbered last).
    listed: Option<Vec<u64>>,
    /// The engine's wall time on this rank since the slabs were last cut (s), for
    /// [`Balance::Time`].
    step_since_cut: f64,
}

/// How the slabs are cut at each reordering by cell (every `reorder_interval` builds), the
/// scenario's `[mpi] balance`. The results are the serial run's bits either way: only which
/// rank computes what changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Balance {
    /// Equal disc counts.
    #[default]
    Count,
    /// Equal work by the sweep's own cost model, the weights that cut the threads' blocks
    /// (`dem2d_engine`'s `chunk_work`, calibrated by timing the two blocks of the dense case):
    /// a disc costs [`WORK_DISC`], each candidate pair 1 and each touching pair
    /// [`WORK_TOUCHING`] more, so that a rank holding a resting bed gets fewer discs than one
    /// holding falling ones. A model rather than timings: on a shared host the two halves of a
    /// step differ by 10–25 % at random from step to step (docs/perf.md), and cuts from a
    /// model are the same in every run.
    Work,
    /// Equal measured time: the cost model of [`Balance::Work`] scaled on each rank by the
    /// engine's wall time per unit of modelled work on that rank since the slabs were last cut
    /// (as LAMMPS's `fix balance … weight time`), so that a slower rank — a slower core, one
    /// sharing its core, a costlier contact law in its slab than the model knows — gets less.
    /// The first cut, with no time measured yet, is by the model. The results stay the serial
    /// bits; only the cuts depend on the timings, so they differ from run to run.
    Time,
}

impl From<dem2d_scenario::MpiBalanceFile> for Balance {
    fn from(b: dem2d_scenario::MpiBalanceFile) -> Self {
        match b {
            dem2d_scenario::MpiBalanceFile::Count => Balance::Count,
            dem2d_scenario::MpiBalanceFile::Work => Balance::Work,
            dem2d_scenario::MpiBalanceFile::Time => Balance::Time,
        }
    }
}

/// The bytes of a ghost's kinematics in the refresh of every step: position, velocity, angle
/// and spin, as [`Part::refresh_ghosts`] writes them.
const GHOST_BYTES: usize = 48;

/// The cost of a disc in [`Balance::Work`] (units of a candidate pair that does not touch).
pub const WORK_DISC: f64 = 5.0;
/// The extra cost of a touching pair in [`Balance::Work`].
pub const WORK_TOUCHING: f64 = 2.0;

/// Where a part's time went outside the engine's step (wall seconds).
#[derive(Debug, Clone, Copy, Default)]
pub struct Timing {
    /// Moving discs to their owners and ghosts at rebuilds (including renumbering).
    pub redistribute: f64,
    /// Exchanging ghost kinematics and the skin test's reduction, every step.
    pub exchange: f64,
    /// Rebuilds redistributed.
    pub rebuilds: u64,
    /// Disc records written at rebuilds (every disc once per rank holding it when every
    /// disc is re-sent, only the discs arriving at a rank otherwise).
    pub moved: u64,
    /// Rebuilds whose slabs were cut anew (the first cut excluded).
    pub recuts: u64,
    /// The engine's steps on this rank (its builds included).
    pub step: f64,
    /// The step's reduction (skin test, failures, sinks), including the wait for the slowest
    /// rank: part of `exchange`.
    pub reduce: f64,
    /// The ghost kinematics' exchange: part of `exchange`.
    pub ghosts: f64,
}

/// What stops a distributed run.
#[derive(Debug)]
pub enum PartError {
    /// The engine refused or diagnosed something on this rank.
    Engine(EngineError),
    /// Another rank failed in the same step.
    Elsewhere,
    /// What the decomposition cannot do: split a world whose positions are not finite, or
    /// go on after an internal inconsistency (named in the message).
    Unsupported(String),
}

impl std::fmt::Display for PartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PartError::Engine(e) => write!(f, "{e}"),
            PartError::Elsewhere => write!(f, "another rank stopped the run"),
            PartError::Unsupported(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for PartError {}

impl From<EngineError> for PartError {
    fn from(e: EngineError) -> Self {
        PartError::Engine(e)
    }
}

/// The steps `dem2d run` takes on a fresh run of `s` (`dem2d_driver::Run::complete`): to
/// `time.end`, plus one when the last record fell before it (the step that records the state
/// at `time.end`).
pub fn run_steps(s: &dem2d_scenario::Scenario) -> u64 {
    let steps = s.steps();
    let (dt, interval) = (s.params.dt, s.output.interval);
    let half = 0.5 * dt;
    let (mut k_next, mut last_record) = (0u64, f64::NEG_INFINITY);
    for n in 0..steps {
        let t = n as f64 * dt;
        if t + half >= k_next as f64 * interval {
            last_record = t;
            while k_next as f64 * interval <= t + half {
                k_next += 1;
            }
        }
    }
    steps + u64::from(last_record + half < s.end_time)
}

/// The ranks holding a disc, as [`Part::holders`] finds them, and the cells whose discs have
/// the same answer: a cell row and a range of its columns ([`Cuts::alike_columns`]; `None`
/// across a seam, where the answer depends on more than the cell). The discs of a pass come in
/// cell order, so most take over the answer of the one before. Made anew for each pass over
/// the discs: an answer holds for the cuts, band and seams it was found with.
#[derive(Default)]
pub(crate) struct Holders {
    /// The ranks holding the disc, ascending (its owner among them).
    pub ranks: Vec<usize>,
    owner: usize,
    /// (row, first column, last column).
    cells: Option<(usize, usize, usize)>,
}

/// With y periodic, which ranks hold a disc: the cell's height is cut into `n` rows of side `h`
/// ≥ 2 R_max + skin (+ the adhesive reach, [`Part::reach`]), a disc placed in them by its
/// position brought back into the cell as the next build brings it ([`Boundary::wrap`] with
/// that build's offset `s`), and a rank holds every disc within two rows, counted around the
/// cell, of a row in which it owns a disc (one row to spare for rounding). A rank at the seam
/// so receives the discs across it as ghosts; its world, periodic as the serial one, finds
/// their images by the serial displacement rule. `n` = 0 without y periodic (the slabs' rows
/// decide, [`Part::holders`]).
#[derive(Debug, Clone, Default)]
struct Seams {
    n: usize,
    h: f64,
    lo: f64,
    s: f64,
    /// Per rank, per row (`rank * n + row`): whether the rank holds the row's discs.
    needed: Vec<bool>,
}

impl<C: Comm> Part<C> {
    /// Splits `full`, the whole world as every rank built it (from the scenario or a
    /// checkpoint, identically), keeping this rank's part; its external forces, if any, are
    /// kept by every part ([`Part::set_external_forces_by_id`]). The cells are shared by
    /// [`Grid::Auto`]. Fails on a world whose positions are not finite, or whose part the
    /// engine refuses.
    pub fn new(comm: C, full: World) -> Result<Self, PartError> {
        Self::with_grid(comm, full, Grid::Auto)
    }

    /// [`Part::new`] with the cells shared by `grid`; refused when a shape given does not
    /// make the rank count.
    pub fn with_grid(comm: C, mut full: World, grid: Grid) -> Result<Self, PartError> {
        let params = full.params().clone();
        let default_skin = matches!(params.broad_phase, BroadPhase::VerletCells { skin: None });
        let skin = full.make_part();
        let p = full.particles();
        let n = p.len();
        let r_max = p.max_radius();
        let held_global = p.held();
        let gid: Vec<u64> = (0..n as u64).collect();
        // Ownership by the positions of the last build: the candidates were found there.
        let xb = full.build_positions().to_vec();
        let (lo, hi) = CellLayout::bounds(&xb);
        let layout = Self::layout_for(lo, hi, n, r_max, skin)?;
        let size = comm.size();
        let cuts = Cuts::slabs(vec![0, layout.ny], layout.nx);
        let boundary = full.boundary().copied();
        let servo: Vec<bool> = (full.walls().walls.iter())
            .map(|w| matches!(w.motion, WallMotion::Servo(_)))
            .collect();
        let servo_driven = (full.particles().kind.iter())
            .any(|k| matches!(k, DiscKind::Driven { wall, .. } if servo[*wall as usize]));
        let mut part = Part {
            comm,
            boundary,
            seams: Seams::default(),
            servo,
            servo_driven,
            world: full,
            params,
            gid,
            owned: vec![true; n],
            layout,
            cuts,
            grid,
            band: 0,
            skin,
            default_skin,
            r_max,
            n_global: n,
            held_global,
            send: vec![Vec::new(); size],
            recv: vec![Vec::new(); size],
            sbuf: vec![Vec::new(); size],
            rbuf: vec![Vec::new(); size],
            timing: Timing::default(),
            balance: Balance::Count,
            rebalance_every: None,
            cut_y: Vec::new(),
            cut_x: Vec::new(),
            listed: None,
            step_since_cut: 0.0,
        };
        // The first cut, by disc count: every rank counts every disc.
        let every: Vec<(Vec2, f64)> = xb.iter().map(|&x| (x, 1.0)).collect();
        part.cut_anew(&every, false)?;
        part.band = part.band_rows();
        // Every rank holds every disc: the ghost rows need no reduction.
        part.set_seams(xb.iter().copied(), false);
        // Keep this rank's discs: the records it would receive from itself.
        let me = part.comm.rank();
        let mut bytes = Vec::new();
        let mut hold = Holders::default();
        for (i, &x) in xb.iter().enumerate() {
            let owner = part.holders(x, &mut hold);
            if hold.ranks.contains(&me) {
                write_disc(&mut bytes, &part.world, &part.gid, i, owner == me, true);
            }
        }
        let mut recs = Records::default();
        read_discs(&bytes, &mut recs);
        part.install(recs, None, true)?;
        Ok(part)
    }

    fn layout_for(
        lo: Vec2,
        hi: Vec2,
        n: usize,
        r_max: f64,
        skin: f64,
    ) -> Result<CellLayout, PartError> {
        // As the serial reordering lays its cells (NeighborBuilder::cell_order).
        CellLayout::covering_box(lo, hi, n, (2.0 * r_max + skin).max(f64::MIN_POSITIVE))
            .ok_or_else(|| PartError::Unsupported("a disc position is not finite".into()))
    }

    /// How far a candidate partner of a disc can be at a build (m): 2 R_max + skin, plus the
    /// reach of adhesion beyond touching (0 without), as the serial build's cut-off.
    fn reach(&self) -> f64 {
        2.0 * self.r_max + self.skin + self.world.materials().reach(self.r_max)
    }

    /// Ghost rows on each side of a slab: every candidate partner of an owned disc (within
    /// [`Part::reach`] of it at the build) lies within this many rows, with one row to spare
    /// for rounding at row boundaries.
    fn band_rows(&self) -> usize {
        (self.reach() / self.layout.cell).floor() as usize + 1
    }

    /// The owner of a disc at `x`; `out.ranks` is set to the ranks that hold it (owner and
    /// ghosts), ascending. Without seams the answer depends on the disc's cell alone (on its
    /// row alone with one block per slab): for a disc in the cell of the one before, `out`'s
    /// answer stands ([`Holders`]).
    fn holders(&self, x: Vec2, out: &mut Holders) -> usize {
        let (col, row) = self.layout.coords(x);
        let mut seam = self.x_seam();
        if self.seams.n == 0 && seam.is_none() {
            if !out
                .cells
                .is_some_and(|(r, a, b)| r == row && a <= col && col <= b)
            {
                out.owner = (self.cuts).holders(col, row, self.band, None, &mut out.ranks);
                let (a, b) = self.cuts.alike_columns(col, row, self.band);
                out.cells = Some((row, a, b));
            }
            return out.owner;
        }
        out.cells = None;
        let out = &mut out.ranks;
        let u = (x.x - self.layout.origin.x) / self.layout.cell;
        if self.seams.n > 0 {
            let (g, n, band) = (self.seam_row(x), self.seams.n, self.band);
            // Within three seam rows of the y seam of a Lees–Edwards cell, the partners across
            // it sit at x ± s (the rows' two to spare for rounding, and one for the wrap).
            if let Some(seam) = seam.as_mut().filter(|_| g < 3 || g + 3 >= n) {
                seam.shift = self.seams.s / self.layout.cell;
            }
            let across = seam.as_ref().map(|s| (u, s));
            out.clear();
            let owner = self.cuts.owner(col, row);
            let size = self.comm.size();
            out.extend((0..size).filter(|&r| {
                r == owner || (self.seams.needed[r * n + g] && self.cuts.near(r, col, band, across))
            }));
            return owner;
        }
        self.cuts
            .holders(col, row, self.band, seam.as_ref().map(|s| (u, s)), out)
    }

    /// With x periodic and columns cut, the cell in the layout's column units ([`XSeam`]):
    /// the band then reaches across the x seam. `None` otherwise (with one block per slab,
    /// every rank spans the whole width and finds the images across the seam itself).
    fn x_seam(&self) -> Option<XSeam> {
        let b = self.boundary.filter(|b| b.px && self.cuts.columns > 1)?;
        let c = self.layout.cell;
        Some(XSeam {
            lo: (b.lo.x - self.layout.origin.x) / c,
            length: b.l.x / c,
            margin: self.skin / c,
            shift: 0.0,
        })
    }

    /// Cuts the cells anew: the shape by [`Part::grid`] for the present layout, the rows into
    /// slabs of equal weight, then each slab's columns into blocks of equal weight, from
    /// `discs` (position (m), weight) — those counted here; with `reduce` every rank's are
    /// summed (a collective call). Refused when the shape asked for does not fit.
    fn cut_anew(&mut self, discs: &[(Vec2, f64)], reduce: bool) -> Result<(), PartError> {
        let (size, l) = (self.comm.size(), &self.layout);
        // The shape in use, from the second cut on (`cut_y` is set by every cut).
        let current =
            (!self.cut_y.is_empty()).then_some((self.cuts.columns, self.cuts.slab_count()));
        let (columns, slabs) =
            choose_shape(self.grid, size, l.nx, l.ny, current).map_err(PartError::Unsupported)?;
        let mut rows = vec![0.0; l.ny];
        for &(x, w) in discs {
            rows[l.coords(x).1] += w;
        }
        if reduce {
            self.comm.all_sum(&mut rows);
        }
        let row_cuts = choose_cuts(&rows, slabs);
        self.cuts = if columns == 1 {
            Cuts::slabs(row_cuts, l.nx)
        } else {
            let nx = l.nx;
            let mut cols = vec![0.0; slabs * nx];
            for &(x, w) in discs {
                let (c, r) = l.coords(x);
                cols[part_of(&row_cuts, r) * nx + c] += w;
            }
            if reduce {
                self.comm.all_sum(&mut cols);
            }
            let cuts = (0..slabs).flat_map(|s| choose_cuts(&cols[s * nx..(s + 1) * nx], columns));
            Cuts {
                columns,
                cols: cuts.collect(),
                rows: row_cuts,
            }
        };
        self.cut_y = self.cut_heights();
        self.cut_x = self.column_cut_abscissae();
        Ok(())
    }

    /// After a new layout at a reordering that does not cut the cells anew: each slab and
    /// block boundary at the row or column edge of the new layout nearest to where it was
    /// last cut (not to the last edge: no drift).
    fn keep_cuts_in_place(&mut self) {
        let (new, (nx, ny)) = (&self.layout, (self.layout.nx, self.layout.ny));
        let edge = |at: f64, origin: f64, n: usize| {
            (((at - origin) / new.cell).round().max(0.0) as usize).min(n)
        };
        let slabs = self.cuts.slab_count();
        for (c, &y) in self.cuts.rows[1..slabs].iter_mut().zip(&self.cut_y[1..]) {
            *c = edge(y, new.origin.y, ny);
        }
        self.cuts.rows[slabs] = ny;
        let w = self.cuts.columns + 1;
        for s in 0..slabs {
            for b in 1..w - 1 {
                self.cuts.cols[s * w + b] = edge(self.cut_x[s * w + b], new.origin.x, nx);
            }
            self.cuts.cols[s * w + w - 1] = nx;
        }
    }

    /// The row of [`Seams`] of a disc at `x` (m), brought back into the cell first.
    fn seam_row(&self, x: Vec2) -> usize {
        let (mut x, mut v) = (x, Vec2::ZERO);
        if let Some(b) = &self.boundary {
            b.wrap(self.seams.s, &mut x, &mut v);
        }
        let k = ((x.y - self.seams.lo) / self.seams.h).floor();
        (k.max(0.0) as usize).min(self.seams.n - 1)
    }

    /// With y periodic, the ghost rows of every rank ([`Seams`]) for the present slabs, from
    /// `owned`, the positions (m) of the discs owned here (of every disc, without `reduce`;
    /// with it, a collective call that joins every rank's rows).
    fn set_seams(&mut self, owned: impl Iterator<Item = Vec2>, reduce: bool) {
        let Some(b) = self.boundary.filter(|b| b.py) else {
            return;
        };
        let reach = self.reach().max(f64::MIN_POSITIVE);
        let n = ((b.l.y / reach).floor() as usize).clamp(1, 4 * self.n_global + 64);
        let size = self.comm.size();
        self.seams = Seams {
            n,
            h: b.l.y / n as f64,
            lo: b.lo.y,
            s: b.offset_at(self.world.time()),
            needed: Vec::new(),
        };
        let mut occupied = vec![0.0; size * n];
        for x in owned {
            let owner = self.cuts.owner_at(&self.layout, x);
            occupied[owner * n + self.seam_row(x)] = 1.0;
        }
        if reduce {
            self.comm.all_max(&mut occupied);
        }
        let mut needed = vec![false; size * n];
        for r in 0..size {
            for g in (0..n).filter(|&g| occupied[r * n + g] > 0.0) {
                for d in 0..=4.min(n - 1) {
                    needed[r * n + (g + n - 2.min(n - 1) + d) % n] = true;
                }
            }
        }
        self.seams.needed = needed;
    }

    /// Makes the local world from `recs` (this rank's discs, owned and ghosts), renumbered
    /// first by `renumber` (old gid → new gid, sorted by old gid) if given; sets the ghost
    /// exchange lists. `split`: a part cut from the whole world (whose lists hold until the
    /// serial run's next build; holders by the positions of the last build), else a part made
    /// at a rebuild (holders by the present positions, which the build is about to take).
    fn install(
        &mut self,
        mut recs: Records,
        renumber: Option<&[(u64, u64)]>,
        split: bool,
    ) -> Result<(), PartError> {
        if let Some(map) = renumber {
            let new = |g: u64| {
                map.binary_search_by_key(&g, |e| e.0)
                    .map_or(u64::MAX, |k| map[k].1)
            };
            for d in &mut recs.discs {
                d.gid = new(d.gid);
            }
            for e in &mut recs.pairs {
                (e.a, e.b) = (new(e.a), new(e.b));
            }
            for e in &mut recs.walls {
                e.disc = new(e.disc);
            }
            for e in &mut recs.images {
                (e.a, e.b) = (new(e.a), new(e.b));
                if e.a > e.b {
                    // Seen from the other disc: the opposite image (the linear law's history
                    // is the tangential spring alone; the reordering keeps that order anyway).
                    (e.a, e.b, e.image) = (e.b, e.a, [-e.image[0], -e.image[1]]);
                    e.model = e.model.swapped();
                }
            }
        }
        let (inc, gen) = (self.world.pairs().incremental, self.world.pairs().general);
        let image_recs = std::mem::take(&mut recs.images);
        let (p, pairs, walls, x_build, gid, owned) = assemble(recs, inc, gen);
        let images = assemble_images(image_recs, &gid, inc, gen);
        if gid.last() == Some(&u64::MAX) {
            return Err(PartError::Unsupported(
                "a ghost disc got no new number at a reordering (internal error)".into(),
            ));
        }
        self.set_exchange_lists(if split { &x_build } else { &p.position }, &owned);
        self.world.replace_discs(p, pairs, walls, x_build, !split)?;
        self.world.set_image_pairs(images)?;
        self.gid = gid;
        self.owned = owned;
        self.listed = Some(self.gid.clone());
        Ok(())
    }

    /// The ghost exchange lists ([`Part::send`], [`Part::recv`]) for local discs at `at` (m),
    /// owned here where `owned`.
    fn set_exchange_lists(&mut self, at: &[Vec2], owned: &[bool]) {
        for s in &mut self.send {
            s.clear();
        }
        for r in &mut self.recv {
            r.clear();
        }
        let me = self.comm.rank();
        let mut hold = Holders::default();
        for (i, &x) in at.iter().enumerate() {
            let owner = self.holders(x, &mut hold);
            if owned[i] {
                for &d in hold.ranks.iter().filter(|&&d| d != me) {
                    self.send[d].push(i as u32);
                }
            } else {
                self.recv[owner].push(i as u32);
            }
        }
    }

    /// Sets the external forces (N) and torques (N m) by disc id, acting from the next step
    /// as `World::set_external_forces_by_id` on the whole world: every rank must give the same
    /// (every part keeps the whole table, for the discs that migrate to it). Each disc's force
    /// starts its force sum on the rank owning it, as in a serial run: no sum over ranks is
    /// involved (on a held disc it does nothing, as serially). Refused, changing nothing, as
    /// that function refuses.
    pub fn set_external_forces_by_id(
        &mut self,
        force: Vec<Vec2>,
        torque: Vec<f64>,
    ) -> Result<(), PartError> {
        Ok(self.world.set_external_forces_by_id(force, torque)?)
    }

    /// The local world (owned discs and ghosts).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The communicator.
    pub fn comm(&self) -> &C {
        &self.comm
    }

    /// This rank's number (0 for the first).
    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    /// Number of discs this rank owns.
    pub fn owned_count(&self) -> usize {
        self.owned.iter().filter(|&&o| o).count()
    }

    /// Number of discs in the whole world (every rank's owned discs).
    pub fn global_count(&self) -> usize {
        self.n_global
    }

    /// Sets how the slabs are cut from the next reordering on (the first cut, made before any
    /// contact is known, is by disc count).
    pub fn set_balance(&mut self, balance: Balance) {
        self.balance = balance;
    }

    /// Cuts the slabs anew every `every` neighbour-list builds (`[mpi] rebalance_every`):
    /// at the builds whose count of builds before them is a multiple of `every`; `Some(0)`
    /// never after the first cut (the slabs keep their place in y through the serial
    /// reorderings); `None` (the default) at the serial reorderings by cell (every
    /// `reorder_interval` builds), and at every build in a world of at most one chunk, which
    /// the serial run never reorders. The bits are the serial run's whatever the interval.
    pub fn set_rebalance_every(&mut self, every: Option<u64>) {
        self.rebalance_every = every;
    }

    /// The slabs: the first cell row of each slab, and one past the last row (with one
    /// column block per slab, a slab per rank).
    pub fn cuts(&self) -> &[usize] {
        &self.cuts.rows
    }

    /// The grid's shape: (column blocks per slab, slabs).
    pub fn grid_shape(&self) -> (usize, usize) {
        (self.cuts.columns, self.cuts.slab_count())
    }

    /// Per slab, the first cell column of each block and one past the last (slabs × (columns
    /// + 1) entries; rank s × columns + b owns block b of slab s).
    pub fn column_cuts(&self) -> &[usize] {
        &self.cuts.cols
    }

    /// [`Part::column_cuts`] as abscissae (m) in the present cell layout.
    pub fn column_cut_abscissae(&self) -> Vec<f64> {
        let l = &self.layout;
        (self.cuts.cols.iter())
            .map(|&c| l.origin.x + c as f64 * l.cell)
            .collect()
    }

    /// The side (m) of the cell rows (and columns) the cells are cut in.
    pub fn row_height(&self) -> f64 {
        self.layout.cell
    }

    /// The height (m) of each slab's lower boundary (slab 0's: the bottom of the cell
    /// layout).
    pub fn cut_heights(&self) -> Vec<f64> {
        let (l, rows) = (&self.layout, &self.cuts.rows);
        (0..self.cuts.slab_count())
            .map(|s| l.origin.y + rows[s] as f64 * l.cell)
            .collect()
    }

    /// Local disc `i`'s weight in the cut of the slabs.
    fn weight(&self, i: usize) -> f64 {
        let pairs = self.world.pairs();
        match self.balance {
            Balance::Count => 1.0,
            Balance::Work | Balance::Time if i < pairs.discs() => {
                let row = pairs.row(i);
                let touching = (pairs.state[row.clone()].iter())
                    .filter(|s| s.force != Vec2::ZERO)
                    .count();
                WORK_DISC + row.len() as f64 + WORK_TOUCHING * touching as f64
            }
            Balance::Work | Balance::Time => WORK_DISC,
        }
    }

    /// Sends `mine` to every rank (this one included) and receives every rank's message into
    /// `rbuf`, in rank order (a collective call).
    fn tell_every_rank(&mut self, mine: &[u8]) {
        for b in &mut self.sbuf {
            b.clear();
            b.extend_from_slice(mine);
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
    }

    /// Counts `seconds` more of engine time on this rank toward [`Balance::Time`]'s next cut,
    /// as if its steps had taken that much longer: how a test stands in for a slower core
    /// (the measured time of a step on a shared machine is not reproducible).
    pub fn charge_step_time(&mut self, seconds: f64) {
        self.step_since_cut += seconds;
    }

    /// The factor [`Balance::Time`] scales this rank's modelled work by: the engine's seconds
    /// since the last cut per unit of the modelled work `work` of the discs it owns now
    /// (1 for the other policies, and before any time is measured on every rank).
    fn time_factor(&self, work: f64) -> f64 {
        if self.balance != Balance::Time {
            return 1.0;
        }
        let mine = if work > 0.0 {
            self.step_since_cut / work
        } else {
            0.0
        };
        // Seconds per unit of work on every rank: the least is the scale a rank without
        // discs (or without a measurement yet) is given, so that no rank's weight is zero.
        let all = self.comm.all_gather(&[mine]);
        let least = all
            .iter()
            .copied()
            .filter(|&f| f > 0.0)
            .fold(f64::INFINITY, f64::min);
        if !least.is_finite() {
            return 1.0;
        }
        if mine > 0.0 {
            mine / least
        } else {
            1.0
        }
    }

    /// The serial index of each local disc and whether it is owned here.
    pub fn local_discs(&self) -> (&[u64], &[bool]) {
        (&self.gid, &self.owned)
    }

    /// Disc–disc contacts (overlapping now) between a disc owned here and a ghost (owned by
    /// another rank): the contacts whose forces cross a slab boundary.
    pub fn boundary_contacts(&self) -> usize {
        let (pairs, p) = (self.world.pairs(), self.world.particles());
        (0..pairs.discs())
            .flat_map(|i| pairs.row(i).map(move |q| (i, pairs.j[q] as usize)))
            .filter(|&(i, j)| {
                let reach = p.radius[i] + p.radius[j];
                self.owned[i] != self.owned[j]
                    && (p.position[j] - p.position[i]).length_squared() < reach * reach
            })
            .count()
    }

    /// Disc–disc contacts across a periodic seam (overlapping their partner's image now):
    /// (between two discs owned here, between a disc owned here and a ghost).
    pub fn seam_contacts(&self) -> (usize, usize) {
        let (im, p) = (self.world.images(), self.world.particles());
        let Some(b) = &self.boundary else {
            return (0, 0);
        };
        let s = self.world.lees_edwards_offset();
        let mut out = (0, 0);
        for k in 0..im.len() {
            let (i, j) = (im.i[k] as usize, im.j[k] as usize);
            let reach = p.radius[i] + p.radius[j];
            let d = p.position[j] + b.shift(im.image[k], s) - p.position[i];
            if d.length_squared() < reach * reach && (self.owned[i] || self.owned[j]) {
                if self.owned[i] && self.owned[j] {
                    out.0 += 1;
                } else {
                    out.1 += 1;
                }
            }
        }
        out
    }

    /// Advances one step on every rank (a collective call). An error on any rank is reported
    /// on every rank (there as [`PartError::Elsewhere`]).
    pub fn step(&mut self) -> Result<(), PartError> {
        let rebuilds = self.world.rebuild_due();
        if rebuilds {
            let interval = self.params.reorder_interval as u64;
            let linked = matches!(self.params.broad_phase, BroadPhase::LinkedList);
            let reorder = !linked
                && interval > 0
                && self.world.builds().is_multiple_of(interval)
                && self.n_global > CHUNK_DISCS;
            let t0 = std::time::Instant::now();
            // As the serial build numbers the held discs after the free ones when the disc
            // set changed (set-up, sources, sinks) above one chunk; a reordering does it too.
            if !reorder
                && self.held_global > 0
                && self.n_global > CHUNK_DISCS
                && self.world.disc_set_changed()
            {
                self.number_held_last()?;
            }
            self.redistribute(reorder)?;
            self.timing.redistribute += t0.elapsed().as_secs_f64();
            self.timing.rebuilds += 1;
        }
        let t_step = std::time::Instant::now();
        let mut result = self.world.step().map_err(PartError::from);
        let seconds = t_step.elapsed().as_secs_f64();
        self.timing.step += seconds;
        self.step_since_cut += seconds;
        if rebuilds {
            // The Lees–Edwards skin test bounds the drift of two discs within reach by the
            // whole world's 2 R_max + skin.
            self.world.pin_build_reach(self.r_max);
        }
        let t0 = std::time::Instant::now();
        // The servo walls move before the skin test: the discs they drive then take their
        // places at the end of the step from the moved walls, where the serial step puts them
        // (after its servos) and its skin test sees them. A collective call on every rank,
        // whatever its step gave.
        if self.servo.iter().any(|&s| s) {
            let moved = self.servo_step();
            result = result.and(moved);
        }
        // The serial skin test compares the largest displacement of any disc with skin/2. The
        // step's own maximum here covers the ghosts too, whose state is not yet their owners':
        // it bounds the owned discs' maximum from above, so only when it is over skin/2 does
        // the decision need the owned discs' exact maximum. Below, every rank's value is below
        // skin/2 as the serial maximum is, and the next step rebuilds on every rank exactly
        // when the serial run does (the value itself is recomputed by every step; `gather`
        // sets the exact one for checkpoints).
        // A Lees–Edwards cell compares another function of it with the skin: there the
        // exact maximum always.
        let half2 = 0.25 * self.skin * self.skin;
        let sheared = self.boundary.is_some_and(|b| b.sheared());
        let d2 = match self.world.max_displacement2() {
            d2 if d2 > half2 || sheared => self.owned_max_displacement2(),
            d2 => d2,
        };
        // Whether a sink takes an owned disc: every rank learns it from the same reduction.
        let sunk = !self.world.sinks().is_empty() && self.owned_in_sink().next().is_some();
        let mut m = [d2, result.is_err() as u8 as f64, sunk as u8 as f64];
        let t_reduce = std::time::Instant::now();
        self.comm.all_max(&mut m);
        self.timing.reduce += t_reduce.elapsed().as_secs_f64();
        result?;
        if m[1] > 0.0 {
            return Err(PartError::Elsewhere);
        }
        self.refresh_ghosts();
        self.world.set_max_displacement2(m[0]);
        // As the serial step ends: sinks, then sources, on the exact states of every disc.
        if m[2] > 0.0 {
            self.apply_sinks()?;
        }
        if self.world.sources().next().is_some() {
            self.apply_sources()?;
        }
        self.timing.exchange += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Moves the servo walls by the force on them summed over every rank in the serial order
    /// (by disc gid, then the disc's own order of wall candidates, as `World::step` sums it),
    /// and by the force on the discs they drive (a rough plate), summed in the serial order too
    /// ([`Part::carried_contacts`]): every rank sends every other one the touching contacts of
    /// its owned discs with a servo wall and with a disc a servo wall drives, and every rank
    /// sums them alike. A contact without force is left out: adding or subtracting ±0 to the
    /// running sum changes no bit of it. A collective call, made on every rank whatever its
    /// step gave (an error is told to the others by the step's reduction).
    fn servo_step(&mut self) -> Result<(), PartError> {
        let mut mine = Vec::new();
        let mut w = Writer(&mut mine);
        let wc = self.world.wall_contacts();
        for i in (0..self.gid.len()).filter(|&i| self.owned[i]) {
            let row = wc.first[i] as usize..wc.first[i + 1] as usize;
            for q in row.clone() {
                let (k, f) = (wc.wall[q] as usize, wc.state[q].force);
                if self.servo[k] && f != Vec2::ZERO {
                    w.u64(0);
                    w.u64(self.gid[i]);
                    w.u64((q - row.start) as u64 | (k as u64) << 32);
                    w.vec2(f);
                }
            }
        }
        if self.servo_driven {
            self.carried_contacts(&mut w);
        }
        self.tell_every_rank(&mine);
        // (tag, first key, second key, force): tag 0 the wall contacts (disc gid, place |
        // wall << 32); tag list | side << 2 | wall << 3 the pairs with a driven disc (list 1)
        // and those across a seam (list 2), by the gids of their two discs, side 0 for the
        // first disc's share and 1 for the second's.
        let mut all: Vec<(u64, u64, u64, Vec2)> = Vec::new();
        for b in &self.rbuf {
            let mut r = Reader::new(b);
            while !r.done() {
                let (l, a, c) = (r.u64(), r.u64(), r.u64());
                all.push((l, a, c, r.vec2()));
            }
        }
        // The serial orders: wall contacts by disc and place; a driven disc's pairs by list
        // (ordinary pairs, then across a seam), first disc, second disc, then the first disc's
        // share before the second's.
        let key = |e: &(u64, u64, u64, Vec2)| match e.0 & 3 {
            0 => (0, e.1, e.2 & 0xffff_ffff, 0),
            list => (list, e.1, e.2, (e.0 >> 2) & 1),
        };
        all.sort_unstable_by_key(key);
        let nw = self.servo.len();
        let mut force = vec![Vec2::ZERO; nw];
        let mut carried = vec![Vec2::ZERO; if self.servo_driven { nw } else { 0 }];
        for &(tag, _, c, f) in &all {
            if tag == 0 {
                force[(c >> 32) as usize] -= f;
            } else {
                carried[(tag >> 3) as usize] += f;
            }
        }
        self.world.servo_step_with(&force, &carried)?;
        Ok(())
    }

    /// Writes, for [`Part::servo_step`], the touching contacts of the owned discs' rows (and
    /// their rows of pairs across a seam) that join a disc driven by a servo wall, as
    /// (list, gid of the first disc, gid of the second, the force on the driven disc): the
    /// force on a pair's first disc counts +, on its second − (`World::step` sums the force
    /// on the discs each wall drives over the pairs in list order, then over those across a
    /// seam). The rank owning a pair's first disc has every pair of its row, with the serial
    /// bits.
    fn carried_contacts(&self, w: &mut Writer) {
        let (pairs, kind) = (self.world.pairs(), &self.world.particles().kind);
        let servo_wall = |i: usize| match kind[i] {
            DiscKind::Driven { wall, .. } if self.servo[wall as usize] => Some(wall as u64),
            _ => None,
        };
        let mut put = |list: u64, i: usize, j: usize, f: Vec2| {
            for (side, d, f) in [(0, i, f), (1, j, -f)] {
                if let Some(k) = servo_wall(d) {
                    w.u64(list | side << 2 | k << 3);
                    w.u64(self.gid[i]);
                    w.u64(self.gid[j]);
                    w.vec2(f);
                }
            }
        };
        for i in (0..pairs.discs()).filter(|&i| self.owned[i]) {
            for q in pairs.row(i) {
                let f = pairs.state[q].force;
                if f != Vec2::ZERO {
                    put(1, i, pairs.j[q] as usize, f);
                }
            }
        }
        let im = self.world.images();
        for k in (0..im.len()).filter(|&k| self.owned[im.i[k] as usize]) {
            let f = im.state[k].force;
            if f != Vec2::ZERO {
                put(2, im.i[k] as usize, im.j[k] as usize, f);
            }
        }
    }

    /// Numbers the held discs after the free ones, order kept within each, as a serial build
    /// does (`World::step`: after a change of the disc set, above one chunk): every rank tells
    /// every other one the gids of the held discs it owns; then a free disc's new gid is its
    /// old one less the held discs before it, a held disc's the count of free discs plus the
    /// held discs before it. The local discs, a part of the whole in gid order, take the same
    /// stable partition (`World::number_held_last_now`), so they stay in gid order. Called
    /// just before a redistribution (which makes the ghost exchange lists anew). A collective
    /// call.
    fn number_held_last(&mut self) -> Result<(), PartError> {
        let mut mine = Vec::new();
        let kind = &self.world.particles().kind;
        let held_here: Vec<bool> = kind.iter().map(|k| k.is_held()).collect();
        let mut w = Writer(&mut mine);
        for (i, &g) in self.gid.iter().enumerate() {
            if self.owned[i] && held_here[i] {
                w.u64(g);
            }
        }
        self.tell_every_rank(&mine);
        let mut held = Vec::with_capacity(self.held_global);
        for b in &self.rbuf {
            let mut r = Reader::new(b);
            while !r.done() {
                held.push(r.u64());
            }
        }
        held.sort_unstable();
        if held.len() != self.held_global {
            return Err(PartError::Unsupported(format!(
                "{} held discs owned over the ranks, {} expected (internal error)",
                held.len(),
                self.held_global
            )));
        }
        let free = (self.n_global - held.len()) as u64;
        let new = |g: u64, is_held: bool| {
            let before = held.partition_point(|&h| h < g) as u64;
            if is_held {
                free + before
            } else {
                g - before
            }
        };
        let n = self.gid.len();
        let order = (self.world.number_held_last_now()).unwrap_or_else(|| (0..n as u32).collect());
        let gid = (order.iter()).map(|&o| new(self.gid[o as usize], held_here[o as usize]));
        self.gid = gid.collect();
        self.owned = order.iter().map(|&o| self.owned[o as usize]).collect();
        // The ghost exchange lists no longer match the local discs after a change of the disc
        // set; the redistribution that follows makes them anew.
        for list in self.send.iter_mut().chain(self.recv.iter_mut()) {
            list.clear();
        }
        self.listed = None;
        Ok(())
    }

    /// The owned discs a sink takes: (local index, index of the first sink containing it).
    fn owned_in_sink(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (x, sinks) = (&self.world.particles().position, self.world.sinks());
        (0..x.len())
            .filter(|&i| self.owned[i])
            .filter_map(move |i| {
                let k = sinks.iter().position(|s| s.region.contains(x[i]))?;
                Some((i, k))
            })
    }

    /// Removes the discs the sinks take on every rank: each rank tells every other one the
    /// owned discs it removes (gid, sink, mass, held), all count them in gid order (the serial
    /// order of removal, so the sinks' mass sums have the serial bits), drop every local copy
    /// and renumber the remaining gids as the serial arrays close up.
    fn apply_sinks(&mut self) -> Result<(), PartError> {
        let mut mine = Vec::new();
        {
            let p = self.world.particles();
            let mut w = Writer(&mut mine);
            for (i, k) in self.owned_in_sink() {
                w.u64(self.gid[i]);
                w.u64(k as u64);
                w.f64(p.mass[i]);
                w.u64(p.kind[i].is_held() as u64);
            }
        }
        self.tell_every_rank(&mine);
        let mut gone: Vec<(u64, usize, f64, bool)> = Vec::new();
        for b in &self.rbuf {
            let mut r = Reader::new(b);
            while !r.done() {
                let (g, k, m, held) = (r.u64(), r.u64() as usize, r.f64(), r.u64() != 0);
                gone.push((g, k, m, held));
            }
        }
        gone.sort_unstable_by_key(|e| e.0);
        let removed: Vec<(usize, f64)> = gone.iter().map(|e| (e.1, e.2)).collect();
        let gids: Vec<u64> = gone.iter().map(|e| e.0).collect();
        let keep: Vec<bool> = (self.gid.iter())
            .map(|g| gids.binary_search(g).is_err())
            .collect();
        self.world.remove_discs_counted(&keep, &removed)?;
        let mut k = 0;
        for (i, _) in keep.iter().enumerate().filter(|e| *e.1) {
            let g = self.gid[i];
            self.gid[k] = g - gids.partition_point(|&x| x < g) as u64;
            self.owned[k] = self.owned[i];
            k += 1;
        }
        self.gid.truncate(k);
        self.owned.truncate(k);
        self.n_global -= gone.len();
        self.held_global -= gone.iter().filter(|e| e.3).count();
        Ok(())
    }

    /// The sources' insertions at the end of a step: every rank draws the same attempts, their
    /// spots are tested against every rank's discs (one reduction per disc placed), and the
    /// rank owning the row of the chosen spot keeps the disc, numbered as the serial run
    /// numbers it (after every disc there).
    fn apply_sources(&mut self) -> Result<(), PartError> {
        let me = self.comm.rank();
        let (comm, cuts, layout) = (&self.comm, &self.cuts, &self.layout);
        let mut kept = Vec::new();
        let n = self.world.insert_from_sources(
            |marks| comm.all_max(marks),
            |x| {
                let k = cuts.owner_at(layout, x) == me;
                kept.push(k);
                k
            },
        )?;
        for (q, &k) in kept.iter().enumerate() {
            if k {
                self.gid.push((self.n_global + q) as u64);
                self.owned.push(true);
            }
        }
        self.n_global += n;
        Ok(())
    }

    /// The largest squared displacement since the last build of a disc owned here (m²), as
    /// the serial step finds it. Branch-free: one pass over the positions; with driven discs,
    /// whose share no position shows (`World::driven_displacement2`), a pass that takes it
    /// for them instead.
    fn owned_max_displacement2(&self) -> f64 {
        let p = self.world.particles();
        let (x, xb) = (&p.position, self.world.displacement_origins());
        let driven = self.world.driven_displacement2();
        if driven.len() != x.len() {
            return (x.iter().zip(xb).zip(&self.owned)).fold(0.0f64, |m, ((&x, &b), &own)| {
                m.max(if own { (x - b).length_squared() } else { 0.0 })
            });
        }
        let share = |i: usize| match p.kind[i] {
            DiscKind::Driven { .. } => driven[i],
            _ => (x[i] - xb[i]).length_squared(),
        };
        (0..x.len())
            .filter(|&i| self.owned[i])
            .fold(0.0f64, |m, i| m.max(share(i)))
    }

    /// Sends every owned disc's kinematics to the ranks holding it as a ghost.
    fn refresh_ghosts(&mut self) {
        let p = self.world.particles();
        for (d, list) in self.send.iter().enumerate() {
            let buf = &mut self.sbuf[d];
            buf.clear();
            let mut w = Writer(buf);
            for &i in list {
                let i = i as usize;
                w.vec2(p.position[i]);
                w.vec2(p.velocity[i]);
                w.f64(p.theta[i]);
                w.f64(p.omega[i]);
            }
        }
        // Who sends what to whom is fixed by the ghost lists of the last build, so the bytes
        // go to the neighbours alone, without counts (48 bytes a ghost).
        let me = self.comm.rank();
        let to: Vec<usize> = (0..self.send.len())
            .filter(|&d| d != me && !self.send[d].is_empty())
            .collect();
        let from: Vec<(usize, usize)> = (0..self.recv.len())
            .filter(|&s| s != me && !self.recv[s].is_empty())
            .map(|s| (s, self.recv[s].len() * GHOST_BYTES))
            .collect();
        let t0 = std::time::Instant::now();
        self.comm
            .exchange_known(&self.sbuf, &mut self.rbuf, &to, &from);
        self.timing.ghosts += t0.elapsed().as_secs_f64();
        let k = self.world.kinematics_mut();
        for (s, list) in self.recv.iter().enumerate() {
            let mut r = Reader::new(&self.rbuf[s]);
            for &i in list {
                let i = i as usize;
                k.position[i] = r.vec2();
                k.velocity[i] = r.vec2();
                k.theta[i] = r.f64();
                k.omega[i] = r.f64();
            }
        }
    }

    /// At a rebuild: new slabs (at a reordering), discs to their new owners and ghosts to the
    /// ranks within reach, each with the history of the candidates it heads; at a reordering
    /// the serial renumbering by cell.
    fn redistribute(&mut self, reorder: bool) -> Result<(), PartError> {
        let size = self.comm.size();
        let me = self.comm.rank();
        let positions = self.world.particles().position.clone();
        // R_max over every disc, and with it the default skin, as a serial build finds them
        // (sources and sinks change them).
        let radius = &self.world.particles().radius;
        // And whether the exchange lists of every rank still say who holds each of its discs
        // (sinks renumber the local discs): then only the discs arriving at a rank need move.
        let stale = !(self.listed.as_ref()).is_some_and(|l| self.gid.starts_with(l));
        let mut r_max = [
            (0..radius.len())
                .filter(|&i| self.owned[i])
                .fold(0.0, |m: f64, i| m.max(radius[i])),
            stale as u8 as f64,
        ];
        self.comm.all_max(&mut r_max);
        self.r_max = r_max[0];
        let lists_current = r_max[1] == 0.0;
        if self.default_skin {
            self.skin = 0.2 * self.r_max;
            self.world.pin_skin(self.skin);
        }
        self.band = self.band_rows();
        // A world that is never reordered keeps its numbering, but by default its slabs
        // follow the discs at every rebuild (a small world with sources starts empty).
        let small = self.n_global <= CHUNK_DISCS;
        let recut = match self.rebalance_every {
            None => reorder || small,
            Some(0) => false,
            Some(every) => self.world.builds().is_multiple_of(every),
        };
        if reorder || (small && recut) {
            // The serial layout: the box of every position, the whole count.
            let mut b = [f64::NEG_INFINITY; 4];
            for (_, x) in positions.iter().enumerate().filter(|(i, _)| self.owned[*i]) {
                b = [b[0].max(-x.x), b[1].max(-x.y), b[2].max(x.x), b[3].max(x.y)];
            }
            self.comm.all_max(&mut b);
            let (lo, hi) = if self.n_global == 0 {
                (Vec2::ZERO, Vec2::ZERO) // as `CellLayout::bounds` of no disc
            } else {
                (Vec2::new(-b[0], -b[1]), Vec2::new(b[2], b[3]))
            };
            self.layout = Self::layout_for(lo, hi, self.n_global, self.r_max, self.skin)?;
            if !recut {
                self.keep_cuts_in_place();
            }
        }
        if recut {
            let mut discs: Vec<(Vec2, f64)> = (positions.iter().enumerate())
                .filter(|(i, _)| self.owned[*i])
                .map(|(i, &x)| (x, self.weight(i)))
                .collect();
            // Measured time per unit of modelled work (`Balance::Time`; 1 otherwise).
            let factor = self.time_factor(discs.iter().map(|d| d.1).sum());
            if factor != 1.0 {
                discs.iter_mut().for_each(|d| d.1 *= factor);
            }
            self.step_since_cut = 0.0;
            self.cut_anew(&discs, true)?;
            self.timing.recuts += 1;
        }
        self.band = self.band_rows();
        let owned_x = (positions.iter().zip(&self.owned)).filter_map(|(&x, &o)| o.then_some(x));
        let owned_x: Vec<Vec2> = if self.boundary.is_some_and(|b| b.py) {
            owned_x.collect()
        } else {
            Vec::new()
        };
        self.set_seams(owned_x.into_iter(), true);
        // Only the discs arriving at a rank move; a reordering then renumbers them in place.
        if lists_current {
            self.migrate()?;
            return if reorder {
                self.renumber_in_place()
            } else {
                Ok(())
            };
        }
        for b in &mut self.sbuf {
            b.clear();
        }
        let mut hold = Holders::default();
        for (i, &x) in positions.iter().enumerate() {
            if !self.owned[i] {
                continue;
            }
            let owner = self.holders(x, &mut hold);
            self.timing.moved += hold.ranks.len() as u64;
            for &d in &hold.ranks {
                write_disc(
                    &mut self.sbuf[d],
                    &self.world,
                    &self.gid,
                    i,
                    d == owner,
                    false,
                );
            }
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
        let mut recs = Records::default();
        for s in 0..size {
            read_discs(&self.rbuf[s], &mut recs);
        }
        if !reorder {
            return self.install(recs, None, false);
        }
        // The serial reordering: by cell (row-major), within a cell by old index, held discs
        // after every free one. This rank's owned discs are a contiguous run of it.
        let held_last = self.held_global > 0;
        let key = |d: &codec::DiscRec| {
            let cell = self.layout.index(d.x) as u64;
            (held_last && d.kind.is_held(), cell, d.gid)
        };
        let mut mine: Vec<(bool, u64, u64)> =
            recs.discs.iter().filter(|d| d.owned).map(key).collect();
        mine.sort_unstable();
        let mut map: Vec<(u64, u64)> = Vec::with_capacity(recs.discs.len());
        map.extend(mine.iter().map(|k| k.2).zip(self.number_owned(&mine)));
        // The ghosts' new numbers from their owners, along the ghost lists of the new slabs.
        for b in &mut self.sbuf {
            b.clear();
        }
        map.sort_unstable();
        let owned_recs: Vec<(u64, Vec2)> = recs
            .discs
            .iter()
            .filter(|d| d.owned)
            .map(|d| (d.gid, d.x))
            .collect();
        let mut hold = Holders::default();
        for &(g, x) in &owned_recs {
            self.holders(x, &mut hold);
            let ng = map
                .binary_search_by_key(&g, |e| e.0)
                .map_or(u64::MAX, |k| map[k].1);
            for &d in hold.ranks.iter().filter(|&&d| d != me) {
                let mut w = Writer(&mut self.sbuf[d]);
                w.u64(g);
                w.u64(ng);
            }
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
        for s in 0..size {
            let mut r = Reader::new(&self.rbuf[s]);
            while !r.done() {
                let g = r.u64();
                map.push((g, r.u64()));
            }
        }
        map.sort_unstable();
        self.install(recs, Some(&map), false)
    }

    /// The serial reordering's numbers of this rank's owned discs, given their keys (held
    /// last, cell, old gid) sorted (a collective call). The serial order is free discs before
    /// held ones, then by cell row, then along the row — through the column blocks of the
    /// row's slab from left to right — then by old gid: so every rank counts its discs per
    /// (held, row) in its block's place, one sum over the ranks gives each (held, row, block)
    /// its count, and the counts before a rank's place are the number of its first disc there.
    /// With slabs (one block per slab) a rank's discs are one run of each kind.
    fn number_owned(&self, mine: &[(bool, u64, u64)]) -> Vec<u64> {
        let (columns, nx, ny) = (self.cuts.columns, self.layout.nx as u64, self.layout.ny);
        let block = self.comm.rank() % columns;
        let place = |k: &(bool, u64, u64)| {
            let row = (k.1 / nx) as usize;
            ((k.0 as usize) * ny + row) * columns + block
        };
        let mut counts = vec![0.0; 2 * ny * columns];
        for k in mine {
            counts[place(k)] += 1.0;
        }
        self.comm.all_sum(&mut counts);
        // Exclusive prefix sums: the discs before each place.
        let mut before = 0.0;
        for c in &mut counts {
            (*c, before) = (before, before + *c);
        }
        (mine.iter())
            .map(|k| {
                let slot = &mut counts[place(k)];
                *slot += 1.0;
                *slot as u64 - 1
            })
            .collect()
    }

    /// The whole world, gathered on rank 0 in the serial order (`None` on the other ranks; a
    /// collective call): the state a serial run would hold, for its hash and checkpoints.
    pub fn gather(&mut self) -> Result<Option<World>, PartError> {
        let mut d2 = [self.owned_max_displacement2()];
        self.comm.all_max(&mut d2);
        for b in &mut self.sbuf {
            b.clear();
        }
        for i in (0..self.gid.len()).filter(|&i| self.owned[i]) {
            write_disc(&mut self.sbuf[0], &self.world, &self.gid, i, true, true);
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
        if self.comm.rank() != 0 {
            return Ok(None);
        }
        let mut recs = Records::default();
        for b in &self.rbuf {
            read_discs(b, &mut recs);
        }
        let (inc, gen) = (self.world.pairs().incremental, self.world.pairs().general);
        let image_recs = std::mem::take(&mut recs.images);
        let (p, pairs, walls, x_build, gid, _) = assemble(recs, inc, gen);
        let images = assemble_images(image_recs, &gid, inc, gen);
        let mut state = self.world.to_state();
        state.images = images;
        state.params = self.params.clone();
        state.particles = p;
        state.pairs = pairs;
        state.wall_contacts = walls;
        state.x_build = x_build;
        state.max_disp2 = d2[0];
        let mut whole = World::from_state(state)?;
        // Not part of the state (nor of checkpoints), but of the world's next step.
        if self.world.has_external_forces() {
            let (f, t) = self.world.external_forces_by_id();
            whole.set_external_forces_by_id(f.to_vec(), t.to_vec())?;
        }
        Ok(Some(whole))
    }
}

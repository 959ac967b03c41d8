//! Discs and their contact history as bytes, for migration, ghosts and gathering.
//!
//! A disc record is its serial index (`gid`), its whole state, its position at the last build,
//! and its rows of the candidate lists: the disc–disc pairs it heads (partners by gid) and its
//! disc–wall candidates, each with its history, and on a periodic cell the pairs across a
//! seam it heads (partner by gid, with the image of the partner). Little-endian throughout.

use dem2d_engine::contact::store::{ContactState, PairList, WallContactList};
use dem2d_engine::{DiscKind, Image, ImagePairs, ModelState, Particles, Vec2, World};

/// Writes little-endian values into a byte buffer.
pub struct Writer<'a>(pub &'a mut Vec<u8>);

impl Writer<'_> {
    /// A u64.
    pub fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    /// An f64 by its bits.
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    /// A 2-vector.
    pub fn vec2(&mut self, v: Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
}

/// Reads what a [`Writer`] wrote, in the same order.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }
    /// Whether everything was read.
    pub fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    /// A u64 (0 past the end: a message is read only as far as it was written).
    pub fn u64(&mut self) -> u64 {
        let end = (self.at + 8).min(self.bytes.len());
        let mut b = [0u8; 8];
        b[..end - self.at].copy_from_slice(&self.bytes[self.at..end]);
        self.at += 8;
        u64::from_le_bytes(b)
    }
    /// An f64.
    pub fn f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }
    /// A 2-vector.
    pub fn vec2(&mut self) -> Vec2 {
        let x = self.f64();
        Vec2::new(x, self.f64())
    }
}

/// One disc of a record set.
#[derive(Debug, Clone, Copy)]
pub struct DiscRec {
    /// Index in the serial run's arrays.
    pub gid: u64,
    /// Whether the receiving rank owns it (else it is a ghost there).
    pub owned: bool,
    /// Stable id.
    pub id: u32,
    /// Position (m), velocity (m/s), angle (rad), spin (rad/s).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// Angle (rad).
    pub theta: f64,
    /// Spin (rad/s).
    pub omega: f64,
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// 1/m (1/kg).
    pub inv_mass: f64,
    /// 1/I (1/(kg m²)).
    pub inv_inertia: f64,
    /// Material index.
    pub material: u16,
    /// Free, fixed or driven.
    pub kind: DiscKind,
    /// Position at the last build (m).
    pub x_build: Vec2,
}

/// A disc–disc candidate by the gids of its two discs, with its history.
#[derive(Debug, Clone, Copy)]
pub struct PairRec {
    /// The two discs (gids).
    pub a: u64,
    /// Second disc.
    pub b: u64,
    /// Tangential spring (N).
    pub f_s: f64,
    /// Normal spring (N), incremental mode.
    pub f_n: f64,
    /// History slots of the general models.
    pub model: ModelState,
    /// The last step's forces (zero unless written with every candidate).
    pub last: Last,
}

/// A candidate's force on its first body during the last step (N), its F_s + D_s (N) and
/// whether they were sent (with every candidate, for a gathered or split world: outputs and
/// checkpoints read them; a rebuild recomputes them before anyone does).
#[derive(Debug, Clone, Copy, Default)]
pub struct Last {
    /// Whether the record carries them (else they are zero, and so is the pure torque).
    pub sent: bool,
    /// Force (N).
    pub force: Vec2,
    /// F_s + D_s (N).
    pub f_t: f64,
}

/// A disc–wall candidate by disc gid, with its history.
#[derive(Debug, Clone, Copy)]
pub struct WallRec {
    /// Disc gid.
    pub disc: u64,
    /// Wall index.
    pub wall: u16,
    /// Tangential spring (N).
    pub f_s: f64,
    /// Normal spring (N), incremental mode.
    pub f_n: f64,
    /// Side of the wall.
    pub side: i8,
    /// History slots of the general models.
    pub model: ModelState,
    /// The last step's forces (zero unless written with every candidate).
    pub last: Last,
}

/// A disc–disc candidate across a periodic seam: the two discs by gid (a < b), the image of
/// b seen by a, and the history. Keyed by the pair of gids and the image.
#[derive(Debug, Clone, Copy)]
pub struct ImageRec {
    /// The disc heading the pair (gid).
    pub a: u64,
    /// The second disc (gid, > a).
    pub b: u64,
    /// The image of b seen by a (cells along x, y).
    pub image: Image,
    /// Tangential spring (N).
    pub f_s: f64,
    /// Normal spring (N), incremental mode.
    pub f_n: f64,
    /// History slots of the general models.
    pub model: ModelState,
    /// The last step's forces (zero unless written with every candidate).
    pub last: Last,
}

/// Discs with their candidates, as read from one or more messages.
#[derive(Debug, Default)]
pub struct Records {
    /// Discs.
    pub discs: Vec<DiscRec>,
    /// Disc–disc candidates.
    pub pairs: Vec<PairRec>,
    /// Disc–wall candidates.
    pub walls: Vec<WallRec>,
    /// Disc–disc candidates across a periodic seam.
    pub images: Vec<ImageRec>,
}

/// An image pair's key: the partner's gid (below 2^48) with the image in the top two bytes.
pub(crate) fn image_key(gid: u64, img: Image) -> u64 {
    gid | (img[0] as u8 as u64) << 48 | (img[1] as u8 as u64) << 56
}

fn model_slots(w: &mut Writer, m: &ModelState) {
    for s in m.slots {
        w.f64(s);
    }
    w.f64(m.torque);
}

fn read_model(r: &mut Reader) -> ModelState {
    let mut m = ModelState::default();
    for s in &mut m.slots {
        *s = r.f64();
    }
    m.torque = r.f64();
    m
}

/// Appends disc `i` of `world` (its serial index `gid[i]`) to `out`: its state, and its rows —
/// every candidate when `all`, else only those with history (a rebuild finds the others).
pub fn write_disc(out: &mut Vec<u8>, world: &World, gid: &[u64], i: usize, owned: bool, all: bool) {
    let p = world.particles();
    let mut w = Writer(out);
    w.u64(gid[i]);
    w.u64(owned as u64 | (p.id[i] as u64) << 1);
    w.vec2(p.position[i]);
    w.vec2(p.velocity[i]);
    w.f64(p.theta[i]);
    w.f64(p.omega[i]);
    w.f64(p.radius[i]);
    w.f64(p.mass[i]);
    w.f64(p.inv_mass[i]);
    w.f64(p.inv_inertia[i]);
    w.u64(p.material[i] as u64);
    match p.kind[i] {
        DiscKind::Free => w.u64(0),
        DiscKind::Fixed => w.u64(1),
        DiscKind::Driven {
            wall,
            anchor,
            theta0,
        } => {
            w.u64(2 | (wall as u64) << 8);
            w.vec2(anchor);
            w.f64(theta0);
        }
    }
    let xb = world
        .build_positions()
        .get(i)
        .copied()
        .unwrap_or(p.position[i]);
    w.vec2(xb);
    let pairs = world.pairs();
    let rows = if i < pairs.discs() {
        pairs.row(i)
    } else {
        0..0
    };
    let h = Held(&pairs.state, &pairs.f_n, &pairs.model);
    h.write(&mut w, rows, all, |q| gid[pairs.j[q] as usize]);
    let wc = world.wall_contacts();
    let rows = if i + 1 < wc.first.len() {
        wc.first[i] as usize..wc.first[i + 1] as usize
    } else {
        0..0
    };
    let h = Held(&wc.state, &wc.f_n, &wc.model);
    h.write(&mut w, rows, all, |q| {
        wc.wall[q] as u64 | ((wc.side[q] as u8 as u64) << 16)
    });
    // The pairs across a seam that disc i heads (the list is sorted by i).
    let im = world.images();
    let from = im.i.partition_point(|&a| (a as usize) < i);
    let to = from + im.i[from..].partition_point(|&a| a as usize == i);
    let h = Held(&im.state, &im.f_n, &im.model);
    h.write(&mut w, from..to, all, |k| {
        image_key(gid[im.j[k] as usize], im.image[k])
    });
}

/// The history arrays of a candidate list, read: springs, normal springs (empty unless
/// incremental), model slots (empty unless general).
struct Held<'a>(&'a [ContactState], &'a [f64], &'a [ModelState]);

impl Held<'_> {
    fn has_history(&self, q: usize) -> bool {
        let f_n = self.1.get(q).copied().unwrap_or(0.0);
        let slots = self
            .2
            .get(q)
            .is_some_and(|m| m.slots.iter().any(|&s| s != 0.0));
        self.0[q].f_s != 0.0 || f_n != 0.0 || slots
    }

    /// Writes the candidates `rows` (all, or those with history): their count (its top bit
    /// set when all, which also carries the last step's forces), then for each `key(q)` and
    /// its history.
    fn write(
        &self,
        w: &mut Writer,
        rows: std::ops::Range<usize>,
        all: bool,
        key: impl Fn(usize) -> u64,
    ) {
        let chosen = || rows.clone().filter(|&q| all || self.has_history(q));
        w.u64(chosen().count() as u64 | u64::from(all) << 63);
        for q in chosen() {
            self.write_entry(w, q, key(q));
            if all {
                w.vec2(self.0[q].force);
                w.f64(self.0[q].f_t);
            }
        }
    }

    /// Candidate `q`'s key and history (F_s, F_n, slots), as [`read_entry`] reads them.
    fn write_entry(&self, w: &mut Writer, q: usize, key: u64) {
        w.u64(key);
        w.f64(self.0[q].f_s);
        w.f64(self.1.get(q).copied().unwrap_or(0.0));
        model_slots(w, &self.2.get(q).copied().unwrap_or_default());
    }
}

/// Whether disc–disc candidate `q` of `pairs` has a history to carry (what a disc record
/// written without `all` sends).
pub fn pair_has_history(pairs: &PairList, q: usize) -> bool {
    Held(&pairs.state, &pairs.f_n, &pairs.model).has_history(q)
}

/// Whether pair `k` across a seam of `images` has a history to carry.
pub fn image_has_history(images: &ImagePairs, k: usize) -> bool {
    Held(&images.state, &images.f_n, &images.model).has_history(k)
}

/// Appends a candidate that a disc arriving at a rank shares with a disc the rank holds
/// already (so that neither disc's record carries it): its heading disc `a` (gid), the key
/// (the partner's gid, or [`image_key`] for a pair across a seam, with `image` set) and the
/// history of candidate `q` of `pairs` or of `images`. [`read_loose`] reads them back.
pub fn write_loose(out: &mut Vec<u8>, a: u64, key: u64, q: usize, list: LooseFrom) {
    let mut w = Writer(out);
    let image = matches!(list, LooseFrom::Images(_));
    w.u64(a | u64::from(image) << 63);
    match list {
        LooseFrom::Pairs(p) => Held(&p.state, &p.f_n, &p.model).write_entry(&mut w, q, key),
        LooseFrom::Images(im) => Held(&im.state, &im.f_n, &im.model).write_entry(&mut w, q, key),
    }
}

/// Where [`write_loose`] takes a candidate from.
#[derive(Clone, Copy)]
pub enum LooseFrom<'a> {
    /// The ordinary disc–disc candidates.
    Pairs(&'a PairList),
    /// The pairs across a periodic seam.
    Images(&'a ImagePairs),
}

/// Reads what [`write_loose`] wrote, every entry of `bytes`, into `into` (its pairs and its
/// pairs across a seam).
pub fn read_loose(bytes: &[u8], into: &mut Records) {
    let mut r = Reader::new(bytes);
    while !r.done() {
        let head = r.u64();
        let a = head & !(1 << 63);
        let (key, f_s, f_n, model, last) = read_entry(&mut r, false);
        if head >> 63 == 1 {
            into.images.push(image_rec(a, key, f_s, f_n, model, last));
        } else {
            into.pairs.push(PairRec {
                a,
                b: key,
                f_s,
                f_n,
                model,
                last,
            });
        }
    }
}

/// A pair across a seam from its heading disc's gid and its key ([`image_key`]).
fn image_rec(a: u64, key: u64, f_s: f64, f_n: f64, model: ModelState, last: Last) -> ImageRec {
    ImageRec {
        a,
        b: key & ((1 << 48) - 1),
        image: [(key >> 48) as u8 as i8, (key >> 56) as u8 as i8],
        f_s,
        f_n,
        model,
        last,
    }
}

/// One candidate as [`Held::write`] wrote it: key, F_s, F_n, slots, and the last step's
/// forces if `sent`.
fn read_entry(r: &mut Reader, sent: bool) -> (u64, f64, f64, ModelState, Last) {
    let key = r.u64();
    let (f_s, f_n) = (r.f64(), r.f64());
    let model = read_model(r);
    let last = if sent {
        Last {
            sent,
            force: r.vec2(),
            f_t: r.f64(),
        }
    } else {
        Last::default()
    };
    (key, f_s, f_n, model, last)
}

/// The count word of [`Held::write`]: the count and whether the last forces follow.
fn read_count(r: &mut Reader) -> (u64, bool) {
    let c = r.u64();
    (c & !(1 << 63), c >> 63 == 1)
}

/// Reads every disc record of `bytes` into `into`.
pub fn read_discs(bytes: &[u8], into: &mut Records) {
    let mut r = Reader::new(bytes);
    while !r.done() {
        let gid = r.u64();
        let flags = r.u64();
        let x = r.vec2();
        let v = r.vec2();
        let (theta, omega, radius) = (r.f64(), r.f64(), r.f64());
        let (mass, inv_mass, inv_inertia) = (r.f64(), r.f64(), r.f64());
        let material = r.u64() as u16;
        let k = r.u64();
        let kind = match k & 0xff {
            0 => DiscKind::Free,
            1 => DiscKind::Fixed,
            _ => {
                let anchor = r.vec2();
                DiscKind::Driven {
                    wall: (k >> 8) as u16,
                    anchor,
                    theta0: r.f64(),
                }
            }
        };
        let x_build = r.vec2();
        into.discs.push(DiscRec {
            gid,
            owned: flags & 1 == 1,
            id: (flags >> 1) as u32,
            x,
            v,
            theta,
            omega,
            radius,
            mass,
            inv_mass,
            inv_inertia,
            material,
            kind,
            x_build,
        });
        let (count, sent) = read_count(&mut r);
        for _ in 0..count {
            let (b, f_s, f_n, model, last) = read_entry(&mut r, sent);
            let (a, model) = (gid, model);
            into.pairs.push(PairRec {
                a,
                b,
                f_s,
                f_n,
                model,
                last,
            });
        }
        let (count, sent) = read_count(&mut r);
        for _ in 0..count {
            let (ws, f_s, f_n, model, last) = read_entry(&mut r, sent);
            let (wall, side) = (ws as u16, (ws >> 16) as u8 as i8);
            let disc = gid;
            into.walls.push(WallRec {
                disc,
                wall,
                side,
                f_s,
                f_n,
                model,
                last,
            });
        }
        let (count, sent) = read_count(&mut r);
        for _ in 0..count {
            let (key, f_s, f_n, model, last) = read_entry(&mut r, sent);
            into.images.push(image_rec(gid, key, f_s, f_n, model, last));
        }
    }
}

/// The pairs across a seam of `images` between discs of `gid` (ascending: the local order of
/// [`assemble`]) as the engine's list, sorted by (i, j); `incremental` and `general` say which
/// history it keeps.
pub fn assemble_images(
    mut images: Vec<ImageRec>,
    gid: &[u64],
    incremental: bool,
    general: bool,
) -> ImagePairs {
    let index = |g: u64| gid.binary_search(&g).ok().map(|k| k as u32);
    images.sort_unstable_by_key(|e| (e.a, e.b));
    images.dedup_by_key(|e| (e.a, e.b));
    let mut out = ImagePairs::default();
    for e in &images {
        let (Some(i), Some(j)) = (index(e.a), index(e.b)) else {
            continue;
        };
        // The last step's forces and pure torque when they were sent (a gathered world's
        // outputs read them), else zero: the next step recomputes them before anyone reads.
        let state = ContactState {
            f_s: e.f_s,
            force: e.last.force,
            f_t: e.last.f_t,
        };
        let torque = if e.last.sent { e.model.torque } else { 0.0 };
        let model = ModelState { torque, ..e.model };
        let (f_n, model) = (incremental.then_some(e.f_n), general.then_some(model));
        out.push(i, j, e.image, state, f_n, model);
    }
    out
}

/// The history arrays of a candidate list: springs, normal springs, model slots.
struct History<'a>(
    &'a mut Vec<ContactState>,
    &'a mut Vec<f64>,
    &'a mut Vec<ModelState>,
);

impl History<'_> {
    /// Appends one candidate's history (F_s, F_n, slots), F_n only if `incremental` and the
    /// slots only if `general`, with the last step's forces (and pure torque) if they were
    /// sent.
    fn push(
        self,
        (f_s, f_n, model, last): (f64, f64, ModelState, Last),
        incremental: bool,
        general: bool,
    ) {
        self.0.push(ContactState {
            f_s,
            force: last.force,
            f_t: last.f_t,
        });
        if incremental {
            self.1.push(f_n);
        }
        if general {
            let torque = if last.sent { model.torque } else { 0.0 };
            self.2.push(ModelState { torque, ..model });
        }
    }
}

/// Row counts (in `first[1..]`) to row offsets.
fn running_sum(first: &mut [u32]) {
    for k in 1..first.len() {
        first[k] += first[k - 1];
    }
}

/// Appends the disc of `d` to `p`.
pub fn push_disc(p: &mut Particles, d: &DiscRec) {
    p.id.push(d.id);
    p.position.push(d.x);
    p.velocity.push(d.v);
    p.theta.push(d.theta);
    p.omega.push(d.omega);
    p.radius.push(d.radius);
    p.mass.push(d.mass);
    p.inv_mass.push(d.inv_mass);
    p.inv_inertia.push(d.inv_inertia);
    p.material.push(d.material);
    p.kind.push(d.kind);
}

/// The discs of `recs` in ascending gid order as arrays, with their candidate lists (pairs
/// and wall candidates of discs not among them dropped), for [`World::replace_discs`] or a
/// whole world's state: (particles, pairs, wall candidates, positions at the last build, gids,
/// owned flags). `incremental` and `general` say which history the lists keep.
pub fn assemble(
    mut recs: Records,
    incremental: bool,
    general: bool,
) -> (
    Particles,
    PairList,
    WallContactList,
    Vec<Vec2>,
    Vec<u64>,
    Vec<bool>,
) {
    recs.discs.sort_unstable_by_key(|d| d.gid);
    let gid: Vec<u64> = recs.discs.iter().map(|d| d.gid).collect();
    let index = |g: u64| gid.binary_search(&g).ok();
    let mut p = Particles::default();
    p.reserve_exact(recs.discs.len());
    let mut x_build = Vec::with_capacity(recs.discs.len());
    let mut owned = Vec::with_capacity(recs.discs.len());
    for d in &recs.discs {
        push_disc(&mut p, d);
        x_build.push(d.x_build);
        owned.push(d.owned);
    }
    let n = gid.len();
    // Disc–disc candidates by local index, (lower, higher), sorted; a pair whose order a
    // renumbering flipped has its history slots seen from the other disc, as
    // `PairList::remap` turns them in a serial run (the rolling spring changes sign).
    let mut pairs: Vec<(u32, u32, PairRec)> = recs
        .pairs
        .iter()
        .filter_map(|e| {
            let (a, b) = (index(e.a)?, index(e.b)?);
            let e = if a < b {
                *e
            } else {
                PairRec {
                    model: e.model.swapped(),
                    ..*e
                }
            };
            Some((a.min(b) as u32, a.max(b) as u32, e))
        })
        .collect();
    pairs.sort_unstable_by_key(|e| (e.0, e.1));
    pairs.dedup_by_key(|e| (e.0, e.1));
    let mut list = PairList {
        incremental,
        general,
        ..PairList::default()
    };
    list.first = vec![0; n + 1];
    for &(a, b, e) in &pairs {
        list.first[a as usize + 1] += 1;
        list.j.push(b);
        let h = History(&mut list.state, &mut list.f_n, &mut list.model);
        h.push((e.f_s, e.f_n, e.model, e.last), incremental, general);
    }
    running_sum(&mut list.first);
    let mut walls: Vec<(u32, WallRec)> = recs
        .walls
        .iter()
        .filter_map(|e| Some((index(e.disc)? as u32, *e)))
        .collect();
    walls.sort_unstable_by_key(|e| (e.0, e.1.wall));
    let mut wl = WallContactList {
        incremental,
        general,
        ..WallContactList::default()
    };
    wl.first = vec![0; n + 1];
    for &(i, e) in &walls {
        wl.first[i as usize + 1] += 1;
        wl.wall.push(e.wall);
        wl.disc.push(i);
        wl.side.push(e.side);
        let h = History(&mut wl.state, &mut wl.f_n, &mut wl.model);
        h.push((e.f_s, e.f_n, e.model, e.last), incremental, general);
    }
    running_sum(&mut wl.first);
    (p, list, wl, x_build, gid, owned)
}

//! The redistribution at a rebuild that renumbers nothing: only the discs arriving at a rank
//! move, with the history they share with the discs there.
//!
//! Every rank holding a disc has its exact position (the owner's, or the ghost refreshed from
//! it after the last step), and every rank computes the same slabs and ghost bands, so each
//! rank decides by itself which of its discs it keeps (as owner or ghost) and which it drops.
//! The owner of a disc knows from its exchange lists which ranks hold it already; it sends the
//! disc only to the ranks that will hold it and do not: its record (state, wall candidates and
//! the disc–disc pairs it heads, each with its history), and every pair with history between
//! it and a disc that such a rank holds already, headed by the latter (a *loose* pair).
//!
//! Why the histories stay exact: a pair's history is a function of the two discs' states
//! alone, which every rank holding both has exactly at every step; a rank that held both at
//! the last build has the pair in its lists since then (its lists are the serial ones
//! restricted to its discs), so it keeps it, and a rank that did not gets it from the owner
//! of the disc that arrives, which has every candidate of the discs it owns.

use crate::codec::{
    image_has_history, image_key, pair_has_history, push_disc, read_discs, read_loose, write_disc,
    write_loose, LooseFrom, Reader, Records, Writer,
};
use crate::comm::Comm;
use crate::{Holders, Part, PartError};
use dem2d_engine::contact::store::{ContactState, PairList, WallContactList};
use dem2d_engine::{ImagePairs, ModelState, Particles};

/// The ranks holding each local disc after the coming build, as rows (`first`, `rank`), and
/// the rows of ranks it is sent to (`fresh_first`, `fresh`: those that do not hold it yet).
#[derive(Default)]
struct Plan {
    first: Vec<u32>,
    rank: Vec<u32>,
    owner: Vec<u32>,
    fresh_first: Vec<u32>,
    fresh: Vec<u32>,
}

impl Plan {
    fn holds(&self, i: usize, d: usize) -> bool {
        let row = self.first[i] as usize..self.first[i + 1] as usize;
        self.rank[row].contains(&(d as u32))
    }

    fn fresh(&self, i: usize) -> &[u32] {
        &self.fresh[self.fresh_first[i] as usize..self.fresh_first[i + 1] as usize]
    }
}

/// One candidate's history as a list keeps it.
type Entry = (ContactState, Option<f64>, Option<ModelState>);

impl<C: Comm> Part<C> {
    /// The redistribution at a rebuild without renumbering (the slabs, ghost band and seams
    /// already set for the coming build): each rank drops the discs it no longer holds, keeps
    /// the others with their lists, and receives the discs that arrive, with their history.
    pub(crate) fn migrate(&mut self) -> Result<(), PartError> {
        let (me, size) = (self.comm.rank(), self.comm.size());
        let plan = self.plan();
        let n = self.gid.len();
        for b in &mut self.sbuf {
            b.clear();
        }
        // Per rank: the disc records (their bytes first, counted), then the loose pairs.
        let mut loose: Vec<Vec<u8>> = vec![Vec::new(); size];
        for i in (0..n).filter(|&i| self.owned[i]) {
            for &d in plan.fresh(i) {
                let owned_there = plan.owner[i] == d;
                write_disc(
                    &mut loose[d as usize],
                    &self.world,
                    &self.gid,
                    i,
                    owned_there,
                    false,
                );
                self.timing.moved += 1;
            }
        }
        for (d, recs) in loose.iter_mut().enumerate() {
            let buf = &mut self.sbuf[d];
            Writer(buf).u64(recs.len() as u64);
            buf.append(recs);
        }
        let (pairs, images) = (self.world.pairs(), self.world.images());
        // Loose pairs go only with a disc that moves to a rank: none when none moves.
        let moving = if plan.fresh.is_empty() {
            0
        } else {
            pairs.discs()
        };
        for a in 0..moving {
            for q in pairs.row(a) {
                let b = pairs.j[q] as usize;
                if plan.fresh(b).is_empty() || !pair_has_history(pairs, q) {
                    continue;
                }
                for &d in plan.fresh(b) {
                    if plan.holds(a, d as usize) && !plan.fresh(a).contains(&d) {
                        let (ga, gb) = (self.gid[a], self.gid[b]);
                        write_loose(
                            &mut self.sbuf[d as usize],
                            ga,
                            gb,
                            q,
                            LooseFrom::Pairs(pairs),
                        );
                    }
                }
            }
        }
        for k in 0..if moving > 0 { images.len() } else { 0 } {
            let (a, b) = (images.i[k] as usize, images.j[k] as usize);
            if plan.fresh(b).is_empty() || !image_has_history(images, k) {
                continue;
            }
            for &d in plan.fresh(b) {
                if plan.holds(a, d as usize) && !plan.fresh(a).contains(&d) {
                    let key = image_key(self.gid[b], images.image[k]);
                    let buf = &mut self.sbuf[d as usize];
                    write_loose(buf, self.gid[a], key, k, LooseFrom::Images(images));
                }
            }
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
        let mut recs = Records::default();
        for (s, bytes) in self.rbuf.iter().enumerate() {
            if s == me || bytes.is_empty() {
                continue;
            }
            let len = u64::from_le_bytes(bytes[..8].try_into().unwrap_or([0; 8])) as usize;
            let (discs, rest) = bytes[8..].split_at(len.min(bytes.len() - 8));
            read_discs(discs, &mut recs);
            read_loose(rest, &mut recs);
        }
        let keep: Vec<bool> = (0..n).map(|i| plan.holds(i, me)).collect();
        let owned: Vec<bool> = (0..n).map(|i| plan.owner[i] as usize == me).collect();
        if recs.discs.is_empty() && keep.iter().all(|&k| k) {
            // The same discs: the world's own rebuild carries every list over.
            self.set_exchange_lists_from(&plan, &owned);
            self.owned = owned;
            self.listed = Some(self.gid.clone());
            return Ok(());
        }
        self.install_merged(recs, &keep, &owned)
    }

    /// The serial reordering by cell, after [`Part::migrate`] under the new slabs: each rank
    /// numbers its owned discs (held last, then by cell, then by old gid, from the counts of
    /// the ranks before it), sends the new numbers of its discs along the ghost lists (in
    /// the order of the old gids on both sides), and renumbers its world in place.
    pub(crate) fn renumber_in_place(&mut self) -> Result<(), PartError> {
        let n = self.gid.len();
        let held_last = self.held_global > 0;
        let (p, layout) = (self.world.particles(), &self.layout);
        let mut mine: Vec<(bool, u64, u64)> = (0..n)
            .filter(|&i| self.owned[i])
            .map(|i| {
                let cell = layout.index(p.position[i]) as u64;
                (held_last && p.kind[i].is_held(), cell, i as u64)
            })
            .collect();
        mine.sort_unstable();
        let mut new_gid = vec![u64::MAX; n];
        // The keys' old gids in gid order are the local indices (the same order).
        for (k, g) in mine.iter().zip(self.number_owned(&mine)) {
            new_gid[k.2 as usize] = g;
        }
        for (d, list) in self.send.iter().enumerate() {
            let buf = &mut self.sbuf[d];
            buf.clear();
            let mut w = Writer(buf);
            for &i in list {
                w.u64(new_gid[i as usize]);
            }
        }
        self.comm.exchange(&mut self.sbuf, &mut self.rbuf);
        for (s, list) in self.recv.iter().enumerate() {
            let mut r = Reader::new(&self.rbuf[s]);
            for &i in list {
                new_gid[i as usize] = r.u64();
            }
        }
        if new_gid.contains(&u64::MAX) {
            return Err(PartError::Unsupported(
                "a ghost disc got no new number at a reordering (internal error)".into(),
            ));
        }
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.sort_unstable_by_key(|&i| new_gid[i as usize]);
        self.world.renumber_discs(&order)?;
        self.gid = order.iter().map(|&i| new_gid[i as usize]).collect();
        self.owned = order.iter().map(|&i| self.owned[i as usize]).collect();
        let positions = self.world.particles().position.clone();
        let owned = std::mem::take(&mut self.owned);
        self.set_exchange_lists(&positions, &owned);
        self.owned = owned;
        self.listed = Some(self.gid.clone());
        Ok(())
    }

    /// The ghost exchange lists from the plan's rows, for the discs it was made for (what
    /// `set_exchange_lists` finds again from their positions).
    fn set_exchange_lists_from(&mut self, plan: &Plan, owned: &[bool]) {
        let me = self.comm.rank() as u32;
        for list in self.send.iter_mut().chain(self.recv.iter_mut()) {
            list.clear();
        }
        for (i, &mine) in owned.iter().enumerate() {
            if mine {
                let row = plan.first[i] as usize..plan.first[i + 1] as usize;
                for &d in plan.rank[row].iter().filter(|&&d| d != me) {
                    self.send[d as usize].push(i as u32);
                }
            } else {
                self.recv[plan.owner[i] as usize].push(i as u32);
            }
        }
    }

    /// Who holds each local disc after the coming build, and which ranks it is sent to.
    fn plan(&self) -> Plan {
        let me = self.comm.rank();
        let x = &self.world.particles().position;
        let n = x.len();
        let mut plan = Plan {
            first: Vec::with_capacity(n + 1),
            rank: Vec::with_capacity(n + n / 8),
            owner: Vec::with_capacity(n),
            fresh_first: Vec::with_capacity(n + 1),
            fresh: Vec::new(),
        };
        plan.first.push(0);
        plan.fresh_first.push(0);
        // Cursors into the ascending exchange lists: which ranks hold each owned disc now.
        let mut at = vec![0usize; self.send.len()];
        let mut hold = Holders::default();
        for (i, &xi) in x.iter().enumerate() {
            let owner = self.holders(xi, &mut hold);
            plan.owner.push(owner as u32);
            plan.rank.extend(hold.ranks.iter().map(|&d| d as u32));
            plan.first.push(plan.rank.len() as u32);
            if self.owned[i] {
                for &d in hold.ranks.iter().filter(|&&d| d != me) {
                    let list = &self.send[d];
                    while at[d] < list.len() && (list[at[d]] as usize) < i {
                        at[d] += 1;
                    }
                    if list.get(at[d]) != Some(&(i as u32)) {
                        plan.fresh.push(d as u32);
                    }
                }
            }
            plan.fresh_first.push(plan.fresh.len() as u32);
        }
        plan
    }

    /// Makes the local world of the kept discs (`keep`, owned here where `owned`) with their
    /// lists and the discs of `recs` that arrive, in gid order, and the exchange lists.
    fn install_merged(
        &mut self,
        mut recs: Records,
        keep: &[bool],
        owned: &[bool],
    ) -> Result<(), PartError> {
        recs.discs.sort_unstable_by_key(|d| d.gid);
        let w = &self.world;
        let (p, pairs, wc, images) = (w.particles(), w.pairs(), w.wall_contacts(), w.images());
        let (inc, gen) = (pairs.incremental, pairs.general);
        // The new order: kept discs and arrivals merged by gid.
        let n_new = keep.iter().filter(|&&k| k).count() + recs.discs.len();
        let mut new_of_old = vec![u32::MAX; keep.len()];
        let mut order: Vec<Result<usize, usize>> = Vec::with_capacity(n_new);
        let (mut i, mut k) = (0, 0);
        while i < keep.len() || k < recs.discs.len() {
            if i < keep.len() && !keep[i] {
                i += 1;
            } else if k == recs.discs.len() || (i < keep.len() && self.gid[i] < recs.discs[k].gid) {
                new_of_old[i] = order.len() as u32;
                order.push(Ok(i));
                i += 1;
            } else {
                order.push(Err(k));
                k += 1;
            }
        }
        let gid: Vec<u64> = (order.iter())
            .map(|o| o.map_or_else(|k| recs.discs[k].gid, |i| self.gid[i]))
            .collect();
        let new_owned: Vec<bool> = (order.iter())
            .map(|o| o.map_or_else(|k| recs.discs[k].owned, |i| owned[i]))
            .collect();
        let index = |g: u64| gid.binary_search(&g).ok().map(|k| k as u32);
        // The discs.
        let mut np = Particles::default();
        np.reserve_exact(n_new);
        let mut x_build = Vec::with_capacity(n_new);
        let xb = w.build_positions();
        for o in &order {
            match *o {
                Ok(i) => {
                    np.id.push(p.id[i]);
                    np.position.push(p.position[i]);
                    np.velocity.push(p.velocity[i]);
                    np.theta.push(p.theta[i]);
                    np.omega.push(p.omega[i]);
                    np.radius.push(p.radius[i]);
                    np.mass.push(p.mass[i]);
                    np.inv_mass.push(p.inv_mass[i]);
                    np.inv_inertia.push(p.inv_inertia[i]);
                    np.material.push(p.material[i]);
                    np.kind.push(p.kind[i]);
                    x_build.push(xb.get(i).copied().unwrap_or(p.position[i]));
                }
                Err(k) => {
                    push_disc(&mut np, &recs.discs[k]);
                    x_build.push(recs.discs[k].x_build);
                }
            }
        }
        // The pairs that arrive, by new index (a < b: gid order is local order).
        let entry = |f_s: f64, f_n: f64, model: ModelState| -> Entry {
            let state = ContactState {
                f_s,
                ..ContactState::default()
            };
            let model = ModelState {
                torque: 0.0,
                ..model
            };
            (state, inc.then_some(f_n), gen.then_some(model))
        };
        let mut came: Vec<(u32, u32, Entry)> = (recs.pairs.iter())
            .filter_map(|e| Some((index(e.a)?, index(e.b)?, entry(e.f_s, e.f_n, e.model))))
            .collect();
        came.sort_unstable_by_key(|e| (e.0, e.1));
        came.dedup_by_key(|e| (e.0, e.1));
        let mut list = PairList {
            incremental: inc,
            general: gen,
            ..PairList::default()
        };
        list.first = Vec::with_capacity(n_new + 1);
        list.first.push(0);
        let mut c = 0;
        let push = |l: &mut PairList, j: u32, (s, f_n, m): Entry| {
            l.j.push(j);
            l.state.push(s);
            l.f_n.extend(f_n);
            l.model.extend(m);
        };
        for (a, o) in order.iter().enumerate() {
            let old = match *o {
                Ok(i) if i < pairs.discs() => pairs.row(i),
                _ => 0..0,
            };
            // Both rows ascending by partner, and disjoint: a kept pair joins two discs held
            // here before, an arriving one a disc that was not.
            let mut kept = old
                .filter(|&q| new_of_old[pairs.j[q] as usize] != u32::MAX)
                .map(|q| {
                    let h = (
                        pairs.state[q],
                        pairs.f_n.get(q).copied(),
                        pairs.model.get(q).copied(),
                    );
                    (new_of_old[pairs.j[q] as usize], h)
                })
                .peekable();
            loop {
                let arriving = c < came.len() && came[c].0 as usize == a;
                let take_arriving = match kept.peek() {
                    None if !arriving => break,
                    None => true,
                    Some(&(j, _)) => arriving && came[c].1 < j,
                };
                if take_arriving {
                    push(&mut list, came[c].1, came[c].2);
                    c += 1;
                } else if let Some((j, h)) = kept.next() {
                    push(&mut list, j, h);
                }
            }
            list.first.push(list.j.len() as u32);
        }
        // The wall candidates: the kept discs' rows, and those of the discs that arrive.
        recs.walls.sort_unstable_by_key(|e| (e.disc, e.wall));
        let mut walls = WallContactList {
            incremental: inc,
            general: gen,
            ..WallContactList::default()
        };
        walls.first = Vec::with_capacity(n_new + 1);
        walls.first.push(0);
        let mut c = 0;
        for (a, o) in order.iter().enumerate() {
            match *o {
                Ok(i) if i + 1 < wc.first.len() => {
                    for q in wc.first[i] as usize..wc.first[i + 1] as usize {
                        walls.wall.push(wc.wall[q]);
                        walls.disc.push(a as u32);
                        walls.side.push(wc.side[q]);
                        walls.state.push(wc.state[q]);
                        walls.f_n.extend(wc.f_n.get(q).copied());
                        walls.model.extend(wc.model.get(q).copied());
                    }
                }
                Ok(_) => {}
                Err(_) => {
                    while c < recs.walls.len() && recs.walls[c].disc < gid[a] {
                        c += 1;
                    }
                    while c < recs.walls.len() && recs.walls[c].disc == gid[a] {
                        let e = &recs.walls[c];
                        let (s, f_n, m) = entry(e.f_s, e.f_n, e.model);
                        walls.wall.push(e.wall);
                        walls.disc.push(a as u32);
                        walls.side.push(e.side);
                        walls.state.push(s);
                        walls.f_n.extend(f_n);
                        walls.model.extend(m);
                        c += 1;
                    }
                }
            }
            walls.first.push(walls.wall.len() as u32);
        }
        // The pairs across a seam: the kept ones and those that arrive, sorted by (i, j).
        let mut seam: Vec<(u32, u32, [i8; 2], Entry)> = (0..images.len())
            .filter_map(|k| {
                let (a, b) = (images.i[k] as usize, images.j[k] as usize);
                let (a, b) = (new_of_old[a], new_of_old[b]);
                let h = (
                    images.state[k],
                    images.f_n.get(k).copied(),
                    images.model.get(k).copied(),
                );
                (a != u32::MAX && b != u32::MAX).then_some((a, b, images.image[k], h))
            })
            .collect();
        seam.extend(recs.images.iter().filter_map(|e| {
            let h = entry(e.f_s, e.f_n, e.model);
            Some((index(e.a)?, index(e.b)?, e.image, h))
        }));
        seam.sort_unstable_by_key(|e| (e.0, e.1));
        seam.dedup_by_key(|e| (e.0, e.1));
        let mut im = ImagePairs::default();
        for (a, b, image, (s, f_n, m)) in seam {
            im.push(a, b, image, s, f_n, m);
        }
        self.set_exchange_lists(&np.position, &new_owned);
        self.world.replace_discs(np, list, walls, x_build, true)?;
        self.world.set_image_pairs(im)?;
        self.gid = gid;
        self.owned = new_owned;
        self.listed = Some(self.gid.clone());
        Ok(())
    }
}

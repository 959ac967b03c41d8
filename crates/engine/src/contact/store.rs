//! Flat stores of candidate contacts and their history (spec §3, "Decision — history").
//!
//! Disc–disc candidates are kept in compressed-sparse-row form: the partners `j > i` of disc `i`
//! are `j[first[i]..first[i+1]]`, sorted. Each entry carries the tangential spring force F_s of
//! the contact (0 while the pair does not touch, so that a new contact starts at 0), the normal
//! spring force in incremental mode, and the force of the last step (for outputs, and for the
//! sweep to read back the pairs it computed ahead; see `crate::sweep`).
//!
//! Candidates are all pairs closer than R_i + R_j + skin; the list is rebuilt when any disc or
//! wall has moved more than skin/2 since the last build, so no touching pair is ever missing.

use crate::contact::model::ModelState;
use crate::math::Vec2;

/// History and last-step force of one candidate contact. `repr(C)`: the AVX-512 law
/// (`crate::lanes`) addresses the fields by their offsets.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct ContactState {
    /// Tangential spring force F_s along +t (N): the contact's history, 0 while not touching.
    pub f_s: f64,
    /// Force on the first body (the disc) during the last step (N); the other body gets −force.
    pub force: Vec2,
    /// F_s + D_s during the last step (N): torque R·(F_s + D_s) on each disc (P15).
    pub f_t: f64,
}

impl ContactState {
    /// History carried to a rebuilt list: the springs, not the last forces.
    #[inline]
    pub(crate) fn history(&self) -> Self {
        Self {
            f_s: self.f_s,
            ..Self::default()
        }
    }
}

/// Disc–disc candidate pairs with history, CSR by first disc.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    /// Row offsets: disc i's pairs are `first[i]..first[i+1]` (len = discs + 1).
    pub first: Vec<u32>,
    /// Second disc of each pair (> first disc), sorted within a row.
    pub j: Vec<u32>,
    /// History and last force of each pair.
    pub state: Vec<ContactState>,
    /// Normal spring force of each pair (N), the history of the incremental mode; empty unless
    /// `incremental`.
    pub f_n: Vec<f64>,
    /// Whether the list keeps the normal-force history (incremental normal force).
    pub incremental: bool,
    /// History slots and pure torque of each pair for the general contact models
    /// ([`crate::contact::model`]); empty unless `general`.
    pub model: Vec<ModelState>,
    /// Whether the list keeps the general models' history slots.
    pub general: bool,
    /// Which candidates may hold a state or history, for the general sweep to skip the
    /// others' records (a cache, rebuilt from `state` and `model` when it does not match;
    /// leave it at its default).
    pub live: LiveFlags,
}

/// One byte per candidate pair of a [`PairList`]: 0 where the pair's [`ContactState`] and
/// [`ModelState`] are known to be all zero bits (the discs apart since the flag was cleared),
/// 1 where they may not be. The general sweep (`crate::sweep_general`) reads a candidate's
/// records only when its discs are within range or its flag is set, so that candidates that
/// stay apart cost their distance test and one byte instead of 72 bytes of records.
///
/// Valid only for the list and step it was made for: every method of [`PairList`] that
/// changes the candidates empties it, a rebuilt list starts empty, and the general sweep
/// stamps it with the step count it leaves it valid for, so that a step through any other
/// sweep (which writes the records without the flags) makes it stale.
#[derive(Debug, Clone, Default)]
pub struct LiveFlags {
    flags: Vec<u8>,
    step: u64,
}

impl LiveFlags {
    /// The flags for `pairs` at step `step`: these if they were left valid for it, else made
    /// anew from the records (1 where any bit of a candidate's state or history is set).
    pub(crate) fn refresh(&mut self, state: &[ContactState], model: &[ModelState], step: u64) {
        if self.flags.len() == state.len() && self.step == step && model.len() == state.len() {
            return;
        }
        self.flags.clear();
        self.flags.extend(
            state
                .iter()
                .zip(
                    model
                        .iter()
                        .chain(std::iter::repeat(&ModelState::default())),
                )
                .map(|(s, h)| u8::from(!(s.is_clear() && h.is_clear()))),
        );
        self.step = step;
    }

    /// The flags, one per candidate (after [`LiveFlags::refresh`]).
    pub(crate) fn flags_mut(&mut self) -> &mut [u8] {
        &mut self.flags
    }

    /// Declares the flags valid for the step `step` (the general sweep, after it has kept
    /// them for the records it wrote).
    pub(crate) fn stamp(&mut self, step: u64) {
        self.step = step;
    }

    /// Forgets the flags (the candidates changed).
    pub(crate) fn clear(&mut self) {
        self.flags.clear();
    }
}

impl ContactState {
    /// Whether every bit is zero (the state of a candidate apart).
    #[inline(always)]
    pub(crate) fn is_clear(&self) -> bool {
        let bits = |x: f64| x.to_bits();
        (bits(self.f_s) | bits(self.force.x) | bits(self.force.y) | bits(self.f_t)) == 0
    }
}

impl PairList {
    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.j.len()
    }

    /// Whether there are no candidates.
    pub fn is_empty(&self) -> bool {
        self.j.is_empty()
    }

    /// Number of discs the rows cover.
    pub fn discs(&self) -> usize {
        self.first.len().saturating_sub(1)
    }

    /// Pair range of disc `i` as first disc.
    #[inline(always)]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.first[i] as usize..self.first[i + 1] as usize
    }

    /// Renumbers discs after a change of order or a removal: `map[old] = new` or `u32::MAX` for a
    /// removed disc; `n_new` discs remain. Pairs of removed discs are dropped; history is kept.
    pub(crate) fn remap(&mut self, map: &[u32], n_new: usize) {
        // Each kept pair's new (first disc, second disc), and whether it turned round.
        let mut keys: Vec<(u32, u32)> = Vec::with_capacity(self.j.len());
        let mut flipped: Vec<bool> =
            Vec::with_capacity(if self.general { self.j.len() } else { 0 });
        for i in 0..self.discs() {
            for p in self.row(i) {
                let (a, b) = (map[i], map[self.j[p] as usize]);
                keys.push(if a != u32::MAX && b != u32::MAX {
                    (a.min(b), a.max(b))
                } else {
                    (u32::MAX, 0)
                });
                if self.general {
                    flipped.push(a > b);
                }
            }
        }
        let (first, order) = regroup(n_new, &keys);
        self.live.clear();
        self.first = first;
        self.j = order.iter().map(|&e| keys[e as usize].1).collect();
        self.state = gather(&self.state, &order, ContactState::history);
        self.f_n = kept(self.incremental, || gather(&self.f_n, &order, |&f| f));
        let model = &self.model;
        self.model = kept(self.general, || {
            (order.iter())
                .map(|&e| {
                    let h = model
                        .get(e as usize)
                        .map_or_else(Default::default, |h| h.history());
                    // Seen from the other disc when the renumbering flips the pair's order.
                    if flipped[e as usize] {
                        h.swapped()
                    } else {
                        h
                    }
                })
                .collect()
        });
    }
}

/// `v`'s entries in a renumbered list's order (`order[k]`: the old index of entry k), each
/// passed through `f`.
fn gather<T: Copy>(v: &[T], order: &[u32], f: impl Fn(&T) -> T) -> Vec<T> {
    order.iter().map(|&e| f(&v[e as usize])).collect()
}

/// `make()` where the list keeps the array (`keep`), else an empty one.
fn kept<T>(keep: bool, make: impl FnOnce() -> Vec<T>) -> Vec<T> {
    if keep {
        make()
    } else {
        Vec::new()
    }
}

/// The order of a candidate list renumbered by rows: `keys[e]` is entry e's new (row, key), the
/// row `u32::MAX` for an entry dropped. Returns the row offsets (`rows + 1` of them) and, for
/// each entry of the new list, the index of the old one: rows ascending, each row by key (keys
/// are distinct within a row) — the order a sort of the kept entries by (row, key) gives, in
/// O(entries): a counting sort by row, then each row (a few entries) sorted on its own.
fn regroup(rows: usize, keys: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
    let mut first = vec![0u32; rows + 1];
    for &(row, _) in keys {
        if row != u32::MAX {
            first[row as usize + 1] += 1;
        }
    }
    for r in 0..rows {
        first[r + 1] += first[r];
    }
    let mut order = vec![0u32; first[rows] as usize];
    let mut fill = first[..rows].to_vec();
    for (e, &(row, _)) in keys.iter().enumerate() {
        if row != u32::MAX {
            order[fill[row as usize] as usize] = e as u32;
            fill[row as usize] += 1;
        }
    }
    for r in 0..rows {
        let seg = &mut order[first[r] as usize..first[r + 1] as usize];
        if seg
            .windows(2)
            .any(|w| keys[w[0] as usize].1 > keys[w[1] as usize].1)
        {
            seg.sort_unstable_by_key(|&e| keys[e as usize].1);
        }
    }
    (first, order)
}

impl PairList {
    /// Drops the candidates (i, j) with `drop(i, j)`, keeping the order and history of the rest.
    pub(crate) fn drop_pairs(&mut self, drop: impl Fn(usize, usize) -> bool) {
        self.live.clear();
        let mut k = 0;
        let mut start = 0;
        for i in 0..self.discs() {
            let end = self.first[i + 1] as usize;
            for p in start..end {
                if !drop(i, self.j[p] as usize) {
                    self.j[k] = self.j[p];
                    self.state[k] = self.state[p];
                    if self.incremental {
                        self.f_n[k] = self.f_n[p];
                    }
                    if self.general {
                        self.model[k] = self.model[p];
                    }
                    k += 1;
                }
            }
            start = end;
            self.first[i + 1] = k as u32;
        }
        self.j.truncate(k);
        self.state.truncate(k);
        if self.incremental {
            self.f_n.truncate(k);
        }
        if self.general {
            self.model.truncate(k);
        }
    }
}

impl WallContactList {
    /// Drops every candidate of the discs with `drop(i)`.
    pub(crate) fn drop_discs(&mut self, drop: impl Fn(usize) -> bool) {
        let mut k = 0;
        let mut start = 0;
        for i in 0..self.first.len().saturating_sub(1) {
            let end = self.first[i + 1] as usize;
            if !drop(i) {
                for p in start..end {
                    self.wall[k] = self.wall[p];
                    self.disc[k] = self.disc[p];
                    self.state[k] = self.state[p];
                    self.side[k] = self.side[p];
                    if self.incremental {
                        self.f_n[k] = self.f_n[p];
                    }
                    if self.general {
                        self.model[k] = self.model[p];
                    }
                    k += 1;
                }
            }
            start = end;
            self.first[i + 1] = k as u32;
        }
        self.wall.truncate(k);
        self.disc.truncate(k);
        self.state.truncate(k);
        self.side.truncate(k);
        if self.incremental {
            self.f_n.truncate(k);
        }
        if self.general {
            self.model.truncate(k);
        }
    }
}

/// Disc–wall candidate contacts with history, CSR by disc.
#[derive(Debug, Clone, Default)]
pub struct WallContactList {
    /// Row offsets: disc i's wall candidates are `first[i]..first[i+1]`.
    pub first: Vec<u32>,
    /// Wall index of each candidate, ascending within a row.
    pub wall: Vec<u16>,
    /// Disc of each candidate (the row it belongs to).
    pub disc: Vec<u32>,
    /// History and last force (on the disc) of each candidate.
    pub state: Vec<ContactState>,
    /// Normal spring force (N), incremental mode only (else empty).
    pub f_n: Vec<f64>,
    /// Whether the list keeps the normal-force history.
    pub incremental: bool,
    /// Side of the wall's line (sign of (Q − P) × (x − P)) the disc's centre was on when the
    /// candidate appeared; a change while the centre is within the segment means the disc
    /// passed through the wall.
    pub side: Vec<i8>,
    /// History slots and pure torque (on the disc) of each candidate for the general contact
    /// models; empty unless `general`.
    pub model: Vec<ModelState>,
    /// Whether the list keeps the general models' history slots.
    pub general: bool,
}

/// The side of the line P→Q that `x` is on: +1 left, −1 right, 0 on it.
#[inline(always)]
pub fn side_of(x: Vec2, p: Vec2, q: Vec2) -> i8 {
    let c = (q - p).perp_dot(x - p);
    (c > 0.0) as i8 - (c < 0.0) as i8
}

impl WallContactList {
    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.wall.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.wall.is_empty()
    }

    /// Candidate range of disc `i`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.first[i] as usize..self.first[i + 1] as usize
    }

    /// Renumbers discs as [`PairList::remap`] does.
    pub(crate) fn remap(&mut self, map: &[u32], n_new: usize) {
        let rows = self.first.len().saturating_sub(1);
        let mut keys: Vec<(u32, u32)> = Vec::with_capacity(self.wall.len());
        for (i, &new) in map.iter().enumerate().take(rows) {
            for p in self.row(i) {
                keys.push((new, u32::from(self.wall[p])));
            }
        }
        let (first, order) = regroup(n_new, &keys);
        self.first = first;
        self.wall = gather(&self.wall, &order, |&w| w);
        self.disc = order.iter().map(|&e| keys[e as usize].0).collect();
        self.state = gather(&self.state, &order, ContactState::history);
        self.side = gather(&self.side, &order, |&s| s);
        self.f_n = kept(self.incremental, || gather(&self.f_n, &order, |&f| f));
        let model = &self.model;
        self.model = kept(self.general, || {
            (order.iter())
                .map(|&e| {
                    model
                        .get(e as usize)
                        .map_or_else(Default::default, |h| h.history())
                })
                .collect()
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::model::{SLOT_RADIUS, SLOT_ROLLING};

    #[test]
    fn remap_keeps_every_slot_and_turns_the_rolling_spring_of_a_flipped_pair() {
        // Discs 0–1–2 with pairs (0, 1) and (1, 2), each with a Mindlin radius and a rolling
        // spring torque M on its first disc (N·m).
        let h = |a: f64, m: f64| ModelState {
            slots: [a, m, 0.0, 0.0],
            torque: 0.0,
        };
        let state = |f_s| ContactState {
            f_s,
            ..ContactState::default()
        };
        let mut p = PairList {
            first: vec![0, 1, 2, 2],
            j: vec![1, 2],
            state: vec![state(0.1), state(0.2)],
            general: true,
            model: vec![h(1e-4, 2e-3), h(2e-4, -5e-3)],
            ..PairList::default()
        };
        // Reverse the numbering: (0, 1) becomes (1, 2) with disc 2 first before, so the torque
        // on the new first disc is the opposite; F_s along t is unchanged (t turns with e).
        p.remap(&[2, 1, 0], 3);
        assert_eq!(p.first, vec![0, 1, 2, 2]);
        assert_eq!(p.j, vec![1, 2]);
        assert_eq!(p.state[0].f_s, 0.2);
        assert_eq!(p.model[0].slots[SLOT_RADIUS], 2e-4);
        assert_eq!(p.model[0].slots[SLOT_ROLLING], 5e-3);
        assert_eq!(p.model[1].slots[SLOT_ROLLING], -2e-3);
        // A renumbering that keeps the order keeps the sign.
        p.remap(&[0, 1, 2], 3);
        assert_eq!(p.model[1].slots[SLOT_ROLLING], -2e-3);
        // Dropping a pair drops its slots with it.
        p.drop_pairs(|i, _| i == 0);
        assert_eq!((p.j.len(), p.model.len()), (1, 1));
        assert_eq!(p.model[0].slots[SLOT_ROLLING], -2e-3);
    }

    /// A renumbering (a shuffle with a fifth of the discs removed) gives the lists a sort of
    /// every kept pair by (new first disc, new second disc) gives, with each pair's history,
    /// normal force and slots (turned for a flipped pair), and each wall candidate's.
    #[test]
    fn remap_is_a_sort_of_the_kept_pairs_by_their_new_discs() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rand = |n: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % n
        };
        let n = 400usize;
        let (mut pairs, mut walls) = (
            PairList {
                incremental: true,
                general: true,
                ..PairList::default()
            },
            WallContactList {
                incremental: true,
                general: true,
                ..WallContactList::default()
            },
        );
        pairs.first.push(0);
        walls.first.push(0);
        let mut tag = 0.0;
        for i in 0..n {
            let mut js: Vec<u32> = (0..rand(8))
                .map(|_| (i as u64 + 1 + rand(40)) as u32)
                .collect();
            js.retain(|&j| (j as usize) < n);
            js.sort_unstable();
            js.dedup();
            for &j in &js {
                tag += 1.0;
                pairs.j.push(j);
                pairs.state.push(ContactState {
                    f_s: tag,
                    force: Vec2::new(1.0, 2.0),
                    f_t: 3.0,
                });
                pairs.f_n.push(-tag);
                pairs.model.push(ModelState {
                    slots: [tag, 2.0 * tag, 0.0, 0.0],
                    torque: 5.0,
                });
            }
            pairs.first.push(pairs.j.len() as u32);
            for w in 0..rand(3) as u16 {
                tag += 1.0;
                walls.wall.push(2 * w + (i % 2) as u16);
                walls.disc.push(i as u32);
                walls.state.push(ContactState {
                    f_s: tag,
                    ..ContactState::default()
                });
                walls.side.push(if i % 3 == 0 { -1 } else { 1 });
                walls.f_n.push(-tag);
                walls.model.push(ModelState {
                    slots: [tag, 0.0, 0.0, 0.0],
                    torque: 1.0,
                });
            }
            walls.first.push(walls.wall.len() as u32);
        }
        // A shuffle of the discs, a fifth of them removed.
        let mut order: Vec<u32> = (0..n as u32).collect();
        for k in (1..n).rev() {
            order.swap(k, rand(k as u64 + 1) as usize);
        }
        let mut map = vec![u32::MAX; n];
        let mut kept = 0u32;
        for &old in &order {
            if rand(5) != 0 {
                map[old as usize] = kept;
                kept += 1;
            }
        }
        // The lists by sorting every kept pair.
        let mut want = Vec::new();
        for i in 0..n {
            for p in pairs.row(i) {
                let (a, b) = (map[i], map[pairs.j[p] as usize]);
                if a != u32::MAX && b != u32::MAX {
                    let h = pairs.model[p].history();
                    let h = if a < b { h } else { h.swapped() };
                    want.push((
                        a.min(b),
                        a.max(b),
                        pairs.state[p].history(),
                        pairs.f_n[p],
                        h,
                    ));
                }
            }
        }
        want.sort_by_key(|e| (e.0, e.1));
        let mut want_walls = Vec::new();
        for (i, &new) in map.iter().enumerate() {
            for p in walls.row(i) {
                if new != u32::MAX {
                    let h = walls.model[p].history();
                    let s = walls.state[p].history();
                    want_walls.push((new, walls.wall[p], s, walls.side[p], walls.f_n[p], h));
                }
            }
        }
        want_walls.sort_by_key(|e| (e.0, e.1));
        pairs.remap(&map, kept as usize);
        walls.remap(&map, kept as usize);
        assert!(want.len() > 500 && want_walls.len() > 200);
        assert_eq!(pairs.j.len(), want.len());
        assert_eq!(pairs.first.len(), kept as usize + 1);
        for (k, e) in want.iter().enumerate() {
            assert!(
                pairs.first[e.0 as usize] as usize <= k
                    && k < pairs.first[e.0 as usize + 1] as usize
            );
            assert_eq!(pairs.j[k], e.1);
            assert_eq!(pairs.state[k], e.2);
            assert_eq!(pairs.f_n[k], e.3);
            assert_eq!(pairs.model[k], e.4);
        }
        assert_eq!(walls.wall.len(), want_walls.len());
        for (k, e) in want_walls.iter().enumerate() {
            assert!(
                walls.first[e.0 as usize] as usize <= k
                    && k < walls.first[e.0 as usize + 1] as usize
            );
            assert_eq!(
                (walls.disc[k], walls.wall[k], walls.side[k]),
                (e.0, e.1, e.3)
            );
            assert_eq!(
                (walls.state[k], walls.f_n[k], walls.model[k]),
                (e.2, e.4, e.5)
            );
        }
    }

    #[test]
    fn live_flags_follow_the_records_and_go_stale_with_the_step_or_the_list() {
        let set = ContactState {
            force: Vec2::new(0.0, -0.0), // a sign bit is a bit
            ..ContactState::default()
        };
        let slot = ModelState {
            slots: [0.0, 0.0, 1.0, 0.0],
            torque: 0.0,
        };
        let mut state = vec![ContactState::default(), set, ContactState::default()];
        let model = vec![ModelState::default(), ModelState::default(), slot];
        let mut live = LiveFlags::default();
        live.refresh(&state, &model, 7);
        assert_eq!(live.flags_mut(), &[0, 1, 1]);
        // Kept for the step they were stamped for, even if the records changed meanwhile...
        live.flags_mut()[0] = 1;
        live.stamp(8);
        state[1] = ContactState::default();
        live.refresh(&state, &model, 8);
        assert_eq!(live.flags_mut(), &[1, 1, 1]);
        // ...made anew at any other step, or for a list of another length.
        live.refresh(&state, &model, 10);
        assert_eq!(live.flags_mut(), &[0, 0, 1]);
        live.refresh(&state[..2], &model[..2], 10);
        assert_eq!(live.flags_mut(), &[0, 0]);
        // The list's own changes forget them.
        let mut p = PairList {
            first: vec![0, 1, 1],
            j: vec![1],
            state: vec![set],
            general: true,
            model: vec![slot],
            ..PairList::default()
        };
        p.live.refresh(&p.state, &p.model, 3);
        p.remap(&[0, 1], 2);
        assert!(p.live.flags_mut().is_empty());
        p.live.refresh(&p.state, &p.model, 3);
        p.drop_pairs(|_, _| false);
        assert!(p.live.flags_mut().is_empty());
    }
}

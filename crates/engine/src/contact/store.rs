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
        type Entry = (u32, u32, ContactState, f64, ModelState);
        let mut entries: Vec<Entry> = Vec::with_capacity(self.j.len());
        for i in 0..self.discs() {
            for p in self.row(i) {
                let (a, b) = (map[i], map[self.j[p] as usize]);
                if a != u32::MAX && b != u32::MAX {
                    let f_n = if self.incremental { self.f_n[p] } else { 0.0 };
                    let h = self
                        .model
                        .get(p)
                        .map_or_else(Default::default, |h| h.history());
                    // Seen from the other disc when the renumbering flips the pair's order.
                    let h = if a < b { h } else { h.swapped() };
                    entries.push((a.min(b), a.max(b), self.state[p].history(), f_n, h));
                }
            }
        }
        entries.sort_unstable_by_key(|e| (e.0, e.1));
        self.live.clear();
        self.first.clear();
        self.first.resize(n_new + 1, 0);
        self.j.clear();
        self.state.clear();
        self.f_n.clear();
        self.model.clear();
        for &(a, b, s, f_n, h) in &entries {
            self.first[a as usize + 1] += 1;
            self.j.push(b);
            self.state.push(s);
            if self.incremental {
                self.f_n.push(f_n);
            }
            if self.general {
                self.model.push(h);
            }
        }
        for k in 0..n_new {
            self.first[k + 1] += self.first[k];
        }
    }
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
        type Entry = (u32, u16, ContactState, i8, f64, ModelState);
        let mut entries: Vec<Entry> = Vec::with_capacity(self.wall.len());
        for (i, &new) in map
            .iter()
            .enumerate()
            .take(self.first.len().saturating_sub(1))
        {
            if new != u32::MAX {
                for p in self.row(i) {
                    let f_n = if self.incremental { self.f_n[p] } else { 0.0 };
                    let h = self
                        .model
                        .get(p)
                        .map_or_else(Default::default, |h| h.history());
                    entries.push((
                        new,
                        self.wall[p],
                        self.state[p].history(),
                        self.side[p],
                        f_n,
                        h,
                    ));
                }
            }
        }
        entries.sort_unstable_by_key(|e| (e.0, e.1));
        self.first.clear();
        self.first.resize(n_new + 1, 0);
        self.wall.clear();
        self.disc.clear();
        self.state.clear();
        self.side.clear();
        self.f_n.clear();
        self.model.clear();
        for &(a, w, s, side, f_n, h) in &entries {
            self.first[a as usize + 1] += 1;
            self.wall.push(w);
            self.disc.push(a);
            self.state.push(s);
            self.side.push(side);
            if self.incremental {
                self.f_n.push(f_n);
            }
            if self.general {
                self.model.push(h);
            }
        }
        for k in 0..n_new {
            self.first[k + 1] += self.first[k];
        }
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

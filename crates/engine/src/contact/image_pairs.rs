//! Candidate pairs across a periodic seam: (i, j) with i < j and the image of j that lies within
//! reach of i (see [`crate::boundary`]), each with its history. The image is stored with the
//! contact when the broad phase finds it, never recomputed from the positions.
//!
//! On a periodic cell no more than one image of j can be within R_i + R_j + skin of i (the cell
//! holds at least two cells of that size across), so a contact is identified by its two discs
//! alone: the history follows the pair from this list to the ordinary pair list and back when a
//! disc is brought back into the cell.

use super::model::ModelState;
use super::store::ContactState;
use crate::boundary::Image;

/// Pairs with an image offset, sorted by (i, j).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImagePairs {
    /// First disc.
    pub i: Vec<u32>,
    /// Second disc (> i).
    pub j: Vec<u32>,
    /// The image of j seen by i (cells along x, y).
    pub image: Vec<Image>,
    /// History and last force (on i).
    pub state: Vec<ContactState>,
    /// Normal spring force (N), incremental mode only (else empty).
    pub f_n: Vec<f64>,
    /// History slots and pure torque (on i) for the general contact models
    /// ([`crate::contact::model`]); empty on the linear law's fast path.
    pub model: Vec<ModelState>,
}

impl ImagePairs {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Removes every pair.
    pub fn clear(&mut self) {
        self.i.clear();
        self.j.clear();
        self.image.clear();
        self.state.clear();
        self.f_n.clear();
        self.model.clear();
    }

    /// The index of the pair (a, b), a < b, if listed.
    pub fn find(&self, a: u32, b: u32) -> Option<usize> {
        let from = self.i.partition_point(|&x| x < a);
        let to = from + self.i[from..].partition_point(|&x| x == a);
        let k = from + self.j[from..to].partition_point(|&x| x < b);
        (k < to && self.j[k] == b).then_some(k)
    }

    /// Appends a pair (callers append in (i, j) order), with its normal spring in incremental
    /// mode and its history slots with the general models.
    pub fn push(
        &mut self,
        i: u32,
        j: u32,
        image: Image,
        state: ContactState,
        f_n: Option<f64>,
        model: Option<ModelState>,
    ) {
        self.i.push(i);
        self.j.push(j);
        self.image.push(image);
        self.state.push(state);
        if let Some(f) = f_n {
            self.f_n.push(f);
        }
        if let Some(h) = model {
            self.model.push(h);
        }
    }

    /// Drops the pairs (i, j) with `drop(i, j)`, keeping the order of the rest.
    pub(crate) fn drop_pairs(&mut self, drop: impl Fn(usize, usize) -> bool) {
        let incremental = !self.f_n.is_empty();
        let general = !self.model.is_empty();
        let mut k = 0;
        for p in 0..self.len() {
            if !drop(self.i[p] as usize, self.j[p] as usize) {
                self.i[k] = self.i[p];
                self.j[k] = self.j[p];
                self.image[k] = self.image[p];
                self.state[k] = self.state[p];
                if incremental {
                    self.f_n[k] = self.f_n[p];
                }
                if general {
                    self.model[k] = self.model[p];
                }
                k += 1;
            }
        }
        self.i.truncate(k);
        self.j.truncate(k);
        self.image.truncate(k);
        self.state.truncate(k);
        if incremental {
            self.f_n.truncate(k);
        }
        if general {
            self.model.truncate(k);
        }
    }

    /// Renumbers discs as [`super::store::PairList::remap`] does (`map[old] = new`, or
    /// `u32::MAX` for a removed disc); a pair whose order flips gets the opposite image (and
    /// its history slots seen from the other disc, [`ModelState::swapped`]).
    pub(crate) fn remap(&mut self, map: &[u32]) {
        let incremental = !self.f_n.is_empty();
        let general = !self.model.is_empty();
        type Entry = (u32, u32, Image, ContactState, f64, ModelState);
        let mut entries: Vec<Entry> = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let (a, b) = (map[self.i[k] as usize], map[self.j[k] as usize]);
            if a == u32::MAX || b == u32::MAX {
                continue;
            }
            let f_n = if incremental { self.f_n[k] } else { 0.0 };
            let s = self.state[k].history();
            let h = self
                .model
                .get(k)
                .map_or_else(Default::default, |h| h.history());
            if a < b {
                entries.push((a, b, self.image[k], s, f_n, h));
            } else {
                let img = self.image[k];
                entries.push((b, a, [-img[0], -img[1]], s, f_n, h.swapped()));
            }
        }
        entries.sort_unstable_by_key(|e| (e.0, e.1));
        self.clear();
        for (a, b, img, s, f_n, h) in entries {
            let f_n = incremental.then_some(f_n);
            self.push(a, b, img, s, f_n, general.then_some(h));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn find_and_remap_keep_order_history_and_flip_images() {
        let mut p = ImagePairs::default();
        let s = |f| ContactState {
            f_s: f,
            ..ContactState::default()
        };
        p.push(0, 3, [1, 0], s(1.0), None, None);
        p.push(1, 2, [0, -1], s(2.0), None, None);
        p.push(1, 4, [-1, 1], s(3.0), None, None);
        assert_eq!(p.find(1, 4), Some(2));
        assert_eq!(p.find(1, 3), None);
        assert_eq!(p.find(5, 6), None);
        // Reverse the order of the discs, removing disc 2.
        p.remap(&[3, 2, u32::MAX, 1, 0]);
        assert_eq!(p.i, vec![0, 1]);
        assert_eq!(p.j, vec![2, 3]);
        assert_eq!(p.image, vec![[1, -1], [-1, 0]]);
        assert_eq!(p.state[0].f_s, 3.0);
        assert_eq!(p.state[1].f_s, 1.0);
    }

    #[test]
    fn a_flipped_pair_sees_its_rolling_spring_from_the_other_disc() {
        use crate::contact::model::{SLOT_BOND, SLOT_RADIUS, SLOT_ROLLING};
        let mut p = ImagePairs::default();
        let h = |m: f64| ModelState {
            slots: [1e-4, m, 1.0, 0.0],
            torque: 0.5,
        };
        p.push(0, 1, [1, 0], ContactState::default(), None, Some(h(2e-3)));
        p.push(0, 2, [0, 1], ContactState::default(), None, Some(h(3e-3)));
        // Disc 0 becomes 2: (0, 1) flips to (1, 2), (0, 2) to (0, 2) seen from the old 2.
        p.remap(&[2, 1, 0]);
        assert_eq!((p.i.clone(), p.j.clone()), (vec![0, 1], vec![2, 2]));
        for (k, m) in [(0, -3e-3), (1, -2e-3)] {
            let s = p.model[k].slots;
            assert_eq!(
                (s[SLOT_RADIUS], s[SLOT_ROLLING], s[SLOT_BOND]),
                (1e-4, m, 1.0)
            );
            assert_eq!(p.model[k].torque, 0.0, "the last torque is not history");
        }
    }
}

//! The few collective operations the decomposition needs, behind one trait: MPI (feature `mpi`,
//! [`crate::mpi_comm`]) and an in-process group of threads ([`ThreadComm`]), which runs the same
//! decomposition in tests without any system library.
//!
//! Every reduction here is exact whatever the order (maxima, and sums of integer counts below
//! 2^53 carried as `f64`), so no result depends on how an MPI library orders its messages.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::sync::mpsc::{channel, Receiver, Sender};

/// A group of `size()` ranks that call the same collective operations in the same order.
pub trait Comm {
    /// This rank, 0 ≤ rank < size.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// All to all: `send[d]` goes to rank `d` (`send.len() == size()`); `recv[s]` is replaced by
    /// what rank `s` sent to this one. The message to this rank itself is not copied: it is
    /// swapped into `recv[rank()]`, and `send[rank()]` is left empty (with the old receive
    /// buffer's room); the other send buffers are left as they were.
    fn exchange(&self, send: &mut [Vec<u8>], recv: &mut [Vec<u8>]);

    /// Point to point with the neighbours only, when both sides know the sizes: `send[d]`
    /// goes to each rank `d` of `to`, and `recv[s]` is replaced by the `len` bytes from each
    /// `(s, len)` of `from`; the other buffers are left as they were. Every pair of ranks must
    /// agree (rank a lists b in `to` with `send[b].len()` bytes exactly when b lists (a, that
    /// length) in `from`); neither list holds the rank itself. No count is exchanged: the
    /// ghost lists fix who sends what to whom, so a step's refresh costs O(neighbours) per
    /// rank rather than an all-to-all over every rank.
    fn exchange_known(
        &self,
        send: &[Vec<u8>],
        recv: &mut [Vec<u8>],
        to: &[usize],
        from: &[(usize, usize)],
    );
    /// Element-wise maximum over the ranks, in place (every rank passes the same length).
    fn all_max(&self, x: &mut [f64]);
    /// Element-wise sum over the ranks, in place; exact for integers below 2^53 (counts).
    fn all_sum(&self, x: &mut [f64]);
    /// Every rank's `x` (the same length on all), concatenated in rank order.
    fn all_gather(&self, x: &[f64]) -> Vec<f64>;
    /// Stops every rank with `code` after `message` was printed (MPI_Abort): a rank that
    /// failed alone must not leave the others waiting for it.
    fn abort(&self, message: &str, code: i32) -> !;
}

/// How long a [`ThreadComm`] rank waits for a message before it takes the sender for dead.
const THREAD_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

/// One rank of an in-process group of threads ([`ThreadComm::group`]), connected by channels.
pub struct ThreadComm {
    rank: usize,
    to: Vec<Sender<(usize, Vec<u8>)>>,
    from: Receiver<(usize, Vec<u8>)>,
    /// Messages that arrived ahead of the one awaited, per sender (each sender's channel
    /// keeps its order, so the k-th message of a sender belongs to the k-th collective call).
    pending: RefCell<Vec<VecDeque<Vec<u8>>>>,
}

impl ThreadComm {
    /// `size` connected ranks, to be moved one into each thread.
    pub fn group(size: usize) -> Vec<ThreadComm> {
        let (senders, receivers): (Vec<_>, Vec<_>) = (0..size).map(|_| channel()).unzip();
        receivers
            .into_iter()
            .enumerate()
            .map(|(rank, from)| ThreadComm {
                rank,
                to: senders.clone(),
                from,
                pending: RefCell::new(vec![VecDeque::new(); size]),
            })
            .collect()
    }

    fn receive_from(&self, s: usize) -> Vec<u8> {
        if let Some(m) = self.pending.borrow_mut()[s].pop_front() {
            return m;
        }
        loop {
            // A rank whose thread panicked sends nothing more: give up rather than hang.
            let (who, m) = self.from.recv_timeout(THREAD_TIMEOUT).unwrap_or_else(|_| {
                panic!(
                    "rank {}: nothing from rank {s} for {} s (did it fail?)",
                    self.rank,
                    THREAD_TIMEOUT.as_secs()
                )
            });
            if who == s {
                return m;
            }
            self.pending.borrow_mut()[who].push_back(m);
        }
    }

    fn gather_all(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let bytes: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut send = vec![bytes; self.size()];
        let mut recv = vec![Vec::new(); self.size()];
        self.exchange(&mut send, &mut recv);
        recv.iter()
            .map(|b| {
                b.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                    .collect()
            })
            .collect()
    }
}

impl Comm for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.to.len()
    }

    fn exchange(&self, send: &mut [Vec<u8>], recv: &mut [Vec<u8>]) {
        for (d, m) in send.iter().enumerate().filter(|(d, _)| *d != self.rank) {
            // The receiver outlives every collective call of a well-formed program.
            let _ = self.to[d].send((self.rank, m.clone()));
        }
        for (s, r) in recv.iter_mut().enumerate().filter(|(s, _)| *s != self.rank) {
            *r = self.receive_from(s);
        }
        std::mem::swap(&mut send[self.rank], &mut recv[self.rank]);
        send[self.rank].clear();
    }

    fn exchange_known(
        &self,
        send: &[Vec<u8>],
        recv: &mut [Vec<u8>],
        to: &[usize],
        from: &[(usize, usize)],
    ) {
        for &d in to {
            // The receiver outlives every collective call of a well-formed program.
            let _ = self.to[d].send((self.rank, send[d].clone()));
        }
        for &(s, len) in from {
            recv[s] = self.receive_from(s);
            assert_eq!(recv[s].len(), len, "rank {}: from rank {s}", self.rank);
        }
    }

    fn all_max(&self, x: &mut [f64]) {
        for part in self.gather_all(x) {
            for (a, b) in x.iter_mut().zip(part) {
                *a = a.max(b);
            }
        }
    }

    fn all_sum(&self, x: &mut [f64]) {
        let parts = self.gather_all(x);
        x.fill(0.0);
        for part in parts {
            for (a, b) in x.iter_mut().zip(part) {
                *a += b;
            }
        }
    }

    fn all_gather(&self, x: &[f64]) -> Vec<f64> {
        self.gather_all(x).concat()
    }

    fn abort(&self, message: &str, code: i32) -> ! {
        panic!("rank {} aborts ({code}): {message}", self.rank)
    }
}

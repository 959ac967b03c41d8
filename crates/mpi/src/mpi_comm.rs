//! [`Comm`] over MPI (rsmpi on the system's Open MPI): `MPI_Alltoall` of the byte counts then
//! `MPI_Alltoallv` of the bytes, `MPI_Isend`/`MPI_Irecv` with the neighbours for the ghost
//! refresh of every step, `MPI_Allreduce` for maxima and sums, `MPI_Allgather`, and
//! `MPI_Abort`.

use crate::comm::Comm;
use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

/// The world communicator of an initialised MPI environment.
pub struct MpiComm {
    /// Finalises MPI when dropped.
    _universe: mpi::environment::Universe,
    world: SimpleCommunicator,
}

impl MpiComm {
    /// Initialises MPI (a binary started without `mpirun` is one rank); `None` if MPI was
    /// initialised already.
    pub fn init() -> Option<Self> {
        let universe = mpi::initialize()?;
        let world = universe.world();
        Some(Self {
            _universe: universe,
            world,
        })
    }
}

/// The tag of the ghost refresh's messages ([`Comm::exchange_known`]): MPI keeps the order of
/// the messages of one tag between two ranks, so each step's refresh meets its own.
const GHOST_TAG: mpi::Tag = 7;

fn offsets(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |acc, &c| {
            let at = *acc;
            *acc += c;
            Some(at)
        })
        .collect()
}

impl Comm for MpiComm {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn exchange(&self, send: &mut [Vec<u8>], recv: &mut [Vec<u8>]) {
        let me = self.rank();
        // The message to this rank is swapped over below, not sent.
        let counts: Vec<Count> = (send.iter().enumerate())
            .map(|(d, b)| if d == me { 0 } else { b.len() as Count })
            .collect();
        let mut rcounts = vec![0 as Count; counts.len()];
        self.world.all_to_all_into(&counts[..], &mut rcounts[..]);
        // One byte past the counted ones: two empty buffers would share the same dangling
        // address, which Open MPI refuses as sending from the receive buffer (MPI_ERR_ARG).
        let mut sbuf: Vec<u8> =
            Vec::with_capacity(counts.iter().map(|&c| c as usize).sum::<usize>() + 1);
        for (_, b) in send.iter().enumerate().filter(|(d, _)| *d != me) {
            sbuf.extend_from_slice(b);
        }
        sbuf.push(0);
        let total: usize = rcounts.iter().map(|&c| c as usize).sum();
        let mut rbuf = vec![0u8; total + 1];
        let (sd, rd) = (offsets(&counts), offsets(&rcounts));
        {
            let s = Partition::new(&sbuf[..], &counts[..], &sd[..]);
            let mut r = PartitionMut::new(&mut rbuf[..], &rcounts[..], &rd[..]);
            self.world.all_to_all_varcount_into(&s, &mut r);
        }
        for (k, out) in recv.iter_mut().enumerate().filter(|(k, _)| *k != me) {
            out.clear();
            let at = rd[k] as usize;
            out.extend_from_slice(&rbuf[at..at + rcounts[k] as usize]);
        }
        std::mem::swap(&mut send[me], &mut recv[me]);
        send[me].clear();
    }

    fn exchange_known(
        &self,
        send: &[Vec<u8>],
        recv: &mut [Vec<u8>],
        to: &[usize],
        from: &[(usize, usize)],
    ) {
        for &(s, len) in from {
            recv[s].resize(len, 0);
        }
        let mut wanted = vec![false; recv.len()];
        for &(s, _) in from {
            wanted[s] = true;
        }
        mpi::request::scope(|scope| {
            let mut receives = Vec::with_capacity(from.len());
            for (s, buf) in recv.iter_mut().enumerate().filter(|(s, _)| wanted[*s]) {
                let p = self.world.process_at_rank(s as i32);
                receives.push(p.immediate_receive_into_with_tag(scope, &mut buf[..], GHOST_TAG));
            }
            let sends: Vec<_> = (to.iter())
                .map(|&d| {
                    let p = self.world.process_at_rank(d as i32);
                    p.immediate_send_with_tag(scope, &send[d][..], GHOST_TAG)
                })
                .collect();
            for r in receives {
                r.wait();
            }
            for r in sends {
                r.wait();
            }
        });
    }

    fn all_max(&self, x: &mut [f64]) {
        let v = x.to_vec();
        self.world
            .all_reduce_into(&v[..], x, SystemOperation::max());
    }

    fn all_sum(&self, x: &mut [f64]) {
        let v = x.to_vec();
        self.world
            .all_reduce_into(&v[..], x, SystemOperation::sum());
    }

    fn all_gather(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len() * self.size()];
        self.world.all_gather_into(x, &mut out[..]);
        out
    }

    fn abort(&self, message: &str, code: i32) -> ! {
        eprintln!(
            "dem2d-mpi: rank {}: {message}; stopping every rank",
            self.rank()
        );
        self.world.abort(code)
    }
}

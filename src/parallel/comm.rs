//! The operations a distributed run needs from MPI, as a trait so that the run's code does
//! not depend on the `mpi` feature; [`Mpi`] implements it with rsmpi.
use super::ghosts::ExchangePlan;

/// A communicator of the ranks of one run.
pub trait Communicator {
    /// This rank, from 0.
    fn rank(&self) -> u32;
    /// Number of ranks.
    fn size(&self) -> u32;
    /// Sends `send[k]` to the rank of `plan.sends[k]` and receives into `receive[k]` (sized
    /// by the caller) from the rank of `plan.receives[k]`, all at once.
    fn exchange(&self, plan: &ExchangePlan, send: &[Vec<f64>], receive: &mut [Vec<f64>]);
    /// Every rank's `send` on rank 0, in rank order; `None` on the other ranks.
    fn gather(&self, send: &[f64]) -> Option<Vec<Vec<f64>>>;
    /// Every rank's `values` (the same length on every rank), on every rank, in rank order.
    fn all_gather(&self, values: &[f64]) -> Vec<f64>;
    /// Every rank's `send` on every rank, in rank order; `counts[q]` is the length of rank
    /// q's `send` (every rank knows them all).
    fn all_gather_varcount(&self, send: &[f64], counts: &[usize]) -> Vec<f64>;
    /// The largest `x` of all ranks, on every rank.
    fn all_max(&self, x: f64) -> f64;
    /// Rank 0's `x`, on every rank.
    fn broadcast(&self, x: u64) -> u64;
}

/// All ranks learn whether any rank failed; the lowest failing rank keeps its error (and
/// reports it), every other rank gets [`Error::OtherRank`] with that error's exit code.
pub fn agree<T>(
    comm: &dyn Communicator,
    result: Result<T, crate::Error>,
) -> Result<T, crate::Error> {
    let code = match &result {
        Ok(_) => 0.0,
        Err(e) => f64::from(e.exit_code().max(1)),
    };
    let codes = comm.all_gather(&[code]);
    match codes.iter().position(|&c| c != 0.0) {
        None => result,
        Some(first) if first == comm.rank() as usize => result,
        Some(first) => {
            let code = codes[first] as u8;
            Err(crate::Error::OtherRank { code })
        }
    }
}

/// rsmpi's world communicator.
#[cfg(feature = "mpi")]
pub struct Mpi {
    world: mpi::topology::SimpleCommunicator,
}

#[cfg(feature = "mpi")]
impl Mpi {
    /// The world communicator of an initialised MPI (`mpi::initialize` in `main`, whose
    /// universe must outlive this).
    pub fn new(universe: &mpi::environment::Universe) -> Self {
        Mpi {
            world: universe.world(),
        }
    }
}

/// Where each rank's block starts in a gathered buffer of blocks of `counts` values.
#[cfg(feature = "mpi")]
fn displacements(counts: &[i32]) -> Vec<i32> {
    counts
        .iter()
        .scan(0i32, |acc, &c| {
            let d = *acc;
            *acc += c;
            Some(d)
        })
        .collect()
}

#[cfg(feature = "mpi")]
impl Communicator for Mpi {
    fn rank(&self) -> u32 {
        use mpi::topology::Communicator as _;
        self.world.rank() as u32
    }

    fn size(&self) -> u32 {
        use mpi::topology::Communicator as _;
        self.world.size() as u32
    }

    fn exchange(&self, plan: &ExchangePlan, send: &[Vec<f64>], receive: &mut [Vec<f64>]) {
        use mpi::point_to_point::{Destination, Source};
        use mpi::topology::Communicator as _;
        mpi::request::scope(|scope| {
            let mut requests = Vec::with_capacity(receive.len());
            for ((rank, _), buf) in plan.receives.iter().zip(receive.iter_mut()) {
                requests.push(
                    self.world
                        .process_at_rank(*rank as i32)
                        .immediate_receive_into(scope, &mut buf[..]),
                );
            }
            let mut sent = Vec::with_capacity(send.len());
            for ((rank, _), buf) in plan.sends.iter().zip(send) {
                sent.push(
                    self.world
                        .process_at_rank(*rank as i32)
                        .immediate_send(scope, &buf[..]),
                );
            }
            for r in requests {
                r.wait();
            }
            for r in sent {
                r.wait();
            }
        });
    }

    fn gather(&self, send: &[f64]) -> Option<Vec<Vec<f64>>> {
        use mpi::collective::Root;
        use mpi::datatype::PartitionMut;
        use mpi::topology::Communicator as _;
        let root = self.world.process_at_rank(0);
        let count = send.len() as i32;
        if self.rank() != 0 {
            root.gather_into(&count);
            root.gather_varcount_into(send);
            return None;
        }
        let mut counts = vec![0i32; self.size() as usize];
        root.gather_into_root(&count, &mut counts[..]);
        let displs = displacements(&counts);
        let total: i32 = counts.iter().sum();
        let mut all = vec![0.0f64; total as usize];
        {
            let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            root.gather_varcount_into_root(send, &mut partition);
        }
        Some(
            counts
                .iter()
                .zip(&displs)
                .map(|(&c, &d)| all[d as usize..(d + c) as usize].to_vec())
                .collect(),
        )
    }

    fn all_gather(&self, values: &[f64]) -> Vec<f64> {
        use mpi::collective::CommunicatorCollectives as _;
        let mut out = vec![0.0; values.len() * self.size() as usize];
        self.world.all_gather_into(values, &mut out[..]);
        out
    }

    fn all_gather_varcount(&self, send: &[f64], counts: &[usize]) -> Vec<f64> {
        use mpi::collective::CommunicatorCollectives as _;
        use mpi::datatype::PartitionMut;
        let counts: Vec<i32> = counts.iter().map(|&c| c as i32).collect();
        let displs = displacements(&counts);
        let total: i32 = counts.iter().sum();
        let mut all = vec![0.0f64; total as usize];
        {
            let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            self.world.all_gather_varcount_into(send, &mut partition);
        }
        all
    }

    fn all_max(&self, x: f64) -> f64 {
        use mpi::collective::{CommunicatorCollectives as _, SystemOperation};
        let mut y = 0.0;
        self.world
            .all_reduce_into(&x, &mut y, SystemOperation::max());
        y
    }

    fn broadcast(&self, x: u64) -> u64 {
        use mpi::collective::Root;
        use mpi::topology::Communicator as _;
        let mut y = x;
        self.world.process_at_rank(0).broadcast_into(&mut y);
        y
    }
}

/// A sparse all-to-all: each `(rank, values)` of `sends` goes to that rank (one message per
/// partner; an empty list sends nothing). Every rank learns what it will receive from an
/// all-gather of P counts a rank, so only the values themselves travel point to point.
/// Returns what every rank sent this one, `(rank, values)` in rank order.
pub fn exchange_lists(
    comm: &dyn Communicator,
    sends: Vec<(u32, Vec<f64>)>,
) -> Vec<(u32, Vec<f64>)> {
    let (me, ranks) = (comm.rank() as usize, comm.size() as usize);
    let mut row = vec![0.0; ranks];
    let mut plan = ExchangePlan::default();
    let mut send = Vec::new();
    for (q, values) in sends {
        if !values.is_empty() && q as usize != me {
            row[q as usize] = values.len() as f64;
            plan.sends.push((q, Vec::new()));
            send.push(values);
        }
    }
    let counts = comm.all_gather(&row);
    let mut receive = Vec::new();
    for q in (0..ranks).filter(|&q| q != me) {
        let count = counts[q * ranks + me] as usize;
        if count > 0 {
            plan.receives.push((q as u32, Vec::new()));
            receive.push(vec![0.0; count]);
        }
    }
    comm.exchange(&plan, &send, &mut receive);
    plan.receives.iter().map(|&(q, _)| q).zip(receive).collect()
}

/// Overwrites the ghosts' entries of `values` (one vector per local point) with their owners'.
pub fn exchange_vectors(
    comm: &dyn Communicator,
    plan: &ExchangePlan,
    values: &mut [components::DVec3],
) {
    exchange_packed(
        comm,
        plan,
        3,
        values,
        |values, l, out| out.extend(values[l].to_array()),
        |values, l, v| values[l] = components::DVec3::from_slice(v),
    );
}

/// Overwrites the ghosts' entries of each of `fields` (one scalar per local point) with their
/// owners', in one message per partner rank.
pub fn exchange_scalars(comm: &dyn Communicator, plan: &ExchangePlan, fields: &mut [&mut [f64]]) {
    exchange_packed(
        comm,
        plan,
        fields.len(),
        fields,
        |fields, l, out| out.extend(fields.iter().map(|f| f[l])),
        |fields, l, v| {
            for (f, &x) in fields.iter_mut().zip(v) {
                f[l] = x;
            }
        },
    );
}

/// One exchange of `width` values per point of `state`: `pack(state, l, buffer)` appends the
/// values of owned point `l` that a partner holds as a ghost, `unpack(state, l, values)`
/// stores a ghost's values.
pub fn exchange_packed<T: ?Sized>(
    comm: &dyn Communicator,
    plan: &ExchangePlan,
    width: usize,
    state: &mut T,
    pack: impl Fn(&T, usize, &mut Vec<f64>),
    unpack: impl Fn(&mut T, usize, &[f64]),
) {
    let send: Vec<Vec<f64>> = plan
        .sends
        .iter()
        .map(|(_, points)| {
            let mut buf = Vec::with_capacity(width * points.len());
            for &l in points {
                pack(state, l as usize, &mut buf);
            }
            buf
        })
        .collect();
    let mut receive: Vec<Vec<f64>> = plan
        .receives
        .iter()
        .map(|(_, points)| vec![0.0; width * points.len()])
        .collect();
    comm.exchange(plan, &send, &mut receive);
    for ((_, points), buf) in plan.receives.iter().zip(&receive) {
        for (&l, v) in points.iter().zip(buf.chunks_exact(width)) {
            unpack(state, l as usize, v);
        }
    }
}

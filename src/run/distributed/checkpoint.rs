//! The ranks' agreement before the setup's first collective (docs/MPI.md, "Bad input").
//!
//! Every rank reads the deck and the mesh and builds the global model on its own, so a file
//! that one rank cannot read (a node that does not see the file system, a file replaced while
//! the job starts) fails on that rank only. Such a rank goes straight to the agreement at the
//! end of `Simulation::prepare_distributed`; the others must meet it in an agreement of the
//! same shape before any other collective of the setup (the contact search's all-gathers),
//! or the two sides would pair collectives of different sizes: MPI then aborts the job
//! without the rank's message, or waits for ever. Here they meet it, and every rank leaves
//! with that rank's exit code (it reports its error, the others print nothing).
//!
//! The ranks that read their files also check that they built the same global model: the
//! decomposition and every exchange plan are computed by each rank from its own copy, so
//! copies that differ (one rank read another version of the mesh) would pair wrong points
//! silently. A difference stops every rank with exit 2, reported by rank 0.
use super::{Error, Model};
use crate::parallel::comm::{Communicator, agree};

/// Agrees that every rank has built its model, and the same one. `failure_agreed` is set when
/// this returns an error: every rank knows of it already and must not agree again.
///
/// # Errors
/// [`Error::OtherRank`] when another rank failed to build its model (its error comes first)
/// or, on every rank but 0, when the models differ; on rank 0, that the models differ.
pub(super) fn agree_before_collectives(
    comm: &dyn Communicator,
    model: &Model,
    failure_agreed: &mut bool,
) -> Result<(), Error> {
    let outcome = agree(comm, Ok(())).and_then(|()| same_model(comm, model));
    *failure_agreed = outcome.is_err();
    outcome
}

/// Every rank's (points, bonds, fingerprint) compared with rank 0's.
fn same_model(comm: &dyn Communicator, model: &Model) -> Result<(), Error> {
    let (hi, lo) = split(fingerprint(model));
    let mine = [
        model.points.len() as f64,
        model.bonds.neighbors.len() as f64,
        hi,
        lo,
    ];
    let all = comm.all_gather(&mine);
    let Some(other) = all.chunks_exact(4).position(|r| r != &all[..4]) else {
        return Ok(());
    };
    if comm.rank() != 0 {
        return Err(Error::OtherRank { code: 2 });
    }
    let row = &all[4 * other..4 * other + 4];
    Err(Error::Other(format!(
        "the MPI ranks built different models from the same deck: rank 0 has {} points and {} \
         bonds, rank {other} {} points and {} bonds{}; every rank reads the deck and the mesh \
         itself, so they must see the same files (a file system shared by all ranks)",
        all[0],
        all[1],
        row[0],
        row[1],
        if row[..2] == all[..2] {
            " with other positions, volumes, blocks or horizons"
        } else {
            ""
        },
    )))
}

/// FNV-1a over the bits of every point's reference position, volume, block and horizon and
/// every bond's far end: what the decomposition and the ghost plans are computed from.
fn fingerprint(model: &Model) -> u64 {
    let p = &model.points;
    let words = (p.reference.iter().flat_map(|x| x.to_array()))
        .chain(p.volume.iter().copied())
        .chain(p.horizon.iter().copied())
        .map(f64::to_bits)
        .chain(p.block.iter().map(|&b| u64::from(b)))
        .chain(model.bonds.neighbors.iter().map(|&j| u64::from(j)));
    words.fold(0xcbf2_9ce4_8422_2325, |h, w| {
        w.to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
    })
}

/// A u64 as two f64 holding its halves exactly (the communicator moves f64).
fn split(x: u64) -> (f64, f64) {
    (f64::from((x >> 32) as u32), f64::from(x as u32))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_keeps_both_halves_exactly() {
        let (hi, lo) = split(0xdead_beef_0123_4567);
        assert_eq!((hi as u64) << 32 | lo as u64, 0xdead_beef_0123_4567);
    }
}

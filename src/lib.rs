#![doc = include_str!("../README.md")]
//!
//! # Crate layout
//! deck → world → run → output: [`deck`] reads YAML, XML and free-format decks into one tree,
//! [`world`] turns it into points, bond families, blocks and conditions, [`run`] builds the
//! bevy_ecs world and drives the solver, [`output`] writes Exodus II through [`exodus`] and CSV
//! time series, [`restart`] saves and resumes runs, [`plot`] draws CSV columns, and
//! [`compare`] checks results against Peridigm's gold files with exodiff's semantics.

pub mod compare;
pub mod deck;
pub mod error;
pub mod exodus;
pub mod fuzzing;
pub mod huge_pages;
pub mod output;
pub mod parallel;
pub mod plot;
pub mod restart;
pub mod run;
pub mod snapshot;
pub mod world;

pub use error::Error;

use std::path::Path;

/// Reads a deck file and prepares its run. Mesh and node-set paths resolve against the current
/// directory, as in Peridigm; outputs go to `out_dir`.
///
/// # Errors
/// Any problem with the deck or the files it names.
pub fn prepare(deck_path: &Path, out_dir: &Path) -> Result<run::Simulation, Error> {
    let (deck, warnings) = deck::load_with_warnings(deck_path)?;
    let mut sim = run::Simulation::prepare(&deck, Path::new("."), out_dir)?;
    sim.add_deck_warnings(warnings);
    set_deck_source(&mut sim, deck_path);
    Ok(sim)
}

/// The deck text goes into rerun recordings as a document; `load` has read it already.
fn set_deck_source(sim: &mut run::Simulation, deck_path: &Path) {
    if let Ok(text) = std::fs::read_to_string(deck_path) {
        let name = deck_path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        sim.set_deck_source(name, text);
    }
}

/// [`prepare`] for one rank of a distributed run (`mpirun -np N peridigm DECK`, docs/MPI.md):
/// every rank calls it with the run's communicator. `peridigm_order` keeps Peridigm's force
/// order where the pair-force path would apply (`--peridigm-order`; the ghost layers
/// depend on it, so it is chosen here rather than after).
///
/// # Errors
/// As [`prepare`]; an error on another rank
/// ([`Error::OtherRank`]).
pub fn prepare_distributed(
    deck_path: &Path,
    out_dir: &Path,
    comm: std::rc::Rc<dyn parallel::comm::Communicator>,
    peridigm_order: bool,
) -> Result<run::Simulation, Error> {
    match deck::load_with_warnings(deck_path) {
        Ok((deck, warnings)) => {
            let mut sim = run::Simulation::prepare_distributed(
                &deck,
                Path::new("."),
                out_dir,
                comm,
                peridigm_order,
            )?;
            sim.add_deck_warnings(warnings);
            set_deck_source(&mut sim, deck_path);
            Ok(sim)
        }
        Err(e) => parallel::comm::agree(&*comm, Err(e.into())),
    }
}

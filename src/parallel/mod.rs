//! Distributed runs over MPI (issue 13, docs/MPI.md): which rank owns which point
//! ([`decomposition`]), the ghost points a rank holds and what it exchanges
//! ([`ghosts`]), and the model a rank runs ([`local`]). These are pure functions of the global
//! model, computed alike on every rank. The communication itself (`comm`, feature `mpi`) is
//! the only part that needs MPI.
pub mod comm;
pub mod decomposition;
pub mod ghosts;
pub mod local;

//! The application's error: everything a run can end with, and the exit code for each.
use crate::deck::DeckError;
use crate::exodus::ExodusError;

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The deck, a mesh or a node-set file is wrong, or asks for something not implemented.
    #[error(transparent)]
    Deck(#[from] DeckError),
    /// An Exodus file cannot be read or written.
    #[error(transparent)]
    Exodus(#[from] ExodusError),
    /// A force became NaN or infinite (Peridigm aborts here too, spec §6.2 step 10).
    #[error(
        "step {step}: {field} of point {point} is not finite (NaN or infinite); the run is unstable. \
         The time step is {dt:e} and the stable estimate is {critical_dt:e}: lower the \"Safety Factor\" \
         or the \"Fixed dt\" in the Verlet list. Frames written so far are kept."
    )]
    NonFinite {
        /// Step number.
        step: u64,
        /// Point number (global id + 1, as in the output and node sets).
        point: u64,
        /// Field that went bad.
        field: &'static str,
        /// Time step used.
        dt: f64,
        /// Critical time step estimate.
        critical_dt: f64,
    },
    /// A boundary or initial condition's value is NaN or infinite at a point.
    #[error(
        "boundary condition '{condition}' is {value} at point {point} (x = {}, y = {}, z = {}) at \
         time t = {time:e}: its Value divides by zero or calls a function outside its domain \
         (such as sqrt or log of a negative number) there; change it so that it is finite at \
         every point of its node set and at every time",
        position[0], position[1], position[2]
    )]
    BadCondition {
        /// The condition's deck name.
        condition: String,
        /// The value (NaN or ±infinity).
        value: f64,
        /// Point number (global id + 1, as in the output and node sets).
        point: u64,
        /// The point's reference position.
        position: [f64; 3],
        /// The time the value was evaluated at.
        time: f64,
    },
    /// A comparison could not be made.
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    /// An output stream (Exodus, CSV or CDL file) cannot be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A restart state cannot be read, used or written.
    #[error(transparent)]
    Restart(#[from] crate::restart::RestartError),
    /// A plot cannot be made.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Rerun logging could not start or failed (frames logged before stay recorded).
    #[error("{0}")]
    Rerun(String),
    /// The run asks for something this binary was built without.
    #[error(
        "unsupported: {what} needs the `{feature}` cargo feature, which this build of peridigm \
         does not have; rebuild with `cargo build --release --features {feature}`"
    )]
    NotBuilt {
        /// What asked for it (a flag or deck key).
        what: String,
        /// The cargo feature.
        feature: &'static str,
    },
    /// Anything else with a message.
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// Exit code: 3 for a keyword not implemented yet, 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Deck(DeckError::Unsupported { .. }) | Error::NotBuilt { .. } => 3,
            Error::Deck(_) | Error::Compare(_) | Error::Other(_) | Error::BadCondition { .. } => 2,
            Error::Exodus(_) | Error::Output(_) | Error::Restart(_) | Error::Plot(_) => 2,
            Error::Rerun(_) => 2,
            Error::NonFinite { .. } => 1,
        }
    }
}

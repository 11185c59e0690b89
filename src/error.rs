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
    /// An implicit or quasi-static step did not converge (spec §6.6 step 6).
    #[error(
        "solver {solver}: step {step} (t = {time:e}) did not converge: residual {residual:e} after \
         {iterations} iterations, tolerance {tolerance:e}{detail}. Frames written so far are kept. \
         Use more load steps, a larger \"Maximum Solver Iterations\", or an \
         \"Adaptive Load-Stepping\" list to halve failing steps."
    )]
    NotConverged {
        /// Solver list name and type.
        solver: String,
        /// Step number within the solver (1-based).
        step: u64,
        /// The step's target time.
        time: f64,
        /// Iterations done.
        iterations: u32,
        /// Final residual measure.
        residual: f64,
        /// The tolerance.
        tolerance: f64,
        /// Further detail, e.g. a failed linear solve (with a leading space), or empty.
        detail: String,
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
    /// Anything else with a message.
    #[error("{0}")]
    Other(String),
}

impl Error {
    /// Exit code: 3 for a keyword not implemented yet, 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Deck(DeckError::Unsupported { .. }) => 3,
            Error::Deck(_) | Error::Compare(_) | Error::Other(_) | Error::BadCondition { .. } => 2,
            Error::Exodus(_) | Error::Output(_) | Error::Restart(_) | Error::Plot(_) => 2,
            Error::NonFinite { .. } | Error::NotConverged { .. } => 1,
        }
    }
}

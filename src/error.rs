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
         The time step is {dt:e} and the stable estimate is {stable}: lower the \"Safety Factor\" \
         or the \"Fixed dt\" in the Verlet list. Frames written so far are kept.",
        stable = crate::run::stop::stable_estimate(*critical_dt)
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
    /// A point moved more than its horizon relative to a bonded neighbour in one step, in a run
    /// that stops on instability (see [`crate::run::stop`]; otherwise this is one warning).
    #[error(
        "step {step} (t = {time:e}): point {point} moved {distance:e} relative to its bonded \
         neighbour {neighbor} in one step, more than its horizon {horizon:e}; the run is unstable, or a condition moves points faster than the \
         material can follow. The time step is {dt:e} and the stable estimate is \
         {stable}: lower the \"Safety Factor\" or the \"Fixed dt\" in the Verlet list, \
         or check the conditions' Values. The frames written so far, and this step's, are kept.",
        stable = crate::run::stop::stable_estimate(*critical_dt)
    )]
    RunawayPoint {
        /// Step number.
        step: u64,
        /// Time reached.
        time: f64,
        /// Point number (global id + 1, as in the output and node sets).
        point: u64,
        /// The neighbour it moved away from (numbered as `point`).
        neighbor: u64,
        /// How far it moved relative to that neighbour in the step.
        distance: f64,
        /// Its horizon.
        horizon: f64,
        /// Time step used.
        dt: f64,
        /// Critical time step estimate.
        critical_dt: f64,
    },
    /// The kinetic energy grew past the energy a run without load started with, in a run that
    /// stops on instability (see [`crate::run::stop`]; otherwise this is one warning).
    #[error(
        "step {step} (t = {time:e}): the kinetic energy is {kinetic:e}, more than {limit} times \
         the {initial:e} the run started with, though no condition loads the body: the run is \
         unstable. The time step is {dt:e} and the stable estimate is {stable}: lower \
         the \"Safety Factor\" or the \"Fixed dt\" in the Verlet list. The frames written so \
         far, and this step's, are kept.",
        limit = crate::run::stop::ENERGY_GROWTH_LIMIT,
        stable = crate::run::stop::stable_estimate(*critical_dt)
    )]
    Unstable {
        /// Step number.
        step: u64,
        /// Time reached.
        time: f64,
        /// Kinetic energy now.
        kinetic: f64,
        /// Kinetic plus stored energy at the start.
        initial: f64,
        /// Time step used.
        dt: f64,
        /// Critical time step estimate.
        critical_dt: f64,
    },
    /// SIGINT or SIGTERM stopped the run after a step (see [`crate::run::stop`]).
    #[error(
        "stopped by {} after step {step} of {steps} (t = {time:?}); its frame is written and the \
         output files are closed{}",
        crate::run::stop::signal_name(*signal),
        match restart {
            Some(dir) => format!(
                "; restart state {}: to go on, set the solver's \"Initial Time\" to {time:?} \
                 and run the deck again",
                dir.display()
            ),
            None => String::new(),
        }
    )]
    Stopped {
        /// The signal's number (2 for SIGINT, 15 for SIGTERM).
        signal: usize,
        /// Steps done (counted from the run's own start).
        step: u64,
        /// Steps the run was to take.
        steps: u64,
        /// Time reached.
        time: f64,
        /// The restart directory written, when restart is on.
        restart: Option<std::path::PathBuf>,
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
    /// An ImplicitDiffusion load step failed (spec §6.8): its flux divergence is not finite, or
    /// its residual stayed above 100 times the tolerance (where Peridigm aborts the analysis).
    #[error(
        "solver {solver}: load step {step} (t = {time:e}): {reason}. Frames written so far are kept."
    )]
    DiffusionFailed {
        /// Solver list name.
        solver: String,
        /// Load step (1-based).
        step: u64,
        /// The step's time.
        time: f64,
        /// What failed and what to change.
        reason: String,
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
    /// A user material routine returned NaN or infinity (`User Correspondence`).
    #[error("{0}")]
    UserRoutine(String),
    /// A distributed run ended because of an error on another rank, which reports it
    /// (`crate::run::distributed`); this rank exits with the same code and prints nothing.
    #[error("the run stopped on another MPI rank (exit code {code})")]
    OtherRank {
        /// The exit code of the rank that reports the error.
        code: u8,
    },
}

impl Error {
    /// Exit code: 3 for a keyword not implemented yet, 2 for bad input, 1 for a failed run
    /// (non-finite, unstable or runaway), 128 + the signal's number for a run stopped by a
    /// signal (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Stopped { signal, .. } => (128 + *signal).min(255) as u8,
            Error::RunawayPoint { .. } | Error::Unstable { .. } => 1,
            Error::Deck(DeckError::Unsupported { .. }) | Error::NotBuilt { .. } => 3,
            Error::Deck(_) | Error::Compare(_) | Error::Other(_) | Error::BadCondition { .. } => 2,
            Error::Exodus(_) | Error::Output(_) | Error::Restart(_) | Error::Plot(_) => 2,
            Error::Rerun(_) => 2,
            Error::NonFinite { .. } | Error::NotConverged { .. } | Error::UserRoutine(_) => 1,
            Error::DiffusionFailed { .. } => 1,
            Error::OtherRank { code } => *code,
        }
    }
}

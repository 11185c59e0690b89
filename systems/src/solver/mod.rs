//! Time integrators and static solvers (spec §6). Each solver is one module holding its
//! parameters and the systems or loop of its step; the order of systems is written in
//! `crate::schedule`.
pub mod adaptive_load_stepping;
pub mod adaptive_time_step;
pub mod block_sgs;
pub mod critical_time_step;
pub mod diffusion_host;
pub mod implicit;
pub mod implicit_diffusion;
pub mod iteration_observer;
pub mod model_host;
pub mod multiphysics_implicit;
pub mod multiphysics_nox;
pub mod multiphysics_quasi_static;
pub mod multiphysics_tangent;
pub mod nested_dissection;
pub mod newton;
pub mod nonlinear_cg;
pub mod nox_directions;
pub mod nox_quasi_static;
pub mod quasi_static;
pub mod rigid_modes;
pub mod sparse;
pub mod sparse_direct;
pub mod tangent;
pub mod tangent_correspondence;
pub mod tangent_reach;
pub mod trust_region;
pub mod verlet;

/// Why an implicit or quasi-static solver stopped; each solver's error is this type.
#[derive(Debug)]
pub enum SolveError<E> {
    /// A step did not converge.
    NotConverged {
        /// Step number (1-based).
        step: u64,
        /// Time of the step.
        time: f64,
        /// Iterations done.
        iteration: u32,
        /// Final residual, in the solver's own measure.
        residual: f64,
        /// Tolerance.
        tolerance: f64,
        /// What else went wrong (a failed linear solve), if anything.
        detail: Option<String>,
    },
    /// A force or condition became NaN or infinite (see `crate::status::RunStatus`).
    NonFinite,
    /// The per-step callback failed (output).
    Callback(E),
}

/// The solver types Peridigm knows (spec §6.1), checked in this order.
pub const PERIDIGM_SOLVERS: &[&str] = &[
    "Verlet",
    "QuasiStatic",
    "NOXQuasiStatic",
    "Implicit",
    "ImplicitDiffusion",
];

/// Nonlinear iterations of the last load step of `NOXQuasiStatic` (Peridigm's global output
/// `Nonlinear_Solver_Iterations`; 0 before the first step and for the other solvers).
#[derive(bevy_ecs::prelude::Resource, Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct NonlinearSolverIterations(pub u32);

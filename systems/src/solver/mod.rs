//! Time integrators and static solvers (spec §6). Each solver is one module holding its
//! parameters and the systems or loop of its step; the order of systems is written in
//! `crate::schedule`.
pub mod critical_time_step;
pub mod implicit;
pub mod newton;
pub mod nox_quasi_static;
pub mod quasi_static;
pub mod sparse;
pub mod tangent;
pub mod verlet;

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

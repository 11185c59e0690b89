//! Time integrators (spec §6). Each solver is one module holding its parameters and the systems
//! of its step; the order of those systems is written in `crate::schedule`.
pub mod critical_time_step;
pub mod verlet;

/// The solver types Peridigm knows (spec §6.1), checked in this order.
pub const PERIDIGM_SOLVERS: &[&str] = &[
    "Verlet",
    "QuasiStatic",
    "NOXQuasiStatic",
    "Implicit",
    "ImplicitDiffusion",
];

//! The scheduled systems of the peridigm kernel: boundary conditions, materials, damage,
//! integrators, and the function language they evaluate.
//!
//! The order in which systems run is written in one place only, [`schedule`], and mirrors
//! Peridigm's model evaluator (spec §7.1) and velocity-Verlet step (spec §6.2). Every other
//! module only joins a set. Kernels are plain functions over slices, parallel over points with
//! [`par`] so their results never depend on the thread count.
#![warn(missing_docs)]

pub mod bc;
pub mod compute;
pub mod contact;
pub mod damage;
pub mod function;
pub mod influence;
pub mod material;
pub mod par;
pub mod rkpm;
pub mod schedule;
pub mod solver;
pub mod status;
pub mod timing;

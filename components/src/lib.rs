//! Data of the peridigm kernel: ECS components and resources, and nothing that runs.
//!
//! Points are entities carrying [`point::PointId`], [`point::ReferencePosition`],
//! [`point::Volume`] and [`point::BlockIndex`]; the hot data that kernels iterate lives in
//! structure-of-arrays resources indexed by point index ([`point::PointData`],
//! [`point::Kinematics`]), and bond families are CSR tables ([`bonds::BondFamily`]).
//! Setup data (constant after the world is built) is typed apart from evolving state.
#![warn(missing_docs)]

pub mod binary_damage;
pub mod blocks;
pub mod bonds;
pub mod orientation;
pub mod point;
pub mod thermal;
pub mod time;

pub use glam::DVec3;

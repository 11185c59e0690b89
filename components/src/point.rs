//! Points: the ECS components a point entity carries and the SoA resources kernels read.
//!
//! Peridigm calls a point both "node" and "element" (spec §0): one point is one SPHERE element
//! in the output. Point index `i` (0-based, the order the discretization produced) indexes every
//! slice below; the Peridigm global id is kept separately because Exodus meshes number their
//! elements freely (spec §1.3).
use bevy_ecs::prelude::*;
use glam::DVec3;

/// Index of a point in every SoA slice (0-based, discretization order).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PointId(pub u32);

/// Reference (model) coordinates X of a point.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct ReferencePosition(pub DVec3);

/// Volume V of a point.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Volume(pub f64);

/// Index of the point's block in [`crate::blocks::Blocks`].
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BlockIndex(pub u32);

/// Constant-after-setup point data, one entry per point.
#[derive(Resource, Debug, Default, Clone)]
pub struct PointData {
    /// Reference coordinates X.
    pub reference: Vec<DVec3>,
    /// Point volumes V.
    pub volume: Vec<f64>,
    /// Block index per point (into [`crate::blocks::Blocks`]).
    pub block: Vec<u32>,
    /// Peridigm global id (0-based); output writes id + 1 (spec §10.2).
    pub global_id: Vec<u64>,
    /// Horizon δ of the point (its block's horizon).
    pub horizon: Vec<f64>,
    /// Density ρ of the point's block material (mass = ρV).
    pub density: Vec<f64>,
}

impl PointData {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }
}

/// Evolving kinematic state, one entry per point (Peridigm's "mothership" vectors, spec §0).
#[derive(Resource, Debug, Default, Clone)]
pub struct Kinematics {
    /// Displacement u.
    pub displacement: Vec<DVec3>,
    /// Current coordinates y = X + u.
    pub current: Vec<DVec3>,
    /// Velocity v.
    pub velocity: Vec<DVec3>,
    /// Acceleration a = (f + b)/ρ used by the integrator.
    pub acceleration: Vec<DVec3>,
    /// Force density f (force per unit volume): internal, summed over blocks, plus contact
    /// (Peridigm's mothership `force`, output as `Force_Density`; spec §5, §9.2).
    pub force_density: Vec<DVec3>,
    /// Contact force density f^c (already included in `force_density`).
    pub contact_force_density: Vec<DVec3>,
    /// External (body) force density b.
    pub external_force_density: Vec<DVec3>,
}

impl Kinematics {
    /// Zero state for `n` points at the reference positions.
    pub fn at_rest(reference: &[DVec3]) -> Self {
        let n = reference.len();
        Kinematics {
            displacement: vec![DVec3::ZERO; n],
            current: reference.to_vec(),
            velocity: vec![DVec3::ZERO; n],
            acceleration: vec![DVec3::ZERO; n],
            force_density: vec![DVec3::ZERO; n],
            contact_force_density: vec![DVec3::ZERO; n],
            external_force_density: vec![DVec3::ZERO; n],
        }
    }
}

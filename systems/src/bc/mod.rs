//! Boundary and initial conditions (Peridigm `src/core/Peridigm_BoundaryAndInitialConditionManager.cpp`,
//! `Peridigm_BoundaryCondition.cpp`; spec §8).
//!
//! Every condition acts on one coordinate of the points of one node set, with a value given by
//! a [`Function`] of the reference coordinates x, y, z and the time t. Conditions apply in deck
//! order, so a later one on the same degree of freedom overwrites an earlier one (spec §8.2).
use bevy_ecs::prelude::*;

use crate::function::Function;
use crate::status::BadConditionValue;

pub mod body_force;
pub mod fluid_pressure;
pub mod initial_conditions;
pub mod prescribed_displacement;
pub mod temperature;
pub mod values;

/// The condition types this build implements, by their deck spelling.
pub const SUPPORTED_TYPES: &[&str] = &[
    "Initial Displacement",
    "Initial Velocity",
    "Prescribed Displacement",
    "Body Force",
    "Initial Temperature",
    "Prescribed Temperature",
    "Thermal Flux",
    "Prescribed Fluid Pressure U",
    "Initial Fluid Pressure U",
];

/// Every condition type Peridigm knows (spec §8.2), for did-you-mean messages.
pub const PERIDIGM_TYPES: &[&str] = &[
    "Prescribed Displacement",
    "Initial Displacement",
    "Initial Velocity",
    "Body Force",
    "Prescribed Temperature",
    "Initial Temperature",
    "Thermal Flux",
    "Prescribed Fluid Pressure U",
    "Initial Fluid Pressure U",
];

/// What a condition sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BcKind {
    /// u_k = g(X, 0) once, before material initialisation.
    InitialDisplacement,
    /// v_k = g(X, 0) once.
    InitialVelocity,
    /// u_k follows g(X, t) through increments (spec §8.2).
    PrescribedDisplacement,
    /// External force density b_k = g(X, t).
    BodyForce,
    /// T = g(X, 0) once.
    InitialTemperature,
    /// T = g(X, t), ΔT = g(X, t) − g(X, 0) (spec §8.2).
    PrescribedTemperature,
    /// T = 0 whenever the conditions apply, ΔT left alone, and a fixed temperature row of
    /// ImplicitDiffusion: Peridigm's `NeumannBC` (`Peridigm_BoundaryCondition.cpp`) writes its
    /// `nodalValues`, which start at 0 and are never updated, and never evaluates `Value`
    /// (`bc::temperature`).
    ThermalFlux,
    /// The fluid pressure U of a `Multiphysics: 1` run follows g(X, t) through increments, as
    /// a prescribed displacement (`material::multiphysics_elastic`).
    PrescribedFluidPressure,
    /// U = g(X, 0) once, then Y = U.
    InitialFluidPressure,
}

/// One condition from the deck's `Boundary Conditions` list.
#[derive(Debug, Clone)]
pub struct BoundaryCondition {
    /// Deck name of the condition's list (for messages).
    pub name: String,
    /// What it sets.
    pub kind: BcKind,
    /// Point indices of its node set.
    pub points: Vec<u32>,
    /// Coordinate 0, 1, 2 for x, y, z.
    pub coordinate: usize,
    /// The value g(x, y, z, t), compiled with variables `["x", "y", "z", "t"]`.
    pub value: Function,
}

/// All conditions, in deck order.
#[derive(Resource, Debug, Default, Clone)]
pub struct BoundaryConditions(pub Vec<BoundaryCondition>);

impl BoundaryConditions {
    /// The conditions of one kind, in deck order.
    pub fn of_kind(&self, kind: BcKind) -> impl Iterator<Item = &BoundaryCondition> {
        self.0.iter().filter(move |bc| bc.kind == kind)
    }
}

/// g(X, t) of a condition at reference position `x`.
#[inline]
pub fn value_at(bc: &BoundaryCondition, x: components::DVec3, t: f64) -> f64 {
    bc.value.eval(&[x.x, x.y, x.z, t])
}

/// Records in `first` (unless it already holds one) that `bc` gave the value `v` at point
/// `point` and time `t`, if `v` is NaN or infinite. The systems call it on every value they
/// set, in point order, so the report does not depend on the thread count.
#[inline]
pub fn check_value(
    first: &mut Option<BadConditionValue>,
    bc: &BoundaryCondition,
    point: usize,
    t: f64,
    v: f64,
) {
    if !v.is_finite() && first.is_none() {
        *first = Some(BadConditionValue {
            condition: bc.name.clone(),
            point,
            time: t,
            value: v,
        });
    }
}

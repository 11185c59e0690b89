//! Run status: problems a system detects during a step, read by the solver loop.
use bevy_ecs::prelude::*;

/// A non-finite value found after force summation (Peridigm aborts here too, spec §6.2 step 10).
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// Step number at which it happened.
    pub step: u64,
    /// Point index.
    pub point: usize,
    /// Field name (`Force_Density`, `External_Force_Density`, `Velocity`).
    pub field: &'static str,
}

/// A boundary or initial condition whose value is NaN or infinite at a point: its `Value`
/// divides by zero or calls a function outside its domain there (Users Guide §2.2.4;
/// Peridigm would carry the NaN into the solution).
#[derive(Debug, Clone, PartialEq)]
pub struct BadConditionValue {
    /// The condition's deck name.
    pub condition: String,
    /// Point index.
    pub point: usize,
    /// The time it was evaluated at.
    pub time: f64,
    /// The value (NaN or ±infinity).
    pub value: f64,
}

/// Problems found by systems during the current step.
#[derive(Resource, Debug, Default, Clone)]
pub struct RunStatus {
    /// First non-finite value found, if any.
    pub non_finite: Option<NonFinite>,
    /// First non-finite condition value found, if any.
    pub bad_condition: Option<BadConditionValue>,
    /// Warnings for the user, printed and cleared by the solver loop.
    pub warnings: Vec<String>,
    /// A user material routine returned a non-finite value: the message names the library,
    /// the symbol and the point (`material::user_correspondence`); the run ends with code 1.
    pub user_routine_failure: Option<String>,
}

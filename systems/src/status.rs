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

/// Problems found by systems during the current step.
#[derive(Resource, Debug, Default, Clone)]
pub struct RunStatus {
    /// First non-finite value found, if any.
    pub non_finite: Option<NonFinite>,
    /// Warnings for the user, printed and cleared by the solver loop.
    pub warnings: Vec<String>,
}

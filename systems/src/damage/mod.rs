//! Damage models: which blocks break bonds, and the point `Damage` they report.
//!
//! Damage runs first in every model evaluation, on the current positions, so a bond broken in a
//! step carries no force in that same step (spec §4, §7.1). Bond damage lives in the owner's
//! bond list; the two copies of a physical bond break independently (spec §4, Appendix A.3).
use bevy_ecs::prelude::*;

pub mod critical_stretch;
pub mod time_dependent_critical_stretch;

/// Every damage model name Peridigm (and the DLR fork) knows, for did-you-mean messages.
pub const PERIDIGM_DAMAGE_MODELS: &[&str] = &[
    "Critical Stretch",
    "Interface Aware",
    "Time Dependent Critical Stretch",
    "Initial Damage",
    "Johnson Cook",
    "Von Mises Stress",
    "Critical Energy",
];

/// The damage models this build implements.
pub const SUPPORTED_DAMAGE_MODELS: &[&str] =
    &["Critical Stretch", "Time Dependent Critical Stretch"];

/// The damage model of one block.
#[derive(Debug, Clone)]
pub enum DamageModel {
    /// No damage: bonds never break.
    None,
    /// `Critical Stretch` (spec §4.1).
    CriticalStretch(critical_stretch::CriticalStretchParams),
    /// `Time Dependent Critical Stretch`: s_c = f(t) (spec §4.3).
    TimeDependentCriticalStretch(crate::function::Function),
}

/// The damage model of every block, indexed by block index.
#[derive(Resource, Debug, Default, Clone)]
pub struct BlockDamageModels(pub Vec<DamageModel>);

/// Point damage D_i (the `Damage` output), NP1.
#[derive(Resource, Debug, Default, Clone)]
pub struct PointDamage(pub Vec<f64>);

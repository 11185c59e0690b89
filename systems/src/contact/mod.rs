//! Contact between points that are not bonded: which pairs may touch (search), and the
//! short-range repulsive force between them (Peridigm `src/core/Peridigm_ContactManager.cpp`,
//! `src/contact/Peridigm_ShortRangeForceContactModel.cpp`; spec §5; Users Guide §3.7).
//!
//! A deck's contact, as Peridigm reads it (`src/world/contact.rs`), is its first model acting on
//! every block pair (spec §5, Appendix A.24); [`ContactSettings::interaction`] keeps a model per
//! block pair all the same, so that the search and the force need no change should a pairing
//! ever be honoured. Pairs bonded in the reference configuration never contact, as in Peridigm,
//! even once the bond breaks.
use bevy_ecs::prelude::*;

use crate::function::Function;

pub mod active;
pub mod search;
pub mod short_range_force;

/// The contact model names Peridigm knows.
pub const CONTACT_MODELS: &[&str] = &["Short Range Force", "Time Dependent Short Range Force"];

/// The friction coefficient μ of a model.
#[derive(Debug, Clone)]
pub enum Friction {
    /// A constant (`Short Range Force`).
    Constant(f64),
    /// μ(t) (`Time Dependent Short Range Force`), re-evaluated every step in every solver.
    OfTime(Function),
}

impl Friction {
    /// μ at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Friction::Constant(mu) => *mu,
            Friction::OfTime(f) => f.eval(&[t]),
        }
    }
}

/// One `Short Range Force` model.
#[derive(Debug, Clone)]
pub struct ShortRangeForce {
    /// Deck name of the model.
    pub name: String,
    /// `Contact Radius` r_c: pairs closer than this repel.
    pub contact_radius: f64,
    /// `Spring Constant` k.
    pub spring_constant: f64,
    /// `Friction Coefficient` μ.
    pub friction: Friction,
}

/// The `Contact` list: models, which block pairs use which model, and the search settings.
#[derive(Resource, Debug, Clone)]
pub struct ContactSettings {
    /// `Search Radius` r_s.
    pub search_radius: f64,
    /// `Search Frequency` N_s: the pair list is rebuilt every N_s steps.
    pub search_frequency: u64,
    /// The models.
    pub models: Vec<ShortRangeForce>,
    /// `interaction[a * n_blocks + b]`: the model index for points of blocks a and b, if they
    /// interact (symmetric).
    pub interaction: Vec<Option<u16>>,
    /// Number of blocks.
    pub n_blocks: usize,
}

impl ContactSettings {
    /// The model for a pair of points of blocks `a` and `b`.
    #[inline]
    pub fn model_for(&self, a: u32, b: u32) -> Option<u16> {
        self.interaction[a as usize * self.n_blocks + b as usize]
    }

    /// The largest contact radius of any model.
    pub fn max_contact_radius(&self) -> f64 {
        self.models
            .iter()
            .map(|m| m.contact_radius)
            .fold(0.0, f64::max)
    }
}

/// Contact pairs, CSR by point (ascending), each with the model that applies to it: the pairs
/// of a search (`search::search`, a distributed run's rank search) or the sub-list of those that
/// can touch (`active`).
#[derive(Debug, Default, Clone)]
pub struct ContactPairs {
    /// `offsets[i]..offsets[i+1]` index the pairs of point i.
    pub offsets: Vec<usize>,
    /// The other point of each pair.
    pub neighbors: Vec<u32>,
    /// The model of each pair.
    pub model: Vec<u16>,
    /// Per pair (i, j): whether (j, i) is a pair too, so both sides' τ act (they differ where
    /// the families are not symmetric: j bonded to i without i bonded to j).
    pub mutual: Vec<bool>,
}

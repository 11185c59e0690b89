//! Global (whole-model) output variables: one number per frame, written as Exodus global
//! variables and CSV columns (spec §9.2; definitions in `systems::compute::energy`).
use components::blocks::Blocks;
use components::point::PointData;
use systems::compute::energy;

use super::fields::{Field, FrameData, Values};

/// A global quantity an `Output Variables` list can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GlobalQuantity {
    /// Σ ½ ρ V |v|² (Peridigm `Global_Kinetic_Energy`).
    KineticEnergy,
    /// Σ_b |Σ_{i∈b} ρ V v| (Peridigm's scalar `Global_Linear_Momentum`, spec §9.2).
    LinearMomentum,
    /// Σ_b |Σ_{i∈b} ρ V (v × y)| (Peridigm's scalar `Global_Angular_Momentum`).
    AngularMomentum,
    /// Σ W V over every material (not registered upstream, spec §9.1).
    StrainEnergy,
    /// Σ W V / Σ V (not registered upstream).
    StrainEnergyDensity,
    /// Newton iterations of the last `NOXQuasiStatic` load step (spec §6.7).
    NonlinearSolverIterations,
}

/// Deck name → quantity.
pub const GLOBALS: &[(&str, GlobalQuantity)] = &[
    ("Global_Kinetic_Energy", GlobalQuantity::KineticEnergy),
    ("Global_Linear_Momentum", GlobalQuantity::LinearMomentum),
    ("Global_Angular_Momentum", GlobalQuantity::AngularMomentum),
    ("Global_Strain_Energy", GlobalQuantity::StrainEnergy),
    (
        "Global_Strain_Energy_Density",
        GlobalQuantity::StrainEnergyDensity,
    ),
    (
        "Nonlinear_Solver_Iterations",
        GlobalQuantity::NonlinearSolverIterations,
    ),
];

impl GlobalQuantity {
    /// Peridigm's spelling.
    pub fn name(self) -> &'static str {
        GLOBALS
            .iter()
            .find(|(_, g)| *g == self)
            .map(|(n, _)| *n)
            .expect("invariant: every global quantity has a name")
    }

    /// The point field the quantity reduces, if any.
    pub fn field(self) -> Option<Field> {
        match self {
            GlobalQuantity::KineticEnergy => Some(Field::KineticEnergy),
            GlobalQuantity::LinearMomentum => Some(Field::LinearMomentum),
            GlobalQuantity::AngularMomentum => Some(Field::AngularMomentum),
            GlobalQuantity::StrainEnergy | GlobalQuantity::StrainEnergyDensity => {
                Some(Field::StrainEnergy)
            }
            GlobalQuantity::NonlinearSolverIterations => None,
        }
    }

    /// The value at the frame's state.
    pub fn value(self, frame: &FrameData) -> f64 {
        let blocks = frame.world.resource::<Blocks>();
        match self {
            GlobalQuantity::KineticEnergy => with_scalar(frame, Field::KineticEnergy, |v| {
                energy::sum_by_block(blocks, v)
            }),
            GlobalQuantity::LinearMomentum => with_vector(frame, Field::LinearMomentum, |v| {
                energy::sum_of_block_magnitudes(blocks, v)
            }),
            GlobalQuantity::AngularMomentum => with_vector(frame, Field::AngularMomentum, |v| {
                energy::sum_of_block_magnitudes(blocks, v)
            }),
            GlobalQuantity::StrainEnergy => with_scalar(frame, Field::StrainEnergy, |v| {
                energy::sum_by_block(blocks, v)
            }),
            GlobalQuantity::StrainEnergyDensity => {
                let volume = &frame.world.resource::<PointData>().volume;
                let total = energy::sum_by_block(blocks, volume);
                with_scalar(frame, Field::StrainEnergy, |v| {
                    energy::sum_by_block(blocks, v)
                }) / total
            }
            GlobalQuantity::NonlinearSolverIterations => frame
                .world
                .get_resource::<systems::solver::NonlinearSolverIterations>()
                .map_or(0.0, |n| f64::from(n.0)),
        }
    }
}

fn with_scalar<R>(frame: &FrameData, f: Field, g: impl FnOnce(&[f64]) -> R) -> R {
    match &*frame.values(f) {
        Values::Scalar(v) => g(v),
        Values::Vector(_) | Values::Tensor(_) => unreachable!("invariant: {f:?} is a scalar field"),
    }
}

fn with_vector<R>(frame: &FrameData, f: Field, g: impl FnOnce(&[components::DVec3]) -> R) -> R {
    match &*frame.values(f) {
        Values::Vector(v) => g(v),
        Values::Scalar(_) | Values::Tensor(_) => unreachable!("invariant: {f:?} is a vector field"),
    }
}

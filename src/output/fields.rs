//! The point variables an `Output Variables` list (or a compute class's `Variable`) can name,
//! and how each is computed from the world (spec §9.2, §10.2). Vectors go out as nodal
//! variables `NameX/Y/Z`, scalars as element variables.
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::blocks::Blocks;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;
use systems::compute::energy;
use systems::damage::point_damage_values;
use systems::influence::BondInfluence;
use systems::material::correspondence::{
    self, CorrespondencePoint, CorrespondenceState, NP1, Tensor,
};
use systems::material::elastic::{ElasticParams, LpsState, stored_elastic_energy_density};
use systems::material::state::MaterialState;
use systems::material::{BlockMaterials, MaterialModel};

/// How a variable is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Nodal vector `NameX`, `NameY`, `NameZ`.
    NodalVector,
    /// Element scalar.
    ElementScalar,
    /// Nodal scalar (`Temperature`, `Temperature_Change`).
    NodalScalar,
    /// Element full tensor `NameXX`, `NameXY`, …, `NameZZ` (row-major, spec §10.2).
    ElementTensor,
}

/// Component suffixes of a vector, in Peridigm's order.
pub const VECTOR_COMPONENTS: [&str; 3] = ["X", "Y", "Z"];

/// Component suffixes of a full tensor, in Peridigm's (row-major) order.
pub const TENSOR_COMPONENTS: [&str; 9] = ["XX", "XY", "XZ", "YX", "YY", "YZ", "ZX", "ZY", "ZZ"];

/// A point variable this build can write.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// u.
    Displacement,
    /// v.
    Velocity,
    /// f/ρ from the output force density (no body force, spec §9.2).
    Acceleration,
    /// f V.
    Force,
    /// Internal force density f.
    ForceDensity,
    /// Body force density b.
    ExternalForceDensity,
    /// Contact force density f^c.
    ContactForceDensity,
    /// f^c V.
    ContactForce,
    /// Current coordinates y.
    Coordinates,
    /// Reference coordinates X.
    ModelCoordinates,
    /// V.
    Volume,
    /// Global id + 1.
    ElementId,
    /// Block id.
    BlockId,
    /// MPI rank (0).
    ProcNum,
    /// θ (LPS blocks only).
    Dilatation,
    /// m (LPS blocks only).
    WeightedVolume,
    /// Point damage D.
    Damage,
    /// N_i.
    NumberOfNeighbors,
    /// δ.
    Horizon,
    /// W V.
    StoredElasticEnergy,
    /// W.
    StoredElasticEnergyDensity,
    /// (3V/4π)^(1/3).
    Radius,
    /// V_i + Σ_j V_j, with the partial volumes V_ij in place of V_j when element-horizon
    /// intersections were computed (Peridigm's `Compute_Neighborhood_Volume`).
    NeighborhoodVolume,
    /// ρ of the point's block.
    Density,
    /// ½ ρ V |v|².
    KineticEnergy,
    /// ρ V v.
    LinearMomentum,
    /// ρ V (v × y), Peridigm's order.
    AngularMomentum,
    /// W V for every material (not in Peridigm, see `systems::compute::energy`).
    StrainEnergy,
    /// W for every material (not in Peridigm).
    StrainEnergyDensity,
    /// T.
    Temperature,
    /// ΔT.
    TemperatureChange,
    /// q, the flux divergence of `Diffusion` blocks (`systems::material::diffusion`).
    FluxDivergence,
    /// U, Y, V and the flux density F of a `Multiphysics: 1` run
    /// (`systems::material::multiphysics_elastic::FluidPressure`; 0 without one).
    Fluid(FluidField),
    /// A point field of a material model's state (`systems::material::state`), by its
    /// Peridigm name; 0 on the points of models without it.
    State(&'static str),
    /// The nodal scalar a `Data Loader` reads (its `Field Name`), interpolated at the
    /// frame's time (`world::data_loader`).
    Loaded(&'static str),
    /// F, for every material (Peridigm's `Deformation_Gradient` compute class, spec §3.6).
    DeformationGradient,
    /// K⁻¹ (correspondence blocks).
    ShapeTensorInverse,
    /// V (correspondence blocks).
    LeftStretchTensor,
    /// R (correspondence blocks).
    RotationTensor,
    /// d (correspondence blocks).
    UnrotatedRateOfDeformation,
    /// σ̂ (correspondence blocks).
    UnrotatedCauchyStress,
    /// σ (correspondence blocks).
    CauchyStress,
    /// von Mises stress (plastic correspondence blocks).
    VonMisesStress,
    /// ε̄ᵖ (plastic correspondence blocks).
    EquivalentPlasticStrain,
    /// f^hg (nodal; zero off correspondence blocks and their neighbours).
    HourglassForceDensity,
    /// Σ_j T_ij ⊗ ξ V_j (`Elastic` blocks with `Compute Partial Stress`, correspondence blocks;
    /// `systems::material::partial_stress`).
    PartialStress,
    /// `Local_Angles` of a `Text File` with 8 or 9 columns (DLR fork; zero elsewhere).
    LocalAngles,
    /// `Point_Time` of a `Text File` with 6 or 9 columns (DLR fork; zero elsewhere).
    PointTime,
    /// `Orientations`: R e_x, the first column of the rotation of the point's angles (DLR fork
    /// `correspondence.cxx` `getOrientations`).
    Orientations,
    /// Hypoelastic correspondence: `Velocity_Gradient` L.
    VelocityGradient,
    /// Hypoelastic correspondence: `Green_Lagrange_Strain` of the integrated F.
    GreenLagrangeStrain,
    /// Hypoelastic correspondence: `Jacobian_Determinant` J.
    JacobianDeterminant,
    /// Hypoelastic correspondence: `Flying_Point_Flag` (−1: every point is evaluated).
    FlyingPointFlag,
    /// DLR fork `Bond_Damage_Diff`: bonds of the point whose damage grew in the last damage
    /// evaluation (nodal; `systems::damage::critical_energy_correspondence`).
    BondDamageDiff,
    /// DLR fork `Detached_Nodes` (nodal; 1 where Critical Energy Correspondence cut a point
    /// loose).
    DetachedNodes,
}

/// Deck name → field, in Peridigm's spelling.
pub const FIELDS: &[(&str, Field)] = &[
    ("Displacement", Field::Displacement),
    ("Velocity", Field::Velocity),
    ("Acceleration", Field::Acceleration),
    ("Force", Field::Force),
    ("Force_Density", Field::ForceDensity),
    ("External_Force_Density", Field::ExternalForceDensity),
    ("Contact_Force_Density", Field::ContactForceDensity),
    ("Contact_Force", Field::ContactForce),
    ("Coordinates", Field::Coordinates),
    ("Model_Coordinates", Field::ModelCoordinates),
    ("Volume", Field::Volume),
    ("Element_Id", Field::ElementId),
    ("Block_Id", Field::BlockId),
    ("Proc_Num", Field::ProcNum),
    ("Dilatation", Field::Dilatation),
    ("Weighted_Volume", Field::WeightedVolume),
    ("Damage", Field::Damage),
    ("Number_Of_Neighbors", Field::NumberOfNeighbors),
    ("Horizon", Field::Horizon),
    ("Stored_Elastic_Energy", Field::StoredElasticEnergy),
    (
        "Stored_Elastic_Energy_Density",
        Field::StoredElasticEnergyDensity,
    ),
    ("Radius", Field::Radius),
    ("Neighborhood_Volume", Field::NeighborhoodVolume),
    ("Density", Field::Density),
    ("Kinetic_Energy", Field::KineticEnergy),
    ("Linear_Momentum", Field::LinearMomentum),
    ("Angular_Momentum", Field::AngularMomentum),
    ("Strain_Energy", Field::StrainEnergy),
    ("Strain_Energy_Density", Field::StrainEnergyDensity),
    ("Temperature", Field::Temperature),
    ("Temperature_Change", Field::TemperatureChange),
    ("Flux_Divergence", Field::FluxDivergence),
    ("Fluid_Pressure_U", Field::Fluid(FluidField::U)),
    ("Fluid_Pressure_Y", Field::Fluid(FluidField::Y)),
    ("Fluid_Pressure_V", Field::Fluid(FluidField::V)),
    ("Flux_Density", Field::Fluid(FluidField::FluxDensity)),
    ("Lambda", Field::State("Lambda")),
    ("Stress_Triaxiality", Field::State("Stress_Triaxiality")),
    (
        "Broken_Bond_Volume_Averaged",
        Field::State(systems::damage::bond_level::BROKEN_BOND_VOLUME_AVERAGED),
    ),
    (
        "Flying_Point_Flag",
        Field::State(systems::damage::bond_level::FLYING_POINT_FLAG),
    ),
    (
        "Surface_Correction_Factor",
        Field::State("Surface_Correction_Factor"),
    ),
    ("Pals_Pressure", Field::State("Pals_Pressure")),
    (
        "Dilatation_Normalization",
        Field::State("Dilatation_Normalization"),
    ),
    (
        "Deviatoric_Normalization",
        Field::State("Deviatoric_Normalization"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_1",
        Field::State("Lagrange_Multiplier_Dilatation_1"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_2",
        Field::State("Lagrange_Multiplier_Dilatation_2"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_3",
        Field::State("Lagrange_Multiplier_Dilatation_3"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_4",
        Field::State("Lagrange_Multiplier_Dilatation_4"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_5",
        Field::State("Lagrange_Multiplier_Dilatation_5"),
    ),
    (
        "Lagrange_Multiplier_Dilatation_6",
        Field::State("Lagrange_Multiplier_Dilatation_6"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_1",
        Field::State("Lagrange_Multiplier_Deviatoric_1"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_2",
        Field::State("Lagrange_Multiplier_Deviatoric_2"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_3",
        Field::State("Lagrange_Multiplier_Deviatoric_3"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_4",
        Field::State("Lagrange_Multiplier_Deviatoric_4"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_5",
        Field::State("Lagrange_Multiplier_Deviatoric_5"),
    ),
    (
        "Lagrange_Multiplier_Deviatoric_6",
        Field::State("Lagrange_Multiplier_Deviatoric_6"),
    ),
    ("Deformation_Gradient", Field::DeformationGradient),
    ("Shape_Tensor_Inverse", Field::ShapeTensorInverse),
    ("Left_Stretch_Tensor", Field::LeftStretchTensor),
    ("Rotation_Tensor", Field::RotationTensor),
    (
        "Unrotated_Rate_Of_Deformation",
        Field::UnrotatedRateOfDeformation,
    ),
    ("Unrotated_Cauchy_Stress", Field::UnrotatedCauchyStress),
    ("Cauchy_Stress", Field::CauchyStress),
    ("Von_Mises_Stress", Field::VonMisesStress),
    ("Equivalent_Plastic_Strain", Field::EquivalentPlasticStrain),
    ("Hourglass_Force_Density", Field::HourglassForceDensity),
    ("Partial_Stress", Field::PartialStress),
    ("Local_Angles", Field::LocalAngles),
    ("Point_Time", Field::PointTime),
    ("Orientations", Field::Orientations),
    ("Velocity_Gradient", Field::VelocityGradient),
    ("Green_Lagrange_Strain", Field::GreenLagrangeStrain),
    ("Jacobian_Determinant", Field::JacobianDeterminant),
    ("Flying_Point_Flag", Field::FlyingPointFlag),
    ("Bond_Damage_Diff", Field::BondDamageDiff),
    ("Detached_Nodes", Field::DetachedNodes),
];

/// Output names of bond fields: Peridigm cannot write bond fields to Exodus (spec §3.10, §10),
/// so asking for one is an error that says so.
pub const BOND_FIELDS: &[&str] = &["Deviatoric_Plastic_Extension", "Deviatoric_Back_Extension"];

/// Peridigm variables this build does not write.
pub const UNWRITTEN_FIELDS: &[&str] = &[
    "Residual",
    "Density",
    "Critical_Time_Step",
    "Num_Neighbors",
    "BC_MASK",
    "Norm_td",
    "Interface_Proximity",
    "Critical_Stretch",
    "Concentration",
    "Flux",
    "Strain_Energy_Density",
    "Tangent_Reference_Coordinates",
    "Partial_Volume",
    "Bond_Visualization",
];

impl Field {
    /// Nodal vector or element scalar.
    pub fn layout(self) -> Layout {
        use Field::*;
        match self {
            Displacement
            | Velocity
            | Acceleration
            | Force
            | ForceDensity
            | ExternalForceDensity
            | ContactForceDensity
            | ContactForce
            | Coordinates
            | ModelCoordinates
            | LinearMomentum
            | AngularMomentum
            | HourglassForceDensity
            | LocalAngles
            | Orientations => Layout::NodalVector,
            DeformationGradient
            | ShapeTensorInverse
            | LeftStretchTensor
            | RotationTensor
            | UnrotatedRateOfDeformation
            | UnrotatedCauchyStress
            | CauchyStress
            | PartialStress
            | VelocityGradient
            | GreenLagrangeStrain => Layout::ElementTensor,
            Temperature | TemperatureChange | Loaded(_) | FluxDivergence | BondDamageDiff
            | DetachedNodes | Fluid(_) => Layout::NodalScalar,
            _ => Layout::ElementScalar,
        }
    }

    /// Whether block `b` holds the field (the Exodus truth table, spec §10.2).
    pub fn held_by(self, material: &MaterialModel) -> bool {
        match self {
            Field::Dilatation | Field::WeightedVolume => material.has_dilatation(),
            Field::State(name) => {
                material.point_state_fields().contains(&name)
                    || systems::damage::bond_level::POINT_FIELDS.contains(&name)
            }
            // Only the models with a stored-energy function hold it (the plasticity and
            // viscoelastic models have none upstream either).
            Field::StrainEnergy | Field::StrainEnergyDensity => material.has_stored_energy(),
            Field::ShapeTensorInverse
            | Field::LeftStretchTensor
            | Field::RotationTensor
            | Field::UnrotatedRateOfDeformation
            | Field::UnrotatedCauchyStress
            | Field::CauchyStress => matches!(
                material,
                MaterialModel::Correspondence(_)
                    | MaterialModel::BondAssociatedCorrespondence(_)
                    | MaterialModel::Hypoelastic(_)
            ),
            Field::VonMisesStress => match material {
                MaterialModel::Correspondence(p) => p.is_plastic(),
                MaterialModel::BondAssociatedCorrespondence(_) => true,
                MaterialModel::Hypoelastic(p) => p.is_plastic(),
                _ => false,
            },
            Field::EquivalentPlasticStrain => match material {
                MaterialModel::Correspondence(p) => p.is_plastic(),
                MaterialModel::BondAssociatedCorrespondence(p) => p.is_plastic(),
                MaterialModel::Hypoelastic(p) => p.is_plastic(),
                _ => false,
            },
            // Peridigm registers the field only in these models (`elastic.cxx` with the flag,
            // `Peridigm_CorrespondenceMaterial.cpp` always).
            Field::PartialStress => match material {
                MaterialModel::Elastic(p) => p.compute_partial_stress,
                MaterialModel::Correspondence(_) => true,
                _ => false,
            },
            Field::VelocityGradient
            | Field::GreenLagrangeStrain
            | Field::JacobianDeterminant
            | Field::FlyingPointFlag => matches!(material, MaterialModel::Hypoelastic(_)),
            _ => true,
        }
    }

    /// The field's vector values (nodal vector fields).
    pub fn vector(self, world: &World) -> Vec<DVec3> {
        let kin = world.resource::<Kinematics>();
        let points = world.resource::<PointData>();
        match self {
            Field::Displacement => kin.displacement.clone(),
            Field::Velocity => kin.velocity.clone(),
            Field::Acceleration => kin
                .force_density
                .iter()
                .zip(&points.density)
                .map(|(f, rho)| *f / *rho)
                .collect(),
            Field::Force => kin
                .force_density
                .iter()
                .zip(&points.volume)
                .map(|(f, v)| *f * *v)
                .collect(),
            Field::ForceDensity => kin.force_density.clone(),
            Field::ExternalForceDensity => kin.external_force_density.clone(),
            Field::ContactForceDensity => kin.contact_force_density.clone(),
            Field::ContactForce => kin
                .contact_force_density
                .iter()
                .zip(&points.volume)
                .map(|(f, v)| *f * *v)
                .collect(),
            Field::Coordinates => kin.current.clone(),
            Field::ModelCoordinates => points.reference.clone(),
            Field::LinearMomentum => energy::linear_momentum(points, &kin.velocity),
            Field::AngularMomentum => energy::angular_momentum(points, &kin.velocity, &kin.current),
            Field::HourglassForceDensity => hourglass_force_density(world),
            Field::LocalAngles | Field::Orientations => {
                let n = world.resource::<PointData>().len();
                let o = world.get_resource::<components::orientation::PointOrientation>();
                (0..n)
                    .map(|i| {
                        let a = o.map_or([0.0; 3], |o| o.angles_of(i));
                        if self == Field::LocalAngles {
                            DVec3::from_array(a)
                        } else {
                            let r = components::orientation::rotation_matrix(a);
                            DVec3::new(r[0], r[3], r[6])
                        }
                    })
                    .collect()
            }
            _ => unreachable!("invariant: {self:?} is a scalar field"),
        }
    }

    /// The field's scalar values (element scalar fields).
    pub fn scalar(self, world: &World) -> Vec<f64> {
        let points = world.resource::<PointData>();
        let bonds = world.resource::<BondFamily>();
        let n = points.len();
        match self {
            Field::Volume => points.volume.clone(),
            Field::ElementId => points.global_id.iter().map(|&g| (g + 1) as f64).collect(),
            Field::BlockId => {
                let blocks = world.resource::<Blocks>();
                points
                    .block
                    .iter()
                    .map(|&b| blocks.0[b as usize].id as f64)
                    .collect()
            }
            Field::ProcNum => vec![0.0; n],
            Field::Dilatation => lps(world).dilatation.clone(),
            Field::WeightedVolume => lps(world).weighted_volume.clone(),
            Field::Damage => {
                let d = point_damage_values(world);
                if d.len() == n { d } else { vec![0.0; n] }
            }
            Field::NumberOfNeighbors => (0..n).map(|i| bonds.count(i) as f64).collect(),
            Field::Horizon => points.horizon.clone(),
            Field::StoredElasticEnergyDensity => energy_density(world),
            Field::StoredElasticEnergy => energy_density(world)
                .iter()
                .zip(&points.volume)
                .map(|(w, v)| w * v)
                .collect(),
            Field::Radius => points
                .volume
                .iter()
                .map(|v| (0.238732414637843 * v).cbrt())
                .collect(),
            Field::NeighborhoodVolume => (0..n)
                .map(|i| {
                    points.volume[i]
                        + bonds
                            .range(i)
                            .map(|b| bonds.neighbor_volume(b, &points.volume))
                            .sum::<f64>()
                })
                .collect(),
            Field::Density => points.density.clone(),
            Field::PointTime => {
                let o = world.get_resource::<components::orientation::PointOrientation>();
                (0..n).map(|i| o.map_or(0.0, |o| o.time_of(i))).collect()
            }
            Field::KineticEnergy => {
                energy::kinetic_energy(points, &world.resource::<Kinematics>().velocity)
            }
            Field::StrainEnergyDensity => strain_energy_density(world),
            Field::StrainEnergy => strain_energy_density(world)
                .iter()
                .zip(&points.volume)
                .map(|(w, v)| w * v)
                .collect(),
            Field::Temperature => world.resource::<Temperatures>().temperature.clone(),
            Field::TemperatureChange => world.resource::<Temperatures>().change.clone(),
            // Zero until an ImplicitDiffusion solver evaluates it (upstream's field starts 0).
            Field::FluxDivergence => world
                .get_resource::<systems::material::diffusion::FluxDivergence>()
                .map_or_else(|| vec![0.0; n], |q| q.0.clone()),
            Field::Loaded(_) => loaded_values(world),
            Field::Fluid(which) => world
                .get_resource::<systems::material::multiphysics_elastic::FluidPressure>()
                .map_or_else(|| vec![0.0; n], |f| which.of(f).to_vec()),
            Field::State(name) => match world.resource::<MaterialState>().get(name) {
                Some(f) => f.current().to_vec(),
                None => vec![0.0; n],
            },
            Field::VonMisesStress => correspondence_scalar(world, |p| p.von_mises_stress[NP1]),
            Field::JacobianDeterminant => super::hypoelastic_fields::jacobian(world),
            Field::FlyingPointFlag => super::hypoelastic_fields::flying_point_flag(world),
            Field::BondDamageDiff => world
                .get_resource::<components::bonds::BondDamageDiff>()
                .map_or_else(|| vec![0.0; n], |d| d.0.clone()),
            Field::DetachedNodes => world
                .resource::<MaterialState>()
                .get(systems::damage::critical_energy_correspondence::DETACHED_NODES)
                .map_or_else(|| vec![0.0; n], |f| f.current().to_vec()),
            Field::EquivalentPlasticStrain => {
                correspondence_scalar(world, |p| p.equivalent_plastic_strain[NP1])
            }
            _ => unreachable!("invariant: {self:?} is not a scalar field"),
        }
    }

    /// The field's tensor values (element tensor fields), row-major.
    pub fn tensor(self, world: &World) -> Vec<Tensor> {
        match self {
            Field::DeformationGradient => {
                let points = world.resource::<PointData>();
                let bonds = world.resource::<BondFamily>();
                let mut f = correspondence::deformation_gradients(
                    bonds,
                    &world.resource::<BondInfluence>().weights(bonds.n_bonds()),
                    &points.reference,
                    &world.resource::<Kinematics>().current,
                    &points.volume,
                );
                super::hypoelastic_fields::overlay_deformation_gradient(world, &mut f);
                f
            }
            Field::ShapeTensorInverse => correspondence_tensor(world, |p| p.shape_tensor_inverse),
            Field::VelocityGradient => super::hypoelastic_fields::velocity_gradient(world),
            Field::GreenLagrangeStrain => super::hypoelastic_fields::green_lagrange_strain(world),
            Field::LeftStretchTensor => correspondence_tensor(world, |p| p.left_stretch[NP1]),
            Field::RotationTensor => correspondence_tensor(world, |p| p.rotation[NP1]),
            Field::UnrotatedRateOfDeformation => {
                correspondence_tensor(world, |p| p.unrotated_rate_of_deformation)
            }
            Field::UnrotatedCauchyStress => {
                correspondence_tensor(world, |p| p.unrotated_cauchy_stress[NP1])
            }
            Field::CauchyStress => correspondence_tensor(world, |p| p.cauchy_stress[NP1]),
            Field::PartialStress => partial_stress(world),
            _ => unreachable!("invariant: {self:?} is not a tensor field"),
        }
    }

    /// The field's values, scalar or vector by its layout.
    pub fn values(self, world: &World) -> Values {
        match self.layout() {
            Layout::NodalVector => Values::Vector(self.vector(world)),
            Layout::ElementScalar | Layout::NodalScalar => Values::Scalar(self.scalar(world)),
            Layout::ElementTensor => Values::Tensor(self.tensor(world)),
        }
    }
}

/// The values of one field over all points.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// One number per point.
    Scalar(Vec<f64>),
    /// One vector per point.
    Vector(Vec<DVec3>),
    /// One row-major 3×3 tensor per point.
    Tensor(Vec<Tensor>),
}

/// The state at one output time, with each field computed at most once however many outputs
/// and compute classes ask for it (compute classes run only when a frame is written, spec §9.1).
pub struct FrameData<'w> {
    /// The world holding the state.
    pub world: &'w World,
    cache: RefCell<HashMap<Field, Rc<Values>>>,
}

impl<'w> FrameData<'w> {
    /// A frame of `world`'s current state.
    pub fn new(world: &'w World) -> Self {
        FrameData {
            world,
            cache: RefCell::new(HashMap::new()),
        }
    }

    /// A frame whose fields were computed elsewhere (gathered from the ranks of a distributed
    /// run, `crate::run::distributed`); `world` answers only what `values` does not hold.
    pub fn with_values(world: &'w World, values: HashMap<Field, Values>) -> Self {
        FrameData {
            world,
            cache: RefCell::new(values.into_iter().map(|(f, v)| (f, Rc::new(v))).collect()),
        }
    }

    /// The values of `field`, computed on first use.
    pub fn values(&self, field: Field) -> Rc<Values> {
        if let Some(v) = self.cache.borrow().get(&field) {
            return Rc::clone(v);
        }
        let v = Rc::new(field.values(self.world));
        self.cache.borrow_mut().insert(field, Rc::clone(&v));
        v
    }
}

/// W_i of every point and material (`Strain_Energy_Density`, see `systems::compute::energy`).
pub fn strain_energy_density(world: &World) -> Vec<f64> {
    let bonds = world.resource::<BondFamily>();
    energy::strain_energy_density(
        world.resource::<PointData>(),
        bonds,
        &world.resource::<BondInfluence>().weights(bonds.n_bonds()),
        &world.resource::<Kinematics>().current,
        &world.resource::<BondDamage>().np1_values(),
        &world.resource::<Temperatures>().change,
        world.resource::<LpsState>(),
        world
            .resource::<MaterialState>()
            .get(systems::material::pals::BOND_SIGMA)
            .map(|f| f.current()),
        world.resource::<BlockMaterials>(),
    )
}

fn lps(world: &World) -> &LpsState {
    world.resource::<LpsState>()
}

/// Stored elastic energy density W_i of the `Elastic` points (0 elsewhere, spec §9.2).
fn energy_density(world: &World) -> Vec<f64> {
    let points = world.resource::<PointData>();
    let mats = world.resource::<BlockMaterials>();
    let params = |i: usize| -> Option<ElasticParams> {
        match &mats.0[points.block[i] as usize] {
            MaterialModel::Elastic(p) => Some(*p),
            _ => None,
        }
    };
    let lps = lps(world);
    let mut w = vec![0.0; points.len()];
    let bonds = world.resource::<BondFamily>();
    stored_elastic_energy_density(
        bonds,
        &world.resource::<BondInfluence>().weights(bonds.n_bonds()),
        &world.resource::<Kinematics>().current,
        &points.volume,
        &world.resource::<BondDamage>().np1_values(),
        &lps.weighted_volume,
        &lps.dilatation,
        &world.resource::<Temperatures>().change,
        params,
        &mut w,
    );
    if let Some(sigma) = world
        .resource::<MaterialState>()
        .get(systems::material::pals::BOND_SIGMA)
    {
        let mut pals = vec![0.0; points.len()];
        systems::material::pals::stored_elastic_energy_density(
            world.resource::<BondFamily>(),
            &world.resource::<Kinematics>().current,
            &points.volume,
            sigma.current(),
            &lps.dilatation,
            |i| match &mats.0[points.block[i] as usize] {
                MaterialModel::Pals(p) => Some(*p),
                _ => None,
            },
            &mut pals,
        );
        // Each point has one material, so one of the two terms is zero.
        for (w, p) in w.iter_mut().zip(&pals) {
            *w += *p;
        }
    }
    w
}

/// A per-point correspondence value; points of other materials (no state) read the default
/// state, which their truth-table entry hides anyway.
fn correspondence_values<T>(world: &World, f: impl Fn(&CorrespondencePoint) -> T) -> Vec<T> {
    let n = world.resource::<PointData>().len();
    let state = world.resource::<CorrespondenceState>();
    if state.points.len() == n {
        state.points.iter().map(f).collect()
    } else {
        let rest = CorrespondencePoint::default();
        (0..n).map(|_| f(&rest)).collect()
    }
}

fn correspondence_tensor(world: &World, f: impl Fn(&CorrespondencePoint) -> Tensor) -> Vec<Tensor> {
    correspondence_values(world, f)
}

fn correspondence_scalar(world: &World, f: impl Fn(&CorrespondencePoint) -> f64) -> Vec<f64> {
    correspondence_values(world, f)
}

/// `Hourglass_Force_Density` from the last evaluation's deformation gradients.
fn hourglass_force_density(world: &World) -> Vec<DVec3> {
    let points = world.resource::<PointData>();
    let state = world.resource::<CorrespondenceState>();
    let mut out = vec![DVec3::ZERO; points.len()];
    if !state.active {
        return out;
    }
    let mats = world.resource::<BlockMaterials>();
    correspondence::hourglass_force_density(
        world.resource::<BondFamily>(),
        &points.reference,
        &world.resource::<Kinematics>().current,
        &points.volume,
        &state.deformation_gradient,
        &state.hourglass_constant,
        |i| correspondence::params_of(mats, points.block[i]).is_some(),
        &mut out,
    );
    out
}

/// The `Data Loader` field at the world's time, for its points (by global id). The setup
/// checks that the solvers' times lie in the file's range; a frame time past an end by
/// rounding takes the end's value.
fn loaded_values(world: &World) -> Vec<f64> {
    let points = world.resource::<PointData>();
    let Some(loader) = world
        .get_resource::<crate::world::data_loader::LoadedField>()
        .and_then(|l| l.0.clone())
    else {
        return vec![0.0; points.len()];
    };
    let t = world.resource::<components::time::SimTime>().t;
    let first = loader.times[0];
    let last = loader.times[loader.times.len() - 1];
    loader
        .values_at(t, &points.global_id)
        .or_else(|| loader.values_at(t.clamp(first, last), &points.global_id))
        .expect("invariant: a clamped time lies in the file's range")
}

/// `Partial_Stress` of the `Elastic` points with `Compute Partial Stress` (from their force
/// states at the current positions, recomputed here so that the explicit pair-force path,
/// which keeps no per-bond states, writes it too) and of the correspondence points (from the
/// last evaluation's P K⁻¹); zero elsewhere.
fn partial_stress(world: &World) -> Vec<Tensor> {
    use systems::material::{elastic, partial_stress};
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let mats = world.resource::<BlockMaterials>();
    let omega = &world.resource::<BondInfluence>().weights(bonds.n_bonds());
    let y = &world.resource::<Kinematics>().current;
    let n = points.len();
    let mut out = vec![correspondence::ZERO; n];
    let elastic_params = |i: usize| -> Option<ElasticParams> {
        match &mats.0[points.block[i] as usize] {
            MaterialModel::Elastic(p) if p.compute_partial_stress => Some(*p),
            _ => None,
        }
    };
    if (0..n).any(|i| elastic_params(i).is_some()) {
        let lps = lps(world);
        let mut t = vec![0.0; bonds.n_bonds()];
        elastic::bond_force_states(
            bonds,
            omega,
            y,
            &world.resource::<BondDamage>().np1_values(),
            &lps.weighted_volume,
            &lps.dilatation,
            &world.resource::<Temperatures>().change,
            elastic_params,
            &mut t,
        );
        partial_stress::scalar_state(
            bonds,
            &points.reference,
            y,
            &points.volume,
            &t,
            |i| elastic_params(i).is_some(),
            &mut out,
        );
    }
    let state = world.resource::<CorrespondenceState>();
    if state.active {
        let mut c = vec![correspondence::ZERO; n];
        partial_stress::correspondence(
            bonds,
            omega,
            &points.reference,
            &points.volume,
            &state.force_tensor,
            |i| correspondence::params_of(mats, points.block[i]).is_some(),
            &mut c,
        );
        // Each point has one material, so one of the two tensors is zero.
        for (o, c) in out.iter_mut().zip(&c) {
            for (o, c) in o.iter_mut().zip(c) {
                *o += c;
            }
        }
    }
    out
}

/// Which nodal field of the fluid pressure a [`Field::Fluid`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FluidField {
    /// `Fluid_Pressure_U`.
    U,
    /// `Fluid_Pressure_Y`.
    Y,
    /// `Fluid_Pressure_V`.
    V,
    /// `Flux_Density`.
    FluxDensity,
}

impl FluidField {
    /// The field's values.
    fn of(self, f: &systems::material::multiphysics_elastic::FluidPressure) -> &[f64] {
        match self {
            FluidField::U => &f.u,
            FluidField::Y => &f.y,
            FluidField::V => &f.v,
            FluidField::FluxDensity => &f.flux_density,
        }
    }
}

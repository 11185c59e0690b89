//! Output of the hypoelastic correspondence models' own point fields (Peridigm
//! `Peridigm_HypoelasticCorrespondenceMaterial.cpp`): `Velocity_Gradient`,
//! `Green_Lagrange_Strain`, `Jacobian_Determinant`, `Flying_Point_Flag`, and their integrated
//! `Deformation_Gradient` F_{n+1} = F_n + L F_n Δt (the other models' F is computed from the
//! reference configuration). Points of other materials read the initial state, which their
//! truth-table entry hides anyway.
use bevy_ecs::prelude::*;
use components::point::PointData;
use systems::material::BlockMaterials;
use systems::material::correspondence::{Tensor, ZERO};
use systems::material::hypoelastic::{HypoelasticState, NP1, params_of};

fn values<T: Copy>(world: &World, rest: T, f: impl Fn(&HypoelasticState, usize) -> T) -> Vec<T> {
    let n = world.resource::<PointData>().len();
    match world.get_resource::<HypoelasticState>() {
        Some(s) if s.active => (0..n).map(|i| f(s, i)).collect(),
        _ => vec![rest; n],
    }
}

/// `Velocity_Gradient` of the last evaluation.
pub fn velocity_gradient(world: &World) -> Vec<Tensor> {
    values(world, ZERO, |s, i| s.velocity_gradient[i])
}

/// `Green_Lagrange_Strain` of F_{n+1}.
pub fn green_lagrange_strain(world: &World) -> Vec<Tensor> {
    values(world, ZERO, |s, i| s.green_lagrange_strain[i])
}

/// `Jacobian_Determinant` J_{n+1}.
pub fn jacobian(world: &World) -> Vec<f64> {
    values(world, 1.0, |s, i| s.jacobian[NP1][i])
}

/// `Flying_Point_Flag`: −1, Peridigm's initial value, which its code never changes.
pub fn flying_point_flag(world: &World) -> Vec<f64> {
    values(world, -1.0, |_, _| -1.0)
}

/// Replaces F of the hypoelastic points by their integrated F_{n+1}.
pub fn overlay_deformation_gradient(world: &World, f: &mut [Tensor]) {
    let Some(s) = world.get_resource::<HypoelasticState>() else {
        return;
    };
    if !s.active {
        return;
    }
    let points = world.resource::<PointData>();
    let mats = world.resource::<BlockMaterials>();
    for (i, fi) in f.iter_mut().enumerate() {
        if params_of(mats, points.block[i]).is_some() {
            *fi = s.deformation_gradient[NP1][i];
        }
    }
}

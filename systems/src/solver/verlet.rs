//! `Verlet`: explicit velocity Verlet (Peridigm `src/core/Peridigm.cpp`, `executeExplicit`;
//! spec §6.2, checked there against Compression_2x1x1 frame by frame).
//!
//! One step n → n+1: half kick v += Δt/2 a; prescribed displacements through the velocity;
//! body force b(t); optional numerical damping v ← (1 − c)v (the DLR fork, spec §6.4); drift
//! y = X + u + Δt v, u += Δt v; model evaluation; a = (f + b)/ρ; second half kick, applied to
//! every degree of freedom including prescribed ones (spec Appendix A.14).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondDamage;
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use rayon::prelude::*;

use crate::status::{NonFinite, RunStatus};

/// Points per rayon task in the per-point loops of the step.
const GRAIN: usize = 4096;

/// Parameters of the `Verlet` sublist that act inside the step.
#[derive(Resource, Debug, Default, Clone, Copy, PartialEq)]
pub struct VerletParams {
    /// `Numerical Damping` c (default 0).
    pub numerical_damping: f64,
}

/// v ← v + Δt/2 a.
pub fn half_kick(time: Res<SimTime>, mut kin: ResMut<Kinematics>) {
    let half = 0.5 * time.dt;
    let kin = &mut *kin;
    kin.velocity
        .par_iter_mut()
        .zip(&kin.acceleration)
        .with_min_len(GRAIN)
        .for_each(|(v, a)| *v += half * *a);
}

/// v ← (1 − c) v on every degree of freedom, when c ≠ 0.
pub fn apply_numerical_damping(params: Res<VerletParams>, mut kin: ResMut<Kinematics>) {
    let c = params.numerical_damping;
    if c != 0.0 {
        for v in &mut kin.velocity {
            *v *= 1.0 - c;
        }
    }
}

/// y = X + u + Δt v, then u ← u + Δt v.
pub fn drift(time: Res<SimTime>, points: Res<PointData>, mut kin: ResMut<Kinematics>) {
    let dt = time.dt;
    let kin = &mut *kin;
    kin.current
        .par_iter_mut()
        .zip(&mut kin.displacement)
        .zip(&kin.velocity)
        .zip(&points.reference)
        .with_min_len(GRAIN)
        .for_each(|(((y, u), v), x)| {
            let step = dt * *v;
            *y = *x + *u + step;
            *u += step;
        });
}

/// a = (f + b)/ρ.
pub fn update_acceleration(points: Res<PointData>, mut kin: ResMut<Kinematics>) {
    let kin = &mut *kin;
    kin.acceleration
        .par_iter_mut()
        .zip(&kin.force_density)
        .zip(&kin.external_force_density)
        .zip(&points.density)
        .with_min_len(GRAIN)
        .for_each(|(((a, f), b), rho)| *a = (*f + *b) / *rho);
}

/// Records the first point whose force density or body force is NaN or infinite.
pub fn check_finite(time: Res<SimTime>, kin: Res<Kinematics>, mut status: ResMut<RunStatus>) {
    if status.non_finite.is_some() {
        return;
    }
    let bad = |v: &[DVec3]| v.par_iter().position_first(|f| !f.is_finite());
    let found = bad(&kin.force_density)
        .map(|p| (p, "Force_Density"))
        .or_else(|| bad(&kin.external_force_density).map(|p| (p, "External_Force_Density")));
    if let Some((point, field)) = found {
        status.non_finite = Some(NonFinite {
            step: time.step,
            point,
            field,
        });
    }
}

/// Accepts the step: state N ← NP1 for bond damage, every material state field and the
/// correspondence state (spec §7.2).
pub fn accept_step(
    mut damage: ResMut<BondDamage>,
    mut state: ResMut<crate::material::state::MaterialState>,
    mut correspondence: ResMut<crate::material::correspondence::CorrespondenceState>,
    mut hypoelastic: ResMut<crate::material::hypoelastic::HypoelasticState>,
) {
    let damage = &mut *damage;
    // The compact layout keeps no d^N: its damage is updated in place (`pair_force::compact`).
    if !damage.n.is_empty() {
        crate::par::copy(&mut damage.n, &damage.np1);
    }
    state.accept_step();
    correspondence.accept_step();
    hypoelastic.accept_step();
}

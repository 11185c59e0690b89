//! `Prescribed Displacement` (Peridigm `DirichletIncrementBC`; spec §8.2, Appendix A.14).
//!
//! Each step the increment Δu_k = g(X, t) − g(X, t_prev) is imposed; if it is exactly zero,
//! g(X, t_prev) is replaced by the current u_k, so a constant value is enforced and drift during
//! holds is corrected. Nothing happens when t = t_prev, so the value at the initial time is not
//! imposed: a time-varying g with g(X, t₀) ≠ 0 makes u follow g(t) − g(t₀), as in Peridigm.
//! Verlet imposes the increment through the velocity v_k = Δu_k · (1/(t − t_prev)) (spec §6.2
//! step 4; the reciprocal is how Peridigm rounds it).
use bevy_ecs::prelude::*;
use components::point::{Kinematics, PointData};
use components::time::SimTime;

use super::values::ConditionValues;
use super::{BcKind, BoundaryConditions, check_value};
use crate::status::RunStatus;

/// The increment Δu_k of one point (see module docs).
#[inline]
pub fn increment(g_now: f64, g_prev: f64, u_now: f64) -> f64 {
    let du = g_now - g_prev;
    if du == 0.0 { g_now - u_now } else { du }
}

/// Verlet step 4: sets the velocity of every prescribed degree of freedom. A value that is
/// NaN or infinite is recorded in [`RunStatus::bad_condition`]. g(X, t) and g(X, t_prev) are
/// evaluated in parallel, the latter read back from the last step where it can be
/// ([`ConditionValues`]); the velocities and the checks follow in point order.
pub fn apply_prescribed_displacement_velocity(
    time: Res<SimTime>,
    points: Res<PointData>,
    bcs: Res<BoundaryConditions>,
    mut kin: ResMut<Kinematics>,
    mut status: ResMut<RunStatus>,
    mut values: Local<ConditionValues>,
) {
    if time.t == time.t_prev {
        return;
    }
    // Peridigm multiplies by the reciprocal of the interval (checked bit for bit against the
    // DeformationGradient golds, where Δu/Δt differs from Δu·(1/Δt) in the last place).
    let inverse_span = 1.0 / (time.t - time.t_prev);
    let bad = &mut status.bad_condition;
    for (index, bc) in bcs.0.iter().enumerate() {
        if bc.kind != BcKind::PrescribedDisplacement {
            continue;
        }
        let c = bc.coordinate;
        let (prev, now) = values.at(index, bc, &points.reference, time.t, time.t_prev);
        for ((&i, &prev), &now) in bc.points.iter().zip(prev).zip(now) {
            let i = i as usize;
            check_value(bad, bc, i, time.t_prev, prev);
            check_value(bad, bc, i, time.t, now);
            let du = increment(now, prev, kin.displacement[i][c]);
            kin.velocity[i][c] = du * inverse_span;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_increment_enforces_the_value() {
        // A constant g = 0 pulls a drifted displacement back: Δu = 0 − 1e-3.
        assert_eq!(increment(0.0, 0.0, 1e-3), -1e-3);
        assert_eq!(increment(2.0, 1.5, 7.0), 0.5);
    }
}

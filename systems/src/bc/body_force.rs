//! `Body Force`: an external force per unit volume, b_k = g(X, t), added to the internal force
//! density (spec §8.2). All values are cleared before each application and several body forces
//! on one degree of freedom overwrite each other (Peridigm; spec Appendix A.25).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use components::time::SimTime;

use super::values::ConditionValues;
use super::{BcKind, BoundaryConditions, check_value};
use crate::status::{BadConditionValue, RunStatus};

/// Sets b = b(t) (Verlet step 5); a value that is NaN or infinite is recorded in
/// [`RunStatus::bad_condition`].
pub fn apply_body_force(
    time: Res<SimTime>,
    points: Res<PointData>,
    bcs: Res<BoundaryConditions>,
    mut kin: ResMut<Kinematics>,
    mut status: ResMut<RunStatus>,
    mut values: Local<ConditionValues>,
) {
    let bad = set_body_force(
        &bcs,
        &points,
        time.t,
        &mut kin.external_force_density,
        &mut values,
    );
    if status.bad_condition.is_none() {
        status.bad_condition = bad;
    }
}

/// Clears `b` and evaluates every body force at time `t` (in parallel, `values`; then set and
/// checked in point order). Returns the first value that is NaN or infinite, if any.
pub fn set_body_force(
    bcs: &BoundaryConditions,
    points: &PointData,
    t: f64,
    b: &mut [DVec3],
    values: &mut ConditionValues,
) -> Option<BadConditionValue> {
    let mut bad = None;
    b.fill(DVec3::ZERO);
    for (index, bc) in bcs.0.iter().enumerate() {
        if bc.kind != BcKind::BodyForce {
            continue;
        }
        let now = values.now(index, bc, &points.reference, t);
        for (&i, &v) in bc.points.iter().zip(now) {
            let i = i as usize;
            check_value(&mut bad, bc, i, t, v);
            b[i][bc.coordinate] = v;
        }
    }
    bad
}

//! `Body Force`: an external force per unit volume, b_k = g(X, t), added to the internal force
//! density (spec §8.2). All values are cleared before each application and several body forces
//! on one degree of freedom overwrite each other (Peridigm; spec Appendix A.25).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use components::time::SimTime;

use super::{BcKind, BoundaryConditions, value_at};

/// Sets b = b(t) (Verlet step 5).
pub fn apply_body_force(
    time: Res<SimTime>,
    points: Res<PointData>,
    bcs: Res<BoundaryConditions>,
    mut kin: ResMut<Kinematics>,
) {
    set_body_force(&bcs, &points, time.t, &mut kin.external_force_density);
}

/// Clears `b` and evaluates every body force at time `t`.
pub fn set_body_force(bcs: &BoundaryConditions, points: &PointData, t: f64, b: &mut [DVec3]) {
    b.fill(DVec3::ZERO);
    for bc in bcs.of_kind(BcKind::BodyForce) {
        for &i in &bc.points {
            let i = i as usize;
            b[i][bc.coordinate] = value_at(bc, points.reference[i], t);
        }
    }
}

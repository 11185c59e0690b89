//! `Initial Displacement` and `Initial Velocity`: applied once, at time 0.0 literally (not the
//! solver's `Initial Time`), before material initialisation (spec §8.2, §8.3).
use components::point::{Kinematics, PointData};

use super::{BcKind, BoundaryConditions, value_at};

/// Sets u_k = g(X, 0) and v_k = g(X, 0) for every initial condition in deck order, then
/// y = X + u.
pub fn apply_initial_conditions(
    bcs: &BoundaryConditions,
    points: &PointData,
    kin: &mut Kinematics,
) {
    for bc in &bcs.0 {
        let field = match bc.kind {
            BcKind::InitialDisplacement => &mut kin.displacement,
            BcKind::InitialVelocity => &mut kin.velocity,
            _ => continue,
        };
        for &i in &bc.points {
            let i = i as usize;
            field[i][bc.coordinate] = value_at(bc, points.reference[i], 0.0);
        }
    }
    for (i, y) in kin.current.iter_mut().enumerate() {
        *y = points.reference[i] + kin.displacement[i];
    }
}

//! `Initial Displacement` and `Initial Velocity`: applied once, at time 0.0 literally (not the
//! solver's `Initial Time`), before material initialisation (spec §8.2, §8.3).
use components::point::{Kinematics, PointData};

use super::{BcKind, BoundaryConditions, check_value, value_at};
use crate::status::BadConditionValue;

/// Sets u_k = g(X, 0) and v_k = g(X, 0) for every initial condition in deck order, then
/// y = X + u. Returns the first value that is NaN or infinite, if any.
pub fn apply_initial_conditions(
    bcs: &BoundaryConditions,
    points: &PointData,
    kin: &mut Kinematics,
) -> Option<BadConditionValue> {
    let mut bad = None;
    for bc in &bcs.0 {
        let field = match bc.kind {
            BcKind::InitialDisplacement => &mut kin.displacement,
            BcKind::InitialVelocity => &mut kin.velocity,
            _ => continue,
        };
        for &i in &bc.points {
            let i = i as usize;
            let v = value_at(bc, points.reference[i], 0.0);
            check_value(&mut bad, bc, i, 0.0, v);
            field[i][bc.coordinate] = v;
        }
    }
    for (i, y) in kin.current.iter_mut().enumerate() {
        *y = points.reference[i] + kin.displacement[i];
    }
    bad
}

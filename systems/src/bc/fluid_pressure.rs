//! `Initial Fluid Pressure U` and `Prescribed Fluid Pressure U` (Peridigm
//! `src/core/Peridigm_BoundaryAndInitialConditionManager.cpp`): the fluid-pressure unknown of a
//! `Multiphysics: 1` run (`crate::material::multiphysics_elastic::FluidPressure`).
//!
//! `Initial Fluid Pressure U` is a `DirichletBC` on U applied once with the initial conditions,
//! after which Y = U (`updateFluidPressureY`). `Prescribed Fluid Pressure U` is a
//! `DirichletIncrementBC` on the load step's ΔU (and, with the rate coefficient, on V = ΔU/Δt),
//! the same class as `Prescribed Displacement`, so it follows the same increment rule
//! (`super::prescribed_displacement::increment`) and, like it, does nothing when t = t_prev.
use components::point::PointData;

use super::prescribed_displacement::increment;
use super::{BcKind, BoundaryConditions, check_value, value_at};
use crate::material::multiphysics_elastic::FluidPressure;
use crate::status::BadConditionValue;

/// The fluid pressure at the start of a run with `n` points: U = g(X, 0) of every `Initial
/// Fluid Pressure U` in deck order, Y = U. Returns it with the first value that is NaN or
/// infinite, if any.
pub fn initial_state(
    bcs: &BoundaryConditions,
    points: &PointData,
    active: bool,
) -> (FluidPressure, Option<BadConditionValue>) {
    let mut fluid = FluidPressure::new(points.len(), active);
    let mut bad = None;
    for bc in bcs.of_kind(BcKind::InitialFluidPressure) {
        for &i in &bc.points {
            let i = i as usize;
            let v = value_at(bc, points.reference[i], 0.0);
            check_value(&mut bad, bc, i, 0.0, v);
            fluid.u[i] = v;
        }
    }
    fluid.y.clone_from(&fluid.u);
    (fluid, bad)
}

/// Whether each point's pressure carries a `Prescribed Fluid Pressure U`.
pub fn prescribed_mask(bcs: &BoundaryConditions, n: usize) -> Vec<bool> {
    let mut mask = vec![false; n];
    for bc in bcs.of_kind(BcKind::PrescribedFluidPressure) {
        for &i in &bc.points {
            mask[i as usize] = true;
        }
    }
    mask
}

/// The prescribed increments ΔU from `t_prev` to `t` (zero elsewhere), the later condition
/// winning on a point two conditions set, with the first NaN or infinite value.
pub fn prescribed_increments(
    bcs: &BoundaryConditions,
    points: &PointData,
    u: &[f64],
    t: f64,
    t_prev: f64,
) -> (Vec<f64>, Option<BadConditionValue>) {
    let mut du = vec![0.0; points.len()];
    let mut bad = None;
    if t != t_prev {
        for bc in bcs.of_kind(BcKind::PrescribedFluidPressure) {
            for &i in &bc.points {
                let i = i as usize;
                let x = points.reference[i];
                let (now, prev) = (value_at(bc, x, t), value_at(bc, x, t_prev));
                check_value(&mut bad, bc, i, t_prev, prev);
                check_value(&mut bad, bc, i, t, now);
                du[i] = increment(now, prev, u[i]);
            }
        }
    }
    (du, bad)
}

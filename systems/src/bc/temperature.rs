//! `Initial Temperature`, `Prescribed Temperature` and `Thermal Flux` (Peridigm
//! `src/core/Peridigm_BoundaryAndInitialConditionManager.cpp`, `Peridigm_BoundaryCondition.cpp`;
//! spec §8.2).
//!
//! `Initial Temperature` sets T = g(X, 0) once, before material initialisation.
//! `Prescribed Temperature` sets T = g(X, t) (absolute) and ΔT = g(X, t) − g(X, 0): the change
//! is relative to the function at time 0.0, not to the initial temperature, and is left alone
//! when t = t_prev (the Verlet initialisation), while T is always set. Thermal strain reads ΔT
//! only (spec §3.1, §4.1).
//!
//! `Thermal Flux` is Peridigm's `NeumannBC` on the temperature: its `apply` copies the
//! condition's `nodalValues` into T on its node set, and those values are created as zeros and
//! never updated (the class's constructor ends in a plan to fill them, not code), while its
//! `Value` is read but never evaluated. So T = 0 there whenever the conditions apply, in deck
//! order with the prescribed temperatures, ΔT is left alone, and ImplicitDiffusion holds the
//! points' rows as it holds a prescribed temperature's (`applyKinematicBC_InsertZeros` treats
//! `THERMAL_FLUX` rows like `PRESCRIBED_TEMPERATURE` ones).
use bevy_ecs::prelude::*;
use components::point::PointData;
use components::thermal::Temperatures;
use components::time::SimTime;

use super::values::ConditionValues;
use super::{BcKind, BoundaryConditions, check_value, value_at};
use crate::status::{BadConditionValue, RunStatus};

/// Sets T = g(X, 0) for every `Initial Temperature`, in deck order. Returns the first value
/// that is NaN or infinite, if any.
pub fn apply_initial_temperatures(
    bcs: &BoundaryConditions,
    points: &PointData,
    temps: &mut Temperatures,
) -> Option<BadConditionValue> {
    let mut bad = None;
    for bc in bcs.of_kind(BcKind::InitialTemperature) {
        for &i in &bc.points {
            let i = i as usize;
            let v = value_at(bc, points.reference[i], 0.0);
            check_value(&mut bad, bc, i, 0.0, v);
            temps.temperature[i] = v;
        }
    }
    bad
}

/// The values of the prescribed temperatures: g(X, t), and g(X, 0) kept for the whole run.
#[derive(Debug, Default)]
pub struct TemperatureValues {
    now: ConditionValues,
    start: ConditionValues,
}

/// Sets T and ΔT of every `Prescribed Temperature`, and T = 0 of every `Thermal Flux`, at
/// (t, t_prev), in deck order. Returns the first value that is NaN or infinite, if any.
pub fn set_prescribed_temperatures(
    bcs: &BoundaryConditions,
    points: &PointData,
    (t, t_prev): (f64, f64),
    temps: &mut Temperatures,
    values: &mut TemperatureValues,
) -> Option<BadConditionValue> {
    let mut bad = None;
    for (index, bc) in bcs.0.iter().enumerate() {
        match bc.kind {
            BcKind::ThermalFlux => {
                for &i in &bc.points {
                    temps.temperature[i as usize] = 0.0;
                }
            }
            // g(X, t) and g(X, 0) in parallel (`values`: g(X, 0) evaluated once, kept apart
            // from g(X, t)), then set and checked in point order.
            BcKind::PrescribedTemperature if t != t_prev => {
                let now = values.now.now(index, bc, &points.reference, t);
                let start = values.start.now(index, bc, &points.reference, 0.0);
                for ((&i, &start), &now) in bc.points.iter().zip(start).zip(now) {
                    let i = i as usize;
                    check_value(&mut bad, bc, i, t, now);
                    temps.temperature[i] = now;
                    check_value(&mut bad, bc, i, 0.0, start);
                    temps.change[i] = now - start;
                }
            }
            BcKind::PrescribedTemperature => {
                let now = values.now.now(index, bc, &points.reference, t);
                for (&i, &now) in bc.points.iter().zip(now) {
                    let i = i as usize;
                    check_value(&mut bad, bc, i, t, now);
                    temps.temperature[i] = now;
                }
            }
            _ => {}
        }
    }
    bad
}

/// Verlet step 4: prescribed temperatures at the step's (t, t_prev).
pub fn apply_prescribed_temperature(
    time: Res<SimTime>,
    points: Res<PointData>,
    bcs: Res<BoundaryConditions>,
    mut temps: ResMut<Temperatures>,
    mut status: ResMut<RunStatus>,
    mut values: Local<TemperatureValues>,
) {
    let times = (time.t, time.t_prev);
    let bad = set_prescribed_temperatures(&bcs, &points, times, &mut temps, &mut values);
    if status.bad_condition.is_none() {
        status.bad_condition = bad;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bc::BoundaryCondition;
    use crate::function::Function;
    use components::DVec3;

    fn condition(name: &str, kind: BcKind, points: &[u32], value: &str) -> BoundaryCondition {
        BoundaryCondition {
            name: name.into(),
            kind,
            points: points.to_vec(),
            coordinate: 0,
            value: Function::compile(value, &["x", "y", "z", "t"]).unwrap(),
        }
    }

    /// In deck order: a `Thermal Flux` after a `Prescribed Temperature` zeroes the shared
    /// point's T, one before it is overwritten; neither touches ΔT but the prescribed one.
    #[test]
    fn thermal_flux_zeroes_the_temperature_in_deck_order_and_leaves_the_change_alone() {
        let points = PointData {
            reference: vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X],
            ..Default::default()
        };
        let mut temps = Temperatures::zero(3);
        temps.change = vec![7.0; 3];
        temps.temperature = vec![5.0; 3];
        let bcs = BoundaryConditions(vec![
            condition("Flux first", BcKind::ThermalFlux, &[0], "99.0"),
            condition("Hot", BcKind::PrescribedTemperature, &[0, 1], "1.0 + t"),
            condition("Flux last", BcKind::ThermalFlux, &[1, 2], "99.0"),
        ]);
        assert!(
            set_prescribed_temperatures(
                &bcs,
                &points,
                (2.0, 1.0),
                &mut temps,
                &mut TemperatureValues::default()
            )
            .is_none()
        );
        assert_eq!(temps.temperature, vec![3.0, 0.0, 0.0]);
        // ΔT = g(t) − g(0) = 2 on the prescribed points; the flux's point 2 keeps its 7.
        assert_eq!(temps.change, vec![2.0, 2.0, 7.0]);
    }
}

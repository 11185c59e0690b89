//! `Short Range Force` and `Time Dependent Short Range Force` contact (Peridigm
//! `src/contact/Peridigm_ShortRangeForceContactModel.cpp`,
//! `Peridigm_UserDefinedTimeDependentShortRangeForceContactModel.cpp`; spec §5).
//!
//! For a pair at distance d < r_c (strict), with n = (y_j − y_i)/d and each side's own horizon
//! δ: τ = c (r_c − d)/δ with c = 9k/(πδ⁴). Peridigm visits the pair from both ends, each visit
//! pushing i by −τ V_j n, so the total normal force density on i is −(τ_i + τ_j) V_j n, i.e.
//! 18k/(πδ⁵)(r_c − d)V_j for equal horizons. Friction opposes the tangential velocity relative
//! to the pair's centre of mass, w_i = ½(v⊥_i − v⊥_j) with v⊥ = v − (v·n)n, with magnitude
//! μ × the normal force: −μ (τ_i + τ_j) V_j w_i/|w_i| (0 when w_i = 0).
//!
//! The result is written to `Contact_Force_Density` and added to the force density, which is
//! what accelerates the points and what `Force_Density` reports (spec §5, §9.2).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use components::time::SimTime;

use super::active::ActivePairs;
use super::search::LastSearch;
use super::{ContactPairs, ContactSettings};
use crate::par;
use components::bonds::BondFamily;

/// The most contact models a deck may define (checked when the deck is read).
pub const MAX_MODELS: usize = 64;

/// τ = 9k/(πδ⁴)·(r_c − d)/δ of one side of a pair.
#[inline]
fn tau(spring_constant: f64, contact_radius: f64, horizon: f64, d: f64) -> f64 {
    let c = 9.0 * spring_constant / (std::f64::consts::PI * horizon.powi(4));
    c * (contact_radius - d) / horizon
}

/// Contact force density of every point with a row in the pair list (`fc` has one entry per
/// row). `y`, `v`, `horizon` and `volume` are indexed by the pairs' points, which may go
/// beyond the rows (a distributed run's contact ghosts).
#[expect(
    clippy::too_many_arguments,
    reason = "the point fields are passed as slices so that a distributed run can extend them"
)]
pub fn contact_force_density(
    settings: &ContactSettings,
    pairs: &ContactPairs,
    t: f64,
    horizon: &[f64],
    volume: &[f64],
    y: &[DVec3],
    v: &[DVec3],
    fc: &mut [DVec3],
) {
    // μ(t) of each model, evaluated once per evaluation; models are few, so a small
    // fixed-capacity array avoids allocating inside the step.
    let mut mu = [0.0; MAX_MODELS];
    for (slot, m) in mu.iter_mut().zip(&settings.models) {
        *slot = m.friction.at(t);
    }
    par::fill_per_point(fc, |i| {
        let mut sum = DVec3::ZERO;
        for p in pairs.offsets[i]..pairs.offsets[i + 1] {
            let j = pairs.neighbors[p] as usize;
            let m = pairs.model[p] as usize;
            let model = &settings.models[m];
            let eta = y[j] - y[i];
            let d = eta.length();
            // Strict d < r_c (spec §5); NaN distances never touch.
            if d >= model.contact_radius || d.is_nan() || d == 0.0 {
                continue;
            }
            let n = eta / d;
            // j visits the pair too only if i is in j's list (families may be asymmetric).
            let mut both = tau(model.spring_constant, model.contact_radius, horizon[i], d);
            if pairs.mutual[p] {
                both += tau(model.spring_constant, model.contact_radius, horizon[j], d);
            }
            let normal = both * volume[j];
            sum -= normal * n;
            if mu[m] != 0.0 {
                let perp = |w: DVec3| w - w.dot(n) * n;
                let w = 0.5 * (perp(v[i]) - perp(v[j]));
                let len = w.length();
                if len > 0.0 {
                    sum -= (mu[m] * normal / len) * w;
                }
            }
        }
        sum
    });
}

/// Model evaluation, contact phase: f^c from the pairs of the last search, added to the force
/// density. The loop visits only the pairs that can touch (`super::active`: the same bits as
/// all the search's pairs), taken again after each search (`last` changed) and as points move.
pub fn compute_contact_force(
    settings: Option<Res<ContactSettings>>,
    last: Res<LastSearch>,
    time: Res<SimTime>,
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mut kin: ResMut<Kinematics>,
    mut active: Local<ActivePairs>,
) {
    let Some(settings) = settings else { return };
    if last.positions.len() != points.len() {
        return;
    }
    let _timed = crate::timing::Phase::ContactForce.start();
    let kin = &mut *kin;
    let near = active.refresh_from_search(
        &settings,
        &last,
        &kin.current,
        &points.block,
        &bonds,
        last.is_changed(),
    );
    contact_force_density(
        &settings,
        near,
        time.t,
        &points.horizon,
        &points.volume,
        &kin.current,
        &kin.velocity,
        &mut kin.contact_force_density,
    );
    for (f, c) in kin.force_density.iter_mut().zip(&kin.contact_force_density) {
        *f += *c;
    }
}

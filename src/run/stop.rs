//! Clean stops (issue 12): what ends a run before its Final Time, and how it ends.
//!
//! * **A stop request**: the `peridigm` command turns SIGINT (Ctrl-C) and SIGTERM into a
//!   [`StopRequest`]; the solver loop looks at it after every step. The step under way is
//!   finished, its frame is written to every output (also between `Output Frequency` frames),
//!   a restart state is written when `Restart` is on, the files are closed, and the run ends
//!   with [`crate::Error::Stopped`] (exit code 128 + the signal number: 130 for SIGINT, 143
//!   for SIGTERM, as shells report a process ended by that signal). A second signal while the
//!   first is being handled ends the process at once with the same code.
//! * **A runaway point** ([`crate::Error::RunawayPoint`]): a point that moved more than
//!   its horizon relative to a neighbour it still has an intact bond with, in one step. No
//!   stable explicit step stretches a bond that fast (the wave speed times the critical step is
//!   a fraction of the point spacing, spec §6.3), so the run is unstable or a condition drags
//!   points faster than the material can follow. Moving together is never a problem: a body may
//!   translate as far as it likes in a step, and a point without intact bonds flies freely.
//! * **Energy growing without load** ([`crate::Error::Unstable`]): in a run whose only
//!   conditions are initial ones (no prescribed displacement, body force or any other
//!   condition that acts during the run), the kinetic energy can never exceed the energy
//!   the run started with, E₀ = kinetic + stored strain energy at the Initial Time (damage and
//!   numerical damping only remove energy; stable velocity Verlet keeps each mode's kinetic
//!   energy below its starting energy, up to a factor 1 − (ωΔt)²/4). The check trips
//!   once the kinetic energy exceeds [`ENERGY_GROWTH_LIMIT`] × E₀. It is off when E₀ = 0
//!   (nothing can move) and when an initial displacement deforms a material whose strain
//!   energy this build cannot compute (E₀ would be underestimated).
//!
//! Peridigm has neither check: it runs every deck to its Final Time (its Contact_Friction
//! regression case takes a `Fixed dt` far above the stable step of its contact spring, and its
//! gold is that run). So by default the first finding of either check is one `warning:` line
//! ([`instability_warning`]: the step, time, point or energies, the time step and the stable
//! estimate), the checks are off for the rest of the run, and the run goes on (issue 21).
//! With `--stop-on-instability` ([`crate::run::Simulation::set_stop_on_instability`]) a finding
//! ends the run instead (exit 1): the frame of the offending step is written and the files are
//! closed, so the blow-up can be looked at. A force that turns NaN or infinite always ends the
//! run: it is caught earlier, by `systems::solver::verlet::check_finite`
//! ([`crate::Error::NonFinite`]), like Peridigm's own abort on a NaN force (spec §6.2 step 10);
//! that step's frame is not written, the frames before it are kept.
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};
use rayon::prelude::*;
use systems::bc::{BcKind, BoundaryConditions};
use systems::material::{BlockMaterials, MaterialModel};

/// Kinetic energy, as a multiple of the starting energy E₀, past which a run without load is
/// called unstable (see the module docs for why 1 is already out of reach).
pub const ENERGY_GROWTH_LIMIT: f64 = 2.0;

/// SIGINT's number (POSIX).
pub const SIGINT: usize = 2;
/// SIGTERM's number (POSIX).
pub const SIGTERM: usize = 15;

/// A request to stop, shared with a signal handler: 0 while none is pending, else the number
/// of the signal that asked for it.
#[derive(Debug, Clone, Default)]
pub struct StopRequest(Arc<AtomicUsize>);

impl StopRequest {
    /// A request nobody has made yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The shared number a signal handler sets (e.g. `signal_hook::flag::register_usize`).
    pub fn flag(&self) -> Arc<AtomicUsize> {
        Arc::clone(&self.0)
    }

    /// Asks for a stop as if signal `signal` had arrived.
    pub fn request(&self, signal: usize) {
        self.0.store(signal, Ordering::SeqCst);
    }

    /// The signal that asked for a stop, if one has.
    pub fn requested(&self) -> Option<usize> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s),
        }
    }
}

/// The name of signal `signal` in messages.
pub fn signal_name(signal: usize) -> String {
    match signal {
        SIGINT => "SIGINT (Ctrl-C)".into(),
        SIGTERM => "SIGTERM".into(),
        s => format!("signal {s}"),
    }
}

/// What the after-step check found.
#[derive(Debug, Clone, PartialEq)]
pub enum Trouble {
    /// Point index `point` moved `distance` relative to its bonded neighbour `neighbor` in
    /// the step, more than its `horizon`.
    Runaway {
        /// Point index.
        point: usize,
        /// The neighbour's point index.
        neighbor: usize,
        /// |Δu_j − Δu_i| of the step.
        distance: f64,
        /// The point's horizon.
        horizon: f64,
    },
    /// The kinetic energy exceeds [`ENERGY_GROWTH_LIMIT`] × the starting energy.
    EnergyGrowth {
        /// Kinetic energy now.
        kinetic: f64,
        /// E₀.
        initial: f64,
    },
}

/// The after-step checks of a run (see the module docs).
#[derive(Debug, Clone)]
pub struct StepMonitor {
    /// E₀ when the energy check is on.
    initial_energy: Option<f64>,
    /// The smallest horizon of any point.
    min_horizon: f64,
}

/// Whether a run checks its energy against E₀, and if so whether E₀ includes the stored
/// energy (`Some(true)`: there is an initial displacement). A run with any condition but an
/// initial one may gain energy and is not checked (kinds added later included), nor one with
/// an initial displacement of a material whose stored energy is not computed.
pub(super) fn energy_check(
    conditions: &BoundaryConditions,
    materials: &[MaterialModel],
) -> Option<bool> {
    let loaded = conditions.0.iter().any(|c| {
        !matches!(
            c.kind,
            BcKind::InitialVelocity | BcKind::InitialDisplacement
        )
    });
    let displaced = conditions
        .of_kind(BcKind::InitialDisplacement)
        .next()
        .is_some();
    let energy_known = materials.iter().all(|m| {
        matches!(
            m,
            MaterialModel::Elastic(_) | MaterialModel::ElasticBondBased(_)
        )
    });
    (!(loaded || (displaced && !energy_known))).then_some(displaced)
}

impl StepMonitor {
    /// Sets the checks up from the world at the start of the run (after initial conditions
    /// and the first model evaluation).
    pub fn new(world: &World) -> Self {
        let check = energy_check(
            world.resource::<BoundaryConditions>(),
            &world.resource::<BlockMaterials>().0,
        );
        let initial_energy = check.and_then(|displaced| {
            let kinetic = kinetic_energy(world);
            let stored: f64 = if displaced { stored_energy(world) } else { 0.0 };
            let e0 = kinetic + stored;
            (e0 > 0.0 && e0.is_finite()).then_some(e0)
        });
        let min_horizon = world
            .resource::<PointData>()
            .horizon
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        StepMonitor {
            initial_energy,
            min_horizon,
        }
    }

    /// Whether the energy check is on (for tests and notes).
    pub fn checks_energy(&self) -> bool {
        self.initial_energy.is_some()
    }

    /// Checks the state after a step of length `dt`: first the distance every point moved,
    /// then the kinetic energy.
    pub fn check(&self, world: &World, dt: f64) -> Option<Trouble> {
        let points = world.resource::<PointData>();
        let kin = world.resource::<Kinematics>();
        let bonds = world.resource::<BondFamily>();
        let damage = world.resource::<BondDamage>();
        // The drift of the step used v_{n+1/2} = v_{n+1} − Δt/2 a_{n+1} (the second half kick
        // is the only change of v after the drift), so the step moved point i by Δt v_{n+1/2}.
        // Only the motion relative to a bonded neighbour matters: a body may translate as far
        // as it likes (a projectile), and a point without intact bonds flies freely.
        let step = |i: usize| dt * (kin.velocity[i] - 0.5 * dt * kin.acceleration[i]);
        let runaway = |i: usize| -> Option<(usize, f64)> {
            let h = points.horizon[i];
            let di = step(i);
            (bonds.offsets[i]..bonds.offsets[i + 1])
                .filter(|&b| damage.get(b).is_none_or(|d| d < 1.0))
                .map(|b| {
                    let j = bonds.neighbors[b] as usize;
                    (j, (step(j) - di).length())
                })
                .find(|&(_, d)| d > h)
        };
        // |s_j − s_i| ≤ 2 max_k |s_k|: while every point moved less than half the smallest
        // horizon, no bond can have run away and the per-bond pass (a square root per bond,
        // 8 % of a PMB step) is skipped. A maximum does not depend on the order it is taken in.
        let longest = (0..points.len())
            .into_par_iter()
            .map(|i| step(i).length())
            .reduce(|| 0.0, f64::max);
        // The first such point in point order, whatever the thread count.
        if 2.0 * longest > self.min_horizon
            && let Some((point, (neighbor, distance))) = (0..points.len())
                .into_par_iter()
                .filter_map(|i| runaway(i).map(|r| (i, r)))
                .find_first(|_| true)
        {
            return Some(Trouble::Runaway {
                point,
                neighbor,
                distance,
                horizon: points.horizon[point],
            });
        }
        let initial = self.initial_energy?;
        let kinetic = kinetic_energy(world);
        (kinetic > ENERGY_GROWTH_LIMIT * initial)
            .then_some(Trouble::EnergyGrowth { kinetic, initial })
    }
}

/// The `warning:` line (without the prefix) for a heuristic's finding `e`
/// ([`crate::Error::RunawayPoint`] or [`crate::Error::Unstable`]) in a run that goes on; `None`
/// for any other error.
pub fn instability_warning(e: &crate::Error) -> Option<String> {
    let (what, step, time, dt, critical_dt) = match *e {
        crate::Error::RunawayPoint {
            step,
            time,
            point,
            neighbor,
            distance,
            horizon,
            dt,
            critical_dt,
        } => (
            format!(
                "point {point} moved {distance:e} relative to its bonded neighbour {neighbor} \
                 in one step, more than its horizon {horizon:e}"
            ),
            step,
            time,
            dt,
            critical_dt,
        ),
        crate::Error::Unstable {
            step,
            time,
            kinetic,
            initial,
            dt,
            critical_dt,
        } => (
            format!(
                "the kinetic energy is {kinetic:e}, more than {ENERGY_GROWTH_LIMIT} times the \
                 {initial:e} the run started with, though no condition loads the body"
            ),
            step,
            time,
            dt,
            critical_dt,
        ),
        _ => return None,
    };
    Some(format!(
        "step {step} (t = {time:e}): {what}; the run may be unstable. The time step is {dt:e} \
         and the stable estimate is {}. The run goes on, as Peridigm's would (this is said \
         once; `--stop-on-instability` stops the run here with exit code 1)",
        stable_estimate(critical_dt)
    ))
}

/// The stable time step estimate `critical_dt` in messages. Peridigm's estimate (spec §6.3,
/// `systems::solver::critical_time_step`) counts bonds only, so a run whose points have no
/// bonds has none (its sentinel 10⁵⁰), and contact springs never lower it.
pub fn stable_estimate(critical_dt: f64) -> String {
    if critical_dt >= 1.0e50 {
        "none (no point has a bond; the estimate counts bonds, not contact springs)".into()
    } else {
        format!("{critical_dt:e}")
    }
}

/// Σ ½ ρ V |v|², summed in point order.
fn kinetic_energy(world: &World) -> f64 {
    let points = world.resource::<PointData>();
    let v = &world.resource::<Kinematics>().velocity;
    (0..points.len())
        .map(|i| 0.5 * points.density[i] * points.volume[i] * v[i].length_squared())
        .sum()
}

/// Σ W V, the stored strain energy, summed in point order.
fn stored_energy(world: &World) -> f64 {
    let points = world.resource::<PointData>();
    let w = crate::output::fields::strain_energy_density(world);
    w.iter().zip(&points.volume).map(|(w, v)| w * v).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_request_carries_its_signal() {
        let stop = StopRequest::new();
        assert_eq!(stop.requested(), None);
        stop.flag().store(SIGTERM, Ordering::SeqCst);
        assert_eq!(stop.requested(), Some(SIGTERM));
        assert_eq!(signal_name(SIGTERM), "SIGTERM");
        assert_eq!(signal_name(SIGINT), "SIGINT (Ctrl-C)");
    }
}

//! What the implicit solvers share: prescribed degrees of freedom, kinematic increments, the
//! residual R = (f + b)V with prescribed rows zeroed, and the tangent (analytic where every
//! material has one, finite differences with colouring otherwise; `tangent`).
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use components::time::SimTime;

use super::sparse::{BlockMatrix, BlockPattern};
use super::tangent;
use crate::bc::body_force::set_body_force;
use crate::bc::prescribed_displacement::increment;
use crate::bc::values::ConditionValues;
use crate::bc::{BcKind, BoundaryConditions, check_value, value_at};
use crate::status::RunStatus;

/// How the tangent is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentKind {
    /// `tangent::assemble_analytic`.
    Analytic,
    /// `tangent::assemble_finite_difference` with a distance-2 colouring.
    ColouredFiniteDifference,
    /// `tangent_correspondence::assemble`, owner by owner.
    CorrespondenceOwners,
}

/// The tangent's pattern, colouring and probe length, computed once per run.
#[derive(Debug, Clone)]
pub struct TangentCache {
    /// The block pattern.
    pub pattern: Arc<BlockPattern>,
    /// Colour of every point (for finite differences).
    pub colours: Vec<u32>,
    /// Number of colours.
    pub n_colours: usize,
    /// Finite-difference probe length.
    pub epsilon: f64,
    /// Which assembly is used.
    pub kind: TangentKind,
}

impl TangentCache {
    /// The pattern and colouring of the world's bonds; analytic if every material allows.
    pub fn new(world: &World) -> Self {
        let pattern = Arc::new(tangent::pattern_of(world));
        let kind = if tangent::analytic_available(world) {
            TangentKind::Analytic
        } else if super::tangent_correspondence::available(world) {
            // A hosted (distributed) model's ranks assemble their owned rows with it too, so
            // every rank count gives the serial tangent (`run::distributed::implicit`).
            TangentKind::CorrespondenceOwners
        } else {
            TangentKind::ColouredFiniteDifference
        };
        let (colours, n_colours) = match kind {
            TangentKind::Analytic | TangentKind::CorrespondenceOwners => (Vec::new(), 0),
            TangentKind::ColouredFiniteDifference
                if world
                    .get_resource::<crate::material::hypoelastic::HypoelasticState>()
                    .is_some_and(|s| s.active) =>
            {
                crate::material::hypoelastic::wide_colouring(
                    world.resource::<components::bonds::BondFamily>(),
                )
            }
            TangentKind::ColouredFiniteDifference => tangent::colouring_of(world),
        };
        TangentCache {
            pattern,
            colours,
            n_colours,
            epsilon: tangent::default_probe_length(world.resource::<PointData>()),
            kind,
        }
    }

    /// K = ∂(fV)/∂y at the world's current (evaluated) state; `dt` scales velocity probes.
    pub fn assemble(&self, world: &mut World, dt: f64) -> BlockMatrix {
        let _timed = crate::timing::Phase::TangentAssembly.start();
        if let Some(k) =
            super::model_host::with_host(world, |host, world| host.assemble(world, self, dt))
        {
            return k;
        }
        match self.kind {
            TangentKind::Analytic => tangent::assemble_analytic(world, &self.pattern),
            TangentKind::ColouredFiniteDifference => tangent::assemble_finite_difference(
                world,
                &self.pattern,
                &self.colours,
                self.n_colours,
                self.epsilon,
                dt,
            ),
            TangentKind::CorrespondenceOwners => {
                super::tangent_correspondence::assemble(world, &self.pattern, dt)
            }
        }
    }
}

/// Whether each scalar unknown 3i + c carries a `Prescribed Displacement`.
pub fn prescribed_mask(world: &World) -> Vec<bool> {
    let n = world.resource::<PointData>().len();
    let mut mask = vec![false; 3 * n];
    for bc in world
        .resource::<BoundaryConditions>()
        .of_kind(BcKind::PrescribedDisplacement)
    {
        for &i in &bc.points {
            mask[3 * i as usize + bc.coordinate] = true;
        }
    }
    mask
}

/// `base` (the prescribed unknowns) plus x, y and z of every point `Interface Aware` has
/// disconnected in the state last evaluated (`RANK_DEFICIENT_NODES`, zero increments, spec
/// §8.2), into `out`.
pub fn constrained_mask(world: &World, base: &[bool], out: &mut Vec<bool>) {
    out.clear();
    out.extend_from_slice(base);
    if let Some(rd) = world.get_resource::<crate::damage::interface_aware::RankDeficientNodes>() {
        for &i in &rd.points {
            let i = i as usize;
            out[3 * i..3 * i + 3].fill(true);
        }
    }
}

/// The start of a QuasiStatic or NOXQuasiStatic solver: v = 0 in the world (Peridigm zeroes
/// the velocity before the solver's initial frame, spec §6.6–6.7; the golds of
/// PredictorFromPreviousSolver show zero velocity at the hand-over), returning the velocity the
/// previous solver left, for `Initialize Predictor From Previous Solver`.
pub fn take_velocity(world: &mut World) -> Vec<DVec3> {
    let mut kin = world.resource_mut::<Kinematics>();
    let n = kin.velocity.len();
    std::mem::replace(&mut kin.velocity, vec![DVec3::ZERO; n])
}

/// The prescribed-displacement increments from `t_prev` to `t` (zero elsewhere), with
/// Peridigm's rule for a zero increment (`bc::prescribed_displacement::increment`). A value
/// that is NaN or infinite is recorded in [`RunStatus`].
pub fn prescribed_increments(world: &mut World, t: f64, t_prev: f64) -> Vec<DVec3> {
    let points = world.resource::<PointData>();
    let kin = world.resource::<Kinematics>();
    let bcs = world.resource::<BoundaryConditions>();
    let mut du = vec![DVec3::ZERO; points.len()];
    let mut bad = None;
    if t != t_prev {
        for bc in bcs.of_kind(BcKind::PrescribedDisplacement) {
            let c = bc.coordinate;
            for &i in &bc.points {
                let i = i as usize;
                let x = points.reference[i];
                let (now, prev) = (value_at(bc, x, t), value_at(bc, x, t_prev));
                check_value(&mut bad, bc, i, t_prev, prev);
                check_value(&mut bad, bc, i, t, now);
                du[i][c] = increment(now, prev, kin.displacement[i][c]);
            }
        }
    }
    let mut status = world.resource_mut::<RunStatus>();
    if status.bad_condition.is_none() {
        status.bad_condition = bad;
    }
    du
}

/// b = b(t) into the world's external force density.
pub fn apply_body_force(world: &mut World, t: f64) {
    world.resource_scope(|world, mut kin: Mut<Kinematics>| {
        let bad = set_body_force(
            world.resource::<BoundaryConditions>(),
            world.resource::<PointData>(),
            t,
            &mut kin.external_force_density,
            &mut ConditionValues::default(),
        );
        let mut status = world.resource_mut::<RunStatus>();
        if status.bad_condition.is_none() {
            status.bad_condition = bad;
        }
    });
}

/// The conditions every solver applies at its initial time t₀ before it writes its initial
/// frame: the body force b(t₀) and the prescribed temperatures at (t₀, t₀) (T = g(X, t₀), ΔT
/// left alone). Peridigm's `executeQuasiStatic`, `executeNOXQuasiStatic` and `executeImplicit`
/// (`src/core/Peridigm.cpp`, "Apply BC at time zero for the sake of I/O") call
/// `applyBoundaryConditions(t₀, t₀)` and `applyForceContributions(t₀, t₀)` there, so the first
/// frame shows b(t₀) (the `CentrifugalLoad` gold); prescribed displacements do nothing at
/// t = t_prev (`DirichletIncrementBC::apply` returns).
pub fn apply_start_conditions(world: &mut World, t0: f64) {
    apply_body_force(world, t0);
    apply_prescribed_temperature(world, t0, t0);
}

/// Prescribed temperatures at (t, t_prev): T = g(X, t), ΔT = g(X, t) − g(X, 0) (spec §8.2).
pub fn apply_prescribed_temperature(world: &mut World, t: f64, t_prev: f64) {
    world.resource_scope(|world, mut temps: Mut<components::thermal::Temperatures>| {
        let bad = crate::bc::temperature::set_prescribed_temperatures(
            world.resource::<BoundaryConditions>(),
            world.resource::<PointData>(),
            (t, t_prev),
            &mut temps,
            &mut crate::bc::temperature::TemperatureValues::default(),
        );
        let mut status = world.resource_mut::<RunStatus>();
        if status.bad_condition.is_none() {
            status.bad_condition = bad;
        }
    });
}

/// Sets the workset time (the load increment Δt is what rate models see, spec §7.1).
pub fn set_time(world: &mut World, t: f64, t_prev: f64, step: u64) {
    *world.resource_mut::<SimTime>() = SimTime {
        t,
        t_prev,
        dt: t - t_prev,
        step,
    };
}

/// y = X + u + Δu and v = Δu/Δt (Δt > 0), then one model evaluation.
pub fn evaluate_at(world: &mut World, du: &[DVec3], dt: f64) {
    world.resource_scope(|world, mut kin: Mut<Kinematics>| {
        let points = world.resource::<PointData>();
        let kin = &mut *kin;
        for (i, d) in du.iter().enumerate().take(points.len()) {
            kin.current[i] = points.reference[i] + kin.displacement[i] + *d;
            kin.velocity[i] = if dt > 0.0 { *d / dt } else { DVec3::ZERO };
        }
    });
    super::model_host::evaluate_model(world);
}

/// R = (f + b) V per scalar unknown, zero on prescribed rows.
pub fn residual(world: &World, prescribed: &[bool], r: &mut Vec<f64>) {
    let points = world.resource::<PointData>();
    let kin = world.resource::<Kinematics>();
    r.clear();
    for i in 0..points.len() {
        let f = (kin.force_density[i] + kin.external_force_density[i]) * points.volume[i];
        for c in 0..3 {
            r.push(if prescribed[3 * i + c] { 0.0 } else { f[c] });
        }
    }
}

/// ‖f V‖₂ over the prescribed unknowns: the reaction that a relative tolerance scales.
pub fn reaction_norm(world: &World, prescribed: &[bool]) -> f64 {
    let points = world.resource::<PointData>();
    let kin = world.resource::<Kinematics>();
    let mut s = 0.0;
    for i in 0..points.len() {
        let f = kin.force_density[i] * points.volume[i];
        for c in 0..3 {
            if prescribed[3 * i + c] {
                s += f[c] * f[c];
            }
        }
    }
    s.sqrt()
}

/// Whether any force became NaN or infinite.
pub fn forces_finite(world: &World) -> bool {
    let kin = world.resource::<Kinematics>();
    kin.force_density.iter().all(|f| f.is_finite())
}

/// Adds the scalar vector `p` (3 per point) times `s` to `du`.
pub fn add_scaled(du: &mut [DVec3], p: &[f64], s: f64) {
    for (i, d) in du.iter_mut().enumerate() {
        *d += s * DVec3::new(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    }
}

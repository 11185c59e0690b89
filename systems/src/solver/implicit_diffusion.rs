//! `ImplicitDiffusion`: load-stepped Newton for the temperature of `Diffusion` blocks
//! (Peridigm `src/core/Peridigm.cpp`, `executeImplicitDiffusion`; spec §6.8).
//!
//! Peridigm's solver has no heat capacity term: at every load time t_k it sets the prescribed
//! temperatures and solves the steady balance q_i(T) = 0 at the other points, q being the
//! material's flux divergence (`crate::material::diffusion`). Per load step:
//!
//! 1. `Prescribed Temperature` T = g(X, t_k) (and ΔT); body forces b(t_k).
//! 2. Residual R_i = q_i V_i with the rows of prescribed points zeroed, measured as
//!    ‖R‖₂ + 20 ‖R‖_∞ (`computeQuasiStaticResidual`).
//! 3. Tolerance: `Absolute Tolerance` when given, else `Relative Tolerance` (default 1e-6)
//!    times ‖reaction‖₂, the reaction being q_i V_i on the prescribed points at the start of
//!    the step (`applyKinematicBC_ComputeReactions`).
//! 4. While the residual exceeds the tolerance, at most `Maximum Solver Iterations` (default
//!    10) times: solve −J ΔT = R on the free points (Peridigm zeroes the prescribed rows and
//!    columns and scales the tangent by −1; its Belos CG runs to `Belos Relative Tolerance`,
//!    default 1e-4, in at most `Belos Maximum Iterations`, default the number of rows), T +=
//!    ΔT (no line search), residual again.
//! 5. A residual above the tolerance but below 100 times it is accepted with a warning, as
//!    upstream; above that Peridigm aborts the analysis, and so does this solver (an error:
//!    the run must not end as if it had reached its final time).
//!
//! The matrix −J is symmetric positive definite on the free points (the conductances are
//! symmetric, c 6/(πδ⁴|ξ|) V_i V_j with one horizon per block), so conjugate gradients with a
//! Jacobi preconditioner solve it; every product sums each row in a fixed order, so the result
//! does not depend on the thread count.
//!
//! A distributed run calls [`run_hosted`] on every rank with the ranks as the
//! [`DiffusionHost`] (`super::diffusion_host`): q and the Jacobian rows are evaluated by the
//! ranks for their own points and every product is split by rows, each row summed as here.
use bevy_ecs::prelude::*;
use components::bonds::BondFamily;
use components::point::PointData;
use components::thermal::Temperatures;

use super::SolveError;
use super::diffusion_host::{DiffusionHost, Rows};
use super::iteration_observer::Stepping::Time;
use super::newton;
use super::sparse::{dot, norm2};
use crate::bc::{BcKind, BoundaryConditions};
use crate::material::BlockMaterials;
use crate::material::diffusion::{FluxDivergence, flux_divergence, jacobian_row};
use crate::status::RunStatus;

/// Deck settings of one `ImplicitDiffusion` solver.
#[derive(Debug, Clone, PartialEq)]
pub struct ImplicitDiffusionParams {
    /// Load-step times t₀, t₁, …, t_N.
    pub times: Vec<f64>,
    /// `Maximum Solver Iterations` (default 10).
    pub max_iterations: u32,
    /// `Relative Tolerance` (default 1e-6) or `Absolute Tolerance`.
    pub tolerance: f64,
    /// Whether `tolerance` is absolute.
    pub absolute: bool,
    /// `Belos Relative Tolerance` of the linear solves (default 1e-4).
    pub linear_tolerance: f64,
    /// `Belos Maximum Iterations` (default: the number of unknowns).
    pub linear_max_iterations: Option<usize>,
}

/// How one load step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Load step (1-based).
    pub step: u64,
    /// t_k.
    pub time: f64,
    /// Newton iterations (linear solves) done.
    pub iterations: u32,
    /// Final ‖R‖₂ + 20 ‖R‖_∞.
    pub residual: f64,
    /// The tolerance it was compared with.
    pub tolerance: f64,
}

/// The points whose temperature a `Prescribed Temperature` or a `Thermal Flux` sets: the
/// kinematic rows of the temperature unknowns (`applyKinematicBC_InsertZeros`).
pub fn prescribed_points(bcs: &BoundaryConditions, n: usize) -> Vec<bool> {
    let mut fixed = vec![false; n];
    for bc in bcs
        .0
        .iter()
        .filter(|bc| matches!(bc.kind, BcKind::PrescribedTemperature | BcKind::ThermalFlux))
    {
        for &i in &bc.points {
            fixed[i as usize] = true;
        }
    }
    fixed
}

/// q of the world's temperatures into [`FluxDivergence`] (by the `host`'s processes where
/// there is one); returns R = q V with the prescribed rows zeroed, and its measure
/// ‖R‖₂ + 20 ‖R‖_∞.
fn residual(
    world: &mut World,
    fixed: &[bool],
    host: Option<&mut (dyn DiffusionHost + '_)>,
) -> (Vec<f64>, f64) {
    world.resource_scope(|world, mut q: Mut<FluxDivergence>| {
        q.0.resize(world.resource::<PointData>().len(), 0.0);
        match host {
            Some(host) => host.flux_divergence(world, &mut q.0),
            None => {
                let points = world.resource::<PointData>();
                let bonds = world.resource::<BondFamily>();
                let materials = world.resource::<BlockMaterials>();
                let t = &world.resource::<Temperatures>().temperature;
                flux_divergence(points, bonds, materials, t, &mut q.0);
            }
        }
        let points = world.resource::<PointData>();
        let r: Vec<f64> = (0..points.len())
            .map(|i| {
                if fixed[i] {
                    0.0
                } else {
                    q.0[i] * points.volume[i]
                }
            })
            .collect();
        let measure = norm2(&r) + 20.0 * r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        (r, measure)
    })
}

/// ‖q V‖₂ over the prescribed points (the reaction norm of the relative tolerance).
fn reaction_norm(world: &World, fixed: &[bool]) -> f64 {
    let points = world.resource::<PointData>();
    let q = &world.resource::<FluxDivergence>().0;
    let reaction: Vec<f64> = (0..points.len())
        .map(|i| {
            if fixed[i] {
                q[i] * points.volume[i]
            } else {
                0.0
            }
        })
        .collect();
    norm2(&reaction)
}

/// −J restricted to the free points, in CSR form over the free numbering: all its rows, or
/// with [`Rows`] this process's.
struct FreeMatrix<'a> {
    offsets: Vec<usize>,
    columns: Vec<usize>,
    values: Vec<f64>,
    /// The rows held, where they are not all of them.
    rows: Option<&'a Rows<'a>>,
}

impl<'a> FreeMatrix<'a> {
    /// Assembles −J (see [`jacobian_row`]) on the free points `free` (`index[i]` the free
    /// number of point i, or `usize::MAX`): every row, or with `rows` this process's (from
    /// its host).
    fn assemble(
        world: &World,
        free: &[usize],
        index: &[usize],
        rows: Option<&'a Rows<'a>>,
    ) -> Self {
        let _timed = crate::timing::Phase::TangentAssembly.start();
        let points = world.resource::<PointData>();
        let bonds = world.resource::<BondFamily>();
        let materials = world.resource::<BlockMaterials>();
        let held = rows.map_or(free.len(), |r| r.mine().len());
        let mut offsets = Vec::with_capacity(held + 1);
        offsets.push(0);
        let (mut columns, mut values) = (Vec::new(), Vec::new());
        let mut row = Vec::new();
        let mut merged: Vec<(usize, f64)> = Vec::new();
        for k in 0..held {
            match rows {
                Some(r) => r.host.jacobian_row(world, free[r.mine()[k]], &mut row),
                None => jacobian_row(points, bonds, materials, free[k], &mut row),
            }
            merged.clear();
            merged.extend(
                row.iter()
                    .filter(|(p, _)| index[*p] != usize::MAX)
                    .map(|&(p, v)| (index[p], -v)),
            );
            merged.sort_by_key(|e| e.0);
            let start = columns.len();
            for &(c, v) in &merged {
                if columns.len() > start && columns[columns.len() - 1] == c {
                    *values.last_mut().expect("invariant: an entry") += v;
                } else {
                    columns.push(c);
                    values.push(v);
                }
            }
            offsets.push(columns.len());
        }
        FreeMatrix {
            offsets,
            columns,
            values,
            rows,
        }
    }

    /// Free number of held row `r`.
    fn row_number(&self, r: usize) -> usize {
        self.rows.map_or(r, |rows| rows.mine()[r])
    }

    /// y = A x, each row summed in column order; with [`Rows`], the held rows' values joined
    /// (the same sums).
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        let (offsets, columns, values) = (&self.offsets, &self.columns, &self.values);
        let held = |y: &mut [f64]| {
            crate::par::fill_per_point(y, |r| {
                let range = offsets[r]..offsets[r + 1];
                columns[range.clone()]
                    .iter()
                    .zip(&values[range])
                    .map(|(&c, &v)| v * x[c])
                    .sum()
            });
        };
        match self.rows {
            None => held(y),
            Some(rows) => {
                let mut mine = vec![0.0; self.offsets.len() - 1];
                held(&mut mine);
                rows.join(&mine, y);
            }
        }
    }

    /// The diagonal of A (every row's, joined where the rows are split).
    fn diagonal(&self, n: usize) -> Vec<f64> {
        let mine: Vec<f64> = (0..self.offsets.len() - 1)
            .map(|r| {
                let range = self.offsets[r]..self.offsets[r + 1];
                let number = self.row_number(r);
                self.columns[range.clone()]
                    .iter()
                    .zip(&self.values[range])
                    .find(|(c, _)| **c == number)
                    .map_or(0.0, |(_, v)| *v)
            })
            .collect();
        match self.rows {
            None => mine,
            Some(rows) => {
                let mut full = vec![0.0; n];
                rows.join(&mine, &mut full);
                full
            }
        }
    }
}

/// Jacobi-preconditioned conjugate gradients for A x = b to ‖b − A x‖₂ ≤ tol ‖b‖₂ (Belos'
/// relative residual test). `None` when it does not get there in `max_iterations`.
fn conjugate_gradient(
    a: &FreeMatrix<'_>,
    b: &[f64],
    tol: f64,
    max_iterations: usize,
) -> Option<Vec<f64>> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let n = b.len();
    let mut x = vec![0.0; n];
    let b_norm = norm2(b);
    if b_norm == 0.0 {
        return Some(x);
    }
    let inverse_diagonal: Vec<f64> = a
        .diagonal(n)
        .iter()
        .map(|d| if *d > 0.0 { 1.0 / d } else { 1.0 })
        .collect();
    let mut r = b.to_vec();
    let mut z: Vec<f64> = r
        .iter()
        .zip(&inverse_diagonal)
        .map(|(r, m)| r * m)
        .collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    for _ in 0..max_iterations {
        a.mul(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap.is_nan() || pap <= 0.0 {
            return None;
        }
        let alpha = rz / pap;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        crate::timing::add_linear_iterations(1);
        if norm2(&r) <= tol * b_norm {
            return Some(x);
        }
        for k in 0..n {
            z[k] = r[k] * inverse_diagonal[k];
        }
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    None
}

/// Runs the load steps after the initial frame, calling `on_step` after each; `warn` gets the
/// one-line warnings (a step accepted within 100 times its tolerance).
///
/// # Errors
/// A step whose residual stays above 100 times its tolerance or whose linear solve fails
/// (`NotConverged`), a temperature condition that is not finite (`NonFinite`), or the
/// callback's error.
pub fn run<E>(
    world: &mut World,
    params: &ImplicitDiffusionParams,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    warn: &mut dyn FnMut(String),
) -> Result<u64, SolveError<E>> {
    run_hosted(world, params, None, on_step, warn)
}

/// [`run`] with the flux divergence and the Jacobian's rows evaluated by `host`'s processes
/// (`super::diffusion_host`): every process calls it on a world of all the points and gets
/// the serial run's temperatures bit for bit.
///
/// # Errors
/// As [`run`].
pub fn run_hosted<E>(
    world: &mut World,
    params: &ImplicitDiffusionParams,
    mut host: Option<&mut dyn DiffusionHost>,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    warn: &mut dyn FnMut(String),
) -> Result<u64, SolveError<E>> {
    let n = world.resource::<PointData>().len();
    if !world.contains_resource::<FluxDivergence>() {
        world.insert_resource(FluxDivergence(vec![0.0; n]));
    }
    let fixed = prescribed_points(world.resource::<BoundaryConditions>(), n);
    let free: Vec<usize> = (0..n).filter(|&i| !fixed[i]).collect();
    let mut index = vec![usize::MAX; n];
    for (k, &i) in free.iter().enumerate() {
        index[i] = k;
    }
    let free_of = host.as_deref().map(|h| Rows::free_of(h, &index));
    let mut t_current = params.times[0];
    for (step, &t) in params.times.iter().enumerate().skip(1) {
        let step = step as u64;
        let t_previous = t_current;
        t_current = t;
        newton::set_time(world, t_current, t_previous, step);
        newton::apply_prescribed_temperature(world, t_current, t_previous);
        newton::apply_body_force(world, t_current);
        if world.resource::<RunStatus>().bad_condition.is_some() {
            return Err(SolveError::NonFinite);
        }
        let (mut r, mut measure) = residual(world, &fixed, host.as_deref_mut());
        // Upstream throws "NaN detected in DiffusionMaterial::computeFluxDivergence()" (e.g.
        // conductances that overflow); a NaN measure would otherwise pass every test.
        if !measure.is_finite() {
            return Err(SolveError::NonFinite);
        }
        let tolerance = if params.absolute {
            params.tolerance
        } else {
            params.tolerance * reaction_norm(world, &fixed)
        };
        let mut iteration = 1;
        super::iteration_observer::report(Time, step, 0, measure, tolerance);
        while measure > tolerance && iteration <= params.max_iterations {
            let rows = host
                .as_deref()
                .zip(free_of.as_deref())
                .map(|(host, of)| Rows { host, of });
            let matrix = FreeMatrix::assemble(world, &free, &index, rows.as_ref());
            let rhs: Vec<f64> = free.iter().map(|&i| r[i]).collect();
            let max = params.linear_max_iterations.unwrap_or(free.len()).max(1);
            let Some(dt) = conjugate_gradient(&matrix, &rhs, params.linear_tolerance, max) else {
                return Err(SolveError::NotConverged {
                    step,
                    time: t_current,
                    iteration,
                    residual: measure,
                    tolerance,
                    detail: Some(format!(
                        "the linear solve did not reach its relative tolerance {:e} in {max} \
                         conjugate-gradient iterations; Peridigm aborts here too",
                        params.linear_tolerance
                    )),
                });
            };
            {
                let mut temps = world.resource_mut::<Temperatures>();
                for (k, &i) in free.iter().enumerate() {
                    temps.temperature[i] += dt[k];
                }
            }
            (r, measure) = residual(world, &fixed, host.as_deref_mut());
            if !measure.is_finite() {
                return Err(SolveError::NonFinite);
            }
            iteration += 1;
            super::iteration_observer::report(Time, step, iteration - 1, measure, tolerance);
        }
        if measure > tolerance {
            if measure < 100.0 * tolerance {
                warn(format!(
                    "warning: ImplicitDiffusion load step {step} (t = {t_current}) ended with \
                     residual {measure:e} above its tolerance {tolerance:e} but within 100 times \
                     it; the solution is accepted, as Peridigm accepts it"
                ));
            } else {
                return Err(SolveError::NotConverged {
                    step,
                    time: t_current,
                    iteration: iteration - 1,
                    residual: measure,
                    tolerance,
                    detail: None,
                });
            }
        }
        on_step(
            world,
            &StepReport {
                step,
                time: t_current,
                iterations: iteration - 1,
                residual: measure,
                tolerance,
            },
        )
        .map_err(SolveError::Callback)?;
    }
    Ok(params.times.len().saturating_sub(1) as u64)
}

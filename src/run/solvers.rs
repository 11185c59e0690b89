//! The solver sequence a deck asks for: every top-level list whose name contains `Solver`, in
//! deck order (spec §6.1), each read into a [`SolverSpec`] (its kind, times and settings) as
//! Peridigm's `execute` and its solvers read them (Users Guide §3.9).

use systems::solver::PERIDIGM_SOLVERS;
use systems::solver::critical_time_step::critical_time_step;
use systems::solver::implicit::ImplicitParams;
use systems::solver::implicit_diffusion::ImplicitDiffusionParams;
use systems::solver::nox_quasi_static::NoxParams;
use systems::solver::quasi_static::QuasiStaticParams;

use super::SolverPlan;
use super::implicit::{self, SolverSwitches};
use super::nox_deck;
use super::verlet::VerletSettings;
use crate::deck::{DeckError, ParamList};
use crate::world::Model;

/// What one solver list runs.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverKind {
    /// Explicit velocity Verlet with Δt, N steps and numerical damping.
    Verlet {
        /// Δt.
        dt: f64,
        /// N = ⌊(t_f − t₀)/Δt⌋.
        steps: u64,
        /// `Numerical Damping`.
        numerical_damping: f64,
        /// The DLR fork's `Adapt dt` (`super::adaptive_verlet`).
        adaptive: Option<super::adaptive_verlet::AdaptivePlan>,
    },
    /// Load-stepped Newton (spec §6.6).
    QuasiStatic(QuasiStaticParams),
    /// Newmark-β (spec §6.5).
    Implicit(ImplicitParams),
    /// NOX-style line-search Newton (spec §6.7).
    NoxQuasiStatic(NoxParams),
    /// Load-stepped Newton for the temperature of `Diffusion` blocks (spec §6.8).
    ImplicitDiffusion(ImplicitDiffusionParams),
}

/// One solver of the sequence (spec §6.1): every top-level list whose name contains `Solver`,
/// in deck order.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSpec {
    /// The list's name (`Solver`, `Solver1`, …).
    pub name: String,
    /// `Initial Time`.
    pub initial_time: f64,
    /// `Final Time`.
    pub final_time: f64,
    /// What it runs.
    pub kind: SolverKind,
    /// `Verbose`.
    pub verbose: bool,
}

impl SolverSpec {
    /// The time step it takes, for the run's summary line: Δt of `Verlet` and `Implicit`, the
    /// first load step of the quasi-static solvers (whose `Time Steps` may be uneven).
    pub fn time_step(&self) -> String {
        let first = |t: &[f64]| t.get(1).map_or(0.0, |b| b - t[0]);
        match &self.kind {
            SolverKind::Verlet { dt, .. } => format!("Verlet dt = {dt:e}"),
            SolverKind::Implicit(p) => format!("Implicit dt = {:e}", p.dt),
            SolverKind::QuasiStatic(p) => format!("QuasiStatic load step {:e}", first(&p.times)),
            SolverKind::NoxQuasiStatic(p) => {
                format!("NOXQuasiStatic load step {:e}", first(&p.times))
            }
            SolverKind::ImplicitDiffusion(p) => {
                format!("ImplicitDiffusion load step {:e}", first(&p.times))
            }
        }
    }

    /// Steps (or load steps) it takes.
    pub fn steps(&self) -> u64 {
        match &self.kind {
            SolverKind::Verlet { steps, .. } => *steps,
            SolverKind::QuasiStatic(p) => p.times.len().saturating_sub(1) as u64,
            SolverKind::Implicit(p) => p.steps,
            SolverKind::NoxQuasiStatic(p) => p.times.len().saturating_sub(1) as u64,
            SolverKind::ImplicitDiffusion(p) => p.times.len().saturating_sub(1) as u64,
        }
    }
}

const SOLVER_KEYS: &[&str] = &[
    "Verbose",
    "Initial Time",
    "Final Time",
    "Verlet",
    "QuasiStatic",
    "NOXQuasiStatic",
    "Implicit",
    "ImplicitDiffusion",
    "Peridigm Preconditioner",
    "Disable Heuristics",
    "Initialize Predictor From Previous Solver",
    "Jacobian Diagnostics",
    "Solve For Displacement",
    "Solve For Temperature",
    "Solve For Concentration",
    "Solve For Pressure",
];

fn solver_spec(
    solver: &ParamList,
    critical: (f64, usize),
    notes: &mut Vec<String>,
) -> Result<SolverSpec, DeckError> {
    let kinds: Vec<&str> = PERIDIGM_SOLVERS
        .iter()
        .copied()
        .filter(|k| solver.contains(k))
        .collect();
    // Peridigm's `execute` picks the first of Verlet, QuasiStatic, NOXQuasiStatic, Implicit,
    // ImplicitDiffusion that the list holds (an if/else chain in Peridigm.cpp) and never reads
    // the others: so does this build, and says so.
    for ignored in kinds.iter().skip(1) {
        notes.push(format!(
            "warning: {}: `{}` holds both `{first}` and `{ignored}`; as in Peridigm only \
             `{first}` runs and `{ignored}` is never read; put each solver in its own Solver \
             list (`Solver1`, `Solver2`, …) to run them in sequence",
            solver.span_of(ignored),
            solver.name,
            first = kinds[0],
        ));
    }
    let Some(kind) = kinds.first().copied() else {
        return Err(DeckError::invalid(
            &solver.span,
            &solver.name,
            format!(
                "a solver list needs one sublist naming its type: {}",
                PERIDIGM_SOLVERS.join(", ")
            ),
        ));
    };
    solver.check_keys(SOLVER_KEYS)?;
    if solver.contains("Jacobian Diagnostics") {
        return Err(DeckError::unsupported(
            solver.span_of("Jacobian Diagnostics"),
            "Jacobian Diagnostics",
            "not implemented",
        ));
    }
    let peridigm_preconditioner = solver.choice(
        "Peridigm Preconditioner",
        "Peridigm preconditioner",
        &["Full Tangent", "Block 3x3", "None"],
    )?;
    if solver.contains("Peridigm Preconditioner") && kind != "NOXQuasiStatic" {
        return Err(DeckError::unsupported(
            solver.span_of("Peridigm Preconditioner"),
            "Peridigm Preconditioner",
            "acts only on the NOXQuasiStatic solver",
        ));
    }
    // ImplicitDiffusion's layout (temperature only) is checked with the whole sequence
    // (`implicit_diffusion_deck::check_sequence`).
    if solver.bool("Solve For Displacement")? == Some(false) && kind != "ImplicitDiffusion" {
        return Err(DeckError::unsupported(
            solver.span_of("Solve For Displacement"),
            "Solve For Displacement",
            "only displacement degrees of freedom are implemented",
        ));
    }
    for key in [
        "Solve For Temperature",
        "Solve For Concentration",
        "Solve For Pressure",
    ] {
        if solver.bool(key)? == Some(true)
            && !(kind == "ImplicitDiffusion" && key == "Solve For Temperature")
        {
            return Err(DeckError::unsupported(
                solver.span_of(key),
                key,
                "only displacement degrees of freedom are implemented",
            ));
        }
    }
    let verbose = solver.bool("Verbose")?.unwrap_or(false);
    let switches = SolverSwitches {
        disable_heuristics: solver.bool("Disable Heuristics")?.unwrap_or(false),
        initialize_predictor: solver
            .bool("Initialize Predictor From Previous Solver")?
            .unwrap_or(false),
    };
    for key in [
        "Disable Heuristics",
        "Initialize Predictor From Previous Solver",
    ] {
        if solver.contains(key) && !matches!(kind, "QuasiStatic" | "NOXQuasiStatic") {
            return Err(DeckError::unsupported(
                solver.span_of(key),
                key,
                "acts only on the QuasiStatic and NOXQuasiStatic solvers",
            ));
        }
    }
    // QuasiStatic and NOXQuasiStatic run from the first to the last load-step time, which
    // `Time Steps` gives without `Initial Time` or `Final Time` (Users Guide §3.9.4).
    let load_step_times =
        match kind {
            "QuasiStatic" | "NOXQuasiStatic" | "ImplicitDiffusion" => Some(
                implicit::load_step_times(solver, solver.req_sublist(kind)?, notes)?,
            ),
            _ => None,
        };
    let (t0, tf) = match (&load_step_times, kind) {
        (Some(times), _) => (times[0], times[times.len() - 1]),
        (None, "Verlet") => (
            solver.f64("Initial Time")?.unwrap_or(0.0),
            solver.f64("Final Time")?.unwrap_or(1.0),
        ),
        (None, _) => (
            solver.f64("Initial Time")?.unwrap_or(0.0),
            solver.req_f64("Final Time")?,
        ),
    };
    if !(t0.is_finite() && tf.is_finite() && tf >= t0) {
        return Err(DeckError::invalid(
            solver.span_of("Final Time"),
            "Final Time",
            format!(
                "must be finite and not before the Initial Time ({t0}), found {tf}: Peridigm \
                 would run it without a word, Verlet taking floor((Final - Initial)/dt) < 0, \
                 that is no steps, and QuasiStatic stepping time backwards, so the deck almost \
                 certainly has the two times swapped"
            ),
        ));
    }
    let kind = match kind {
        "Verlet" => {
            let settings = VerletSettings::from_deck(solver.req_sublist("Verlet")?, notes)?;
            let dt = settings.time_step(critical.0);
            let steps = ((tf - t0) / dt).floor();
            if !(dt.is_finite() && dt > 0.0) || steps > i32::MAX as f64 {
                return Err(DeckError::invalid(
                    solver.span_of("Verlet"),
                    "Verlet",
                    format!(
                        "the time step {dt:e} gives {steps:e} steps to reach {tf}; give a \"Fixed dt\" (the points may have no bonds, so no stable time step exists)"
                    ),
                ));
            }
            SolverKind::Verlet {
                dt,
                steps: steps as u64,
                numerical_damping: settings.numerical_damping,
                adaptive: settings.adaptive.map(|a| a.resolve(dt)),
            }
        }
        "QuasiStatic" => {
            let (params, more) = implicit::quasi_static(
                solver.req_sublist("QuasiStatic")?,
                load_step_times.unwrap_or_default(),
                switches,
            )?;
            notes.extend(more);
            if let Some(switch) = params.adaptive.and_then(|a| a.switch_to_verlet) {
                // The explicit run after a switch goes at most from t₀ to the last load time.
                let dt = switch.time_step(critical.0);
                let span = params.times.last().map_or(0.0, |t| t - t0);
                let steps = (span / dt).floor();
                if !(dt.is_finite() && dt > 0.0) || steps > i32::MAX as f64 {
                    return Err(DeckError::invalid(
                        solver.span_of("QuasiStatic"),
                        "Switch to Verlet",
                        format!(
                            "its time step {dt:e} gives up to {steps:e} explicit steps; give a \
                             \"Fixed dt\" (the points may have no bonds, so no stable time step \
                             exists)"
                        ),
                    ));
                }
            }
            SolverKind::QuasiStatic(params)
        }
        "NOXQuasiStatic" => SolverKind::NoxQuasiStatic(nox_deck::nox_quasi_static(
            solver.req_sublist("NOXQuasiStatic")?,
            load_step_times.unwrap_or_default(),
            switches,
            peridigm_preconditioner,
            notes,
        )?),
        "Implicit" => {
            SolverKind::Implicit(implicit::implicit(solver.req_sublist("Implicit")?, t0, tf)?)
        }
        "ImplicitDiffusion" => {
            SolverKind::ImplicitDiffusion(super::implicit_diffusion_deck::params(
                solver.req_sublist("ImplicitDiffusion")?,
                load_step_times.unwrap_or_default(),
            )?)
        }
        other => {
            return Err(DeckError::unsupported(
                solver.span_of(other),
                other,
                "not implemented; this build has Verlet, QuasiStatic, NOXQuasiStatic and Implicit",
            ));
        }
    };
    Ok(SolverSpec {
        name: solver.name.clone(),
        initial_time: t0,
        final_time: tf,
        kind,
        verbose,
    })
}

/// Peridigm's critical step estimate of a model with an `Elastic` block of one layer of
/// points, for [`layer_step_warnings`]; `None` for every other model. Taken from the model
/// before its bond arrays move into the world.
pub(super) fn layer_critical_step(model: &Model) -> Option<f64> {
    crate::world::hints::has_lps_layer(model)
        .then(|| critical_time_step(&model.points, &model.bonds, &model.blocks).0)
}

/// The start-up warnings of the `Verlet` solvers whose step exceeds the stable step of the
/// model's own stiffness, for models with an `Elastic` block of one layer of points
/// (`crate::world::hints::layer_step_warning`); computed on the built `world`, once.
/// `critical` is [`layer_critical_step`] of the model.
pub(super) fn layer_step_warnings(
    deck: &ParamList,
    critical: Option<f64>,
    world: &mut bevy_ecs::world::World,
    solvers: &[SolverSpec],
) -> Vec<String> {
    let Some(critical) = critical else {
        return Vec::new();
    };
    let mut bound: Option<Option<f64>> = None;
    let mut out = Vec::new();
    let lists = deck.sublists().filter(|l| l.name.contains("Solver"));
    for (l, spec) in lists.zip(solvers) {
        let (SolverKind::Verlet { dt, .. }, Ok(Some(verlet))) = (&spec.kind, l.sublist("Verlet"))
        else {
            continue;
        };
        let bound = *bound
            .get_or_insert_with(|| systems::solver::critical_time_step::spectral_time_step(world));
        out.extend(bound.and_then(|b| {
            crate::world::hints::layer_step_warning(
                *dt,
                b,
                critical,
                l.span_of("Verlet"),
                verlet.contains("Fixed dt"),
            )
        }));
    }
    out
}

/// The solver sequence and the summary plan of its first solver; `warnings` gets the start-up
/// warnings about the model and the steps (`crate::world::hints`).
pub(super) fn solver_plans(
    deck: &ParamList,
    model: &Model,
    notes: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> Result<(Vec<SolverSpec>, SolverPlan), DeckError> {
    let lists: Vec<&ParamList> = deck
        .sublists()
        .filter(|l| l.name.contains("Solver"))
        .collect();
    if lists.is_empty() {
        return Err(DeckError::MissingKey {
            span: deck.span.clone(),
            key: "Solver".into(),
            list_path: deck.path.clone(),
        });
    }
    let critical = critical_time_step(&model.points, &model.bonds, &model.blocks);
    let mut specs = Vec::with_capacity(lists.len());
    let interface_aware = model
        .damage
        .0
        .iter()
        .any(|d| matches!(d, systems::damage::DamageModel::InterfaceAware(_)));
    for l in &lists {
        let mut spec = solver_spec(l, critical, notes)?;
        if let SolverKind::Verlet {
            adaptive: Some(plan),
            ..
        } = &mut spec.kind
        {
            super::adaptive_verlet::complete(deck, model, l, plan, warnings);
        }
        if let (SolverKind::Verlet { dt, .. }, Ok(Some(verlet))) = (&spec.kind, l.sublist("Verlet"))
        {
            warnings.extend(crate::world::hints::planar_step_warning(
                model,
                *dt,
                critical.0,
                l.span_of("Verlet"),
                verlet.contains("Fixed dt"),
            ));
        }
        // Verlet and QuasiStatic hold the points Interface Aware disconnects
        // (`RANK_DEFICIENT_NODES`); the other two solvers do not constrain them yet.
        if interface_aware
            && matches!(
                spec.kind,
                SolverKind::Implicit(_) | SolverKind::NoxQuasiStatic(_)
            )
        {
            return Err(DeckError::unsupported(
                &l.span,
                "Damage Model: Interface Aware with NOXQuasiStatic or Implicit",
                "the points it disconnects (RANK_DEFICIENT_NODES) are held by Verlet and QuasiStatic only; use one of those",
            ));
        }
        if let Some(loader) = &model.data_loader {
            check_data_loader_solver(deck, loader, l, &spec)?;
        }
        super::multiphysics_deck::check_solver(model, l, &spec)?;
        specs.push(spec);
    }
    super::implicit_diffusion_deck::check_sequence(&lists, &specs, model)?;
    let first = &specs[0];
    let (dt, numerical_damping) = match &first.kind {
        SolverKind::Verlet {
            dt,
            numerical_damping,
            ..
        } => (*dt, *numerical_damping),
        SolverKind::QuasiStatic(p) => (p.times.get(1).map_or(0.0, |t| t - p.times[0]), 0.0),
        SolverKind::Implicit(p) => (p.dt, 0.0),
        SolverKind::NoxQuasiStatic(p) => (p.times.get(1).map_or(0.0, |t| t - p.times[0]), 0.0),
        SolverKind::ImplicitDiffusion(p) => (p.times.get(1).map_or(0.0, |t| t - p.times[0]), 0.0),
    };
    let plan = SolverPlan {
        initial_time: first.initial_time,
        final_time: specs.last().map_or(first.final_time, |s| s.final_time),
        dt,
        steps: specs.iter().map(SolverSpec::steps).sum(),
        numerical_damping,
        critical_dt: critical,
    };
    Ok((specs, plan))
}

/// A `Data Loader` with solver `spec` (list `l`): Peridigm loads the field in its explicit
/// solver (`Peridigm::executeExplicit`) at every step's time, and stops when a time is outside
/// the file's (`DataLoader::loadDataFromFile`).
fn check_data_loader_solver(
    deck: &ParamList,
    loader: &crate::world::data_loader::DataLoader,
    l: &ParamList,
    spec: &SolverSpec,
) -> Result<(), DeckError> {
    let list = deck.req_sublist("Data Loader")?;
    if !matches!(spec.kind, SolverKind::Verlet { .. }) {
        return Err(DeckError::unsupported(
            &l.span,
            "Data Loader with an implicit or quasi-static solver",
            "Peridigm's data loader is called by its explicit (Verlet) solver; use Verlet",
        ));
    }
    let (first, last) = (loader.times[0], loader.times[loader.times.len() - 1]);
    if spec.initial_time < first || spec.final_time > last {
        return Err(DeckError::invalid(
            list.span_of("File Name"),
            "File Name",
            format!(
                "{} stores times {first:?} to {last:?}, but {} runs from {:?} to {:?}; Peridigm stops (\"requested time is outside the range of times in the data file\")",
                loader.path.display(),
                spec.name,
                spec.initial_time,
                spec.final_time
            ),
        ));
    }
    Ok(())
}

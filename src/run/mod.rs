//! The run: a bevy_ecs world built from the model, the solver sequence, and the outputs.
//!
//! Solver lists are every top-level list whose name contains `Solver`, in deck order (spec
//! §6.1). This build runs one `Verlet` solver.
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondForces};
use components::point::{BlockIndex, Kinematics, PointId, ReferencePosition, Volume};
use components::time::SimTime;
use systems::bc::body_force::set_body_force;
use systems::bc::initial_conditions::apply_initial_conditions;
use systems::damage::PointDamage;
use systems::material::elastic::LpsState;
use systems::schedule::{self, Initialize, ModelEvaluation, VerletStep};
use systems::solver::PERIDIGM_SOLVERS;
use systems::solver::critical_time_step::critical_time_step;
use systems::solver::verlet::VerletParams;
use systems::status::RunStatus;

use crate::Error;
use crate::deck::{DeckError, ParamList};
use crate::output::exodus::ExodusOutput;
use crate::output::{OutputSettings, output_settings};
use crate::world::{Model, NodeSet, build_model};

pub mod verlet;

use verlet::VerletSettings;

/// Top-level keys of a deck (spec §11 and the Users Guide); lists named `…Solver…` and
/// `…Output…` are matched by substring, as Peridigm does.
const TOP_KEYS: &[&str] = &[
    "Verbose",
    "Discretization",
    "Materials",
    "Damage Models",
    "Blocks",
    "Boundary Conditions",
    "Contact",
    "Compute Class Parameters",
    "Restart",
    "Solver",
    "Output",
];

/// The settings of the one solver this build runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverPlan {
    /// `Initial Time` t₀.
    pub initial_time: f64,
    /// `Final Time` t_f.
    pub final_time: f64,
    /// Δt.
    pub dt: f64,
    /// N = ⌊(t_f − t₀)/Δt⌋.
    pub steps: u64,
    /// Numerical damping.
    pub numerical_damping: f64,
    /// The critical time step estimate and the point that sets it.
    pub critical_dt: (f64, usize),
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Number of points.
    pub points: usize,
    /// Number of (directed) bonds.
    pub bonds: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the time loop and output.
    pub wall: Duration,
    /// Files written, with their frame counts.
    pub outputs: Vec<(PathBuf, usize)>,
}

/// Progress of a running solver.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Steps done.
    pub step: u64,
    /// Steps in total.
    pub steps: u64,
    /// Simulation time reached.
    pub time: f64,
}

/// A prepared run.
pub struct Simulation {
    world: World,
    plan: SolverPlan,
    outputs: Vec<OutputSettings>,
    node_sets: Vec<NodeSet>,
    on_warning: Box<dyn FnMut(&str)>,
}

fn check_top_keys(deck: &ParamList) -> Result<(), DeckError> {
    for entry in deck.entries() {
        let n = &entry.name;
        if n.contains("Solver") || n.contains("Output") {
            continue;
        }
        if !TOP_KEYS.iter().any(|k| k.eq_ignore_ascii_case(n)) {
            return Err(DeckError::UnknownKey {
                span: entry.span.clone(),
                key: n.clone(),
                list_path: deck.path.clone(),
                suggestion: crate::deck::suggest(n, TOP_KEYS.iter().copied()).map(str::to_string),
                valid: TOP_KEYS.iter().map(|k| k.to_string()).collect(),
            });
        }
    }
    for key in ["Compute Class Parameters", "Restart"] {
        if deck.contains(key) {
            let issue = 5;
            return Err(DeckError::unsupported(
                deck.span_of(key),
                key,
                format!("not yet implemented (issue {issue})"),
            ));
        }
    }
    deck.bool("Verbose")?;
    Ok(())
}

fn solver_plan(deck: &ParamList, model: &Model) -> Result<SolverPlan, DeckError> {
    let solvers: Vec<&ParamList> = deck
        .sublists()
        .filter(|l| l.name.contains("Solver"))
        .collect();
    let Some(solver) = solvers.first() else {
        return Err(DeckError::MissingKey {
            span: deck.span.clone(),
            key: "Solver".into(),
            list_path: deck.path.clone(),
        });
    };
    if solvers.len() > 1 {
        return Err(DeckError::unsupported(
            &solvers[1].span,
            &solvers[1].name,
            "solver sequences are not yet implemented (issue 6)",
        ));
    }
    let kinds: Vec<&str> = PERIDIGM_SOLVERS
        .iter()
        .copied()
        .filter(|k| solver.contains(k))
        .collect();
    if kinds.len() > 1 {
        return Err(DeckError::invalid(
            solver.span_of(kinds[1]),
            kinds[1],
            format!(
                "a solver list holds one solver type, but `{}` holds {}; put each in its own Solver list",
                solver.name,
                kinds.join(" and ")
            ),
        ));
    }
    let kind = kinds.first().copied();
    let Some(kind) = kind else {
        return Err(DeckError::invalid(
            &solver.span,
            &solver.name,
            format!(
                "a solver list needs one sublist naming its type: {}",
                PERIDIGM_SOLVERS.join(", ")
            ),
        ));
    };
    if kind != "Verlet" {
        return Err(DeckError::unsupported(
            solver.span_of(kind),
            kind,
            "not yet implemented (issue 6); this build has Verlet",
        ));
    }
    let solver_keys: &[&str] = &[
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
    solver.check_keys(solver_keys)?;
    for key in &solver_keys[8..] {
        if solver.contains(key) {
            return Err(DeckError::unsupported(
                solver.span_of(key),
                key,
                "an implicit-solver option, not yet implemented (issue 6)",
            ));
        }
    }
    solver.bool("Verbose")?;
    let t0 = solver.f64("Initial Time")?.unwrap_or(0.0);
    let tf = solver.f64("Final Time")?.unwrap_or(1.0);
    if !(t0.is_finite() && tf.is_finite() && tf >= t0) {
        return Err(DeckError::invalid(
            solver.span_of("Final Time"),
            "Final Time",
            format!("must be finite and not before the Initial Time ({t0}), found {tf}"),
        ));
    }
    let settings = VerletSettings::from_deck(solver.req_sublist("Verlet")?)?;
    let critical = critical_time_step(&model.points, &model.bonds, &model.blocks);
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
    Ok(SolverPlan {
        initial_time: t0,
        final_time: tf,
        dt,
        steps: steps as u64,
        numerical_damping: settings.numerical_damping,
        critical_dt: critical,
    })
}

impl Simulation {
    /// Reads and validates everything in the deck, and builds the world.
    ///
    /// # Errors
    /// Any deck or mesh problem.
    pub fn prepare(deck: &ParamList, base: &Path, out_dir: &Path) -> Result<Self, Error> {
        check_top_keys(deck)?;
        let model = build_model(deck, base)?;
        let plan = solver_plan(deck, &model)?;
        let outputs = output_settings(deck, out_dir)?;
        Ok(Simulation {
            world: world_of(&model, &plan),
            plan,
            outputs,
            node_sets: model.node_sets,
            on_warning: Box::new(|_| {}),
        })
    }

    /// Where warnings found during the run go (by default nowhere); e.g. a closure printing to
    /// standard error.
    pub fn set_warning_handler(&mut self, handler: impl FnMut(&str) + 'static) {
        self.on_warning = Box::new(handler);
    }

    fn report_warnings(&mut self) {
        let warnings = std::mem::take(&mut self.world.resource_mut::<RunStatus>().warnings);
        for w in &warnings {
            (self.on_warning)(w);
        }
    }

    /// The solver settings.
    pub fn plan(&self) -> &SolverPlan {
        &self.plan
    }

    /// The ECS world (for tests and tools).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Mutable access to the ECS world (for tests and tools).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Runs the solver and writes the outputs. `progress` is called after every step.
    ///
    /// # Errors
    /// An output file cannot be written, or a force becomes NaN/Inf (the frames written so far
    /// stay readable).
    pub fn run(&mut self, progress: &mut dyn FnMut(Progress)) -> Result<RunSummary, Error> {
        let start = Instant::now();
        let mut outputs = self
            .outputs
            .iter()
            .cloned()
            .map(|s| ExodusOutput::setup(s, &self.world, &self.node_sets))
            .collect::<Result<Vec<_>, _>>()?;
        let plan = self.plan;
        self.initialize_verlet();
        self.check_status()?;
        for o in &mut outputs {
            o.write(&self.world, plan.initial_time)?;
        }
        for n in 0..plan.steps {
            let t_prev = plan.initial_time + n as f64 * plan.dt;
            let t = plan.initial_time + (n + 1) as f64 * plan.dt;
            *self.world.resource_mut::<SimTime>() = SimTime {
                t,
                t_prev,
                dt: plan.dt,
                step: n + 1,
            };
            self.world.run_schedule(VerletStep);
            self.report_warnings();
            if let Err(e) = self.check_status() {
                for o in outputs {
                    o.finish()?;
                }
                return Err(e);
            }
            for o in &mut outputs {
                o.write(&self.world, t)?;
            }
            progress(Progress {
                step: n + 1,
                steps: plan.steps,
                time: t,
            });
        }
        let written = outputs
            .iter()
            .map(|o| (o.path().to_path_buf(), o.frames()))
            .collect();
        for o in outputs {
            o.finish()?;
        }
        Ok(RunSummary {
            points: self.world.resource::<components::point::PointData>().len(),
            bonds: self
                .world
                .resource::<components::bonds::BondFamily>()
                .n_bonds(),
            steps: plan.steps,
            wall: start.elapsed(),
            outputs: written,
        })
    }

    /// Verlet initialisation (spec §6.2): model evaluation at t₀, body force b(t₀),
    /// a = (f + b)/ρ.
    fn initialize_verlet(&mut self) {
        let t0 = self.plan.initial_time;
        *self.world.resource_mut::<SimTime>() = SimTime {
            t: t0,
            t_prev: t0,
            dt: self.plan.dt,
            step: 0,
        };
        self.world.run_schedule(ModelEvaluation);
        self.world
            .resource_scope(|world, mut kin: Mut<Kinematics>| {
                let points = world.resource::<components::point::PointData>();
                let bcs = world.resource::<systems::bc::BoundaryConditions>();
                set_body_force(bcs, points, t0, &mut kin.external_force_density);
                for i in 0..points.len() {
                    kin.acceleration[i] =
                        (kin.force_density[i] + kin.external_force_density[i]) / points.density[i];
                }
            });
        let _ = self
            .world
            .run_system_cached(systems::solver::verlet::check_finite);
    }

    fn check_status(&self) -> Result<(), Error> {
        if let Some(nf) = &self.world.resource::<RunStatus>().non_finite {
            let points = self.world.resource::<components::point::PointData>();
            return Err(Error::NonFinite {
                step: nf.step,
                point: points.global_id[nf.point] + 1,
                field: nf.field,
                dt: self.plan.dt,
                critical_dt: self.plan.critical_dt.0,
            });
        }
        Ok(())
    }
}

/// Spawns the point entities, inserts the resources, applies the initial conditions and runs
/// the material initialisation (spec §7.1 order).
fn world_of(model: &Model, plan: &SolverPlan) -> World {
    let mut world = World::new();
    let p = &model.points;
    world.spawn_batch((0..p.len()).map(|i| {
        (
            PointId(i as u32),
            ReferencePosition(p.reference[i]),
            Volume(p.volume[i]),
            BlockIndex(p.block[i]),
        )
    }));
    let mut kin = Kinematics::at_rest(&p.reference);
    apply_initial_conditions(&model.conditions, p, &mut kin);
    let n_bonds = model.bonds.n_bonds();
    world.insert_resource(p.clone());
    world.insert_resource(kin);
    world.insert_resource(model.bonds.clone());
    world.insert_resource(model.influence.clone());
    world.insert_resource(BondDamage::intact(n_bonds));
    world.insert_resource(BondForces {
        t: vec![0.0; n_bonds],
    });
    world.insert_resource(model.blocks.clone());
    world.insert_resource(model.materials.clone());
    world.insert_resource(model.damage.clone());
    world.insert_resource(PointDamage(vec![0.0; p.len()]));
    world.insert_resource(LpsState::default());
    world.insert_resource(model.conditions.clone());
    world.insert_resource(SimTime::default());
    world.insert_resource(VerletParams {
        numerical_damping: plan.numerical_damping,
    });
    world.insert_resource(RunStatus::default());
    world.insert_resource(systems::contact::ContactPairs::default());
    if let Some(c) = &model.contact {
        world.insert_resource(c.clone());
    }
    schedule::add_schedules(&mut world);
    world.run_schedule(Initialize);
    world
}

//! The run: a bevy_ecs world built from the model, the solver sequence, and the outputs.
//!
//! Solver lists are every top-level list whose name contains `Solver`, in deck order (spec
//! §6.1), read by [`solvers`]; the [`Simulation`] runs them one after another (Verlet,
//! QuasiStatic, NOXQuasiStatic, Implicit), carrying the state over. With `Restart`, a run that
//! starts at the time of a saved state continues from it (see [`crate::restart`]).
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondFamily, BondForces};
use components::point::{BlockIndex, Kinematics, PointId, ReferencePosition, Volume};
use components::time::SimTime;
use systems::bc::body_force::set_body_force;
use systems::bc::initial_conditions::apply_initial_conditions;
use systems::bc::values::ConditionValues;
use systems::damage::PointDamage;
use systems::material::elastic::LpsState;
pub use systems::material::pair_force::compact::{self, Layout};
use systems::material::pair_force::{PairForceEvaluation, PairForcePlan, takes_pair_forces};
use systems::schedule::{self, Initialize, ModelEvaluation, VerletStep};
use systems::solver::NonlinearSolverIterations;
use systems::solver::implicit::{self as implicit_solver, ImplicitParams};
use systems::solver::implicit_diffusion;
use systems::solver::newton;
use systems::solver::nox_quasi_static::{self, NoxParams};
use systems::solver::quasi_static::{self, Finish, QuasiStaticParams, SwitchToVerlet};
use systems::solver::verlet::VerletParams;
use systems::status::RunStatus;

use crate::Error;
use crate::deck::{DeckError, ParamList};
use crate::output::exodus::{ExodusOutput, Start};
use crate::output::interfaces::InterfaceStream;
use crate::output::rerun::{RerunSettings, RerunSinks, rerun_settings};
use crate::output::{ComputeClasses, OutputSettings, output_settings};
use crate::restart::{self, RestartSettings, RestartState};
use crate::world::{Model, NodeSet, build_model};

pub mod adaptive_verlet;
pub mod breakdown;
mod distributed;
pub mod implicit;
mod implicit_diffusion_deck;
mod multiphysics_deck;
pub mod nox_deck;
mod sinks;
mod solver_path;
mod solvers;
pub mod stop;
pub mod verlet;

use sinks::{RerunStart, Sinks};
pub use solvers::{SolverKind, SolverSpec};
use solvers::{layer_step_warnings, solver_plans};

use stop::{StepMonitor, StopRequest, Trouble};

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
    "Rerun",
    "Data Loader",
    // Read by `world::multiphysics` (exit 2 or 3, as Peridigm decides).
    "Multiphysics",
    "Enable Bond-Associated Hypoelastic Model",
    crate::world::rkpm::KERNELS_KEY,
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
    /// The restart directory written at the end, if any.
    pub restart: Option<PathBuf>,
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
    /// For implicit and quasi-static steps: Newton iterations, final residual and tolerance.
    pub newton: Option<NewtonProgress>,
    /// Whether the solver list asks for `Verbose` output.
    pub verbose: bool,
}

/// How the Newton iterations of one implicit or quasi-static step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonProgress {
    /// Iterations (linear solves or predictor steps) done.
    pub iterations: u32,
    /// The final residual measure.
    pub residual: f64,
    /// The tolerance it was compared with.
    pub tolerance: f64,
    /// QuasiStatic only: where the step's time went.
    pub work: Option<StepWork>,
}

/// Where the time of one QuasiStatic load step went (printed with `Verbose`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepWork {
    /// Tangent assembly.
    pub assembly: Duration,
    /// Linear solves (preconditioner set-up included).
    pub solve: Duration,
    /// Model evaluations (line-search trials included), and their time.
    pub evaluations: (u32, Duration),
    /// Linear solves, their CG iterations, and the preconditioner set-up time.
    pub linear: systems::solver::block_sgs::LinearWork,
    /// Writing the step's output.
    pub output: Duration,
}

impl NewtonProgress {
    fn of_quasi_static(r: &quasi_static::StepReport) -> Self {
        NewtonProgress {
            iterations: r.iterations,
            residual: r.residual,
            tolerance: r.tolerance,
            work: Some(StepWork {
                assembly: r.assembly_time,
                solve: r.solve_time,
                evaluations: (r.evaluations, r.evaluation_time),
                linear: r.linear,
                output: Duration::ZERO,
            }),
        }
    }

    fn of_implicit(r: &implicit_solver::StepReport, tolerance: f64) -> Self {
        NewtonProgress {
            iterations: r.iterations,
            residual: r.residual,
            tolerance,
            work: None,
        }
    }

    fn of_nox(r: &nox_quasi_static::StepReport) -> Self {
        NewtonProgress {
            iterations: r.iterations,
            residual: r.residual,
            tolerance: r.tolerance,
            work: None,
        }
    }

    fn of_diffusion(r: &implicit_diffusion::StepReport) -> Self {
        NewtonProgress {
            iterations: r.iterations,
            residual: r.residual,
            tolerance: r.tolerance,
            work: None,
        }
    }
}

/// The note for an output that a resumed run writes anew instead of continuing it.
fn recreated_note(path: &Path, started: &Start) -> Option<String> {
    match started {
        Start::Recreated(why) => Some(format!(
            "{} is written anew rather than continued: {why}",
            path.display()
        )),
        _ => None,
    }
}

/// Step k of the run is at `origin + k·dt`; a fresh run has `origin` = Initial Time and
/// `offset` 0, a resumed one continues the timeline of the run it resumes (same values of t
/// to the last bit when Δt is unchanged).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Timeline {
    origin: f64,
    offset: u64,
}

impl Timeline {
    fn time(&self, k: u64, dt: f64) -> f64 {
        self.origin + (self.offset + k) as f64 * dt
    }
}

/// Restart writing of a run.
struct RestartPlan {
    settings: RestartSettings,
    model_hash: [u8; 32],
    out_dir: PathBuf,
}

/// A prepared run.
pub struct Simulation {
    world: World,
    plan: SolverPlan,
    solvers: Vec<SolverSpec>,
    outputs: Vec<OutputSettings>,
    node_sets: Vec<NodeSet>,
    computes: Arc<ComputeClasses>,
    timeline: Timeline,
    restart: Option<RestartPlan>,
    resume: Option<RestartState>,
    notes: Vec<String>,
    /// Suspicious input that Peridigm accepts (`file:line:col: …`), found while preparing.
    warnings: Vec<String>,
    on_warning: Box<dyn FnMut(&str)>,
    stop: StopRequest,
    /// Whether a finding of the after-step heuristics ends the run (`--stop-on-instability`)
    /// instead of one warning (see [`stop`]).
    stop_on_instability: bool,
    /// Whether the heuristics' one warning has been given (they are off after it).
    instability_warned: bool,
    rerun: RerunSettings,
    deck_source: Option<(String, String)>,
    /// The rank's share of a distributed run (`distributed`); `None` in one process.
    dist: Option<distributed::Distributed>,
    /// Write the run's last step to every output whose `Output Frequency` skips it.
    write_last: bool,
    /// `Construct Interfaces`: the faces and the file they go to (`Interfaces.e` beside the
    /// outputs, the name Peridigm's `InterfaceData::InitializeExodusOutput` gives it).
    interfaces: Option<(
        Arc<crate::world::discretization::interfaces::Interfaces>,
        PathBuf,
    )>,
}

/// A note for every output whose `Output Frequency` skips the run's last step, so that the final
/// state is not in its file. Peridigm writes the `counter`-th call's frame only when
/// (counter − 1) mod f = 0 (`src/io/Peridigm_OutputManager_ExodusII.cpp`, spec §10.4); every
/// solver's initial state and every step is one call, so the last call is number
/// solvers + steps (counted from the run's very start, a restart's earlier steps included).
pub(crate) fn unwritten_last_frame_notes(
    outputs: &[OutputSettings],
    solvers: usize,
    steps_done: u64,
    plan: &SolverPlan,
) -> Vec<String> {
    let steps = steps_done + plan.steps;
    let last = solvers as i64 + steps as i64;
    outputs
        .iter()
        .filter(|o| {
            o.frequency > 0 && last >= o.initial_step && last <= o.final_step + 1 && !o.writes(last)
        })
        .map(|o| {
            let behind = (last - 1) % o.frequency;
            format!(
                "`{}` ({}): `Output Frequency: {}` does not divide the run's {steps} steps, so its \
                 last frame is {behind} step{} before the end and the final state is not written \
                 (as in Peridigm); `--write-last-frame` writes it too",
                o.list_name,
                o.path.display(),
                o.frequency,
                if behind == 1 { "" } else { "s" },
            )
        })
        .collect()
}

fn check_top_keys(deck: &ParamList) -> Result<(), DeckError> {
    for entry in deck.entries() {
        let n = &entry.name;
        if n.contains("Solver") || n.contains("Output") {
            continue;
        }
        // As in every list: a near miss is an error, anything else a warning.
        deck.check_entry(entry, TOP_KEYS)?;
    }
    deck.bool("Verbose")?;
    Ok(())
}

/// What every converged step of an implicit or quasi-static solver does: its frame to the
/// sinks (ending the run if a stop was requested), then its progress line.
struct SolverSteps<'a> {
    sinks: &'a mut Sinks,
    stop: StopRequest,
    progress: &'a mut dyn FnMut(Progress),
    /// Steps of the whole sequence before this solver.
    done: u64,
    /// Steps of the whole sequence.
    total: u64,
    verbose: bool,
}

impl SolverSteps<'_> {
    fn converged(
        &mut self,
        world: &World,
        step: u64,
        time: f64,
        mut newton: NewtonProgress,
    ) -> Result<(), Error> {
        let step = self.done + step;
        let start = std::time::Instant::now();
        self.sinks
            .solver_step(world, time, &self.stop, step, self.total)?;
        if let Some(w) = &mut newton.work {
            w.output = start.elapsed();
        }
        (self.progress)(Progress {
            step,
            steps: self.total,
            time,
            newton: Some(newton),
            verbose: self.verbose,
        });
        Ok(())
    }
}

impl Simulation {
    /// Reads and validates everything in the deck, and builds the world.
    ///
    /// # Errors
    /// Any deck or mesh problem.
    pub fn prepare(deck: &ParamList, base: &Path, out_dir: &Path) -> Result<Self, Error> {
        // Only this deck's ignored entries (an earlier deck read on this thread may have left
        // some).
        crate::deck::take_ignored_entry_warnings();
        check_top_keys(deck)?;
        let mut model = build_model(deck, base)?;
        let mut notes = model.notes.clone();
        let mut warnings = model.warnings.clone();
        warnings.extend(crate::world::hints::model_warnings(deck, &model));
        let (solvers, plan) = solver_plans(deck, &model, &mut notes, &mut warnings)?;
        let critical = solvers::layer_critical_step(&model);
        let mut world = world_taking_bonds(&mut model, &plan);
        warnings.extend(layer_step_warnings(deck, critical, &mut world, &solvers));
        let computes = Arc::new(ComputeClasses::from_deck(deck, &world, &model.node_sets)?);
        let outputs = output_settings(
            deck,
            out_dir,
            &computes,
            model.data_loader.as_ref().map(|l| l.field),
            &mut warnings,
        )?;
        let rerun = rerun_settings(deck, out_dir, &computes, &model.points, plan.steps)?;
        if !cfg!(feature = "rerun")
            && let Some(list) = deck.sublist("Rerun")?
            && let Some(key) = ["Viewer", "Recording File"]
                .into_iter()
                .find(|k| list.contains(k) && list.bool(k).ok() != Some(Some(false)))
        {
            return Err(DeckError::unsupported(
                list.span_of(key),
                &format!("Rerun: {key}"),
                "this build of peridigm has no rerun support; rebuild with `cargo build --release --features rerun`",
            )
            .into());
        }
        // The restart hash reads the model's bond family, which the world now holds: it is
        // lent back for the call (restoring a state reads no bond family).
        model.bonds = world
            .remove_resource::<BondFamily>()
            .expect("invariant: the world was built with the bond family");
        let resumed = resume_plan(
            deck,
            &model,
            &solvers,
            &plan,
            out_dir,
            &mut notes,
            |state| restart::restore(&mut world, &state.payload.arrays),
        );
        world.insert_resource(std::mem::take(&mut model.bonds));
        let (restart, resume, timeline) = resumed?;
        notes.extend(unwritten_last_frame_notes(
            &outputs,
            solvers.len(),
            timeline.offset,
            &plan,
        ));
        // Explicit runs of the models the pair-force path covers take it (see
        // `systems::material::pair_force`); `use_peridigm_order` turns it off.
        if all_explicit(&solvers)
            && model.rkpm.is_none()
            && let Ok(plan) = PairForcePlan::of(&world)
        {
            take_pair_force_path(&mut world, plan);
        }
        if model.rkpm.is_none() {
            solver_path::allow(&mut world, &solvers, None);
        }
        warnings.extend(crate::deck::take_ignored_entry_warnings());
        let sim = Simulation {
            world,
            plan,
            solvers,
            outputs,
            node_sets: model.node_sets,
            computes,
            timeline,
            restart,
            resume,
            notes,
            warnings,
            on_warning: Box::new(|_| {}),
            stop: StopRequest::new(),
            stop_on_instability: false,
            instability_warned: false,
            rerun,
            deck_source: None,
            dist: None,
            write_last: false,
            interfaces: model
                .interfaces
                .clone()
                .map(|i| (i, out_dir.join("Interfaces.e"))),
        };
        // An initial condition that is not finite somewhere is a deck error: stop here.
        sim.check_status()?;
        Ok(sim)
    }

    /// Evaluates forces in Peridigm's order (stored force states, reverse-bond gather, serial
    /// summation order) even where the pair-force path applies: results then reproduce
    /// Peridigm's rounding, at 2–3× the cost of an explicit step (`docs/PERFORMANCE.md`).
    ///
    /// A distributed run chooses in [`Simulation::prepare_distributed`] (its ghost layers
    /// follow the choice); there this does nothing.
    pub fn use_peridigm_order(&mut self) {
        if self.dist.is_some() {
            return;
        }
        self.world
            .remove_resource::<solver_path::PairForcesPerSolver>();
        leave_pair_force_path(&mut self.world);
    }

    /// Runs in `layout` where the model allows it (`--layout`): `PeridigmOrder` as
    /// [`Simulation::use_peridigm_order`]; `PairForce` keeps every per-bond array of the
    /// pair-force path; `Compact` (the default) releases what the path does not read
    /// (`systems::material::pair_force::compact`). A run the pair-force path does not cover
    /// stays in Peridigm's order.
    pub fn use_layout(&mut self, layout: Layout) {
        match layout {
            Layout::PeridigmOrder => self.use_peridigm_order(),
            Layout::PairForce => compact::expand(&mut self.world),
            Layout::Compact => {}
        }
    }

    /// Runs the pair-force path's scalar kernels instead of the lane kernels
    /// (`--scalar-kernels`; `systems::material::pair_force::simd`): each point's sum in family
    /// order, as before the lanes. Nothing off the path.
    pub fn use_scalar_kernels(&mut self) {
        if let Some(mut plan) = self.world.get_resource_mut::<PairForceEvaluation>()
            && let Some(plan) = plan.0.as_mut()
        {
            plan.lanes = None;
        }
    }

    /// The per-bond layout the run takes.
    pub fn layout(&self) -> Layout {
        compact::layout_of(&self.world)
    }

    /// Whether force evaluations take the pair-force path.
    pub fn uses_pair_forces(&self) -> bool {
        takes_pair_forces(&self.world)
    }

    /// Notes for the user: a resumed restart state, or saved states that were not used.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Suspicious input that Peridigm accepts, found while preparing (the deck reader's and the
    /// model's), one `file:line:col: …` line each; the run goes on.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Adds warnings found before [`Simulation::prepare`] (the deck reader's), ahead of its own.
    pub fn add_deck_warnings(&mut self, warnings: Vec<String>) {
        let mine = std::mem::replace(&mut self.warnings, warnings);
        self.warnings.extend(mine);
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

    /// Adds rerun sinks to those of the deck's `Rerun` section (the `--rerun` and
    /// `--rerun-save` flags).
    ///
    /// # Errors
    /// This build has no `rerun` feature.
    pub fn enable_rerun(&mut self, sinks: RerunSinks) -> Result<(), Error> {
        if sinks.any() && !cfg!(feature = "rerun") {
            return Err(Error::NotBuilt {
                what: if sinks.viewer {
                    "--rerun".into()
                } else {
                    "--rerun-save".into()
                },
                feature: "rerun",
            });
        }
        self.rerun.sinks.viewer |= sinks.viewer;
        if sinks.recording.is_some() {
            self.rerun.sinks.recording = sinks.recording;
        }
        self.gather_rerun_fields();
        Ok(())
    }

    /// The rerun settings (deck section and flags).
    pub fn rerun(&self) -> &RerunSettings {
        &self.rerun
    }

    /// The deck's file name and text, logged to rerun as a document.
    pub fn set_deck_source(&mut self, name: String, text: String) {
        self.deck_source = Some((name, text));
    }

    /// Where a request to stop early comes from (the `peridigm` command connects SIGINT and
    /// SIGTERM to it); every solver looks at it after every step or load step (see [`stop`]).
    pub fn set_stop_request(&mut self, stop: StopRequest) {
        self.stop = stop;
    }

    /// Also writes the run's last step to every output whose `Output Frequency` skips it (off
    /// by default: the files then hold exactly Peridigm's frames).
    pub fn write_last_frame(&mut self, on: bool) {
        self.write_last = on;
    }

    /// The time step of every solver of the sequence, for the summary line (e.g. `Verlet dt =
    /// 1.2e-8`).
    pub fn time_steps(&self) -> String {
        let steps: Vec<String> = self.solvers.iter().map(SolverSpec::time_step).collect();
        steps.join(", then ")
    }

    /// Whether a runaway point or kinetic energy growing without load ends the run with exit
    /// code 1 (`true`, the `--stop-on-instability` flag) or only gives one warning and lets the
    /// run go on to its Final Time as Peridigm's would (`false`, the default; see [`stop`]).
    pub fn set_stop_on_instability(&mut self, stop: bool) {
        self.stop_on_instability = stop;
    }

    /// What the heuristics' finding `e` does: `Some(e)` ends the run (under
    /// `--stop-on-instability`), `None` lets it go on after the one warning, which it gives.
    fn instability(&mut self, e: Error) -> Option<Error> {
        if self.stop_on_instability {
            return Some(e);
        }
        if !self.instability_warned {
            self.instability_warned = true;
            if let Some(w) = stop::instability_warning(&e) {
                (self.on_warning)(&w);
            }
        }
        None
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
        // The deck's warnings (`Model::warnings`) first.
        self.report_warnings();
        if self.dist.is_some() {
            return self.run_distributed(progress);
        }
        let start = Instant::now();
        let resume = self.resume.take();
        let mut outputs = Vec::with_capacity(self.outputs.len());
        // Streams continued after a restart skip the initial write: the run that saved the
        // state already made it, so the counter and frames carry on as in one run.
        let mut initial = Vec::with_capacity(self.outputs.len());
        for s in &self.outputs {
            let file = s
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let saved = resume.as_ref().and_then(|r| r.output(&file));
            let (o, started) = ExodusOutput::setup(
                s.clone(),
                Arc::clone(&self.computes),
                &self.world,
                &self.node_sets,
                saved,
            )?;
            self.notes.extend(recreated_note(&s.path, &started));
            initial.push(started != Start::Continued);
            outputs.push(o);
        }
        if let Some((interfaces, path)) = &self.interfaces {
            // Peridigm makes the file with the discretization, so it exists even without an
            // output list; its frames come with the first output's (see `output::interfaces`).
            let stream = InterfaceStream::create(path, Arc::clone(interfaces))?;
            match outputs.first_mut() {
                Some(o) => o.attach_interfaces(stream),
                None => stream.finish()?,
            }
        }
        let plan = self.plan;
        let timeline = self.timeline;
        let mut restart_number = match &self.restart {
            Some(r) => Some(restart::next_number(&r.out_dir)?),
            None => None,
        };
        let mut periodic: Option<PathBuf> = None;
        let mut done: u64 = 0;
        let rerun = RerunStart {
            settings: self.rerun.clone(),
            node_sets: self.node_sets.clone(),
            deck: self.deck_source.clone(),
        };
        let mut sinks = Sinks::new(
            outputs,
            initial,
            Some(rerun),
            Arc::clone(&self.computes),
            timeline.offset,
            plan.steps,
        );
        sinks.write_last = self.write_last;
        let solvers = self.solvers.clone();
        // Adaptive load stepping and `Switch to Verlet` change a QuasiStatic solver's count.
        let planned: u64 = solvers.iter().map(SolverSpec::steps).sum();
        for (index, spec) in solvers.iter().enumerate() {
            // Steps this solver took: its planned count, except where adaptive load
            // stepping changed it.
            let mut taken = spec.steps();
            let result = match &spec.kind {
                SolverKind::Verlet {
                    dt,
                    steps,
                    numerical_damping,
                    adaptive,
                } => {
                    self.world.insert_resource(VerletParams {
                        numerical_damping: *numerical_damping,
                    });
                    solver_path::enter_verlet(&mut self.world);
                    if resume.is_none() || index > 0 {
                        self.initialize_verlet(spec.initial_time, *dt);
                        self.check_status()?;
                    }
                    let timeline = if index == 0 {
                        timeline
                    } else {
                        Timeline {
                            origin: spec.initial_time,
                            offset: 0,
                        }
                    };
                    sinks.initial_frame(&self.world, index, timeline.time(0, *dt))?;
                    let span = spec.final_time - spec.initial_time;
                    adaptive_verlet::install(
                        &mut self.world,
                        adaptive.as_ref(),
                        *dt,
                        span,
                        timeline,
                    );
                    self.run_verlet(
                        *dt,
                        *steps,
                        timeline,
                        &mut sinks,
                        &mut restart_number,
                        &mut periodic,
                        done,
                        progress,
                    )
                    .map(|n| taken = n)
                    .inspect(|_| solver_path::leave_verlet(&mut self.world, &solvers[index + 1..]))
                }
                SolverKind::QuasiStatic(params) => {
                    let previous = newton::take_velocity(&mut self.world);
                    newton::apply_start_conditions(&mut self.world, spec.initial_time);
                    self.check_status()?;
                    sinks.initial_frame(&self.world, index, spec.initial_time)?;
                    match self.run_quasi_static(spec, params, &previous, &mut sinks, done, progress)
                    {
                        Ok(Finish::Completed(n)) => {
                            taken = n;
                            Ok(())
                        }
                        Ok(Finish::SwitchToVerlet {
                            steps,
                            time,
                            final_time,
                            settings,
                        }) => self
                            .switch_to_verlet(
                                index,
                                (time, final_time),
                                settings,
                                &mut sinks,
                                done + steps,
                                progress,
                            )
                            .map(|n| taken = steps + n),
                        Err(e) => Err(e),
                    }
                }
                SolverKind::Implicit(params) => {
                    newton::apply_start_conditions(&mut self.world, spec.initial_time);
                    self.check_status()?;
                    sinks.initial_frame(&self.world, index, spec.initial_time)?;
                    self.run_implicit(spec, params, &mut sinks, done, progress)
                }
                SolverKind::NoxQuasiStatic(params) => {
                    let previous = newton::take_velocity(&mut self.world);
                    newton::apply_start_conditions(&mut self.world, spec.initial_time);
                    self.check_status()?;
                    sinks.initial_frame(&self.world, index, spec.initial_time)?;
                    self.run_nox(spec, params, &previous, &mut sinks, done, progress)
                }
                SolverKind::ImplicitDiffusion(params) => {
                    implicit_diffusion_deck::start(&mut self.world, spec.initial_time);
                    self.check_status()?;
                    sinks.initial_frame(&self.world, index, spec.initial_time)?;
                    self.run_implicit_diffusion(spec, params, &mut sinks, done, progress)
                }
            };
            if let Err(e) = result {
                sinks.finish()?;
                return Err(e);
            }
            done += taken;
        }
        let mut restart_dir = None;
        if let Some(number) = restart_number {
            restart_dir = Some(self.write_restart(number, timeline, plan.steps, &sinks.exodus)?);
            if let Some(old) = periodic {
                std::fs::remove_dir_all(&old)
                    .map_err(|source| restart::RestartError::Io { path: old, source })?;
            }
        }
        let written = sinks.finish()?;
        Ok(RunSummary {
            points: self.world.resource::<components::point::PointData>().len(),
            bonds: self
                .world
                .resource::<components::bonds::BondFamily>()
                .n_bonds(),
            steps: plan.steps - planned.min(plan.steps) + done,
            wall: start.elapsed(),
            outputs: written,
            restart: restart_dir,
        })
    }

    /// The steps of one Verlet solver after its initial write.
    #[expect(
        clippy::too_many_arguments,
        reason = "the loop's state is threaded through explicitly"
    )]
    fn run_verlet(
        &mut self,
        dt: f64,
        steps: u64,
        timeline: Timeline,
        sinks: &mut Sinks,
        restart_number: &mut Option<u32>,
        periodic: &mut Option<PathBuf>,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<u64, Error> {
        let monitor = StepMonitor::new(&self.world);
        // Fixed, or the DLR fork's `Adapt dt` (`adaptive_verlet`): Δt and the step count may
        // change, and an abandoned pass counts no step.
        let mut clock = adaptive_verlet::Clock::new(&self.world, dt, steps, timeline);
        let mut n = 0;
        while clock.more(&self.world, n) {
            let time = clock.begin(&mut self.world, n);
            let (t, dt) = (time.t, time.dt);
            *self.world.resource_mut::<SimTime>() = time;
            self.world.run_schedule(VerletStep);
            self.report_warnings();
            self.check_status()?;
            if clock.abandoned(&self.world) {
                continue;
            }
            clock.replan(&self.world, n + 1, sinks);
            // After the one warning the checks are off for the rest of the run (see `stop`).
            let trouble = if self.instability_warned {
                None
            } else {
                monitor.check(&self.world, dt).and_then(|trouble| {
                    let e = self.trouble_error(trouble, timeline.offset + n + 1, t, dt);
                    self.instability(e)
                })
            };
            let stop = self.stop.requested();
            // A run that ends here keeps this step's frame (see `stop`).
            sinks.step(
                &self.world,
                done + n + 1,
                t,
                trouble.is_some() || stop.is_some(),
            )?;
            if let Some(e) = trouble {
                return Err(e);
            }
            if let Some(signal) = stop {
                let mut restart_dir = None;
                if let Some(number) = *restart_number {
                    restart_dir =
                        Some(self.write_restart(number, timeline, n + 1, &sinks.exodus)?);
                    if let Some(old) = periodic.take() {
                        std::fs::remove_dir_all(&old)
                            .map_err(|source| restart::RestartError::Io { path: old, source })?;
                    }
                }
                return Err(Error::Stopped {
                    signal,
                    step: done + n + 1,
                    steps: self.plan.steps,
                    time: t,
                    restart: restart_dir,
                });
            }
            if let (Some(r), Some(number)) = (&self.restart, restart_number.as_mut())
                && let Some(f) = r.settings.frequency
                && (n + 1) % f == 0
                && n + 1 < clock.steps(&self.world)
            {
                let dir = self.write_restart(*number, timeline, n + 1, &sinks.exodus)?;
                *number += 1;
                // Only the newest periodic state is kept (see `crate::restart`).
                if let Some(old) = periodic.replace(dir) {
                    std::fs::remove_dir_all(&old)
                        .map_err(|source| restart::RestartError::Io { path: old, source })?;
                }
            }
            progress(Progress {
                step: done + n + 1,
                steps: self.plan.steps,
                time: t,
                newton: None,
                verbose: false,
            });
            n += 1;
        }
        clock.finish(&mut self.world);
        Ok(n)
    }

    /// The error for what the after-step check found at `step`, time `t`, step length `dt`.
    fn trouble_error(&self, trouble: Trouble, step: u64, t: f64, dt: f64) -> Error {
        let critical_dt = self.plan.critical_dt.0;
        match trouble {
            Trouble::Runaway {
                point,
                neighbor,
                distance,
                horizon,
            } => {
                let id = &self
                    .world
                    .resource::<components::point::PointData>()
                    .global_id;
                Error::RunawayPoint {
                    step,
                    time: t,
                    point: id[point] + 1,
                    neighbor: id[neighbor] + 1,
                    distance,
                    horizon,
                    dt,
                    critical_dt,
                }
            }
            Trouble::EnergyGrowth { kinetic, initial } => Error::Unstable {
                step,
                time: t,
                kinetic,
                initial,
                dt,
                critical_dt,
            },
        }
    }

    /// The load steps of one QuasiStatic solver after its initial write. With `Adaptive
    /// output frequency` every halving doubles the outputs' frequencies (Peridigm
    /// `executeQuasiStatic`).
    fn run_quasi_static(
        &mut self,
        spec: &SolverSpec,
        params: &QuasiStaticParams,
        previous_velocity: &[DVec3],
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<Finish, Error> {
        let steps = std::cell::RefCell::new(self.solver_steps(spec, sinks, done, progress));
        let double_output = params.adaptive.is_some_and(|a| a.adaptive_output_frequency);
        let mut warnings = Vec::new();
        let result = quasi_static::run(
            &mut self.world,
            params,
            previous_velocity,
            &mut |world: &mut World, r: &quasi_static::StepReport| -> Result<(), Error> {
                steps.borrow_mut().converged(
                    world,
                    r.step,
                    r.time,
                    NewtonProgress::of_quasi_static(r),
                )
            },
            &mut |_: &mut World| {
                if double_output {
                    steps.borrow_mut().sinks.multiply_frequency(2.0);
                }
            },
            &mut |w| warnings.push(w),
        );
        for w in &warnings {
            (self.on_warning)(w);
        }
        self.report_warnings();
        self.solver_outcome(spec, "QuasiStatic", result)
    }

    /// `Switch to Verlet` after QuasiStatic solver number `index` gave up at `times.0`: an
    /// explicit run from there to `times.1` (Peridigm `executeQuasiStatic` →
    /// `executeExplicit`): Δt = `Fixed dt` or `Safety Factor` × the critical step, no
    /// numerical damping, every output's frequency set to the switch's `Output Frequency` if
    /// given, then the explicit solver's own start (model evaluation, a = (f + b)/ρ, a call of
    /// every output's write) and ⌊(t_f − t)/Δt⌋ steps at t + kΔt. The world holds the last
    /// converged state with its velocity (`quasi_static::Finish::SwitchToVerlet`). Returns the
    /// steps taken.
    fn switch_to_verlet(
        &mut self,
        index: usize,
        times: (f64, f64),
        settings: SwitchToVerlet,
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<u64, Error> {
        let (t0, tf) = times;
        let dt = settings.time_step(self.plan.critical_dt.0);
        // Checked when the deck was read (`solver_spec`) over the longest possible span.
        let steps = ((tf - t0) / dt).floor().max(0.0) as u64;
        if let Some(f) = settings.output_frequency {
            sinks.set_frequency(f);
        }
        self.world.insert_resource(VerletParams {
            numerical_damping: 0.0,
        });
        self.initialize_verlet(t0, dt);
        self.check_status()?;
        // A solver start after the first: every output's write is called.
        sinks.initial_frame(&self.world, index + 1, t0)?;
        let timeline = Timeline {
            origin: t0,
            offset: 0,
        };
        let (mut restart_number, mut periodic) = (None, None);
        self.run_verlet(
            dt,
            steps,
            timeline,
            sinks,
            &mut restart_number,
            &mut periodic,
            done,
            progress,
        )?;
        Ok(steps)
    }

    /// The step reporter of solver `spec`, which starts after `done` steps of the sequence.
    fn solver_steps<'a>(
        &self,
        spec: &SolverSpec,
        sinks: &'a mut Sinks,
        done: u64,
        progress: &'a mut dyn FnMut(Progress),
    ) -> SolverSteps<'a> {
        SolverSteps {
            sinks,
            stop: self.stop.clone(),
            progress,
            done,
            total: self.plan.steps,
            verbose: spec.verbose,
        }
    }

    /// The end of an implicit or quasi-static solver's run as the run's result.
    fn solver_outcome<T>(
        &mut self,
        spec: &SolverSpec,
        kind: &str,
        result: Result<T, systems::solver::SolveError<Error>>,
    ) -> Result<T, Error> {
        use systems::solver::SolveError;
        match result {
            Ok(v) => Ok(v),
            Err(SolveError::Callback(e)) => Err(e),
            Err(SolveError::NonFinite) => {
                self.check_status()?;
                Err(self.non_finite_force())
            }
            Err(SolveError::NotConverged {
                step,
                time,
                iteration,
                residual,
                tolerance,
                detail,
            }) => Err(Error::NotConverged {
                solver: format!("{} ({kind})", spec.name),
                step,
                time,
                iterations: iteration,
                residual,
                tolerance,
                detail: detail.map(|d| format!(" ({d})")).unwrap_or_default(),
            }),
        }
    }

    /// The steps of one Implicit solver after its initial write.
    fn run_implicit(
        &mut self,
        spec: &SolverSpec,
        params: &ImplicitParams,
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), Error> {
        let mut steps = self.solver_steps(spec, sinks, done, progress);
        let mut warnings = Vec::new();
        let result = implicit_solver::run(
            &mut self.world,
            params,
            &mut |world: &mut World, r: &implicit_solver::StepReport| -> Result<(), Error> {
                steps.converged(
                    world,
                    r.step,
                    r.time,
                    NewtonProgress::of_implicit(r, params.tolerance),
                )
            },
            &mut |w| warnings.push(w),
        );
        for w in &warnings {
            (self.on_warning)(w);
        }
        self.report_warnings();
        self.solver_outcome(spec, "Implicit", result).map(|_| ())
    }

    /// The load steps of one ImplicitDiffusion solver after its initial write.
    fn run_implicit_diffusion(
        &mut self,
        spec: &SolverSpec,
        params: &implicit_diffusion::ImplicitDiffusionParams,
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), Error> {
        let mut steps = self.solver_steps(spec, sinks, done, progress);
        let mut warnings = Vec::new();
        let result = implicit_diffusion::run(
            &mut self.world,
            params,
            &mut |world: &mut World, r: &implicit_diffusion::StepReport| -> Result<(), Error> {
                steps.converged(world, r.step, r.time, NewtonProgress::of_diffusion(r))
            },
            &mut |w| warnings.push(w),
        );
        for w in &warnings {
            (self.on_warning)(w);
        }
        self.report_warnings();
        self.diffusion_outcome(spec, result)
    }

    /// The run's outcome of an ImplicitDiffusion solver on the world it ran on: a condition
    /// value that is not finite is reported as such (`check_status`), as a serial run does.
    fn diffusion_outcome<T>(
        &mut self,
        spec: &SolverSpec,
        result: Result<T, systems::solver::SolveError<Error>>,
    ) -> Result<(), Error> {
        if let Err(systems::solver::SolveError::NonFinite) = result {
            self.check_status()?;
        }
        implicit_diffusion_deck::outcome(&self.world, spec, result)
    }

    /// The load steps of one NOXQuasiStatic solver after its initial write.
    fn run_nox(
        &mut self,
        spec: &SolverSpec,
        params: &NoxParams,
        previous_velocity: &[DVec3],
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), Error> {
        let mut steps = self.solver_steps(spec, sinks, done, progress);
        let result = nox_quasi_static::run(
            &mut self.world,
            params,
            previous_velocity,
            &mut |world: &mut World, r: &nox_quasi_static::StepReport| -> Result<(), Error> {
                steps.converged(world, r.step, r.time, NewtonProgress::of_nox(r))
            },
        );
        self.report_warnings();
        self.solver_outcome(spec, "NOXQuasiStatic", result)
            .map(|_| ())
    }

    /// The error for a force that is not finite after an implicit step.
    fn non_finite_force(&self) -> Error {
        let points = self.world.resource::<components::point::PointData>();
        let kin = self.world.resource::<Kinematics>();
        let point = kin
            .force_density
            .iter()
            .position(|f| !f.is_finite())
            .unwrap_or(0);
        Error::NonFinite {
            step: self.world.resource::<SimTime>().step,
            point: points.global_id.get(point).copied().unwrap_or(0) + 1,
            field: "Force_Density",
            dt: self.plan.dt,
            critical_dt: self.plan.critical_dt.0,
        }
    }

    /// Writes restart directory `number` for the state after `steps` steps of this run.
    fn write_restart(
        &self,
        number: u32,
        timeline: Timeline,
        steps: u64,
        outputs: &[ExodusOutput],
    ) -> Result<PathBuf, Error> {
        let r = self
            .restart
            .as_ref()
            .expect("invariant: called only with restart on");
        let header = self.restart_header(
            r,
            self.world.resource::<components::point::PointData>().len(),
            self.world
                .resource::<components::bonds::BondFamily>()
                .n_bonds(),
            timeline,
            steps,
        );
        let payload = restart::Payload {
            arrays: restart::capture(&self.world),
            outputs: outputs.iter().map(ExodusOutput::resume_info).collect(),
        };
        Ok(restart::write(&r.out_dir, number, &header, &payload)?)
    }

    /// The header of a restart state of `points` points and `bonds` bonds after `steps`
    /// steps of `timeline`.
    fn restart_header(
        &self,
        r: &RestartPlan,
        points: usize,
        bonds: usize,
        timeline: Timeline,
        steps: u64,
    ) -> restart::Header {
        restart::Header {
            code_version: env!("CARGO_PKG_VERSION").into(),
            model_hash: r.model_hash,
            points: points as u64,
            bonds: bonds as u64,
            time: timeline.time(steps, self.plan.dt),
            origin: timeline.origin,
            step: timeline.offset + steps,
            dt: self.plan.dt,
        }
    }

    /// Verlet initialisation (spec §6.2): model evaluation at t₀, body force b(t₀),
    /// a = (f + b)/ρ.
    fn initialize_verlet(&mut self, t0: f64, dt: f64) {
        *self.world.resource_mut::<SimTime>() = SimTime {
            t: t0,
            t_prev: t0,
            dt,
            step: 0,
        };
        // T = g(X, t₀) at every solver's start (`executeExplicit` applies the boundary
        // conditions at (t₀, t₀) before its first evaluation); the body force follows below.
        newton::apply_prescribed_temperature(&mut self.world, t0, t0);
        self.world.run_schedule(ModelEvaluation);
        self.world
            .resource_scope(|world, mut kin: Mut<Kinematics>| {
                let points = world.resource::<components::point::PointData>();
                let bcs = world.resource::<systems::bc::BoundaryConditions>();
                let bad = set_body_force(
                    bcs,
                    points,
                    t0,
                    &mut kin.external_force_density,
                    &mut ConditionValues::default(),
                );
                let mut status = world.resource_mut::<RunStatus>();
                if status.bad_condition.is_none() {
                    status.bad_condition = bad;
                }
                let points = world.resource::<components::point::PointData>();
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
        let points = self.world.resource::<components::point::PointData>();
        if let Some(bad) = &self.world.resource::<RunStatus>().bad_condition {
            let x = points.reference[bad.point];
            return Err(Error::BadCondition {
                condition: bad.condition.clone(),
                value: bad.value,
                point: points.global_id[bad.point] + 1,
                position: [x.x, x.y, x.z],
                time: bad.time,
            });
        }
        if let Some(message) = &self.world.resource::<RunStatus>().user_routine_failure {
            return Err(Error::UserRoutine(message.clone()));
        }
        if let Some(nf) = &self.world.resource::<RunStatus>().non_finite {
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

/// The deck's `Restart` plan, and the saved state the run resumes from (restored by
/// `restore`) with the timeline it continues, or a fresh start (with a note naming the saved
/// states that did not match the `Initial Time`).
///
/// # Errors
/// Restart with a solver other than one Verlet, a restart directory that cannot be read or
/// holds another model's state.
fn resume_plan(
    deck: &ParamList,
    model: &Model,
    solvers: &[SolverSpec],
    plan: &SolverPlan,
    out_dir: &Path,
    notes: &mut Vec<String>,
    restore: impl FnOnce(&RestartState) -> Result<(), String>,
) -> Result<(Option<RestartPlan>, Option<RestartState>, Timeline), Error> {
    let mut timeline = Timeline {
        origin: plan.initial_time,
        offset: 0,
    };
    let Some(settings) = restart::settings(deck)? else {
        return Ok((None, None, timeline));
    };
    if solvers.len() > 1 || !matches!(solvers[0].kind, SolverKind::Verlet { .. }) {
        return Err(DeckError::unsupported(
            &deck.span_of("Restart").clone(),
            "Restart",
            "restart is implemented for a single Verlet solver only",
        )
        .into());
    }
    // The restart files hold no adaptive Δt, step count or flags (`adaptive_verlet`).
    if matches!(
        solvers[0].kind,
        SolverKind::Verlet {
            adaptive: Some(_),
            ..
        }
    ) {
        return Err(DeckError::unsupported(
            &deck.span_of("Restart").clone(),
            "Restart with Adapt dt",
            "restart of the DLR fork's adaptive Verlet step is not implemented (the restart \
             files hold no changed time step or step count)",
        )
        .into());
    }
    // The hypoelastic models' bond state (stretch, rotation, stress of every bond) is not
    // in the restart files, so a resumed run would start its bonds unloaded.
    if model
        .materials
        .0
        .iter()
        .any(|m| matches!(m, systems::material::MaterialModel::Hypoelastic(_)))
    {
        return Err(DeckError::unsupported(
            &deck.span_of("Restart").clone(),
            "Restart",
            "restart is not implemented for the hypoelastic correspondence models (their bond state is not written)",
        )
        .into());
    }
    let model_hash = restart::model_hash(deck, model);
    let (found, others) = restart::find(out_dir, plan.initial_time, plan.dt)?;
    let mut resume = None;
    match found {
        Some(dir) => {
            let mut state = restart::read(&dir, &model_hash, model)?;
            restore(&state).map_err(|what| restart::RestartError::OtherModel {
                path: dir.join(restart::STATE_FILE),
                what,
            })?;
            // Restored: only the header and the output positions are read from here on.
            state.payload.arrays = Vec::new();
            let h = &state.header;
            timeline = if h.dt == plan.dt {
                Timeline {
                    origin: h.origin,
                    offset: h.step,
                }
            } else {
                Timeline {
                    origin: h.time,
                    offset: 0,
                }
            };
            notes.push(format!(
                "resuming from {} (t = {:?}, step {})",
                dir.display(),
                h.time,
                h.step
            ));
            resume = Some(state);
        }
        None if !others.is_empty() => notes.push(format!(
            "no restart state at the Initial Time {:?}, so the run starts afresh; saved states: {}",
            plan.initial_time,
            others
                .iter()
                .map(|(d, t)| format!("{} (t = {t:?})", d.display()))
                .collect::<Vec<_>>()
                .join(", ")
        )),
        None => {}
    }
    Ok((
        Some(RestartPlan {
            settings,
            model_hash,
            out_dir: out_dir.to_path_buf(),
        }),
        resume,
        timeline,
    ))
}

/// Spawns the point entities, inserts the resources, applies the initial conditions and runs
/// the material initialisation (spec §7.1 order), with copies of the model's per-bond arrays
/// (a distributed run keeps its global model).
fn world_of(model: &Model, plan: &SolverPlan) -> World {
    let bonds = BondArrays {
        family: model.bonds.clone(),
        influence: model.influence.clone(),
        damage: model.bond_damage.clone(),
    };
    world_with(model, bonds, plan)
}

/// [`world_of`] that moves the model's per-bond arrays (bond family, ω, bond damage) into the
/// world instead of copying them, leaving them empty in `model`: a serial run then holds one
/// copy of each during its setup, not two (issue 24: setup peak ≤ 1.5× the steady footprint).
fn world_taking_bonds(model: &mut Model, plan: &SolverPlan) -> World {
    let bonds = BondArrays {
        family: std::mem::take(&mut model.bonds),
        influence: std::mem::take(&mut model.influence),
        damage: std::mem::take(&mut model.bond_damage),
    };
    world_with(model, bonds, plan)
}

/// The per-bond arrays a world is built with.
struct BondArrays {
    family: BondFamily,
    influence: systems::influence::BondInfluence,
    damage: components::bonds::BondDamage,
}

/// Spawns the point entities, inserts the resources (`bonds` for the per-bond ones), applies
/// the initial conditions and runs the material initialisation.
fn world_with(model: &Model, bonds: BondArrays, plan: &SolverPlan) -> World {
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
    let mut bad_condition = apply_initial_conditions(&model.conditions, p, &mut kin);
    let mut temperatures = components::thermal::Temperatures::zero(p.len());
    let bad_temperature = systems::bc::temperature::apply_initial_temperatures(
        &model.conditions,
        p,
        &mut temperatures,
    );
    bad_condition = bad_condition.or(bad_temperature);
    // Prescribed temperatures at (t₀, t₀): T = g(X, t₀), ΔT left at 0 (spec §6.2 initialisation
    // step 4, §8.2). Every solver's first frame shows them; the models read ΔT only.
    let bad_prescribed = systems::bc::temperature::set_prescribed_temperatures(
        &model.conditions,
        p,
        (plan.initial_time, plan.initial_time),
        &mut temperatures,
        &mut systems::bc::temperature::TemperatureValues::default(),
    );
    bad_condition = bad_condition.or(bad_prescribed);
    let (fluid, bad_fluid) =
        systems::bc::fluid_pressure::initial_state(&model.conditions, p, model.multiphysics());
    bad_condition = bad_condition.or(bad_fluid);
    world.insert_resource(fluid);
    let n_bonds = bonds.family.n_bonds();
    world.insert_resource(p.clone());
    world.insert_resource(kin);
    world.insert_resource(bonds.family);
    world.insert_resource(bonds.influence);
    world.insert_resource(bonds.damage);
    world.insert_resource(model.damage_display.clone());
    world.insert_resource(systems::damage::interface_aware::RankDeficientNodes::default());
    world.insert_resource(BondForces {
        t: vec![0.0; n_bonds],
    });
    world.insert_resource(model.blocks.clone());
    world.insert_resource(model.materials.clone());
    world.insert_resource(model.damage.clone());
    world.insert_resource(PointDamage::stored(vec![0.0; p.len()]));
    world.insert_resource(LpsState::default());
    world.insert_resource(systems::material::state::MaterialState::default());
    world.insert_resource(temperatures);
    world.insert_resource(model.conditions.clone());
    world.insert_resource(SimTime::default());
    world.insert_resource(VerletParams {
        numerical_damping: plan.numerical_damping,
    });
    world.insert_resource(RunStatus {
        bad_condition,
        ..RunStatus::default()
    });
    world.insert_resource(systems::contact::search::LastSearch::default());
    world.insert_resource(NonlinearSolverIterations::default());
    if let Some(c) = &model.contact {
        world.insert_resource(c.clone());
    }
    world.insert_resource(crate::world::data_loader::LoadedField(
        model.data_loader.clone(),
    ));
    world.insert_resource(model.orientation.clone());
    if let Some(r) = &model.rkpm {
        world.insert_resource(r.clone());
    }
    schedule::add_schedules(&mut world);
    world.run_schedule(Initialize);
    world
}

/// Whether every solver of the run is `Verlet`: the pair-force path needs that (the implicit
/// solvers' tangents read the stored force states).
pub(crate) fn all_explicit(solvers: &[SolverSpec]) -> bool {
    solvers
        .iter()
        .all(|s| matches!(s.kind, SolverKind::Verlet { .. }))
}

/// Puts the pair-force plan in the world. The path stores no force state, so the per-bond
/// `BondForces` array (8 B a bond) is released; [`leave_pair_force_path`] restores it.
pub(crate) fn take_pair_force_path(world: &mut World, plan: PairForcePlan) {
    world.insert_resource(PairForceEvaluation(Some(plan)));
    world.resource_mut::<BondForces>().t = Vec::new();
    // The compact per-bond layout is the default (`--layout`, `Simulation::use_layout`).
    compact::compact(world);
}

/// Back to Peridigm's order: every per-bond array the path released restored, the force
/// states zeroed (what a fresh run starts with; an implicit solver evaluates them afresh at
/// its first residual). Nothing where the world is in Peridigm's order already.
pub(crate) fn leave_pair_force_path(world: &mut World) {
    compact::expand(world);
    if world.remove_resource::<PairForceEvaluation>().is_some() {
        let n_bonds = world.resource::<BondFamily>().n_bonds();
        world.resource_mut::<BondForces>().t = vec![0.0; n_bonds];
    }
}

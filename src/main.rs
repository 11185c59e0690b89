//! The `peridigm` command: runs a deck, compares a result with a gold file, or plots CSV
//! columns. Parses the command line, renders errors and progress; everything else lives in the
//! library.
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Huge pages for the large arrays (`peridigm::huge_pages`).
#[global_allocator]
static ALLOCATOR: peridigm::huge_pages::HugePageAllocator = peridigm::huge_pages::HugePageAllocator;

/// Runs Peridigm input decks (YAML, XML or free format) and writes Exodus II results that
/// ParaView opens.
#[derive(Parser, Debug)]
#[command(
    name = "peridigm",
    version,
    about,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Runs a deck (the same as `peridigm DECK`).
    Run(RunArgs),
    /// Compares an Exodus result with a gold file under an exodiff `.comp` command file;
    /// exit 0 when within tolerance, 1 when not, 2 on error.
    ///
    /// `peridigm compare RESULT… GOLD COMP`: several results (the files of a run's several
    /// output lists) are joined into one time series in the order given, as Peridigm's
    /// regression scripts join them with SEACAS `conjoin`; a later file supersedes an earlier
    /// one from its first time on.
    Compare {
        /// The result file(s) to check, then the reference (gold) file, then the exodiff
        /// command file with the tolerances.
        #[arg(num_args = 3.., value_names = ["RESULT", "GOLD", "COMP"], required = true)]
        files: Vec<PathBuf>,
        /// Compare only the given steps: `last` compares the final frame only.
        #[arg(long, value_parser = ["last"])]
        steps: Option<String>,
    },
    /// Rewrites a deck (XML, free-format .peridigm or YAML) as an equivalent YAML deck, with
    /// deck variables substituted; writes it to standard output unless -o is given.
    Convert {
        /// The deck to convert.
        deck: PathBuf,
        /// The format to write.
        #[arg(long, value_parser = ["yaml"])]
        to: String,
        /// Write the YAML deck to this file instead of standard output.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Draws a line plot of CSV columns (e.g. the `<output>.csv` time series of a run) as PNG
    /// or SVG: `peridigm plot run.csv Gage_DisplacementY Reaction_ForceY`.
    Plot(PlotArgs),
    /// Draws one frame of an Exodus file, each point coloured by a variable, as PNG or SVG:
    /// `peridigm snapshot plate.e Damage` (last frame, x–y plane).
    Snapshot(SnapshotArgs),
}

#[derive(Args, Debug)]
struct SnapshotArgs {
    /// The Exodus file.
    file: PathBuf,
    /// The point variable (an element variable such as Damage, or a nodal one such as
    /// DisplacementX).
    variable: String,
    /// The frame, counted from 0 (default: the last).
    #[arg(long)]
    step: Option<usize>,
    /// The plane to draw.
    #[arg(long, value_enum, default_value_t = peridigm::snapshot::Plane::Xy)]
    plane: peridigm::snapshot::Plane,
    /// Draw points at their displaced positions.
    #[arg(long)]
    deformed: bool,
    /// Colour range MIN MAX (default: the frame's range).
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], allow_negative_numbers = true)]
    range: Option<Vec<f64>>,
    /// The picture to write, `.png` or `.svg` (default: `<file stem>-<VARIABLE>.png` next to
    /// the file).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1000)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 700)]
    height: u32,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// The CSV file (a header row of column names, then numbers).
    csv: PathBuf,
    /// The column on the x axis.
    x: String,
    /// The column(s) on the y axis.
    #[arg(required = true)]
    y: Vec<String>,
    /// The picture to write, `.png` or `.svg` (default: `<csv name>-<Y>-vs-<X>.png` next to
    /// the CSV file).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1000)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 700)]
    height: u32,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// The input deck (.yaml, .yml, .xml or .peridigm). Mesh and node-set paths are relative
    /// to the current directory, as in Peridigm.
    deck: Option<PathBuf>,
    /// Directory for the output files (default: the current directory).
    #[arg(short = 'o', long = "output-dir", value_name = "DIR")]
    output_dir: Option<PathBuf>,
    /// Number of worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Stream the run to a rerun viewer: spawns `rerun` (`pip install rerun-sdk==0.36.3`), or
    /// connects to the one already running. Needs a build with `--features rerun`.
    #[arg(long)]
    rerun: bool,
    /// Evaluate forces in Peridigm's own order (stored force states, the reverse bond's state
    /// gathered, Peridigm's serial summation order), which reproduces its rounding bit for bit.
    /// By default explicit `Elastic Bond Based` / `Elastic` runs with `Critical Stretch` or no
    /// damage compute each pair force from one end, 2–3× faster, agreeing to rounding.
    #[arg(long)]
    peridigm_order: bool,
    /// Per-bond layout (not in Peridigm): `compact` (the default) keeps on the pair-force path
    /// one damage array updated in place, no ω where every weight is 1 and no reverse-bond
    /// index (20 B a bond); `pair-force` keeps Peridigm's per-bond arrays but the force state;
    /// `peridigm-order` is `--peridigm-order`. Runs the pair-force path does not cover take
    /// Peridigm's order whatever is asked. The run summary names the layout taken.
    #[arg(long, value_name = "LAYOUT", value_parser = ["peridigm-order", "pair-force", "compact"])]
    layout: Option<String>,
    /// Run the pair-force path's scalar kernels (each point's sum in family order) instead of
    /// the default lane kernels (four bonds at a time, AVX2 where the CPU has it; the same
    /// bits on every machine, rounding apart from the scalar ones). Not in Peridigm.
    #[arg(long)]
    scalar_kernels: bool,
    /// End the run (exit code 1, the offending step's frame written) when a point moves more
    /// than its horizon relative to a bonded neighbour in one step, or the kinetic energy of a
    /// run without loads grows past twice its starting energy. By default these heuristics give
    /// one warning and the run goes on to its Final Time, as Peridigm's would. A NaN or
    /// infinite force always ends the run.
    #[arg(long)]
    stop_on_instability: bool,
    /// Write a rerun recording (open it with `rerun FILE.rrd`). Needs a build with
    /// `--features rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    rerun_save: Option<PathBuf>,
    /// Also write the last step's frame to every output whose `Output Frequency` skips it, so
    /// that the final state is in the files. Off by default: Peridigm writes only every
    /// `Output Frequency`-th step, and so do we.
    #[arg(long)]
    write_last_frame: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Under `mpirun -np N` with N > 1, every rank runs its share of the deck (docs/MPI.md);
    // the universe lives until `main` returns, which finalises MPI.
    #[cfg(feature = "mpi")]
    let universe = mpi::initialize();
    #[cfg(feature = "mpi")]
    let ranks: Option<std::rc::Rc<dyn peridigm::parallel::comm::Communicator>> =
        universe.as_ref().and_then(|u| {
            let comm = peridigm::parallel::comm::Mpi::new(u);
            use peridigm::parallel::comm::Communicator as _;
            (comm.size() > 1).then(|| {
                std::rc::Rc::new(comm) as std::rc::Rc<dyn peridigm::parallel::comm::Communicator>
            })
        });
    // A panic on one rank would leave the others waiting in a collective for ever: after the
    // panic's message, abort the whole job (MPI_Abort), as an MPI code's fatal error does.
    #[cfg(feature = "mpi")]
    if ranks.is_some() {
        let report = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            report(info);
            use mpi::topology::Communicator as _;
            mpi::topology::SimpleCommunicator::world().abort(101);
        }));
    }
    #[cfg(not(feature = "mpi"))]
    let ranks: Option<std::rc::Rc<dyn peridigm::parallel::comm::Communicator>> = None;
    // Without the feature every rank of `mpirun -np N` would run the whole deck and write
    // the same files: refuse instead.
    #[cfg(not(feature = "mpi"))]
    if let Some(n) = launcher_ranks().filter(|&n| n > 1) {
        let e = peridigm::Error::NotBuilt {
            what: format!("a run on {n} MPI ranks"),
            feature: "mpi",
        };
        eprintln!("error: {e}");
        return ExitCode::from(e.exit_code());
    }
    let result = match cli.command {
        Some(Command::Compare { files, steps }) => {
            let (results, rest) = files.split_at(files.len() - 2);
            compare(results, &rest[0], &rest[1], steps.is_some())
        }
        Some(Command::Convert {
            deck,
            to: _,
            output,
        }) => convert(&deck, output.as_deref()),
        Some(Command::Run(args)) => run(args, ranks),
        Some(Command::Plot(args)) => plot(args),
        Some(Command::Snapshot(args)) => snapshot(args),
        None => run(cli.run, ranks),
    };
    match result {
        Ok(code) => code,
        // The rank that failed reports it.
        Err(e @ peridigm::Error::OtherRank { .. }) => ExitCode::from(e.exit_code()),
        Err(e @ peridigm::Error::Stopped { .. }) => {
            eprintln!("peridigm: {e}");
            ExitCode::from(e.exit_code())
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// The number of ranks an MPI launcher started (OpenMPI's `mpirun` sets
/// `OMPI_COMM_WORLD_SIZE`, MPICH's Hydra and Slurm's PMI set `PMI_SIZE`).
#[cfg(not(feature = "mpi"))]
fn launcher_ranks() -> Option<u32> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.trim().parse().ok())
}

/// SIGINT and SIGTERM ask the run to stop after its current step (`peridigm::run::stop`); a
/// second one ends the process at once, with the exit code a shell reports for that signal.
#[cfg(unix)]
fn stop_on_signals() -> Result<peridigm::run::stop::StopRequest, peridigm::Error> {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;

    use signal_hook::flag;
    let stop = peridigm::run::stop::StopRequest::new();
    let armed = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let failed = |e: std::io::Error| {
            peridigm::Error::Other(format!(
                "cannot install the handler of signal {signal}: {e}"
            ))
        };
        // The shutdown must be registered first: it sees `armed` as the previous signal left it.
        flag::register_conditional_shutdown(signal, 128 + signal, Arc::clone(&armed))
            .map_err(failed)?;
        flag::register(signal, Arc::clone(&armed)).map_err(failed)?;
        flag::register_usize(signal, stop.flag(), signal as usize).map_err(failed)?;
    }
    Ok(stop)
}

#[cfg(not(unix))]
fn stop_on_signals() -> Result<peridigm::run::stop::StopRequest, peridigm::Error> {
    Ok(peridigm::run::stop::StopRequest::new())
}

fn compare(
    results: &[PathBuf],
    gold: &std::path::Path,
    comp: &std::path::Path,
    last_step_only: bool,
) -> Result<ExitCode, peridigm::Error> {
    let opts = peridigm::compare::CompareOptions { last_step_only };
    let report = peridigm::compare::compare_joined_files(results, gold, comp, &opts)?;
    println!("{report}");
    Ok(if report.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn convert(
    deck: &std::path::Path,
    output: Option<&std::path::Path>,
) -> Result<ExitCode, peridigm::Error> {
    let yaml = peridigm::deck::convert::to_yaml(&peridigm::deck::load(deck)?, deck)?;
    match output {
        None => print!("{yaml}"),
        Some(path) => std::fs::write(path, yaml).map_err(|e| {
            peridigm::Error::Other(format!("cannot write '{}': {e}", path.display()))
        })?,
    }
    Ok(ExitCode::SUCCESS)
}

fn plot(args: PlotArgs) -> Result<ExitCode, peridigm::Error> {
    let series = peridigm::plot::read_columns(&args.csv, &args.x, &args.y)?;
    let out = args.output.unwrap_or_else(|| {
        let stem = args
            .csv
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "plot".into());
        let name = format!(
            "{stem}-{}-vs-{}.png",
            series.y_names.join("-"),
            series.x_name
        );
        let safe: String = name
            .chars()
            .map(|c| {
                if c.is_alphanumeric() || "-_.".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        args.csv.with_file_name(safe)
    });
    peridigm::plot::plot(&series, &out, args.width.max(100), args.height.max(100))?;
    println!(
        "peridigm: plotted {} against {} ({} points) to {}",
        series.y_names.join(", "),
        series.x_name,
        series.points.len(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn snapshot(args: SnapshotArgs) -> Result<ExitCode, peridigm::Error> {
    let out = args.output.clone().unwrap_or_else(|| {
        let stem = args
            .file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "snapshot".into());
        args.file
            .with_file_name(format!("{stem}-{}.png", args.variable))
    });
    let req = peridigm::snapshot::SnapshotRequest {
        file: args.file,
        variable: args.variable,
        step: args.step,
        plane: args.plane,
        deformed: args.deformed,
        range: args.range.map(|r| (r[0], r[1])),
        size: (args.width.max(200), args.height.max(150)),
    };
    let (lo, hi) = peridigm::snapshot::snapshot(&req, &out)?;
    println!(
        "peridigm: drew {} (colour range {lo:e} to {hi:e}) to {}",
        req.variable,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Prints a note of the run: as a `warning:` where the note is one (input Peridigm accepts
/// that is suspicious, marked `warning: `), else as a `note:`.
fn print_note(note: &str) {
    match note.strip_prefix("warning: ") {
        Some(w) => eprintln!("warning: {w}"),
        None => eprintln!("note: {note}"),
    }
}

fn run(
    args: RunArgs,
    ranks: Option<std::rc::Rc<dyn peridigm::parallel::comm::Communicator>>,
) -> Result<ExitCode, peridigm::Error> {
    // Only rank 0 of a distributed run talks to the user.
    let root = ranks.as_ref().is_none_or(|c| c.rank() == 0);
    let Some(deck) = args.deck else {
        return Err(peridigm::Error::Other(
            "no deck given: run `peridigm DECK.yaml` (see `peridigm --help`)".into(),
        ));
    };
    // The thread that runs the time loop is worker 0 of the pool: the kernels' parallel loops
    // then push onto its own deque instead of the pool's shared queue, which allocates a block
    // per 63 jobs injected from outside (tests/zero_allocation.rs).
    let mut pool = rayon::ThreadPoolBuilder::new().use_current_thread();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n.max(1));
    }
    pool.build_global().map_err(|e| {
        peridigm::Error::Other(match args.threads {
            Some(n) => format!("--threads {n}: {e}"),
            None => format!("cannot start the thread pool: {e}"),
        })
    })?;
    let out_dir = args.output_dir.unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&out_dir).map_err(|e| {
        peridigm::Error::Other(format!(
            "cannot create output directory '{}': {e}",
            out_dir.display()
        ))
    })?;
    let layout = match (args.peridigm_order, args.layout.as_deref()) {
        (true, _) => peridigm::run::Layout::PeridigmOrder,
        (false, name) => name
            .and_then(peridigm::run::Layout::from_name)
            .unwrap_or(peridigm::run::Layout::Compact),
    };
    let peridigm_order = layout == peridigm::run::Layout::PeridigmOrder;
    // Setup: reading the deck and mesh, the bond families, the world and its layout (issue 24
    // reports it beside the time loop's wall time).
    let setup = Instant::now();
    let mut sim = match ranks {
        Some(comm) => peridigm::prepare_distributed(&deck, &out_dir, comm, peridigm_order)?,
        None => peridigm::prepare(&deck, &out_dir)?,
    };
    sim.use_layout(layout);
    if args.scalar_kernels {
        sim.use_scalar_kernels();
    }
    let setup = setup.elapsed();
    sim.enable_rerun(peridigm::output::rerun::RerunSinks {
        viewer: args.rerun,
        recording: args.rerun_save,
    })?;
    sim.write_last_frame(args.write_last_frame);
    if root {
        sim.set_warning_handler(|w| eprintln!("warning: {w}"));
    }
    sim.set_stop_request(stop_on_signals()?);
    for w in sim.warnings().iter().filter(|_| root) {
        eprintln!("warning: {w}");
    }
    sim.set_stop_on_instability(args.stop_on_instability);
    for note in sim.notes().iter().filter(|_| root) {
        print_note(note);
    }
    let notes_before = sim.notes().len();
    let steps = sim.plan().steps;
    let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps  {msg}  ({eta} left)",
        )
        .expect("invariant: the template is valid"),
    );
    let start = Instant::now();
    let interactive = root && std::io::stderr().is_terminal();
    let mut shown = false;
    // Every Newton iteration as it goes (issue 27): on the bar's line on a terminal, and with
    // `Verbose` as a line of its own; the phase clocks count from here.
    let verbose = root && sim.verbose();
    systems::timing::reset();
    if interactive || verbose {
        let bar = bar.clone();
        systems::solver::iteration_observer::observe(move |it| {
            if verbose {
                bar.suspend(|| eprintln!("{}", peridigm::run::breakdown::iteration_line(it)));
            }
            if !bar.is_hidden() {
                bar.set_message(peridigm::run::breakdown::iteration_message(it));
            }
        });
    }
    let summary = sim.run(&mut |p| {
        // Only runs longer than a second get a bar, and only on a terminal.
        if !shown && interactive && start.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            shown = true;
        }
        if let (Some(n), true) = (p.newton, p.verbose) {
            bar.suspend(|| {
                let work = n
                    .work
                    .map(|w| {
                        let l = w.linear;
                        let solver = systems::solver::sparse_direct::describe(&l);
                        format!(
                            "; tangent {:.3} s, linear solves {:.3} s ({} solves, {} CG \
                             iterations, preconditioner {:.3} s, {} direct), {} model \
                             evaluations {:.3} s, output {:.3} s{solver}",
                            w.assembly.as_secs_f64(),
                            w.solve.as_secs_f64(),
                            l.solves,
                            l.iterations,
                            l.preconditioner_time.as_secs_f64(),
                            l.direct_solves,
                            w.evaluations.0,
                            w.evaluations.1.as_secs_f64(),
                            w.output.as_secs_f64()
                        )
                    })
                    .unwrap_or_default();
                eprintln!(
                    "step {}/{}: t = {:e}, {} iterations, residual {:e} (tolerance {:e}){work}",
                    p.step, p.steps, p.time, n.iterations, n.residual, n.tolerance
                )
            });
        }
        if shown && (p.step % 16 == 0 || p.step == p.steps || p.newton.is_some()) {
            bar.set_position(p.step);
            match p.newton {
                Some(n) => bar.set_message(format!(
                    "t = {:.6e}, {} iterations, residual {:.3e}",
                    p.time, n.iterations, n.residual
                )),
                None => bar.set_message(format!("t = {:.6e}", p.time)),
            }
        }
    });
    bar.finish_and_clear();
    for note in sim.notes()[notes_before..].iter().filter(|_| root) {
        print_note(note);
    }
    let summary = summary?;
    if !root {
        return Ok(ExitCode::SUCCESS);
    }
    if verbose {
        let phases = systems::timing::snapshot();
        for line in peridigm::run::breakdown::breakdown_lines(&phases, summary.wall, setup) {
            eprintln!("{line}");
        }
    }
    let files: Vec<String> = summary
        .outputs
        .iter()
        .map(|(p, frames)| format!("{} ({frames} frames)", p.display()))
        .collect();
    let mut files = files;
    if let Some(dir) = &summary.restart {
        files.push(format!("restart state {}", dir.display()));
    }
    println!(
        "peridigm: {} points, {} bonds, {} steps ({}) in {:.3} s after a {:.3} s setup ({}), {} layout; wrote {}",
        summary.points,
        summary.bonds,
        summary.steps,
        sim.time_steps(),
        summary.wall.as_secs_f64(),
        setup.as_secs_f64(),
        if sim.uses_pair_forces() {
            "pair-force evaluation"
        } else {
            "Peridigm's force order"
        },
        sim.layout().name(),
        if files.is_empty() {
            "no output".to_string()
        } else {
            files.join(", ")
        }
    );
    Ok(ExitCode::SUCCESS)
}

//! Clean stops (issue 12, `src/run/stop.rs`): SIGINT and SIGTERM end a run after its current
//! step with that step's frame, a restart state when restart is on, closed files and exit
//! codes 130 and 143; a point running away from its neighbours and energy growing without load
//! give one warning and the run goes on, as Peridigm's would, or, with `--stop-on-instability`,
//! stop it with a diagnosis and the frames written so far; a NaN force always stops it.
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use peridigm::exodus::{ExodusFile, read_exodus};
use peridigm::run::Simulation;
use peridigm::run::stop::{SIGINT, StopRequest};

/// Δt = 2⁻¹⁷ s, so every t = kΔt is exact.
const DT: f64 = 7.62939453125e-6;

/// An 8×8×8 LPS block with a smooth initial velocity, output every 20 steps; `{restart}` is
/// the restart list, `{t0}`/`{tf}` the solver's times.
fn deck(t0: f64, tf: f64, restart: bool) -> String {
    let mut d = format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 8.0
      Y Length: 8.0
      Z Length: 8.0
      Number Points X: 8
      Number Points Y: 8
      Number Points Z: 8
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Block:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Swing:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0*sin(0.39269908169872414*z)"
  Solver:
    Initial Time: {t0:?}
    Final Time: {tf:?}
    Verlet:
      Fixed dt: {DT:?}
  Output:
    Output Filename: "stop"
    Output Frequency: 20
    Output Variables:
      Displacement: true
      Velocity: true
      Global_Kinetic_Energy: true
"#
    );
    if restart {
        d.push_str("  Restart: true\n");
    }
    d
}

/// Bitwise equality of the nodal and global values of frame `a_step` of `a` and `b_step` of `b`.
fn same_frame(a: &ExodusFile, a_step: usize, b: &ExodusFile, b_step: usize) {
    assert_eq!(a.times[a_step].to_bits(), b.times[b_step].to_bits());
    for k in 0..a.nodal_var_names.len() {
        let (x, y) = (a.nodal_values(a_step, k), b.nodal_values(b_step, k));
        assert!(
            x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()),
            "{}",
            a.nodal_var_names[k]
        );
    }
    assert_eq!(a.global_vars(a_step), b.global_vars(b_step));
}

/// Starts the deck, waits until its file holds `frames` frames, sends `signal` and returns
/// the exit code and standard error.
fn interrupt(dir: &Path, signal: &str, frames: usize) -> (Option<i32>, String) {
    let child = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let file = dir.join("stop.e");
    let started = Instant::now();
    loop {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no frames after two minutes"
        );
        if let Ok(f) = read_exodus(&file)
            && f.num_steps() >= frames
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The step and time named by "after step N of M (t = T)".
fn stopped_at(stderr: &str) -> (u64, f64) {
    let after = stderr.split("after step ").nth(1).expect(stderr);
    let step: u64 = after.split(' ').next().unwrap().parse().unwrap();
    let t = after.split("(t = ").nth(1).unwrap();
    let t: f64 = t.split(')').next().unwrap().parse().unwrap();
    (step, t)
}

#[cfg(unix)]
#[test]
fn sigint_finishes_the_step_writes_its_frame_and_a_restart_state_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    // 10⁶ steps: far more than the test lets it run.
    std::fs::write(dir.path().join("deck.yaml"), deck(0.0, 1.0e6 * DT, true)).unwrap();
    let (code, stderr) = interrupt(dir.path(), "INT", 3);
    assert_eq!(code, Some(130), "{stderr}");
    assert!(
        stderr.starts_with("peridigm: stopped by SIGINT (Ctrl-C) after step "),
        "{stderr}"
    );
    let (step, t) = stopped_at(&stderr);
    assert_eq!(t, step as f64 * DT);

    // The last frame is the stop step's, whether or not the frequency would have written it.
    let file = read_exodus(&dir.path().join("stop.e")).expect("the stopped run's file opens");
    let scheduled = (step / 20) as usize + 1; // frames at steps 0, 20, 40, …
    let expected = scheduled + usize::from(step % 20 != 0);
    assert_eq!(file.num_steps(), expected, "step {step}");
    assert_eq!(*file.times.last().unwrap(), t);
    let csv = std::fs::read_to_string(dir.path().join("stop.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        expected + 1,
        "a header and one row per frame"
    );

    // The restart state holds that step, and the message says how to go on.
    let restart = dir.path().join("restart-000001");
    assert!(restart.join("state.bin").is_file(), "{stderr}");
    let saved: f64 = std::fs::read_to_string(restart.join("currentTime.txt"))
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(saved, t);
    assert!(stderr.contains("restart-000001"), "{stderr}");
    assert!(
        stderr.contains(&format!("\"Initial Time\" to {t:?}")),
        "{stderr}"
    );

    // Going on from it reaches the state an uninterrupted run reaches, to the bit.
    let tf = (step + 40) as f64 * DT;
    std::fs::write(dir.path().join("deck.yaml"), deck(t, tf, true)).unwrap();
    let resumed = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let resumed_err = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{resumed_err}");
    assert!(resumed_err.contains("resuming from"), "{resumed_err}");
    let whole = tempfile::tempdir().unwrap();
    std::fs::write(whole.path().join("deck.yaml"), deck(0.0, tf, false)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(whole.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let a = read_exodus(&dir.path().join("stop.e")).unwrap();
    let b = read_exodus(&whole.path().join("stop.e")).unwrap();
    same_frame(&a, a.num_steps() - 1, &b, b.num_steps() - 1);
}

#[cfg(unix)]
#[test]
fn sigterm_without_restart_writes_the_frame_and_exits_143() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck(0.0, 1.0e6 * DT, false)).unwrap();
    let (code, stderr) = interrupt(dir.path(), "TERM", 2);
    assert_eq!(code, Some(143), "{stderr}");
    assert!(
        stderr.starts_with("peridigm: stopped by SIGTERM after step "),
        "{stderr}"
    );
    assert!(!stderr.contains("restart"), "{stderr}");
    let (_, t) = stopped_at(&stderr);
    let file = read_exodus(&dir.path().join("stop.e")).unwrap();
    assert_eq!(*file.times.last().unwrap(), t);
    assert!(!dir.path().join("restart-000001").exists());
}

fn prepare(dir: &Path, text: &str) -> Simulation {
    let deck = peridigm::deck::parse_yaml(text, Path::new("stop.yaml")).unwrap();
    Simulation::prepare(&deck, dir, dir).unwrap()
}

#[test]
fn a_stop_requested_before_the_run_ends_it_after_the_first_step() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &deck(0.0, 1000.0 * DT, true));
    let stop = StopRequest::new();
    sim.set_stop_request(stop.clone());
    stop.request(SIGINT);
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 130);
    assert!(
        matches!(
            err,
            peridigm::Error::Stopped {
                step: 1,
                steps: 1000,
                ..
            }
        ),
        "{err}"
    );
    // The initial frame and the first step's, though the frequency is 20.
    let file = read_exodus(&dir.path().join("stop.e")).unwrap();
    assert_eq!(file.times, vec![0.0, DT]);
    assert!(dir.path().join("restart-000001/state.bin").is_file());
}

#[test]
fn the_implicit_solvers_stop_after_the_load_step_a_signal_arrives_in() {
    // QuasiStatic, NOXQuasiStatic and Implicit look at the request after every converged step:
    // the run ends after the first one with its frame (the frequency would skip it).
    let solvers = [
        "    QuasiStatic:\n      Number of Load Steps: 10\n      Absolute Tolerance: 1.0e-2\n",
        "    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: 10\n      Max Solver Iterations: 20\n      Relative Tolerance: 1.0e-6\n      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Preconditioner: \"None\"\n      Line Search:\n        Method: \"Polynomial\"\n",
        "    Implicit:\n      Fixed dt: 1.0e-4\n      Beta: 0.25\n      Gamma: 0.5\n      Absolute Tolerance: 1.0e-2\n",
    ];
    for solver in solvers {
        let text = deck(0.0, 1.0e-3, false)
            .replace(&format!("    Verlet:\n      Fixed dt: {DT:?}\n"), solver);
        assert!(text.contains(solver.lines().next().unwrap()), "{text}");
        let dir = tempfile::tempdir().unwrap();
        let mut sim = prepare(dir.path(), &text);
        let stop = StopRequest::new();
        sim.set_stop_request(stop.clone());
        stop.request(SIGINT);
        let err = sim.run(&mut |_| {}).unwrap_err();
        assert_eq!(err.exit_code(), 130, "{solver}: {err}");
        assert!(
            matches!(
                err,
                peridigm::Error::Stopped {
                    step: 1,
                    steps: 10,
                    ..
                }
            ),
            "{solver}: {err}"
        );
        let file = read_exodus(&dir.path().join("stop.e")).unwrap();
        assert_eq!(file.times, vec![0.0, 1.0e-4], "{solver}");
    }
}

/// A 4×2×2 bar (the `tests/cli.rs` deck) with `{bc}` as its conditions and `{verlet}` as its
/// Verlet list.
fn bar(bc: &str, verlet: &str, final_time: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 4
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "1 5 9 13"
{bc}
  Solver:
    Final Time: {final_time}
    Verlet:
{verlet}
  Output:
    Output Filename: "bar"
    Output Frequency: 1000
    Output Variables:
      Displacement: true
      Velocity: true
"#
    )
}

const PUSH: &str = r#"    Push:
      Type: "Initial Velocity"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0""#;

#[test]
fn energy_growing_without_load_stops_a_run_that_stops_on_instability_and_keeps_the_frames() {
    // Δt = 1e-3 is 6.7 times this bar's stable step estimate (1.5e-4, spec §6.3), so the
    // energy grows by a factor each step; the unloaded bar started with ½mv² only.
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(PUSH, "      Fixed dt: 1.0e-3", "10.0"));
    sim.set_stop_on_instability(true);
    let critical = sim.plan().critical_dt.0;
    assert!(1.0e-3 > 6.0 * critical, "critical step {critical:e}");
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 1);
    let peridigm::Error::Unstable {
        step,
        time,
        kinetic,
        initial,
        ..
    } = err
    else {
        panic!("{err}");
    };
    // E₀ = ½ ρ V v² over the 4 pushed points: ½ · 7800 · 1 · 1² · 4.
    assert_eq!(initial, 0.5 * 7800.0 * 4.0);
    assert!(kinetic > 2.0 * initial);
    assert_eq!(time, step as f64 * 1.0e-3);
    initial_and_stop_frames(dir.path(), time);
}

/// The file holds the initial frame and the stopping step's, though the frequency is 1000.
fn initial_and_stop_frames(dir: &Path, time: f64) {
    let file = read_exodus(&dir.join("bar.e")).unwrap();
    assert_eq!(file.times, vec![0.0, time]);
}

#[test]
fn a_stable_step_does_not_trip_the_energy_check() {
    // Safety Factor 0.9 of the stable step (1.5e-4): ⌊0.3 / 1.35e-4⌋ = 2217 steps of a free
    // vibration run to the end.
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(PUSH, "      Safety Factor: 0.9", "0.3"));
    let summary = sim.run(&mut |_| {}).unwrap();
    assert_eq!(summary.steps, 2217);
}

#[test]
fn a_point_dragged_past_its_horizon_in_one_step_stops_a_run_that_stops_on_instability() {
    // u = 10⁷ t moves the left face 10 per step of 10⁻⁶ away from the rest of the bar, more
    // than the horizon 1.75.
    let pull = r#"    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0e7*t""#;
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(pull, "      Fixed dt: 1.0e-6", "1.0e-5"));
    sim.set_stop_on_instability(true);
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 1);
    let text = err.to_string();
    let peridigm::Error::RunawayPoint {
        step,
        point,
        neighbor,
        distance,
        horizon,
        ..
    } = err
    else {
        panic!("{text}");
    };
    // Point 1 (dragged) ran away from a neighbour that stayed put.
    assert_eq!((step, point), (1, 1), "{text}");
    assert!(![1, 5, 9, 13].contains(&neighbor), "{text}");
    assert!((distance - 10.0).abs() < 1e-9, "{text}");
    assert_eq!(horizon, 1.75);
    assert!(text.contains("more than its horizon"), "{text}");
    initial_and_stop_frames(dir.path(), 1.0e-6);
}

#[test]
fn a_nan_force_stops_the_run_before_its_frame() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(PUSH, "      Fixed dt: 1.0e-6", "1.0e-5"));
    // A NaN velocity makes the point's position, then every force on and from it, NaN in
    // the first step.
    sim.world_mut()
        .resource_mut::<components::point::Kinematics>()
        .velocity[3]
        .x = f64::NAN;
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 1);
    assert!(
        matches!(
            err,
            peridigm::Error::NonFinite {
                field: "Force_Density",
                ..
            }
        ),
        "{err}"
    );
    assert!(
        matches!(err, peridigm::Error::NonFinite { step: 1, .. }),
        "{err}"
    );
    // The frames before the NaN (the initial one) are kept and readable.
    let file = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(file.times, vec![0.0]);
}

/// Runs `sim`, collecting its warnings.
fn run_collecting(
    sim: &mut Simulation,
) -> (
    Result<peridigm::run::RunSummary, peridigm::Error>,
    Vec<String>,
) {
    let warnings = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let sink = std::rc::Rc::clone(&warnings);
    sim.set_warning_handler(move |w| sink.borrow_mut().push(w.to_string()));
    let result = sim.run(&mut |_| {});
    let warnings = warnings.borrow().clone();
    (result, warnings)
}

#[test]
fn a_point_dragged_past_its_horizon_warns_once_and_the_run_goes_on() {
    // The dragged bar of the test above, by default: one warning with the point, the step
    // and the time steps, then the run reaches its Final Time (10 steps), though the left
    // face runs away in every step.
    let pull = r#"    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0e7*t""#;
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(pull, "      Fixed dt: 1.0e-6", "1.0e-5"));
    let (result, warnings) = run_collecting(&mut sim);
    let summary = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.steps, 10);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    for fragment in [
        "step 1 (t = 1e-6): point 1 moved 1e1 relative to its bonded neighbour",
        "more than its horizon 1.75e0",
        "The time step is 1e-6 and the stable estimate is",
        "The run goes on",
        "--stop-on-instability",
    ] {
        assert!(w.contains(fragment), "missing {fragment:?} in {w}");
    }
    let file = read_exodus(&dir.path().join("bar.e")).unwrap();
    // Only the frequency's frames (1000): the initial one; the warning forces none.
    assert_eq!(file.times, vec![0.0]);
}

#[test]
fn energy_growing_without_load_warns_once_then_a_nan_force_still_stops_the_run() {
    // The unstable bar (Δt 6.7 × the stable step) by default: one warning when the kinetic
    // energy passes 2 E₀, the run goes on while the energy grows by a factor per step until
    // the forces overflow, and the non-finite force ends it (exit 1) with the initial frame
    // kept readable.
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(dir.path(), &bar(PUSH, "      Fixed dt: 1.0e-3", "10.0"));
    let (result, warnings) = run_collecting(&mut sim);
    let err = result.unwrap_err();
    assert_eq!(err.exit_code(), 1);
    let peridigm::Error::NonFinite { step, .. } = err else {
        panic!("{err}");
    };
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    assert!(w.contains("the kinetic energy is"), "{w}");
    assert!(
        w.contains("more than 2 times the 1.56e4 the run started with"),
        "{w}"
    );
    let warned_at: u64 = w["step ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        warned_at < step,
        "warned at step {warned_at}, stopped at {step}"
    );
    let file = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(file.times, vec![0.0]);
}

//! Output that survives a crash: a run killed with SIGKILL mid-run leaves an Exodus file that
//! opens and holds every frame written before the kill, each one complete (equal to the same
//! frame of an uninterrupted run), and its newest periodic restart state resumes the run to
//! the same frames an uninterrupted run writes.
//!
//! When `PERIDIGM_VTK_PYTHON` names a Python with vtk and netCDF4 (see `tests/decks.rs`), the
//! killed file is also opened with VTK's Exodus reader, which ParaView uses.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use peridigm::exodus::{ExodusFile, read_exodus};

/// Δt = 2⁻¹⁷ s, so every t = kΔt is exact.
const DT: f64 = 7.62939453125e-6;

/// A 8×8×8 LPS block with a smooth initial velocity, output every 20 steps, a restart state
/// every 100 steps, and far more steps than the test lets it run.
///
/// Nothing here may depend on the machine's speed: the killed run is long enough (10^9 steps)
/// that no machine finishes it, and the poll accepts whichever periodic restart state exists
/// (the run keeps only the newest, so a fast run may have replaced `restart-000001` before the
/// first poll).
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
    Output Filename: "crash"
    Output Frequency: 20
    Output Variables:
      Displacement: true
      Velocity: true
      Force_Density: true
      Dilatation: true
      Global_Kinetic_Energy: true
"#
    );
    if restart {
        d.push_str("  Restart:\n    Restart: true\n    Restart Frequency: 100\n");
    }
    d
}

fn run(dir: &Path, text: &str) {
    std::fs::write(dir.join("deck.yaml"), text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn same_frame(a: &ExodusFile, b: &ExodusFile, step: usize) {
    assert_eq!(
        a.times[step].to_bits(),
        b.times[step].to_bits(),
        "time of frame {step}"
    );
    for k in 0..a.nodal_var_names.len() {
        let (x, y) = (a.nodal_values(step, k), b.nodal_values(step, k));
        assert!(
            x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()),
            "frame {step}, {}",
            a.nodal_var_names[k]
        );
    }
    for k in 0..a.element_var_names.len() {
        assert_eq!(
            a.element_var(step, k),
            b.element_var(step, k),
            "frame {step}"
        );
    }
    assert_eq!(a.global_vars(step), b.global_vars(step), "frame {step}");
}

fn vtk_check(file: &Path) {
    let Some(python) = std::env::var_os("PERIDIGM_VTK_PYTHON").map(PathBuf::from) else {
        eprintln!(
            "note: PERIDIGM_VTK_PYTHON is not set, so the killed file is not opened with VTK"
        );
        return;
    };
    let tools = std::env::var_os("PERIDIGM_TOOLS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/tools")));
    let out = Command::new(python)
        .arg(tools.join("read_exodus.py"))
        .arg(file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "VTK cannot open the killed file: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_killed_run_leaves_every_written_frame_and_resumes_from_its_restart_state() {
    let dir = tempfile::tempdir().unwrap();
    let long = deck(0.0, 1e9 * DT, true);
    std::fs::write(dir.path().join("deck.yaml"), &long).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let file = dir.path().join("crash.e");
    let has_restart_state = || {
        std::fs::read_dir(dir.path()).is_ok_and(|entries| {
            entries.filter_map(Result::ok).any(|e| {
                e.file_name().to_string_lossy().starts_with("restart-")
                    && e.path().join("state.bin").is_file()
            })
        })
    };
    let started = Instant::now();
    // Poll until the file holds 6 frames (100 steps) and a periodic restart state exists.
    let seen = loop {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no frames after two minutes"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        if has_restart_state()
            && let Ok(f) = read_exodus(&file)
            && f.num_steps() >= 6
        {
            break f.num_steps();
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();

    let killed = read_exodus(&file).expect("the killed run's file opens");
    assert!(
        killed.num_steps() >= seen,
        "{} frames, {seen} seen before the kill",
        killed.num_steps()
    );
    vtk_check(&file);

    // The newest restart state (the run keeps one periodic state: restart-000001 may have been
    // replaced by a later one before the kill).
    let states: Vec<PathBuf> = {
        let mut v: Vec<PathBuf> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("restart-")
            })
            .collect();
        v.sort();
        v
    };
    // One periodic state; two if the kill fell between writing a new one and removing the
    // one before it.
    assert!(
        (1..=2).contains(&states.len()),
        "periodic states: {states:?}"
    );
    let newest = states.last().unwrap();
    let text = std::fs::read_to_string(newest.join("currentTime.txt")).unwrap();
    let t_saved: f64 = text.lines().nth(1).unwrap().parse().unwrap();
    let saved_step = (t_saved / DT).round() as u64;
    assert_eq!(saved_step % 100, 0);
    assert_eq!(t_saved, saved_step as f64 * DT);

    // An uninterrupted run long enough to cover both the killed file and the resumed run.
    let end_step = (killed.num_steps() as u64 * 20).max(saved_step) + 200;
    let tf = end_step as f64 * DT;
    let reference_dir = tempfile::tempdir().unwrap();
    run(reference_dir.path(), &deck(0.0, tf, false));
    let reference = read_exodus(&reference_dir.path().join("crash.e")).unwrap();
    assert_eq!(reference.num_steps() as u64, end_step / 20 + 1);
    for step in 0..killed.num_steps() {
        same_frame(&killed, &reference, step);
    }

    // Resume from the saved state: the continued file is the uninterrupted run's file.
    run(dir.path(), &deck(t_saved, tf, true));
    let resumed = read_exodus(&file).unwrap();
    assert_eq!(resumed.num_steps(), reference.num_steps());
    for step in 0..resumed.num_steps() {
        same_frame(&resumed, &reference, step);
    }
    // The CSV time series too: the rows written after the saved state were cut and rewritten.
    let csv = std::fs::read_to_string(dir.path().join("crash.csv")).unwrap();
    let csv_reference = std::fs::read_to_string(reference_dir.path().join("crash.csv")).unwrap();
    assert_eq!(csv, csv_reference);
}

//! Restart (Users Guide §3.10.1, spec §12): a run of 2N steps and a run of N steps followed by
//! a restarted run of N more give byte-identical last frames, and restart states from another
//! model, another format version, or damaged ones are clear errors.
//!
//! The problem exercises every kind of state the build has: an LPS bar (Critical Stretch
//! damage, so bonds break and bond damage must carry over) pulled at one end by a
//! time-dependent prescribed displacement, under a time-dependent body force. Δt = 2⁻¹⁶ s is a
//! power of two, so t = kΔt is exact and the split deck's `Initial Time` equals the saved time.
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};
use peridigm::run::Simulation;

/// N = 64 steps of Δt = 2⁻¹⁶: the split point 2⁻¹⁰ s, the end 2⁻⁹ s.
const HALF: &str = "0.0009765625";
const FULL: &str = "0.001953125";

fn deck(t0: &str, tf: &str, restart: bool, extra_output: bool) -> String {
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
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 8
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 2.0e-5
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Damage Model: "Brittle"
      Horizon: 1.75
  Boundary Conditions:
    Right End Node Set: "29 30 31 32"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Right End Node Set"
      Coordinate: "x"
      Value: "0.1*t"
    Sag:
      Type: "Body Force"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "-1.0e9*t"
  Solver:
    Initial Time: {t0}
    Final Time: {tf}
    Verlet:
      Fixed dt: 1.52587890625e-5
  Compute Class Parameters:
    Pull Force:
      Compute Class: "Node_Set_Data"
      Calculation Type: "Sum"
      Node Set: "Right End Node Set"
      Variable: "Force"
      Output Label: "Pull_Force"
  Output:
    Output Filename: "bar"
    Output Frequency: 8
    Output Variables:
      Displacement: true
      Velocity: true
      Acceleration: true
      Force_Density: true
      External_Force_Density: true
      Damage: true
      Dilatation: true
      Global_Kinetic_Energy: true
      Global_Strain_Energy: true
      Pull_Force: true
"#
    );
    if extra_output {
        d.push_str(
            "  Output Second Half:\n    Output Filename: \"second_half\"\n    Output Frequency: 8\n    Output Variables:\n      Displacement: true\n      Velocity: true\n      Damage: true\n      Pull_Force: true\n",
        );
    }
    if restart {
        d.push_str("  Restart:\n    Restart: true\n");
    }
    d
}

fn run_in(dir: &Path, text: &str) -> Result<Simulation, peridigm::Error> {
    let deck = peridigm::deck::parse_yaml(text, Path::new("restart.yaml")).unwrap();
    let mut sim = Simulation::prepare(&deck, dir, dir)?;
    sim.run(&mut |_| {})?;
    Ok(sim)
}

/// Every value of frame `step` of `a` equals frame `step_b` of `b` to the bit.
fn same_frame(a: &ExodusFile, step: usize, b: &ExodusFile, step_b: usize) {
    assert_eq!(a.times[step].to_bits(), b.times[step_b].to_bits());
    for (k, name) in a.nodal_var_names.iter().enumerate() {
        let kb = b.nodal_var_names.iter().position(|n| n == name).unwrap();
        let (x, y) = (a.nodal_values(step, k), b.nodal_values(step_b, kb));
        assert!(
            x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()),
            "{name}"
        );
    }
    for (k, name) in a.element_var_names.iter().enumerate() {
        let kb = b.element_var_names.iter().position(|n| n == name).unwrap();
        let (x, y) = (a.element_var(step, k), b.element_var(step_b, kb));
        assert!(
            x.iter()
                .zip(&y)
                .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits)),
            "{name}"
        );
    }
    for (k, name) in a.global_var_names.iter().enumerate() {
        let kb = b.global_var_names.iter().position(|n| n == name).unwrap();
        assert_eq!(
            a.global_vars(step)[k].to_bits(),
            b.global_vars(step_b)[kb].to_bits(),
            "{name}"
        );
    }
}

#[test]
fn two_halves_with_a_restart_equal_one_run_to_the_bit() {
    let full_dir = tempfile::tempdir().unwrap();
    run_in(full_dir.path(), &deck("0.0", FULL, false, false)).unwrap();
    let full = read_exodus(&full_dir.path().join("bar.e")).unwrap();
    assert_eq!(full.num_steps(), 17, "frames at steps 0, 8, …, 128");
    let damage = full
        .element_var_names
        .iter()
        .position(|n| n == "Damage")
        .unwrap();
    let broken = full
        .element_var(16, damage)
        .iter()
        .filter(|d| d.unwrap() > 0.0)
        .count();
    assert!(
        broken > 0,
        "bonds break, so bond damage must carry over the restart"
    );

    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), &deck("0.0", HALF, true, false)).unwrap();
    assert!(dir.path().join("restart-000001/state.bin").is_file());
    let time = std::fs::read_to_string(dir.path().join("restart-000001/currentTime.txt")).unwrap();
    assert_eq!(time, format!("Current time is\n{HALF}\n"));
    let sim = run_in(dir.path(), &deck(HALF, FULL, true, true)).unwrap();
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.contains("resuming from") && n.contains("restart-000001")),
        "{:?}",
        sim.notes()
    );
    assert!(dir.path().join("restart-000002/state.bin").is_file());

    // The continued file is the one-run file: same frames, and the same bytes for the last.
    let continued = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(continued.num_steps(), 17);
    for step in 0..17 {
        same_frame(&continued, step, &full, step);
    }
    let a = std::fs::read(dir.path().join("bar.e")).unwrap();
    let b = std::fs::read(full_dir.path().join("bar.e")).unwrap();
    assert_eq!(a.len(), b.len());
    let frame_bytes = record_bytes(&full);
    assert_eq!(
        a[a.len() - frame_bytes..],
        b[b.len() - frame_bytes..],
        "last frame bytes"
    );
    // The CSV carries on too: 17 rows, equal to the one-run CSV.
    let csv_a = std::fs::read_to_string(dir.path().join("bar.csv")).unwrap();
    let csv_b = std::fs::read_to_string(full_dir.path().join("bar.csv")).unwrap();
    assert_eq!(csv_a, csv_b);

    // A stream new in the second run starts at the restart state (Peridigm's behaviour) and
    // ends on the same last frame.
    let second = read_exodus(&dir.path().join("second_half.e")).unwrap();
    assert_eq!(second.num_steps(), 9);
    assert_eq!(second.times[0], 0.0009765625);
    same_frame(&second, 8, &full, 16);
}

/// Bytes of one frame (a CDF-2 record): the time, the globals, every nodal variable over the
/// nodes and every element variable over the elements, all doubles (every block holds every
/// element variable here).
fn record_bytes(f: &ExodusFile) -> usize {
    8 * (1
        + f.global_var_names.len()
        + f.num_nodes() * f.nodal_var_names.len()
        + f.num_elements() * f.element_var_names.len())
}

#[test]
fn a_deck_starting_elsewhere_runs_afresh_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), &deck("0.0", HALF, true, false)).unwrap();
    // Repeating the first run: Initial Time 0 matches no saved state.
    let sim = run_in(dir.path(), &deck("0.0", HALF, true, false)).unwrap();
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.contains("starts afresh") && n.contains("restart-000001")),
        "{:?}",
        sim.notes()
    );
    assert!(
        dir.path().join("restart-000002").is_dir(),
        "numbered one past the highest"
    );
}

#[test]
fn restart_states_of_another_model_version_or_damaged_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), &deck("0.0", HALF, true, false)).unwrap();
    let state = dir.path().join("restart-000001/state.bin");
    let good = std::fs::read(&state).unwrap();

    let other =
        deck(HALF, FULL, true, false).replace("Bulk Modulus: 130.0e9", "Bulk Modulus: 140.0e9");
    let err = run_in(dir.path(), &other).err().unwrap().to_string();
    assert!(
        err.contains("restart-000001") && err.contains("another model"),
        "{err}"
    );
    let other = deck(HALF, FULL, true, false)
        .replace("Number Points X: 8", "Number Points X: 7")
        .replace("X Length: 8.0", "X Length: 7.0")
        .replace("\"29 30 31 32\"", "\"25 26 27 28\"");
    let err = run_in(dir.path(), &other).err().unwrap().to_string();
    assert!(
        err.contains("another model") && err.contains("points"),
        "{err}"
    );

    let mut bad = good.clone();
    bad[8..12].copy_from_slice(&99u32.to_le_bytes());
    std::fs::write(&state, &bad).unwrap();
    let err = run_in(dir.path(), &deck(HALF, FULL, true, false))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("format version 99") && err.contains("reads version 1"),
        "{err}"
    );

    let mut bad = good.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x40;
    std::fs::write(&state, &bad).unwrap();
    let err = run_in(dir.path(), &deck(HALF, FULL, true, false))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("damaged or incomplete"), "{err}");

    std::fs::write(&state, &good[..good.len() - 100]).unwrap();
    let err = run_in(dir.path(), &deck(HALF, FULL, true, false))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("damaged or incomplete"), "{err}");

    std::fs::write(&state, b"not a restart file at all").unwrap();
    let err = run_in(dir.path(), &deck(HALF, FULL, true, false))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("not a peridigm restart file"), "{err}");

    // With the good file back the same deck resumes.
    std::fs::write(&state, &good).unwrap();
    run_in(dir.path(), &deck(HALF, FULL, true, false)).unwrap();
}

#[test]
fn restart_keyword_errors_name_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let text = deck("0.0", HALF, false, false) + "  Restart:\n    Restart Frequency: 0\n";
    let err = run_in(dir.path(), &text).err().unwrap().to_string();
    assert!(
        err.contains("restart.yaml:") && err.contains("Restart Frequency"),
        "{err}"
    );
    let text = deck("0.0", HALF, false, false) + "  Restart:\n    Restart Frequncy: 10\n";
    let err = run_in(dir.path(), &text).err().unwrap().to_string();
    assert!(err.contains("did you mean 'Restart Frequency'"), "{err}");
}

/// `Restart: true` at the top level works as the list does; `Restart: false` (list or bool)
/// turns it off.
#[test]
fn restart_true_and_false_forms() {
    let dir = tempfile::tempdir().unwrap();
    run_in(
        dir.path(),
        &(deck("0.0", HALF, false, false) + "  Restart: false\n"),
    )
    .unwrap();
    let text = deck("0.0", HALF, false, false) + "  Restart:\n    Restart: false\n";
    run_in(dir.path(), &text).unwrap();
    assert!(!dir.path().join("restart-000001").exists());
    run_in(
        dir.path(),
        &(deck("0.0", HALF, false, false) + "  Restart: true\n"),
    )
    .unwrap();
    assert!(dir.path().join("restart-000001/state.bin").is_file());
}

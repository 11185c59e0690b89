//! Start-up warnings and notes a new user meets (issue 21 item 5), found setting up a 2-D plane
//! stress plate of one layer of points: each is a `warning:` or `note:` line whose text is
//! asserted here, and none stops the run.
use std::path::Path;
use std::process::{Command, Output};

/// A 20 × 20 plate of one 1 mm layer of points, 1 mm apart, planar PMB steel; `{HEIGHT}`,
/// `{HORIZON}`, `{VERLET}` and `{FREQUENCY}` are filled in by the tests.
const PLATE: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 0.02
      Y Length: 0.02
      Z Length: 0.001
      Number Points X: 20
      Number Points Y: 20
      Number Points Z: 1
  Materials:
    Steel:
      Material Model: "Elastic Bond Based"
      Plane Stress: true
      Height: {HEIGHT}
      Density: 7800.0
      Young's Modulus: 190.0e9
  Blocks:
    Plate:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: {HORIZON}
  Boundary Conditions:
    Stretch:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0e-3*x"
  Solver:
    Final Time: 2.0e-6
    Verlet:
      {VERLET}
  Output:
    Output Filename: "plate"
    Output Frequency: {FREQUENCY}
    Output Variables:
      Displacement: true
      Global_Kinetic_Energy: true
"#;

fn plate(height: &str, horizon: &str, verlet: &str, frequency: u32) -> String {
    PLATE
        .replace("{HEIGHT}", height)
        .replace("{HORIZON}", horizon)
        .replace("{VERLET}", verlet)
        .replace("{FREQUENCY}", &frequency.to_string())
}

fn run(dir: &Path, deck: &str, args: &[&str]) -> (Output, String) {
    std::fs::write(dir.join("plate.yaml"), deck).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("plate.yaml")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "warnings never stop a run: {stderr}");
    (out, stderr)
}

fn warnings(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .collect()
}

#[test]
fn a_step_above_the_planar_bound_warns_with_the_ratio_and_a_safe_value() {
    // δ = 4.01h: Peridigm's estimate is sqrt(2·4.01/3) = 1.635 times the planar bound at every
    // point, times the safety factor 0.9 is 1.472; floor(100/1.635)/100 = 0.61 is safe.
    let dir = tempfile::tempdir().unwrap();
    let (_, stderr) = run(
        dir.path(),
        &plate("0.001", "0.00401", "Safety Factor: 0.9", 4),
        &[],
    );
    let w = warnings(&stderr);
    assert_eq!(w.len(), 1, "{stderr}");
    assert!(
        w[0].starts_with("warning: plate.yaml:35:5: the time step "),
        "{stderr}"
    );
    for part in [
        "is 1.472 times the stable step",
        "of the planar `Elastic Bond Based` model (its micromodulus 12K/(πhδ³))",
        "sqrt(2δ/(3h)) times too large",
        "use `Safety Factor: 0.61` (or `Fixed dt: ",
    ] {
        assert!(w[0].contains(part), "missing {part:?}: {stderr}");
    }
    // The suggested safety factor is quiet.
    let (_, stderr) = run(
        dir.path(),
        &plate("0.001", "0.00401", "Safety Factor: 0.61", 4),
        &[],
    );
    assert!(warnings(&stderr).is_empty(), "{stderr}");
}

#[test]
fn a_fixed_step_above_the_planar_bound_suggests_a_fixed_step() {
    let dir = tempfile::tempdir().unwrap();
    let (_, stderr) = run(
        dir.path(),
        &plate("0.001", "0.00401", "Fixed dt: 5.0e-7", 4),
        &[],
    );
    let w = warnings(&stderr);
    assert_eq!(w.len(), 1, "{stderr}");
    assert!(w[0].contains("the time step 5e-7 is "), "{stderr}");
    assert!(w[0].contains("use `Fixed dt: 2.9"), "{stderr}");
}

#[test]
fn a_height_far_from_the_layer_thickness_warns() {
    // Height 19 mm over a 1 mm layer: the layer is 1/19 = 0.053 times as stiff. The planar
    // bound then grows by sqrt(19), so the default step is below it: only this warning.
    let dir = tempfile::tempdir().unwrap();
    let (_, stderr) = run(
        dir.path(),
        &plate("0.019", "0.00401", "Safety Factor: 0.9", 4),
        &[],
    );
    let w = warnings(&stderr);
    assert_eq!(w.len(), 1, "{stderr}");
    for part in [
        "warning: plate.yaml:19:7: block `block_1`: `Height` 1.9000e-2 of material `Steel` is \
         19.000 times the thickness of its one layer of points (1.0000e-3",
        "the layer is 0.053 times as stiff as its elastic constants say",
        "give `Height: 1.0000e-3`",
    ] {
        assert!(w[0].contains(part), "missing {part:?}: {stderr}");
    }
    // Within a factor 2 of the layer: quiet.
    let (_, stderr) = run(
        dir.path(),
        &plate("0.0015", "0.00401", "Safety Factor: 0.5", 4),
        &[],
    );
    assert!(warnings(&stderr).is_empty(), "{stderr}");
}

#[test]
fn a_horizon_of_whole_spacings_warns_about_rounding_and_suggests_a_larger_one() {
    let dir = tempfile::tempdir().unwrap();
    let (out, stderr) = run(
        dir.path(),
        &plate("0.001", "0.004", "Safety Factor: 0.5", 4),
        &[],
    );
    let w = warnings(&stderr);
    assert_eq!(w.len(), 1, "{stderr}");
    let w = w[0];
    assert!(
        w.starts_with("warning: plate.yaml:26:7: block `block_1`: "),
        "{stderr}"
    );
    // "<ties> of its <bonds> bonds are as long as the horizon": the bonds are the run's.
    let words: Vec<&str> = w.split_whitespace().collect();
    let at = words.iter().position(|&x| x == "of").unwrap();
    let ties: usize = words[at - 1].parse().unwrap();
    let bonds: usize = words[at + 2].parse().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!("{bonds} bonds")),
        "{stdout} / {stderr}"
    );
    // The lattice has 4 ties per point at most, and PdQuickGrid's rounding keeps some.
    assert!(ties > 0 && ties <= 4 * 400, "{ties}");
    for part in [
        "bonds are as long as the horizon to within 1e-9 relative",
        "depends on the rounding of the coordinates",
        "take a horizon slightly larger, e.g. `Horizon: 4.010e-3`",
    ] {
        assert!(w.contains(part), "missing {part:?}: {stderr}");
    }
}

#[test]
fn a_final_step_between_frames_is_noted_and_write_last_frame_writes_it() {
    // Four steps and a frame every third: frames of steps 0 and 3, the last step is not
    // written (as in Peridigm) unless --write-last-frame.
    let dir = tempfile::tempdir().unwrap();
    let deck = plate("0.001", "0.00401", "Fixed dt: 2.5e-7", 3);
    let deck = deck.replace("Final Time: 2.0e-6", "Final Time: 1.1e-6");
    let (out, stderr) = run(dir.path(), &deck, &[]);
    let note = stderr
        .lines()
        .find(|l| l.contains("Output Frequency"))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(note.starts_with("note: `Output` (./plate.e): `Output Frequency: 3` does not divide the run's 4 steps, so its last frame is 1 step before the end and the final state is not written (as in Peridigm); `--write-last-frame` writes it too"), "{note}");
    let file = peridigm::exodus::read_exodus(&dir.path().join("plate.e")).unwrap();
    assert_eq!(file.times, vec![0.0, 3.0 * 2.5e-7]);
    // The summary line names the step.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("4 steps (Verlet dt = 2.5e-7) in "),
        "{stdout}"
    );
    let (_, _) = run(dir.path(), &deck, &["--write-last-frame"]);
    let file = peridigm::exodus::read_exodus(&dir.path().join("plate.e")).unwrap();
    assert_eq!(file.times, vec![0.0, 3.0 * 2.5e-7, 4.0 * 2.5e-7]);
    let csv = std::fs::read_to_string(dir.path().join("plate.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    // A frequency that divides the steps: no note.
    let (_, stderr) = run(
        dir.path(),
        &deck.replace("Frequency: 3", "Frequency: 2"),
        &[],
    );
    assert!(!stderr.contains("Output Frequency"), "{stderr}");
}

/// The tie count and bond count out of a tie warning: "<ties> of its <bonds> bonds".
fn ties_and_bonds(stderr: &str) -> (usize, usize) {
    let w = warnings(stderr)
        .into_iter()
        .find(|w| w.contains("as long as the horizon"))
        .unwrap_or_else(|| panic!("no tie warning: {stderr}"));
    let words: Vec<&str> = w.split_whitespace().collect();
    let at = words.iter().position(|&x| x == "of").unwrap();
    (
        words[at - 1].parse().unwrap(),
        words[at + 2].parse().unwrap(),
    )
}

#[test]
fn the_same_lattice_as_a_text_file_warns_too_and_differs_by_ties_only() {
    // The plate's points written as a text file: both discretizations warn, and their bond
    // counts differ by exactly the ties each kept (rounding decided them).
    let dir = tempfile::tempdir().unwrap();
    let mut points = String::new();
    for j in 0..20 {
        for i in 0..20 {
            points.push_str(&format!(
                "{} {} 0.0005 1 1e-9\n",
                (i as f64 + 0.5) * 1e-3,
                (j as f64 + 0.5) * 1e-3
            ));
        }
    }
    std::fs::write(dir.path().join("plate.txt"), points).unwrap();
    let grid = plate("0.001", "0.004", "Safety Factor: 0.5", 4);
    let start = grid.find("  Discretization:").unwrap();
    let end = grid.find("  Materials:").unwrap();
    let text = format!(
        "{}  Discretization:\n    Type: \"Text File\"\n    Input Mesh File: \"plate.txt\"\n{}",
        &grid[..start],
        &grid[end..]
    );
    let (_, stderr) = run(dir.path(), &grid, &[]);
    let (grid_ties, grid_bonds) = ties_and_bonds(&stderr);
    let (_, stderr) = run(dir.path(), &text, &[]);
    let (text_ties, text_bonds) = ties_and_bonds(&stderr);
    assert_eq!(
        text_bonds as i64 - grid_bonds as i64,
        text_ties as i64 - grid_ties as i64
    );
    assert!(grid_ties > 0 && text_ties > 0);
}

/// `PLATE`'s 20 × 20 points as `Elastic` (LPS) steel, layer thickness `{THICK}`, δ = 3.01 mm.
fn lps_plate(thickness: &str, verlet: &str, final_time: &str) -> String {
    plate("0.001", "0.00301", verlet, 100_000)
        .replace("Z Length: 0.001", &format!("Z Length: {thickness}"))
        .replace(
            "Material Model: \"Elastic Bond Based\"\n      Plane Stress: true\n      Height: 0.001\n",
            "Material Model: \"Elastic\"\n      Poisson's Ratio: 0.3\n",
        )
        .replace("Final Time: 2.0e-6", &format!("Final Time: {final_time}"))
}

#[test]
fn a_step_above_the_stable_step_of_an_lps_layer_warns_and_the_bound_is_the_true_one() {
    let dir = tempfile::tempdir().unwrap();
    // Peridigm's estimate (Safety Factor 1) over a 1 mm and a 0.1 mm layer: the model's own
    // bound, 2.654e-7 s, is the same for both (LPS force K V_j/m_i does not depend on the
    // thickness), Peridigm's estimate grows by sqrt(10).
    for (thickness, ratio, factor) in [("0.001", "1.150", "0.82"), ("0.0001", "3.636", "0.26")] {
        let (_, stderr) = run(
            dir.path(),
            &lps_plate(thickness, "Safety Factor: 1.0", "2.0e-6"),
            &[],
        );
        let w: Vec<&str> = warnings(&stderr)
            .into_iter()
            .filter(|w| w.contains("stable step 2.65"))
            .collect();
        assert_eq!(w.len(), 1, "{stderr}");
        for part in [
            "warning: plate.yaml:34:5: the time step ",
            &format!("is {ratio} times the stable step 2.65"),
            "an `Elastic` block is one layer of points",
            &format!("use `Safety Factor: {factor}` (or `Fixed dt: 2.52"),
        ] {
            assert!(w[0].contains(part), "missing {part:?}: {stderr}");
        }
    }
    // The bound is where the run turns unstable: 2 % under it 1,500 steps stay quiet, 1 % over
    // it the kinetic energy of a free body grows within 75 steps (the instability warning; at
    // 1,500 steps it is NaN).
    let (_, stderr) = run(
        dir.path(),
        &lps_plate("0.001", "Fixed dt: 2.60e-7", "4.0e-4"),
        &[],
    );
    assert!(warnings(&stderr).is_empty(), "{stderr}");
    let (_, stderr) = run(
        dir.path(),
        &lps_plate("0.001", "Fixed dt: 2.68e-7", "2.0e-5"),
        &[],
    );
    let w = warnings(&stderr);
    assert_eq!(w.len(), 2, "{stderr}");
    assert!(w[0].contains("is 1.010 times the stable step"), "{stderr}");
    assert!(w[1].contains("the kinetic energy is"), "{stderr}");
    // A plate of three layers is not one layer: Peridigm's estimate stands, no warning.
    let three = lps_plate("0.003", "Safety Factor: 1.0", "2.0e-6")
        .replace("Number Points Z: 1", "Number Points Z: 3");
    let (_, stderr) = run(dir.path(), &three, &[]);
    assert!(!stderr.contains("of the model's own stiffness"), "{stderr}");
}

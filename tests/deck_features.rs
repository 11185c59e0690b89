//! Deck keywords end to end, one behaviour per test: each deck is run through the library and
//! its Exodus output read back (spec sections cited per test).
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

/// Runs a YAML deck in a fresh directory holding `files`, returning the directory and output.
fn run_yaml(deck: &str, files: &[(&str, &str)]) -> (tempfile::TempDir, Result<(), String>) {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let result = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml"))
        .map_err(|e| e.to_string())
        .and_then(|d| {
            peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
                .map_err(|e| e.to_string())
        })
        .and_then(|mut s| s.run(&mut |_| {}).map(|_| ()).map_err(|e| e.to_string()));
    (dir, result)
}

fn read(dir: &tempfile::TempDir, name: &str) -> ExodusFile {
    read_exodus(&dir.path().join(name)).unwrap()
}

fn nodal(f: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no {name}"));
    f.nodal_var(step, k)
}

fn element(f: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no {name}"));
    f.element_var(step, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

/// A 4×1×1 line of unit cells (horizon 1.5), with `bc` as the Boundary Conditions body,
/// `solver` as the whole solver list and `output` as the whole output list.
fn line_deck(bc: &str, solver: &str, output: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    Influence Function: "One"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 4
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 1.0
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.5
  Boundary Conditions:
{bc}
{solver}
{output}
"#
    )
}

const SOLVER: &str = "  Solver:\n    Final Time: 1.0\n    Verlet:\n      Fixed dt: 0.25";
const OUTPUT: &str = "  Output:\n    Output Filename: \"out\"\n    Output Frequency: 1\n    Output Variables:\n      Velocity: true\n      Displacement: true";

#[test]
fn numeric_value_keeps_every_digit() {
    // Peridigm rounds a double Value to 6 significant digits (spec §8.2); we keep them all.
    let bc = "    Push:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"y\"\n      Value: 1.234567891e-3";
    let (dir, r) = run_yaml(&line_deck(bc, SOLVER, OUTPUT), &[]);
    r.unwrap();
    assert_eq!(
        nodal(&read(&dir, "out.e"), 0, "VelocityY"),
        vec![1.234567891e-3; 4]
    );
}

#[test]
fn coordinate_defaults_to_x_and_underscore_types_are_accepted() {
    // BC Type is normalised like node-set names (spec §8.2); Coordinate defaults to x.
    let bc = "    Push:\n      Type: \"initial_velocity\"\n      Node Set: \"Full Domain\"\n      Value: \"2.0\"";
    let (dir, r) = run_yaml(&line_deck(bc, SOLVER, OUTPUT), &[]);
    r.unwrap();
    assert_eq!(nodal(&read(&dir, "out.e"), 0, "VelocityX"), vec![2.0; 4]);
}

#[test]
fn all_sets_is_the_union_of_the_node_sets() {
    let bc = "    A Node Set: \"1\"\n    B Node Set: \"3 4\"\n    Push:\n      Type: \"Initial Velocity\"\n      Node Set: \"All Sets\"\n      Coordinate: \"z\"\n      Value: \"1.0\"";
    let (dir, r) = run_yaml(&line_deck(bc, SOLVER, OUTPUT), &[]);
    r.unwrap();
    assert_eq!(
        nodal(&read(&dir, "out.e"), 0, "VelocityZ"),
        vec![1.0, 0.0, 1.0, 1.0]
    );
}

#[test]
fn node_set_files_take_several_ids_per_line_and_skip_comments() {
    // Lines starting with #, / or * are comments (spec §8.1).
    let bc = "    A Node Set: \"ids.txt\"\n    Push:\n      Type: \"Initial Velocity\"\n      Node Set: \"A Node Set\"\n      Coordinate: \"x\"\n      Value: \"1.0\"";
    let (dir, r) = run_yaml(
        &line_deck(bc, SOLVER, OUTPUT),
        &[("ids.txt", "# ids\n/ more\n* and more\n2 4\n\n1\n")],
    );
    r.unwrap();
    assert_eq!(
        nodal(&read(&dir, "out.e"), 0, "VelocityX"),
        vec![1.0, 1.0, 0.0, 1.0]
    );
}

#[test]
fn xml_entities_are_decoded_in_expressions() {
    let deck = r#"<ParameterList>
  <ParameterList name="Discretization">
    <Parameter name="Type" type="string" value="PdQuickGrid"/>
    <ParameterList name="TensorProduct3DMeshGenerator">
      <Parameter name="X Origin" type="double" value="0.0"/>
      <Parameter name="Y Origin" type="double" value="0.0"/>
      <Parameter name="Z Origin" type="double" value="0.0"/>
      <Parameter name="X Length" type="double" value="4.0"/>
      <Parameter name="Y Length" type="double" value="1.0"/>
      <Parameter name="Z Length" type="double" value="1.0"/>
      <Parameter name="Number Points X" type="int" value="4"/>
      <Parameter name="Number Points Y" type="int" value="1"/>
      <Parameter name="Number Points Z" type="int" value="1"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Materials">
    <ParameterList name="M">
      <Parameter name="Material Model" type="string" value="Elastic"/>
      <Parameter name="Density" type="double" value="1.0"/>
      <Parameter name="Bulk Modulus" type="double" value="1.0"/>
      <Parameter name="Shear Modulus" type="double" value="1.0"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Blocks">
    <ParameterList name="B">
      <Parameter name="Block Names" type="string" value="block_1"/>
      <Parameter name="Material" type="string" value="M"/>
      <Parameter name="Horizon" type="double" value="1.5"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Boundary Conditions">
    <ParameterList name="Push">
      <Parameter name="Type" type="string" value="Initial Velocity"/>
      <Parameter name="Node Set" type="string" value="Full Domain"/>
      <Parameter name="Coordinate" type="string" value="x"/>
      <Parameter name="Value" type="string" value="(x &gt; 2.0) &amp;&amp; (x &lt; 3.0)"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Solver1">
    <Parameter name="Initial Time" type="double" value="0.5"/>
    <Parameter name="Final Time" type="double" value="1.0"/>
    <ParameterList name="Verlet">
      <Parameter name="Fixed dt" type="double" value="0.25"/>
    </ParameterList>
  </ParameterList>
  <ParameterList name="Output Data">
    <Parameter name="Output Frequency" type="int" value="1"/>
    <ParameterList name="Output Variables">
      <Parameter name="Velocity" type="bool" value="true"/>
    </ParameterList>
  </ParameterList>
</ParameterList>
"#;
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_xml(deck, Path::new("deck.xml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    // Output Filename defaults to `dump` (spec §10.1); a single `Solver1` list with Initial
    // Time 0.5 runs 2 steps of 0.25 and its frames start at 0.5 (spec §6.2).
    let f = read(&dir, "dump.e");
    assert_eq!(f.times, vec![0.5, 0.75, 1.0]);
    // Only the point at x = 2.5 satisfies 2 < x < 3.
    assert_eq!(nodal(&f, 0, "VelocityX"), vec![0.0, 0.0, 1.0, 0.0]);
}

#[test]
fn output_filename_dots_and_blanks_become_underscores_and_false_omits() {
    let output = "  Output:\n    Output Filename: \"my run.v2\"\n    Output Frequency: 2\n    Output Variables:\n      Velocity: true\n      Displacement: false";
    let (dir, r) = run_yaml(&line_deck("", SOLVER, output), &[]);
    r.unwrap();
    let f = read(&dir, "my_run_v2.e");
    // 4 steps, frequency 2: frames 0, 2, 4 (spec §10.4).
    assert_eq!(f.times, vec![0.0, 0.5, 1.0]);
    assert_eq!(
        f.nodal_var_names,
        vec!["VelocityX", "VelocityY", "VelocityZ"]
    );
}

#[test]
fn initial_and_final_output_steps_limit_the_frames() {
    // Counter c = 1 for the initial state, then one per step; a frame is written when
    // (c − 1) mod f = 0, c ≥ Initial Output Step and c ≤ Final Output Step + 1 (spec §10.4).
    let solver = "  Solver:\n    Final Time: 10.0\n    Verlet:\n      Fixed dt: 1.0";
    let out = |first: i64, last: i64| {
        format!(
            "  Output:\n    Output Filename: \"o\"\n    Output Frequency: 5\n    Initial Output Step: {first}\n    Final Output Step: {last}\n    Output Variables:\n      Velocity: true"
        )
    };
    let (dir, r) = run_yaml(&line_deck("", solver, &out(3, 100)), &[]);
    r.unwrap();
    assert_eq!(read(&dir, "o.e").times, vec![5.0, 10.0]);
    let (dir, r) = run_yaml(&line_deck("", solver, &out(1, 5)), &[]);
    r.unwrap();
    assert_eq!(read(&dir, "o.e").times, vec![0.0, 5.0]);
}

#[test]
fn external_force_density_is_the_body_force() {
    let bc = "    Pull:\n      Type: \"Body Force\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"y\"\n      Value: \"3.0*x\"";
    let output = "  Output:\n    Output Filename: \"b\"\n    Output Frequency: 1\n    Output Variables:\n      External_Force_Density: true";
    let (dir, r) = run_yaml(&line_deck(bc, SOLVER, output), &[]);
    r.unwrap();
    let f = read(&dir, "b.e");
    for step in 0..f.times.len() {
        assert_eq!(
            nodal(&f, step, "External_Force_DensityY"),
            vec![1.5, 4.5, 7.5, 10.5]
        );
    }
}

#[test]
fn text_file_blocks_with_a_default_entry_keep_their_ids() {
    let deck = r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "mesh.txt"
  Materials:
    Soft:
      Material Model: "Elastic"
      Density: 1.0
      Young's Modulus: 2.5
      Poisson's Ratio: 0.25
    Hard:
      Material Model: "Elastic Bond Based"
      Density: 2.0
      Young's Modulus: 3.0
  Blocks:
    Named:
      Block Names: "block_7"
      Material: "Hard"
      Horizon: 1.1
    Rest:
      Block Names: "default"
      Material: "Soft"
      Horizon: 1.5
  Solver:
    Final Time: 0.0
    Verlet:
      Fixed dt: 0.1
  Output:
    Output Filename: "blocks"
    Output Frequency: 1
    Output Variables:
      Block_Id: true
      Horizon: true
      Dilatation: true
"#;
    let mesh = "0 0 0 7 1.0\n1 0 0 2 1.0\n2 0 0 7 1.0\n3 0 0 2 1.0\n";
    let (dir, r) = run_yaml(deck, &[("mesh.txt", mesh)]);
    r.unwrap();
    let f = read(&dir, "blocks.e");
    // Output blocks: deck order first (block_7), then the default-expanded block_2 (spec §10.2).
    let names: Vec<&str> = f.blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, vec!["block_7", "block_2"]);
    // Element values run block by block: points 1, 3 (block_7) then 2, 4 (block_2).
    assert_eq!(f.elem_num_map, vec![1, 3, 2, 4]);
    assert_eq!(element(&f, 0, "Block_Id"), vec![7.0, 7.0, 2.0, 2.0]);
    assert_eq!(element(&f, 0, "Horizon"), vec![1.1, 1.1, 1.5, 1.5]);
    // Dilatation exists only on the LPS block (Exodus truth table, spec §10.2).
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == "Dilatation")
        .unwrap();
    let held: Vec<bool> = f.element_var(0, k).iter().map(Option::is_some).collect();
    assert_eq!(held, vec![false, false, true, true]);
}

#[test]
fn solver_list_with_two_solver_types_runs_the_first_as_peridigm() {
    // Peridigm's `execute` runs Verlet and never reads the QuasiStatic sublist; so does this
    // build (the warning's text: `tests/accept_warnings.rs`): 4 Verlet steps of 0.25.
    let solver = "  Solver:\n    Final Time: 1.0\n    Verlet:\n      Fixed dt: 0.25\n    QuasiStatic:\n      Number of Load Steps: 2";
    let text = line_deck("", solver, OUTPUT);
    let deck = peridigm::deck::parse_yaml(&text, Path::new("deck.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    assert_eq!((sim.plan().dt, sim.plan().steps), (0.25, 4));
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.starts_with("warning: ") && n.contains("only `Verlet` runs")),
        "{:?}",
        sim.notes()
    );
}

#[test]
fn compare_exit_codes_say_pass_fail_and_error() {
    let bc = |v: &str| {
        format!(
            "    Push:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"{v}\""
        )
    };
    let (a, r) = run_yaml(&line_deck(&bc("1.0"), SOLVER, OUTPUT), &[]);
    r.unwrap();
    let (b, r) = run_yaml(&line_deck(&bc("1.001"), SOLVER, OUTPUT), &[]);
    r.unwrap();
    let comp = a.path().join("v.comp");
    std::fs::write(
        &comp,
        "DEFAULT TOLERANCE absolute 1.0E-9\nNODAL VARIABLES absolute 1.0E-6\n\tVelocityX\n",
    )
    .unwrap();
    let compare = |other: &Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg("compare")
            .arg(a.path().join("out.e"))
            .arg(other)
            .arg(&comp)
            .output()
            .unwrap()
    };
    assert_eq!(compare(&a.path().join("out.e")).status.code(), Some(0));
    let fail = compare(&b.path().join("out.e"));
    assert_eq!(fail.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&fail.stdout).contains("VelocityX"));
    assert_eq!(compare(&a.path().join("missing.e")).status.code(), Some(2));
    // Several results are joined first (SEACAS conjoin): both runs start at t = 0, so the
    // later file supersedes the whole earlier one; `b a` is a, `a b` is b.
    let joined = |first: &Path, second: &Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg("compare")
            .arg(first)
            .arg(second)
            .arg(a.path().join("out.e"))
            .arg(&comp)
            .output()
            .unwrap()
            .status
            .code()
    };
    let (ea, eb) = (a.path().join("out.e"), b.path().join("out.e"));
    assert_eq!(joined(&eb, &ea), Some(0));
    assert_eq!(joined(&ea, &eb), Some(1));
}

#[test]
fn substituted_whole_number_is_a_valid_value() {
    // `{V0}` with V0 = 2 substitutes the integer 2, which stands for the double 2.0 where a
    // value is expected (issue 3: accept and convert).
    let bc = "    Push:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: {V0}";
    let deck = format!("#{{V0 = 2}}\n{}", line_deck(bc, SOLVER, OUTPUT));
    let (dir, r) = run_yaml(&deck, &[]);
    r.unwrap();
    assert_eq!(nodal(&read(&dir, "out.e"), 0, "VelocityX"), vec![2.0; 4]);
}

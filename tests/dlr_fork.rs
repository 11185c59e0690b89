//! Keywords of DLR's Peridigm fork (PeriHub/Peridigm), end to end (issue 23, items 4–6): the
//! stress-based damage models' deck entries and checks, and the fork keywords this build does
//! not implement (exit 3, "DLR fork feature, not implemented").
use std::path::Path;

/// A 4×1×1 line of unit cells with `damage` as the body of the damage entry.
fn deck(material: &str, damage: &str) -> String {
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
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 4
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    Solid:
      Material Model: "{material}"
      Density: 1.0
      Bulk Modulus: 100.0
      Shear Modulus: 60.0
  Damage Models:
    Dmg:
{damage}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Dmg"
      Horizon: 1.5
  Boundary Conditions:
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "t*x"
  Solver:
    Initial Time: 0.0
    Final Time: 0.01
    Verlet:
      Fixed dt: 1.0e-3
  Output:
    Output File Type: "ExodusII"
    Output Filename: "out"
    Output Frequency: 1
    Output Variables:
      Damage: true
      Broken_Bond_Volume_Averaged: true
      Flying_Point_Flag: true
"#
    )
}

/// Prepares and runs `deck`: the run's notes and warnings, or the error and its exit code.
fn run(deck: &str) -> Result<Vec<String>, (String, u8)> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    sim.run(&mut |_| {})
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    let mut all: Vec<String> = sim.notes().to_vec();
    all.extend(sim.warnings().iter().cloned());
    Ok(all)
}

#[test]
fn von_mises_stress_on_a_material_without_bond_stress_runs_with_a_warning() {
    let notes = run(&deck(
        "Elastic",
        "      Damage Model: \"Von Mises Stress\"\n      Critical Von Mises Stress: 1.0e-3\n",
    ))
    .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(
        notes.iter().any(|n| n.starts_with("warning: ")
            && n.contains("Bond_Von_Mises_Stress")
            && n.contains("no bond of it ever breaks")),
        "{notes:?}"
    );
}

#[test]
fn johnson_cook_reads_every_parameter_and_the_forks_checks() {
    let jc = |extra: &str| {
        format!(
            "      Damage Model: \"Johnson Cook\"\n      Damage Parameter 1: 0.1\n      \
             Damage Parameter 2: 0.2\n      Damage Parameter 3: 1.5\n{extra}"
        )
    };
    // Runs (with the warning: Elastic computes no bond plastic strain).
    let notes = run(&deck(
        "Elastic",
        &jc("      Critical Damage: 0.9\n      Threshold Damage: 0.5\n      Critical Damage To Neglect Material Point: 0.8\n"),
    ))
    .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(
        notes
            .iter()
            .any(|n| n.contains("Bond_Equivalent_Plastic_Strain")),
        "{notes:?}"
    );
    // The fork stops on Critical Damage ≥ 1 and on Threshold ≥ Critical: exit 2 here.
    let (e, code) = run(&deck(
        "Elastic",
        &jc("      Critical Damage: 1.0\n      Threshold Damage: 0.5\n"),
    ))
    .unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("less than 1.0") && e.contains("DLR fork rejects"),
        "{e}"
    );
    let (e, code) = run(&deck(
        "Elastic",
        &jc("      Critical Damage: 0.5\n      Threshold Damage: 0.5\n"),
    ))
    .unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("Threshold Damage"), "{e}");
    // Threshold Damage has no default in the fork.
    let (e, code) = run(&deck("Elastic", &jc("      Critical Damage: 0.9\n"))).unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("Threshold Damage"), "{e}");
}

#[test]
fn von_mises_stress_checks_its_thresholds_like_the_fork() {
    let (e, code) = run(&deck(
        "Elastic",
        "      Damage Model: \"Von Mises Stress\"\n      Critical Von Mises Stress: 1.0\n      Critical Damage: 0.9\n      Threshold Damage: 0.95\n",
    ))
    .unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("cannot be greater than Critical Damage"), "{e}");
    let (e, code) = run(&deck(
        "Elastic",
        "      Damage Model: \"Von Mises Stress\"\n      Critical Damage: 0.9\n",
    ))
    .unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("Critical Von Mises Stress"), "{e}");
}

/// The deck with the Verlet list's `Fixed dt` line followed by `extra` (Verlet keys).
fn with_verlet(extra: &str) -> String {
    deck(
        "Elastic",
        "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 0.5\n",
    )
    .replace(
        "      Fixed dt: 1.0e-3\n",
        &format!("      Fixed dt: 1.0e-3\n{extra}"),
    )
}

#[test]
fn the_forks_verlet_keys_are_fork_features_not_implemented() {
    // The adaptive step's keys (`Adapt dt`, …) work: tests/adaptive_dt.rs.
    for key in [
        "Stop before damage initiation: true",
        "Stop after damage initiation: true",
        "Stop after all nodes damaged: true",
    ] {
        let (e, code) = run(&with_verlet(&format!("      {key}\n"))).unwrap_err();
        assert_eq!(code, 3, "{key}: {e}");
        let name = key.split(':').next().unwrap();
        assert!(
            e.contains("DLR fork feature, not implemented") && e.contains(name),
            "{key}: {e}"
        );
    }
}

#[test]
fn output_frequency_in_a_verlet_list_is_not_read_as_in_peridigm() {
    let notes =
        run(&with_verlet("      Output Frequency: 5\n")).unwrap_or_else(|e| panic!("{e:?}"));
    assert!(
        notes
            .iter()
            .any(|n| n.starts_with("warning: ") && n.contains("Output Frequency")),
        "{notes:?}"
    );
}

#[test]
fn the_forks_working_fields_as_output_variables() {
    // Critical Energy's θ, K/m, G/m vector is not written; the Critical Energy Correspondence
    // fields are (zero without that model: tests/critical_energy_correspondence.rs writes them).
    for (name, fork_only) in [
        ("Damage_Model_Data", true),
        ("Bond_Damage_Diff", false),
        ("Detached_Nodes", false),
    ] {
        let d = deck(
            "Elastic",
            "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 0.5\n",
        )
        .replace(
            "      Damage: true\n",
            &format!("      Damage: true\n      {name}: true\n"),
        );
        match run(&d) {
            Err((e, code)) => {
                assert!(fork_only, "{name}: {e}");
                assert_eq!(code, 3, "{name}: {e}");
                assert!(
                    e.contains("DLR fork feature, not implemented"),
                    "{name}: {e}"
                );
            }
            Ok(_) => assert!(!fork_only, "{name} ran"),
        }
    }
}

/// The fork's output switch `Write After Damage` and its FEM topology file are exit 3 naming
/// the fork; `Write After Damage: false` is the fork's default and runs. A key neither
/// Peridigm nor the fork reads stays exit 2 in the output list, which Peridigm validates.
#[test]
fn the_forks_output_and_discretization_keys_are_fork_features() {
    let base = deck(
        "Elastic",
        "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 0.5\n",
    );
    let with = |after: &str, line: &str| base.replacen(after, &format!("{after}{line}"), 1);
    let (e, code) = run(&with(
        "    Output Frequency: 1\n",
        "    Write After Damage: true\n",
    ))
    .unwrap_err();
    assert_eq!(code, 3, "{e}");
    assert!(
        e.contains("Write After Damage") && e.contains("DLR fork feature, not implemented"),
        "{e}"
    );
    run(&with(
        "    Output Frequency: 1\n",
        "    Write After Damage: false\n",
    ))
    .expect("the fork's default runs");
    let (e, code) = run(&with(
        "    Type: \"PdQuickGrid\"\n",
        "    Input FEM Topology File: \"topology.txt\"\n",
    ))
    .unwrap_err();
    assert_eq!(code, 3, "{e}");
    assert!(e.contains("Input FEM Topology File"), "{e}");
    let (e, code) = run(&with(
        "    Output Frequency: 1\n",
        "    Number of Output Steps: 10\n",
    ))
    .unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("unknown parameter 'Number of Output Steps'"),
        "{e}"
    );
}

//! The DLR fork's `Critical Energy Correspondence` damage end to end (issue 23, item 4): a
//! notched plate of `Elastic Correspondence` pulled apart under Verlet, its `Damage`,
//! `Bond_Damage_Diff` and `Detached_Nodes` outputs, the `Stable Bond Difference` stop, and the
//! deck entry's checks.
use std::path::{Path, PathBuf};

const NX: usize = 24;
const NY: usize = 12;
const NZ: usize = 2;

/// A 24×12×2 plate of unit cells (δ = 3.015) with a notch of 8 cells on the plane y = 0 from
/// the left edge, its top and bottom three rows pulled apart at 0.002 per unit time, with
/// `extra` lines added to the damage entry.
fn plate(extra: &str) -> String {
    let rows = |rows: std::ops::Range<usize>| -> String {
        (0..NZ)
            .flat_map(|k| {
                rows.clone()
                    .flat_map(move |j| (0..NX).map(move |i| k * NX * NY + j * NX + i + 1))
            })
            .map(|id| id.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    format!(
        r#"
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -12.0
      Y Origin: -6.0
      Z Origin: -1.0
      X Length: 24.0
      Y Length: 12.0
      Z Length: 2.0
      Number Points X: {NX}
      Number Points Y: {NY}
      Number Points Z: {NZ}
    Bond Filters:
      Notch:
        Type: "Rectangular_Plane"
        Normal_X: 0.0
        Normal_Y: 1.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: -13.0
        Lower_Left_Corner_Y: 0.0
        Lower_Left_Corner_Z: -2.0
        Bottom_Unit_Vector_X: 1.0
        Bottom_Unit_Vector_Y: 0.0
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 9.0
        Side_Length: 4.0
  Materials:
    Solid:
      Material Model: "Elastic Correspondence"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
      Hourglass Coefficient: 0.02
  Damage Models:
    Energy:
      Damage Model: "Critical Energy Correspondence"
      Critical Energy: {G:e}
      Hourglass Coefficient: 0.02
{extra}  Blocks:
    Plate:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Energy"
      Horizon: 3.015
  Boundary Conditions:
    Bottom Node Set: "{bottom}"
    Top Node Set: "{top}"
    Pull Down:
      Type: "Prescribed Displacement"
      Node Set: "Bottom Node Set"
      Coordinate: "y"
      Value: "-0.002*t"
    Pull Up:
      Type: "Prescribed Displacement"
      Node Set: "Top Node Set"
      Coordinate: "y"
      Value: "0.002*t"
  Solver:
    Initial Time: 0.0
    Final Time: 60.0
    Verlet:
      Fixed dt: 0.5
  Output:
    Output File Type: "ExodusII"
    Output Filename: "plate"
    Output Frequency: 1
    Output Variables:
      Damage: true
      Number_Of_Neighbors: true
      Bond_Damage_Diff: true
      Detached_Nodes: true
"#,
        G = CRITICAL_ENERGY,
        bottom = rows(0..3),
        top = rows(NY - 3..NY)
    )
}

/// G, chosen so that the first bonds break at the notch tip a quarter into the run (step 15);
/// the correspondence force ignores bond damage here (as in upstream Peridigm, see
/// docs/FEATURES.md), so the stress keeps growing and damage then spreads.
const CRITICAL_ENERGY: f64 = 1.0e-4;

fn run(deck: &str) -> Result<(tempfile::TempDir, PathBuf, Vec<String>), (String, u8)> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    sim.run(&mut |_| {})
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    let mut notes: Vec<String> = sim.notes().to_vec();
    notes.extend(sim.warnings().iter().cloned());
    let out = dir.path().join("plate.e");
    Ok((dir, out, notes))
}

fn var(f: &peridigm::exodus::ExodusFile, name: &str, step: usize) -> Vec<f64> {
    if let Some(k) = f.nodal_var_names.iter().position(|n| n == name) {
        return f.nodal_var(step, k);
    }
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not in {:?}", f.element_var_names));
    f.element_var(step, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

/// Damage starts at the notch tip and grows, and `Bond_Damage_Diff` counts each
/// step's newly broken bonds: with `Degradation Factor` 1 and equal volumes the volume-weighted
/// `Damage` is (broken bonds)/N_i, so N_i (D^{k} − D^{k−1}) must equal the frame's
/// `Bond_Damage_Diff` at every point (a broken bond stores no energy, so it never counts
/// again).
#[test]
fn a_pulled_notched_plate_cracks_and_bond_damage_diff_counts_the_steps_broken_bonds() {
    let (_dir, out, _) = run(&plate("")).unwrap_or_else(|(e, _)| panic!("{e}"));
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let steps = f.num_steps();
    let neighbours = var(&f, "Number_Of_Neighbors", 0);
    let mut previous = var(&f, "Damage", 0);
    let mut broken_total = 0.0;
    let mut steps_with_breaks = 0;
    for s in 1..steps {
        let damage = var(&f, "Damage", s);
        let diff = var(&f, "Bond_Damage_Diff", s);
        for p in 0..damage.len() {
            let new = (damage[p] - previous[p]) * neighbours[p];
            assert!(
                (new - diff[p]).abs() < 1e-9,
                "step {s}, point {p}: {new} new broken bonds, Bond_Damage_Diff {}",
                diff[p]
            );
            assert!(damage[p] >= previous[p]);
        }
        let sum: f64 = diff.iter().sum();
        // The first bonds to break include those at the notch tip (x = −4, y = 0).
        if sum > 0.0 && steps_with_breaks == 0 {
            assert!(
                (0..diff.len()).any(|p| {
                    let x = f.coords[p];
                    diff[p] > 0.0 && (-4.5..=-3.5).contains(&x[0]) && x[1].abs() <= 1.5
                }),
                "step {s}: the first breaks are not at the notch tip"
            );
        }
        broken_total += sum;
        if sum > 0.0 {
            steps_with_breaks += 1;
        }
        previous = damage;
    }
    assert!(
        steps_with_breaks >= 2,
        "{steps_with_breaks} steps broke bonds"
    );
    assert!(broken_total > 0.0);
    let last = var(&f, "Damage", steps - 1);
    assert!(last.iter().any(|&d| d > 0.5));
    // No point is cut loose without the search.
    assert!(
        var(&f, "Detached_Nodes", steps - 1)
            .iter()
            .all(|&v| v == 0.0)
    );
}

/// `Stable Bond Difference: 0`: the fork stops a block's bond loop at the first point that
/// breaks a bond, so each step breaks bonds at one point at most.
#[test]
fn stable_bond_difference_stops_the_block_at_its_first_point_past_it() {
    let (_dir, out, _) =
        run(&plate("      Stable Bond Difference: 0\n")).unwrap_or_else(|(e, _)| panic!("{e}"));
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let neighbours = var(&f, "Number_Of_Neighbors", 0);
    let mut previous = var(&f, "Damage", 0);
    let mut breaks = 0;
    for s in 1..f.num_steps() {
        let damage = var(&f, "Damage", s);
        let changed: Vec<usize> = (0..damage.len())
            .filter(|&p| (damage[p] - previous[p]) * neighbours[p] > 0.5)
            .collect();
        assert!(changed.len() <= 1, "step {s}: bonds broke at {changed:?}");
        if let [p] = changed[..] {
            let new = (damage[p] - previous[p]) * neighbours[p];
            assert!((new - 1.0).abs() < 1e-9, "step {s}: {new} bonds at {p}");
            breaks += 1;
        }
        previous = damage;
    }
    assert!(breaks >= 2, "{breaks}");
}

/// With `Detached Nodes Check` points are cut loose as the damage spreads, every detached point
/// has all its bonds broken (Damage 1), and the flag is 0 or 1.
#[test]
fn detached_nodes_are_fully_damaged() {
    let (_dir, out, _) =
        run(&plate("      Detached Nodes Check: true\n")).unwrap_or_else(|(e, _)| panic!("{e}"));
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let last = var(&f, "Detached_Nodes", f.num_steps() - 1);
    assert!(last.iter().sum::<f64>() > 0.0, "no point was cut loose");
    for s in 0..f.num_steps() {
        let detached = var(&f, "Detached_Nodes", s);
        let damage = var(&f, "Damage", s);
        for (p, &v) in detached.iter().enumerate() {
            assert!(v == 0.0 || v == 1.0);
            if v == 1.0 {
                assert_eq!(damage[p], 1.0, "step {s}, point {p}");
            }
        }
    }
}

#[test]
fn the_deck_entry_reads_the_forks_parameters_and_checks() {
    // The fork requires `Hourglass Coefficient` (params.get throws without it).
    let d = plate("").replace(
        "      Critical Energy: 1e-4\n      Hourglass Coefficient: 0.02\n",
        "      Critical Energy: 1e-4\n",
    );
    let (e, code) = run(&d).unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("Hourglass Coefficient"), "{e}");
    // A plane model needs its thickness.
    let (e, code) = run(&plate("      Plane Stress: true\n")).unwrap_err();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("Thickness"), "{e}");
    // Read by the fork and never used: accepted, with a warning naming the key.
    let (_d, _o, notes) = run(&plate(
        "      Interblock damage energy: 1.0\n      Block_12: 2\n      Thermal Expansion Coefficient: 1.0e-5\n",
    ))
    .unwrap_or_else(|(e, _)| panic!("{e}"));
    for key in [
        "Interblock damage energy",
        "Block_12",
        "Thermal Expansion Coefficient",
    ] {
        assert!(
            notes
                .iter()
                .any(|n| n.starts_with("warning:") && n.contains(key)),
            "{key}: {notes:?}"
        );
    }
    // On a material without the correspondence stress the fork runs and nothing breaks.
    let d = plate("").replace("\"Elastic Correspondence\"", "\"Elastic\"");
    let (_d, out, notes) = run(&d).unwrap_or_else(|(e, _)| panic!("{e}"));
    assert!(
        notes
            .iter()
            .any(|n| n.contains("Critical Energy Correspondence") && n.starts_with("warning:")),
        "{notes:?}"
    );
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    assert!(
        var(&f, "Damage", f.num_steps() - 1)
            .iter()
            .all(|&d| d == 0.0)
    );
}

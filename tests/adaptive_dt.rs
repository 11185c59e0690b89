//! The DLR fork's adaptive Verlet step (`Adapt dt`, PeriHub/Peridigm `executeExplicit`), end to
//! end on a chain of points pulled apart until bonds break: the frame times show the step
//! halved where bonds break (the fixed-step run's frames up to there, bit for bit), never below
//! `min dt`, and raised by 1.2 after `Stable Step Difference` quiet steps up to `max dt`; a run
//! in which no bond breaks is the fixed-step run to the last bit.
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

const DT: f64 = 0.02;

/// A chain of 20 unit cells (nearest-neighbour bonds), the two left points held, the two
/// right ones pulled at speed 0.6 from t = 0; `critical` the critical stretch, `adapt` lines
/// of the Verlet list after `Fixed dt`.
fn deck(critical: f64, adapt: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 20.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 20
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    Solid:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
  Damage Models:
    Dmg:
      Damage Model: "Critical Stretch"
      Critical Stretch: {critical:?}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Dmg"
      Horizon: 1.2
  Boundary Conditions:
    Left Node Set: "1 2"
    Right Node Set: "19 20"
    Hold:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "0.6*t"
  Solver:
    Initial Time: 0.0
    Final Time: 6.0
    Verlet:
      Fixed dt: {DT}
{adapt}
  Output:
    Output File Type: "ExodusII"
    Output Filename: "out"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Velocity: true
      Force_Density: true
      Damage: true
"#
    )
}

struct Run {
    file: ExodusFile,
    warnings: Vec<String>,
}

fn run(deck: &str) -> Result<Run, (String, u8)> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    let mut warnings: Vec<String> = sim.notes().to_vec();
    warnings.extend(sim.warnings().iter().cloned());
    sim.run(&mut |_| {})
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    let file = read_exodus(&dir.path().join("out.e")).unwrap();
    Ok(Run { file, warnings })
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

fn damaged(file: &ExodusFile, step: usize) -> bool {
    let k = file
        .element_var_names
        .iter()
        .position(|n| n == "Damage")
        .unwrap();
    file.element_var(step, k).iter().flatten().any(|&d| d > 0.0)
}

/// Every frame's nodal variables, bit for bit.
fn same_frame(a: &ExodusFile, b: &ExodusFile, step: usize) -> bool {
    a.nodal_var_names
        .iter()
        .all(|n| nodal(a, step, n) == nodal(b, step, n))
}

const ADAPT: &str = "      Adapt dt: true\n      Maximum Bond Difference: 1\n      Stable Bond Difference: 0\n      Stable Step Difference: 4\n";

#[test]
fn the_step_shrinks_where_bonds_break_and_grows_back_after_quiet_steps() {
    let fixed = run(&deck(0.2, "")).unwrap().file;
    let adaptive = run(&deck(0.2, ADAPT)).unwrap();
    let a = &adaptive.file;
    // The fixed run's first frame with broken bonds.
    let k = (0..fixed.times.len())
        .find(|&s| damaged(&fixed, s))
        .expect("the pull breaks bonds");
    assert!(k > 10, "bonds break after some steps, not at once: {k}");
    // Up to there the adaptive run is the fixed one, bit for bit.
    assert_eq!(a.times[..k], fixed.times[..k]);
    for s in 0..k {
        assert!(same_frame(a, &fixed, s), "frame {s}");
    }
    let lengths: Vec<f64> = a.times.windows(2).map(|w| w[1] - w[0]).collect();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y;
    // The step that broke bonds was abandoned and redone from frame k − 1 with Δt/2.
    assert!(
        close(lengths[k - 1], 0.5 * DT),
        "{:?}",
        &lengths[k - 3..k + 3]
    );
    // The redone step's acceleration is the last kept step's force (the fork exports it from
    // STEP_N there): on the free points (ρ = 1, no body force) its two half kicks add
    // Δt/2 (f_{k−1} + f_{k−1}), not Δt/2 (f_{k−1} + f_k).
    let v = |s: usize| nodal(a, s, "VelocityX");
    let f = |s: usize| nodal(a, s, "Force_DensityX");
    let (v0, v1, f0, f1) = (v(k - 1), v(k), f(k - 1), f(k));
    let h = 0.5 * DT;
    let (mut off, mut fresh) = (0.0f64, 0.0f64);
    for i in 2..18 {
        off = off.max((v1[i] - v0[i] - h * f0[i]).abs());
        fresh = fresh.max((0.5 * h * (f1[i] - f0[i])).abs());
    }
    assert!(
        off <= 1e-15 && fresh > 1e6 * off.max(1e-18),
        "{off:e} {fresh:e}"
    );
    // Every step is Δt · 0.5^a · 1.2^b, never below min dt = Δt/5 nor above max dt = Δt.
    let mut halved = 0;
    let mut raised = 0;
    for w in lengths.windows(2) {
        assert!(w[1] >= DT / 5.0 && w[1] <= DT * (1.0 + 1e-12), "{w:?}");
        if close(w[1], 0.5 * w[0]) {
            halved += 1;
        } else if close(w[1], 1.2 * w[0]) {
            raised += 1;
        } else {
            assert!(close(w[1], w[0]), "{w:?}");
        }
    }
    // Halved once (no bond breaks after the chain has parted), then raised to 0.6, 0.72, 0.864 Δt;
    // 1.0368 Δt would pass max dt.
    assert_eq!((halved, raised), (1, 3), "{lengths:?}");
    // It grows back: the last step is longer than the shortest.
    let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(*lengths.last().unwrap() > 1.5 * shortest, "{lengths:?}");
    // The fork's step counter carries on: each change recomputes ⌊6/Δt⌋ steps, so the run
    // ends after ⌊6/(0.864 Δt)⌋ kept steps, short of the final time.
    let last_dt = DT * 0.5 * 1.2 * 1.2 * 1.2;
    assert_eq!(a.times.len(), (6.0 / last_dt).floor() as usize + 1);
    assert!(*a.times.last().unwrap() < 6.0 - last_dt);
    assert!(
        adaptive
            .warnings
            .iter()
            .any(|w| w.starts_with("warning: ") && w.contains("would never reduce")),
        "{:?}",
        adaptive.warnings
    );
}

#[test]
fn without_broken_bonds_the_adaptive_run_is_the_fixed_run_bit_for_bit() {
    let fixed = run(&deck(10.0, "")).unwrap().file;
    let adaptive = run(&deck(10.0, ADAPT)).unwrap().file;
    assert!(!damaged(&fixed, fixed.times.len() - 1));
    assert_eq!(adaptive.times, fixed.times);
    for s in 0..fixed.times.len() {
        assert!(same_frame(&adaptive, &fixed, s), "frame {s}");
    }
}

#[test]
fn the_adaptive_keys_need_adapt_dt_and_positive_factors() {
    let r = run(&deck(10.0, "      dt Raise Factor: 1.5\n")).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("\"dt Raise Factor\" has no effect without \"Adapt dt: true\"")),
        "{:?}",
        r.warnings
    );
    let (e, code) = run(&deck(
        10.0,
        "      Adapt dt: true\n      dt Reduce Factor: 0.0\n",
    ))
    .err()
    .unwrap();
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("dt Reduce Factor"), "{e}");
    let (e, code) = run(&deck(
        10.0,
        "      Adapt dt: true\n      Stable Step Difference: 4.5\n",
    ))
    .err()
    .unwrap();
    assert_eq!(code, 2, "{e}");
}

#[test]
fn restart_with_adapt_dt_is_not_implemented() {
    let text = deck(10.0, "      Adapt dt: true\n")
        .replace("  Output:\n", "  Restart:\n    Restart: true\n  Output:\n");
    let (e, code) = run(&text).err().unwrap();
    assert_eq!(code, 3, "{e}");
    assert!(e.contains("Adapt dt"), "{e}");
}

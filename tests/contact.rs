//! Contact against closed forms: a head-on collision of two points (each a sphere of the mesh)
//! conserves momentum and rebounds elastically; as in Peridigm, `Interactions` do not restrict
//! which blocks touch and the first model acts on every pair (spec §5; Users Guide §3.7).
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

/// Points listed as `x block volume` on the x axis, unit density, no bonds (horizon 1 < any
/// spacing), with the given initial x-velocities and `Interactions` body.
fn deck(interactions: &str, velocity: &str, final_time: f64) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "points.txt"
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 1.0
  Blocks:
    All:
      Block Names: "default"
      Material: "M"
      Horizon: 1.0
  Boundary Conditions:
    Push:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "{velocity}"
  Contact:
    Search Radius: 5.0
    Search Frequency: 1
    Models:
      Spring:
        Contact Model: "Short Range Force"
        Contact Radius: 2.0
        Spring Constant: 1.0
    Interactions:
{interactions}
  Solver:
    Final Time: {final_time:?}
    Verlet:
      Fixed dt: 1.0e-3
  Output:
    Output Filename: "contact"
    Output Frequency: 100
    Output Variables:
      Displacement: true
      Velocity: true
      Contact_Force: true
"#
    )
}

fn run(deck: &str, points: &str) -> ExodusFile {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("points.txt"), points).unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("contact.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.run(&mut |_| {}).unwrap();
    read_exodus(&dir.path().join("contact.e")).unwrap()
}

fn nodal(f: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = f.nodal_var_names.iter().position(|n| n == name).unwrap();
    f.nodal_var(step, k)
}

#[test]
fn head_on_collision_conserves_momentum_and_rebounds_elastically() {
    // Two points of volume 16 (mass 16) at x = ±2 closing at 2 m/s; contact starts at d < 2
    // after t = 1. The pair force is linear in the overlap, F = K (r_c − d) with
    // K = 18k V_i V_j/(πδ⁵) = 18·256/π ≈ 1467 (spec §5), a conservative spring: the points
    // separate with their incoming speeds. Half the period √(m/2/K) π ≈ 0.23 s is resolved
    // by 230 steps, so Verlet's energy error is O((ωΔt)²) ≈ 2e-4.
    let d = deck(
        "      Self:\n        First Block: \"block_1\"\n        Second Block: \"block_1\"\n        Contact Model: \"Spring\"",
        "if (x < 0.0) { value = 1.0; } else { value = -1.0; }",
        3.0,
    );
    let f = run(&d, "-2.0 0 0 1 16.0\n2.0 0 0 1 16.0\n");
    let last = f.times.len() - 1;
    let mut touched = false;
    for step in 0..f.times.len() {
        let v = nodal(&f, step, "VelocityX");
        // Equal masses: Σ m v = 16 (v₀ + v₁) stays 0; scale |m v₀| = 16.
        assert!(
            (16.0 * (v[0] + v[1])).abs() < 1e-10 * 16.0,
            "step {step}: {v:?}"
        );
        touched |= nodal(&f, step, "Contact_ForceX")[0] != 0.0;
    }
    assert!(touched, "the points met");
    let v = nodal(&f, last, "VelocityX");
    assert!((v[0] + 1.0).abs() < 1e-3, "rebound speed {} vs 1", v[0]);
    assert!((v[1] - 1.0).abs() < 1e-3, "rebound speed {} vs 1", v[1]);
}

#[test]
fn interactions_do_not_restrict_contact_and_the_first_model_acts_as_in_peridigm() {
    // A (block 1) at x = 0 at rest, B (block 2) far away at x = 50, C (block 3) starts at
    // x = −4 moving at 1 m/s towards A. The deck names only blocks 1 and 2, and a second,
    // stiffer model; Peridigm (src/core/Peridigm_ContactManager.cpp) makes every pair touch
    // with its first model, so C bounces off A exactly as with General and Self Contact
    // naming the first model, and the deck gets warnings naming what acts instead.
    let points = "0.0 0 0 1 1.0\n50.0 0 0 2 1.0\n-4.0 0 0 3 1.0\n";
    let velocity = "if (x < -1.0) { value = 1.0; } else { value = 0.0; }";
    let stiff = "      Stiff:\n        Contact Model: \"Short Range Force\"\n        Contact Radius: 2.0\n        Spring Constant: 50.0\n";
    let with_stiff = |d: String| {
        d.replace(
            "    Interactions:\n",
            &format!("{stiff}    Interactions:\n"),
        )
    };
    let pair = "      Bodies:\n        First Block: \"block_1\"\n        Second Block: \"block_2\"\n        Contact Model: \"Stiff\"";
    let (result, warnings, f) = run_unstable(&with_stiff(deck(pair, velocity, 8.0)), points, false);
    result.unwrap_or_else(|e| panic!("{e}"));
    let everything = "      General Contact:\n        Contact Model: \"Spring\"\n      Self Contact:\n        Contact Model: \"Spring\"";
    let (result, quiet, g) = run_unstable(&deck(everything, velocity, 8.0), points, false);
    result.unwrap_or_else(|e| panic!("{e}"));
    assert!(
        quiet.is_empty(),
        "every pair named with the first model: {quiet:?}"
    );
    let last = f.times.len() - 1;
    for name in ["DisplacementX", "VelocityX", "Contact_ForceX"] {
        let (a, b) = (nodal(&f, last, name), nodal(&g, last, name));
        assert!(
            a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{name}: {a:?} vs {b:?}"
        );
    }
    let v = nodal(&f, last, "VelocityX");
    assert!(v[0] > 0.5 && v[2] < 0.5, "A is pushed and C slowed: {v:?}");
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    // The interaction's Contact Model entry and the Interactions list itself, by file:line.
    let text = with_stiff(deck(pair, velocity, 8.0));
    let line_of = |needle: &str| {
        1 + text
            .lines()
            .position(|l| l.trim_end() == needle)
            .unwrap_or_else(|| panic!("{needle}"))
    };
    let model_line = line_of("        Contact Model: \"Stiff\"");
    let list_line = line_of("    Interactions:");
    assert!(
        warnings[0].starts_with(&format!("contact.yaml:{model_line}:"))
            && warnings[0].contains("names contact model \"Stiff\"")
            && warnings[0].contains("the first model of Models, \"Spring\""),
        "{}",
        warnings[0]
    );
    assert!(
        warnings[1].starts_with(&format!("contact.yaml:{list_line}:"))
            && warnings[1].contains("leave the block pairs block_1–block_1, block_1–block_3, block_2–block_2, block_2–block_3, block_3–block_3 out"),
        "{}",
        warnings[1]
    );
}

/// Slides the block of `block_sliding_on_a_plate_decelerates_at_mu_g` with the given contact
/// model type and friction entry; returns (t, v_x) of the block at every frame after the first.
fn slide(model_type: &str, friction: &str) -> Vec<(f64, f64)> {
    // Rail spacing s, contact radius, spring constant, horizon (below s: no bonds), gravity.
    // The block rides on one row of fixed points (a rail) under it: every pair touches in
    // Peridigm, the rail's points each other too, and a row keeps those pairs few (a plate
    // of 45 × 30 points had 3.8 million). By symmetry the block stays above the rail.
    let (s, rc, k, delta, g): (f64, f64, f64, f64, f64) = (0.01, 0.2, 3.0e-2, 0.009, 10.0);
    let (x0, y0) = (0.1, 0.15);
    let v_plate = s * s * s;
    let plate: Vec<[f64; 2]> = (0..45).map(|i| [i as f64 * s, y0]).collect();
    // Normal force density on the block from the plate at height h: Σ 18k/(πδ⁵)(r_c − d)V_j h/d.
    let lift = |h: f64| -> f64 {
        plate
            .iter()
            .map(|p| {
                let d = ((p[0] - x0).powi(2) + (p[1] - y0).powi(2) + h * h).sqrt();
                if d < rc {
                    18.0 * k / (std::f64::consts::PI * delta.powi(5)) * (rc - d) * v_plate * h / d
                } else {
                    0.0
                }
            })
            .sum()
    };
    let (mut lo, mut hi) = (0.5 * rc, rc);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if lift(mid) > g { lo = mid } else { hi = mid }
    }
    let h = 0.5 * (lo + hi);
    assert!(rc - h < 0.05 * rc, "penetration {} of r_c", (rc - h) / rc);
    let mut mesh = String::new();
    for p in &plate {
        mesh.push_str(&format!("{} {} 0.0 1 {v_plate:e}\n", p[0], p[1]));
    }
    mesh.push_str(&format!("{x0} {y0} {h:e} 2 1.0e-6\n"));
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "points.txt"
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 1.0
  Blocks:
    All:
      Block Names: "default"
      Material: "M"
      Horizon: {delta}
  Boundary Conditions:
    Plate Node Set: "plate.txt"
    Block Node Set: "{block}"
    Slide:
      Type: "Initial Velocity"
      Node Set: "Block Node Set"
      Coordinate: "x"
      Value: "1.0"
    Weight:
      Type: "Body Force"
      Node Set: "Block Node Set"
      Coordinate: "z"
      Value: "-{g:?}"
    Fix X:
      Type: "Prescribed Displacement"
      Node Set: "Plate Node Set"
      Coordinate: "x"
      Value: "0.0"
    Fix Y:
      Type: "Prescribed Displacement"
      Node Set: "Plate Node Set"
      Coordinate: "y"
      Value: "0.0"
    Fix Z:
      Type: "Prescribed Displacement"
      Node Set: "Plate Node Set"
      Coordinate: "z"
      Value: "0.0"
  Contact:
    Search Radius: 0.3
    Search Frequency: 50
    Models:
      Rubbing:
        Contact Model: "{model_type}"
        Contact Radius: {rc}
        Spring Constant: {k:e}
        Friction Coefficient: {friction}
    Interactions:
      Block On Plate:
        First Block: "block_1"
        Second Block: "block_2"
        Contact Model: "Rubbing"
  Solver:
    Final Time: 0.3
    Verlet:
      Fixed dt: 1.0e-4
  Output:
    Output Filename: "contact"
    Output Frequency: 100
    Output Variables:
      Velocity: true
"#,
        block = plate.len() + 1
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("points.txt"), mesh).unwrap();
    let ids: Vec<String> = (1..=plate.len()).map(|i| i.to_string()).collect();
    std::fs::write(dir.path().join("plate.txt"), ids.join("\n")).unwrap();
    let d = peridigm::deck::parse_yaml(&deck, Path::new("slide.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.run(&mut |_| {}).unwrap();
    let f = read_exodus(&dir.path().join("contact.e")).unwrap();
    let block = plate.len();
    (1..f.times.len())
        .map(|s| (f.times[s], nodal(&f, s, "VelocityX")[block]))
        .collect()
}

/// Least-squares slope of v over t.
fn slope(samples: &[(f64, f64)]) -> f64 {
    let n = samples.len() as f64;
    let mt = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let mv = samples.iter().map(|s| s.1).sum::<f64>() / n;
    samples.iter().map(|s| (s.0 - mt) * (s.1 - mv)).sum::<f64>()
        / samples.iter().map(|s| (s.0 - mt).powi(2)).sum::<f64>()
}

#[test]
fn block_sliding_on_a_plate_decelerates_at_mu_g() {
    // A point (the block, mass ρV = 1e-6 kg) slides at 1 m/s over a fixed plate of points
    // 0.01 apart, pressed down by gravity g = 10 (a body force density −ρg). Friction opposes
    // the sliding with μ times the normal force (spec §5), so v_x falls at μg = 3 m/s².
    // The block starts at the height where the contact force carries its weight, so it barely
    // bounces; contact radius 0.2 with a penetration of about 2 % keeps the pair normals within
    // ~11° of vertical, where Σ|F_n| and |Σ F_n| differ by under 1 %.
    let samples: Vec<(f64, f64)> = slide("Short Range Force", "0.3")
        .into_iter()
        .filter(|&(_, v)| v > 0.1)
        .collect();
    assert!(samples.len() >= 10, "{samples:?}");
    let a = -slope(&samples);
    eprintln!("deceleration {a} vs μg = 3");
    assert!((a - 3.0).abs() < 0.02 * 3.0, "deceleration {a} vs μg = 3");
}

#[test]
fn time_dependent_friction_switches_on_when_the_function_says() {
    // μ(t) = 0 until t = 0.1, then 0.3: the block coasts, then decelerates at μg = 3 m/s².
    let v = slide(
        "Time Dependent Short Range Force",
        "\"if (t < 0.1) { value = 0.0; } else { value = 0.3; }\"",
    );
    let before: Vec<(f64, f64)> = v.iter().copied().filter(|&(t, _)| t < 0.095).collect();
    let after: Vec<(f64, f64)> = v
        .iter()
        .copied()
        .filter(|&(t, v)| t > 0.105 && v > 0.1)
        .collect();
    assert!(
        slope(&before).abs() < 0.01,
        "coasting: slope {}",
        slope(&before)
    );
    let a = -slope(&after);
    assert!((a - 3.0).abs() < 0.02 * 3.0, "deceleration {a} vs μg = 3");
}

/// Runs `deck` on `points` with `--stop-on-instability` on or off; returns the outcome, the
/// warnings and the output file.
fn run_unstable(
    deck: &str,
    points: &str,
    stop_on_instability: bool,
) -> (
    Result<peridigm::run::RunSummary, peridigm::Error>,
    Vec<String>,
    ExodusFile,
) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("points.txt"), points).unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("contact.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.set_stop_on_instability(stop_on_instability);
    // The deck's warnings (found while preparing), then the run's.
    let warnings = std::rc::Rc::new(std::cell::RefCell::new(sim.warnings().to_vec()));
    let sink = std::rc::Rc::clone(&warnings);
    sim.set_warning_handler(move |w| sink.borrow_mut().push(w.to_string()));
    let result = sim.run(&mut |_| {});
    let file = read_exodus(&dir.path().join("contact.e")).unwrap();
    let warnings = warnings.borrow().clone();
    (result, warnings, file)
}

#[test]
fn a_stiff_contact_with_a_large_fixed_dt_warns_once_and_runs_to_the_final_time() {
    // The head-on pair with k = 100 (K = 18·100·256/π ≈ 1.47e5, ω = √(K/8) ≈ 135 rad/s for
    // the relative motion) and Δt = 0.5: ωΔt ≈ 68 ≫ 2, so the collision throws the points
    // apart far faster than they came, as Peridigm's Contact_Friction case does with its
    // large Fixed dt. Peridigm runs such a deck to its Final Time; so does this build, with
    // one warning naming the step, the energies and the time steps.
    let d = deck(
        "      Self:\n        First Block: \"block_1\"\n        Second Block: \"block_1\"\n        Contact Model: \"Spring\"",
        "if (x < 0.0) { value = 1.0; } else { value = -1.0; }",
        5.0,
    )
    .replace("Spring Constant: 1.0", "Spring Constant: 100.0")
    .replace("Fixed dt: 1.0e-3", "Fixed dt: 0.5")
    .replace("Output Frequency: 100", "Output Frequency: 1");
    let points = "-2.0 0 0 1 16.0\n2.0 0 0 1 16.0\n";
    let (result, warnings, f) = run_unstable(&d, points, false);
    let summary = result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.steps, 10);
    assert_eq!(f.times.last().copied(), Some(5.0));
    // (The contact search's margin warning comes too: the points fly thousands of units.)
    let unstable: Vec<&String> = warnings
        .iter()
        .filter(|w| w.contains("may be unstable"))
        .collect();
    assert_eq!(unstable.len(), 1, "{warnings:?}");
    let w = unstable[0];
    // E₀ = 2 · ½ · 16 · 1² = 16.
    for fragment in [
        "the kinetic energy is",
        "more than 2 times the 1.6e1 the run started with",
        "The time step is 5e-1",
        "the stable estimate is none (no point has a bond",
        "The run goes on",
        "--stop-on-instability",
    ] {
        assert!(w.contains(fragment), "missing {fragment:?} in {w}");
    }
    let v = nodal(&f, f.times.len() - 1, "VelocityX");
    assert!(v[0] < -10.0 && v[1] > 10.0, "thrown apart: {v:?}");

    // Under --stop-on-instability the same run ends at the step the warning named, with exit
    // code 1 and that step's frame written.
    let (result, warnings, f) = run_unstable(&d, points, true);
    let err = result.unwrap_err();
    assert_eq!(err.exit_code(), 1, "{err}");
    assert!(
        !warnings.iter().any(|w| w.contains("may be unstable")),
        "{warnings:?}"
    );
    let peridigm::Error::Unstable { step, time, .. } = err else {
        panic!("{err}");
    };
    assert!(w.starts_with(&format!("step {step} (t = ")), "{w}");
    assert_eq!(f.times.last().copied(), Some(time));
    assert_eq!(f.times.len() as u64, step + 1);
}

#[test]
fn what_peridigm_never_reads_in_contact_is_accepted_with_warnings() {
    // Peridigm builds only the first model (a second without a Spring Constant is never
    // read) and never looks the interactions' block names up; the deck runs, with a warning
    // for each, and the misspelt block gets a suggestion.
    let unused = "      Unused:\n        Contact Model: \"Short Range Force\"\n        Contact Radius: 2.0\n";
    let pair = "      Bodies:\n        First Block: \"block_1\"\n        Second Block: \"blok_2\"\n        Contact Model: \"Spring\"";
    let d = deck(pair, "0.0", 1.0).replace(
        "    Interactions:\n",
        &format!("{unused}    Interactions:\n"),
    );
    let (result, warnings, _f) = run_unstable(&d, "0.0 0 0 1 1.0\n50.0 0 0 2 1.0\n", false);
    result.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    assert!(
        warnings.iter().any(|w| w.contains(
            "Second Block \"blok_2\" is no block of the model (did you mean 'block_2'?)"
        )),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("contact model \"Unused\" is not used")),
        "{warnings:?}"
    );
    assert!(
        warnings.iter().any(|w| w.contains("leave the block pairs")),
        "{warnings:?}"
    );
}

//! The Verlet solver's bookkeeping against closed forms on points without bonds (no internal
//! force, so every motion is set by the conditions alone): numerical damping, body force,
//! prescribed displacement, the step count and the time step rules (spec §6.2, §6.4, §8.2).
use peridigm::exodus::{ExodusFile, read_exodus};

/// Two points 10 apart with horizon 1, so neither has a bond; `{bc}` holds the conditions and
/// `{verlet}` the Verlet list body.
fn deck(bc: &str, verlet: &str, final_time: &str) -> String {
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
      Number Points X: 2
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    M:
      Material Model: "Elastic"
      Density: 2.0
      Bulk Modulus: 1.0
      Shear Modulus: 1.0
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.0
  Boundary Conditions:
    First Node Set: "1"
{bc}
  Solver:
    Initial Time: 0.0
    Final Time: {final_time}
    Verlet:
{verlet}
  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Velocity: true
"#
    )
}

fn run(text: &str) -> (ExodusFile, peridigm::run::SolverPlan) {
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(text, std::path::Path::new("verlet.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    let plan = *sim.plan();
    sim.run(&mut |_| {}).unwrap();
    (read_exodus(&dir.path().join("run.e")).unwrap(), plan)
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

#[test]
fn numerical_damping_scales_velocity_by_one_minus_c_each_step() {
    let bc = r#"    Kick:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "3.0""#;
    let (file, plan) = run(&deck(
        bc,
        "      Fixed dt: 0.1\n      Numerical Damping: 0.05",
        "1.0",
    ));
    // N = ⌊(t_f − t₀)/Δt⌋ (spec §6.2).
    assert_eq!(plan.steps, ((1.0f64 - 0.0) / 0.1).floor() as u64);
    for step in 0..file.times.len() {
        let v = nodal(&file, step, "VelocityY");
        // No force: v_n = (1 − c)^n v_0 (spec §6.4), to rounding.
        let expected = 3.0 * 0.95f64.powi(step as i32);
        assert!(
            (v[0] - expected).abs() < 1e-14,
            "step {step}: {} vs {expected}",
            v[0]
        );
    }
}

#[test]
fn body_force_gives_constant_acceleration_b_over_rho() {
    let bc = r#"    Gravity:
      Type: "Body Force"
      Node Set: "First Node Set"
      Coordinate: "z"
      Value: "-9.0""#;
    let (file, _) = run(&deck(bc, "      Fixed dt: 0.25", "2.0"));
    for (step, &t) in file.times.iter().enumerate() {
        // Velocity Verlet integrates constant acceleration exactly: u = ½ a t², v = a t with
        // a = b/ρ = −9/2 (spec §6.2 step 11).
        let u = nodal(&file, step, "DisplacementZ");
        let v = nodal(&file, step, "VelocityZ");
        assert!(
            (u[0] - 0.5 * -4.5 * t * t).abs() < 1e-12,
            "t = {t}: u = {}",
            u[0]
        );
        assert!((v[0] - -4.5 * t).abs() < 1e-12, "t = {t}: v = {}", v[0]);
        assert_eq!(
            (u[1], v[1]),
            (0.0, 0.0),
            "the other point carries no body force"
        );
    }
}

#[test]
fn prescribed_displacement_follows_g_minus_its_initial_value() {
    let bc = r#"    Pull:
      Type: "Prescribed Displacement"
      Node Set: "First Node Set"
      Coordinate: "x"
      Value: "0.5 + 2.0*t*t""#;
    let (file, _) = run(&deck(bc, "      Fixed dt: 0.5", "2.0"));
    for (step, &t) in file.times.iter().enumerate() {
        // Increments g(t) − g(t_prev) sum to g(t) − g(0) = 2t²: the value at t₀ is not imposed
        // (spec §8.2, Appendix A.14).
        let u = nodal(&file, step, "DisplacementX");
        assert!((u[0] - 2.0 * t * t).abs() < 1e-12, "t = {t}: u = {}", u[0]);
        if step > 0 {
            // v = Δu/Δt through step 4; the second half kick adds nothing without force.
            let t_prev = file.times[step - 1];
            let v = nodal(&file, step, "VelocityX");
            let expected = 2.0 * (t * t - t_prev * t_prev) / (t - t_prev);
            assert!((v[0] - expected).abs() < 1e-12, "t = {t}: v = {}", v[0]);
        }
    }
}

#[test]
fn fixed_dt_with_a_safety_factor_steps_by_their_product() {
    // Peridigm multiplies them (executeExplicit, spec §6.2, Appendix A.12), and so does this
    // build, with a warning (`tests/accept_warnings.rs` asserts its text).
    let text = deck("", "      Fixed dt: 0.1\n      Safety Factor: 0.5", "1.0");
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("verlet.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    assert_eq!(sim.plan().dt, 0.05);
    assert_eq!(sim.plan().steps, 20);
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.starts_with("warning: verlet.yaml:34:7: ") && n.contains("Δt = 5e-2")),
        "{:?}",
        sim.notes()
    );
}

#[test]
fn step_times_are_products_not_sums() {
    let (file, plan) = run(&deck("", "      Fixed dt: 0.1", "1.05"));
    for (n, &t) in file.times.iter().enumerate() {
        // t_n = t₀ + nΔt exactly as a product (spec §6.2).
        assert_eq!(t, n as f64 * plan.dt);
    }
}

//! The `Diffusion` material and the `ImplicitDiffusion` solver against closed forms (Peridigm
//! `Peridigm_DiffusionMaterial.cpp`, `Peridigm.cpp::executeImplicitDiffusion`; spec §6.8):
//! steady conduction between two prescribed temperatures is the linear profile, the material's
//! flux divergence integrated in time spreads a temperature step as the error function, and
//! the decks Peridigm does not run with these (or this build does not implement) are refused.
use components::bonds::BondFamily;
use components::point::PointData;
use peridigm::exodus::{ExodusFile, read_exodus};
use systems::material::BlockMaterials;
use systems::material::diffusion::flux_divergence;

/// A text mesh of an nx × ny × nz lattice of spacing h from the origin, x fastest; returns the
/// file text and the points' x.
fn lattice(nx: usize, ny: usize, nz: usize, h: f64, x0: f64) -> (String, Vec<f64>) {
    let mut text = String::from("# x y z block volume\n");
    let mut xs = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let x = x0 + i as f64 * h;
                xs.push(x);
                text.push_str(&format!(
                    "{x} {} {} 1 {}\n",
                    j as f64 * h,
                    k as f64 * h,
                    h * h * h
                ));
            }
        }
    }
    (text, xs)
}

fn deck(
    coefficient: f64,
    horizon: f64,
    conditions: &str,
    solver: &str,
    extra_material: &str,
) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "mesh.txt"
  Materials:
    D:
      Material Model: "Diffusion"
      Coefficient: {coefficient:?}
{extra_material}  Blocks:
    B:
      Block Names: "block_1"
      Material: "D"
      Horizon: {horizon}
{conditions}  Solver:
{solver}  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Temperature: true
      Flux_Divergence: true
"#
    )
}

const IMPLICIT_DIFFUSION: &str = r#"    Initial Time: 0.0
    Final Time: 1.0
    Solve For Displacement: false
    Solve For Temperature: true
    ImplicitDiffusion:
      Number of Load Steps: 2
      Relative Tolerance: 1.0e-13
      Belos Relative Tolerance: 1.0e-12
      Maximum Solver Iterations: 10
"#;

fn prepare(
    text: &str,
    mesh: &str,
    dir: &std::path::Path,
) -> Result<peridigm::run::Simulation, peridigm::error::Error> {
    std::fs::write(dir.join("mesh.txt"), mesh).unwrap();
    let deck = peridigm::deck::parse_yaml(text, &dir.join("diffusion.yaml")).unwrap();
    peridigm::run::Simulation::prepare(&deck, dir, dir)
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

/// Node numbers (1-based) of the points with x in [lo, hi].
fn node_set(xs: &[f64], lo: f64, hi: f64) -> String {
    xs.iter()
        .enumerate()
        .filter(|(_, x)| **x >= lo - 1e-12 && **x <= hi + 1e-12)
        .map(|(i, _)| (i + 1).to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The conditions of the 20 × 3 × 3 bar of spacing `h`: T = 10 + 50 x t prescribed on the
/// layer of three lattice planes at its left end, `right` (the condition's `Type` and `Value`
/// lines) on the same layer at its right end.
fn bar_conditions(xs: &[f64], h: f64, right: &str) -> String {
    format!(
        r#"  Boundary Conditions:
    Left Node Set: "{}"
    Right Node Set: "{}"
    Left:
      Type: "Prescribed Temperature"
      Node Set: "Left Node Set"
      Value: "10.0 + 50.0*x*t"
    Right:
{right}      Node Set: "Right Node Set"
"#,
        node_set(xs, 0.0, 2.0 * h),
        node_set(xs, 17.0 * h, 19.0 * h),
    )
}

/// Steady conduction through a 20 × 3 × 3 bar, with T = 10 + 50 x t prescribed on a layer of
/// three lattice planes (≥ δ) at each end. For a T linear in x every free point's sum
/// Σ k (T_j − T_i) V_j vanishes (its family is symmetric under x-reflection), so the discrete
/// steady state is the linear profile itself; the solver must find it from T = 0 inside.
#[test]
fn steady_conduction_between_two_prescribed_temperatures_is_linear() {
    let h = 0.1;
    let (mesh, xs) = lattice(20, 3, 3, h, 0.0);
    let conditions = bar_conditions(
        &xs,
        h,
        "      Type: \"Prescribed Temperature\"\n      Value: \"10.0 + 50.0*x*t\"\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let text = deck(2.5, 3.05 * h, &conditions, IMPLICIT_DIFFUSION, "");
    let mut sim = prepare(&text, &mesh, dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let file = read_exodus(&dir.path().join("run.e")).unwrap();
    assert_eq!(file.times, vec![0.0, 0.5, 1.0]);
    for (step, t) in [(1, 0.5), (2, 1.0)] {
        let temperature = nodal(&file, step, "Temperature");
        let q = nodal(&file, step, "Flux_Divergence");
        let mut worst: f64 = 0.0;
        for (i, x) in xs.iter().enumerate() {
            worst = worst.max((temperature[i] - (10.0 + 50.0 * x * t)).abs());
        }
        assert!(
            worst <= 1e-8,
            "step {step}: worst |T − T_linear| = {worst:e}"
        );
        // Free points balance; the prescribed layers carry the flux (nonzero reactions).
        let free_q = (0..xs.len())
            .filter(|&i| xs[i] > 2.5 * h && xs[i] < 16.5 * h)
            .map(|i| q[i].abs())
            .fold(0.0, f64::max);
        let scale = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(
            scale > 1.0,
            "the end layers must carry a flux, max |q| = {scale}"
        );
        assert!(free_q <= 1e-8 * scale, "free |q| = {free_q:e} of {scale:e}");
    }
}

/// `Thermal Flux` is Peridigm's `NeumannBC` on the temperature, which never evaluates its
/// `Value` and writes nodal values that start at 0 and stay there, and whose rows
/// ImplicitDiffusion holds like a prescribed temperature's. So the bar of
/// `steady_conduction_between_two_prescribed_temperatures_is_linear` with its right layer a
/// `Thermal Flux` of Value 123 t gives the bits of the same bar with that layer a `Prescribed
/// Temperature` of 0: T = 0 there at every frame, falling towards it from the left layer
/// inside, and a `warning:` naming the condition.
#[test]
fn thermal_flux_holds_its_node_set_at_zero_as_peridigms_neumann_bc_does() {
    let h = 0.1;
    let (mesh, xs) = lattice(20, 3, 3, h, 0.0);
    let conditions = |right: &str| bar_conditions(&xs, h, right);
    let run = |right: &str| {
        let dir = tempfile::tempdir().unwrap();
        let text = deck(2.5, 3.05 * h, &conditions(right), IMPLICIT_DIFFUSION, "");
        let mut sim = prepare(&text, &mesh, dir.path()).unwrap();
        let warnings = sim.warnings().to_vec();
        sim.run(&mut |_| {}).unwrap();
        (read_exodus(&dir.path().join("run.e")).unwrap(), warnings)
    };
    let (flux, warnings) = run("      Type: \"Thermal Flux\"\n      Value: \"123.0*t\"\n");
    let (zero, none) = run("      Type: \"Prescribed Temperature\"\n      Value: \"0.0\"\n");
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("Thermal Flux") && w.contains("\"Right\"")),
        "{warnings:?}"
    );
    assert!(!none.iter().any(|w| w.contains("Thermal Flux")), "{none:?}");
    assert_eq!(flux.times, vec![0.0, 0.5, 1.0]);
    for step in 0..flux.times.len() {
        assert_eq!(
            nodal(&flux, step, "Temperature"),
            nodal(&zero, step, "Temperature"),
            "step {step}"
        );
    }
    // The right layer at 0 (not at 123t), the inside falling from the left layer towards it.
    for step in 1..flux.times.len() {
        let temperature = nodal(&flux, step, "Temperature");
        let left = 10.0 + 50.0 * 2.0 * h * flux.times[step];
        for j in 0..xs.len() {
            if xs[j] > 16.5 * h {
                assert_eq!(temperature[j], 0.0, "step {step} point {j}");
            } else if xs[j] > 2.5 * h {
                assert!(
                    temperature[j] > 0.0 && temperature[j] < left,
                    "step {step} point {j}"
                );
                if j > 0 && xs[j - 1] > 2.5 * h {
                    assert!(temperature[j] < temperature[j - 1], "step {step} point {j}");
                }
            }
        }
    }
}

/// ½ erfc: Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5e-7), enough for a 1 % comparison.
fn half_erfc(z: f64) -> f64 {
    let s = z.signum();
    let a = z.abs();
    let t = 1.0 / (1.0 + 0.3275911 * a);
    let poly = t
        * (0.254829592
            + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let erf = 1.0 - poly * (-a * a).exp();
    0.5 * (1.0 - s * erf)
}

/// A temperature step T = 1 (x < 0), 0 (x > 0) on a long line of points spreads as
/// T = ½ erfc(x / (2√(κ t))) under dT/dt = q(T), q the `Diffusion` material's flux divergence
/// integrated explicitly. On a line of spacing h the kernel c·6/(πδ⁴|ξ|) gives, for smooth T,
/// q ≈ κ T'' with κ = ½ Σ_j c 6/(πδ⁴|ξ_j|) ξ_j² V (the kernel's second moment); c is chosen so
/// that κ = 1. Peridigm's ImplicitDiffusion has no transient term, so this checks the
/// material's operator in time: every point within 40 h of the step within 1 % of the jump.
#[test]
fn flux_divergence_spreads_a_temperature_step_as_the_error_function() {
    let (h, delta, n): (f64, f64, usize) = (1.0, 3.05, 240);
    let (mesh, xs) = lattice(n, 1, 1, h, -(n as f64) / 2.0 + 0.5);
    // κ/c = ½ Σ_{m=±1,±2,±3} 6/(πδ⁴ m h) (m h)² V = 6 V h (1 + 2 + 3)/(π δ⁴).
    let kappa_per_c = 6.0 * h * h * h * h * 6.0 / (std::f64::consts::PI * delta.powi(4));
    let c = 1.0 / kappa_per_c;
    let dir = tempfile::tempdir().unwrap();
    let text = deck(c, delta, "", IMPLICIT_DIFFUSION, "");
    let sim = prepare(&text, &mesh, dir.path()).unwrap();
    let world = sim.world();
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let materials = world.resource::<BlockMaterials>();
    assert_eq!(
        bonds.range(n / 2).len(),
        6,
        "a bulk point has three neighbours each side"
    );
    let mut t: Vec<f64> = xs
        .iter()
        .map(|x| if *x < 0.0 { 1.0 } else { 0.0 })
        .collect();
    let mut q = vec![0.0; n];
    // Forward Euler well inside its limit 2/λ_max, λ_max ≤ 4 c Σ 6/(πδ⁴ m) V.
    let lambda = 4.0 * c * 6.0 / (std::f64::consts::PI * delta.powi(4)) * (1.0 + 0.5 + 1.0 / 3.0);
    let final_time = 100.0;
    let steps = (final_time * lambda / 0.2).ceil() as usize;
    let dt = final_time / steps as f64;
    for _ in 0..steps {
        flux_divergence(points, bonds, materials, &t, &mut q);
        for (ti, qi) in t.iter_mut().zip(&q) {
            *ti += dt * qi;
        }
    }
    let mut worst: f64 = 0.0;
    for (i, x) in xs.iter().enumerate() {
        if x.abs() <= 40.0 {
            let exact = half_erfc(x / (2.0 * final_time.sqrt()));
            worst = worst.max((t[i] - exact).abs());
        }
    }
    assert!(worst <= 0.01, "worst |T − ½erfc| = {worst:e}");
}

fn exit_code(text: &str, mesh: &str) -> u8 {
    let dir = tempfile::tempdir().unwrap();
    match prepare(text, mesh, dir.path()) {
        Ok(_) => 0,
        Err(e) => e.exit_code(),
    }
}

/// What Peridigm runs differently or this build does not implement is refused, naming why:
/// Diffusion blocks with a mechanical solver, ImplicitDiffusion without the temperature-only
/// layout or with a mechanical block, `Use Improved Quadrature: true` (exit 3); a missing
/// `Coefficient` is exit 2, as upstream's `params.get<double>` throws.
#[test]
fn diffusion_decks_peridigm_does_not_run_here_are_refused() {
    let (mesh, _) = lattice(4, 2, 2, 1.0, 0.0);
    let verlet = "    Final Time: 1.0\n    Verlet:\n      Fixed dt: 0.1\n";
    assert_eq!(exit_code(&deck(1.0, 1.5, "", verlet, ""), &mesh), 3);
    let mechanical_layout = IMPLICIT_DIFFUSION.replace("Solve For Displacement: false", "");
    assert_eq!(
        exit_code(&deck(1.0, 1.5, "", &mechanical_layout, ""), &mesh),
        3
    );
    let quadrature = "      Use Improved Quadrature: true\n";
    assert_eq!(
        exit_code(&deck(1.0, 1.5, "", IMPLICIT_DIFFUSION, quadrature), &mesh),
        3
    );
    let no_quadrature = "      Use Improved Quadrature: false\n";
    assert_eq!(
        exit_code(
            &deck(1.0, 1.5, "", IMPLICIT_DIFFUSION, no_quadrature),
            &mesh
        ),
        0
    );
    let missing =
        deck(1.0, 1.5, "", IMPLICIT_DIFFUSION, "").replace("      Coefficient: 1.0\n", "");
    assert_eq!(exit_code(&missing, &mesh), 2);
}

/// Two ImplicitDiffusion solvers in sequence: the degrees of freedom come from the first list
/// (the second names none), and each solver starts as `executeImplicitDiffusion` does, with
/// the prescribed temperatures at its t₀ and then the initial conditions again, so the second
/// solver's initial frame shows the `Initial Temperature` inside; its load step then reaches
/// the same steady profile as a single solver.
#[test]
fn a_sequence_of_implicit_diffusion_solvers_restarts_from_the_initial_conditions() {
    let h = 0.1;
    let (mesh, xs) = lattice(20, 3, 3, h, 0.0);
    let conditions = format!(
        r#"  Boundary Conditions:
    Ends Node Set: "{} {}"
    All Node Set: "{}"
    Start:
      Type: "Initial Temperature"
      Node Set: "All Node Set"
      Value: "7.0"
    Ends:
      Type: "Prescribed Temperature"
      Node Set: "Ends Node Set"
      Value: "10.0 + 50.0*x*t"
"#,
        node_set(&xs, 0.0, 2.0 * h),
        node_set(&xs, 17.0 * h, 19.0 * h),
        node_set(&xs, 0.0, 19.0 * h),
    );
    let first = IMPLICIT_DIFFUSION
        .replace("Final Time: 1.0", "Final Time: 0.5")
        .replace("Number of Load Steps: 2", "Number of Load Steps: 1");
    let second = r#"  Solver2:
    Initial Time: 0.5
    Final Time: 1.0
    ImplicitDiffusion:
      Number of Load Steps: 1
      Relative Tolerance: 1.0e-13
      Belos Relative Tolerance: 1.0e-12
"#;
    let text = deck(2.5, 3.05 * h, &conditions, &first, "")
        .replace("  Output:\n", &format!("{second}  Output:\n"));
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(&text, &mesh, dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let file = read_exodus(&dir.path().join("run.e")).unwrap();
    assert_eq!(file.times, vec![0.0, 0.5, 0.5, 1.0]);
    let fixed = |x: f64| x < 2.5 * h || x > 16.5 * h;
    // t = 0: the initial conditions come after the prescribed values, so 7 everywhere.
    assert!(nodal(&file, 0, "Temperature").iter().all(|t| *t == 7.0));
    let restart = nodal(&file, 2, "Temperature");
    let last = nodal(&file, 3, "Temperature");
    for (i, &x) in xs.iter().enumerate() {
        if !fixed(x) {
            assert_eq!(
                restart[i], 7.0,
                "x = {x}: the second solver restarts from 7"
            );
        }
        let exact = 10.0 + 50.0 * x;
        assert!(
            (last[i] - exact).abs() <= 1e-8,
            "x = {x}: {} vs {exact}",
            last[i]
        );
    }
}

/// A load step Peridigm aborts (its residual stays above 100 times the tolerance: here no
/// iteration is allowed) and a flux divergence that is not finite (conductances that overflow)
/// end the run with exit 1 and a message naming the step, where Peridigm's run would stop
/// without reaching its final time.
#[test]
fn failed_implicit_diffusion_steps_end_the_run_with_exit_1() {
    let h = 0.1;
    let (mesh, xs) = lattice(10, 2, 2, h, 0.0);
    let conditions = format!(
        r#"  Boundary Conditions:
    Hot Node Set: "{}"
    Hot:
      Type: "Prescribed Temperature"
      Node Set: "Hot Node Set"
      Value: "100.0*t"
"#,
        node_set(&xs, 0.0, 0.0),
    );
    let no_iterations = IMPLICIT_DIFFUSION.replace(
        "Maximum Solver Iterations: 10",
        "Maximum Solver Iterations: 0",
    );
    let dir = tempfile::tempdir().unwrap();
    let text = deck(1.0, 2.05 * h, &conditions, &no_iterations, "");
    let mut sim = prepare(&text, &mesh, dir.path()).unwrap();
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 1);
    let message = err.to_string();
    assert!(
        message.contains("load step 1") && message.contains("aborts"),
        "{message}"
    );

    // A coefficient whose conductances overflow to infinity.
    let dir = tempfile::tempdir().unwrap();
    let text = deck(1.0e308, 2.05 * h, &conditions, IMPLICIT_DIFFUSION, "");
    let mut sim = prepare(&text, &mesh, dir.path()).unwrap();
    let err = sim.run(&mut |_| {}).unwrap_err();
    assert_eq!(err.exit_code(), 1);
    let message = err.to_string();
    assert!(message.contains("Flux_Divergence"), "{message}");
}

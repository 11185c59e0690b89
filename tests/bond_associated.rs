//! The bond-associated correspondence models end to end (Peridigm
//! `Peridigm_BondAssociatedCorrespondenceMaterial.cpp`): QuasiStatic, NOXQuasiStatic and
//! Implicit settle the free interior of a cube whose outer layers follow an affine field on
//! that field, with the Hooke stress; the coloured finite-difference tangent equals brute-force
//! differences of the whole force; Verlet runs the plastic models, and QuasiStatic the
//! hardening one, on its hardening rule; the DLR fork's `Von Mises Stress` damage breaks an
//! elastic block's bonds at the bond von Mises stress the model writes, and the plastic model
//! writes `Stress_Triaxiality`; the deck keys Peridigm rejects are exit-2 errors that say so.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use peridigm::exodus::{ExodusFile, read_exodus};
use systems::schedule::ModelEvaluation;
use systems::solver::tangent;

const K: f64 = 1.3e11;
const G: f64 = 7.8e10;

/// The affine field u = H x t.
const H: [f64; 9] = [
    1.0e-4, 2.0e-5, 0.0, 3.0e-5, -5.0e-5, 1.0e-5, -1.0e-5, 0.0, 4.0e-5,
];

fn material(model: &str, extra: &str) -> String {
    format!(
        r#"  Materials:
    M:
      Material Model: "{model}"
      Density: 1.0e-6
      Bulk Modulus: {K:e}
      Shear Modulus: {G:e}
{extra}"#
    )
}

fn grid(n: usize) -> String {
    format!(
        r#"  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {n}.0
      Y Length: {n}.0
      Z Length: {n}.0
      Number Points X: {n}
      Number Points Y: {n}
      Number Points Z: {n}
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
"#
    )
}

/// Every point of the 8³ grid outside the central 2³ prescribed to u = H x t: each free point
/// then has a complete three-ring (its stress integral and its neighbours' see whole
/// families), so the affine field is the exact discrete equilibrium.
fn affine_cube(solver: &str, model: &str, extra: &str) -> String {
    let n = 8;
    let mut ids = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let free = [i, j, k].iter().all(|&c| c == 3 || c == 4);
                if !free {
                    ids.push((1 + i + n * j + n * n * k).to_string());
                }
            }
        }
    }
    let value = |row: usize| {
        format!(
            "({:e})*x*t + ({:e})*y*t + ({:e})*z*t",
            H[3 * row],
            H[3 * row + 1],
            H[3 * row + 2]
        )
    };
    format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Outer Node Set: "{}"
    Ux:
      Type: "Prescribed Displacement"
      Node Set: "Outer Node Set"
      Coordinate: "x"
      Value: "{}"
    Uy:
      Type: "Prescribed Displacement"
      Node Set: "Outer Node Set"
      Coordinate: "y"
      Value: "{}"
    Uz:
      Type: "Prescribed Displacement"
      Node Set: "Outer Node Set"
      Coordinate: "z"
      Value: "{}"
  Solver:
    Final Time: 1.0
{solver}  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Cauchy_Stress: true
      Unrotated_Cauchy_Stress: true
      Von_Mises_Stress: true
"#,
        grid(n),
        material(model, extra),
        ids.join(" "),
        value(0),
        value(1),
        value(2)
    )
}

fn run(text: &str) -> (tempfile::TempDir, Result<ExodusFile, String>) {
    let dir = tempfile::tempdir().unwrap();
    let result = peridigm::deck::parse_yaml(text, std::path::Path::new("deck.yaml"))
        .map_err(|e| e.to_string())
        .and_then(|d| {
            peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
                .map_err(|e| e.to_string())
        })
        .and_then(|mut s| s.run(&mut |_| {}).map(|_| ()).map_err(|e| e.to_string()))
        .and_then(|_| read_exodus(&dir.path().join("run.e")).map_err(|e| e.to_string()));
    (dir, result)
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

fn element(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not in {:?}", file.element_var_names));
    file.element_var(step, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

#[test]
fn implicit_solvers_settle_the_free_interior_on_the_affine_field_with_the_hooke_stress() {
    let solvers = [
        "    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n",
        "    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: 1\n      Absolute Tolerance: 1.0e-6\n      Direction:\n        Method: \"Newton\"\n",
        "    Implicit:\n      Fixed dt: 1.0\n      Absolute Tolerance: 1.0e-6\n",
    ];
    let n = 8;
    // Small-strain Hooke stress of ε = sym(H): the rate form over one step differs by O(|H|).
    let eps: [f64; 9] = std::array::from_fn(|k| 0.5 * (H[k] + H[3 * (k % 3) + k / 3]));
    let tr = eps[0] + eps[4] + eps[8];
    let hooke: [f64; 9] = std::array::from_fn(|k| {
        2.0 * G * eps[k]
            + if k % 4 == 0 {
                (K - 2.0 * G / 3.0) * tr
            } else {
                0.0
            }
    });
    let scale = hooke.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for solver in solvers {
        let (_dir, file) = run(&affine_cube(
            solver,
            "Elastic Bond Associated Correspondence",
            "",
        ));
        let file = file.unwrap_or_else(|e| panic!("{solver}: {e}"));
        let last = file.times.len() - 1;
        let ux = nodal(&file, last, "DisplacementX");
        let uy = nodal(&file, last, "DisplacementY");
        let uz = nodal(&file, last, "DisplacementZ");
        let names = ["XX", "XY", "XZ", "YX", "YY", "YZ", "ZX", "ZY", "ZZ"];
        let sigma: Vec<Vec<f64>> = names
            .iter()
            .map(|c| element(&file, last, &format!("Cauchy_Stress{c}")))
            .collect();
        let mut worst_u = 0.0f64;
        let mut worst_s = 0.0f64;
        for k in 3..5 {
            for j in 3..5 {
                for i in 3..5 {
                    let p = i + n * j + n * n * k;
                    let x = [i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5];
                    let exact: [f64; 3] = std::array::from_fn(|r| {
                        H[3 * r] * x[0] + H[3 * r + 1] * x[1] + H[3 * r + 2] * x[2]
                    });
                    let got = [ux[p], uy[p], uz[p]];
                    for r in 0..3 {
                        worst_u = worst_u.max((got[r] - exact[r]).abs() / 1.0e-3);
                    }
                    for c in 0..9 {
                        worst_s = worst_s.max((sigma[c][p] - hooke[c]).abs() / scale);
                    }
                }
            }
        }
        eprintln!("{solver}: interior u off by {worst_u:e} of |u|max, stress by {worst_s:e}");
        // |u| ≤ 1e-3 on the grid; Newton stops at a residual far below the force of a
        // 1e-8 displacement error.
        assert!(
            worst_u < 1.0e-6,
            "{solver}: displacement off by {worst_u:e}"
        );
        if solver.contains("Implicit") {
            // One Newmark step from rest gives v = γ/(βΔt) u = 2u/Δt, and the rate form
            // integrates d Δt = 2ε: twice the Hooke stress, everywhere alike.
            assert!(
                worst_s > 0.9 && worst_s < 1.1,
                "{solver}: stress {worst_s:e}"
            );
        } else {
            assert!(worst_s < 2.0e-3, "{solver}: stress off by {worst_s:e}");
        }
    }
}

#[test]
fn coloured_tangent_equals_brute_force_differences_of_the_whole_force() {
    // A 5×4×4 grid, one quasi-static load step's deformation, then K = ∂(f V)/∂y three ways.
    let text = format!(
        "Peridigm:\n{}{}  Solver:\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 1\n",
        grid(4)
            .replace("X Length: 4.0", "X Length: 5.0")
            .replace("Number Points X: 4", "Number Points X: 5"),
        material(
            "Elastic Bond Associated Correspondence",
            "      Gradient Order Of Accuracy: 2\n"
        )
    );
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("t.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    let mut world: World = std::mem::take(sim.world_mut());
    let x = world.resource::<PointData>().reference.clone();
    let volume = world.resource::<PointData>().volume.clone();
    let n = x.len();
    let field = |p: DVec3| {
        DVec3::new(
            1.0e-3 * p.x * p.y + 2.0e-4 * p.z,
            -2.0e-3 * p.y + 4.0e-4 * p.x * p.x,
            1.5e-3 * p.z * p.x - 2.0e-4 * p.y,
        )
    };
    {
        let mut kin = world.resource_mut::<Kinematics>();
        for (i, &xi) in x.iter().enumerate() {
            let u = field(xi);
            kin.displacement[i] = u;
            kin.current[i] = xi + u;
            kin.velocity[i] = u;
        }
    }
    world.run_schedule(ModelEvaluation);
    let pattern = std::sync::Arc::new(tangent::pattern_of(&world));
    let (colours, n_colours) = tangent::colouring_of(&world);
    let eps = 1.0e-6;
    let coloured =
        tangent::assemble_finite_difference(&mut world, &pattern, &colours, n_colours, eps, 1.0);
    // Brute force: perturb one coordinate of one point (and its velocity by ε/Δt, as the
    // tangent does), evaluate the whole model, difference every force.
    let (y0, v0) = {
        let kin = world.resource::<Kinematics>();
        (kin.current.clone(), kin.velocity.clone())
    };
    let mut brute = vec![[0.0f64; 9]; n * n];
    for p in 0..n {
        for d in 0..3 {
            let mut f = [Vec::new(), Vec::new()];
            for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
                {
                    let mut kin = world.resource_mut::<Kinematics>();
                    kin.current[p][d] = y0[p][d] + sign * eps;
                    kin.velocity[p][d] = v0[p][d] + sign * eps;
                }
                world.run_schedule(ModelEvaluation);
                f[s] = world.resource::<Kinematics>().force_density.clone();
            }
            {
                let mut kin = world.resource_mut::<Kinematics>();
                kin.current[p][d] = y0[p][d];
                kin.velocity[p][d] = v0[p][d];
            }
            for r in 0..n {
                let df = (f[0][r] - f[1][r]) * (volume[r] / (2.0 * eps));
                brute[r * n + p][d] = df.x;
                brute[r * n + p][3 + d] = df.y;
                brute[r * n + p][6 + d] = df.z;
            }
        }
    }
    let scale = brute.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    let mut outside = 0.0f64;
    for r in 0..n {
        let cols = &pattern.cols[pattern.offsets[r]..pattern.offsets[r + 1]];
        for p in 0..n {
            let want = &brute[r * n + p];
            match cols.binary_search(&(p as u32)) {
                Ok(at) => {
                    let got = &coloured.values[pattern.offsets[r] + at];
                    for c in 0..9 {
                        worst = worst.max((got[c] - want[c]).abs() / scale);
                    }
                }
                Err(_) => {
                    for w in want {
                        outside = outside.max(w.abs() / scale);
                    }
                }
            }
        }
    }
    eprintln!(
        "{n_colours} colours for {n} points; coloured vs brute force {worst:e}, outside the pattern {outside:e}"
    );
    assert!(n_colours <= n);
    assert!(worst < 1.0e-6, "coloured FD vs brute force: {worst:e}");
    assert!(
        outside < 1.0e-9,
        "couplings outside the pattern: {outside:e}"
    );
}

/// A 4³ grid of `model` (with its `extra` keys) pulled in uniaxial strain u_x = 0.02 x t by
/// Verlet, writing `Von_Mises_Stress` and `Equivalent_Plastic_Strain` every 10 steps.
fn verlet_pull(model: &str, extra: &str) -> String {
    format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "2.0e-2*x*t"
    Hold Y:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "0.0"
    Hold Z:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "0.0"
  Solver:
    Final Time: 1.0
    Verlet:
      Fixed dt: 0.1
  Output:
    Output Filename: "run"
    Output Frequency: 10
    Output Variables:
      Von_Mises_Stress: true
      Equivalent_Plastic_Strain: true
"#,
        grid(4),
        material(model, extra)
    )
}

#[test]
fn verlet_runs_the_plastic_model_and_writes_its_fields() {
    let text = verlet_pull(
        "Elastic Plastic Bond Associated Correspondence",
        "      Yield Stress: 2.0e8\n      Hourglass Coefficient: 0.0\n",
    );
    let (_dir, file) = run(&text);
    let file = file.unwrap();
    let last = file.times.len() - 1;
    // u_x = 0.02 x t in uniaxial strain: far past yield (2G ε = 3.1e9 > σ_Y), so every point
    // is on the yield surface, with plastic strain.
    for v in element(&file, last, "Von_Mises_Stress") {
        assert!((v - 2.0e8).abs() < 1.0e-6 * 2.0e8, "{v}");
    }
    for e in element(&file, last, "Equivalent_Plastic_Strain") {
        assert!(e > 0.0, "{e}");
    }
}

/// [`verlet_pull`] with damage model `damage` on the block, written every step with `Damage`
/// and `Cauchy_Stress` (every point is prescribed, so every bond keeps F = I + 0.02 t e_x⊗e_x
/// whatever breaks).
fn pull(model: &str, extra: &str, damage: &str) -> String {
    verlet_pull(model, extra)
        .replace(
            "  Blocks:\n",
            &format!("  Damage Models:\n    D:\n{damage}  Blocks:\n"),
        )
        .replace(
            "      Material: \"M\"\n",
            "      Material: \"M\"\n      Damage Model: \"D\"\n",
        )
        .replace("Output Frequency: 10", "Output Frequency: 1")
        .replace(
            "      Equivalent_Plastic_Strain: true\n",
            "      Equivalent_Plastic_Strain: true\n      Damage: true\n      Cauchy_Stress: true\n",
        )
}

/// σ_c = 2G ln(1.011), the von Mises stress of uniaxial strain at t = 0.55, between steps 5
/// and 6; with `Threshold Damage` 0.5 a bond's damage ramps from σ_vm = σ_c/2 (t ≈ 0.275) to
/// σ_c. Every bond of the homogeneous block has the point's von Mises stress (the
/// bond-associated patch test), so the point `Damage` is the bond damage
/// d̃ = (σ_vm/σ_c − ½)/½. As in the fork, the damage model at step k reads the bond stress of
/// the force evaluation of step k − 1: partial at steps 4 to 6, every bond broken from step 7.
#[test]
fn von_mises_stress_damage_breaks_elastic_bond_associated_bonds_at_the_critical_stress() {
    let sigma_c = 2.0 * G * 1.011f64.ln();
    let text = pull(
        "Elastic Bond Associated Correspondence",
        "",
        &format!(
            "      Damage Model: \"Von Mises Stress\"\n      Critical Von Mises Stress: {sigma_c:e}\n      Threshold Damage: 0.5\n      Critical Damage: 1.0\n"
        ),
    )
    // The elastic model has no plastic strain to write.
    .replace("      Equivalent_Plastic_Strain: true\n", "");
    let file = run(&text).1.unwrap();
    assert_eq!(file.times.len(), 11);
    let ramp = |vm: f64| ((vm / sigma_c - 0.5) / 0.5).clamp(0.0, 1.0);
    let mut seen = Vec::new();
    let mut vm_before = 0.0;
    for step in 1..file.times.len() {
        let t = file.times[step];
        let vm = element(&file, step, "Von_Mises_Stress");
        let damage = element(&file, step, "Damage");
        let want = ramp(vm_before);
        for d in &damage {
            assert!((d - want).abs() < 1e-9, "t = {t}: damage {d} vs {want}");
        }
        if want < 1.0 {
            // The rate form integrates d = ε̇/(1 + ε): σ_vm = 2G ln(1 + 0.02 t) to the step's
            // rounding (once every bond is broken the point gradient has no weights left).
            let exact = 2.0 * G * (1.0 + 0.02 * t).ln();
            for v in &vm {
                assert!((v - exact).abs() < 2e-3 * exact, "t = {t}: {v} vs {exact}");
            }
        }
        vm_before = vm[0];
        seen.push(want);
    }
    // No damage before the threshold, partial between, every bond broken from step 7.
    assert_eq!(&seen[..3], &[0.0, 0.0, 0.0], "{seen:?}");
    assert!(seen[3..6].iter().all(|&d| d > 0.0 && d < 1.0), "{seen:?}");
    assert!(seen[6..].iter().all(|&d| d == 1.0), "{seen:?}");
}

/// Past yield every point of the uniaxial-strain block is on the yield surface, σ_vm = σ_Y,
/// and its triaxiality is the mean stress over σ_Y: `Stress_Triaxiality` = tr σ / (3 σ_Y) of the
/// written Cauchy stress (whose trace the rotation keeps), ≈ K ln(1.02)/σ_Y at t = 1.
#[test]
fn the_plastic_model_writes_the_point_stress_triaxiality() {
    let sigma_y = 2.0e8;
    let text = pull(
        "Elastic Plastic Bond Associated Correspondence",
        &format!("      Yield Stress: {sigma_y:e}\n"),
        "      Damage Model: \"Von Mises Stress\"\n      Critical Von Mises Stress: 1.0e12\n",
    )
    .replace(
        "      Cauchy_Stress: true\n",
        "      Cauchy_Stress: true\n      Stress_Triaxiality: true\n",
    );
    let file = run(&text).1.unwrap();
    let last = file.times.len() - 1;
    let eta = element(&file, last, "Stress_Triaxiality");
    let vm = element(&file, last, "Von_Mises_Stress");
    let trace: Vec<f64> = (0..eta.len())
        .map(|i| {
            ["XX", "YY", "ZZ"]
                .iter()
                .map(|c| element(&file, last, &format!("Cauchy_Stress{c}"))[i])
                .sum()
        })
        .collect();
    for i in 0..eta.len() {
        assert!((vm[i] - sigma_y).abs() < 1e-6 * sigma_y, "{}", vm[i]);
        let want = trace[i] / (3.0 * vm[i]);
        assert!(
            (eta[i] - want).abs() < 1e-9 * want.abs(),
            "{} vs {want}",
            eta[i]
        );
        let approx = K * 1.02f64.ln() / sigma_y;
        assert!(
            (eta[i] - approx).abs() < 2e-3 * approx,
            "{} vs {approx}",
            eta[i]
        );
    }
}

fn error_of(model: &str, extra: &str) -> String {
    let text = format!(
        "Peridigm:\n{}{}  Solver:\n    Final Time: 1.0\n    Verlet:\n      Fixed dt: 0.1\n",
        grid(4),
        material(model, extra)
    );
    run(&text).1.expect_err("refused")
}

#[test]
fn keys_peridigm_rejects_are_errors_that_say_so() {
    let e = error_of(
        "Elastic Bond Associated Correspondence",
        "      Thermal Expansion Coefficient: 1.0e-5\n",
    );
    assert!(e.contains("Peridigm rejects"), "{e}");
    let e = error_of(
        "Elastic Bond Associated Correspondence",
        "      Gradient Order Of Accuracy: 0\n",
    );
    assert!(e.contains("Gradient Order Of Accuracy"), "{e}");
    let e = error_of("Elastic Plastic Bond Associated Correspondence", "");
    assert!(e.contains("Yield Stress"), "{e}");
}

/// The power law of the hardening decks below: σ_y = 2e6 (1 + ε̄ᵖ/1e-4)^0.3.
const POWER_LAW: &str = "      Hardening Rule: \"Power-law\"\n      Hardening Parameters:\n        Yield Stress: 2.0e6\n        Hardening Characteristic Strain: 1.0e-4\n        Hardening Exponent: 0.3\n";

fn power_law_flow(eqps: f64) -> f64 {
    2.0e6 * (1.0 + eqps / 1.0e-4).powf(0.3)
}

#[test]
fn verlet_runs_the_isotropic_hardening_model_on_its_hardening_rule() {
    // The uniaxial-strain pull of the plastic test above (2G ε = 3.1e9 at the end, far past
    // σ_y(0) = 2e6): every point flows, and its von Mises stress is the rule's flow stress at
    // its plastic strain.
    let text = verlet_pull(
        "Isotropic Hardening Bond Associated Correspondence",
        POWER_LAW,
    );
    let (_dir, file) = run(&text);
    let file = file.unwrap();
    let last = file.times.len() - 1;
    let vm = element(&file, last, "Von_Mises_Stress");
    let eqps = element(&file, last, "Equivalent_Plastic_Strain");
    for (v, e) in vm.iter().zip(&eqps) {
        assert!(*e > 1.0e-3, "{e}");
        let flow = power_law_flow(*e);
        assert!(
            (v - flow).abs() < 1.0e-9 * flow,
            "σ_vm = {v}, σ_y(ε̄ᵖ) = {flow}"
        );
    }
}

#[test]
fn quasi_static_settles_the_hardening_cube_on_the_affine_field_and_the_rule() {
    // The affine cube of the implicit test (2G|ε| ≈ 1.6e7 > σ_y(0) = 2e6): the plastic state
    // is as homogeneous as the elastic one, so the free interior still sits on the affine
    // field, and each of its points on the rule's flow stress.
    for rule in [
        POWER_LAW,
        "      Hardening Rule: \"Saturation type exponential\"\n      Hardening Parameters:\n        Initial Yield Stress: 2.0e6\n        Saturated Yield Stress: 4.0e6\n        Exponential Constant: 5.0e3\n        Linear Constant: 1.0e8\n",
    ] {
        let text = affine_cube(
            "    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n",
            "Isotropic Hardening Bond Associated Correspondence",
            rule,
        )
        .replace(
            "      Von_Mises_Stress: true\n",
            "      Von_Mises_Stress: true\n      Equivalent_Plastic_Strain: true\n",
        );
        let (_dir, file) = run(&text);
        let file = file.unwrap_or_else(|e| panic!("{rule}: {e}"));
        let last = file.times.len() - 1;
        let ux = nodal(&file, last, "DisplacementX");
        let vm = element(&file, last, "Von_Mises_Stress");
        let eqps = element(&file, last, "Equivalent_Plastic_Strain");
        let n = 8;
        for k in 3..5 {
            for j in 3..5 {
                for i in 3..5 {
                    let p = i + n * j + n * n * k;
                    let x = [i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5];
                    let exact = H[0] * x[0] + H[1] * x[1] + H[2] * x[2];
                    assert!(
                        (ux[p] - exact).abs() < 1.0e-9,
                        "{rule}: u_x {} vs {exact}",
                        ux[p]
                    );
                    assert!(eqps[p] > 0.0, "{rule}: no plastic strain");
                    let flow = if rule == POWER_LAW {
                        power_law_flow(eqps[p])
                    } else {
                        2.0e6 + 2.0e6 * (1.0 - (-5.0e3 * eqps[p]).exp()) + 1.0e8 * eqps[p]
                    };
                    assert!(
                        (vm[p] - flow).abs() < 1.0e-9 * flow,
                        "{rule}: σ_vm = {}, σ_y(ε̄ᵖ) = {flow}",
                        vm[p]
                    );
                }
            }
        }
    }
}

#[test]
fn isotropic_hardening_deck_errors_say_what_peridigm_rejects() {
    let model = "Isotropic Hardening Bond Associated Correspondence";
    let rejects = "Peridigm rejects";
    let cases: [(String, [&str; 2]); 7] = [
        (String::new(), ["Hardening Rule", rejects]),
        (
            POWER_LAW.replace("Power-law", "Linear"),
            ["unrecognized hardening rule", rejects],
        ),
        (
            "      Hardening Rule: \"Power-law\"\n".into(),
            ["Hardening Parameters", rejects],
        ),
        (
            POWER_LAW.replace("        Hardening Exponent: 0.3\n", ""),
            ["Hardening Exponent", rejects],
        ),
        (
            POWER_LAW.replace("Strain: 1.0e-4", "Strain: 0.0"),
            ["Hardening Characteristic Strain", "positive"],
        ),
        (
            POWER_LAW.replace("Exponent:", "Exponant:"),
            ["Exponant", "Hardening Exponent"],
        ),
        (
            format!("{POWER_LAW}      Yield Stress: 2.0e6\n"),
            ["Yield Stress", "Hardening Parameters"],
        ),
    ];
    for (extra, expected) in &cases {
        let e = error_of(model, extra);
        assert!(expected.iter().all(|x| e.contains(x)), "{extra}: {e}");
    }
    let e = error_of(
        "Elastic Plastic Bond Associated Correspondence",
        &format!("      Yield Stress: 2.0e8\n{POWER_LAW}"),
    );
    assert!(e.contains("Hardening Rule") && e.contains(model), "{e}");
}

#[test]
fn a_key_of_the_other_hardening_rule_is_a_warning() {
    let text = format!(
        "Peridigm:\n{}{}  Solver:\n    Final Time: 0.1\n    Verlet:\n      Fixed dt: 0.1\n",
        grid(4),
        material(
            "Isotropic Hardening Bond Associated Correspondence",
            &format!("{POWER_LAW}        Linear Constant: 1.0e8\n")
        )
    );
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("deck.yaml")).unwrap();
    let sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.starts_with("warning: deck.yaml:")
                && n.contains("`Linear Constant` belongs to the \"Saturation type exponential\"")),
        "{:?}",
        sim.notes()
    );
}

//! The ordinary state-based material models against Peridigm's material-point tables and
//! against analytic results (issue 7).
//!
//! - `utPeridigm_ElasticPlastic/ep.gold.dat` and `twoPoint_SLS_Relaxation/*.gold.dat`: the
//!   two-point drivers of Peridigm's unit tests (`src/materials/unit_test/…`), rerun on our
//!   kernels step for step.
//! - Uniaxial yield of `Elastic Plastic` at the stated `Yield Stress`, the hardening slope of
//!   `Elastic Plastic Hardening`, viscoelastic relaxation to the long-time modulus with time
//!   constant τ_b, thermal expansion of a free cube, and `Pals` under homogeneous deformations.
mod common;

use components::DVec3;
use components::bonds::BondFamily;
use systems::material::elastic::{ElasticParams, bond_force_states, dilatation, weighted_volume};
use systems::material::elastic_plastic::{self, ElasticPlasticParams, PlasticInputs};
use systems::material::elastic_plastic_hardening::{self, ElasticPlasticHardeningParams};
use systems::material::force_density;
use systems::material::pals::{self, PalsInfluence, PalsParams};
use systems::material::viscoelastic::{self, ViscoelasticInputs, ViscoelasticParams};

/// Rows of a whitespace-separated table.
fn table(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The two points of Peridigm's material unit tests: (0,0,0) and (1,1,0), unit volumes,
/// bonded to each other.
fn two_points() -> (Vec<DVec3>, BondFamily, Vec<f64>) {
    let x = vec![DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0)];
    let bonds = BondFamily::from_lists(&[vec![1], vec![0]], &x);
    (x, bonds, vec![1.0, 1.0])
}

/// Peridigm's K and G from E and ν, in the unit tests' operation order.
fn aluminium() -> (f64, f64, f64, f64) {
    let (e, nu) = (68.9e3, 0.33);
    (e / 3.0 / (1.0 - 2.0 * nu), e / 2.0 / (1.0 + nu), e, nu)
}

/// Whether `ours` rounds to `printed`, a value written with `digits` significant digits.
fn rounds_to(ours: f64, printed: f64, digits: i32) -> bool {
    if printed == 0.0 {
        return ours.abs() < 1e-300;
    }
    let exponent = printed.abs().log10().floor() as i32;
    let half_unit = 0.5 * 10f64.powi(exponent - digits + 1);
    (ours - printed).abs() <= half_unit * (1.0 + 1e-9)
}

#[test]
fn elastic_plastic_two_point_hysteresis_reproduces_peridigm_table() {
    let Some(dir) = common::case("utPeridigm_ElasticPlastic") else {
        return;
    };
    let gold = table(&dir.join("ep.gold.dat"));
    assert_eq!(gold.len(), 151);
    let (x, bonds, vol) = two_points();
    let (k, g, _, _) = aluminium();
    let p = ElasticPlasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        // The current driver passes 351.79/√3, but the stored table was written by its older
        // version with `double Y = 351.79;` (its plateau 417.245 = 2√(2ψ₀) with σ_Y = 351.79,
        // δ = √2); the /√3 was added later without regenerating the table.
        yield_stress: 351.79,
        planar_thickness: None,
    };
    let horizon = [2f64.sqrt(); 2];
    let mut m = vec![0.0; 2];
    weighted_volume(&bonds, &[1.0; 2], &vol, |_| true, &mut m);
    let theta = [0.0; 2]; // the unit test holds the dilatation at 0
    let (mut edp_n, mut edp_np1) = (vec![0.0; 2], vec![0.0; 2]);
    let (mut lambda_n, mut lambda_np1) = (vec![0.0; 2], vec![0.0; 2]);
    let mut t = vec![0.0; 2];
    let mut f = vec![DVec3::ZERO; 2];
    // Three stages of 50 steps, dt = 1/50: load to 0.0051, unload to −0.0005, reload to
    // 0.001275, point 2 driven in x at the stage's constant velocity.
    let stages = [(0.0, 0.0051), (0.0051, -0.0005), (-0.0005, 0.001275)];
    let dt = 1.0 / 50.0;
    let (mut time, mut u1x) = (0.0, 0.0);
    let mut row = 1;
    let mut plateau: f64 = 0.0;
    for (start, end) in stages {
        let v1x: f64 = end - start;
        for _ in 0..50 {
            time += dt;
            let y = vec![x[0], DVec3::new(x[1].x + u1x + v1x * dt, x[1].y, x[1].z)];
            let input = PlasticInputs {
                bonds: &bonds,
                y: &y,
                volume: &vol,
                damage: &[0.0; 2],
                m: &m,
                theta: &theta,
                horizon: &horizon,
                edp_n: &edp_n,
                lambda_n: &lambda_n,
            };
            elastic_plastic::force_states(
                &input,
                |_| Some(p),
                &mut lambda_np1,
                &mut edp_np1,
                &mut t,
            );
            force_density(&bonds, &t, &y, &vol, &mut f);
            let sign = -f[1].x / f[1].x.abs();
            u1x += v1x * dt;
            let force = sign * f[1].length();
            plateau = plateau.max(force.abs());
            let gold_row = &gold[row];
            assert!(
                rounds_to(time, gold_row[0], 6)
                    && rounds_to(u1x, gold_row[1], 6)
                    && rounds_to(force, gold_row[2], 6),
                "row {row}: ours ({time}, {u1x}, {force}), Peridigm {gold_row:?}"
            );
            std::mem::swap(&mut edp_n, &mut edp_np1);
            std::mem::swap(&mut lambda_n, &mut lambda_np1);
            row += 1;
        }
    }
    assert_eq!(row, 151);
    // The yield plateau of the table (perfect plasticity caps the force at 417.245).
    assert!(rounds_to(plateau, 417.245, 6), "plateau {plateau}");
}

/// Runs Peridigm's two-point shear relaxation (`twoPoint_SLS_Relaxation.cpp`): a step shear
/// u_x = 1e-6 of point 2 held for 100 steps of 0.06, dilatation held at 0. Returns rows
/// (t, u_x, signed |f_2|), the first from the elastic model as in the C++ driver.
fn sls_relaxation(lambda_i: f64) -> Vec<[f64; 3]> {
    let (x, bonds, vol) = two_points();
    let (k, g, _, _) = aluminium();
    let u1x = 1.0e-6;
    let y = vec![x[0], DVec3::new(x[1].x + u1x, x[1].y, x[1].z)];
    let mut m = vec![0.0; 2];
    weighted_volume(&bonds, &[1.0; 2], &vol, |_| true, &mut m);
    let theta = [0.0; 2];
    let mut t = vec![0.0; 2];
    let mut f = vec![DVec3::ZERO; 2];
    let elastic = ElasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        thermal_expansion: 0.0,
        compute_partial_stress: false,
    };
    bond_force_states(
        &bonds,
        &[1.0; 2],
        &y,
        &[0.0; 2],
        &m,
        &theta,
        &[0.0; 2],
        |_| Some(elastic),
        &mut t,
    );
    force_density(&bonds, &t, &y, &vol, &mut f);
    let sign = -f[1].x / f[1].x.abs();
    let mut rows = vec![[0.0, u1x, sign * f[1].length()]];
    let p = ViscoelasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        lambda_i,
        tau_b: 2.0,
    };
    let dt = (6.0 - 0.0) / 100.0;
    let lengths: Vec<f64> = [y[1] - y[0], y[0] - y[1]]
        .iter()
        .map(|e| e.length())
        .collect();
    let (mut back_n, mut back_np1) = (vec![0.0; 2], vec![0.0; 2]);
    let (mut len_n, mut len_np1) = (lengths.clone(), lengths);
    let mut time = 0.0;
    for _ in 0..100 {
        time += dt;
        let input = ViscoelasticInputs {
            bonds: &bonds,
            y: &y,
            damage: &[0.0; 2],
            m: &m,
            theta_np1: &theta,
            theta_n: &theta,
            length_n: &len_n,
            back_n: &back_n,
            dt,
        };
        viscoelastic::force_states(&input, |_| Some(p), &mut back_np1, &mut len_np1, &mut t);
        force_density(&bonds, &t, &y, &vol, &mut f);
        let sign = -f[1].x / f[1].x.abs();
        rows.push([time, u1x, sign * f[1].length()]);
        std::mem::swap(&mut back_n, &mut back_np1);
        std::mem::swap(&mut len_n, &mut len_np1);
    }
    rows
}

#[test]
fn viscoelastic_two_point_relaxation_reproduces_peridigm_tables() {
    let Some(dir) = common::case("twoPoint_SLS_Relaxation") else {
        return;
    };
    for (file, lambda_i) in [
        ("twoPoint_SLS_Relaxation.gold.dat", 0.5),
        ("twoPoint_Maxwell_Relaxation.gold.dat", 0.99),
    ] {
        let gold = table(&dir.join(file));
        let ours = sls_relaxation(lambda_i);
        assert_eq!(gold.len(), ours.len(), "{file}");
        let mut worst: f64 = 0.0;
        for (g, o) in gold.iter().zip(&ours) {
            // Times are printed with 3 digits, u_x with 1; the force with 16.
            assert!(
                rounds_to(o[0], g[0], 3) && rounds_to(o[1], g[1], 1),
                "{o:?} vs {g:?}"
            );
            let rel = (o[2] - g[2]).abs() / g[2].abs();
            worst = worst.max(rel);
        }
        assert!(
            worst <= 1e-10,
            "{file}: worst relative force difference {worst:e}"
        );
        eprintln!("{file}: worst relative force difference {worst:e}");
    }
}

#[test]
fn viscoelastic_relaxes_to_the_long_time_modulus_with_time_constant_tau_b() {
    // For a held deviatoric extension e_d0 the force is
    // f(t) = 2 e_d0 [(1−λ_i) α + λ_i α e^{−t/τ_b}] (α = 15G/m, m = 2): it starts at the
    // instantaneous modulus, decays with time constant τ_b and ends at the long-time modulus.
    let (_, g, e, nu) = aluminium();
    for lambda_i in [0.01, 0.5, 0.99] {
        let rows = sls_relaxation(lambda_i);
        let ed0 = 1.0e-6 / 2f64.sqrt();
        let alpha = 15.0 * g / 2.0;
        assert!((alpha - 15.0 * e / (1.0 + nu) / 2.0 / 2.0).abs() < 1e-9 * alpha);
        let mut worst: f64 = 0.0;
        for r in &rows[1..] {
            let exact =
                2.0 * ed0 * ((1.0 - lambda_i) * alpha + lambda_i * alpha * (-r[0] / 2.0).exp());
            // The bond stretch is |η| − ζ of a finite shear, so e_d0 = 1e-6/√2 holds to O(1e-6).
            worst = worst.max((r[2] - exact).abs() / exact);
        }
        assert!(worst < 2e-6, "λ_i = {lambda_i}: {worst:e}");
        // One time constant after the step the relaxing part has fallen to 1/e.
        let long = 2.0 * ed0 * (1.0 - lambda_i) * alpha;
        let short = 2.0 * ed0 * alpha;
        let at_tau = rows.iter().find(|r| (r[0] - 2.04).abs() < 1e-9).unwrap();
        let expect = long + (short - long) * (-2.04f64 / 2.0).exp();
        assert!((at_tau[2] - expect).abs() < 2e-6 * expect);
    }
}

/// A point at the origin with every lattice neighbour (spacing h) within δ = 4.01h: a family
/// close to a full sphere. Returns reference positions (centre first), bonds of the centre
/// only, volumes h³.
fn lattice_family(h: f64) -> (Vec<DVec3>, BondFamily, Vec<f64>) {
    let delta = 4.01 * h;
    let mut x = vec![DVec3::ZERO];
    let n = 4;
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let p = DVec3::new(i as f64, j as f64, k as f64) * h;
                if p != DVec3::ZERO && p.length() <= delta {
                    x.push(p);
                }
            }
        }
    }
    let mut lists = vec![(1..x.len() as u32).collect::<Vec<_>>()];
    lists.extend((1..x.len()).map(|_| Vec::new()));
    let bonds = BondFamily::from_lists(&lists, &x);
    let vol = vec![h * h * h; x.len()];
    (x, bonds, vol)
}

/// The family under uniaxial stress of strain ε along x (lateral −νε).
fn uniaxial(x: &[DVec3], eps: f64, nu: f64) -> Vec<DVec3> {
    x.iter()
        .map(|p| {
            DVec3::new(
                p.x * (1.0 + eps),
                p.y * (1.0 - nu * eps),
                p.z * (1.0 - nu * eps),
            )
        })
        .collect()
}

#[test]
fn elastic_plastic_yields_in_uniaxial_stress_at_the_yield_stress() {
    // ψ₀ = 25σ_Y²/(8πδ⁵) is Mitchell's yield value for which ½‖t^d‖² = ψ₀ exactly when the
    // von Mises stress of a homogeneous deformation is σ_Y (full spherical family). Under
    // uniaxial stress σ_vm = Eε, so the first plastic step is at ε = σ_Y/E, up to the
    // lattice's quadrature error.
    let h = 0.25;
    let (x, bonds, vol) = lattice_family(h);
    let delta = 4.01 * h;
    let (k, g) = (60.0e3, 27.0e3);
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let sigma_y = 300.0;
    let p = ElasticPlasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        yield_stress: sigma_y,
        planar_thickness: None,
    };
    let n = x.len();
    let nb = bonds.n_bonds();
    let omega = vec![1.0; nb];
    let mut m = vec![0.0; n];
    weighted_volume(&bonds, &omega, &vol, |i| i == 0, &mut m);
    // The lattice sphere's m differs from the continuum 4πδ⁵/5 by a few per cent; ψ₀ is
    // derived for the continuum ball, so it is evaluated at the radius of the ball with this m.
    let delta_eff = (5.0 * m[0] / (4.0 * std::f64::consts::PI)).powf(0.2);
    assert!((delta_eff - delta).abs() < 0.05 * delta);
    let horizon = vec![delta_eff; n];
    let (mut edp_n, mut edp_np1) = (vec![0.0; nb], vec![0.0; nb]);
    let (mut lambda_n, mut lambda_np1) = (vec![0.0; n], vec![0.0; n]);
    let mut t = vec![0.0; nb];
    let mut theta = vec![0.0; n];
    let eps_y = sigma_y / e;
    let steps = 400;
    let mut first_plastic = None;
    for s in 1..=steps {
        let eps = 2.0 * eps_y * s as f64 / steps as f64;
        let y = uniaxial(&x, eps, nu);
        dilatation(
            &bonds,
            &omega,
            &y,
            &vol,
            &vec![0.0; nb],
            &m,
            |i| (i == 0).then_some(0.0),
            &mut theta,
        );
        let input = PlasticInputs {
            bonds: &bonds,
            y: &y,
            volume: &vol,
            damage: &vec![0.0; nb],
            m: &m,
            theta: &theta,
            horizon: &horizon,
            edp_n: &edp_n,
            lambda_n: &lambda_n,
        };
        elastic_plastic::force_states(
            &input,
            |i| (i == 0).then_some(p),
            &mut lambda_np1,
            &mut edp_np1,
            &mut t,
        );
        if lambda_np1[0] > 0.0 && first_plastic.is_none() {
            first_plastic = Some(eps);
            // Perfect plasticity: the deviatoric force norm is held at √(2ψ₀).
            let alpha = 15.0 * g / m[0];
            let c = 3.0 * k * theta[0] / m[0];
            let norm: f64 = bonds
                .range(0)
                .map(|b| {
                    let td = t[b] - c * bonds.length[b];
                    td * td * vol[bonds.neighbors[b] as usize]
                })
                .sum::<f64>()
                .sqrt();
            let cap = (2.0 * p.yield_value(delta_eff)).sqrt();
            assert!(
                (norm - cap).abs() < 1e-9 * cap,
                "{norm} vs {cap}, α {alpha}"
            );
        }
        std::mem::swap(&mut edp_n, &mut edp_np1);
        std::mem::swap(&mut lambda_n, &mut lambda_np1);
    }
    let eps = first_plastic.expect("the point yields before 2σ_Y/E");
    let rel = (eps - eps_y).abs() / eps_y;
    eprintln!("uniaxial yield at ε = {eps:e}, σ_Y/E = {eps_y:e} ({rel:.2e} relative)");
    assert!(rel < 0.02, "yield strain {eps:e} vs σ_Y/E {eps_y:e}");
}

#[test]
fn hardening_follows_the_hardening_modulus() {
    // Past yield every plastic step satisfies ½‖t^d‖² = ψ + H λ: the yield surface grows with
    // slope H in λ (backward Euler consistency, spec §3.4), and λ grows monotonically.
    let h = 0.25;
    let (x, bonds, vol) = lattice_family(h);
    let delta = 4.01 * h;
    let (k, g) = (60.0e3, 27.0e3);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    let e = 9.0 * k * g / (3.0 * k + g);
    let hard = 5.0e2;
    let p = ElasticPlasticHardeningParams {
        bulk_modulus: k,
        shear_modulus: g,
        yield_stress: 300.0,
        hardening_modulus: hard,
        shear_correction: false,
    };
    let n = x.len();
    let nb = bonds.n_bonds();
    let omega = vec![1.0; nb];
    let mut m = vec![0.0; n];
    weighted_volume(&bonds, &omega, &vol, |i| i == 0, &mut m);
    let horizon = vec![delta; n];
    let scf = vec![1.0; n];
    let (mut edp_n, mut edp_np1) = (vec![0.0; nb], vec![0.0; nb]);
    let (mut lambda_n, mut lambda_np1) = (vec![0.0; n], vec![0.0; n]);
    let mut t = vec![0.0; nb];
    let mut theta = vec![0.0; n];
    let psi = p.yield_value(delta);
    let alpha = 15.0 * g / m[0];
    let mut plastic_steps = 0;
    let mut last_lambda = 0.0;
    for s in 1..=200 {
        let eps = 4.0 * 300.0 / e * s as f64 / 200.0;
        let y = uniaxial(&x, eps, nu);
        dilatation(
            &bonds,
            &omega,
            &y,
            &vol,
            &vec![0.0; nb],
            &m,
            |i| (i == 0).then_some(0.0),
            &mut theta,
        );
        let input = PlasticInputs {
            bonds: &bonds,
            y: &y,
            volume: &vol,
            damage: &vec![0.0; nb],
            m: &m,
            theta: &theta,
            horizon: &horizon,
            edp_n: &edp_n,
            lambda_n: &lambda_n,
        };
        elastic_plastic_hardening::force_states(
            &input,
            &scf,
            |i| (i == 0).then_some(p),
            &mut lambda_np1,
            &mut edp_np1,
            &mut t,
        );
        if lambda_np1[0] > lambda_n[0] {
            plastic_steps += 1;
            let c = 3.0 * k * theta[0] / m[0];
            let norm2: f64 = bonds
                .range(0)
                .map(|b| {
                    let td = t[b] - c * bonds.length[b];
                    td * td * vol[bonds.neighbors[b] as usize]
                })
                .sum();
            let surface = psi + hard * lambda_np1[0];
            assert!(
                (0.5 * norm2 - surface).abs() < 1e-9 * surface,
                "step {s}: ½‖t‖² {} vs ψ + Hλ {surface} (α {alpha})",
                0.5 * norm2
            );
            assert!(lambda_np1[0] > last_lambda);
            last_lambda = lambda_np1[0];
        }
        std::mem::swap(&mut edp_n, &mut edp_np1);
        std::mem::swap(&mut lambda_n, &mut lambda_np1);
    }
    assert!(plastic_steps > 100, "{plastic_steps} plastic steps");
}

#[test]
fn shear_correction_factor_is_one_in_the_bulk() {
    // A full spherical family has the continuum shear response, so s = 15Σ/(4γ²m) ≈ 1.
    let h = 0.25;
    let (x, bonds, vol) = lattice_family(h);
    let nb = bonds.n_bonds();
    let omega = vec![1.0; nb];
    let mut m = vec![0.0; x.len()];
    weighted_volume(&bonds, &omega, &vol, |i| i == 0, &mut m);
    let mut s = vec![0.0; x.len()];
    elastic_plastic_hardening::shear_correction_factors(
        &bonds,
        &x,
        &vol,
        &omega,
        &m,
        |i| i == 0,
        &mut s,
    );
    assert!((s[0] - 1.0).abs() < 0.03, "s = {}", s[0]);
    assert_eq!(s[1], 1.0);
}

/// Points of an n³ lattice of spacing h, with every pair within δ bonded.
fn cube(n: usize, h: f64, delta: f64) -> (Vec<DVec3>, BondFamily, Vec<f64>) {
    let mut x = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                x.push(DVec3::new(i as f64, j as f64, k as f64) * h);
            }
        }
    }
    let lists: Vec<Vec<u32>> = (0..x.len())
        .map(|i| {
            (0..x.len() as u32)
                .filter(|&j| j as usize != i && (x[j as usize] - x[i]).length() <= delta)
                .collect()
        })
        .collect();
    let bonds = BondFamily::from_lists(&lists, &x);
    let vol = vec![h * h * h; x.len()];
    (x, bonds, vol)
}

#[test]
fn free_thermal_expansion_is_strain_alpha_delta_t_with_zero_force() {
    // A free cube heated by ΔT expands to y = (1 + α_T ΔT) X with no force anywhere, surface
    // points included; held at its reference shape it is loaded (compressive force states).
    let (x, bonds, vol) = cube(5, 1.0, 1.75);
    let n = x.len();
    let nb = bonds.n_bonds();
    let omega = vec![1.0; nb];
    let (alpha_t, dt_k) = (1.0e-5, 1000.0);
    let p = ElasticParams {
        bulk_modulus: 130.0e9,
        shear_modulus: 60.0e9,
        thermal_expansion: alpha_t,
        compute_partial_stress: false,
    };
    let delta_t = vec![dt_k; n];
    let mut m = vec![0.0; n];
    weighted_volume(&bonds, &omega, &vol, |_| true, &mut m);
    let run = |y: &[DVec3]| {
        let mut theta = vec![0.0; n];
        dilatation(
            &bonds,
            &omega,
            y,
            &vol,
            &vec![0.0; nb],
            &m,
            |i| Some(alpha_t * delta_t[i]),
            &mut theta,
        );
        let mut t = vec![0.0; nb];
        bond_force_states(
            &bonds,
            &omega,
            y,
            &vec![0.0; nb],
            &m,
            &theta,
            &delta_t,
            |_| Some(p),
            &mut t,
        );
        let mut f = vec![DVec3::ZERO; n];
        force_density(&bonds, &t, y, &vol, &mut f);
        (theta, t, f)
    };
    let expanded: Vec<DVec3> = x.iter().map(|p| *p * (1.0 + alpha_t * dt_k)).collect();
    let (theta, _, f) = run(&expanded);
    // Force scale: K α ΔT over the family, ~1e9 per unit volume².
    let scale = 3.0 * p.bulk_modulus * alpha_t * dt_k;
    let worst_f = f.iter().map(|v| v.length()).fold(0.0, f64::max);
    let worst_theta = theta.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!("free expansion: max |f| = {worst_f:e} (scale {scale:e}), max |θ| = {worst_theta:e}");
    assert!(worst_f < 1e-6 * scale, "{worst_f:e}");
    assert!(worst_theta < 1e-12);
    // The strain of the free state is α ΔT along every bond.
    for b in 0..nb {
        let i = bonds.owner(b);
        let j = bonds.neighbors[b] as usize;
        let strain = (expanded[j] - expanded[i]).length() / bonds.length[b] - 1.0;
        assert!((strain - alpha_t * dt_k).abs() < 1e-12);
    }
    let (theta0, t0, _) = run(&x);
    assert!(
        theta0
            .iter()
            .all(|&th| (th + 3.0 * alpha_t * dt_k).abs() < 1e-12 * 1e3)
    );
    assert!(t0.iter().all(|&t| t < 0.0));
}

/// Pals on an n³ lattice (δ/h = 3.015, as in Pals_Simple_Shear) under a homogeneous
/// deformation y = X + H X: θ and W at every point, surface points included.
fn pals_homogeneous(hmat: [[f64; 3]; 3]) -> (Vec<f64>, Vec<f64>, PalsParams) {
    let h = 1.0 / 7.0;
    let delta = 3.015 * h;
    let (x, bonds, vol) = cube(7, h, delta);
    let n = x.len();
    let p = PalsParams {
        bulk_modulus: 67.55e9,
        shear_modulus: 25.9e9,
        dilatation_influence: PalsInfluence::One,
        deviatoric_influence: PalsInfluence::One,
    };
    let y: Vec<DVec3> = x
        .iter()
        .map(|q| {
            let u = DVec3::new(
                hmat[0][0] * q.x + hmat[0][1] * q.y + hmat[0][2] * q.z,
                hmat[1][0] * q.x + hmat[1][1] * q.y + hmat[1][2] * q.z,
                hmat[2][0] * q.x + hmat[2][1] * q.y + hmat[2][2] * q.z,
            );
            *q + u
        })
        .collect();
    let nb = bonds.n_bonds();
    let (mut omega, mut sigma) = (vec![0.0; nb], vec![0.0; nb]);
    let mut theta = vec![0.0; n];
    for i in 0..n {
        let family = bonds.range(i).map(|b| {
            let j = bonds.neighbors[b] as usize;
            (x[j] - x[i], vol[j])
        });
        let (wd, ws) = pals::lagrange_multipliers(family, delta, &p).unwrap();
        for b in bonds.range(i) {
            let xi = x[bonds.neighbors[b] as usize] - x[i];
            omega[b] = pals::dilatation_influence(p.dilatation_influence, xi, delta, &wd);
            sigma[b] = pals::deviatoric_influence(p.deviatoric_influence, xi, delta, &ws);
        }
        let m: f64 = bonds
            .range(i)
            .map(|b| {
                sigma[b] * bonds.length[b] * bonds.length[b] * vol[bonds.neighbors[b] as usize]
            })
            .sum();
        theta[i] = pals::dilatation_and_pressure(&bonds, i, &y, &vol, &omega, &sigma, m, &p).0;
    }
    let mut w = vec![0.0; n];
    pals::stored_elastic_energy_density(&bonds, &y, &vol, &sigma, &theta, |_| Some(p), &mut w);
    (theta, w, p)
}

#[test]
fn pals_is_exact_for_homogeneous_deformations_at_every_point() {
    // The Lagrange multipliers make θ = tr ε and W = ½K(tr ε)² + G ε^d:ε^d for every linear
    // displacement field, at surface and corner points too (Mitchell et al. 2015). The
    // remaining error is the O(ε) nonlinearity of |η| − ζ, so ε = 1e-7 gives ~1e-7.
    let eps = 1.0e-7;
    // Uniaxial extension ε_xx = ε: θ = ε, W = ½Kε² + ⅔Gε².
    let (theta, w, p) = pals_homogeneous([[eps, 0.0, 0.0], [0.0; 3], [0.0; 3]]);
    let w_exact = 0.5 * p.bulk_modulus * eps * eps + 2.0 / 3.0 * p.shear_modulus * eps * eps;
    let worst_theta = theta
        .iter()
        .map(|t| (t - eps).abs() / eps)
        .fold(0.0, f64::max);
    let worst_w = w
        .iter()
        .map(|v| (v - w_exact).abs() / w_exact)
        .fold(0.0, f64::max);
    eprintln!("Pals uniaxial: worst θ {worst_theta:e}, worst W {worst_w:e} (relative)");
    assert!(worst_theta < 1e-5 && worst_w < 1e-5);
    // Simple shear u_x = γ y: θ = 0, W = Gγ²/2.
    let gamma = 1.0e-7;
    let (theta, w, p) = pals_homogeneous([[0.0, gamma, 0.0], [0.0; 3], [0.0; 3]]);
    let w_exact = 0.5 * p.shear_modulus * gamma * gamma;
    let worst_theta = theta.iter().map(|t| t.abs() / gamma).fold(0.0, f64::max);
    let worst_w = w
        .iter()
        .map(|v| (v - w_exact).abs() / w_exact)
        .fold(0.0, f64::max);
    eprintln!("Pals simple shear: worst |θ|/γ {worst_theta:e}, worst W {worst_w:e} (relative)");
    assert!(worst_theta < 1e-5 && worst_w < 1e-5);
}

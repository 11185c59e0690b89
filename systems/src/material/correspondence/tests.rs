//! Analytic checks of the correspondence kinematics and the three stress updates.
use super::*;
use crate::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;
use crate::material::isotropic_hardening_correspondence::IsotropicHardeningCorrespondenceParams;
use crate::material::viscoplastic_needleman_correspondence::ViscoplasticNeedlemanCorrespondenceParams;

/// A 5×5×5 lattice of unit spacing and unit volumes, horizon 1.75 (spherical families of up
/// to 32 bonds), ω = 1. Point 62 is the centre, whose family is complete.
struct Lattice {
    x: Vec<DVec3>,
    bonds: BondFamily,
    omega: Vec<f64>,
    volume: Vec<f64>,
}

const CENTRE: usize = 62;

fn lattice() -> Lattice {
    let mut x = Vec::new();
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                x.push(DVec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    let lists: Vec<Vec<u32>> = (0..x.len())
        .map(|a| {
            (0..x.len())
                .filter(|&b| b != a && (x[b] - x[a]).length() <= 1.75)
                .map(|b| b as u32)
                .collect()
        })
        .collect();
    let bonds = BondFamily::from_lists(&lists, &x);
    let n_bonds = bonds.n_bonds();
    let n = x.len();
    Lattice {
        x,
        bonds,
        omega: vec![1.0; n_bonds],
        volume: vec![1.0; n],
    }
}

impl Lattice {
    fn family(&self) -> Family<'_> {
        Family {
            bonds: &self.bonds,
            omega: &self.omega,
            x: &self.x,
            volume: &self.volume,
        }
    }

    /// y = G X for every point.
    fn map(&self, g: &Tensor) -> Vec<DVec3> {
        self.x.iter().map(|&p| mul_vec(g, p)).collect()
    }

    fn fresh_point(&self, i: usize) -> CorrespondencePoint {
        let k = shape_tensor(&self.bonds, &self.omega, &self.x, &self.volume, i);
        CorrespondencePoint {
            shape_tensor_inverse: shape_tensor_inverse(&k).expect("lattice families span 3-D"),
            ..Default::default()
        }
    }
}

fn max_abs_diff(a: &Tensor, b: &Tensor) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

fn rotation_z(theta: f64) -> Tensor {
    let (s, c) = theta.sin_cos();
    [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]
}

/// Steel-like constants (K = 130 GPa, G = 78 GPa), no hourglass force.
fn params(law: CorrespondenceLaw) -> CorrespondenceParams {
    CorrespondenceParams {
        bulk_modulus: 130.0e9,
        shear_modulus: 78.0e9,
        hourglass_coefficient: 0.0,
        stabilization: None,
        law,
    }
}

#[test]
fn deformation_gradient_is_identity_without_deformation() {
    let l = lattice();
    let f = deformation_gradients(&l.bonds, &l.omega, &l.x, &l.x, &l.volume);
    for (i, fi) in f.iter().enumerate() {
        // Rounding of the K and Σ η⊗ξ sums only (1e-15 of entries of order 1).
        assert!(max_abs_diff(fi, &IDENTITY) < 1e-15, "point {i}: {fi:?}");
    }
}

#[test]
fn deformation_gradient_is_exact_for_homogeneous_motions() {
    let l = lattice();
    let shear = [1.0, 0.3, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let compression = [0.8, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.25];
    let rotation = rotation_z(std::f64::consts::PI / 3.0);
    for g in [shear, compression, rotation] {
        let y = l.map(&g);
        let f = deformation_gradients(&l.bonds, &l.omega, &l.x, &y, &l.volume);
        // Σ ω (Gξ)⊗ξ = G K for any family, so F = G at every point, boundary included.
        for (i, fi) in f.iter().enumerate() {
            assert!(max_abs_diff(fi, &g) < 1e-14, "point {i}: {fi:?} vs {g:?}");
        }
        assert!(max_abs_diff(&f[CENTRE], &g) < 1e-15);
    }
}

#[test]
fn singular_families_are_found() {
    // A line of points: every family is collinear.
    let x: Vec<DVec3> = (0..4).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    let lists = vec![vec![1, 2], vec![0, 2, 3], vec![0, 1, 3], vec![1, 2]];
    let bonds = BondFamily::from_lists(&lists, &x);
    let w = vec![1.0; bonds.n_bonds()];
    assert_eq!(
        first_singular_shape_tensor(&bonds, &w, &x, &[1.0; 4], |_| true),
        Some((0, 2))
    );
    // A plane of points: coplanar bonds are singular too.
    let x: Vec<DVec3> = (0..9)
        .map(|i| DVec3::new((i % 3) as f64, (i / 3) as f64, 0.0))
        .collect();
    let all: Vec<Vec<u32>> = (0..9u32)
        .map(|a| (0..9).filter(|&b| b != a).collect())
        .collect();
    let bonds = BondFamily::from_lists(&all, &x);
    let w = vec![1.0; bonds.n_bonds()];
    assert_eq!(
        first_singular_shape_tensor(&bonds, &w, &x, &[1.0; 9], |i| i > 3),
        Some((4, 8))
    );
    // A 3-D lattice has none.
    let l = lattice();
    assert_eq!(
        first_singular_shape_tensor(&l.bonds, &l.omega, &l.x, &l.volume, |_| true),
        None
    );
}

/// Drives point `CENTRE` through `steps` steps of dt of the homogeneous velocity gradient
/// `rate` (y_{n+1} = (I + (n+1) dt rate) X, v = rate X) and returns its state.
fn drive(law: CorrespondenceLaw, rate: &Tensor, dt: f64, steps: usize) -> CorrespondencePoint {
    let l = lattice();
    let params = params(law);
    let mut p = l.fresh_point(CENTRE);
    let v = l.map(rate);
    for n in 1..=steps {
        let mut g = IDENTITY;
        for c in 0..9 {
            g[c] += n as f64 * dt * rate[c];
        }
        let y = l.map(&g);
        evaluate_point(&params, &l.family(), &y, &v, dt, CENTRE, 0.0, &mut p)
            .expect("F invertible");
        let mut s = CorrespondenceState {
            points: vec![p],
            active: true,
            ..Default::default()
        };
        s.accept_step();
        p = s.points[0];
    }
    p
}

#[test]
fn elastic_correspondence_stress_equals_hooke_for_small_homogeneous_strain() {
    // Total strain ε = diag(1, −0.3, 0.2)e-6 plus shear 0.5e-6 in xy, reached in 100 steps.
    let eps = [1.0e-6, 0.5e-6, 0.0, 0.5e-6, -0.3e-6, 0.0, 0.0, 0.0, 0.2e-6];
    let (dt, steps) = (1.0e-3, 100);
    let rate: Tensor = eps.map(|e| e / (dt * steps as f64));
    let p = drive(
        CorrespondenceLaw::Elastic(Default::default()),
        &rate,
        dt,
        steps,
    );
    let (k, g) = (130.0e9, 78.0e9);
    let tr = eps[0] + eps[4] + eps[8];
    let mut hooke = [0.0; 9];
    for c in 0..9 {
        hooke[c] = 2.0 * g * eps[c];
    }
    for c in [0, 4, 8] {
        hooke[c] += (k - 2.0 * g / 3.0) * tr;
    }
    // The hypoelastic update integrates D = sym(Ḟ F⁻¹), which differs from the small strain by
    // O(ε²): relative 1e-5 of the largest stress (about 1.6e5 Pa) is ample and catches any error
    // in K, G, the deviator or the rotation.
    let scale = hooke.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    let err = max_abs_diff(&p.unrotated_cauchy_stress[N], &hooke);
    assert!(err < 1e-5 * scale, "error {err} Pa of {scale} Pa");
    let err = max_abs_diff(&p.cauchy_stress[N], &hooke);
    assert!(err < 1e-5 * scale, "rotated: error {err} Pa");
}

#[test]
fn rigid_rotation_of_sixty_degrees_leaves_no_stress() {
    let l = lattice();
    let params = params(CorrespondenceLaw::Elastic(Default::default()));
    let mut p = l.fresh_point(CENTRE);
    let steps = 600;
    let total = std::f64::consts::PI / 3.0;
    let dt = 1.0e-3;
    let omega_rate = total / (steps as f64 * dt);
    let spin = [0.0, -omega_rate, 0.0, omega_rate, 0.0, 0.0, 0.0, 0.0, 0.0];
    for n in 1..=steps {
        let r = rotation_z(n as f64 * total / steps as f64);
        let y = l.map(&r);
        // v = W y: the spin of the current configuration, so L = Ḟ F⁻¹ = W exactly.
        let v: Vec<DVec3> = y.iter().map(|&q| mul_vec(&spin, q)).collect();
        evaluate_point(&params, &l.family(), &y, &v, dt, CENTRE, 0.0, &mut p)
            .expect("F invertible");
        let mut s = CorrespondenceState {
            points: vec![p],
            active: true,
            ..Default::default()
        };
        s.accept_step();
        p = s.points[0];
    }
    // D = sym(W) = 0 up to rounding of F⁻¹ (1e-16), so the stress stays at the rounding
    // level: below 1e-3 Pa against a modulus of 1.3e11 Pa.
    let s_max = p.cauchy_stress[N]
        .iter()
        .fold(0.0f64, |m, s| m.max(s.abs()));
    assert!(s_max < 1e-3, "stress {s_max} Pa after a rigid rotation");
    // R follows the rotation to first order in the step. Peridigm's increment
    // Q = I + sin(ΔtΩ)/Ω Ω − (1 − cos(ΔtΩ))/Ω² Ω² (spec §3.6, kept as is) has the opposite sign
    // of Rodrigues' second-order term, so each step errs by about (ΔtΩ)² = 3e-6: after 600
    // steps R is 60° within 2e-3 in every entry, and V stays I exactly (L = W = Ω).
    let expected = rotation_z(total);
    assert!(
        max_abs_diff(&p.rotation[N], &expected) < 2e-3,
        "{:?}",
        p.rotation[N]
    );
    assert!(max_abs_diff(&p.left_stretch[N], &IDENTITY) < 1e-12);
}

/// Isochoric uniaxial strain rate diag(1, −½, −½) ε̇: the stress is pure deviator with
/// σ_xx − σ_yy = σ_vm, the uniaxial-stress measure a yield stress is quoted in.
fn uniaxial_update(
    p: &CorrespondenceParams,
    strain_inc: f64,
    steps: usize,
) -> Vec<(f64, f64, f64)> {
    uniaxial_update_over(p, strain_inc, 1.0, steps)
}

/// [`uniaxial_update`] with steps of `dt`, so the strain rate is `strain_inc / dt`.
fn uniaxial_update_over(
    p: &CorrespondenceParams,
    strain_inc: f64,
    dt: f64,
    steps: usize,
) -> Vec<(f64, f64, f64)> {
    let d = [1.0, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, -0.5].map(|c| c * strain_inc / dt);
    let mut stress = ZERO;
    let mut eqps = 0.0;
    let mut out = Vec::new();
    for _ in 0..steps {
        let u = p.update_stress(&d, dt, &stress, eqps, DVec3::ZERO, [0.0; 2]);
        stress = u.stress;
        eqps = u.equivalent_plastic_strain;
        out.push((stress[0] - stress[4], u.von_mises, eqps));
    }
    out
}

#[test]
fn elastic_plastic_correspondence_yields_at_the_yield_stress() {
    let yield_stress = 250.0e6;
    let p = params(CorrespondenceLaw::ElasticPlastic(
        ElasticPlasticCorrespondenceParams { yield_stress },
    ));
    // 3Gε reaches σ_Y at ε = σ_Y/(3G) ≈ 1.07e-3; strain to 3e-3 in steps of 1e-5.
    let history = uniaxial_update(&p, 1.0e-5, 300);
    let eps_y = yield_stress / (3.0 * 78.0e9);
    for (n, &(axial, vm, eqps)) in history.iter().enumerate() {
        let eps = (n + 1) as f64 * 1.0e-5;
        if eps < eps_y - 1e-5 {
            // Elastic: slope 3G, no plastic strain.
            assert!(
                (axial - 3.0 * 78.0e9 * eps).abs() < 1e-6 * axial,
                "step {n}"
            );
            assert_eq!(eqps, 0.0);
        } else if eps > eps_y + 1e-5 {
            // Perfectly plastic: on the yield surface to rounding.
            assert!((vm - yield_stress).abs() < 1e-6, "step {n}: vm {vm}");
            assert!((axial - yield_stress).abs() < 1e-6, "step {n}: {axial}");
        }
    }
    // Plastic strain accumulates at the rate of the imposed strain beyond yield,
    // ε̄ᵖ = ε − σ_Y/(3G) on this path, less Peridigm's projection deficit: n̄ divides the
    // returned deviator by the trial norm (spec §3.7), a factor
    // ½(1 + R/(R + 2G|Δε'|)) = 0.9954 here (R = √(2/3)σ_Y). 0.1 % tolerance.
    let (_, _, eqps) = history[299];
    let r = (2.0f64 / 3.0).sqrt() * yield_stress;
    let ratio = 0.5 * (1.0 + r / (r + 2.0 * 78.0e9 * 1.5f64.sqrt() * 1.0e-5));
    let expected = (3.0e-3 - eps_y) * ratio;
    assert!(
        (eqps - expected).abs() < 1e-3 * expected,
        "eqps {eqps} vs {expected}"
    );
}

#[test]
fn isotropic_hardening_correspondence_hardens_with_the_hardening_modulus() {
    let (yield_stress, h) = (460.0e6, 5.0e9);
    let p = params(CorrespondenceLaw::IsotropicHardening(
        IsotropicHardeningCorrespondenceParams {
            yield_stress,
            hardening_modulus: h,
            flaw: None,
        },
    ));
    let history = uniaxial_update(&p, 1.0e-5, 1000);
    // First yield at σ_Y: the last elastic step is below it, the first plastic one near it.
    let first = history.iter().position(|h| h.2 > 0.0).expect("it yields");
    assert!(history[first - 1].1 < yield_stress);
    // Well past yield σ_vm grows linearly with ε̄ᵖ. Peridigm's update (spec §3.8) hardens
    // with the predicted ε̄ᵖ* = ε̄ᵖ_n + √(2/3)Δλ, and its Δλ measures 3|s_n| against the
    // initial σ_Y', which adds H/(H + 3G) ε̄ᵖ_n: the slope is H(1 + H/(H + 3G)) = 1.021 H,
    // within 0.5 % (the rest is the trial-norm projection of spec §3.7).
    let (a, b) = (history[500], history[999]);
    let slope = (b.1 - a.1) / (b.2 - a.2);
    let g3 = 3.0 * 78.0e9;
    let expected = h * (1.0 + h / (h + g3));
    assert!(
        (slope - expected).abs() < 5e-3 * expected,
        "slope {slope} vs {expected}"
    );
    // A model without hardening would have slope 0; H = 0 here would fail by 100 %.
    assert!(slope > 0.9 * h);
}

#[test]
fn flaw_lowers_the_yield_stress_near_its_centre() {
    use crate::material::isotropic_hardening_correspondence::Flaw;
    let p = IsotropicHardeningCorrespondenceParams {
        yield_stress: 100.0,
        hardening_modulus: 0.0,
        flaw: Some(Flaw {
            location: DVec3::new(1.0, 0.0, 0.0),
            size: 2.0,
            magnitude: 0.2,
        }),
    };
    // σ_Y(1 − M exp(−|X − X_f|²/S²)): 80 at the centre, 100(1 − 0.2/e) one size away.
    assert!((p.reduced_yield_stress(DVec3::new(1.0, 0.0, 0.0)) - 80.0).abs() < 1e-12);
    let one_size = p.reduced_yield_stress(DVec3::new(1.0, 2.0, 0.0));
    assert!((one_size - 100.0 * (1.0 - 0.2 / std::f64::consts::E)).abs() < 1e-12);
}

#[test]
fn homogeneous_deformation_gives_zero_force_at_the_centre() {
    // Patch test: with F uniform, T_ij = ω A ξ is odd in ξ, so a complete family's forces
    // cancel; the hourglass force vanishes because y_j = y_i + F ξ exactly.
    let l = lattice();
    let n = l.x.len();
    let g = [1.001, 0.0002, 0.0, 0.0, 0.9995, 0.0, 0.0, 0.0003, 1.0];
    let y = l.map(&g);
    let mut params = params(CorrespondenceLaw::Elastic(Default::default()));
    params.hourglass_coefficient = 0.05;
    let mut points: Vec<CorrespondencePoint> = (0..n).map(|i| l.fresh_point(i)).collect();
    let v: Vec<DVec3> = l.x.iter().map(|&p| mul_vec(&g, p) - p).collect();
    let mut f = vec![ZERO; n];
    let mut a = vec![ZERO; n];
    for i in 0..n {
        let (fi, ai) = evaluate_point(&params, &l.family(), &y, &v, 1.0, i, 0.0, &mut points[i])
            .expect("F invertible");
        f[i] = fi;
        a[i] = ai;
    }
    let c = vec![params.hourglass_constant(1.75); n];
    let mut hg = vec![DVec3::ZERO; n];
    hourglass_force_density(&l.bonds, &l.x, &y, &l.volume, &f, &c, |_| true, &mut hg);
    let piola = sum_in_scatter_order(
        &l.bonds,
        CENTRE,
        |b, j| l.omega[b] * mul_vec(&a[CENTRE], l.x[j] - l.x[CENTRE]) * l.volume[j],
        |b, k| -(l.omega[b] * mul_vec(&a[k], l.x[CENTRE] - l.x[k]) * l.volume[k]),
    );
    // A is about 2e8 Pa per unit K⁻¹; cancellation leaves rounding of order 1e-6 of one term.
    let one_term = a[CENTRE].iter().fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(piola.length() < 1e-9 * one_term, "{piola:?} vs {one_term}");
    let total_hg: DVec3 = (0..n).map(|i| hg[i] * l.volume[i]).sum();
    assert!(hg[CENTRE].length() < 1e-3, "hourglass {:?}", hg[CENTRE]);
    // The hourglass pair forces cancel in total (Newton's third law).
    assert!(total_hg.length() < 1e-3, "{total_hg:?}");
}

#[test]
fn swap_step_leaves_the_previous_state_in_np1_and_accept_step_copies() {
    let mut s = CorrespondenceState {
        points: vec![CorrespondencePoint::default()],
        active: true,
        ..Default::default()
    };
    s.points[0].equivalent_plastic_strain = [1.0, 2.0];
    s.points[0].unrotated_cauchy_stress[NP1][0] = 5.0;
    s.swap_step();
    // Peridigm's updateState: N gets the new state, NP1 the old one until the next evaluation.
    assert_eq!(s.points[0].equivalent_plastic_strain, [2.0, 1.0]);
    assert_eq!(s.points[0].unrotated_cauchy_stress[N][0], 5.0);
    assert_eq!(s.points[0].unrotated_cauchy_stress[NP1][0], 0.0);
    s.accept_step();
    assert_eq!(s.points[0].equivalent_plastic_strain, [1.0, 1.0]);
}

/// The parameters of Peridigm's ViscoplasticNeedlemanFullyPrescribedTension decks (σ_Y = 460
/// MPa, n = 0.1, m = 0.01, ε̇₀ = 1e-3/s, ε₀ = 0.00218, ε₁ = 0.436), with `m` replaceable.
fn needleman(m: f64) -> ViscoplasticNeedlemanCorrespondenceParams {
    ViscoplasticNeedlemanCorrespondenceParams {
        yield_stress: 460.0e6,
        strain_hardening_exponent: 0.1,
        rate_hardening_exponent: m,
        reference_strain_rate: 1.0e-3,
        reference_strain_0: 0.00218,
        reference_strain_1: 0.436,
        flaw: None,
    }
}

/// Needleman's hardening g(ε̄ᵖ) = σ_Y (1 + ε̄ᵖ/ε₀)ⁿ/(1 + (ε̄ᵖ/ε₁)²), written from the formula
/// (not the module's code).
fn needleman_hardening(p: &ViscoplasticNeedlemanCorrespondenceParams, eqps: f64) -> f64 {
    p.yield_stress * (1.0 + eqps / p.reference_strain_0).powf(p.strain_hardening_exponent)
        / (1.0 + (eqps / p.reference_strain_1) * (eqps / p.reference_strain_1))
}

/// The steady flow stress g(ε̄ᵖ)(ε̄̇ᵖ/ε̇₀)ᵐ of an isochoric uniaxial path at total strain rate
/// `rate`. Beyond yield the elastic strain grows with the stress, so the plastic rate is
/// ε̄̇ᵖ = ε̇/(1 + c h/3G) with h = ∂σ/∂ε̄ᵖ at fixed rate (central difference of g, 1e-7
/// relative step). In the continuum c = 1; Peridigm's bisection hardens at ε̄ᵖ_n + Δλ while the
/// return uses ε̄ᵖ_n + √(2/3)Δλ, so each step's elastic share grows by c = √(3/2) (module docs
/// of `viscoplastic_needleman_correspondence`). Fixed-point passes settle h against the rate.
fn needleman_flow_stress(
    p: &ViscoplasticNeedlemanCorrespondenceParams,
    g_modulus: f64,
    eqps: f64,
    rate: f64,
) -> f64 {
    let c = 1.5f64.sqrt();
    let de = 1.0e-7 * eqps.max(1e-6);
    let slope =
        (needleman_hardening(p, eqps + de) - needleman_hardening(p, eqps - de)) / (2.0 * de);
    let mut plastic_rate = rate;
    for _ in 0..3 {
        let factor = (plastic_rate / p.reference_strain_rate).powf(p.rate_hardening_exponent);
        plastic_rate = rate / (1.0 + c * slope * factor / (3.0 * g_modulus));
    }
    needleman_hardening(p, eqps)
        * (plastic_rate / p.reference_strain_rate).powf(p.rate_hardening_exponent)
}

#[test]
fn viscoplastic_needleman_flows_at_the_needleman_flow_stress() {
    // Isochoric uniaxial strain rate ε̇ diag(1, −½, −½): beyond yield σ_vm is the flow stress
    // g(ε̄ᵖ)(ε̄̇ᵖ/ε̇₀)ᵐ. Two rates 100× apart (2ε̇₀ and 200ε̇₀), two rate exponents (the decks'
    // m = 0.01 and m = 0.1), steps of Δε = 1e-5 up to ε = 1.5e-2, several yield strains.
    let g_modulus = 78.0e9;
    for m in [0.01, 0.1] {
        let vp = needleman(m);
        let p = params(CorrespondenceLaw::ViscoplasticNeedleman(vp));
        for rate in [2.0e-3, 2.0e-1] {
            let dt = 1.0e-5 / rate;
            let history = uniaxial_update_over(&p, 1.0e-5, dt, 1500);
            let first = history.iter().position(|h| h.2 > 0.0).expect("it yields");
            // Elastic below σ_Y: slope 3G (Hooke for this path), no plastic strain.
            for (n, h) in history[..first].iter().enumerate() {
                let hooke = 3.0 * g_modulus * (n + 1) as f64 * 1.0e-5;
                assert!((h.0 - hooke).abs() < 1e-9 * hooke, "m {m} step {n}");
                assert!(h.1 < vp.yield_stress);
            }
            let mut worst = 0.0f64;
            for &(axial, vm, eqps) in &history[600..] {
                let expected = needleman_flow_stress(&vp, g_modulus, eqps, rate);
                worst = worst.max((vm - expected).abs() / expected);
                // A pure deviator on this path: σ_xx − σ_yy = σ_vm.
                assert!((axial - vm).abs() < 1e-6 * vm);
            }
            // Measured: under 6e-6 for m = 0.01, under 8e-4 for m = 0.1 (largest just after
            // yield at the fast rate, where h/G ≈ 0.2 and the steady-state estimate is
            // weakest). Without the √(3/2) the m = 0.1 error is 2.4e-3, and with the rate term
            // left out it is 5 % to 70 %.
            let tol = if m > 0.05 { 1.0e-3 } else { 1.0e-5 };
            assert!(
                worst < tol,
                "m {m} rate {rate}: worst relative error {worst}"
            );
        }
    }
}

#[test]
fn viscoplastic_needleman_stress_rises_with_the_strain_rate_as_the_rate_law_says() {
    // At equal plastic strain the flow stresses of two rates 100× apart differ by about 100ᵐ
    // (1.585 for m = 0.1): measured 1.5821, 1.8e-3 low because the faster, stiffer path keeps
    // a larger elastic share of each step (h/G 0.2 against 0.12); m = 0 would give 1.
    let vp = needleman(0.1);
    let p = params(CorrespondenceLaw::ViscoplasticNeedleman(vp));
    let slow = uniaxial_update_over(&p, 1.0e-5, 1.0e-5 / 2.0e-3, 1500);
    let fast = uniaxial_update_over(&p, 1.0e-5, 1.0e-5 / 2.0e-1, 1500);
    let at = |h: &[(f64, f64, f64)], e: f64| {
        let k = h.iter().position(|s| s.2 >= e).expect("reaches the strain");
        let (a, b) = (h[k - 1], h[k]);
        a.1 + (b.1 - a.1) * (e - a.2) / (b.2 - a.2)
    };
    let e = 8.0e-3;
    let ratio = at(&fast, e) / at(&slow, e);
    let expected = 100.0f64.powf(0.1);
    assert!(
        (ratio - expected).abs() < 3e-3 * expected,
        "{ratio} vs {expected}"
    );
}

#[test]
fn viscoplastic_needleman_below_yield_is_hooke_and_rigid_rotation_is_stress_free() {
    let law = CorrespondenceLaw::ViscoplasticNeedleman(needleman(0.01));
    // The small homogeneous strain of the elastic test (σ_vm ≈ 2e5 Pa ≪ σ_Y).
    let eps = [1.0e-6, 0.5e-6, 0.0, 0.5e-6, -0.3e-6, 0.0, 0.0, 0.0, 0.2e-6];
    let (dt, steps) = (1.0e-3, 100);
    let rate: Tensor = eps.map(|e| e / (dt * steps as f64));
    let p = drive(law, &rate, dt, steps);
    let (k, g) = (130.0e9, 78.0e9);
    let tr = eps[0] + eps[4] + eps[8];
    let mut hooke = [0.0; 9];
    for c in 0..9 {
        hooke[c] = 2.0 * g * eps[c];
    }
    for c in [0, 4, 8] {
        hooke[c] += (k - 2.0 * g / 3.0) * tr;
    }
    // As in the elastic test: O(ε²) of the rate form, 1e-5 of the largest stress.
    let scale = hooke.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    assert!(max_abs_diff(&p.unrotated_cauchy_stress[N], &hooke) < 1e-5 * scale);
    assert_eq!(p.equivalent_plastic_strain[N], 0.0);
    // A rigid rotation of 60° about z in 600 steps: D = 0, so no stress (rounding only).
    let l = lattice();
    let params = params(law);
    let mut p = l.fresh_point(CENTRE);
    let total = std::f64::consts::PI / 3.0;
    let omega_rate = total / (600.0 * dt);
    let spin = [0.0, -omega_rate, 0.0, omega_rate, 0.0, 0.0, 0.0, 0.0, 0.0];
    for n in 1..=600 {
        let y = l.map(&rotation_z(n as f64 * total / 600.0));
        let v: Vec<DVec3> = y.iter().map(|&q| mul_vec(&spin, q)).collect();
        evaluate_point(&params, &l.family(), &y, &v, dt, CENTRE, 0.0, &mut p)
            .expect("F invertible");
        p.unrotated_cauchy_stress[N] = p.unrotated_cauchy_stress[NP1];
        p.left_stretch[N] = p.left_stretch[NP1];
        p.rotation[N] = p.rotation[NP1];
        p.equivalent_plastic_strain[N] = p.equivalent_plastic_strain[NP1];
    }
    let s_max = p.cauchy_stress[NP1]
        .iter()
        .fold(0.0f64, |m, s| m.max(s.abs()));
    assert!(s_max < 1e-3, "stress {s_max} Pa after a rigid rotation");
}

#[test]
fn viscoplastic_needleman_flaw_lowers_the_first_yield() {
    use crate::material::isotropic_hardening_correspondence::Flaw;
    let mut vp = needleman(0.01);
    vp.flaw = Some(Flaw {
        location: DVec3::ZERO,
        size: 1.0,
        magnitude: 0.2,
    });
    // uniaxial_update evaluates at X = 0, the flaw's centre: σ_Y' = 0.8 σ_Y, so the last
    // elastic step lies below 368 MPa and the first plastic one above it.
    let p = params(CorrespondenceLaw::ViscoplasticNeedleman(vp));
    let history = uniaxial_update_over(&p, 1.0e-5, 1.0e-7, 400);
    let first = history.iter().position(|h| h.2 > 0.0).expect("it yields");
    let reduced = 0.8 * 460.0e6;
    let elastic_step = 3.0 * 78.0e9 * 1.0e-5;
    assert!(history[first - 1].1 < reduced);
    assert!(history[first - 1].1 > reduced - 2.0 * elastic_step);
}

#[test]
fn viscoplastic_needleman_without_rate_hardening_follows_g_and_unloads_elastically() {
    // m = 0: the flow stress is g(ε̄ᵖ) alone, so past yield σ_vm = g(ε̄ᵖ*) (ε̄ᵖ* is ε̄ᵖ plus
    // under one step's increment: 1e-4 relative), and on unloading the trial lies inside
    // [σ_Y, g], where the root of Peridigm's residual is Δλ = 0: the step is elastic.
    let vp = needleman(0.0);
    let p = params(CorrespondenceLaw::ViscoplasticNeedleman(vp));
    let history = uniaxial_update_over(&p, 1.0e-5, 1.0, 800);
    for &(_, vm, eqps) in &history[300..] {
        let g = needleman_hardening(&vp, eqps);
        assert!((vm - g).abs() < 1e-4 * g, "vm {vm} vs g {g} at {eqps}");
    }
    let (mut stress, mut eqps) = (ZERO, 0.0);
    let load = [1.0, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, -0.5].map(|c| c * 1.0e-5);
    for _ in 0..800 {
        let u = p.update_stress(&load, 1.0, &stress, eqps, DVec3::ZERO, [0.0; 2]);
        (stress, eqps) = (u.stress, u.equivalent_plastic_strain);
    }
    let unload = load.map(|c| -c);
    for n in 1..=20 {
        let before = stress[0] - stress[4];
        let u = p.update_stress(&unload, 1.0, &stress, eqps, DVec3::ZERO, [0.0; 2]);
        assert_eq!(
            u.equivalent_plastic_strain, eqps,
            "unloading step {n} is elastic"
        );
        let after = u.stress[0] - u.stress[4];
        // Slope 3G per step of 1e-5, to rounding of the 5e8 Pa stress.
        assert!(
            (before - after - 3.0 * 78.0e9 * 1.0e-5).abs() < 1e-3,
            "step {n}"
        );
        stress = u.stress;
    }
}

/// `Elastic Correspondence` with `Thermal Expansion Coefficient` α (Peridigm
/// `elastic_correspondence.cxx`): the thermal strain is volumetric, so a free expansion at the
/// thermal rate d = α dΔT/dt I leaves no stress, and a held point (d = 0) carries
/// σ = −3Kα ΔT I with no deviator, whatever the steps ΔT took to get there (the increment is
/// α ΔT_{n+1} − α ΔT_n with ΔT_n the accepted step's value).
#[test]
fn thermal_strain_of_elastic_correspondence_is_volumetric_and_incremental() {
    use crate::material::elastic_correspondence::ElasticCorrespondenceParams;
    let alpha = 1.0e-5;
    let params = params(CorrespondenceLaw::Elastic(ElasticCorrespondenceParams {
        thermal_expansion: alpha,
    }));
    let k = params.bulk_modulus;
    // ΔT rises unevenly over the steps to 100 K.
    let history = [10.0, 35.0, 35.0, 60.0, 100.0];
    let dt = 0.5;
    // Held: y = X, v = 0.
    let l = lattice();
    let mut p = l.fresh_point(CENTRE);
    let mut prev = 0.0;
    for &delta in &history {
        evaluate_point(
            &params,
            &l.family(),
            &l.x,
            &vec![DVec3::ZERO; l.x.len()],
            dt,
            CENTRE,
            delta,
            &mut p,
        )
        .expect("F invertible");
        let mut s = CorrespondenceState {
            points: vec![p],
            active: true,
            ..Default::default()
        };
        // Alternate the Verlet acceptance and the implicit swap: both must carry ΔT_N.
        if delta == prev {
            s.swap_step()
        } else {
            s.accept_step()
        }
        prev = delta;
        p = s.points[0];
    }
    let expected = -3.0 * k * alpha * 100.0;
    let stress = p.unrotated_cauchy_stress[N];
    for c in 0..9 {
        let want = if c % 4 == 0 { expected } else { 0.0 };
        // Rounding of five increments of order 1e8 Pa: 1e-6 relative is ample; a ΔT_N that
        // stayed 0 would give the sum of the ΔT values (240 K), 2.4 times too much.
        assert!(
            (stress[c] - want).abs() <= 1e-6 * expected.abs(),
            "component {c}: {stress:?}"
        );
    }
    // Free expansion: d = (α ΔṪ) I over each step leaves σ̂ at zero (to rounding).
    let mut stress = ZERO;
    let mut before = 0.0;
    for &delta in &history {
        let rate = alpha * (delta - before) / dt;
        let d = [rate, 0.0, 0.0, 0.0, rate, 0.0, 0.0, 0.0, rate];
        stress = params
            .update_stress(&d, dt, &stress, 0.0, DVec3::ZERO, [before, delta])
            .stress;
        before = delta;
    }
    assert!(max_abs_diff(&stress, &ZERO) < 1e-6, "{stress:?}");
    // Without the coefficient the temperature change is not read.
    let plain = self::params(CorrespondenceLaw::Elastic(Default::default()));
    let u = plain.update_stress(&ZERO, dt, &ZERO, 0.0, DVec3::ZERO, [0.0, 100.0]);
    assert_eq!(u.stress, ZERO);
}

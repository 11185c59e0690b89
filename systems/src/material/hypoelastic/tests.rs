//! Analytic checks of the hypoelastic correspondence models: homogeneous motions of a lattice
//! block, for which the order-1 gradient weights reproduce the velocity gradient exactly, so
//! the point and bond stresses follow the constitutive law in closed form.
use super::*;
use crate::material::correspondence::mul_vec;

/// A 5×5×5 lattice of unit spacing and unit volumes, horizon 1.75, one hypoelastic block.
/// Point 62 is the centre, whose family is complete.
struct Block {
    points: PointData,
    bonds: BondFamily,
    mats: BlockMaterials,
    kin: Kinematics,
    corr: CorrespondenceState,
    state: HypoelasticState,
    damage: Vec<f64>,
}

const CENTRE: usize = 62;
const E: f64 = 200.0e9;
const NU: f64 = 0.3;

fn block(law: HypoelasticLaw) -> Block {
    let mut x = Vec::new();
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                x.push(DVec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    let n = x.len();
    let lists: Vec<Vec<u32>> = (0..n)
        .map(|a| {
            (0..n)
                .filter(|&b| b != a && (x[b] - x[a]).length() <= 1.75)
                .map(|b| b as u32)
                .collect()
        })
        .collect();
    let bonds = BondFamily::from_lists(&lists, &x);
    let nb = bonds.n_bonds();
    let params = HypoelasticParams {
        bulk_modulus: E / (3.0 * (1.0 - 2.0 * NU)),
        shear_modulus: E / (2.0 * (1.0 + NU)),
        actual_horizon: 1.75,
        order: 1,
        influence: HypoInfluence::One,
        law,
    };
    let kin = Kinematics::at_rest(&x);
    Block {
        points: PointData {
            reference: x,
            volume: vec![1.0; n],
            block: vec![0; n],
            global_id: (0..n as u64).collect(),
            horizon: vec![1.75; n],
            density: vec![7800.0; n],
        },
        bonds,
        mats: BlockMaterials(vec![MaterialModel::Hypoelastic(params)]),
        kin,
        corr: CorrespondenceState {
            points: vec![CorrespondencePoint::default(); n],
            active: true,
            ..Default::default()
        },
        state: HypoelasticState::initial(n, nb),
        damage: vec![0.0; nb],
    }
}

impl Block {
    /// One step of the homogeneous motion y ↦ y + Δt L y, then the velocity v = L y of the
    /// new positions (so the velocity field is exactly linear in the current configuration),
    /// an evaluation and acceptance.
    fn step(&mut self, l: &Tensor, dt: f64) {
        for (y, v) in self
            .kin
            .current
            .iter_mut()
            .zip(self.kin.velocity.iter_mut())
        {
            *y += dt * mul_vec(l, *y);
            *v = mul_vec(l, *y);
        }
        evaluate(
            &self.points,
            &self.kin,
            &self.bonds,
            &self.mats,
            dt,
            &self.damage,
            &mut self.corr,
            &mut self.state,
        );
        self.corr.accept_step();
        self.state.accept_step();
    }

    /// The rigid rotation by `angle` about z over `steps` steps: each step moves the points on
    /// their circles and gives them the velocity W y of the spin W.
    fn rotate(&mut self, angle: f64, steps: usize, dt: f64) {
        let rate = angle / (steps as f64 * dt);
        let w = [0.0, -rate, 0.0, rate, 0.0, 0.0, 0.0, 0.0, 0.0];
        let q = rotation_z(angle / steps as f64);
        for _ in 0..steps {
            for (y, v) in self
                .kin
                .current
                .iter_mut()
                .zip(self.kin.velocity.iter_mut())
            {
                *y = mul_vec(&q, *y);
                *v = mul_vec(&w, *y);
            }
            evaluate(
                &self.points,
                &self.kin,
                &self.bonds,
                &self.mats,
                dt,
                &self.damage,
                &mut self.corr,
                &mut self.state,
            );
            self.corr.accept_step();
            self.state.accept_step();
        }
    }

    fn point(&self) -> &CorrespondencePoint {
        &self.corr.points[CENTRE]
    }

    /// The first bond of the centre along +x.
    fn x_bond(&self) -> &BondState {
        let b = self
            .bonds
            .range(CENTRE)
            .find(|&b| self.bonds.neighbors[b] as usize == CENTRE + 1)
            .expect("the centre has a bond to its +x neighbour");
        &self.state.bonds[NP1][b]
    }
}

fn rotation_z(theta: f64) -> Tensor {
    let (s, c) = theta.sin_cos();
    [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]
}

/// L of uniaxial stress along x at axial strain rate `rate`: lateral rates −ν·rate.
fn uniaxial(rate: f64) -> Tensor {
    [rate, 0.0, 0.0, 0.0, -NU * rate, 0.0, 0.0, 0.0, -NU * rate]
}

fn max_abs(t: &Tensor) -> f64 {
    t.iter().fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn velocity_gradient_of_a_linear_field_is_exact_at_every_point() {
    // Order-1 gradient weights reproduce linear fields on any family, boundary ones included.
    let mut b = block(HypoelasticLaw::Elastic);
    let l = [0.3, -0.1, 0.2, 0.05, -0.4, 0.1, -0.2, 0.15, 0.25];
    b.step(&l, 1.0e-6);
    for (i, li) in b.state.velocity_gradient.iter().enumerate() {
        let err = li
            .iter()
            .zip(&l)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "point {i}: L off by {err}");
    }
    // J_{n+1} = J_n (1 + tr L Δt).
    let tr = l[0] + l[4] + l[8];
    assert!((b.state.jacobian[NP1][CENTRE] - (1.0 + tr * 1.0e-6)).abs() < 1e-15);
}

#[test]
fn uniaxial_stress_strain_below_yield_matches_youngs_modulus() {
    // 20 steps of 5e-5 true strain: σ_xx = E ε (ε = Σ D_xx Δt, the hypo-elastic measure) for
    // the point and for a bond, lateral stresses ≈ 0, within 1e-6 relative.
    for law in [
        HypoelasticLaw::Elastic,
        HypoelasticLaw::ElasticPlastic { yield_stress: 1e9 },
        power_law(1e9, 2.0e-3, 0.3),
    ] {
        let mut b = block(law);
        let (rate, dt, steps) = (0.05, 1.0e-3, 20);
        for _ in 0..steps {
            b.step(&uniaxial(rate), dt);
        }
        let strain = rate * dt * steps as f64;
        let expected = E * strain;
        for (what, s) in [
            ("point", b.point().unrotated_cauchy_stress[N]),
            ("bond", b.x_bond().unrotated_cauchy_stress),
        ] {
            assert!(
                (s[0] / expected - 1.0).abs() < 1e-6,
                "{law:?} {what}: σ_xx = {} against E ε = {expected}",
                s[0]
            );
            for c in [1, 2, 3, 4, 5, 6, 7, 8] {
                assert!(
                    s[c].abs() < 1e-6 * expected,
                    "{law:?} {what}: component {c} = {}",
                    s[c]
                );
            }
        }
        assert_eq!(b.point().equivalent_plastic_strain[N], 0.0, "{law:?}");
    }
}

#[test]
fn rigid_rotation_of_ninety_degrees_leaves_the_unrotated_stress_unchanged() {
    // Pre-stretch along x (σ̂_xx = E ε), then a rigid 90° rotation about z in 100 steps: the
    // spin has D = 0, so the unrotated stress of the point and of a bond stays what it was
    // (objectivity), within 1e-8 relative.
    let mut b = block(HypoelasticLaw::Elastic);
    for _ in 0..10 {
        b.step(&uniaxial(0.1), 1.0e-3);
    }
    let before_point = b.point().unrotated_cauchy_stress[N];
    let before_bond = b.x_bond().unrotated_cauchy_stress;
    let sigma0 = before_point[0];
    assert!(sigma0 > 1e8);
    b.rotate(std::f64::consts::FRAC_PI_2, 100, 1.0e-3);
    for (what, before, after) in [
        ("point", before_point, b.point().unrotated_cauchy_stress[N]),
        ("bond", before_bond, b.x_bond().unrotated_cauchy_stress),
    ] {
        let mut diff = ZERO;
        for k in 0..9 {
            diff[k] = after[k] - before[k];
        }
        assert!(
            max_abs(&diff) < 1e-8 * sigma0,
            "{what}: the unrotated stress changed by {} (σ₀ = {sigma0})",
            max_abs(&diff)
        );
    }
    // The Cauchy stress turned with the body: the load now acts along y. Peridigm's rotation
    // increment Q = I + sin θ Ω̂ − (1 − cos θ) Ω̂² (θ = ΔtΩ = π/200) has the opposite sign of
    // Rodrigues' second-order term (see `correspondence`), so each step scales the in-plane
    // part of R by √(5 − 4 cos θ) ≈ 1 + θ², and σ = R σ̂ Rᵀ by its square: σ_yy = 1.0506 σ₀
    // after 100 steps (measured within 1e-4 of that), σ_xx ≈ 0.
    let sigma = b.point().cauchy_stress[N];
    let theta = std::f64::consts::FRAC_PI_2 / 100.0;
    let growth = (5.0 - 4.0 * theta.cos()).sqrt().powi(200);
    assert!(
        (sigma[4] / sigma0 - growth).abs() < 1e-3,
        "σ_yy = {} σ₀, expected {growth} σ₀",
        sigma[4] / sigma0
    );
    assert!(sigma[0].abs() < 1e-3 * sigma0, "σ_xx = {}", sigma[0]);
}

#[test]
fn elastic_plastic_yields_at_the_yield_stress() {
    // Perfect plasticity: the von Mises stress of the point and of every bond of the centre
    // rises as E ε until it reaches σ_Y and then stays at σ_Y (1e-9 relative), with ε̄ᵖ > 0.
    let sigma_y = 2.0e8;
    let mut b = block(HypoelasticLaw::ElasticPlastic {
        yield_stress: sigma_y,
    });
    let (rate, dt) = (0.05, 1.0e-3);
    let mut yielded_at = None;
    for step in 1..=40 {
        b.step(&uniaxial(rate), dt);
        let p = b.point();
        let vm = p.von_mises_stress[N];
        let strain = rate * dt * step as f64;
        if E * strain < sigma_y * (1.0 - 1e-9) {
            assert!(
                (vm / (E * strain) - 1.0).abs() < 1e-6,
                "step {step}: vm {vm}"
            );
            assert_eq!(p.equivalent_plastic_strain[N], 0.0);
        } else {
            assert!((vm / sigma_y - 1.0).abs() < 1e-9, "step {step}: vm {vm}");
        }
        if E * strain > sigma_y * (1.0 + 1e-9) {
            yielded_at.get_or_insert(step);
            assert!(p.equivalent_plastic_strain[N] > 0.0, "step {step}");
            for bnd in b.bonds.range(CENTRE) {
                let s = &b.state.bonds[NP1][bnd];
                assert!(
                    s.equivalent_plastic_strain > 0.0,
                    "bond {bnd} did not yield"
                );
            }
        }
    }
    // E ε reaches σ_Y at step 20; the first plastic step is the 21st.
    assert_eq!(yielded_at, Some(21));
    assert!(b.point().equivalent_plastic_strain[N] > 0.0);
}

fn power_law(yield_stress: f64, characteristic_strain: f64, exponent: f64) -> HypoelasticLaw {
    HypoelasticLaw::IsotropicHardening {
        rule: HardeningRule::PowerLaw {
            yield_stress,
            characteristic_strain,
            exponent,
        },
    }
}

#[test]
fn isotropic_hardening_yields_at_the_yield_stress_and_hardens_by_its_power_law() {
    // σ_y = σ_Y (1 + ε̄ᵖ/ε₀)ⁿ: elastic up to σ_Y (E ε to 1e-6), then σ_vm rising and on the
    // surface of the ε̄ᵖ it stores: Peridigm returns onto σ_y of the projected Δλ and stores
    // the projection of the plastic strain increment, which agree to 1 % in these steps.
    let (sigma_y, eps0, n) = (2.0e8, 2.0e-3, 0.3);
    let rule = HardeningRule::PowerLaw {
        yield_stress: sigma_y,
        characteristic_strain: eps0,
        exponent: n,
    };
    let mut b = block(power_law(sigma_y, eps0, n));
    let (rate, dt) = (0.05, 1.0e-3);
    let mut last = 0.0;
    for step in 1..=40 {
        b.step(&uniaxial(rate), dt);
        let p = b.point();
        let vm = p.von_mises_stress[N];
        let strain = rate * dt * step as f64;
        if E * strain < sigma_y * (1.0 - 1e-9) {
            assert!(
                (vm / (E * strain) - 1.0).abs() < 1e-6,
                "step {step}: vm {vm}"
            );
        } else {
            let eqps = p.equivalent_plastic_strain[N];
            assert!(eqps > 0.0, "step {step}");
            let surface = rule.flow_stress(eqps);
            assert!(
                (vm / surface - 1.0).abs() < 1e-2,
                "step {step}: vm {vm} against σ_y(ε̄ᵖ) {surface}"
            );
            assert!(vm >= last, "step {step}: vm fell");
        }
        last = vm;
    }
    assert!(last > sigma_y * 1.05, "hardened to {last}");
}

#[test]
fn power_law_without_exponent_is_elastic_perfectly_plastic() {
    // n = 0: σ_y ≡ σ_Y and H = 0, so every step of the power-law update is the perfectly
    // plastic one of `Elastic Plastic Hypoelastic Correspondence`, bit for bit, at the point
    // and on every bond (40 steps, 19 of them plastic). Only a trial exactly on the surface
    // differs (upstream's bond loop returns it, rounding its deviator by an ulp; the perfectly
    // plastic update keeps it), so σ_Y is not a multiple of the step's E Δε here.
    let sigma_y = 2.05e8;
    let mut hardening = block(power_law(sigma_y, 2.0e-3, 0.0));
    let mut perfect = block(HypoelasticLaw::ElasticPlastic {
        yield_stress: sigma_y,
    });
    let (rate, dt) = (0.05, 1.0e-3);
    for step in 1..=40 {
        hardening.step(&uniaxial(rate), dt);
        perfect.step(&uniaxial(rate), dt);
        assert_eq!(
            hardening.point(),
            perfect.point(),
            "step {step}: point state"
        );
        assert_eq!(
            hardening.state.bonds[NP1], perfect.state.bonds[NP1],
            "step {step}: bond states"
        );
    }
    assert!(perfect.point().equivalent_plastic_strain[N] > 0.0);
}

/// The registered triaxiality fields of `b` after `outputs::write` (None when not registered).
fn triaxiality_fields(b: &Block) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut fields = MaterialState::default();
    outputs::register(&mut fields, &b.points, &b.mats, b.bonds.n_bonds());
    fields.get(crate::damage::bond_level::BOND_STRESS_TRIAXIALITY)?;
    outputs::write(&mut fields, &b.points, &b.bonds, &b.mats, &b.corr, &b.state);
    let point = fields
        .constant_mut(crate::material::bond_associated_outputs::STRESS_TRIAXIALITY)
        .to_vec();
    let bond = fields
        .constant_mut(crate::damage::bond_level::BOND_STRESS_TRIAXIALITY)
        .to_vec();
    Some((point, bond))
}

#[test]
fn plastic_models_write_the_stress_triaxiality_of_uniaxial_stress() {
    // Uniaxial stress σ e_x⊗e_x has σ_m = σ/3 and σ_vm = |σ|: η = 1/3 at the centre and on
    // every bond of it while elastic (the lateral stresses are < 1e-3 σ, so 1e-3); past yield
    // the field is still tr σ̂ / (3 σ_vm) of the point and bond state (1e-12), as upstream's
    // updates write it. The elastic model registers neither field.
    let laws = [
        HypoelasticLaw::ElasticPlastic {
            yield_stress: 2.0e8,
        },
        power_law(2.0e8, 2.0e-3, 0.3),
    ];
    for law in laws {
        let mut b = block(law);
        let (rate, dt) = (0.05, 1.0e-3);
        for step in 1..=30 {
            b.step(&uniaxial(rate), dt);
            let (point, bond) = triaxiality_fields(&b).expect("a plastic model registers η");
            let p = b.point();
            let s = &p.unrotated_cauchy_stress[N];
            let expected = (s[0] + s[4] + s[8]) / (3.0 * p.von_mises_stress[N]);
            assert!(
                (point[CENTRE] - expected).abs() < 1e-12,
                "{law:?} step {step}"
            );
            if step < 15 {
                assert!(
                    (point[CENTRE] - 1.0 / 3.0).abs() < 1e-3,
                    "{law:?} step {step}"
                );
            }
            for bnd in b.bonds.range(CENTRE) {
                let st = &b.state.bonds[NP1][bnd];
                let s = &st.unrotated_cauchy_stress;
                let expected = (s[0] + s[4] + s[8]) / (3.0 * st.von_mises_stress);
                assert!((bond[bnd] - expected).abs() < 1e-12 * expected.abs().max(1.0));
                if step < 15 {
                    assert!((bond[bnd] - 1.0 / 3.0).abs() < 1e-3, "{law:?} step {step}");
                }
            }
        }
        // Past yield the bonds carry their own plastic strain; η stays finite and positive.
        assert!(b.point().equivalent_plastic_strain[N] > 0.0);
    }
    let mut elastic = block(HypoelasticLaw::Elastic);
    elastic.step(&uniaxial(0.05), 1.0e-3);
    assert!(triaxiality_fields(&elastic).is_none());
    assert!(
        outputs::point_fields(&match &elastic.mats.0[0] {
            MaterialModel::Hypoelastic(p) => *p,
            _ => unreachable!(),
        })
        .is_empty()
    );
}

//! Analytic checks of the bond-associated kinematics: the patch test (a homogeneous
//! deformation gives the exact stress on every bond and no force where the two-ring is
//! complete), no zero-energy mode where classic correspondence has soft ones, and the plastic
//! model's yield at the yield stress.
use bevy_ecs::system::RunSystemOnce;
use components::thermal::Temperatures;

use super::*;
use crate::material::correspondence::{
    CorrespondenceLaw, CorrespondenceParams, assemble_correspondence_force,
    compute_force_correspondence, initialize_correspondence,
};
use crate::material::elastic_correspondence::ElasticCorrespondenceParams;
use crate::material::elastic_plastic_correspondence::{contract, deviator};

pub(super) const K: f64 = 1.6e11;
pub(super) const G: f64 = 7.9e10;

/// An `n`³ lattice of unit spacing (each point moved by up to `jitter` in every direction, by
/// a fixed pseudo-random sequence), unit volumes, horizon 1.75, ω = 1, one block of `model`.
pub(super) fn world(n: usize, jitter: f64, model: MaterialModel) -> World {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut x = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = DVec3::new(i as f64, j as f64, k as f64);
                x.push(p + jitter * DVec3::new(rand(), rand(), rand()));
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
    let np = x.len();
    let nb = bonds.n_bonds();
    let mut w = World::new();
    w.insert_resource(PointData {
        reference: x.clone(),
        volume: vec![1.0; np],
        block: vec![0; np],
        global_id: (0..np as u64).collect(),
        horizon: vec![1.75; np],
        density: vec![1.0; np],
    });
    w.insert_resource(Kinematics::at_rest(&x));
    w.insert_resource(bonds);
    w.insert_resource(BondInfluence(vec![1.0; nb]));
    w.insert_resource(BondDamage::intact(nb));
    w.insert_resource(BlockMaterials(vec![model]));
    w.insert_resource(SimTime {
        t: 1.0,
        t_prev: 0.0,
        dt: 1.0,
        step: 1,
    });
    w.insert_resource(Temperatures {
        temperature: vec![0.0; np],
        change: vec![0.0; np],
    });
    w.init_resource::<BondAssociatedState>();
    w.init_resource::<MaterialState>();
    w.init_resource::<CorrespondenceState>();
    w.init_resource::<RunStatus>();
    w.run_system_once(initialize_correspondence)
        .expect("initialise");
    w.run_system_once(initialize_bond_associated)
        .expect("initialise");
    w
}

pub(super) fn bond_associated(law: BondAssociatedLaw, order: usize) -> MaterialModel {
    MaterialModel::BondAssociatedCorrespondence(BondAssociatedParams {
        bulk_modulus: K,
        shear_modulus: G,
        accuracy_order: order,
        law,
    })
}

fn classic() -> MaterialModel {
    MaterialModel::Correspondence(CorrespondenceParams {
        bulk_modulus: K,
        shear_modulus: G,
        hourglass_coefficient: 0.0,
        stabilization: None,
        law: CorrespondenceLaw::Elastic(ElasticCorrespondenceParams::default()),
    })
}

/// Positions X + u and velocities `v`, one evaluation and assembly; the force densities.
pub(super) fn evaluate(w: &mut World, u: &[DVec3], v: &[DVec3]) -> Vec<DVec3> {
    {
        let x = w.resource::<PointData>().reference.clone();
        let mut kin = w.resource_mut::<Kinematics>();
        for i in 0..x.len() {
            kin.displacement[i] = u[i];
            kin.current[i] = x[i] + u[i];
            kin.velocity[i] = v[i];
        }
        kin.force_density.fill(DVec3::ZERO);
    }
    w.run_system_once(compute_force_bond_associated)
        .expect("run");
    w.run_system_once(compute_force_correspondence)
        .expect("run");
    w.run_system_once(assemble_bond_associated_force)
        .expect("run");
    w.run_system_once(assemble_correspondence_force)
        .expect("run");
    w.resource::<Kinematics>().force_density.clone()
}

pub(super) fn accept(w: &mut World) {
    w.resource_mut::<MaterialState>().accept_step();
    w.resource_mut::<CorrespondenceState>().accept_step();
}

pub(super) fn max_abs(t: &Tensor) -> f64 {
    t.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

pub(super) fn affine(w: &World, h: &Tensor) -> Vec<DVec3> {
    w.resource::<PointData>()
        .reference
        .iter()
        .map(|&x| mul_vec(h, x))
        .collect()
}

/// Whether the stress integrals of point `i` and of all its neighbours see complete families:
/// every point within three bonds of `i` has the 26 bonds of horizon 1.75 (S_j reads the
/// weighted volumes of j's neighbours).
pub(super) fn three_ring_complete(bonds: &BondFamily, i: usize) -> bool {
    let full = |p: usize| bonds.count(p) == 26;
    full(i)
        && bonds.range(i).all(|b| {
            let j = bonds.neighbors[b] as usize;
            full(j) && bonds.range(j).all(|c| full(bonds.neighbors[c] as usize))
        })
}

/// The points whose three-ring is complete, and their largest |f_i| in units of the force
/// one of their bonds carries (which sets the scale of f_i).
pub(super) fn interior_force(
    force: &[DVec3],
    bonds: &BondFamily,
    state: &BondAssociatedState,
) -> (usize, f64) {
    let mut interior = 0;
    let mut worst = 0.0f64;
    for (i, f_i) in force.iter().enumerate() {
        if three_ring_complete(bonds, i) {
            interior += 1;
            let typical = state.force[bonds.range(i).start].length();
            worst = worst.max(f_i.length() / typical);
        }
    }
    (interior, worst)
}

#[test]
fn homogeneous_deformation_gives_the_exact_stress_on_every_bond_and_no_force_inside() {
    // F = I + H over one step of Δt = 1 from the reference (Ḟ = H): every bond gradient is F,
    // so every bond stress is the one of the exact F; order 1 reproduces linear fields at
    // every point (boundary points too), order 2 where the moment matrix has full rank.
    let h = [
        1.0e-3, 4.0e-4, -2.0e-4, 3.0e-4, -5.0e-4, 6.0e-4, -1.0e-4, 2.0e-4, 8.0e-4,
    ];
    let mut f = IDENTITY;
    for k in 0..9 {
        f[k] += h[k];
    }
    let (f_inv, jac) = invert(&f).expect("invertible");
    let inc = flanagan_taylor(&mul(&h, &f_inv), &IDENTITY, &IDENTITY, 1.0);
    for (order, law) in [
        (1, BondAssociatedLaw::Elastic),
        (2, BondAssociatedLaw::Elastic),
        (
            1,
            BondAssociatedLaw::ElasticPlastic(ElasticPlasticCorrespondenceParams {
                yield_stress: 1.0e12,
            }),
        ),
    ] {
        let model = bond_associated(law, order);
        let MaterialModel::BondAssociatedCorrespondence(params) = &model else {
            unreachable!()
        };
        let update =
            params.update_stress(&inc.unrotated_rate_of_deformation, 1.0, &ZERO, 0.0, None);
        let sigma = mul(
            &inc.rotation,
            &mul_transpose_right(&update.stress, &inc.rotation),
        );
        let mut piola = mul_transpose_right(&sigma, &f_inv);
        for c in &mut piola {
            *c *= jac;
        }
        let mut w = world(10, 0.0, model);
        let u = affine(&w, &h);
        let force = evaluate(&mut w, &u, &u);
        let bonds = w.resource::<BondFamily>().clone();
        let state = w.resource::<BondAssociatedState>();
        let corr = w.resource::<CorrespondenceState>();
        let scale = max_abs(&piola);
        let mut worst_bond = 0.0f64;
        let mut worst_point = 0.0f64;
        for i in 0..force.len() {
            if order > 1 && bonds.count(i) != 26 {
                continue;
            }
            for b in bonds.range(i) {
                let j = bonds.neighbors[b] as usize;
                if order > 1 && bonds.count(j) != 26 {
                    continue;
                }
                let mut d = state.bonds[b].piola;
                for k in 0..9 {
                    d[k] -= piola[k];
                }
                worst_bond = worst_bond.max(max_abs(&d) / scale);
            }
            let mut d = corr.points[i].cauchy_stress[NP1];
            for k in 0..9 {
                d[k] -= sigma[k];
            }
            worst_point = worst_point.max(max_abs(&d) / max_abs(&sigma));
        }
        let (interior, worst_force) = interior_force(&force, &bonds, state);
        assert!(interior >= 8, "{interior} interior points");
        assert!(
            worst_bond < 1.0e-9,
            "order {order}: bond Piola stress off by {worst_bond:e} of its size"
        );
        assert!(
            worst_point < 1.0e-9,
            "order {order}: point Cauchy stress off by {worst_point:e}"
        );
        assert!(
            worst_force < 1.0e-9,
            "order {order}: interior force {worst_force:e} of a bond force"
        );
    }
}

/// The 24 period-2 fields of an n³ lattice: e_c on the points of one parity class
/// (i mod 2, j mod 2, k mod 2). With the ±1 families of horizon 1.75 each is even about every
/// point, u(x + ξ) = u(x − ξ), so Σ ω (u_j − u_i)⊗ξ V = 0 at every point with a complete
/// family: the classic correspondence deformation gradient stays I and the 21 non-constant
/// ones are its zero-energy (hourglass) modes.
fn period_two_fields(n: usize) -> Vec<Vec<DVec3>> {
    let mut out = Vec::new();
    for class in 0..8 {
        for c in 0..3 {
            let mut u = Vec::with_capacity(n * n * n);
            for k in 0..n {
                for j in 0..n {
                    for i in 0..n {
                        let here = (i % 2) + 2 * (j % 2) + 4 * (k % 2) == class;
                        let mut d = DVec3::ZERO;
                        if here {
                            d[c] = 1.0;
                        }
                        u.push(d);
                    }
                }
            }
            out.push(u);
        }
    }
    out
}

/// E_ab = −Σ_{i ∈ interior} u_a(i)·∂f_i/∂u_b: the energy the interior stores in the modes
/// (central differences of amplitude 1e-7, v = u over Δt = 1), symmetrised.
fn interior_energy(w: &mut World, modes: &[Vec<DVec3>], interior: &[usize]) -> Vec<f64> {
    let m = modes.len();
    let eps = 1.0e-7;
    let mut e = vec![0.0; m * m];
    for b in 0..m {
        let up: Vec<DVec3> = modes[b].iter().map(|&d| eps * d).collect();
        let um: Vec<DVec3> = modes[b].iter().map(|&d| -eps * d).collect();
        let fp = evaluate(w, &up, &up);
        let fm = evaluate(w, &um, &um);
        for a in 0..m {
            let mut s = 0.0;
            for &i in interior {
                s -= modes[a][i].dot((fp[i] - fm[i]) / (2.0 * eps));
            }
            e[a * m + b] = s;
        }
    }
    for a in 0..m {
        for b in a + 1..m {
            let s = 0.5 * (e[a * m + b] + e[b * m + a]);
            e[a * m + b] = s;
            e[b * m + a] = s;
        }
    }
    e
}

#[test]
fn every_mode_classic_correspondence_leaves_free_has_energy_with_bond_association() {
    // A 12³ lattice; the interior is the 6³ points whose three-rings are complete (27 whole
    // periods of the period-2 fields). Classic Elastic Correspondence without hourglass
    // stabilisation exerts no force there in any of the 21 hourglass modes (nor in a random
    // combination of them); the bond-associated model's interior energy matrix over the 24
    // period-2 fields has exactly the 3 zero eigenvalues of the translations and 21 positive
    // ones.
    let n = 12;
    let modes = period_two_fields(n);
    let mut wc = world(n, 0.0, classic());
    let bonds = wc.resource::<BondFamily>().clone();
    let interior: Vec<usize> = (0..bonds.n_points())
        .filter(|&i| three_ring_complete(&bonds, i))
        .collect();
    assert_eq!(interior.len(), 216);
    let ec = interior_energy(&mut wc, &modes, &interior);
    let mut wb = world(n, 0.0, bond_associated(BondAssociatedLaw::Elastic, 1));
    let eb = interior_energy(&mut wb, &modes, &interior);
    let m = modes.len();
    let (lb, _) = symmetric_eigen(&eb, m);
    let mut lb: Vec<f64> = lb;
    lb.sort_by(f64::total_cmp);
    let max_b = lb[m - 1];
    let max_c = ec.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    // The same strain energy scale: a homogeneous strain of unit gradient over the interior
    // stores about K + 4G/3 per unit volume; the modes' energies are of that order.
    assert!(
        max_c < 1.0e-6 * max_b,
        "classic correspondence stores {max_c:e} in its hourglass modes (bond-associated {max_b:e})"
    );
    for (k, &l) in lb.iter().enumerate() {
        if k < 3 {
            assert!(l.abs() < 1.0e-6 * max_b, "translation {k}: {l:e}");
        } else {
            assert!(
                l > 1.0e-2 * max_b,
                "mode {k}: bond-associated energy {l:e}, largest {max_b:e}: a zero-energy mode"
            );
        }
    }
    // A random small combination of the modes: classic exerts no interior force, bond
    // association a restoring one (u·f < 0).
    let mut seed: u64 = 12345;
    let mut rand = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let amplitudes: Vec<f64> = (0..m).map(|_| 1.0e-6 * rand()).collect();
    let u: Vec<DVec3> = (0..bonds.n_points())
        .map(|i| {
            modes
                .iter()
                .zip(&amplitudes)
                .fold(DVec3::ZERO, |s, (mode, &a)| s + a * mode[i])
        })
        .collect();
    let fc = evaluate(&mut wc, &u, &u);
    let fb = evaluate(&mut wb, &u, &u);
    let work_b: f64 = interior.iter().map(|&i| -u[i].dot(fb[i])).sum();
    let worst_c = interior
        .iter()
        .map(|&i| fc[i].length())
        .fold(0.0f64, f64::max);
    let typical_b = interior
        .iter()
        .map(|&i| fb[i].length())
        .fold(0.0f64, f64::max);
    assert!(
        worst_c < 1.0e-9 * typical_b,
        "classic interior force {worst_c:e}"
    );
    assert!(work_b > 0.0, "bond-associated restoring work {work_b:e}");
}

#[test]
fn elastic_plastic_bond_associated_yields_at_the_yield_stress() {
    // Uniaxial strain ε_xx in steps of 2e-4 (v = Δu/Δt, Δt = 1): elastic while
    // 2G ε √(2/3)·√(3/2) = 2G ε < σ_Y, then every bond and point sits on σ_vm = σ_Y with
    // growing ε̄ᵖ.
    let sigma_y = 2.0e8;
    let law = BondAssociatedLaw::ElasticPlastic(ElasticPlasticCorrespondenceParams {
        yield_stress: sigma_y,
    });
    let mut w = world(6, 0.0, bond_associated(law, 1));
    let step = 2.0e-4;
    let mut yielded = false;
    for n in 1..=12 {
        let e = step * n as f64;
        let h = [e, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let dh = [step, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = affine(&w, &h);
        let v = affine(&w, &dh);
        evaluate(&mut w, &u, &v);
        let bonds = w.resource::<BondFamily>().clone();
        let fields = w.resource::<MaterialState>();
        let corr = w.resource::<CorrespondenceState>();
        let eqps = fields.current(BOND_EQPS);
        let elastic_vm = 2.0 * G * e; // σ_vm of uniaxial strain e (small strain)
        for (b, &eqps_b) in eqps.iter().enumerate().take(bonds.n_bonds()) {
            let s: Tensor = std::array::from_fn(|k| fields.current(UNROTATED_STRESS[k])[b]);
            let (dev, _) = deviator(&s);
            let vm = (1.5 * contract(&dev, &dev)).sqrt();
            if elastic_vm < sigma_y * 0.98 {
                assert!(vm < sigma_y, "step {n}: bond {b} at {vm} before yield");
                assert!(eqps_b == 0.0);
            } else if elastic_vm > sigma_y * 1.02 {
                yielded = true;
                assert!(
                    (vm - sigma_y).abs() < 1.0e-9 * sigma_y,
                    "step {n}: bond {b} σ_vm = {vm}, σ_Y = {sigma_y}"
                );
                assert!(eqps_b > 0.0, "step {n}: bond {b} has no plastic strain");
            }
        }
        for p in &corr.points {
            if elastic_vm > sigma_y * 1.02 {
                assert!((p.von_mises_stress[NP1] - sigma_y).abs() < 1.0e-9 * sigma_y);
            }
        }
        accept(&mut w);
    }
    assert!(yielded, "the loading never passed the yield stress");
}

#[test]
fn pseudo_inverse_drops_the_null_space() {
    // diag(2, 0) rotated by 30°: the pseudo-inverse is diag(1/2, 0) rotated alike.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let m = [2.0 * c * c, 2.0 * c * s, 2.0 * c * s, 2.0 * s * s];
    let p = symmetric_pseudo_inverse(&m, 2, 1.0e-9);
    let expected = [0.5 * c * c, 0.5 * c * s, 0.5 * c * s, 0.5 * s * s];
    for k in 0..4 {
        assert!((p[k] - expected[k]).abs() < 1.0e-14, "{p:?}");
    }
    assert_eq!(moment_dimension(1), 3);
    assert_eq!(moment_dimension(2), 9);
}

#[test]
fn isotropic_hardening_bond_associated_follows_its_hardening_rule_on_every_bond() {
    // Uniaxial strain ε_xx in steps of 2e-4 (v = Δu/Δt, Δt = 1) on a homogeneous block: every
    // bond (and point) sees L = diag(Δ/(1 + ε), 0, 0), whose deviator keeps its direction, so
    // the closed form is σ_vm = 2G E − 3G ε̄ᵖ = σ_y(ε̄ᵖ) with E = Σ Δ/(1 + ε_n) the
    // accumulated rate-of-deformation strain (σ_vm = 2G E and ε̄ᵖ = 0 below σ_y(0)).
    use crate::material::hardening_rules::HardeningRule;
    let rules = [
        HardeningRule::PowerLaw {
            yield_stress: 2.0e8,
            characteristic_strain: 1.0e-3,
            exponent: 0.25,
        },
        HardeningRule::SaturationExponential {
            initial_yield_stress: 2.0e8,
            saturated_yield_stress: 3.0e8,
            exponential_constant: 300.0,
            linear_constant: 1.0e9,
        },
    ];
    for rule in rules {
        let mut w = world(
            5,
            0.0,
            bond_associated(BondAssociatedLaw::IsotropicHardening(rule), 1),
        );
        let step = 2.0e-4;
        let mut accumulated = 0.0;
        let mut yielded = false;
        for n in 1..=16 {
            let e = step * n as f64;
            accumulated += step / (1.0 + e);
            let u = affine(&w, &[e, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            let v = affine(&w, &[step, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            evaluate(&mut w, &u, &v);
            // The closed form's ε̄ᵖ, by bisection on 2G E − 3G ε̄ᵖ − σ_y(ε̄ᵖ) (decreasing).
            let elastic_vm = 2.0 * G * accumulated;
            let eqps = if elastic_vm < rule.flow_stress(0.0) {
                0.0
            } else {
                let (mut lo, mut hi) = (0.0, accumulated);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if elastic_vm - 3.0 * G * mid - rule.flow_stress(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                yielded |= lo > 0.0;
                0.5 * (lo + hi)
            };
            let vm = elastic_vm - 3.0 * G * eqps;
            let bonds = w.resource::<BondFamily>().clone();
            let fields = w.resource::<MaterialState>();
            let bond_eqps = fields.current(BOND_EQPS);
            let mut states: Vec<(f64, f64)> = (0..bonds.n_bonds())
                .map(|b| {
                    let s: Tensor = std::array::from_fn(|k| fields.current(UNROTATED_STRESS[k])[b]);
                    let (dev, _) = deviator(&s);
                    ((1.5 * contract(&dev, &dev)).sqrt(), bond_eqps[b])
                })
                .collect();
            let corr = w.resource::<CorrespondenceState>();
            states.extend(
                corr.points
                    .iter()
                    .map(|p| (p.von_mises_stress[NP1], p.equivalent_plastic_strain[NP1])),
            );
            for (vm_b, eqps_b) in states {
                assert!(
                    (vm_b - vm).abs() < 1.0e-9 * vm,
                    "{rule:?} step {n}: σ_vm = {vm_b}, closed form {vm}"
                );
                assert!(
                    (eqps_b - eqps).abs() < 1.0e-9 * accumulated,
                    "{rule:?} step {n}: ε̄ᵖ = {eqps_b}, closed form {eqps}"
                );
                if eqps > 0.0 {
                    let flow = rule.flow_stress(eqps_b);
                    assert!((vm_b - flow).abs() < 1.0e-9 * flow, "{rule:?} step {n}");
                }
            }
            accept(&mut w);
        }
        assert!(
            yielded,
            "{rule:?}: the loading never passed the yield stress"
        );
    }
}

//! The DLR fork's `Anisotropic Elastic Bond Associated Correspondence` and `User Bond
//! Associated Correspondence` on the bond-associated kinematics: the patch test with a
//! rotated transversely isotropic stiffness (stresses by hand), isotropic constants against
//! `Elastic Bond Associated Correspondence`, and the user model against the elastic one.
use bevy_ecs::system::RunSystemOnce;
use components::orientation::PointOrientation;

use super::tests::{
    G, K, accept, affine, bond_associated, evaluate, interior_force, max_abs, world,
};
use super::*;
use crate::material::linear_elastic_correspondence::isotropic_stiffness;

/// Transversely isotropic stiffness (fibre along the local x axis), Pa.
fn transversely_isotropic() -> [[f64; 6]; 6] {
    let gpa = 1.0e9;
    let (c11, c12, c22, c23, c55) = (150.0 * gpa, 4.0 * gpa, 12.0 * gpa, 5.0 * gpa, 5.0 * gpa);
    let mut c = [[0.0; 6]; 6];
    c[0] = [c11, c12, c12, 0.0, 0.0, 0.0];
    c[1] = [c12, c22, c23, 0.0, 0.0, 0.0];
    c[2] = [c12, c23, c22, 0.0, 0.0, 0.0];
    c[3][3] = 0.5 * (c22 - c23);
    c[4][4] = c55;
    c[5][5] = c55;
    c
}

/// Every point's `Local_Angles` set to `angles`, and the model initialised again to read them.
fn orient(w: &mut World, angles: [f64; 3]) {
    let n = w.resource::<PointData>().len();
    w.insert_resource(PointOrientation {
        angles: vec![angles; n],
        time: Vec::new(),
    });
    w.run_system_once(initialize_bond_associated)
        .expect("initialise");
}

#[test]
fn rotated_transversely_isotropic_patch_gives_the_hand_stresses() {
    // Uniaxial strain F = I + ε e_x⊗e_x over one step of Δt = 1 from the reference (Ḟ = H):
    // L = Ḟ F⁻¹ = δ e_x⊗e_x with δ = ε/(1 + ε), no spin, so every bond's strain increment is
    // δ in xx only. Unrotated, the fibre lies along x: σ = (C11, C12, C13) δ on the diagonal.
    // Rotated 90° about z, local y lies along −x, so global xx is the local transverse yy:
    // σ_xx = C22 δ, σ_yy = C12 δ (local xx), σ_zz = C23 δ, no shear. P = J σ F⁻ᵀ on every
    // bond (order 1 reproduces linear fields everywhere) and no force where the three-ring is
    // complete. Tolerance 1e-9 of the stress: the laws are exact here, rounding only.
    let eps = 1.0e-3;
    let delta = eps / (1.0 + eps);
    let c = transversely_isotropic();
    let h = [eps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let cases = [
        ([0.0, 0.0, 0.0], [c[0][0], c[0][1], c[0][2]]),
        ([0.0, 0.0, 90.0], [c[1][1], c[0][1], c[1][2]]),
    ];
    for (angles, diagonal) in cases {
        let law = BondAssociatedLaw::AnisotropicElastic(Stiffness::from_full(&c));
        let mut w = world(8, 0.0, bond_associated(law, 1));
        orient(&mut w, angles);
        let u = affine(&w, &h);
        let force = evaluate(&mut w, &u, &u);
        let sigma = [
            diagonal[0] * delta,
            0.0,
            0.0,
            0.0,
            diagonal[1] * delta,
            0.0,
            0.0,
            0.0,
            diagonal[2] * delta,
        ];
        let mut piola = sigma;
        piola[4] *= 1.0 + eps;
        piola[8] *= 1.0 + eps;
        let scale = max_abs(&sigma);
        let bonds = w.resource::<BondFamily>().clone();
        let state = w.resource::<BondAssociatedState>();
        let corr = w.resource::<CorrespondenceState>();
        let (mut worst_bond, mut worst_point) = (0.0f64, 0.0f64);
        for i in 0..force.len() {
            for b in bonds.range(i) {
                let p = &state.bonds[b].piola;
                for k in 0..9 {
                    worst_bond = worst_bond.max((p[k] - piola[k]).abs() / scale);
                }
            }
            let s = &corr.points[i].cauchy_stress[NP1];
            for k in 0..9 {
                worst_point = worst_point.max((s[k] - sigma[k]).abs() / scale);
            }
        }
        let (interior, worst_force) = interior_force(&force, &bonds, state);
        assert!(interior >= 8, "{interior} interior points");
        assert!(
            worst_bond < 1.0e-9,
            "{angles:?}: bond P off by {worst_bond:e}"
        );
        assert!(
            worst_point < 1.0e-9,
            "{angles:?}: point σ off by {worst_point:e}"
        );
        assert!(
            worst_force < 1.0e-9,
            "{angles:?}: interior force {worst_force:e}"
        );
    }
}

/// Force densities of two steps (non-affine motion) of a jittered 5³ lattice of `law`, with
/// `Local_Angles` `angles` on every point.
fn two_steps(law: BondAssociatedLaw, angles: [f64; 3]) -> Vec<DVec3> {
    let mut w = world(5, 0.2, bond_associated(law, 2));
    orient(&mut w, angles);
    let x = w.resource::<PointData>().reference.clone();
    let field = |p: DVec3, s: f64| {
        DVec3::new(
            1.0e-3 * p.x * p.y - 4.0e-4 * p.z,
            -2.0e-3 * p.y + 5.0e-4 * p.x * p.z,
            3.0e-4 * p.z * p.z + 1.0e-3 * p.y,
        ) * s
    };
    let u1: Vec<DVec3> = x.iter().map(|&p| field(p, 1.0)).collect();
    evaluate(&mut w, &u1, &u1);
    accept(&mut w);
    let u2: Vec<DVec3> = x.iter().map(|&p| field(p, 1.7)).collect();
    let v2: Vec<DVec3> = x.iter().map(|&p| field(p, 0.7)).collect();
    evaluate(&mut w, &u2, &v2)
}

#[test]
fn isotropic_constants_reproduce_elastic_bond_associated_correspondence() {
    // The rotated isotropic stiffness is the isotropic one: the forces agree to rounding
    // (1e-10 of the largest force), whatever the angles.
    let c = Stiffness::from_full(&isotropic_stiffness(K, G));
    let elastic = two_steps(BondAssociatedLaw::Elastic, [0.0; 3]);
    let scale = elastic
        .iter()
        .fold(0.0f64, |m, f| m.max(f.abs().max_element()));
    assert!(scale > 0.0);
    for angles in [[0.0; 3], [20.0, -35.0, 60.0]] {
        let anisotropic = two_steps(BondAssociatedLaw::AnisotropicElastic(c), angles);
        let worst = anisotropic
            .iter()
            .zip(&elastic)
            .fold(0.0f64, |m, (a, e)| m.max((*a - *e).abs().max_element()));
        assert!(
            worst <= 1.0e-10 * scale,
            "{angles:?}: {worst:e} of {scale:e}"
        );
    }
}

#[test]
fn user_bond_associated_is_the_elastic_model() {
    // The fork's class calls the elastic updates (no user routine): the same forces, bit for
    // bit, and the same point stresses.
    let elastic = two_steps(BondAssociatedLaw::Elastic, [0.0; 3]);
    let user = two_steps(BondAssociatedLaw::User, [0.0; 3]);
    assert_eq!(elastic, user);
}

//! Shape functions against the reproducing conditions they are built to meet, and the
//! kernels against their formulas by hand.
use super::*;
use components::DVec3;
use components::bonds::BondFamily;

/// An n³ lattice of spacing 1 with families of radius `horizon`.
fn lattice(n: usize, horizon: f64) -> (Vec<DVec3>, BondFamily) {
    let mut x = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                x.push(DVec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    let lists: Vec<Vec<u32>> = (0..x.len())
        .map(|a| {
            (0..x.len())
                .filter(|&b| b != a && x[a].distance(x[b]) <= horizon)
                .map(|b| b as u32)
                .collect()
        })
        .collect();
    let bonds = BondFamily::from_lists(&lists, &x);
    (x, bonds)
}

fn shape_functions(
    x: &[DVec3],
    bonds: &BondFamily,
    kernel: &KernelFunction,
    support: f64,
    order: usize,
) -> (Vec<f64>, Vec<f64>) {
    let mut own = vec![0.0; x.len()];
    let mut bond = vec![0.0; bonds.n_bonds()];
    let all: Vec<u32> = (0..x.len() as u32).collect();
    let damage = vec![0.0; bonds.n_bonds()];
    shapefunction::compute(
        bonds,
        x,
        &damage,
        &all,
        support,
        order,
        &|z| kernel.phi(z),
        &mut own,
        &mut bond,
    )
    .expect("consistent shape functions");
    (own, bond)
}

/// Σ_j ψ_ij f(X_j) (with j = i for the own function).
fn interpolate(
    x: &[DVec3],
    bonds: &BondFamily,
    own: &[f64],
    bond: &[f64],
    i: usize,
    f: &dyn Fn(DVec3) -> f64,
) -> f64 {
    let mut s = own[i] * f(x[i]);
    for b in bonds.range(i) {
        s += bond[b] * f(x[bonds.neighbors[b] as usize]);
    }
    s
}

#[test]
fn cubic_spline_matches_its_formula_by_hand() {
    assert_eq!(cubic_spline::phi(0.0), 2.0 / 3.0);
    // 2/3 − 4/16 + 4/64 and 4/3 · (1/4)³.
    assert!((cubic_spline::phi(0.25) - (2.0 / 3.0 - 0.25 + 0.0625)).abs() < 1e-15);
    assert!((cubic_spline::phi(0.75) - 4.0 / 3.0 / 64.0).abs() < 1e-15);
    // Both pieces give 1/6 at ζ = ½, and the kernel ends at ζ = 1.
    assert!((cubic_spline::phi(0.5) - 1.0 / 6.0).abs() < 1e-15);
    assert!((cubic_spline::phi(0.5 + 1e-12) - 1.0 / 6.0).abs() < 1e-11);
    assert_eq!(cubic_spline::phi(1.0), 0.0);
    assert_eq!(cubic_spline::phi(1.2), 0.0);
}

#[test]
fn gaussian_matches_its_formula_by_hand() {
    assert_eq!(gaussian::phi(0.0), 1.0);
    assert!((gaussian::phi(0.5) - (-0.25f64).exp()).abs() < 1e-15);
    assert!((gaussian::phi(1.0) - (-1.0f64).exp()).abs() < 1e-15);
    assert_eq!(gaussian::phi(1.01), 0.0);
}

#[test]
fn user_defined_kernel_runs_the_upstream_deck_program() {
    // RKPM_UserDefinedKernel.xml's kernel, escaped braces and all.
    let k = user_defined::UserKernel::compile(
        r"if(zeta <=1.0) \{phi=pow((1.0 - pow(zeta, 2)), 9);\} else \{phi=0.0; \}",
    )
    .unwrap();
    assert!((k.phi(0.5) - 0.75f64.powi(9)).abs() < 1e-15);
    assert_eq!(k.phi(0.0), 1.0);
    assert_eq!(k.phi(1.5), 0.0);
    // Without `phi`, `phi = ` is prepended (upstream `evaluateParserKernel`).
    let k = user_defined::UserKernel::compile("1.0 - zeta").unwrap();
    assert!((k.phi(0.25) - 0.75).abs() < 1e-15);
    assert!(user_defined::UserKernel::compile("phi = ((").is_err());
}

#[test]
fn qr_solve_meets_its_equation() {
    let n = 4;
    let a = [
        4.0, 1.0, 0.5, 0.25, 1.0, 3.0, 0.2, 0.1, 0.5, 0.2, 2.0, 0.3, 0.25, 0.1, 0.3, 1.0,
    ];
    let mut m = a.to_vec();
    let b = shapefunction::solve_e0(&mut m, n).unwrap();
    let b2 = shapefunction::solve_min_norm(&a, n);
    for r in 0..n {
        let row: f64 = (0..n).map(|c| a[r * n + c] * b[c]).sum();
        assert!(
            (row - if r == 0 { 1.0 } else { 0.0 }).abs() < 1e-14,
            "{r}: {row}"
        );
        assert!((b[r] - b2[r]).abs() < 1e-13, "{r}: {} vs {}", b[r], b2[r]);
    }
    // A singular matrix is refused by the QR and solved for its minimum norm.
    let s = [1.0, 1.0, 1.0, 1.0];
    assert!(shapefunction::solve_e0(&mut s.to_vec(), 2).is_none());
    let b = shapefunction::solve_min_norm(&s, 2);
    assert!((b[0] - 0.25).abs() < 1e-15 && (b[1] - 0.25).abs() < 1e-15);
}

/// Orders 1 and 2 reproduce constant, linear (and quadratic) fields at interior points to
/// 1e-12, and their functions sum to 1 everywhere.
#[test]
fn shape_functions_reproduce_their_basis() {
    let (x, bonds) = lattice(7, 2.5);
    let linear = |p: DVec3| 0.3 + 1.5 * p.x - 0.7 * p.y + 2.0 * p.z;
    let quadratic = |p: DVec3| {
        linear(p) + 0.4 * p.x * p.x - 0.2 * p.x * p.y + 0.9 * p.z * p.y - 0.1 * p.z * p.z
            + 0.05 * p.y * p.y
            + 0.3 * p.x * p.z
    };
    for kernel in [KernelFunction::CubicSpline, KernelFunction::Gaussian] {
        for order in [1, 2] {
            let (own, bond) = shape_functions(&x, &bonds, &kernel, 2.6, order);
            for i in 0..x.len() {
                let sum = interpolate(&x, &bonds, &own, &bond, i, &|_| 1.0);
                assert!((sum - 1.0).abs() < 1e-12, "point {i}: Σψ = {sum}");
                let interior = [x[i].x, x[i].y, x[i].z]
                    .iter()
                    .all(|&c| (2.0..=4.0).contains(&c));
                if !interior {
                    continue;
                }
                let f: &dyn Fn(DVec3) -> f64 = if order == 1 { &linear } else { &quadratic };
                let got = interpolate(&x, &bonds, &own, &bond, i, f);
                let want = f(x[i]);
                assert!(
                    (got - want).abs() < 1e-12 * want.abs().max(1.0),
                    "{kernel:?} order {order} point {i}: {got} vs {want}"
                );
            }
        }
    }
    // Order 2 does not reproduce a quartic (the symmetric family would reproduce any odd
    // power): the test above can fail.
    let (own, bond) = shape_functions(&x, &bonds, &KernelFunction::CubicSpline, 2.6, 2);
    let centre = 3 + 7 * 3 + 49 * 3;
    let quartic = |p: DVec3| (p.x - 3.0).powi(4);
    let got = interpolate(&x, &bonds, &own, &bond, centre, &quartic);
    assert!(got.abs() > 1e-6, "{got}");
}

/// Applied to an affine displacement the smoothing leaves it unchanged at every point (the
/// functions reproduce linear fields everywhere, so the in-place order does not matter), for
/// order 1 and for order 2, whose moment matrices are singular at the lattice's corners.
#[test]
fn smoothing_leaves_an_affine_displacement_unchanged() {
    let (x, bonds) = lattice(5, 1.8);
    let u = |p: DVec3| {
        DVec3::new(
            1e-3 * p.x + 2e-3 * p.y + 1e-4,
            -5e-4 * p.z + 3e-3 * p.x,
            2e-3 * p.y - 1e-3 * p.z + 2e-4,
        )
    };
    for order in [1, 2] {
        let (own, bond) = shape_functions(&x, &bonds, &KernelFunction::CubicSpline, 1.9, order);
        let want: Vec<DVec3> = x.iter().map(|&p| p + u(p)).collect();
        let mut y = want.clone();
        let all: Vec<u32> = (0..x.len() as u32).collect();
        shapefunction::apply(&bonds, &x, &all, &own, &bond, &mut y);
        for (i, (a, b)) in y.iter().zip(&want).enumerate() {
            assert!(
                (*a - *b).abs().max_element() < 1e-12,
                "order {order} point {i}"
            );
        }
        // A non-affine field is changed: the smoothing is not the identity.
        let mut z: Vec<DVec3> = x
            .iter()
            .map(|&p| p + DVec3::splat(1e-3 * (p.x * p.y * p.z).sin()))
            .collect();
        let before = z.clone();
        shapefunction::apply(&bonds, &x, &all, &own, &bond, &mut z);
        assert!(
            z.iter()
                .zip(&before)
                .any(|(a, b)| (*a - *b).length() > 1e-6)
        );
    }
}

/// The basis is upstream's: z outermost, x innermost, total order ≤ p.
#[test]
fn basis_order_is_upstreams() {
    let mut h = vec![0.0; shapefunction::basis_size(2)];
    assert_eq!(h.len(), 10);
    shapefunction::basis(2, DVec3::new(2.0, 3.0, 5.0), &mut h);
    assert_eq!(h, vec![1.0, 2.0, 4.0, 3.0, 6.0, 9.0, 5.0, 10.0, 15.0, 25.0]);
}

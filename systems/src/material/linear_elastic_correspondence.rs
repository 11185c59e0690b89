//! `Linear Elastic Correspondence` of DLR's Peridigm fork (PeriHub/Peridigm
//! `src/materials/Peridigm_ElasticLinearCorrespondenceMaterial.cpp`,
//! `elastic_correspondence.cxx` `updateElasticCauchyStressAnisotropic[Code]`,
//! `Peridigm_Material.cpp` `getStiffnessmatrix`, `Peridigm_CorrespondenceMaterial.cpp`).
//!
//! A total (not incremental) anisotropic law on the correspondence deformation gradient F:
//!
//! 1. E = ½(FᵀF − I), the Green–Lagrange strain (`computeGreenLagrangeStrain`);
//! 2. into the point's material frame, E' = Rᵀ E R, with R = R_x(α_x) R_y(α_y) R_z(α_z) of the
//!    point's `Local_Angles` in degrees (`MATRICES::tensorRotation(…, globToLoc = true, …)`);
//! 3. σ' = C : E' in Voigt order xx, yy, zz, yz, xz, xy with engineering shears E'_ij + E'_ji;
//! 4. back, σ = R σ' Rᵀ, which is the Cauchy stress of the force state P = J σ F⁻ᵀ (the fork
//!    runs this model without the Flanagan–Taylor polar decomposition: its `nonLin` is false).
//!
//! The stiffness (`getStiffnessmatrix`): with `Material Symmetry: "Anisotropic"` the upper
//! triangle `C11` … `C66` (a missing entry is 0) mirrored; with `Material Symmetry:
//! "Isotropic"` `C11` and `C44` (C12 = C11 − 2 C44); without `Material Symmetry` the two
//! isotropic engineering constants of every Peridigm material (C11 = K + 4G/3, C12 = K − 2G/3,
//! C44 = G). The two constants are required in every case: the fork's base class computes K
//! and G from them for the time step and the `Bond Based` stabilisation.
//!
//! `Stabilizaton Type` (sic, the fork's spelling; `Peridigm_CorrespondenceMaterial.cpp`):
//! `Global Stiffness` (the default) adds to each bond force C_hg H_i (η − F_i ξ), with H_i the
//! hourglass stiffness of Wan et al. 2019 (doi:10.1007/s10409-019-00873-y) built from the
//! rotated stiffness and K⁻¹ (`createHourglassStiffness`); `Bond Based` is Peridigm's hourglass
//! force 18 C_hg K/(π δ⁴). The fork reads `Hourglass Coefficient` only together with a
//! `Stabilizaton Type`: without one the coefficient is 0.
use super::correspondence::{Tensor, mul, mul_transpose_left, mul_transpose_right};

pub use super::correspondence_stabilization::Stabilization;

/// A symmetric 6×6 stiffness kept as its upper triangle (row by row), so that a block's
/// material stays small.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness(pub [f64; 21]);

impl Stiffness {
    /// The upper triangle of `c` (assumed symmetric).
    pub fn from_full(c: &[[f64; 6]; 6]) -> Self {
        let mut u = [0.0; 21];
        let mut n = 0;
        for (i, row) in c.iter().enumerate() {
            for v in &row[i..] {
                u[n] = *v;
                n += 1;
            }
        }
        Stiffness(u)
    }

    /// The full symmetric matrix.
    pub fn full(&self) -> [[f64; 6]; 6] {
        let mut c = [[0.0; 6]; 6];
        let pairs = (0..6).flat_map(|i| (i..6).map(move |j| (i, j)));
        for ((i, j), v) in pairs.zip(self.0) {
            c[i][j] = v;
            c[j][i] = v;
        }
        c
    }

    /// σ = R (C : E') Rᵀ with E' = Rᵀ e R for a symmetric strain (or strain increment) `e` in
    /// the global frame and the point's material rotation R (`None`: the fork skips both
    /// rotations), the fork's `MATRICES::tensorRotation` and
    /// `updateElasticCauchyStressAnisotropicCode` (type 0).
    pub fn stress_of(&self, e: &Tensor, rotation: Option<&Tensor>) -> Tensor {
        let mut e = *e;
        if let Some(r) = rotation {
            e = mul(&mul_transpose_left(r, &e), r);
        }
        let c = &self.full();
        // `updateElasticCauchyStressAnisotropicCode` (type 0): row p of C against
        // (E_xx, E_yy, E_zz, E_yz + E_zy, E_xz + E_zx, E_xy + E_yx).
        let row = |p: usize| {
            (e[1] + e[3]) * c[p][5]
                + (e[2] + e[6]) * c[p][4]
                + (e[5] + e[7]) * c[p][3]
                + c[p][0] * e[0]
                + c[p][1] * e[4]
                + c[p][2] * e[8]
        };
        let (xx, yy, zz, yz, xz, xy) = (row(0), row(1), row(2), row(3), row(4), row(5));
        let s = [xx, xy, xz, xy, yy, yz, xz, yz, zz];
        match rotation {
            Some(r) => mul_transpose_right(&mul(r, &s), r),
            None => s,
        }
    }
}

/// Parameters of one `Linear Elastic Correspondence` block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearElasticCorrespondenceParams {
    /// The stiffness in the material frame, Voigt order xx, yy, zz, yz, xz, xy.
    pub stiffness: Stiffness,
    /// The stabilisation.
    pub stabilization: Stabilization,
    /// C_hg of `Global Stiffness` and `State Based` (the `Bond Based` coefficient is the
    /// shared one).
    pub global_stiffness_coefficient: f64,
}

/// The isotropic stiffness of bulk modulus `k` and shear modulus `g`.
pub fn isotropic_stiffness(k: f64, g: f64) -> [[f64; 6]; 6] {
    let c11 = k + 4.0 * g / 3.0;
    let c12 = k - 2.0 * g / 3.0;
    let mut c = [[0.0; 6]; 6];
    for (i, row) in c.iter_mut().enumerate().take(3) {
        for (j, v) in row.iter_mut().enumerate().take(3) {
            *v = if i == j { c11 } else { c12 };
        }
    }
    for (i, row) in c.iter_mut().enumerate().skip(3) {
        row[i] = g;
    }
    c
}

/// The Bond stress-transformation matrix M of rotation `r` (row-major), so that the Voigt
/// stress of R σ Rᵀ is M σ (the matrix the fork's `createRotatedStiff` writes out).
fn bond_matrix(r: &Tensor) -> [[f64; 6]; 6] {
    let a = |i: usize, j: usize| r[3 * i + j];
    // Voigt index → tensor index pair.
    const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];
    let mut m = [[0.0; 6]; 6];
    for (p, &(i, j)) in PAIRS.iter().enumerate() {
        for (q, &(k, l)) in PAIRS.iter().enumerate() {
            m[p][q] = if q < 3 {
                a(i, k) * a(j, l)
            } else {
                a(i, k) * a(j, l) + a(i, l) * a(j, k)
            };
        }
    }
    m
}

impl LinearElasticCorrespondenceParams {
    /// σ = R (C : E') Rᵀ with E' = Rᵀ E R, E = ½(FᵀF − I), R the rotation of `rotation`
    /// (`None` for a point without angles: the fork skips both rotations there).
    pub fn stress(&self, f: &Tensor, rotation: Option<&Tensor>) -> Tensor {
        let ftf = mul_transpose_left(f, f);
        let mut e = [0.0; 9];
        for (k, v) in e.iter_mut().enumerate() {
            *v = 0.5 * ftf[k];
        }
        e[0] -= 0.5;
        e[4] -= 0.5;
        e[8] -= 0.5;
        self.stiffness.stress_of(&e, rotation)
    }

    /// The stiffness in the global frame, M C Mᵀ (`createRotatedStiff`).
    pub fn rotated_stiffness(&self, rotation: &Tensor) -> [[f64; 6]; 6] {
        let m = bond_matrix(rotation);
        let c = &self.stiffness.full();
        let mut mc = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                mc[i][j] = (0..6).map(|k| m[i][k] * c[k][j]).sum();
            }
        }
        let mut out = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                out[i][j] = (0..6).map(|k| mc[i][k] * m[j][k]).sum();
            }
        }
        out
    }

    /// The tensor H_i of the bond force ω H_i (η − F_i ξ): C_hg H of `Global Stiffness` for
    /// shape-tensor inverse `k_inv` and the point's rotation, 18 C_hg K/(π δ⁵) I of `State
    /// Based` for bulk modulus `k` and horizon `delta`, zero for `Bond Based`
    /// ([`super::correspondence_stabilization::hourglass_stiffness`] of the rotated stiffness).
    pub fn hourglass_stiffness(
        &self,
        k_inv: &Tensor,
        rotation: &Tensor,
        k: f64,
        delta: f64,
    ) -> Tensor {
        super::correspondence_stabilization::hourglass_stiffness(
            self.stabilization,
            self.global_stiffness_coefficient,
            || self.rotated_stiffness(rotation),
            k_inv,
            k,
            delta,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use components::orientation::rotation_matrix;

    /// Transversely isotropic stiffness with fibre axis 1 from engineering constants.
    fn transversely_isotropic(e1: f64, e2: f64, nu12: f64, nu23: f64, g12: f64) -> [[f64; 6]; 6] {
        let g23 = e2 / (2.0 * (1.0 + nu23));
        let mut s = [[0.0; 6]; 6];
        s[0][0] = 1.0 / e1;
        s[1][1] = 1.0 / e2;
        s[2][2] = 1.0 / e2;
        s[0][1] = -nu12 / e1;
        s[1][0] = s[0][1];
        s[0][2] = -nu12 / e1;
        s[2][0] = s[0][2];
        s[1][2] = -nu23 / e2;
        s[2][1] = s[1][2];
        s[3][3] = 1.0 / g23;
        s[4][4] = 1.0 / g12;
        s[5][5] = 1.0 / g12;
        invert6(&s)
    }

    fn invert6(a: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
        let mut m = *a;
        let mut inv = [[0.0; 6]; 6];
        for (i, row) in inv.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        for col in 0..6 {
            let p = (col..6)
                .max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))
                .unwrap();
            m.swap(col, p);
            inv.swap(col, p);
            let d = m[col][col];
            for j in 0..6 {
                m[col][j] /= d;
                inv[col][j] /= d;
            }
            for r in 0..6 {
                if r != col {
                    let f = m[r][col];
                    for j in 0..6 {
                        m[r][j] -= f * m[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
        inv
    }

    /// F = I + ε (small strain ε, symmetric) for a Voigt strain with engineering shears.
    fn f_of(v: &[f64; 6]) -> Tensor {
        [
            1.0 + v[0],
            0.5 * v[5],
            0.5 * v[4],
            0.5 * v[5],
            1.0 + v[1],
            0.5 * v[3],
            0.5 * v[4],
            0.5 * v[3],
            1.0 + v[2],
        ]
    }

    #[test]
    fn rotated_transversely_isotropic_block_has_the_rotated_compliance_under_uniaxial_stress() {
        let (e1, e2, nu12, nu23, g12) = (150.0e9, 10.0e9, 0.3, 0.4, 5.0e9);
        let p = LinearElasticCorrespondenceParams {
            stiffness: Stiffness::from_full(&transversely_isotropic(e1, e2, nu12, nu23, g12)),
            stabilization: Stabilization::GlobalStiffness,
            global_stiffness_coefficient: 0.0,
        };
        let r = rotation_matrix([0.0, 0.0, 90.0]);
        // The global tangent of the law at F = I by central differences of strain size h: the
        // Green–Lagrange strain is exactly quadratic in F and σ linear in it, so the central
        // difference cancels the quadratic part and leaves rounding only (~1e-13).
        let h = 1.0e-3;
        let mut c_global = [[0.0; 6]; 6];
        for q in 0..6 {
            let mut v = [0.0; 6];
            v[q] = h;
            let plus = p.stress(&f_of(&v), Some(&r));
            v[q] = -h;
            let minus = p.stress(&f_of(&v), Some(&r));
            let voigt = |s: &Tensor| [s[0], s[4], s[8], s[5], s[2], s[1]];
            let (vp, vm) = (voigt(&plus), voigt(&minus));
            for pp in 0..6 {
                c_global[pp][q] = (vp[pp] - vm[pp]) / (2.0 * h);
            }
        }
        // Uniaxial stress σ_xx = σ0: ε = S σ with S = C⁻¹. Rotating the fibre (local x) by 90°
        // about z puts it along global y, so global x is a transverse direction.
        let sigma0 = 100.0e6;
        let s_global = invert6(&c_global);
        let strain: Vec<f64> = (0..6).map(|i| s_global[i][0] * sigma0).collect();
        let expected = [
            sigma0 / e2,                   // ε_xx: transverse modulus
            -nu12 * e2 / e1 * sigma0 / e2, // ε_yy = −ν21 σ/E2 with ν21 = ν12 E2/E1
            -nu23 * sigma0 / e2,           // ε_zz: the transverse Poisson ratio
            0.0,
            0.0,
            0.0,
        ];
        for i in 0..6 {
            assert!(
                (strain[i] - expected[i]).abs() < 1e-8 * (sigma0 / e2),
                "component {i}: {} vs {}",
                strain[i],
                expected[i]
            );
        }
        // And the unrotated block is the local compliance: σ_xx along the fibre.
        let s = p.stress(&f_of(&[1e-6, 0.0, 0.0, 0.0, 0.0, 0.0]), None);
        assert!((s[0] / 1e-6 - p.stiffness.full()[0][0]).abs() < 1e-5 * p.stiffness.full()[0][0]);
    }

    #[test]
    fn rotated_stiffness_matches_the_tensor_rotation_of_the_law() {
        let p = LinearElasticCorrespondenceParams {
            stiffness: Stiffness::from_full(&transversely_isotropic(100.0, 20.0, 0.25, 0.35, 8.0)),
            stabilization: Stabilization::GlobalStiffness,
            global_stiffness_coefficient: 1.0,
        };
        let r = rotation_matrix([20.0, -35.0, 60.0]);
        let c = p.rotated_stiffness(&r);
        let v = [1e-7, -2e-7, 3e-7, 4e-7, -5e-7, 6e-7];
        let s = p.stress(&f_of(&v), Some(&r));
        let voigt = [s[0], s[4], s[8], s[5], s[2], s[1]];
        for i in 0..6 {
            let lin: f64 = (0..6).map(|j| c[i][j] * v[j]).sum();
            assert!(
                (voigt[i] - lin).abs() < 1e-5 * 1e-7 * 100.0,
                "{i}: {} {lin}",
                voigt[i]
            );
        }
    }

    #[test]
    fn isotropic_stiffness_is_hookes_law() {
        let (k, g) = (3.0, 2.0);
        let p = LinearElasticCorrespondenceParams {
            stiffness: Stiffness::from_full(&isotropic_stiffness(k, g)),
            stabilization: Stabilization::BondBased,
            global_stiffness_coefficient: 0.0,
        };
        let v = [1e-8, 2e-8, -1e-8, 3e-8, 0.0, -2e-8];
        let s = p.stress(&f_of(&v), None);
        let tr = v[0] + v[1] + v[2];
        let expect_xx = k * tr + 2.0 * g * (v[0] - tr / 3.0);
        // The Green–Lagrange strain's quadratic part is ~1e-16 here.
        assert!((s[0] - expect_xx).abs() < 1e-14, "{}", s[0]);
        assert!((s[5] - g * v[3]).abs() < 1e-14, "{}", s[5]);
        assert_eq!(
            p.hourglass_stiffness(&[1.0; 9], &rotation_matrix([0.0; 3]), k, 1.0),
            [0.0; 9]
        );
    }

    #[test]
    fn hourglass_stiffness_of_each_stabilization() {
        let (k, g) = (5.0, 3.0);
        let mut p = LinearElasticCorrespondenceParams {
            stiffness: Stiffness::from_full(&isotropic_stiffness(k, g)),
            stabilization: Stabilization::GlobalStiffness,
            global_stiffness_coefficient: 2.0,
        };
        let id = rotation_matrix([0.0; 3]);
        // K⁻¹ of ones: each entry of H sums one row of C over all nine (k, l) pairs.
        let h = p.hourglass_stiffness(&[1.0; 9], &id, k, 1.0);
        let (d, o) = (2.0 * 3.0 * k, 2.0 * 2.0 * g);
        let expect = [d, o, o, o, d, o, o, o, d];
        for c in 0..9 {
            assert!((h[c] - expect[c]).abs() < 1e-12, "{c}: {h:?}");
        }
        p.stabilization = Stabilization::StateBased;
        let h = p.hourglass_stiffness(&[1.0; 9], &id, k, 2.0);
        let c = 18.0 * 2.0 * k / std::f64::consts::PI / 32.0;
        assert_eq!(h, [c, 0.0, 0.0, 0.0, c, 0.0, 0.0, 0.0, c]);
        p.stabilization = Stabilization::BondBased;
        assert_eq!(p.hourglass_stiffness(&[1.0; 9], &id, k, 2.0), [0.0; 9]);
    }

    /// Isotropic constants reproduce `Elastic Correspondence`: one explicit step from rest to
    /// the homogeneous deformation y = (I + εH) X (H symmetric, ε = 1e-7) with v = εH X/Δt,
    /// Δt = 1, at the centre of a 5×5×5 lattice. The laws differ at O(ε²) (Green–Lagrange
    /// strain against the integrated rate of deformation), so A = P K⁻¹ agrees to 1e-6 of its
    /// size.
    #[test]
    fn isotropic_constants_reproduce_elastic_correspondence() {
        use crate::material::correspondence::{
            CorrespondenceLaw, CorrespondenceParams, CorrespondencePoint, Family, evaluate_point,
            shape_tensor, shape_tensor_inverse,
        };
        use crate::material::elastic_correspondence::ElasticCorrespondenceParams;
        use components::DVec3;
        use components::bonds::BondFamily;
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
        let omega = vec![1.0; bonds.n_bonds()];
        let volume = vec![1.0; x.len()];
        let family = Family {
            bonds: &bonds,
            omega: &omega,
            x: &x,
            volume: &volume,
        };
        let eps = 1e-7;
        let h = [1.0, 0.4, -0.2, 0.4, -0.5, 0.3, -0.2, 0.3, 0.8];
        let g_of = |p: DVec3| {
            DVec3::new(
                h[0] * p.x + h[1] * p.y + h[2] * p.z,
                h[3] * p.x + h[4] * p.y + h[5] * p.z,
                h[6] * p.x + h[7] * p.y + h[8] * p.z,
            ) * eps
        };
        let y: Vec<DVec3> = x.iter().map(|&p| p + g_of(p)).collect();
        let v: Vec<DVec3> = x.iter().map(|&p| g_of(p)).collect();
        let centre = 62;
        let fresh = || CorrespondencePoint {
            shape_tensor_inverse: shape_tensor_inverse(&shape_tensor(
                &bonds, &omega, &x, &volume, centre,
            ))
            .unwrap(),
            ..Default::default()
        };
        let (k, g) = (160.0e9, 80.0e9);
        let with = |law| CorrespondenceParams {
            bulk_modulus: k,
            shear_modulus: g,
            hourglass_coefficient: 0.0,
            stabilization: None,
            law,
        };
        let elastic = with(CorrespondenceLaw::Elastic(ElasticCorrespondenceParams {
            thermal_expansion: 0.0,
        }));
        let linear = with(CorrespondenceLaw::LinearElastic(
            LinearElasticCorrespondenceParams {
                stiffness: Stiffness::from_full(&isotropic_stiffness(k, g)),
                stabilization: Stabilization::BondBased,
                global_stiffness_coefficient: 0.0,
            },
        ));
        let (_, a_e) =
            evaluate_point(&elastic, &family, &y, &v, 1.0, centre, 0.0, &mut fresh()).unwrap();
        let (_, a_l) =
            evaluate_point(&linear, &family, &y, &v, 1.0, centre, 0.0, &mut fresh()).unwrap();
        let scale = a_e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0);
        for c in 0..9 {
            assert!(
                (a_e[c] - a_l[c]).abs() <= 1e-6 * scale,
                "component {c}: {} vs {}",
                a_e[c],
                a_l[c]
            );
        }
    }
}

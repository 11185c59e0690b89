//! NOX's nonlinear conjugate-gradient direction (`NOX_Direction_NonlinearCG.C`) and its
//! single-step line search (`NOX_LineSearch_NonlinearCG.C`), as `NOXQuasiStatic` runs them
//! with `Direction: Method: NonlinearCG` and `Line Search: Method: NonlinearCG`.
//!
//! Direction at nonlinear iteration k (k = 0 the first of the solve): the descent
//! s_k = −M⁻¹F_k (`Precondition: On`; s_k = −F_k otherwise), β_k = 0 at k = 0 and at every
//! multiple of `Restart Frequency`, else Fletcher–Reeves β = (s_k·F_k)/(s_{k−1}·F_{k−1}) or
//! Polak–Ribière β = max(0, ((s_k − s_{k−1})·F_k)/(s_{k−1}·F_{k−1})); d_k = s_k + β d_{k−1}.
//! Line search: one step α = −(F·d)/((J d)·d), J d the forward difference
//! (F(x + ηd) − F(x))/η with η = λ(λ + ‖x‖/‖d‖), λ = 10⁻⁶ (NOX's `computeDirectionalDerivative`),
//! the step always taken.
use super::sparse::dot;

/// `Orthogonalize` of the `Nonlinear CG` sublist.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orthogonalize {
    /// `Fletcher-Reeves` (NOX's default).
    FletcherReeves,
    /// `Polak-Ribiere`, β constrained to β ≥ 0.
    PolakRibiere,
}

/// Settings of the `Direction → Nonlinear CG` sublist.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NonlinearCgParams {
    /// `Restart Frequency` (10): β = 0 at every multiple of it.
    pub restart_frequency: u32,
    /// `Precondition: On` (off by default).
    pub precondition: bool,
    /// `Orthogonalize`.
    pub orthogonalize: Orthogonalize,
    /// Peridigm's `Update Jacobian` (1): the tangent is reassembled every this many
    /// Jacobian requests of a load step (`Peridigm::evaluateNOX`, `m_noxTriggerJacobianUpdate`).
    pub update_jacobian: u32,
    /// `AztecOO Preconditioner Iterations` (1): with the `AztecOO` preconditioner, NOX applies
    /// M⁻¹ as this many GMRES iterations on J z = r from zero
    /// (`NOX::Epetra::LinearSystemAztecOO::applyRightPreconditioning`).
    pub preconditioner_iterations: usize,
}

impl Default for NonlinearCgParams {
    fn default() -> Self {
        Self {
            restart_frequency: 10,
            precondition: false,
            orthogonalize: Orthogonalize::FletcherReeves,
            update_jacobian: 1,
            preconditioner_iterations: 1,
        }
    }
}

/// The direction's memory across the iterations of one nonlinear solve.
#[derive(Debug, Clone)]
pub struct NonlinearCg {
    params: NonlinearCgParams,
    old_dir: Vec<f64>,
    old_descent: Vec<f64>,
    old_f: Vec<f64>,
}

impl NonlinearCg {
    /// A fresh direction (one per load step: NOX builds a new solver for each).
    pub fn new(params: NonlinearCgParams) -> Self {
        Self {
            params,
            old_dir: Vec::new(),
            old_descent: Vec::new(),
            old_f: Vec::new(),
        }
    }

    /// The direction at iteration `niter` from F and z = M⁻¹F (z = F unpreconditioned).
    pub fn direction(&mut self, niter: u32, f: &[f64], z: &[f64]) -> Vec<f64> {
        let descent: Vec<f64> = z.iter().map(|v| -v).collect();
        let mut beta = 0.0;
        if niter != 0 && self.old_dir.len() == f.len() {
            let denominator = dot(&self.old_descent, &self.old_f);
            beta = match self.params.orthogonalize {
                Orthogonalize::FletcherReeves => dot(&descent, f) / denominator,
                Orthogonalize::PolakRibiere => {
                    let num: f64 = descent
                        .iter()
                        .zip(&self.old_descent)
                        .zip(f)
                        .map(|((s, o), fi)| (s - o) * fi)
                        .sum();
                    (num / denominator).max(0.0)
                }
            };
            if niter.is_multiple_of(self.params.restart_frequency.max(1)) {
                beta = 0.0;
            }
            // A zero denominator means F_{k−1} = 0, a converged iterate NOX would not pass
            // on; restart rather than carry a NaN into the direction.
            if !beta.is_finite() {
                beta = 0.0;
            }
        }
        let dir: Vec<f64> = if beta == 0.0 {
            descent.clone()
        } else {
            descent
                .iter()
                .zip(&self.old_dir)
                .map(|(s, o)| s + beta * o)
                .collect()
        };
        self.old_descent = descent;
        self.old_dir.clone_from(&dir);
        self.old_f = f.to_vec();
        dir
    }
}

/// NOX's perturbation η = λ(λ + ‖x‖/‖d‖) of the directional difference, λ = 10⁻⁶, with ‖d‖
/// taken as 1 when zero and η = 10⁻⁶ when zero.
pub fn perturbation(x_norm: f64, d_norm: f64) -> f64 {
    let lambda = 1.0e-6;
    let denominator = if d_norm == 0.0 { 1.0 } else { d_norm };
    let eta = lambda * (lambda + x_norm / denominator);
    if eta == 0.0 { 1.0e-6 } else { eta }
}

/// The NonlinearCG line search's step −(F·d)/((J d)·d).
pub fn step_length(f: &[f64], d: &[f64], jd: &[f64]) -> f64 {
    -dot(f, d) / dot(jd, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F(x) = b − A x with A symmetric positive definite, J = −A.
    const A: [[f64; 3]; 3] = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
    const B: [f64; 3] = [1.0, -2.0, 0.5];

    fn f_of(x: &[f64]) -> Vec<f64> {
        (0..3)
            .map(|i| B[i] - (0..3).map(|j| A[i][j] * x[j]).sum::<f64>())
            .collect()
    }

    fn solve(
        params: NonlinearCgParams,
        max: u32,
        precondition: &dyn Fn(&[f64]) -> Vec<f64>,
    ) -> (u32, Vec<f64>) {
        let mut cg = NonlinearCg::new(params);
        // Away from 0: at x = 0 NOX's η is λ² = 1e-12 and the difference loses 4 digits.
        let mut x = vec![1.0; 3];
        for k in 0..max {
            let f = f_of(&x);
            // The forward-difference J d carries a relative rounding error of about ε/η ≈ 1e-10.
            if dot(&f, &f).sqrt() < 1e-8 {
                return (k, x);
            }
            let z = precondition(&f);
            let d = cg.direction(k, &f, &z);
            let eta = perturbation(dot(&x, &x).sqrt(), dot(&d, &d).sqrt());
            let xp: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + eta * b).collect();
            let jd: Vec<f64> = f_of(&xp)
                .iter()
                .zip(&f)
                .map(|(a, b)| (a - b) / eta)
                .collect();
            let alpha = step_length(&f, &d, &jd);
            for (xi, di) in x.iter_mut().zip(&d) {
                *xi += alpha * di;
            }
        }
        (max, x)
    }

    /// A⁻¹ rhs by Cramer's rule.
    fn solve_a(rhs: &[f64]) -> Vec<f64> {
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(A);
        (0..3)
            .map(|c| {
                let mut m = A;
                for r in 0..3 {
                    m[r][c] = rhs[r];
                }
                det(m) / d
            })
            .collect()
    }

    /// The solution x* of A x = b.
    fn exact() -> Vec<f64> {
        solve_a(&B)
    }

    #[test]
    fn unpreconditioned_fletcher_reeves_is_linear_cg_on_a_quadratic() {
        // On F = b − Ax, NLCG with the exact (linear) step is linear CG: n = 3 iterations.
        let (iterations, x) = solve(NonlinearCgParams::default(), 20, &|f| f.to_vec());
        let e = exact();
        for (a, b) in x.iter().zip(&e) {
            assert!((a - b).abs() < 1e-8, "{x:?} vs {e:?}");
        }
        assert!(iterations <= 4, "{iterations} iterations");
    }

    #[test]
    fn polak_ribiere_agrees_and_restarting_every_step_is_slower_steepest_descent() {
        let pr = NonlinearCgParams {
            orthogonalize: Orthogonalize::PolakRibiere,
            ..NonlinearCgParams::default()
        };
        let (pr_iterations, x) = solve(pr, 20, &|f| f.to_vec());
        let e = exact();
        for (a, b) in x.iter().zip(&e) {
            assert!((a - b).abs() < 1e-8);
        }
        let sd = NonlinearCgParams {
            restart_frequency: 1,
            ..NonlinearCgParams::default()
        };
        let (sd_iterations, _) = solve(sd, 200, &|f| f.to_vec());
        assert!(
            sd_iterations > pr_iterations + 3,
            "{sd_iterations} vs {pr_iterations}"
        );
    }

    #[test]
    fn preconditioning_with_the_jacobian_inverse_is_one_newton_step() {
        // z = J⁻¹F = −A⁻¹F: d = A⁻¹(b − Ax) = x* − x and the step is 1.
        let inverse = |f: &[f64]| -> Vec<f64> { solve_a(f).into_iter().map(|v| -v).collect() };
        let params = NonlinearCgParams {
            precondition: true,
            ..NonlinearCgParams::default()
        };
        let (iterations, x) = solve(params, 5, &inverse);
        assert_eq!(iterations, 1);
        for (a, b) in x.iter().zip(&exact()) {
            assert!((a - b).abs() < 1e-8);
        }
    }
}

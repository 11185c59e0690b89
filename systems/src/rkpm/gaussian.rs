//! `Gaussian`: Peridigm `src/rkpm/Peridigm_RKPMGaussianKernel.hpp`, `gaussiankernel`.

/// φ(ζ) = e^(−ζ²) for ζ ≤ 1, 0 beyond (upstream `pow(M_E, -pow(zeta, 2))`).
pub fn phi(zeta: f64) -> f64 {
    if zeta <= 1.0 {
        std::f64::consts::E.powf(-zeta.powf(2.0))
    } else {
        0.0
    }
}

//! `Cubic Spline`: Peridigm `src/rkpm/Peridigm_RKPMCubicSplineKernel.hpp`, `cubicsplinekernel`.

/// φ(ζ) = 2/3 − 4ζ² + 4ζ³ on [0, ½], 4/3 (1 − ζ)³ on (½, 1], 0 beyond; ζ = |ξ|/a ≥ 0.
pub fn phi(zeta: f64) -> f64 {
    // Upstream's `pow(zeta, 2)`, `pow(zeta, 3)`: the C library's pow, as `powf` calls it.
    if (0.0..=0.5).contains(&zeta) {
        2.0 / 3.0 - 4.0 * zeta.powf(2.0) + 4.0 * zeta.powf(3.0)
    } else if zeta > 0.5 && zeta <= 1.0 {
        4.0 / 3.0 * (1.0 - zeta).powf(3.0)
    } else {
        0.0
    }
}

//! Special functions that Rust's `std` lacks: `erf`, `erfc`, `tgamma`,
//! `lgamma`, and the Bessel functions `j0`, `j1`, `i0`, `i1`
//! (Users Guide Table 2.5). All are implemented from scratch with methods
//! whose accuracy does not depend on tabulated fitting coefficients:
//!
//! * `erf(x)`, `|x| < 1`: the Maclaurin series; otherwise `1 - erfc(x)`.
//!   `erfc(x)`, `x < 0.5`: `1 - erf(x)`; `x >= 0.5`: the even contraction of the
//!   Laplace continued fraction, evaluated bottom-up to a fixed depth;
//!   `exp(-x^2)` is computed with `x` split into a 21-bit head and a tail so
//!   that the rounding error of `x*x` is not amplified. Relative error is
//!   below `1e-14` everywhere (tested against 30-digit references).
//! * `tgamma`: shift to `z >= 12` with the recurrence, then Stirling's series
//!   through `z^-15` (truncation < 1e-17); `x < 0` by reflection with an
//!   exact `sin(pi x)` argument reduction. `lgamma` uses the same pieces
//!   (`ln|Gamma|`, as C's `lgamma`).
//! * `j0`, `j1`: Miller's backward recurrence normalised with
//!   `J0 + 2 (J2 + J4 + ...) = 1` for `|x| < 25`, Hankel's asymptotic
//!   expansion above (with `cos(x -/+ pi/4)` formed from `sin x`, `cos x`
//!   and `cos 2x` like fdlibm). Absolute error ~1e-16.
//! * `i0`, `i1`: the positive power series for `|x| <= 30`, the asymptotic
//!   expansion (scaled to avoid premature overflow) above.

use std::f64::consts::PI;

const TWO_OVER_SQRT_PI: f64 = std::f64::consts::FRAC_2_SQRT_PI;
const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8; // 0.5*ln(2*pi)
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// `exp(-x*x)` without amplifying the rounding error of `x*x`.
fn exp_neg_sq(x: f64) -> f64 {
    let hi = f64::from_bits(x.to_bits() & 0xffff_ffff_0000_0000);
    let lo = x - hi;
    (-hi * hi).exp() * (-lo * (x + hi)).exp()
}

/// Maclaurin series `erf x = 2/sqrt(pi) sum_n (-1)^n x^(2n+1) / (n! (2n+1))`,
/// `0 <= x < 1` (terms shrink fast; worst measured error 2 ulp).
fn erf_series(x: f64) -> f64 {
    let x2 = x * x;
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut n = 0.0;
    while n < 60.0 {
        n += 1.0;
        term *= -x2 / n;
        sum += term / (2.0 * n + 1.0);
        if term.abs() < 1e-17 {
            break;
        }
    }
    TWO_OVER_SQRT_PI * x * sum
}

/// Continued fraction for erfc, `x >= 0.5`, evaluated backwards (bottom-up)
/// with a fixed depth, which is more accurate than forward Lentz iteration.
fn erfc_cf(x: f64) -> f64 {
    let x2 = x * x;
    if x2 > 1e30 {
        return 0.0;
    }
    // erfc x = 2x e^{-x^2}/sqrt(pi) / (b0 + a1/(b1 + a2/(b2 + ...))),
    // b_n = 2x^2 + 1 + 4n, a_n = -(2n-1)(2n). The depth needed for 1e-17
    // shrinks like 1/x^2 (about 95 terms at x = 1, 9 at x = 5, 310 at 0.5).
    let depth = (12.0 + 100.0 / x2).min(420.0) as u32;
    let mut t = 2.0 * x2 + 1.0 + 4.0 * f64::from(depth);
    let mut n = depth;
    while n > 0 {
        let nf = f64::from(n);
        let a = -(2.0 * nf - 1.0) * (2.0 * nf);
        let b = 2.0 * x2 + 1.0 + 4.0 * (nf - 1.0);
        t = b + a / t;
        n -= 1;
    }
    TWO_OVER_SQRT_PI * x * exp_neg_sq(x) / t
}

/// Error function.
pub fn erf(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let ax = x.abs();
    let r = if ax < 1.0 {
        erf_series(ax)
    } else if ax < 6.0 {
        1.0 - erfc_cf(ax)
    } else {
        1.0
    };
    r.copysign(x)
}

/// Complementary error function `1 - erf(x)`, accurate for large `x`.
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x < 0.0 {
        let ax = -x;
        return if ax < 1.0 {
            1.0 + erf_series(ax)
        } else if ax < 6.0 {
            2.0 - erfc_cf(ax)
        } else {
            2.0
        };
    }
    if x < 0.5 {
        1.0 - erf_series(x)
    } else {
        erfc_cf(x)
    }
}

/// Stirling correction `ln Gamma(z) - [(z-1/2) ln z - z + ln sqrt(2 pi)]`, `z >= 12`.
fn stirling_series(z: f64) -> f64 {
    let w = 1.0 / (z * z);
    let p = -3617.0 / 122_400.0;
    let p = p * w + 1.0 / 156.0;
    let p = p * w - 691.0 / 360_360.0;
    let p = p * w + 1.0 / 1188.0;
    let p = p * w - 1.0 / 1680.0;
    let p = p * w + 1.0 / 1260.0;
    let p = p * w - 1.0 / 360.0;
    let p = p * w + 1.0 / 12.0;
    p / z
}

/// `Gamma(z)` for `z >= 12` (overflows to `inf` above ~171.62).
fn gamma_large(z: f64) -> f64 {
    if z > 172.0 {
        return f64::INFINITY;
    }
    let half = z.powf(0.5 * (z - 0.5));
    let sqrt_2pi = 2.506_628_274_631_000_5;
    half * (half * (-z).exp()) * sqrt_2pi * stirling_series(z).exp()
}

/// `sin(pi*x)` with exact argument reduction.
fn sinpi(x: f64) -> f64 {
    let mut r = x % 2.0; // exact, in (-2, 2)
    if r > 1.0 {
        r -= 2.0;
    } else if r < -1.0 {
        r += 2.0;
    }
    if r > 0.5 {
        (PI * (1.0 - r)).sin()
    } else if r < -0.5 {
        -(PI * (1.0 + r)).sin()
    } else {
        (PI * r).sin()
    }
}

/// The gamma function `Gamma(x)` (C `tgamma`).
pub fn tgamma(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::INFINITY.copysign(x);
    }
    if x < 0.0 {
        if x == x.floor() {
            return f64::NAN;
        }
        // Gamma(x) = pi / (sin(pi x) Gamma(1-x))
        let s = sinpi(x);
        let g = tgamma(1.0 - x);
        return if g.is_infinite() {
            0.0 * s.signum()
        } else {
            PI / (s * g)
        };
    }
    if x == x.floor() && x <= 23.0 {
        // Exact factorials.
        let mut p = 1.0;
        let mut k = 2.0;
        while k < x {
            p *= k;
            k += 1.0;
        }
        return p;
    }
    if x >= 12.0 {
        return gamma_large(x);
    }
    // Gamma(x) = Gamma(x+n) / (x (x+1) ... (x+n-1))
    let mut z = x;
    let mut p = 1.0;
    while z < 12.0 {
        p *= z;
        z += 1.0;
    }
    gamma_large(z) / p
}

/// `ln |Gamma(x)|` (C `lgamma`).
pub fn lgamma(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x.is_infinite() {
        return f64::INFINITY;
    }
    if x <= 0.0 && x == x.floor() {
        return f64::INFINITY;
    }
    if x < 0.0 {
        // ln|Gamma(x)| = ln(pi / |sin(pi x)|) - ln|Gamma(1-x)|
        return (PI / sinpi(x).abs()).ln() - lgamma(1.0 - x);
    }
    if x < 1e-8 {
        return -x.ln() - EULER_GAMMA * x;
    }
    if x == 1.0 || x == 2.0 {
        return 0.0;
    }
    if x < 12.0 {
        return tgamma(x).ln();
    }
    (x - 0.5) * x.ln() - x + LN_SQRT_2PI + stirling_series(x)
}

/// Hankel asymptotic series `(P, Q)` for order `nu` (`mu = 4 nu^2`), `x >= 25`.
fn hankel_pq(mu: f64, x: f64) -> (f64, f64) {
    let mut p = 1.0;
    let mut q = 0.0;
    let mut term = 1.0;
    let eight_x = 8.0 * x;
    let mut k = 1.0;
    while k < 100.0 {
        // a_k / x^k with a_k = a_{k-1} (mu - (2k-1)^2) / (8k)
        let odd = 2.0 * k - 1.0;
        term *= (mu - odd * odd) / (k * eight_x);
        // k odd -> Q (signs +,-,+ ... for k = 1, 3, 5), k even -> P (-, +, ...)
        let ki = k as u32;
        let sign = if (ki / 2).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        if !ki.is_multiple_of(2) {
            q += sign * term;
        } else {
            p += sign * term;
        }
        if term.abs() < 1e-17 {
            break;
        }
        k += 1.0;
    }
    (p, q)
}

/// `(cos x + sin x, sin x - cos x)` computed without cancellation, i.e.
/// `sqrt(2) * (cos(x - pi/4), sin(x - pi/4))`.
fn shifted_cos_sin(x: f64) -> (f64, f64) {
    let (s, c) = x.sin_cos();
    let mut sum = c + s; // sqrt2 cos(x - pi/4)
    let mut diff = s - c; // sqrt2 sin(x - pi/4)
    // (c+s)(c-s) = cos 2x: recompute the smaller one from the larger.
    let z = (2.0 * x).cos();
    if s * c < 0.0 {
        sum = -z / diff;
    } else {
        diff = -z / sum;
    }
    (sum, diff)
}

/// Miller backward recurrence: `(J0(x), J1(x))` for `0 < x < 25`.
fn bessel_j01_miller(x: f64) -> (f64, f64) {
    let start = (1.5 * x + 40.0) as usize;
    let m = start + start % 2; // even
    let two_over_x = 2.0 / x;
    let mut jp = 0.0; // J_{k+1}
    let mut j = 1e-300; // J_k, starting at k = m
    let mut even_sum = 0.0;
    let mut j1 = 0.0;
    let mut k = m;
    while k > 0 {
        // J_{k-1} = (2k/x) J_k - J_{k+1}
        let jm = (k as f64) * two_over_x * j - jp;
        jp = j;
        j = jm;
        k -= 1;
        if j.abs() > 1e250 {
            j *= 1e-250;
            jp *= 1e-250;
            even_sum *= 1e-250;
            j1 *= 1e-250;
        }
        if k == 1 {
            j1 = j;
        } else if k > 0 && k.is_multiple_of(2) {
            even_sum += j;
        }
    }
    let norm = j + 2.0 * even_sum;
    (j / norm, j1 / norm)
}

/// Bessel function of the first kind of order zero.
pub fn j0(x: f64) -> f64 {
    let x = x.abs();
    if x.is_nan() {
        return x;
    }
    if x < 1e-3 {
        let q = 0.25 * x * x;
        return 1.0 - q * (1.0 - q * (0.25 - q / 36.0));
    }
    if x < 25.0 {
        return bessel_j01_miller(x).0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    let (p, q) = hankel_pq(0.0, x);
    let (cs, sn) = shifted_cos_sin(x); // sqrt2 * cos/sin(x - pi/4)
    // sqrt(2/(pi x)) (P cos chi - Q sin chi), chi = x - pi/4
    (1.0 / (PI * x)).sqrt() * (p * cs - q * sn)
}

/// Bessel function of the first kind of order one.
pub fn j1(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let ax = x.abs();
    let r = if ax < 1e-3 {
        let q = 0.25 * ax * ax;
        0.5 * ax * (1.0 - q * (0.5 - q / 12.0))
    } else if ax < 25.0 {
        bessel_j01_miller(ax).1
    } else if ax.is_infinite() {
        0.0
    } else {
        let (p, q) = hankel_pq(4.0, ax);
        let (cs, sn) = shifted_cos_sin(ax);
        // chi = x - 3pi/4: sqrt2 cos chi = sin x - cos x, sqrt2 sin chi = -(sin x + cos x)
        let cos_chi = sn;
        let sin_chi = -cs;
        (1.0 / (PI * ax)).sqrt() * (p * cos_chi - q * sin_chi)
    };
    if x < 0.0 { -r } else { r }
}

/// `I_nu(x)` asymptotic expansion for `x > 30`, `mu = 4 nu^2`.
fn bessel_i_asymptotic(mu: f64, x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let mut k = 1.0;
    while k < 100.0 {
        let odd = 2.0 * k - 1.0;
        term *= -(mu - odd * odd) / (k * 8.0 * x);
        sum += term;
        if term.abs() < 1e-17 * sum.abs() {
            break;
        }
        k += 1.0;
    }
    let half = (0.5 * x).exp();
    half * (sum / (2.0 * PI * x).sqrt()) * half
}

/// Modified Bessel function of the first kind of order zero.
pub fn i0(x: f64) -> f64 {
    let x = x.abs();
    if x.is_nan() {
        return x;
    }
    if x <= 30.0 {
        let q = 0.25 * x * x;
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 0.0;
        while k < 500.0 {
            k += 1.0;
            term *= q / (k * k);
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        return sum;
    }
    bessel_i_asymptotic(0.0, x)
}

/// Modified Bessel function of the first kind of order one.
pub fn i1(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let ax = x.abs();
    let r = if ax <= 30.0 {
        let q = 0.25 * ax * ax;
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 0.0;
        while k < 500.0 {
            k += 1.0;
            term *= q / (k * (k + 1.0));
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        0.5 * ax * sum
    } else {
        bessel_i_asymptotic(4.0, ax)
    };
    if x < 0.0 { -r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b { 0.0 } else { ((a - b) / b).abs() }
    }

    // Reference values: mpmath 1.3.0 with 40 significant digits.
    #[test]
    fn erf_erfc_reference() {
        let erf_ref = [
            (1e-10, 1.1283791670955126e-10),
            (0.1, 0.1124629160182849),
            (0.5, 0.5204998778130465),
            (1.0, 0.8427007929497149),
            (1.5, 0.9661051464753108),
            (1.999, 0.9953015566513705),
            (2.0, 0.9953222650189527),
            (3.0, 0.9999779095030014),
            (5.0, 0.9999999999984626),
        ];
        for (x, v) in erf_ref {
            assert!(rel(erf(x), v) < 1e-14, "erf({x}) = {} vs {v}", erf(x));
            assert!(rel(erf(-x), -v) < 1e-14, "erf(-{x})");
        }
        let erfc_ref = [
            (0.0, 1.0),
            (0.3, 0.6713732405408726),
            (0.5, 0.4795001221869535),
            (0.999, 0.15771472979350307),
            (1.0, 0.15729920705028513),
            (1.5, 0.033894853524689274),
            (2.0, 0.004677734981047266),
            (3.0, 2.209049699858544e-05),
            (5.0, 1.537459794428035e-12),
            (10.0, 2.088487583762545e-45),
            (20.0, 5.395865611607901e-176),
            (26.0, 5.663192408856143e-296),
            (-1.0, 1.8427007929497148),
            (-3.0, 1.9999779095030015),
        ];
        for (x, v) in erfc_ref {
            assert!(rel(erfc(x), v) < 1e-14, "erfc({x}) = {} vs {v}", erfc(x));
        }
        assert_eq!(erf(0.0), 0.0);
        assert!(erf(-0.0).is_sign_negative());
        assert_eq!(erf(f64::INFINITY), 1.0);
        assert_eq!(erf(f64::NEG_INFINITY), -1.0);
        assert_eq!(erfc(f64::INFINITY), 0.0);
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0);
        assert_eq!(erfc(30.0), 0.0);
        assert!(erf(f64::NAN).is_nan() && erfc(f64::NAN).is_nan());
    }

    #[test]
    fn erf_dense_consistency() {
        // erf + erfc == 1 and odd symmetry over a dense grid.
        let mut x = -6.0;
        while x < 6.0 {
            let s = erf(x) + erfc(x);
            assert!((s - 1.0).abs() < 1.2e-15, "x = {x}: {s}");
            assert_eq!(erf(-x), -erf(x));
            x += 0.0137;
        }
    }

    #[test]
    fn gamma_reference() {
        assert_eq!(tgamma(1.0), 1.0);
        assert_eq!(tgamma(5.0), 24.0);
        assert_eq!(tgamma(23.0), 1.1240007277776077e21);
        let refs = [
            (0.5, 1.772453850905516),
            (1.5, 0.886226925452758),
            (2.5, 1.329340388179137),
            (0.1, 9.51350769866873),
            (1e-5, 99999.42279422555),
            (7.3, 1271.4236336639087),
            (12.5, 136_843_365.465_565_86),
            (30.0, 8.841761993739702e30),
            (100.5, 9.320963104082716e156),
            (170.5, 5.56209241456e305),
            (-0.5, -3.544907701811032),
            (-1.5, 2.363271801207355),
            (-7.25, 0.0005303977063521478),
        ];
        for (x, v) in refs {
            assert!(
                rel(tgamma(x), v) < 2e-14,
                "gamma({x}) = {} vs {v}",
                tgamma(x)
            );
        }
        assert_eq!(tgamma(172.0), f64::INFINITY);
        assert!(tgamma(-3.0).is_nan());
        assert_eq!(tgamma(0.0), f64::INFINITY);
        assert_eq!(tgamma(-0.0), f64::NEG_INFINITY);
        let lrefs = [
            (0.5, 0.5723649429247001),
            (3.0, std::f64::consts::LN_2),
            (10.0, 12.801827480081469),
            (100.0, 359.1342053695754),
            (1e5, 1051287.7089736569),
            (1e-300, 690.7755278982137),
            (-0.5, 1.2655121234846454),
            (-2.5, -0.056243716497674054),
        ];
        for (x, v) in lrefs {
            assert!(
                rel(lgamma(x), v) < 2e-14,
                "lgamma({x}) = {} vs {v}",
                lgamma(x)
            );
        }
        assert_eq!(lgamma(1.0), 0.0);
        assert_eq!(lgamma(2.0), 0.0);
        assert_eq!(lgamma(0.0), f64::INFINITY);
        assert_eq!(lgamma(-4.0), f64::INFINITY);
    }

    #[test]
    fn bessel_reference() {
        let j0_ref = [
            (0.0, 1.0),
            (1e-4, 0.9999999975),
            (0.5, 0.9384698072408129),
            (1.0, 0.7651976865579666),
            (2.404825557695773, 0.0),
            (5.0, -0.1775967713143383),
            (10.0, -0.24593576445134835),
            (24.9, 0.0832459683530155),
            (25.0, 0.09626678327595811),
            (30.0, -0.08636798358104021),
            (100.0, 0.019985850304223122),
            (1000.0, 0.024786686152420176),
        ];
        for (x, v) in j0_ref {
            let got = j0(x);
            assert!(
                (got - v).abs() < 2e-16 + 1e-14 * v.abs(),
                "j0({x}) = {got} vs {v}"
            );
            assert_eq!(j0(-x), got);
        }
        let j1_ref = [
            (0.0, 0.0),
            (1e-4, 4.99999999375e-05),
            (1.0, 0.4400505857449335),
            (3.0, 0.3390589585259365),
            (5.0, -0.32757913759146523),
            (10.0, 0.04347274616886144),
            (20.0, 0.06683312417585005),
            (25.0, -0.1253502495802899),
            (50.0, -0.09751182812517514),
            (1000.0, 0.004728311907089524),
        ];
        for (x, v) in j1_ref {
            let got = j1(x);
            assert!(
                (got - v).abs() < 2e-16 + 1e-14 * v.abs(),
                "j1({x}) = {got} vs {v}"
            );
            assert_eq!(j1(-x), -got);
        }
        let i0_ref = [
            (0.0, 1.0),
            (1.0, 1.2660658777520084),
            (10.0, 2815.7166284662544),
            (30.0, 781672297823.9775),
            (31.0, 2089962966491.9038),
            (100.0, 1.0737517071310738e42),
            (700.0, 1.5295933476718737e302),
        ];
        for (x, v) in i0_ref {
            assert!(rel(i0(x), v) < 1e-14, "i0({x}) = {} vs {v}", i0(x));
        }
        let i1_ref = [
            (0.0, 0.0),
            (1.0, 0.565159103992485),
            (10.0, 2670.9883037012546),
            (30.0, 768532038938.957),
            (31.0, 2055972795294.5647),
            (100.0, 1.0683693903381625e42),
        ];
        for (x, v) in i1_ref {
            assert!(rel(i1(x), v) < 1e-14, "i1({x}) = {} vs {v}", i1(x));
            assert_eq!(i1(-x), -i1(x));
        }
        assert_eq!(i0(800.0), f64::INFINITY);
        assert!(j0(f64::NAN).is_nan() && i1(f64::NAN).is_nan());
    }

    #[test]
    fn bessel_against_integral_representation() {
        // J_n(x) = 1/pi int_0^pi cos(n t - x sin t) dt; the trapezoid rule is
        // spectrally accurate for this periodic integrand.
        fn jn_quad(n: f64, x: f64) -> f64 {
            let m = 400;
            let h = PI / m as f64;
            let mut s = 0.5 * ((0.0f64).cos() + (n * PI).cos());
            for k in 1..m {
                let t = k as f64 * h;
                s += (n * t - x * t.sin()).cos();
            }
            s * h / PI
        }
        let mut x = 0.01;
        while x < 60.0 {
            assert!((j0(x) - jn_quad(0.0, x)).abs() < 5e-15, "j0({x})");
            assert!((j1(x) - jn_quad(1.0, x)).abs() < 5e-15, "j1({x})");
            x += 0.173;
        }
    }
}

//! The two transcendental functions of the right-hand side, inlined: the
//! inflow angle `atan` of Eq. 6 and the rivulet forcing `sin(theta0 + theta)`
//! of Eq. 3. Each is evaluated 2N times per right-hand side; as calls into
//! libm they were a third of a bare-cable run (measured, issue 11). Both are
//! accurate to round-off, so the model is unchanged:
//!
//! - [`atan`]: the range reduction and rational approximation of Cephes
//!   (S. L. Moshier, *Methods and Programs for Mathematical Functions*, 1989,
//!   `atan.c`). Error at most 2 ulp of the result (tested against libm on a
//!   dense grid and on random arguments over 16 decades).
//! - [`sin_shifted`]: `sin(a + t) = sin a cos t + cos a sin t` with the
//!   Taylor polynomials of `sin t` and `cos t` for `|t| <= 1` (truncation
//!   below `1 / 19! = 8.2e-18` and `1 / 20! = 4.1e-19`), libm beyond (the
//!   rivulet's angle passes 0.5 rad in a galloping cable, rarely 1 rad).
//!   Error at most 4e-16 absolute (tested).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// `tan(3 pi / 8)`.
const TAN_3PI_8: f64 = 2.414_213_562_373_095;
/// Where Cephes switches from the direct to the `pi/4`-shifted argument.
const SHIFT_AT: f64 = 0.66;
/// The low part of `pi / 2` (`pi/2 - FRAC_PI_2` in double-double).
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
/// Cephes' `atan` numerator and denominator in `z = t^2` (highest power first;
/// the denominator is monic).
const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];
const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// `atan(x)` \[rad\], to 2 ulp; NaN for NaN, `+-pi/2` at `+-inf`. The three
/// ranges are chosen by selects rather than branches (one division more
/// where the argument needs no reduction), so that loops over it vectorise.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    let big = a > TAN_3PI_8;
    let mid = a > SHIFT_AT;
    let pick = |b: f64, m: f64, small: f64| {
        if big {
            b
        } else if mid {
            m
        } else {
            small
        }
    };
    // t = -1/a, (a - 1)/(a + 1) or a (a / 1 is exact).
    let t = pick(-1.0, a - 1.0, a) / pick(a, a + 1.0, 1.0);
    let (base, lo) = (
        pick(FRAC_PI_2, FRAC_PI_4, 0.0),
        pick(PI_2_LO, 0.5 * PI_2_LO, 0.0),
    );
    let z = t * t;
    let p = (((ATAN_P[0] * z + ATAN_P[1]) * z + ATAN_P[2]) * z + ATAN_P[3]) * z + ATAN_P[4];
    let q = ((((z + ATAN_Q[0]) * z + ATAN_Q[1]) * z + ATAN_Q[2]) * z + ATAN_Q[3]) * z + ATAN_Q[4];
    let r = base + ((t * (z * p / q) + t) + lo);
    r.copysign(x)
}

/// Where [`sin_shifted`] leaves its polynomials for libm.
const SMALL_ANGLE: f64 = 1.0;
/// `(-1)^k / (2k+1)!`, `k = 0..8` (sine) and `(-1)^k / (2k)!`, `k = 0..9` (cosine).
const SIN_C: [f64; 9] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
const COS_C: [f64; 10] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];

/// `sum_k c[k] z^k` by Horner's rule.
#[inline(always)]
fn horner<const K: usize>(c: &[f64; K], z: f64) -> f64 {
    let mut acc = c[K - 1];
    for k in (0..K - 1).rev() {
        acc = acc * z + c[k];
    }
    acc
}

/// `sin(a + t)` from `sin a`, `cos a` (precomputed for a fixed `a`) and `t`:
/// polynomials for `|t| <= 1`, libm (`(a + t).sin()`, `a` given) beyond.
/// To 4e-16 absolute.
#[inline]
pub fn sin_shifted(a: f64, sin_a: f64, cos_a: f64, t: f64) -> f64 {
    if in_polynomial_range(t) {
        sin_shifted_poly(sin_a, cos_a, t)
    } else {
        (a + t).sin()
    }
}

/// Whether [`sin_shifted_poly`] is accurate at `t` (`|t| <= 1`; false for NaN).
#[inline(always)]
pub fn in_polynomial_range(t: f64) -> bool {
    t.abs() <= SMALL_ANGLE
}

/// [`sin_shifted`]'s polynomial branch, without the branch (so that loops over
/// it vectorise); only accurate where [`in_polynomial_range`] holds.
#[inline(always)]
pub fn sin_shifted_poly(sin_a: f64, cos_a: f64, t: f64) -> f64 {
    let z = t * t;
    let s = t * horner(&SIN_C, z);
    let c = horner(&COS_C, z);
    sin_a * c + cos_a * s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random sequence in [0, 1) (no test dependency).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn atan_within_two_ulp_of_libm() {
        let check = |x: f64| {
            let (a, b) = (atan(x), x.atan());
            let ulp = f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
            assert!(
                (a - b).abs() <= 2.0 * ulp,
                "atan({x:e}) = {a:e}, libm {b:e}"
            );
        };
        // Dense on [-5, 5] (all three branches and both switch points).
        for i in 0..=200_000 {
            check(-5.0 + i as f64 * 5e-5);
        }
        for x in [
            SHIFT_AT,
            SHIFT_AT.next_up(),
            TAN_3PI_8,
            TAN_3PI_8.next_up(),
            0.0,
            -0.0,
        ] {
            check(x);
            check(-x);
        }
        // Random magnitudes over 1e-8 .. 1e8, both signs.
        let mut s = 7u64;
        for _ in 0..200_000 {
            let x = 10f64.powf(-8.0 + 16.0 * lcg(&mut s));
            check(if lcg(&mut s) < 0.5 { -x } else { x });
        }
        assert_eq!(atan(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
        assert!(atan(-0.0).is_sign_negative());
    }

    /// Against libm's `sin(a) cos(t) + cos(a) sin(t)` (the same identity, so
    /// the bound is the polynomials' own error) and against libm's `sin` of
    /// the rounded sum `a + t`, which itself carries up to half an ulp of
    /// `a + t` (4.4e-16 at `|a + t| < 4`).
    #[test]
    fn sin_shifted_within_4e_16_of_libm() {
        let mut s = 11u64;
        let mut worst: f64 = 0.0;
        for _ in 0..400_000 {
            let a = std::f64::consts::PI * (2.0 * lcg(&mut s) - 1.0);
            // Mostly the polynomial range, some beyond it.
            let t = 1.3 * (2.0 * lcg(&mut s) - 1.0);
            let (sa, ca) = a.sin_cos();
            let f = sin_shifted(a, sa, ca, t);
            if in_polynomial_range(t) {
                let same_identity = sa * t.cos() + ca * t.sin();
                worst = worst.max((f - same_identity).abs());
                assert!(
                    (f - same_identity).abs() <= 4e-16,
                    "a {a} t {t}: {f:e} {same_identity:e}"
                );
            }
            let sum = a + t;
            let allowance = 0.5 * f64::EPSILON * sum.abs();
            assert!((f - sum.sin()).abs() <= 4e-16 + allowance, "a {a} t {t}");
        }
        assert!(worst > 0.0, "the polynomial branch was exercised");
        for t in [1.0, -1.0, 1f64.next_up(), 0.5, 0.0] {
            let a = 1.15f64;
            let (sa, ca) = a.sin_cos();
            assert!((sin_shifted(a, sa, ca, t) - (a + t).sin()).abs() <= 4e-16);
        }
        assert!(sin_shifted(1.0, 1f64.sin(), 1f64.cos(), f64::NAN).is_nan());
        assert!(!in_polynomial_range(f64::NAN));
    }
}

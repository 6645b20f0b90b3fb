//! `(sin x, cos x)` inline, without a call into libm, for the joint angles of the kinematics.
//!
//! # Equations
//!
//! Argument reduction (Cody and Waite, *Software Manual for the Elementary Functions*, 1980,
//! ch. 8): `k = round(x · 2/π)`, `r = x − k π/2 ∈ [−π/4, π/4]`, with `π/2 = P1 + P2` split so
//! that `P1` has 33 significant bits: `k P1` is exact for `|k| < 2²⁰`, and `x − k P1` is
//! exact (Sterbenz), so `r` carries only the rounding of its last subtraction and the
//! 3.5·10⁻²⁷ left out of `P1 + P2`. `k` is rounded to the nearest integer by adding and
//! subtracting `1.5 · 2⁵²`, whose last mantissa bits are then `k mod 4`.
//!
//! On `|r| ≤ π/4` the Taylor series, truncated after the `r¹⁷` and `r¹⁶` terms (remainders
//! below `(π/4)¹⁹/19! < 10⁻¹⁹` and `(π/4)¹⁸/18! < 3·10⁻¹⁸`), evaluated by Horner's rule in
//! `z = r²` for both at once (two lanes of the same operations):
//!
//! ```text
//! sin r = r + r z (−1/3! + z (1/5! − … + z/17!))
//! cos r = 1 + z (−1/2! + z (1/4! − … + z/16!))
//! ```
//!
//! and the quadrant `k mod 4` maps `(sin r, cos r)` to `(sin x, cos x)`: `(s, c)`, `(c, −s)`,
//! `(−s, −c)`, `(−c, s)`.
//!
//! Accuracy: within 1.2·10⁻¹⁶ (absolute) of glibc's `sincos` (checked on 225 000 points up
//! to |x| = 10⁴ and around the multiples of π/4); the error is absolute, not relative: near a
//! zero of sin or cos the result has an absolute error of about 10⁻²⁶ |k|. Beyond
//! `|x| = 10⁵`, and for NaN or ±∞, the standard library's `sin_cos` answers.
//!
//! [`sin_cos_lanes`] evaluates a whole array of angles (the joint coordinates before a
//! kinematics pass) [`LANES`] at a time with the same operations lane by lane, so that the
//! compiler runs them in SIMD registers; its results are the bits of [`sin_cos`].

/// `π/2` to 33 significant bits.
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// `π/2 − P1`, rounded.
const P2: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
/// `1.5 · 2⁵²`: `y + SHIFT − SHIFT` rounds `y` to the nearest integer for `|y| < 2⁵¹`.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// Beyond this the reduction above loses exactness (`|k| ≥ 2²⁰` from about 1.6·10⁶).
const LIMIT: f64 = 1.0e5;
/// `(−1)ⁿ/(2n+1)!` for n = 1…8 (sin) and `(−1)ⁿ/(2n)!` for n = 1…8 (cos), lowest first.
const SIN: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
const COS: [f64; 8] = [
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `(sin x, cos x)` (see the [module docs](self)).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= LIMIT { reduced(x) } else { far(x) }
}

#[inline(always)]
fn reduced(x: f64) -> (f64, f64) {
    let ([s], [c]) = reduced_lanes([x]);
    (s, c)
}

/// Angles at a time in [`sin_cos_lanes`] (four doubles: one AVX register, two SSE2 ones).
const LANES: usize = 4;

/// [`reduced`] on `N` angles, every step lane by lane (the same operations, the same bits).
#[inline(always)]
fn reduced_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let t = x.map(|x| x * std::f64::consts::FRAC_2_PI + SHIFT);
    let mut r = [0.0; N];
    for ((r, x), t) in r.iter_mut().zip(&x).zip(&t) {
        let k = t - SHIFT;
        *r = (x - k * P1) - k * P2;
    }
    let z = r.map(|r| r * r);
    let (mut ps, mut pc) = ([SIN[7]; N], [COS[7]; N]);
    for i in (0..7).rev() {
        for ((ps, pc), z) in ps.iter_mut().zip(pc.iter_mut()).zip(&z) {
            *ps = *ps * z + SIN[i];
            *pc = *pc * z + COS[i];
        }
    }
    let (mut s, mut c) = ([0.0; N], [0.0; N]);
    for k in 0..N {
        let (sk, ck) = (r[k] + (r[k] * z[k]) * ps[k], 1.0 + z[k] * pc[k]);
        // odd quadrants swap the two; sin changes sign in quadrants 2, 3 and cos in 1, 2
        let quadrant = t[k].to_bits();
        let (sb, cb) = (sk.to_bits(), ck.to_bits());
        let swap = (sb ^ cb) & 0u64.wrapping_sub(quadrant & 1);
        let sign_sin = (quadrant & 2) << 62;
        let sign_cos = (quadrant.wrapping_add(1) & 2) << 62;
        s[k] = f64::from_bits(sb ^ swap ^ sign_sin);
        c[k] = f64::from_bits(cb ^ swap ^ sign_cos);
    }
    (s, c)
}

/// `sin[i], cos[i] = sin_cos(x[i])` for every `i` (the shortest of the three lengths),
/// [`LANES`] angles at a time: the same bits as [`sin_cos`] one by one.
#[inline]
pub(crate) fn sin_cos_lanes(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    let n = x.len().min(sin.len()).min(cos.len());
    let (x, sin, cos) = (&x[..n], &mut sin[..n], &mut cos[..n]);
    let mut xs = x.chunks_exact(LANES);
    let mut ss = sin.chunks_exact_mut(LANES);
    let mut cs = cos.chunks_exact_mut(LANES);
    for ((x, s), c) in (&mut xs).zip(&mut ss).zip(&mut cs) {
        let mut lanes = [0.0; LANES];
        lanes.copy_from_slice(x);
        if lanes.iter().all(|x| x.abs() <= LIMIT) {
            let (sv, cv) = reduced_lanes(lanes);
            s.copy_from_slice(&sv);
            c.copy_from_slice(&cv);
        } else {
            one_by_one(x, s, c);
        }
    }
    one_by_one(xs.remainder(), ss.into_remainder(), cs.into_remainder());
}

#[inline(always)]
fn one_by_one(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    for ((x, s), c) in x.iter().zip(sin).zip(cos) {
        (*s, *c) = sin_cos(*x);
    }
}

#[cold]
#[inline(never)]
fn far(x: f64) -> (f64, f64) {
    x.sin_cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within 1.2e-16 of the standard library (glibc's sincos on Linux) on a grid of points,
    /// both signs, the multiples of π/4 and their neighbours, tiny and far arguments.
    #[test]
    fn matches_the_standard_library() {
        let mut xs: Vec<f64> = (0..200_001)
            .map(|i| -7.0 + 14.0 * i as f64 / 200_000.0)
            .collect();
        xs.extend((0..20_001).map(|i| -1.0e4 + i as f64));
        for k in -400..=400 {
            let b = k as f64 * std::f64::consts::FRAC_PI_4;
            xs.extend([
                b,
                b + 1e-12,
                b - 1e-12,
                b + 1e-9,
                b - 1e-9,
                b.next_up(),
                b.next_down(),
            ]);
        }
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            5e-324,
            1e-8,
            0.5 * LIMIT,
            LIMIT,
            2.0 * LIMIT,
            1e300,
        ]);
        for x in xs {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 1.2e-16 && (c - c0).abs() <= 1.2e-16,
                "{x}: {s} {c} vs {s0} {c0}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert!(sin_cos(f64::INFINITY).0.is_nan());
        // the lanes: the bits of the one-by-one form, every length (remainders included),
        // far and non-finite angles mixed in
        let mut mixed: Vec<f64> = (0..41).map(|i| -20.0 + 0.97 * i as f64).collect();
        mixed[5] = 2.0 * LIMIT;
        mixed[13] = f64::NAN;
        mixed[22] = -1e300;
        for n in 0..mixed.len() {
            let (mut sv, mut cv) = (vec![0.0; n], vec![0.0; n]);
            sin_cos_lanes(&mixed[..n], &mut sv, &mut cv);
            for i in 0..n {
                let (s, c) = sin_cos(mixed[i]);
                assert_eq!(
                    (sv[i].to_bits(), cv[i].to_bits()),
                    (s.to_bits(), c.to_bits()),
                    "{n} {i}"
                );
            }
        }
        // the constants: P1 + P2 is π/2, and P1's last 20 bits are zero
        assert_eq!(P1 + P2, std::f64::consts::FRAC_PI_2);
        assert_eq!(P1.to_bits() & 0xF_FFFF, 0);
    }
}

//! Linear-algebra aliases and the few scalar helpers every module shares.
//!
//! All quantities are SI (m, rad, kg, s, N, N·m). Aliases are nalgebra types.

/// A 3-vector (positions, axes, angular or linear velocities).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3 x 3 matrix (rotations, inertia tensors).
pub type Mat3 = nalgebra::Matrix3<f64>;
/// A 4 x 4 matrix (homogeneous transforms, for output only).
pub type Mat4 = nalgebra::Matrix4<f64>;
/// A 6-vector.
pub type Vec6 = nalgebra::Vector6<f64>;
/// A dynamically sized vector (joint-space quantities).
pub type DVec = nalgebra::DVector<f64>;
/// A dynamically sized matrix (Jacobians, mass matrices).
pub type DMat = nalgebra::DMatrix<f64>;

/// The skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `(sin x, cos x)`, exact at the multiples of 90 degrees, inline.
///
/// `cos(FRAC_PI_2)` is `6.1e-17` in floating point; a D-H twist of 90 deg or a
/// joint at 90 deg would then leave that noise in every pose (the report's
/// `1.5e-14` terms). When `x` is bit-for-bit one of `k * FRAC_PI_2` for
/// `k = -4..=4` (which is what `"90 deg"`, `"180 deg"`, `"-270 deg"` and the
/// literal `FRAC_PI_2` parse to), the exact values 0 and +-1 are returned.
///
/// Every other `|x| < 2^20` is reduced to `r = x - k pi/2`, `|r| <= pi/4`,
/// with a two-part `pi/2` (Cody & Waite 1980: the high part has 33
/// significant bits, so `k * PIO2_HI` is exact for `|k| < 2^20`), and `sin r`,
/// `cos r` are their Taylor series to degree 15 and 16 (truncation below
/// 7e-17 on `|r| <= pi/4`), in Horner form; the quadrant `k mod 4` picks the
/// signs. Within 4.5e-16 of `f64::sin_cos` (tested on 4 x 10^5 arguments). Larger
/// arguments, infinities and NaN go to `f64::sin_cos`. Inline because the
/// library call and the register spills around it cost more than a joint's
/// whole transform in the kernels.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !sin_cos_reduces(x) {
        return x.sin_cos();
    }
    let k = quadrant_of(x);
    let (sr, cr) = sin_cos_reduced(x, k);
    sin_cos_placed(x, k, sr, cr)
}

/// [`sin_cos`] without a branch on the quadrant, bit for bit the same values:
/// the reduced pair is picked by index and its signs set by multiplying with
/// `+-1` (exact). For a loop of independent angles (CRBA's first pass), where
/// a branch per angle on random states would mispredict about three times
/// in four; in the recursions the branch is cheaper.
#[inline(always)]
pub(crate) fn sin_cos_unbranched(x: f64) -> (f64, f64) {
    if !sin_cos_reduces(x) {
        return x.sin_cos();
    }
    let k = quadrant_of(x);
    let (sr, cr) = sin_cos_reduced(x, k);
    let quadrant = (k as i64) & 3;
    if k.abs() <= 4.0 && x == k * std::f64::consts::FRAC_PI_2 {
        return sin_cos_placed(x, k, sr, cr);
    }
    // (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) by quadrant
    const SIGNS: [(f64, f64); 4] = [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)];
    let swap = (quadrant & 1) as usize;
    let pair = [sr, cr];
    let (ss, sc) = SIGNS[quadrant as usize];
    (pair[swap] * ss, pair[swap ^ 1] * sc)
}

/// [`sin_cos`] of `L` arguments at once, bit for bit the same values: the
/// reduction and the polynomials run as one loop over the lanes (packed
/// instructions), the rest lane by lane. For the batch kernels.
#[inline(always)]
pub(crate) fn sin_cos_lanes<const L: usize>(x: [f64; L]) -> ([f64; L], [f64; L]) {
    let k = x.map(quadrant_of);
    let (mut sr, mut cr) = ([0.0; L], [0.0; L]);
    for l in 0..L {
        (sr[l], cr[l]) = sin_cos_reduced(x[l], k[l]);
    }
    // placed by quadrant without a branch: the low bits of the shifted
    // `x 2/pi` are k mod 4; (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr)
    let (mut s, mut c) = ([0.0; L], [0.0; L]);
    for l in 0..L {
        const SHIFT: f64 = 6_755_399_441_055_744.0;
        let quadrant = (x[l] * std::f64::consts::FRAC_2_PI + SHIFT).to_bits() & 3;
        let swap = quadrant & 1 == 1;
        let (a, b) = if swap { (cr[l], sr[l]) } else { (sr[l], cr[l]) };
        let sign_s = if quadrant & 2 != 0 { -1.0 } else { 1.0 };
        let sign_c = if (quadrant + 1) & 2 != 0 { -1.0 } else { 1.0 };
        s[l] = a * sign_s;
        c[l] = b * sign_c;
    }
    // the rare lanes: exact multiples of 90 degrees, and beyond the reduction
    for l in 0..L {
        let exact = k[l].abs() <= 4.0 && x[l] == k[l] * std::f64::consts::FRAC_PI_2;
        if exact || !sin_cos_reduces(x[l]) {
            (s[l], c[l]) = sin_cos(x[l]);
        }
    }
    (s, c)
}

/// `|x| < 2^20` (false for NaN): the range of [`sin_cos`]'s own reduction.
#[inline(always)]
fn sin_cos_reduces(x: f64) -> bool {
    x.abs() < 1_048_576.0
}

/// `k = round(x / (pi/2))`, by adding and subtracting 1.5 * 2^52 (exact for
/// |x / (pi/2)| < 2^51): x86-64 without SSE4.1 has no rounding instruction
/// and `f64::round` is a call.
#[inline(always)]
fn quadrant_of(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    (x * std::f64::consts::FRAC_2_PI + SHIFT) - SHIFT
}

/// `(sin r, cos r)` of `r = x - k pi/2` (Cody–Waite, Taylor polynomials).
#[inline(always)]
fn sin_cos_reduced(x: f64, k: f64) -> (f64, f64) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_6; // pi/2 to 33 bits
    const PIO2_LO: f64 = 6.077_100_506_506_192e-11; // pi/2 - PIO2_HI
    // 1 / n! with alternating signs: odd terms (sin / r) and even terms (cos)
    const S: [f64; 7] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    const C: [f64; 8] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let z = r * r;
    let ps = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * (S[5] + z * S[6])))));
    let pc = C[0]
        + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * (C[5] + z * (C[6] + z * C[7]))))));
    (r + r * z * ps, 1.0 + z * pc)
}

/// The exact values at `x = k pi/2` (`|k| <= 4`), else `(sin r, cos r)`
/// moved to quadrant `k mod 4`. Needs `|k| < 2^20` (the cast is exact).
#[inline(always)]
fn sin_cos_placed(x: f64, k: f64, sr: f64, cr: f64) -> (f64, f64) {
    let quadrant = (k as i64) & 3;
    if k.abs() <= 4.0 && x == k * std::f64::consts::FRAC_PI_2 {
        return match quadrant {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        };
    }
    match quadrant {
        0 => (sr, cr),
        1 => (cr, -sr),
        2 => (-sr, -cr),
        _ => (-cr, sr),
    }
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut y = x.rem_euclid(TAU);
    if y > PI {
        y -= TAU;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn sin_cos_is_exact_at_quadrants_and_ordinary_elsewhere() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(FRAC_PI_2), (1.0, 0.0));
        assert_eq!(sin_cos(PI), (0.0, -1.0));
        assert_eq!(sin_cos(-FRAC_PI_2), (-1.0, 0.0));
        assert_eq!(sin_cos(1.5 * PI), (-1.0, 0.0));
        assert_eq!(sin_cos(90.0 / 180.0 * PI), (1.0, 0.0));
        for x in [0.3, FRAC_PI_2 + 1e-12, -2.9, 1e5 + 0.5, 3e6, -0.0] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 4.5e-16 && (c - c0).abs() <= 4.5e-16,
                "{x}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn sin_cos_lanes_equal_sin_cos_bit_for_bit() {
        let xs = [
            0.3,
            -0.0,
            FRAC_PI_2,
            PI,
            -2.9,
            1e5 + 0.5,
            3e6,
            f64::NAN,
            7.1,
            -1e-300,
            f64::INFINITY,
            2.0 * PI,
        ];
        let sweep: Vec<f64> = (0..40_000).map(|i| -60.0 + i as f64 * 0.003_001).collect();
        for w in xs.chunks(4).chain(sweep.chunks(4)) {
            let x = [w[0], w[1], w[2], w[3]];
            let (s, c) = sin_cos_lanes(x);
            for l in 0..4 {
                let (s0, c0) = sin_cos(x[l]);
                assert_eq!(
                    (s[l].to_bits(), c[l].to_bits()),
                    (s0.to_bits(), c0.to_bits())
                );
            }
        }
    }

    #[test]
    fn unbranched_sin_cos_equals_sin_cos_bit_for_bit() {
        let mut x = -40.0;
        let specials = [-0.0, 0.0, FRAC_PI_2, -PI, 2.0 * PI, 1e6, 3e6, f64::NAN];
        let check = |x: f64| {
            let (s, c) = sin_cos_unbranched(x);
            let (s0, c0) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (s0.to_bits(), c0.to_bits()),
                "{x}"
            );
        };
        for v in specials {
            check(v);
        }
        while x < 40.0 {
            check(x);
            x += 0.000_731;
        }
    }

    #[test]
    fn inline_sin_cos_matches_the_library() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.37e-4 + 1e-9 * (i % 7) as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst < 4.5e-16, "{worst:e}");
        for x in [0.0, -0.0, 1e-300, 1e6, -3e7, std::f64::consts::PI] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() < 1e-15 * x.abs().max(1.0)
                    && (c - c0).abs() < 1e-15 * x.abs().max(1.0)
            );
        }
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_angle(-0.5 - 2.0 * PI) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vec3::new(1.0, -2.0, 0.5);
        let b = Vec3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}

//! The slip angle's arctangent, evaluated at every wheel of every model
//! evaluation: the method and constants of fdlibm's `s_atan.c` (error below
//! one unit in the last place), inlined, for a positive denominator. The
//! platform's `atan2` gives the same to within that unit and takes three to
//! four times the instructions.
//!
//! Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//! Developed at SunPro, a Sun Microsystems, Inc. business.
//! Permission to use, copy, modify, and distribute this
//! software is freely granted, provided that this notice
//! is preserved.

// The constants bit for bit as fdlibm gives them in hexadecimal.

/// `atan` of 0.5, 1, 1.5 and ∞: leading parts.
const ATAN_HI: [f64; 4] = [
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3FEF_730B_D281_F69B),
    f64::from_bits(0x3FF9_21FB_5444_2D18),
];

/// The same: trailing parts.
const ATAN_LO: [f64; 4] = [
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
    f64::from_bits(0x3C81_A626_3314_5C07),
    f64::from_bits(0x3C70_0788_7AF0_CBBD),
    f64::from_bits(0x3C91_A626_3314_5C07),
];

/// Odd polynomial of `atan` on `[−7/16, 7/16]`.
const COEFFICIENTS: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];

/// `atan2(y, x)` for `x > 0` (as `atan(|y/x|)` with the sign of `y`,
/// as fdlibm's `e_atan2.c` does there).
#[inline]
pub(crate) fn atan2_right(y: f64, x: f64) -> f64 {
    debug_assert!(x > 0.0);
    atan(y / x)
}

/// Arctangent (fdlibm's `s_atan.c`).
#[inline]
fn atan(x: f64) -> f64 {
    let a = x.abs();
    if a.is_nan() {
        return x;
    }
    // Beyond 2^66 the result is π/2 to the last place; below 2^-27, x.
    if a >= f64::from_bits(0x4410_0000_0000_0000) {
        return (ATAN_HI[3] + ATAN_LO[3]).copysign(x);
    }
    if a < f64::from_bits(0x3E40_0000_0000_0000) {
        return x;
    }
    let (t, id) = if a < 0.4375 {
        (x, None)
    } else if a < 0.6875 {
        ((2.0 * a - 1.0) / (2.0 + a), Some(0))
    } else if a < 1.1875 {
        ((a - 1.0) / (a + 1.0), Some(1))
    } else if a < 2.4375 {
        ((a - 1.5) / (1.0 + 1.5 * a), Some(2))
    } else {
        (-1.0 / a, Some(3))
    };
    let c = &COEFFICIENTS;
    let z = t * t;
    let w = z * z;
    let s1 = z * (c[0] + w * (c[2] + w * (c[4] + w * (c[6] + w * (c[8] + w * c[10])))));
    let s2 = w * (c[1] + w * (c[3] + w * (c[5] + w * (c[7] + w * c[9]))));
    match id {
        None => t - t * (s1 + s2),
        Some(k) => (ATAN_HI[k] - (t * (s1 + s2) - ATAN_LO[k] - t)).copysign(x),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |x: f64| {
            let b = x.to_bits() as i64;
            if b < 0 {
                i64::MIN - b
            } else {
                b
            }
        };
        key(a).abs_diff(key(b))
    }

    #[test]
    fn within_one_unit_of_the_platform_atan2() {
        // Every branch of the reduction, both signs, slip angles of a few
        // degrees to near 90°, and the extremes.
        let mut worst = 0;
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for i in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let e = (state % 4000) as f64 / 100.0 - 30.0;
            let y = if i % 2 == 0 { 2f64.powf(e) } else { -(2f64.powf(e)) };
            let x = 0.1 + (state >> 40) as f64 / (1u64 << 24) as f64 * 20.0;
            let (a, b) = (atan2_right(y, x), y.atan2(x));
            worst = worst.max(ulps(a, b));
        }
        assert!(worst <= 1, "{worst} ulps");
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (1e300, 1e-300),
            (-1e300, 1e-300),
            (1e-320, 1.0),
        ] {
            assert!(ulps(atan2_right(y, x), f64::atan2(y, x)) <= 1, "{y} {x}");
            assert_eq!(
                atan2_right(y, x).is_sign_negative(),
                f64::atan2(y, x).is_sign_negative()
            );
        }
        assert!(atan2_right(f64::NAN, 1.0).is_nan());
    }
}

//! Number formatting for the text outputs.

/// A number with `digits` decimals; `—` for non-finite values.
pub fn f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "—".to_string()
    }
}

/// A number with at least `digits` significant digits and no exponent: as
/// many decimals as a small value needs (a miniature's 0.2805 kg, 1.27 N,
/// 0.0034 kg·m²), none for a large one (4720 kg); `—` for non-finite values.
pub fn sig(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "—".to_string();
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let magnitude = v.abs().log10().floor() as i64;
    // At most 9 decimals: below that a value is 0 for every purpose here.
    let decimals = (digits as i64 - 1 - magnitude).clamp(0, 9) as usize;
    f(v, decimals)
}

/// An optional number, `—` when absent.
pub fn fo(v: Option<f64>, digits: usize) -> String {
    v.map(|v| f(v, digits)).unwrap_or_else(|| "—".to_string())
}

/// `[x, y, z]` with `digits` decimals.
pub fn vec3(v: &[f64; 3], digits: usize) -> String {
    format!("[{}, {}, {}]", f(v[0], digits), f(v[1], digits), f(v[2], digits))
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn small_values_keep_their_significant_digits() {
        assert_eq!(sig(4720.0, 3), "4720");
        assert_eq!(sig(19722.4, 3), "19722");
        assert_eq!(sig(0.2805, 3), "0.281");
        assert_eq!(sig(1.2729, 3), "1.27");
        assert_eq!(sig(0.008426, 3), "0.00843");
        assert_eq!(sig(-12.345, 3), "-12.3");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(f64::NAN, 3), "—");
        assert_eq!(sig(1e-12, 3), "0.000000000");
    }
}

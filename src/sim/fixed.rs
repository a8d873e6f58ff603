//! Fast, exact fixed-point formatting for the flight log (std's `{:.6}` costs microseconds a
//! row). Rounds half away from zero; never prints a negative zero.

/// Appends `x` with `decimals` digits after the point (at most 9).
pub fn push_fixed(out: &mut String, x: f64, decimals: u32) {
    let scale = 10u64.pow(decimals.min(9));
    let scaled = (x * scale as f64).round();
    if !scaled.is_finite() || scaled.abs() >= 9.0e18 {
        out.push_str(&x.to_string());
        return;
    }
    let n = scaled as i64;
    if n < 0 {
        out.push('-');
    }
    let n = n.unsigned_abs();
    let mut digits = itoa::Buffer::new();
    out.push_str(digits.format(n / scale));
    if decimals > 0 {
        out.push('.');
        let frac = digits.format(n % scale);
        for _ in frac.len()..decimals as usize {
            out.push('0');
        }
        out.push_str(frac);
    }
}

#[cfg(test)]
mod tests {
    use super::push_fixed;

    fn f(x: f64, d: u32) -> String {
        let mut s = String::new();
        push_fixed(&mut s, x, d);
        s
    }

    #[test]
    fn matches_std_formatting() {
        for &x in &[
            0.0,
            1.5,
            -2.25,
            123.456789,
            -0.0004,
            31.998648,
            1e6 + 0.1234567,
        ] {
            for d in [0, 3, 4, 6] {
                let want = format!("{:.*}", d as usize, x);
                let want = if want
                    .trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    want.trim_start_matches('-').to_string()
                } else {
                    want
                };
                assert_eq!(f(x, d), want, "{x} with {d} decimals");
            }
        }
        assert_eq!(f(f64::NAN, 3), "NaN");
    }
}

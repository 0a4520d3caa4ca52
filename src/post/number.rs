//! Numbers in result files, fast: the shortest digits that read back to the same bits (the
//! Schubfach algorithm of the `zmij` crate, several times faster than `std::fmt` for `f64`),
//! laid out exactly as [`super::fmt_f64`] has always written them (`{}` for
//! 1e-4 ≤ |v| < 1e15, `{:e}` otherwise, `0` for ±0), so result files do not change by a byte.
//! Both algorithms give the shortest round-trip digits, and of several such, the nearest to the
//! exact value; the test below checks the layout against `std::fmt` on random bit patterns.

use std::fmt::Write;

/// Appends `v` to `out` as [`super::fmt_f64`] writes it, without allocating.
pub fn push_f64(out: &mut String, v: f64) {
    if v == 0.0 {
        // Also for −0: a zero is a zero in a result file.
        out.push('0');
        return;
    }
    if !v.is_finite() {
        out.push_str(if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    let mut buf = zmij::Buffer::new();
    let shortest = buf.format_finite(v);
    // The digits of `shortest` without sign, point or leading zeros, and the position of the
    // decimal point: |v| = 0.d₁d₂… × 10^point.
    let (mantissa, exp) = match shortest.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (shortest, 0),
    };
    let mantissa = mantissa.trim_start_matches('-');
    let mut digits = [0u8; 32];
    let mut len = 0;
    let mut point = exp;
    let mut before_point = true;
    for b in mantissa.bytes() {
        match b {
            b'.' => before_point = false,
            b'0' if len == 0 => {
                // A leading zero: before the point it carries nothing, after it shifts the point.
                if !before_point {
                    point -= 1;
                }
            }
            b'0'..=b'9' if len < digits.len() => {
                digits[len] = b;
                len += 1;
                if before_point {
                    point += 1;
                }
            }
            _ => {}
        }
    }
    while len > 1 && digits[len - 1] == b'0' {
        len -= 1;
    }
    let digits = &digits[..len];
    // Valid UTF-8: every byte is an ASCII digit.
    fn text(d: &[u8]) -> &str {
        std::str::from_utf8(d).unwrap_or("")
    }
    if v < 0.0 {
        out.push('-');
    }
    let magnitude = v.abs();
    if (1e-4..1e15).contains(&magnitude) {
        // `{}`: positional, no exponent, no trailing zeros after the point.
        if point <= 0 {
            out.push_str("0.");
            out.extend(std::iter::repeat_n('0', (-point) as usize));
            out.push_str(text(digits));
        } else if (point as usize) < len {
            out.push_str(text(&digits[..point as usize]));
            out.push('.');
            out.push_str(text(&digits[point as usize..]));
        } else {
            out.push_str(text(digits));
            out.extend(std::iter::repeat_n('0', point as usize - len));
        }
    } else {
        // `{:e}`: d.ddd, then e and the exponent of the first digit.
        out.push_str(text(&digits[..1]));
        if len > 1 {
            out.push('.');
            out.push_str(text(&digits[1..]));
        }
        out.push('e');
        // (Writing to a String cannot fail.)
        let _ = write!(out, "{}", point - 1);
    }
}

#[cfg(test)]
mod tests {
    use super::push_f64;

    /// What `fmt_f64` wrote before this module: `std::fmt`.
    fn std_form(v: f64) -> String {
        if v == 0.0 {
            return "0".to_string();
        }
        if v.abs() >= 1e-4 && v.abs() < 1e15 {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    fn check(v: f64) {
        let mut s = String::new();
        push_f64(&mut s, v);
        assert_eq!(s, std_form(v), "bits {:#018x}", v.to_bits());
    }

    #[test]
    fn the_same_text_as_std_fmt() {
        for v in [
            1.0,
            -1.0,
            0.1,
            100.0,
            1e-4,
            9.999e-5,
            1e15,
            999999999999999.9,
            1e-7,
            1.5e20,
            -2.5e-7,
            123456.789,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.3,
            2.0 / 3.0,
            1e22,
            1e23,
            4.35,
            1e14,
            12345678901234.5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
        ] {
            check(v);
        }
        // Random bit patterns (every exponent, subnormals included) and random values of the
        // magnitudes result files hold; a fixed seed so that a failure repeats.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..200_000 {
            check(f64::from_bits(next()));
            let m = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 40) as i32 - 20;
            check(m * 10f64.powi(e));
            // Short decimals, the most common content of a model's results.
            check((next() % 100_000) as f64 / 1000.0);
        }
    }
}

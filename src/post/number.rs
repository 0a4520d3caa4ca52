//! Numbers in result files: the shortest digits that read back to the same bits, `{}` for
//! 1e-4 ≤ |v| < 1e15, `{:e}` otherwise, `0` for ±0, written in place into the text of a file
//! (no string per number, which cost as much as the digits themselves in a 22 000-number CSV).
//!
//! (`std::fmt` rounds an exact tie between two shortest candidates upwards, where the faster
//! Schubfach implementations, `zmij` and `ryu`, round it to even: 96385028347924.625 is written
//! `…924.63` by one and `…924.62` by the other. Result files keep `std::fmt`'s digits, so that
//! they do not change by a byte; the test below is the check that any faster writer must pass.)

use std::fmt::Write;

/// Appends `v` to `out` as [`super::fmt_f64`] writes it.
pub fn push_f64(out: &mut String, v: f64) {
    // (Writing to a String cannot fail.)
    if v == 0.0 {
        // Also for −0: a zero is a zero in a result file.
        out.push('0');
    } else if v.abs() >= 1e-4 && v.abs() < 1e15 {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

#[cfg(test)]
mod tests {
    use super::push_f64;

    /// What `fmt_f64` wrote before this module: a `String` of `std::fmt` per number.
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

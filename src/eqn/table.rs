//! Tables in the equations: piecewise cubic polynomials evaluated by one operation.
//!
//! A runway profile or a synthesized roughness holds thousands of points; unrolling it into
//! DAG nodes (a `select` per interval) would make every evaluation O(N). A [`PPoly`] is
//! evaluated by binary search and Horner's rule instead (`op::ppoly_eval`, the same source in
//! both back ends), and its derivative is again a `PPoly`, so symbolic Jacobians stay exact.

use super::op::ppoly_eval;

/// A piecewise polynomial of degree ≤ 3.
///
/// Invariant: `breaks` is non-empty and strictly increasing; `coefs` has `breaks.len() + 1`
/// pieces: piece 0 for x < b₀ (in d = x − b₀), piece k for [bₖ₋₁, bₖ) and the last for
/// x ≥ bₙ₋₁ (in d = x − bₖ₋₁); `period` is 0 (no wrap) or bₙ₋₁ − b₀ > 0.
#[derive(Clone, Debug, PartialEq)]
pub struct PPoly {
    pub breaks: Vec<f64>,
    pub coefs: Vec<[f64; 4]>,
    pub period: f64,
}

impl PPoly {
    pub fn eval(&self, x: f64) -> f64 {
        ppoly_eval(x, &self.breaks, &self.coefs, self.period)
    }

    /// The derivative d/dx (same breaks and period).
    pub fn derivative(&self) -> PPoly {
        let coefs = self.coefs.iter().map(|c| [c[1], 2.0 * c[2], 3.0 * c[3], 0.0]).collect();
        PPoly { breaks: self.breaks.clone(), coefs, period: self.period }
    }

    /// The C² cubic spline through (xs, ys) with zero slope at both ends, held constant
    /// beyond them (so the extension is C¹). `xs` strictly increasing, at least 2 points.
    pub fn clamped_spline(xs: &[f64], ys: &[f64]) -> PPoly {
        let n = xs.len();
        assert!(n >= 2 && ys.len() == n);
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / h[i]).collect();
        // Slopes m: m₀ = mₙ₋₁ = 0; interior rows
        // hᵢ mᵢ₋₁ + 2(hᵢ₋₁ + hᵢ) mᵢ + hᵢ₋₁ mᵢ₊₁ = 3(hᵢ δᵢ₋₁ + hᵢ₋₁ δᵢ)  (de Boor, ch. IV).
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let (mut a, mut b, mut c, mut r) = (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![0.0; k]);
            for j in 0..k {
                let i = j + 1;
                a[j] = h[i];
                b[j] = 2.0 * (h[i - 1] + h[i]);
                c[j] = h[i - 1];
                r[j] = 3.0 * (h[i] * delta[i - 1] + h[i - 1] * delta[i]);
            }
            let x = thomas(&a, &b, &c, &r);
            m[1..n - 1].copy_from_slice(&x);
        }
        let mut coefs = Vec::with_capacity(n + 1);
        coefs.push([ys[0], 0.0, 0.0, 0.0]);
        for i in 0..n - 1 {
            coefs.push(hermite(ys[i], m[i], m[i + 1], delta[i], h[i]));
        }
        coefs.push([ys[n - 1], 0.0, 0.0, 0.0]);
        PPoly { breaks: xs.to_vec(), coefs, period: 0.0 }
    }

    /// The natural C² cubic spline through (xs, ys) (zero curvature at both ends), continued
    /// linearly beyond them (so the extension is C² too). At least 2 points.
    pub fn natural_spline(xs: &[f64], ys: &[f64]) -> PPoly {
        let n = xs.len();
        assert!(n >= 2 && ys.len() == n);
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / h[i]).collect();
        // Slopes m with the natural end rows 2m₀ + m₁ = 3δ₀ and mₙ₋₂ + 2mₙ₋₁ = 3δₙ₋₂.
        let (mut a, mut b, mut c, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        b[0] = 2.0;
        c[0] = 1.0;
        r[0] = 3.0 * delta[0];
        for i in 1..n - 1 {
            a[i] = h[i];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i - 1];
            r[i] = 3.0 * (h[i] * delta[i - 1] + h[i - 1] * delta[i]);
        }
        a[n - 1] = 1.0;
        b[n - 1] = 2.0;
        r[n - 1] = 3.0 * delta[n - 2];
        let m = thomas(&a, &b, &c, &r);
        let mut coefs = Vec::with_capacity(n + 1);
        coefs.push([ys[0], m[0], 0.0, 0.0]);
        for i in 0..n - 1 {
            coefs.push(hermite(ys[i], m[i], m[i + 1], delta[i], h[i]));
        }
        coefs.push([ys[n - 1], m[n - 1], 0.0, 0.0]);
        PPoly { breaks: xs.to_vec(), coefs, period: 0.0 }
    }

    /// The periodic C² cubic spline through (xs, ys), repeated with period xₙ₋₁ − x₀; needs
    /// ys[0] = ys[n−1] and at least 3 points.
    pub fn periodic_spline(xs: &[f64], ys: &[f64]) -> PPoly {
        let n = xs.len();
        assert!(n >= 3 && ys.len() == n);
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / h[i]).collect();
        // Unknowns m₀ … mₙ₋₂ (mₙ₋₁ = m₀): a cyclic tridiagonal system.
        let k = n - 1;
        let (mut a, mut b, mut c, mut r) = (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![0.0; k]);
        for i in 0..k {
            let hp = h[(i + k - 1) % k];
            let dp = delta[(i + k - 1) % k];
            a[i] = h[i];
            b[i] = 2.0 * (hp + h[i]);
            c[i] = hp;
            r[i] = 3.0 * (h[i] * dp + hp * delta[i]);
        }
        let m = cyclic_thomas(&a, &b, &c, &r);
        let mut coefs = Vec::with_capacity(n + 1);
        coefs.push([0.0; 4]); // never used: x is wrapped into [x₀, xₙ₋₁)
        for i in 0..n - 1 {
            coefs.push(hermite(ys[i], m[i], m[(i + 1) % k], delta[i], h[i]));
        }
        coefs.push([ys[n - 1], m[0], 0.0, 0.0]);
        coefs[0] = coefs[1];
        PPoly { breaks: xs.to_vec(), coefs, period: xs[n - 1] - xs[0] }
    }

    /// The integral s(t) = ∫₀ᵗ v of a piecewise-linear v through (ts, vs) (ts[0] = 0), with v
    /// held at its end values outside: a piecewise quadratic, s(0) = 0.
    pub fn integral_of_linear(ts: &[f64], vs: &[f64]) -> PPoly {
        let n = ts.len();
        assert!(n >= 1 && vs.len() == n);
        let mut coefs = Vec::with_capacity(n + 1);
        coefs.push([0.0, vs[0], 0.0, 0.0]);
        let mut s = 0.0;
        for i in 0..n - 1 {
            let h = ts[i + 1] - ts[i];
            let acc = (vs[i + 1] - vs[i]) / h;
            coefs.push([s, vs[i], 0.5 * acc, 0.0]);
            s += h * (vs[i] + vs[i + 1]) * 0.5;
        }
        coefs.push([s, vs[n - 1], 0.0, 0.0]);
        PPoly { breaks: ts.to_vec(), coefs, period: 0.0 }
    }
}

/// The cubic Hermite piece with end values y₀, y₀ + hδ and end slopes m₀, m₁ on [0, h].
fn hermite(y0: f64, m0: f64, m1: f64, delta: f64, h: f64) -> [f64; 4] {
    [y0, m0, (3.0 * delta - 2.0 * m0 - m1) / h, (m0 + m1 - 2.0 * delta) / (h * h)]
}

/// Solves the tridiagonal system aᵢxᵢ₋₁ + bᵢxᵢ + cᵢxᵢ₊₁ = rᵢ (a₀, cₙ₋₁ ignored). The spline
/// systems are strictly diagonally dominant, so no pivoting is needed.
fn thomas(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut rp = vec![0.0; n];
    cp[0] = c[0] / b[0];
    rp[0] = r[0] / b[0];
    for i in 1..n {
        let den = b[i] - a[i] * cp[i - 1];
        cp[i] = c[i] / den;
        rp[i] = (r[i] - a[i] * rp[i - 1]) / den;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = rp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = rp[i] - cp[i] * x[i + 1];
    }
    x
}

/// The cyclic tridiagonal system (a₀ couples x₀ to xₙ₋₁, cₙ₋₁ couples xₙ₋₁ to x₀), by the
/// Sherman–Morrison correction of a tridiagonal solve (Press et al., Numerical Recipes §2.7).
fn cyclic_thomas(a: &[f64], b: &[f64], c: &[f64], r: &[f64]) -> Vec<f64> {
    let n = b.len();
    if n == 1 {
        return vec![r[0] / (b[0] + a[0] + c[0])];
    }
    if n == 2 {
        // [b0, a0 + c0; a1 + c1, b1]
        let (p, q, s, t) = (b[0], a[0] + c[0], a[1] + c[1], b[1]);
        let det = p * t - q * s;
        return vec![(r[0] * t - q * r[1]) / det, (p * r[1] - s * r[0]) / det];
    }
    let (alpha, beta) = (c[n - 1], a[0]);
    let gamma = -b[0];
    let mut bb = b.to_vec();
    bb[0] = b[0] - gamma;
    bb[n - 1] = b[n - 1] - alpha * beta / gamma;
    let x = thomas(a, &bb, c, r);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = alpha;
    let z = thomas(a, &bb, c, &u);
    let fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma);
    (0..n).map(|i| x[i] - fact * z[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_spline_interpolates_and_is_c1() {
        let xs = [0.0, 1.0, 2.5, 3.0, 5.0];
        let ys = [0.0, 2.0, -1.0, 0.5, 1.0];
        let p = PPoly::clamped_spline(&xs, &ys);
        for (x, y) in xs.iter().zip(&ys) {
            assert!((p.eval(*x) - y).abs() < 1e-14);
        }
        let d = p.derivative();
        let dd = d.derivative();
        for &x in &xs {
            let e = 1e-9;
            assert!((p.eval(x - e) - p.eval(x + e)).abs() < 1e-8, "C0 at {x}");
            assert!((d.eval(x - e) - d.eval(x + e)).abs() < 1e-7, "C1 at {x}");
            if x > 0.0 && x < 5.0 {
                assert!((dd.eval(x - e) - dd.eval(x + e)).abs() < 1e-6, "C2 at {x}");
            }
        }
        assert_eq!(d.eval(0.0), 0.0);
        assert!(d.eval(5.0).abs() < 1e-14);
        assert_eq!(p.eval(-3.0), 0.0);
        assert_eq!(p.eval(9.0), 1.0);
    }

    #[test]
    fn spline_of_a_sine_converges_at_fourth_order() {
        // Periodic spline of sin over one period: error O(h⁴) (de Boor, ch. V).
        let err = |n: usize| {
            let xs: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64 * std::f64::consts::TAU).collect();
            let mut ys: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
            ys[n] = ys[0];
            let p = PPoly::periodic_spline(&xs, &ys);
            (0..1000).map(|i| i as f64 * 0.0137 - 3.0).map(|x| (p.eval(x) - x.sin()).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(16), err(32));
        assert!(e1 < 2e-4 && e1 / e2 > 14.0 && e1 / e2 < 18.0, "{e1} {e2}");
    }

    #[test]
    fn natural_spline_is_c2_with_linear_ends() {
        let xs = [0.0, 0.1, 0.25, 0.4];
        let ys = [0.0, 1.0, 4.0, 12.0];
        let p = PPoly::natural_spline(&xs, &ys);
        let (d, dd) = (p.derivative(), p.derivative().derivative());
        for (x, y) in xs.iter().zip(&ys) {
            assert!((p.eval(*x) - y).abs() < 1e-13);
        }
        for &x in &xs {
            let e = 1e-9;
            assert!((d.eval(x - e) - d.eval(x + e)).abs() < 1e-6, "C1 at {x}");
            assert!((dd.eval(x - e) - dd.eval(x + e)).abs() < 1e-4, "C2 at {x}");
        }
        assert!(dd.eval(0.0).abs() < 1e-9 && dd.eval(0.4).abs() < 1e-9);
        // Linear beyond the ends with the end slopes.
        assert!((p.eval(0.5) - (12.0 + 0.1 * d.eval(0.4))).abs() < 1e-12);
        // Two points: the straight line.
        let l = PPoly::natural_spline(&[1.0, 3.0], &[2.0, 6.0]);
        assert!((l.eval(2.0) - 4.0).abs() < 1e-14 && (l.eval(5.0) - 10.0).abs() < 1e-14);
    }

    #[test]
    fn integral_of_a_speed_profile() {
        // 0 → 10 m/s in 5 s, then stop in 10 s: s = 25 m, then 25 + 50 = 75 m.
        let p = PPoly::integral_of_linear(&[0.0, 5.0, 15.0], &[0.0, 10.0, 0.0]);
        assert_eq!(p.eval(0.0), 0.0);
        assert!((p.eval(5.0) - 25.0).abs() < 1e-12);
        assert!((p.eval(15.0) - 75.0).abs() < 1e-12);
        assert!((p.eval(20.0) - 75.0).abs() < 1e-12);
        assert!((p.derivative().eval(10.0) - 5.0).abs() < 1e-12);
        assert!((p.eval(2.0) - 4.0).abs() < 1e-12);
    }
}

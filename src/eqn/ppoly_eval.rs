/// Value at `x` of a piecewise polynomial (`eqn::table::PPoly`): `breaks` b₀ < … < bₙ₋₁ split
/// the line into n + 1 pieces (x < b₀, [bₖ₋₁, bₖ), x ≥ bₙ₋₁), piece k holds the cubic
/// c₀ + c₁d + c₂d² + c₃d³ in d = x − (its left break, b₀ for the first piece). A positive
/// `period` wraps x into [b₀, b₀ + period) first. (This one source is compiled into mbdc and
/// copied into the emitted code, so both back ends compute the same bits.)
#[inline]
pub fn ppoly_eval(x: f64, breaks: &[f64], coefs: &[[f64; 4]], period: f64) -> f64 {
    let x = if period > 0.0 { breaks[0] + (x - breaks[0]).rem_euclid(period) } else { x };
    let k = breaks.partition_point(|b| *b <= x);
    let o = if k == 0 { breaks[0] } else { breaks[k - 1] };
    let d = x - o;
    let c = &coefs[k];
    c[0] + d * (c[1] + d * (c[2] + d * c[3]))
}

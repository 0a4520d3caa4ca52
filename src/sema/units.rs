//! Dimensions and units.
//!
//! A [`Dim`] is a vector of exponents over length, mass, time, temperature and plane angle.
//! Plane angle follows SI: the radian is the dimensionless unit 1, so angle exponents never
//! make two quantities incompatible (`N*m/rad` is a torque per radian and also a torque); they
//! are kept only so that results print as `rad` and `rad/s` rather than `1` and `1/s`.
//!
//! Every unit is a factor to SI and a dimension. Values are converted to SI when a literal is
//! read, so every later stage sees SI numbers only.

use std::fmt;

/// Exponents of the base dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub length: i8,
    pub mass: i8,
    pub time: i8,
    pub temperature: i8,
    /// Plane angle (display only, see the module doc).
    pub angle: i8,
}

impl Dim {
    pub const NONE: Dim = Dim { length: 0, mass: 0, time: 0, temperature: 0, angle: 0 };
    pub const LENGTH: Dim = Dim { length: 1, ..Dim::NONE };
    pub const MASS: Dim = Dim { mass: 1, ..Dim::NONE };
    pub const TIME: Dim = Dim { time: 1, ..Dim::NONE };
    pub const ANGLE: Dim = Dim { angle: 1, ..Dim::NONE };
    pub const TEMPERATURE: Dim = Dim { temperature: 1, ..Dim::NONE };
    pub const VELOCITY: Dim = Dim { length: 1, time: -1, ..Dim::NONE };
    pub const ACCELERATION: Dim = Dim { length: 1, time: -2, ..Dim::NONE };
    pub const ANGULAR_VELOCITY: Dim = Dim { angle: 1, time: -1, ..Dim::NONE };
    pub const ANGULAR_ACCELERATION: Dim = Dim { angle: 1, time: -2, ..Dim::NONE };
    pub const FORCE: Dim = Dim { length: 1, mass: 1, time: -2, ..Dim::NONE };
    pub const TORQUE: Dim = Dim { length: 2, mass: 1, time: -2, ..Dim::NONE };
    pub const ENERGY: Dim = Dim::TORQUE;
    pub const POWER: Dim = Dim { length: 2, mass: 1, time: -3, ..Dim::NONE };
    pub const INERTIA: Dim = Dim { length: 2, mass: 1, ..Dim::NONE };
    pub const MOMENTUM: Dim = Dim { length: 1, mass: 1, time: -1, ..Dim::NONE };
    pub const ANGULAR_MOMENTUM: Dim = Dim { length: 2, mass: 1, time: -1, ..Dim::NONE };
    pub const STIFFNESS: Dim = Dim { mass: 1, time: -2, ..Dim::NONE };
    pub const DAMPING: Dim = Dim { mass: 1, time: -1, ..Dim::NONE };
    pub const FREQUENCY: Dim = Dim { time: -1, ..Dim::NONE };

    /// Same physical dimension (angle exponents ignored, see the module doc).
    pub fn compatible(self, other: Dim) -> bool {
        self.length == other.length && self.mass == other.mass && self.time == other.time && self.temperature == other.temperature
    }

    /// Dimensionless (an angle counts as dimensionless).
    pub fn is_dimensionless(self) -> bool {
        self.compatible(Dim::NONE)
    }

    fn zip(self, o: Dim, f: impl Fn(i8, i8) -> Option<i8>) -> Option<Dim> {
        Some(Dim {
            length: f(self.length, o.length)?,
            mass: f(self.mass, o.mass)?,
            time: f(self.time, o.time)?,
            temperature: f(self.temperature, o.temperature)?,
            angle: f(self.angle, o.angle)?,
        })
    }

    /// Product dimension; `None` on exponent overflow.
    pub fn times(self, o: Dim) -> Option<Dim> {
        self.zip(o, |a, b| a.checked_add(b))
    }

    pub fn per(self, o: Dim) -> Option<Dim> {
        self.zip(o, |a, b| a.checked_sub(b))
    }

    pub fn powi(self, n: i32) -> Option<Dim> {
        let n: i8 = n.try_into().ok()?;
        self.zip(Dim::NONE, |a, _| a.checked_mul(n))
    }

    /// Exact root, if every exponent is divisible by `n`.
    pub fn root(self, n: i8) -> Option<Dim> {
        self.zip(Dim::NONE, |a, _| if a % n == 0 { Some(a / n) } else { None })
    }

    /// The SI unit of this dimension as mbdc prints it in result headers: `m/s^2`, `N*m`, `rad/s`.
    pub fn si_unit(self) -> String {
        const NAMED: &[(&str, Dim)] = &[
            ("N", Dim::FORCE),
            ("N*m", Dim::TORQUE),
            ("Pa", Dim { length: -1, mass: 1, time: -2, temperature: 0, angle: 0 }),
            ("W", Dim { length: 2, mass: 1, time: -3, temperature: 0, angle: 0 }),
            ("N/m", Dim::STIFFNESS),
            ("N*s/m", Dim::DAMPING),
            ("N*m*s", Dim::ANGULAR_MOMENTUM),
            ("kg*m/s", Dim::MOMENTUM),
        ];
        for (name, d) in NAMED {
            if self.compatible(*d) {
                // Angles ride along as rad factors: a torsional stiffness prints N*m/rad.
                return with_angle(name, self.angle);
            }
        }
        let parts = [("kg", self.mass), ("m", self.length), ("s", self.time), ("K", self.temperature), ("rad", self.angle)];
        let num: Vec<String> = parts.iter().filter(|p| p.1 > 0).map(|(n, e)| pow_str(n, *e)).collect();
        let den: Vec<String> = parts.iter().filter(|p| p.1 < 0).map(|(n, e)| pow_str(n, -*e)).collect();
        let num_s = if num.is_empty() { "1".to_string() } else { num.join("*") };
        if den.is_empty() {
            num_s
        } else if den.len() == 1 {
            format!("{num_s}/{}", den[0])
        } else {
            format!("{num_s}/({})", den.join("*"))
        }
    }

    /// A word for the dimension, for messages: "a length (m)".
    pub fn describe(self) -> String {
        const WORDS: &[(&str, Dim)] = &[
            ("a dimensionless number", Dim::NONE),
            ("a length", Dim::LENGTH),
            ("a mass", Dim::MASS),
            ("a time", Dim::TIME),
            ("a velocity", Dim::VELOCITY),
            ("an acceleration", Dim::ACCELERATION),
            ("a force", Dim::FORCE),
            ("a torque or energy", Dim::TORQUE),
            ("a moment of inertia", Dim::INERTIA),
            ("a stiffness", Dim::STIFFNESS),
            ("a damping coefficient", Dim::DAMPING),
            ("a frequency or rate", Dim::FREQUENCY),
            ("a temperature", Dim::TEMPERATURE),
            ("a momentum", Dim::MOMENTUM),
            ("an angular momentum", Dim::ANGULAR_MOMENTUM),
        ];
        // Per radian: a torsional spring or damper rather than a torque.
        let word = match (self.angle, self.compatible(Dim::TORQUE), self.compatible(Dim::ANGULAR_MOMENTUM)) {
            (-1, true, _) => Some("a torsional stiffness"),
            (-1, _, true) => Some("a torsional damping coefficient"),
            _ => WORDS.iter().find(|(_, d)| d.compatible(self)).map(|(w, _)| *w),
        };
        let word = match (word, self.angle != 0 && self.is_dimensionless()) {
            (_, true) if self.angle == 1 => "an angle",
            (Some(w), _) => w,
            (None, _) => "a quantity",
        };
        format!("{word} ({})", self.si_unit())
    }
}

fn with_angle(name: &str, angle: i8) -> String {
    match angle {
        0 => name.to_string(),
        a if a > 0 => format!("{name}*{}", pow_str("rad", a)),
        a => format!("{name}/{}", pow_str("rad", -a)),
    }
}

fn pow_str(n: &str, e: i8) -> String {
    if e == 1 {
        n.to_string()
    } else {
        format!("{n}^{e}")
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.si_unit())
    }
}

/// A unit: multiply a number in this unit by `factor` to get SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub factor: f64,
    pub dim: Dim,
}

/// Standard gravity, 9.80665 m/s² (CGPM 1901), the unit `g`.
pub const STANDARD_GRAVITY: f64 = 9.80665;
const POUND_FORCE: f64 = 4.4482216152605; // N, = 0.45359237 kg × 9.80665 m/s²
const FOOT: f64 = 0.3048;
const INCH: f64 = 0.0254;

/// Units that take decimal prefixes.
pub const SI_UNITS: &[&str] = &["Pa", "Hz", "rad", "bar", "N", "J", "W", "m", "s", "L"];
/// Units without prefixes.
pub const PLAIN_UNITS: &[&str] = &["kg", "t", "deg", "rpm", "rev", "lbf", "lb", "slug", "ft", "in", "kn", "psi", "min", "h", "g", "K"];
/// Decimal prefixes.
pub const PREFIXES: &[(&str, f64)] = &[("G", 1e9), ("M", 1e6), ("k", 1e3), ("c", 1e-2), ("m", 1e-3), ("u", 1e-6), ("µ", 1e-6), ("n", 1e-9)];

fn base_unit(name: &str) -> Option<Unit> {
    use std::f64::consts::PI;
    let d = |length, mass, time| Dim { length, mass, time, temperature: 0, angle: 0 };
    let u = |factor, dim| Some(Unit { factor, dim });
    match name {
        "m" => u(1.0, Dim::LENGTH),
        "s" => u(1.0, Dim::TIME),
        "N" => u(1.0, Dim::FORCE),
        "Pa" => u(1.0, d(-1, 1, -2)),
        "bar" => u(1e5, d(-1, 1, -2)),
        "J" => u(1.0, Dim::ENERGY),
        "W" => u(1.0, d(2, 1, -3)),
        "Hz" => u(1.0, Dim::FREQUENCY),
        "rad" => u(1.0, Dim::ANGLE),
        "L" => u(1e-3, d(3, 0, 0)),
        "kg" => u(1.0, Dim::MASS),
        // The tonne (Mg): the mass unit of the mm–t–s system of structural models.
        "t" => u(1000.0, Dim::MASS),
        "deg" => u(PI / 180.0, Dim::ANGLE),
        "rev" => u(2.0 * PI, Dim::ANGLE),
        "rpm" => u(2.0 * PI / 60.0, Dim::ANGULAR_VELOCITY),
        "lbf" => u(POUND_FORCE, Dim::FORCE),
        "lb" => u(0.45359237, Dim::MASS),
        "slug" => u(POUND_FORCE / FOOT, Dim::MASS),
        "ft" => u(FOOT, Dim::LENGTH),
        "in" => u(INCH, Dim::LENGTH),
        "kn" => u(1852.0 / 3600.0, Dim::VELOCITY),
        "psi" => u(POUND_FORCE / (INCH * INCH), d(-1, 1, -2)),
        "min" => u(60.0, Dim::TIME),
        "h" => u(3600.0, Dim::TIME),
        "g" => u(STANDARD_GRAVITY, Dim::ACCELERATION),
        "K" => u(1.0, Dim::TEMPERATURE),
        _ => None,
    }
}

/// Looks a unit name up, with decimal prefixes on SI units (`mm`, `kN`, `GPa`, `ms`).
pub fn lookup(name: &str) -> Option<Unit> {
    if let Some(u) = base_unit(name) {
        return Some(u);
    }
    for (p, f) in PREFIXES {
        if let Some(rest) = name.strip_prefix(p) {
            if SI_UNITS.contains(&rest) {
                let b = base_unit(rest)?;
                return Some(Unit { factor: b.factor * f, dim: b.dim });
            }
        }
    }
    None
}

/// Every unit name `lookup` accepts, for suggestions and the documentation.
pub fn all_names() -> Vec<String> {
    let mut v: Vec<String> = PLAIN_UNITS.iter().map(|s| s.to_string()).collect();
    for u in SI_UNITS {
        v.push(u.to_string());
        for (p, _) in PREFIXES {
            v.push(format!("{p}{u}"));
        }
    }
    v
}

/// Why a unit expression could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitError {
    /// Factor `index` names no unit; `suggestion` is the closest known one.
    Unknown { index: usize, suggestion: Option<String> },
    /// Exponents too large.
    Overflow,
}

/// Evaluates a product of unit powers `[(name, exponent)]`.
pub fn evaluate(factors: &[(&str, i32)]) -> Result<Unit, UnitError> {
    let mut out = Unit { factor: 1.0, dim: Dim::NONE };
    for (i, (name, exp)) in factors.iter().enumerate() {
        let Some(u) = lookup(name) else {
            return Err(UnitError::Unknown { index: i, suggestion: suggest(name) });
        };
        let d = u.dim.powi(*exp).ok_or(UnitError::Overflow)?;
        out.dim = out.dim.times(d).ok_or(UnitError::Overflow)?;
        out.factor *= u.factor.powi(*exp);
    }
    Ok(out)
}

/// A suggestion for a misspelt or run-together unit (`Nm` → `N*m`, `sec` → `s`).
pub fn suggest(name: &str) -> Option<String> {
    match name {
        "sec" | "secs" | "second" | "seconds" => return Some("s".into()),
        "meter" | "meters" | "metre" | "metres" => return Some("m".into()),
        "degree" | "degrees" => return Some("deg".into()),
        "kt" | "kts" | "knot" | "knots" => return Some("kn".into()),
        "gram" | "grams" => return Some("kg".into()),
        "lbm" => return Some("lb".into()),
        "inch" | "inches" => return Some("in".into()),
        "feet" | "foot" => return Some("ft".into()),
        "rads" => return Some("rad".into()),
        _ => {}
    }
    // Grams with a prefix (`mg`, `Mg`): mass units are kg, lb and slug.
    if name.len() >= 2 && name.ends_with('g') && PREFIXES.iter().any(|(p, _)| name[..name.len() - 1] == **p) {
        return Some("kg".into());
    }
    // Units have no plural: `kgs` → `kg`.
    if let Some(stem) = name.strip_suffix('s') {
        if lookup(stem).is_some() {
            return Some(stem.to_string());
        }
    }
    // Two units run together: `Nm` → `N*m`, `kgm` → `kg*m`.
    for split in 1..name.len() {
        if !name.is_char_boundary(split) {
            continue;
        }
        let (a, b) = name.split_at(split);
        if lookup(a).is_some() && lookup(b).is_some() {
            return Some(format!("{a}*{b}"));
        }
    }
    let names = all_names();
    crate::diag::did_you_mean(name, names.iter().map(|s| s.as_str())).map(|s| s.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u(f: &[(&str, i32)]) -> Unit {
        evaluate(f).unwrap()
    }

    #[test]
    fn conversions_to_si() {
        assert_eq!(u(&[("mm", 1)]).factor, 1e-3);
        assert!((u(&[("deg", 1)]).factor - std::f64::consts::PI / 180.0).abs() < 1e-18);
        assert!((u(&[("rpm", 1)]).factor - 0.10471975511965977).abs() < 1e-16);
        assert!((u(&[("kn", 1)]).factor - 0.5144444444444445).abs() < 1e-15);
        assert!((u(&[("lbf", 1)]).factor - 4.4482216152605).abs() < 1e-13);
        assert!((u(&[("slug", 1)]).factor - 14.593902937206364).abs() < 1e-12);
        assert!((u(&[("psi", 1)]).factor - 6894.757293168361).abs() < 1e-9);
        assert_eq!(u(&[("GPa", 1)]).factor, 1e9);
        assert_eq!(u(&[("g", 1)]).factor, 9.80665);
        assert_eq!(u(&[("ft", 1)]).factor, 0.3048);
        assert_eq!(u(&[("in", 1)]).factor, 0.0254);
        assert_eq!(u(&[("lb", 1)]).factor, 0.45359237);
        assert_eq!(u(&[("Hz", 1)]).dim, Dim::FREQUENCY);
    }

    #[test]
    fn unit_algebra() {
        let n_per_m = u(&[("N", 1), ("m", -1)]);
        assert!(n_per_m.dim.compatible(Dim::STIFFNESS));
        let kgm2 = u(&[("kg", 1), ("m", 2)]);
        assert_eq!(kgm2.dim, Dim::INERTIA);
        let acc = u(&[("m", 1), ("s", -2)]);
        assert_eq!(acc.dim, Dim::ACCELERATION);
        assert!(u(&[("lbf", 1)]).dim.compatible(u(&[("slug", 1), ("ft", 1), ("s", -2)]).dim));
        // A torque per radian is still a torque.
        assert!(u(&[("N", 1), ("m", 1), ("rad", -1)]).dim.compatible(Dim::TORQUE));
        assert!(!Dim::LENGTH.compatible(Dim::MASS));
        assert_eq!(Dim::INERTIA.root(2), Some(Dim { length: 1, mass: 0, ..Dim::NONE }).and(None).or(None));
        assert_eq!(Dim { length: 2, ..Dim::NONE }.root(2), Some(Dim::LENGTH));
    }

    #[test]
    fn printed_units() {
        assert_eq!(Dim::ACCELERATION.si_unit(), "m/s^2");
        assert_eq!(Dim::TORQUE.si_unit(), "N*m");
        assert_eq!(Dim::ANGULAR_VELOCITY.si_unit(), "rad/s");
        assert_eq!(Dim::ANGLE.si_unit(), "rad");
        assert_eq!(Dim::NONE.si_unit(), "1");
        assert_eq!(Dim::LENGTH.si_unit(), "m");
        assert_eq!(Dim::MASS.describe(), "a mass (kg)");
    }

    #[test]
    fn unknown_units_get_suggestions() {
        assert_eq!(suggest("Nm").as_deref(), Some("N*m"));
        assert_eq!(suggest("sec").as_deref(), Some("s"));
        assert!(matches!(evaluate(&[("furlong", 1)]), Err(UnitError::Unknown { index: 0, .. })));
    }

    #[test]
    fn grammar_units_are_known() {
        let g = include_str!("../../grammar/mbd.pest");
        let line = |rule: &str| g.lines().find(|l| l.starts_with(&format!("{rule} ="))).unwrap().to_string();
        for rule in ["si_unit", "plain_unit", "si_prefix"] {
            let l = line(rule);
            for tok in l.split('"').skip(1).step_by(2) {
                match rule {
                    "si_unit" => assert!(SI_UNITS.contains(&tok), "{tok}"),
                    "plain_unit" => assert!(PLAIN_UNITS.contains(&tok), "{tok}"),
                    _ => assert!(PREFIXES.iter().any(|p| p.0 == tok), "{tok}"),
                }
            }
        }
    }
}

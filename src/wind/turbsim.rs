//! TurbSim full-field binary files (`.bts`): reader and writer.
//!
//! The format (TurbSim user's guide, Jonkman 2009, NREL/TP-500-46198, appendix "Full-field
//! binary files"; InflowWind reads the same), all little-endian:
//!
//! | offset | type | field |
//! |---|---|---|
//! | 0 | i16 | ID: 7 periodic, 8 not periodic |
//! | 2 | i32 ×4 | nz, ny (grid points), n_tower (tower points), nt (time steps) |
//! | 18 | f32 ×6 | dz, dy [m], dt [s], u_hub [m/s], z_hub [m], z of the grid's bottom row [m] |
//! | 42 | f32 ×6 | Vslope, Voffset of u, v, w |
//! | 66 | i32 | n: length of the description |
//! | 70 | n bytes | description (ASCII) |
//! | 70 + n | i16 … | per time step: the grid (iz, then iy, then the component fastest), then the tower points (point, then component) |
//!
//! A sample's velocity is (i − Voffset) / Vslope [m/s], computed in single precision as TurbSim
//! and InflowWind do.

use super::TurbSimField;
use std::fmt;
use std::path::{Path, PathBuf};

/// Bytes before the description.
const HEADER: usize = 70;

/// Why a file is not a TurbSim full-field file mbdc can read.
#[derive(Clone, Debug, PartialEq)]
pub enum TurbSimError {
    /// No file at the path.
    NotFound { path: PathBuf },
    /// The file exists but cannot be read (or written).
    Io { path: PathBuf, message: String },
    /// The file ends inside the header.
    TooShort { path: PathBuf, needed: usize, found: usize },
    /// A header field is out of range: its byte offset and what is wrong.
    BadHeader { path: PathBuf, offset: usize, message: String },
    /// The samples the header announces do not fill the rest of the file.
    InconsistentSizes { path: PathBuf, offset: usize, expected: u128, found: usize, message: String },
}

impl fmt::Display for TurbSimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TurbSimError::NotFound { path } => write!(f, "wind file `{}` not found", path.display()),
            TurbSimError::Io { path, message } => write!(f, "wind file `{}`: {message}", path.display()),
            TurbSimError::TooShort { path, needed, found } => write!(
                f,
                "wind file `{}` is too short for a TurbSim full-field header: it needs {needed} bytes, the file has {found}",
                path.display()
            ),
            TurbSimError::BadHeader { path, offset, message } => {
                write!(f, "wind file `{}` is not a TurbSim full-field file: at byte {offset}, {message}", path.display())
            }
            TurbSimError::InconsistentSizes { path, offset, expected, found, message } => write!(
                f,
                "wind file `{}`: {message} need {expected} bytes of samples from byte {offset}, the file has {found}",
                path.display()
            ),
        }
    }
}

impl std::error::Error for TurbSimError {}

/// Little-endian reads at byte offsets of a buffer known to be long enough.
fn i16_at(b: &[u8], o: usize) -> i16 {
    i16::from_le_bytes([b[o], b[o + 1]])
}
fn i32_at(b: &[u8], o: usize) -> i32 {
    i32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]])
}
fn f32_at(b: &[u8], o: usize) -> f32 {
    f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]])
}

/// A header real as the decimal it was written from: the shortest decimal that reads back
/// as the same `f32` (TurbSim stores dt = 0.05 s as 0.0500000007…; its intent is 0.05).
fn decimal(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(x as f64)
}

/// Reads a TurbSim full-field binary file.
pub fn read(path: &Path) -> Result<TurbSimField, TurbSimError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => TurbSimError::NotFound { path: path.to_path_buf() },
        _ => TurbSimError::Io { path: path.to_path_buf(), message: e.to_string() },
    })?;
    parse(&bytes, path)
}

/// Parses the bytes of a TurbSim full-field file (`path` only names it in errors).
pub fn parse(b: &[u8], path: &Path) -> Result<TurbSimField, TurbSimError> {
    let path = path.to_path_buf();
    if b.len() < HEADER {
        return Err(TurbSimError::TooShort { path, needed: HEADER, found: b.len() });
    }
    let bad = |offset: usize, message: String| TurbSimError::BadHeader { path: path.clone(), offset, message };
    let id = i16_at(b, 0);
    let periodic = match id {
        7 => true,
        8 => false,
        _ => return Err(bad(0, format!("the ID is {id}, expected 7 (periodic) or 8 (not periodic)"))),
    };
    let mut counts = [0usize; 4];
    for (k, name) in ["nz (grid rows)", "ny (grid columns)", "the number of tower points", "nt (time steps)"].iter().enumerate() {
        let o = 2 + 4 * k;
        let v = i32_at(b, o);
        let min = if k == 2 { 0 } else { 1 };
        if v < min {
            return Err(bad(o, format!("{name} is {v}, expected at least {min}")));
        }
        counts[k] = v as usize;
    }
    let [nz, ny, n_tower, nt] = counts;
    let mut reals = [0.0f32; 12];
    for (k, r) in reals.iter_mut().enumerate() {
        *r = f32_at(b, 18 + 4 * k);
    }
    for (k, name) in ["dz", "dy", "dt"].iter().enumerate() {
        let v = reals[k];
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(18 + 4 * k, format!("{name} is {v}, expected a positive number")));
        }
    }
    for (k, name) in [(3, "the hub's mean speed"), (4, "the hub height"), (5, "the grid's bottom height")] {
        if !reals[k].is_finite() {
            return Err(bad(18 + 4 * k, format!("{name} is {}, expected a finite number", reals[k])));
        }
    }
    for c in 0..3 {
        let (slope, offset) = (reals[6 + 2 * c], reals[7 + 2 * c]);
        if !(slope.is_finite() && slope != 0.0) {
            return Err(bad(
                42 + 8 * c,
                format!("the scale (Vslope) of component {} is {slope}, expected a non-zero number", "uvw".as_bytes()[c] as char),
            ));
        }
        if !offset.is_finite() {
            return Err(bad(
                46 + 8 * c,
                format!("the offset (Voffset) of component {} is {offset}, expected a finite number", "uvw".as_bytes()[c] as char),
            ));
        }
    }
    let n_char = i32_at(b, 66);
    if n_char < 0 {
        return Err(bad(66, format!("the description's length is {n_char}, expected 0 or more")));
    }
    let data = HEADER as u128 + n_char as u128;
    if data > b.len() as u128 {
        return Err(TurbSimError::TooShort { path: path.clone(), needed: data as usize, found: b.len() });
    }
    let data = data as usize;
    let description = String::from_utf8_lossy(&b[HEADER..data]).trim_end().to_string();
    // Sizes in u128: four i32 counts multiply to at most 2¹²⁴ bytes, no overflow.
    let per_step = (nz as u128 * ny as u128 + n_tower as u128) * 3;
    let expected = per_step * nt as u128 * 2;
    let found = b.len() - data;
    if expected != found as u128 {
        let message = format!(
            "a grid of {ny} × {nz} points and {n_tower} tower points over {nt} time steps (ID {id}, header and description {data} bytes)"
        );
        return Err(TurbSimError::InconsistentSizes { path: path.clone(), offset: data, expected, found, message });
    }
    let (grid_n, tower_n) = (nz * ny * 3, n_tower * 3);
    let mut velocity = Vec::with_capacity(nt * grid_n);
    let mut tower = Vec::with_capacity(nt * tower_n);
    let value = |i: i16, c: usize| (i as f32 - reals[7 + 2 * c]) / reals[6 + 2 * c];
    let mut o = data;
    for _ in 0..nt {
        for k in 0..grid_n {
            velocity.push(value(i16_at(b, o), k % 3));
            o += 2;
        }
        for k in 0..tower_n {
            tower.push(value(i16_at(b, o), k % 3));
            o += 2;
        }
    }
    let [dz, dy, dt, mean_speed, hub_height, z0] = [0, 1, 2, 3, 4, 5].map(|k| decimal(reals[k]));
    let y0 = -0.5 * (ny - 1) as f64 * dy;
    let field = TurbSimField { dt, dy, dz, y0, z0, ny, nz, nt, mean_speed, hub_height, periodic, velocity, n_tower, tower, description };
    // The checks above establish the invariant; this guards the two against drifting apart.
    field.check().map_err(|m| bad(2, m))?;
    Ok(field)
}

/// The bytes of `field` as a TurbSim full-field file. Each component is scaled over its
/// range into the 16-bit integers as TurbSim does (Vslope = 65535 / (max − min), Voffset =
/// −32768 − Vslope·min, rounded to the nearest integer), so a value reads back within
/// (max − min) / 131070 of itself.
pub fn to_bytes(field: &TurbSimField) -> Result<Vec<u8>, String> {
    field.check()?;
    let count = |n: usize, what: &str| i32::try_from(n).map_err(|_| format!("{what} = {n} does not fit the format's 32-bit integers"));
    let mut b = Vec::with_capacity(HEADER + field.description.len() + 2 * (field.velocity.len() + field.tower.len()));
    b.extend((if field.periodic { 7i16 } else { 8i16 }).to_le_bytes());
    for (n, what) in [(field.nz, "nz"), (field.ny, "ny"), (field.n_tower, "the number of tower points"), (field.nt, "nt")] {
        b.extend(count(n, what)?.to_le_bytes());
    }
    for v in [field.dz, field.dy, field.dt, field.mean_speed, field.hub_height, field.z0] {
        b.extend((v as f32).to_le_bytes());
    }
    let mut scale = [(1.0f32, 0.0f32); 3];
    for (c, s) in scale.iter_mut().enumerate() {
        let values = field.velocity.iter().skip(c).step_by(3).chain(field.tower.iter().skip(c).step_by(3));
        if values.clone().any(|v| !v.is_finite()) {
            return Err(format!("component {} has a value that is not finite", "uvw".as_bytes()[c] as char));
        }
        let (lo, hi) = values.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        let slope = if hi > lo { (65535.0 / (hi as f64 - lo as f64)) as f32 } else { 1.0 };
        *s = (slope, (-32768.0 - slope as f64 * lo as f64) as f32);
        b.extend(s.0.to_le_bytes());
        b.extend(s.1.to_le_bytes());
    }
    b.extend(count(field.description.len(), "the description's length")?.to_le_bytes());
    b.extend(field.description.as_bytes());
    let int = |v: f32, c: usize| (v as f64 * scale[c].0 as f64 + scale[c].1 as f64).round().clamp(-32768.0, 32767.0) as i16;
    let (grid_n, tower_n) = (field.nz * field.ny * 3, field.n_tower * 3);
    for it in 0..field.nt {
        for (k, v) in field.velocity[it * grid_n..(it + 1) * grid_n].iter().enumerate() {
            b.extend(int(*v, k % 3).to_le_bytes());
        }
        for (k, v) in field.tower[it * tower_n..(it + 1) * tower_n].iter().enumerate() {
            b.extend(int(*v, k % 3).to_le_bytes());
        }
    }
    Ok(b)
}

/// Writes `field` as a TurbSim full-field file (see [`to_bytes`]).
pub fn write(field: &TurbSimField, path: &Path) -> Result<(), TurbSimError> {
    let bytes = to_bytes(field)
        .map_err(|message| TurbSimError::Io { path: path.to_path_buf(), message: format!("cannot be written: {message}") })?;
    std::fs::write(path, bytes).map_err(|e| TurbSimError::Io { path: path.to_path_buf(), message: e.to_string() })
}

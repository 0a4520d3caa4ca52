//! Coordinate systems (CORD2R, CORD2C, CORD2S) resolved to the basic system, following
//! their reference systems RID (MSC Nastran QRG, CORD2R/C/S): origin A, z axis towards B,
//! x axis in the plane of A, B and C. Cylindrical coordinates are (r, θ \[deg\], z),
//! spherical (r, θ \[deg\] from z, φ \[deg\] about z); the displacement axes of a point in a
//! curvilinear system are the unit vectors of its coordinates there (r, θ, z) or (r, θ, φ).

use super::cards::{Coord, CoordKind};
use super::{ErrorKind, NastranError};
use crate::kinds::num::{cross, dot};
use std::collections::{BTreeMap, HashMap};

/// A system in the basic one: origin and rectangular axes (rows, basic components).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub kind: CoordKind,
    pub origin: [f64; 3],
    pub axes: [[f64; 3]; 3],
}

impl Frame {
    pub const BASIC: Frame =
        Frame { kind: CoordKind::Rectangular, origin: [0.0; 3], axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] };

    /// A vector's basic components from its components along the rectangular axes.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let a = &self.axes;
        [0, 1, 2].map(|c| a[0][c] * v[0] + a[1][c] * v[1] + a[2][c] * v[2])
    }

    /// The rectangular components (along the axes) of a point given in this system's
    /// coordinates.
    fn local(&self, p: [f64; 3]) -> [f64; 3] {
        match self.kind {
            CoordKind::Rectangular => p,
            CoordKind::Cylindrical => {
                let t = p[1].to_radians();
                [p[0] * t.cos(), p[0] * t.sin(), p[2]]
            }
            CoordKind::Spherical => {
                let (t, f) = (p[1].to_radians(), p[2].to_radians());
                [p[0] * t.sin() * f.cos(), p[0] * t.sin() * f.sin(), p[0] * t.cos()]
            }
        }
    }

    /// A point's basic coordinates from its coordinates in this system.
    pub fn to_basic(&self, p: [f64; 3]) -> [f64; 3] {
        let r = self.rotate(self.local(p));
        [0, 1, 2].map(|c| self.origin[c] + r[c])
    }

    /// The displacement axes (rows, basic components) at a point given in basic coordinates.
    pub fn axes_at(&self, x: [f64; 3]) -> [[f64; 3]; 3] {
        let d = [0, 1, 2].map(|c| x[c] - self.origin[c]);
        let q = self.axes.map(|row| dot(&row, &d));
        let local = match self.kind {
            CoordKind::Rectangular => return self.axes,
            CoordKind::Cylindrical => {
                let t = q[1].atan2(q[0]);
                [[t.cos(), t.sin(), 0.0], [-t.sin(), t.cos(), 0.0], [0.0, 0.0, 1.0]]
            }
            CoordKind::Spherical => {
                let t = (q[0] * q[0] + q[1] * q[1]).sqrt().atan2(q[2]);
                let f = q[1].atan2(q[0]);
                [
                    [t.sin() * f.cos(), t.sin() * f.sin(), t.cos()],
                    [t.cos() * f.cos(), t.cos() * f.sin(), -t.sin()],
                    [-f.sin(), f.cos(), 0.0],
                ]
            }
        };
        local.map(|row| self.rotate(row))
    }
}

fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(&v, &v).sqrt();
    (n > 0.0 && n.is_finite()).then(|| v.map(|x| x / n))
}

/// Every system of the deck in the basic one (0 is the basic system), or the errors of those
/// that are degenerate, refer to a missing system or to themselves.
pub fn resolve(coords: &BTreeMap<u32, Coord>) -> (HashMap<u32, Frame>, Vec<NastranError>) {
    let mut frames = HashMap::from([(0, Frame::BASIC)]);
    let mut errors = Vec::new();
    for &id in coords.keys() {
        // Walk the RID chain down to a resolved system, then resolve back up.
        let mut chain = vec![id];
        loop {
            let top = chain[chain.len() - 1];
            if frames.contains_key(&top) {
                chain.pop();
                break;
            }
            let Some(c) = coords.get(&top) else {
                let from = &coords[&chain[chain.len() - 2]];
                let msg = format!("coordinate system {} refers to system {top}, which is not defined", chain[chain.len() - 2]);
                errors.push(NastranError::at(
                    &from.loc,
                    ErrorKind::MissingReference,
                    msg,
                    "define the reference system RID or use 0 (basic)",
                ));
                chain.clear();
                break;
            };
            if chain[..chain.len() - 1].contains(&c.rid) || c.rid == top {
                let msg = format!("coordinate system {top} is defined in terms of itself (RID chain {:?})", chain);
                errors.push(NastranError::at(&c.loc, ErrorKind::Coordinates, msg, "break the cycle of reference systems RID"));
                chain.clear();
                break;
            }
            chain.push(c.rid);
        }
        while let Some(top) = chain.pop() {
            let c = &coords[&top];
            match define(&frames[&c.rid], c) {
                Some(f) => {
                    frames.insert(top, f);
                }
                None => {
                    let msg = format!("coordinate system {top}: the points A, B and C do not define axes (coincident or collinear)");
                    errors.push(NastranError::at(
                        &c.loc,
                        ErrorKind::Coordinates,
                        msg,
                        "A is the origin, B on the z axis, C in the x–z plane",
                    ));
                    break;
                }
            }
        }
    }
    (frames, errors)
}

/// A CORD2 system from its points in its reference system.
fn define(reference: &Frame, c: &Coord) -> Option<Frame> {
    let (a, b, p) = (reference.to_basic(c.a), reference.to_basic(c.b), reference.to_basic(c.c));
    let z = unit([0, 1, 2].map(|k| b[k] - a[k]))?;
    let y = unit(cross(&z, &[0, 1, 2].map(|k| p[k] - a[k])))?;
    let x = cross(&y, &z);
    Some(Frame { kind: c.kind, origin: a, axes: [x, y, z] })
}

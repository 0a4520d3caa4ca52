//! Flat shell elements for skins and plates (NASTRAN CQUAD4 and CTRIA3 with PSHELL/MAT1):
//! stiffness and consistent mass in the body axes, and the mass points of the floating-frame
//! inertia invariants.
//!
//! Each element is a flat membrane plus a flat plate in its own plane, joined at the nodes
//! with 6 DOFs in body axes (ux, uy, uz, θx, θy, θz, node by node, as the beam meshes):
//!
//! - membrane: quadrilateral QM6 (bilinear with condensed incompatible modes, free of in-plane
//!   shear locking; Taylor, Beresford & Wilson, IJNME 10 (1976) 1211–1219), triangle CST;
//! - bending: DKQ (Batoz & Ben Tahar, IJNME 18 (1982) 1655–1677) and DKT (Batoz, Bathe & Ho,
//!   IJNME 15 (1980) 1771–1812), discrete Kirchhoff plates: no transverse shear flexibility,
//!   no shear locking however thin (the `bending` module). Thick plates (h/span ≳ 1/20) come out
//!   slightly too stiff; transverse shear (PSHELL MID3) is not modelled;
//! - drilling rotation θ_normal: a penalty tying it to the in-plane rotation of the membrane
//!   field, ½ k ∫(θz − ω)² dA, ω = ½(∂v/∂x − ∂u/∂y) (Hughes & Brezzi, CMAME 72 (1989)
//!   105–121), with k = [`DRILLING`]·D/A (D = E h³/(12(1 − ν²)), A the element area): its
//!   diagonal is ~10⁻⁴ of the bending rotational stiffness of the element (as small as the
//!   classical fictitious spring, so that it does not stiffen folded or faceted shells), but
//!   unlike a spring it vanishes for rigid rotations, so a free element has exactly six
//!   zero-energy modes and a flat mesh is not singular. θz carries no mass.
//!
//! A quadrilateral need not be planar: it is projected onto its mean plane (through the
//! centroid, normal to both diagonals; the corners are then ±h off the plane) and the flat
//! element is linked to the true nodes by rigid offsets u_plane = u + θ × (x_plane − x)
//! (MacNeal, *Finite Elements: their design and performance*, 1994), which keeps rigid
//! motions strain-free. A warp |h| above [`MAX_WARP`] of the mean diagonal is rejected. The
//! mass acts at the true nodes.
//!
//! Mass: ρh + nsm per area on the three translations, interpolated bilinearly (linearly on a
//! triangle) and integrated exactly (2 × 2 Gauss, resp. the 3 mid-side points), plus the
//! rotary inertia ρh³/12 per area on the two in-plane rotations, interpolated the same way.
//! All SI.

// Index loops follow the formulas' indices.
#![allow(clippy::needless_range_loop)]

mod bending;
mod membrane;
#[cfg(test)]
mod tests;

use crate::kinds::num::{cross, dot};
use std::fmt;

/// DOFs of a quadrilateral and of a triangle (6 per node).
pub const QUAD_DOFS: usize = 24;
pub const TRIA_DOFS: usize = 18;

/// Largest accepted warp: distance of the corners from the mean plane over the mean diagonal.
pub const MAX_WARP: f64 = 0.1;

/// Drilling penalty k = DRILLING·D/A (dimensionless factor).
pub const DRILLING: f64 = 1e-3;

/// Shell section and material (PSHELL with an isotropic MAT1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellProps {
    /// Thickness h \[m\].
    pub thickness: f64,
    /// Young's modulus \[Pa\].
    pub e: f64,
    /// Poisson's ratio, −1 < ν < 0.5.
    pub nu: f64,
    /// Density \[kg/m³\].
    pub rho: f64,
    /// Non-structural mass per area \[kg/m²\] (translation only, no rotary inertia).
    pub nsm: f64,
}

/// Why an element's matrices cannot be formed (node indices are the element's, 0-based).
#[derive(Clone, Debug, PartialEq)]
pub enum ShellError {
    /// A node coordinate is not a finite number.
    NonFinite { node: usize },
    /// A property is out of range: its name and value.
    Property { name: &'static str, value: f64 },
    /// Two nodes at the same place.
    CoincidentNodes { a: usize, b: usize },
    /// The element has no area (collinear nodes).
    ZeroArea,
    /// The quadrilateral is not convex at this corner (or its nodes are not in order around
    /// it): the Jacobian is not positive there.
    NotConvex { node: usize },
    /// The quadrilateral is too far from flat: warp ratio (see [`MAX_WARP`]).
    Warped { ratio: f64 },
    /// The matrices overflow (coordinates or properties too large to represent).
    Overflow,
}

impl fmt::Display for ShellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShellError::NonFinite { node } => write!(f, "the coordinates of node {} are not finite", node + 1),
            ShellError::Property { name, value } => write!(f, "{name} = {value} is out of range"),
            ShellError::CoincidentNodes { a, b } => write!(f, "nodes {} and {} coincide", a + 1, b + 1),
            ShellError::ZeroArea => write!(f, "the element has no area (its nodes are collinear)"),
            ShellError::NotConvex { node } => {
                write!(f, "the element is not convex at node {} (or its nodes are not in order around it)", node + 1)
            }
            ShellError::Warped { ratio } => {
                write!(f, "the element is warped by {ratio:.3} of its diagonal (at most {MAX_WARP} is accepted)")
            }
            ShellError::Overflow => write!(f, "the element's matrices overflow (coordinates or properties too large)"),
        }
    }
}

/// One mass point: a quadrature point of an element with its share of the mass.
#[derive(Clone, Debug, PartialEq)]
pub struct MassPoint {
    /// \[kg\]
    pub mass: f64,
    /// Position in the body frame \[m\].
    pub position: [f64; 3],
    /// Translation of the point (body axes) from the element's nodal DOFs (body axes): 3 × nd,
    /// row-major (nd = 24 or 18).
    pub interpolation: Vec<f64>,
}

/// An element's plane: axes (rows e₁, e₂, n, body axes), corner coordinates in it, heights
/// of the true nodes above it (zero for a triangle) and its area.
struct Plane<const N: usize> {
    axes: [[f64; 3]; 3],
    xy: [[f64; 2]; N],
    heights: [f64; N],
    area: f64,
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn check_props(p: &ShellProps) -> Result<(), ShellError> {
    let bad = |name, value: f64, ok: bool| if ok && value.is_finite() { Ok(()) } else { Err(ShellError::Property { name, value }) };
    bad("thickness", p.thickness, p.thickness > 0.0)?;
    bad("E", p.e, p.e > 0.0)?;
    bad("nu", p.nu, p.nu > -1.0 && p.nu < 0.5)?;
    bad("rho", p.rho, p.rho >= 0.0)?;
    bad("nsm", p.nsm, p.nsm >= 0.0)
}

/// Finite coordinates, no two nodes closer than 10⁻⁸ of the element's size.
fn check_nodes<const N: usize>(x: &[[f64; 3]; N]) -> Result<(), ShellError> {
    if let Some(node) = x.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(ShellError::NonFinite { node });
    }
    let mut size: f64 = 0.0;
    for a in 0..N {
        for b in 0..a {
            size = size.max(norm(&sub(&x[a], &x[b])));
        }
    }
    for a in 0..N {
        for b in a + 1..N {
            if norm(&sub(&x[a], &x[b])) <= 1e-8 * size {
                return Err(ShellError::CoincidentNodes { a, b });
            }
        }
    }
    Ok(())
}

/// In-plane axes: e₁ along `d` projected on the plane of normal `n`, e₂ = n × e₁.
fn axes(d: [f64; 3], n: [f64; 3]) -> Result<[[f64; 3]; 3], ShellError> {
    let along = dot(&d, &n);
    let e1 = [d[0] - along * n[0], d[1] - along * n[1], d[2] - along * n[2]];
    let l = norm(&e1);
    if l.is_nan() || l <= 0.0 {
        return Err(ShellError::ZeroArea);
    }
    let e1 = e1.map(|c| c / l);
    Ok([e1, cross(&n, &e1), n])
}

fn quad_plane(x: &[[f64; 3]; 4]) -> Result<Plane<4>, ShellError> {
    check_nodes(x)?;
    let (d1, d2) = (sub(&x[2], &x[0]), sub(&x[3], &x[1]));
    let nv = cross(&d1, &d2);
    let twice_area = norm(&nv);
    if twice_area.is_nan() || twice_area <= 1e-10 * (dot(&d1, &d1) + dot(&d2, &d2)) {
        return Err(ShellError::ZeroArea);
    }
    let n = nv.map(|c| c / twice_area);
    let c = [0, 1, 2].map(|k| 0.25 * (x[0][k] + x[1][k] + x[2][k] + x[3][k]));
    let heights = x.map(|p| dot(&sub(&p, &c), &n));
    let ratio = heights.iter().fold(0.0f64, |m, h| m.max(h.abs())) / (0.5 * (norm(&d1) + norm(&d2)));
    if ratio > MAX_WARP {
        return Err(ShellError::Warped { ratio });
    }
    let d = [0, 1, 2].map(|k| x[1][k] + x[2][k] - x[0][k] - x[3][k]);
    let axes = axes(d, n)?;
    let xy = x.map(|p| {
        let r = sub(&p, &c);
        [dot(&r, &axes[0]), dot(&r, &axes[1])]
    });
    let area = 0.5 * twice_area;
    for i in 0..4 {
        let (a, b, o) = (xy[(i + 1) % 4], xy[(i + 3) % 4], xy[i]);
        let corner = (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
        if corner.is_nan() || corner <= 1e-8 * area {
            return Err(ShellError::NotConvex { node: i });
        }
    }
    Ok(Plane { axes, xy, heights, area })
}

fn tria_plane(x: &[[f64; 3]; 3]) -> Result<Plane<3>, ShellError> {
    check_nodes(x)?;
    let (d1, d2) = (sub(&x[1], &x[0]), sub(&x[2], &x[0]));
    let nv = cross(&d1, &d2);
    let twice_area = norm(&nv);
    let longest = [dot(&d1, &d1), dot(&d2, &d2), dot(&sub(&x[2], &x[1]), &sub(&x[2], &x[1]))].into_iter().fold(0.0, f64::max);
    if twice_area.is_nan() || twice_area <= 1e-10 * longest {
        return Err(ShellError::ZeroArea);
    }
    let n = nv.map(|c| c / twice_area);
    let c = [0, 1, 2].map(|k| (x[0][k] + x[1][k] + x[2][k]) / 3.0);
    let axes = axes(d1, n)?;
    let xy = x.map(|p| {
        let r = sub(&p, &c);
        [dot(&r, &axes[0]), dot(&r, &axes[1])]
    });
    Ok(Plane { axes, xy, heights: [0.0; 3], area: 0.5 * twice_area })
}

/// Scatters a block on per-node local DOFs `slots` (of the 6) into the element's local matrix.
fn scatter(k: &mut [f64], nd: usize, block: &[f64], slots: &[usize]) {
    let per = slots.len();
    let nb = (block.len() as f64).sqrt().round() as usize;
    for a in 0..nb {
        for b in 0..nb {
            let (i, j) = (6 * (a / per) + slots[a % per], 6 * (b / per) + slots[b % per]);
            k[i * nd + j] += block[a * nb + b];
        }
    }
}

/// Body-axes stiffness Tᵀ K T from the local one: T rotates body to element axes and links
/// the true nodes to the plane (u_plane = u + h n × θ).
fn to_body<const N: usize>(kl: &[f64], plane: &Plane<N>) -> Vec<f64> {
    let nd = 6 * N;
    let r = &plane.axes;
    let mut t = vec![0.0; nd * nd];
    for i in 0..N {
        let o = 6 * i;
        for a in 0..3 {
            for b in 0..3 {
                t[(o + a) * nd + o + b] = r[a][b];
                t[(o + 3 + a) * nd + o + 3 + b] = r[a][b];
            }
        }
        // n × θ in element axes is (−θy, θx, 0).
        let h = plane.heights[i];
        for b in 0..3 {
            t[o * nd + o + 3 + b] -= h * r[1][b];
            t[(o + 1) * nd + o + 3 + b] += h * r[0][b];
        }
    }
    let mut out = super::congruence(kl, &t, nd);
    for i in 0..nd {
        for j in 0..i {
            let a = 0.5 * (out[i * nd + j] + out[j * nd + i]);
            out[i * nd + j] = a;
            out[j * nd + i] = a;
        }
    }
    out
}

/// Quadrature points of the element's plane (2 × 2 Gauss on the quadrilateral, the 3
/// mid-side points on the triangle).
type Points = Vec<membrane::Point>;

fn quad_points(xy: &[[f64; 2]; 4]) -> Points {
    membrane::GAUSS2
        .iter()
        .map(|&s| {
            let b = membrane::bilinear(xy, s);
            membrane::Point { n: b.n.to_vec(), dx: b.dx.to_vec(), dy: b.dy.to_vec(), w: b.j }
        })
        .collect()
}

fn tria_points(xy: &[[f64; 2]; 3]) -> Points {
    let (dx, dy, area) = membrane::linear(xy);
    (0..3)
        .map(|p| {
            let mut l = vec![0.0; 3];
            l[p] = 0.5;
            l[(p + 1) % 3] = 0.5;
            membrane::Point { n: l, dx: dx.to_vec(), dy: dy.to_vec(), w: area / 3.0 }
        })
        .collect()
}

/// Consistent mass in body axes from the quadrature points (exact for the interpolation).
fn mass<const N: usize>(points: &Points, plane: &Plane<N>, p: &ShellProps) -> Vec<f64> {
    let nd = 6 * N;
    let per_area = p.rho * p.thickness + p.nsm;
    let rotary = p.rho * p.thickness.powi(3) / 12.0;
    let n = plane.axes[2];
    let mut m = vec![0.0; nd * nd];
    for membrane::Point { n: sh, w, .. } in points {
        for i in 0..N {
            for j in 0..N {
                let nn = sh[i] * sh[j] * w;
                for a in 0..3 {
                    m[(6 * i + a) * nd + 6 * j + a] += per_area * nn;
                    // Rotary inertia on the in-plane rotations: (1 − n nᵀ) in body axes.
                    for b in 0..3 {
                        let proj = if a == b { 1.0 } else { 0.0 } - n[a] * n[b];
                        m[(6 * i + 3 + a) * nd + 6 * j + 3 + b] += rotary * nn * proj;
                    }
                }
            }
        }
    }
    m
}

fn mass_points_of<const N: usize>(points: &Points, x: &[[f64; 3]; N], p: &ShellProps) -> Vec<MassPoint> {
    let nd = 6 * N;
    let per_area = p.rho * p.thickness + p.nsm;
    points
        .iter()
        .map(|membrane::Point { n: sh, w, .. }| {
            let mut position = [0.0; 3];
            let mut interpolation = vec![0.0; 3 * nd];
            for i in 0..N {
                for a in 0..3 {
                    position[a] += sh[i] * x[i][a];
                    interpolation[a * nd + 6 * i + a] = sh[i];
                }
            }
            MassPoint { mass: per_area * w, position, interpolation }
        })
        .collect()
}

fn finite(k: Vec<f64>, m: Vec<f64>) -> Result<(Vec<f64>, Vec<f64>), ShellError> {
    if k.iter().chain(&m).all(|v| v.is_finite()) {
        Ok((k, m))
    } else {
        Err(ShellError::Overflow)
    }
}

/// Stiffness and consistent mass (24 × 24, row-major, body axes) of a quadrilateral with
/// corners `x` in order around it (body frame \[m\]).
pub fn quad_matrices(x: &[[f64; 3]; 4], p: &ShellProps) -> Result<(Vec<f64>, Vec<f64>), ShellError> {
    check_props(p)?;
    let plane = quad_plane(x)?;
    let nd = QUAD_DOFS;
    let mut kl = vec![0.0; nd * nd];
    let c = membrane::plane_stress(p.e, p.nu, p.thickness);
    let km = membrane::quad(&plane.xy, &c).ok_or(ShellError::ZeroArea)?;
    scatter(&mut kl, nd, &km, &[0, 1]);
    let db = bending::rigidity(p.e, p.nu, p.thickness);
    scatter(&mut kl, nd, &bending::dkq(&plane.xy, &db), &[2, 3, 4]);
    let points = quad_points(&plane.xy);
    scatter(&mut kl, nd, &membrane::drilling(&points, DRILLING * db[0][0] / plane.area), &[0, 1, 5]);
    let k = to_body(&kl, &plane);
    finite(k, mass(&points, &plane, p))
}

/// Stiffness and consistent mass (18 × 18, row-major, body axes) of a triangle.
pub fn tria_matrices(x: &[[f64; 3]; 3], p: &ShellProps) -> Result<(Vec<f64>, Vec<f64>), ShellError> {
    check_props(p)?;
    let plane = tria_plane(x)?;
    let nd = TRIA_DOFS;
    let mut kl = vec![0.0; nd * nd];
    let c = membrane::plane_stress(p.e, p.nu, p.thickness);
    scatter(&mut kl, nd, &membrane::tria(&plane.xy, &c), &[0, 1]);
    let db = bending::rigidity(p.e, p.nu, p.thickness);
    scatter(&mut kl, nd, &bending::dkt(&plane.xy, &db), &[2, 3, 4]);
    let points = tria_points(&plane.xy);
    scatter(&mut kl, nd, &membrane::drilling(&points, DRILLING * db[0][0] / plane.area), &[0, 1, 5]);
    let k = to_body(&kl, &plane);
    finite(k, mass(&points, &plane, p))
}

/// The mass points of a quadrilateral (its 4 Gauss points): Σ m Nᵀ N is the translational
/// part of the mass of [`quad_matrices`].
pub fn quad_mass_points(x: &[[f64; 3]; 4], p: &ShellProps) -> Result<Vec<MassPoint>, ShellError> {
    check_props(p)?;
    let plane = quad_plane(x)?;
    Ok(mass_points_of(&quad_points(&plane.xy), x, p))
}

/// The mass points of a triangle (its 3 mid-side points).
pub fn tria_mass_points(x: &[[f64; 3]; 3], p: &ShellProps) -> Result<Vec<MassPoint>, ShellError> {
    check_props(p)?;
    let plane = tria_plane(x)?;
    Ok(mass_points_of(&tria_points(&plane.xy), x, p))
}

//! In-plane (membrane) stiffness of the flat shell elements, in the element's own plane
//! coordinates (x, y), and the drilling-rotation penalty.
//!
//! - Quadrilateral: the bilinear isoparametric field enriched with Wilson's incompatible modes
//!   1 − ξ², 1 − η² in the corrected form QM6 of Taylor, Beresford & Wilson, *A non-conforming
//!   element for stress analysis*, IJNME 10 (1976) 1211–1219: the modes' strains are taken with
//!   the Jacobian at the centre and weighted by j₀/j, so that their integral over any element
//!   vanishes and the element passes the constant-stress patch test on distorted meshes. The
//!   four internal amplitudes are condensed out. The modes remove the shear locking of the
//!   bilinear element in in-plane bending (exact for a rectangle under pure in-plane bending).
//! - Triangle: the constant-strain triangle (Turner, Clough, Martin & Topp 1956).
//! - Drilling: a penalty ½ k ∫ (θz − ω)² dA tying the nodal rotation about the normal θz
//!   (interpolated like the translations) to the in-plane rotation of the membrane field
//!   ω = ½(∂v/∂x − ∂u/∂y) (Hughes & Brezzi, *On drilling degrees of freedom*, CMAME 72 (1989)
//!   105–121). It vanishes for every rigid motion, so the element keeps exactly six zero-energy
//!   modes, and it makes θz stiff so that a flat mesh is not singular.
//!
//! Membrane DOFs per node: (u, v); drilling DOFs: θz. Matrices are row-major.

// Index loops follow the formulas' indices.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix4, Vector4};

/// The 2 × 2 Gauss points (ξ, η) of the square [−1, 1]², weight 1 each.
pub(super) const GAUSS2: [[f64; 2]; 4] = {
    let g = 0.577_350_269_189_625_8; // 1/√3
    [[-g, -g], [g, -g], [g, g], [-g, g]]
};

/// Corner coordinates (ξᵢ, ηᵢ) of the reference square, counter-clockwise.
pub(super) const CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Bilinear shape functions at (ξ, η) and their derivatives in x, y, with det J.
pub(super) struct Bilinear {
    pub n: [f64; 4],
    pub dx: [f64; 4],
    pub dy: [f64; 4],
    /// det ∂(x, y)/∂(ξ, η) \[m²\].
    pub j: f64,
}

/// The Jacobian ∂(x, y)/∂(ξ, η) of the bilinear map at (ξ, η), rows (∂/∂ξ, ∂/∂η).
pub(super) fn jacobian(xy: &[[f64; 2]; 4], s: [f64; 2]) -> [[f64; 2]; 2] {
    let mut jm = [[0.0; 2]; 2];
    for i in 0..4 {
        let [xi, eta] = CORNERS[i];
        let dxi = 0.25 * xi * (1.0 + eta * s[1]);
        let deta = 0.25 * eta * (1.0 + xi * s[0]);
        for c in 0..2 {
            jm[0][c] += dxi * xy[i][c];
            jm[1][c] += deta * xy[i][c];
        }
    }
    jm
}

pub(super) fn bilinear(xy: &[[f64; 2]; 4], s: [f64; 2]) -> Bilinear {
    let jm = jacobian(xy, s);
    let j = jm[0][0] * jm[1][1] - jm[0][1] * jm[1][0];
    let mut b = Bilinear { n: [0.0; 4], dx: [0.0; 4], dy: [0.0; 4], j };
    for i in 0..4 {
        let [xi, eta] = CORNERS[i];
        b.n[i] = 0.25 * (1.0 + xi * s[0]) * (1.0 + eta * s[1]);
        let dxi = 0.25 * xi * (1.0 + eta * s[1]);
        let deta = 0.25 * eta * (1.0 + xi * s[0]);
        b.dx[i] = (jm[1][1] * dxi - jm[0][1] * deta) / j;
        b.dy[i] = (-jm[1][0] * dxi + jm[0][0] * deta) / j;
    }
    b
}

/// Plane-stress membrane rigidity E h/(1 − ν²)·[1 ν 0; ν 1 0; 0 0 (1 − ν)/2] \[N/m\].
pub(super) fn plane_stress(e: f64, nu: f64, h: f64) -> [[f64; 3]; 3] {
    let c = e * h / (1.0 - nu * nu);
    [[c, c * nu, 0.0], [c * nu, c, 0.0], [0.0, 0.0, c * 0.5 * (1.0 - nu)]]
}

/// Adds w·Bᵀ C B to `k` (nk × nk), for B with 3 rows and `cols` columns (row-major).
fn add_btcb(k: &mut [f64], nk: usize, b: &[f64], cols: usize, c: &[[f64; 3]; 3], w: f64) {
    let mut cb = vec![0.0; 3 * cols];
    for r in 0..3 {
        for s in 0..3 {
            if c[r][s] != 0.0 {
                for j in 0..cols {
                    cb[r * cols + j] += c[r][s] * b[s * cols + j];
                }
            }
        }
    }
    for i in 0..cols {
        for j in 0..cols {
            k[i * nk + j] += w * (0..3).map(|r| b[r * cols + i] * cb[r * cols + j]).sum::<f64>();
        }
    }
}

/// Strain–displacement rows (εx, εy, γxy) of the compatible field on (u₀, v₀, u₁, v₁, …).
fn strain_rows(dx: &[f64], dy: &[f64]) -> Vec<f64> {
    let n = dx.len();
    let cols = 2 * n;
    let mut b = vec![0.0; 3 * cols];
    for i in 0..n {
        b[2 * i] = dx[i];
        b[cols + 2 * i + 1] = dy[i];
        b[2 * cols + 2 * i] = dy[i];
        b[2 * cols + 2 * i + 1] = dx[i];
    }
    b
}

/// QM6 membrane stiffness (8 × 8 on u₀, v₀, …, u₃, v₃) of a convex quadrilateral; `None` if
/// the internal modes cannot be condensed (a degenerate element, rejected before).
pub(super) fn quad(xy: &[[f64; 2]; 4], c: &[[f64; 3]; 3]) -> Option<Vec<f64>> {
    let j0m = jacobian(xy, [0.0, 0.0]);
    let j0 = j0m[0][0] * j0m[1][1] - j0m[0][1] * j0m[1][0];
    // The full 12 columns: 8 compatible, then the amplitudes (a₁ᵤ, a₂ᵤ, a₁ᵥ, a₂ᵥ).
    let mut k = vec![0.0; 12 * 12];
    for s in GAUSS2 {
        let g = bilinear(xy, s);
        let bc = strain_rows(&g.dx, &g.dy);
        // Derivatives of 1 − ξ², 1 − η² with J₀, times j₀/j (Taylor et al. 1976).
        let dp = [[-2.0 * s[0], 0.0], [0.0, -2.0 * s[1]]];
        let mut px = [0.0; 2];
        let mut py = [0.0; 2];
        for m in 0..2 {
            px[m] = (j0m[1][1] * dp[m][0] - j0m[0][1] * dp[m][1]) / j0 * (j0 / g.j);
            py[m] = (-j0m[1][0] * dp[m][0] + j0m[0][0] * dp[m][1]) / j0 * (j0 / g.j);
        }
        let mut b = vec![0.0; 3 * 12];
        for r in 0..3 {
            b[r * 12..r * 12 + 8].copy_from_slice(&bc[r * 8..r * 8 + 8]);
        }
        for m in 0..2 {
            b[8 + m] = px[m];
            b[2 * 12 + 8 + m] = py[m];
            b[12 + 10 + m] = py[m];
            b[2 * 12 + 10 + m] = px[m];
        }
        add_btcb(&mut k, 12, &b, 12, c, g.j);
    }
    let kii = Matrix4::from_fn(|i, j| k[(8 + i) * 12 + 8 + j]);
    let chol = kii.cholesky()?;
    let mut out = vec![0.0; 64];
    for j in 0..8 {
        let kij = Vector4::from_fn(|i, _| k[(8 + i) * 12 + j]);
        let x = chol.solve(&kij);
        for i in 0..8 {
            let kci: f64 = (0..4).map(|m| k[i * 12 + 8 + m] * x[m]).sum();
            out[i * 8 + j] = k[i * 12 + j] - kci;
        }
    }
    // Symmetrise the round-off of the condensation.
    for i in 0..8 {
        for j in 0..i {
            let a = 0.5 * (out[i * 8 + j] + out[j * 8 + i]);
            out[i * 8 + j] = a;
            out[j * 8 + i] = a;
        }
    }
    Some(out)
}

/// Derivatives of the linear shape functions of a triangle (∂Lᵢ/∂x, ∂Lᵢ/∂y) and its area.
pub(super) fn linear(xy: &[[f64; 2]; 3]) -> ([f64; 3], [f64; 3], f64) {
    let a2 = (xy[1][0] - xy[0][0]) * (xy[2][1] - xy[0][1]) - (xy[2][0] - xy[0][0]) * (xy[1][1] - xy[0][1]);
    let mut dx = [0.0; 3];
    let mut dy = [0.0; 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        dx[i] = (xy[j][1] - xy[k][1]) / a2;
        dy[i] = (xy[k][0] - xy[j][0]) / a2;
    }
    (dx, dy, 0.5 * a2)
}

/// Constant-strain triangle (6 × 6 on u₀, v₀, …, u₂, v₂).
pub(super) fn tria(xy: &[[f64; 2]; 3], c: &[[f64; 3]; 3]) -> Vec<f64> {
    let (dx, dy, area) = linear(xy);
    let b = strain_rows(&dx, &dy);
    let mut k = vec![0.0; 36];
    add_btcb(&mut k, 6, &b, 6, c, area);
    k
}

/// A quadrature point of an element's plane: the shape functions of the translations, their
/// x and y derivatives \[1/m\] and the weight times det J \[m²\].
pub(super) struct Point {
    pub n: Vec<f64>,
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    pub w: f64,
}

/// Drilling penalty k·∫(θz − ω)² dA on (u, v, θz) per node (3n × 3n, node by node).
pub(super) fn drilling(points: &[Point], k: f64) -> Vec<f64> {
    let n = points[0].n.len();
    let nd = 3 * n;
    let mut out = vec![0.0; nd * nd];
    for Point { n: sh, dx, dy, w } in points {
        // θz − ω = Σ Nᵢ θzᵢ + ½ Σ (∂Nᵢ/∂y uᵢ − ∂Nᵢ/∂x vᵢ).
        let mut r = vec![0.0; nd];
        for i in 0..n {
            r[3 * i] = 0.5 * dy[i];
            r[3 * i + 1] = -0.5 * dx[i];
            r[3 * i + 2] = sh[i];
        }
        for i in 0..nd {
            for j in 0..nd {
                out[i * nd + j] += k * w * r[i] * r[j];
            }
        }
    }
    out
}

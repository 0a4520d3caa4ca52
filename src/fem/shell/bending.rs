//! Plate bending stiffness of the flat shell elements: the discrete Kirchhoff elements DKT
//! (Batoz, Bathe & Ho, *A study of three-node triangular plate bending elements*, IJNME 15
//! (1980) 1771–1812) and DKQ (Batoz & Ben Tahar, *Evaluation of a new quadrilateral thin
//! plate bending element*, IJNME 18 (1982) 1655–1677), in the element's plane coordinates.
//!
//! The rotations of the normal β = (βx, βy) (Kirchhoff: β = ∇w) are interpolated
//! quadratically — the 6-node triangle, the 8-node serendipity quadrilateral — from the
//! corners and the mid-sides, and the mid-side values are eliminated by the discrete Kirchhoff
//! conditions of the papers: β = ∇w at the corners; along each side w is cubic (Hermite in the
//! corner values of w and of the tangential slope) and ∫ (β_s − ∂w/∂s) ds = 0, which gives
//! β_s at the mid-side as 3(w_j − w_i)/(2L) − (β_s,i + β_s,j)/4; the normal rotation β_n varies
//! linearly along the side. Curvatures κ = (∂βx/∂x, ∂βy/∂y, ∂βx/∂y + ∂βy/∂x) and the bending
//! energy ½∫κᵀ D_b κ dA, D_b = D·[1 ν 0; ν 1 0; 0 0 (1−ν)/2], D = E h³/(12(1−ν²)).
//!
//! Transverse shear strain is zero by construction (thin plates, h ≪ span): the elements
//! cannot lock as h → 0. DOFs per corner: (w, θx, θy), rotations about the element's x and y
//! axes (right hand), so ∂w/∂y = θx and ∂w/∂x = −θy.

// Index loops follow the formulas' indices.
#![allow(clippy::needless_range_loop)]

use super::membrane::{jacobian, CORNERS, GAUSS2};

/// D_b \[N·m\].
pub(super) fn rigidity(e: f64, nu: f64, h: f64) -> [[f64; 3]; 3] {
    let d = e * h * h * h / (12.0 * (1.0 - nu * nu));
    [[d, d * nu, 0.0], [d * nu, d, 0.0], [0.0, 0.0, d * 0.5 * (1.0 - nu)]]
}

/// β at the 2n nodes (corners, then mid-side k of side (k, k+1)) as rows over the 3n corner
/// DOFs (w, θx, θy): `map[a][c]` is the row of component c (βx, βy) at node a.
fn kirchhoff_map(xy: &[[f64; 2]]) -> Vec<[Vec<f64>; 2]> {
    let n = xy.len();
    let nd = 3 * n;
    let corner = |i: usize| {
        let mut bx = vec![0.0; nd];
        let mut by = vec![0.0; nd];
        bx[3 * i + 2] = -1.0; // βx = ∂w/∂x = −θy
        by[3 * i + 1] = 1.0; // βy = ∂w/∂y = θx
        [bx, by]
    };
    let mut map: Vec<[Vec<f64>; 2]> = (0..n).map(corner).collect();
    for k in 0..n {
        let (i, j) = (k, (k + 1) % n);
        let d = [xy[j][0] - xy[i][0], xy[j][1] - xy[i][1]];
        let l = d[0].hypot(d[1]);
        let t = [d[0] / l, d[1] / l];
        let nn = [t[1], -t[0]];
        // β_k = t·3(w_j − w_i)/(2L) + (½ n nᵀ − ¼ t tᵀ)(β_i + β_j).
        let mut row = [vec![0.0; nd], vec![0.0; nd]];
        for c in 0..2 {
            row[c][3 * j] += 1.5 * t[c] / l;
            row[c][3 * i] -= 1.5 * t[c] / l;
            for e in 0..2 {
                let p = 0.5 * nn[c] * nn[e] - 0.25 * t[c] * t[e];
                for q in 0..nd {
                    row[c][q] += p * (map[i][e][q] + map[j][e][q]);
                }
            }
        }
        map.push(row);
    }
    map
}

/// Adds w·Bᵀ D_b B for the curvature rows at one point, given the derivatives of the 2n
/// quadratic shape functions.
fn add_point(k: &mut [f64], map: &[[Vec<f64>; 2]], dx: &[f64], dy: &[f64], db: &[[f64; 3]; 3], w: f64) {
    let nd = map[0][0].len();
    let mut b = [vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]];
    for (a, m) in map.iter().enumerate() {
        for q in 0..nd {
            b[0][q] += dx[a] * m[0][q];
            b[1][q] += dy[a] * m[1][q];
            b[2][q] += dy[a] * m[0][q] + dx[a] * m[1][q];
        }
    }
    let mut db_b = [vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]];
    for r in 0..3 {
        for s in 0..3 {
            for q in 0..nd {
                db_b[r][q] += db[r][s] * b[s][q];
            }
        }
    }
    for i in 0..nd {
        for j in 0..nd {
            k[i * nd + j] += w * (0..3).map(|r| b[r][i] * db_b[r][j]).sum::<f64>();
        }
    }
}

/// DKT stiffness (9 × 9 on w, θx, θy per corner); exact with the 3 mid-side points (the
/// curvatures are linear).
pub(super) fn dkt(xy: &[[f64; 2]; 3], db: &[[f64; 3]; 3]) -> Vec<f64> {
    let map = kirchhoff_map(xy);
    let (ldx, ldy, area) = super::membrane::linear(xy);
    let mut k = vec![0.0; 81];
    for p in 0..3 {
        // Mid-side point of side (p, p+1): L_p = L_{p+1} = ½.
        let mut l = [0.0; 3];
        l[p] = 0.5;
        l[(p + 1) % 3] = 0.5;
        // ∂N/∂L: corners 4Lᵢ − 1; mid-side k of (k, k+1): 4L_{k+1} on L_k, 4L_k on L_{k+1}.
        let mut dx = [0.0; 6];
        let mut dy = [0.0; 6];
        for i in 0..3 {
            let g = 4.0 * l[i] - 1.0;
            dx[i] = g * ldx[i];
            dy[i] = g * ldy[i];
        }
        for s in 0..3 {
            let (a, b) = (s, (s + 1) % 3);
            dx[3 + s] = 4.0 * (l[b] * ldx[a] + l[a] * ldx[b]);
            dy[3 + s] = 4.0 * (l[b] * ldy[a] + l[a] * ldy[b]);
        }
        add_point(&mut k, &map, &dx, &dy, db, area / 3.0);
    }
    k
}

/// Derivatives in (ξ, η) of the 8-node serendipity functions: corners, then the mid-sides of
/// sides (0,1), (1,2), (2,3), (3,0).
fn serendipity(s: [f64; 2]) -> ([f64; 8], [f64; 8]) {
    let (x, e) = (s[0], s[1]);
    let mut dxi = [0.0; 8];
    let mut deta = [0.0; 8];
    for i in 0..4 {
        let [xi, ei] = CORNERS[i];
        dxi[i] = 0.25 * xi * (1.0 + e * ei) * (2.0 * x * xi + e * ei);
        deta[i] = 0.25 * ei * (1.0 + x * xi) * (x * xi + 2.0 * e * ei);
    }
    // Sides at η = −1, ξ = +1, η = +1, ξ = −1.
    dxi[4] = -x * (1.0 - e);
    deta[4] = -0.5 * (1.0 - x * x);
    dxi[5] = 0.5 * (1.0 - e * e);
    deta[5] = -e * (1.0 + x);
    dxi[6] = -x * (1.0 + e);
    deta[6] = 0.5 * (1.0 - x * x);
    dxi[7] = -0.5 * (1.0 - e * e);
    deta[7] = -e * (1.0 - x);
    (dxi, deta)
}

/// DKQ stiffness (12 × 12 on w, θx, θy per corner), 2 × 2 Gauss points (Batoz & Ben Tahar
/// 1982), on the bilinear geometry.
pub(super) fn dkq(xy: &[[f64; 2]; 4], db: &[[f64; 3]; 3]) -> Vec<f64> {
    let map = kirchhoff_map(xy);
    let mut k = vec![0.0; 144];
    for s in GAUSS2 {
        let jm = jacobian(xy, s);
        let j = jm[0][0] * jm[1][1] - jm[0][1] * jm[1][0];
        let (dxi, deta) = serendipity(s);
        let mut dx = [0.0; 8];
        let mut dy = [0.0; 8];
        for a in 0..8 {
            dx[a] = (jm[1][1] * dxi[a] - jm[0][1] * deta[a]) / j;
            dy[a] = (-jm[1][0] * dxi[a] + jm[0][0] * deta[a]) / j;
        }
        add_point(&mut k, &map, &dx, &dy, db, j);
    }
    k
}

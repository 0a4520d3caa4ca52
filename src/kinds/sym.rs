//! 3-vectors and 3×3 matrices of DAG nodes: the symbolic geometry every stage builds.

use crate::eqn::{Dag, NodeId};

/// A 3-vector of nodes.
pub type Vec3 = [NodeId; 3];
/// A 3×3 matrix of nodes, row-major.
pub type Mat3 = [[NodeId; 3]; 3];

/// The identity matrix.
pub fn identity() -> Mat3 {
    [[Dag::ONE, Dag::ZERO, Dag::ZERO], [Dag::ZERO, Dag::ONE, Dag::ZERO], [Dag::ZERO, Dag::ZERO, Dag::ONE]]
}

/// Rotation by `angle` about z.
pub fn rot_z(dag: &mut Dag, angle: NodeId) -> Mat3 {
    let (c, s) = (dag.cos(angle), dag.sin(angle));
    let ns = dag.neg(s);
    [[c, ns, Dag::ZERO], [s, c, Dag::ZERO], [Dag::ZERO, Dag::ZERO, Dag::ONE]]
}

/// Rotation by `angle` about the unit vector `a` (Rodrigues' formula).
pub fn rot_axis(dag: &mut Dag, a: Vec3, angle: NodeId) -> Mat3 {
    let (c, s) = (dag.cos(angle), dag.sin(angle));
    // About a coordinate axis the matrix is exact: Rodrigues' c + (1 − c)·1 would leave a
    // cos θ + (1 − cos θ) that is 1 only up to rounding.
    let consts: Option<Vec<f64>> = a.iter().map(|n| dag.as_const(*n)).collect();
    if let Some(v) = consts {
        if let Some(k) = (0..3).find(|&k| v[k].abs() == 1.0 && (0..3).all(|j| j == k || v[j] == 0.0)) {
            let s = if v[k] < 0.0 { dag.neg(s) } else { s };
            let ns = dag.neg(s);
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let mut r = [[Dag::ZERO; 3]; 3];
            r[k][k] = Dag::ONE;
            r[i][i] = c;
            r[j][j] = c;
            r[i][j] = ns;
            r[j][i] = s;
            return r;
        }
    }
    let omc = dag.sub(Dag::ONE, c);
    let mut r = [[Dag::ZERO; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let aa = dag.mul(a[i], a[j]);
            let mut v = dag.mul(omc, aa);
            if i == j {
                v = dag.add(v, c);
            } else {
                // + s [a]× : (i, j) entry of the cross-product matrix.
                let k = 3 - i - j;
                let sign = if (i + 1) % 3 == j { -1.0 } else { 1.0 };
                let sa = dag.mul(s, a[k]);
                let term = if sign < 0.0 { dag.neg(sa) } else { sa };
                v = dag.add(v, term);
            }
            r[i][j] = v;
        }
    }
    r
}

/// M v.
pub fn mat_vec(dag: &mut Dag, m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| {
        let t: Vec<NodeId> = (0..3).map(|j| dag.mul(m[i][j], v[j])).collect();
        dag.sum(t)
    })
}

/// Mᵀ.
pub fn transpose(m: &Mat3) -> Mat3 {
    [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]]
}

/// A B.
pub fn mat_mul(dag: &mut Dag, a: &Mat3, b: &Mat3) -> Mat3 {
    let mut r = [[Dag::ZERO; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let t: Vec<NodeId> = (0..3).map(|k| dag.mul(a[i][k], b[k][j])).collect();
            r[i][j] = dag.sum(t);
        }
    }
    r
}

/// Rᵀ v.
pub fn mat_vec_t(dag: &mut Dag, m: &Mat3, v: &Vec3) -> Vec3 {
    let t = transpose(m);
    mat_vec(dag, &t, v)
}

/// a + b.
pub fn add3(dag: &mut Dag, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| dag.add(a[i], b[i]))
}

/// a − b.
pub fn sub3(dag: &mut Dag, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| dag.sub(a[i], b[i]))
}

/// a · b.
pub fn dot3(dag: &mut Dag, a: &Vec3, b: &Vec3) -> NodeId {
    let t: Vec<NodeId> = (0..3).map(|i| dag.mul(a[i], b[i])).collect();
    dag.sum(t)
}

/// |a|.
pub fn norm(dag: &mut Dag, a: &Vec3) -> NodeId {
    let d = dot3(dag, a, a);
    dag.sqrt(d)
}

/// a / |a|.
pub fn normalize(dag: &mut Dag, a: &Vec3) -> Vec3 {
    let n = norm(dag, a);
    a.map(|x| dag.div(x, n))
}

/// s a.
pub fn scale3(dag: &mut Dag, s: NodeId, a: &Vec3) -> Vec3 {
    a.map(|x| dag.mul(s, x))
}

/// a × b.
pub fn cross3(dag: &mut Dag, a: &Vec3, b: &Vec3) -> Vec3 {
    let t = |dag: &mut Dag, i: usize, j: usize| {
        let p = dag.mul(a[i], b[j]);
        let q = dag.mul(a[j], b[i]);
        dag.sub(p, q)
    };
    [t(dag, 1, 2), t(dag, 2, 0), t(dag, 0, 1)]
}

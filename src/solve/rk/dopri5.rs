//! The DOPRI5 pair: the 5(4) tableau of Dormand and Prince with FSAL, its step and its
//! 4th-order continuous extension.

use super::{combine, error_scale, Dense};
use crate::solve::dynamics::{Dynamics, Fault};
use crate::solve::StepControl;

const D5_C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const D5_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const D5_E: [f64; 7] = [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
const D5_D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// One DOPRI5 step; returns the scaled error norm. k\[0\] holds f(t, y) on entry.
#[allow(clippy::too_many_arguments)]
pub(super) fn step5(
    dy: &mut Dynamics,
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>],
    ynew: &mut [f64],
    ytmp: &mut [f64],
    e: &mut [f64],
    s: &StepControl,
) -> Result<f64, Fault> {
    let n = y.len();
    for st in 1..7 {
        combine(y, h, &D5_A[st][..st], k, ytmp, n);
        dy.rhs(t + D5_C[st] * h, ytmp, &mut k[st])?;
    }
    // Stage 7 was evaluated at the 5th-order solution (FSAL): ytmp is y_new.
    ynew.copy_from_slice(ytmp);
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..7 {
            acc += D5_E[j] * k[j][i];
        }
        e[i] = h * acc;
    }
    let mut sum = 0.0;
    for i in 0..n {
        let sk = error_scale(s, y[i], ynew[i]);
        sum += (e[i] / sk).powi(2);
    }
    Ok((sum / n as f64).sqrt())
}

pub(super) fn dense5(y: &[f64], ynew: &[f64], h: f64, k: &[Vec<f64>], d: &mut Dense) {
    for i in 0..y.len() {
        let ydiff = ynew[i] - y[i];
        let bspl = h * k[0][i] - ydiff;
        d.r[0][i] = y[i];
        d.r[1][i] = ydiff;
        d.r[2][i] = bspl;
        d.r[3][i] = ydiff - h * k[6][i] - bspl;
        let mut acc = 0.0;
        for j in 0..7 {
            acc += D5_D[j] * k[j][i];
        }
        d.r[4][i] = h * acc;
    }
    d.h = h;
}

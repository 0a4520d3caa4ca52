/// One value of a full-field wind grid (`eqn::field::TurbSimField`) at time `t` [s] and
/// lateral, vertical position (`y`, `z`) [m]: the component `which % 3` (u, v, w) of the
/// velocity [m/s], interpolated linearly in t and bilinearly in (y, z), or its partial
/// derivative in each variable whose bit is set in `which / 3` (1 = ∂t, 2 = ∂y, 4 = ∂z; each
/// at most once, as the interpolant is linear in each variable within a cell).
///
/// `grid` = [dt, dy, dz, y0, z0] [s, m, m, m, m] (y0, z0: the grid's lowest-left point),
/// `n` = [nt, nz, ny] (each ≥ 1), `periodic` wraps t with the period nt·dt, otherwise t is
/// held at the first and last samples; y and z are held at the grid's edges (derivative 0
/// there). `velocity` is [nt][nz][ny][3], row-major. Within a cell the derivative is the
/// cell's slope (on a grid line, the slope of the cell above). (This one source is compiled
/// into mbdc and copied into the emitted code, so both back ends compute the same bits.)
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn field_eval(which: u32, t: f64, y: f64, z: f64, grid: &[f64; 5], n: &[usize; 3], periodic: bool, velocity: &[f32]) -> f64 {
    let (nt, nz, ny) = (n[0], n[1], n[2]);
    let comp = (which % 3) as usize;
    let mask = which / 3;
    let s = if periodic { (t / grid[0]).rem_euclid(nt as f64) } else { t / grid[0] };
    let (it, wt) = field_axis(s, nt, periodic, mask & 1 != 0, grid[0]);
    let (iy, wy) = field_axis((y - grid[3]) / grid[1], ny, false, mask & 2 != 0, grid[1]);
    let (iz, wz) = field_axis((z - grid[4]) / grid[2], nz, false, mask & 4 != 0, grid[2]);
    let mut acc = 0.0;
    for a in 0..2 {
        for b in 0..2 {
            for c in 0..2 {
                let k = ((it[a] * nz + iz[b]) * ny + iy[c]) * 3 + comp;
                acc += wt[a] * (wz[b] * (wy[c] * velocity[k] as f64));
            }
        }
    }
    acc
}

/// The two grid indices and weights along one axis at the fractional index `s` of a grid of
/// `n` points spaced `h`: the interpolation weights (1 − f, f), or (−1/h, 1/h) for the
/// derivative. Outside the grid (or on a one-point axis) both indices are the edge point,
/// with weights (1, 0), or (0, 0) for the derivative. A periodic axis (s already wrapped into
/// [0, n)) joins the last point to the first. A NaN index gives NaN weights, never a bad index.
#[inline]
fn field_axis(s: f64, n: usize, periodic: bool, derivative: bool, h: f64) -> ([usize; 2], [f64; 2]) {
    let last = n - 1;
    let held = |i: usize| ([i, i], if derivative { [0.0, 0.0] } else { [1.0, 0.0] });
    if n == 1 {
        return held(0);
    }
    if !periodic {
        if s <= 0.0 {
            return held(0);
        }
        if s >= last as f64 {
            return held(last);
        }
    }
    let top = if periodic { last } else { last - 1 };
    // `as usize` saturates (NaN gives 0), and `min` keeps a rounded-up index in the grid.
    let i = (s.floor() as usize).min(top);
    let j = if i == last { 0 } else { i + 1 };
    let f = s - i as f64;
    let w = if derivative { [-1.0 / h, 1.0 / h] } else { [1.0 - f, f] };
    ([i, j], w)
}

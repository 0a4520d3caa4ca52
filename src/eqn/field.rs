//! Full-field wind in the equations: a grid of velocity samples over time and a plane,
//! evaluated by one operation (`Node::Field`).
//!
//! A TurbSim file holds 10⁴–10⁸ samples, far too many to unroll into DAG nodes. The grid is
//! plain data shared by the DAG, the tapes and both back ends; one evaluation
//! ([`field_eval`], the same source in mbdc and in the emitted code) finds the cell directly
//! (the grid is uniform: O(1) whatever its size) and interpolates linearly in time and
//! bilinearly in (y, z). Its partial derivatives are the same operation with derivative bits
//! set, so Jacobians of the aerodynamic loads stay symbolic.

pub use super::op::field_eval;

/// The velocity samples of a full-field wind file (TurbSim `.bts`, read by `wind::turbsim`).
///
/// Invariant (checked by [`TurbSimField::check`], which every constructor in `wind` calls):
/// nt, ny, nz ≥ 1; dt, dy, dz finite and > 0; `velocity.len()` = nt·nz·ny·3;
/// `tower.len()` = nt·n_tower·3.
#[derive(Clone, Debug, PartialEq)]
pub struct TurbSimField {
    /// Time step between samples [s].
    pub dt: f64,
    /// Lateral grid spacing [m].
    pub dy: f64,
    /// Vertical grid spacing [m].
    pub dz: f64,
    /// Lateral position of the grid's first column [m] (−(ny − 1)·dy/2: the grid is centred on y = 0).
    pub y0: f64,
    /// Height of the grid's lowest row above the ground [m].
    pub z0: f64,
    /// Columns (y), rows (z) and time samples.
    pub ny: usize,
    pub nz: usize,
    pub nt: usize,
    /// Mean wind speed at the hub, u_hub [m/s]: the speed of Taylor's frozen advection.
    pub mean_speed: f64,
    /// Hub height [m].
    pub hub_height: f64,
    /// Whether the series repeats with period nt·dt (TurbSim's ID 7) or not (ID 8).
    pub periodic: bool,
    /// Velocity (u, v, w) [m/s] in world axes (x downwind, y left, z up), [nt][nz][ny][3]
    /// row-major: sample (it, iz, iy), component k at ((it·nz + iz)·ny + iy)·3 + k.
    pub velocity: Vec<f32>,
    /// Points of the tower below the grid (TurbSim's tower output; not interpolated here).
    pub n_tower: usize,
    /// Their velocities [m/s], [nt][n_tower][3]; point i at height z0 − i·dz.
    pub tower: Vec<f32>,
    /// The file's description text (TurbSim writes its version and date).
    pub description: String,
}

/// Component and derivative bits of a field lookup: `which = component + 3·mask`.
pub const D_T: u32 = 1;
pub const D_Y: u32 = 2;
pub const D_Z: u32 = 4;

impl TurbSimField {
    /// Why the sizes or spacings break the type's invariant, if they do.
    pub fn check(&self) -> Result<(), String> {
        let positive =
            |name: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{name} = {v} (must be finite and positive)")) };
        positive("dt", self.dt)?;
        positive("dy", self.dy)?;
        positive("dz", self.dz)?;
        for (name, v) in [("y0", self.y0), ("z0", self.z0), ("mean speed", self.mean_speed), ("hub height", self.hub_height)] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} (must be finite)"));
            }
        }
        if self.nt == 0 || self.ny == 0 || self.nz == 0 {
            return Err(format!("a grid of {} × {} points over {} time steps (each must be at least 1)", self.ny, self.nz, self.nt));
        }
        let want = self.nt.checked_mul(self.nz).and_then(|n| n.checked_mul(self.ny)).and_then(|n| n.checked_mul(3));
        if want != Some(self.velocity.len()) {
            return Err(format!(
                "{} velocity values for {} × {} points over {} time steps",
                self.velocity.len(),
                self.ny,
                self.nz,
                self.nt
            ));
        }
        if self.nt.checked_mul(self.n_tower).and_then(|n| n.checked_mul(3)) != Some(self.tower.len()) {
            return Err(format!("{} tower values for {} tower points over {} time steps", self.tower.len(), self.n_tower, self.nt));
        }
        Ok(())
    }

    /// Component `which % 3` of the velocity [m/s] (or its derivatives, bits `which / 3`: see
    /// [`field_eval`]) at field time `t` [s] and grid position (y, z) [m].
    pub fn eval(&self, which: u32, t: f64, y: f64, z: f64) -> f64 {
        field_eval(which, t, y, z, &self.grid(), &self.sizes(), self.periodic, &self.velocity)
    }

    /// [dt, dy, dz, y0, z0], as [`field_eval`] takes them.
    pub fn grid(&self) -> [f64; 5] {
        [self.dt, self.dy, self.dz, self.y0, self.z0]
    }

    /// [nt, nz, ny], as [`field_eval`] takes them.
    pub fn sizes(&self) -> [usize; 3] {
        [self.nt, self.nz, self.ny]
    }

    /// The sample of component k at (it, iz, iy) [m/s].
    pub fn sample(&self, it: usize, iz: usize, iy: usize, k: usize) -> f32 {
        self.velocity[((it * self.nz + iz) * self.ny + iy) * 3 + k]
    }
}

//! Wind: full-field turbulence read from TurbSim files ([`turbsim`]) and its velocity at a
//! point of the model as DAG nodes ([`velocity_nodes`]). The IEC 61400-1 deterministic events
//! and shear profiles are `.mbd` functions in `stdlib/std/wind.mbd` (docs/physics.md, "Wind").

pub mod turbsim;

pub use crate::eqn::TurbSimField;
pub use turbsim::{read, write, TurbSimError};

use crate::eqn::{Dag, NodeId};
use std::sync::Arc;

/// The wind velocity [u, v, w] [m/s] of `field` at world point `p` = [x, y, z] [m] and time
/// `t` [s], in world axes (x downwind, y left, z up).
///
/// The grid lies in the rotor plane x = 0, its y axis along world y and centred on y = 0, its
/// heights those of the file. Taylor's frozen turbulence carries it downwind at the mean
/// speed U: the velocity at (x, y, z, t) is the grid's at (y, z) and time t − x/U (a field
/// with U = 0 is not advected). Periodic files wrap in time; non-periodic ones hold their
/// first and last samples before and after the series; outside the grid in y or z the
/// nearest edge value holds. Linear in time and bilinear in (y, z) between samples; the
/// derivatives (`eqn::deriv`) are those of this interpolant, constant within a cell.
pub fn velocity_nodes(dag: &mut Dag, field: &Arc<TurbSimField>, t: NodeId, p: [NodeId; 3]) -> [NodeId; 3] {
    let k = dag.field(field.clone());
    let tf = if field.mean_speed != 0.0 {
        let u = dag.constant(field.mean_speed);
        let delay = dag.div(p[0], u);
        dag.sub(t, delay)
    } else {
        t
    };
    [0, 1, 2].map(|c| dag.field_lookup(k, c, tf, p[1], p[2]))
}

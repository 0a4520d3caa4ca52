//! Validation of the solvers against analytic results and conservation laws. Every test names
//! its source and explains its tolerance.

#[path = "../common/mod.rs"]
mod common;

mod aero;
mod aero_loads;
mod aero_tower;
mod beams;
mod constrained;
mod controller_states;
mod couplers;
mod elements;
mod events;
mod fe_mesh;
mod flexible;
mod flexible_mechanisms;
mod floquet;
mod ground;
mod half_model;
mod implicit;
mod joint_loads;
mod joints;
mod lift;
mod lift_landing;
mod linear;
mod nastran;
mod nastran_plate;
mod nrel5mw;
mod outputs;
mod reports;
mod rigid;
mod sparse_eigen;
mod std_components;
mod tire_friction;
mod transport3d;
mod turbine_control;
mod wind;

//! Rotor aerodynamics: airfoil polars, blade stations and the steady blade-element momentum
//! (BEM) solution of a rotor in uniform axial wind.
//!
//! Plain data in SI units, read by the elaborator (`sema::aero`) and solved by the
//! `performance` analysis (`analysis::performance`); nothing here knows the language.
//!
//! The formulation follows CCBlade (S. A. Ning, "A simple solution method for the blade
//! element momentum equations with guaranteed convergence", Wind Energy 17 (2014)
//! 1327–1345, and its reference implementation in WISDEM): one residual in the inflow angle
//! φ per station, solved by bracketed root finding ([`bem`]); Prandtl tip and hub losses; the
//! Buhl (2005) high-induction correction; loads integrated along the blade by the trapezoid
//! rule with zero load at the hub and at the tip ([`rotor`]).
//!
//! Geometry (as CCBlade and AeroDyn): a station's radius r = `hub_radius` + span is measured
//! along the (straight, coned) blade from the rotor apex; its distance from the shaft axis is
//! r·cos(precone). Wind is axial and uniform (no tilt, yaw or shear).

pub mod bem;
pub mod polar;
pub mod rotor;
pub mod tower;

pub use bem::{Options, StationSolution};
pub use polar::{Interpolation, Polar, PolarError};
pub use rotor::{OperatingPoint, Rotor, RotorError, RotorLoads, Station};
pub use tower::{Tower, TowerError};

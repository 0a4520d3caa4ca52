//! The equation representation: a hash-consed expression DAG with constant folding, symbolic
//! differentiation and a stable text dump. Every later stage (formulation, both back ends,
//! the solvers' Jacobians) works on it.

pub mod dag;
pub mod deriv;
pub mod field;
pub mod op;
pub mod print;
pub mod table;

pub use dag::{Dag, Node, NodeId, Var};
pub use field::TurbSimField;
pub use op::{BinOp, UnOp};
pub use table::PPoly;

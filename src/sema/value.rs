//! Values of the elaborator: what an expression evaluates to at compile time.
//!
//! Numbers are DAG nodes with a dimension (constants fold, parameters stay symbolic).
//! A constant 0 without a unit fits any dimension, so `[0, 3.6 m]` is a length vector.

use super::hir::{BodyRef, PointRef};
use super::units::Dim;
use crate::eqn::{Dag, NodeId};
use crate::source::FileId;

/// Something a name can refer to in a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entity {
    Body(BodyRef),
    Joint(usize),
    Spring(usize),
    Output(usize),
    Runway(usize),
    Contact(usize),
    /// A coupler between two joints.
    Coupler(usize),
    /// Rotor aerodynamics on blades (`aero`).
    Aero(usize),
    /// Airframe aerodynamics from coefficients (`aerodynamics`).
    Airframe(usize),
    /// A component instance (index into the model's instances).
    Instance(usize),
}

/// A function value.
#[derive(Clone, Debug, PartialEq)]
pub enum Callable {
    Builtin(&'static str),
    /// A `fn` item: module index and item index.
    User {
        module: usize,
        item: usize,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Num(NodeId, Dim),
    /// A vector; every element has the dimension.
    Vector(Vec<NodeId>, Dim),
    /// A matrix as rows; every element has the dimension.
    Matrix(Vec<Vec<NodeId>>, Dim),
    /// 1.0 or 0.0 (constant or symbolic).
    Bool(NodeId),
    Str(String),
    Record(Vec<(String, Value)>),
    Entity(Entity),
    Point(PointRef),
    Func(Callable),
    /// A module (`use std::shapes` makes `shapes` one).
    Module(usize, FileId),
}

impl Value {
    /// A word for messages: "a scalar length (m)", "a 3-vector", "a body".
    pub fn describe(&self) -> String {
        match self {
            Value::Num(_, d) => d.describe(),
            Value::Vector(v, d) => format!("a {}-vector ({})", v.len(), d.si_unit()),
            Value::Matrix(m, _) => format!("a {}×{} matrix", m.len(), m.first().map_or(0, |r| r.len())),
            Value::Bool(_) => "a boolean".into(),
            Value::Str(_) => "a string".into(),
            Value::Record(_) => "a record".into(),
            Value::Entity(Entity::Body(BodyRef::Ground)) => "the ground".into(),
            Value::Entity(Entity::Body(_)) => "a body".into(),
            Value::Entity(Entity::Joint(_)) => "a joint".into(),
            Value::Entity(Entity::Spring(_)) => "a spring-damper".into(),
            Value::Entity(Entity::Output(_)) => "an output".into(),
            Value::Entity(Entity::Runway(_)) => "a runway".into(),
            Value::Entity(Entity::Contact(_)) => "a contact".into(),
            Value::Entity(Entity::Coupler(_)) => "a coupler".into(),
            Value::Entity(Entity::Aero(_)) => "an aero element".into(),
            Value::Entity(Entity::Airframe(_)) => "an aerodynamics element".into(),
            Value::Entity(Entity::Instance(_)) => "a component instance".into(),
            Value::Point(_) => "a point".into(),
            Value::Func(_) => "a function".into(),
            Value::Module(..) => "a module".into(),
        }
    }

    /// The dimension of a numeric value.
    pub fn dim(&self) -> Option<Dim> {
        match self {
            Value::Num(_, d) | Value::Vector(_, d) | Value::Matrix(_, d) => Some(*d),
            _ => None,
        }
    }

    /// All nodes of a numeric value.
    pub fn nodes(&self) -> Vec<NodeId> {
        match self {
            Value::Num(n, _) | Value::Bool(n) => vec![*n],
            Value::Vector(v, _) => v.clone(),
            Value::Matrix(m, _) => m.iter().flatten().copied().collect(),
            Value::Record(fields) => fields.iter().flat_map(|(_, v)| v.nodes()).collect(),
            Value::Point(p) => p.offset.to_vec(),
            _ => Vec::new(),
        }
    }
}

/// Is this a unitless literal zero (or all zeros), which fits any dimension?
pub fn is_bare_zero(dag: &Dag, v: &Value) -> bool {
    match v {
        Value::Num(n, d) => *d == Dim::NONE && dag.is_zero(*n),
        Value::Vector(e, d) => *d == Dim::NONE && e.iter().all(|n| dag.is_zero(*n)),
        Value::Matrix(m, d) => *d == Dim::NONE && m.iter().flatten().all(|n| dag.is_zero(*n)),
        _ => false,
    }
}

/// The common dimension of two operands that must agree, or `None` when they do not.
/// A bare zero takes the other operand's dimension.
pub fn unify(dag: &Dag, a: &Value, b: &Value) -> Option<Dim> {
    let (da, db) = (a.dim()?, b.dim()?);
    if da.compatible(db) {
        // Keep the angle exponent of the side that has one, for printing.
        return Some(if da.angle != 0 { da } else { db });
    }
    if is_bare_zero(dag, a) {
        return Some(db);
    }
    if is_bare_zero(dag, b) {
        return Some(da);
    }
    None
}

//! The abstract syntax tree: what the user wrote, with a [`Span`] on every node.
//!
//! Invariant: the tree is exactly the text's structure. Nothing is resolved, evaluated or
//! checked here beyond the grammar; `sema` does that.

use crate::source::Span;

/// A name as written, with its place.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// One parsed source file.
#[derive(Clone, Debug)]
pub struct File {
    pub items: Vec<Item>,
    pub span: Span,
}

/// A top-level item.
#[derive(Clone, Debug)]
pub enum Item {
    Use(UseDecl),
    Const(ConstDecl),
    Fn(FnDecl),
    Model(ModelDecl),
    Component(ComponentDecl),
    /// `airfoil NAME { … }`: a polar table.
    Airfoil(AeroDecl),
    /// `rotor NAME { … }`: blades for blade-element momentum.
    Rotor(AeroDecl),
    Analysis(AnalysisDecl),
}

/// `airfoil NAME { … }` or `rotor NAME { … }`: a named block of properties.
#[derive(Clone, Debug)]
pub struct AeroDecl {
    pub name: Ident,
    pub body: Block,
    pub span: Span,
}

/// What a `use` names.
#[derive(Clone, Debug)]
pub enum UseTarget {
    /// `use "./parts.mbd"`: a file relative to the importing one.
    File { path: String, span: Span },
    /// `use std::shapes`, `use std::shapes::rod`, `…::*`, `…::{a, b}`.
    Path { segments: Vec<Ident>, tail: UseTail },
}

/// The end of a `use` path.
#[derive(Clone, Debug)]
pub enum UseTail {
    /// The path itself names a module or an item.
    None,
    /// `::*`
    Glob(Span),
    /// `::{a, b}`
    Group(Vec<Ident>),
}

#[derive(Clone, Debug)]
pub struct UseDecl {
    pub target: UseTarget,
    pub alias: Option<Ident>,
    pub span: Span,
}

/// A dimension annotation on a `const`, `param` or function parameter.
#[derive(Clone, Debug)]
pub struct TypeAnn {
    /// `None` for dimensionless (`1`) and for a model element (`element`).
    pub unit: Option<UnitExpr>,
    /// `[unit]`: a vector.
    pub vector: bool,
    /// `body`, `point`, `joint`, `runway`: a component parameter that is a model element.
    pub element: Option<ElementAnn>,
    pub span: Span,
}

/// The kind of model element a component parameter connects to (a port).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementAnn {
    Body,
    Point,
    Joint,
    Runway,
}

impl ElementAnn {
    pub fn word(self) -> &'static str {
        match self {
            ElementAnn::Body => "body",
            ElementAnn::Point => "point",
            ElementAnn::Joint => "joint",
            ElementAnn::Runway => "runway",
        }
    }
}

#[derive(Clone, Debug)]
pub struct ConstDecl {
    pub name: Ident,
    pub ty: Option<TypeAnn>,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct FnParam {
    pub name: Ident,
    pub ty: Option<TypeAnn>,
    pub default: Option<Expr>,
}

#[derive(Clone, Debug)]
pub struct FnDecl {
    pub name: Ident,
    pub params: Vec<FnParam>,
    pub body: Expr,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct ModelDecl {
    pub name: Ident,
    /// `model NAME(modes = 6) { … }`: compile-time arguments, each with a default.
    pub params: Vec<FnParam>,
    pub body: Block,
    pub span: Span,
}

/// `component NAME(params) { … }`.
#[derive(Clone, Debug)]
pub struct ComponentDecl {
    pub name: Ident,
    pub params: Vec<FnParam>,
    pub body: Block,
    pub span: Span,
}

/// `KIND NAME on MODEL { … }`, e.g. `simulate swing on Pendulum { … }`.
#[derive(Clone, Debug)]
pub struct AnalysisDecl {
    pub kind: Ident,
    pub name: Ident,
    /// The model, possibly through a module alias: `Pendulum` or `lib::Pendulum`.
    pub model: Vec<Ident>,
    /// `on Aircraft(modes = 2)`: the model's compile-time arguments (`None` without parentheses).
    pub model_args: Option<Vec<Arg>>,
    pub body: Block,
    pub span: Span,
}

/// A braced statement list.
#[derive(Clone, Debug)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    pub span: Span,
}

/// A declared name with an optional index (`link[i]`).
#[derive(Clone, Debug)]
pub struct DeclName {
    pub ident: Ident,
    pub index: Option<Box<Expr>>,
    pub span: Span,
}

/// A call argument: positional or `name = value`.
#[derive(Clone, Debug)]
pub struct Arg {
    pub name: Option<Ident>,
    pub value: Expr,
    pub span: Span,
}

/// An action of a `when` event, applied at the event time in the order written.
#[derive(Clone, Debug)]
pub enum WhenAction {
    /// `stop`: the run ends at the event.
    Stop(Span),
    /// `record`: the event time and every output's value go to the results.
    Record(Span),
    /// `set NAME = expr`: a parameter's value from the event on.
    Set { name: Ident, value: Expr, span: Span },
}

/// An item of a `record` list.
#[derive(Clone, Debug)]
pub enum RecordItem {
    /// `*`: every output.
    All(Span),
    /// `name`, `name[3]` or `name[*]` (`index = Some(None)`), after the instances it belongs
    /// to (`gear[0].stroke`: `prefix = [(gear, Some(0))]`).
    Name { prefix: Vec<(Ident, Option<Expr>)>, name: Ident, index: Option<Option<Expr>>, span: Span },
}

#[derive(Clone, Debug)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum StmtKind {
    Param {
        name: Ident,
        ty: Option<TypeAnn>,
        value: Expr,
    },
    Const {
        name: Ident,
        ty: Option<TypeAnn>,
        value: Expr,
    },
    Body {
        name: DeclName,
        kind: Ident,
        body: Option<Block>,
    },
    Joint {
        name: DeclName,
        kind: Ident,
        args: Vec<Arg>,
        args_span: Span,
        body: Option<Block>,
    },
    /// `on = Some(joint)` for a spring on a joint; otherwise `args` are the two points.
    Spring {
        name: DeclName,
        on: Option<Expr>,
        args: Vec<Arg>,
        body: Option<Block>,
    },
    Output {
        name: DeclName,
        value: Expr,
        unit: Option<UnitExpr>,
    },
    /// `input NAME = force(…) | torque(…) { value = … }`.
    Input {
        name: DeclName,
        target: Expr,
        body: Option<Block>,
    },
    /// `state NAME { … }`.
    State {
        name: DeclName,
        body: Block,
    },
    /// `coupler NAME(input, output) { ratio = … }`.
    Coupler {
        name: DeclName,
        args: Vec<Arg>,
        body: Block,
    },
    /// `aero NAME(blade, blade, …) { rotor = …, hub = …, wind = … }`.
    Aero {
        name: DeclName,
        args: Vec<Arg>,
        body: Block,
    },
    /// `aerodynamics NAME(body_or_point) { area = …, cl = …, … }`.
    Aerodynamics {
        name: DeclName,
        args: Vec<Arg>,
        body: Block,
    },
    /// `runway NAME { … }`.
    Runway {
        name: DeclName,
        body: Block,
    },
    /// `contact NAME: wheel(…) { … }`.
    Contact {
        name: DeclName,
        kind: Ident,
        args: Vec<Arg>,
        args_span: Span,
        body: Option<Block>,
    },
    Point {
        name: DeclName,
        value: Expr,
        /// Properties of the point (a lumped mass at a node of a flexible body).
        body: Option<Block>,
    },
    /// `instance NAME = Component(args)`.
    Instance {
        name: DeclName,
        component: Vec<Ident>,
        args: Vec<Arg>,
        args_span: Span,
    },
    /// `group NAME = [outputs]`: a named list of outputs.
    Group {
        name: DeclName,
        items: Vec<RecordItem>,
    },
    /// `if cond { … } else { … }`: statements that exist only when the condition holds
    /// (`otherwise` is empty without `else`; `else if` is a nested `If` in it).
    If {
        cond: Expr,
        then: Block,
        otherwise: Option<Block>,
    },
    For {
        var: Ident,
        start: Expr,
        end: Expr,
        body: Block,
    },
    Set {
        name: Ident,
        value: Expr,
    },
    Initial {
        target: Expr,
        value: Expr,
    },
    Record {
        every: Option<Expr>,
        items: Option<Vec<RecordItem>>,
    },
    /// `report { … }` of a `simulate` analysis: its properties.
    Report {
        body: Block,
    },
    /// `when [NAME:] CONDITION { ACTIONS }`: an event of a `simulate` analysis.
    When {
        name: Option<Ident>,
        condition: Expr,
        actions: Vec<WhenAction>,
    },
    Property {
        key: Ident,
        value: Expr,
    },
    /// `node NAME = position` in a `mesh { … }` block.
    Node {
        name: DeclName,
        value: Expr,
    },
    /// `KIND(args)` in a `mesh { … }` block: an element (`beam3d`, `rod`, `shell`, `spring`,
    /// `mass`, `rigid`) or a constraint (`fix`).
    MeshElement {
        kind: Ident,
        args: Vec<Arg>,
        args_span: Span,
    },
}

/// One factor of a unit: `m^2` is `{ name: "m", exponent: 2 }`; after `/` the exponent is
/// negated by the parser, so a unit is always a plain product.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitFactor {
    pub name: Ident,
    pub exponent: i32,
}

/// A unit as written: `N*s/m` → `[N^1, s^1, m^-1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitExpr {
    pub factors: Vec<UnitFactor>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
    /// `body @ offset`
    At,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::And => "&&",
            BinOp::Or => "||",
            BinOp::At => "@",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Clone, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum ExprKind {
    /// A number with an optional unit.
    Number {
        value: f64,
        unit: Option<UnitExpr>,
    },
    /// `[a, b, c]` with an optional unit that scales every element.
    Vector {
        elems: Vec<Expr>,
        unit: Option<UnitExpr>,
    },
    Bool(bool),
    Str(String),
    /// `name` or `module::name`.
    Path(Vec<Ident>),
    Unary {
        op: UnOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    Call {
        callee: Box<Expr>,
        args: Vec<Arg>,
    },
    Field {
        base: Box<Expr>,
        field: Ident,
    },
    Index {
        base: Box<Expr>,
        index: Box<Expr>,
    },
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
    Record(Vec<(Ident, Expr)>),
    /// `mesh { … }`: a finite-element mesh written in the language (its statements).
    Mesh(Block),
}

impl Expr {
    /// Does a unit appear anywhere in the expression (`20 deg`, `[1, 2] m`, `(a + b) s`)?
    pub fn mentions_unit(&self) -> bool {
        match &self.kind {
            ExprKind::Number { unit, .. } => unit.is_some(),
            ExprKind::Vector { elems, unit } => unit.is_some() || elems.iter().any(Expr::mentions_unit),
            ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::Path(_) => false,
            ExprKind::Unary { operand, .. } => operand.mentions_unit(),
            ExprKind::Binary { lhs, rhs, .. } => lhs.mentions_unit() || rhs.mentions_unit(),
            ExprKind::Call { callee, args } => callee.mentions_unit() || args.iter().any(|a| a.value.mentions_unit()),
            ExprKind::Field { base, .. } => base.mentions_unit(),
            ExprKind::Index { base, index } => base.mentions_unit() || index.mentions_unit(),
            ExprKind::If { cond, then, otherwise } => cond.mentions_unit() || then.mentions_unit() || otherwise.mentions_unit(),
            ExprKind::Record(fields) => fields.iter().any(|(_, e)| e.mentions_unit()),
            ExprKind::Mesh(_) => true,
        }
    }

    /// A plain number, possibly negated, without a unit: its value.
    pub fn bare_number(&self) -> Option<f64> {
        match &self.kind {
            ExprKind::Number { value, unit: None } => Some(*value),
            ExprKind::Unary { op: UnOp::Neg, operand } => operand.bare_number().map(|v| -v),
            _ => None,
        }
    }
}

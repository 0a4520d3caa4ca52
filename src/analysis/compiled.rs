//! The compiled artefact: a program with the equations and tapes of its models, built once by
//! one builder ([`build`]) with the needs its analyses state, then shared read-only by every
//! run. A run's own state (parameter values, the evaluator's scratch, the integrator's
//! history) lives in the run (`solve::dynamics::Dynamics`), as MuJoCo separates `mjModel`
//! from `mjData`.

use crate::backend::tape::{Layout, Tape};
use crate::diag::Diagnostics;
use crate::formulate::implicit::{self, Roots};
use crate::formulate::{formulate, System};
use crate::model::{self, Model};
use crate::sema::hir::{self, Program};
use crate::solve::dynamics::{ConstraintTapes, ImplicitTapes, Tapes};
use crate::solve::linear::{InputColumn, LinearTapes};
use crate::source::{FileId, SourceMap};
use crate::timings::Timings;

/// What the analyses of a model need of its equations beyond the derivative tapes every run
/// uses. Each analysis kind states its own (`Analysis::needs`); a model is built with the
/// union over the analyses that run it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs {
    /// The equations of motion at all (a `modes` analysis needs only the finite-element model).
    pub equations: bool,
    /// The residual form r = M u̇ + c − Q + Gᵀλ and its Jacobians (implicit integrators,
    /// equilibria, linear models).
    pub residual: bool,
    /// The Jacobians of a linear model: inputs, outputs, kinematic and curvature terms.
    pub linear: bool,
}

impl Needs {
    /// The derivative tapes only: what explicit simulation and `mbdc eqs` use.
    pub const EQUATIONS: Needs = Needs { equations: true, residual: false, linear: false };

    /// Both sets of needs.
    pub fn union(self, other: Needs) -> Needs {
        Needs {
            equations: self.equations || other.equations,
            residual: self.residual || other.residual,
            linear: self.linear || other.linear,
        }
    }
}

/// A model's tree, equations and tapes.
///
/// Invariant: `tapes` are scheduled from `system`, which is the formulation of `model`;
/// `residual_tapes` (when built) are `tapes` plus the residual form; `linear` (when built)
/// holds the Jacobian tapes of the same system.
pub struct Built {
    pub model: Model,
    pub system: System,
    /// The derivative, output, energy, mass and constraint tapes.
    pub tapes: Tapes,
    /// `tapes` with the residual tapes added (for implicit integration and equilibria).
    residual_tapes: Option<Tapes>,
    linear: Option<LinearJacobians>,
}

impl Built {
    /// The tapes of an evaluator: with the residual form when `residual`, which the model must
    /// have been built for; `None` when it was not.
    pub fn tapes_for(&self, residual: bool) -> Option<&Tapes> {
        if residual {
            self.residual_tapes.as_ref()
        } else {
            Some(&self.tapes)
        }
    }

    /// The Jacobian tapes of a linear model (`with_outputs`: the output Jacobians, for C and
    /// D), when the model was built for linear analyses.
    pub fn linear_tapes(&self, with_outputs: bool) -> Option<LinearTapes<'_>> {
        let l = self.linear.as_ref()?;
        Some(LinearTapes {
            outputs: if with_outputs { Some(&l.outputs) } else { None },
            inputs: l.inputs.as_ref(),
            n_loads: l.n_loads,
            columns: l.columns.clone(),
            kinematics: l.kinematics.as_ref(),
            curvature: l.curvature.as_ref(),
            states: l.states.as_ref(),
        })
    }
}

/// The Jacobian tapes of linear models (see `formulate::implicit`).
struct LinearJacobians {
    outputs: Tape,
    inputs: Option<Tape>,
    kinematics: Option<Tape>,
    curvature: Option<Tape>,
    states: Option<Tape>,
    n_loads: usize,
    columns: Vec<InputColumn>,
}

/// The input layout every tape of a system shares: t, q, u, u̇, p, λ.
fn layout(sys: &System) -> Layout {
    Layout { nq: sys.nq, nu: sys.nu, np: sys.np, nl: sys.constraints.len(), nz: sys.nz }
}

/// Schedules derived equations over the system's inputs.
fn schedule(sys: &System, r: &Roots) -> Tape {
    Tape::build(r.name, &r.dag, layout(sys), &r.roots)
}

/// The tapes every run of the system uses.
fn derivative_tapes(sys: &System) -> Tapes {
    let layout = layout(sys);
    let mut roots = sys.udot.clone();
    roots.extend(&sys.qdot);
    roots.extend(&sys.pivots);
    roots.extend(sys.guards.iter().map(|g| g.node));
    let c = &sys.constraints;
    if !c.is_empty() {
        roots.extend(&sys.mass);
        roots.extend(&c.jac_u);
        roots.extend(&c.gamma);
    }
    // ż last, so that the offsets of everything before it do not depend on the states.
    roots.extend(&sys.zdot);
    let constraints = (!c.is_empty()).then(|| {
        let mut acc = c.jac_u.clone();
        acc.extend(&c.gamma);
        let mut pos = c.phi.clone();
        pos.extend(&c.jac_q);
        pos.extend(&c.phi_t);
        pos.extend(&c.jac_u);
        ConstraintTapes {
            acceleration: Tape::build("constraint_acceleration", &sys.dag, layout, &acc),
            position: Tape::build("constraint_position", &sys.dag, layout, &pos),
        }
    });
    Tapes {
        dynamics: Tape::build("dynamics", &sys.dag, layout, &roots),
        outputs: Tape::build("outputs", &sys.dag, layout, &sys.outputs),
        energy: Tape::build("energy", &sys.dag, layout, &[sys.kinetic, sys.potential]),
        mass: Tape::build("mass", &sys.dag, layout, &sys.mass),
        constraints,
        implicit: None,
    }
}

/// Does q̇ = N(q) u have N depending on q (ball and free joints)? Their linear models at
/// moving states need the kinematic terms.
fn moving_rotations(sys: &System) -> bool {
    sys.dag.depends_on(&sys.qdot, |v| matches!(v, crate::eqn::Var::Q(_)))
}

/// The Jacobian tapes of linear models of a system.
fn linear_jacobians(model: &Model, sys: &System) -> LinearJacobians {
    let (columns, load_params) = LinearTapes::columns_of(model);
    let moving = moving_rotations(sys);
    // Moving loops, and moving ball or free joints with any constraint rows, need the rows'
    // curvature.
    let loops = sys.constraints.rows.iter().any(|r| matches!(r.owner, crate::formulate::constraints::RowOwner::Loop(_)));
    LinearJacobians {
        outputs: schedule(sys, &implicit::output_jacobian(sys, &load_params)),
        inputs: (!load_params.is_empty()).then(|| schedule(sys, &implicit::input_jacobian(model, &load_params))),
        kinematics: moving.then(|| schedule(sys, &implicit::kinematic_terms(sys))),
        curvature: (loops || (moving && !sys.constraints.is_empty())).then(|| schedule(sys, &implicit::curvature(sys))),
        states: (sys.nz > 0).then(|| schedule(sys, &implicit::state_jacobian(sys, &load_params))),
        n_loads: load_params.len(),
        columns,
    }
}

/// Lowers, formulates and schedules model `index` of a program with what `needs` names.
pub fn build(program: &Program, index: usize, needs: Needs) -> Result<Built, Diagnostics> {
    build_with_columns(program, index, needs, |_, _| Vec::new())
}

/// [`build`], with more result columns appended to the system before its tapes are scheduled:
/// `extra` adds nodes over t, q, u and p to the system's DAG and returns them with their
/// columns (what the 3-D viewer records: body poses, modal coordinates). They come after
/// every column of the model, so no column of its outputs or events moves.
pub fn build_with_columns(
    program: &Program,
    index: usize,
    needs: Needs,
    extra: impl FnOnce(&Model, &mut crate::eqn::Dag) -> Vec<(crate::eqn::NodeId, crate::formulate::Column)>,
) -> Result<Built, Diagnostics> {
    let model = model::lower(program, index)?;
    let mut system = formulate(&model);
    for (node, column) in extra(&model, &mut system.dag) {
        system.outputs.push(node);
        system.columns.push(column);
    }
    let tapes = derivative_tapes(&system);
    let residual_tapes = (needs.residual || needs.linear).then(|| {
        let r = implicit::residual_jacobian(&model);
        let mut t = tapes.clone();
        t.implicit = Some(ImplicitTapes {
            residual: Tape::build("residual", &r.dag, layout(&system), &r.residual),
            jacobian: Tape::build("jacobian", &r.dag, layout(&system), &r.jacobian),
        });
        t
    });
    let linear = needs.linear.then(|| linear_jacobians(&model, &system));
    Ok(Built { model, system, tapes, residual_tapes, linear })
}

/// A file that compiled: its sources, its warnings and its program.
pub struct Session {
    pub sources: SourceMap,
    /// Warnings (a session has no errors).
    pub diags: Diagnostics,
    /// The file that was read.
    pub root: FileId,
    pub program: Program,
    /// Time spent parsing and checking it.
    pub timings: Timings,
}

/// A file whose compilation (or whose models' building) failed: the errors, and the sources
/// to render them with.
pub struct Failed {
    pub sources: SourceMap,
    pub diags: Diagnostics,
    /// The file that was read (`None`: it could not be read).
    pub root: Option<FileId>,
}

/// A compiled program with the equations of every model its analyses run: the immutable
/// artefact the analyses take by reference.
///
/// Invariant: `built[i]` is `Some` exactly for the models whose (selected) analyses need
/// equations ([`needs_of_model`]), built with the union of those needs; an analysis that runs
/// finds its model built for it (E0799 otherwise).
pub struct Compiled {
    pub sources: SourceMap,
    /// Warnings of compiling and building.
    pub diags: Diagnostics,
    pub root: FileId,
    pub program: Program,
    /// Time spent parsing, checking and building it.
    pub timings: Timings,
    built: Vec<Option<Built>>,
}

/// What the analyses on model `i` need (a model without analyses is built for its
/// equations, so that `mbdc check` validates them; a flexible model whose analyses are all
/// `modes` analyses needs no equations).
pub fn needs_of_model(program: &Program, i: usize) -> Needs {
    let mut needs = Needs::default();
    let mut any = false;
    for a in program.analyses.iter().filter(|a| a.model == i) {
        any = true;
        needs = needs.union(super::registry::of(&a.kind).needs(a));
    }
    let flexible = program.models[i].bodies.iter().any(|b| b.flexible.is_some());
    if !any && !flexible {
        needs = Needs::EQUATIONS;
    }
    needs
}

impl Compiled {
    /// Builds every model the analyses need, and the models without analyses (as `mbdc
    /// check` does); the errors of any model that cannot be built fail the whole file.
    pub fn build(session: Session) -> Result<Compiled, Failed> {
        Compiled::build_with(session, needs_of_model)
    }

    /// Builds what the analyses `keep` selects need, and nothing else (a subcommand that runs
    /// some kinds, `--analysis NAME`).
    pub fn build_selected(session: Session, keep: &dyn Fn(&hir::Analysis) -> bool) -> Result<Compiled, Failed> {
        Compiled::build_with(session, |program, i| {
            program
                .analyses
                .iter()
                .filter(|a| a.model == i && keep(a))
                .fold(Needs::default(), |n, a| n.union(super::registry::of(&a.kind).needs(a)))
        })
    }

    fn build_with(session: Session, needs_of: impl Fn(&Program, usize) -> Needs) -> Result<Compiled, Failed> {
        let Session { sources, mut diags, root, program, mut timings } = session;
        let start = std::time::Instant::now();
        let mut built = Vec::new();
        for i in 0..program.models.len() {
            let needs = needs_of(&program, i);
            if !needs.equations {
                built.push(None);
                continue;
            }
            match build(&program, i, needs) {
                Ok(b) => built.push(Some(b)),
                Err(d) => {
                    diags.extend(d);
                    built.push(None);
                }
            }
        }
        timings.build = crate::timings::since(start);
        diags.suppress_lints_after_errors();
        if diags.has_errors() {
            return Err(Failed { sources, diags, root: Some(root) });
        }
        Ok(Compiled { sources, diags, root, program, timings, built })
    }

    /// The artefact of a check, where models that failed to build are left out (their errors
    /// are in `diags`).
    pub(super) fn from_parts(
        sources: SourceMap,
        diags: Diagnostics,
        root: FileId,
        program: Program,
        timings: Timings,
        built: Vec<Option<Built>>,
    ) -> Compiled {
        Compiled { sources, diags, root, program, timings, built }
    }

    /// The sources, diagnostics and timings, for rendering after a check.
    pub(super) fn into_parts(self) -> (SourceMap, Diagnostics, Timings) {
        (self.sources, self.diags, self.timings)
    }

    /// The built equations of model `i` (`None` for a model only `modes` analyses use).
    pub fn model(&self, i: usize) -> Option<&Built> {
        self.built.get(i).and_then(Option::as_ref)
    }

    /// Every built model.
    pub fn models(&self) -> impl Iterator<Item = &Built> {
        self.built.iter().flatten()
    }

    /// The name of the file that was compiled.
    pub fn file_name(&self) -> String {
        self.sources.get(self.root).name.clone()
    }
}

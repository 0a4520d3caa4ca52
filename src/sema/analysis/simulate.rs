//! Elaboration of `simulate` analyses: duration, solver settings, start, recording and the
//! `report { … }` of spectra and peaks.

use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::kinds::JointKind;
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, Method, SolverSettings};
use crate::sema::model::Props;
use crate::sema::units::Dim;
use crate::sema::value::{Entity, Value};
use crate::source::Span;
use crate::syntax::ast::{self, ExprKind, StmtKind};

impl<'a> Elaborator<'a> {
    pub(super) fn simulate(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl) -> R<hir::Simulate> {
        // Names of the model first, then those of the analysis' own file.
        let cx = Cx::model(module, m);
        let props = self.props(
            "a simulate analysis",
            &a.body.stmts,
            &[],
            &["duration", "solver", "rtol", "atol", "max_step", "first_step", "max_steps", "start", "ground_speed"],
        );
        let (start, turning, steady) = match props.get("start") {
            Some((_, e)) => self.simulation_start(m, e, &cx)?,
            None => (hir::Start::Given, Vec::new(), false),
        };
        let mut failed = false;
        let mut solver = SolverSettings::default();
        let duration = match props.get("duration") {
            Some((k, e)) => self.positive_constant(e, &cx, Dim::TIME, k.span, "the duration").unwrap_or_else(|_| {
                failed = true;
                1.0
            }),
            None => {
                self.error(
                    Diagnostic::error(Code::MissingProperty, format!("simulation `{}` has no `duration`", a.name.name))
                        .at(a.name.span, "how long to simulate?")
                        .hint("add e.g. `duration = 10 s`"),
                );
                failed = true;
                1.0
            }
        };
        failed |= self.step_settings(&props, &cx, &mut solver).is_err();
        let Statements { sets, initial, record_every, record, record_span, events, event_outputs } =
            self.simulation_statements(m, a, &cx, &mut failed);
        if let Some(ms) = solver.max_step {
            if ms > duration {
                solver.max_step = Some(duration);
            }
        }
        if let Some(every) = record_every {
            if every > duration {
                self.error(
                    Diagnostic::error(
                        Code::BadDuration,
                        format!("the sampling interval ({every} s) is longer than the duration ({duration} s)"),
                    )
                    .at(record_span.unwrap_or(a.name.span), "records nothing after the start"),
                );
                failed = true;
            } else if duration / every > 1e8 {
                self.error(
                    Diagnostic::error(Code::BadDuration, format!("{:.0} samples would be recorded", duration / every))
                        .at(record_span.unwrap_or(a.name.span), "too many samples")
                        .hint("record less often: the limit is 10^8 samples"),
                );
                failed = true;
            }
        }
        if failed {
            return Err(Reported);
        }
        let mut report = None;
        for s in &a.body.stmts {
            if let StmtKind::Report { body } = &s.kind {
                if report.is_some() {
                    return Err(
                        self.error(Diagnostic::error(Code::DuplicateProperty, "`report` is given twice").at(s.span, "a second report"))
                    );
                }
                report = Some(self.report(m, body, s.span, &cx, duration)?);
            }
        }
        let mut ground_speed = None;
        if let Some((k, e)) = props.get("ground_speed") {
            if self.models[m].runways.is_empty() {
                self.error(
                    Diagnostic::error(Code::UnknownProperty, format!("`ground_speed` in `{}`, but its model has no runway", a.name.name))
                        .at(k.span, "nothing rolls")
                        .hint("declare `runway NAME { … }` and a `contact` on it in the model"),
                );
                return Err(Reported);
            }
            ground_speed = Some(self.ground_speed(e, k.span, &cx)?);
        }
        Ok(hir::Simulate {
            duration,
            sets,
            initial,
            solver,
            record_every,
            record,
            start,
            turning,
            steady,
            report,
            ground_speed,
            events,
            event_outputs,
        })
    }

    /// `report { signals, from, segment, overlap, bands, comfort, plot }` of a simulation; the
    /// signals and comfort axes name result columns of the model's outputs.
    pub(super) fn report(&mut self, m: usize, body: &'a ast::Block, span: Span, cx: &Cx, duration: f64) -> R<hir::Report> {
        for s in &body.stmts {
            if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties belong in a report block").at(s.span, "not allowed here"),
                );
            }
        }
        let props = self.props("a report", &body.stmts, &[], &["signals", "from", "segment", "overlap", "bands", "comfort", "plot"]);
        // The result columns of the model: outputs, vector outputs by component.
        let columns: Vec<String> = self.models[m]
            .outputs
            .iter()
            .filter_map(|o| if let crate::sema::eval::Lazy::Done(o) = &o.state { Some(o.columns()) } else { None })
            .flatten()
            .collect();
        let mut out = hir::Report {
            signals: Vec::new(),
            from: 0.0,
            segment: None,
            overlap: 0.5,
            bands: hir::Bands::ThirdOctave,
            comfort_z: None,
            comfort_x: None,
            comfort_y: None,
            plot: false,
            span,
        };
        match props.get("signals") {
            Some((_, e)) => {
                let ExprKind::Vector { elems, .. } = &e.kind else {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`signals` is a list of outputs: `[a, b.z]`").at(e.span, "not a list"),
                    ));
                };
                for it in elems {
                    // A group stands for the columns of its outputs.
                    let group = column_name(it).and_then(|n| match self.models[m].names.get(&n) {
                        Some((crate::sema::model::MName::Group(g), _)) => Some(*g),
                        _ => None,
                    });
                    if let Some(g) = group {
                        for o in self.group_outputs(m, g, 0)? {
                            let n = self.models[m].outputs[o].decl.name.clone();
                            let dotted = format!("{n}.");
                            out.signals.extend(columns.iter().filter(|c| **c == n || c.starts_with(&dotted)).cloned());
                        }
                        continue;
                    }
                    let c = self.report_column(it, &columns)?;
                    out.signals.push(c);
                }
            }
            None => out.signals = columns.clone(),
        }
        self.report_window(&props, cx, duration, &mut out)?;
        if let Some((_, e)) = props.get("bands") {
            out.bands = match &e.kind {
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "octave" => hir::Bands::Octave,
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "third_octave" => hir::Bands::ThirdOctave,
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`bands` is `octave` or `third_octave`").at(e.span, "not a band kind"),
                    ))
                }
            };
        }
        if let Some((_, e)) = props.get("comfort") {
            self.comfort_axes(e, &columns, &mut out)?;
        }
        if let Some((_, e)) = props.get("plot") {
            out.plot = match &e.kind {
                ExprKind::Bool(b) => *b,
                _ => {
                    return Err(self.error(Diagnostic::error(Code::TypeMismatch, "`plot` is `true` or `false`").at(e.span, "not a boolean")))
                }
            };
        }
        Ok(out)
    }

    pub(super) fn tolerance(&mut self, e: &ast::Expr, cx: &Cx, key: Span) -> R<f64> {
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, Dim::NONE, e.span, Some(key))?;
        let x = self.expect_constant(&[n], e.span, "a tolerance")?[0];
        if !(x > 0.0 && x < 1.0) {
            return Err(self.error(
                Diagnostic::error(Code::BadTolerance, format!("a tolerance lies between 0 and 1, found {x}"))
                    .at(e.span, "out of range")
                    .hint("typical values: rtol = 1e-8, atol = 1e-10"),
            ));
        }
        if x < 1e-14 {
            return Err(self.error(
                Diagnostic::error(Code::BadTolerance, format!("a tolerance of {x:e} is below what double precision can deliver"))
                    .at(e.span, "too tight")
                    .hint("use 1e-14 or more"),
            ));
        }
        Ok(x)
    }

    pub(super) fn solver_spec(&mut self, e: &'a ast::Expr, cx: &Cx, key: Span, out: &mut SolverSettings) -> R<()> {
        let (name, args): (&ast::Ident, &'a [ast::Arg]) = match &e.kind {
            ExprKind::Path(p) if p.len() == 1 => (&p[0], &[]),
            ExprKind::Call { callee, args } => match &callee.kind {
                ExprKind::Path(p) if p.len() == 1 => (&p[0], args.as_slice()),
                _ => return Err(self.bad_solver(e.span, key)),
            },
            _ => return Err(self.bad_solver(e.span, key)),
        };
        out.method = match name.name.as_str() {
            "dop853" => Method::Dop853,
            "dopri5" => Method::Dopri5,
            "gen_alpha" => Method::GenAlpha,
            "bdf" => Method::Bdf,
            "radau" => {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, format!("the `{}` integrator is not available in this version", name.name))
                        .at(name.span, "unsupported integrator")
                        .note("integrators: dop853 (default), dopri5, gen_alpha, bdf"),
                ));
            }
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, format!("unknown integrator `{other}`"))
                        .at(name.span, "not an integrator")
                        .note("integrators: dop853 (default), dopri5, gen_alpha, bdf")
                        .maybe_hint(did_you_mean(other, ["dop853", "dopri5", "gen_alpha", "bdf"]).map(|s| format!("did you mean `{s}`?"))),
                ));
            }
        };
        for a in args {
            let Some(n) = &a.name else {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, "integrator settings are named: `dop853(rtol = 1e-10)`")
                        .at(a.span, "unnamed setting"),
                ));
            };
            match n.name.as_str() {
                "rtol" => out.rtol = self.tolerance(&a.value, cx, n.span)?,
                "atol" => out.atol = self.tolerance(&a.value, cx, n.span)?,
                "max_step" => out.max_step = Some(self.positive_constant(&a.value, cx, Dim::TIME, n.span, "a step size")?),
                "first_step" => out.first_step = Some(self.positive_constant(&a.value, cx, Dim::TIME, n.span, "a step size")?),
                "step" if out.method.is_implicit() => {
                    out.step = Some(self.positive_constant(&a.value, cx, Dim::TIME, n.span, "a step size")?)
                }
                "rho_inf" if out.method == Method::GenAlpha => {
                    let v = self.eval(&a.value, cx)?;
                    let x = self.expect_scalar(v, Dim::NONE, a.value.span, Some(n.span))?;
                    let x = self.expect_constant(&[x], a.value.span, "ρ∞")?[0];
                    if !(0.0..=1.0).contains(&x) {
                        return Err(self.error(
                            Diagnostic::error(Code::BadTolerance, format!("ρ∞ lies between 0 and 1, found {x}"))
                                .at(a.value.span, "out of range")
                                .hint("ρ∞ = 1 keeps all frequencies (no numerical damping); smaller values damp high frequencies, 0 most strongly"),
                        ));
                    }
                    out.rho_inf = x;
                }
                other => {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, format!("the integrator has no setting `{other}`"))
                            .at(n.span, "unknown setting")
                            .note(if out.method == Method::GenAlpha {
                                "settings: rho_inf, step, rtol, atol, max_step, first_step"
                            } else if out.method == Method::Bdf {
                                "settings: step, rtol, atol, max_step, first_step"
                            } else {
                                "settings: rtol, atol, max_step, first_step"
                            })
                            .maybe_hint(
                                did_you_mean(other, ["rtol", "atol", "max_step", "first_step", "rho_inf", "step"])
                                    .map(|s| format!("did you mean `{s}`?")),
                            ),
                    ));
                }
            }
        }
        Ok(())
    }

    pub(super) fn bad_solver(&mut self, span: Span, key: Span) -> Reported {
        self.error(
            Diagnostic::error(Code::TypeMismatch, "`solver` names an integrator")
                .at(span, "not an integrator")
                .also(key, "here")
                .hint("write `solver = dop853` or `solver = dopri5(rtol = 1e-10)`"),
        )
    }

    /// `start = equilibrium | equilibrium(turning = JOINTS) | steady | steady(turning = JOINTS) |
    /// given`: the start, the turning joints, and whether the steady state (speeds and
    /// controller states solved for) is asked.
    fn simulation_start(&mut self, m: usize, e: &ast::Expr, cx: &Cx) -> R<(hir::Start, Vec<usize>, bool)> {
        match &e.kind {
            ExprKind::Path(p) if p.len() == 1 && (p[0].name == "equilibrium" || p[0].name == "steady") => {
                Ok((hir::Start::Equilibrium, Vec::new(), p[0].name == "steady"))
            }
            ExprKind::Path(p) if p.len() == 1 && p[0].name == "given" => Ok((hir::Start::Given, Vec::new(), false)),
            ExprKind::Call { callee, args } if steady_call(callee).is_some() => {
                Ok((hir::Start::Equilibrium, self.turning_joints(m, args, cx)?, steady_call(callee) == Some(true)))
            }
            _ => {
                self.error(
                    Diagnostic::error(
                        Code::TypeMismatch,
                        "`start` is `equilibrium`, `equilibrium(turning = JOINT)`, `steady(turning = JOINT)` or `given`",
                    )
                    .at(e.span, "not a start")
                    .hint("`start = equilibrium` starts from the static equilibrium nearest the given state"),
                );
                Err(Reported)
            }
        }
    }

    /// The arguments of `equilibrium(turning = JOINT | [JOINT, …])` (and of `steady(…)`): single-axis joints that
    /// nothing drives, which the steady solve holds at their start rate (a free rotor turning
    /// at its start speed: the other coordinates find their balance with it).
    pub(super) fn turning_joints(&mut self, m: usize, args: &[ast::Arg], cx: &Cx) -> R<Vec<usize>> {
        let mut out = Vec::new();
        let mut failed = false;
        for a in args {
            match &a.name {
                Some(n) if n.name == "turning" => {}
                _ => {
                    let span = a.name.as_ref().map_or(a.span, |n| n.span);
                    self.error(
                        Diagnostic::error(Code::UnknownProperty, "`equilibrium(…)` and `steady(…)` take `turning = JOINT`")
                            .at(span, "not a setting of the steady solve")
                            .hint("write `equilibrium(turning = rotor_joint)`: the joint turns at its start rate while the rest finds its balance; `steady(turning = rotor_joint)` solves for its speed too"),
                    );
                    failed = true;
                    continue;
                }
            }
            let items: Vec<&ast::Expr> = match &a.value.kind {
                ExprKind::Vector { elems, unit: None } => elems.iter().collect(),
                _ => vec![&a.value],
            };
            for it in items {
                let Ok(v) = self.eval(it, cx) else {
                    failed = true;
                    continue;
                };
                let Value::Entity(Entity::Joint(j)) = v else {
                    self.error(
                        Diagnostic::error(Code::WrongKind, format!("`turning` names joints, found {}", v.describe()))
                            .at(it.span, "not a joint")
                            .hint("name the joint the rotor turns on, e.g. `turning = shaft`"),
                    );
                    failed = true;
                    continue;
                };
                let joint = self.joint(m, j)?;
                let single = matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic | JointKind::Screw);
                if !single || joint.driven.is_some() {
                    self.error(
                        Diagnostic::error(
                            Code::WrongKind,
                            if single {
                                format!("joint `{}` is driven: its drive already sets its speed", joint.name)
                            } else {
                                format!("joint `{}` is not a single-axis joint", joint.name)
                            },
                        )
                        .at(it.span, "cannot turn at a held rate")
                        .hint("`turning` holds a free revolute, prismatic or screw joint at its start rate in the steady solve"),
                    );
                    failed = true;
                    continue;
                }
                if !out.contains(&j) {
                    out.push(j);
                }
            }
        }
        if failed {
            Err(Reported)
        } else {
            Ok(out)
        }
    }

    /// The integrator and its step control: `solver = …`, `rtol`, `atol`, `max_step`,
    /// `first_step`, `max_steps` (every error reported; `Err` if there was one).
    fn step_settings(&mut self, props: &Props<'a>, cx: &Cx, solver: &mut SolverSettings) -> R<()> {
        let mut failed = false;
        if let Some((k, e)) = props.get("solver") {
            if self.solver_spec(e, cx, k.span, solver).is_err() {
                failed = true;
            }
        }
        for (key, field) in [("rtol", 0), ("atol", 1)] {
            if let Some((k, e)) = props.get(key) {
                match self.tolerance(e, cx, k.span) {
                    Ok(v) if field == 0 => solver.rtol = v,
                    Ok(v) => solver.atol = v,
                    Err(_) => failed = true,
                }
            }
        }
        for key in ["max_step", "first_step"] {
            if let Some((k, e)) = props.get(key) {
                match self.positive_constant(e, cx, Dim::TIME, k.span, "a step size") {
                    Ok(v) if key == "max_step" => solver.max_step = Some(v),
                    Ok(v) => solver.first_step = Some(v),
                    Err(_) => failed = true,
                }
            }
        }
        if let Some((k, e)) = props.get("max_steps") {
            match self.positive_constant(e, cx, Dim::NONE, k.span, "the step limit") {
                Ok(v) if v.fract() == 0.0 => solver.max_steps = v as u64,
                Ok(_) => {
                    self.error(Diagnostic::error(Code::BadTolerance, "`max_steps` is a whole number").at(e.span, "not an integer"));
                    failed = true;
                }
                Err(_) => failed = true,
            }
        }
        if failed {
            Err(Reported)
        } else {
            Ok(())
        }
    }

    /// The statements of a simulation: `set`, `initial` and `record` (every error reported,
    /// `failed` set).
    fn simulation_statements(&mut self, m: usize, a: &'a ast::AnalysisDecl, cx: &Cx, failed: &mut bool) -> Statements {
        let mut sets = Vec::new();
        let mut initial = Vec::new();
        let mut record_every = None;
        let mut record = None;
        let mut record_span: Option<Span> = None;
        let mut events = Vec::new();
        let mut extra = super::events::EventOutputs { base: self.models[m].outputs.len(), outputs: Vec::new() };
        for s in &a.body.stmts {
            match &s.kind {
                StmtKind::When { name, condition, actions } => {
                    match self.event(m, events.len(), name, condition, actions, s.span, cx, &mut extra) {
                        Ok(ev) => events.push(ev),
                        Err(_) => *failed = true,
                    }
                }
                StmtKind::Property { .. } => {}
                StmtKind::Set { name, value } => match self.param_set(m, &name.name, name.span, value, cx) {
                    Ok(ps) => sets.push(ps),
                    Err(_) => *failed = true,
                },
                StmtKind::Initial { target, value } => match self.initial_override(m, target, value, cx) {
                    Ok(io) => initial.push(io),
                    Err(_) => *failed = true,
                },
                StmtKind::Report { .. } => {}
                StmtKind::Record { every, items } => {
                    if let Some(first) = record_span {
                        self.error(
                            Diagnostic::error(Code::DuplicateProperty, "`record` is given twice")
                                .at(s.span, "again here")
                                .also(first, "first here"),
                        );
                        *failed = true;
                        continue;
                    }
                    record_span = Some(s.span);
                    if let Some(e) = every {
                        match self.positive_constant(e, cx, Dim::TIME, s.span, "the sampling interval") {
                            Ok(v) => record_every = Some(v),
                            Err(_) => *failed = true,
                        }
                    }
                    if let Some(items) = items {
                        match self.record_items(m, items, cx) {
                            Ok(r) => record = r,
                            Err(_) => *failed = true,
                        }
                    }
                }
                _ => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "declarations belong in the model, not in an analysis")
                            .at(s.span, "not allowed in an analysis")
                            .hint("a simulation holds properties, `set`, `initial`, `record`, `report` and `when` events"),
                    );
                    *failed = true;
                }
            }
        }
        Statements { sets, initial, record_every, record, record_span, events, event_outputs: extra.outputs }
    }

    /// A result column named in a report (`az`, `tip.z`).
    fn report_column(&mut self, e: &ast::Expr, columns: &[String]) -> R<String> {
        let name = column_name(e).unwrap_or_default();
        if columns.contains(&name) {
            return Ok(name);
        }
        let hint = did_you_mean(&name, columns.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
        Err(self.error(
            Diagnostic::error(
                Code::UnknownOutput,
                format!("the report names `{}`, which is not a result column", if name.is_empty() { "this" } else { &name }),
            )
            .at(e.span, "not an output")
            .note(format!("result columns: {}", columns.join(", ")))
            .maybe_hint(hint),
        ))
    }

    /// The analysed window of a report: `from`, the Welch `segment` and `overlap`.
    fn report_window(&mut self, props: &Props<'a>, cx: &Cx, duration: f64, out: &mut hir::Report) -> R<()> {
        if let Some((k, e)) = props.get("from") {
            out.from = self.time_of(e, k.span, cx, "the start of a report")?;
            if out.from < 0.0 || out.from >= duration {
                return Err(self.error(
                    Diagnostic::error(Code::BadDuration, "the report starts outside the simulated time")
                        .at(e.span, format!("the run lasts {duration} s")),
                ));
            }
        }
        if let Some((k, e)) = props.get("segment") {
            let t = self.time_of(e, k.span, cx, "a Welch segment")?;
            if t <= 0.0 || t > duration - out.from {
                return Err(self.error(
                    Diagnostic::error(Code::BadDuration, "the Welch segment must be positive and fit in the analysed window")
                        .at(e.span, "not a segment"),
                ));
            }
            out.segment = Some(t);
        }
        if let Some((k, e)) = props.get("overlap") {
            let v = self.eval(e, cx)?;
            let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
            let o = self.expect_constant(&[n], e.span, "the overlap")?[0];
            if !(0.0..1.0).contains(&o) {
                return Err(self.error(
                    Diagnostic::error(Code::BadTolerance, "`overlap` is a fraction from 0 to below 1").at(e.span, "not a fraction"),
                ));
            }
            out.overlap = o;
        }
        Ok(())
    }

    /// `comfort = { z = …, x = …, y = … }`: the accelerations ISO 2631-1 weights, by axis.
    fn comfort_axes(&mut self, e: &ast::Expr, columns: &[String], out: &mut hir::Report) -> R<()> {
        let ExprKind::Record(fields) = &e.kind else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`comfort` names the accelerations by axis: `{ z = seat_az, y = seat_ay }`")
                    .at(e.span, "not a record"),
            ));
        };
        for (k, v) in fields {
            let c = self.report_column(v, columns)?;
            match k.name.as_str() {
                "z" => out.comfort_z = Some(c),
                "x" => out.comfort_x = Some(c),
                "y" => out.comfort_y = Some(c),
                other => {
                    return Err(self.error(
                        Diagnostic::error(Code::UnknownField, format!("`comfort` has the axes x, y and z, not `{other}`"))
                            .at(k.span, "not an axis")
                            .hint("ISO 2631-1 weights z (vertical) with Wk and x, y (horizontal) with Wd"),
                    ))
                }
            }
        }
        Ok(())
    }
}

/// What the statements of a simulation give.
struct Statements {
    sets: Vec<hir::ParamSet>,
    initial: Vec<hir::InitialOverride>,
    /// Sampling interval \[s\] (`None`: the duration / 1000).
    record_every: Option<f64>,
    /// The outputs recorded (`None`: all).
    record: Option<Vec<usize>>,
    /// Where `record` was written.
    record_span: Option<Span>,
    /// `when … { … }`, in the order written.
    events: Vec<crate::kinds::event::Event>,
    /// The measurements the events read directly.
    event_outputs: Vec<hir::Output>,
}

/// The result column an expression names: `az`, `tip.z`, `gear_l.stroke`, `leg[1].tip.x`
/// (indices written as integers).
fn column_name(e: &ast::Expr) -> Option<String> {
    match &e.kind {
        ExprKind::Path(p) if p.len() == 1 => Some(p[0].name.clone()),
        ExprKind::Field { base, field } => Some(format!("{}.{}", column_name(base)?, field.name)),
        ExprKind::Index { base, index } => {
            let i = index.bare_number().filter(|i| i.fract() == 0.0)?;
            Some(format!("{}[{i}]", column_name(base)?))
        }
        _ => None,
    }
}

/// `equilibrium(…)` → `Some(false)`, `steady(…)` → `Some(true)`: the callee of a start or
/// operating point with settings.
pub(super) fn steady_call(callee: &ast::Expr) -> Option<bool> {
    match &callee.kind {
        ExprKind::Path(p) if p.len() == 1 && p[0].name == "equilibrium" => Some(false),
        ExprKind::Path(p) if p.len() == 1 && p[0].name == "steady" => Some(true),
        _ => None,
    }
}

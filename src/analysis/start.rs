//! The start of every run: parameter values, the assembled initial state, the checks of the
//! equations there, and the steady state the equilibrium starts and linearizations use.

use super::compiled::Built;
use super::one;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::Var;
use crate::model;
use crate::sema::hir::{self, Program};
use crate::solve::dynamics::{Dynamics, Fault};
use crate::solve::equilibrium::{self, Equilibrium};

/// Parameters and the assembled initial state of a run.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Parameter values, in the model's parameter order (SI).
    pub p: Vec<f64>,
    /// \[q; u\] on the constraint manifold.
    pub y0: Vec<f64>,
    /// Warnings of assembly (redundant constraints).
    pub warnings: Vec<Diagnostic>,
    /// Constraint rows in use (independent at the assembled configuration), and what assembly
    /// found; `None` without constraints.
    pub assembly: Option<(Vec<bool>, crate::solve::constrained::Assembly)>,
}

impl Prepared {
    /// Sets the assembled active rows on an evaluator of the same model.
    pub fn configure(&self, dy: &mut Dynamics) {
        // The controller states at their start values, for the solves that set only q and u
        // (equilibrium holds them there).
        let o = dy.nq + dy.nu;
        dy.hold_states(&self.y0[o..]);
        if let (Some(c), Some((active, _))) = (dy.constrained.as_mut(), &self.assembly) {
            c.set_active(active.clone());
        }
    }

    /// An interpreting evaluator over `tapes` (of the same model), set up for this run.
    pub fn interpreter(&self, b: &Built, tapes: &crate::solve::dynamics::Tapes) -> Dynamics {
        let mut dy = Dynamics::interpreted(&b.system, tapes, &self.p);
        self.configure(&mut dy);
        dy
    }
}

/// Parameter values and initial state for a run, validated and assembled.
pub fn prepare(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    sets: &[hir::ParamSet],
    initial: &[hir::InitialOverride],
) -> Result<Prepared, Diagnostics> {
    prepare_with(program, hm, b, sets, &[], initial)
}

/// [`prepare`] with parameters fixed to numbers (a sweep's case: `(parameter, value)`, SI).
pub fn prepare_with(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    sets: &[hir::ParamSet],
    fixed: &[(usize, f64)],
    initial: &[hir::InitialOverride],
) -> Result<Prepared, Diagnostics> {
    let p = model::param_values_with(&program.dag, &hm.params, sets, fixed).map_err(one)?;
    let v = model::validate(&program.dag, hm, &p);
    if v.has_errors() {
        return Err(v);
    }
    let st = model::initial_state(program, hm, &b.model, initial, &p).map_err(one)?;
    let mut y0 = st.q.clone();
    y0.extend(&st.u);
    y0.extend(state_start(program, hm, &p).map_err(one)?);
    // The inflow states of aero elements follow the controller states (model::aero).
    y0.resize(b.model.nq() + b.model.nu() + b.model.states.len(), 0.0);
    let mut warnings = Vec::new();
    let mut assembly = None;
    if !b.system.constraints.is_empty() {
        let mut dy = Dynamics::interpreted(&b.system, &b.tapes, &p);
        let (a, w) = crate::solve::constrained::assemble(&mut dy, &b.system, &b.model, &mut y0, &st.given_q, &st.given_u).map_err(one)?;
        warnings = w;
        warnings.extend(changed_start_values(&b.model, &st, &y0));
        let active = dy.constrained.as_ref().map(|c| c.active.clone()).unwrap_or_default();
        assembly = Some((active, a));
    }
    let mut prep = Prepared { p, y0, warnings, assembly };
    if b.model.aeros.iter().any(|a| a.steady_start) {
        steady_inflow(b, &mut prep).map_err(one)?;
    }
    Ok(prep)
}

/// The inflow states of the aero elements with `start = steady` set to their steady values
/// at the start (t = 0, the assembled q and u): ż = 0 for them, solved by Newton's method.
///
/// A station's four states depend on each other and, through Øye's time constant, only
/// weakly on the other stations, which drops out at the solution (ż = 0 whatever τ is): the
/// Jacobian is taken block-diagonal, 4 × 4 per station, by finite differences that perturb
/// one state of every station at once (4 evaluations per iteration).
fn steady_inflow(b: &Built, prep: &mut Prepared) -> Result<(), Diagnostic> {
    let mut dy = prep.interpreter(b, &b.tapes);
    let mut y = prep.y0.clone();
    steady_inflow_at(&mut dy, b, 0.0, &mut y, |a| a.steady_start)?;
    prep.y0 = y;
    Ok(())
}

/// The inflow states of the aero elements `which` selects set to their steady values for the
/// motion in the state `y` at time `t` (in place): the solve of [`steady_inflow`].
pub(crate) fn steady_inflow_at(
    dy: &mut Dynamics,
    b: &Built,
    t: f64,
    state: &mut [f64],
    which: impl Fn(&crate::model::aero::Aero) -> bool,
) -> Result<(), Diagnostic> {
    use crate::model::aero::STATES_PER_STATION as S;
    let n = state.len();
    let off = b.model.nq() + b.model.nu();
    let mut f0 = vec![0.0; n];
    let mut f1 = vec![0.0; n];
    for a in b.model.aeros.iter().filter(|a| which(a)) {
        let (z0, count) = (off + a.z_offset, a.state_count());
        let stations = count / S;
        let residual = |dy: &mut Dynamics, y: &[f64], f: &mut [f64]| -> Result<f64, crate::solve::dynamics::Fault> {
            dy.rhs(t, y, f)?;
            Ok(f[z0..z0 + count].iter().fold(0.0f64, |m, v| m.max(v.abs())))
        };
        let fail = |why: String| {
            Diagnostic::error(Code::AeroStart, format!("the steady inflow of aero element `{}` at the start was not found: {why}", a.name))
                .at(a.span, "this aero element")
                .hint("start it with `start = zero` (no induction; the inflow settles within a few rotor radii of wind travel), or check the wind, rotor speed and pitch at t = 0")
        };
        let mut y = state.to_vec();
        let mut r = residual(dy, &y, &mut f0).map_err(|e| fail(format!("{e:?}")))?;
        let scale = a.rotor.tip_radius.max(1.0);
        for _ in 0..60 {
            if r <= 1e-10 * scale {
                break;
            }
            // Block Jacobians by one perturbation per state slot.
            let mut jac = vec![[[0.0; S]; S]; stations];
            for slot in 0..S {
                let mut yp = y.clone();
                let h: Vec<f64> = (0..stations).map(|s| 1e-6 * (1.0 + y[z0 + S * s + slot].abs())).collect();
                for s in 0..stations {
                    yp[z0 + S * s + slot] += h[s];
                }
                residual(dy, &yp, &mut f1).map_err(|e| fail(format!("{e:?}")))?;
                for (s, (block, hs)) in jac.iter_mut().zip(&h).enumerate() {
                    for (row, line) in block.iter_mut().enumerate() {
                        let i = z0 + S * s + row;
                        line[slot] = (f1[i] - f0[i]) / hs;
                    }
                }
            }
            let mut step = vec![0.0; count];
            for s in 0..stations {
                let m = nalgebra::SMatrix::<f64, S, S>::from_fn(|i, j| jac[s][i][j]);
                let rhs = nalgebra::SVector::<f64, S>::from_fn(|i, _| -f0[z0 + S * s + i]);
                let d = m
                    .lu()
                    .solve(&rhs)
                    .ok_or_else(|| fail(format!("the inflow of station {} is singular", s % a.stations_per_blade().max(1) + 1)))?;
                step[S * s..S * s + S].copy_from_slice(d.as_slice());
            }
            // Damped: halve the step until the residual falls.
            let mut lambda = 1.0;
            loop {
                let mut yt = y.clone();
                for k in 0..count {
                    yt[z0 + k] += lambda * step[k];
                }
                match residual(dy, &yt, &mut f1) {
                    Ok(rt) if rt < r || lambda < 1e-3 => {
                        y = yt;
                        r = rt;
                        std::mem::swap(&mut f0, &mut f1);
                        break;
                    }
                    _ if lambda < 1e-3 => return Err(fail("Newton's method does not converge".into())),
                    _ => lambda *= 0.5,
                }
            }
        }
        if r > 1e-6 * scale {
            return Err(fail(format!("the inflow derivatives stay at {} m/s²", crate::diag::num(r))));
        }
        state[z0..z0 + count].copy_from_slice(&y[z0..z0 + count]);
    }
    Ok(())
}

/// The controller states' start values (SI); a value that is not finite is E0306.
pub fn state_start(program: &Program, hm: &hir::Model, p: &[f64]) -> Result<Vec<f64>, crate::diag::Diagnostic> {
    let nodes: Vec<_> = hm.states.iter().map(|s| s.initial).collect();
    let z0 = crate::model::initial::eval_p(&program.dag, &nodes, p);
    if let Some(k) = z0.iter().position(|v| !v.is_finite()) {
        let s = &hm.states[k];
        return Err(crate::diag::Diagnostic::error(
            crate::diag::Code::NonFinite,
            format!("the start value of state `{}` is not a finite number", s.name),
        )
        .at(s.span, "this state"));
    }
    Ok(z0)
}

/// A start value for a message: in its unit, and in degrees for an angle.
fn shown(v: f64, unit: &str) -> String {
    match unit {
        "rad" => format!("{} rad ({} deg)", crate::diag::num(v), crate::diag::num(v.to_degrees())),
        "rad/s" => format!("{} rad/s ({} deg/s)", crate::diag::num(v), crate::diag::num(v.to_degrees())),
        _ => format!("{} {unit}", crate::diag::num(v)),
    }
}

/// W0503 for each joint whose start value, as the user gave it, the consistent
/// initialisation had to change (the constraints could not hold with it): the joint, the
/// value given and the value used. (Assembly moves the given values last, by 10⁻⁶ of the
/// others' share, and a change below 10⁻⁴ of the value, or of one unit, is that share, not a
/// value the constraints refused.)
fn changed_start_values(model: &crate::model::Model, st: &crate::model::InitialState, y0: &[f64]) -> Vec<Diagnostic> {
    let nq = st.q.len();
    let mut out: Vec<Diagnostic> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let levels = [
        (&st.q, &st.given_q, &st.given_at_q, &model.coordinates, 0, "start value"),
        (&st.u, &st.given_u, &st.given_at_u, &model.speeds, nq, "start rate"),
    ];
    for (given, is_given, at, info, offset, what) in levels {
        for k in 0..given.len() {
            let (Some(span), true) = (at[k], is_given[k]) else { continue };
            let (g, used) = (given[k], y0[offset + k]);
            if (used - g).abs() <= 1e-4 * g.abs().max(1.0) || !seen.insert((offset == 0, info[k].joint)) {
                continue;
            }
            let s = &info[k];
            // A modal coordinate of a flexible body, or a joint's.
            let modal = model.flexible.iter().find_map(|f| {
                let first = if offset == 0 { f.q_offset } else { f.u_offset };
                (first..first + f.n).contains(&k).then(|| (model.bodies[f.body].name.as_str(), k - first + 1))
            });
            let whose = match modal {
                Some((body, mode)) => format!("mode {mode} of flexible body `{body}`"),
                None => format!("joint `{}`", model.joints[s.joint].name),
            };
            out.push(
                Diagnostic::warning(Code::InitialValueChanged, format!("the {what} of {whose} was changed to satisfy the constraints"))
                .at(span, format!("given {}, used {}", shown(g, &s.unit), shown(used, &s.unit)))
                .note("the joints of a closed loop or driven joints fix some start values; the given one cannot hold together with them")
                .hint("give start values only to the joints that the mechanism's degrees of freedom leave free (e.g. the crank of a loop)"),
            );
        }
    }
    out
}

/// The speeds of a steady state: the rates of the joints driven at a constant speed
/// (`driven = W t`, `speed = W`: a drive row whose Φ_t does not change with time) in the
/// assembled start `y0`, every other speed 0. The equilibrium of a model with a rotor driven
/// at constant speed is the relative equilibrium in the rotating frame (centrifugal
/// stiffening included), found by the same solve as `linearize`'s `about = equilibrium`;
/// without such drives (or with a drive whose rate varies: a positioning law) this is the
/// state at rest.
pub fn drive_speeds(b: &Built, y0: &[f64]) -> Vec<f64> {
    let nq = b.system.nq;
    let cons = &b.system.constraints;
    let mut u = vec![0.0; b.system.nu];
    for (i, s) in b.model.speeds.iter().enumerate() {
        // A drive's Φ_t is −ḟ(t): constant exactly when it does not involve the time.
        let constant = cons.rows.iter().enumerate().any(|(r, row)| {
            matches!(row.owner, crate::formulate::constraints::RowOwner::Drive(j) if j == s.joint)
                && !b.system.dag.depends_on(&[cons.phi_t[r]], |v| v == crate::eqn::Var::Time)
        });
        if constant {
            u[i] = y0[nq + i];
        }
    }
    u
}

/// The speeds of a steady state with the joints `turning` (indices) held at their start rate
/// (`equilibrium(turning = …)`), and the indices of the held speeds. Without such joints this
/// is [`drive_speeds`]; with them the speeds are the assembled start velocities `y0`, which
/// give every speed the constraints tie to a turning joint (a generator geared to the rotor)
/// its consistent rate.
pub fn steady_speeds(b: &Built, y0: &[f64], turning: &[usize]) -> (Vec<f64>, Vec<usize>) {
    if turning.is_empty() {
        return (drive_speeds(b, y0), Vec::new());
    }
    let nq = b.system.nq;
    let held = (0..b.system.nu).filter(|&i| turning.contains(&b.model.speeds[i].joint)).collect();
    (y0[nq..nq + b.system.nu].to_vec(), held)
}

/// The residual tapes of a model, which every analysis needing them states
/// (`Needs::residual`); an internal error, not a panic, if one did not.
pub fn residual_tapes(b: &Built) -> Result<&crate::solve::dynamics::Tapes, Diagnostics> {
    b.tapes_for(true).ok_or_else(|| {
        one(Diagnostic::error(Code::InternalError, format!("model `{}` was built without its residual equations", b.model.name))
            .hint("this is a bug in mbdc: an analysis did not state that it needs the residual form; please report it with the model"))
    })
}

/// What a run sets before its start: parameters (`set`, and a sweep case's fixed values,
/// SI), start values (`initial`), and the joints turning at their start rate in a steady
/// solve (`equilibrium(turning = …)`; joint indices).
#[derive(Clone, Copy, Debug)]
pub struct RunStart<'a> {
    pub sets: &'a [hir::ParamSet],
    pub initial: &'a [hir::InitialOverride],
    pub fixed: &'a [(usize, f64)],
    pub turning: &'a [usize],
}

/// The static (or steady) equilibrium of a model from the start values of a run, with the
/// interpreting evaluator it used and the prepared run.
pub fn solve_equilibrium(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    run: RunStart,
    settings: &equilibrium::Settings,
) -> Result<(Prepared, Dynamics, Equilibrium), Diagnostics> {
    let RunStart { sets, initial, fixed, turning } = run;
    let pr = prepare_with(program, hm, b, sets, fixed, initial)?;
    static_friction(b, &pr.p, settings.time)?;
    let mut dy = pr.interpreter(b, residual_tapes(b)?);
    let (u, held) = steady_speeds(b, &pr.y0, turning);
    match equilibrium::solve_turning(&mut dy, &b.system, &b.model, &pr.y0[..b.system.nq], &u, &held, settings) {
        Ok(eq) => Ok((pr, dy, eq)),
        Err(d) => Err(one(d)),
    }
}

/// A static solve holds every wheel still: a tire with friction on a runway that moves at
/// the solve's time would slide (κ = −1) and its drag has no static balance. Refused, with
/// the way to start such a run.
fn static_friction(b: &Built, p: &[f64], time: f64) -> Result<(), Diagnostics> {
    let model = &b.model;
    let mut friction = model.contacts.iter().filter(|c| c.friction.is_some()).peekable();
    if friction.peek().is_none() {
        return Ok(());
    }
    // The runways' speeds are derivatives not in the model's DAG: take them on one copy.
    let mut dag = model.dag.clone();
    for c in friction {
        let r = &model.runways[c.runway];
        let s_dot = crate::eqn::deriv::partial(&mut dag, &[r.station], Var::Time)[0];
        let speed = dag.eval(&[s_dot], |v| match v {
            Var::P(i) => p.get(i as usize).copied().unwrap_or(0.0),
            Var::Time => time,
            _ => 0.0,
        })[0];
        if speed != 0.0 {
            return Err(one(Diagnostic::error(
                Code::StaticFriction,
                format!("contact `{}` has friction, and runway `{}` moves at {speed} m/s in the static solve", c.name, r.name),
            )
            .at(c.span, "a tire with friction")
            .also(r.span, "moving under the model")
            .hint("a static solve holds the wheels still, so this tire would slide: start from given values (`start = given`, the wheel's `rate` rolling at −V/r), or solve on a still runway")));
        }
    }
    Ok(())
}

/// The equations at the initial state: finite, with a positive definite mass matrix — or,
/// for a constrained model, a singular mass matrix whose motion the constraints fix (the
/// augmented matrix [[M, Gᵀ], [G, 0]] regular): such a model needs the index-3 form, which
/// the implicit integrators (`index3`) integrate and the explicit methods refuse (E0609).
pub fn initial_check(b: &Built, pr: &Prepared, index3: bool) -> Option<Diagnostic> {
    let y0 = &pr.y0;
    let mut dy = pr.interpreter(b, &b.tapes);
    dy.arm_guards(&b.system, &pr.p, y0);
    let mut d = vec![0.0; y0.len()];
    let f = dy.rhs(0.0, y0, &mut d).err()?;
    if let Fault::MassMatrix { pivot } = f {
        if dy.augmented_regular(0.0, y0) {
            if index3 {
                return None;
            }
            let j = &b.model.joints[b.model.speeds[pivot].joint];
            let null = null_motion(&mut dy, b, y0);
            return Some(
                Diagnostic::error(
                    Code::SolverUnsupported,
                    format!("model `{}` needs an index-3 solver: its mass matrix is singular (at speed `{}`), and only the constraints fix that motion", b.model.name, b.model.speeds[pivot].name),
                )
                .at(j.span, "this joint's motion meets no inertia, but the loop closures hold it")
                .note("the explicit integrators solve M u̇ = Q − Gᵀλ through M⁻¹; generalized-α solves the augmented equations [[M, Gᵀ], [G, 0]], which are regular here")
                .maybe_note(null)
                .hint("use `solver = gen_alpha(…)` (or `bdf`) for this model, or give the bodies the inertia they have"),
            );
        }
    }
    let mut diag = crate::solve::fault_diagnostic(&b.system, &b.model, &f, None);
    if let Fault::MassMatrix { .. } = f {
        if let Some(null) = null_motion(&mut dy, b, y0) {
            diag = diag.note(null);
        }
    }
    Some(diag)
}

/// The speeds taking part in the motions without inertia, for E0506: the eigenvectors of M
/// (faer's symmetric eigensolver) whose eigenvalues are zero to working precision — or the
/// smallest one — name the motion no mass resists.
fn null_motion(dy: &mut Dynamics, b: &Built, y0: &[f64]) -> Option<String> {
    let n = b.model.nu();
    let packed = dy.mass_matrix(0.0, y0);
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| packed[crate::formulate::System::mass_index(i, j)]);
    let eig = m.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let s = eig.S().column_vector();
    let largest = (0..n).map(|i| s[i].abs()).fold(0.0, f64::max);
    let null: Vec<usize> = (0..n).filter(|&k| k == 0 || s[k] <= 1e-12 * largest).collect();
    let mut involved = vec![false; n];
    for &k in &null {
        let v = eig.U().col(k);
        let big = (0..n).map(|i| v[i].abs()).fold(0.0, f64::max);
        for i in 0..n {
            involved[i] |= v[i].abs() > 0.1 * big;
        }
    }
    let names: Vec<String> = (0..n).filter(|&i| involved[i]).map(|i| format!("`{}`", b.model.speeds[i].name)).collect();
    let dirs = if null.len() == 1 { "1 direction".to_string() } else { format!("{} directions", null.len()) };
    (!names.is_empty()).then(|| format!("no inertia resists motion in {dirs}, involving {}", names.join(", ")))
}

/// The model an analysis runs: built once in the compiled artefact, or `None` when it was not
/// (an internal error: every analysis that runs a model states that it needs equations).
pub fn built<'c>(c: &'c super::Compiled, a: &hir::Analysis) -> Result<&'c Built, Diagnostics> {
    c.model(a.model).ok_or_else(|| {
        one(Diagnostic::error(Code::InternalError, format!("the equations of model `{}` were not built", c.program.models[a.model].name))
            .at(a.span, "for this analysis")
            .hint("this is a bug in mbdc: the analysis did not state that it needs equations; please report it with the model"))
    })
}

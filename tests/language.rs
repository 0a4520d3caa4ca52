//! The language's structuring features — components, model variants, conditional
//! statements — against the models they stand for: a component is exactly its elements
//! written out by hand under the instance's names, a variant is exactly the model with its
//! arguments replaced, an `if` is exactly the statements it keeps.

#[path = "common/mod.rs"]
mod common;

use mbdc::backend::Backend;
use mbdc::driver;

/// A planar chain of three pendulum links, each a component instance with its own length,
/// mass and joint spring; every link hangs from the one before (a port), and the second
/// link's instance reaches into the first's elements.
const WITH_COMPONENTS: &str = r#"
use std::shapes::rod

component Link(mount: body, at: [m], length: m = 1 m, mass: kg = 1 kg, k: N*m/rad = 0 N*m/rad) {
    const half = length / 2
    body bar: rigid {
        shape = rod(length = length, mass = mass)
        com = [half, 0 m]
        at = at
        point tip = [length, 0 m]
    }
    joint pin: revolute(mount, bar, at = at) { initial = 20 deg }
    spring_damper spring on pin { k = k, c = 0.1 N*m*s/rad }
    output angle = coordinate(pin)
}

model Chain {
    space = planar
    gravity = [0, -9.81] m/s^2
    param k2 = 5 N*m/rad
    instance a = Link(mount = ground, at = [0, 0] m)
    instance b = Link(mount = a.bar, at = [1, 0] m, length = 0.5 m, mass = 2 kg, k = k2)
    instance c = Link(b.bar, [1.5, 0] m, 2 m, 0.5 kg, 1 N*m/rad)
    output tip = position(c.bar.tip)
    output first = a.angle + b.angle
}

simulate swing on Chain {
    duration = 2 s
    solver = dop853(rtol = 1e-10, atol = 1e-12)
    record every 10 ms
}
"#;

/// The same chain written out by hand, `a.` spelled `a_`.
const FLATTENED: &str = r#"
use std::shapes::rod

model Chain {
    space = planar
    gravity = [0, -9.81] m/s^2
    param k2 = 5 N*m/rad
    body a_bar: rigid {
        shape = rod(length = 1 m, mass = 1 kg)
        com = [0.5 m, 0 m]
        at = [0, 0] m
        point tip = [1 m, 0 m]
    }
    joint a_pin: revolute(ground, a_bar, at = [0, 0] m) { initial = 20 deg }
    spring_damper a_spring on a_pin { k = 0 N*m/rad, c = 0.1 N*m*s/rad }
    output a_angle = coordinate(a_pin)
    body b_bar: rigid {
        shape = rod(length = 0.5 m, mass = 2 kg)
        com = [0.25 m, 0 m]
        at = [1, 0] m
        point tip = [0.5 m, 0 m]
    }
    joint b_pin: revolute(a_bar, b_bar, at = [1, 0] m) { initial = 20 deg }
    spring_damper b_spring on b_pin { k = k2, c = 0.1 N*m*s/rad }
    output b_angle = coordinate(b_pin)
    body c_bar: rigid {
        shape = rod(length = 2 m, mass = 0.5 kg)
        com = [1 m, 0 m]
        at = [1.5, 0] m
        point tip = [2 m, 0 m]
    }
    joint c_pin: revolute(b_bar, c_bar, at = [1.5, 0] m) { initial = 20 deg }
    spring_damper c_spring on c_pin { k = 1 N*m/rad, c = 0.1 N*m*s/rad }
    output c_angle = coordinate(c_pin)
    output tip = position(c_bar.tip)
    output first = a_angle + b_angle
}

simulate swing on Chain {
    duration = 2 s
    solver = dop853(rtol = 1e-10, atol = 1e-12)
    record every 10 ms
}
"#;

/// The instance names spelled as the hand-written model spells them.
fn flat_names(s: &str) -> String {
    s.replace("a.", "a_").replace("b.", "b_").replace("c.", "c_")
}

#[test]
fn a_component_instantiated_three_times_is_the_hand_flattened_model_bit_for_bit() {
    let with = common::compile_text(WITH_COMPONENTS);
    let flat = common::compile_text(FLATTENED);
    let (bw, bf) = (with.model(0).expect("built"), flat.model(0).expect("built"));
    // The generated equations: identical but for the names.
    let (ew, ef) = (driver::equations_text(bw, false), driver::equations_text(bf, false));
    assert_eq!(flat_names(&ew), ef);
    insta::assert_snapshot!("component_chain_equations", ew);
    // The names the user reads: the instance's prefix on every element of the component.
    let hm = &with.program.models[0];
    let bodies: Vec<&str> = hm.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["a.bar", "b.bar", "c.bar"]);
    let outputs: Vec<&str> = hm.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(outputs, ["a.angle", "b.angle", "c.angle", "tip", "first"]);
    // And the motion, to the last bit.
    let (tw, tf) = (common::run_session(&with, Backend::Interp), common::run_session(&flat, Backend::Interp));
    let cw: Vec<String> = tw.columns.iter().map(|c| flat_names(&c.name)).collect();
    let cf: Vec<String> = tf.columns.iter().map(|c| c.name.clone()).collect();
    assert_eq!(cw, cf);
    assert_eq!(tw.times, tf.times);
    assert!(tw.values.iter().zip(&tf.values).all(|(a, b)| a.to_bits() == b.to_bits()), "trajectories differ");
    assert!(tw.values.len() > 100);
}

/// A component parameter that a model `param` feeds stays symbolic: `--set` changes it
/// without a rebuild, like any parameter.
#[test]
fn a_component_argument_from_a_parameter_stays_a_parameter() {
    let with = common::compile_text(WITH_COMPONENTS);
    let hm = &with.program.models[0];
    assert_eq!(hm.params.len(), 1);
    assert_eq!(hm.params[0].name, "k2");
    let d = driver::check_text("test.mbd", WITH_COMPONENTS);
    assert!(!d.diags.list.iter().any(|d| d.code == mbdc::diag::Code::UnusedParameter), "k2 is used by instance b");
}

/// `model NAME(args)`: every analysis names a variant; equal argument values share one
/// elaboration (and so one build), whatever the text that gives them.
#[test]
fn model_variants_are_built_once_per_distinct_argument_set() {
    let text = r#"
use std::shapes::rod
model Chain(n = 2, len: m = 1 m) {
    space = planar
    gravity = [0, -9.81] m/s^2
    for i in 0..n {
        body link[i]: rigid { shape = rod(length = len, mass = 1 kg), com = [len / 2, 0 m], at = [i * len, 0 m] }
        if i == 0 {
            joint pin[i]: revolute(ground, link[i], at = [0, 0] m) { initial = 10 deg }
        } else {
            joint pin[i]: revolute(link[i - 1], link[i], at = [i * len, 0 m])
        }
        output angle[i] = coordinate(pin[i])
    }
}
simulate two on Chain { duration = 0.1 s }
simulate three on Chain(n = 3) { duration = 0.1 s }
simulate two_again on Chain(len = 100 cm, n = 1 + 1) { duration = 0.1 s }
simulate three_long on Chain(3, 2 m) { duration = 0.1 s }
"#;
    let c = common::compile_text(text);
    let names: Vec<&str> = c.program.models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["Chain", "Chain(n = 3)", "Chain(n = 3, len = 2 m)"]);
    let of = |a: &str| c.program.analyses.iter().find(|x| x.name == a).unwrap().model;
    assert_eq!(of("two"), of("two_again"));
    assert_eq!(of("three"), 1);
    assert_eq!(c.program.models[of("two")].bodies.len(), 2);
    assert_eq!(c.program.models[of("three")].bodies.len(), 3);
    assert_eq!(c.program.models[of("three_long")].bodies.len(), 3);
    // The three-link variant is the three-link model written out.
    let model_text = &text[..text.find("simulate two").unwrap()];
    let flat = common::compile_text(&format!(
        "{}simulate three on Chain {{ duration = 0.1 s }}",
        model_text.replace("model Chain(n = 2, len: m = 1 m)", "const n = 3\nconst len = 1 m\nmodel Chain")
    ));
    let variant = c.model(of("three")).expect("built");
    let body = |t: String| t.split_once('\n').map(|(_, rest)| rest.to_string()).unwrap();
    assert_eq!(body(driver::equations_text(variant, false)), body(driver::equations_text(flat.model(0).expect("built"), false)));
}

/// `if` statements keep exactly the statements of the branch taken: the N-four-bar's
/// "rate for the first crank only" written with `if` is the model with the rate on crank 0.
#[test]
fn an_if_statement_keeps_the_statements_of_the_branch_taken() {
    // (1 s of the 20 s benchmark, before the first singular configuration: a test, not a validation.)
    let base = std::fs::read_to_string(common::model("benchmarks/nfourbar.mbd")).unwrap().replace("duration = 20 s", "duration = 1 s");
    let with_if = base
        .replace(
            "        joint pivot[i]: revolute(ground, crank[i], at = [i, 0] m)\n",
            "        joint pivot[i]: revolute(ground, crank[i], at = [i, 0] m) {\n            if i == 0 { rate = -1 rad/s }\n        }\n",
        )
        .replace("    initial pivot[0].rate = -1 rad/s\n", "");
    assert_ne!(with_if, base);
    let a = common::compile_text(&base);
    let b = common::compile_text(&with_if);
    let (ta, tb) = (common::run_session(&a, Backend::Interp), common::run_session(&b, Backend::Interp));
    assert_eq!(ta.values.len(), tb.values.len());
    assert!(ta.values.iter().zip(&tb.values).all(|(x, y)| x.to_bits() == y.to_bits()));
}

/// The bundled aircraft of Changizi et al. (1986) is one model with a `modes` argument and
/// its gears are instances of `std::gear::Leg`: its analyses build exactly two variants, the
/// 2-mode one is the 6-mode model with the argument replaced, and its wings carry the modes
/// asked for. (The published numbers are checked in `physics::ground`.)
#[test]
fn the_aircraft_variants_come_from_one_model() {
    let path = common::model("changizi1986/aircraft2d.mbd");
    let c = common::compile(&path, &[]);
    let names: Vec<&str> = c.program.models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["Aircraft2D", "Aircraft2D(modes = 2)"]);
    let of = |a: &str| c.program.analyses.iter().find(|x| x.name == a).unwrap().model;
    for (a, m) in [("drop", 0), ("bump", 0), ("rest", 0), ("wing_modes", 0), ("drop_2modes", 1), ("bump_2modes", 1)] {
        assert_eq!(of(a), m, "{a}");
    }
    let bodies: Vec<&str> = c.program.models[1].bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["fuselage", "wing_l", "wing_r", "gear_l.axle", "gear_r.axle"]);
    // (5 rigid + 2 × 2 modal speeds with 2 modes; 5 + 2 × 6 with 6.)
    assert_eq!(c.model(1).expect("built").system.nu, 3 + 2 + 4);
    assert_eq!(c.model(0).expect("built").system.nu, 3 + 2 + 12);
    let text = std::fs::read_to_string(&path).unwrap();
    let two = text.replace("model Aircraft2D(modes = 6) {", "const modes = 2\nmodel Aircraft2D {").replace("(modes = 2)", "");
    let flat = driver::compile_text("aircraft2d.mbd", &two, &[])
        .unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    // (The first line names the model: `Aircraft2D(modes = 2)` and `Aircraft2D`.)
    let body = |t: String| t.split_once('\n').map(|(_, rest)| rest.to_string()).unwrap();
    assert_eq!(body(driver::equations_text(c.model(1).unwrap(), false)), body(driver::equations_text(flat.model(0).unwrap(), false)));
}

/// `group NAME = [...]`: a named list of outputs, in a model or a component (where its names
/// are the instance's), nested, standing for its outputs in `record` lists and report signals.
#[test]
fn output_groups_stand_for_their_outputs() {
    let text = r#"
use std::shapes::rod
component Arm(mount: body, at: [m]) {
    body link: rigid { shape = rod(length = 1 m, mass = 1 kg), com = [0.5, 0] m, at = at }
    joint pivot: revolute(mount, link, at = at) { initial = 10 deg }
    output angle = coordinate(pivot)
    output speed = rate(pivot)
    group motion = [angle, speed]
}
model M {
    space = planar
    gravity = [0, -9.81] m/s^2
    instance a = Arm(mount = ground, at = [0, 0] m)
    instance b = Arm(mount = a.link, at = [1, 0] m)
    output tip = position(b.link @ [1, 0] m)
    group angles = [a.angle, b.angle]
    group all_motion = [a.motion, b.motion, tip]
}
simulate s on M { duration = 0.5 s, record { angles, tip }, report { signals = [angles, tip.y] } }
simulate s2 on M { duration = 0.5 s, record { all_motion } }
"#;
    let c = common::compile_text(text);
    let hm = &c.program.models[0];
    let names = |idx: &[usize]| idx.iter().map(|&i| hm.outputs[i].name.clone()).collect::<Vec<_>>();
    let sim = |k: usize| match &c.program.analyses[k].kind {
        mbdc::sema::hir::AnalysisKind::Simulate(s) => s.clone(),
        _ => unreachable!(),
    };
    assert_eq!(names(sim(0).record.as_deref().unwrap()), ["a.angle", "b.angle", "tip"]);
    assert_eq!(names(sim(1).record.as_deref().unwrap()), ["a.angle", "a.speed", "b.angle", "b.speed", "tip"]);
    assert_eq!(sim(0).report.unwrap().signals, ["a.angle", "b.angle", "tip.y"]);
    // A group is not a value, and names only outputs that exist.
    let bad = driver::check_text("bad.mbd", &text.replace("group angles = [a.angle, b.angle]", "group angles = [a.angle, c.angle]"));
    assert!(bad.diags.list.iter().any(|d| d.code == mbdc::diag::Code::UnknownOutput), "{:?}", bad.diags.list);
}

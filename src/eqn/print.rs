//! A stable text dump of expressions, for `mbdc eqs --format dump` and snapshot tests.
//!
//! Intermediate nodes are numbered `x1, x2, …` in topological order of the printed roots, so
//! the dump depends only on the expressions, not on how the DAG was built. Constants print
//! with at most seven significant digits.

use super::dag::{Dag, Node, NodeId, Var};
use rustc_hash::FxHashMap;
use std::fmt::Write;

/// Short, stable spelling of a constant.
pub fn short_float(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v.fract() == 0.0 && v.abs() < 1e7 {
        return format!("{}", v as i64);
    }
    let s = format!("{v}");
    if s.len() <= 9 {
        return s;
    }
    let e = format!("{v:.6e}");
    // Trim trailing zeros of the mantissa: 8.333330e-2 → 8.33333e-2.
    match e.split_once('e') {
        Some((m, x)) => {
            let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
            format!("{m}e{x}")
        }
        None => e,
    }
}

/// The printed name of a variable.
pub fn var_name(v: Var) -> String {
    match v {
        Var::Time => "t".into(),
        Var::Q(i) => format!("q{i}"),
        Var::U(i) => format!("u{i}"),
        Var::Ud(i) => format!("ud{i}"),
        Var::Z(i) => format!("z{i}"),
        Var::P(i) => format!("p{i}"),
        Var::Measure(i) => format!("m{i}"),
        Var::Lambda(i) => format!("lambda[{i}]"),
    }
}

/// Prints `name = expression` lines for the roots, sharing intermediates.
pub fn dump(dag: &Dag, roots: &[(String, NodeId)]) -> String {
    let ids: Vec<NodeId> = roots.iter().map(|r| r.1).collect();
    let cone = dag.cone(&ids);
    // Nodes used more than once (or roots) get a name; single-use ones are inlined.
    let mut uses: FxHashMap<NodeId, u32> = FxHashMap::default();
    for &id in &cone {
        match dag.node(id) {
            Node::Un(_, a) => *uses.entry(a).or_default() += 1,
            Node::Bin(_, a, b) => {
                *uses.entry(a).or_default() += 1;
                *uses.entry(b).or_default() += 1;
            }
            Node::Select(c, a, b) => {
                for x in [c, a, b] {
                    *uses.entry(x).or_default() += 1;
                }
            }
            Node::Table(_, a) => *uses.entry(a).or_default() += 1,
            Node::Field { t, y, z, .. } => {
                for x in [t, y, z] {
                    *uses.entry(x).or_default() += 1;
                }
            }
            _ => {}
        }
    }
    let mut text: FxHashMap<NodeId, String> = FxHashMap::default();
    let mut out = String::new();
    let mut next = 1;
    for &id in &cone {
        let s = match dag.node(id) {
            Node::Const(b) => short_float(f64::from_bits(b)),
            Node::Var(v) => var_name(v),
            Node::Un(op, a) => {
                if op == super::op::UnOp::Neg {
                    format!("-{}", paren(&text[&a]))
                } else {
                    format!("{}({})", op.name(), text[&a])
                }
            }
            Node::Bin(op, a, b) => {
                if op.is_infix() {
                    format!("{} {} {}", paren(&text[&a]), op.name(), paren(&text[&b]))
                } else {
                    format!("{}({}, {})", op.name(), text[&a], text[&b])
                }
            }
            Node::Select(c, a, b) => format!("if({}, {}, {})", text[&c], text[&a], text[&b]),
            Node::Table(k, a) => {
                let t = &dag.tables()[k as usize];
                format!("table{k}[{} pieces]({})", t.coefs.len(), text[&a])
            }
            Node::Field { field, which, t, y, z } => {
                let d: String =
                    [(1, "t"), (2, "y"), (4, "z")].iter().filter(|(b, _)| (which / 3) & b != 0).map(|(_, n)| format!("/d{n}")).collect();
                format!("field{field}.{}{d}({}, {}, {})", ["u", "v", "w"][which as usize % 3], text[&t], text[&y], text[&z])
            }
        };
        let is_op = !matches!(dag.node(id), Node::Const(_) | Node::Var(_));
        let is_root = ids.contains(&id);
        if is_op && (uses.get(&id).copied().unwrap_or(0) > 1 || (is_root && uses.contains_key(&id))) {
            let name = format!("x{next}");
            next += 1;
            let _ = writeln!(out, "{name} = {s}");
            text.insert(id, name);
        } else {
            text.insert(id, s);
        }
    }
    for (name, id) in roots {
        let _ = writeln!(out, "{name} = {}", text[id]);
    }
    out
}

fn paren(s: &str) -> String {
    if s.contains(' ') || s.starts_with('-') {
        format!("({s})")
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_short() {
        assert_eq!(short_float(9.81), "9.81");
        assert_eq!(short_float(1.0 / 12.0), "8.333333e-2");
        assert_eq!(short_float(3.0), "3");
        assert_eq!(short_float(-0.5), "-0.5");
    }

    #[test]
    fn shared_nodes_are_named() {
        let mut d = Dag::new();
        let q = d.var(Var::Q(0));
        let s = d.sin(q);
        let a = d.mul(s, s);
        let text = dump(&d, &[("y".into(), a)]);
        assert_eq!(text, "x1 = sin(q0)\ny = x1 * x1\n");
    }
}

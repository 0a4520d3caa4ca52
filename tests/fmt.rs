//! `mbdc fmt`: the formatter never changes what a text means, is a fixed point, keeps every
//! comment, and lays statements out canonically.

use mbdc::fmt::{format_text, same_syntax};
use mbdc::FileId;
use std::path::{Path, PathBuf};

fn mbd_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for e in entries {
        if e.is_dir() {
            mbd_files(&e, out);
        } else if e.extension().is_some_and(|x| x == "mbd") {
            out.push(e);
        }
    }
}

fn fmt(text: &str) -> String {
    format_text(FileId(0), text).unwrap_or_else(|d| panic!("{}: {}", d.code, d.message))
}

/// Every comment of a text, in order (line and block comments, outside strings).
fn comments(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(k) = rest.find(['/', '"']) {
        let r = &rest[k..];
        if let Some(inside) = r.strip_prefix('"') {
            let end = inside.find('"').map_or(r.len(), |e| e + 2);
            rest = &r[end..];
        } else if r.starts_with("//") {
            let end = r.find('\n').unwrap_or(r.len());
            out.push(r[..end].trim_end().to_string());
            rest = &r[end..];
        } else if r.starts_with("/*") {
            let end = r.find("*/").map_or(r.len(), |e| e + 2);
            out.push(r[..end].to_string());
            rest = &r[end..];
        } else {
            rest = &r[1..];
        }
    }
    out
}

/// For every `.mbd` file of the repository that parses (the models, the standard library,
/// the test and documentation cases): the formatted text parses to the same syntax tree,
/// spans aside; formatting it again changes nothing; no comment is lost or moved past
/// another. (Files that do not parse, the syntax-error cases, must be refused.)
#[test]
fn formatting_keeps_the_meaning_of_every_bundled_file_and_is_a_fixed_point() {
    let mut files = Vec::new();
    for d in ["models", "stdlib", "tests", "docs"] {
        mbd_files(Path::new(d), &mut files);
    }
    let mut formatted = 0;
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        let Ok(once) = format_text(FileId(0), &text) else {
            assert!(mbdc::syntax::parser::parse_file(FileId(0), &text).is_err(), "{} parses but was not formatted", f.display());
            continue;
        };
        assert!(same_syntax(FileId(0), &text, &once), "{}: formatting changed the syntax tree", f.display());
        let twice = fmt(&once);
        assert_eq!(once, twice, "{}: formatting is not a fixed point", f.display());
        assert_eq!(comments(&text), comments(&once), "{}: comments changed", f.display());
        formatted += 1;
    }
    // The test must not pass by finding nothing: the repository has over a hundred models.
    assert!(formatted > 100, "only {formatted} files formatted");
}

/// The bundled models are kept formatted (`.ci/run` checks it too).
#[test]
fn bundled_models_are_formatted() {
    let mut files = Vec::new();
    mbd_files(Path::new("models"), &mut files);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        assert_eq!(fmt(&text), text, "{} is not formatted: run `mbdc fmt {}`", f.display(), f.display());
    }
}

#[test]
fn layout_of_a_messy_file() {
    let messy = r#"//! A messy model.
use std::shapes::{rod,tube}
const L=2 m // length


/// The pendulum.
model Pendulum{ param theta0 : deg = 30deg; body arm : rigid { mass=1kg , inertia=[ 1,1,1 ]kg * m ^ 2 }
    joint pivot : revolute( ground , arm , at=[0,0,0]m,axis = [0, 0, 1] ) {initial=theta0}
  output tip=position( arm@[ L,0,0 ] ) as mm
    output e = -x^-2+(a+b)*c.d[ 1 ] // energy
    inertia = [[1, 0, 0],
        [0, 1, 0],
          [0, 0, 1]] kg*m^2

    for i in 0 .. 3 { point p[i] = [i, 0, 0] m }
    if a>=b&&!c { x = 1 } else if d { x = 2 }
    else { x = 3 }
    /* block */ shape = { a = 1; b = 2 }
}

simulate swing on Pendulum { duration=10 s record every 1 ms { tip , e[*] }
    when hit: x > 1 m { record; stop } }
"#;
    insta::assert_snapshot!("messy", fmt(messy));
}

/// A mesh block written on few lines is laid out one statement per line, with its loops and
/// element calls; formatting it again changes nothing.
#[test]
fn layout_of_a_mesh_block() {
    let messy = r#"const frame = mesh { node a=[0,0,0]m; node b = [0, 0, 3] m
  for i in 0..3 { node n[i] = [i+1,0,3]m }
    beam3d( a,b,section=tube , orient=[1,0,0] ); rod(a, n[0], material = steel, A = 5 cm^2)
  spring(n[2], k=2e5 N/m, dofs="3") ; fix([a, b], dofs = "123") set tip=[n[2]] }
"#;
    let out = fmt(messy);
    assert_eq!(
        out,
        r#"const frame = mesh {
    node a = [0, 0, 0] m
    node b = [0, 0, 3] m
    for i in 0..3 {
        node n[i] = [i + 1, 0, 3] m
    }
    beam3d(a, b, section = tube, orient = [1, 0, 0])
    rod(a, n[0], material = steel, A = 5 cm^2)
    spring(n[2], k = 2e5 N/m, dofs = "3")
    fix([a, b], dofs = "123")
    set tip = [n[2]]
}
"#
    );
    assert_eq!(fmt(&out), out);
    assert!(same_syntax(FileId(0), messy, &out), "{out}");
}

#[test]
fn comments_stay_on_their_lines() {
    let text = "model M { // header\n    // before a\n    a = 1 // after a\n\n\n\n    // before }\n}\n";
    let out = fmt(text);
    assert_eq!(out, "model M { // header\n    // before a\n    a = 1 // after a\n\n    // before }\n}\n");
}

/// A unit stands on its number's line: a line break after a unit is kept, so a
/// multiplication on the next line is not read into the unit.
#[test]
fn line_breaks_after_units_are_kept() {
    let text = "model M {\n    a = 2 m\n        * s\n}\n";
    assert_eq!(fmt(text), text);
    // `(2 m)^(-2)` written without parentheses keeps the blank that makes it a power.
    let pow = "model M {\n    a = 2 m ^ - 2\n}\n";
    let out = fmt(pow);
    assert!(same_syntax(FileId(0), pow, &out), "{out}");
}

#[test]
fn a_file_that_does_not_parse_is_refused_with_the_syntax_error() {
    let e = format_text(FileId(0), "model M { a = }").unwrap_err();
    assert_eq!(e.code, mbdc::Code::SyntaxError);
}

//! `mbdc lsp` driven by a Language Server Protocol client: the test spawns the server,
//! speaks JSON-RPC with `Content-Length` framing over its standard input and output, and
//! checks diagnostics, hover, definition, completion, symbols and the shutdown handshake.
//! Also: the VS Code extension's grammar parses and its reserved words are the compiler's.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

/// How long one answer may take (a debug build on a loaded 2-core machine).
const WAIT: Duration = Duration::from_secs(120);

struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    rx: Receiver<Value>,
    /// Messages read while waiting for another one.
    pending: Vec<Value>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mbdc"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start mbdc lsp");
        let stdin = child.stdin.take();
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut len = None;
                loop {
                    let mut line = String::new();
                    if r.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(v) = line.strip_prefix("Content-Length: ") {
                        len = v.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; len.expect("a Content-Length header")];
                if r.read_exact(&mut body).is_err() {
                    return;
                }
                let v: Value = serde_json::from_slice(&body).expect("the server writes JSON");
                if tx.send(v).is_err() {
                    return;
                }
            }
        });
        let mut c = Client { child, stdin, rx, pending: Vec::new(), next_id: 0 };
        let caps = c.request("initialize", json!({ "processId": null, "rootUri": null, "capabilities": {} }));
        assert_eq!(caps["capabilities"]["hoverProvider"], json!(true), "{caps}");
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        let stdin = self.stdin.as_mut().expect("stdin open");
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write to the server");
        stdin.flush().expect("flush");
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Sends a request and returns its result (the test fails on an error response).
    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        let msg = self.wait(|m| m["id"] == json!(id));
        assert!(msg.get("error").is_none(), "{method} failed: {msg}");
        msg["result"].clone()
    }

    /// The next message that `pick` accepts (earlier messages are kept for later waits).
    fn wait(&mut self, pick: impl Fn(&Value) -> bool) -> Value {
        if let Some(k) = self.pending.iter().position(&pick) {
            return self.pending.remove(k);
        }
        loop {
            let m = self.rx.recv_timeout(WAIT).expect("the server answers in time");
            if pick(&m) {
                return m;
            }
            self.pending.push(m);
        }
    }

    /// The next diagnostics published for `uri`.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        let m = self.wait(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri);
        m["params"]["diagnostics"].as_array().cloned().unwrap_or_default()
    }

    fn open(&mut self, uri: &str, text: &str) {
        self.notify("textDocument/didOpen", json!({ "textDocument": { "uri": uri, "languageId": "mbd", "version": 1, "text": text } }));
    }

    fn change(&mut self, uri: &str, version: i32, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": uri, "version": version }, "contentChanges": [{ "text": text }] }),
        );
    }

    fn at(&mut self, method: &str, uri: &str, line: u32, character: u32) -> Value {
        self.request(method, json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": character } }))
    }

    /// shutdown, exit, and the exit code.
    fn finish(mut self) -> i32 {
        let r = self.request("shutdown", Value::Null);
        assert_eq!(r, Value::Null);
        self.notify("exit", Value::Null);
        self.stdin = None;
        let status = self.child.wait().expect("the server ends");
        status.code().expect("an exit code, not a signal")
    }
}

/// A directory of its own for each test's files (the server reads `use`d files from disk).
fn dir(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("lsp").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("test directory");
    d
}

fn uri(path: &std::path::Path) -> String {
    format!("file://{}", path.display())
}

const PENDULUM: &str = "model Pendulum {
    space = planar
    gravity = [0, -9.81, 0] m/s^2
    /// Length of the arm.
    param L = 0.5 m
    body arm: rigid {
        mass = 2 kg
        inertia = 0.1 kg*m^2
        com = [L, 0, 0]
    }
    joint hinge: revolute(ground, arm) {
        at = [0, 0, 0] m
    }
    output tip = position(arm @ [2 * L, 0, 0]) as mm
}
simulate swing on Pendulum { duration = 1 s }
";

/// (line, character) of the `n`th occurrence (from 0) of `what` in `text`, in UTF-16 units.
fn pos(text: &str, what: &str, n: usize) -> (u32, u32) {
    let at = text.match_indices(what).nth(n).unwrap_or_else(|| panic!("`{what}` #{n} in the text")).0;
    let line = text[..at].matches('\n').count() as u32;
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, text[start..at].encode_utf16().count() as u32)
}

#[test]
fn diagnostics_follow_the_edits() {
    let d = dir("diagnostics");
    let u = uri(&d.join("p.mbd"));
    let mut c = Client::start();
    // `mass = 2 s`, with `é` before it on the line so that UTF-16 columns differ from bytes.
    let bad = PENDULUM.replace("        mass = 2 kg", "        /*é*/ mass = 2 s");
    c.open(&u, &bad);
    let diags = c.diagnostics(&u);
    assert_eq!(diags.len(), 1, "{diags:?}");
    let e = &diags[0];
    assert_eq!(e["code"], "E0301");
    assert_eq!(e["severity"], 1, "an error");
    let (line, col) = pos(&bad, "2 s", 0);
    assert_eq!(line, 6);
    assert_eq!(col, 21, "`/*é*/` is 6 bytes but 5 UTF-16 units");
    // The primary label covers the quantity `2 s`.
    assert_eq!(e["range"]["start"], json!({ "line": 6, "character": col }), "{e}");
    assert_eq!(e["range"]["end"], json!({ "line": 6, "character": col + 3 }), "{e}");
    let message = e["message"].as_str().unwrap();
    assert!(message.starts_with("expected a mass (kg), found a time (s)"), "{message}");
    assert!(message.contains("help: check the unit of the value"), "{message}");
    let related = e["relatedInformation"].as_array().expect("the other label");
    assert_eq!(related[0]["message"], "a mass (kg) is expected here");
    assert_eq!(related[0]["location"]["uri"], u);
    assert_eq!(related[0]["location"]["range"]["start"], json!({ "line": 6, "character": 14 }));

    c.change(&u, 2, PENDULUM);
    assert_eq!(c.diagnostics(&u), Vec::<Value>::new(), "the fixed text has no diagnostics");
    assert_eq!(c.finish(), 0);
}

#[test]
fn hover_shows_values_units_and_documentation() {
    let d = dir("hover");
    let u = uri(&d.join("p.mbd"));
    let mut c = Client::start();
    c.open(&u, PENDULUM);
    let text = |h: &Value| h["contents"]["value"].as_str().unwrap_or("").to_string();
    // A parameter used in an expression: its declaration, doc comment, value and unit.
    let (l, ch) = pos(PENDULUM, "[L, 0, 0]", 0);
    let h = c.at("textDocument/hover", &u, l, ch + 1);
    let s = text(&h);
    assert!(s.contains("param L = 0.5 m"), "{s}");
    assert!(s.contains("Length of the arm."), "{s}");
    assert!(s.contains("a length (m) = 0.5 m"), "{s}");
    // A body: its mass as elaborated.
    let (l, ch) = pos(PENDULUM, "arm: rigid", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch + 1));
    assert!(s.contains("rigid body: mass 2 kg"), "{s}");
    // A joint: its kind and degrees of freedom.
    let (l, ch) = pos(PENDULUM, "hinge", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch + 1));
    assert!(s.contains("revolute joint: 1 degree(s) of freedom"), "{s}");
    // A property key: its documentation.
    let (l, ch) = pos(PENDULUM, "inertia", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch + 1));
    assert!(s.contains("moment of inertia"), "{s}");
    // A keyword.
    let (l, ch) = pos(PENDULUM, "joint", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch + 1));
    assert!(s.contains("joint NAME: revolute(parent, child)"), "{s}");
    // An expression: its dimension and value, from the compiler's own evaluation
    // (2 × 0.5 m = 1 m; `2 * L` is a length).
    let (l, ch) = pos(PENDULUM, "* L", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch));
    assert!(s.contains("a length (m) = 1 m"), "{s}");
    // A number in the gravity vector: the vector, with its unit.
    let (l, ch) = pos(PENDULUM, "9.81", 0);
    let s = text(&c.at("textDocument/hover", &u, l, ch + 1));
    assert!(s.contains("a 3-vector (m/s^2) = [0, -9.81, 0] m/s^2"), "{s}");
    assert_eq!(c.finish(), 0);
}

#[test]
fn definition_of_names() {
    let d = dir("definition");
    let lib = d.join("lib.mbd");
    std::fs::write(&lib, "/// Standard arm length.\nconst arm_length = 0.5 m\n").unwrap();
    let text = format!("use \"./lib.mbd\" as lib\n{}", PENDULUM.replace("param L = 0.5 m", "param L = lib::arm_length"));
    let u = uri(&d.join("p.mbd"));
    let mut c = Client::start();
    c.open(&u, &text);
    assert_eq!(c.diagnostics(&u), Vec::<Value>::new());
    // The joint's child body → the body's name.
    let (l, ch) = pos(&text, "arm) {", 0);
    let r = c.at("textDocument/definition", &u, l, ch + 1);
    let (bl, bc) = pos(&text, "arm: rigid", 0);
    assert_eq!(r["uri"], u);
    assert_eq!(r["range"], json!({ "start": { "line": bl, "character": bc }, "end": { "line": bl, "character": bc + 3 } }));
    // The model of an analysis.
    let (l, ch) = pos(&text, "on Pendulum", 0);
    let r = c.at("textDocument/definition", &u, l, ch + 4);
    assert_eq!(r["range"]["start"], json!({ "line": 1, "character": 6 }));
    // An imported module's item → the other file.
    let (l, ch) = pos(&text, "arm_length", 0);
    let r = c.at("textDocument/definition", &u, l, ch + 2);
    assert_eq!(r["uri"], uri(&lib.canonicalize().unwrap()));
    assert_eq!(r["range"]["start"], json!({ "line": 1, "character": 6 }));
    // Its hover reads the doc comment there.
    let h = c.at("textDocument/hover", &u, l, ch + 2);
    assert!(h["contents"]["value"].as_str().unwrap().contains("Standard arm length."), "{h}");
    assert_eq!(c.finish(), 0);
}

#[test]
fn completion_offers_the_keys_of_the_block() {
    let d = dir("completion");
    let u = uri(&d.join("p.mbd"));
    let mut c = Client::start();
    // Half-typed: `ax` on its own line in the joint block.
    let text = PENDULUM.replace("        at = [0, 0, 0] m\n", "        at = [0, 0, 0] m\n        ax\n");
    c.open(&u, &text);
    let diags = c.diagnostics(&u);
    assert_eq!(diags[0]["code"], "E0101", "a syntax error while typing: {diags:?}");
    let (l, ch) = pos(&text, "ax\n", 0);
    let items = c.at("textDocument/completion", &u, l, ch + 2);
    let labels: Vec<&str> = items.as_array().unwrap().iter().map(|i| i["label"].as_str().unwrap()).collect();
    for k in mbdc::kinds::JointKind::Revolute.keys() {
        assert!(labels.contains(k), "`{k}` offered in a revolute joint: {labels:?}");
    }
    assert!(!labels.contains(&"mass"), "a body's key is not a joint's: {labels:?}");
    // In an expression: the names in scope and the built-ins.
    let (l, ch) = pos(&text, "2 * L", 0);
    let items = c.at("textDocument/completion", &u, l, ch + 4);
    let labels: Vec<&str> = items.as_array().unwrap().iter().map(|i| i["label"].as_str().unwrap()).collect();
    for n in ["L", "arm", "hinge", "sin"] {
        assert!(labels.contains(&n), "`{n}` in scope: {labels:?}");
    }
    // After `joint NAME:`, the joint kinds.
    let text2 = text.replace("joint hinge: revolute", "joint hinge: ");
    c.change(&u, 2, &text2);
    let (l, ch) = pos(&text2, "hinge: ", 0);
    let items = c.at("textDocument/completion", &u, l, ch + 7);
    let labels: Vec<&str> = items.as_array().unwrap().iter().map(|i| i["label"].as_str().unwrap()).collect();
    assert!(labels.contains(&"revolute") && labels.contains(&"universal"), "{labels:?}");
    assert_eq!(c.finish(), 0);
}

#[test]
fn document_symbols_are_nested() {
    let d = dir("symbols");
    let u = uri(&d.join("p.mbd"));
    let mut c = Client::start();
    c.open(&u, PENDULUM);
    let r = c.request("textDocument/documentSymbol", json!({ "textDocument": { "uri": u } }));
    let tops: Vec<&str> = r.as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(tops, ["Pendulum", "swing"]);
    let model = &r[0];
    let children: Vec<&str> = model["children"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(children, ["L", "arm", "hinge", "tip"]);
    assert_eq!(model["children"][2]["detail"], "joint revolute");
    assert_eq!(r[1]["detail"], "analysis simulate on Pendulum");
    assert_eq!(c.finish(), 0);
}

/// A deterministic stream of characters: what a fuzzer would type.
fn soup(seed: u64, n: usize) -> String {
    const PIECES: &[&str] = &[
        "{",
        "}",
        "(",
        ")",
        "[",
        "]",
        "\"",
        "/*",
        "*/",
        "//",
        "\n",
        " ",
        "=",
        "==",
        ":",
        "::",
        ",",
        ";",
        ".",
        "@",
        "^",
        "-",
        "1e999",
        "0",
        "2.5",
        "m",
        "kg",
        "model",
        "M",
        "body",
        "joint",
        "revolute",
        "param",
        "for",
        "i",
        "in",
        "0..",
        "use",
        "\"./x.mbd\"",
        "é",
        "𝜃",
        "\u{0}",
        "\u{FEFF}",
        "\t",
        "simulate",
        "on",
        "output",
        "x",
        "if",
        "else",
        "mass",
        "component",
        "instance",
        "=",
    ];
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut out = String::new();
    for _ in 0..n {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        out.push_str(PIECES[(s >> 33) as usize % PIECES.len()]);
    }
    out
}

#[test]
fn garbage_gives_diagnostics_not_a_crash() {
    let d = dir("garbage");
    let mut c = Client::start();
    for k in 0..12u64 {
        let u = uri(&d.join(format!("g{k}.mbd")));
        let text = soup(k, 40 + 30 * k as usize);
        c.open(&u, &text);
        let diags = c.diagnostics(&u);
        assert!(!diags.is_empty(), "garbage #{k} has diagnostics: {text:?}");
        for e in &diags {
            assert!(e["code"].as_str().is_some_and(|c| c.starts_with('E') || c.starts_with('W')), "{e}");
        }
        // Every feature answers at a few places, past the end included.
        let lines = text.matches('\n').count() as u32;
        for (l, ch) in [(0, 0), (lines / 2, 3), (lines, 1), (lines + 5, 99)] {
            for m in ["textDocument/hover", "textDocument/definition", "textDocument/completion"] {
                c.at(m, &u, l, ch);
            }
        }
        c.request("textDocument/documentSymbol", json!({ "textDocument": { "uri": u } }));
        c.notify("textDocument/didClose", json!({ "textDocument": { "uri": u } }));
    }
    assert_eq!(c.finish(), 0, "the server is still there and ends cleanly");
}

#[test]
fn exit_without_shutdown_is_an_error() {
    let mut c = Client::start();
    c.notify("exit", Value::Null);
    c.stdin = None;
    assert_eq!(c.child.wait().unwrap().code(), Some(1), "the protocol's exit code without shutdown");
}

/// The reserved words of the compiler: the alternatives of the `keyword` rule of the grammar
/// (`"f" ~ ("n" | "or" | "alse")` is `fn`, `for`, `false`).
fn reserved_words() -> Vec<String> {
    let pest = include_str!("../grammar/mbd.pest");
    let start = pest.find("keyword = @{").expect("the keyword rule");
    let rule = &pest[start..start + pest[start..].find("\n}").unwrap()];
    let mut words = Vec::new();
    for line in rule.lines() {
        let line = line.trim().trim_start_matches("~ (").trim_start_matches('|').trim();
        let quoted: Vec<&str> = line.split('"').skip(1).step_by(2).collect();
        if line.starts_with('"') && quoted.len() >= 2 {
            words.extend(quoted[1..].iter().map(|rest| format!("{}{rest}", quoted[0])));
        }
    }
    words.sort();
    words
}

#[test]
fn the_grammar_of_the_extension_knows_the_reserved_words() {
    let words = reserved_words();
    assert!(words.len() >= 20, "{words:?}");
    // Each is reserved indeed: it cannot name a constant.
    for w in &words {
        let src = format!("const {w} = 1");
        assert!(mbdc::syntax::parser::parse_file(mbdc::FileId(0), &src).is_err(), "`{w}` is reserved");
    }
    let grammar: Value = serde_json::from_str(include_str!("../editors/vscode/syntaxes/mbd.tmLanguage.json")).expect("the grammar is JSON");
    assert_eq!(grammar["scopeName"], "source.mbd");
    let reserved = grammar["repository"]["keywords"]["patterns"]
        .as_array()
        .and_then(|ps| ps.iter().find(|p| p["name"] == "keyword.other.reserved.mbd"))
        .and_then(|p| p["match"].as_str())
        .expect("a pattern `keyword.other.reserved.mbd`");
    let inner = reserved.trim_start_matches("\\b(").trim_end_matches(")\\b");
    let mut listed: Vec<String> = inner.split('|').map(str::to_string).collect();
    listed.sort();
    assert_eq!(listed, words, "the grammar's reserved words are the compiler's");
    let package: Value = serde_json::from_str(include_str!("../editors/vscode/package.json")).expect("package.json is JSON");
    assert_eq!(package["contributes"]["languages"][0]["id"], "mbd");
    assert_eq!(package["contributes"]["languages"][0]["extensions"], json!([".mbd"]));
    let config: Value =
        serde_json::from_str(include_str!("../editors/vscode/language-configuration.json")).expect("language-configuration.json is JSON");
    assert_eq!(config["comments"]["lineComment"], "//");
}

/// The keys completion offers in each block are the ones the compiler accepts there: a block
/// with an unknown key makes the compiler list what it accepts (E0211's note).
#[test]
fn completion_keys_are_the_compilers() {
    use mbdc::kinds::JointKind;
    use mbdc::lsp::docs::Block;
    let model = |inner: &str| {
        format!(
            "model M {{\n body b: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}\n joint j: revolute(ground, b)\n runway r {{ }}\n {inner}\n}}\n"
        )
    };
    let mut cases: Vec<(Block, String)> = vec![
        (Block::Model, "model M { zz = 1 }".into()),
        (Block::RigidBody, "model M { body c: rigid { mass = 1 kg, zz = 1 } }".into()),
        (Block::FlexibleBody, "model M { body c: flexible { zz = 1 } }".into()),
        (Block::Spring, model("spring_damper s(ground @ [0, 0, 0] m, b @ [0, 0, 0] m) { zz = 1 }")),
        (Block::JointSpring, model("spring_damper s on j { zz = 1 }")),
        (Block::Input, model("input i = torque(j) { zz = 1 }")),
        (Block::Runway, model("runway q { zz = 1 }")),
        (Block::State, model("state z { initial = 0, zz = 1 }")),
        (Block::Contact, model("contact c: wheel(b, r) { zz = 1 }")),
    ];
    for k in JointKind::ALL {
        cases.push((Block::Joint(k), model(&format!("joint k: {}(ground, b) {{ zz = 1 }}", k.name()))));
    }
    for kind in ["simulate", "equilibrium", "modes", "linearize", "campbell", "floquet"] {
        cases.push((Block::Analysis(kind), format!("{}\n{kind} a on M {{ zz = 1 }}", model(""))));
    }
    cases.push((Block::Analysis("sweep"), format!("{}\nsimulate s on M {{ duration = 1 s }}\nsweep w on s {{ zz = 1 }}", model(""))));
    cases.push((Block::Report, format!("{}\nsimulate s on M {{ duration = 1 s\n report {{ zz = 1 }} }}", model(""))));
    for (block, text) in cases {
        let diags = match mbdc::driver::load_text("keys.mbd", &text, &[]) {
            Ok(s) => s.diags.list,
            Err(f) => f.diags.list,
        };
        let d = diags
            .iter()
            .find(|d| d.code == mbdc::Code::UnknownProperty && d.message.contains("`zz`"))
            .unwrap_or_else(|| panic!("{block:?}: no E0211 for `zz` in\n{text}\n{diags:#?}"));
        let note = d.notes.iter().find_map(|n| n.strip_prefix("properties of ")).expect("the list of properties");
        let listed: Vec<&str> = note.split_once(": ").expect("NAME: KEYS").1.split(", ").collect();
        let mut listed = listed;
        let mut ours = block.keys().to_vec();
        listed.sort();
        ours.sort();
        assert_eq!(ours, listed, "{block:?}");
    }
}

//! `mbdc lsp`: a Language Server Protocol server over standard input and output.
//!
//! It keeps the text of every open document (full synchronisation) and answers from it:
//! diagnostics as you type (the compiler's front end on the unsaved text, other files
//! reached by `use` read from their open buffers or from disk: [`diagnostics`]), hover, go
//! to definition, completion and document symbols ([`features`]). Requests are answered one
//! at a time; documents changed by a burst of edits are checked once the burst has been
//! read, so a fast typist is not kept waiting for checks of texts already replaced.
//!
//! The server must outlive any text: the front end is bounded ([`crate::limits`], the
//! nesting scan), and each message is handled under `catch_unwind`, so a bug answers one
//! request with an error instead of ending the session.

pub mod diagnostics;
pub mod docs;
pub mod features;
pub mod index;
pub mod text;

use features::Doc;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{self as notif, Notification as _};
use lsp_types::request::{self as req, Request as _};
use lsp_types::{
    CompletionOptions, HoverProviderCapability, OneOf, PublishDiagnosticsParams, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, Url,
};
use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

/// An open document.
struct Open {
    text: String,
    version: i32,
}

#[derive(Default)]
struct Server {
    docs: HashMap<Url, Open>,
    /// Documents whose diagnostics are out of date.
    dirty: BTreeSet<Url>,
}

/// Runs the server on standard input and output until the client says `exit`. `Err`: the
/// connection failed, or the client exited without `shutdown` (exit code 1, as the
/// protocol asks).
pub fn run() -> Result<(), String> {
    let (connection, io) = Connection::stdio();
    let caps = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions { trigger_characters: Some(vec![".".into(), ":".into()]), ..Default::default() }),
        document_symbol_provider: Some(OneOf::Left(true)),
        ..Default::default()
    };
    let caps = serde_json::to_value(caps).map_err(|e| e.to_string())?;
    connection.initialize(caps).map_err(|e| format!("the client did not initialize: {e}"))?;
    let served = serve(&connection);
    drop(connection);
    io.join().map_err(|e| format!("reading or writing the connection failed: {e}"))?;
    served
}

fn serve(connection: &Connection) -> Result<(), String> {
    let mut server = Server::default();
    loop {
        let msg = connection.receiver.recv().map_err(|_| "the client closed the connection without `exit`".to_string())?;
        match msg {
            Message::Request(r) => {
                if connection.handle_shutdown(&r).map_err(|e| e.to_string())? {
                    return Ok(());
                }
                let resp = guarded(|| server.request(&r)).unwrap_or_else(|| {
                    Response::new_err(
                        r.id.clone(),
                        ErrorCode::InternalError as i32,
                        "internal error in mbdc (a bug, please report it with the model file)".into(),
                    )
                });
                send(connection, Message::Response(resp))?;
            }
            Message::Notification(n) => {
                if n.method == notif::Exit::METHOD {
                    return Err("the client exited without `shutdown`".into());
                }
                server.notification(n);
            }
            Message::Response(_) => {}
        }
        // A burst of edits is read before any document is checked.
        if connection.receiver.is_empty() {
            for uri in std::mem::take(&mut server.dirty) {
                let Some(diags) = guarded(|| server.check(&uri)) else { continue };
                let version = server.docs.get(&uri).map(|d| d.version);
                let params = PublishDiagnosticsParams { uri, diagnostics: diags, version };
                send(connection, Message::Notification(Notification::new(notif::PublishDiagnostics::METHOD.into(), params)))?;
            }
        }
    }
}

fn send(connection: &Connection, msg: Message) -> Result<(), String> {
    connection.sender.send(msg).map_err(|_| "the connection is closed".to_string())
}

/// Runs `f`, turning a panic into `None` (the panic hook has reported it on stderr).
fn guarded<T>(f: impl FnOnce() -> T) -> Option<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).ok()
}

/// The file path a document stands for (an unsaved document without one: a name in the
/// current directory, so that its relative `use`s resolve from there).
fn path_of(uri: &Url) -> PathBuf {
    uri.to_file_path().unwrap_or_else(|_| PathBuf::from("untitled.mbd"))
}

impl Server {
    fn notification(&mut self, n: Notification) {
        match n.method.as_str() {
            notif::DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    self.docs.insert(d.uri.clone(), Open { text: d.text, version: d.version });
                    self.changed(d.uri);
                }
            }
            notif::DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(n.params) {
                    let uri = p.text_document.uri;
                    // Full synchronisation: the last change is the whole text.
                    if let (Some(doc), Some(c)) = (self.docs.get_mut(&uri), p.content_changes.into_iter().last()) {
                        doc.text = c.text;
                        doc.version = p.text_document.version;
                    }
                    self.changed(uri);
                }
            }
            notif::DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params) {
                    self.docs.remove(&p.text_document.uri);
                    self.dirty.remove(&p.text_document.uri);
                    // Files that `use` it now read it from disk.
                    self.dirty.extend(self.docs.keys().cloned());
                }
            }
            _ => {}
        }
    }

    /// A document changed: it and every other open document (which may `use` it) are out
    /// of date.
    fn changed(&mut self, uri: Url) {
        self.dirty.extend(self.docs.keys().cloned());
        self.dirty.insert(uri);
    }

    /// The other open documents that are files, for `use`.
    fn others(&self, uri: &Url) -> Vec<(PathBuf, String)> {
        self.docs.iter().filter(|(u, _)| *u != uri).filter_map(|(u, d)| Some((u.to_file_path().ok()?, d.text.clone()))).collect()
    }

    fn check(&self, uri: &Url) -> Vec<lsp_types::Diagnostic> {
        let Some(doc) = self.docs.get(uri) else { return Vec::new() };
        diagnostics::check(uri, &path_of(uri), &doc.text, &self.others(uri))
    }

    fn request(&self, r: &Request) -> Response {
        let id = r.id.clone();
        let with_doc = |uri: &Url, f: &dyn Fn(&Doc) -> serde_json::Value| -> serde_json::Value {
            let Some(open) = self.docs.get(uri) else { return serde_json::Value::Null };
            let path = path_of(uri);
            let others = self.others(uri);
            f(&Doc { uri, path: &path, text: &open.text, open: &others })
        };
        let json = |v: Result<serde_json::Value, serde_json::Error>| v.unwrap_or(serde_json::Value::Null);
        let result = match r.method.as_str() {
            req::HoverRequest::METHOD => match serde_json::from_value::<lsp_types::HoverParams>(r.params.clone()) {
                Ok(p) => {
                    let at = p.text_document_position_params;
                    with_doc(&at.text_document.uri, &|d| json(serde_json::to_value(features::hover(d, at.position))))
                }
                Err(e) => return invalid(id, e),
            },
            req::GotoDefinition::METHOD => match serde_json::from_value::<lsp_types::GotoDefinitionParams>(r.params.clone()) {
                Ok(p) => {
                    let at = p.text_document_position_params;
                    with_doc(&at.text_document.uri, &|d| json(serde_json::to_value(features::definition(d, at.position))))
                }
                Err(e) => return invalid(id, e),
            },
            req::Completion::METHOD => match serde_json::from_value::<lsp_types::CompletionParams>(r.params.clone()) {
                Ok(p) => {
                    let at = p.text_document_position;
                    with_doc(&at.text_document.uri, &|d| json(serde_json::to_value(features::completion(d, at.position))))
                }
                Err(e) => return invalid(id, e),
            },
            req::DocumentSymbolRequest::METHOD => match serde_json::from_value::<lsp_types::DocumentSymbolParams>(r.params.clone()) {
                Ok(p) => with_doc(&p.text_document.uri, &|d| json(serde_json::to_value(features::symbols(d)))),
                Err(e) => return invalid(id, e),
            },
            _ => return Response::new_err(id, ErrorCode::MethodNotFound as i32, format!("mbdc lsp does not answer `{}`", r.method)),
        };
        Response::new_ok(id, result)
    }
}

fn invalid(id: lsp_server::RequestId, e: serde_json::Error) -> Response {
    Response::new_err(id, ErrorCode::InvalidParams as i32, e.to_string())
}

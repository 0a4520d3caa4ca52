//! # mbdc — a compiler and solver suite for multibody models
//!
//! ```text
//! .mbd text ──parse──▶ ast::File ──sema──▶ hir::Program ──model::lower──▶ model::Model
//!                                                               │
//!                          formulate::formulate ◀───────────────┘
//!                                   │
//!                                   ▼
//!                            eqn::System (M(q,p), f(t,q,u,p), q̇ = N(q)u, outputs y)
//!                                   │ analysis::compiled::build (schedules the tapes)
//!                                   ▼
//!                  Tape ──▶ interpreter ┐ same op table,
//!                       └─▶ Rust emitter ─rustc─▶ cdylib ┘ bit-identical results
//!                                   │  both implement backend::Kernel
//!                                   ▼
//!                     solve::simulate (explicit RK, dense output) ──▶ post (CSV/JSON)
//! ```
//!
//! Each arrow is one public entry function in its own module:
//! [`syntax::parser::parse_file`], [`sema::compile`], [`model::lower`],
//! [`formulate::formulate`], [`backend::tape::Tape::build`], [`backend::jit::compile`],
//! [`solve::simulate`], [`post::write_results`]. Stage outputs document their invariants so
//! later stages do not check again. [`driver`] loads a file; [`analysis`] builds it once
//! ([`analysis::Compiled`]) and runs its analyses, each kind behind the
//! [`analysis::Analysis`] trait of [`analysis::registry`].

pub mod aero;
pub mod analysis;
pub mod backend;
pub mod diag;
pub mod driver;
pub mod eqn;
pub mod fem;
pub mod fmt;
pub mod fmu;
pub mod formulate;
pub mod ground;
pub mod kinds;
pub mod limits;
pub mod lsp;
pub mod model;
pub mod post;
pub mod sema;
pub mod solve;
pub mod source;
pub mod sweep;
pub mod syntax;
pub mod timings;
pub mod view;
pub mod wind;

pub use diag::{Code, Diagnostic, Diagnostics, Severity};
pub use source::{FileId, SourceMap, Span};

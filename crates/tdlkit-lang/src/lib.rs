//! The Task Description Language (TDL) front end.
//!
//! The pipeline is `source → tokens → AST → checked program → automaton`:
//!
//! - [`span`]: byte spans, file ids and the source map;
//! - [`diag`]: renderer-independent diagnostics, rendered as rustc-like text or JSON.
#![deny(missing_docs)]

pub mod ast;
pub mod compile;
pub mod diag;
pub mod fmt;
pub mod lexer;
pub mod parser;
pub mod prelude;
pub mod program;
pub mod span;
pub mod token;
pub mod tree;

pub use diag::{Diagnostic, Label, RenderOptions, Severity};
pub use span::{FileId, SourceMap, Span, Spanned};

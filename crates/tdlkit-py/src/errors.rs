//! The binding's one error translator: every Rust error becomes the `tdlkit.errors` class
//! that matches it, carrying its structured fields (`path`, `line`, `field`; diagnostics as
//! JSON beside their rendering), so Python never parses an error message.
//!
//! - [`raise`]: a named class with a message and its fields (the base of the others);
//! - [`engine`]: an automata-engine error;
//! - [`diagnostics`]: front-end diagnostics (`TdlSyntaxError` when any is a lexing or
//!   parsing error, else `TdlCheckError`);
//! - [`compiled_task`]: a defective compiled-task file.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use tdlkit_automata::{Error as EngineError, ErrorKind};
use tdlkit_lang::diag::codes;
use tdlkit_lang::{render_all, render_json, Diagnostic, RenderOptions, SourceMap};

/// Raises `tdlkit.errors.<class>(message, path=…, line=…, field=…)`.
pub(crate) fn raise(
    py: Python<'_>,
    class: &str,
    message: String,
    path: Option<&str>,
    line: Option<usize>,
    field: Option<&str>,
) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("tdlkit.errors")?.getattr(class)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("path", path)?;
        kwargs.set_item("line", line)?;
        kwargs.set_item("field", field)?;
        Ok(PyErr::from_value(cls.call((message,), Some(&kwargs))?))
    };
    build().unwrap_or_else(|e| e)
}

/// The class of an engine error: a malformed automaton, a state limit, an alphabet clash.
pub(crate) fn engine(py: Python<'_>, err: EngineError) -> PyErr {
    let class = match err.kind() {
        ErrorKind::Parse { .. }
        | ErrorKind::StateOutOfRange { .. }
        | ErrorKind::EventOutOfRange { .. }
        | ErrorKind::MultipleInitial { .. }
        | ErrorKind::InvalidEvent { .. } => "AutomatonFormatError",
        ErrorKind::TooManyStates { .. }
        | ErrorKind::TooManyTransitions
        | ErrorKind::TooManyEvents => "StateLimitError",
        ErrorKind::EventConflict { .. } | ErrorKind::SpecAlphabet { .. } => "AlphabetError",
        _ => "TdlkitError",
    };
    raise(
        py,
        class,
        err.to_string(),
        err.file(),
        err.line().and_then(|l| usize::try_from(l).ok()),
        err.field(),
    )
}

/// Syntax-level codes: lexing and parsing (the rest are checker or compiler findings).
fn is_syntax(d: &Diagnostic) -> bool {
    d.is_error()
        && [
            codes::INVALID_UTF8,
            codes::UNEXPECTED_CHAR,
            codes::UNTERMINATED,
            codes::SYNTAX,
            codes::TOO_DEEP,
        ]
        .contains(&d.code)
}

/// `TdlSyntaxError` or `TdlCheckError`: the rendered diagnostics as the message, their JSON
/// as `diagnostics_json`.
pub(crate) fn diagnostics(py: Python<'_>, diags: &[Diagnostic], map: &SourceMap) -> PyErr {
    let class = if diags.iter().any(is_syntax) {
        "TdlSyntaxError"
    } else {
        "TdlCheckError"
    };
    let rendered = render_all(diags, map, RenderOptions { color: false });
    let json = render_json(diags, map);
    let build = || -> PyResult<PyErr> {
        let cls = py.import("tdlkit.errors")?.getattr(class)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("diagnostics_json", json)?;
        Ok(PyErr::from_value(cls.call((rendered,), Some(&kwargs))?))
    };
    build().unwrap_or_else(|e| e)
}

/// `RunError` for a compiled-task file: `file:line:col: not a compiled task: field: why`.
pub(crate) fn compiled_task(py: Python<'_>, e: &tdlkit_ir::IrError, path: Option<&str>) -> PyErr {
    let at = match (path, e.position) {
        (Some(p), Some((l, c))) => format!("{p}:{l}:{c}: "),
        (Some(p), None) => format!("{p}: "),
        (None, Some((l, c))) => format!("{l}:{c}: "),
        (None, None) => String::new(),
    };
    let what = match &e.field {
        Some(f) => format!("{f}: {}", e.message),
        None => e.message.clone(),
    };
    raise(
        py,
        "RunError",
        format!("{at}not a compiled task: {what}"),
        path,
        e.position.map(|p| p.0),
        e.field.as_deref(),
    )
}

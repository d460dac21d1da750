//! Diagnostics as data, and their two renderings.
//!
//! Every stage (lexer, parser, checker, compiler) reports problems as [`Diagnostic`] values:
//! a severity, a stable code (`E0001`…, `W0001`…, `N0001`…, listed in [`codes`]), a message,
//! labelled spans, notes and a help line. Nothing here depends on a terminal: the model is
//! turned into text only at the edge, by [`render`] (rustc-like: `file:line:col`, the source
//! line, a caret label, help; ANSI colour only when asked) or [`render_json`].
//!
//! Rendering a diagnostic costs `O(L·log N)` for `L` labels over a file of `N` lines.

use std::fmt::Write as _;

use serde::Serialize;

use crate::span::{FileId, SourceMap, Span};

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The program is rejected (`tdl check` exits 1).
    Error,
    /// Suspicious but accepted.
    Warning,
    /// Information, e.g. a prelude process shadowed by the file's own.
    Note,
}

impl Severity {
    /// The lowercase word printed before the code.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        }
    }
}

/// A span in a file with a short text, underlined with `^` (primary) or `-` (secondary).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// The file the span points into.
    pub file: FileId,
    /// The span (bytes, exclusive end).
    pub span: Span,
    /// Text printed after the underline; may be empty.
    pub text: String,
    /// Whether this is the main location of the diagnostic.
    pub primary: bool,
}

/// One problem found in a program, independent of how it is shown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error, warning or note.
    pub severity: Severity,
    /// The stable code, e.g. `E0006` (see [`codes`]).
    pub code: &'static str,
    /// One-line summary.
    pub message: String,
    /// Locations; the first primary label gives the `file:line:col` header.
    pub labels: Vec<Label>,
    /// Extra facts (`= note: …`).
    pub notes: Vec<String>,
    /// What to do about it (`= help: …`).
    pub help: Option<String>,
}

impl Diagnostic {
    /// A diagnostic of `severity` with `code` and `message` and nothing else.
    pub fn new(severity: Severity, code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity,
            code,
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
            help: None,
        }
    }

    /// An error.
    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Error, code, message)
    }

    /// A warning.
    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Warning, code, message)
    }

    /// A note.
    pub fn note(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Note, code, message)
    }

    /// Adds the primary label.
    pub fn with_label(mut self, file: FileId, span: Span, text: impl Into<String>) -> Self {
        self.labels.push(Label {
            file,
            span,
            text: text.into(),
            primary: true,
        });
        self
    }

    /// Adds a secondary label.
    pub fn with_secondary(mut self, file: FileId, span: Span, text: impl Into<String>) -> Self {
        self.labels.push(Label {
            file,
            span,
            text: text.into(),
            primary: false,
        });
        self
    }

    /// Adds a note.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    /// Sets the help line.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The first primary label (or the first label).
    pub fn primary(&self) -> Option<&Label> {
        self.labels
            .iter()
            .find(|l| l.primary)
            .or(self.labels.first())
    }
}

/// The diagnostic codes of the front end: `E` errors, `W` warnings, `N` notes, `P` platform
/// findings (`tdl check --platform`). This is their one home: each has a test in
/// `tests/diagnostics.rs`, which also checks that they are unique and that docs/language.md
/// lists each of them. (The verifier's `V` codes live in `tdlkit_verify::codes`.)
pub mod codes {
    /// The input is not UTF-8.
    pub const INVALID_UTF8: &str = "E0001";
    /// A character that starts no token.
    pub const UNEXPECTED_CHAR: &str = "E0002";
    /// A string or block comment that never ends.
    pub const UNTERMINATED: &str = "E0003";
    /// The parser expected something else.
    pub const SYNTAX: &str = "E0004";
    /// Parentheses or binders nested deeper than the parser allows.
    pub const TOO_DEEP: &str = "E0005";
    /// A leaf names no process or task in scope.
    pub const UNKNOWN_NAME: &str = "E0006";
    /// A leaf passes the wrong number of arguments.
    pub const ARITY: &str = "E0007";
    /// A transition leaves a final state.
    pub const FINAL_HAS_TRANSITIONS: &str = "E0008";
    /// A process has no failure state (`Fu ≠ ∅`).
    pub const NO_FAILURE: &str = "E0009";
    /// A process has no initial state.
    pub const NO_INITIAL: &str = "E0010";
    /// A process has more than one initial state.
    pub const DUPLICATE_INITIAL: &str = "E0011";
    /// Tasks that use each other in a cycle.
    pub const RECURSIVE_TASK: &str = "E0012";
    /// An event shared (or global) in one process and local in another.
    pub const SCOPE_MISMATCH: &str = "E0013";
    /// Two processes or tasks of the same name in the program.
    pub const DUPLICATE_DEFINITION: &str = "E0014";
    /// A state declared both success and failure.
    pub const SUCCESS_AND_FAILURE: &str = "E0015";
    /// An imported file cannot be read.
    pub const IMPORT: &str = "E0016";
    /// An event declared with contradictory attributes inside one process.
    pub const CONFLICTING_EVENT: &str = "E0017";
    /// A shared event controllable in one process and uncontrollable in another.
    pub const CONTROLLABILITY_MISMATCH: &str = "E0018";
    /// A requested task does not exist, or several exist and none was named.
    pub const NO_SUCH_TASK: &str = "E0019";
    /// A task compiled to more states than the configured limit.
    pub const TOO_LARGE: &str = "E0020";
    /// A property names something that is not a process, instance, agent or event.
    pub const PROPERTY_UNKNOWN: &str = "E0021";
    /// `Name.member` where the member is not a state or event of `Name` (or both).
    pub const PROPERTY_MEMBER: &str = "E0022";
    /// An event where a state formula is expected, or the reverse, or a misplaced keyword.
    pub const PROPERTY_KIND: &str = "E0023";
    /// A variable bound by `R<v>` that nothing uses.
    pub const UNUSED_BINDER: &str = "W0001";
    /// A process state that cannot be reached from the initial state.
    pub const UNREACHABLE_STATE: &str = "W0002";
    /// `;` or `?` mixed with `#`, `||` or each other without parentheses.
    pub const MIXED_SEQUENCE: &str = "W0003";
    /// A declared task parameter that the body never uses.
    pub const UNUSED_PARAMETER: &str = "W0004";
    /// An identifier argument that is neither bound nor a declared task parameter.
    pub const UNDECLARED_PARAMETER: &str = "W0005";
    /// A file imported twice or in a cycle (the later import is ignored).
    pub const DUPLICATE_IMPORT: &str = "W0006";
    /// A file's process shadows the prelude's process of the same name.
    pub const SHADOWS_PRELUDE: &str = "N0001";
    /// A leaf's behaviour needs a capability the platform lacks (`tdl check --platform`,
    /// [`crate::capability`]).
    pub const PLATFORM_LACKS: &str = "P0001";

    /// Every code with a one-line description, in order.
    pub const ALL: &[(&str, &str)] = &[
        (INVALID_UTF8, "the input is not valid UTF-8"),
        (UNEXPECTED_CHAR, "a character that starts no token"),
        (UNTERMINATED, "unterminated string or block comment"),
        (SYNTAX, "syntax error"),
        (TOO_DEEP, "nesting too deep"),
        (UNKNOWN_NAME, "unknown process or task"),
        (ARITY, "wrong number of arguments"),
        (
            FINAL_HAS_TRANSITIONS,
            "a final state has outgoing transitions",
        ),
        (NO_FAILURE, "a process has no failure state"),
        (NO_INITIAL, "missing initial state"),
        (DUPLICATE_INITIAL, "duplicate initial state"),
        (RECURSIVE_TASK, "recursion between tasks"),
        (
            SCOPE_MISMATCH,
            "an event shared in one process and local in another",
        ),
        (DUPLICATE_DEFINITION, "duplicate definition"),
        (SUCCESS_AND_FAILURE, "a state is both success and failure"),
        (IMPORT, "cannot import a file"),
        (CONFLICTING_EVENT, "contradictory event declarations"),
        (
            CONTROLLABILITY_MISMATCH,
            "a shared event's controllability differs between processes",
        ),
        (NO_SUCH_TASK, "no such task, or an ambiguous task"),
        (TOO_LARGE, "the compiled automaton exceeds the state limit"),
        (PROPERTY_UNKNOWN, "unknown name in a property"),
        (PROPERTY_MEMBER, "no such state or event of a process"),
        (
            PROPERTY_KIND,
            "an event where a state is expected, or the reverse",
        ),
        (UNUSED_BINDER, "a binder variable is never used"),
        (UNREACHABLE_STATE, "unreachable state"),
        (
            MIXED_SEQUENCE,
            "`;` or `?` mixed with `#`, `||` or each other without parentheses",
        ),
        (UNUSED_PARAMETER, "a task parameter is never used"),
        (UNDECLARED_PARAMETER, "an undeclared free identifier"),
        (DUPLICATE_IMPORT, "a file imported twice"),
        (SHADOWS_PRELUDE, "a process shadows the prelude's"),
        (
            PLATFORM_LACKS,
            "a behaviour needs a capability the platform lacks",
        ),
    ];
}

/// How to render text diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Emit ANSI colour escapes (only when writing to a terminal).
    pub color: bool,
}

struct Paint {
    on: bool,
}

impl Paint {
    fn wrap(&self, code: &str, s: &str) -> String {
        if self.on {
            format!("\x1b[{code}m{s}\x1b[0m")
        } else {
            s.to_owned()
        }
    }
    fn severity(&self, sev: Severity, s: &str) -> String {
        let code = match sev {
            Severity::Error => "1;31",
            Severity::Warning => "1;33",
            Severity::Note => "1;36",
        };
        self.wrap(code, s)
    }
    fn gutter(&self, s: &str) -> String {
        self.wrap("1;34", s)
    }
    fn bold(&self, s: &str) -> String {
        self.wrap("1", s)
    }
}

/// Renders one diagnostic as rustc-like text (ends with a newline).
///
/// ```text
/// error[E0006]: unknown process or task `Foo`
///  --> task.tdl:1:10
///   |
/// 1 | Agent := Foo ; Init;
///   |          ^^^ not a process or task in scope
///   |
///   = help: the prelude has Init, Bumper, GoTo, …
/// ```
pub fn render(diag: &Diagnostic, map: &SourceMap, opts: RenderOptions) -> String {
    let p = Paint { on: opts.color };
    let mut out = String::new();
    let head = format!("{}[{}]", diag.severity.as_str(), diag.code);
    let _ = writeln!(
        out,
        "{}{}",
        p.severity(diag.severity, &head),
        p.bold(&format!(": {}", diag.message))
    );

    // Gutter width: digits of the largest line number shown.
    let max_line = diag
        .labels
        .iter()
        .filter(|l| (l.file.0 as usize) < map.len())
        .map(|l| map.file(l.file).line_col(l.span.start).0)
        .max()
        .unwrap_or(1);
    let w = max_line.to_string().len();
    let pad = " ".repeat(w);

    // Group labels by file, primary file first, in order of appearance.
    let mut files: Vec<FileId> = Vec::new();
    if let Some(pl) = diag.primary() {
        files.push(pl.file);
    }
    for l in &diag.labels {
        if !files.contains(&l.file) {
            files.push(l.file);
        }
    }
    for (fi, &fid) in files.iter().enumerate() {
        if fid.0 as usize >= map.len() {
            continue;
        }
        let file = map.file(fid);
        let mut labels: Vec<&Label> = diag.labels.iter().filter(|l| l.file == fid).collect();
        let anchor = if fi == 0 {
            diag.primary().map(|l| l.span.start)
        } else {
            None
        }
        .unwrap_or_else(|| labels[0].span.start);
        let (al, ac) = file.line_col(anchor);
        let arrow = if fi == 0 { "-->" } else { ":::" };
        let _ = writeln!(out, "{pad}{} {}:{al}:{ac}", p.gutter(arrow), file.name());
        let _ = writeln!(out, "{pad} {}", p.gutter("|"));
        labels.sort_by_key(|l| (file.line_index(l.span.start), !l.primary));
        let mut last_line: Option<usize> = None;
        for l in labels {
            let line = file.line_index(l.span.start);
            let text = file.line_text(line);
            if last_line != Some(line) {
                if let Some(prev) = last_line {
                    if line > prev + 1 {
                        let _ = writeln!(out, "{}", p.gutter("..."));
                    }
                }
                let num = format!("{:>w$} |", line + 1);
                let _ = writeln!(out, "{} {}", p.gutter(&num), text);
                last_line = Some(line);
            }
            // Columns of the underline within this line, in characters.
            let ls = file.line_start(line) as usize;
            let start = (l.span.start as usize).saturating_sub(ls).min(text.len());
            let end_abs = (l.span.end as usize).max(l.span.start as usize);
            let end = end_abs.saturating_sub(ls).min(text.len());
            let mut prefix = String::new();
            let mut count = 0usize;
            for (i, ch) in text.char_indices() {
                if i < start {
                    prefix.push(if ch == '\t' { '\t' } else { ' ' });
                } else if i < end {
                    count += 1;
                }
            }
            let count = count.max(1);
            let mark = if l.primary { "^" } else { "-" }.repeat(count);
            let mark = if l.primary {
                p.severity(diag.severity, &mark)
            } else {
                p.gutter(&mark)
            };
            let label_text = if l.text.is_empty() {
                String::new()
            } else if l.primary {
                format!(" {}", p.severity(diag.severity, &l.text))
            } else {
                format!(" {}", p.gutter(&l.text))
            };
            let _ = writeln!(out, "{pad} {} {prefix}{mark}{label_text}", p.gutter("|"));
        }
    }
    if !diag.notes.is_empty() || diag.help.is_some() {
        if !diag.labels.is_empty() {
            let _ = writeln!(out, "{pad} {}", p.gutter("|"));
        }
        for n in &diag.notes {
            let _ = writeln!(
                out,
                "{pad} {} {}",
                p.gutter("="),
                indent_continuation(&format!("note: {n}"), w + 3)
            );
        }
        if let Some(h) = &diag.help {
            let _ = writeln!(
                out,
                "{pad} {} {}",
                p.gutter("="),
                indent_continuation(&format!("help: {h}"), w + 3)
            );
        }
    }
    out
}

fn indent_continuation(s: &str, by: usize) -> String {
    s.replace('\n', &format!("\n{}", " ".repeat(by)))
}

/// Renders several diagnostics separated by blank lines.
pub fn render_all(diags: &[Diagnostic], map: &SourceMap, opts: RenderOptions) -> String {
    diags
        .iter()
        .map(|d| render(d, map, opts))
        .collect::<Vec<_>>()
        .join("\n")
}

#[derive(Serialize)]
struct JsonLabel<'a> {
    file: &'a str,
    start: u32,
    end: u32,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    text: &'a str,
    primary: bool,
}

#[derive(Serialize)]
struct JsonDiag<'a> {
    severity: Severity,
    code: &'a str,
    message: &'a str,
    labels: Vec<JsonLabel<'a>>,
    notes: &'a [String],
    help: Option<&'a str>,
}

fn to_json<'a>(d: &'a Diagnostic, map: &'a SourceMap) -> JsonDiag<'a> {
    let labels = d
        .labels
        .iter()
        .filter(|l| (l.file.0 as usize) < map.len())
        .map(|l| {
            let f = map.file(l.file);
            let (line, column) = f.line_col(l.span.start);
            let (end_line, end_column) = f.line_col(l.span.end);
            JsonLabel {
                file: f.name(),
                start: l.span.start,
                end: l.span.end,
                line,
                column,
                end_line,
                end_column,
                text: &l.text,
                primary: l.primary,
            }
        })
        .collect();
    JsonDiag {
        severity: d.severity,
        code: d.code,
        message: &d.message,
        labels,
        notes: &d.notes,
        help: d.help.as_deref(),
    }
}

/// One diagnostic as a JSON value: `{severity, code, message, labels: [{file, start, end,
/// line, column, end_line, end_column, text, primary}], notes, help}`.
pub fn to_json_value(d: &Diagnostic, map: &SourceMap) -> serde_json::Value {
    serde_json::to_value(to_json(d, map)).expect("diagnostics always serialise")
}

/// All diagnostics as a JSON array (pretty-printed, deterministic).
pub fn render_json(diags: &[Diagnostic], map: &SourceMap) -> String {
    let v: Vec<JsonDiag<'_>> = diags.iter().map(|d| to_json(d, map)).collect();
    serde_json::to_string_pretty(&v).expect("diagnostics always serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_rustc_like_without_colour() {
        let mut map = SourceMap::new();
        let f = map.add("t.tdl", "Agent := Foo ; Init;\n");
        let d = Diagnostic::error(codes::UNKNOWN_NAME, "unknown process or task `Foo`")
            .with_label(f, Span::new(9, 12), "not a process or task in scope")
            .with_help("declare it with `process Foo { … }`");
        let text = render(&d, &map, RenderOptions::default());
        assert_eq!(
            text,
            "error[E0006]: unknown process or task `Foo`\n --> t.tdl:1:10\n  |\n1 | Agent := Foo ; Init;\n  |          ^^^ not a process or task in scope\n  |\n  = help: declare it with `process Foo { … }`\n"
        );
        assert!(!text.contains('\x1b'));
        assert!(render(&d, &map, RenderOptions { color: true }).contains('\x1b'));
    }

    #[test]
    fn json_has_positions() {
        let mut map = SourceMap::new();
        let f = map.add("t.tdl", "a\nbc");
        let d = Diagnostic::warning(codes::UNUSED_BINDER, "m").with_label(f, Span::new(3, 4), "x");
        let v = to_json_value(&d, &map);
        assert_eq!(v["labels"][0]["line"], 2);
        assert_eq!(v["labels"][0]["column"], 2);
        assert_eq!(v["severity"], "warning");
    }
}

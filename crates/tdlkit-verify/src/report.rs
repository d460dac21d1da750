//! Findings and reports: the data `tdl verify` prints, as JSON or as rustc-like text.
//!
//! A [`Finding`] is renderer-independent data (kind, severity, message, witness trace,
//! source spans); [`Report::render`] turns each one into a [`tdlkit_lang::Diagnostic`] with
//! code `V00xx`, labels at the spans of the instances active at the end of the trace, and
//! the trace as a note, then uses the front end's renderer.

use serde::Serialize;
use tdlkit_lang::{render, Diagnostic, FileId, RenderOptions, Severity, SourceMap, Span};

/// What a finding is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// A reachable non-final state without moves.
    Deadlock,
    /// A reachable state from which no final state can be reached (and no deadlock).
    Livelock,
    /// A reachable state from which no final state can be reached, deadlock or livelock
    /// (the compositional method's answer, which does not tell the two apart).
    Blocking,
    /// A property of the task file does not hold.
    PropertyViolation,
    /// No successful final state is reachable.
    UnreachableSuccess,
    /// An active instance could take an uncontrollable event the composition does not enable.
    BlockedUncontrollable,
    /// The `::` bound state is reachable: the automaton is an approximation.
    Bound,
    /// The traces to failure that one elementary failure causes.
    FailureCause,
    /// One event leads to different states.
    Nondeterminism,
    /// A property names a process, instance or agent the task has none of: it is checked
    /// vacuously there.
    VacuousProperty,
}

impl Kind {
    /// The kind's name in JSON (`deadlock`, `blocked-uncontrollable`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Deadlock => "deadlock",
            Kind::Livelock => "livelock",
            Kind::Blocking => "blocking",
            Kind::PropertyViolation => "property-violation",
            Kind::UnreachableSuccess => "unreachable-success",
            Kind::BlockedUncontrollable => "blocked-uncontrollable",
            Kind::Bound => "bound",
            Kind::FailureCause => "failure-cause",
            Kind::Nondeterminism => "nondeterminism",
            Kind::VacuousProperty => "vacuous-property",
        }
    }

    /// The diagnostic code the text rendering uses (from [`crate::codes`]).
    pub fn code(self) -> &'static str {
        use crate::codes::*;
        match self {
            Kind::Deadlock => DEADLOCK,
            Kind::Livelock => LIVELOCK,
            Kind::UnreachableSuccess => UNREACHABLE_SUCCESS,
            Kind::BlockedUncontrollable => BLOCKED_UNCONTROLLABLE,
            Kind::Bound => BOUND,
            Kind::FailureCause => FAILURE_CAUSE,
            Kind::Nondeterminism => NONDETERMINISM,
            Kind::PropertyViolation => PROPERTY_VIOLATION,
            Kind::VacuousProperty => VACUOUS_PROPERTY,
            Kind::Blocking => BLOCKING,
        }
    }

    /// The kind's fixed severity.
    pub fn severity(self) -> Severity {
        match self {
            Kind::Deadlock | Kind::Livelock | Kind::Blocking | Kind::PropertyViolation => {
                Severity::Error
            }
            Kind::UnreachableSuccess
            | Kind::BlockedUncontrollable
            | Kind::Bound
            | Kind::VacuousProperty => Severity::Warning,
            Kind::FailureCause | Kind::Nondeterminism => Severity::Note,
        }
    }
}

impl Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A source position in a finding: `{file, line, col, label}` (1-based, columns in
/// characters).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct SpanRef {
    /// The file's display name.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub col: usize,
    /// What is there, e.g. ``GoTo1` is in `moving``.
    pub label: String,
    #[serde(skip)]
    pub(crate) at: (FileId, Span),
}

/// One result of the analysis.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    /// What it is.
    pub kind: Kind,
    /// How bad it is (fixed per kind).
    pub severity: Severity,
    /// One line.
    pub message: String,
    /// A shortest witness: event names as in the compiled automaton's alphabet (ε left out).
    pub trace: Vec<String>,
    /// The instances active at the end of the trace (the last non-final state on it).
    pub spans: Vec<SpanRef>,
    /// Why the finding has no witness trace (the compositional method beyond the flat
    /// state limit); `None` when `trace` is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub untraced: Option<String>,
    /// Explanations shown by the text rendering.
    #[serde(skip)]
    pub notes: Vec<String>,
    /// A suggestion shown by the text rendering.
    #[serde(skip)]
    pub help: Option<String>,
    /// Where the finding points when no instance is active (e.g. the task's name).
    #[serde(skip)]
    pub(crate) fallback: Option<(FileId, Span, String)>,
    /// Secondary labels shown by the text rendering only (e.g. the property's declaration).
    #[serde(skip)]
    pub(crate) extra: Vec<(FileId, Span, String)>,
}

impl Finding {
    pub(crate) fn new(kind: Kind, message: impl Into<String>) -> Self {
        Finding {
            kind,
            severity: kind.severity(),
            message: message.into(),
            trace: Vec::new(),
            spans: Vec::new(),
            untraced: None,
            notes: Vec::new(),
            help: None,
            fallback: None,
            extra: Vec::new(),
        }
    }

    /// The finding as a front-end diagnostic (code `V00xx`; the trace is the first note).
    pub fn to_diagnostic(&self) -> Diagnostic {
        let mut d = Diagnostic::new(self.severity, self.kind.code(), self.message.clone());
        for (i, s) in self.spans.iter().enumerate() {
            d = if i == 0 {
                d.with_label(s.at.0, s.at.1, s.label.clone())
            } else {
                d.with_secondary(s.at.0, s.at.1, s.label.clone())
            };
        }
        if self.spans.is_empty() {
            if let Some((f, sp, text)) = &self.fallback {
                d = d.with_label(*f, *sp, text.clone());
            }
        }
        for (f, sp, text) in &self.extra {
            d = if d.labels.is_empty() {
                d.with_label(*f, *sp, text.clone())
            } else {
                d.with_secondary(*f, *sp, text.clone())
            };
        }
        // A vacuous property is about the text, not a path of the automaton.
        if self.kind != Kind::VacuousProperty {
            d = d.with_note(match &self.untraced {
                Some(why) => format!("trace: none ({why})"),
                None => format!("trace: {}", format_trace(&self.trace)),
            });
        }
        for n in &self.notes {
            d = d.with_note(n.clone());
        }
        if let Some(h) = &self.help {
            d = d.with_help(h.clone());
        }
        d
    }
}

/// A trace as text: `GoTo1.start, self.obst` or `(empty: the initial state)`.
pub fn format_trace(trace: &[String]) -> String {
    if trace.is_empty() {
        "(empty: the initial state)".to_owned()
    } else {
        trace.join(", ")
    }
}

/// The result of [`crate::verify`].
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The task verified.
    pub task: String,
    /// The number of states of the compiled automaton (compositional: of the abstracted
    /// task).
    pub states: usize,
    /// The method that ran: `monolithic` or `compositional`.
    pub method: &'static str,
    /// The largest automaton built (monolithic: `states`; compositional: the largest
    /// composition step before its abstraction).
    pub largest: usize,
    /// The checks the method could not answer (empty for monolithic).
    pub unanswered: Vec<String>,
    /// The findings, errors first, then by kind and trace length.
    pub findings: Vec<Finding>,
}

impl Report {
    /// The report as JSON: `{"task", "states", "findings": [{"kind", "severity", "message",
    /// "trace", "spans": [{"file", "line", "col", "label"}]}]}` (pretty-printed).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("reports always serialise")
    }

    /// The findings as rustc-like diagnostics, then a one-line summary.
    pub fn render(&self, sources: &SourceMap, color: bool) -> String {
        let mut out = render_findings(&self.task, self.states, &self.findings, sources, color);
        if self.method != "monolithic" {
            out.push_str(&format!(
                "method: {} (largest composition step: {} states)\n",
                self.method, self.largest
            ));
        }
        if !self.unanswered.is_empty() {
            out.push_str(&format!(
                "not answered by the {} method: {} (use --method monolithic)\n",
                self.method,
                self.unanswered.join(", ")
            ));
        }
        out
    }

    /// Whether the CLI should exit 1: an error-level finding, or with `strict` a warning.
    pub fn has_errors(&self, strict: bool) -> bool {
        has_errors(&self.findings, strict)
    }

    /// The findings of one kind.
    pub fn of_kind(&self, kind: Kind) -> impl Iterator<Item = &Finding> + '_ {
        self.findings.iter().filter(move |f| f.kind == kind)
    }
}

pub(crate) fn has_errors(findings: &[Finding], strict: bool) -> bool {
    findings
        .iter()
        .any(|f| f.severity == Severity::Error || (strict && f.severity == Severity::Warning))
}

pub(crate) fn render_findings(
    task: &str,
    states: usize,
    findings: &[Finding],
    sources: &SourceMap,
    color: bool,
) -> String {
    let opts = RenderOptions { color };
    let mut out: Vec<String> = findings
        .iter()
        .map(|f| render(&f.to_diagnostic(), sources, opts))
        .collect();
    let count = |s: Severity| findings.iter().filter(|f| f.severity == s).count();
    out.push(format!(
        "{task}: {states} states, {} error(s), {} warning(s), {} note(s)\n",
        count(Severity::Error),
        count(Severity::Warning),
        count(Severity::Note)
    ));
    out.join("\n")
}

/// Sorts findings: errors first, then by kind, then shorter traces first, then by message.
pub(crate) fn sort_findings(findings: &mut [Finding]) {
    findings.sort_by(|a, b| {
        (a.severity, a.kind, a.trace.len(), &a.message).cmp(&(
            b.severity,
            b.kind,
            b.trace.len(),
            &b.message,
        ))
    });
}

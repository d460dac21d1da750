//! Checking a `process` declaration into a [`ProcessDef`]: states, events and their
//! classes, statuses, reachability; every defect a diagnostic.

use std::collections::HashMap;

use tdlkit_automata::{Scope, Status};

use super::{EventDecl, ParamInfo, ProcessDef};
use crate::ast::{self, DeclKind, EventClass};
use crate::diag::{codes, Diagnostic};
use crate::span::{FileId, Span};

pub(super) fn build_process(
    file: FileId,
    p: &ast::Process,
    diags: &mut Vec<Diagnostic>,
) -> ProcessDef {
    let mut states: Vec<String> = Vec::new();
    let mut state_spans: Vec<Span> = Vec::new();
    let mut state_ix: HashMap<String, u32> = HashMap::new();
    let mut state = |id: &ast::Ident, states: &mut Vec<String>, spans: &mut Vec<Span>| -> u32 {
        *state_ix.entry(id.name.clone()).or_insert_with(|| {
            states.push(id.name.clone());
            spans.push(id.span);
            (states.len() - 1) as u32
        })
    };
    let mut initials: Vec<(u32, Span)> = Vec::new();
    let mut finals: Vec<(u32, Status, Span)> = Vec::new();
    let mut ev_class: HashMap<String, Vec<(EventClass, Span)>> = HashMap::new();
    let mut ev_order: Vec<(String, Span)> = Vec::new();
    let note_event = |id: &ast::Ident, ev_order: &mut Vec<(String, Span)>| {
        if !ev_order.iter().any(|(n, _)| *n == id.name) {
            ev_order.push((id.name.clone(), id.span));
        }
    };
    let mut raw_trans: Vec<(u32, Option<String>, u32, Span)> = Vec::new();
    for d in &p.decls {
        match &d.kind {
            DeclKind::Initial(v) => {
                for s in v {
                    let i = state(s, &mut states, &mut state_spans);
                    initials.push((i, s.span));
                }
            }
            DeclKind::Success(v) | DeclKind::Failure(v) => {
                let st = if matches!(d.kind, DeclKind::Success(_)) {
                    Status::Success
                } else {
                    Status::Failure
                };
                for s in v {
                    let i = state(s, &mut states, &mut state_spans);
                    finals.push((i, st, s.span));
                }
            }
            DeclKind::Events(class, v) => {
                for e in v {
                    note_event(e, &mut ev_order);
                    ev_class
                        .entry(e.name.clone())
                        .or_default()
                        .push((*class, e.span));
                }
            }
            DeclKind::Transition { from, event, to } => {
                let a = state(from, &mut states, &mut state_spans);
                let b = state(to, &mut states, &mut state_spans);
                if let Some(e) = event {
                    note_event(e, &mut ev_order);
                }
                raw_trans.push((a, event.as_ref().map(|e| e.name.clone()), b, d.span));
            }
        }
    }
    // Statuses.
    let mut status: Vec<Option<Status>> = vec![None; states.len()];
    let mut status_span: Vec<Option<Span>> = vec![None; states.len()];
    for &(i, st, span) in &finals {
        match status[i as usize] {
            Some(prev) if prev != st => diags.push(
                Diagnostic::error(
                    codes::SUCCESS_AND_FAILURE,
                    format!(
                        "state `{}` is declared both success and failure",
                        states[i as usize]
                    ),
                )
                .with_label(file, span, format!("declared {} here", st.as_str()))
                .with_secondary(
                    file,
                    status_span[i as usize].unwrap_or(span),
                    format!("declared {} here", prev.as_str()),
                )
                .with_help("success and failure states are disjoint (Fs ∩ Fu = ∅); use two states"),
            ),
            Some(_) => {}
            None => {
                status[i as usize] = Some(st);
                status_span[i as usize] = Some(span);
            }
        }
    }
    // Initial state.
    let initial = match initials.as_slice() {
        [] => {
            diags.push(
                Diagnostic::error(
                    codes::NO_INITIAL,
                    format!("process `{}` has no initial state", p.name.name),
                )
                .with_label(file, p.name.span, "declared here")
                .with_help("add `initial S;` naming the state it starts in"),
            );
            None
        }
        [(i, _)] => Some(*i),
        [(i, first), rest @ ..] => {
            for (_, span) in rest {
                diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_INITIAL,
                        format!("process `{}` has more than one initial state", p.name.name),
                    )
                    .with_label(file, *span, "another initial state")
                    .with_secondary(file, *first, "first initial state")
                    .with_help("a generator has one initial state; add an `eps` transition to choose between several"),
                );
            }
            Some(*i)
        }
    };
    if !status.contains(&Some(Status::Failure)) {
        diags.push(
            Diagnostic::error(
                codes::NO_FAILURE,
                format!("process `{}` has no failure state", p.name.name),
            )
            .with_label(file, p.name.span, "this process cannot fail")
            .with_note("every elementary process can fail (Fu ≠ ∅)")
            .with_help("add a failure state, e.g. `running -fault-> failed; failure failed;`"),
        );
    }
    // Events: scope and controllability.
    let mut events: Vec<EventDecl> = Vec::new();
    let mut ev_ix: HashMap<String, u32> = HashMap::new();
    for (name, span) in &ev_order {
        let classes = ev_class.get(name).map(Vec::as_slice).unwrap_or(&[]);
        let has = |c: EventClass| classes.iter().find(|(k, _)| *k == c).map(|(_, s)| *s);
        let scope = if has(EventClass::Global).is_some() {
            Scope::Global
        } else if has(EventClass::Shared).is_some() {
            Scope::Shared
        } else {
            Scope::Local
        };
        if let (Some(a), Some(b)) = (has(EventClass::Shared), has(EventClass::Global)) {
            diags.push(
                Diagnostic::error(
                    codes::CONFLICTING_EVENT,
                    format!("event `{name}` is declared both shared and global"),
                )
                .with_label(file, b, "global here")
                .with_secondary(file, a, "shared here")
                .with_help("`shared` is per agent, `global` across agents: keep one"),
            );
        }
        if let (Some(a), Some(b)) = (
            has(EventClass::Controllable),
            has(EventClass::Uncontrollable),
        ) {
            diags.push(
                Diagnostic::error(
                    codes::CONFLICTING_EVENT,
                    format!("event `{name}` is declared both controllable and uncontrollable"),
                )
                .with_label(file, b, "uncontrollable here")
                .with_secondary(file, a, "controllable here")
                .with_help("keep one of the two declarations"),
            );
        }
        let controllable = if has(EventClass::Controllable).is_some() {
            true
        } else if has(EventClass::Uncontrollable).is_some() {
            false
        } else {
            name == "start" || name == "intr"
        };
        ev_ix.insert(name.clone(), events.len() as u32);
        events.push(EventDecl {
            name: name.clone(),
            scope,
            controllable,
            span: *span,
        });
    }
    let mut transitions = Vec::new();
    for (a, e, b, span) in raw_trans {
        if let Some(st) = status[a as usize] {
            diags.push(
                Diagnostic::error(
                    codes::FINAL_HAS_TRANSITIONS,
                    format!(
                        "final state `{}` has an outgoing transition",
                        states[a as usize]
                    ),
                )
                .with_label(file, span, "leaves a final state")
                .with_secondary(
                    file,
                    status_span[a as usize].unwrap_or(span),
                    format!("`{}` is declared {} here", states[a as usize], st.as_str()),
                )
                .with_help(
                    "a process ends in its final states; move the transition to a running state",
                ),
            );
        }
        transitions.push((a, e.map(|n| ev_ix[&n]), b));
    }
    // Reachability.
    if let Some(q0) = initial {
        let mut seen = vec![false; states.len()];
        seen[q0 as usize] = true;
        let mut stack = vec![q0];
        while let Some(s) = stack.pop() {
            for &(a, _, b) in &transitions {
                if a == s && !seen[b as usize] {
                    seen[b as usize] = true;
                    stack.push(b);
                }
            }
        }
        for (i, r) in seen.iter().enumerate() {
            if !r {
                diags.push(
                    Diagnostic::warning(
                        codes::UNREACHABLE_STATE,
                        format!("state `{}` is unreachable", states[i]),
                    )
                    .with_label(
                        file,
                        state_spans[i],
                        "no path from the initial state leads here",
                    )
                    .with_help(format!(
                        "add a transition into `{}` or remove it",
                        states[i]
                    )),
                );
            }
        }
    }
    let params = p
        .params
        .iter()
        .map(|q| ParamInfo {
            name: q.name.name.clone(),
            default: q.default.as_ref().map(ast::Arg::to_source),
            variadic: q.variadic,
        })
        .collect();
    ProcessDef {
        name: p.name.name.clone(),
        file,
        span: p.name.span,
        from_prelude: file == FileId(0),
        params,
        states,
        state_spans,
        initial,
        status,
        events,
        transitions,
    }
}

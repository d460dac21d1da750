//! `tdl verify --method compositional|auto`: the checks of SPEC §5 that survive a
//! compositional abstraction, on [`tdlkit_lang::compile_abstracted`] (the task compiled
//! bottom-up along its parse tree, every subtree's local events hidden and its states
//! merged by delay bisimilarity over `(status, visible live alphabet)`).
//!
//! What it answers exactly: whether the task is **nonblocking** (every reachable state can
//! still reach a final state: SPEC §5's deadlocks and livelocks together, reported as one
//! `blocking` finding, since the abstraction does not keep τ-divergence), whether success
//! is reachable, and whether the `::` bound is reached. What it does not answer is listed
//! in [`Report::unanswered`] and printed, never silently dropped: blocked uncontrollable
//! events, failure causes, nondeterminism, properties, and the deadlock/livelock split.
//!
//! Witness traces: the abstraction hides every event by the root, so a trace cannot be read
//! off the abstracted automaton. When the flat automaton fits the state limit (by the
//! hybrid parts' product bound) the witnesses come from the monolithic check of the same
//! task (shortest, split into deadlocks and livelocks). Otherwise the task is compiled
//! compositionally once more, keeping its constructions, and the root's shortest path to a
//! blocking (or `bound`) state is expanded back through them into a trace of the task's
//! events ([`tdlkit_lang::compile_abstracted_with`]); its spans are the instances active at
//! its end. Such a trace is not necessarily the shortest of the flat automaton; should the
//! expansion fail, the finding says that it has no trace and why.
//!
//! [`choose`] is the `auto` rule: compositional when the product bound is beyond the state
//! limit, else monolithic (the monolithic compile falls back to compositional on `E0020`).

use tdlkit_automata::Status;
use tdlkit_lang::diag::codes;
use tdlkit_lang::{
    compile_abstracted, compile_abstracted_with, AbstractWitness, Diagnostic, Program, WitnessGoal,
};

use crate::checks;
use crate::model::Model;
use crate::report::{Finding, Kind, Report};
use crate::VerifyOptions;

/// How `tdl verify` checks a task, and how `tdl synth` builds its supervisor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Verify: compositional when the state estimate is beyond the state limit, else
    /// monolithic. Synth: monolithic, modular when that exceeds the state limit.
    #[default]
    Auto,
    /// Verify: one flat automaton, every check, shortest witnesses. Synth: one supervisor
    /// against the product of the specifications.
    Monolithic,
    /// Verify: bottom-up abstraction along the parse tree (nonblocking, reachable success,
    /// bound). Synth: modular supervisors, one per specification (`tdl synth --modular`).
    Compositional,
}

impl Method {
    /// `auto`, `monolithic` or `compositional`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Monolithic => "monolithic",
            Method::Compositional => "compositional",
        }
    }

    /// Parses [`Method::as_str`]'s names.
    pub fn parse(s: &str) -> Option<Method> {
        match s {
            "auto" => Some(Method::Auto),
            "monolithic" => Some(Method::Monolithic),
            "compositional" => Some(Method::Compositional),
            _ => None,
        }
    }
}

/// The checks the compositional method leaves unanswered (with the properties, if any).
pub(crate) fn unanswered(program: &Program) -> Vec<String> {
    let mut v: Vec<String> = [
        "deadlock/livelock split (reported together as blocking)",
        "blocked-uncontrollable",
        "failure-cause",
        "nondeterminism",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    if !program.properties().is_empty() {
        v.push("properties".to_owned());
    }
    v
}

/// The monolithic automaton's state estimate: the product bound of the hybrid parts.
pub(crate) fn estimate(program: &Program, task: Option<&str>, opts: &VerifyOptions) -> f64 {
    program
        .compile_hybrid(task, &opts.compile_options())
        .map_or(f64::INFINITY, |h| h.product_bound(0))
}

/// Whether `auto` goes compositional at once (the estimate is far beyond the limit, so the
/// monolithic compile would only fill memory before failing).
pub(crate) fn choose(estimate: f64, opts: &VerifyOptions) -> Method {
    if estimate > 1e3 * opts.max_states as f64 {
        Method::Compositional
    } else {
        Method::Monolithic
    }
}

/// Whether `d` is the compiler's "too large".
pub(crate) fn too_large(d: &[Diagnostic]) -> bool {
    d.iter().any(|d| d.code == codes::TOO_LARGE)
}

/// The compositional verification of `task` (module docs).
///
/// # Errors
/// The program's or compiler's errors; `E0020` when one composition step exceeds the
/// state limit.
pub(crate) fn verify(
    program: &Program,
    task: Option<&str>,
    opts: &VerifyOptions,
) -> Result<Report, Vec<Diagnostic>> {
    let ab = compile_abstracted(program, task, &opts.compile_options())?;
    let m = Model::new(program, &ab.compiled);
    let co = checks::coaccessible_to_final(&m);
    let blocking = m.order.iter().any(|s| !co[s.index()]);
    let bound = m
        .order
        .iter()
        .any(|&s| m.a.status(s) == Some(Status::Bound));
    let mut findings = checks::unreachable_success(&m);
    // Witnesses from the monolithic check when the flat automaton fits.
    let est = estimate(program, task, opts);
    let flat = if (blocking || bound) && est <= opts.max_states as f64 {
        crate::verify_monolithic(program, task, opts).ok()
    } else {
        None
    };
    // Beyond the flat limit: the witnesses expanded through the abstractions.
    let expanded = if (blocking || bound) && flat.is_none() {
        compile_abstracted_with(program, task, &opts.compile_options(), true)
            .map(|a| a.witnesses)
            .unwrap_or_default()
    } else {
        Vec::new()
    };
    let witness = |goal: WitnessGoal| -> Result<&AbstractWitness, String> {
        let why = match expanded.iter().find(|(g, _)| *g == goal) {
            Some((_, Ok(w))) => return Ok(w),
            Some((_, Err(why))) => why.clone(),
            None => "the expansion found no such state".to_owned(),
        };
        Err(format!(
            "no witness trace: the flat automaton (≤ {est:.3e} states by the parts' product \
             bound) is beyond the state limit of {}, and {why}",
            opts.max_states
        ))
    };
    let trace_of = |f: &mut Finding, w: &AbstractWitness| {
        let active: Vec<(usize, usize)> = w
            .active
            .iter()
            .map(|a| (a.instance as usize, a.state as usize))
            .collect();
        f.trace = w.events.clone();
        f.spans = m.spans_of(&active);
        f.notes
            .push("the trace was expanded back through the compositional abstractions".into());
    };
    let fallback = program.task(&ab.compiled.task).map(|t| (t.file, t.span));
    if blocking {
        match &flat {
            Some(r) => findings.extend(
                r.findings
                    .iter()
                    .filter(|f| matches!(f.kind, Kind::Deadlock | Kind::Livelock))
                    .cloned(),
            ),
            None => {
                let mut f = Finding::new(
                    Kind::Blocking,
                    format!(
                        "task `{}` is blocking: a reachable state can reach no final state",
                        ab.compiled.task
                    ),
                );
                match witness(WitnessGoal::Blocking) {
                    Ok(w) => trace_of(&mut f, w),
                    Err(why) => f.untraced = Some(why),
                }
                f.notes.push(
                    "a deadlock or a livelock: the compositional method does not tell them apart"
                        .into(),
                );
                f.fallback = fallback.map(|(file, span)| (file, span, "this task".to_owned()));
                findings.push(f);
            }
        }
    }
    if bound {
        match &flat {
            Some(r) => findings.extend(r.of_kind(Kind::Bound).cloned()),
            None => {
                let mut f = checks::bound(&m, opts.copies);
                for x in &mut f {
                    x.trace.clear();
                    x.spans.clear();
                    x.notes.clear();
                    match witness(WitnessGoal::Bound) {
                        Ok(w) => trace_of(x, w),
                        Err(why) => x.untraced = Some(why),
                    }
                    x.fallback = fallback.map(|(file, span)| (file, span, "this task".to_owned()));
                }
                findings.extend(f);
            }
        }
    }
    crate::report::sort_findings(&mut findings);
    let mut unanswered = unanswered(program);
    if flat.is_some() {
        // The witnesses came from the flat automaton, split into deadlocks and livelocks.
        unanswered.remove(0);
    }
    Ok(Report {
        task: ab.compiled.task.clone(),
        states: ab.compiled.automaton.num_states(),
        method: Method::Compositional.as_str(),
        largest: ab.stats.largest,
        unanswered,
        findings,
    })
}

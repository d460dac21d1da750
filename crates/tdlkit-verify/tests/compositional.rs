//! The compositional method against the monolithic one: on every example task and on
//! random tasks (the generators of `tdlkit-exec/tests/hybrid.rs`), the abstracted task
//! (`tdlkit_lang::compile_abstracted`) and the flat automaton agree on whether the task is
//! nonblocking and on which statuses are reachable; `tdl verify --method compositional`
//! reports what it cannot answer, and its witnesses replay on the flat automaton.

use std::collections::BTreeSet;
use std::path::PathBuf;

use tdlkit_automata::{Automaton, StateId, Status};
use tdlkit_lang::testing::{random_process, Rng, RSU};
use tdlkit_lang::{
    compile_abstracted, compile_abstracted_with, CompileOptions, Program, WitnessGoal,
};
use tdlkit_verify::{verify, Kind, Method, Report, VerifyOptions};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Whether some reachable state reaches no final state, and the reachable statuses.
fn facts(a: &Automaton) -> (bool, BTreeSet<&'static str>) {
    let n = a.num_states();
    let Some(init) = a.initial() else {
        return (false, BTreeSet::new());
    };
    let mut seen = vec![false; n];
    let mut stack = vec![init];
    seen[init.index()] = true;
    while let Some(s) = stack.pop() {
        for e in a.edges(s) {
            if !seen[e.target.index()] {
                seen[e.target.index()] = true;
                stack.push(e.target);
            }
        }
    }
    let rev = a.reverse();
    let mut co = vec![false; n];
    let mut stack: Vec<StateId> = (0..n as u32)
        .map(StateId)
        .filter(|&s| a.status(s).is_some())
        .collect();
    stack.iter().for_each(|s| co[s.index()] = true);
    while let Some(s) = stack.pop() {
        for e in rev.edges(s) {
            if !co[e.target.index()] {
                co[e.target.index()] = true;
                stack.push(e.target);
            }
        }
    }
    let blocking = (0..n).any(|s| seen[s] && !co[s]);
    let statuses = (0..n as u32)
        .map(StateId)
        .filter(|s| seen[s.index()])
        .filter_map(|s| a.status(s).map(Status::as_str))
        .collect();
    (blocking, statuses)
}

/// Compares the two methods' answers on `task`; returns whether it is blocking.
fn agree(prog: &Program, task: &str, opts: &CompileOptions) -> bool {
    let flat = prog.compile(Some(task), opts).expect("compiles");
    let ab = compile_abstracted(prog, Some(task), opts).expect("compiles compositionally");
    let (want, got) = (facts(&flat.automaton), facts(&ab.compiled.automaton));
    assert_eq!(got, want, "task {task}");
    assert!(ab.compiled.automaton.num_states() <= flat.automaton.num_states());
    want.0
}

fn tasks(prog: &Program) -> Vec<String> {
    prog.tasks()
        .iter()
        .filter(|t| t.params.is_empty())
        .map(|t| t.name.clone())
        .collect()
}

#[test]
fn compositional_agrees_with_monolithic_on_every_example_task() {
    let mut n = 0;
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .chain(std::fs::read_dir(root().join("tests/verify")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "tdl"))
        .collect();
    // The campaigns' tasks ship in the package, beside the series that run them.
    files.push(root().join("python/tdlkit/data/series/campaigns.tdl"));
    files.sort();
    let (mut blocking, mut bound) = (0, 0);
    for f in files {
        let prog = Program::load(&f);
        assert!(!prog.has_errors(), "{}", f.display());
        for t in tasks(&prog) {
            for k in 1..=3 {
                let opts = CompileOptions {
                    copies: k,
                    ..CompileOptions::default()
                };
                n += 1;
                let b = agree(&prog, &t, &opts);
                blocking += usize::from(b);
                bound += usize::from(witnesses_replay(&prog, &t, &opts, &t, b));
            }
        }
    }
    assert!(n >= 30, "only {n} example tasks");
    assert!(
        bound >= 3,
        "only {bound} example tasks with a bound witness"
    );
    assert!(blocking >= 3, "only {blocking} blocking example tasks");
}

#[test]
fn compositional_agrees_with_monolithic_on_random_tasks() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut i, mut blocking, mut merged) = (0, 0, 0);
    let mut bound = 0;
    while i < 400 {
        let procs: Vec<String> = ["P", "Q", "V"]
            .iter()
            .map(|n| random_process(&mut rng, n))
            .collect();
        let e = rng.expr_with(3, &["P", "Q", "V", "P(1)", "Q(2)", "U"], 11);
        let size = e.matches(['P', 'Q', 'V', 'R', 'S', 'U']).count();
        let nested = e.matches("::").count() > 1;
        if size > 6 || (nested && size > 3) {
            continue;
        }
        i += 1;
        let src = format!("{}\n{RSU}\nT := {e};", procs.join("\n"));
        let prog = Program::from_source(&src, "rand.tdl");
        assert!(!prog.has_errors(), "{src}");
        for k in 1..=if nested { 2 } else { 3 } {
            let opts = CompileOptions {
                copies: k,
                ..CompileOptions::default()
            };
            let r = std::panic::catch_unwind(|| agree(&prog, "T", &opts));
            assert!(r.is_ok(), "random task {i}, k = {k}:\n{src}");
            let is_blocking = r.unwrap();
            blocking += usize::from(is_blocking);
            let ab = compile_abstracted(&prog, Some("T"), &opts).unwrap();
            merged += usize::from(ab.stats.merged > 0);
            bound += usize::from(witnesses_replay(&prog, "T", &opts, &src, is_blocking));
        }
    }
    // Both answers occur, and the abstraction does fire.
    assert!(blocking >= 30, "only {blocking} blocking random tasks");
    assert!(bound >= 20, "only {bound} bound witnesses checked");
    assert!(
        merged >= 200,
        "the abstraction merged states in only {merged} tasks"
    );
}

/// The witnesses expanded through the abstractions replay on the flat automaton: the
/// blocking one to a blocking state (and there is one exactly when the task is blocking),
/// the bound one (if the root reaches `bound`) to a `bound` state. Returns whether a bound
/// witness was checked.
fn witnesses_replay(
    prog: &Program,
    task: &str,
    opts: &CompileOptions,
    src: &str,
    blocking: bool,
) -> bool {
    let ab = compile_abstracted_with(prog, Some(task), opts, true).unwrap();
    let flat = prog.compile(Some(task), opts).unwrap();
    let of = |goal| ab.witnesses.iter().find(|(g, _)| *g == goal);
    match of(WitnessGoal::Blocking) {
        None => assert!(!blocking, "a blocking task has a blocking witness:\n{src}"),
        Some((_, w)) => {
            assert!(
                blocking,
                "a nonblocking task has no blocking witness:\n{src}"
            );
            let w = w.as_ref().unwrap_or_else(|why| panic!("{why}:\n{src}"));
            assert!(
                ends_blocking(&flat.automaton, &w.events),
                "{:?} does not end blocking:\n{src}",
                w.events
            );
        }
    }
    let Some((_, b)) = of(WitnessGoal::Bound) else {
        return false;
    };
    let b = b.as_ref().unwrap_or_else(|why| panic!("{why}:\n{src}"));
    let a = &flat.automaton;
    assert!(
        replay(a, &b.events)
            .iter()
            .any(|&s| a.status(s) == Some(Status::Bound)),
        "{:?} does not reach bound:\n{src}",
        b.events
    );
    true
}

fn run(prog: &Program, task: &str, method: Method) -> Report {
    let opts = VerifyOptions {
        method,
        ..VerifyOptions::default()
    };
    verify(prog, Some(task), &opts).expect("verifies")
}

/// Replays `trace` from the initial state of `a` (ε-moves free) and returns whether some
/// state it can end in reaches no final state.
fn ends_blocking(a: &Automaton, trace: &[String]) -> bool {
    let cur = replay(a, trace);
    let rev = a.reverse();
    let n = a.num_states();
    let mut co = vec![false; n];
    let mut stack: Vec<StateId> = (0..n as u32)
        .map(StateId)
        .filter(|&s| a.status(s).is_some())
        .collect();
    stack.iter().for_each(|s| co[s.index()] = true);
    while let Some(s) = stack.pop() {
        for e in rev.edges(s) {
            if !co[e.target.index()] {
                co[e.target.index()] = true;
                stack.push(e.target);
            }
        }
    }
    cur.iter().any(|s| !co[s.index()])
}

/// The states `trace` can end in from the initial state of `a` (ε-moves free); panics if
/// an event is not enabled.
fn replay(a: &Automaton, trace: &[String]) -> Vec<StateId> {
    let closure = |set: Vec<StateId>| {
        let mut out = set.clone();
        let mut i = 0;
        while i < out.len() {
            for e in a.edges(out[i]) {
                if e.event.is_epsilon() && !out.contains(&e.target) {
                    out.push(e.target);
                }
            }
            i += 1;
        }
        out
    };
    let mut cur = closure(vec![a.initial().unwrap()]);
    for name in trace {
        let id = a
            .alphabet()
            .id(name)
            .expect("trace names are events of the task");
        let next: Vec<StateId> = cur
            .iter()
            .flat_map(|&s| {
                a.edges(s)
                    .iter()
                    .filter(|e| e.event == id)
                    .map(|e| e.target)
            })
            .collect();
        assert!(!next.is_empty(), "{name} is not enabled");
        cur = closure(next);
    }
    cur
}

#[test]
fn compositional_report_says_what_it_ran_and_what_it_cannot_answer() {
    let prog = Program::load(root().join("tests/verify/deadlock.tdl"));
    let t = tasks(&prog).remove(0);
    let mono = run(&prog, &t, Method::Monolithic);
    let comp = run(&prog, &t, Method::Compositional);
    assert_eq!(mono.method, "monolithic");
    assert!(mono.unanswered.is_empty());
    assert_eq!(comp.method, "compositional");
    assert!(comp
        .unanswered
        .iter()
        .any(|u| u.contains("blocked-uncontrollable")));
    let text = comp.render(prog.sources(), false);
    assert!(text.contains("method: compositional"), "{text}");
    assert!(
        text.contains("not answered by the compositional method"),
        "{text}"
    );
    // The flat automaton fits: the witness is the monolithic one, and it replays.
    let d: Vec<_> = comp.of_kind(Kind::Deadlock).collect();
    assert!(!d.is_empty(), "{}", comp.to_json());
    let flat = prog.compile(Some(&t), &CompileOptions::default()).unwrap();
    for f in d {
        assert!(ends_blocking(&flat.automaton, &f.trace), "{:?}", f.trace);
        assert!(!f.spans.is_empty());
    }
}

#[test]
fn the_network_task_is_verified_compositionally_by_auto() {
    let prog = Program::load(root().join("bench/network.tdl"));
    let r = run(&prog, "Quick", Method::Auto);
    assert_eq!(r.method, "compositional");
    assert!(!r.has_errors(false), "{}", r.to_json());
    assert!(r.of_kind(Kind::UnreachableSuccess).next().is_none());
    // Forced monolithic, the flat product exceeds the state limit.
    let opts = VerifyOptions {
        method: Method::Monolithic,
        ..VerifyOptions::default()
    };
    assert!(verify(&prog, Some("Quick"), &opts).is_err());
}

/// Beyond the flat limit (2^30 interleavings of the waits) a blocking answer still has a
/// trace, expanded through the abstractions: every wait ends, then `Stuck` can succeed at
/// once or take `go` into a loop it never leaves (a livelock); the spans point at `Stuck`.
#[test]
fn a_blocking_task_beyond_the_flat_limit_has_an_expanded_trace() {
    let waits = vec!["Wait(1)"; 30].join(" || ");
    let src = format!(
        "process Stuck {{ initial s0; s0 -ok-> s2; s0 -go-> s1; s1 -go-> s4; s4 -go-> s1; \
         success s2; failure s3; }}\nT := ({waits}) ; Stuck;"
    );
    let prog = Program::from_source(&src, "stuck.tdl");
    assert!(!prog.has_errors());
    let r = run(&prog, "T", Method::Auto);
    assert_eq!(r.method, "compositional");
    let b: Vec<_> = r.of_kind(Kind::Blocking).collect();
    assert_eq!(b.len(), 1, "{}", r.to_json());
    assert!(b[0].untraced.is_none(), "{:?}", b[0].untraced);
    assert_eq!(b[0].trace.len(), 61, "{:?}", b[0].trace);
    assert_eq!(b[0].trace.last().map(String::as_str), Some("Stuck1.go"));
    for i in 1..=30 {
        for ev in ["start", "done"] {
            let name = format!("Wait{i}.{ev}");
            assert!(b[0].trace.contains(&name), "{name} in {:?}", b[0].trace);
        }
    }
    assert!(
        b[0].spans.iter().any(|s| s.label.contains("`Stuck1`")),
        "{:?}",
        b[0].spans
    );
    assert!(r.has_errors(false));
    let text = r.render(prog.sources(), false);
    assert!(text.contains("trace: Wait"), "{text}");
}

/// A wide `||` whose conflict (two behaviours each waiting for the other's event) only
/// shows after the others' silent work, beyond a state limit of 3,000: the expanded trace
/// replays on the flat automaton (compiled without that limit) to a blocking state.
#[test]
fn a_wide_conflict_beyond_the_limit_has_a_trace_that_replays_on_the_flat_automaton() {
    let side = ["Wait(1)"; 8].join(" || ");
    let src = format!(
        "process Ask {{ shared yes, no; initial a0; a0 -yes-> a1; a1 -no-> as; success as; \
         failure af; }}\n\
         process Tell {{ shared yes, no; initial t0; t0 -no-> t1; t1 -yes-> ts; success ts; \
         failure tf; }}\n\
         T := ({side}) || (Wait(1) ; Ask) || Tell;"
    );
    let prog = Program::from_source(&src, "wide.tdl");
    assert!(
        !prog.has_errors(),
        "{}",
        prog.render_diagnostics(Default::default())
    );
    let opts = VerifyOptions {
        max_states: 3_000,
        ..VerifyOptions::default()
    };
    let flat = prog
        .compile(Some("T"), &CompileOptions::default())
        .expect("the flat automaton fits the default limit");
    assert!(flat.automaton.num_states() > opts.max_states);
    let r = verify(&prog, Some("T"), &opts).expect("verifies compositionally");
    assert_eq!(r.method, "compositional");
    let b: Vec<_> = r.of_kind(Kind::Blocking).collect();
    assert_eq!(b.len(), 1, "{}", r.to_json());
    assert!(b[0].untraced.is_none());
    assert!(
        ends_blocking(&flat.automaton, &b[0].trace),
        "{:?}",
        b[0].trace
    );
    assert!(
        b[0].spans.iter().any(|s| s.label.contains("`Ask1`")),
        "{:?} {:?}",
        b[0].trace,
        b[0].spans
    );
    assert!(
        b[0].spans.iter().any(|s| s.label.contains("`Tell1`")),
        "{:?}",
        b[0].spans
    );
}

/// The live alphabet is part of the label: `A`'s states must not merge with `B`'s first
/// state although `A` only moves silently into it. While `A` runs, `C` takes `o` alone (no
/// live instance but `C` has it); once `B` is live, `o` and `p` need both, and `B` waiting
/// for `p` while `C` waits for `o` is a deadlock. Merged, the deadlock would vanish.
#[test]
fn the_visible_live_alphabet_keeps_a_deadlock_that_merging_would_hide() {
    let src = "
process A { initial a0; a0 -x-> as; success as; failure af; }
process B { shared o, p; initial b0; b0 -p-> b1; b1 -o-> bs; success bs; failure bf; }
process C { shared o, p; initial c0; c0 -o-> c1; c1 -p-> cs; success cs; failure cf; }
T := (A ; B) || C;
";
    let prog = Program::from_source(src, "live.tdl");
    assert!(
        !prog.has_errors(),
        "{}",
        prog.render_diagnostics(Default::default())
    );
    assert!(
        agree(&prog, "T", &CompileOptions::default()),
        "the task is blocking"
    );
}

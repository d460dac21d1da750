//! The hybrid (on-the-fly) supervisor against the monolithic compiled automaton:
//!
//! 1. its reachable state graph, explored exhaustively (states = distinct component-state
//!    trees), has the monolithic automaton's languages status by status (and the same
//!    generated language), for every task of the examples and for random small tasks;
//! 2. executor runs with the same seed give identical traces hybrid and monolithic;
//! 3. a 100-way parallel task, which does not compile monolithically, runs to success.

use std::collections::HashMap;
use std::path::PathBuf;

use tdlkit_automata::{
    generated_language_equal, language_counterexample, Automaton, AutomatonBuilder, EventId,
    StateId, Status,
};
mod common;
use common::supervise;
use tdlkit_exec::{
    AgentConfig, Executor, HybridMove, HybridState, RunConfig, RunResult, Supervisor,
};
use tdlkit_ir::RunStatus;
use tdlkit_lang::compile::compile_by_status;
use tdlkit_lang::testing::{random_process, Rng, RSU};
use tdlkit_lang::{CompileOptions, Instance, Program};
use tdlkit_sim::{platform, Behaviour, World};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn opts() -> CompileOptions {
    CompileOptions {
        copies: 2,
        ..CompileOptions::default()
    }
}

/// The hybrid task's reachable graph as three automata, marking success, failure, bound.
fn explore(prog: &Program, task: &str, opts: &CompileOptions) -> [Automaton; 3] {
    let h = prog.compile_hybrid(Some(task), opts).unwrap();
    let alphabet = h.alphabet.clone();
    let sup = Supervisor::hybrid(h);
    let init = sup.hybrid_state().unwrap().clone();
    let mut index: HashMap<Vec<u32>, u32> = HashMap::new();
    let mut states: Vec<HybridState> = Vec::new();
    let mut edges: Vec<(u32, EventId, u32)> = Vec::new();
    index.insert(init.key(), 0);
    states.push(init);
    let mut head = 0;
    while head < states.len() {
        let s = states[head].clone();
        let from = head as u32;
        head += 1;
        assert!(states.len() < 200_000, "{task}: hybrid graph too large");
        let mut succ: Vec<(EventId, HybridState)> = Vec::new();
        for m in s.epsilon_moves() {
            let mut t = s.clone();
            t.take(m);
            succ.push((EventId::EPSILON, t));
        }
        for (e, _) in alphabet.iter() {
            let all = s.successors(e);
            assert_eq!(s.enables(e), !all.is_empty());
            if let Some(first) = all.first() {
                // The executor's choice is the first successor.
                let mut t = s.clone();
                assert!(t.fire(e));
                assert_eq!(t.key(), first.key());
            }
            succ.extend(all.into_iter().map(|t| (e, t)));
        }
        if s.status().is_some() {
            assert!(succ.is_empty(), "{task}: a final hybrid state moves");
        }
        for (e, t) in succ {
            let k = t.key();
            let next = states.len() as u32;
            let id = *index.entry(k).or_insert_with(|| {
                states.push(t);
                next
            });
            edges.push((from, e, id));
        }
    }
    [Status::Success, Status::Failure, Status::Bound].map(|st| {
        let mut b = AutomatonBuilder::new(alphabet.clone());
        b.add_states(states.len());
        b.set_initial(StateId(0));
        for &(f, e, t) in &edges {
            b.add_transition(StateId(f), e, StateId(t));
        }
        b.explicit_marking();
        for (i, s) in states.iter().enumerate() {
            if let Some(x) = s.status() {
                b.set_status(StateId(i as u32), x);
                b.set_marked(StateId(i as u32), x == st);
            }
        }
        b.build().unwrap()
    })
}

fn check_equal(prog: &Program, task: &str, opts: &CompileOptions) {
    let mono = compile_by_status(prog, Some(task), opts).unwrap();
    let hyb = explore(prog, task, opts);
    for (i, name) in ["success", "failure", "bound"].iter().enumerate() {
        let cex = language_counterexample(&mono[i], &hyb[i]).unwrap();
        assert!(
            cex.is_none(),
            "{task}: {name} languages differ on {cex:?} (monolithic {} states, hybrid {})",
            mono[i].num_states(),
            hyb[i].num_states()
        );
    }
    assert!(
        generated_language_equal(&mono[0], &hyb[0]).unwrap(),
        "{task}: generated languages differ"
    );
}

fn tasks(prog: &Program) -> Vec<String> {
    prog.tasks().iter().map(|t| t.name.clone()).collect()
}

#[test]
fn hybrid_languages_equal_monolithic_on_every_example_task() {
    for file in [
        "examples/paper.tdl",
        "python/tdlkit/data/series/campaigns.tdl",
        "examples/fallback.tdl",
    ] {
        let prog = Program::load(root().join(file));
        assert!(!prog.has_errors(), "{file}");
        let names = tasks(&prog);
        assert!(names.len() >= 4, "{file}: {names:?}");
        for t in names {
            check_equal(&prog, &t, &opts());
        }
    }
}

/// Whether the hybrid form of `task` interprets a `::`.
fn has_async(prog: &Program, task: &str) -> bool {
    let h = prog.compile_hybrid(Some(task), &opts()).unwrap();
    h.nodes
        .iter()
        .any(|n| matches!(n, tdlkit_lang::HybridNode::AsyncRec(..)))
}

fn with_copies(k: u32) -> CompileOptions {
    CompileOptions {
        copies: k,
        ..CompileOptions::default()
    }
}

#[test]
fn hybrid_async_rec_equals_monolithic_for_k_1_2_3_on_example_tasks() {
    let mut n = 0;
    for file in [
        "examples/paper.tdl",
        "python/tdlkit/data/series/campaigns.tdl",
    ] {
        let prog = Program::load(root().join(file));
        for t in tasks(&prog).into_iter().filter(|t| has_async(&prog, t)) {
            n += 1;
            for k in 1..=3 {
                check_equal(&prog, &t, &with_copies(k));
            }
        }
    }
    assert!(n >= 2, "only {n} example tasks with `::`");
}

#[test]
fn hybrid_async_rec_equals_monolithic_for_k_1_2_3_on_random_tasks() {
    let mut rng = Rng(0x51_7cc1_b727_220a);
    let leaves = ["R", "S", "U", "R(1)", "S(2)"];
    let (mut i, mut interpreted) = (0, 0);
    while i < 60 {
        let e = rng.expr_with(3, &leaves, 11);
        // Nested `::` with k = 3 multiplies slots: keep those small.
        let size = e.matches(['R', 'S', 'U']).count();
        let nested = e.matches("::").count() > 1;
        if size > 4 || !e.contains("::") || (nested && size > 3) {
            continue;
        }
        i += 1;
        let prog = Program::from_source(&format!("{RSU}\nT := {e};"), "rand.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{e}: {errors:?}");
        // A `::` inside a `;;` stays in an explicit part (with its slots' names).
        interpreted += usize::from(has_async(&prog, "T"));
        // Nested `::` at k = 3 has millions of states (k² slots of the inner copies).
        for k in 1..=if nested { 2 } else { 3 } {
            let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &with_copies(k)));
            assert!(r.is_ok(), "random task {i}, k = {k}: T := {e};");
        }
    }
    assert!(
        interpreted >= 40,
        "only {interpreted} tasks interpret a `::`"
    );
}

/// `Z` chooses (by `u`, `w`) between ending in success or failure on the shared `z`, so copies
/// (and `R`) end together; `Ok`/`No` are final at once.
const ZOK: &str = "
process Z(x = 0) { shared z; events u, w; initial p0; p0 -u-> pa; p0 -w-> pb; pa -z-> ps; pb -z-> pf;
  p0 -g-> pf; success ps; failure pf; }
process Ok(x = 0) { initial k0; success k0; failure kf; }
process No(x = 0) { initial n0; failure n0; }
";

#[test]
fn hybrid_async_rec_joint_and_initially_final_cases_equal_monolithic() {
    let exprs = [
        "R<v> :: Z",
        "Z<v> :: Z",
        "Z<v> :: (Z ; Z)",
        "R<v> :: (Z || S)",
        "(R<v> :: Z) || Z",
        "Z<v> :: (Z # R)",
        "R<v> :: Ok",
        "R<v> :: No",
        "R<v> :: (Ok || Z)",
        "Ok<v> :: Z",
        "No<v> :: Z",
        "R<v> :: (No ; Z)",
        "Z<v> :: (R<w> :: Z)",
    ];
    for e in exprs {
        let prog = Program::from_source(&format!("{RSU}{ZOK}\nT := {e};"), "z.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{e}: {errors:?}");
        // Nested `::` at k = 3 has millions of monolithic states.
        let kmax = if e.matches("::").count() > 1 { 2 } else { 3 };
        for k in 1..=kmax {
            let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &with_copies(k)));
            assert!(r.is_ok(), "k = {k}: T := {e};");
        }
    }
}

#[test]
fn hybrid_languages_equal_monolithic_on_random_tasks() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let leaves = ["R", "S", "U", "R(1)", "S(2)"];
    let mut i = 0;
    while i < 80 {
        let e = rng.expr(3, &leaves);
        // Keep the products small enough to explore (and to compile monolithically).
        if e.matches(['R', 'S', 'U']).count() > 6 {
            continue;
        }
        i += 1;
        let prog = Program::from_source(&format!("{RSU}\nT := {e};"), "rand.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{e}: {errors:?}");
        let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &opts()));
        assert!(r.is_ok(), "random task {i}: T := {e};");
    }
}

/// `;`, `||`, `#`, `:`, `R ::` and `?`, with `?` drawn about a third of the time.
const WITH_FALLBACK: &[u64] = &[0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 11, 12, 12];

#[test]
fn hybrid_languages_equal_monolithic_on_random_fallback_tasks() {
    let mut rng = Rng(0x51_7cc1_b727_220a);
    let leaves = ["R", "S", "U", "R(1)", "S(2)"];
    let (mut i, mut with_fallback) = (0, 0);
    while i < 80 {
        let e = rng.expr_from(3, &leaves, WITH_FALLBACK);
        // Nested `::` make the exploration's graph too large.
        if e.matches(['R', 'S', 'U']).count() > 6 || e.matches("::").count() > 1 {
            continue;
        }
        i += 1;
        with_fallback += usize::from(e.contains('?'));
        let prog = Program::from_source(&format!("{RSU}\nT := {e};"), "rand.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{e}: {errors:?}");
        let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &opts()));
        assert!(r.is_ok(), "random task {i}: T := {e};");
    }
    assert!(with_fallback >= 20, "only {with_fallback} tasks use `?`");
}

#[test]
fn hybrid_languages_equal_monolithic_on_random_nondeterministic_processes() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut i = 0;
    while i < 120 {
        let procs: Vec<String> = ["P", "Q", "V"]
            .iter()
            .map(|n| random_process(&mut rng, n))
            .collect();
        let e = rng.expr(3, &["P", "Q", "V", "P(1)", "Q(2)"]);
        if e.matches(['P', 'Q', 'V']).count() > 5 {
            continue;
        }
        i += 1;
        // `R<v>` in the generated expressions needs an `R`.
        let src = format!("{}\n{RSU}\nT := {e};", procs.join("\n"));
        let prog = Program::from_source(&src, "nd.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{src}: {errors:?}");
        let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &opts()));
        assert!(r.is_ok(), "random task {i}:\n{src}");
    }
}

/// `;;` and `::` (k = 1..3) over random processes that share some events and not others:
/// the live sets of copies, of `R` between spawns and of the junctions of `;;`.
#[test]
fn hybrid_recurrences_equal_monolithic_on_random_partially_shared_processes() {
    let mut rng = Rng(0x6a09_e667_f3bc_c908);
    let (mut i, mut interpreted) = (0, 0);
    while i < 40 {
        let procs: Vec<String> = ["P", "Q", "V"]
            .iter()
            .map(|n| random_process(&mut rng, n))
            .collect();
        let e = rng.expr_with(3, &["P", "Q", "V", "P(1)"], 11);
        let size = e.matches(['P', 'Q', 'V', 'R', 'S']).count();
        let nested = e.matches("::").count() > 1;
        if size > 4 || !(e.contains("::") || e.contains(";;")) || (nested && size > 3) {
            continue;
        }
        i += 1;
        let src = format!("{}\n{RSU}\nT := {e};", procs.join("\n"));
        let prog = Program::from_source(&src, "rec.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{src}: {errors:?}");
        interpreted += usize::from(has_async(&prog, "T"));
        for k in 1..=if nested { 2 } else { 3 } {
            let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &with_copies(k)));
            assert!(r.is_ok(), "random task {i}, k = {k}:\n{src}");
        }
    }
    assert!(
        interpreted >= 15,
        "only {interpreted} tasks interpret a `::`"
    );
}

#[test]
fn hybrid_languages_equal_monolithic_on_random_nondeterministic_fallback_tasks() {
    let mut rng = Rng(0x3c6e_f372_fe94_f82b);
    let mut i = 0;
    while i < 60 {
        let procs: Vec<String> = ["P", "Q", "V"]
            .iter()
            .map(|n| random_process(&mut rng, n))
            .collect();
        let e = rng.expr_from(3, &["P", "Q", "V", "P(1)", "Q(2)"], WITH_FALLBACK);
        if e.matches(['P', 'Q', 'V']).count() > 5 || e.matches("::").count() > 1 || !e.contains('?')
        {
            continue;
        }
        i += 1;
        let src = format!("{}\n{RSU}\nT := {e};", procs.join("\n"));
        let prog = Program::from_source(&src, "nd.tdl");
        let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
        assert!(errors.is_empty(), "{src}: {errors:?}");
        let r = std::panic::catch_unwind(|| check_equal(&prog, "T", &opts()));
        assert!(r.is_ok(), "random task {i}:\n{src}");
    }
}

#[test]
fn hybrid_languages_equal_monolithic_on_prelude_tasks() {
    let exprs = [
        "Init ; (Bumper # (Plan<goal> ; (GoTo(goal) # Detect)))",
        "(GoTo || Detect) # Bumper",
        "Wait(1) || Wait(2) || Wait(3)",
        "(Wait || Detect) ; (GoTo # Detect) ; Wait",
        "Locate<l> : (Servo(l) || Detect) # Bumper",
        "(Explore || Detect || GoTo) # (Wait ; Bumper)",
        "Plan<g> :: (GoTo(g) # Detect) || Detect",
        "LookFor<t> ;; Track(t) || Wait",
        "(GoTo # Detect) ? (Explore # Bumper) ? Wait",
        "Plan<g> : ((GoTo(g) || Detect) ? Wait) ; Init",
    ];
    for e in exprs {
        let prog = Program::from_source(&format!("T := {e};"), "prelude.tdl");
        assert!(!prog.has_errors(), "{e}");
        check_equal(&prog, "T", &opts());
    }
}

fn config(world: &World, seed: u64, platform_name: &str, agents: &[&str]) -> RunConfig {
    RunConfig {
        seed,
        max_time: 120.0,
        goal: world.default_goal(),
        agents: agents
            .iter()
            .enumerate()
            .map(|(i, a)| AgentConfig {
                name: (*a).into(),
                platform: platform(platform_name).unwrap(),
                start: world
                    .start(a)
                    .or_else(|| world.starts().get(i).map(|s| s.pose))
                    .unwrap_or_else(|| world.default_start()),
            })
            .collect(),
        sample_every: 0,
        ..RunConfig::default()
    }
}

fn run_with(
    sup: Supervisor,
    world: &str,
    seed: u64,
    platform_name: &str,
    agents: &[&str],
) -> RunResult {
    let world = World::load(root().join("python/tdlkit/data/worlds").join(world)).unwrap();
    let config = config(&world, seed, platform_name, agents);
    let mut factory = |inst: &Instance| -> Result<Box<dyn Behaviour>, String> {
        tdlkit_sim::builtin(&inst.process).map_err(|e| e.to_string())
    };
    Executor::with_supervisor(sup, world, config, &mut factory)
        .unwrap()
        .run()
}

fn same_runs(file: &str, task: &str, world: &str, platform_name: &str, agents: &[&str]) {
    same_runs_k(file, task, world, platform_name, agents, 3);
}

/// Same-seed runs with the `::` bound `k`: monolithic and hybrid byte for byte.
fn same_runs_k(file: &str, task: &str, world: &str, platform_name: &str, agents: &[&str], k: u32) {
    let prog = Program::load(root().join(file));
    assert!(!prog.has_errors());
    let o = with_copies(k);
    for seed in [1, 2, 3] {
        let mono = supervise(&prog, Some(task), &o, false).unwrap();
        assert!(!mono.is_hybrid());
        let hyb = supervise(&prog, Some(task), &o, true).unwrap();
        assert!(hyb.is_hybrid());
        let a = run_with(mono, world, seed, platform_name, agents);
        let b = run_with(hyb, world, seed, platform_name, agents);
        assert!(a.trace.len() > 3, "{task}: {:?}", a.summary);
        assert_eq!(a.trace, b.trace, "{task} seed {seed}: traces differ");
        assert_eq!(a.summary, b.summary, "{task} seed {seed}");
        let bytes = |r: &RunResult| {
            serde_json::to_string(&(&r.summary, &r.trace, &r.samples, &r.detected)).unwrap()
        };
        assert_eq!(
            bytes(&a),
            bytes(&b),
            "{task} k {k} seed {seed}: bytes differ"
        );
        // Everything but the state number (hybrid states are numbered as visited).
        let descr = |r: &RunResult| {
            r.supervisor
                .iter()
                .map(|(t, _, d, e, live, st)| (*t, d.clone(), e.clone(), live.clone(), *st))
                .collect::<Vec<_>>()
        };
        assert_eq!(descr(&a), descr(&b), "{task} seed {seed}: supervisor logs");
    }
}

#[test]
fn agent_runs_identically_hybrid_and_monolithic() {
    same_runs(
        "examples/paper.tdl",
        "Agent",
        "grasp-lab.toml",
        "labmate",
        &["self"],
    );
}

#[test]
fn multiroom_runs_identically_hybrid_and_monolithic() {
    for k in 1..=3 {
        same_runs_k(
            "examples/paper.tdl",
            "MultiRoom",
            "aalborg-d1.toml",
            "robuter",
            &["self"],
            k,
        );
    }
}

#[test]
fn march_and_followme_run_identically_hybrid_and_monolithic() {
    same_runs(
        "python/tdlkit/data/series/campaigns.tdl",
        "March",
        "grasp-lab.toml",
        "labmate",
        &["A", "B"],
    );
    same_runs(
        "python/tdlkit/data/series/campaigns.tdl",
        "FollowMe",
        "grasp-lab.toml",
        "labmate",
        &["A", "B"],
    );
}

#[test]
fn fallback_tasks_run_identically_hybrid_and_monolithic() {
    // Hurry's 5 s timeout fires and its fallback runs; Patient reaches the goal.
    for task in ["Hurry", "Patient"] {
        same_runs(
            "examples/fallback.tdl",
            task,
            "grasp-lab.toml",
            "labmate",
            &["self"],
        );
    }
}

fn hundred() -> Program {
    let leaves: Vec<String> = (1..=100)
        .map(|i| format!("Wait({}.{})", 1 + i % 3, i % 10))
        .collect();
    let src = format!("Many := {};", leaves.join(" || "));
    let prog = Program::from_source(&src, "many.tdl");
    assert!(!prog.has_errors());
    prog
}

#[test]
fn hundred_way_parallel_does_not_compile_but_runs_hybrid() {
    let prog = hundred();
    let small = CompileOptions {
        max_states: 200_000,
        ..CompileOptions::default()
    };
    let err = prog.compile(Some("Many"), &small).unwrap_err();
    assert!(err.iter().any(|d| d.code == "E0020"), "{err:?}");
    // Falls back to the hybrid form on its own.
    let sup = supervise(&prog, Some("Many"), &small, false).unwrap();
    assert!(sup.is_hybrid());
    assert_eq!(sup.instances().len(), 100);
    let r = run_with(sup, "grasp-lab.toml", 7, "labmate", &["self"]);
    assert_eq!(r.summary.status, RunStatus::Success, "{:?}", r.summary);
    let starts = r
        .trace
        .iter()
        .filter(|e| e.event.ends_with(".start"))
        .count();
    let dones = r
        .trace
        .iter()
        .filter(|e| e.event.ends_with(".done"))
        .count();
    assert_eq!((starts, dones), (100, 100));
    // The last Wait lasts 3.9 s (Wait(3.9) for i = 99 … the longest of 1.x, 2.x, 3.x).
    assert!(r.summary.sim_time >= 3.9 - 1e-9 && r.summary.sim_time < 4.2);
    // Every event is an event of the task, named as the compiler names it.
    assert!(r.trace.iter().all(|e| e.event.starts_with("Wait")));
}

#[test]
fn hybrid_own_moves_follow_the_monolithic_priority() {
    // Three parallel Waits: the starts come out in instance order, as monolithic.
    let prog = Program::from_source("T := Wait || Wait || (Wait ; Wait);", "p.tdl");
    let mut mono = supervise(&prog, Some("T"), &opts(), false).unwrap();
    let mut hyb = supervise(&prog, Some("T"), &opts(), true).unwrap();
    let name = |s: &Supervisor, e: EventId| s.alphabet().name(e).to_owned();
    for _ in 0..3 {
        let (e1, m1) = mono.next_own_move().unwrap();
        let (e2, m2) = hyb.next_own_move().unwrap();
        assert_eq!(name(&mono, e1), name(&hyb, e2));
        mono.take(e1, m1);
        hyb.take(e2, m2);
        assert_eq!(mono.describe(), hyb.describe());
    }
    assert!(matches!(
        hyb.next_own_move(),
        None | Some((_, tdlkit_exec::Move::Hybrid(HybridMove::Event(_))))
    ));
    for (i, label) in [(0, "done"), (2, "done"), (1, "done")] {
        assert_eq!(mono.report(i, label).is_ok(), hyb.report(i, label).is_ok());
        assert_eq!(mono.describe(), hyb.describe());
        assert_eq!(mono.status(), hyb.status());
    }
}

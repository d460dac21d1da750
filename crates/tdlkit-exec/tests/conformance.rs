//! SPEC §4 conformance: every trace the executor produces is a trace of the compiled
//! automaton (ε-moves in between), its final status is the automaton's, and the same seed
//! gives the same run.

use std::path::PathBuf;

use tdlkit_automata::{Automaton, StateId};
use tdlkit_exec::{run_builtin, AgentConfig, Kind, RunConfig, RunResult};
use tdlkit_lang::{CompileOptions, Program};
use tdlkit_sim::{platform, World};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(
    task: &str,
    world: &str,
    platform_name: &str,
    seed: u64,
    max_time: f64,
) -> (Automaton, RunResult) {
    let program = Program::load(root().join("examples/paper.tdl"));
    assert!(!program.has_errors());
    let compiled = program
        .compile(Some(task), &CompileOptions::default())
        .unwrap();
    let automaton = compiled.automaton.clone();
    let world = World::load(root().join("python/tdlkit/data/worlds").join(world)).unwrap();
    let config = RunConfig {
        seed,
        max_time,
        goal: world.default_goal(),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform(platform_name).unwrap(),
            start: world.default_start(),
        }],
        ..RunConfig::default()
    };
    (automaton, run_builtin(compiled, world, config).unwrap())
}

/// States reachable from `from` by ε-moves alone.
fn eps_closure(a: &Automaton, from: &[StateId]) -> Vec<StateId> {
    let mut out = from.to_vec();
    let mut i = 0;
    while i < out.len() {
        for (e, t) in a.transitions_from(out[i]) {
            if e.is_epsilon() && !out.contains(&t) {
                out.push(t);
            }
        }
        i += 1;
    }
    out
}

/// Replays the accepted events of `r` on `a`; returns the states the trace can end in.
fn replay(a: &Automaton, r: &RunResult) -> Vec<StateId> {
    let mut cur = eps_closure(a, &[a.initial().unwrap()]);
    for entry in r.trace.iter().filter(|e| e.kind != Kind::Unexpected) {
        let e = a
            .alphabet()
            .id(&entry.event)
            .unwrap_or_else(|| panic!("{} is no event", entry.event));
        let next: Vec<StateId> = cur
            .iter()
            .flat_map(|&s| a.successors(s, e).iter().map(|edge| edge.target))
            .collect();
        assert!(
            !next.is_empty(),
            "{} at t={} is not enabled after the trace so far",
            entry.event,
            entry.t
        );
        cur = eps_closure(a, &next);
    }
    cur
}

fn check(task: &str, world: &str, platform_name: &str, seeds: std::ops::Range<u64>) {
    for seed in seeds {
        let (a, r) = run(task, world, platform_name, seed, 400.0);
        let ends = replay(&a, &r);
        match r.summary.status.as_str() {
            "timeout" => {}
            status => assert!(
                ends.iter()
                    .any(|&s| a.status(s).map(|x| x.as_str()) == Some(status)),
                "{task} seed {seed}: status {status} but the trace ends in {:?}",
                ends.iter().map(|&s| a.status(s)).collect::<Vec<_>>()
            ),
        }
        assert!(r
            .trace
            .iter()
            .all(|e| e.kind != Kind::Unexpected || e.note.is_some() || !e.event.is_empty()));
    }
}

#[test]
fn single_room_delivery_conforms() {
    check("Agent", "grasp-lab.toml", "labmate", 0..6);
}

#[test]
fn room_to_room_delivery_conforms() {
    check("MultiRoom", "aalborg-d1.toml", "robuter", 0..4);
}

#[test]
fn goto_with_detect_conforms() {
    check("GoToDetect", "grasp-lab.toml", "labmate", 0..3);
}

#[test]
fn same_seed_same_run() {
    let (_, a) = run("Agent", "grasp-lab.toml", "labmate", 7, 200.0);
    let (_, b) = run("Agent", "grasp-lab.toml", "labmate", 7, 200.0);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let (_, c) = run("Agent", "grasp-lab.toml", "labmate", 8, 200.0);
    assert_ne!(
        serde_json::to_string(&a.samples).unwrap(),
        serde_json::to_string(&c.samples).unwrap(),
        "another seed changes the noise"
    );
}

#[test]
fn servo_needs_the_robuter() {
    let program = Program::load(root().join("examples/paper.tdl"));
    let compiled = program
        .compile(Some("MultiRoom"), &CompileOptions::default())
        .unwrap();
    let world = World::load(root().join("python/tdlkit/data/worlds/aalborg-d1.toml")).unwrap();
    let config = RunConfig {
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform("labmate").unwrap(),
            start: world.default_start(),
        }],
        ..RunConfig::default()
    };
    let err = run_builtin(compiled, world, config).unwrap_err();
    assert!(
        err.0.contains("Servo") && err.0.contains("labmate"),
        "{err}"
    );
}

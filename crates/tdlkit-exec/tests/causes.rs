//! Failure-cause codes reach the record: a behaviour's code is in its failure event's trace
//! entry and in the summary's `failure_cause`; a refused start is a fault with the
//! executor's `bad-parameter`; successes carry no code, and the trace's JSON has the key
//! only where there is one (so same-seed traces differ from before only by that field).

use std::path::PathBuf;

use tdlkit_exec::{run_builtin, AgentConfig, RunConfig, RunResult};
use tdlkit_ir::vocabulary::Cause;
use tdlkit_ir::RunStatus;
use tdlkit_lang::{CompileOptions, Program};
use tdlkit_sim::{platform, World};

fn run(task: &str) -> RunResult {
    let program = Program::from_source(&format!("T := {task};"), "causes.tdl");
    assert!(!program.has_errors());
    let compiled = program
        .compile(Some("T"), &CompileOptions::default())
        .unwrap();
    let world = World::load(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../python/tdlkit/data/worlds/grasp-lab.toml"),
    )
    .unwrap();
    let config = RunConfig {
        seed: 3,
        max_time: 30.0,
        goal: world.default_goal(),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform("labmate").unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..RunConfig::default()
    };
    run_builtin(compiled, world, config).unwrap()
}

#[test]
fn a_behaviours_cause_is_in_its_trace_entry_and_the_summary() {
    let r = run("Wait(8) # Timeout(2)");
    assert_eq!(r.summary.status, RunStatus::Failure);
    assert_eq!(r.summary.failure_cause, Some(Cause::TimedOut));
    let e = r
        .trace
        .iter()
        .find(|e| e.event == "Timeout1.timed_out")
        .unwrap();
    assert_eq!(e.cause, Some(Cause::TimedOut));
    let line = serde_json::to_string(e).unwrap();
    assert!(line.contains(r#""cause":"timed-out""#), "{line}");
    assert!(r.summary.faults.is_empty());
    let summary = serde_json::to_value(&r.summary).unwrap();
    assert_eq!(summary["failure_cause"], "timed-out");
}

#[test]
fn a_refused_start_is_a_bad_parameter_fault() {
    let r = run("Wait(-1)");
    assert_eq!(r.summary.status, RunStatus::Failure);
    assert_eq!(
        r.summary.failure_event.as_deref(),
        Some("Wait1.wait_failed")
    );
    assert_eq!(r.summary.failure_cause, Some(Cause::BadParameter));
    assert_eq!(r.summary.faults.len(), 1);
    assert_eq!(r.summary.faults[0].cause, Cause::BadParameter);
    let e = r
        .trace
        .iter()
        .find(|e| e.event == "Wait1.wait_failed")
        .unwrap();
    assert_eq!(e.cause, Some(Cause::BadParameter));
    assert!(e.note.as_deref().unwrap().contains("duration"));
}

#[test]
fn successes_carry_no_cause() {
    let r = run("Init ; Wait(1)");
    assert_eq!(r.summary.status, RunStatus::Success);
    assert_eq!(r.summary.failure_cause, None);
    for e in &r.trace {
        assert_eq!(e.cause, None, "{e:?}");
        assert!(!serde_json::to_string(e).unwrap().contains("cause"));
    }
}

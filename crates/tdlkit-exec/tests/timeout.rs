//! The prelude's `Timeout(d)` in the simulator, through the executor: unlike `Wait`, the end
//! of its time is a *failure*, so `X # Timeout(d)` is a behaviour-tree Timeout (it fails
//! when `X` has not ended within `d` simulated seconds) and `(X # Timeout(d)) ? Y` falls
//! back to `Y`. Runs use the grasp-lab world, the Labmate and a fixed seed; the expected
//! times follow from the executor's tick (`RunConfig::dt`).

mod common;

use tdlkit_exec::{run_builtin, RunResult};
use tdlkit_ir::RunStatus;
use tdlkit_lang::{CompileOptions, Program};

fn run(task: &str, seed: u64) -> RunResult {
    let program = Program::from_source(&format!("T := {task};"), "timeout.tdl");
    assert!(
        !program.has_errors(),
        "{}",
        program.render_diagnostics(Default::default())
    );
    let compiled = program
        .compile(Some("T"), &CompileOptions::default())
        .unwrap();
    let world = common::world("grasp-lab.toml");
    let config = common::one_robot(&world, "labmate", seed, 60.0);
    run_builtin(compiled, world, config).unwrap()
}

/// The time of the first trace entry named `event`.
fn time_of(r: &RunResult, event: &str) -> Option<f64> {
    r.trace.iter().find(|e| e.event == event).map(|e| e.t)
}

#[test]
fn a_behaviour_that_ends_in_time_is_not_failed_by_its_timeout() {
    let r = run("Wait(2) # Timeout(5)", 1);
    assert_eq!(r.summary.status, RunStatus::Success);
    assert!(time_of(&r, "Timeout1.timed_out").is_none());
    let done = time_of(&r, "Wait1.done").expect("Wait ended");
    assert!((done - 2.0).abs() < 0.11, "{done}");
}

#[test]
fn a_behaviour_that_overruns_fails_by_its_timeout() {
    let r = run("Wait(8) # Timeout(3)", 1);
    assert_eq!(r.summary.status, RunStatus::Failure);
    assert_eq!(
        r.summary.failure_event.as_deref(),
        Some("Timeout1.timed_out")
    );
    let t = time_of(&r, "Timeout1.timed_out").unwrap();
    assert!((t - 3.0).abs() < 0.11, "{t}");
    assert!(time_of(&r, "Wait1.done").is_none(), "Wait was interrupted");
    assert!(r.summary.sim_time < 4.0, "{}", r.summary.sim_time);
}

#[test]
fn a_timeout_interrupts_a_moving_robot_and_the_fallback_takes_over() {
    // GoTo to the world's goal takes longer than 2 s: the timeout fails it, and `?` runs
    // the fallback, which succeeds.
    let r = run("(GoTo(goal) # Timeout(2)) ? Wait(1)", 3);
    assert_eq!(r.summary.status, RunStatus::Success, "{:?}", r.summary);
    let t = time_of(&r, "Timeout1.timed_out").expect("timed out");
    assert!((t - 2.0).abs() < 0.11, "{t}");
    assert!(time_of(&r, "GoTo1.at_goal").is_none());
    let done = time_of(&r, "Wait1.done").expect("the fallback ran");
    assert!((done - t - 1.0).abs() < 0.11, "{done} after {t}");
    assert!(r.summary.path_length > 0.05, "the robot had moved");
    assert!(!r.summary.goal_reached);
}

#[test]
fn a_bad_duration_fails_with_timeout_failed() {
    let r = run("Timeout(-1)", 1);
    assert_eq!(r.summary.status, RunStatus::Failure);
    assert_eq!(
        r.summary.failure_event.as_deref(),
        Some("Timeout1.timeout_failed")
    );
    let note = r
        .trace
        .iter()
        .find(|e| e.event == "Timeout1.timeout_failed")
        .and_then(|e| e.note.clone())
        .unwrap_or_default();
    assert!(note.contains("duration"), "{note}");
}

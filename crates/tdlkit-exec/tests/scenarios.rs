//! The paper's two section-4 scenarios, run in full (Init, Bumper, Plan, GoTo, Detect,
//! Servo, the supervisor) over a fixed list of seeds: the success rate must stay above a
//! modest bar. A run counts when the task ends in `success` *and* the robot truly stands
//! within the goal tolerance (odometry alone can claim a goal it missed).

use std::path::PathBuf;

use tdlkit_exec::{run_builtin, AgentConfig, RunConfig, RunResult};
use tdlkit_ir::RunStatus;
use tdlkit_lang::{CompileOptions, Program};
use tdlkit_sim::{platform, World};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(task: &str, world: &str, platform_name: &str, seed: u64) -> RunResult {
    let program = Program::load(root().join("examples/paper.tdl"));
    assert!(!program.has_errors());
    let compiled = program
        .compile(Some(task), &CompileOptions::default())
        .unwrap();
    let world = World::load(root().join("python/tdlkit/data/worlds").join(world)).unwrap();
    let config = RunConfig {
        seed,
        goal: world.default_goal(),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform(platform_name).unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..RunConfig::default()
    };
    run_builtin(compiled, world, config).unwrap()
}

/// Runs every seed; returns the successes and a line per failure.
fn campaign(task: &str, world: &str, platform_name: &str, seeds: &[u64]) -> (usize, Vec<String>) {
    let mut ok = 0;
    let mut failures = Vec::new();
    for &seed in seeds {
        let r = run(task, world, platform_name, seed);
        if r.summary.status == RunStatus::Success && r.summary.goal_reached {
            ok += 1;
        } else {
            let note = r
                .trace
                .iter()
                .rev()
                .find(|e| Some(&e.event) == r.summary.failure_event.as_ref())
                .and_then(|e| e.note.clone());
            failures.push(format!(
                "seed {seed}: {} reached={} {:?} {note:?}",
                r.summary.status, r.summary.goal_reached, r.summary.failure_event
            ));
        }
    }
    (ok, failures)
}

#[test]
fn agent_reaches_the_goal_in_grasp_lab_on_the_labmate_for_most_seeds() {
    let seeds: Vec<u64> = (0..20).collect();
    let (ok, failures) = campaign("Agent", "grasp-lab.toml", "labmate", &seeds);
    assert!(
        ok * 100 >= 70 * seeds.len(),
        "{ok}/{} runs reached the goal; failures:\n{}",
        seeds.len(),
        failures.join("\n")
    );
}

#[test]
fn multiroom_goes_through_the_door_in_aalborg_on_the_robuter_for_most_seeds() {
    let seeds: Vec<u64> = (0..10).collect();
    let (ok, failures) = campaign("MultiRoom", "aalborg-d1.toml", "robuter", &seeds);
    assert!(
        ok * 100 >= 50 * seeds.len(),
        "{ok}/{} runs reached the hallway goal; failures:\n{}",
        seeds.len(),
        failures.join("\n")
    );
}

#[test]
fn a_goal_inside_an_obstacle_still_fails_with_goal_in_obstacle() {
    // The paper's series 2: a goal on an object must fail, never count as reached.
    let program = Program::load(root().join("examples/paper.tdl"));
    let compiled = program
        .compile(Some("Agent"), &CompileOptions::default())
        .unwrap();
    let world = World::load(root().join("python/tdlkit/data/worlds/grasp-lab.toml")).unwrap();
    // The middle of the mid-room obstacle.
    let goal = tdlkit_sim::Vec2::new(0.25, -1.2);
    let config = RunConfig {
        seed: 3,
        goal: Some(goal),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform("labmate").unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..RunConfig::default()
    };
    let r = run_builtin(compiled, world, config).unwrap();
    assert_eq!(r.summary.status, RunStatus::Failure, "{:?}", r.summary);
    assert_eq!(
        r.summary.failure_event.as_deref(),
        Some("GoTo1.goal_in_obstacle"),
        "{:?}",
        r.summary
    );
}

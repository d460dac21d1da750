//! What the executor's tests share: compiling a task into a supervisor as the CLI does
//! (`Program::compile_task`), so each test states only the form it wants.
#![allow(dead_code)]

use tdlkit_exec::Supervisor;
use tdlkit_lang::{CompileOptions, Diagnostic, Form, Program};

/// The task's supervisor: hybrid if asked, else the automatic choice.
pub fn supervise(
    p: &Program,
    task: Option<&str>,
    opts: &CompileOptions,
    hybrid: bool,
) -> Result<Supervisor, Vec<Diagnostic>> {
    let form = if hybrid { Form::Hybrid } else { Form::Auto };
    p.compile_task(task, opts, form).map(Supervisor::from_task)
}

/// The hybrid supervisor with `max_copies` slots per `::` (the run-time limit).
pub fn supervise_with_limit(
    p: &Program,
    task: Option<&str>,
    opts: &CompileOptions,
    max_copies: u32,
) -> Result<Supervisor, Vec<Diagnostic>> {
    let opts = CompileOptions {
        copies: max_copies.max(1),
        ..opts.clone()
    };
    p.compile_task(task, &opts, Form::Hybrid)
        .map(Supervisor::from_task)
}

/// A shipped world (`python/tdlkit/data/worlds/<name>`).
pub fn world(name: &str) -> tdlkit_sim::World {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../python/tdlkit/data/worlds")
        .join(name);
    tdlkit_sim::World::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A run of one robot (`self`) on `platform` at the world's start, to its default goal,
/// without samples (the setting most executor tests share).
pub fn one_robot(
    world: &tdlkit_sim::World,
    platform: &str,
    seed: u64,
    max_time: f64,
) -> tdlkit_exec::RunConfig {
    tdlkit_exec::RunConfig {
        seed,
        max_time,
        goal: world.default_goal(),
        agents: vec![tdlkit_exec::AgentConfig {
            name: "self".into(),
            platform: tdlkit_sim::platform(platform).unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..tdlkit_exec::RunConfig::default()
    }
}

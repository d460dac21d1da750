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

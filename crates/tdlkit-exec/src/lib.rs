//! # tdlkit-exec: running a task's supervisor on robots
//!
//! The stage after the automaton: `source → AST → automaton → executor → world`. A
//! [`Supervisor`] walks the compiled automaton; an [`Executor`] ticks it against the
//! behaviours of `tdlkit-sim` on simulated robots, following SPEC §4, and records a trace
//! whose every event name is an event of the compiled automaton.
//!
//! *Conformance:* the trace minus its `unexpected` entries, with ε-moves in between, is a
//! path of the automaton, and the final status is the status of the state it ends in (tests
//! replay traces to check this).
#![deny(missing_docs)]

pub mod args;
mod run;
mod supervisor;

pub use run::{
    run_builtin, AgentConfig, Executor, Factory, Kind, RunConfig, RunResult, Sample, StartError,
    Summary, TraceEntry,
};
pub use supervisor::{Refusal, Supervisor};

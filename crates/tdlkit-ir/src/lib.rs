//! # tdlkit-ir: the compiled task
//!
//! The one value that crosses every seam after the compiler:
//!
//! ```text
//! source ─tdlkit-lang─▶ CompiledTask ─tdlkit-exec─▶ robot (simulated or real)
//!                            └──────tdlkit-verify─▶ report
//! ```
//!
//! It depends only on the automata engine. The compiler (`tdlkit-lang`) produces it; the
//! executor, the verifier, the binding and Python consume it and nothing else of the front
//! end. Everything in it is typed (arguments, slot paths, statuses, failure causes) and
//! serialises losslessly to JSON.
#![deny(missing_docs)]

pub mod hybrid;
pub mod span;
pub mod status;
pub mod task;
pub mod vocabulary;

pub use hybrid::{Hybrid, HybridNode, Part};
pub use span::{FileId, Span};
pub use status::RunStatus;
pub use task::{
    describe_active, quote, Active, Arg, Compiled, Instance, Move, ProcessEvent, ProcessModel,
    Provenance,
};
pub mod json;

pub use json::{from_json, to_json, IrError};

use tdlkit_automata::Alphabet;

/// A compiled task in one of its two forms. Both have the same instances, event names and
/// event ids for the same task and options; they run the same traces.
#[derive(Clone, Debug)]
pub enum CompiledTask {
    /// One automaton, the task's supervisory controller.
    Monolithic(Compiled),
    /// Explicit parts under operator nodes, interpreted on the fly.
    Hybrid(Hybrid),
}

impl CompiledTask {
    /// The task's name.
    pub fn task(&self) -> &str {
        match self {
            CompiledTask::Monolithic(c) => &c.task,
            CompiledTask::Hybrid(h) => &h.task,
        }
    }

    /// Every instance, in order of creation.
    pub fn instances(&self) -> &[Instance] {
        match self {
            CompiledTask::Monolithic(c) => &c.instances,
            CompiledTask::Hybrid(h) => &h.instances,
        }
    }

    /// The process models.
    pub fn processes(&self) -> &[ProcessModel] {
        match self {
            CompiledTask::Monolithic(c) => &c.processes,
            CompiledTask::Hybrid(h) => &h.processes,
        }
    }

    /// The process model of `instance`.
    pub fn process(&self, instance: &Instance) -> Option<&ProcessModel> {
        task::process_of(self.processes(), instance)
    }

    /// The source files the instances point into.
    pub fn files(&self) -> &[String] {
        match self {
            CompiledTask::Monolithic(c) => &c.files,
            CompiledTask::Hybrid(h) => &h.files,
        }
    }

    /// The task's alphabet (the ids every event name has in either form).
    pub fn alphabet(&self) -> &Alphabet {
        match self {
            CompiledTask::Monolithic(c) => c.automaton.alphabet(),
            CompiledTask::Hybrid(h) => &h.alphabet,
        }
    }

    /// Whether the task is in hybrid form.
    pub fn is_hybrid(&self) -> bool {
        matches!(self, CompiledTask::Hybrid(_))
    }

    /// The JSON form (see [`json`]).
    pub fn to_json(&self) -> String {
        json::to_json(self)
    }
}

//! How a run ended: the final status of the task's supervisor (SPEC §1, §4), or why the
//! run stopped before one.

use serde::{Deserialize, Serialize};
use tdlkit_automata::Status;

/// How a run ended (`summary.json`'s `status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// The supervisor reached a successful final state.
    Success,
    /// It reached an unsuccessful final state, or a behaviour failed where the task has no
    /// failure exit (strict mode: an unexpected event).
    Failure,
    /// A `::` needed more live copies than its bound.
    Bound,
    /// The time limit came first.
    Timeout,
    /// A signal (Ctrl-C, SIGTERM) stopped it.
    Interrupted,
    /// The run could not start.
    Error,
}

impl RunStatus {
    /// The lowercase name (`summary.json`, exit codes, the CLI).
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Success => "success",
            RunStatus::Failure => "failure",
            RunStatus::Bound => "bound",
            RunStatus::Timeout => "timeout",
            RunStatus::Interrupted => "interrupted",
            RunStatus::Error => "error",
        }
    }
}

impl From<Status> for RunStatus {
    fn from(s: Status) -> RunStatus {
        match s {
            Status::Success => RunStatus::Success,
            Status::Failure => RunStatus::Failure,
            Status::Bound => RunStatus::Bound,
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

//! The monolithic compiled task and the tables every form shares: instances with typed
//! arguments and slot paths, the process models, per-state provenance.
//!
//! # Invariants
//! - `Instance::states` are the local state names of its process
//!   (`ProcessModel::states` of the process of the same name), and [`Active::state`] indexes
//!   them;
//! - `Instance::events` are ids of the task's alphabet (the automaton's, or
//!   [`crate::Hybrid::alphabet`]), sorted;
//! - `Compiled::provenance`, when present, has one entry per automaton state;
//! - `Compiled::processes` holds every process some instance instantiates, once, by name.

use serde::{Deserialize, Serialize};
use tdlkit_automata::{Automaton, Scope, StateId, Status};

use crate::span::{FileId, Span};

/// A leaf argument after the compiler has read it (SPEC §3): a value, or a name the
/// executor resolves when the instance starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Arg {
    /// A number literal.
    Number(f64),
    /// A point literal `(x, y)`.
    Point([f64; 2]),
    /// A pose literal `(x, y, θ)`.
    Pose([f64; 3]),
    /// A string literal's value (escapes already read: `"door\"7"` is `door"7`).
    Text(String),
    /// An identifier: a variable bound by an enclosing binder (`R<v>`), a run parameter,
    /// a named place of the world, or else the name itself as text (`Follow(agent_A)`).
    /// Also a literal the compiler cannot represent as a value (a tuple of another arity,
    /// a number beyond `f64`), kept in source form and resolved like a name.
    Name(String),
}

impl Arg {
    /// The argument in TDL source form (`3`, `(1, 2.5)`, `"door\"7"`, `goal`).
    pub fn to_source(&self) -> String {
        match self {
            Arg::Number(x) => format!("{x}"),
            Arg::Point([x, y]) => format!("({x}, {y})"),
            Arg::Pose([x, y, t]) => format!("({x}, {y}, {t})"),
            Arg::Text(s) => quote(s),
            Arg::Name(n) => n.clone(),
        }
    }

    /// The identifier, if the argument is one (what a run parameter may name).
    pub fn name(&self) -> Option<&str> {
        match self {
            Arg::Name(n) if n.chars().all(|c| c.is_alphanumeric() || c == '_') => Some(n),
            _ => None,
        }
    }
}

/// `s` as a TDL string literal (the escapes the lexer reads: `\"`, `\\`, `\n`, `\t`).
pub fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One instance of an elementary process in the compiled task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// The instance name, e.g. `GoTo1` or `GoTo1[2]`.
    pub name: String,
    /// The process it instantiates (a name of [`Compiled::processes`]).
    pub process: String,
    /// The agent it runs on.
    pub agent: String,
    /// The `::` slots it belongs to, outermost first (`GoTo1[2][1]`: `[2, 1]`); empty
    /// outside any `::`.
    pub slots: Vec<u32>,
    /// The file of the leaf (an index into the task's `files`).
    pub file: FileId,
    /// The leaf's span in that file.
    pub span: Span,
    /// The leaf's line in that file (1-based), so a task shipped without its source still
    /// points at it.
    pub line: u32,
    /// The leaf's column (1-based, in characters).
    pub column: u32,
    /// The leaf's arguments (task parameters substituted).
    pub args: Vec<Arg>,
    /// The variables it binds (`<v>`).
    pub binds: Vec<String>,
    /// The local state names of the process, indexed by [`Active::state`].
    pub states: Vec<String>,
    /// The instance's alphabet: the ids of its events in the task's alphabet, sorted. A
    /// state's live alphabet is the union of those of its live instances (SPEC §2).
    pub events: Vec<u32>,
}

impl Instance {
    /// The innermost `::` slot it belongs to, if any.
    pub fn copy(&self) -> Option<u32> {
        self.slots.last().copied()
    }

    /// The name without its slots (`GoTo1[2]` → `GoTo1`): the leaf it was copied from.
    pub fn base_name(&self) -> &str {
        let suffix: usize = self.slots.iter().map(|s| s.to_string().len() + 2).sum();
        &self.name[..self.name.len().saturating_sub(suffix)]
    }
}

/// An instance that is live in a compiled state, and its local state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Active {
    /// Index into the task's instances.
    pub instance: u32,
    /// The instance's local state (index into [`Instance::states`]).
    pub state: u32,
}

/// An event a process declares.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProcessEvent {
    /// Its name inside the process (`at_goal`).
    pub name: String,
    /// Issued by the supervisor (`true`) or reported by the behaviour.
    pub controllable: bool,
    /// Local (renamed per instance), shared (per agent) or global.
    pub scope: Scope,
}

impl ProcessEvent {
    /// The event's name in the compiled task, for `instance` (SPEC §1, event scope):
    /// `GoTo1.at_goal`, `A.obst`, `obst`.
    pub fn compiled_name(&self, instance: &Instance) -> String {
        match self.scope {
            Scope::Local => format!("{}.{}", instance.name, self.name),
            Scope::Shared => format!("{}.{}", instance.agent, self.name),
            Scope::Global => self.name.clone(),
        }
    }
}

/// An elementary process's generator (SPEC §1) as the executor needs it: which reports
/// move an instance where, and which of them are failures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProcessModel {
    /// The process name.
    pub name: String,
    /// Local state names.
    pub states: Vec<String>,
    /// The initial state (absent only in erroneous processes, which never compile).
    pub initial: Option<u32>,
    /// The status of each local state (`None` for a non-final state).
    pub status: Vec<Option<Status>>,
    /// The declared events.
    pub events: Vec<ProcessEvent>,
    /// Transitions `(from, event index or None for ε, to)`.
    pub transitions: Vec<(u32, Option<u32>, u32)>,
}

/// A labelled move of a process: from a local state, by an event, to a target of a status.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Move {
    /// The local state it leaves.
    pub from: u32,
    /// The event's name inside the process.
    pub label: String,
    /// The status of the local target (`None`: the instance keeps running).
    pub status: Option<Status>,
}

impl ProcessModel {
    /// Every labelled move, in declaration order.
    pub fn moves(&self) -> Vec<Move> {
        self.transitions
            .iter()
            .filter_map(|&(s, e, t)| {
                Some(Move {
                    from: s,
                    label: self.events[e? as usize].name.clone(),
                    status: self.status[t as usize],
                })
            })
            .collect()
    }

    /// `(local state, label)` of every uncontrollable move into a failure state: the
    /// reports with which a behaviour fails.
    pub fn failure_labels(&self) -> Vec<(u32, String)> {
        self.transitions
            .iter()
            .filter_map(|&(s, e, t)| {
                let ev = &self.events[e? as usize];
                (self.status[t as usize] == Some(Status::Failure) && !ev.controllable)
                    .then(|| (s, ev.name.clone()))
            })
            .collect()
    }

    /// The names of the uncontrollable events (what a behaviour may report).
    pub fn uncontrollable_labels(&self) -> Vec<String> {
        self.events
            .iter()
            .filter(|e| !e.controllable)
            .map(|e| e.name.clone())
            .collect()
    }
}

/// Per-state lists of live instances.
pub type Provenance = Vec<Box<[Active]>>;

/// A task compiled into one automaton: its supervisory controller.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The task's name.
    pub task: String,
    /// The supervisor automaton.
    pub automaton: Automaton,
    /// Every instance, in order of creation.
    pub instances: Vec<Instance>,
    /// The process of every instance, once each, in order of first use.
    pub processes: Vec<ProcessModel>,
    /// The source files the instances' [`Instance::file`] index.
    pub files: Vec<String>,
    /// Per state, the live instances (`None` after minimisation, which merges states).
    pub provenance: Option<Provenance>,
}

impl Compiled {
    /// The instances live in state `s` with their local states (an instance is live from
    /// the moment its leaf is entered until it reaches a final state or is interrupted).
    /// `None` if the automaton was minimised or `s` is out of range.
    pub fn active(&self, s: StateId) -> Option<&[Active]> {
        self.provenance.as_ref()?.get(s.index()).map(|b| &b[..])
    }

    /// Whether per-state provenance is available (not after minimisation).
    pub fn has_provenance(&self) -> bool {
        self.provenance.is_some()
    }

    /// The process model of `instance`.
    pub fn process(&self, instance: &Instance) -> Option<&ProcessModel> {
        process_of(&self.processes, instance)
    }

    /// A readable name for state `s`: `GoTo1:moving, Detect1:watching`, or its status.
    pub fn describe_state(&self, s: StateId) -> String {
        if let Some(st) = self.automaton.status(s) {
            return st.as_str().to_owned();
        }
        match self.active(s) {
            Some(a) if !a.is_empty() => describe_active(&self.instances, a),
            Some(_) => "-".to_owned(),
            None => format!("s{}", s.0),
        }
    }
}

/// The process model named by `instance.process`.
pub(crate) fn process_of<'a>(
    processes: &'a [ProcessModel],
    instance: &Instance,
) -> Option<&'a ProcessModel> {
    processes.iter().find(|p| p.name == instance.process)
}

/// `GoTo1:moving, Detect1:watching`: the live instances and their local states.
pub fn describe_active(instances: &[Instance], active: &[Active]) -> String {
    let mut out = String::new();
    for (k, x) in active.iter().enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        let i = &instances[x.instance as usize];
        out.push_str(&i.name);
        out.push(':');
        out.push_str(&i.states[x.state as usize]);
    }
    out
}

//! Properties: `property Name = …;` declarations resolved against the program's processes.
//!
//! This module owns the resolved form, `AST → **PropertyDef**`, consumed by `tdlkit-verify`
//! (checking) and its synthesis. The program's checker produces it (`program/properties.rs`,
//! names resolved with spans and codes `E0021`–`E0024`), so data flows one way: `program`
//! uses this module, never the reverse. What an atom matches in a compiled task (which
//! instances, which events) is decided by the verifier, since instance names exist only
//! after compilation.
//!
//! | form | meaning |
//! |---|---|
//! | `never F` | no reachable state satisfies the state formula `F` (or: no event of set `F` ever happens) |
//! | `always F` | every reachable state satisfies `F` (`never !F`) |
//! | `never E after F` | once an event of `F` happened, no event of `E` happens |
//! | `never E before F` | no event of `E` happens until an event of `F` happened |
//! | `always E -> G` | after every `E`, the goal `G` (events, `terminate`, `success`) stays reachable and is reached before the task ends |
//! | `eventually G unless U` | until an event of `U` happens (`failure`: any elementary failure), `G` stays reachable |

use tdlkit_automata::Status;

use crate::ast::Order;
use crate::span::{FileId, Span};

/// Who an atom's member belongs to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Owner {
    /// Every instance of a process (on one agent if subscripted: `GoTo_A`).
    Process {
        /// The process name.
        process: String,
        /// The agent subscript, if written.
        agent: Option<String>,
    },
    /// One instance (`GoTo1`: every copy of that leaf; `GoTo1[2]`: one copy).
    Instance {
        /// The instance name as written, slots included.
        name: String,
        /// Its process.
        process: String,
    },
    /// An agent, for shared events: `A.obst`, `self.obst`.
    Agent(String),
}

/// An event atom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EventAtomKind {
    /// `obst`: every event with this label.
    Label(String),
    /// `GoTo.start`, `GoTo1.at_goal`, `A.obst`.
    Member {
        /// The owner.
        owner: Owner,
        /// The event label.
        label: String,
    },
    /// `failure` in an event position: every event that takes an instance into one of its
    /// failure states.
    AnyFailure,
}

/// An event atom with where it was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EventAtom {
    /// What it matches.
    pub kind: EventAtomKind,
    /// Where it was written.
    pub span: Span,
    /// As written (canonical).
    pub text: String,
}

/// A goal of a response or `eventually`: events, and the keywords.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Goal {
    /// Events that satisfy it.
    pub events: Vec<EventAtom>,
    /// `success`: reaching a successful final state satisfies it.
    pub success: bool,
    /// `terminate`: reaching any final state satisfies it.
    pub terminate: bool,
}

/// A state atom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateAtom {
    /// The owner (a process or instance) is live, optionally in local state `state`.
    Live {
        /// A process or instance owner.
        owner: Owner,
        /// The local state, if written (`GoTo.moving`).
        state: Option<String>,
    },
    /// The task is in a final state of this status (`success`, `failure`, `bound`).
    Status(Status),
}

/// A boolean formula over state atoms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateFormula {
    /// An atom, with its span and text.
    Atom(StateAtom, Span, String),
    /// Negation.
    Not(Box<StateFormula>),
    /// Conjunction.
    And(Vec<StateFormula>),
    /// Disjunction.
    Or(Vec<StateFormula>),
}

/// What a property states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PropertyKind {
    /// `never F` / `always !F`: no reachable state satisfies `F`.
    NeverState(StateFormula),
    /// `never E`, `never E after F`, `never E before F`.
    NeverEvent {
        /// The forbidden events.
        events: Vec<EventAtom>,
        /// The period: after / before the events of `F`; `None` for always.
        order: Option<(Order, Vec<EventAtom>)>,
    },
    /// `always E -> G`.
    Response {
        /// The trigger events.
        trigger: Vec<EventAtom>,
        /// The goal.
        goal: Goal,
    },
    /// `eventually G unless U`.
    Eventually {
        /// The goal.
        goal: Goal,
        /// The excusing events.
        unless: Vec<EventAtom>,
    },
}

/// A checked property.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PropertyDef {
    /// Its name.
    pub name: String,
    /// The file it is declared in.
    pub file: FileId,
    /// The span of its name.
    pub span: Span,
    /// The whole declaration.
    pub decl_span: Span,
    /// What it states.
    pub kind: PropertyKind,
}

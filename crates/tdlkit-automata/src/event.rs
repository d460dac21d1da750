//! Events and alphabets: the interned vocabulary of a generator.
//!
//! An [`Alphabet`] owns the events of one automaton. Each event is identified by a dense
//! [`EventId`] and carries its metadata ([`EventInfo`]): the DES attribute `controllable`
//! and, for events that come from a TDL task, where the event was born (`label`, `process`,
//! `instance`, `copy`, `agent`, `scope`).
//!
//! Invariants: names are unique within an alphabet; ids are `0..len()`; [`EventId::EPSILON`]
//! is never stored in an alphabet (ε is a label, not an event).

use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

use crate::error::{Error, ErrorKind};

/// A dense event index into an [`Alphabet`], or the distinguished [`EventId::EPSILON`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(transparent)]
pub struct EventId(pub u32);

impl EventId {
    /// The silent label ε. It sorts after every real event.
    pub const EPSILON: EventId = EventId(u32::MAX);
    /// The largest number of events an alphabet may hold.
    pub const LIMIT: usize = (u32::MAX - 1) as usize;

    /// The id as an index into the alphabet.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// Whether this is ε.
    #[inline]
    pub fn is_epsilon(self) -> bool {
        self == Self::EPSILON
    }
}

/// Where a TDL event is visible (SPEC §1, *decision, event scope*).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scope {
    /// Renamed per instance: never synchronises by accident.
    #[default]
    Local,
    /// Shared by the processes of one agent.
    Shared,
    /// Shared across agents.
    Global,
}

impl Scope {
    /// The lowercase name used in JSON and DOT.
    pub fn as_str(self) -> &'static str {
        match self {
            Scope::Local => "local",
            Scope::Shared => "shared",
            Scope::Global => "global",
        }
    }
}

/// The metadata of one event.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct EventInfo {
    /// The unique name (e.g. `A.obst` or `GoTo#1.succ`).
    pub name: String,
    /// Issued by the supervisor (`true`) or reported by a behaviour or the world (`false`).
    #[serde(default)]
    pub controllable: bool,
    /// The event's name inside its process declaration, before renaming.
    #[serde(default)]
    pub label: Option<String>,
    /// The process that declares the event.
    #[serde(default)]
    pub process: Option<String>,
    /// The instance (leaf of the parse tree) the event was renamed for.
    #[serde(default)]
    pub instance: Option<String>,
    /// The slot of a `::` copy, if the event belongs to one.
    #[serde(default)]
    pub copy: Option<u32>,
    /// The agent the event is scoped to.
    #[serde(default)]
    pub agent: Option<String>,
    /// Visibility of the event.
    #[serde(default)]
    pub scope: Scope,
}

impl EventInfo {
    /// An uncontrollable event with only a name.
    pub fn new(name: impl Into<String>) -> Self {
        EventInfo {
            name: name.into(),
            ..Default::default()
        }
    }

    /// The same event, controllable or not.
    pub fn with_controllable(mut self, controllable: bool) -> Self {
        self.controllable = controllable;
        self
    }
}

/// An interned set of events with metadata.
///
/// # Complexity
/// Lookup by name is `O(|name|)` expected (FxHash); by id `O(1)`.
#[derive(Clone, Debug, Default)]
pub struct Alphabet {
    events: Vec<EventInfo>,
    by_name: FxHashMap<String, EventId>,
}

impl PartialEq for Alphabet {
    fn eq(&self, other: &Self) -> bool {
        self.events == other.events
    }
}

impl Alphabet {
    /// An empty alphabet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Interns `info`. Inserting a name that exists with identical metadata returns the
    /// existing id.
    ///
    /// # Errors
    /// A name that exists with different metadata is an [`ErrorKind::EventConflict`]; an
    /// empty name is [`ErrorKind::InvalidEvent`].
    pub fn insert(&mut self, info: EventInfo) -> Result<EventId, Error> {
        if info.name.is_empty() {
            return Err(Error::new(ErrorKind::InvalidEvent {
                name: info.name,
                reason: "empty name",
            }));
        }
        if let Some(&id) = self.by_name.get(&info.name) {
            if self.events[id.index()] == info {
                return Ok(id);
            }
            return Err(Error::new(ErrorKind::EventConflict { name: info.name }));
        }
        if self.events.len() >= EventId::LIMIT {
            return Err(Error::new(ErrorKind::TooManyEvents));
        }
        let id = EventId(self.events.len() as u32);
        self.by_name.insert(info.name.clone(), id);
        self.events.push(info);
        Ok(id)
    }

    /// Interns an event by name only (uncontrollable, no TDL metadata), or returns the id of
    /// the existing event of that name whatever its metadata.
    pub fn intern(&mut self, name: &str) -> EventId {
        if let Some(&id) = self.by_name.get(name) {
            return id;
        }
        let id = EventId(self.events.len() as u32);
        self.by_name.insert(name.to_owned(), id);
        self.events.push(EventInfo::new(name));
        id
    }

    /// Merges `info` by name: an existing event keeps its metadata unless the
    /// controllability disagrees, which is an error (a product cannot decide who issues it).
    pub(crate) fn merge(&mut self, info: &EventInfo) -> Result<EventId, Error> {
        if let Some(&id) = self.by_name.get(&info.name) {
            if self.events[id.index()].controllable != info.controllable {
                return Err(Error::new(ErrorKind::EventConflict {
                    name: info.name.clone(),
                }));
            }
            return Ok(id);
        }
        self.insert(info.clone())
    }

    /// The number of events.
    pub fn len(&self) -> usize {
        self.events.len()
    }

    /// Whether there are no events.
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    /// The id of the event named `name`.
    pub fn id(&self, name: &str) -> Option<EventId> {
        self.by_name.get(name).copied()
    }

    /// The metadata of `id`.
    ///
    /// # Panics
    /// If `id` is ε or out of range.
    pub fn info(&self, id: EventId) -> &EventInfo {
        &self.events[id.index()]
    }

    /// Mutable metadata of `id` (the name must not change).
    pub(crate) fn info_mut(&mut self, id: EventId) -> &mut EventInfo {
        &mut self.events[id.index()]
    }

    /// The name of `id`, `ε` for [`EventId::EPSILON`].
    pub fn name(&self, id: EventId) -> &str {
        if id.is_epsilon() {
            "ε"
        } else {
            &self.events[id.index()].name
        }
    }

    /// Whether `id` is controllable (ε is not).
    #[inline]
    pub fn is_controllable(&self, id: EventId) -> bool {
        !id.is_epsilon() && self.events[id.index()].controllable
    }

    /// All events in id order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (EventId, &EventInfo)> + '_ {
        self.events
            .iter()
            .enumerate()
            .map(|(i, e)| (EventId(i as u32), e))
    }

    /// Sets the controllability of an event.
    pub fn set_controllable(&mut self, id: EventId, controllable: bool) {
        self.events[id.index()].controllable = controllable;
    }
}

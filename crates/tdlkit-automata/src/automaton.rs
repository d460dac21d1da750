//! The generator type: states, one initial state, an alphabet, a transition relation in CSR
//! form, and per-state flags (marked, and the TDL statuses success / failure / bound).
//!
//! Layout: transitions are one `Vec<Edge>` (8 bytes each) sorted by (source, event, target)
//! and addressed by `offsets[s]..offsets[s + 1]`; plus one flag byte and one `u32` offset per
//! state. An [`Automaton`] is immutable; build one with [`AutomatonBuilder`] or an operation.
//!
//! Invariants: every target `< num_states`; every event is ε or `< alphabet.len()`; rows
//! are sorted and free of duplicates; `initial` is `None` only when there are no states to
//! speak of (the empty generator, e.g. an empty supervisor).

use crate::error::{Error, ErrorKind};
use crate::event::{Alphabet, EventId};

/// A dense state index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(transparent)]
pub struct StateId(pub u32);

impl StateId {
    /// The largest number of states an automaton may hold.
    pub const LIMIT: usize = u32::MAX as usize;

    /// The id as an index.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The final status of a TDL state (SPEC §1, §2): at most one per state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// A successful final state (`Fs`).
    Success,
    /// An unsuccessful final state (`Fu`).
    Failure,
    /// The distinguished bound state of a bounded `::`.
    Bound,
}

impl Status {
    /// The status of components that terminate in one step (SPEC §2): `bound` if either is,
    /// else `success` iff both succeeded.
    pub fn joint(self, other: Status) -> Status {
        match (self, other) {
            (Status::Bound, _) | (_, Status::Bound) => Status::Bound,
            (Status::Success, Status::Success) => Status::Success,
            _ => Status::Failure,
        }
    }

    /// The lowercase name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Bound => "bound",
        }
    }
}

/// Per-state flag bits.
pub(crate) mod flag {
    pub const MARKED: u8 = 1;
    pub const SUCCESS: u8 = 2;
    pub const FAILURE: u8 = 4;
    pub const BOUND: u8 = 8;
    pub const STATUS: u8 = SUCCESS | FAILURE | BOUND;
    /// Internal to `product::explore` callers: the state was not expanded (its successors
    /// were not explored). Never set in an automaton handed out of the crate.
    pub const PRUNED: u8 = 128;
}

pub(crate) fn status_flag(status: Option<Status>) -> u8 {
    match status {
        None => 0,
        Some(Status::Success) => flag::SUCCESS,
        Some(Status::Failure) => flag::FAILURE,
        Some(Status::Bound) => flag::BOUND,
    }
}

pub(crate) fn flag_status(flags: u8) -> Option<Status> {
    if flags & flag::SUCCESS != 0 {
        Some(Status::Success)
    } else if flags & flag::FAILURE != 0 {
        Some(Status::Failure)
    } else if flags & flag::BOUND != 0 {
        Some(Status::Bound)
    } else {
        None
    }
}

/// One outgoing transition: event and target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(C)]
pub struct Edge {
    /// The event (or ε).
    pub event: EventId,
    /// The target state.
    pub target: StateId,
}

/// A finite-state generator `(Q, Σ, δ, q0, Qm)` with TDL statuses.
#[derive(Clone, Debug, PartialEq)]
pub struct Automaton {
    pub(crate) alphabet: Alphabet,
    pub(crate) initial: Option<StateId>,
    pub(crate) offsets: Vec<u32>,
    pub(crate) edges: Vec<Edge>,
    pub(crate) flags: Vec<u8>,
    pub(crate) state_names: Option<Vec<String>>,
}

impl Automaton {
    /// The empty generator over `alphabet`: no states, empty languages.
    pub fn empty(alphabet: Alphabet) -> Self {
        Automaton {
            alphabet,
            initial: None,
            offsets: vec![0],
            edges: Vec::new(),
            flags: Vec::new(),
            state_names: None,
        }
    }

    /// The number of states.
    #[inline]
    pub fn num_states(&self) -> usize {
        self.flags.len()
    }

    /// The number of transitions (ε included).
    #[inline]
    pub fn num_transitions(&self) -> usize {
        self.edges.len()
    }

    /// The initial state, `None` for the empty generator.
    #[inline]
    pub fn initial(&self) -> Option<StateId> {
        self.initial
    }

    /// The alphabet.
    #[inline]
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// Outgoing transitions of `s`, sorted by (event, target).
    #[inline]
    pub fn edges(&self, s: StateId) -> &[Edge] {
        let i = s.index();
        &self.edges[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Outgoing transitions of `s` as `(event, target)` pairs.
    pub fn transitions_from(&self, s: StateId) -> impl Iterator<Item = (EventId, StateId)> + '_ {
        self.edges(s).iter().map(|e| (e.event, e.target))
    }

    /// Targets of `s` under `event` (binary search in the sorted row).
    #[inline]
    pub fn successors(&self, s: StateId, event: EventId) -> &[Edge] {
        let row = self.edges(s);
        let lo = row.partition_point(|e| e.event < event);
        let hi = lo + row[lo..].partition_point(|e| e.event == event);
        &row[lo..hi]
    }

    /// Every transition as `(source, event, target)`, sorted.
    pub fn transitions(&self) -> impl Iterator<Item = (StateId, EventId, StateId)> + '_ {
        (0..self.num_states()).flat_map(move |s| {
            let s = StateId(s as u32);
            self.edges(s).iter().map(move |e| (s, e.event, e.target))
        })
    }

    /// Whether `s` is marked.
    #[inline]
    pub fn is_marked(&self, s: StateId) -> bool {
        self.flags[s.index()] & flag::MARKED != 0
    }

    /// The TDL status of `s`.
    #[inline]
    pub fn status(&self, s: StateId) -> Option<Status> {
        flag_status(self.flags[s.index()])
    }

    /// Marked states in increasing order.
    pub fn marked_states(&self) -> Vec<StateId> {
        self.states_with(flag::MARKED)
    }

    /// States with status `status`, in increasing order.
    pub fn states_with_status(&self, status: Status) -> Vec<StateId> {
        self.states_with(status_flag(Some(status)))
    }

    fn states_with(&self, bit: u8) -> Vec<StateId> {
        (0..self.num_states())
            .filter(|&s| self.flags[s] & bit != 0)
            .map(|s| StateId(s as u32))
            .collect()
    }

    /// Optional state names (from `.gen` files or the TDL compiler).
    pub fn state_name(&self, s: StateId) -> Option<&str> {
        self.state_names.as_ref().map(|n| n[s.index()].as_str())
    }

    /// Whether some state has an ε-transition.
    pub fn has_epsilon(&self) -> bool {
        // ε sorts last in each row, so it is enough to look at row ends.
        (0..self.num_states()).any(|s| {
            self.edges(StateId(s as u32))
                .last()
                .is_some_and(|e| e.event.is_epsilon())
        })
    }

    /// Whether the generator is deterministic: no ε and at most one target per (state, event).
    pub fn is_deterministic(&self) -> bool {
        (0..self.num_states()).all(|s| {
            let row = self.edges(StateId(s as u32));
            row.iter().all(|e| !e.event.is_epsilon())
                && row.windows(2).all(|w| w[0].event != w[1].event)
        })
    }

    /// The events that appear on some transition (ε excluded), as a sorted list.
    pub fn used_events(&self) -> Vec<EventId> {
        let mut seen = vec![false; self.alphabet.len()];
        for e in &self.edges {
            if !e.event.is_epsilon() {
                seen[e.event.index()] = true;
            }
        }
        (0..seen.len())
            .filter(|&i| seen[i])
            .map(|i| EventId(i as u32))
            .collect()
    }

    /// The reverse transition relation, built on demand.
    ///
    /// # Complexity
    /// `O(n + m)` time and memory (`n` states, `m` transitions).
    pub fn reverse(&self) -> Reverse {
        let n = self.num_states();
        let mut counts = vec![0u32; n + 1];
        for e in &self.edges {
            counts[e.target.index() + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut edges = vec![
            Edge {
                event: EventId(0),
                target: StateId(0)
            };
            self.edges.len()
        ];
        for s in 0..n {
            for e in self.edges(StateId(s as u32)) {
                let slot = &mut fill[e.target.index()];
                edges[*slot as usize] = Edge {
                    event: e.event,
                    target: StateId(s as u32),
                };
                *slot += 1;
            }
        }
        Reverse {
            offsets: counts,
            edges,
        }
    }

    /// The same automaton over a different alphabet (event ids must remain valid).
    pub(crate) fn with_alphabet(mut self, alphabet: Alphabet) -> Self {
        debug_assert!(alphabet.len() >= self.alphabet.len());
        self.alphabet = alphabet;
        self
    }

    /// Mutable access to the alphabet's metadata (names must not change).
    pub fn set_controllable(&mut self, event: EventId, controllable: bool) {
        self.alphabet.set_controllable(event, controllable);
    }

    /// Replaces an event's TDL metadata; the name is kept.
    pub fn set_event_info(&mut self, event: EventId, info: crate::EventInfo) {
        let slot = self.alphabet.info_mut(event);
        let name = std::mem::take(&mut slot.name);
        *slot = crate::EventInfo { name, ..info };
    }

    pub(crate) fn raw_flags(&self) -> &[u8] {
        &self.flags
    }
}

/// Incoming transitions by target: `edges(t)` lists `(event, source)`.
#[derive(Clone, Debug)]
pub struct Reverse {
    offsets: Vec<u32>,
    edges: Vec<Edge>,
}

impl Reverse {
    /// Incoming transitions of `t`; each [`Edge::target`] is the *source*.
    #[inline]
    pub fn edges(&self, t: StateId) -> &[Edge] {
        let i = t.index();
        &self.edges[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
}

/// Builds an [`Automaton`] from states and transitions added in any order.
///
/// # Example
/// ```
/// use tdlkit_automata::{Alphabet, AutomatonBuilder, EventInfo, Status};
/// let mut alphabet = Alphabet::new();
/// let go = alphabet.insert(EventInfo::new("go").with_controllable(true)).unwrap();
/// let mut b = AutomatonBuilder::new(alphabet);
/// let (idle, done) = (b.add_state(), b.add_state());
/// b.set_initial(idle);
/// b.add_transition(idle, go, done);
/// b.set_status(done, Status::Success);
/// let a = b.build().unwrap();
/// assert_eq!((a.num_states(), a.num_transitions()), (2, 1));
/// assert!(a.is_marked(done));
/// ```
#[derive(Clone, Debug)]
pub struct AutomatonBuilder {
    alphabet: Alphabet,
    initial: Option<StateId>,
    flags: Vec<u8>,
    marked_explicit: Vec<bool>,
    any_marked_explicit: bool,
    triples: Vec<(u32, Edge)>,
    state_names: Option<Vec<String>>,
}

impl AutomatonBuilder {
    /// A builder over `alphabet` with no states.
    pub fn new(alphabet: Alphabet) -> Self {
        AutomatonBuilder {
            alphabet,
            initial: None,
            flags: Vec::new(),
            marked_explicit: Vec::new(),
            any_marked_explicit: false,
            triples: Vec::new(),
            state_names: None,
        }
    }

    /// The alphabet, to intern more events while building.
    pub fn alphabet_mut(&mut self) -> &mut Alphabet {
        &mut self.alphabet
    }

    /// The alphabet.
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// Adds a state and returns its id.
    pub fn add_state(&mut self) -> StateId {
        let id = StateId(self.flags.len() as u32);
        self.flags.push(0);
        self.marked_explicit.push(false);
        if let Some(names) = &mut self.state_names {
            names.push(format!("s{}", id.0));
        }
        id
    }

    /// Adds `n` states; returns the first id.
    pub fn add_states(&mut self, n: usize) -> StateId {
        let first = StateId(self.flags.len() as u32);
        for _ in 0..n {
            self.add_state();
        }
        first
    }

    /// The number of states so far.
    pub fn num_states(&self) -> usize {
        self.flags.len()
    }

    /// Names a state (used by `.gen` and DOT output).
    pub fn set_state_name(&mut self, s: StateId, name: impl Into<String>) {
        let n = self.flags.len();
        let names = self
            .state_names
            .get_or_insert_with(|| (0..n).map(|i| format!("s{i}")).collect());
        names[s.index()] = name.into();
    }

    /// Sets the initial state.
    pub fn set_initial(&mut self, s: StateId) {
        self.initial = Some(s);
    }

    /// Adds a transition; [`EventId::EPSILON`] makes an ε-transition. Duplicates are merged.
    pub fn add_transition(&mut self, from: StateId, event: EventId, to: StateId) {
        self.triples.push((from.0, Edge { event, target: to }));
    }

    /// Sets the TDL status of `s`, replacing any previous one.
    pub fn set_status(&mut self, s: StateId, status: Status) {
        let f = &mut self.flags[s.index()];
        *f = (*f & !flag::STATUS) | status_flag(Some(status));
    }

    /// Clears the TDL status of `s`.
    pub fn clear_status(&mut self, s: StateId) {
        self.flags[s.index()] &= !flag::STATUS;
    }

    /// Marks or unmarks `s` explicitly. Once any state is marked explicitly, the marked set
    /// is exactly the explicit one; otherwise it defaults to success ∪ failure.
    pub fn set_marked(&mut self, s: StateId, marked: bool) {
        self.any_marked_explicit = true;
        self.marked_explicit[s.index()] = marked;
    }

    /// Declares that marking is explicit even if no state is marked (an empty marked set).
    pub fn explicit_marking(&mut self) {
        self.any_marked_explicit = true;
    }

    /// Sorts the transitions into CSR form and checks every id.
    ///
    /// # Errors
    /// A state or event out of range ([`ErrorKind::StateOutOfRange`],
    /// [`ErrorKind::EventOutOfRange`]), or more than 2³² − 1 transitions.
    ///
    /// # Complexity
    /// `O(n + m log d)` with `d` the largest out-degree.
    pub fn build(self) -> Result<Automaton, Error> {
        let n = self.flags.len();
        let events = self.alphabet.len();
        if self.triples.len() > u32::MAX as usize {
            return Err(Error::new(ErrorKind::TooManyTransitions));
        }
        if let Some(init) = self.initial {
            if init.index() >= n {
                return Err(Error::new(ErrorKind::StateOutOfRange {
                    state: init.0 as u64,
                    states: n as u64,
                    context: "initial".into(),
                }));
            }
        }
        let mut counts = vec![0u32; n + 1];
        for (i, (s, e)) in self.triples.iter().enumerate() {
            for st in [*s, e.target.0] {
                if st as usize >= n {
                    return Err(Error::new(ErrorKind::StateOutOfRange {
                        state: st as u64,
                        states: n as u64,
                        context: format!("transitions[{i}]"),
                    }));
                }
            }
            if !e.event.is_epsilon() && e.event.index() >= events {
                return Err(Error::new(ErrorKind::EventOutOfRange {
                    event: e.event.0 as u64,
                    events: events as u64,
                    context: format!("transitions[{i}]"),
                }));
            }
            counts[*s as usize + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut edges = vec![
            Edge {
                event: EventId(0),
                target: StateId(0)
            };
            self.triples.len()
        ];
        for (s, e) in &self.triples {
            let slot = &mut fill[*s as usize];
            edges[*slot as usize] = *e;
            *slot += 1;
        }
        let mut flags = self.flags;
        for (s, f) in flags.iter_mut().enumerate() {
            let marked = if self.any_marked_explicit {
                self.marked_explicit[s]
            } else {
                *f & (flag::SUCCESS | flag::FAILURE) != 0
            };
            if marked {
                *f |= flag::MARKED;
            }
        }
        Ok(from_rows(
            self.alphabet,
            self.initial,
            counts,
            edges,
            flags,
            self.state_names,
        ))
    }
}

/// Sorts and deduplicates each row in place, compacting the edge array.
pub(crate) fn from_rows(
    alphabet: Alphabet,
    initial: Option<StateId>,
    mut offsets: Vec<u32>,
    mut edges: Vec<Edge>,
    flags: Vec<u8>,
    state_names: Option<Vec<String>>,
) -> Automaton {
    let n = flags.len();
    let mut write = 0usize;
    let mut start = 0usize;
    for s in 0..n {
        let end = offsets[s + 1] as usize;
        let row = &mut edges[start..end];
        row.sort_unstable();
        let mut last: Option<Edge> = None;
        let row_start = write;
        for k in start..end {
            let e = edges[k];
            if last != Some(e) {
                edges[write] = e;
                write += 1;
                last = Some(e);
            }
        }
        offsets[s] = row_start as u32;
        start = end;
    }
    offsets[n] = write as u32;
    edges.truncate(write);
    Automaton {
        alphabet,
        initial,
        offsets,
        edges,
        flags,
        state_names,
    }
}

/// Assembles an automaton from already-sorted rows (internal fast path for operations).
pub(crate) fn from_sorted_rows(
    alphabet: Alphabet,
    initial: Option<StateId>,
    offsets: Vec<u32>,
    edges: Vec<Edge>,
    flags: Vec<u8>,
) -> Automaton {
    debug_assert_eq!(offsets.len(), flags.len() + 1);
    Automaton {
        alphabet,
        initial,
        offsets,
        edges,
        flags,
        state_names: None,
    }
}

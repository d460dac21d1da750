//! The compiled task as a running supervisor: its current state, which events it enables,
//! how a behaviour's reported label maps to an event, and the deterministic order in which
//! it issues controllable events.
//!
//! Two forms: the monolithic compiled automaton ([`Supervisor::new`]), or a hybrid task
//! whose `;`, `:`, `||`, `#` and `::` nodes are interpreted on the fly over small explicit
//! parts ([`Supervisor::hybrid`], see `crate::hybrid`), for tasks too large to compile
//! whole or `::` with many slots.
//! Both give the same traces: same event ids and names, same deterministic priority.
//!
//! Invariants: the current state is always a state of the compiled automaton (a reachable
//! component-state tree of the hybrid task); `fire` only moves along a transition it has.
//! `lookup` is one hash probe in a per-instance table; a monolithic move is `O(log d)` (`d`
//! the out-degree); a hybrid local event is `O(log d)` at its part plus the ancestors whose
//! status changes.

use std::cell::RefCell;
use std::sync::Arc;

use rustc_hash::FxHashMap;

use tdlkit_automata::{Alphabet, Automaton, EventId, Scope, StateId, Status};
use tdlkit_ir::{describe_active, Active, Compiled, CompiledTask, Hybrid, Instance, ProcessModel};

use crate::hybrid::{HybridMove, HybridState, Tables};

/// Why an event could not be taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The instance's label names no event of the task.
    Unknown,
    /// The event exists but the current state does not enable it.
    NotEnabled(EventId),
}

/// The supervisor's current state. (One per run, never in a collection: the size of the
/// monolithic variant does not matter, its field access on the hot path does.)
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
enum Core {
    /// The monolithic compiled automaton and its state.
    Mono { compiled: Compiled, state: StateId },
    /// A hybrid task interpreted on the fly.
    Hybrid(Box<HybridCore>),
}

#[derive(Debug)]
struct HybridCore {
    hybrid: Hybrid,
    state: HybridState,
    /// The state identifiers handed out so far (distinct component-state trees), and the
    /// cached ident of the current state.
    idents: RefCell<Idents>,
}

#[derive(Debug, Default)]
struct Idents {
    ids: FxHashMap<Vec<u32>, u32>,
    version: Option<u64>,
    current: u32,
}

/// An own move returned by [`Supervisor::next_own_move`], taken by [`Supervisor::take`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Move {
    /// A move of the monolithic automaton to this state.
    State(StateId),
    /// A move of a hybrid task.
    Hybrid(HybridMove),
}

/// A compiled task being executed: the monolithic automaton, or a hybrid task whose
/// operators are interpreted on the fly ([`Supervisor::hybrid`]).
#[derive(Debug)]
pub struct Supervisor {
    core: Core,
    /// Per instance: `label → event`, its local events first, then the shared events of
    /// its agent, then global ones (so `lookup` allocates nothing).
    labels: Vec<FxHashMap<String, EventId>>,
    /// Labels of events that no instance owns (global events by label).
    global: FxHashMap<String, EventId>,
    /// For each event: the instance it belongs to (local events only).
    owner: Vec<Option<u32>>,
    /// For each event: its priority rank when several controllable events are enabled.
    rank: Vec<(u32, u32)>,
    instance_index: FxHashMap<String, u32>,
    /// The synthesised supervisors run beside the task (`tdl run --supervisor`, one or a
    /// modular set): each one's state, and for each task event its id in that guard's
    /// alphabet. An event is allowed when every guard allows it.
    guards: Vec<Guard>,
    /// Incremented by every move.
    version: u64,
}

#[derive(Debug)]
struct Guard {
    automaton: Automaton,
    state: StateId,
    map: Vec<Option<EventId>>,
}

/// Label tables of [`Supervisor`]: `(labels, global, owner, rank, instance_index)`.
type LabelTables = (
    Vec<FxHashMap<String, EventId>>,
    FxHashMap<String, EventId>,
    Vec<Option<u32>>,
    Vec<(u32, u32)>,
    FxHashMap<String, u32>,
);

fn label_tables(alphabet: &Alphabet, instances: &[Instance]) -> LabelTables {
    let instance_index: FxHashMap<String, u32> = instances
        .iter()
        .enumerate()
        .map(|(i, x)| (x.name.clone(), i as u32))
        .collect();
    let mut local: Vec<FxHashMap<String, EventId>> = vec![FxHashMap::default(); instances.len()];
    let mut shared: FxHashMap<&str, Vec<(String, EventId)>> = FxHashMap::default();
    let mut global = FxHashMap::default();
    let mut owner = vec![None; alphabet.len()];
    let mut rank = vec![(u32::MAX, 0); alphabet.len()];
    for (id, info) in alphabet.iter() {
        let label = info.label.clone().unwrap_or_else(|| info.name.clone());
        match info.scope {
            Scope::Local => match info.instance.as_ref().and_then(|n| instance_index.get(n)) {
                Some(&i) => {
                    local[i as usize].entry(label).or_insert(id);
                    owner[id.index()] = Some(i);
                    rank[id.index()] = (i, id.0);
                }
                None => {
                    if info.instance.is_none() {
                        global.entry(label).or_insert(id);
                    }
                }
            },
            Scope::Shared => {
                let agent = info.agent.as_deref().unwrap_or_default();
                shared.entry(agent).or_default().push((label, id));
            }
            Scope::Global => {
                global.entry(label).or_insert(id);
            }
        }
        if rank[id.index()].0 == u32::MAX {
            rank[id.index()] = (u32::MAX - 1, id.0);
        }
    }
    let labels = local
        .into_iter()
        .zip(instances)
        .map(|(mut m, inst)| {
            for (label, id) in shared.get(inst.agent.as_str()).into_iter().flatten() {
                m.entry(label.clone()).or_insert(*id);
            }
            for (label, id) in &global {
                m.entry(label.clone()).or_insert(*id);
            }
            m
        })
        .collect();
    (labels, global, owner, rank, instance_index)
}

impl Supervisor {
    /// Starts the supervisor in the initial state of `compiled`.
    ///
    /// # Panics
    /// If the compiled automaton is the empty generator (the compiler never returns one).
    pub fn new(compiled: Compiled) -> Supervisor {
        let state = compiled
            .automaton
            .initial()
            .expect("a compiled task has an initial state");
        let (labels, global, owner, rank, instance_index) =
            label_tables(compiled.automaton.alphabet(), &compiled.instances);
        Supervisor {
            core: Core::Mono { compiled, state },
            labels,
            global,
            owner,
            rank,
            instance_index,
            guards: Vec::new(),
            version: 0,
        }
    }

    /// Starts the supervisor of a compiled task, in either form.
    pub fn from_task(task: CompiledTask) -> Supervisor {
        match task {
            CompiledTask::Monolithic(c) => Supervisor::new(c),
            CompiledTask::Hybrid(h) => Supervisor::hybrid(h),
        }
    }

    /// Starts a hybrid task in its initial state (the hybrid form of the compiler).
    pub fn hybrid(hybrid: Hybrid) -> Supervisor {
        let (labels, global, owner, rank, instance_index) =
            label_tables(&hybrid.alphabet, &hybrid.instances);
        let tables = Arc::new(Tables::new(&hybrid, rank.clone()));
        let state = HybridState::new(tables);
        Supervisor {
            core: Core::Hybrid(Box::new(HybridCore {
                hybrid,
                state,
                idents: RefCell::new(Idents::default()),
            })),
            labels,
            global,
            owner,
            rank,
            instance_index,
            guards: Vec::new(),
            version: 0,
        }
    }

    /// Whether this supervisor interprets a hybrid task.
    pub fn is_hybrid(&self) -> bool {
        matches!(self.core, Core::Hybrid(_))
    }

    /// The hybrid task's state, for a hybrid supervisor.
    pub fn hybrid_state(&self) -> Option<&HybridState> {
        match &self.core {
            Core::Hybrid(h) => Some(&h.state),
            Core::Mono { .. } => None,
        }
    }

    /// The task's events (the compiled automaton's alphabet; for a hybrid task, the same
    /// ids and names).
    pub fn alphabet(&self) -> &Alphabet {
        match &self.core {
            Core::Mono { compiled, .. } => compiled.automaton.alphabet(),
            Core::Hybrid(h) => &h.hybrid.alphabet,
        }
    }

    /// Every instance of the task, in order of creation.
    pub fn instances(&self) -> &[Instance] {
        match &self.core {
            Core::Mono { compiled, .. } => &compiled.instances,
            Core::Hybrid(h) => &h.hybrid.instances,
        }
    }

    /// The process model of every instance's process.
    pub fn processes(&self) -> &[ProcessModel] {
        match &self.core {
            Core::Mono { compiled, .. } => &compiled.processes,
            Core::Hybrid(h) => &h.hybrid.processes,
        }
    }

    /// A counter of the moves taken so far (changes whenever the state may have changed).
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Adds `guard` (a deterministic supervisor over the task's event names, e.g. from
    /// `tdl synth`) to the supervisors run beside the task: a controllable event is issued
    /// only if every guard enables it (a guard without the event does not restrict it), and
    /// every event moves each guard that has it. Called once per member of a modular set
    /// (local modular control: the joint behaviour is the product of the guards).
    ///
    /// # Errors
    /// The guard is empty, nondeterministic, or uses events the task does not have.
    pub fn set_guard(&mut self, guard: Automaton) -> Result<(), String> {
        let Some(init) = guard.initial() else {
            return Err("the supervisor is empty".into());
        };
        if !guard.is_deterministic() {
            return Err("the supervisor must be deterministic".into());
        }
        let task = self.alphabet();
        if let Some((_, e)) = guard
            .alphabet()
            .iter()
            .find(|(_, e)| task.id(&e.name).is_none())
        {
            return Err(format!(
                "the supervisor's event `{}` is not an event of the task",
                e.name
            ));
        }
        let map = task
            .iter()
            .map(|(_, e)| guard.alphabet().id(&e.name))
            .collect();
        self.guards.push(Guard {
            automaton: guard,
            state: init,
            map,
        });
        Ok(())
    }

    fn guard_allows(&self, e: EventId) -> bool {
        self.guards.iter().all(|g| match g.map[e.index()] {
            None => true,
            Some(ge) => !g.automaton.successors(g.state, ge).is_empty(),
        })
    }

    /// Moves every guard that has `e` by it; false if one of them did not enable it (an
    /// uncontrollable event a controllable guard should never meet).
    fn advance_guard(&mut self, e: EventId) -> bool {
        let mut all = true;
        for g in &mut self.guards {
            let Some(ge) = g.map[e.index()] else {
                continue;
            };
            match g.automaton.successors(g.state, ge).first() {
                Some(edge) => g.state = edge.target,
                None => all = false,
            }
        }
        all
    }

    /// The compiled task (monolithic supervisors only).
    pub fn compiled(&self) -> Option<&Compiled> {
        match &self.core {
            Core::Mono { compiled, .. } => Some(compiled),
            Core::Hybrid(_) => None,
        }
    }

    /// The automaton (monolithic supervisors only).
    pub fn automaton(&self) -> Option<&Automaton> {
        self.compiled().map(|c| &c.automaton)
    }

    /// The current state: a state of the automaton; for a hybrid task, the number of the
    /// component-state tree in order of first visit (0 is the initial one).
    pub fn state(&self) -> StateId {
        match &self.core {
            Core::Mono { state, .. } => *state,
            Core::Hybrid(h) => {
                let mut ids = h.idents.borrow_mut();
                if ids.version != Some(self.version) {
                    let key = h.state.key();
                    let next = ids.ids.len() as u32;
                    let id = *ids.ids.entry(key).or_insert(next);
                    ids.current = id;
                    ids.version = Some(self.version);
                }
                StateId(ids.current)
            }
        }
    }

    /// The status of the current state, once final.
    pub fn status(&self) -> Option<Status> {
        match &self.core {
            Core::Mono { compiled, state } => compiled.automaton.status(*state),
            Core::Hybrid(h) => h.state.status(),
        }
    }

    /// Whether the current state is final (success, failure or bound).
    pub fn is_final(&self) -> bool {
        self.status().is_some()
    }

    /// A readable name for the current state: `GoTo1:moving, Detect1:watching`, or its
    /// status.
    pub fn describe(&self) -> String {
        match &self.core {
            Core::Mono { compiled, state } => compiled.describe_state(*state),
            Core::Hybrid(h) => {
                if let Some(st) = h.state.status() {
                    return st.as_str().to_owned();
                }
                let active = self.active();
                if active.is_empty() {
                    return "-".to_owned();
                }
                describe_active(&h.hybrid.instances, &active)
            }
        }
    }

    /// The index of the instance called `name`.
    pub fn instance_index(&self, name: &str) -> Option<u32> {
        self.instance_index.get(name).copied()
    }

    /// The instance a local event belongs to.
    pub fn owner(&self, e: EventId) -> Option<u32> {
        if e.is_epsilon() {
            None
        } else {
            self.owner[e.index()]
        }
    }

    /// The event an instance means by `label`: its own local event, else the shared event
    /// of its agent, else a global one. Allocation-free (per-instance tables).
    pub fn lookup(&self, instance: u32, label: &str) -> Option<EventId> {
        match self.labels.get(instance as usize) {
            Some(m) => m.get(label).copied(),
            None => self.global.get(label).copied(),
        }
    }

    /// Whether the current state enables `e`.
    pub fn enabled(&self, e: EventId) -> bool {
        if e.is_epsilon() {
            return false;
        }
        match &self.core {
            Core::Mono { compiled, state } => !compiled.automaton.successors(*state, e).is_empty(),
            Core::Hybrid(h) => h.state.enables(e),
        }
    }

    /// Takes `e` if the current state enables it (the smallest target when the automaton
    /// is nondeterministic, so runs are reproducible).
    ///
    /// # Errors
    /// [`Refusal::NotEnabled`] when it does not (the state is unchanged).
    pub fn fire(&mut self, e: EventId) -> Result<(), Refusal> {
        let ok = match &mut self.core {
            Core::Mono { compiled, state } => {
                match compiled.automaton.successors(*state, e).first() {
                    Some(edge) if !e.is_epsilon() => {
                        *state = edge.target;
                        true
                    }
                    _ => false,
                }
            }
            Core::Hybrid(h) => !e.is_epsilon() && h.state.fire(e),
        };
        if !ok {
            return Err(Refusal::NotEnabled(e));
        }
        self.version += 1;
        self.advance_guard(e);
        Ok(())
    }

    /// Reports `label` for `instance`: looks the event up and fires it.
    ///
    /// # Errors
    /// [`Refusal::Unknown`] for a label the task has no event for, [`Refusal::NotEnabled`]
    /// when the current state does not enable it.
    pub fn report(&mut self, instance: u32, label: &str) -> Result<EventId, Refusal> {
        let e = self.lookup(instance, label).ok_or(Refusal::Unknown)?;
        self.fire(e).map(|_| e)
    }

    /// The next move the supervisor makes on its own: an ε-transition if there is one
    /// (smallest target; for a hybrid task, the leftmost node's), else the enabled
    /// controllable event of highest priority (instances in creation order, then event id)
    /// — the documented deterministic choice of SPEC §4 when a state enables alternatives.
    pub fn next_own_move(&self) -> Option<(EventId, Move)> {
        match &self.core {
            Core::Mono { compiled, state } => {
                let a = &compiled.automaton;
                let row = a.edges(*state);
                if let Some(edge) = row.iter().find(|e| e.event.is_epsilon()) {
                    return Some((edge.event, Move::State(edge.target)));
                }
                row.iter()
                    .filter(|e| a.alphabet().is_controllable(e.event) && self.guard_allows(e.event))
                    .min_by_key(|e| (self.rank[e.event.index()], e.target))
                    .map(|e| (e.event, Move::State(e.target)))
            }
            Core::Hybrid(h) => {
                let m = h.state.next_own_move(&|e| self.guard_allows(e))?;
                let e = match m {
                    HybridMove::Event(e) => e,
                    HybridMove::Epsilon(..) => EventId::EPSILON,
                };
                Some((e, Move::Hybrid(m)))
            }
        }
    }

    /// Takes a move returned by [`Supervisor::next_own_move`].
    pub fn take(&mut self, event: EventId, m: Move) {
        match (&mut self.core, m) {
            (Core::Mono { state, .. }, Move::State(t)) => *state = t,
            (Core::Hybrid(h), Move::Hybrid(m)) => h.state.take(m),
            _ => return,
        }
        self.version += 1;
        if !event.is_epsilon() {
            self.advance_guard(event);
        }
    }

    /// The instances live in the current state with their local state index.
    pub fn active(&self) -> Vec<Active> {
        match &self.core {
            Core::Mono { compiled, state } => compiled
                .active(*state)
                .map(|a| a.to_vec())
                .unwrap_or_default(),
            Core::Hybrid(h) => {
                let mut out = Vec::new();
                h.state.active_instances(&mut out);
                out
            }
        }
    }

    /// The local state of instance `i`, if it is live.
    pub fn local_state(&self, i: u32) -> Option<u32> {
        match &self.core {
            Core::Mono { compiled, state } => compiled
                .active(*state)?
                .iter()
                .find(|a| a.instance == i)
                .map(|a| a.state),
            Core::Hybrid(h) => h.state.local_state(i),
        }
    }
}

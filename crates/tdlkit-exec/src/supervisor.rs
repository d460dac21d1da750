//! The compiled task as a running supervisor: its current state, which events it enables,
//! how a behaviour's reported label maps to an event, and the deterministic order in which
//! it issues controllable events.
//!
//! Invariants: the current state is always a state of the compiled automaton; `fire` only
//! moves along a transition the automaton has. Every lookup is `O(1)` or `O(log d)` (`d`
//! the out-degree), so the executor spends well under a microsecond per event here.

use rustc_hash::FxHashMap;

use tdlkit_automata::{Automaton, EventId, Scope, StateId, Status};
use tdlkit_lang::Compiled;

/// Why an event could not be taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The instance's label names no event of the task.
    Unknown,
    /// The event exists but the current state does not enable it.
    NotEnabled(EventId),
}

/// A compiled task being executed.
#[derive(Debug)]
pub struct Supervisor {
    compiled: Compiled,
    state: StateId,
    /// `(instance name, label)` of local events, `(agent, label)` of shared ones, `label`
    /// of global ones.
    local: FxHashMap<(String, String), EventId>,
    shared: FxHashMap<(String, String), EventId>,
    global: FxHashMap<String, EventId>,
    /// For each event: the instance it belongs to (local events only).
    owner: Vec<Option<u32>>,
    /// For each event: its priority rank when several controllable events are enabled.
    rank: Vec<(u32, u32)>,
    instance_index: FxHashMap<String, u32>,
    /// A synthesised supervisor run beside the task (`tdl run --supervisor`): its state, and
    /// for each task event its id in the guard's alphabet.
    guard: Option<Guard>,
}

#[derive(Debug)]
struct Guard {
    automaton: Automaton,
    state: StateId,
    map: Vec<Option<EventId>>,
}

impl Supervisor {
    /// Starts the supervisor in the initial state of `compiled`.
    ///
    /// # Panics
    /// If the compiled automaton is the empty generator (the compiler never returns one).
    pub fn new(compiled: Compiled) -> Supervisor {
        let a = &compiled.automaton;
        let state = a.initial().expect("a compiled task has an initial state");
        let instance_index: FxHashMap<String, u32> = compiled
            .instances
            .iter()
            .enumerate()
            .map(|(i, x)| (x.name.clone(), i as u32))
            .collect();
        let mut local = FxHashMap::default();
        let mut shared = FxHashMap::default();
        let mut global = FxHashMap::default();
        let mut owner = vec![None; a.alphabet().len()];
        let mut rank = vec![(u32::MAX, 0); a.alphabet().len()];
        for (id, info) in a.alphabet().iter() {
            let label = info.label.clone().unwrap_or_else(|| info.name.clone());
            match info.scope {
                Scope::Local => {
                    if let Some(inst) = &info.instance {
                        local.insert((inst.clone(), label), id);
                        if let Some(&i) = instance_index.get(inst) {
                            owner[id.index()] = Some(i);
                            rank[id.index()] = (i, id.0);
                        }
                    } else {
                        global.insert(label, id);
                    }
                }
                Scope::Shared => {
                    let agent = info.agent.clone().unwrap_or_default();
                    shared.insert((agent, label), id);
                }
                Scope::Global => {
                    global.insert(label, id);
                }
            }
            if rank[id.index()].0 == u32::MAX {
                rank[id.index()] = (u32::MAX - 1, id.0);
            }
        }
        Supervisor {
            compiled,
            state,
            local,
            shared,
            global,
            owner,
            rank,
            instance_index,
            guard: None,
        }
    }

    /// Runs `guard` (a deterministic supervisor over the task's event names, e.g. from
    /// `tdl synth`) beside the task: a controllable event is issued only if the guard
    /// enables it, and every event moves the guard too.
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
        let task = self.compiled.automaton.alphabet();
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
        self.guard = Some(Guard {
            automaton: guard,
            state: init,
            map,
        });
        Ok(())
    }

    fn guard_allows(&self, e: EventId) -> bool {
        match &self.guard {
            None => true,
            Some(g) => match g.map[e.index()] {
                None => true,
                Some(ge) => !g.automaton.successors(g.state, ge).is_empty(),
            },
        }
    }

    /// Moves the guard by `e`; false if the guard did not enable it (an uncontrollable
    /// event a controllable guard should never meet).
    fn advance_guard(&mut self, e: EventId) -> bool {
        let Some(g) = &mut self.guard else {
            return true;
        };
        let Some(ge) = g.map[e.index()] else {
            return true;
        };
        match g.automaton.successors(g.state, ge).first() {
            Some(edge) => {
                g.state = edge.target;
                true
            }
            None => false,
        }
    }

    /// The compiled task.
    pub fn compiled(&self) -> &Compiled {
        &self.compiled
    }

    /// The automaton.
    pub fn automaton(&self) -> &Automaton {
        &self.compiled.automaton
    }

    /// The current state.
    pub fn state(&self) -> StateId {
        self.state
    }

    /// The status of the current state, once final.
    pub fn status(&self) -> Option<Status> {
        self.compiled.automaton.status(self.state)
    }

    /// Whether the current state is final (success, failure or bound).
    pub fn is_final(&self) -> bool {
        self.status().is_some()
    }

    /// A readable name for the current state.
    pub fn describe(&self) -> String {
        self.compiled.describe_state(self.state)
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
    /// of its agent, else a global one.
    pub fn lookup(&self, instance: u32, label: &str) -> Option<EventId> {
        let inst = &self.compiled.instances[instance as usize];
        let key = (inst.name.clone(), label.to_owned());
        if let Some(&e) = self.local.get(&key) {
            return Some(e);
        }
        let key = (inst.agent.clone(), label.to_owned());
        if let Some(&e) = self.shared.get(&key) {
            return Some(e);
        }
        self.global.get(label).copied()
    }

    /// The target of `e` from the current state, if enabled (the smallest target when the
    /// automaton is nondeterministic, so runs are reproducible).
    pub fn enabled(&self, e: EventId) -> Option<StateId> {
        self.compiled
            .automaton
            .successors(self.state, e)
            .first()
            .map(|edge| edge.target)
    }

    /// Takes `e` if the current state enables it.
    ///
    /// # Errors
    /// [`Refusal::NotEnabled`] when it does not (the state is unchanged).
    pub fn fire(&mut self, e: EventId) -> Result<StateId, Refusal> {
        match self.enabled(e) {
            Some(t) => {
                self.state = t;
                self.advance_guard(e);
                Ok(t)
            }
            None => Err(Refusal::NotEnabled(e)),
        }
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
    /// (smallest target), else the enabled controllable event of highest priority
    /// (instances in creation order, then event id) — the documented deterministic choice
    /// of SPEC §4 when a state enables alternatives.
    pub fn next_own_move(&self) -> Option<(EventId, StateId)> {
        let a = &self.compiled.automaton;
        let row = a.edges(self.state);
        if let Some(edge) = row.iter().find(|e| e.event.is_epsilon()) {
            return Some((edge.event, edge.target));
        }
        row.iter()
            .filter(|e| a.alphabet().is_controllable(e.event) && self.guard_allows(e.event))
            .min_by_key(|e| (self.rank[e.event.index()], e.target))
            .map(|e| (e.event, e.target))
    }

    /// Moves to `target` by `e` (a move returned by [`Supervisor::next_own_move`]).
    pub(crate) fn take(&mut self, event: EventId, target: StateId) {
        self.state = target;
        if !event.is_epsilon() {
            self.advance_guard(event);
        }
    }

    /// The instances live in the current state with their local state index.
    pub fn active(&self) -> &[tdlkit_lang::Active] {
        self.compiled.active(self.state).unwrap_or(&[])
    }
}

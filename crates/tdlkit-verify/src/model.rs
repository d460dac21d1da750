//! The compiled task seen by the analyses: the automaton, its provenance, shortest paths
//! from the initial state, and the processes behind every instance.
//!
//! Shortest means fewest *events*: ε-moves cost nothing (a 0-1 breadth-first search), so a
//! witness trace is as short as a user can replay it. Ties are broken by the automaton's
//! row order (event id, then target), so every trace is reproducible.
//!
//! # Complexity
//! Building a [`Model`] is `O(n + m)` for `n` states and `m` transitions.

use std::collections::{BTreeMap, VecDeque};

use tdlkit_automata::{Automaton, EventId, StateId};
use tdlkit_lang::{Compiled, ProcessModel, Program};

use crate::report::SpanRef;

/// Unreachable.
pub(crate) const INF: u32 = u32::MAX;

/// The compiled task with precomputed shortest paths.
pub(crate) struct Model<'a> {
    pub prog: &'a Program,
    pub c: &'a Compiled,
    pub a: &'a Automaton,
    /// Fewest events from the initial state (`INF` if unreachable).
    pub dist: Vec<u32>,
    /// Predecessor on a shortest path: (state, event).
    parent: Vec<(u32, EventId)>,
    /// Reachable states in order of increasing `dist`.
    pub order: Vec<StateId>,
    /// The process of each instance.
    pub procs: Vec<&'a ProcessModel>,
    /// Per instance, the compiled id of each of its process's declared events (by index
    /// into `ProcessModel::events`).
    pub events: Vec<Vec<Option<EventId>>>,
}

impl<'a> Model<'a> {
    pub fn new(prog: &'a Program, c: &'a Compiled) -> Model<'a> {
        let a = &c.automaton;
        let n = a.num_states();
        let mut dist = vec![INF; n];
        let mut parent = vec![(u32::MAX, EventId::EPSILON); n];
        let mut settled = vec![false; n];
        let mut order = Vec::new();
        if let Some(init) = a.initial() {
            let mut dq = VecDeque::new();
            dist[init.index()] = 0;
            dq.push_back(init);
            while let Some(s) = dq.pop_front() {
                if settled[s.index()] {
                    continue;
                }
                settled[s.index()] = true;
                order.push(s);
                let d = dist[s.index()];
                for e in a.edges(s) {
                    let w = u32::from(!e.event.is_epsilon());
                    let t = e.target.index();
                    if d + w < dist[t] {
                        dist[t] = d + w;
                        parent[t] = (s.0, e.event);
                        if w == 0 {
                            dq.push_front(e.target);
                        } else {
                            dq.push_back(e.target);
                        }
                    }
                }
            }
        }
        let procs: Vec<&ProcessModel> = c
            .instances
            .iter()
            .map(|i| {
                c.process(i)
                    .expect("a compiled task carries the process of every instance")
            })
            .collect();
        let events = c
            .instances
            .iter()
            .zip(&procs)
            .map(|(inst, p)| {
                p.events
                    .iter()
                    .map(|e| a.alphabet().id(&e.compiled_name(inst)))
                    .collect()
            })
            .collect();
        Model {
            prog,
            c,
            a,
            dist,
            parent,
            order,
            procs,
            events,
        }
    }

    /// The steps `(event, state reached)` of a shortest path to `s` (ε steps included).
    pub fn path_to(&self, s: StateId) -> Vec<(EventId, StateId)> {
        let mut steps = Vec::new();
        let init = self
            .a
            .initial()
            .expect("reachable states imply an initial state");
        let mut cur = s;
        while cur != init {
            let (p, e) = self.parent[cur.index()];
            steps.push((e, cur));
            cur = StateId(p);
        }
        steps.reverse();
        steps
    }

    /// Event names of `steps`, ε left out.
    pub fn names(&self, steps: &[(EventId, StateId)]) -> Vec<String> {
        steps
            .iter()
            .filter(|(e, _)| !e.is_epsilon())
            .map(|(e, _)| self.a.alphabet().name(*e).to_owned())
            .collect()
    }

    /// The last state of `steps` (or the initial state) that is not final.
    pub fn last_live(&self, steps: &[(EventId, StateId)]) -> StateId {
        let init = self.a.initial().expect("non-empty");
        std::iter::once(init)
            .chain(steps.iter().map(|&(_, s)| s))
            .rfind(|&s| self.a.status(s).is_none())
            .unwrap_or(init)
    }

    /// The active instances of `s` as `(instance index, local state index)`.
    pub fn active(&self, s: StateId) -> Vec<(usize, usize)> {
        self.c
            .active(s)
            .map(|v| {
                v.iter()
                    .map(|x| (x.instance as usize, x.state as usize))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// Source spans of the instances active in `s`, one per leaf (copies of one leaf share
    /// a span, so their labels are joined).
    pub fn spans_at(&self, s: StateId) -> Vec<SpanRef> {
        self.spans_of(&self.active(s))
    }

    /// [`Model::spans_at`] of the active instances `active` (`(instance, local state)`).
    pub fn spans_of(&self, active: &[(usize, usize)]) -> Vec<SpanRef> {
        let mut by_leaf: BTreeMap<(u32, u32, u32), Vec<String>> = BTreeMap::new();
        for &(i, q) in active {
            let inst = &self.c.instances[i];
            by_leaf
                .entry((inst.file.0, inst.span.start, inst.span.end))
                .or_default()
                .push(format!("`{}` is in `{}`", inst.name, inst.states[q]));
        }
        let map = self.prog.sources();
        by_leaf
            .into_iter()
            .map(|((f, st, en), labels)| {
                let file = tdlkit_lang::FileId(f);
                let span = tdlkit_lang::Span::new(st, en);
                let src = map.file(file);
                let (line, col) = src.line_col(st);
                SpanRef {
                    file: src.name().to_owned(),
                    line,
                    col,
                    label: labels.join(", "),
                    at: (file, span),
                }
            })
            .collect()
    }

    /// `GoTo1:moving, Detect1:watching` for `s`.
    pub fn describe(&self, s: StateId) -> String {
        self.c.describe_state(s)
    }

    /// The name of event `e`.
    pub fn event_name(&self, e: EventId) -> &str {
        self.a.alphabet().name(e)
    }

    /// The event's name with its instance's `::` slots removed (`GoTo1[2].at_goal` →
    /// `GoTo1.at_goal`), from the event's instance and label rather than from its text:
    /// copies of one leaf share findings.
    pub fn unslotted_name(&self, e: EventId) -> String {
        let info = self.a.alphabet().info(e);
        let inst = info
            .instance
            .as_deref()
            .and_then(|n| self.c.instances.iter().find(|i| i.name == n));
        match (inst, &info.label) {
            (Some(i), Some(label)) if !i.slots.is_empty() => format!("{}.{label}", i.base_name()),
            _ => info.name.clone(),
        }
    }
}

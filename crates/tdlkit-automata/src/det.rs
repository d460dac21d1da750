//! ε-closure, determinisation (subset construction), natural projection and inverse
//! projection.
//!
//! A subset state is marked iff one of its members is; its status is `success` if a member
//! succeeded, else `failure` if a member failed, else `bound` if a member is a bound state
//! (an optimistic reading: the subset *can* end that way). Subsets are numbered in
//! breadth-first discovery order, events ascending, so results are deterministic.
//!
//! # Complexity
//! Subset construction is `O(2ⁿ)` states in the worst case; each discovered subset `S` costs
//! `O(|S| · d + |Σ|)` to expand, where `d` is the out-degree. The state limit of
//! [`Config`] turns a blow-up into [`ErrorKind::TooManyStates`].

use rustc_hash::FxHashMap;

use crate::automaton::{flag, from_sorted_rows, Automaton, Edge, StateId};
use crate::error::{Error, ErrorKind};
use crate::event::{Alphabet, EventId};
use crate::product::Config;

/// The ε-closure of each state: states reachable by ε moves alone (itself included), sorted.
pub fn epsilon_closures(a: &Automaton) -> Vec<Vec<u32>> {
    let n = a.num_states();
    let mut out = Vec::with_capacity(n);
    let mut mark = vec![u32::MAX; n];
    for s in 0..n {
        let mut set = vec![s as u32];
        mark[s] = s as u32;
        let mut i = 0;
        while i < set.len() {
            let q = StateId(set[i]);
            for e in a.successors(q, EventId::EPSILON) {
                if mark[e.target.index()] != s as u32 {
                    mark[e.target.index()] = s as u32;
                    set.push(e.target.0);
                }
            }
            i += 1;
        }
        set.sort_unstable();
        out.push(set);
    }
    out
}

fn subset_flags(a: &Automaton, set: &[u32]) -> u8 {
    let mut f = 0u8;
    for &q in set {
        f |= a.flags[q as usize];
    }
    let mut out = f & flag::MARKED;
    if f & flag::SUCCESS != 0 {
        out |= flag::SUCCESS;
    } else if f & flag::FAILURE != 0 {
        out |= flag::FAILURE;
    } else if f & flag::BOUND != 0 {
        out |= flag::BOUND;
    }
    out
}

/// The deterministic generator with the same generated and marked languages.
///
/// # Errors
/// More subsets than `config.max_states`.
pub fn determinize_with(a: &Automaton, config: &Config) -> Result<Automaton, Error> {
    determinize_subsets_with(a, config).map(|(d, _)| d)
}

/// [`determinize_with`], also returning each subset state's members (states of `a`,
/// sorted; the ε-closed set the state stands for), for callers that map results back to
/// `a`'s states (the verifier names a synthesised supervisor's states by the compiled
/// states behind them).
///
/// # Errors
/// More subsets than `config.max_states`.
pub fn determinize_subsets_with(
    a: &Automaton,
    config: &Config,
) -> Result<(Automaton, Vec<Vec<u32>>), Error> {
    let Some(init) = a.initial() else {
        return Ok((Automaton::empty(a.alphabet().clone()), Vec::new()));
    };
    let closures = epsilon_closures(a);
    let ne = a.alphabet().len();
    let mut index: FxHashMap<Vec<u32>, u32> = FxHashMap::default();
    let mut sets: Vec<Vec<u32>> = vec![closures[init.index()].clone()];
    index.insert(sets[0].clone(), 0);
    let mut offsets = vec![0u32];
    let mut edges: Vec<Edge> = Vec::new();
    let mut flags = Vec::new();
    // Per-event buckets of targets, reused across subsets.
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); ne];
    let mut touched: Vec<usize> = Vec::new();
    let mut mark = vec![0u64; a.num_states()];
    let mut stamp = 0u64;
    let mut s = 0usize;
    while s < sets.len() {
        flags.push(subset_flags(a, &sets[s]));
        for &q in &sets[s] {
            for e in a.edges(StateId(q)) {
                if e.event.is_epsilon() {
                    continue;
                }
                let b = &mut buckets[e.event.index()];
                if b.is_empty() {
                    touched.push(e.event.index());
                }
                b.push(e.target.0);
            }
        }
        touched.sort_unstable();
        for &ev in &touched {
            let mut target: Vec<u32> = Vec::new();
            stamp += 1;
            for &t in &buckets[ev] {
                for &c in &closures[t as usize] {
                    if mark[c as usize] != stamp {
                        mark[c as usize] = stamp;
                        target.push(c);
                    }
                }
            }
            buckets[ev].clear();
            target.sort_unstable();
            let id = match index.get(&target) {
                Some(&id) => id,
                None => {
                    if sets.len() >= config.max_states {
                        return Err(Error::new(ErrorKind::TooManyStates {
                            limit: config.max_states as u64,
                            operation: "determinize",
                        }));
                    }
                    let id = sets.len() as u32;
                    index.insert(target.clone(), id);
                    sets.push(target);
                    id
                }
            };
            edges.push(Edge {
                event: EventId(ev as u32),
                target: StateId(id),
            });
        }
        touched.clear();
        offsets.push(edges.len() as u32);
        s += 1;
    }
    let d = from_sorted_rows(
        a.alphabet().clone(),
        Some(StateId(0)),
        offsets,
        edges,
        flags,
    );
    Ok((d, sets))
}

/// [`determinize_with`] under the default [`Config`] (always rebuilds: the result is the
/// accessible subset automaton, numbered breadth-first).
///
/// # Errors
/// As [`determinize_with`].
pub fn determinize(a: &Automaton) -> Result<Automaton, Error> {
    determinize_with(a, &Config::default())
}

/// `a` itself if deterministic, else its determinisation.
pub(crate) fn ensure_deterministic<'a>(
    a: &'a Automaton,
    config: &Config,
) -> Result<std::borrow::Cow<'a, Automaton>, Error> {
    if a.is_deterministic() {
        Ok(std::borrow::Cow::Borrowed(a))
    } else {
        Ok(std::borrow::Cow::Owned(determinize_with(a, config)?))
    }
}

/// Natural projection onto `keep`: every other event becomes ε, then the result is
/// determinised (as libFAUDES `Project`). The alphabet of the result is `keep`, in the
/// order of `a`'s alphabet.
///
/// # Errors
/// As [`determinize_with`].
pub fn project_with(a: &Automaton, keep: &[EventId], config: &Config) -> Result<Automaton, Error> {
    let mut kept = vec![false; a.alphabet().len()];
    for e in keep {
        if !e.is_epsilon() && e.index() < kept.len() {
            kept[e.index()] = true;
        }
    }
    let mut alphabet = Alphabet::new();
    let mut map = vec![EventId::EPSILON; a.alphabet().len()];
    for (id, info) in a.alphabet().iter() {
        if kept[id.index()] {
            map[id.index()] = alphabet.insert(info.clone())?;
        }
    }
    let mut offsets = vec![0u32];
    let mut edges = Vec::with_capacity(a.num_transitions());
    for s in 0..a.num_states() {
        let start = edges.len();
        for e in a.edges(StateId(s as u32)) {
            let ev = if e.event.is_epsilon() {
                e.event
            } else {
                map[e.event.index()]
            };
            edges.push(Edge {
                event: ev,
                target: e.target,
            });
        }
        edges[start..].sort_unstable();
        offsets.push(edges.len() as u32);
    }
    let relabelled =
        crate::automaton::from_rows(alphabet, a.initial(), offsets, edges, a.flags.clone(), None);
    determinize_with(&relabelled, config)
}

/// [`project_with`] under the default [`Config`].
///
/// # Errors
/// As [`determinize_with`].
pub fn project(a: &Automaton, keep: &[EventId]) -> Result<Automaton, Error> {
    project_with(a, keep, &Config::default())
}

/// Inverse projection: adds `events` to the alphabet (metadata as given) with a self-loop at
/// every state for each event `a` did not already have.
///
/// # Errors
/// An event whose name exists in `a` with different controllability.
pub fn inverse_project(a: &Automaton, events: &[crate::EventInfo]) -> Result<Automaton, Error> {
    let mut alphabet = a.alphabet().clone();
    let mut added = Vec::new();
    for info in events {
        let existed = alphabet.id(&info.name).is_some();
        let id = alphabet.merge(info)?;
        if !existed {
            added.push(id);
        }
    }
    let mut offsets = vec![0u32];
    let mut edges = Vec::with_capacity(a.num_transitions() + added.len() * a.num_states());
    for s in 0..a.num_states() {
        let sid = StateId(s as u32);
        edges.extend_from_slice(a.edges(sid));
        for &e in &added {
            edges.push(Edge {
                event: e,
                target: sid,
            });
        }
        offsets.push(edges.len() as u32);
    }
    let mut out =
        crate::automaton::from_rows(alphabet, a.initial(), offsets, edges, a.flags.clone(), None);
    out.state_names = a.state_names.clone();
    Ok(out)
}

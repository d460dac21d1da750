//! State minimisation: the smallest deterministic generator with the same generated and
//! marked languages and the same TDL statuses along every string.
//!
//! The input is determinised if needed (subset construction, see [`crate::determinize`]),
//! cut to its accessible part, and then partitioned by the Valmari–Lehtinen refinement
//! ("Fast brief practical DFA minimization", IPL 2012), which works on *partial* DFAs
//! directly: an undefined transition behaves as a transition into an implicit non-marked
//! sink that is never materialised. Two states are merged iff they carry the same flag byte
//! (marked, success, failure, bound) and, for every string, both or neither can execute it
//! and reach states with equal flags. This is exactly libFAUDES `StateMin`: the generated
//! language is preserved (no completion, no trimming), so on accessible deterministic input
//! the state counts agree.
//!
//! Blocks are numbered deterministically: the block of the initial state is 0, the others
//! in breadth-first order from it, events ascending. State names are dropped (a block has
//! many members); the alphabet is kept whole.
//!
//! # Complexity
//! Minimising an accessible deterministic generator with `n` states, `m` transitions and
//! alphabet `Σ` costs `O(n + |Σ| + m log n)` time and `O(n + m + |Σ|)` memory. A
//! nondeterministic input pays for determinisation first (worst case `O(2ⁿ)` subsets,
//! bounded by [`Config::max_states`]).

use crate::automaton::{from_sorted_rows, Automaton, Edge, StateId};
use crate::det::ensure_deterministic;
use crate::error::Error;
use crate::product::Config;
use crate::reach::accessible;

/// A refinable partition of `0..n` (Valmari–Lehtinen): sets are contiguous ranges of
/// `elems`; `mark` moves an element to the marked prefix of its set and `split` turns every
/// touched set into its marked and unmarked parts, the smaller one getting a new set id.
struct Partition {
    /// Number of sets.
    z: usize,
    elems: Vec<u32>,
    loc: Vec<u32>,
    set_of: Vec<u32>,
    first: Vec<u32>,
    past: Vec<u32>,
    marked: Vec<u32>,
    touched: Vec<u32>,
}

impl Partition {
    /// A partition of `0..n` into the groups of `key`, in increasing key order; the set with
    /// the most elements gets id 0 (it is the one the refinement may skip).
    fn by_key(n: usize, key: impl Fn(usize) -> usize, nkeys: usize) -> Partition {
        let mut count = vec![0u32; nkeys + 1];
        for e in 0..n {
            count[key(e) + 1] += 1;
        }
        // Set ids: the largest group first, then the other non-empty groups by key.
        let largest = (0..nkeys).max_by_key(|&k| (count[k + 1], usize::MAX - k));
        let mut id_of_key = vec![u32::MAX; nkeys];
        let mut z = 0usize;
        if let Some(l) = largest {
            if count[l + 1] > 0 {
                id_of_key[l] = 0;
                z = 1;
            }
        }
        for k in 0..nkeys {
            if count[k + 1] > 0 && id_of_key[k] == u32::MAX {
                id_of_key[k] = z as u32;
                z += 1;
            }
        }
        for k in 0..nkeys {
            count[k + 1] += count[k];
        }
        let cap = n.max(1) + 1;
        let mut first = vec![0u32; cap];
        let mut past = vec![0u32; cap];
        for k in 0..nkeys {
            let id = id_of_key[k];
            if id != u32::MAX {
                first[id as usize] = count[k];
                past[id as usize] = count[k + 1];
            }
        }
        let mut fill = count;
        let mut elems = vec![0u32; n];
        let mut loc = vec![0u32; n];
        let mut set_of = vec![0u32; n];
        for e in 0..n {
            let k = key(e);
            let slot = fill[k] as usize;
            fill[k] += 1;
            elems[slot] = e as u32;
            loc[e] = slot as u32;
            set_of[e] = id_of_key[k];
        }
        Partition {
            z,
            elems,
            loc,
            set_of,
            first,
            past,
            marked: vec![0u32; cap],
            touched: Vec::new(),
        }
    }

    #[inline]
    fn mark(&mut self, e: u32) {
        let s = self.set_of[e as usize] as usize;
        let i = self.loc[e as usize] as usize;
        let j = (self.first[s] + self.marked[s]) as usize;
        if i < j {
            return; // already marked
        }
        let other = self.elems[j];
        self.elems[i] = other;
        self.loc[other as usize] = i as u32;
        self.elems[j] = e;
        self.loc[e as usize] = j as u32;
        if self.marked[s] == 0 {
            self.touched.push(s as u32);
        }
        self.marked[s] += 1;
    }

    fn split(&mut self) {
        while let Some(s) = self.touched.pop() {
            let s = s as usize;
            let j = self.first[s] + self.marked[s];
            if j == self.past[s] {
                self.marked[s] = 0;
                continue;
            }
            let z = self.z;
            // The smaller part becomes the new set `z`.
            if self.marked[s] <= self.past[s] - j {
                self.first[z] = self.first[s];
                self.past[z] = j;
                self.first[s] = j;
            } else {
                self.past[z] = self.past[s];
                self.first[z] = j;
                self.past[s] = j;
            }
            for i in self.first[z]..self.past[z] {
                self.set_of[self.elems[i as usize] as usize] = z as u32;
            }
            self.marked[s] = 0;
            self.marked[z] = 0;
            self.z += 1;
        }
    }
}

/// The coarsest partition of the states of the deterministic `a` that respects flags and
/// transitions (including undefined ones). Returns the block of every state and the number
/// of blocks.
fn refine(a: &Automaton) -> (Vec<u32>, usize) {
    let n = a.num_states();
    let m = a.num_transitions();
    let flags = &a.flags;
    let mut blocks = Partition::by_key(n, |s| flags[s] as usize, 256);
    if n == 0 {
        return (blocks.set_of, 0);
    }
    // Transitions as parallel arrays, by source (CSR order).
    let mut tail = Vec::with_capacity(m);
    let mut label = Vec::with_capacity(m);
    let mut head = Vec::with_capacity(m);
    for s in 0..n {
        for e in a.edges(StateId(s as u32)) {
            tail.push(s as u32);
            label.push(e.event.0);
            head.push(e.target.0);
        }
    }
    let ne = a.alphabet().len();
    // Cords: transitions grouped by label. Every cord is processed, so set 0 need not be
    // the largest; `by_key` orders by size anyway.
    let mut cords = Partition::by_key(m, |t| label[t] as usize, ne);
    // Incoming transitions of each state.
    let mut in_off = vec![0u32; n + 1];
    for &h in &head {
        in_off[h as usize + 1] += 1;
    }
    for i in 0..n {
        in_off[i + 1] += in_off[i];
    }
    let mut fill = in_off.clone();
    let mut incoming = vec![0u32; m];
    for (t, &h) in head.iter().enumerate() {
        incoming[fill[h as usize] as usize] = t as u32;
        fill[h as usize] += 1;
    }
    drop(fill);

    let (mut b, mut c) = (1usize, 0usize);
    while c < cords.z {
        for i in cords.first[c]..cords.past[c] {
            let t = cords.elems[i as usize];
            blocks.mark(tail[t as usize]);
        }
        blocks.split();
        c += 1;
        while b < blocks.z {
            for i in blocks.first[b]..blocks.past[b] {
                let s = blocks.elems[i as usize] as usize;
                for j in in_off[s]..in_off[s + 1] {
                    cords.mark(incoming[j as usize]);
                }
            }
            cords.split();
            b += 1;
        }
    }
    let z = blocks.z;
    (blocks.set_of, z)
}

/// The minimal deterministic generator with the same generated and marked languages and
/// statuses, under `config` (which bounds determinisation).
///
/// # Errors
/// Determinisation exceeding `config.max_states` ([`crate::ErrorKind::TooManyStates`]).
///
/// # Complexity
/// `O(n + |Σ| + m log n)` on deterministic input (see the module documentation).
pub fn minimize_with(a: &Automaton, config: &Config) -> Result<Automaton, Error> {
    let det = ensure_deterministic(a, config)?;
    let acc = accessible(&det);
    drop(det);
    let Some(init) = acc.initial() else {
        return Ok(Automaton::empty(a.alphabet().clone()));
    };
    let (block, z) = refine(&acc);
    // Renumber blocks in breadth-first order from the initial block.
    let n = acc.num_states();
    let mut rep = vec![u32::MAX; z]; // one member per block
    for s in (0..n).rev() {
        rep[block[s] as usize] = s as u32;
    }
    let mut new_id = vec![u32::MAX; z];
    let mut order: Vec<u32> = Vec::with_capacity(z);
    new_id[block[init.index()] as usize] = 0;
    order.push(block[init.index()]);
    let mut offsets = Vec::with_capacity(z + 1);
    offsets.push(0u32);
    let mut edges: Vec<Edge> = Vec::new();
    let mut flags = Vec::with_capacity(z);
    let mut i = 0;
    while i < order.len() {
        let r = StateId(rep[order[i] as usize]);
        flags.push(acc.flags[r.index()]);
        for e in acc.edges(r) {
            let tb = block[e.target.index()] as usize;
            if new_id[tb] == u32::MAX {
                new_id[tb] = order.len() as u32;
                order.push(tb as u32);
            }
            edges.push(Edge {
                event: e.event,
                target: StateId(new_id[tb]),
            });
        }
        offsets.push(edges.len() as u32);
        i += 1;
    }
    debug_assert_eq!(
        order.len(),
        z,
        "every block of an accessible DFA is reachable"
    );
    Ok(from_sorted_rows(
        acc.alphabet().clone(),
        Some(StateId(0)),
        offsets,
        edges,
        flags,
    ))
}

/// [`minimize_with`] under the default [`Config`].
///
/// # Errors
/// As [`minimize_with`].
///
/// # Example
/// ```
/// use tdlkit_automata::{minimize, Alphabet, AutomatonBuilder, EventInfo, StateId};
/// // a a* with two equivalent looping states collapses to two states.
/// let mut alphabet = Alphabet::new();
/// let a = alphabet.insert(EventInfo::new("a")).unwrap();
/// let mut b = AutomatonBuilder::new(alphabet);
/// let s = b.add_states(3);
/// b.set_initial(s);
/// b.add_transition(StateId(0), a, StateId(1));
/// b.add_transition(StateId(1), a, StateId(2));
/// b.add_transition(StateId(2), a, StateId(1));
/// b.set_marked(StateId(1), true);
/// b.set_marked(StateId(2), true);
/// let min = minimize(&b.build().unwrap()).unwrap();
/// assert_eq!(min.num_states(), 2);
/// ```
pub fn minimize(a: &Automaton) -> Result<Automaton, Error> {
    minimize_with(a, &Config::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automaton::AutomatonBuilder;
    use crate::event::{Alphabet, EventId, EventInfo};
    use crate::Status;

    fn build(
        n: usize,
        events: &[&str],
        trans: &[(u32, u32, u32)],
        marked: &[u32],
        init: u32,
    ) -> Automaton {
        let mut alphabet = Alphabet::new();
        for e in events {
            alphabet.insert(EventInfo::new(*e)).unwrap();
        }
        let mut b = AutomatonBuilder::new(alphabet);
        b.add_states(n);
        b.set_initial(StateId(init));
        b.explicit_marking();
        for &(s, e, t) in trans {
            let ev = if e == u32::MAX {
                EventId::EPSILON
            } else {
                EventId(e)
            };
            b.add_transition(StateId(s), ev, StateId(t));
        }
        for &m in marked {
            b.set_marked(StateId(m), true);
        }
        b.build().unwrap()
    }

    /// Naive Moore refinement on the accessible DFA: the reference.
    fn moore_count(a: &Automaton) -> usize {
        let a = accessible(a);
        let n = a.num_states();
        if n == 0 {
            return 0;
        }
        let ne = a.alphabet().len();
        let mut class: Vec<u32> = a.flags.iter().map(|&f| f as u32).collect();
        loop {
            let mut sigs: Vec<(u32, Vec<u32>)> = (0..n)
                .map(|s| {
                    let mut v = vec![u32::MAX; ne];
                    for e in a.edges(StateId(s as u32)) {
                        v[e.event.index()] = class[e.target.index()];
                    }
                    (class[s], v)
                })
                .collect();
            let mut sorted = sigs.clone();
            sorted.sort();
            sorted.dedup();
            let new: Vec<u32> = sigs
                .drain(..)
                .map(|sig| sorted.binary_search(&sig).unwrap() as u32)
                .collect();
            let before = {
                let mut c = class.clone();
                c.sort();
                c.dedup();
                c.len()
            };
            class = new;
            if sorted.len() == before {
                return before;
            }
        }
    }

    #[test]
    fn merges_equivalent_states() {
        // 0 -a-> 1, 0 -b-> 2, 1 -c-> 3, 2 -c-> 3, 3 marked: 1 and 2 merge.
        let a = build(
            4,
            &["a", "b", "c"],
            &[(0, 0, 1), (0, 1, 2), (1, 2, 3), (2, 2, 3)],
            &[3],
            0,
        );
        let m = minimize(&a).unwrap();
        assert_eq!(m.num_states(), 3);
        assert_eq!(m.num_transitions(), 3);
        assert_eq!(m.initial(), Some(StateId(0)));
    }

    #[test]
    fn keeps_generated_language() {
        // A blocking dead end (state 2) must not merge with the deadlock-free state 1 nor
        // vanish: StateMin keeps the generated language.
        let a = build(3, &["a", "b"], &[(0, 0, 1), (0, 1, 2), (1, 0, 1)], &[], 0);
        let m = minimize(&a).unwrap();
        assert_eq!(m.num_states(), 3);
        // Two deadlocks with equal flags merge.
        let a = build(3, &["a", "b"], &[(0, 0, 1), (0, 1, 2)], &[], 0);
        assert_eq!(minimize(&a).unwrap().num_states(), 2);
    }

    #[test]
    fn statuses_split_blocks() {
        let mut alphabet = Alphabet::new();
        let a = alphabet.insert(EventInfo::new("a")).unwrap();
        let b = alphabet.insert(EventInfo::new("b")).unwrap();
        let mut bl = AutomatonBuilder::new(alphabet);
        bl.add_states(3);
        bl.set_initial(StateId(0));
        bl.add_transition(StateId(0), a, StateId(1));
        bl.add_transition(StateId(0), b, StateId(2));
        bl.set_status(StateId(1), Status::Success);
        bl.set_status(StateId(2), Status::Failure);
        let m = minimize(&bl.build().unwrap()).unwrap();
        assert_eq!(m.num_states(), 3);
        assert_eq!(m.states_with_status(Status::Success).len(), 1);
        assert_eq!(m.states_with_status(Status::Failure).len(), 1);
        assert_eq!(m.marked_states().len(), 2);
    }

    #[test]
    fn nondeterministic_and_epsilon_input() {
        // 0 -a-> 1, 0 -a-> 2, 1 -b-> 3, 2 -ε-> 1, 3 marked.
        let a = build(
            4,
            &["a", "b"],
            &[(0, 0, 1), (0, 0, 2), (1, 1, 3), (2, u32::MAX, 1)],
            &[3],
            0,
        );
        let m = minimize(&a).unwrap();
        assert!(m.is_deterministic());
        assert_eq!(m.num_states(), 3);
    }

    #[test]
    fn unreachable_states_are_dropped_and_empty_stays_empty() {
        let a = build(3, &["a"], &[(0, 0, 0), (1, 0, 2)], &[0, 2], 0);
        assert_eq!(minimize(&a).unwrap().num_states(), 1);
        let e = Automaton::empty(Alphabet::new());
        assert_eq!(minimize(&e).unwrap().num_states(), 0);
    }

    #[test]
    fn agrees_with_moore_on_random_dfas() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move |k: u64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) % k
        };
        for round in 0..400 {
            let n = 1 + next(12) as usize;
            let ne = 1 + next(3) as usize;
            let names: Vec<String> = (0..ne).map(|i| format!("e{i}")).collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let mut trans = Vec::new();
            for s in 0..n as u32 {
                for e in 0..ne as u32 {
                    if next(3) != 0 {
                        trans.push((s, e, next(n as u64) as u32));
                    }
                }
            }
            let marked: Vec<u32> = (0..n as u32).filter(|_| next(3) == 0).collect();
            let a = build(n, &refs, &trans, &marked, 0);
            let m = minimize(&a).unwrap();
            assert_eq!(m.num_states(), moore_count(&a), "round {round}");
            // Minimal means idempotent.
            assert_eq!(minimize(&m).unwrap(), m, "round {round}");
            assert!(crate::language::language_equal(&a, &m).unwrap());
            assert!(crate::language::generated_language_equal(&a, &m).unwrap());
        }
    }
}

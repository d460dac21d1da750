//! Language decisions: equality and inclusion of marked languages (libFAUDES
//! `LanguageEquality` / `LanguageInclusion`) and of generated (prefix-closed) languages,
//! and a shortest string that tells two marked languages apart.
//!
//! Events are compared **by name**: the two generators may have different alphabets, with
//! different ids for the same event, and metadata (controllability, TDL origin) is ignored.
//! A language is a set of strings over names, so an event that is declared but never used
//! makes no difference.
//!
//! Method: for marked languages both inputs are trimmed (an accessible state that cannot
//! reach a marked state contributes nothing to `Lm`) and determinised; for generated
//! languages they are cut to the accessible part and determinised. Then a breadth-first
//! walk over pairs of states `(p, q)` (a side may be "none": the string left that
//! generator) compares enabled events and marking. Because the walk is breadth-first and
//! visits events in name order, the counterexample is a shortest one and, among those, the
//! first in that order.
//!
//! # Complexity
//! After determinisation (worst case `O(2ⁿ)`, bounded by the default [`Config`]), the walk
//! visits at most `(n_a + 1)(n_b + 1)` pairs, each in `O(d log d)` for out-degree `d`:
//! `O(n_a · n_b · d log d)` in the worst case, usually far less because only reachable pairs
//! are built.

use std::borrow::Cow;
use std::collections::VecDeque;

use rustc_hash::FxHashMap;

use crate::automaton::{Automaton, StateId};
use crate::det::ensure_deterministic;
use crate::error::Error;
use crate::product::Config;
use crate::reach::{accessible, trim};

/// Which languages are compared and which direction matters.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Question {
    /// `Lm(a) = Lm(b)`.
    MarkedEqual,
    /// `Lm(a) ⊆ Lm(b)`.
    MarkedIncluded,
    /// `L(a) = L(b)`.
    GeneratedEqual,
    /// `L(a) ⊆ L(b)`.
    GeneratedIncluded,
}

impl Question {
    fn marked(self) -> bool {
        matches!(self, Question::MarkedEqual | Question::MarkedIncluded)
    }
}

/// The deterministic, trimmed (marked) or accessible (generated) form of `a`.
fn prepare(a: &Automaton, marked: bool) -> Result<Automaton, Error> {
    let config = Config::default();
    let cut = if marked { trim(a) } else { accessible(a) };
    Ok(match ensure_deterministic(&cut, &config)? {
        Cow::Borrowed(_) => cut,
        Cow::Owned(det) => det,
    })
}

/// The union of two alphabets by name, sorted by name: local id → union id per side.
struct Union {
    names: Vec<String>,
    of_a: Vec<u32>,
    of_b: Vec<u32>,
}

impl Union {
    fn new(a: &Automaton, b: &Automaton) -> Union {
        let mut names: Vec<String> = a
            .alphabet()
            .iter()
            .chain(b.alphabet().iter())
            .map(|(_, info)| info.name.clone())
            .collect();
        names.sort_unstable();
        names.dedup();
        let pos = |n: &str| names.binary_search_by(|x| x.as_str().cmp(n)).unwrap() as u32;
        let of_a = a.alphabet().iter().map(|(_, i)| pos(&i.name)).collect();
        let of_b = b.alphabet().iter().map(|(_, i)| pos(&i.name)).collect();
        Union { names, of_a, of_b }
    }
}

const NONE: u32 = u32::MAX;

#[inline]
fn pair_key(p: u32, q: u32) -> u64 {
    ((p as u64) << 32) | q as u64
}

/// A shortest string (as union event ids) witnessing that the answer to `question` is
/// "no", or `None` when it is "yes". `a` and `b` are already prepared.
fn walk(a: &Automaton, b: &Automaton, union: &Union, question: Question) -> Option<Vec<u32>> {
    let side = |x: &Automaton| x.initial().map_or(NONE, |s| s.0);
    let start = (side(a), side(b));
    if start == (NONE, NONE) {
        return None;
    }
    let marked = |x: &Automaton, s: u32| s != NONE && x.is_marked(StateId(s));
    // Whether pair (p, q) violates the property on the string that reached it.
    let violates = |p: u32, q: u32| match question {
        Question::MarkedEqual => marked(a, p) != marked(b, q),
        Question::MarkedIncluded => marked(a, p) && !marked(b, q),
        Question::GeneratedEqual => (p == NONE) != (q == NONE),
        Question::GeneratedIncluded => p != NONE && q == NONE,
    };
    // Whether anything beyond (p, q) can still matter.
    let explore = |p: u32, q: u32| match question {
        Question::MarkedEqual => true,
        Question::MarkedIncluded => p != NONE,
        // One side gone is already a violation (checked first); nothing to extend.
        Question::GeneratedEqual | Question::GeneratedIncluded => p != NONE && q != NONE,
    };
    let mut index: FxHashMap<u64, u32> = FxHashMap::default();
    let mut pairs: Vec<(u32, u32)> = vec![start];
    let mut parent: Vec<(u32, u32)> = vec![(NONE, NONE)];
    index.insert(pair_key(start.0, start.1), 0);
    let mut queue = VecDeque::from([0u32]);
    let mut moves: Vec<(u32, u32, u32)> = Vec::new(); // (union event, a target, b target)
    while let Some(i) = queue.pop_front() {
        let (p, q) = pairs[i as usize];
        if violates(p, q) {
            let mut trace = Vec::new();
            let mut cur = i;
            while parent[cur as usize].0 != NONE {
                let (pi, ev) = parent[cur as usize];
                trace.push(ev);
                cur = pi;
            }
            trace.reverse();
            return Some(trace);
        }
        if !explore(p, q) {
            continue;
        }
        moves.clear();
        if p != NONE {
            for e in a.edges(StateId(p)) {
                moves.push((union.of_a[e.event.index()], e.target.0, NONE));
            }
        }
        if q != NONE {
            for e in b.edges(StateId(q)) {
                moves.push((union.of_b[e.event.index()], NONE, e.target.0));
            }
        }
        moves.sort_unstable_by_key(|m| m.0);
        let mut k = 0;
        while k < moves.len() {
            let ev = moves[k].0;
            let (mut tp, mut tq) = (NONE, NONE);
            while k < moves.len() && moves[k].0 == ev {
                if moves[k].1 != NONE {
                    tp = moves[k].1;
                }
                if moves[k].2 != NONE {
                    tq = moves[k].2;
                }
                k += 1;
            }
            if let std::collections::hash_map::Entry::Vacant(slot) = index.entry(pair_key(tp, tq)) {
                let id = pairs.len() as u32;
                slot.insert(id);
                pairs.push((tp, tq));
                parent.push((i, ev));
                queue.push_back(id);
            }
        }
    }
    None
}

fn decide(a: &Automaton, b: &Automaton, question: Question) -> Result<Option<Vec<String>>, Error> {
    let a = prepare(a, question.marked())?;
    let b = prepare(b, question.marked())?;
    let union = Union::new(&a, &b);
    Ok(walk(&a, &b, &union, question)
        .map(|t| t.iter().map(|&e| union.names[e as usize].clone()).collect()))
}

/// Whether `Lm(a) = Lm(b)` (marked languages, events compared by name).
///
/// # Errors
/// Determinisation exceeding the default state limit.
///
/// # Example
/// ```
/// use tdlkit_automata::{language_equal, Alphabet, AutomatonBuilder, EventInfo, StateId};
/// let one = |loops: bool| {
///     let mut alphabet = Alphabet::new();
///     let a = alphabet.insert(EventInfo::new("a")).unwrap();
///     let mut b = AutomatonBuilder::new(alphabet);
///     b.add_states(2);
///     b.set_initial(StateId(0));
///     b.add_transition(StateId(0), a, StateId(1));
///     if loops {
///         b.add_transition(StateId(1), a, StateId(1));
///     }
///     b.set_marked(StateId(1), true);
///     b.build().unwrap()
/// };
/// assert!(language_equal(&one(false), &one(false)).unwrap());
/// assert!(!language_equal(&one(false), &one(true)).unwrap());
/// ```
pub fn language_equal(a: &Automaton, b: &Automaton) -> Result<bool, Error> {
    Ok(decide(a, b, Question::MarkedEqual)?.is_none())
}

/// Whether `Lm(a) ⊆ Lm(b)` (marked languages, events compared by name).
///
/// # Errors
/// Determinisation exceeding the default state limit.
pub fn language_included(a: &Automaton, b: &Automaton) -> Result<bool, Error> {
    Ok(decide(a, b, Question::MarkedIncluded)?.is_none())
}

/// Whether `L(a) = L(b)` (generated, prefix-closed languages; events compared by name).
///
/// # Errors
/// Determinisation exceeding the default state limit.
pub fn generated_language_equal(a: &Automaton, b: &Automaton) -> Result<bool, Error> {
    Ok(decide(a, b, Question::GeneratedEqual)?.is_none())
}

/// Whether `L(a) ⊆ L(b)` (generated, prefix-closed languages; events compared by name).
///
/// # Errors
/// Determinisation exceeding the default state limit.
pub fn generated_language_included(a: &Automaton, b: &Automaton) -> Result<bool, Error> {
    Ok(decide(a, b, Question::GeneratedIncluded)?.is_none())
}

/// A shortest string (event names) in the symmetric difference `Lm(a) △ Lm(b)`, or `None`
/// if the marked languages are equal. Among shortest strings, the first in the
/// lexicographic order of event names along the breadth-first walk is returned.
///
/// # Errors
/// Determinisation exceeding the default state limit.
pub fn language_counterexample(a: &Automaton, b: &Automaton) -> Result<Option<Vec<String>>, Error> {
    decide(a, b, Question::MarkedEqual)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automaton::AutomatonBuilder;
    use crate::event::{Alphabet, EventId, EventInfo};

    /// A generator over named events; `u32::MAX` as event is ε.
    fn gen(n: usize, events: &[&str], trans: &[(u32, u32, u32)], marked: &[u32]) -> Automaton {
        let mut alphabet = Alphabet::new();
        for e in events {
            alphabet.insert(EventInfo::new(*e)).unwrap();
        }
        let mut b = AutomatonBuilder::new(alphabet);
        b.add_states(n);
        if n > 0 {
            b.set_initial(StateId(0));
        }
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

    #[test]
    fn compares_by_name_not_id() {
        // Same language {ab}, alphabets in opposite orders.
        let x = gen(3, &["a", "b"], &[(0, 0, 1), (1, 1, 2)], &[2]);
        let y = gen(3, &["b", "a"], &[(0, 1, 1), (1, 0, 2)], &[2]);
        assert!(language_equal(&x, &y).unwrap());
        assert!(generated_language_equal(&x, &y).unwrap());
        assert_eq!(language_counterexample(&x, &y).unwrap(), None);
    }

    #[test]
    fn inclusion_is_directional() {
        // x: {a}, y: {a, ab}.
        let x = gen(2, &["a"], &[(0, 0, 1)], &[1]);
        let y = gen(3, &["a", "b"], &[(0, 0, 1), (1, 1, 2)], &[1, 2]);
        assert!(language_included(&x, &y).unwrap());
        assert!(!language_included(&y, &x).unwrap());
        assert!(generated_language_included(&x, &y).unwrap());
        assert!(!generated_language_included(&y, &x).unwrap());
        assert_eq!(
            language_counterexample(&x, &y).unwrap(),
            Some(vec!["a".to_string(), "b".to_string()])
        );
    }

    #[test]
    fn blocking_parts_do_not_count_for_marked_languages() {
        // x = {a} plus a blocking branch b; y = {a}. Lm equal, L not.
        let x = gen(3, &["a", "b"], &[(0, 0, 1), (0, 1, 2)], &[1]);
        let y = gen(2, &["a"], &[(0, 0, 1)], &[1]);
        assert!(language_equal(&x, &y).unwrap());
        assert!(!generated_language_equal(&x, &y).unwrap());
        assert!(generated_language_included(&y, &x).unwrap());
    }

    #[test]
    fn nondeterminism_and_epsilon() {
        // x: 0 -ε-> 1 -a-> 2 (marked), 0 -a-> 3 (unmarked); y: 0 -a-> 1 marked.
        let x = gen(4, &["a"], &[(0, u32::MAX, 1), (1, 0, 2), (0, 0, 3)], &[2]);
        let y = gen(2, &["a"], &[(0, 0, 1)], &[1]);
        assert!(language_equal(&x, &y).unwrap());
    }

    #[test]
    fn empty_languages() {
        let empty = Automaton::empty(Alphabet::new());
        let eps = gen(1, &[], &[], &[0]); // Lm = {ε}
        let none = gen(1, &[], &[], &[]); // Lm = ∅, L = {ε}
        assert!(language_equal(&empty, &none).unwrap());
        assert!(!language_equal(&empty, &eps).unwrap());
        assert_eq!(language_counterexample(&empty, &eps).unwrap(), Some(vec![]));
        assert!(!generated_language_equal(&empty, &none).unwrap());
        assert!(generated_language_included(&empty, &none).unwrap());
        assert!(language_included(&empty, &eps).unwrap());
    }

    #[test]
    fn counterexample_is_shortest() {
        // x: a* marked everywhere; y: a only up to length 3.
        let x = gen(1, &["a"], &[(0, 0, 0)], &[0]);
        let y = gen(4, &["a"], &[(0, 0, 1), (1, 0, 2), (2, 0, 3)], &[0, 1, 2, 3]);
        assert_eq!(
            language_counterexample(&x, &y).unwrap(),
            Some(vec!["a".to_string(); 4])
        );
    }
}

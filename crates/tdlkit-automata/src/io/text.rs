//! A plain-text listing of a generator, for humans reading a terminal (`tdl compile
//! --format text`): write-only, like DOT.
//!
//! Format (stable, so listings of two versions can be diffed line by line):
//!
//! ```text
//! task Agent: 3 states, 2 transitions, 4 events
//! s0 (initial): Init1:idle
//!     -Init1.start-> s1
//! s1: Init1:running
//!     -ε-> s2
//! ```
//!
//! The first line is `{title}: …` with the caller's title (`task Agent`); then every state
//! in id order, `(initial)` after the initial one, with the caller's description of it
//! (a compiled task describes a state by its live instances); then its transitions in row
//! order (events ascending, ε first), `ε` for ε-moves.
//!
//! # Complexity
//! `O(n + m)` for `n` states and `m` transitions, plus the descriptions.

use std::fmt::Write as _;

use crate::automaton::{Automaton, StateId};

/// The listing of `a` under `title`, each state described by `describe`.
pub fn to_text(a: &Automaton, title: &str, describe: impl Fn(StateId) -> String) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{title}: {} states, {} transitions, {} events",
        a.num_states(),
        a.num_transitions(),
        a.alphabet().len()
    );
    for s in 0..a.num_states() {
        let s = StateId(s as u32);
        let mark = if a.initial() == Some(s) {
            " (initial)"
        } else {
            ""
        };
        let _ = writeln!(out, "s{}{mark}: {}", s.0, describe(s));
        for e in a.edges(s) {
            let name = if e.event.is_epsilon() {
                "ε"
            } else {
                a.alphabet().name(e.event)
            };
            let _ = writeln!(out, "    -{name}-> s{}", e.target.0);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::{Alphabet, AutomatonBuilder, EventId, EventInfo, StateId};

    #[test]
    fn lists_states_in_order_with_their_moves() {
        let mut alpha = Alphabet::new();
        let go = alpha
            .insert(EventInfo::new("go").with_controllable(true))
            .unwrap();
        let mut b = AutomatonBuilder::new(alpha);
        let (s0, s1, s2) = (b.add_state(), b.add_state(), b.add_state());
        b.set_initial(s0);
        b.add_transition(s0, go, s1);
        b.add_transition(s1, EventId::EPSILON, s2);
        let a = b.build().unwrap();
        let text = super::to_text(&a, "task T", |s: StateId| format!("d{}", s.0));
        assert_eq!(
            text,
            "task T: 3 states, 2 transitions, 1 events\n\
             s0 (initial): d0\n    -go-> s1\n\
             s1: d1\n    -ε-> s2\n\
             s2: d2\n"
        );
    }
}

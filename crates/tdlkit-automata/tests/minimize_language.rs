//! Minimisation and language decisions on hand-built and random generators.

mod common;

use common::{gen, random_automaton, Lcg, Shape};
use tdlkit_automata::{
    accessible, determinize, generated_language_equal, generated_language_included,
    language_counterexample, language_equal, language_included, minimize, trim, StateId, Status,
};

const EPS: u32 = u32::MAX;

#[test]
fn textbook_minimisation_of_a_mod3_counter() {
    // Counts `a`s mod 6 but marks only multiples of 3: collapses to a mod-3 counter.
    let trans: Vec<(u32, u32, u32)> = (0..6).map(|s| (s, 0, (s + 1) % 6)).collect();
    let a = gen(6, &["a"], &trans, &[0, 3]);
    let m = minimize(&a).unwrap();
    assert_eq!(m.num_states(), 3);
    assert_eq!(m.num_transitions(), 3);
    assert_eq!(m.marked_states(), vec![StateId(0)]);
    assert!(language_equal(&a, &m).unwrap());
    assert!(generated_language_equal(&a, &m).unwrap());
}

#[test]
fn minimisation_numbers_blocks_breadth_first() {
    // 0 -b-> 1, 0 -a-> 2, both then c to a marked 3: initial 0, then targets in event order.
    let a = gen(
        4,
        &["a", "b", "c"],
        &[(0, 1, 1), (0, 0, 2), (1, 2, 3), (2, 2, 3)],
        &[3],
    );
    let m = minimize(&a).unwrap();
    assert_eq!(m.num_states(), 3);
    let row: Vec<_> = m
        .transitions_from(StateId(0))
        .map(|(e, t)| (e.0, t.0))
        .collect();
    assert_eq!(row, vec![(0, 1), (1, 1)]);
    assert!(m.is_marked(StateId(2)));
}

#[test]
fn minimisation_keeps_statuses_apart() {
    use tdlkit_automata::{Alphabet, AutomatonBuilder, EventInfo};
    let mut alphabet = Alphabet::new();
    let ok = alphabet.insert(EventInfo::new("ok")).unwrap();
    let ko = alphabet.insert(EventInfo::new("ko")).unwrap();
    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(5);
    b.set_initial(StateId(0));
    for (s, e, t) in [(0, ok, 1), (0, ko, 2), (1, ok, 3), (2, ok, 4)] {
        b.add_transition(StateId(s), e, StateId(t));
    }
    b.set_status(StateId(3), Status::Success);
    b.set_status(StateId(4), Status::Failure);
    let a = b.build().unwrap();
    // Same languages if only marking counted (3 and 4 both marked), but statuses differ.
    let m = minimize(&a).unwrap();
    assert_eq!(m.num_states(), 5);
    assert_eq!(m.states_with_status(Status::Success).len(), 1);
    assert_eq!(m.states_with_status(Status::Failure).len(), 1);
}

#[test]
fn random_minimisation_is_minimal_and_language_preserving() {
    let mut rng = Lcg(11);
    let shape = Shape {
        epsilon: true,
        deterministic: false,
        statuses: true,
        ..Shape::default()
    };
    for round in 0..300 {
        let a = random_automaton(&mut rng, shape);
        let m = minimize(&a).unwrap();
        assert!(m.is_deterministic());
        assert!(language_equal(&a, &m).unwrap(), "round {round}");
        assert!(generated_language_equal(&a, &m).unwrap(), "round {round}");
        assert_eq!(minimize(&m).unwrap(), m, "idempotent, round {round}");
        let d = accessible(&determinize(&a).unwrap());
        assert!(m.num_states() <= d.num_states());
    }
}

#[test]
fn language_decisions_agree_with_each_other() {
    let mut rng = Lcg(12);
    let shape = Shape {
        max_states: 5,
        max_events: 2,
        epsilon: true,
        deterministic: false,
        ..Shape::default()
    };
    for round in 0..500 {
        let a = random_automaton(&mut rng, shape);
        let b = random_automaton(&mut rng, shape);
        let eq = language_equal(&a, &b).unwrap();
        let ab = language_included(&a, &b).unwrap();
        let ba = language_included(&b, &a).unwrap();
        assert_eq!(eq, ab && ba, "round {round}");
        let cex = language_counterexample(&a, &b).unwrap();
        assert_eq!(cex.is_none(), eq, "round {round}");
        let geq = generated_language_equal(&a, &b).unwrap();
        let gab = generated_language_included(&a, &b).unwrap();
        let gba = generated_language_included(&b, &a).unwrap();
        assert_eq!(geq, gab && gba, "round {round}");
        // Lm(a) = Lm(trim a) always; L(a) need not equal L(trim a).
        assert!(language_equal(&a, &trim(&a)).unwrap());
        assert!(generated_language_included(&trim(&a), &a).unwrap());
        // Everything is included in itself.
        assert!(language_included(&a, &a).unwrap() && generated_language_equal(&a, &a).unwrap());
    }
}

#[test]
fn counterexample_is_a_shortest_distinguishing_string() {
    // a: (ab)* ; b: (ab)* but also accepts "aba b" ... differ first at "a" marked in b.
    let x = gen(2, &["a", "b"], &[(0, 0, 1), (1, 1, 0)], &[0]);
    let y = gen(2, &["a", "b"], &[(0, 0, 1), (1, 1, 0)], &[0, 1]);
    assert_eq!(
        language_counterexample(&x, &y).unwrap(),
        Some(vec!["a".to_string()])
    );
    // ε-moves are invisible: x with an ε detour equals x.
    let z = gen(3, &["a", "b"], &[(0, EPS, 2), (2, 0, 1), (1, 1, 0)], &[0]);
    assert_eq!(language_counterexample(&x, &z).unwrap(), None);
}

#[test]
fn different_alphabets_compare_by_name() {
    // Same strings, extra unused event, different declaration order.
    let x = gen(2, &["go!", "stop"], &[(0, 0, 1), (1, 1, 0)], &[0]);
    let y = gen(2, &["idle", "stop", "go"], &[(0, 2, 1), (1, 1, 0)], &[0]);
    assert!(language_equal(&x, &y).unwrap());
    assert!(generated_language_equal(&x, &y).unwrap());
}

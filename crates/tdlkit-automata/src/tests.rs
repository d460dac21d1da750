//! Unit tests of the core constructions on small generators whose answers are known by hand.

use crate::*;

/// A generator from `(source, event, target)` triples over named events; `c` lists the
/// controllable ones; `marked` the marked states.
fn gen(states: usize, trans: &[(u32, &str, u32)], c: &[&str], marked: &[u32]) -> Automaton {
    let mut alphabet = Alphabet::new();
    for &(_, e, _) in trans {
        if e != "eps" && alphabet.id(e).is_none() {
            alphabet
                .insert(EventInfo::new(e).with_controllable(c.contains(&e)))
                .unwrap();
        }
    }
    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(states);
    b.set_initial(StateId(0));
    b.explicit_marking();
    for &m in marked {
        b.set_marked(StateId(m), true);
    }
    for &(s, e, t) in trans {
        let id = if e == "eps" {
            EventId::EPSILON
        } else {
            b.alphabet().id(e).unwrap()
        };
        b.add_transition(StateId(s), id, StateId(t));
    }
    b.build().unwrap()
}

fn names(a: &Automaton, trace: &[EventId]) -> Vec<String> {
    trace
        .iter()
        .map(|&e| a.alphabet().name(e).to_owned())
        .collect()
}

#[test]
fn builder_sorts_rows_and_merges_duplicates() {
    let a = gen(
        2,
        &[(0, "b", 1), (0, "a", 1), (0, "b", 1), (1, "a", 0)],
        &[],
        &[0],
    );
    assert_eq!(a.num_transitions(), 3);
    let row: Vec<_> = a
        .transitions_from(StateId(0))
        .map(|(e, _)| a.alphabet().name(e).to_owned())
        .collect();
    assert_eq!(row, ["b", "a"]); // sorted by event id: "b" was interned first
    assert!(a.is_deterministic());
}

#[test]
fn builder_rejects_out_of_range_ids() {
    let mut b = AutomatonBuilder::new(Alphabet::new());
    b.add_states(1);
    b.set_initial(StateId(0));
    b.add_transition(StateId(0), EventId(0), StateId(0));
    let err = b.build().unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::EventOutOfRange { .. }),
        "{err}"
    );
    let mut b = AutomatonBuilder::new(Alphabet::new());
    b.add_states(1);
    b.set_initial(StateId(4));
    assert!(matches!(
        b.build().unwrap_err().kind(),
        ErrorKind::StateOutOfRange { .. }
    ));
}

#[test]
fn marking_defaults_to_success_and_failure() {
    let mut alphabet = Alphabet::new();
    let e = alphabet.insert(EventInfo::new("e")).unwrap();
    let mut b = AutomatonBuilder::new(alphabet);
    let s = b.add_states(4);
    b.set_initial(s);
    for t in 1..4 {
        b.add_transition(s, e, StateId(t));
    }
    b.set_status(StateId(1), Status::Success);
    b.set_status(StateId(2), Status::Failure);
    b.set_status(StateId(3), Status::Bound);
    let a = b.build().unwrap();
    assert_eq!(a.marked_states(), vec![StateId(1), StateId(2)]);
    assert_eq!(a.status(StateId(3)), Some(Status::Bound));
}

#[test]
fn product_interleaves_private_events_and_synchronises_shared_ones() {
    let r = gen(3, &[(0, "a", 1), (1, "sync", 2)], &[], &[2]);
    let s = gen(3, &[(0, "b", 1), (1, "sync", 2)], &[], &[2]);
    let p = product(&[&r, &s]).unwrap();
    // (0,0) (1,0) (0,1) (1,1) (2,2): sync only when both are ready.
    assert_eq!(p.num_states(), 5);
    assert_eq!(p.num_transitions(), 5);
    assert_eq!(p.marked_states().len(), 1);
    assert!(is_nonblocking(&p));
}

#[test]
fn product_blocks_a_shared_event_one_side_cannot_take() {
    let r = gen(2, &[(0, "x", 1)], &[], &[1]);
    let s = gen(2, &[(0, "y", 1), (1, "x", 1)], &[], &[0]);
    // s only allows x after y; s is marked only initially, so (1,1) is unmarked.
    let p = product(&[&r, &s]).unwrap();
    assert_eq!(p.num_states(), 3); // (0,0) -y-> (0,1) -x-> (1,1)
    assert!(p.marked_states().is_empty());
    assert!(!is_nonblocking(&p));
    let (_, trace) = blocking_witness(&p).unwrap();
    assert!(trace.is_empty(), "the initial state already blocks");
}

#[test]
fn product_takes_every_combination_of_nondeterministic_shared_moves() {
    let r = gen(3, &[(0, "e", 1), (0, "e", 2)], &[], &[1]);
    let s = gen(3, &[(0, "e", 1), (0, "e", 2)], &[], &[1]);
    let p = product(&[&r, &s]).unwrap();
    assert_eq!(p.num_states(), 5);
    assert_eq!(p.num_transitions(), 4);
    assert_eq!(p.marked_states().len(), 1);
}

#[test]
fn product_moves_epsilon_alone() {
    let r = gen(2, &[(0, "eps", 1)], &[], &[1]);
    let s = gen(2, &[(0, "eps", 1)], &[], &[1]);
    let p = product(&[&r, &s]).unwrap();
    assert_eq!(p.num_states(), 4);
    assert!(p.has_epsilon());
    let d = determinize(&p).unwrap();
    assert_eq!(d.num_states(), 1);
    assert!(d.is_marked(StateId(0)));
}

#[test]
fn product_statuses_follow_the_documented_rule() {
    let mk = |status: Status| {
        let mut alphabet = Alphabet::new();
        let e = alphabet
            .insert(EventInfo::new(format!("{status:?}")))
            .unwrap();
        let mut b = AutomatonBuilder::new(alphabet);
        let s = b.add_states(2);
        b.set_initial(s);
        b.add_transition(s, e, StateId(1));
        b.set_status(StateId(1), status);
        b.build().unwrap()
    };
    let p = product(&[&mk(Status::Success), &mk(Status::Failure)]).unwrap();
    let both_final: Vec<_> = (0..p.num_states() as u32)
        .filter(|&s| p.is_marked(StateId(s)))
        .collect();
    assert_eq!(both_final.len(), 1);
    assert_eq!(p.status(StateId(both_final[0])), Some(Status::Failure));
    let q = product(&[&mk(Status::Success), &mk(Status::Success)]).unwrap();
    assert_eq!(q.states_with_status(Status::Success).len(), 1);
    let b = product(&[&mk(Status::Success), &mk(Status::Bound)]).unwrap();
    assert_eq!(b.states_with_status(Status::Bound).len(), 2); // bound wins as soon as reached
}

#[test]
fn product_rejects_conflicting_controllability() {
    let r = gen(2, &[(0, "e", 1)], &["e"], &[1]);
    let s = gen(2, &[(0, "e", 1)], &[], &[1]);
    let err = product(&[&r, &s]).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::EventConflict { .. }));
}

#[test]
fn product_state_limit_is_an_error_not_an_abort() {
    let parts: Vec<Automaton> = (0..20)
        .map(|i| {
            gen(
                2,
                &[(0, &format!("e{i}"), 1), (1, &format!("e{i}"), 0)],
                &[],
                &[0],
            )
        })
        .collect();
    let refs: Vec<&Automaton> = parts.iter().collect();
    let err = product_with(&refs, &Config { max_states: 1000 }).unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::TooManyStates { limit: 1000, .. }),
        "{err}"
    );
}

#[test]
fn trim_accessible_coaccessible() {
    // 0 -a-> 1 (marked), 0 -b-> 2 (dead end), 3 unreachable -a-> 1.
    let a = gen(4, &[(0, "a", 1), (0, "b", 2), (3, "a", 1)], &[], &[1]);
    assert_eq!(accessible(&a).num_states(), 3);
    assert_eq!(coaccessible(&a).num_states(), 3);
    let t = trim(&a);
    assert_eq!(t.num_states(), 2);
    assert!(is_trim(&t));
    assert_eq!(deadlocks(&a), vec![StateId(2)]);
    let (s, trace) = deadlock_witness(&a).unwrap();
    assert_eq!((s, names(&a, &trace)), (StateId(2), vec!["b".to_owned()]));
}

#[test]
fn shortest_trace_prefers_fewer_events() {
    let a = gen(
        4,
        &[(0, "a", 1), (1, "b", 2), (2, "c", 3), (0, "d", 3)],
        &[],
        &[],
    );
    let (_, trace) = shortest_trace(&a, |s| s == StateId(3)).unwrap();
    assert_eq!(names(&a, &trace), ["d"]);
}

#[test]
fn determinize_subset_construction() {
    // The classic NFA for (a|b)*a: 0 -a-> 0, 0 -b-> 0, 0 -a-> 1 (marked).
    let a = gen(2, &[(0, "a", 0), (0, "b", 0), (0, "a", 1)], &[], &[1]);
    let d = determinize(&a).unwrap();
    assert!(d.is_deterministic());
    assert_eq!(d.num_states(), 2);
    assert_eq!(d.marked_states().len(), 1);
}

#[test]
fn project_hides_events_and_determinises() {
    let a = gen(3, &[(0, "tau", 1), (1, "a", 2), (0, "a", 2)], &[], &[2]);
    let keep = [a.alphabet().id("a").unwrap()];
    let p = project(&a, &keep).unwrap();
    assert_eq!(p.alphabet().len(), 1);
    assert_eq!(p.num_states(), 2);
    assert!(p.is_deterministic());
}

#[test]
fn inverse_project_self_loops_new_events() {
    let a = gen(2, &[(0, "a", 1)], &[], &[1]);
    let b = inverse_project(&a, &[EventInfo::new("x"), EventInfo::new("a")]).unwrap();
    assert_eq!(b.alphabet().len(), 2);
    assert_eq!(b.num_transitions(), 3);
}

/// Machine M: idle -start(c)-> work -done-> idle, work -break-> down -repair(c)-> idle.
#[test]
fn supcon_removes_states_that_uncontrollable_events_would_leave() {
    let plant = gen(
        3,
        &[
            (0, "start", 1),
            (1, "done", 0),
            (1, "break", 2),
            (2, "repair", 0),
        ],
        &["start", "repair"],
        &[0],
    );
    // Spec: "break" must never happen (it is in the spec's alphabet, on an unreachable
    // state only). It is uncontrollable, so the only way to avoid it is never to start:
    // the supervisor is the single idle state.
    let spec = gen(
        3,
        &[
            (0, "start", 1),
            (1, "done", 0),
            (0, "repair", 0),
            (2, "break", 2),
        ],
        &["start", "repair"],
        &[0],
    );
    let sup = supcon(&plant, &spec).unwrap();
    assert_eq!(sup.num_states(), 1);
    assert_eq!(sup.num_transitions(), 0);
    assert!(is_controllable(&plant, &sup).unwrap());
    // The spec itself is not controllable: after "start", "break" is disabled.
    let (trace, ev) = controllability_violation(&plant, &spec).unwrap().unwrap();
    assert_eq!(names(&plant, &trace), ["start"]);
    assert_eq!(plant.alphabet().name(ev), "break");
}

#[test]
fn supcon_of_a_controllable_nonblocking_spec_is_the_spec() {
    // Two machines feeding a one-slot buffer (Wonham's small factory without breakdowns).
    let m1 = gen(2, &[(0, "s1", 1), (1, "f1", 0)], &["s1"], &[0]);
    let m2 = gen(2, &[(0, "s2", 1), (1, "f2", 0)], &["s2"], &[0]);
    let buffer = gen(2, &[(0, "f1", 1), (1, "s2", 0)], &["s2"], &[0]);
    let plant = product(&[&m1, &m2]).unwrap();
    let sup = supcon(&plant, &buffer).unwrap();
    // Start M1 only when the buffer is empty: s1 is disabled while the buffer is full.
    assert!(is_controllable(&plant, &sup).unwrap());
    assert!(is_nonblocking(&sup));
    let closed = product(&[&plant, &buffer]).unwrap();
    assert!(
        !is_controllable(&plant, &closed).unwrap(),
        "an f1 into a full buffer is uncontrollable"
    );
    assert!(sup.num_states() < closed.num_states());
    assert!(language_included(&sup, &closed).unwrap());
}

#[test]
fn supcon_rejects_specification_events_missing_from_the_plant() {
    let plant = gen(2, &[(0, "a", 1)], &[], &[1]);
    let spec = gen(2, &[(0, "z", 1)], &[], &[1]);
    let err = supcon(&plant, &spec).unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::SpecAlphabet { .. }),
        "{err}"
    );
}

#[test]
fn supcon_can_be_empty() {
    // From the initial state an uncontrollable event leads to a blocking state.
    let plant = gen(3, &[(0, "u", 1), (0, "c", 2)], &["c"], &[2]);
    let spec = gen(2, &[(0, "c", 1)], &["c"], &[1]);
    let sup = supcon(&plant, &spec).unwrap();
    assert_eq!(sup.num_states(), 0);
    assert_eq!(sup.initial(), None);
}

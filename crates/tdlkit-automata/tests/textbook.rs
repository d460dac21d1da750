//! A textbook supervisory-control example, Wonham's "small factory" without breakdowns:
//! two machines `M1`, `M2` feed each other through a one-slot buffer.
//!
//! `Mi`: Idle (initial, marked) -αi (controllable, start)-> Working -βi (uncontrollable,
//! finish)-> Idle. The buffer spec `B` over {β1, α2}: empty (initial, marked) -β1-> full
//! -α2-> empty; β1 on a full buffer (overflow) and α2 on an empty one (underflow) are
//! forbidden. The supremal controllable sublanguage has 6 states and 8 transitions: M1 may
//! start only when the buffer is empty.

mod common;

use common::{gen, named_transitions};
use tdlkit_automata::{
    accessible, coaccessible, controllability_violation, generated_language_included,
    is_controllable, is_nonblocking, is_trim, language_equal, language_included, minimize, product,
    supcon, trim, Automaton,
};

fn machine(i: u32) -> Automaton {
    let alpha = format!("alpha{i}!");
    let beta = format!("beta{i}");
    gen(2, &[&alpha, &beta], &[(0, 0, 1), (1, 1, 0)], &[0])
}

fn buffer() -> Automaton {
    gen(2, &["beta1", "alpha2!"], &[(0, 0, 1), (1, 1, 0)], &[0])
}

#[test]
fn plant_is_the_interleaving_of_the_machines() {
    let plant = product(&[&machine(1), &machine(2)]).unwrap();
    assert_eq!(plant.num_states(), 4);
    assert_eq!(plant.num_transitions(), 8);
    assert_eq!(plant.marked_states().len(), 1);
    assert!(is_trim(&plant));
    assert!(is_nonblocking(&plant));
}

#[test]
fn supervisor_of_the_small_factory() {
    let plant = product(&[&machine(1), &machine(2)]).unwrap();
    let spec = buffer();
    let sup = supcon(&plant, &spec).unwrap();
    assert_eq!(sup.num_states(), 6);
    assert_eq!(sup.num_transitions(), 8);
    assert!(is_trim(&sup));
    assert!(is_controllable(&plant, &sup).unwrap());
    // The supervisor is minimal already, and its language lies inside plant ∩ spec.
    assert_eq!(minimize(&sup).unwrap().num_states(), 6);
    let closed_loop = product(&[&plant, &spec]).unwrap();
    assert!(language_included(&sup, &closed_loop).unwrap());
    // The spec itself (as a closed loop) is not controllable: M1 may finish into a full
    // buffer. The shortest violation: alpha1 beta1 alpha1, then beta1 is uncontrollable.
    let (trace, event) = controllability_violation(&plant, &closed_loop)
        .unwrap()
        .unwrap();
    let names: Vec<&str> = trace.iter().map(|&e| plant.alphabet().name(e)).collect();
    assert_eq!(names, ["alpha1", "beta1", "alpha1"]);
    assert_eq!(plant.alphabet().name(event), "beta1");
    // The supervisor never lets M1 start while the buffer is full: after alpha1 beta1,
    // alpha1 is disabled, alpha2 is not.
    let line = |events: &[&str]| {
        let mut names: Vec<&str> = events.to_vec();
        names.sort_unstable();
        names.dedup();
        let trans: Vec<(u32, u32, u32)> = events
            .iter()
            .enumerate()
            .map(|(i, e)| {
                (
                    i as u32,
                    names.binary_search(e).unwrap() as u32,
                    i as u32 + 1,
                )
            })
            .collect();
        gen(events.len() + 1, &names, &trans, &[])
    };
    assert!(!generated_language_included(&line(&["alpha1", "beta1", "alpha1"]), &sup).unwrap());
    assert!(generated_language_included(&line(&["alpha1", "beta1", "alpha2"]), &sup).unwrap());
    assert_eq!(named_transitions(&sup).len(), 8);
    assert!(language_equal(&sup, &trim(&sup)).unwrap());
}

#[test]
fn trim_removes_blocking_and_unreachable_parts() {
    // 0 -a-> 1 (marked), 0 -b-> 2 (dead end), 3 unreachable -a-> 1.
    let a = gen(4, &["a", "b"], &[(0, 0, 1), (0, 1, 2), (3, 0, 1)], &[1]);
    assert_eq!(accessible(&a).num_states(), 3);
    assert_eq!(coaccessible(&a).num_states(), 3);
    let t = trim(&a);
    assert_eq!(t.num_states(), 2);
    assert_eq!(t.num_transitions(), 1);
    assert!(!is_nonblocking(&a));
    assert!(is_nonblocking(&t));
    assert!(language_equal(&a, &t).unwrap());
}

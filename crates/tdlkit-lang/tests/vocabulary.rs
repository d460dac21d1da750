//! The prelude's signatures are the behaviour vocabulary's (`tdlkit_ir::vocabulary`): every
//! prelude process has a vocabulary entry with its name, parameters and events, and every
//! vocabulary entry marked `in_prelude` is a prelude process. The vocabulary is the home;
//! this test is what keeps `prelude.tdl` from drifting from it.

use tdlkit_automata::Scope;
use tdlkit_ir::vocabulary::{self, BEHAVIOURS};
use tdlkit_lang::Program;

#[test]
fn prelude_matches_vocabulary() {
    let p = Program::from_source("", "empty.tdl");
    assert!(!p.has_errors());
    let prelude: Vec<_> = p.processes().iter().filter(|d| d.from_prelude).collect();
    let names: Vec<&str> = prelude.iter().map(|d| d.name.as_str()).collect();
    let expected: Vec<&str> = BEHAVIOURS
        .iter()
        .filter(|b| b.in_prelude)
        .map(|b| b.name)
        .collect();
    assert_eq!(names, expected, "prelude processes vs vocabulary, in order");
    assert_eq!(tdlkit_lang::prelude::PROCESSES, expected.as_slice());
    for d in prelude {
        let b = vocabulary::behaviour(&d.name).expect("checked above");
        let params: Vec<(&str, Option<&str>, bool)> = d
            .params
            .iter()
            .map(|q| (q.name.as_str(), q.default.as_deref(), q.variadic))
            .collect();
        let want: Vec<(&str, Option<&str>, bool)> = b
            .params
            .iter()
            .map(|q| (q.name, q.default, q.variadic))
            .collect();
        assert_eq!(params, want, "{}: parameters", d.name);
        let events: Vec<(&str, bool, bool)> = d
            .events
            .iter()
            .map(|e| (e.name.as_str(), e.controllable, e.scope == Scope::Shared))
            .collect();
        let want: Vec<(&str, bool, bool)> = b
            .events
            .iter()
            .map(|e| (e.name, e.controllable, e.shared))
            .collect();
        assert_eq!(events, want, "{}: events", d.name);
        // Each failure cause is reported with an event into a failure state of the model.
        for f in b.failures {
            let e = d.events.iter().position(|e| e.name == f.event).unwrap();
            let into_failure = d.transitions.iter().any(|&(_, ev, to)| {
                ev == Some(e as u32)
                    && d.status[to as usize] == Some(tdlkit_automata::Status::Failure)
            });
            assert!(into_failure, "{}: {} is no failure event", d.name, f.event);
        }
    }
}

/// Retreat is built in but not in the prelude: the task file that uses it declares its
/// model, which must be the vocabulary's.
#[test]
fn campaigns_retreat_matches_vocabulary() {
    let p = Program::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/tdlkit/data/series/campaigns.tdl"
    ));
    let d = p
        .process("Retreat")
        .expect("campaigns.tdl declares Retreat");
    let b = vocabulary::behaviour("Retreat").unwrap();
    assert!(!b.in_prelude && !d.from_prelude);
    let events: Vec<(&str, bool, bool)> = d
        .events
        .iter()
        .map(|e| (e.name.as_str(), e.controllable, e.scope == Scope::Shared))
        .collect();
    let want: Vec<(&str, bool, bool)> = b
        .events
        .iter()
        .map(|e| (e.name, e.controllable, e.shared))
        .collect();
    assert_eq!(events, want);
    assert!(d.params.is_empty() && b.params.is_empty());
}

//! The example files load, check and compile.

use tdlkit_automata::Status;
use tdlkit_lang::{diag::codes, CompileOptions, Program};

fn example(name: &str) -> Program {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    Program::load(path)
}

#[test]
fn paper_tdl_holds_every_expression_and_all_compile() {
    let p = example("paper.tdl");
    let errors: Vec<_> = p.diagnostics().iter().filter(|d| d.is_error()).collect();
    assert!(
        errors.is_empty(),
        "{}",
        p.render_diagnostics(Default::default())
    );
    // The only warning is the paper's own `Init ; Bumper # (…)`.
    let codes_seen: Vec<&str> = p.diagnostics().iter().map(|d| d.code).collect();
    assert_eq!(codes_seen, vec![codes::MIXED_SEQUENCE]);
    let text = std::fs::read_to_string(format!(
        "{}/../../examples/paper.tdl",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    for e in [
        "GoTo_A(goal_1) ; GoTo_A(goal_2)",
        "Locate<landmark> : Servo(landmark)",
        "Explore_A || Explore_B",
        "GoTo || Detect",
        "GoTo_A(goal_1) # Follow_B(agent_A)",
        "LookFor<target> ;; Track(target)",
        "(GoTo_A(goal) # Detect_A) # (GoTo_B(goal) # Detect_B)",
        "Init ; (Bumper # (Plan<goal> ; (GoTo(goal) # Detect)))",
        "Init ; Bumper # (Plan<goal_i, door_i> :: ((GoTo(goal_i) ; Servo(door_i)) # Detect))",
    ] {
        assert!(text.contains(&format!(" := {e};")), "missing {e}");
    }
    assert_eq!(p.tasks().len(), 9);
    for t in p.tasks() {
        let c = p
            .compile(Some(&t.name), &CompileOptions::default())
            .unwrap();
        let a = &c.automaton;
        assert!(a.num_states() > 0, "{}", t.name);
        assert!(
            !a.states_with_status(Status::Failure).is_empty(),
            "{} can fail",
            t.name
        );
    }
    // The multi-room task reaches the bound of `::` with 3 copies.
    let c = p
        .compile(Some("MultiRoom"), &CompileOptions::default())
        .unwrap();
    assert!(!c.automaton.states_with_status(Status::Bound).is_empty());
    assert!(c
        .instances
        .iter()
        .any(|i| i.name == "GoTo1[3]" && i.copy() == Some(3)));
    // `;;` never succeeds.
    let c = p
        .compile(Some("LookTrack"), &CompileOptions::default())
        .unwrap();
    assert!(c.automaton.states_with_status(Status::Success).is_empty());
}

#[test]
fn glyphs_and_custom_processes() {
    let g = example("glyphs.tdl");
    assert!(
        g.diagnostics().is_empty(),
        "{}",
        g.render_diagnostics(Default::default())
    );
    let p = example("paper.tdl");
    let a = g
        .compile(Some("Agent"), &CompileOptions::default())
        .unwrap();
    let b = p
        .compile(Some("Agent"), &CompileOptions::default())
        .unwrap();
    assert!(tdlkit_automata::language_equal(&a.automaton, &b.automaton).unwrap());
    let c = example("custom.tdl");
    assert!(
        c.diagnostics().is_empty(),
        "{}",
        c.render_diagnostics(Default::default())
    );
    let d = c.compile(None, &CompileOptions::default()).unwrap();
    assert!(d.automaton.alphabet().id("Dock1.dock_failed").is_some());
    assert!(d.automaton.alphabet().id("self.obst").is_some());
}

#[test]
fn fallback_tdl_checks_clean_and_every_task_can_succeed_and_fail() {
    let p = example("fallback.tdl");
    assert!(
        p.diagnostics().is_empty(),
        "{}",
        p.render_diagnostics(Default::default())
    );
    for t in ["Patient", "Retry", "Hurry", "Guarded"] {
        let a = p
            .compile(Some(t), &CompileOptions::default())
            .unwrap()
            .automaton;
        let statuses: Vec<Status> = (0..a.num_states())
            .filter_map(|s| a.status(tdlkit_automata::StateId(s as u32)))
            .collect();
        assert!(statuses.contains(&Status::Success), "{t}");
        assert!(statuses.contains(&Status::Failure), "{t}");
    }
}

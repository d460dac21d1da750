//! Smoke timings for the benchmarks of the issue (the targets are for release builds:
//! compile the multi-room task with `--copies 3` ≤ 50 ms, check a 1 MB file ≤ 100 ms).
//! The asserts here are loose so debug builds pass; the times are printed.

use std::time::Instant;

use tdlkit_lang::{CompileOptions, Program};

const MULTI_ROOM: &str =
    "MultiRoom := Init ; Bumper # (Plan<goal_i, door_i> :: ((GoTo(goal_i) ; Servo(door_i)) # Detect));";

#[test]
fn multi_room_compiles_quickly() {
    let p = Program::from_source(MULTI_ROOM, "multi.tdl");
    let t = Instant::now();
    let c = p.compile(None, &CompileOptions::default()).unwrap();
    let dt = t.elapsed();
    println!(
        "multi-room, 3 copies: {} states, {} transitions in {dt:?}",
        c.automaton.num_states(),
        c.automaton.num_transitions()
    );
    assert!(dt.as_secs_f64() < 5.0);
}

#[test]
fn a_megabyte_checks_quickly() {
    let mut src = String::new();
    let mut i = 0;
    while src.len() < 1_000_000 {
        src.push_str(&format!(
            "// task {i}\nT{i} := Init ; (Bumper # (Plan<goal> ; (GoTo_A(goal) # Detect_A))) ; Servo(door_{i});\n"
        ));
        if i % 10 == 0 {
            src.push_str(&format!(
                "process P{i}(x = 1) {{\n  shared obst;\n  initial idle;\n  idle -start-> run;\n  run -obst-> run;\n  run -done-> ok;\n  run -fault-> bad;\n  success ok;\n  failure bad;\n}}\n"
            ));
        }
        i += 1;
    }
    let t = Instant::now();
    let p = Program::from_source(&src, "big.tdl");
    let dt = t.elapsed();
    println!(
        "checked {} bytes, {} tasks in {dt:?}",
        src.len(),
        p.tasks().len()
    );
    assert!(!p.has_errors());
    assert!(dt.as_secs_f64() < 10.0);
}

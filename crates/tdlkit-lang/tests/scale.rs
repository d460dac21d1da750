//! The inputs of the front end's benchmarks (`bench/bench_pipeline.py`), checked for what
//! they produce: the multi-room task with `--copies 3`, and a 1 MB file. Their times are
//! measured there, not asserted here.

use tdlkit_lang::{CompileOptions, Program};

const MULTI_ROOM: &str =
    "MultiRoom := Init ; Bumper # (Plan<goal_i, door_i> :: ((GoTo(goal_i) ; Servo(door_i)) # Detect));";

#[test]
fn the_multi_room_task_compiles_to_its_three_copy_supervisor() {
    let p = Program::from_source(MULTI_ROOM, "multi.tdl");
    let c = p.compile(None, &CompileOptions::default()).unwrap();
    // The size bench_pipeline.py reports for the same task.
    assert_eq!(c.automaton.num_states(), 20_255);
    let copies: std::collections::BTreeSet<_> =
        c.instances.iter().filter_map(|i| i.copy()).collect();
    assert_eq!(copies.into_iter().collect::<Vec<_>>(), vec![1, 2, 3]);
}

#[test]
fn a_megabyte_of_tasks_checks_clean() {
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
    let p = Program::from_source(&src, "big.tdl");
    assert!(!p.has_errors());
    assert_eq!(p.tasks().len(), i as usize);
}

//! `::` with many slots: the paper's MultiRoom (aalborg-d1, Robuter, seed 1) monolithic
//! (k = 3) and hybrid with k = 3, 8, 32 slots: states of the explicit parts and
//! nanoseconds per event replaying the run's trace (own moves and reports, ε included).
//!
//! `cargo run --release -p tdlkit-exec --example bench_async [-- --events N --slots K]`
//! (`--slots 0`: the monolithic automaton only)

use std::time::Instant;

use tdlkit_exec::Supervisor;
use tdlkit_lang::{CompileOptions, Program};

#[path = "shared/replay.rs"]
mod shared;
use shared::{executor_with, replay, root, script, supervise, supervise_with_limit};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let min_events: usize = a
        .iter()
        .position(|x| x == "--events")
        .and_then(|i| a.get(i + 1)?.parse().ok())
        .unwrap_or(1_000_000);
    let prog = Program::load(root().join("examples/paper.tdl"));
    let o = CompileOptions::default();
    let only: Option<u32> = a
        .iter()
        .position(|x| x == "--slots")
        .and_then(|i| a.get(i + 1)?.parse().ok());
    for k in [0u32, 3, 8, 32] {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        // k = 0: the monolithic automaton (its bound is o.copies = 3).
        let t0 = Instant::now();
        let probe = if k == 0 {
            supervise(&prog, Some("MultiRoom"), &o, false).unwrap()
        } else {
            supervise_with_limit(&prog, Some("MultiRoom"), &o, k).unwrap()
        };
        let build_ms = t0.elapsed().as_secs_f64() * 1e3;
        // Fresh supervisors from a copy of the compiled task (not timed).
        let compiled = probe.compiled().cloned();
        let opts_k = CompileOptions {
            copies: k,
            ..o.clone()
        };
        let hybrid = (k > 0).then(|| prog.compile_hybrid(Some("MultiRoom"), &opts_k).unwrap());
        let make = || -> Supervisor {
            match (&compiled, &hybrid) {
                (Some(c), _) => Supervisor::new(c.clone()),
                (_, Some(h)) => Supervisor::hybrid(h.clone()),
                _ => unreachable!(),
            }
        };
        let states = match (&compiled, &hybrid) {
            (Some(c), _) => c.automaton.num_states(),
            (_, Some(h)) => h.part_states(),
            _ => unreachable!(),
        };
        let run = executor_with(&prog, make(), "aalborg-d1.toml", "robuter", 300.0).run();
        let steps = script(&probe, &run);
        let (_, ns_per_event) = replay(&make, &steps, min_events);
        println!(
            "{{\"task\": \"MultiRoom\", \"form\": \"{}\", \"slots\": {}, \"states\": {states}, \"instances\": {}, \"build_ms\": {build_ms:.2}, \"status\": \"{}\", \"trace\": {}, \"ns_per_event\": {:.1}}}",
            if k == 0 { "monolithic" } else { "hybrid" },
            if k == 0 { 3 } else { k },
            probe.instances().len(),
            run.summary.status,
            steps.len(),
            ns_per_event,
        );
    }
}

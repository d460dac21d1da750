//! The executor's core, timed: nanoseconds per event through `Supervisor::report`,
//! `next_own_move` and `take`, and microseconds per executor tick of a 100-behaviour
//! network.
//!
//! `cargo run --release -p tdlkit-exec --example bench_events [-- --events N --ticks N
//! --only-ticks]`
//!
//! For each task, a real run of the executor (built-in behaviours, seed 1) gives a trace;
//! the trace is then replayed on a fresh supervisor again and again: every controllable
//! entry is the supervisor's own move (`next_own_move` + `take`, ε-moves in between), every
//! uncontrollable one a `report(instance, label)`. The time per trace entry includes the
//! ε-moves and the own-move search. Supervisors are built outside the timed region.
//! Prints one JSON object per line.

use std::time::Instant;

use tdlkit_exec::{Executor, Supervisor};
use tdlkit_lang::{CompileOptions, Program};

#[path = "shared/replay.rs"]
mod shared;
use shared::{executor_with, replay, root, script, supervise};

fn executor(
    prog: &Program,
    task: &str,
    hybrid: bool,
    world: &str,
    plat: &str,
    max_time: f64,
) -> Executor {
    let sup = supervise(prog, Some(task), &CompileOptions::default(), hybrid).expect("compiles");
    executor_with(prog, sup, world, plat, max_time)
}

fn arg(name: &str, default: usize) -> usize {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let min_events = arg("--events", 2_000_000);
    let ticks = arg("--ticks", 2_000);
    let campaigns = Program::load(root().join("python/tdlkit/data/series/campaigns.tdl"));
    let network = Program::load(root().join("bench/network.tdl"));
    assert!(!campaigns.has_errors() && !network.has_errors());
    let cases: [(&Program, &str, bool, &str, &str); 5] = [
        (&campaigns, "Agent", false, "grasp-lab.toml", "labmate"),
        (&campaigns, "Agent", true, "grasp-lab.toml", "labmate"),
        (&campaigns, "MultiRoom", false, "aalborg-d1.toml", "robuter"),
        (&campaigns, "MultiRoom", true, "aalborg-d1.toml", "robuter"),
        (&network, "Quick", true, "grasp-lab.toml", "labmate"),
    ];
    let only_ticks = std::env::args().any(|a| a == "--only-ticks");
    for (prog, task, hybrid, world, plat) in cases {
        if only_ticks {
            break;
        }
        let ex = executor(prog, task, hybrid, world, plat, 300.0);
        let run = ex.run();
        let probe = supervise(prog, Some(task), &CompileOptions::default(), hybrid).unwrap();
        let steps = script(&probe, &run);
        // Fresh supervisors from a copy of the compiled task (compiling is not timed, and
        // copying is much cheaper than compiling again).
        let opts = CompileOptions::default();
        let compiled = (!hybrid).then(|| prog.compile(Some(task), &opts).unwrap());
        let split = hybrid.then(|| prog.compile_hybrid(Some(task), &opts).unwrap());
        let make = || match (&compiled, &split) {
            (Some(c), _) => Supervisor::new(c.clone()),
            (_, Some(h)) => Supervisor::hybrid(h.clone()),
            _ => unreachable!(),
        };
        let (events, ns) = replay(&make, &steps, min_events);
        println!(
            "{{\"bench\": \"events\", \"task\": \"{task}\", \"form\": \"{}\", \"status\": \"{}\", \"trace\": {}, \"events\": {events}, \"ns_per_event\": {ns:.1}}}",
            if hybrid { "hybrid" } else { "monolithic" },
            run.summary.status,
            steps.len(),
        );
    }
    // An idle supervisor: `next_own_move` when nothing is enabled (every tick of a
    // network whose behaviours are all running).
    let mut sup = supervise(&network, Some("Network"), &CompileOptions::default(), true).unwrap();
    while let Some((e, m)) = sup.next_own_move() {
        sup.take(e, m);
    }
    let n = 10_000_000u32;
    let t0 = Instant::now();
    let mut none = 0u32;
    for _ in 0..n {
        none += u32::from(std::hint::black_box(&sup).next_own_move().is_none());
    }
    let idle = t0.elapsed().as_nanos() as f64 / n as f64;
    assert_eq!(none, n);
    println!("{{\"bench\": \"idle\", \"task\": \"Network\", \"ns_per_call\": {idle:.1}}}");
    // Executor ticks of the network (all 101 behaviours running), no Python.
    let mut ex = executor(&network, "Network", true, "grasp-lab.toml", "labmate", 1e9);
    ex.tick();
    let t0 = Instant::now();
    for _ in 0..ticks {
        assert!(!ex.tick(), "the network ended early");
    }
    let us = t0.elapsed().as_secs_f64() * 1e6 / ticks as f64;
    println!("{{\"bench\": \"tick\", \"task\": \"Network\", \"ticks\": {ticks}, \"us_per_tick\": {us:.2}}}");
}

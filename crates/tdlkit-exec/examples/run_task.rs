//! Runs a task from the command line, for profiling the executor without Python:
//! `cargo run --release -p tdlkit-exec --example run_task -- FILE TASK WORLD PLATFORM SEED`.
use tdlkit_exec::{run_builtin, AgentConfig, RunConfig};
use tdlkit_lang::{CompileOptions, Program};
use tdlkit_sim::{platform, World};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let program = Program::load(&a[0]);
    assert!(
        !program.has_errors(),
        "{}",
        program.render_diagnostics(Default::default())
    );
    let compiled = program
        .compile(Some(&a[1]), &CompileOptions::default())
        .expect("compiles");
    let world = World::load(&a[2]).expect("world");
    let start = world.default_start();
    let goal = world.default_goal();
    let config = RunConfig {
        seed: a.get(4).map_or(1, |s| s.parse().unwrap()),
        goal,
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform(&a[3]).unwrap(),
            start,
        }],
        ..RunConfig::default()
    };
    let t = std::time::Instant::now();
    let r = run_builtin(&program, compiled, world, config).expect("starts");
    let wall = t.elapsed().as_secs_f64();
    for e in &r.trace {
        println!(
            "{:7.1} {:14} {} {}",
            e.t,
            format!("{:?}", e.kind),
            e.event,
            e.note.clone().unwrap_or_default()
        );
    }
    println!("{}", serde_json::to_string_pretty(&r.summary).unwrap());
    println!("wall {wall:.3}s for {} ticks", r.supervisor.len());
}

//! What the executor benchmarks share: a seeded run with built-in behaviours, its trace as
//! a script, and the timed replay of that script on fresh supervisors.

use std::time::Instant;

use tdlkit_exec::{AgentConfig, Executor, Kind, RunConfig, RunResult, Supervisor};
use tdlkit_lang::{Instance, Program};

#[path = "../../tests/common/mod.rs"]
mod common;
#[allow(unused_imports)]
pub use common::{supervise, supervise_with_limit};
use tdlkit_sim::{platform, Behaviour, World};

pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An executor of `sup` on `plat` in the shipped `python/tdlkit/data/worlds/<world>`, seed 1, built-in behaviours, no
/// samples.
pub fn executor_with(
    _prog: &Program,
    sup: Supervisor,
    world: &str,
    plat: &str,
    max_time: f64,
) -> Executor {
    let world = World::load(root().join("python/tdlkit/data/worlds").join(world)).expect("world");
    let config = RunConfig {
        seed: 1,
        max_time,
        goal: world.default_goal(),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform(plat).unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..RunConfig::default()
    };
    let mut factory = |inst: &Instance| -> Result<Box<dyn Behaviour>, String> {
        tdlkit_sim::builtin(&inst.process).map_err(|e| e.to_string())
    };
    Executor::with_supervisor(sup, world, config, &mut factory).expect("starts")
}

/// `Some((instance, label))` for a reported event, `None` for the supervisor's own.
pub type Step = Option<(u32, String)>;

/// The accepted entries of `run`'s trace as a script for `sup`.
pub fn script(sup: &Supervisor, run: &RunResult) -> Vec<Step> {
    run.trace
        .iter()
        .filter(|e| e.kind != Kind::Unexpected)
        .map(|e| match e.kind {
            Kind::Controllable => None,
            _ => {
                let id = sup.alphabet().id(&e.event).expect("an event of the task");
                let label = sup.alphabet().info(id).label.clone().expect("a label");
                let inst = e.instance.as_deref().and_then(|n| sup.instance_index(n));
                Some((inst.expect("reported by an instance"), label))
            }
        })
        .collect()
}

/// Replays `steps` on fresh supervisors until `min_events`; returns (events, ns/event).
pub fn replay(make: &dyn Fn() -> Supervisor, steps: &[Step], min_events: usize) -> (usize, f64) {
    let mut events = 0usize;
    let mut nanos = 0u128;
    while events < min_events {
        let mut sup = make();
        let t0 = Instant::now();
        for s in steps {
            match s {
                None => loop {
                    let (e, m) = sup.next_own_move().expect("an own move");
                    sup.take(e, m);
                    if !e.is_epsilon() {
                        break;
                    }
                },
                Some((i, label)) => {
                    sup.report(*i, label).expect("enabled");
                }
            }
        }
        // The settling after the last event (ε-moves into the final state).
        while let Some((e, m)) = sup.next_own_move() {
            sup.take(e, m);
        }
        nanos += t0.elapsed().as_nanos();
        assert!(sup.is_final());
        events += steps.len();
    }
    (events, nanos as f64 / events as f64)
}

//! `::` at run time: the hybrid supervisor's slots are the executor's safety limit, not the
//! analysis bound. A process that succeeds at once, five times, spawns five long `Wait`s
//! that are live together: with 3 slots the run ends in `bound` at the 4th spawn, with the
//! limit 8 it succeeds, and the 4th and 5th copies' events are named by their slots.

mod common;
use common::{supervise, supervise_with_limit};
use tdlkit_exec::{AgentConfig, Executor, RunConfig, RunResult};
use tdlkit_ir::RunStatus;
use tdlkit_lang::{CompileOptions, Instance, Program};
use tdlkit_sim::{platform, Behaviour, BehaviourError, Observation, Params, Step, World};

/// Succeeds (`more`) on its first `n` starts, then fails (`over`).
#[derive(Debug, Default)]
struct Burst {
    starts: u32,
    running: bool,
}

impl Behaviour for Burst {
    fn name(&self) -> &'static str {
        "Burst"
    }
    fn start(&mut self, _: &Params) -> Result<(), BehaviourError> {
        self.starts += 1;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, _: &Observation<'_>, _: f64) -> Step {
        if !std::mem::take(&mut self.running) {
            return Step::default();
        }
        Step {
            events: vec![if self.starts <= 5 { "more" } else { "over" }],
            ..Step::default()
        }
    }
    fn stop(&mut self) {
        self.running = false;
    }
}

const SRC: &str = "
process Burst { events start; initial idle; idle -start-> busy; busy -more-> again;
  busy -over-> none; success again; failure none; }
Fan := Burst<v> :: Wait(3);
";

fn run(sup: tdlkit_exec::Supervisor) -> RunResult {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let world = World::load(root.join("python/tdlkit/data/worlds/grasp-lab.toml")).unwrap();
    let config = RunConfig {
        seed: 1,
        max_time: 30.0,
        goal: world.default_goal(),
        agents: vec![AgentConfig {
            name: "self".into(),
            platform: platform("labmate").unwrap(),
            start: world.default_start(),
        }],
        sample_every: 0,
        ..RunConfig::default()
    };
    let mut factory = |inst: &Instance| -> Result<Box<dyn Behaviour>, String> {
        if inst.process == "Burst" {
            Ok(Box::new(Burst::default()))
        } else {
            tdlkit_sim::builtin(&inst.process).map_err(|e| e.to_string())
        }
    };
    Executor::with_supervisor(sup, world, config, &mut factory)
        .unwrap()
        .run()
}

fn events(r: &RunResult) -> Vec<&str> {
    r.trace.iter().map(|e| e.event.as_str()).collect()
}

#[test]
fn more_live_copies_than_the_analysis_bound_need_the_safety_limit() {
    let prog = Program::from_source(SRC, "fan.tdl");
    let errors: Vec<_> = prog.diagnostics().iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    let o = CompileOptions::default();
    assert_eq!(o.copies, 3);
    // The analysis bound: monolithic and hybrid alike stop at the 4th spawn.
    for hybrid in [false, true] {
        let sup = supervise(&prog, Some("Fan"), &o, hybrid).unwrap();
        assert_eq!(sup.is_hybrid(), hybrid);
        let r = run(sup);
        assert_eq!(r.summary.status, RunStatus::Bound, "{:?}", events(&r));
        assert!(events(&r).contains(&"Wait1[3].start"));
        assert!(!events(&r).iter().any(|e| e.starts_with("Wait1[4]")));
    }
    // The safety limit 8: five copies live at once, the task succeeds.
    let sup = supervise_with_limit(&prog, Some("Fan"), &o, 8).unwrap();
    assert!(sup.is_hybrid());
    assert_eq!(sup.instances().len(), 1 + 8);
    let r = run(sup);
    assert_eq!(r.summary.status, RunStatus::Success, "{:?}", events(&r));
    let ev = events(&r);
    for j in 1..=5 {
        for label in ["start", "done"] {
            let name = format!("Wait1[{j}].{label}");
            assert!(ev.contains(&name.as_str()), "{name} missing: {ev:?}");
        }
    }
    assert!(!ev.iter().any(|e| e.starts_with("Wait1[6]")), "{ev:?}");
    // All five Waits were live together: every start before the first done.
    let last_start = ev.iter().rposition(|e| e.ends_with("].start")).unwrap();
    let first_done = ev.iter().position(|e| e.ends_with("].done")).unwrap();
    assert!(last_start < first_done, "{ev:?}");
    assert_eq!(ev.iter().filter(|e| **e == "Burst1.over").count(), 1);
    // Three copies at a time are run the same by either limit.
    let few = "
process Burst { events start; initial idle; idle -start-> busy; busy -more-> again;
  busy -over-> none; success again; failure none; }
Fan := Burst<v> :: Wait(0.2);
";
    let prog = Program::from_source(few, "few.tdl");
    let a = run(supervise(&prog, Some("Fan"), &o, false).unwrap());
    let b = run(supervise_with_limit(&prog, Some("Fan"), &o, 32).unwrap());
    assert_eq!(a.summary.status, RunStatus::Success, "{:?}", events(&a));
    assert_eq!(events(&a), events(&b));
}

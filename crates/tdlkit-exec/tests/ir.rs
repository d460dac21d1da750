//! The compiled task as a value: its JSON form is lossless (every example task, both forms),
//! a task read back runs the same trace as the one compiled in memory, arguments arrive
//! typed, and a malformed file is an error, never a panic.

use std::path::PathBuf;

mod common;

use tdlkit_exec::{Executor, RunResult, Supervisor};
use tdlkit_ir::{from_json, Arg, CompiledTask};
use tdlkit_lang::{CompileOptions, Form, Instance, Program};
use tdlkit_sim::Behaviour;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn examples() -> Vec<(Program, String)> {
    let mut out = Vec::new();
    for f in std::fs::read_dir(root().join("examples")).unwrap() {
        let path = f.unwrap().path();
        if path.extension().is_some_and(|e| e == "tdl") {
            let p = Program::load(&path);
            if p.has_errors() {
                continue;
            }
            let names: Vec<String> = p.tasks().iter().map(|t| t.name.clone()).collect();
            for n in names {
                out.push((Program::load(&path), n));
            }
        }
    }
    out
}

#[test]
fn the_json_form_is_lossless_for_every_example_task_in_both_forms() {
    let opts = CompileOptions::default();
    let mut checked = 0;
    for (p, task) in examples() {
        for form in [Form::Monolithic, Form::Hybrid] {
            let Ok(c) = p.compile_task(Some(&task), &opts, form) else {
                continue;
            };
            let text = c.to_json();
            let back = from_json(&text).unwrap_or_else(|e| panic!("{task}: {e}"));
            assert_eq!(back.to_json(), text, "{task} {form:?}");
            assert_eq!(back.instances(), c.instances());
            assert_eq!(back.processes(), c.processes());
            match (&c, &back) {
                (CompiledTask::Monolithic(a), CompiledTask::Monolithic(b)) => {
                    assert_eq!(a.automaton, b.automaton);
                    assert_eq!(a.provenance, b.provenance);
                }
                (CompiledTask::Hybrid(a), CompiledTask::Hybrid(b)) => {
                    assert_eq!(a.alphabet, b.alphabet);
                    assert_eq!(a.nodes, b.nodes);
                    assert_eq!(a.parts.len(), b.parts.len());
                }
                _ => panic!("{task}: the form changed"),
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} compiled tasks checked");
}

fn run(task: CompiledTask, world: &str, plat: &str, seed: u64) -> RunResult {
    let world = common::world(world);
    let config = common::one_robot(&world, plat, seed, 200.0);
    let mut factory = |inst: &Instance| -> Result<Box<dyn Behaviour>, String> {
        tdlkit_sim::builtin(&inst.process).map_err(|e| e.to_string())
    };
    Executor::with_supervisor(Supervisor::from_task(task), world, config, &mut factory)
        .unwrap()
        .run()
}

#[test]
fn a_task_read_back_from_json_runs_the_same_trace_without_its_source() {
    let p = Program::load(root().join("examples/paper.tdl"));
    let cases = [
        ("Agent", Form::Monolithic, "grasp-lab.toml", "labmate"),
        ("MultiRoom", Form::Hybrid, "aalborg-d1.toml", "robuter"),
    ];
    for (task, form, world, plat) in cases {
        let c = p
            .compile_task(Some(task), &CompileOptions::default(), form)
            .unwrap();
        let shipped = from_json(&c.to_json()).unwrap();
        let a = run(c, world, plat, 4);
        let b = run(shipped, world, plat, 4);
        assert!(a.trace.len() > 5, "{task}: {} entries", a.trace.len());
        assert_eq!(
            serde_json::to_string(&a.trace).unwrap(),
            serde_json::to_string(&b.trace).unwrap(),
            "{task}"
        );
        assert_eq!(a.summary.status, b.summary.status);
        // Times are integer ticks of 0.1 s, printed exactly (not `0.8999999999999999`).
        for e in &a.trace {
            let text = format!("{}", e.t);
            assert!(
                text.split('.').nth(1).is_none_or(|d| d.len() == 1),
                "{text}"
            );
        }
        let end = format!("{}", a.summary.sim_time);
        assert!(end.split('.').nth(1).is_none_or(|d| d.len() == 1), "{end}");
    }
}

#[test]
fn arguments_arrive_typed_with_their_escapes_read_once() {
    let src = r#"task T(g) = GoTo(g) ; Follow("door\"7") ; GoTo((1, 2.5)) ; Wait(3);
A := T((4, 5, 0.5));"#;
    let p = Program::from_source(src, "t.tdl");
    assert!(
        !p.has_errors(),
        "{}",
        p.render_diagnostics(Default::default())
    );
    let c = p
        .compile_task(Some("A"), &CompileOptions::default(), Form::Monolithic)
        .unwrap();
    let args: Vec<&[Arg]> = c.instances().iter().map(|i| &i.args[..]).collect();
    assert_eq!(args[0], &[Arg::Pose([4.0, 5.0, 0.5])]);
    assert_eq!(args[1], &[Arg::Text("door\"7".into())]);
    assert_eq!(args[2], &[Arg::Point([1.0, 2.5])]);
    assert_eq!(args[3], &[Arg::Number(3.0)]);
    // Each leaf knows where it was written, without the source map.
    assert_eq!((c.instances()[1].line, c.instances()[1].column), (1, 23));
}

#[test]
fn malformed_compiled_tasks_are_errors_naming_the_field() {
    let p = Program::load(root().join("examples/paper.tdl"));
    let c = p
        .compile_task(Some("Agent"), &CompileOptions::default(), Form::Monolithic)
        .unwrap();
    let good: serde_json::Value = serde_json::from_str(&c.to_json()).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        f(&mut v);
        from_json(&v.to_string()).unwrap_err()
    };
    let e = with(&|v| v["instances"][0]["events"][0] = 99_999.into());
    assert_eq!(e.field.as_deref(), Some("instances[0].events[0]"));
    let e = with(&|v| v["provenance"][1][0] = serde_json::json!([0, 77]));
    assert_eq!(e.field.as_deref(), Some("provenance[1][0]"));
    let e = with(&|v| v["instances"][0]["process"] = "Nope".into());
    assert_eq!(e.field.as_deref(), Some("instances[0].process"));
    let e = with(&|v| v["version"] = 2.into());
    assert_eq!(e.field.as_deref(), Some("version"));
    let e = with(&|v| v["format"] = "tdlkit-automaton".into());
    assert_eq!(e.field.as_deref(), Some("format"));
    let e = with(&|v| v["processes"][0]["transitions"][0] = serde_json::json!([0, 40, 0]));
    assert!(e
        .field
        .as_deref()
        .unwrap()
        .starts_with("processes[0].transitions"));
    let e = from_json("{\"format\": ").unwrap_err();
    assert!(e.position.is_some());

    // Every truncation and a sweep of single-byte changes: an error or a task, no panic.
    let text = c.to_json();
    let bytes = text.as_bytes();
    for cut in (0..bytes.len()).step_by(97) {
        let _ = from_json(&String::from_utf8_lossy(&bytes[..cut]));
    }
    for (k, at) in (0..bytes.len()).step_by(61).enumerate() {
        let mut b = bytes.to_vec();
        b[at] = b"0]9,\"x{"[k % 7];
        if let Ok(t) = from_json(&String::from_utf8_lossy(&b)) {
            // What reads must also start: a supervisor over it never panics.
            let _ = Supervisor::from_task(t).describe();
        }
    }
}

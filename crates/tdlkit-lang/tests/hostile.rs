//! Hostile input never crashes or hangs: empty files, invalid UTF-8, deep nesting, long
//! sequences, truncated declarations, recursive tasks, and a bounded fuzz run over random
//! bytes and mutations of the examples. Crash inputs found are kept in `REGRESSIONS`.

use std::time::{Duration, Instant};

use proptest::prelude::*;
use tdlkit_lang::diag::codes;
use tdlkit_lang::{format_source, CompileOptions, MemLoader, Program, TreeFormat};

/// Runs the whole front end on `bytes`; compiles every task when there is no error, under
/// a small state limit so the run stays bounded.
fn run(bytes: &[u8]) -> Program {
    let p = Program::from_bytes_with(bytes, "fuzz.tdl", &mut MemLoader::default());
    let _ = p.render_diagnostics(Default::default());
    let _ = p.diagnostics_json();
    let f = format_source(bytes, "fuzz.tdl");
    if let Some(text) = &f.text {
        // The formatter's output parses again, and is a fixed point.
        let g = format_source(text.as_bytes(), "fuzz.tdl");
        assert_eq!(
            g.text.as_deref(),
            Some(text.as_str()),
            "fmt is not idempotent on {:?}",
            String::from_utf8_lossy(bytes)
        );
    }
    let opts = CompileOptions {
        max_states: 20_000,
        copies: 2,
        ..Default::default()
    };
    for t in p.tasks() {
        let _ = p.tree(Some(&t.name), TreeFormat::Text);
        if !p.has_errors() {
            let _ = p.compile(Some(&t.name), &opts);
        }
    }
    p
}

fn quick<F: FnOnce() -> R, R>(what: &str, f: F) -> R {
    let t = Instant::now();
    let r = f();
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "{what} took {:?}",
        t.elapsed()
    );
    r
}

#[test]
fn empty_file() {
    let p = run(b"");
    assert!(p.diagnostics().is_empty());
    assert_eq!(
        p.compile(None, &CompileOptions::default()).unwrap_err()[0].code,
        codes::NO_SUCH_TASK
    );
    let p = run(b"   \n// only a comment\n/* and another */");
    assert!(p.diagnostics().is_empty());
}

#[test]
fn invalid_utf8() {
    for bytes in [
        &b"\xff"[..],
        b"A := Init;\xc3",
        b"\xe2\x88\xa5\xe2",
        b"A := GoTo(\"\xfe\");",
    ] {
        let p = run(bytes);
        assert_eq!(p.diagnostics()[0].code, codes::INVALID_UTF8);
    }
}

#[test]
fn twenty_thousand_nested_parentheses() {
    let n = 20_000;
    let src = format!("A := {}Init{};", "(".repeat(n), ")".repeat(n));
    let p = quick("nested parens", || run(src.as_bytes()));
    assert!(p.diagnostics().iter().any(|d| d.code == codes::TOO_DEEP));
    let src = format!("A := {}Init;", "(Init ; ".repeat(n));
    quick("unclosed nested parens", || run(src.as_bytes()));
    let src = format!("A := {}Init;", "Plan<g> :: ".repeat(n));
    let p = quick("binder chain", || run(src.as_bytes()));
    assert!(p.diagnostics().iter().any(|d| d.code == codes::TOO_DEEP));
    // `;` and `?` alternating nest one level per change (`((A ; B) ? C) ; D …`).
    let src = format!("A := {}Init;", "Init ; Wait ? ".repeat(n));
    let p = quick("alternating ; and ?", || run(src.as_bytes()));
    assert!(p.diagnostics().iter().any(|d| d.code == codes::TOO_DEEP));
    // Below the limit it compiles.
    let src = format!("A := {}Init;", "Init ; Wait ? ".repeat(60));
    let p = quick("60 alternations", || run(src.as_bytes()));
    assert!(!p.has_errors());
    assert!(p.compile(None, &CompileOptions::default()).is_ok());
}

#[test]
fn twenty_thousand_term_sequence() {
    let src = format!("A := {}Init;", "Init ; ".repeat(20_000));
    let p = quick("long sequence", || Program::from_source(&src, "long.tdl"));
    assert!(p.diagnostics().is_empty());
    let c = quick("compile long sequence", || {
        p.compile(None, &CompileOptions::default()).unwrap()
    });
    assert_eq!(c.instances.len(), 20_001);
    assert_eq!(c.instances[20_000].name, "Init20001");
    let src = format!("A := {}Init;", "Init # ".repeat(20_000));
    let p = quick("long disabling chain", || {
        Program::from_source(&src, "long.tdl")
    });
    let e = quick("compile long disabling chain", || {
        p.compile(
            None,
            &CompileOptions {
                max_states: 100_000,
                ..Default::default()
            },
        )
    });
    // Each step of the chain grows the product, within the limit or with E0020.
    if let Err(e) = e {
        assert_eq!(e[0].code, codes::TOO_LARGE);
    }
}

#[test]
fn truncated_declarations() {
    for src in [
        "process",
        "process P",
        "process P(",
        "process P(a,",
        "process P {",
        "process P { initial",
        "process P { a -",
        "process P { a -e",
        "process P { a -e->",
        "A :=",
        "A := Init ;",
        "A := (Init",
        "A := Init<",
        "A := Init<x",
        "A := GoTo(",
        "A := GoTo((1,",
        "task",
        "task T",
        "task T(",
        "task T(a) =",
        "import",
        "import \"x",
        "A := Locate<l> :",
        "A := R ;;",
        "/*",
        "\"",
    ] {
        let p = quick(src, || run(src.as_bytes()));
        assert!(
            p.has_errors() || src == "A := Init ;",
            "{src}: {:?}",
            p.diagnostics()
        );
    }
}

#[test]
fn recursive_tasks() {
    let p = run(b"A := B ; Init;\nB := C || Init;\nC := A # Init;\nD := D;");
    let n = p
        .diagnostics()
        .iter()
        .filter(|d| d.code == codes::RECURSIVE_TASK)
        .count();
    assert_eq!(n, 2);
    // A long chain of tasks is fine to check; compiling stops at the nesting limit.
    let mut src = String::new();
    for i in 0..5000 {
        src.push_str(&format!("T{i} := T{} ; Init;\n", i + 1));
    }
    src.push_str("T5000 := Init;\n");
    let p = quick("task chain", || Program::from_source(&src, "chain.tdl"));
    assert!(!p.has_errors());
    let e = p
        .compile(Some("T0"), &CompileOptions::default())
        .unwrap_err();
    assert_eq!(e[0].code, codes::TOO_DEEP);
}

/// Inputs that once crashed or hung the front end.
const REGRESSIONS: &[&[u8]] = &[
    b"A := (",
    b"A := )",
    b"process P { initial a; a -e-> a; failure a; }",
    b"A := GoTo(-",
    b"A := Init;;",
    b"A := ((((((",
    b"\xce\xb5",
];

#[test]
fn regressions() {
    for r in REGRESSIONS {
        run(r);
    }
}

fn examples() -> Vec<Vec<u8>> {
    let dir = format!("{}/../../examples", env!("CARGO_MANIFEST_DIR"));
    let mut v: Vec<Vec<u8>> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.path().extension().is_some_and(|x| x == "tdl"))
                .filter_map(|e| std::fs::read(e.path()).ok())
                .collect()
        })
        .unwrap_or_default();
    // The campaigns' tasks ship in the package, beside the series that run them.
    let campaigns = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/tdlkit/data/series/campaigns.tdl"
    );
    v.push(std::fs::read(campaigns).expect("the campaigns' task file"));
    v.push(tdlkit_lang::prelude::SOURCE.as_bytes().to_vec());
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        run(&bytes);
    }

    #[test]
    fn fuzz_random_tokens(toks in proptest::collection::vec(
        prop::sample::select(vec!["A", ":=", ";", ";;", ":", "::", "||", "#", "?", "(", ")", "<", ">", ",",
            "GoTo", "Detect_A", "Plan", "x", "1", "\"s\"", "process", "task", "import", "{", "}", "initial",
            "-", "->", "eps", "success", "failure", "shared", "=", "...", "∥", "⟨", "⟩", "♯", "ε", "\n"]),
        0..60)) {
        run(toks.join(" ").as_bytes());
    }

    #[test]
    fn fuzz_mutated_examples(pick in 0usize..8, edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..4, any::<u8>()), 1..8)) {
        let ex = examples();
        let mut bytes = ex[pick % ex.len()].clone();
        for (at, kind, b) in edits {
            if bytes.is_empty() {
                bytes.push(b);
                continue;
            }
            let i = at.index(bytes.len());
            match kind {
                0 => { bytes.remove(i); }
                1 => bytes.insert(i, b),
                2 => bytes[i] = b,
                _ => { let j = at.index(bytes.len()); let (lo, hi) = (i.min(j), i.max(j)); bytes.drain(lo..hi.min(lo + 20)); }
            }
        }
        run(&bytes);
    }
}

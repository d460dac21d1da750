//! Every diagnostic code has a test here: a structural assertion (code, span) and an insta
//! snapshot of the rendered text (colour off), `SOURCE` then `DIAGNOSTICS`.

use std::path::PathBuf;

use tdlkit_lang::diag::{codes, render_all, RenderOptions};
use tdlkit_lang::{CompileOptions, Diagnostic, MemLoader, Program};

fn program(src: &[u8]) -> Program {
    let mut loader = MemLoader::default();
    loader.files.insert(
        PathBuf::from("lib.tdl"),
        b"process Lib { initial a; a -x-> f; failure f; }".to_vec(),
    );
    Program::from_bytes_with(src, "test.tdl", &mut loader)
}

/// The source and its rendered diagnostics.
fn rendered(src: &str, p: &Program, extra: &[Diagnostic]) -> String {
    let mut all: Vec<Diagnostic> = p.diagnostics().to_vec();
    all.extend(extra.iter().cloned());
    format!(
        "----- SOURCE\n{src}\n----- DIAGNOSTICS\n{}",
        render_all(&all, p.sources(), RenderOptions { color: false })
    )
}

/// Checks `src`, asserts `code` is reported with a label on `marked` (a substring of
/// `src`), and snapshots the rendering under `name`.
fn case(name: &str, code: &str, src: &str, marked: &str) {
    let p = program(src.as_bytes());
    let d = p
        .diagnostics()
        .iter()
        .find(|d| d.code == code)
        .unwrap_or_else(|| panic!("{name}: no {code} in\n{}", rendered(src, &p, &[])));
    let l = d.primary().expect("a label");
    let text = p.sources().snippet(l.file, l.span);
    assert_eq!(text, marked, "{name}: label span");
    assert!(d.help.is_some(), "{name}: every diagnostic has a help line");
    insta::assert_snapshot!(name, rendered(src, &p, &[]));
}

#[test]
fn e0001_invalid_utf8() {
    let p = program(b"A := Init;\nB := \xff\xfe;\n");
    assert_eq!(p.diagnostics().len(), 1);
    let d = &p.diagnostics()[0];
    assert_eq!(d.code, codes::INVALID_UTF8);
    assert_eq!(d.labels[0].span.start, 16);
    insta::assert_snapshot!("e0001", rendered("A := Init;\\nB := \\xff\\xfe;", &p, &[]));
}

#[test]
fn e0002_unexpected_character() {
    case("e0002", codes::UNEXPECTED_CHAR, "A := Init $ Bumper;", "$");
}

#[test]
fn e0003_unterminated() {
    case("e0003", codes::UNTERMINATED, "A := Init; /* no end", "/*");
    case(
        "e0003_string",
        codes::UNTERMINATED,
        "A := GoTo(\"nowhere);",
        "\"nowhere);",
    );
}

#[test]
fn e0004_syntax_errors_several_at_once() {
    let src = "A := Init ; ;\nB := GoTo(goal ; Detect;\nprocess P { initial ; }\nC := Init;";
    let p = program(src.as_bytes());
    let n = p
        .diagnostics()
        .iter()
        .filter(|d| d.code == codes::SYNTAX)
        .count();
    assert!(n >= 3, "{}", rendered(src, &p, &[]));
    insta::assert_snapshot!("e0004", rendered(src, &p, &[]));
    case(
        "e0004_missing_paren",
        codes::SYNTAX,
        "A := (Init ; Bumper;",
        ";",
    );
}

#[test]
fn e0005_nesting_too_deep() {
    let src = format!("A := {}Init{};", "(".repeat(200), ")".repeat(200));
    let p = program(src.as_bytes());
    let d: Vec<&Diagnostic> = p.diagnostics().iter().collect();
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].code, codes::TOO_DEEP);
}

#[test]
fn e0006_unknown_name() {
    case(
        "e0006",
        codes::UNKNOWN_NAME,
        "A := Init ; GoTu(goal);",
        "GoTu",
    );
    case(
        "e0006_far",
        codes::UNKNOWN_NAME,
        "A := Teleport;",
        "Teleport",
    );
}

#[test]
fn e0007_arity() {
    case("e0007", codes::ARITY, "A := Servo(door, 2);", "door, 2");
    case(
        "e0007_task",
        codes::ARITY,
        "task T(a, b) = GoTo(a) ; GoTo(b);\nA := T(1);",
        "1",
    );
}

#[test]
fn e0008_final_has_transitions() {
    case(
        "e0008",
        codes::FINAL_HAS_TRANSITIONS,
        "process P {\n  initial a;\n  a -go-> done;\n  done -again-> a;\n  success done;\n  a -x-> f;\n  failure f;\n}",
        "done -again-> a;",
    );
}

#[test]
fn e0009_no_failure() {
    case(
        "e0009",
        codes::NO_FAILURE,
        "process P {\n  initial a;\n  a -go-> done;\n  success done;\n}",
        "P",
    );
}

#[test]
fn e0010_no_initial() {
    case(
        "e0010",
        codes::NO_INITIAL,
        "process P {\n  a -go-> f;\n  failure f;\n}",
        "P",
    );
}

#[test]
fn e0011_duplicate_initial() {
    case(
        "e0011",
        codes::DUPLICATE_INITIAL,
        "process P {\n  initial a, b;\n  a -go-> f;\n  b -go-> f;\n  failure f;\n}",
        "b",
    );
}

#[test]
fn e0012_recursive_tasks() {
    case(
        "e0012",
        codes::RECURSIVE_TASK,
        "A := Init ; B;\nB := GoTo || A;",
        "A",
    );
    case("e0012_self", codes::RECURSIVE_TASK, "A := Init ; A;", "A");
}

#[test]
fn e0013_scope_mismatch() {
    case(
        "e0013",
        codes::SCOPE_MISMATCH,
        "process Sonar {\n  initial a;\n  a -obst-> a;\n  a -broken-> f;\n  failure f;\n}\nA := Sonar || GoTo;",
        "obst",
    );
}

#[test]
fn e0014_duplicate_definition() {
    case(
        "e0014",
        codes::DUPLICATE_DEFINITION,
        "A := Init;\nA := GoTo;",
        "A",
    );
}

#[test]
fn e0015_success_and_failure() {
    case(
        "e0015",
        codes::SUCCESS_AND_FAILURE,
        "process P {\n  initial a;\n  a -go-> b;\n  success b;\n  failure b;\n}",
        "b",
    );
}

#[test]
fn e0016_import() {
    case(
        "e0016",
        codes::IMPORT,
        "import \"missing.tdl\";\nA := Init;",
        "\"missing.tdl\"",
    );
    let p = program(b"import \"lib.tdl\";\nA := Lib ; Init;");
    assert!(p.diagnostics().is_empty(), "{}", rendered("", &p, &[]));
}

#[test]
fn e0017_conflicting_event() {
    case(
        "e0017",
        codes::CONFLICTING_EVENT,
        "process P {\n  shared obst;\n  global obst;\n  initial a;\n  a -obst-> f;\n  failure f;\n}",
        "obst",
    );
    case(
        "e0017_controllable",
        codes::CONFLICTING_EVENT,
        "process P {\n  controllable go;\n  uncontrollable go;\n  initial a;\n  a -go-> f;\n  failure f;\n}",
        "go",
    );
}

#[test]
fn e0018_controllability_mismatch() {
    case(
        "e0018",
        codes::CONTROLLABILITY_MISMATCH,
        "process Sonar {\n  shared obst;\n  controllable obst;\n  initial a;\n  a -obst-> a;\n  a -broken-> f;\n  failure f;\n}\nA := Sonar || GoTo;",
        "obst",
    );
}

#[test]
fn e0019_no_such_task() {
    let src = "A := Init;\nB := GoTo;";
    let p = program(src.as_bytes());
    let e = p.compile(None, &CompileOptions::default()).unwrap_err();
    assert_eq!(e[0].code, codes::NO_SUCH_TASK);
    let e2 = p
        .compile(Some("C"), &CompileOptions::default())
        .unwrap_err();
    assert_eq!(e2[0].code, codes::NO_SUCH_TASK);
    insta::assert_snapshot!("e0019", rendered(src, &p, &[e[0].clone(), e2[0].clone()]));
}

/// An import's tasks do not count when no task is named: the root file's only task is the
/// one (issue 10: `tdl compile` used to fail there), and a root file without a task offers
/// the imported ones by name.
#[test]
fn e0019_an_imports_tasks_do_not_count_without_a_name() {
    let mut loader = MemLoader::default();
    loader.files.insert(
        PathBuf::from("lib.tdl"),
        b"Helper := GoTo(goal) # Detect;".to_vec(),
    );
    let main = "import \"lib.tdl\";\nMain := Init ; (Bumper # Explore);";
    let p = Program::from_bytes_with(main.as_bytes(), "main.tdl", &mut loader.clone());
    assert!(!p.has_errors(), "{}", rendered(main, &p, &[]));
    assert_eq!(p.select_task(None).unwrap().name, "Main");
    assert_eq!(p.select_task(Some("Helper")).unwrap().name, "Helper");
    assert_eq!(
        p.compile(None, &CompileOptions::default()).unwrap().task,
        "Main"
    );
    let bare = "import \"lib.tdl\";";
    let p = Program::from_bytes_with(bare.as_bytes(), "main.tdl", &mut loader);
    let e = p.select_task(None).unwrap_err();
    assert_eq!(e.code, codes::NO_SUCH_TASK);
    assert!(e.help.as_deref().unwrap().contains("Helper"), "{e:?}");
    insta::assert_snapshot!("e0019_import", rendered(bare, &p, &[e]));
}

#[test]
fn e0020_too_large() {
    let p = program(b"A := GoTo || Detect || Explore || Follow(x);");
    let opts = CompileOptions {
        max_states: 10,
        ..Default::default()
    };
    let e = p.compile(None, &opts).unwrap_err();
    assert_eq!(e[0].code, codes::TOO_LARGE);
}

#[test]
fn w0001_unused_binder() {
    case(
        "w0001",
        codes::UNUSED_BINDER,
        "A := Locate<landmark> : Servo(door);",
        "landmark",
    );
}

#[test]
fn w0002_unreachable_state() {
    case(
        "w0002",
        codes::UNREACHABLE_STATE,
        "process P {\n  initial a;\n  a -go-> f;\n  lost -go-> f;\n  failure f;\n}",
        "lost",
    );
}

#[test]
fn w0003_mixed_sequence() {
    case(
        "w0003",
        codes::MIXED_SEQUENCE,
        "A := Init ; Bumper # GoTo;",
        "Bumper # GoTo",
    );
    case(
        "w0003_par",
        codes::MIXED_SEQUENCE,
        "A := GoTo || Detect ; Servo;",
        "GoTo || Detect",
    );
    // `;` and `?` share a level: a run of one after the other groups from the left.
    case(
        "w0003_fallback",
        codes::MIXED_SEQUENCE,
        "A := Init ; GoTo ? Servo;",
        "Init ; GoTo",
    );
    case(
        "w0003_fallback_dis",
        codes::MIXED_SEQUENCE,
        "A := GoTo # Detect ? Servo;",
        "GoTo # Detect",
    );
    let p = program(b"A := Init ; (Bumper # GoTo);");
    assert!(p.diagnostics().is_empty());
    let p = program(b"A := (Init ; GoTo) ? Servo ? Init;");
    assert!(p.diagnostics().is_empty());
}

#[test]
fn w0004_unused_parameter() {
    case(
        "w0004",
        codes::UNUSED_PARAMETER,
        "task T(goal, door) = GoTo(goal);",
        "T",
    );
}

#[test]
fn w0005_undeclared_parameter() {
    case(
        "w0005",
        codes::UNDECLARED_PARAMETER,
        "task T(goal) = GoTo(goal) ; Servo(door);",
        "door",
    );
}

#[test]
fn w0006_duplicate_import() {
    case(
        "w0006",
        codes::DUPLICATE_IMPORT,
        "import \"lib.tdl\";\nimport \"lib.tdl\";\nA := Lib;",
        "\"lib.tdl\"",
    );
}

#[test]
fn n0001_shadows_prelude() {
    case(
        "n0001",
        codes::SHADOWS_PRELUDE,
        "process GoTo(goal) {\n  initial idle;\n  idle -start-> moving;\n  moving -arrived-> ok;\n  moving -stuck-> no;\n  success ok;\n  failure no;\n}\nA := GoTo(g);",
        "GoTo",
    );
    let p = program(
        b"process GoTo(goal) { initial i; i -start-> m; m -x-> f; failure f; }\nA := GoTo(g);",
    );
    let c = p.compile(None, &CompileOptions::default()).unwrap();
    assert!(c.automaton.alphabet().id("GoTo1.x").is_some());
}

#[test]
fn json_rendering() {
    let p = program(b"A := Foo;");
    let v: serde_json::Value = serde_json::from_str(&p.diagnostics_json()).unwrap();
    assert_eq!(v[0]["code"], "E0006");
    assert_eq!(v[0]["labels"][0]["line"], 1);
    assert_eq!(v[0]["labels"][0]["column"], 6);
    assert_eq!(v[0]["labels"][0]["file"], "test.tdl");
    insta::assert_snapshot!("json", p.diagnostics_json());
}

#[test]
fn every_code_has_a_test() {
    let src = include_str!("diagnostics.rs");
    for (code, _) in codes::ALL {
        let name = format!("fn {}_", code.to_lowercase());
        assert!(src.contains(&name), "no test for {code}");
    }
}

#[test]
fn codes_are_unique_and_documented() {
    let doc = include_str!("../../../docs/language.md");
    for (i, (code, what)) in codes::ALL.iter().enumerate() {
        assert!(
            codes::ALL[..i].iter().all(|(c, _)| c != code),
            "{code} twice"
        );
        assert!(!what.is_empty());
        assert!(
            doc.contains(&format!("| {code} |")),
            "docs/language.md has no row for {code}"
        );
    }
    // And the table lists no code that is not defined.
    for line in doc.lines().filter(|l| l.starts_with("| ")) {
        let cell = line[2..].split(' ').next().unwrap_or("");
        let is_code = cell.len() == 5
            && cell.starts_with(['E', 'W', 'N', 'P'])
            && cell[1..].bytes().all(|b| b.is_ascii_digit());
        if is_code {
            assert!(
                codes::ALL.iter().any(|(c, _)| *c == cell),
                "docs/language.md lists {cell}, which is no code"
            );
        }
    }
}

#[test]
fn p0001_platform_lacks_capability() {
    use tdlkit_ir::vocabulary::Capability;
    use tdlkit_lang::capability::{check_platform, PlatformCaps};
    let src =
        "Agent := Init ; (Bumper # (GoTo # Detect));\nDoor := Init ; Servo;\nBoth := Door ; Agent;";
    let p = program(src.as_bytes());
    assert!(!p.has_errors(), "{}", rendered(src, &p, &[]));
    // A platform with a drive, a bumper and a camera: no sonar (Detect), no door detector
    // (Servo).
    let have = [Capability::Drive, Capability::Bumper, Capability::Camera];
    let full = Capability::ALL;
    let sonar = [Capability::Drive, Capability::Sonar];
    let others = [
        PlatformCaps {
            name: "full",
            capabilities: &full,
        },
        PlatformCaps {
            name: "sonar-only",
            capabilities: &sonar,
        },
    ];
    let d = check_platform(
        &p,
        PlatformCaps {
            name: "cart",
            capabilities: &have,
        },
        &others,
    );
    // One finding per leaf: Both's leaves are Door's and Agent's, reported once.
    assert_eq!(d.len(), 2, "{}", rendered(src, &p, &d));
    assert!(d
        .iter()
        .all(|d| d.code == codes::PLATFORM_LACKS && d.is_error()));
    let marked: Vec<&str> = d
        .iter()
        .map(|d| {
            let l = d.primary().unwrap();
            p.sources().snippet(l.file, l.span)
        })
        .collect();
    assert_eq!(marked, ["Detect", "Servo"]);
    assert_eq!(
        d[0].message,
        "Detect needs sonar, which the cart platform lacks"
    );
    assert_eq!(
        d[0].help.as_deref(),
        Some("run this task on a platform that has it: full, sonar-only")
    );
    assert_eq!(
        d[1].help.as_deref(),
        Some("run this task on a platform that has it: full")
    );
    // A platform with everything: nothing to report.
    let all = PlatformCaps {
        name: "full",
        capabilities: &full,
    };
    assert!(check_platform(&p, all, &others).is_empty());
    insta::assert_snapshot!("p0001", rendered(src, &p, &d));
}

#[test]
fn the_prelude_is_clean() {
    let p = program(b"");
    assert!(p.diagnostics().is_empty(), "{}", rendered("", &p, &[]));
    assert_eq!(p.processes().len(), tdlkit_lang::prelude::PROCESSES.len());
}

#[test]
fn e0021_property_unknown_name() {
    case(
        "e0021",
        codes::PROPERTY_UNKNOWN,
        "A := GoTo # Detect;\nproperty P = never (GoTo && Srevo);",
        "Srevo",
    );
}

#[test]
fn e0022_property_unknown_member() {
    case(
        "e0022",
        codes::PROPERTY_MEMBER,
        "A := GoTo # Detect;\nproperty P = never GoTo.strat after Detect.obst;",
        "strat",
    );
}

#[test]
fn e0023_property_event_for_state() {
    case(
        "e0023",
        codes::PROPERTY_KIND,
        "A := GoTo # Detect;\nproperty P = never (GoTo && obst);",
        "obst",
    );
}

#[test]
fn properties_resolve_without_diagnostics() {
    let p = program(
        b"A := GoTo # Detect;\n\
          property Mutex = never (GoTo.moving && Servo);\n\
          property Order = never GoTo.start after Detect.sensor_failure;\n\
          property Before = never Detect.start before GoTo1.start;\n\
          property Resp = always obst -> (GoTo.obst | terminate);\n\
          property Succ = eventually success unless failure;\n\
          property Inv = always !(GoTo1[2] && bound);\n\
          property Ev = never self.obst | GoTo.platform_failure;\n",
    );
    assert!(p.diagnostics().is_empty(), "{}", rendered("", &p, &[]));
    assert_eq!(p.properties().len(), 7);
    use tdlkit_lang::PropertyKind;
    assert!(matches!(
        p.property("Mutex").unwrap().kind,
        PropertyKind::NeverState(_)
    ));
    assert!(matches!(
        p.property("Ev").unwrap().kind,
        PropertyKind::NeverEvent { order: None, .. }
    ));
    assert!(matches!(
        p.property("Resp").unwrap().kind,
        PropertyKind::Response { .. }
    ));
}

//! docs/behaviours.md tables the behaviour vocabulary and the failure-cause codes: this test
//! renders both tables from the registry and checks the document holds them exactly (on a
//! mismatch it prints the expected table, to paste).

use tdlkit_ir::vocabulary::{Behaviour, Cause, BEHAVIOURS};

fn row(b: &Behaviour) -> String {
    let params: Vec<String> = b
        .params
        .iter()
        .map(|p| {
            let dots = if p.variadic { "..." } else { "" };
            match p.default {
                Some(d) => format!("{}{dots}: {} = {d}", p.name, p.ty.name()),
                None => format!("{}{dots}: {}", p.name, p.ty.name()),
            }
        })
        .collect();
    let events: Vec<String> = b
        .events
        .iter()
        .filter(|e| !e.controllable)
        .map(|e| {
            if e.shared {
                format!("{} (shared)", e.name)
            } else {
                e.name.to_owned()
            }
        })
        .collect();
    let needs: Vec<&str> = b.needs.iter().map(|c| c.name()).collect();
    let mut failures: Vec<String> = Vec::new();
    for f in b.failures {
        match failures.last_mut() {
            Some(last) if last.starts_with(&format!("{}:", f.event)) => {
                last.push_str(&format!(", {}", f.cause));
            }
            _ => failures.push(format!("{}: {}", f.event, f.cause)),
        }
    }
    let or_dash = |v: Vec<String>, sep: &str| {
        if v.is_empty() {
            "—".to_owned()
        } else {
            v.join(sep)
        }
    };
    let name = if b.in_prelude {
        b.name.to_owned()
    } else {
        format!("{} (not in the prelude)", b.name)
    };
    format!(
        "| {name} | {} | {} | {} | {} |",
        or_dash(params, ", "),
        events.join(", "),
        or_dash(needs.iter().map(|s| s.to_string()).collect(), ", "),
        failures.join("; ")
    )
}

fn doc() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/behaviours.md"
    ))
    .expect("docs/behaviours.md")
}

#[test]
fn behaviours_table_is_the_registry() {
    let mut want = String::from(
        "| behaviour | parameters | events | needs | failure causes |\n|---|---|---|---|---|\n",
    );
    for b in BEHAVIOURS {
        want.push_str(&row(b));
        want.push('\n');
    }
    assert!(
        doc().contains(&want),
        "docs/behaviours.md lacks the vocabulary table; expected:\n{want}"
    );
}

#[test]
fn cause_table_lists_every_code_once() {
    let doc = doc();
    let start = doc
        .find("| cause | meaning |")
        .expect("docs/behaviours.md has a `| cause | meaning |` table");
    let codes: Vec<&str> = doc[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_start_matches("| ").split(' ').next().unwrap_or(""))
        .map(|c| c.trim_matches('`'))
        .collect();
    let want: Vec<&str> = Cause::ALL.iter().map(|c| c.code()).collect();
    assert_eq!(codes, want, "the cause table, in the registry's order");
}

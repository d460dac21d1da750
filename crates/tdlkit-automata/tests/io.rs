//! Round trips and hostile inputs for the JSON and libFAUDES `.gen` readers and writers.

mod common;

use common::{random_automaton, Lcg, Shape};
use tdlkit_automata::io::{from_gen, from_json, to_dot, to_gen, to_json};
use tdlkit_automata::{Automaton, ErrorKind};

/// Whatever a reader accepted must be a valid automaton: every writer works on it and JSON
/// round-trips it exactly.
fn check_accepted(a: &Automaton) {
    let text = to_json(a);
    assert_eq!(&from_json(&text).unwrap(), a, "{text}");
    let _ = to_gen(a, "x");
    let _ = to_dot(a, "x");
    for s in 0..a.num_states() {
        for e in a.edges(tdlkit_automata::StateId(s as u32)) {
            assert!(e.target.index() < a.num_states());
        }
    }
}

#[test]
fn json_round_trips_random_automata_with_full_metadata() {
    let mut rng = Lcg(1);
    let shape = Shape {
        epsilon: true,
        deterministic: false,
        statuses: true,
        metadata: true,
        state_names: true,
        ..Shape::default()
    };
    for _ in 0..500 {
        let a = random_automaton(&mut rng, shape);
        let text = to_json(&a);
        let back = from_json(&text).unwrap();
        assert_eq!(back, a, "{text}");
        assert_eq!(to_json(&back), text, "output is stable");
    }
}

#[test]
fn json_output_has_every_key() {
    let a = random_automaton(&mut Lcg(3), Shape::default());
    let v: serde_json::Value = serde_json::from_str(&to_json(&a)).unwrap();
    for key in [
        "states",
        "initial",
        "events",
        "transitions",
        "marked",
        "success",
        "failure",
        "bound",
        "state_names",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in [
        "name",
        "controllable",
        "label",
        "process",
        "instance",
        "copy",
        "agent",
        "scope",
    ] {
        assert!(v["events"][0].get(key).is_some(), "missing events[0].{key}");
    }
}

#[test]
fn gen_round_trips_random_generators() {
    let mut rng = Lcg(2);
    let shape = Shape {
        deterministic: false,
        state_names: true,
        ..Shape::default()
    };
    for round in 0..500 {
        let mut a = random_automaton(&mut rng, shape);
        if round % 3 == 0 {
            // Sometimes without names: ids only.
            a = from_json(&to_json(&a).replace("\"state_names\":[", "\"ignored\":[")).unwrap();
        }
        let text = to_gen(&a, "random").unwrap();
        assert_eq!(from_gen(&text).unwrap(), a, "{text}");
        let is_system = a.alphabet().iter().any(|(_, e)| e.controllable);
        assert_eq!(text.contains("ftype=\"System\""), is_system);
    }
}

#[test]
fn gen_drops_statuses_but_keeps_marking() {
    let mut rng = Lcg(4);
    let shape = Shape {
        statuses: true,
        ..Shape::default()
    };
    for _ in 0..100 {
        let a = random_automaton(&mut rng, shape);
        let b = from_gen(&to_gen(&a, "s").unwrap()).unwrap();
        assert_eq!(b.marked_states(), a.marked_states());
        assert_eq!(common::named_transitions(&b), common::named_transitions(&a));
        assert!(b
            .states_with_status(tdlkit_automata::Status::Success)
            .is_empty());
    }
}

fn sample_texts() -> Vec<String> {
    let mut rng = Lcg(5);
    let shape = Shape {
        max_states: 4,
        max_events: 2,
        state_names: true,
        statuses: true,
        metadata: true,
        ..Shape::default()
    };
    (0..6)
        .map(|_| random_automaton(&mut rng, shape))
        .flat_map(|a| {
            let mut v = vec![to_json(&a)];
            if let Ok(g) = to_gen(&a, "sample") {
                v.push(g);
            }
            v
        })
        .collect()
}

#[test]
fn truncated_inputs_never_panic() {
    for text in sample_texts() {
        for cut in 0..text.len() {
            if !text.is_char_boundary(cut) {
                continue;
            }
            let prefix = &text[..cut];
            if let Ok(a) = from_json(prefix) {
                check_accepted(&a);
            }
            match from_gen(prefix) {
                Ok(a) => check_accepted(&a),
                Err(e) => {
                    // Every .gen error names a line (or is a semantic kind).
                    if let ErrorKind::Parse { line, .. } = e.kind() {
                        assert!(line.is_some(), "{e}");
                    }
                }
            }
        }
    }
}

#[test]
fn mutated_inputs_never_panic() {
    let mut rng = Lcg(6);
    const PIECES: &[&str] = &[
        "<",
        ">",
        "/",
        "\"",
        "[",
        "]",
        "{",
        "}",
        ",",
        ":",
        "%",
        "+",
        "#",
        "-",
        "0",
        "1",
        "9",
        "4294967295",
        "4294967296",
        "18446744073709551616",
        "-1",
        "1e3",
        "null",
        "true",
        "\n",
        " ",
        "é",
        "<Consecutive>",
        "</Consecutive>",
        "+C+",
        "&lt;",
        "&",
        "[0,0,0]",
        "[0,null,0]",
        "\"initial\":[0,1]",
        "<States/>",
    ];
    for text in sample_texts() {
        for _ in 0..400 {
            let mut t = text.clone();
            for _ in 0..1 + rng.below(4) {
                let mut at = rng.below(t.len() as u64 + 1) as usize;
                while !t.is_char_boundary(at) {
                    at -= 1;
                }
                let piece = PIECES[rng.below(PIECES.len() as u64) as usize];
                if rng.chance(1, 2) {
                    t.insert_str(at, piece);
                } else {
                    let mut end = (at + 1 + rng.below(4) as usize).min(t.len());
                    while !t.is_char_boundary(end) {
                        end += 1;
                    }
                    t.replace_range(at..end, piece);
                }
            }
            if let Ok(a) = from_json(&t) {
                check_accepted(&a);
            }
            if let Ok(a) = from_gen(&t) {
                check_accepted(&a);
            }
        }
    }
}

#[test]
fn random_bytes_never_panic() {
    let mut rng = Lcg(7);
    const POOL: &[u8] = b"<>/\"[]{},:%+#0123456789 \nabcGeneratorStatesAlphabet";
    for _ in 0..3000 {
        let len = rng.below(256) as usize;
        let bytes: Vec<u8> = (0..len)
            .map(|_| {
                if rng.chance(1, 2) {
                    POOL[rng.below(POOL.len() as u64) as usize]
                } else {
                    rng.below(256) as u8
                }
            })
            .collect();
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(a) = from_json(&text) {
            check_accepted(&a);
        }
        if let Ok(a) = from_gen(&text) {
            check_accepted(&a);
        }
    }
}

#[test]
fn hostile_sizes_are_refused_not_allocated() {
    let e =
        from_json(r#"{"states": 4294967295, "initial": null, "events": [], "transitions": []}"#)
            .unwrap_err();
    assert_eq!(e.field(), Some("states"));
    let e = from_gen(
        "<Generator><States><Consecutive> 1 4000000000 </Consecutive></States></Generator>",
    )
    .unwrap_err();
    assert_eq!(e.line(), Some(1));
    let deep = format!("{}{}", "[".repeat(10_000), "]".repeat(10_000));
    assert!(from_json(&deep).is_err());
    let deep = "<A>".repeat(10_000);
    assert!(from_gen(&deep).is_err());
}

#[test]
fn errors_name_file_line_and_field() {
    let e = from_gen("<Generator>\n<Alphabet> a </Alphabet>\n<States> 1 </States>\n<TransRel>\n1 b 1\n</TransRel>\n</Generator>")
        .unwrap_err()
        .with_file("plant.gen");
    assert_eq!(e.line(), Some(5));
    assert!(e.to_string().starts_with("plant.gen:5: "), "{e}");
    let e = from_json(
        r#"{"states": 1, "initial": 0, "events": [{"name": "a"}], "transitions": [[0, 0, 1]]}"#,
    )
    .unwrap_err()
    .with_file("g.json");
    assert_eq!(e.field(), Some("transitions[0][2]"));
    assert!(e.to_string().contains("transitions[0][2]"), "{e}");
}

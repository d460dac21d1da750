//! Graphviz DOT output: a drawing of a generator, for humans.
//!
//! Conventions (stable, so drawings of two versions can be compared):
//!
//! * states are `circle`s labelled with their name, or their id when unnamed; marked states
//!   are `doublecircle`s;
//! * TDL statuses are fill colours: success green (`#c8f7c5`), failure red (`#f7c5c5`),
//!   bound amber (`#f7e7c5`);
//! * the initial state has an arrow from an invisible point node `__init`;
//! * controllable events are drawn **solid** with a tick (`!`) after the name — the
//!   supervisor *issues* them; uncontrollable events are **dashed** — they are reported;
//!   ε-moves are dotted and labelled `ε`;
//! * parallel transitions between the same two states are merged into one edge with the
//!   labels separated by commas (controllable style wins if any label is controllable).
//!
//! Names are escaped for DOT double-quoted strings (`"` and `\`); the graph name is quoted,
//! so any name is safe.
//!
//! # Complexity
//! `O(n + m)` for `n` states and `m` transitions (rows are sorted by event, so merging
//! parallel edges needs one pass over each row's targets, sorted in `O(d log d)`).

use std::fmt::Write as _;

use crate::automaton::{Automaton, StateId, Status};

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => {}
            c => out.push(c),
        }
    }
    out
}

/// A Graphviz DOT drawing of `a` named `name` (see the module documentation).
///
/// # Example
/// ```
/// use tdlkit_automata::io::{from_json, to_dot};
/// let a = from_json(r#"{"states": 2, "initial": 0,
///     "events": [{"name": "go", "controllable": true}],
///     "transitions": [[0, 0, 1]], "success": [1]}"#).unwrap();
/// let dot = to_dot(&a, "demo");
/// assert!(dot.starts_with("digraph \"demo\" {"));
/// assert!(dot.contains("doublecircle"));
/// assert!(dot.contains("label=\"go!\""));
/// ```
pub fn to_dot(a: &Automaton, name: &str) -> String {
    let mut out = String::with_capacity(128 + 48 * (a.num_states() + a.num_transitions()));
    let _ = writeln!(out, "digraph \"{}\" {{", escape(name));
    out.push_str("  rankdir=LR;\n  node [shape=circle, fontname=\"Helvetica\"];\n");
    out.push_str("  edge [fontname=\"Helvetica\"];\n");
    if let Some(init) = a.initial() {
        let _ = writeln!(
            out,
            "  __init [shape=point, style=invis, label=\"\"];\n  __init -> s{};",
            init.0
        );
    }
    for s in 0..a.num_states() {
        let sid = StateId(s as u32);
        let label = match a.state_name(sid) {
            Some(n) if !n.is_empty() => escape(n),
            _ => s.to_string(),
        };
        let _ = write!(out, "  s{s} [label=\"{label}\"");
        if a.is_marked(sid) {
            out.push_str(", shape=doublecircle");
        }
        match a.status(sid) {
            Some(Status::Success) => out.push_str(", style=filled, fillcolor=\"#c8f7c5\""),
            Some(Status::Failure) => out.push_str(", style=filled, fillcolor=\"#f7c5c5\""),
            Some(Status::Bound) => out.push_str(", style=filled, fillcolor=\"#f7e7c5\""),
            None => {}
        }
        out.push_str("];\n");
    }
    let alphabet = a.alphabet();
    let mut row: Vec<(u32, u8, String)> = Vec::new(); // (target, kind, label)
    for s in 0..a.num_states() {
        row.clear();
        for e in a.edges(StateId(s as u32)) {
            // kind: 0 controllable, 1 uncontrollable, 2 ε (the smallest wins when merged).
            let (kind, label) = if e.event.is_epsilon() {
                (2, "ε".to_owned())
            } else if alphabet.is_controllable(e.event) {
                (0, format!("{}!", escape(alphabet.name(e.event))))
            } else {
                (1, escape(alphabet.name(e.event)))
            };
            row.push((e.target.0, kind, label));
        }
        row.sort_by_key(|r| r.0);
        let mut i = 0;
        while i < row.len() {
            let t = row[i].0;
            let mut kind = 2u8;
            let mut labels: Vec<&str> = Vec::new();
            while i < row.len() && row[i].0 == t {
                kind = kind.min(row[i].1);
                labels.push(&row[i].2);
                i += 1;
            }
            let style = match kind {
                0 => "solid",
                1 => "dashed",
                _ => "dotted",
            };
            let _ = writeln!(
                out,
                "  s{s} -> s{t} [label=\"{}\", style={style}];",
                labels.join(", ")
            );
        }
    }
    out.push_str("}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::from_json;

    #[test]
    fn draws_every_feature() {
        let a = from_json(
            r#"{"states": 4, "initial": 0,
                "events": [{"name": "go", "controllable": true}, {"name": "say \"hi\""}],
                "transitions": [[0, 0, 1], [0, 1, 1], [1, null, 2], [1, 1, 3]],
                "success": [2], "failure": [3], "bound": [1], "marked": [2, 3],
                "state_names": ["idle", "busy\\now", "ok", ""]}"#,
        )
        .unwrap();
        let d = to_dot(&a, "t\"x");
        assert!(d.starts_with("digraph \"t\\\"x\" {"), "{d}");
        assert!(d.contains("__init -> s0;"));
        assert!(
            d.contains("s0 -> s1 [label=\"go!, say \\\"hi\\\"\", style=solid];"),
            "{d}"
        );
        assert!(d.contains("s1 -> s2 [label=\"ε\", style=dotted];"), "{d}");
        assert!(
            d.contains("s1 -> s3 [label=\"say \\\"hi\\\"\", style=dashed];"),
            "{d}"
        );
        assert!(
            d.contains("s1 [label=\"busy\\\\now\", style=filled, fillcolor=\"#f7e7c5\"];"),
            "{d}"
        );
        assert!(
            d.contains(
                "s3 [label=\"3\", shape=doublecircle, style=filled, fillcolor=\"#f7c5c5\"];"
            ),
            "{d}"
        );
        assert!(d.ends_with("}\n"));
    }

    #[test]
    fn empty_generator_is_an_empty_graph() {
        let a = crate::Automaton::empty(crate::Alphabet::new());
        let d = to_dot(&a, "e");
        assert!(!d.contains("__init"));
        assert!(d.ends_with("}\n"));
    }
}

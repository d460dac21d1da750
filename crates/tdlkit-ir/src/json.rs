//! The compiled task's JSON form: lossless, versioned, validated on reading.
//!
//! ```json
//! {"format": "tdlkit-compiled-task", "version": 1, "task": "Agent", "form": "monolithic",
//!  "files": ["delivery.tdl"], "instances": [...], "processes": [...],
//!  "automaton": {engine JSON}, "provenance": [[[0, 0]], ...]}
//! ```
//!
//! The hybrid form has `"form": "hybrid"`, `alphabet` (the engine's event objects), `parts`
//! (each `automaton`, `events`, `provenance`) and `nodes` instead of `automaton` and
//! `provenance`. A provenance entry is a list of `[instance, local state]` pairs.
//!
//! Reading checks every index (instances, local states, events, processes, files, parts,
//! nodes in preorder), so a task read from a file can be run without panicking: every
//! defect is an [`IrError`] naming the field as a path (`instances[3].events[0]`).

use serde::{Deserialize, Serialize};
use serde_json::Value;
use tdlkit_automata::{Alphabet, Automaton, EventId, EventInfo};

use crate::hybrid::{Hybrid, HybridNode, Part};
use crate::task::{Active, Compiled, Instance, ProcessModel, Provenance};
use crate::CompiledTask;

/// The `format` tag of the JSON form.
pub const FORMAT: &str = "tdlkit-compiled-task";
/// The version this build writes and reads.
pub const VERSION: u64 = 1;

/// Why a compiled task could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IrError {
    /// The offending field as a path (`instances[3].events[0]`), if known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
    /// Line and column of malformed JSON.
    pub position: Option<(usize, usize)>,
}

impl std::fmt::Display for IrError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some((l, c)) = self.position {
            write!(f, "{l}:{c}: ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "{field}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for IrError {}

fn err(field: impl Into<String>, message: impl Into<String>) -> IrError {
    IrError {
        field: Some(field.into()),
        message: message.into(),
        position: None,
    }
}

/// Per state, `[instance, local state]` pairs.
type ProvWire = Vec<Vec<(u32, u32)>>;

#[derive(Serialize, Deserialize)]
struct PartWire {
    automaton: Value,
    events: Vec<u32>,
    provenance: ProvWire,
}

#[derive(Serialize, Deserialize)]
struct Wire {
    format: String,
    version: u64,
    task: String,
    form: String,
    files: Vec<String>,
    instances: Vec<Instance>,
    processes: Vec<ProcessModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    automaton: Option<Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    provenance: Option<Option<ProvWire>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    alphabet: Option<Vec<EventInfo>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    parts: Option<Vec<PartWire>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nodes: Option<Vec<HybridNode>>,
}

fn prov_out(p: &Provenance) -> ProvWire {
    p.iter()
        .map(|b| b.iter().map(|a| (a.instance, a.state)).collect())
        .collect()
}

fn automaton_out(a: &Automaton) -> Value {
    // The engine's own JSON, embedded as a value (it is always valid JSON).
    serde_json::from_str(&tdlkit_automata::io::to_json(a)).unwrap_or(Value::Null)
}

/// Writes `task` as JSON (see the module documentation).
pub fn to_json(task: &CompiledTask) -> String {
    let (name, form, files, instances, processes) = match task {
        CompiledTask::Monolithic(c) => {
            (&c.task, "monolithic", &c.files, &c.instances, &c.processes)
        }
        CompiledTask::Hybrid(h) => (&h.task, "hybrid", &h.files, &h.instances, &h.processes),
    };
    let mut w = Wire {
        format: FORMAT.into(),
        version: VERSION,
        task: name.clone(),
        form: form.into(),
        files: files.clone(),
        instances: instances.clone(),
        processes: processes.clone(),
        automaton: None,
        provenance: None,
        alphabet: None,
        parts: None,
        nodes: None,
    };
    match task {
        CompiledTask::Monolithic(c) => {
            w.automaton = Some(automaton_out(&c.automaton));
            w.provenance = Some(c.provenance.as_ref().map(prov_out));
        }
        CompiledTask::Hybrid(h) => {
            w.alphabet = Some(h.alphabet.iter().map(|(_, i)| i.clone()).collect());
            w.parts = Some(
                h.parts
                    .iter()
                    .map(|p| PartWire {
                        automaton: automaton_out(&p.automaton),
                        events: p.events.iter().map(|e| e.0).collect(),
                        provenance: prov_out(&p.prov),
                    })
                    .collect(),
            );
            w.nodes = Some(h.nodes.clone());
        }
    }
    serde_json::to_string(&w).unwrap_or_default()
}

/// Reads a compiled task written by [`to_json`].
///
/// # Errors
/// An [`IrError`] for malformed JSON, another format or version, a missing field, or an
/// index out of range.
pub fn from_json(text: &str) -> Result<CompiledTask, IrError> {
    let value: Value = serde_json::from_str(text).map_err(|e| IrError {
        field: None,
        message: e.to_string(),
        position: Some((e.line(), e.column())),
    })?;
    match value.get("format").and_then(Value::as_str) {
        Some(FORMAT) => {}
        Some(other) => {
            return Err(err(
                "format",
                format!("expected {FORMAT:?}, found {other:?}"),
            ))
        }
        None => return Err(err("format", format!("missing (expected {FORMAT:?})"))),
    }
    match value.get("version").and_then(Value::as_u64) {
        Some(VERSION) => {}
        v => {
            return Err(err(
                "version",
                format!("this build reads version {VERSION}, found {v:?}"),
            ))
        }
    }
    let w: Wire = serde_json::from_value(value).map_err(|e| IrError {
        field: None,
        message: e.to_string(),
        position: None,
    })?;
    let task = match w.form.as_str() {
        "monolithic" => {
            let a = read_automaton(w.automaton.as_ref(), "automaton")?;
            let provenance = match w.provenance.flatten() {
                Some(p) => Some(prov_in(p, a.num_states(), &w.instances, "provenance")?),
                None => None,
            };
            CompiledTask::Monolithic(Compiled {
                task: w.task,
                automaton: a,
                instances: w.instances,
                processes: w.processes,
                files: w.files,
                provenance,
            })
        }
        "hybrid" => {
            let mut alphabet = Alphabet::new();
            for (i, e) in w.alphabet.unwrap_or_default().into_iter().enumerate() {
                alphabet
                    .insert(e)
                    .map_err(|e| err(format!("alphabet[{i}]"), e.to_string()))?;
            }
            let mut parts = Vec::new();
            for (i, p) in w.parts.unwrap_or_default().into_iter().enumerate() {
                let f = format!("parts[{i}]");
                let a = read_automaton(Some(&p.automaton), &format!("{f}.automaton"))?;
                if p.events.len() != a.alphabet().len() {
                    return Err(err(
                        format!("{f}.events"),
                        format!(
                            "{} events for an automaton of {}",
                            p.events.len(),
                            a.alphabet().len()
                        ),
                    ));
                }
                if let Some(k) = p.events.iter().position(|&e| e as usize >= alphabet.len()) {
                    return Err(err(format!("{f}.events[{k}]"), "event out of range"));
                }
                if p.events.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(err(format!("{f}.events"), "not sorted"));
                }
                let prov = prov_in(
                    p.provenance,
                    a.num_states(),
                    &w.instances,
                    &format!("{f}.provenance"),
                )?;
                parts.push(Part {
                    automaton: a,
                    events: p.events.into_iter().map(EventId).collect(),
                    prov,
                });
            }
            let nodes = w.nodes.unwrap_or_default();
            check_nodes(&nodes, parts.len())?;
            CompiledTask::Hybrid(Hybrid {
                task: w.task,
                alphabet,
                instances: w.instances,
                processes: w.processes,
                files: w.files,
                parts,
                nodes,
            })
        }
        other => {
            return Err(err(
                "form",
                format!("expected \"monolithic\" or \"hybrid\", found {other:?}"),
            ))
        }
    };
    check_tables(&task)?;
    Ok(task)
}

/// An automaton with an initial state (a supervisor starts in it).
fn read_automaton(v: Option<&Value>, field: &str) -> Result<Automaton, IrError> {
    let v = v.ok_or_else(|| err(field, "missing"))?;
    let a =
        tdlkit_automata::io::from_json(&v.to_string()).map_err(|e| err(field, e.to_string()))?;
    if a.initial().is_none() {
        return Err(err(
            format!("{field}.initial"),
            "a compiled task's automaton needs an initial state",
        ));
    }
    Ok(a)
}

fn prov_in(
    p: ProvWire,
    states: usize,
    instances: &[Instance],
    field: &str,
) -> Result<Provenance, IrError> {
    if p.len() != states {
        return Err(err(
            field,
            format!("{} entries for {states} states", p.len()),
        ));
    }
    p.into_iter()
        .enumerate()
        .map(|(s, row)| {
            row.into_iter()
                .enumerate()
                .map(|(k, (i, q))| {
                    let ok = instances
                        .get(i as usize)
                        .is_some_and(|inst| (q as usize) < inst.states.len());
                    if ok {
                        Ok(Active {
                            instance: i,
                            state: q,
                        })
                    } else {
                        Err(err(
                            format!("{field}[{s}][{k}]"),
                            format!("no instance {i} with a local state {q}"),
                        ))
                    }
                })
                .collect::<Result<Box<[Active]>, _>>()
        })
        .collect()
}

/// Children after their parent (preorder ids), parts in range: the interpreter recurses
/// over the tree, so a cycle or a dangling id must not get in.
fn check_nodes(nodes: &[HybridNode], parts: usize) -> Result<(), IrError> {
    if nodes.is_empty() {
        return Err(err("nodes", "empty (node 0 is the root)"));
    }
    for (n, node) in nodes.iter().enumerate() {
        let f = format!("nodes[{n}]");
        let kids: Vec<u32> = match node {
            HybridNode::Part(p) => {
                if *p as usize >= parts {
                    return Err(err(f, format!("part {p} out of range")));
                }
                Vec::new()
            }
            HybridNode::Seq(k) | HybridNode::Fallback(k) => k.clone(),
            HybridNode::Cond(a, b) | HybridNode::Par(a, b) | HybridNode::Dis(a, b) => {
                vec![*a, *b]
            }
            HybridNode::AsyncRec(r, k) => std::iter::once(*r).chain(k.iter().copied()).collect(),
        };
        if let Some(k) = kids
            .iter()
            .find(|&&k| k as usize <= n || k as usize >= nodes.len())
        {
            return Err(err(f, format!("child {k} is not a later node")));
        }
    }
    Ok(())
}

/// Every instance's process, file and events exist; every process's indices are in range.
fn check_tables(task: &CompiledTask) -> Result<(), IrError> {
    let events = task.alphabet().len();
    for (k, p) in task.processes().iter().enumerate() {
        let f = format!("processes[{k}]");
        if p.status.len() != p.states.len() {
            return Err(err(format!("{f}.status"), "one status per state expected"));
        }
        if p.initial.is_some_and(|i| i as usize >= p.states.len()) {
            return Err(err(format!("{f}.initial"), "state out of range"));
        }
        for (t, &(s, e, d)) in p.transitions.iter().enumerate() {
            let bad = s as usize >= p.states.len()
                || d as usize >= p.states.len()
                || e.is_some_and(|e| e as usize >= p.events.len());
            if bad {
                return Err(err(format!("{f}.transitions[{t}]"), "index out of range"));
            }
        }
    }
    for (k, i) in task.instances().iter().enumerate() {
        let f = format!("instances[{k}]");
        match task.processes().iter().find(|p| p.name == i.process) {
            Some(p) if p.states == i.states => {}
            Some(_) => return Err(err(format!("{f}.states"), "differ from its process's")),
            None => {
                return Err(err(
                    format!("{f}.process"),
                    format!("no process `{}` in `processes`", i.process),
                ))
            }
        }
        if i.file.0 as usize >= task.files().len() {
            return Err(err(format!("{f}.file"), "file out of range"));
        }
        if let Some(e) = i.events.iter().position(|&e| e as usize >= events) {
            return Err(err(format!("{f}.events[{e}]"), "event out of range"));
        }
    }
    Ok(())
}

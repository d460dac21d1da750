//! The tdlkit JSON format.
//!
//! ```json
//! {"states": 3, "initial": 0,
//!  "events": [{"name": "A.obst", "controllable": false, "label": "obst", "process": "GoTo",
//!              "instance": null, "copy": null, "agent": "A", "scope": "shared"}],
//!  "transitions": [[0, 0, 1], [1, null, 2]],
//!  "marked": [2], "success": [2], "failure": [], "bound": [], "state_names": null}
//! ```
//!
//! A transition is `[source, event index or null for ε, target]`; states are `0..states`.
//!
//! **Output** ([`to_json`]) is compact and stable: keys in the order above, every key always
//! present (`state_names` is `null` when the automaton has none), transitions sorted by
//! source, event (ε last) and target, state lists ascending. `from_json(&to_json(a)) == a`.
//!
//! **Input** ([`from_json`]) requires `states`, `initial` (a state, `null` for the empty
//! generator, or a list of at most one state), `events` (each with a `name`) and
//! `transitions`. `controllable` defaults to `false`, the TDL fields to `null` and `scope`
//! to `local`; `marked` defaults to success ∪ failure when absent or `null`. Unknown keys
//! are ignored, so newer writers stay readable.
//!
//! Every defect is an [`ErrorKind::Parse`] with `format = "json"` naming the offending
//! field as a path (`transitions[3][1]`, `events[0].name`); malformed JSON also carries the
//! line and column. Two initial states are an [`ErrorKind::MultipleInitial`]. Nothing
//! panics, whatever the input.
//!
//! # Complexity
//! Reading and writing are `O(n + m + |Σ| + size of the text)`; reading holds the parsed
//! document in memory once (serde_json's `Value`, about 10× the text).

use serde_json::Value;

use crate::automaton::{Automaton, AutomatonBuilder, StateId, Status};
use crate::error::{Error, ErrorKind};
use crate::event::{Alphabet, EventId, EventInfo, Scope};
use crate::product::Config;

fn err(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::new(ErrorKind::Parse {
        format: "json",
        line: None,
        column: None,
        field: Some(field.into()),
        message: message.into(),
    })
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn expected(field: &str, what: &str, got: &Value) -> Error {
    err(field, format!("expected {what}, found {}", kind_of(got)))
}

/// A non-negative integer that fits in `u64`.
fn uint(v: &Value, field: &str) -> Result<u64, Error> {
    v.as_u64()
        .ok_or_else(|| expected(field, "a non-negative integer", v))
}

/// A state index `< states`.
fn state(v: &Value, field: &str, states: usize) -> Result<StateId, Error> {
    let s = uint(v, field)?;
    if s >= states as u64 {
        return Err(err(
            field,
            format!("state {s} out of range (the automaton has {states} states)"),
        ));
    }
    Ok(StateId(s as u32))
}

fn opt_string(
    obj: &serde_json::Map<String, Value>,
    key: &str,
    field: &str,
) -> Result<Option<String>, Error> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(v) => Err(expected(&format!("{field}.{key}"), "a string or null", v)),
    }
}

fn event(v: &Value, field: &str) -> Result<EventInfo, Error> {
    let Value::Object(obj) = v else {
        return Err(expected(field, "an event object", v));
    };
    let name = match obj.get("name") {
        Some(Value::String(s)) if !s.is_empty() => s.clone(),
        Some(Value::String(_)) => return Err(err(format!("{field}.name"), "empty event name")),
        Some(v) => return Err(expected(&format!("{field}.name"), "a string", v)),
        None => return Err(err(format!("{field}.name"), "missing field")),
    };
    let controllable = match obj.get("controllable") {
        None | Some(Value::Null) => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => return Err(expected(&format!("{field}.controllable"), "a boolean", v)),
    };
    let copy = match obj.get("copy") {
        None | Some(Value::Null) => None,
        Some(v) => {
            let f = format!("{field}.copy");
            let c = uint(v, &f)?;
            Some(
                u32::try_from(c)
                    .map_err(|_| err(f, format!("copy {c} does not fit in 32 bits")))?,
            )
        }
    };
    let scope = match obj.get("scope") {
        None | Some(Value::Null) => Scope::Local,
        Some(Value::String(s)) => match s.as_str() {
            "local" => Scope::Local,
            "shared" => Scope::Shared,
            "global" => Scope::Global,
            other => {
                return Err(err(
                    format!("{field}.scope"),
                    format!("unknown scope {other:?} (expected local, shared or global)"),
                ))
            }
        },
        Some(v) => return Err(expected(&format!("{field}.scope"), "a string", v)),
    };
    Ok(EventInfo {
        name,
        controllable,
        label: opt_string(obj, "label", field)?,
        process: opt_string(obj, "process", field)?,
        instance: opt_string(obj, "instance", field)?,
        copy,
        agent: opt_string(obj, "agent", field)?,
        scope,
    })
}

fn array<'v>(v: &'v Value, field: &str) -> Result<&'v Vec<Value>, Error> {
    v.as_array().ok_or_else(|| expected(field, "an array", v))
}

/// Reads an automaton from tdlkit JSON (see the module documentation).
///
/// # Errors
/// [`ErrorKind::Parse`] naming the field for every malformed input;
/// [`ErrorKind::MultipleInitial`] for two or more initial states.
///
/// # Example
/// ```
/// use tdlkit_automata::io::{from_json, to_json};
/// let a = from_json(r#"{"states": 2, "initial": 0, "events": [{"name": "go"}],
///                       "transitions": [[0, 0, 1]], "success": [1]}"#).unwrap();
/// assert!(a.is_marked(tdlkit_automata::StateId(1)));
/// assert_eq!(from_json(&to_json(&a)).unwrap(), a);
/// let e = from_json(r#"{"states": 1, "initial": 0, "events": [], "transitions": [[0, 3, 0]]}"#);
/// assert_eq!(e.unwrap_err().field(), Some("transitions[0][1]"));
/// ```
pub fn from_json(text: &str) -> Result<Automaton, Error> {
    from_json_with(text, &Config::default())
}

/// [`from_json`], refusing more than `config.max_states` states (a `states` count is cheap
/// to write and expensive to allocate).
///
/// # Errors
/// As [`from_json`].
pub fn from_json_with(text: &str, config: &Config) -> Result<Automaton, Error> {
    let doc: Value = serde_json::from_str(text).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; the numbers go into their own fields.
        let msg = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_owned(),
            None => msg,
        };
        Error::new(ErrorKind::Parse {
            format: "json",
            line: Some(e.line() as u64),
            column: Some(e.column() as u64),
            field: None,
            message: msg,
        })
    })?;
    let Value::Object(obj) = &doc else {
        return Err(expected("(document)", "an object", &doc));
    };
    let get = |key: &str| obj.get(key).ok_or_else(|| err(key, "missing field"));

    let n = uint(get("states")?, "states")?;
    let limit = (config.max_states as u64).min(StateId::LIMIT as u64);
    if n > limit {
        return Err(err(
            "states",
            format!("{n} states exceeds the limit of {limit} (Config::max_states)"),
        ));
    }
    let n = n as usize;

    let initial = match get("initial")? {
        Value::Null => None,
        Value::Array(list) => {
            let states = list
                .iter()
                .enumerate()
                .map(|(i, v)| state(v, &format!("initial[{i}]"), n))
                .collect::<Result<Vec<_>, _>>()?;
            match states.as_slice() {
                [] => None,
                [s] => Some(*s),
                many => {
                    return Err(Error::new(ErrorKind::MultipleInitial {
                        states: many.iter().map(|s| s.0 as u64).collect(),
                    }))
                }
            }
        }
        v => Some(state(v, "initial", n)?),
    };

    let mut alphabet = Alphabet::new();
    for (i, v) in array(get("events")?, "events")?.iter().enumerate() {
        let field = format!("events[{i}]");
        let info = event(v, &field)?;
        if alphabet.id(&info.name).is_some() {
            return Err(err(
                format!("{field}.name"),
                format!("duplicate event name {:?}", info.name),
            ));
        }
        alphabet
            .insert(info)
            .map_err(|e| err(format!("{field}.name"), e.to_string()))?;
    }
    let ne = alphabet.len();

    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(n);
    if let Some(s) = initial {
        b.set_initial(s);
    }

    for (i, v) in array(get("transitions")?, "transitions")?
        .iter()
        .enumerate()
    {
        let field = format!("transitions[{i}]");
        let t = array(v, &field)?;
        if t.len() != 3 {
            return Err(err(
                field,
                format!(
                    "expected [source, event or null, target], found {} items",
                    t.len()
                ),
            ));
        }
        let src = state(&t[0], &format!("{field}[0]"), n)?;
        let ev = match &t[1] {
            Value::Null => EventId::EPSILON,
            v => {
                let f = format!("{field}[1]");
                let e = uint(v, &f)?;
                if e >= ne as u64 {
                    return Err(err(
                        f,
                        format!("event index {e} out of range (the alphabet has {ne} events)"),
                    ));
                }
                EventId(e as u32)
            }
        };
        let dst = state(&t[2], &format!("{field}[2]"), n)?;
        b.add_transition(src, ev, dst);
    }

    let mut status_of: Vec<Option<(Status, String)>> = vec![None; n];
    for status in [Status::Success, Status::Failure, Status::Bound] {
        let key = status.as_str();
        let Some(v) = obj.get(key) else { continue };
        if v.is_null() {
            continue;
        }
        for (i, v) in array(v, key)?.iter().enumerate() {
            let field = format!("{key}[{i}]");
            let s = state(v, &field, n)?;
            match &status_of[s.index()] {
                Some((other, first)) if *other != status => {
                    return Err(err(
                        field,
                        format!(
                            "state {} is both {} ({first}) and {}; a state has at most one status",
                            s.0,
                            other.as_str(),
                            key
                        ),
                    ))
                }
                Some(_) => {}
                None => {
                    status_of[s.index()] = Some((status, field));
                    b.set_status(s, status);
                }
            }
        }
    }

    match obj.get("marked") {
        None | Some(Value::Null) => {}
        Some(v) => {
            b.explicit_marking();
            for (i, v) in array(v, "marked")?.iter().enumerate() {
                let s = state(v, &format!("marked[{i}]"), n)?;
                b.set_marked(s, true);
            }
        }
    }

    match obj.get("state_names") {
        None | Some(Value::Null) => {}
        Some(v) => {
            let names = array(v, "state_names")?;
            if names.len() != n {
                return Err(err(
                    "state_names",
                    format!("{} names for {n} states", names.len()),
                ));
            }
            for (i, v) in names.iter().enumerate() {
                let Value::String(name) = v else {
                    return Err(expected(&format!("state_names[{i}]"), "a string", v));
                };
                b.set_state_name(StateId(i as u32), name.clone());
            }
        }
    }

    b.build().map_err(|e| err("transitions", e.to_string()))
}

/// Appends `s` as a JSON string literal.
fn push_str(out: &mut String, s: &str) {
    // serde_json's escaping of a &str cannot fail.
    out.push_str(&serde_json::to_string(s).unwrap_or_else(|_| "\"\"".to_owned()));
}

fn push_opt_str(out: &mut String, s: Option<&str>) {
    match s {
        Some(s) => push_str(out, s),
        None => out.push_str("null"),
    }
}

fn push_states(out: &mut String, key: &str, states: &[StateId]) {
    out.push_str(",\"");
    out.push_str(key);
    out.push_str("\":[");
    for (i, s) in states.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&s.0.to_string());
    }
    out.push(']');
}

/// Writes `a` as compact tdlkit JSON with full metadata (see the module documentation).
///
/// # Complexity
/// `O(n + m + |Σ|)`.
pub fn to_json(a: &Automaton) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(64 + 16 * a.num_transitions() + 96 * a.alphabet().len());
    let _ = write!(out, "{{\"states\":{},\"initial\":", a.num_states());
    match a.initial() {
        Some(s) => {
            let _ = write!(out, "{}", s.0);
        }
        None => out.push_str("null"),
    }
    out.push_str(",\"events\":[");
    for (i, (_, e)) in a.alphabet().iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str("{\"name\":");
        push_str(&mut out, &e.name);
        let _ = write!(out, ",\"controllable\":{},\"label\":", e.controllable);
        push_opt_str(&mut out, e.label.as_deref());
        out.push_str(",\"process\":");
        push_opt_str(&mut out, e.process.as_deref());
        out.push_str(",\"instance\":");
        push_opt_str(&mut out, e.instance.as_deref());
        out.push_str(",\"copy\":");
        match e.copy {
            Some(c) => {
                let _ = write!(out, "{c}");
            }
            None => out.push_str("null"),
        }
        out.push_str(",\"agent\":");
        push_opt_str(&mut out, e.agent.as_deref());
        let _ = write!(out, ",\"scope\":\"{}\"}}", e.scope.as_str());
    }
    out.push_str("],\"transitions\":[");
    for (i, (s, e, t)) in a.transitions().enumerate() {
        if i > 0 {
            out.push(',');
        }
        if e.is_epsilon() {
            let _ = write!(out, "[{},null,{}]", s.0, t.0);
        } else {
            let _ = write!(out, "[{},{},{}]", s.0, e.0, t.0);
        }
    }
    out.push(']');
    push_states(&mut out, "marked", &a.marked_states());
    for status in [Status::Success, Status::Failure, Status::Bound] {
        push_states(&mut out, status.as_str(), &a.states_with_status(status));
    }
    out.push_str(",\"state_names\":");
    if a.state_names.is_some() {
        out.push('[');
        for s in 0..a.num_states() {
            if s > 0 {
                out.push(',');
            }
            push_str(&mut out, a.state_name(StateId(s as u32)).unwrap_or(""));
        }
        out.push(']');
    } else {
        out.push_str("null");
    }
    out.push('}');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ISSUE: &str = r#"{"states": 3, "initial": 0,
 "events": [{"name": "A.obst", "controllable": false, "label": "obst", "process": "GoTo",
             "instance": null, "copy": null, "agent": "A", "scope": "shared"}],
 "transitions": [[0, 0, 1], [1, null, 2]],
 "marked": [2], "success": [2], "failure": [], "bound": []}"#;

    fn field_of(text: &str) -> Option<String> {
        match from_json(text) {
            Err(e) => match e.kind() {
                ErrorKind::Parse { field, .. } => field.clone(),
                other => Some(format!("<{other:?}>")),
            },
            Ok(_) => Some("<ok>".into()),
        }
    }

    #[test]
    fn reads_the_issue_example_and_round_trips() {
        let a = from_json(ISSUE).unwrap();
        assert_eq!(a.num_states(), 3);
        assert_eq!(a.num_transitions(), 2);
        assert!(a.has_epsilon());
        let info = a.alphabet().info(EventId(0));
        assert_eq!(info.scope, Scope::Shared);
        assert_eq!(info.agent.as_deref(), Some("A"));
        let text = to_json(&a);
        assert_eq!(from_json(&text).unwrap(), a);
        assert_eq!(to_json(&from_json(&text).unwrap()), text);
    }

    #[test]
    fn marked_defaults_to_final_states() {
        let a = from_json(
            r#"{"states": 3, "initial": 0, "events": [], "transitions": [], "success": [1], "failure": [2]}"#,
        )
        .unwrap();
        assert_eq!(a.marked_states(), vec![StateId(1), StateId(2)]);
        let a = from_json(
            r#"{"states": 3, "initial": 0, "events": [], "transitions": [], "marked": [], "success": [1]}"#,
        )
        .unwrap();
        assert!(a.marked_states().is_empty());
    }

    #[test]
    fn empty_generator() {
        let a = from_json(r#"{"states": 0, "initial": null, "events": [], "transitions": []}"#)
            .unwrap();
        assert_eq!(a.num_states(), 0);
        assert_eq!(a.initial(), None);
        assert_eq!(from_json(&to_json(&a)).unwrap(), a);
    }

    #[test]
    fn errors_name_the_field() {
        let base = |t: &str| {
            format!(
                r#"{{"states": 2, "initial": 0, "events": [{{"name": "a"}}], "transitions": {t}}}"#
            )
        };
        assert_eq!(
            field_of(&base("[[0, 1, 1]]")).as_deref(),
            Some("transitions[0][1]")
        );
        assert_eq!(
            field_of(&base("[[0, 0, 1], [0, 0, 2]]")).as_deref(),
            Some("transitions[1][2]")
        );
        assert_eq!(
            field_of(&base("[[0, \"a\", 1]]")).as_deref(),
            Some("transitions[0][1]")
        );
        assert_eq!(
            field_of(&base("[[0, 0]]")).as_deref(),
            Some("transitions[0]")
        );
        assert_eq!(field_of(&base("{}")).as_deref(), Some("transitions"));
        assert_eq!(
            field_of(&base("[[-1, 0, 1]]")).as_deref(),
            Some("transitions[0][0]")
        );
        assert_eq!(
            field_of(&base("[[0.5, 0, 1]]")).as_deref(),
            Some("transitions[0][0]")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 0, "events": [{"name": "a"}, {"name": "a"}], "transitions": []}"#).as_deref(),
            Some("events[1].name")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 0, "events": [{"nam": "a"}], "transitions": []}"#)
                .as_deref(),
            Some("events[0].name")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 0, "events": [], "transitions": [], "success": [1], "failure": [1]}"#).as_deref(),
            Some("failure[0]")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 5, "events": [], "transitions": []}"#).as_deref(),
            Some("initial")
        );
        assert_eq!(
            field_of(r#"{"initial": 0, "events": [], "transitions": []}"#).as_deref(),
            Some("states")
        );
        assert_eq!(
            field_of(r#"{"states": 99999999999, "initial": 0, "events": [], "transitions": []}"#)
                .as_deref(),
            Some("states")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 0, "events": [{"name": "a", "scope": "world"}], "transitions": []}"#).as_deref(),
            Some("events[0].scope")
        );
        assert_eq!(
            field_of(r#"{"states": 2, "initial": 0, "events": [], "transitions": [], "state_names": ["x"]}"#).as_deref(),
            Some("state_names")
        );
    }

    #[test]
    fn two_initial_states() {
        let e = from_json(r#"{"states": 2, "initial": [0, 1], "events": [], "transitions": []}"#)
            .unwrap_err();
        assert_eq!(e.kind(), &ErrorKind::MultipleInitial { states: vec![0, 1] });
        let a =
            from_json(r#"{"states": 2, "initial": [1], "events": [], "transitions": []}"#).unwrap();
        assert_eq!(a.initial(), Some(StateId(1)));
    }

    #[test]
    fn malformed_json_has_line_and_column() {
        let e = from_json("{\"states\": 2,\n \"initial\": }").unwrap_err();
        match e.kind() {
            ErrorKind::Parse { line, column, .. } => {
                assert_eq!(*line, Some(2));
                assert!(column.is_some());
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string().starts_with("line 2, column 13: invalid json"),
            "{e}"
        );
        assert!(from_json("").is_err());
        assert!(from_json("[]").is_err());
        assert!(from_json(&"[".repeat(100_000)).is_err());
    }
}

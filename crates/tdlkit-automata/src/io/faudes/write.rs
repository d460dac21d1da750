//! Writing `.gen` text (see the parent module for what is written and what cannot be).

use std::fmt::Write as _;

use crate::automaton::Automaton;
use crate::error::{Error, ErrorKind};

// ---------------------------------------------------------------------------------------
// Writing

/// Whether libFAUDES accepts `s` as a symbol (event or state name).
fn valid_symbol(s: &str) -> bool {
    !s.is_empty()
        && s.bytes()
            .all(|c| c.is_ascii_graphic() && c != b'"' && c != b'#')
}

/// Whether the symbol `s` must be quoted to be read back as a string.
fn needs_quotes(s: &str) -> bool {
    let first = s.as_bytes().first().copied().unwrap_or(b'0');
    first.is_ascii_digit() || matches!(first, b'-' | b'+' | b'.' | b'%' | b'[' | b'\'')
}

/// `s` as a libFAUDES token: entities for `< > &`, quoted when it could be read as
/// something other than a string.
fn symbol(out: &mut String, s: &str) {
    let quote = needs_quotes(s);
    let escaped = s
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    if quote {
        out.push('"');
        out.push_str(&escaped);
        out.push('"');
    } else {
        out.push_str(&escaped);
    }
}

/// Writes `a` as a libFAUDES `.gen` text named `name` (see the module documentation).
///
/// # Errors
/// [`ErrorKind::InvalidEvent`] for an ε-transition or an event name that is not a
/// libFAUDES symbol.
pub fn to_gen(a: &Automaton, name: &str) -> Result<String, Error> {
    if a.has_epsilon() {
        return Err(Error::new(ErrorKind::InvalidEvent {
            name: "ε".into(),
            reason: "libFAUDES .gen files cannot hold ε-transitions; determinize or project first",
        }));
    }
    for (_, info) in a.alphabet().iter() {
        if !valid_symbol(&info.name) {
            return Err(Error::new(ErrorKind::InvalidEvent {
                name: info.name.clone(),
                reason: "not a libFAUDES symbol (printable ASCII without '\"' or '#')",
            }));
        }
    }
    let n = a.num_states();
    let system = a.alphabet().iter().any(|(_, i)| i.controllable);
    // State names, when they can all be written and read back unambiguously. With some
    // states unnamed, named ones are written `name#id` (as libFAUDES does) so that ids cannot
    // collide, which needs names that are not quoted.
    let names: Option<Vec<&str>> = a.state_names.as_ref().and_then(|ns| {
        let all_named = ns.iter().all(|s| !s.is_empty());
        let mut seen = rustc_hash::FxHashSet::default();
        let ok = ns.iter().all(|s| {
            s.is_empty()
                || (valid_symbol(s) && (all_named || !needs_quotes(s)) && seen.insert(s.as_str()))
        });
        ok.then(|| ns.iter().map(String::as_str).collect())
    });
    let all_named = names
        .as_ref()
        .is_some_and(|ns| ns.iter().all(|s| !s.is_empty()));
    let state_ref = |out: &mut String, s: usize| match &names {
        Some(ns) if !ns[s].is_empty() => symbol(out, ns[s]),
        _ => {
            let _ = write!(out, "{}", s + 1);
        }
    };

    let mut out = String::with_capacity(128 + 24 * a.num_transitions() + 16 * n);
    let esc_name = name
        .replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let _ = write!(out, "<Generator name=\"{esc_name}\"");
    if system {
        out.push_str(" ftype=\"System\"");
    }
    out.push_str(">\n\n% Written by tdlkit\n\n<Alphabet>\n");
    for (_, info) in a.alphabet().iter() {
        symbol(&mut out, &info.name);
        if info.controllable {
            out.push_str(" +C+");
        }
        out.push('\n');
    }
    out.push_str("</Alphabet>\n\n<States>\n");
    match &names {
        None if n > 0 => {
            let _ = writeln!(out, "<Consecutive>\n1 {n}\n</Consecutive>");
        }
        None => {}
        Some(ns) => {
            for (s, nm) in ns.iter().enumerate() {
                if nm.is_empty() {
                    let _ = writeln!(out, "{}", s + 1);
                } else {
                    symbol(&mut out, nm);
                    if !all_named {
                        let _ = write!(out, "#{}", s + 1);
                    }
                    out.push('\n');
                }
            }
        }
    }
    out.push_str("</States>\n\n<TransRel>\n");
    for (s, e, t) in a.transitions() {
        state_ref(&mut out, s.index());
        out.push(' ');
        symbol(&mut out, a.alphabet().name(e));
        out.push(' ');
        state_ref(&mut out, t.index());
        out.push('\n');
    }
    out.push_str("</TransRel>\n\n<InitStates>\n");
    if let Some(i) = a.initial() {
        state_ref(&mut out, i.index());
        out.push('\n');
    }
    out.push_str("</InitStates>\n\n<MarkedStates>\n");
    for s in a.marked_states() {
        state_ref(&mut out, s.index());
        out.push('\n');
    }
    out.push_str("</MarkedStates>\n\n</Generator>\n");
    Ok(out)
}

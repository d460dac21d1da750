//! libFAUDES `.gen` files: plain `Generator`s and `System`s (controllable events).
//!
//! The format is libFAUDES' token stream: XML-like section tags, strings (bare or quoted,
//! with the entities `&lt; &gt; &amp; &quot; &apos;`), decimal integers, options such as
//! `+C+` and `%` comments to the end of a line. A file written by libFAUDES 2.x looks like
//!
//! ```text
//! <Generator name="machine" ftype="System">
//! <Alphabet>
//! start +C+ finish
//! </Alphabet>
//! <States>
//! idle busy
//! </States>
//! <TransRel>
//! idle start busy
//! busy finish idle
//! </TransRel>
//! <InitStates> idle </InitStates>
//! <MarkedStates> idle </MarkedStates>
//! </Generator>
//! ```
//!
//! **Reading** ([`from_gen`]) accepts any root tag (`Generator`, `System`, …), the name as a
//! `name="…"` attribute or as the first string (older files), the older bracket syntax
//! (`[Alphabet] … [/Alphabet]`), states as numeric ids, names, `name#id` or `<Consecutive>
//! first last </Consecutive>` ranges (also in the state sets), and skips unknown sections,
//! options other than `C` and attribute blocks. An event is controllable iff its option
//! contains `C`. States are renumbered densely in the order of `<States>`; if any state is
//! named, the automaton gets state names (unnamed states get the empty name). Marked states
//! become marked; there are no TDL statuses. libFAUDES allows several initial states, the
//! engine one: that is [`ErrorKind::MultipleInitial`] (determinise with libFAUDES, or add
//! an initial state with ε-moves, first); no initial state is the empty generator (its
//! states are kept, its languages are empty). Every other defect is an
//! [`ErrorKind::Parse`] with `format = "gen"` and the 1-based line.
//!
//! **Writing** ([`to_gen`]) produces a `System` (`ftype="System"`, `+C+` options) when any
//! event is controllable and a plain `Generator` otherwise. Event names must be libFAUDES
//! symbols (printable ASCII without `"` or `#`); names starting like a number are quoted
//! and `< > &` are escaped as libFAUDES does. State names are written when they are all
//! valid, distinct symbols (empty names are written as ids), ids `1..=n` otherwise.
//! ε-transitions cannot be written (remove them with [`crate::determinize`] or
//! [`crate::project`]); neither can TDL metadata or statuses.
//!
//! # Complexity
//! Both directions are `O(n + m + |Σ| + size of the text)`, names hashed once.

use rustc_hash::FxHashMap;

use crate::automaton::{Automaton, AutomatonBuilder, StateId};
use crate::error::{Error, ErrorKind};
use crate::event::{Alphabet, EventInfo};
use crate::product::Config;

mod token;
mod write;

use token::{perr, tokenize, Tok, Token};
pub use write::to_gen;

// ---------------------------------------------------------------------------------------
// Reading

struct Reader {
    toks: Vec<Token>,
    pos: usize,
    last_line: u64,
}

impl Reader {
    fn peek(&self) -> Option<&Token> {
        self.toks.get(self.pos)
    }

    fn next(&mut self) -> Option<&Token> {
        let t = self.toks.get(self.pos);
        self.pos += 1;
        t
    }

    fn line(&self) -> u64 {
        self.peek().map_or(self.last_line, |t| t.line)
    }

    /// Skips a section whose Begin was just consumed, nested sections included.
    fn skip_section(&mut self, name: &str, opened: u64) -> Result<(), Error> {
        let mut depth = 1usize;
        while let Some(t) = self.next() {
            match &t.tok {
                Tok::Begin(..) => depth += 1,
                Tok::End(_) => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(());
                    }
                }
                _ => {}
            }
        }
        Err(eof(name, opened))
    }
}

fn eof(section: &str, opened: u64) -> Error {
    perr(
        opened,
        Some(section),
        format!("end of file inside <{section}> (opened at line {opened}); the file is truncated"),
    )
}

/// A reference to a state in `<TransRel>` or a state set.
#[derive(Clone, Debug)]
enum StateRef {
    Index(u64),
    Name(String),
}

/// One item of a state list: a reference or a `<Consecutive>` range.
enum StateItem {
    One(StateRef, u64),
    Range(u64, u64, u64),
}

/// Reads a list of states (for `<States>` and the state sets) up to `</section>`.
fn read_state_items(r: &mut Reader, section: &str, opened: u64) -> Result<Vec<StateItem>, Error> {
    let mut items = Vec::new();
    loop {
        let Some(t) = r.next() else {
            return Err(eof(section, opened));
        };
        let line = t.line;
        match &t.tok {
            Tok::End(name) if name == section => return Ok(items),
            Tok::End(name) => {
                return Err(perr(
                    line,
                    Some(section),
                    format!("unexpected </{name}> in <{section}>"),
                ))
            }
            Tok::Int(v) => items.push(StateItem::One(StateRef::Index(*v), line)),
            Tok::Str(s) => items.push(StateItem::One(StateRef::Name(s.clone()), line)),
            Tok::Opt(_) => {}
            Tok::Begin(name, _) if name == "Consecutive" => {
                let name = name.clone();
                let mut bounds = Vec::new();
                loop {
                    let Some(t) = r.next() else {
                        return Err(eof(&name, line));
                    };
                    match &t.tok {
                        Tok::Int(v) => bounds.push(*v),
                        Tok::End(n) if *n == name => break,
                        _ => {
                            return Err(perr(
                                t.line,
                                Some("Consecutive"),
                                "expected two state ids in <Consecutive>",
                            ))
                        }
                    }
                }
                match bounds.as_slice() {
                    [a, b] if a <= b && *a > 0 => items.push(StateItem::Range(*a, *b, line)),
                    _ => {
                        return Err(perr(
                            line,
                            Some("Consecutive"),
                            "expected two state ids first ≤ last in <Consecutive>",
                        ))
                    }
                }
            }
            Tok::Begin(name, _) => {
                // An attribute block: skip it.
                let name = name.clone();
                r.skip_section(&name, line)?;
            }
        }
    }
}

/// The state table being built from `<States>`.
#[derive(Default)]
struct States {
    by_index: FxHashMap<u64, u32>,
    by_name: FxHashMap<String, u32>,
    names: Vec<String>,
    any_named: bool,
    max_index: u64,
}

impl States {
    fn add(
        &mut self,
        index: Option<u64>,
        name: Option<String>,
        line: u64,
        limit: usize,
    ) -> Result<(), Error> {
        if self.names.len() >= limit {
            return Err(perr(
                line,
                Some("States"),
                format!("more than {limit} states (Config::max_states)"),
            ));
        }
        let index = match index {
            Some(i) => i,
            None => self.max_index + 1,
        };
        if index == 0 {
            return Err(perr(
                line,
                Some("States"),
                "state id 0 is not allowed (ids start at 1)",
            ));
        }
        let dense = self.names.len() as u32;
        if self.by_index.insert(index, dense).is_some() {
            return Err(perr(
                line,
                Some("States"),
                format!("state id {index} declared twice"),
            ));
        }
        self.max_index = self.max_index.max(index);
        match name {
            Some(n) => {
                if self.by_name.insert(n.clone(), dense).is_some() {
                    return Err(perr(
                        line,
                        Some("States"),
                        format!("state {n:?} declared twice"),
                    ));
                }
                self.any_named = true;
                self.names.push(n);
            }
            None => self.names.push(String::new()),
        }
        Ok(())
    }

    fn resolve(&self, r: &StateRef, line: u64, section: &str) -> Result<u32, Error> {
        let found = match r {
            StateRef::Index(i) => self.by_index.get(i),
            StateRef::Name(n) => self.by_name.get(n).or_else(|| {
                // `name#id` refers to the same state as `name`.
                n.rsplit_once('#').and_then(|(n, _)| self.by_name.get(n))
            }),
        };
        found.copied().ok_or_else(|| {
            let what = match r {
                StateRef::Index(i) => format!("state id {i}"),
                StateRef::Name(n) => format!("state {n:?}"),
            };
            perr(
                line,
                Some(section),
                format!("{what} is not declared in <States>"),
            )
        })
    }
}

/// Splits `name#id` into its parts; other strings are plain names.
fn split_state_name(s: &str) -> (String, Option<u64>) {
    if let Some((name, id)) = s.rsplit_once('#') {
        if !name.is_empty() && !id.is_empty() && id.bytes().all(|c| c.is_ascii_digit()) {
            if let Ok(v) = id.parse::<u64>() {
                return (name.to_owned(), Some(v));
            }
        }
    }
    (s.to_owned(), None)
}

fn event_name(t: &Token) -> Option<String> {
    match &t.tok {
        Tok::Str(s) => Some(s.clone()),
        Tok::Int(v) => Some(v.to_string()),
        _ => None,
    }
}

/// Reads a libFAUDES `.gen` text (see the module documentation).
///
/// # Errors
/// [`ErrorKind::Parse`] with the 1-based line for malformed input;
/// [`ErrorKind::MultipleInitial`] for several initial states.
///
/// # Example
/// ```
/// use tdlkit_automata::io::{from_gen, to_gen};
/// let a = from_gen("<Generator> <Alphabet> a +C+ b </Alphabet> <States> 1 2 </States>
///     <TransRel> 1 a 2  2 b 1 </TransRel> <InitStates> 1 </InitStates>
///     <MarkedStates> 1 </MarkedStates> </Generator>").unwrap();
/// assert_eq!((a.num_states(), a.num_transitions()), (2, 2));
/// assert!(a.alphabet().is_controllable(a.alphabet().id("a").unwrap()));
/// assert_eq!(from_gen(&to_gen(&a, "g").unwrap()).unwrap(), a);
/// ```
pub fn from_gen(text: &str) -> Result<Automaton, Error> {
    let limit = Config::default().max_states;
    let toks = tokenize(text)?;
    let last_line = toks.last().map_or(1, |t| t.line);
    let mut r = Reader {
        toks,
        pos: 0,
        last_line,
    };
    let (root, root_line) = match r.next() {
        Some(Token {
            tok: Tok::Begin(name, _),
            line,
        }) => (name.clone(), *line),
        Some(t) => {
            return Err(perr(
                t.line,
                None,
                "expected a <Generator> (or <System>) tag at the start",
            ))
        }
        None => return Err(perr(1, None, "empty input: expected a <Generator>")),
    };
    // Older files put the name as the first string.
    if let Some(Token {
        tok: Tok::Str(_), ..
    }) = r.peek()
    {
        r.next();
    }

    let mut alphabet = Alphabet::new();
    let mut states = States::default();
    let mut seen_states = false;
    let mut trans: Vec<(StateRef, u64, String, StateRef, u64)> = Vec::new();
    let mut init_items: Vec<StateItem> = Vec::new();
    let mut marked_items: Vec<StateItem> = Vec::new();

    loop {
        let line = r.line();
        let Some(t) = r.next() else {
            return Err(eof(&root, root_line));
        };
        let (name, line) = match &t.tok {
            Tok::End(n) if *n == root => break,
            Tok::Begin(n, _) => (n.clone(), line),
            Tok::End(n) => return Err(perr(line, Some(n), format!("unexpected </{n}>"))),
            Tok::Opt(_) => continue,
            Tok::Str(_) | Tok::Int(_) => {
                return Err(perr(
                    line,
                    None,
                    format!("expected a section tag inside <{root}>"),
                ))
            }
        };
        match name.as_str() {
            "Alphabet" => loop {
                let Some(t) = r.next() else {
                    return Err(eof(&name, line));
                };
                let tl = t.line;
                match &t.tok {
                    Tok::End(n) if *n == name => break,
                    Tok::Opt(o) => {
                        // Attributes of the event just read.
                        if o.contains('C') && !alphabet.is_empty() {
                            let last = crate::event::EventId(alphabet.len() as u32 - 1);
                            alphabet.set_controllable(last, true);
                        }
                    }
                    Tok::Begin(n, _) => {
                        let n = n.clone();
                        r.skip_section(&n, tl)?;
                    }
                    Tok::End(n) => {
                        return Err(perr(tl, Some("Alphabet"), format!("unexpected </{n}>")))
                    }
                    _ => {
                        let ev = event_name(t).unwrap_or_default();
                        if alphabet.id(&ev).is_some() {
                            return Err(perr(
                                tl,
                                Some("Alphabet"),
                                format!("event {ev:?} declared twice"),
                            ));
                        }
                        alphabet
                            .insert(EventInfo::new(ev))
                            .map_err(|e| perr(tl, Some("Alphabet"), e.to_string()))?;
                    }
                }
            },
            "States" => {
                if seen_states {
                    return Err(perr(line, Some("States"), "<States> appears twice"));
                }
                seen_states = true;
                for item in read_state_items(&mut r, "States", line)? {
                    match item {
                        StateItem::One(StateRef::Index(i), l) => {
                            states.add(Some(i), None, l, limit)?
                        }
                        StateItem::One(StateRef::Name(n), l) => {
                            let (n, id) = split_state_name(&n);
                            states.add(id, Some(n), l, limit)?;
                        }
                        StateItem::Range(a, b, l) => {
                            if b - a >= (limit - states.names.len().min(limit)) as u64 {
                                return Err(perr(
                                    l,
                                    Some("Consecutive"),
                                    format!("more than {limit} states (Config::max_states)"),
                                ));
                            }
                            for i in a..=b {
                                states.add(Some(i), None, l, limit)?;
                            }
                        }
                    }
                }
            }
            "TransRel" => loop {
                let Some(t) = r.next() else {
                    return Err(eof(&name, line));
                };
                let tl = t.line;
                let src = match &t.tok {
                    Tok::End(n) if *n == name => break,
                    Tok::Int(v) => StateRef::Index(*v),
                    Tok::Str(s) => StateRef::Name(s.clone()),
                    Tok::Opt(_) => continue,
                    Tok::Begin(n, _) => {
                        // Transition attributes.
                        let n = n.clone();
                        r.skip_section(&n, tl)?;
                        continue;
                    }
                    Tok::End(n) => {
                        return Err(perr(tl, Some("TransRel"), format!("unexpected </{n}>")))
                    }
                };
                let mut parts = Vec::with_capacity(2);
                for _ in 0..2 {
                    match r.next() {
                        Some(t) if matches!(t.tok, Tok::Int(_) | Tok::Str(_)) => {
                            parts.push(t.tok.clone())
                        }
                        Some(t) => {
                            return Err(perr(
                                t.line,
                                Some("TransRel"),
                                "a transition is three tokens: source event target",
                            ))
                        }
                        None => return Err(eof(&name, line)),
                    }
                }
                let ev = match &parts[0] {
                    Tok::Str(s) => s.clone(),
                    Tok::Int(v) => v.to_string(),
                    _ => unreachable!("checked above"),
                };
                let dst = match &parts[1] {
                    Tok::Int(v) => StateRef::Index(*v),
                    Tok::Str(s) => StateRef::Name(s.clone()),
                    _ => unreachable!("checked above"),
                };
                trans.push((src, tl, ev, dst, tl));
            },
            "InitStates" => init_items.extend(read_state_items(&mut r, "InitStates", line)?),
            "MarkedStates" => marked_items.extend(read_state_items(&mut r, "MarkedStates", line)?),
            _ => r.skip_section(&name, line)?,
        }
    }

    let n = states.names.len();
    let resolve_items = |items: &[StateItem], section: &str| -> Result<Vec<u32>, Error> {
        let mut out = Vec::new();
        for item in items {
            match item {
                StateItem::One(sr, l) => out.push(states.resolve(sr, *l, section)?),
                StateItem::Range(a, b, l) => {
                    if b - a >= n as u64 {
                        return Err(perr(*l, Some(section), "range larger than <States>"));
                    }
                    for i in *a..=*b {
                        out.push(states.resolve(&StateRef::Index(i), *l, section)?);
                    }
                }
            }
        }
        Ok(out)
    };
    let mut init = resolve_items(&init_items, "InitStates")?;
    init.sort_unstable();
    init.dedup();
    let marked = resolve_items(&marked_items, "MarkedStates")?;

    let mut b = AutomatonBuilder::new(alphabet);
    b.add_states(n);
    b.explicit_marking();
    match init.as_slice() {
        [] => {}
        [s] => b.set_initial(StateId(*s)),
        many => {
            let mut ids: Vec<u64> = Vec::with_capacity(many.len());
            let mut index_of = vec![0u64; n];
            for (&i, &d) in &states.by_index {
                index_of[d as usize] = i;
            }
            for &d in many {
                ids.push(index_of[d as usize]);
            }
            return Err(Error::new(ErrorKind::MultipleInitial { states: ids }));
        }
    }
    for s in marked {
        b.set_marked(StateId(s), true);
    }
    for (src, sl, ev, dst, dl) in &trans {
        let s = states.resolve(src, *sl, "TransRel")?;
        let t = states.resolve(dst, *dl, "TransRel")?;
        let e = b.alphabet().id(ev).ok_or_else(|| {
            perr(
                *sl,
                Some("TransRel"),
                format!("event {ev:?} is not in the <Alphabet>"),
            )
        })?;
        b.add_transition(StateId(s), e, StateId(t));
    }
    if states.any_named {
        for (i, name) in states.names.iter().enumerate() {
            b.set_state_name(StateId(i as u32), name.clone());
        }
    }
    b.build()
        .map_err(|e| perr(r.last_line, None, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FAUDES_SYSTEM: &str = r#"<Generator name="my sys" ftype="System">

% 
%  Statistics for my sys
% 

<Alphabet>
a              +C+            b.q            c             
</Alphabet>

<States>
idle           done           s3             4             
</States>

<TransRel>
idle           a              done          
done           b.q            idle          
</TransRel>

<InitStates>
idle          
</InitStates>

<MarkedStates>
done          
</MarkedStates>


</Generator>
"#;

    const FAUDES_GENERATOR: &str = r#"<Generator>
<Alphabet>
alpha          beta          
</Alphabet>

<States>
<Consecutive>
1              7             
</Consecutive>
</States>

<TransRel>
1              alpha          2             
</TransRel>

<InitStates>
1
</InitStates>

<MarkedStates>
3              4              5             
</MarkedStates>
</Generator>
"#;

    #[test]
    fn reads_a_libfaudes_system() {
        let a = from_gen(FAUDES_SYSTEM).unwrap();
        assert_eq!(a.num_states(), 4);
        assert_eq!(a.num_transitions(), 2);
        let al = a.alphabet();
        assert!(al.is_controllable(al.id("a").unwrap()));
        assert!(!al.is_controllable(al.id("b.q").unwrap()));
        assert_eq!(a.initial(), Some(StateId(0)));
        assert_eq!(a.state_name(StateId(0)), Some("idle"));
        assert_eq!(a.state_name(StateId(3)), Some(""));
        assert_eq!(a.marked_states(), vec![StateId(1)]);
        let back = from_gen(&to_gen(&a, "my sys").unwrap()).unwrap();
        assert_eq!(back, a);
    }

    #[test]
    fn reads_consecutive_ranges() {
        let a = from_gen(FAUDES_GENERATOR).unwrap();
        assert_eq!(a.num_states(), 7);
        assert_eq!(a.marked_states().len(), 3);
        let text = to_gen(&a, "g").unwrap();
        assert!(!text.contains("System"));
        assert_eq!(from_gen(&text).unwrap(), a);
    }

    #[test]
    fn multiple_initial_states_are_an_error() {
        let text = FAUDES_GENERATOR.replace("<InitStates>\n1\n", "<InitStates>\n1 2\n");
        let e = from_gen(&text).unwrap_err();
        assert_eq!(e.kind(), &ErrorKind::MultipleInitial { states: vec![1, 2] });
        assert!(e.to_string().contains("determinize"));
    }

    #[test]
    fn no_initial_state_is_the_empty_generator() {
        let a = from_gen("<Generator><Alphabet/><States> 1 </States><TransRel/><InitStates/><MarkedStates/></Generator>")
            .unwrap();
        assert_eq!(a.initial(), None);
        assert_eq!(a.num_states(), 1);
    }

    #[test]
    fn bracket_syntax_and_old_names() {
        let a = from_gen(
            "[Generator] \"old one\" [Alphabet] \"x\" \"y\" +C+ [/Alphabet] [States] \"p\" \"q\" [/States] \
             [TransRel] \"p\" \"x\" \"q\" \"q\" \"y\" \"p\" [/TransRel] [InitStates] \"p\" [/InitStates] \
             [MarkedStates] \"q\" [/MarkedStates] [/Generator]",
        )
        .unwrap();
        assert_eq!(a.num_transitions(), 2);
        assert!(a.alphabet().is_controllable(a.alphabet().id("y").unwrap()));
    }

    #[test]
    fn errors_carry_lines() {
        let bad = FAUDES_SYSTEM.replace("done           b.q", "done           zz");
        let e = from_gen(&bad).unwrap_err();
        assert_eq!(e.line(), Some(17), "{e}");
        let bad = FAUDES_SYSTEM.replace("idle          \n</InitStates>", "nowhere\n</InitStates>");
        let e = from_gen(&bad).unwrap_err();
        assert_eq!(e.line(), Some(21), "{e}");
        let cut = &FAUDES_SYSTEM[..FAUDES_SYSTEM.find("</TransRel>").unwrap()];
        let e = from_gen(cut).unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        assert!(from_gen("").is_err());
        assert!(from_gen("<Generator").is_err());
        assert!(from_gen("<Generator> <States> <Consecutive> 1 99999999999999 </Consecutive> </States> </Generator>").is_err());
    }

    #[test]
    fn writer_refuses_what_faudes_cannot_hold() {
        let mut al = Alphabet::new();
        let e = al.insert(EventInfo::new("GoTo#1.succ")).unwrap();
        let mut b = AutomatonBuilder::new(al);
        b.add_states(2);
        b.set_initial(StateId(0));
        b.add_transition(StateId(0), e, StateId(1));
        assert!(matches!(
            to_gen(&b.build().unwrap(), "x").unwrap_err().kind(),
            ErrorKind::InvalidEvent { .. }
        ));
        let mut b = AutomatonBuilder::new(Alphabet::new());
        b.add_states(2);
        b.set_initial(StateId(0));
        b.add_transition(StateId(0), crate::EventId::EPSILON, StateId(1));
        assert!(to_gen(&b.build().unwrap(), "x").is_err());
    }

    #[test]
    fn awkward_names_round_trip() {
        let mut al = Alphabet::new();
        let names = ["a<b", "1abc", "12", "-", "a&b", "x>y", "+x", "%c", "[z]"];
        let ids: Vec<_> = names
            .iter()
            .map(|n| {
                al.insert(EventInfo::new(*n).with_controllable(n.len() % 2 == 0))
                    .unwrap()
            })
            .collect();
        let mut b = AutomatonBuilder::new(al);
        b.add_states(3);
        b.set_initial(StateId(0));
        b.explicit_marking();
        for (k, e) in ids.iter().enumerate() {
            b.add_transition(StateId((k % 3) as u32), *e, StateId(((k + 1) % 3) as u32));
        }
        b.set_state_name(StateId(0), "7");
        b.set_state_name(StateId(1), "%");
        b.set_state_name(StateId(2), "q<");
        b.set_marked(StateId(2), true);
        let mut a = b.build().unwrap();
        let text = to_gen(&a, "we\"ird").unwrap();
        assert_eq!(from_gen(&text).unwrap(), a, "{text}");
        // Mixed named and unnamed states: `name#id`.
        a.state_names = Some(vec!["p".into(), String::new(), "q<".into()]);
        let text = to_gen(&a, "mixed").unwrap();
        assert!(text.contains("p#1"), "{text}");
        assert_eq!(from_gen(&text).unwrap(), a, "{text}");
        // Quoted names cannot carry an id: the names are dropped.
        a.state_names = Some(vec!["7".into(), String::new(), "q".into()]);
        let back = from_gen(&to_gen(&a, "mixed").unwrap()).unwrap();
        assert_eq!(back.state_names, None);
    }
}

//! The checker of `property` declarations: resolves each formula's names against the
//! checked program (processes, their events and states, instances, agents) into a
//! [`PropertyDef`](crate::props::PropertyDef), reporting `E0021`–`E0024` with spans.
//!
//! A child of [`program`](super) because it is one of the program's checks (run by
//! `Program::check` once tasks and processes are resolved); the types it produces live in
//! [`props`](crate::props), which depends on nothing here.
//!
//! # Complexity
//! Linear in the size of the declarations (name lookups are hash probes; suggestions scan
//! the names of one process).

use std::collections::HashMap;

use tdlkit_automata::Status;

use super::{edit_distance, Program, Resolved};
use crate::ast::{self, Atom, Formula, FormulaKind, PropBody};
use crate::diag::{codes, Diagnostic};
use crate::props::{
    EventAtom, EventAtomKind, Goal, Owner, PropertyDef, PropertyKind, StateAtom, StateFormula,
};
use crate::span::{FileId, Span};

/// An atom classified.
enum Class {
    State(StateAtom),
    Event(EventAtomKind),
    Keyword(&'static str),
}

const KEYWORDS: &[&str] = &["success", "failure", "bound", "terminate"];

struct Checker<'p> {
    prog: &'p Program,
    file: FileId,
    diags: &'p mut Vec<Diagnostic>,
    labels: HashMap<String, ()>,
    /// `self` and every agent subscript the program's tasks use.
    agents: Vec<String>,
}

/// `self` and the agents of the leaves of every task (`GoTo_A` → `A`).
fn task_agents(prog: &Program) -> Vec<String> {
    fn walk(prog: &Program, e: &ast::Expr, out: &mut Vec<String>) {
        match &e.kind {
            ast::ExprKind::Leaf(l) => {
                if let Some(Resolved::Process(_, Some(a)) | Resolved::Task(_, Some(a))) =
                    prog.resolve(&l.name.name)
                {
                    out.push(a);
                }
            }
            ast::ExprKind::Chain { operands, .. } => {
                for o in operands {
                    walk(prog, o, out);
                }
            }
            ast::ExprKind::Binder { left, right, .. } => {
                walk(prog, left, out);
                walk(prog, right, out);
            }
            ast::ExprKind::Error => {}
        }
    }
    let mut out = vec!["self".to_owned()];
    for t in prog.tasks() {
        walk(prog, &t.body, &mut out);
    }
    out.sort();
    out.dedup();
    out
}

fn did_you_mean(name: &str, candidates: &[&str]) -> Option<String> {
    candidates
        .iter()
        .map(|c| (edit_distance(c, name), *c))
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, c)| format!("did you mean `{c}`?"))
}

impl Checker<'_> {
    fn err(&mut self, code: &'static str, msg: String, span: Span, label: &str, help: String) {
        self.diags.push(
            Diagnostic::error(code, msg)
                .with_label(self.file, span, label)
                .with_help(help),
        );
    }

    /// A process or instance owner for `base[slots]`, if it names one.
    fn owner_of(&self, atom: &Atom) -> Option<Owner> {
        let name = &atom.base.name;
        if atom.slots.is_empty() {
            if let Some(Resolved::Process(pi, agent)) = self.prog.resolve(name) {
                return Some(Owner::Process {
                    process: self.prog.processes()[pi].name.clone(),
                    agent,
                });
            }
        }
        // `GoTo1`, `GoTo12[2]`: a process name followed by a leaf number.
        let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
        if digits > 0 && digits < name.len() {
            let prefix = &name[..name.len() - digits];
            if let Some(p) = self.prog.process(prefix) {
                return Some(Owner::Instance {
                    name: atom.base_text(),
                    process: p.name.clone(),
                });
            }
        }
        None
    }

    fn classify(&mut self, atom: &Atom, span: Span) -> Option<Class> {
        let name = &atom.base.name;
        if atom.member.is_none() && atom.slots.is_empty() {
            if let Some(k) = KEYWORDS.iter().find(|k| **k == name.as_str()) {
                return Some(Class::Keyword(k));
            }
        }
        let owner = self.owner_of(atom);
        let Some(member) = &atom.member else {
            return match owner {
                Some(o) => Some(Class::State(StateAtom::Live {
                    owner: o,
                    state: None,
                })),
                None if self.labels.contains_key(name) && atom.slots.is_empty() => {
                    Some(Class::Event(EventAtomKind::Label(name.clone())))
                }
                None => {
                    if let Some(Resolved::Task(..)) = self.prog.resolve(name) {
                        self.err(
                            codes::PROPERTY_UNKNOWN,
                            format!("`{name}` is a task; a property names processes, instances and events"),
                            span,
                            "a task",
                            "name the processes it uses, e.g. `GoTo` or `GoTo1`".into(),
                        );
                        return None;
                    }
                    let mut cands: Vec<&str> = self
                        .prog
                        .processes()
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect();
                    cands.extend(self.labels.keys().map(String::as_str));
                    cands.sort();
                    let help = did_you_mean(name, &cands).unwrap_or_else(|| {
                        "a property names a process (`GoTo`), an instance (`GoTo1`, `GoTo1[2]`), `Process.state`, `Process.event`, an event label (`obst`) or `success`, `failure`, `bound`, `terminate`".into()
                    });
                    self.err(
                        codes::PROPERTY_UNKNOWN,
                        format!("unknown name `{}` in a property", atom.base_text()),
                        span,
                        "not a process, instance or event",
                        help,
                    );
                    None
                }
            };
        };
        let m = &member.name;
        match owner {
            Some(o) => {
                let pname = match &o {
                    Owner::Process { process, .. } | Owner::Instance { process, .. } => process,
                    Owner::Agent(_) => unreachable!(),
                };
                let p = self
                    .prog
                    .process(pname)
                    .expect("owners name known processes");
                let is_event = p.events.iter().any(|e| &e.name == m);
                let is_state = p.states.iter().any(|s| s == m);
                match (is_event, is_state) {
                    (true, true) => {
                        self.err(
                            codes::PROPERTY_MEMBER,
                            format!("`{m}` is both a state and an event of `{pname}`"),
                            member.span,
                            "ambiguous",
                            format!("rename the state or the event in `process {pname}`"),
                        );
                        None
                    }
                    (true, false) => Some(Class::Event(EventAtomKind::Member {
                        owner: o,
                        label: m.clone(),
                    })),
                    (false, true) => Some(Class::State(StateAtom::Live {
                        owner: o,
                        state: Some(m.clone()),
                    })),
                    (false, false) => {
                        let mut cands: Vec<&str> =
                            p.events.iter().map(|e| e.name.as_str()).collect();
                        cands.extend(p.states.iter().map(String::as_str));
                        let help = did_you_mean(m, &cands).unwrap_or_else(|| {
                            format!(
                                "the states of `{pname}` are {}; its events are {}",
                                p.states.join(", "),
                                p.events
                                    .iter()
                                    .map(|e| e.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )
                        });
                        self.err(
                            codes::PROPERTY_MEMBER,
                            format!("`{pname}` has no state or event `{m}`"),
                            member.span,
                            "not declared by this process",
                            help,
                        );
                        None
                    }
                }
            }
            None if atom.slots.is_empty() && !self.agents.iter().any(|a| a == name) => {
                // Neither a process, an instance nor an agent of any task: a typo
                // (`Detct.start`), which would otherwise hold vacuously.
                let mut cands: Vec<&str> = self
                    .prog
                    .processes()
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect();
                cands.extend(self.agents.iter().map(String::as_str));
                let help = did_you_mean(name, &cands).unwrap_or_else(|| {
                    format!(
                        "`{name}.{m}` needs a process, an instance (`GoTo1`) or an agent the tasks use ({})",
                        self.agents.join(", ")
                    )
                });
                self.err(
                    codes::PROPERTY_UNKNOWN,
                    format!("unknown process, instance or agent `{name}` in a property"),
                    atom.base.span,
                    "not a process, instance or agent",
                    help,
                );
                None
            }
            None if atom.slots.is_empty() => {
                // An agent: `A.obst`. The label must be declared by some process.
                if self.labels.contains_key(m) {
                    Some(Class::Event(EventAtomKind::Member {
                        owner: Owner::Agent(name.clone()),
                        label: m.clone(),
                    }))
                } else {
                    let cands: Vec<&str> = self.labels.keys().map(String::as_str).collect();
                    let help = did_you_mean(m, &cands)
                        .unwrap_or_else(|| "name an event some process declares".into());
                    self.err(
                        codes::PROPERTY_MEMBER,
                        format!("no process declares an event `{m}`"),
                        member.span,
                        "unknown event",
                        help,
                    );
                    None
                }
            }
            None => {
                self.err(
                    codes::PROPERTY_UNKNOWN,
                    format!("unknown instance `{}`", atom.base_text()),
                    atom.base.span,
                    "not a process followed by a leaf number",
                    "instances are named `<Process><n>` and `<Process><n>[<slot>]` (see `tdl compile --format json`)".into(),
                );
                None
            }
        }
    }

    fn state_formula(&mut self, f: &Formula) -> Option<StateFormula> {
        match &f.kind {
            FormulaKind::Atom(a) => match self.classify(a, f.span)? {
                Class::State(s) => Some(StateFormula::Atom(s, f.span, a.to_source())),
                Class::Keyword(k) if k != "terminate" => Some(StateFormula::Atom(
                    StateAtom::Status(match k {
                        "success" => Status::Success,
                        "failure" => Status::Failure,
                        _ => Status::Bound,
                    }),
                    f.span,
                    k.to_owned(),
                )),
                Class::Keyword(_) => {
                    self.err(
                        codes::PROPERTY_KIND,
                        "`terminate` is a goal, not a state".into(),
                        f.span,
                        "not a state",
                        "in a state formula write `success || failure || bound`".into(),
                    );
                    None
                }
                Class::Event(_) => {
                    self.err(
                        codes::PROPERTY_KIND,
                        format!("`{}` is an event, but a state formula is expected here", a.to_source()),
                        f.span,
                        "an event",
                        "a state formula names processes (`GoTo`), instances (`GoTo1`) or local states (`GoTo.moving`); events go in `never E after F`, `always E -> G`".into(),
                    );
                    None
                }
            },
            FormulaKind::Not(x) => Some(StateFormula::Not(Box::new(self.state_formula(x)?))),
            FormulaKind::And(v) => {
                let parts: Vec<Option<StateFormula>> =
                    v.iter().map(|x| self.state_formula(x)).collect();
                Some(StateFormula::And(parts.into_iter().collect::<Option<_>>()?))
            }
            FormulaKind::Or(v) => {
                let parts: Vec<Option<StateFormula>> =
                    v.iter().map(|x| self.state_formula(x)).collect();
                Some(StateFormula::Or(parts.into_iter().collect::<Option<_>>()?))
            }
            FormulaKind::Error => None,
        }
    }

    /// Flattens `a | (b | c)` into atoms; `&&` and `!` are errors.
    fn alternatives<'f>(&mut self, f: &'f Formula, out: &mut Vec<(&'f Atom, Span)>) -> bool {
        match &f.kind {
            FormulaKind::Atom(a) => {
                out.push((a, f.span));
                true
            }
            FormulaKind::Or(v) => v.iter().all(|x| self.alternatives(x, out)),
            FormulaKind::And(_) | FormulaKind::Not(_) => {
                self.err(
                    codes::PROPERTY_KIND,
                    "events combine with `|` only".into(),
                    f.span,
                    "`&&` or `!` over events",
                    "an event set is `e1 | e2 | …`: two events never happen in one step".into(),
                );
                false
            }
            FormulaKind::Error => false,
        }
    }

    /// An event set; with `goal`, the keywords `success` and `terminate` are accepted.
    fn events(&mut self, f: &Formula, goal: Option<&mut Goal>) -> Option<Vec<EventAtom>> {
        let mut atoms = Vec::new();
        if !self.alternatives(f, &mut atoms) {
            return None;
        }
        let mut out = Vec::new();
        let mut ok = true;
        let mut g = goal;
        for (a, span) in atoms {
            match self.classify(a, span) {
                Some(Class::Event(kind)) => out.push(EventAtom {
                    kind,
                    span,
                    text: a.to_source(),
                }),
                Some(Class::Keyword("failure")) if g.is_none() => out.push(EventAtom {
                    kind: EventAtomKind::AnyFailure,
                    span,
                    text: "failure".into(),
                }),
                Some(Class::Keyword(k @ ("success" | "terminate"))) if g.is_some() => {
                    let gg = g.as_mut().expect("checked");
                    if k == "success" {
                        gg.success = true;
                    } else {
                        gg.terminate = true;
                    }
                }
                Some(Class::Keyword(k)) => {
                    let help = if g.is_some() {
                        "a goal is events, `success` or `terminate`"
                    } else {
                        "an event set is events and `failure` (any elementary failure)"
                    };
                    self.err(
                        codes::PROPERTY_KIND,
                        format!("`{k}` is not allowed here"),
                        span,
                        "not an event",
                        help.into(),
                    );
                    ok = false;
                }
                Some(Class::State(_)) => {
                    self.err(
                        codes::PROPERTY_KIND,
                        format!(
                            "`{}` is a process or state, but an event is expected here",
                            a.to_source()
                        ),
                        span,
                        "not an event",
                        format!("name one of its events, e.g. `{}.start`", a.base_text()),
                    );
                    ok = false;
                }
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn goal(&mut self, f: &Formula) -> Option<Goal> {
        let mut g = Goal::default();
        let events = self.events(f, Some(&mut g))?;
        g.events = events;
        Some(g)
    }

    /// Whether every atom of `f` is an event (so `never f` forbids events).
    fn all_events(&self, f: &Formula) -> bool {
        let mut all = true;
        let mut any = false;
        f.for_each_atom(&mut |a, _| {
            any = true;
            let ev = (a.member.is_none()
                && a.slots.is_empty()
                && self.labels.contains_key(&a.base.name)
                && self.owner_of(a).is_none())
                || a.member.as_ref().is_some_and(|m| match self.owner_of(a) {
                    Some(Owner::Process { process, .. })
                    | Some(Owner::Instance { process, .. }) => self
                        .prog
                        .process(&process)
                        .is_some_and(|p| p.events.iter().any(|e| e.name == m.name)),
                    _ => true,
                });
            all &= ev;
        });
        any && all && !matches!(f.kind, FormulaKind::And(_) | FormulaKind::Not(_))
    }

    fn property(&mut self, p: &ast::Property) -> Option<PropertyKind> {
        match &p.body {
            PropBody::Never { what, order: None } => {
                if self.all_events(what) {
                    Some(PropertyKind::NeverEvent {
                        events: self.events(what, None)?,
                        order: None,
                    })
                } else {
                    Some(PropertyKind::NeverState(self.state_formula(what)?))
                }
            }
            PropBody::Never {
                what,
                order: Some((o, f)),
            } => {
                let events = self.events(what, None);
                let other = self.events(f, None);
                Some(PropertyKind::NeverEvent {
                    events: events?,
                    order: Some((*o, other?)),
                })
            }
            PropBody::Always { what, then: None } => Some(PropertyKind::NeverState(
                StateFormula::Not(Box::new(self.state_formula(what)?)),
            )),
            PropBody::Always {
                what,
                then: Some(g),
            } => {
                let trigger = self.events(what, None);
                let goal = self.goal(g);
                Some(PropertyKind::Response {
                    trigger: trigger?,
                    goal: goal?,
                })
            }
            PropBody::Eventually { goal, unless } => {
                let g = self.goal(goal);
                let u = match unless {
                    Some(u) => self.events(u, None),
                    None => Some(Vec::new()),
                };
                Some(PropertyKind::Eventually {
                    goal: g?,
                    unless: u?,
                })
            }
        }
    }
}

/// Checks the property declarations of the program's files (prelude excluded).
pub(crate) fn check_properties(
    prog: &Program,
    asts: &[(FileId, ast::Property)],
    diags: &mut Vec<Diagnostic>,
) -> Vec<PropertyDef> {
    let mut labels: HashMap<String, ()> = HashMap::new();
    for p in prog.processes() {
        for e in &p.events {
            labels.insert(e.name.clone(), ());
        }
    }
    let agents = task_agents(prog);
    let mut out: Vec<PropertyDef> = Vec::new();
    for (file, p) in asts {
        if let Some(prev) = out.iter().find(|d| d.name == p.name.name) {
            diags.push(
                Diagnostic::error(
                    codes::DUPLICATE_DEFINITION,
                    format!("property `{}` is defined twice", p.name.name),
                )
                .with_label(*file, p.name.span, "defined again here")
                .with_secondary(prev.file, prev.span, "first defined here")
                .with_help("rename one of them"),
            );
            continue;
        }
        let mut c = Checker {
            prog,
            file: *file,
            diags,
            labels: labels.clone(),
            agents: agents.clone(),
        };
        if let Some(kind) = c.property(p) {
            out.push(PropertyDef {
                name: p.name.name.clone(),
                file: *file,
                span: p.name.span,
                decl_span: p.span,
                kind,
            });
        }
    }
    out
}

//! Witness expansion for the compositional compilation: a path of the root generator to a
//! goal state, rewritten record by record into a trace of the task's events.
//!
//! The walk keeps one [`Rec`] per construction (leaf, `;`-like union, product, `::`) and per
//! abstraction, each with the generator it produced. [`Rec::expand`] takes a path of a
//! record's generator (steps `(from, label, to)` from its initial state) and returns, for
//! every step, the task events it stands for (its *segment*: the hidden events taken
//! silently, then the step's own event if it has one), and the instances active at the end:
//!
//! * a **leaf** is the task's own process: a step is its event;
//! * an **abstraction** (hiding, then the quotient by delay bisimilarity) is undone step by
//!   step: from the current state of its input, a step into class `c` by `e` is matched by
//!   `τ* e` into a member of `c` (`τ*` alone for a silent step), found breadth-first. Delay
//!   bisimilarity guarantees the match from *any* member of the class (van Glabbeek &
//!   Weijland 1996, §1.4), so matching one step at a time never needs to backtrack. The
//!   matched path is then expanded in the input;
//! * a **product** (`||`, `#`) splits each step by the move it recorded (left, right or
//!   both operands, and their states after it) into paths of the operands, expands both,
//!   and merges their segments step by step. An operand's silent events come just before
//!   its next step, when no other operand moves, so they cannot change how the others
//!   synchronise (only the operand's own state, which the quotient matched, is seen by
//!   them when they move);
//! * a **union** (`;`, `:`, `?`, `;;`) splits the path into runs of its operands at the
//!   junctions between them (ε-edges that stand for no event); each run starts at its
//!   operand's initial state (`;;` restarts `R`).
//!
//! * `R :: S` splits each step by the participants it recorded into runs of `R` and of the
//!   slots' copies of `S`, replaying the construction's spawn rule (a success of `R` restarts
//!   `R` and starts a copy in the lowest free slot; a copy's run ends when it terminates),
//!   and checks the tuple it reaches against the recorded one.
//!
//! The expansion only ever follows edges of the generators the walk built, so its result is
//! a path of the flat automaton (the products and unions are the compiler's own
//! constructions on delay bisimilar operands); `tdlkit-verify` replays every witness on the
//! flat automaton in its tests.

use std::collections::VecDeque;

use tdlkit_automata::{EventInfo, Status};

use crate::compile::{Active, AsyncTrace, Gen, Moved, ProductMove, EMPTY, EPS};

/// The states a witness leads to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WitnessGoal {
    /// A state from which no final state is reachable (a deadlock or a livelock).
    Blocking,
    /// A state of status `bound` (the `::` copy bound reached).
    Bound,
}

/// A trace of the flat task, found through the abstractions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AbstractWitness {
    /// Event names from the initial state (ε moves left out).
    pub events: Vec<String>,
    /// The instances active at its end, with their local states.
    pub active: Vec<Active>,
}

/// What one record did.
pub(crate) enum RecKind {
    /// A leaf's generator.
    Leaf,
    /// `;`, `:`, `?` or `;;` of records `left` (states `0..n`) and `right` (from `n`).
    Union { left: usize, right: usize, n: u32 },
    /// `||` or `#`, with every state's recorded moves (sorted by `(event, target)`).
    Product {
        left: usize,
        right: usize,
        moves: Vec<Vec<ProductMove>>,
    },
    /// Hiding and the quotient over record `input`; `None`: left unabstracted.
    Abstraction { input: usize, view: Option<View> },
    /// `R :: S` of record `left` (`R`) and the slots' copies of `S`, with its tuples and moves.
    AsyncRec {
        left: usize,
        copies: Vec<usize>,
        trace: AsyncTrace,
    },
}

/// How an abstraction's states stand for its input's.
pub(crate) struct View {
    /// Input state → state of the result (`u32::MAX`: unreachable, dropped).
    of: Vec<u32>,
    /// The events hidden by this abstraction (sorted): silent in the input's steps.
    hidden: Vec<u32>,
}

impl View {
    /// From the accessible part's `order` (new → input state) and the quotient's classes.
    pub(crate) fn new(
        n_in: usize,
        order: &[u32],
        class: Option<Vec<u32>>,
        hidden: Vec<u32>,
    ) -> View {
        let mut of = vec![u32::MAX; n_in];
        for (new, &old) in order.iter().enumerate() {
            of[old as usize] = class.as_ref().map_or(new as u32, |c| c[new]);
        }
        View { of, hidden }
    }
}

/// One construction or abstraction and the generator it produced.
pub(crate) struct Rec {
    pub(crate) gen: Gen,
    pub(crate) kind: RecKind,
}

/// A test of a generator's states.
type StateTest<'a> = Box<dyn Fn(u32) -> bool + 'a>;

/// A path: `(from, label, to)` steps from the generator's initial state.
type Path = Vec<(u32, u32, u32)>;

/// The expansion of a path: each step's events, and the instances active at its end.
struct Expanded {
    segs: Vec<Vec<u32>>,
    end: Vec<Active>,
}

/// The witnesses of every goal the root generator `g` (record `root`) reaches.
pub(crate) fn find(
    recs: &[Rec],
    root: usize,
    g: &Gen,
    infos: &[EventInfo],
) -> Vec<(WitnessGoal, Result<AbstractWitness, String>)> {
    let co = coaccessible(g);
    let goals: [(WitnessGoal, StateTest); 2] = [
        (WitnessGoal::Blocking, Box::new(|q| !co[q as usize])),
        (
            WitnessGoal::Bound,
            Box::new(|q| g.status[q as usize] == Some(Status::Bound)),
        ),
    ];
    let mut out = Vec::new();
    for (goal, hit) in goals {
        let Some(path) = shortest(g, g.initial, &|_| true, None, &hit) else {
            continue;
        };
        let w = expand(recs, root, &path).map(|x| AbstractWitness {
            events: x
                .segs
                .iter()
                .flatten()
                .map(|&e| infos[e as usize].name.clone())
                .collect(),
            active: x.end,
        });
        out.push((goal, w));
    }
    out
}

/// States of `g` from which a final state (any status) is reachable.
fn coaccessible(g: &Gen) -> Vec<bool> {
    let n = g.len();
    let mut rev: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (q, row) in g.trans.iter().enumerate() {
        for &(_, t) in row {
            rev[t as usize].push(q as u32);
        }
    }
    let mut co: Vec<bool> = g.status.iter().map(Option::is_some).collect();
    let mut stack: Vec<u32> = (0..n as u32).filter(|&q| co[q as usize]).collect();
    while let Some(q) = stack.pop() {
        for &p in &rev[q as usize] {
            if !co[p as usize] {
                co[p as usize] = true;
                stack.push(p);
            }
        }
    }
    co
}

/// A shortest path of `g` from `from` whose edges satisfy `free`, except one last edge
/// labelled `last` if given, ending in a state with `goal` (breadth-first, in row order).
fn shortest(
    g: &Gen,
    from: u32,
    free: &dyn Fn(u32) -> bool,
    last: Option<u32>,
    goal: &dyn Fn(u32) -> bool,
) -> Option<Path> {
    let n = g.len();
    let mut parent: Vec<(u32, u32)> = vec![(u32::MAX, 0); n];
    let mut seen = vec![false; n];
    seen[from as usize] = true;
    let mut queue = VecDeque::from([from]);
    let back = |parent: &[(u32, u32)], mut q: u32| {
        let mut path = Vec::new();
        while q != from {
            let (p, e) = parent[q as usize];
            path.push((p, e, q));
            q = p;
        }
        path.reverse();
        path
    };
    if last.is_none() && goal(from) {
        return Some(Vec::new());
    }
    while let Some(q) = queue.pop_front() {
        for &(e, t) in &g.trans[q as usize] {
            if Some(e) == last && goal(t) {
                let mut path = back(&parent, q);
                path.push((q, e, t));
                return Some(path);
            }
            if free(e) && !seen[t as usize] {
                seen[t as usize] = true;
                parent[t as usize] = (q, e);
                if last.is_none() && goal(t) {
                    return Some(back(&parent, t));
                }
                queue.push_back(t);
            }
        }
    }
    None
}

/// Expands `path` of record `id` (module docs).
fn expand(recs: &[Rec], id: usize, path: &[(u32, u32, u32)]) -> Result<Expanded, String> {
    let rec = &recs[id];
    let last = path.last().map_or(rec.gen.initial, |s| s.2);
    match &rec.kind {
        RecKind::Leaf => Ok(Expanded {
            segs: path
                .iter()
                .map(|&(_, e, _)| if e == EPS { vec![] } else { vec![e] })
                .collect(),
            end: rec.gen.prov[last as usize].to_vec(),
        }),
        RecKind::AsyncRec {
            left,
            copies,
            trace,
        } => split_async(
            recs,
            *left,
            copies,
            trace,
            path,
            rec.gen.status[last as usize],
        ),
        RecKind::Abstraction { input, view: None } => expand(recs, *input, path),
        RecKind::Abstraction {
            input,
            view: Some(view),
        } => unabstract(recs, *input, view, path),
        RecKind::Product { left, right, moves } => split_product(
            recs,
            (*left, *right),
            moves,
            path,
            rec.gen.status[last as usize],
        ),
        RecKind::Union { left, right, n } => split_union(recs, &rec.gen, (*left, *right), *n, path),
    }
}

/// Matches each step of an abstraction's path by `τ* e` (or `τ*`) in its input.
fn unabstract(
    recs: &[Rec],
    input: usize,
    view: &View,
    path: &[(u32, u32, u32)],
) -> Result<Expanded, String> {
    let g = &recs[input].gen;
    let silent = |e: u32| e == EPS || view.hidden.binary_search(&e).is_ok();
    let mut at = g.initial;
    let mut inner: Path = Vec::new();
    let mut bounds = Vec::with_capacity(path.len());
    for &(_, e, to) in path {
        let last = (e != EPS).then_some(e);
        let piece = shortest(g, at, &silent, last, &|q| view.of[q as usize] == to)
            .ok_or_else(|| format!("no match for an abstract step by event {e}"))?;
        at = piece.last().map_or(at, |s| s.2);
        inner.extend(piece);
        bounds.push(inner.len());
    }
    let x = expand(recs, input, &inner)?;
    let mut segs = Vec::with_capacity(path.len());
    let mut start = 0;
    for b in bounds {
        segs.push(x.segs[start..b].concat());
        start = b;
    }
    Ok(Expanded { segs, end: x.end })
}

/// Splits a product's path into its operands' paths by the recorded moves.
fn split_product(
    recs: &[Rec],
    (left, right): (usize, usize),
    moves: &[Vec<ProductMove>],
    path: &[(u32, u32, u32)],
    end_status: Option<Status>,
) -> Result<Expanded, String> {
    let (mut r, mut s) = (recs[left].gen.initial, recs[right].gen.initial);
    let (mut lp, mut rp): (Path, Path) = (Vec::new(), Vec::new());
    let mut who = Vec::with_capacity(path.len());
    for &(from, e, to) in path {
        let row = &moves[from as usize];
        let i = row
            .binary_search_by_key(&(e, to), |&(e, t, ..)| (e, t))
            .map_err(|_| "a product step without its recorded move".to_owned())?;
        let (_, _, moved, r2, s2) = row[i];
        if moved != Moved::Right {
            lp.push((r, e, r2));
            r = r2;
        }
        if moved != Moved::Left {
            rp.push((s, e, s2));
            s = s2;
        }
        who.push(moved);
    }
    let (mut x, mut y) = (expand(recs, left, &lp)?, expand(recs, right, &rp)?);
    let (mut li, mut ri) = (x.segs.drain(..), y.segs.drain(..));
    let mut segs = Vec::with_capacity(path.len());
    for (&(_, e, _), moved) in path.iter().zip(who) {
        let seg = match moved {
            Moved::Left => li.next().unwrap_or_default(),
            Moved::Right => ri.next().unwrap_or_default(),
            Moved::Both => {
                // Each operand's segment ends with the shared event: take it once.
                let (mut a, mut b) = (li.next().unwrap_or_default(), ri.next().unwrap_or_default());
                a.pop();
                b.pop();
                a.extend(b);
                if e != EPS {
                    a.push(e);
                }
                a
            }
        };
        segs.push(seg);
    }
    let end = if end_status.is_some() {
        Vec::new()
    } else {
        x.end.into_iter().chain(y.end).collect()
    };
    Ok(Expanded { segs, end })
}

/// Splits a union's path into runs of its operands at the junctions between them.
fn split_union(
    recs: &[Rec],
    union: &Gen,
    (left, right): (usize, usize),
    n: u32,
    path: &[(u32, u32, u32)],
) -> Result<Expanded, String> {
    // Runs: (record, offset, steps, indices of the path's steps).
    let mut runs: Vec<(usize, u32, Path, Vec<usize>)> = vec![(left, 0, Vec::new(), Vec::new())];
    for (i, &(from, e, to)) in path.iter().enumerate() {
        let (a, b) = (from >= n, to >= n);
        if a == b {
            let run = runs.last_mut().expect("one run at least");
            run.2.push((from - run.1, e, to - run.1));
            run.3.push(i);
        } else {
            let (rec, off) = if b { (right, n) } else { (left, 0) };
            if to - off != recs[rec].gen.initial {
                return Err("a junction that does not enter an initial state".into());
            }
            runs.push((rec, off, Vec::new(), Vec::new()));
        }
    }
    let mut segs = vec![Vec::new(); path.len()];
    let mut end = Vec::new();
    for (rec, _, steps, idx) in runs {
        let x = expand(recs, rec, &steps)?;
        for (i, seg) in idx.into_iter().zip(x.segs) {
            segs[i] = seg;
        }
        end = x.end;
    }
    // A path ending on a junction (final in its operand, not in the union) ends where the
    // compiler's junction takes its live set from: the operand it enters.
    let last = path.last().map_or(union.initial, |s| s.2);
    let (side, off) = if last >= n { (right, n) } else { (left, 0) };
    if union.status[last as usize].is_none()
        && recs[side].gen.status[(last - off) as usize].is_some()
    {
        let enters = union.trans[last as usize]
            .iter()
            .find(|&&(e, t)| e == EPS && (t >= n) != (last >= n));
        if let Some(&(_, t)) = enters {
            end = expand(recs, if t >= n { right } else { left }, &[])?.end;
        }
    }
    Ok(Expanded { segs, end })
}

/// The runs of `R :: S` while a path is split: each run's component, path and the path's
/// step index of each of its steps.
struct Runs {
    runs: Vec<(usize, Path, Vec<usize>)>,
    /// Per component (0: `R`, `j + 1`: slot `j`), its current run.
    current: Vec<Option<usize>>,
}

impl Runs {
    fn start(&mut self, comp: usize, rec: usize) {
        self.runs.push((rec, Vec::new(), Vec::new()));
        self.current[comp] = Some(self.runs.len() - 1);
    }
}

/// Splits a path of `R :: S` into runs of `R` and of the copies by the recorded moves and
/// the construction's spawn rule (`Compiler::async_rec`).
fn split_async(
    recs: &[Rec],
    left: usize,
    copies: &[usize],
    trace: &AsyncTrace,
    path: &[(u32, u32, u32)],
    end_status: Option<Status>,
) -> Result<Expanded, String> {
    let k = copies.len();
    let comp_rec = |c: usize| if c == 0 { left } else { copies[c - 1] };
    let gen = |c: usize| &recs[comp_rec(c)].gen;
    let mut runs = Runs {
        runs: Vec::new(),
        current: vec![None; k + 1],
    };
    let mut t: Vec<u32> = vec![EMPTY; k + 1];
    t[0] = gen(0).initial;
    runs.start(0, left);
    // Which run and which of its steps each path step's participants took.
    let mut parts_of: Vec<Vec<(usize, usize)>> = Vec::with_capacity(path.len());
    spawn_if_succeeded(&mut runs, &mut t, recs, left, copies)?;
    for (i, &(from, e, to)) in path.iter().enumerate() {
        let row = &trace.moves[from as usize];
        let m = row
            .binary_search_by_key(&(e, to), |m| (m.0, m.1))
            .map_err(|_| "a `::` step without its recorded move".to_owned())?;
        let mut took = Vec::new();
        let mut r_moved = false;
        for &(c, q2) in row[m].2.iter() {
            let c = c as usize;
            let run = runs.current[c].ok_or("a `::` move of a component without a run")?;
            let r = &mut runs.runs[run];
            r.1.push((t[c], e, q2));
            r.2.push(i);
            took.push((run, r.1.len() - 1));
            t[c] = q2;
            if c == 0 {
                r_moved = true;
            } else if gen(c).status[q2 as usize].is_some() {
                runs.current[c] = None;
                t[c] = EMPTY;
            }
        }
        if r_moved {
            spawn_if_succeeded(&mut runs, &mut t, recs, left, copies)?;
        }
        if let Some(want) = &trace.tuples[to as usize] {
            if want[..] != t[..] {
                return Err("a `::` step reached another tuple than the recorded one".into());
            }
        }
        parts_of.push(took);
    }
    let mut expanded = Vec::with_capacity(runs.runs.len());
    for (rec, steps, _) in &runs.runs {
        expanded.push(expand(recs, *rec, steps)?);
    }
    let mut segs = Vec::with_capacity(path.len());
    for (&(_, e, _), took) in path.iter().zip(&parts_of) {
        let mut seg = Vec::new();
        for &(run, j) in took {
            let mut s = expanded[run].segs[j].clone();
            if e != EPS && took.len() > 1 {
                s.pop();
            }
            seg.extend(s);
        }
        if e != EPS && took.len() > 1 {
            seg.push(e);
        }
        segs.push(seg);
    }
    let end = if end_status.is_some() {
        Vec::new()
    } else {
        runs.current
            .iter()
            .flatten()
            .flat_map(|&run| expanded[run].end.iter().copied())
            .collect()
    };
    Ok(Expanded { segs, end })
}

/// The spawn rule: `R` in a success state restarts and starts a copy in the lowest free slot
/// (a copy whose initial state is final ends at once).
fn spawn_if_succeeded(
    runs: &mut Runs,
    t: &mut [u32],
    recs: &[Rec],
    left: usize,
    copies: &[usize],
) -> Result<(), String> {
    let r = &recs[left].gen;
    if r.status[t[0] as usize] != Some(Status::Success) {
        return Ok(());
    }
    let Some(j) = (0..copies.len()).find(|&j| t[j + 1] == EMPTY) else {
        // Every slot taken: the construction's `bound` terminal, where the path ends.
        return Ok(());
    };
    t[0] = r.initial;
    runs.start(0, left);
    let c = &recs[copies[j]].gen;
    runs.start(j + 1, copies[j]);
    if c.status[c.initial as usize].is_none() {
        t[j + 1] = c.initial;
    } else {
        runs.current[j + 1] = None;
    }
    Ok(())
}

//! The run-time interpretation of a [`Hybrid`] task (modular, on-the-fly supervision).
//!
//! The state is a tree of component states over the task's hybrid tree: the current state
//! of every live explicit part, the current operand of every `;`/`?`/`:` node, and the joint
//! terminal status of every `||`/`#` node that has ended. Moves follow SPEC §2 exactly as
//! the monolithic compiler builds them:
//!
//! - `;` / `:` / `?`: a final state of the current operand is not final for the node; an
//!   ε-move enters the next operand (`:` only after a success, its failure ends the node;
//!   `?` only after a failure, its success ends the node). The last operand's status is
//!   the node's; `bound` always ends it;
//! - `||`: an event in both operands' live alphabets (the alphabets of the instances live
//!   in them now, see `live.rs`) moves both; an event in only one of them moves that operand
//!   alone (an instance that has ended or not yet started takes no part). When both have
//!   ended, the node ends with the status of the one that moved last (both at once:
//!   `success` iff both succeeded); a `bound` operand ends it at once as `bound`;
//! - `#`: as `||` over live pairs; the first operand to end ends the node with its status
//!   (both at once: `success` iff both), interrupting the other;
//! - `::`: `R` beside `k` slots of copies of `S` (see `async_rec`), as the monolithic
//!   compiler's bounded construction, with the slots interpreted side by side.
//!
//! Where a part is nondeterministic on an event, [`HybridState::fire`] takes its smallest
//! target (the monolithic supervisor takes the smallest product state; for deterministic
//! processes, the prelude's among them, the two are the same move);
//! [`HybridState::successors`] lists every choice. ε-moves are taken in preorder of the tree
//! (leftmost node first; a part's ε-edges smallest target first).
//!
//! Cost: an event that only one part has (every local event) is checked and taken at that
//! part in `O(log d)`, and propagates upwards only while statuses change; a shared event
//! walks down from the lowest node above all its parts, along the operands whose alphabets
//! have it (at a `::`, every live slot that has it). The ε-moves and the
//! parts with controllable events are kept in ordered sets, so an idle tick costs `O(1)`.

use std::collections::BTreeSet;
use std::sync::Arc;

use tdlkit_automata::{EventId, Status};
use tdlkit_ir::{Active, Hybrid, HybridNode};

mod async_rec;
mod live;

use live::LiveTables;

const EPS: u32 = u32::MAX;
const NONE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Part,
    Seq,
    Fallback,
    Cond,
    Par,
    Dis,
    AsyncRec,
}

/// Whether a `;` or `?` node (`kind`) goes on to its next operand after its current one
/// ended with `s`: `;` after either status, `?` after a failure only (`bound` never).
fn continues(kind: Kind, s: Option<Status>) -> bool {
    match kind {
        Kind::Fallback => s == Some(Status::Failure),
        _ => matches!(s, Some(Status::Success | Status::Failure)),
    }
}

/// One explicit part, with transitions in global event ids.
#[derive(Debug)]
struct PartRt {
    offs: Vec<u32>,
    /// `(global event or EPS, target)`, sorted per state.
    edges: Vec<(u32, u32)>,
    status: Vec<Option<Status>>,
    /// Per state: has an ε edge / a controllable edge.
    eps: Vec<bool>,
    ctl: Vec<bool>,
    initial: u32,
    prov: Vec<Box<[Active]>>,
}

impl PartRt {
    fn row(&self, q: u32) -> &[(u32, u32)] {
        &self.edges[self.offs[q as usize] as usize..self.offs[q as usize + 1] as usize]
    }

    fn target(&self, q: u32, e: u32) -> Option<u32> {
        let row = self.row(q);
        let i = row.partition_point(|&(x, _)| x < e);
        row.get(i).filter(|&&(x, _)| x == e).map(|&(_, t)| t)
    }

    /// The targets of `e` from `q`, smallest first.
    fn targets(&self, q: u32, e: u32) -> &[(u32, u32)] {
        let row = self.row(q);
        let i = row.partition_point(|&(x, _)| x < e);
        let j = i + row[i..].partition_point(|&(x, _)| x == e);
        &row[i..j]
    }
}

/// The static tables of a hybrid task.
#[derive(Debug)]
pub(crate) struct Tables {
    kind: Vec<Kind>,
    kids: Vec<Box<[u32]>>,
    parent: Vec<u32>,
    /// Index of a node among its parent's children.
    side: Vec<u32>,
    /// Node → part index (parts only).
    part: Vec<u32>,
    alph: Vec<Box<[u64]>>,
    parts: Vec<PartRt>,
    /// Event → the lowest node whose subtree holds every part that has it (the part
    /// itself for a local event), or `NONE`.
    event_part: Vec<u32>,
    /// Instance → the part node it lives in.
    instance_part: Vec<u32>,
    controllable: Vec<bool>,
    rank: Vec<(u32, u32)>,
    /// Live alphabets of part states and node entries.
    live: LiveTables,
}

impl Tables {
    pub(crate) fn new(h: &Hybrid, rank: Vec<(u32, u32)>) -> Tables {
        let n = h.nodes.len();
        let ne = h.alphabet.len();
        let words = ne.div_ceil(64).max(1);
        let mut kind = Vec::with_capacity(n);
        let mut kids: Vec<Box<[u32]>> = Vec::with_capacity(n);
        let mut part = vec![NONE; n];
        for (i, node) in h.nodes.iter().enumerate() {
            let (k, c): (Kind, Vec<u32>) = match node {
                HybridNode::Part(p) => {
                    part[i] = *p;
                    (Kind::Part, Vec::new())
                }
                HybridNode::Seq(v) => (Kind::Seq, v.clone()),
                HybridNode::Fallback(v) => (Kind::Fallback, v.clone()),
                HybridNode::Cond(a, b) => (Kind::Cond, vec![*a, *b]),
                HybridNode::Par(a, b) => (Kind::Par, vec![*a, *b]),
                HybridNode::Dis(a, b) => (Kind::Dis, vec![*a, *b]),
                HybridNode::AsyncRec(a, copies) => {
                    let mut v = vec![*a];
                    v.extend_from_slice(copies);
                    (Kind::AsyncRec, v)
                }
            };
            kind.push(k);
            kids.push(c.into_boxed_slice());
        }
        let mut parent = vec![NONE; n];
        let mut side = vec![0; n];
        for (i, c) in kids.iter().enumerate() {
            for (j, &k) in c.iter().enumerate() {
                parent[k as usize] = i as u32;
                side[k as usize] = j as u32;
            }
        }
        let mut depth = vec![0u32; n];
        for i in 1..n {
            if parent[i] != NONE {
                depth[i] = depth[parent[i] as usize] + 1;
            }
        }
        let lca = |mut a: u32, mut b: u32| {
            while a != b {
                if depth[a as usize] >= depth[b as usize] {
                    a = parent[a as usize];
                } else {
                    b = parent[b as usize];
                }
            }
            a
        };
        // Alphabets bottom-up: children have larger ids than their parent (preorder).
        let mut alph: Vec<Box<[u64]>> = vec![vec![0u64; words].into_boxed_slice(); n];
        let mut event_part = vec![NONE; ne];
        let mut instance_part = vec![NONE; h.instances.len()];
        for i in (0..n).rev() {
            if kind[i] == Kind::Part {
                let p = &h.parts[part[i] as usize];
                for &e in &p.events {
                    alph[i][e.index() / 64] |= 1 << (e.index() % 64);
                    let slot = &mut event_part[e.index()];
                    *slot = if *slot == NONE {
                        i as u32
                    } else {
                        lca(*slot, i as u32)
                    };
                }
                for row in &p.prov {
                    for a in row.iter() {
                        instance_part[a.instance as usize] = i as u32;
                    }
                }
            } else {
                let mut acc = vec![0u64; words];
                for &k in kids[i].iter() {
                    for (w, x) in acc.iter_mut().zip(alph[k as usize].iter()) {
                        *w |= x;
                    }
                }
                alph[i] = acc.into_boxed_slice();
            }
        }
        let controllable: Vec<bool> = h.alphabet.iter().map(|(_, e)| e.controllable).collect();
        let parts = h
            .parts
            .iter()
            .map(|p| {
                let a = &p.automaton;
                let ns = a.num_states();
                let mut offs = Vec::with_capacity(ns + 1);
                let mut edges = Vec::new();
                let mut status = Vec::with_capacity(ns);
                let mut eps = Vec::with_capacity(ns);
                let mut ctl = Vec::with_capacity(ns);
                for s in 0..ns {
                    let s = tdlkit_automata::StateId(s as u32);
                    offs.push(edges.len() as u32);
                    let start = edges.len();
                    for e in a.edges(s) {
                        let g = if e.event.is_epsilon() {
                            EPS
                        } else {
                            p.events[e.event.index()].0
                        };
                        edges.push((g, e.target.0));
                    }
                    edges[start..].sort_unstable();
                    let row = &edges[start..];
                    eps.push(row.iter().any(|&(g, _)| g == EPS));
                    ctl.push(
                        row.iter()
                            .any(|&(g, _)| g != EPS && controllable[g as usize]),
                    );
                    status.push(a.status(s));
                }
                offs.push(edges.len() as u32);
                PartRt {
                    offs,
                    edges,
                    status,
                    eps,
                    ctl,
                    initial: a.initial().map_or(0, |s| s.0),
                    prov: p.prov.clone(),
                }
            })
            .collect();
        let mut t = Tables {
            kind,
            kids,
            parent,
            side,
            part,
            alph,
            parts,
            event_part,
            instance_part,
            controllable,
            rank,
            live: LiveTables::default(),
        };
        t.live = LiveTables::new(h, &t);
        t
    }

    fn has(&self, n: u32, e: u32) -> bool {
        let e = e as usize;
        self.alph[n as usize][e / 64] & (1 << (e % 64)) != 0
    }

    fn part_rt(&self, n: u32) -> &PartRt {
        &self.parts[self.part[n as usize] as usize]
    }
}

/// An own move of the hybrid supervisor: the ε-move of a node, or an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HybridMove {
    /// The ε-move of the node (for a part, its `k`-th ε edge).
    Epsilon(u32, u32),
    /// An event.
    Event(EventId),
}

/// The state of a running hybrid task (cheap to clone apart from its per-node vectors).
#[derive(Clone, Debug)]
pub struct HybridState {
    t: Arc<Tables>,
    /// Parts: the current state; `;`/`:`: the current operand.
    q: Vec<u32>,
    /// `||`/`#`/`::`: the joint terminal status once ended.
    term: Vec<Option<Status>>,
    active: Vec<bool>,
    eps: BTreeSet<u32>,
    ctl: BTreeSet<u32>,
}

impl HybridState {
    pub(crate) fn new(t: Arc<Tables>) -> HybridState {
        let n = t.kind.len();
        let mut s = HybridState {
            t,
            q: vec![0; n],
            term: vec![None; n],
            active: vec![false; n],
            eps: BTreeSet::new(),
            ctl: BTreeSet::new(),
        };
        s.enter(0);
        s
    }

    /// The status of node `n` (meaningful for active nodes).
    fn status_of(&self, n: u32) -> Option<Status> {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => self.t.part_rt(n).status[self.q[i] as usize],
            Kind::Seq | Kind::Fallback => {
                let kids = &self.t.kids[i];
                let idx = self.q[i] as usize;
                let s = self.status_of(kids[idx]);
                if idx + 1 == kids.len() || !continues(self.t.kind[i], s) {
                    s
                } else {
                    None
                }
            }
            Kind::Cond => {
                let s = self.status_of(self.t.kids[i][self.q[i] as usize]);
                if self.q[i] == 1 {
                    s
                } else {
                    match s {
                        Some(Status::Success) => None,
                        s => s,
                    }
                }
            }
            Kind::Par | Kind::Dis | Kind::AsyncRec => self.term[i],
        }
    }

    /// The status of the whole task, once final.
    pub fn status(&self) -> Option<Status> {
        self.status_of(0)
    }

    fn refresh(&mut self, n: u32) {
        let i = n as usize;
        let (eps, ctl) = if !self.active[i] {
            (false, false)
        } else {
            match self.t.kind[i] {
                Kind::Part => {
                    let p = self.t.part_rt(n);
                    let q = self.q[i] as usize;
                    (p.eps[q], p.ctl[q])
                }
                Kind::Seq | Kind::Fallback => {
                    let kids = &self.t.kids[i];
                    let idx = self.q[i] as usize;
                    let s = self.status_of(kids[idx]);
                    (idx + 1 < kids.len() && continues(self.t.kind[i], s), false)
                }
                Kind::Cond => (
                    self.q[i] == 0 && self.status_of(self.t.kids[i][0]) == Some(Status::Success),
                    false,
                ),
                Kind::Par | Kind::Dis | Kind::AsyncRec => (false, false),
            }
        };
        if eps {
            self.eps.insert(n);
        } else {
            self.eps.remove(&n);
        }
        if self.t.kind[i] == Kind::Part {
            if ctl {
                self.ctl.insert(n);
            } else {
                self.ctl.remove(&n);
            }
        }
    }

    /// Enters node `n` in its initial state.
    fn enter(&mut self, n: u32) {
        let i = n as usize;
        self.active[i] = true;
        match self.t.kind[i] {
            Kind::Part => self.q[i] = self.t.part_rt(n).initial,
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                self.q[i] = 0;
                self.enter(self.t.kids[i][0]);
            }
            Kind::Par | Kind::Dis => {
                self.term[i] = None;
                let (l, r) = (self.t.kids[i][0], self.t.kids[i][1]);
                self.enter(l);
                self.enter(r);
                self.resolve(n, None);
            }
            Kind::AsyncRec => self.enter_async(n),
        }
        self.refresh(n);
    }

    /// Leaves the subtree of `n`.
    fn deactivate(&mut self, n: u32) {
        let i = n as usize;
        if !self.active[i] {
            return;
        }
        self.active[i] = false;
        self.eps.remove(&n);
        self.ctl.remove(&n);
        let t = Arc::clone(&self.t);
        for &k in t.kids[i].iter() {
            self.deactivate(k);
        }
    }

    /// Ends a `||`/`#` node whose operands' statuses say so; `moved` is the operand that
    /// moved (0, 1), `Some(2)` for both, `None` at entry.
    fn resolve(&mut self, n: u32, moved: Option<u32>) {
        let i = n as usize;
        if self.term[i].is_some() {
            return;
        }
        let (l, r) = (self.t.kids[i][0], self.t.kids[i][1]);
        let (ls, rs) = (self.status_of(l), self.status_of(r));
        let st = match (ls, rs) {
            (Some(Status::Bound), _) | (_, Some(Status::Bound)) => Some(Status::Bound),
            (Some(a), Some(b)) => Some(match moved {
                Some(0) => a,
                Some(1) => b,
                _ => a.joint(b),
            }),
            (Some(a), None) if self.t.kind[i] == Kind::Dis => Some(a),
            (None, Some(b)) if self.t.kind[i] == Kind::Dis => Some(b),
            _ => None,
        };
        if st.is_some() {
            self.term[i] = st;
            self.deactivate(l);
            self.deactivate(r);
        }
    }

    /// After node `c` moved: lets its ancestors react. Every ancestor of a node that moves
    /// is live (statuses only go from `None` to final while a node is active), so only a
    /// status that became final has to travel upwards.
    fn propagate_up(&mut self, mut c: u32) {
        loop {
            let p = self.t.parent[c as usize];
            if p == NONE || self.status_of(c).is_none() {
                return;
            }
            match self.t.kind[p as usize] {
                Kind::Par | Kind::Dis => self.resolve(p, Some(self.t.side[c as usize])),
                Kind::AsyncRec => self.resolve_async_child(p, self.t.side[c as usize]),
                _ => {}
            }
            self.refresh(p);
            c = p;
        }
    }

    /// Whether live node `n` can take event `e` (in its alphabet).
    fn can(&self, n: u32, e: u32) -> bool {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => self.t.part_rt(n).target(self.q[i], e).is_some(),
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                let c = self.t.kids[i][self.q[i] as usize];
                self.t.has(c, e) && self.status_of(c).is_none() && self.can(c, e)
            }
            Kind::Par | Kind::Dis => {
                if self.term[i].is_some() {
                    return false;
                }
                let (l, r) = (self.t.kids[i][0], self.t.kids[i][1]);
                let (ll, rl) = (self.live_has(l, e), self.live_has(r, e));
                match (ll, rl) {
                    (true, true) => self.can(l, e) && self.can(r, e),
                    (true, false) => self.can(l, e),
                    (false, true) => self.can(r, e),
                    (false, false) => false,
                }
            }
            Kind::AsyncRec => self.can_async(n, e),
        }
    }

    /// Takes `e` at node `n` (`can(n, e)` holds); at a part with several targets,
    /// `pick(k)` chooses one of the `k` (0: the smallest).
    fn apply<F: FnMut(usize) -> usize>(&mut self, n: u32, e: u32, pick: &mut F) {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => {
                let ts = self.t.part_rt(n).targets(self.q[i], e);
                let t = match ts.len() {
                    0 => None,
                    1 => Some(ts[0].1),
                    k => ts.get(pick(k)).map(|&(_, t)| t),
                };
                if let Some(t) = t {
                    self.q[i] = t;
                }
            }
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                let c = self.t.kids[i][self.q[i] as usize];
                self.apply(c, e, pick);
            }
            Kind::Par | Kind::Dis => {
                let (l, r) = (self.t.kids[i][0], self.t.kids[i][1]);
                let (ll, rl) = (self.live_has(l, e), self.live_has(r, e));
                let moved = match (ll, rl) {
                    (true, true) => {
                        self.apply(l, e, pick);
                        self.apply(r, e, pick);
                        2
                    }
                    (true, false) => {
                        self.apply(l, e, pick);
                        0
                    }
                    _ => {
                        self.apply(r, e, pick);
                        1
                    }
                };
                self.resolve(n, Some(moved));
            }
            Kind::AsyncRec => self.apply_async(n, e, pick),
        }
        self.refresh(n);
    }

    /// Whether the current state enables `e`.
    pub fn enables(&self, e: EventId) -> bool {
        if e.is_epsilon() || e.index() >= self.t.event_part.len() {
            return false;
        }
        let g = e.0;
        // Above the lowest common node of the event's parts only one child has it, so the
        // node's ancestors are live (and follow) whenever it is active.
        match self.t.event_part[e.index()] {
            NONE => false,
            p => self.active[p as usize] && self.can(p, g),
        }
    }

    /// Takes `e` if enabled; returns whether it was.
    pub fn fire(&mut self, e: EventId) -> bool {
        if !self.enables(e) {
            return false;
        }
        let p = self.t.event_part[e.index()];
        self.apply(p, e.0, &mut |_| 0);
        self.propagate_up(p);
        true
    }

    /// Every state `e` leads to (one per choice of target in each part that moves, where
    /// a part is nondeterministic); empty if `e` is not enabled. [`HybridState::fire`]
    /// takes the first.
    pub fn successors(&self, e: EventId) -> Vec<HybridState> {
        let mut out = Vec::new();
        if !self.enables(e) {
            return out;
        }
        // Depth-first over the choices: `picks[i]` of `counts[i]` at the i-th choice point.
        let mut picks: Vec<usize> = Vec::new();
        let mut counts: Vec<usize> = Vec::new();
        loop {
            let mut s = self.clone();
            let mut pos = 0usize;
            let mut pick = |k: usize| {
                if pos == picks.len() {
                    picks.push(0);
                    counts.push(k);
                }
                let c = picks[pos];
                pos += 1;
                c
            };
            let p = self.t.event_part[e.index()];
            s.apply(p, e.0, &mut pick);
            s.propagate_up(p);
            out.push(s);
            loop {
                match picks.last_mut() {
                    None => return out,
                    Some(c) => {
                        *c += 1;
                        if *c < *counts.last().expect("as many counts as picks") {
                            break;
                        }
                        picks.pop();
                        counts.pop();
                    }
                }
            }
        }
    }

    /// Every ε-move enabled now, in preorder (each ε edge of a part separately).
    pub fn epsilon_moves(&self) -> Vec<HybridMove> {
        let mut out = Vec::new();
        for &n in &self.eps {
            if self.t.kind[n as usize] == Kind::Part {
                let p = self.t.part_rt(n);
                let k = p
                    .row(self.q[n as usize])
                    .iter()
                    .filter(|&&(e, _)| e == EPS)
                    .count();
                out.extend((0..k as u32).map(|j| HybridMove::Epsilon(n, j)));
            } else {
                out.push(HybridMove::Epsilon(n, 0));
            }
        }
        out
    }

    /// Takes an ε-move returned by [`HybridState::epsilon_moves`] or
    /// [`HybridState::next_own_move`].
    pub fn take_epsilon(&mut self, n: u32, k: u32) {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => {
                let p = self.t.part_rt(n);
                if let Some(&(_, t)) = p
                    .row(self.q[i])
                    .iter()
                    .filter(|&&(e, _)| e == EPS)
                    .nth(k as usize)
                {
                    self.q[i] = t;
                }
            }
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                let c = self.t.kids[i][self.q[i] as usize];
                self.deactivate(c);
                self.q[i] += 1;
                self.enter(self.t.kids[i][self.q[i] as usize]);
            }
            Kind::Par | Kind::Dis | Kind::AsyncRec => return,
        }
        self.refresh(n);
        self.propagate_up(n);
    }

    /// The next own move: the first ε-move in preorder, else the enabled controllable
    /// event of smallest rank that `allow` accepts.
    pub fn next_own_move(&self, allow: &dyn Fn(EventId) -> bool) -> Option<HybridMove> {
        if let Some(&n) = self.eps.iter().next() {
            return Some(HybridMove::Epsilon(n, 0));
        }
        let mut best: Option<((u32, u32), u32)> = None;
        for &n in &self.ctl {
            let p = self.t.part_rt(n);
            for &(e, _) in p.row(self.q[n as usize]) {
                if e == EPS || !self.t.controllable[e as usize] {
                    continue;
                }
                let r = self.t.rank[e as usize];
                if best.is_some_and(|(b, _)| b <= r) {
                    continue;
                }
                if allow(EventId(e)) && self.enables(EventId(e)) {
                    best = Some((r, e));
                }
            }
        }
        best.map(|(_, e)| HybridMove::Event(EventId(e)))
    }

    /// Takes an own move.
    pub fn take(&mut self, m: HybridMove) {
        match m {
            HybridMove::Epsilon(n, k) => self.take_epsilon(n, k),
            HybridMove::Event(e) => {
                self.fire(e);
            }
        }
    }

    /// A canonical key of the component-state tree (equal keys, equal futures).
    pub fn key(&self) -> Vec<u32> {
        let mut out = Vec::new();
        self.key_into(0, &mut out);
        out
    }

    fn key_into(&self, n: u32, out: &mut Vec<u32>) {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => out.push(self.q[i]),
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                out.push(self.q[i]);
                self.key_into(self.t.kids[i][self.q[i] as usize], out);
            }
            Kind::Par | Kind::Dis => match self.term[i] {
                Some(st) => out.push(u32::MAX - st as u32),
                None => {
                    out.push(u32::MAX - 8);
                    self.key_into(self.t.kids[i][0], out);
                    self.key_into(self.t.kids[i][1], out);
                }
            },
            Kind::AsyncRec => self.key_async(n, out),
        }
    }

    /// The instances live now with their local states, in tree order.
    pub fn active_instances(&self, out: &mut Vec<Active>) {
        out.clear();
        self.active_into(0, out);
    }

    fn active_into(&self, n: u32, out: &mut Vec<Active>) {
        let i = n as usize;
        match self.t.kind[i] {
            Kind::Part => out.extend_from_slice(&self.t.part_rt(n).prov[self.q[i] as usize]),
            Kind::Seq | Kind::Fallback | Kind::Cond => {
                if !self.junction_active(n, out) {
                    self.active_into(self.t.kids[i][self.q[i] as usize], out);
                }
            }
            Kind::Par | Kind::Dis => {
                if self.term[i].is_none() {
                    self.active_into(self.t.kids[i][0], out);
                    self.active_into(self.t.kids[i][1], out);
                }
            }
            Kind::AsyncRec => {
                if self.term[i].is_none() {
                    for &k in self.t.kids[i].iter() {
                        if self.active[k as usize] {
                            self.active_into(k, out);
                        }
                    }
                }
            }
        }
    }

    /// The local state of instance `i`, if it is live.
    pub fn local_state(&self, i: u32) -> Option<u32> {
        let n = *self.t.instance_part.get(i as usize)?;
        if n == NONE || !self.active[n as usize] {
            return None;
        }
        self.t.part_rt(n).prov[self.q[n as usize] as usize]
            .iter()
            .find(|a| a.instance == i)
            .map(|a| a.state)
    }
}

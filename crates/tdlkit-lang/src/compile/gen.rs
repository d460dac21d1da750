//! The intermediate generator ([`Gen`]) and the constructions of SPEC §2 on it: `;`, `:`,
//! `?`, `;;` as disjoint unions with ε-edges (whose junctions take the live set of the state
//! they enter), `||` and `#` as on-the-fly products synchronising on the live alphabets of
//! the pair's states, with disabling, `::` as the product of `R` with `k` slot copies of
//! `S`, synchronising the same way (see `live.rs`).

use super::live::LiveTable;
use rustc_hash::FxHashMap;
use tdlkit_automata::{EventInfo, Scope, Status};

use super::{Active, CompileOptions, Instance, Node, EMPTY, EPS};
use crate::ast::{BinOp, BindOp};
use crate::diag::{codes, Diagnostic};
use crate::program::Program;

/// A mutable generator used during compilation.
#[derive(Clone, Debug, Default)]
pub(crate) struct Gen {
    pub(crate) trans: Vec<Vec<(u32, u32)>>,
    pub(crate) status: Vec<Option<Status>>,
    pub(crate) prov: Vec<Box<[Active]>>,
    pub(crate) initial: u32,
    /// Sorted event ids of the alphabet.
    pub(crate) alphabet: Vec<u32>,
    /// The ε-junctions of `;`, `:`, `;;` still open to change: `(f, to)`, a former final
    /// state and the state its ε-edge enters (see [`Gen::resolve_junctions`]). Products
    /// start afresh (their states are new), so only disjoint unions carry them.
    pub(crate) junctions: Vec<(u32, u32)>,
}

impl Gen {
    pub(crate) fn len(&self) -> usize {
        self.status.len()
    }

    fn add(&mut self, status: Option<Status>, prov: Box<[Active]>) -> u32 {
        self.trans.push(Vec::new());
        self.status.push(status);
        self.prov.push(prov);
        (self.status.len() - 1) as u32
    }

    /// Appends `other`'s states; returns the offset of its state ids.
    fn append(&mut self, other: Gen) -> u32 {
        self.alphabet = merge_sorted(&self.alphabet, &other.alphabet);
        self.append_states(other)
    }

    /// Appends `other`'s states (not its alphabet); returns the offset of its state ids.
    fn append_states(&mut self, other: Gen) -> u32 {
        let off = self.len() as u32;
        for row in other.trans {
            self.trans
                .push(row.into_iter().map(|(e, t)| (e, t + off)).collect());
        }
        self.status.extend(other.status);
        self.prov.extend(other.prov);
        self.junctions
            .extend(other.junctions.into_iter().map(|(f, t)| (f + off, t + off)));
        off
    }
}

fn merge_sorted(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut v: Vec<u32> = a.iter().chain(b.iter()).copied().collect();
    v.sort_unstable();
    v.dedup();
    v
}

pub(crate) struct Events {
    pub(crate) infos: Vec<EventInfo>,
    pub(crate) by_name: FxHashMap<String, u32>,
}

impl Events {
    fn intern(&mut self, info: EventInfo) -> u32 {
        if let Some(&i) = self.by_name.get(&info.name) {
            return i;
        }
        let i = self.infos.len() as u32;
        self.by_name.insert(info.name.clone(), i);
        self.infos.push(info);
        i
    }
}

pub(crate) struct Compiler<'p> {
    pub(crate) prog: &'p Program,
    pub(crate) opts: &'p CompileOptions,
    pub(crate) events: Events,
    pub(crate) instances: Vec<Instance>,
    /// The instances' alphabets and the live alphabets met so far.
    live: LiveTable,
}

/// Which operands of a product take part in a move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Moved {
    Left,
    Right,
    Both,
}

/// One move of `R :: S`, as [`Compiler::async_rec_traced`] records it: `(event, target,
/// participants as (component, its state after the move))`, component 0 being `R` and
/// `j + 1` slot `j`'s copy.
pub(crate) type AsyncMove = (u32, u32, Box<[(u32, u32)]>);

/// What [`Compiler::async_rec_traced`] records: per state its tuple `[r, slot₁, …]` (slots
/// [`EMPTY`] when free; `None` for the terminal states) and its moves.
#[derive(Debug, Default)]
pub(crate) struct AsyncTrace {
    pub(crate) tuples: Vec<Option<Box<[u32]>>>,
    pub(crate) moves: Vec<Vec<AsyncMove>>,
}

/// One move of a product, as [`Compiler::product_traced`] records it: `(event, target,
/// operands that moved, left operand's state after, right operand's state after)`.
pub(crate) type ProductMove = (u32, u32, Moved, u32, u32);

/// Lazily created terminal states of a product, one per status.
#[derive(Default)]
struct Terminals {
    success: Option<u32>,
    failure: Option<u32>,
    bound: Option<u32>,
}

impl Terminals {
    fn get(&mut self, g: &mut Gen, st: Status) -> u32 {
        let slot = match st {
            Status::Success => &mut self.success,
            Status::Failure => &mut self.failure,
            Status::Bound => &mut self.bound,
        };
        *slot.get_or_insert_with(|| g.add(Some(st), Box::new([])))
    }
}

impl<'p> Compiler<'p> {
    /// A compiler with no events and no instances yet.
    pub(crate) fn new(prog: &'p Program, opts: &'p CompileOptions) -> Compiler<'p> {
        Compiler {
            prog,
            opts,
            events: Events {
                infos: Vec::new(),
                by_name: FxHashMap::default(),
            },
            instances: Vec::new(),
            live: LiveTable::new(),
        }
    }

    fn too_large(&self) -> Diagnostic {
        Diagnostic::error(
            codes::TOO_LARGE,
            format!(
                "the task compiles to more than {} states",
                self.opts.max_states
            ),
        )
        .with_help("lower `--copies` or split the task; `tdl run --hybrid` runs it without building it whole")
    }

    pub(crate) fn node(&mut self, n: &Node, slots: &[u32]) -> Result<Gen, Diagnostic> {
        match n {
            Node::Leaf { .. } => Ok(self.leaf(n, slots)),
            Node::Chain(op @ (BinOp::Seq | BinOp::Fallback), operands) => {
                // One pass, so a long sequence costs time linear in its length.
                let on = if *op == BinOp::Seq {
                    Continue::Always
                } else {
                    Continue::OnFailure
                };
                let mut acc = self.node(&operands[0], slots)?;
                let mut alphabet = std::mem::take(&mut acc.alphabet);
                let mut last_start = 0usize;
                for o in &operands[1..] {
                    let mut g = self.node(o, slots)?;
                    alphabet.append(&mut g.alphabet);
                    let s0 = g.initial;
                    let n = acc.len();
                    let off = acc.append_states(g);
                    connect_finals(&mut acc, last_start..n, s0 + off, on);
                    last_start = n;
                    if acc.len() > self.opts.max_states {
                        return Err(self.too_large());
                    }
                }
                alphabet.sort_unstable();
                alphabet.dedup();
                acc.alphabet = alphabet;
                acc.resolve_junctions();
                Ok(acc)
            }
            Node::Chain(op, operands) => {
                let mut acc = self.node(&operands[0], slots)?;
                for o in &operands[1..] {
                    let g = self.node(o, slots)?;
                    acc = match op {
                        BinOp::Seq | BinOp::Fallback => unreachable!("chained above"),
                        BinOp::Par => self.product(&acc, &g, false)?,
                        BinOp::Dis => self.product(&acc, &g, true)?,
                    };
                    if acc.len() > self.opts.max_states {
                        return Err(self.too_large());
                    }
                }
                Ok(acc)
            }
            Node::Bind(op, l, r) => {
                let left = self.node(l, slots)?;
                match op {
                    BindOp::Cond => Ok(seq(left, self.node(r, slots)?, Continue::OnSuccess)),
                    BindOp::SyncRec => Ok(sync_rec(left, self.node(r, slots)?)),
                    BindOp::AsyncRec => {
                        let mut copies = Vec::new();
                        for j in 1..=self.opts.copies.max(1) {
                            let mut s = slots.to_vec();
                            s.push(j);
                            copies.push(self.node(r, &s)?);
                        }
                        self.async_rec(&left, &copies)
                    }
                }
            }
        }
    }

    pub(crate) fn leaf(&mut self, n: &Node, slots: &[u32]) -> Gen {
        let Node::Leaf {
            process,
            agent,
            name,
            file,
            span,
            args,
            binds,
        } = n
        else {
            unreachable!()
        };
        let p = &self.prog.processes()[*process];
        let suffix: String = slots.iter().map(|s| format!("[{s}]")).collect();
        let inst_name = format!("{name}{suffix}");
        let copy = slots.last().copied();
        let inst = self.instances.len() as u32;
        let (line, column) = self.prog.sources().file(*file).line_col(span.start);
        self.instances.push(Instance {
            name: inst_name.clone(),
            process: p.name.clone(),
            agent: agent.clone(),
            slots: slots.to_vec(),
            file: *file,
            span: *span,
            line: line as u32,
            column: column as u32,
            args: args.clone(),
            binds: binds.clone(),
            states: p.states.clone(),
            events: Vec::new(),
        });
        let ids: Vec<u32> = p
            .events
            .iter()
            .map(|e| {
                let info = match e.scope {
                    Scope::Local => EventInfo {
                        name: format!("{inst_name}.{}", e.name),
                        controllable: e.controllable,
                        label: Some(e.name.clone()),
                        process: Some(p.name.clone()),
                        instance: Some(inst_name.clone()),
                        copy,
                        agent: Some(agent.clone()),
                        scope: Scope::Local,
                    },
                    Scope::Shared => EventInfo {
                        name: format!("{agent}.{}", e.name),
                        controllable: e.controllable,
                        label: Some(e.name.clone()),
                        process: None,
                        instance: None,
                        copy: None,
                        agent: Some(agent.clone()),
                        scope: Scope::Shared,
                    },
                    Scope::Global => EventInfo {
                        name: e.name.clone(),
                        controllable: e.controllable,
                        label: Some(e.name.clone()),
                        process: None,
                        instance: None,
                        copy: None,
                        agent: None,
                        scope: Scope::Global,
                    },
                };
                self.events.intern(info)
            })
            .collect();
        let mut g = Gen::default();
        for (q, st) in p.status.iter().enumerate() {
            let prov: Box<[Active]> = if st.is_none() {
                Box::new([Active {
                    instance: inst,
                    state: q as u32,
                }])
            } else {
                Box::new([])
            };
            g.add(*st, prov);
        }
        for &(a, e, b) in &p.transitions {
            g.trans[a as usize].push((e.map(|i| ids[i as usize]).unwrap_or(EPS), b));
        }
        g.initial = p.initial.unwrap_or(0);
        let mut alpha = ids;
        alpha.sort_unstable();
        alpha.dedup();
        self.instances[inst as usize].events = alpha.clone();
        g.alphabet = alpha;
        g
    }

    /// `R || S` (`disabling = false`) or `R # S` (`disabling = true`), synchronising on
    /// live alphabets: from `(r, s)` an event in `L(r) ∩ L(s)` needs both, one in only
    /// one of them moves that component alone (SPEC §2).
    pub(crate) fn product(&mut self, r: &Gen, s: &Gen, disabling: bool) -> Result<Gen, Diagnostic> {
        self.product_traced(r, s, disabling, None)
    }

    /// [`Compiler::product`], recording in `moves` (when given) every state's moves with
    /// the operands' states after them, in the order of the state's transitions (one move
    /// per distinct `(event, target)`): what a witness expansion needs to split a path of
    /// the product into paths of its operands.
    pub(crate) fn product_traced(
        &mut self,
        r: &Gen,
        s: &Gen,
        disabling: bool,
        mut moves: Option<&mut Vec<Vec<ProductMove>>>,
    ) -> Result<Gen, Diagnostic> {
        let lr = self.live.ids(r, &self.instances);
        let ls = self.live.ids(s, &self.instances);
        let live = &self.live;
        let mut g = Gen {
            alphabet: merge_sorted(&r.alphabet, &s.alphabet),
            ..Default::default()
        };
        let mut term = Terminals::default();
        let mut index: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        let mut queue: Vec<(u32, u32)> = Vec::new();
        // Resolves the pair reached by a move into a state of `g`.
        let mut target = |g: &mut Gen,
                          index: &mut FxHashMap<(u32, u32), u32>,
                          queue: &mut Vec<(u32, u32)>,
                          rq: u32,
                          sq: u32,
                          moved: Option<Moved>|
         -> u32 {
            let (sr, ss) = (r.status[rq as usize], s.status[sq as usize]);
            let st = match (sr, ss) {
                (Some(Status::Bound), _) | (_, Some(Status::Bound)) => Some(Status::Bound),
                (Some(a), Some(b)) => Some(match moved {
                    Some(Moved::Left) => a,
                    Some(Moved::Right) => b,
                    Some(Moved::Both) | None => a.joint(b),
                }),
                (Some(a), None) if disabling => Some(a),
                (None, Some(b)) if disabling => Some(b),
                _ => None,
            };
            if let Some(st) = st {
                return term.get(g, st);
            }
            *index.entry((rq, sq)).or_insert_with(|| {
                let prov: Box<[Active]> = r.prov[rq as usize]
                    .iter()
                    .chain(s.prov[sq as usize].iter())
                    .copied()
                    .collect();
                queue.push((rq, sq));
                g.add(None, prov)
            })
        };
        g.initial = target(&mut g, &mut index, &mut queue, r.initial, s.initial, None);
        let mut head = 0;
        while head < queue.len() {
            let (rq, sq) = queue[head];
            head += 1;
            let from = index[&(rq, sq)];
            let r_live = r.status[rq as usize].is_none();
            let s_live = s.status[sq as usize].is_none();
            let (lrq, lsq) = (lr[rq as usize], ls[sq as usize]);
            let mut out: Vec<(u32, u32)> = Vec::new();
            let mut mv: Vec<ProductMove> = Vec::new();
            let tracing = moves.is_some();
            if r_live {
                for &(e, r2) in &r.trans[rq as usize] {
                    if e == EPS || !live.has(lsq, e) {
                        let t = target(&mut g, &mut index, &mut queue, r2, sq, Some(Moved::Left));
                        out.push((e, t));
                        if tracing {
                            mv.push((e, t, Moved::Left, r2, sq));
                        }
                    } else {
                        for &(e2, s2) in &s.trans[sq as usize] {
                            if e2 == e {
                                let t = target(
                                    &mut g,
                                    &mut index,
                                    &mut queue,
                                    r2,
                                    s2,
                                    Some(Moved::Both),
                                );
                                out.push((e, t));
                                if tracing {
                                    mv.push((e, t, Moved::Both, r2, s2));
                                }
                            }
                        }
                    }
                }
            }
            if s_live {
                for &(e, s2) in &s.trans[sq as usize] {
                    if e == EPS || !live.has(lrq, e) {
                        let t = target(&mut g, &mut index, &mut queue, rq, s2, Some(Moved::Right));
                        out.push((e, t));
                        if tracing {
                            mv.push((e, t, Moved::Right, rq, s2));
                        }
                    }
                }
            }
            out.sort_unstable();
            out.dedup();
            g.trans[from as usize] = out;
            if let Some(m) = moves.as_deref_mut() {
                mv.sort_by_key(|&(e, t, ..)| (e, t));
                mv.dedup_by_key(|&mut (e, t, ..)| (e, t));
                if m.len() <= from as usize {
                    m.resize(from as usize + 1, Vec::new());
                }
                m[from as usize] = mv;
            }
            if g.len() > self.opts.max_states {
                return Err(self.too_large());
            }
        }
        if let Some(m) = moves {
            m.resize(g.len(), Vec::new());
        }
        Ok(g)
    }

    /// `R :: S` with `copies[j]` the copy of `S` for slot `j + 1`.
    pub(crate) fn async_rec(&mut self, r: &Gen, copies: &[Gen]) -> Result<Gen, Diagnostic> {
        self.async_rec_traced(r, copies, None)
    }

    /// [`Compiler::async_rec`], recording in `trace` (when given) each state's tuple and
    /// each move's participants, for witness expansion.
    pub(crate) fn async_rec_traced(
        &mut self,
        r: &Gen,
        copies: &[Gen],
        mut trace: Option<&mut AsyncTrace>,
    ) -> Result<Gen, Diagnostic> {
        let k = copies.len();
        let lr = self.live.ids(r, &self.instances);
        let lc: Vec<Vec<u32>> = copies
            .iter()
            .map(|c| self.live.ids(c, &self.instances))
            .collect();
        let live = &self.live;
        let mut alphabet = r.alphabet.clone();
        for c in copies {
            alphabet = merge_sorted(&alphabet, &c.alphabet);
        }
        let mut g = Gen {
            alphabet,
            ..Default::default()
        };
        let mut term = Terminals::default();
        let mut index: FxHashMap<Box<[u32]>, u32> = FxHashMap::default();
        let mut queue: Vec<(u32, Box<[u32]>)> = Vec::new();
        // A tuple is [r, slot_1, …, slot_k]. `terminated` lists the statuses of the
        // components that terminated in the move, `spawn` whether R succeeded.
        let resolve = |g: &mut Gen,
                       term: &mut Terminals,
                       index: &mut FxHashMap<Box<[u32]>, u32>,
                       queue: &mut Vec<(u32, Box<[u32]>)>,
                       mut t: Vec<u32>,
                       r_moved: bool,
                       moved_slots: &[usize]|
         -> u32 {
            let mut done: Option<Status> = None;
            let mut add_done = |st: Status| done = Some(done.map_or(st, |d| d.joint(st)));
            for &j in moved_slots {
                let q = t[j + 1];
                match copies[j].status[q as usize] {
                    Some(Status::Bound) => return term.get(g, Status::Bound),
                    Some(st) => {
                        add_done(st);
                        t[j + 1] = EMPTY;
                    }
                    None => {}
                }
            }
            if r_moved {
                match r.status[t[0] as usize] {
                    Some(Status::Bound) => return term.get(g, Status::Bound),
                    Some(Status::Success) => {
                        // Spawn a copy in the lowest free slot and restart R.
                        let Some(j) = (0..k).find(|&j| t[j + 1] == EMPTY) else {
                            return term.get(g, Status::Bound);
                        };
                        t[0] = r.initial;
                        match copies[j].status[copies[j].initial as usize] {
                            None => t[j + 1] = copies[j].initial,
                            Some(Status::Bound) => return term.get(g, Status::Bound),
                            Some(st) => add_done(st),
                        }
                        match r.status[r.initial as usize] {
                            // A restarted R that has already succeeded would spawn for ever.
                            Some(Status::Success) | Some(Status::Bound) => {
                                return term.get(g, Status::Bound)
                            }
                            Some(Status::Failure) => add_done(Status::Failure),
                            None => {}
                        }
                    }
                    Some(Status::Failure) => add_done(Status::Failure),
                    None => {}
                }
            }
            let r_over = r.status[t[0] as usize] == Some(Status::Failure);
            if r_over && t[1..].iter().all(|&q| q == EMPTY) {
                return term.get(g, done.unwrap_or(Status::Failure));
            }
            if let Some(&id) = index.get(t.as_slice()) {
                return id;
            }
            let key: Box<[u32]> = t.into_boxed_slice();
            let mut prov: Vec<Active> = r.prov[key[0] as usize].to_vec();
            for j in 0..k {
                if key[j + 1] != EMPTY {
                    prov.extend(copies[j].prov[key[j + 1] as usize].iter().copied());
                }
            }
            let id = g.add(None, prov.into_boxed_slice());
            index.insert(key.clone(), id);
            queue.push((id, key));
            id
        };
        let mut init = vec![EMPTY; k + 1];
        init[0] = r.initial;
        g.initial = resolve(&mut g, &mut term, &mut index, &mut queue, init, true, &[]);
        // `resolve` with r_moved on the initial tuple treats an initially final R correctly
        // (it is the same as R having just moved there).
        let mut head = 0;
        while head < queue.len() {
            let (from, key) = std::mem::take(&mut queue[head]);
            head += 1;
            let r_live = r.status[key[0] as usize].is_none();
            let mut out: Vec<(u32, u32)> = Vec::new();
            let mut mv: Vec<AsyncMove> = Vec::new();
            let tracing = trace.is_some();
            // ε moves, one component at a time.
            if r_live {
                for &(e, r2) in &r.trans[key[0] as usize] {
                    if e == EPS {
                        let mut t = key.to_vec();
                        t[0] = r2;
                        let to = resolve(&mut g, &mut term, &mut index, &mut queue, t, true, &[]);
                        out.push((EPS, to));
                        if tracing {
                            mv.push((EPS, to, Box::new([(0, r2)])));
                        }
                    }
                }
            }
            for j in 0..k {
                let q = key[j + 1];
                if q == EMPTY {
                    continue;
                }
                for &(e, q2) in &copies[j].trans[q as usize] {
                    if e == EPS {
                        let mut t = key.to_vec();
                        t[j + 1] = q2;
                        let to = resolve(&mut g, &mut term, &mut index, &mut queue, t, false, &[j]);
                        out.push((EPS, to));
                        if tracing {
                            mv.push((EPS, to, Box::new([(j as u32 + 1, q2)])));
                        }
                    }
                }
            }
            // Real events: every live component whose alphabet has the event must move.
            let mut enabled: Vec<u32> = Vec::new();
            if r_live {
                enabled.extend(
                    r.trans[key[0] as usize]
                        .iter()
                        .map(|&(e, _)| e)
                        .filter(|&e| e != EPS),
                );
            }
            for j in 0..k {
                if key[j + 1] != EMPTY {
                    enabled.extend(
                        copies[j].trans[key[j + 1] as usize]
                            .iter()
                            .map(|&(e, _)| e)
                            .filter(|&e| e != EPS),
                    );
                }
            }
            enabled.sort_unstable();
            enabled.dedup();
            for e in enabled {
                // Participants and their successors.
                let mut parts: Vec<(usize, Vec<u32>)> = Vec::new(); // (component 0 = R, j+1 = slot)
                let mut blocked = false;
                if live.has(lr[key[0] as usize], e) {
                    let succ: Vec<u32> = r.trans[key[0] as usize]
                        .iter()
                        .filter(|&&(x, _)| x == e)
                        .map(|&(_, t)| t)
                        .collect();
                    blocked |= succ.is_empty();
                    parts.push((0, succ));
                }
                for j in 0..k {
                    if key[j + 1] != EMPTY && live.has(lc[j][key[j + 1] as usize], e) {
                        let succ: Vec<u32> = copies[j].trans[key[j + 1] as usize]
                            .iter()
                            .filter(|&&(x, _)| x == e)
                            .map(|&(_, t)| t)
                            .collect();
                        blocked |= succ.is_empty();
                        parts.push((j + 1, succ));
                    }
                }
                if blocked {
                    continue;
                }
                // Cartesian product of the participants' successors.
                let mut idx = vec![0usize; parts.len()];
                loop {
                    let mut t = key.to_vec();
                    for (pi, (c, succ)) in parts.iter().enumerate() {
                        t[*c] = succ[idx[pi]];
                    }
                    let r_moved = parts.first().is_some_and(|(c, _)| *c == 0);
                    let moved: Vec<usize> = parts
                        .iter()
                        .filter(|(c, _)| *c > 0)
                        .map(|(c, _)| c - 1)
                        .collect();
                    let to = resolve(
                        &mut g, &mut term, &mut index, &mut queue, t, r_moved, &moved,
                    );
                    out.push((e, to));
                    if tracing {
                        mv.push((
                            e,
                            to,
                            parts
                                .iter()
                                .enumerate()
                                .map(|(pi, (c, succ))| (*c as u32, succ[idx[pi]]))
                                .collect(),
                        ));
                    }
                    // Next combination.
                    let mut d = 0;
                    while d < parts.len() {
                        idx[d] += 1;
                        if idx[d] < parts[d].1.len() {
                            break;
                        }
                        idx[d] = 0;
                        d += 1;
                    }
                    if d == parts.len() {
                        break;
                    }
                }
            }
            out.sort_unstable();
            out.dedup();
            g.trans[from as usize] = out;
            if let Some(tr) = trace.as_deref_mut() {
                mv.sort_by_key(|m| (m.0, m.1));
                mv.dedup_by_key(|m| (m.0, m.1));
                if tr.moves.len() <= from as usize {
                    tr.moves.resize(from as usize + 1, Vec::new());
                    tr.tuples.resize(from as usize + 1, None);
                }
                tr.moves[from as usize] = mv;
                tr.tuples[from as usize] = Some(key.clone());
            }
            if g.len() > self.opts.max_states {
                return Err(self.too_large());
            }
        }
        if let Some(tr) = trace {
            tr.moves.resize(g.len(), Vec::new());
            tr.tuples.resize(g.len(), None);
        }
        Ok(g)
    }
}

/// `R ; S`, `R : S` or `R ? S` (as `on` says): ε from the final states of `R` that
/// continue to `S`'s initial state.
pub(crate) fn seq(mut r: Gen, s: Gen, on: Continue) -> Gen {
    let s0 = s.initial;
    let n = r.len();
    let off = r.append(s);
    connect_finals(&mut r, 0..n, s0 + off, on);
    r.resolve_junctions();
    r
}

/// Which final states of an operand lead on to the next one: `;` continues from both
/// statuses, `:` from success, `?` from failure.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Continue {
    Always,
    OnSuccess,
    OnFailure,
}

/// Turns the final states in `range` whose status `on` selects into ε-junctions to `to`;
/// the others stay final, and so do bound states. The caller resolves the junctions' live
/// sets once its construction is complete.
fn connect_finals(r: &mut Gen, range: std::ops::Range<usize>, to: u32, on: Continue) {
    for q in range {
        let join = match r.status[q] {
            Some(Status::Success) => on != Continue::OnFailure,
            Some(Status::Failure) => on != Continue::OnSuccess,
            _ => false,
        };
        if join {
            junction(r, q, to);
        }
    }
}

/// Makes final state `q` an ε-junction to `to` (SPEC §2: `(f, ε, q0)`, `f` no longer final).
fn junction(r: &mut Gen, q: usize, to: u32) {
    r.status[q] = None;
    r.trans[q].push((EPS, to));
    r.junctions.push((q as u32, to));
}

/// `R ;; S`: ε from `Fs_R` to `S`, from all of `F_S` back to `R`; only `Fu_R` stays final.
pub(crate) fn sync_rec(mut r: Gen, s: Gen) -> Gen {
    let s0 = s.initial;
    let r0 = r.initial;
    let n = r.len();
    let off = r.append(s);
    for q in 0..r.len() {
        let in_r = q < n;
        match r.status[q] {
            Some(Status::Success) if in_r => junction(&mut r, q, s0 + off),
            Some(Status::Success) | Some(Status::Failure) if !in_r => junction(&mut r, q, r0),
            _ => {}
        }
    }
    r.resolve_junctions();
    r
}

/// Keeps the states reachable from the initial one, renumbered in BFS order.
pub(crate) fn accessible(g: Gen) -> Gen {
    accessible_with_order(g).0
}

/// [`accessible`], and for each new state the old state it was (`order[new] = old`).
pub(crate) fn accessible_with_order(g: Gen) -> (Gen, Vec<u32>) {
    let n = g.len();
    let mut new_id = vec![u32::MAX; n];
    let mut order = vec![g.initial];
    new_id[g.initial as usize] = 0;
    let mut i = 0;
    while i < order.len() {
        let q = order[i] as usize;
        for &(_, t) in &g.trans[q] {
            if new_id[t as usize] == u32::MAX {
                new_id[t as usize] = order.len() as u32;
                order.push(t);
            }
        }
        i += 1;
    }
    let mut out = Gen {
        alphabet: g.alphabet,
        initial: 0,
        ..Default::default()
    };
    let mut trans = g.trans;
    let mut prov = g.prov;
    for &q in &order {
        let q = q as usize;
        let row = std::mem::take(&mut trans[q])
            .into_iter()
            .map(|(e, t)| (e, new_id[t as usize]))
            .collect();
        out.trans.push(row);
        out.status.push(g.status[q]);
        out.prov.push(std::mem::take(&mut prov[q]));
    }
    (out, order)
}

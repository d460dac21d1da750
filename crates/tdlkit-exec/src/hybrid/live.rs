//! Live alphabets at run time (SPEC §2, v2): the hybrid supervisor's version of the
//! compiler's `live.rs`, so that both synchronise on exactly the same events.
//!
//! A node's live alphabet is the union of the alphabets of the elementary instances live in
//! its current state: for an explicit part, those of its state's live set (the compiler has
//! already given the part's own ε-junctions the live set of the state they enter); for a
//! `;`/`?`/`:` node whose current operand has ended but which continues (an ε-junction of the
//! tree), that of the next operand as it is entered (`L(f) = L(q0)`); for `||`, `#`, `::`,
//! the union over the live children, empty once the node has ended.
//!
//! [`LiveTables`] holds the interned live alphabets (bit sets over the task's events), each
//! part state's, and each node's *entry* status and live alphabet (what the node is in right
//! after it is entered), computed once bottom-up from the same rules as `enter`.

use rustc_hash::FxHashMap;

use tdlkit_automata::Status;
use tdlkit_ir::{Active, Hybrid};

use super::{continues, HybridState, Kind, Tables};

/// The empty live alphabet.
const EMPTY: u32 = 0;

/// Interned live alphabets, per part state and per node entry.
#[derive(Debug, Default)]
pub(super) struct LiveTables {
    sets: Vec<Box<[u64]>>,
    /// Per part (index into `Tables::parts`), per state: its live alphabet.
    pub(super) part: Vec<Vec<u32>>,
    /// Per node: its status right after it is entered.
    entry_status: Vec<Option<Status>>,
    /// Per node: its live alphabet right after it is entered.
    entry_live: Vec<u32>,
}

struct Interner {
    words: usize,
    sets: Vec<Box<[u64]>>,
    index: FxHashMap<Box<[u64]>, u32>,
}

impl Interner {
    fn intern(&mut self, bits: Box<[u64]>) -> u32 {
        if let Some(&id) = self.index.get(&bits) {
            return id;
        }
        let id = self.sets.len() as u32;
        self.sets.push(bits.clone());
        self.index.insert(bits, id);
        id
    }

    fn union(&mut self, a: u32, b: u32) -> u32 {
        if a == EMPTY {
            return b;
        }
        if b == EMPTY || a == b {
            return a;
        }
        let bits: Box<[u64]> = self.sets[a as usize]
            .iter()
            .zip(self.sets[b as usize].iter())
            .map(|(x, y)| x | y)
            .collect();
        self.intern(bits)
    }
}

impl LiveTables {
    /// Builds the tables of `h`, whose nodes and parts `t` describes (everything but
    /// `t.live`).
    pub(super) fn new(h: &Hybrid, t: &Tables) -> LiveTables {
        let parts = &t.parts;
        let words = h.alphabet.len().div_ceil(64).max(1);
        let empty: Box<[u64]> = vec![0u64; words].into_boxed_slice();
        let mut int = Interner {
            words,
            sets: Vec::new(),
            index: FxHashMap::default(),
        };
        int.intern(empty);
        let part: Vec<Vec<u32>> = parts
            .iter()
            .map(|p| {
                p.prov
                    .iter()
                    .map(|live| {
                        let mut bits = vec![0u64; int.words];
                        for a in live.iter() {
                            for &e in &h.instances[a.instance as usize].events {
                                bits[e as usize / 64] |= 1 << (e % 64);
                            }
                        }
                        int.intern(bits.into_boxed_slice())
                    })
                    .collect()
            })
            .collect();
        let n = t.kind.len();
        let mut entry_status = vec![None; n];
        let mut entry_live = vec![EMPTY; n];
        // Children have larger ids than their parent (preorder): fill from the end.
        for i in (0..n).rev() {
            let kids = &t.kids[i];
            let (st, live) = match t.kind[i] {
                Kind::Part => {
                    let p = &parts[t.part[i] as usize];
                    let q = p.initial as usize;
                    (p.status[q], part[t.part[i] as usize][q])
                }
                Kind::Seq | Kind::Fallback => {
                    let (st, set, _) = seq_from(t.kind[i], kids, 0, &entry_status, &entry_live);
                    (st, set)
                }
                Kind::Cond => {
                    let (a, b) = (kids[0] as usize, kids[1] as usize);
                    match entry_status[a] {
                        None => (None, entry_live[a]),
                        Some(Status::Success) => (None, entry_live[b]),
                        st => (st, EMPTY),
                    }
                }
                Kind::Par | Kind::Dis => {
                    let (a, b) = (kids[0] as usize, kids[1] as usize);
                    let st = match (entry_status[a], entry_status[b]) {
                        (Some(Status::Bound), _) | (_, Some(Status::Bound)) => Some(Status::Bound),
                        (Some(x), Some(y)) => Some(x.joint(y)),
                        (Some(x), None) | (None, Some(x)) if t.kind[i] == Kind::Dis => Some(x),
                        _ => None,
                    };
                    match st {
                        Some(st) => (Some(st), EMPTY),
                        None => (None, int.union(entry_live[a], entry_live[b])),
                    }
                }
                // `enter_async`: `R` entered, every slot empty; an initially successful
                // `R` spawns and, restarted, succeeds again: `bound`.
                Kind::AsyncRec => {
                    let r = kids[0] as usize;
                    match entry_status[r] {
                        None => (None, entry_live[r]),
                        Some(Status::Failure) => (Some(Status::Failure), EMPTY),
                        Some(_) => (Some(Status::Bound), EMPTY),
                    }
                }
            };
            entry_status[i] = st;
            entry_live[i] = live;
        }
        LiveTables {
            sets: int.sets,
            part,
            entry_status,
            entry_live,
        }
    }

    #[inline]
    fn has(&self, set: u32, e: u32) -> bool {
        self.sets[set as usize][e as usize / 64] & (1 << (e % 64)) != 0
    }
}

/// The status and live alphabet of a `;` or `?` node (`kind`) entering operand `j`, and the
/// operand whose entry live set it has: an operand that is final at once, not the last, and
/// ends with a status the node continues after (any for `;`, failure for `?`; never
/// `bound`) is an ε-junction to the next one.
fn seq_from(
    kind: Kind,
    kids: &[u32],
    mut j: usize,
    entry_status: &[Option<Status>],
    entry_live: &[u32],
) -> (Option<Status>, u32, Option<usize>) {
    let mut junction = false;
    loop {
        let k = kids[j] as usize;
        match entry_status[k] {
            None => return (None, entry_live[k], Some(k)),
            Some(Status::Bound) => return (Some(Status::Bound), EMPTY, None),
            Some(st) if j + 1 == kids.len() || !continues(kind, Some(st)) => {
                return if junction {
                    (None, EMPTY, None)
                } else {
                    (Some(st), EMPTY, None)
                };
            }
            Some(_) => {
                junction = true;
                j += 1;
            }
        }
    }
}

impl HybridState {
    /// Whether `e` is in the live alphabet of node `n` now.
    pub(super) fn live_has(&self, n: u32, e: u32) -> bool {
        let i = n as usize;
        if !self.active[i] || !self.t.has(n, e) {
            return false;
        }
        let lt = &self.t.live;
        match self.t.kind[i] {
            Kind::Part => lt.has(lt.part[self.t.part[i] as usize][self.q[i] as usize], e),
            Kind::Seq | Kind::Fallback => {
                let kids = &self.t.kids[i];
                let idx = self.q[i] as usize;
                let kind = self.t.kind[i];
                match self.status_of(kids[idx]) {
                    None => self.live_has(kids[idx], e),
                    Some(Status::Bound) => false,
                    Some(st) if idx + 1 == kids.len() || !continues(kind, Some(st)) => false,
                    Some(_) => {
                        let (_, set, _) =
                            seq_from(kind, kids, idx + 1, &lt.entry_status, &lt.entry_live);
                        lt.has(set, e)
                    }
                }
            }
            Kind::Cond => {
                let kids = &self.t.kids[i];
                let c = kids[self.q[i] as usize];
                match self.status_of(c) {
                    None => self.live_has(c, e),
                    Some(Status::Success) if self.q[i] == 0 => {
                        lt.has(lt.entry_live[kids[1] as usize], e)
                    }
                    _ => false,
                }
            }
            Kind::Par | Kind::Dis | Kind::AsyncRec => {
                self.term[i].is_none() && self.t.kids[i].iter().any(|&c| self.live_has(c, e))
            }
        }
    }
}

impl HybridState {
    /// If node `n` is at an ε-junction (a `;` whose current operand has ended and is not the
    /// last, a `?` whose current operand has failed and is not the last, a `:` whose left
    /// operand succeeded), appends its live set to `out` and returns
    /// `true`: the next operand's live set as it is entered (SPEC §2: the step that ends one
    /// operand makes the next one live at once).
    pub(super) fn junction_active(&self, n: u32, out: &mut Vec<Active>) -> bool {
        let i = n as usize;
        let lt = &self.t.live;
        let kids = &self.t.kids[i];
        let idx = self.q[i] as usize;
        match (self.t.kind[i], self.status_of(kids[idx])) {
            (kind @ (Kind::Seq | Kind::Fallback), Some(st))
                if idx + 1 < kids.len() && continues(kind, Some(st)) =>
            {
                let (_, _, k) = seq_from(kind, kids, idx + 1, &lt.entry_status, &lt.entry_live);
                if let Some(k) = k {
                    self.entry_active(k as u32, out);
                }
                true
            }
            (Kind::Cond, Some(Status::Success)) if idx == 0 => {
                self.entry_active(kids[1], out);
                true
            }
            _ => false,
        }
    }

    /// Appends the live set node `n` has right after it is entered (rare: only junctions
    /// ask, so it is derived on demand from the entry statuses rather than stored).
    fn entry_active(&self, n: u32, out: &mut Vec<Active>) {
        let i = n as usize;
        let lt = &self.t.live;
        let kids = &self.t.kids[i];
        if lt.entry_status[i].is_some() {
            return;
        }
        match self.t.kind[i] {
            Kind::Part => {
                let p = self.t.part_rt(n);
                out.extend_from_slice(&p.prov[p.initial as usize]);
            }
            Kind::Seq | Kind::Fallback => {
                let kind = self.t.kind[i];
                if let (_, _, Some(k)) = seq_from(kind, kids, 0, &lt.entry_status, &lt.entry_live) {
                    self.entry_active(k as u32, out);
                }
            }
            Kind::Cond => match lt.entry_status[kids[0] as usize] {
                None => self.entry_active(kids[0], out),
                _ => self.entry_active(kids[1], out),
            },
            Kind::Par | Kind::Dis => {
                self.entry_active(kids[0], out);
                self.entry_active(kids[1], out);
            }
            Kind::AsyncRec => self.entry_active(kids[0], out),
        }
    }
}

//! The hybrid (on-the-fly) form of a task: operators interpreted at run time over small
//! explicitly compiled parts, for tasks whose monolithic automaton is too large (modular
//! supervision).
//!
//! [`compile_hybrid`] expands the task exactly as [`crate::compile::compile`] does, then
//! splits the expanded [`Node`] tree: every `::` binder, and every `;` or `?` chain, `:` binder,
//! `||` chain and `#` chain that contains a product (`||` or `#`) or a `::` (outside any
//! `;;`), is kept as an operator node; every maximal subtree without one — a leaf, a `;`/`:`
//! chain of products-free operands, and every `;;` subtree (a `::` inside it bounded by
//! [`CompileOptions::copies`] as in the monolithic compile) — is compiled explicitly by the
//! same compiler. Leaves are compiled in the same left-to-right order, so instance
//! numbering, instance names, event names, event ids and [`EventInfo`]s are exactly those
//! of the monolithic compile: the global event table ([`Hybrid::alphabet`]) has the ids of
//! the monolithic automaton's alphabet.
//!
//! `R<v> :: S` becomes [`HybridNode::AsyncRec`]: `R` split as usual, then `k =`
//! [`CompileOptions::copies`] copies of `S`, copy `j` split with the slot list extended by
//! `j` (instances `GoTo1[j]`), in the monolithic compiler's order (`R` first, then
//! `j = 1..k`). A `::` is split even without a product inside: its slots are then
//! interpreted side by side, so `k` costs states linear in `k` (the monolithic product of
//! the slots is exponential in `k`), and a run can afford a large `k` as its safety limit.
//!
//! `||` and `#` chains are folded left-associatively into binary nodes (`a || b || c` is
//! `(a || b) || c`), as the monolithic compiler folds them, so both build the same pairs
//! (with synchronisation on live alphabets, SPEC v2, the fold order does not change the
//! language).
//!
//! The run-time semantics of the operator nodes (SPEC §2) live in `tdlkit-exec`.

use tdlkit_automata::{Alphabet, EventId};
pub use tdlkit_ir::{Hybrid, HybridNode, Part};

use crate::ast::{BinOp, BindOp};
use crate::compile::{accessible, tables, to_automaton, CompileOptions, Compiler, Node};
use crate::diag::{codes, Diagnostic};
use crate::program::Program;

/// Whether `n` must be split: it is or contains a `||`, `#` or `::` outside any `;;`.
fn has_product(n: &Node) -> bool {
    match n {
        Node::Leaf { .. } => false,
        Node::Chain(BinOp::Par | BinOp::Dis, _) => true,
        Node::Chain(BinOp::Seq | BinOp::Fallback, ops) => ops.iter().any(has_product),
        Node::Bind(BindOp::Cond, l, r) => has_product(l) || has_product(r),
        Node::Bind(BindOp::AsyncRec, _, _) => true,
        Node::Bind(BindOp::SyncRec, _, _) => false,
    }
}

struct Splitter<'c, 'p> {
    c: &'c mut Compiler<'p>,
    gens: Vec<crate::compile::Gen>,
    nodes: Vec<HybridNode>,
    /// The slot list of the enclosing `::` copies (instance suffix `[j]…`).
    slots: Vec<u32>,
}

impl Splitter<'_, '_> {
    fn reserve(&mut self) -> u32 {
        self.nodes.push(HybridNode::Part(u32::MAX));
        (self.nodes.len() - 1) as u32
    }

    fn split(&mut self, n: &Node) -> Result<u32, Diagnostic> {
        let id = self.reserve();
        let node = if !has_product(n) {
            let g = accessible(self.c.node(n, &self.slots)?);
            self.gens.push(g);
            HybridNode::Part((self.gens.len() - 1) as u32)
        } else {
            match n {
                Node::Chain(op @ (BinOp::Seq | BinOp::Fallback), ops) => {
                    let mut kids = Vec::with_capacity(ops.len());
                    for o in ops {
                        kids.push(self.split(o)?);
                    }
                    if *op == BinOp::Seq {
                        HybridNode::Seq(kids)
                    } else {
                        HybridNode::Fallback(kids)
                    }
                }
                Node::Chain(op, ops) => {
                    // `id` is the outermost binary node of the left fold.
                    return self.fold(id, *op, ops);
                }
                Node::Bind(BindOp::Cond, l, r) => {
                    let a = self.split(l)?;
                    let b = self.split(r)?;
                    HybridNode::Cond(a, b)
                }
                Node::Bind(BindOp::AsyncRec, l, r) => {
                    // As `Compiler::node`: R first, then the copies j = 1..k.
                    let a = self.split(l)?;
                    let k = self.c.opts.copies.max(1);
                    let mut copies = Vec::with_capacity(k as usize);
                    for j in 1..=k {
                        self.slots.push(j);
                        let c = self.split(r);
                        self.slots.pop();
                        copies.push(c?);
                    }
                    HybridNode::AsyncRec(a, copies)
                }
                _ => unreachable!("only products and their ancestors are split"),
            }
        };
        self.nodes[id as usize] = node;
        Ok(id)
    }

    /// `ops[0] op … op ops[n-1]`, left-associated, rooted at the reserved node `id`.
    fn fold(&mut self, id: u32, op: BinOp, ops: &[Node]) -> Result<u32, Diagnostic> {
        let n = ops.len();
        if n == 1 {
            // Not produced by the parser; keep it well-formed anyway.
            self.nodes.pop();
            return self.split(&ops[0]);
        }
        let left = if n == 2 {
            self.split(&ops[0])?
        } else {
            let l = self.reserve();
            self.fold(l, op, &ops[..n - 1])?
        };
        let right = self.split(&ops[n - 1])?;
        self.nodes[id as usize] = match op {
            BinOp::Par => HybridNode::Par(left, right),
            BinOp::Dis => HybridNode::Dis(left, right),
            BinOp::Seq | BinOp::Fallback => unreachable!("split as n-ary nodes"),
        };
        Ok(id)
    }
}

/// Compiles `task` (or the root file's only task) into hybrid form.
///
/// # Errors
/// As [`crate::compile::compile`]; `E0020` only if one explicit part exceeds
/// [`CompileOptions::max_states`].
pub fn compile_hybrid(
    prog: &Program,
    task: Option<&str>,
    opts: &CompileOptions,
) -> Result<Hybrid, Vec<Diagnostic>> {
    let (t, tree) = crate::compile::expand_task(prog, task, opts)?;
    let mut c = Compiler::new(prog, opts);
    let mut s = Splitter {
        c: &mut c,
        gens: Vec::new(),
        nodes: Vec::new(),
        slots: Vec::new(),
    };
    s.split(&tree).map_err(|d| vec![d])?;
    let (gens, nodes) = (s.gens, s.nodes);
    let too_large = |e: tdlkit_automata::Error| {
        vec![Diagnostic::error(
            codes::TOO_LARGE,
            format!("cannot build the automaton: {e}"),
        )]
    };
    let mut alphabet = Alphabet::new();
    for info in &c.events.infos {
        alphabet.insert(info.clone()).map_err(too_large)?;
    }
    let mut parts = Vec::with_capacity(gens.len());
    for mut g in gens {
        let automaton = to_automaton(&c.events.infos, &g, None).map_err(too_large)?;
        let events = g.alphabet.iter().map(|&e| EventId(e)).collect();
        parts.push(Part {
            automaton,
            events,
            prov: std::mem::take(&mut g.prov),
        });
    }
    let (processes, files) = tables(prog, &c.instances);
    Ok(Hybrid {
        task: t.name.clone(),
        alphabet,
        instances: c.instances,
        processes,
        files,
        parts,
        nodes,
    })
}

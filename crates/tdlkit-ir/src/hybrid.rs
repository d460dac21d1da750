//! The hybrid (on-the-fly) form of a compiled task: operators interpreted at run time over
//! small explicitly compiled parts, for tasks whose monolithic automaton is too large.
//!
//! The compiler (`tdlkit_lang::compile_hybrid`) builds it; the executor interprets its
//! operator nodes (SPEC §2). Instance numbering, names, event names and event ids are those
//! of the monolithic compile of the same task.
//!
//! # Invariants
//! - node ids are in preorder (a node before its children, left child first), the root is
//!   node 0;
//! - a part's local event `i` is global event `Part::events[i]`, and `events` is sorted;
//! - a part's `prov` has one entry per state of its automaton.

use tdlkit_automata::{Alphabet, Automaton, EventId};

use crate::task::{Active, Instance, ProcessModel};

/// A node of the hybrid tree. Children are node ids ([`Hybrid::nodes`]); ids are in
/// preorder (a node before its children, left child first), so the root is node 0.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HybridNode {
    /// An explicitly compiled part (index into [`Hybrid::parts`]).
    Part(u32),
    /// `a ; b ; …`.
    Seq(Vec<u32>),
    /// `a ? b ? …`.
    Fallback(Vec<u32>),
    /// `R<v> : S`.
    Cond(u32, u32),
    /// `R || S`.
    Par(u32, u32),
    /// `R # S`.
    Dis(u32, u32),
    /// `R<v> :: S`: `R`, then the copies of `S` for slots `1..=k` (copy `j` at index
    /// `j - 1`).
    AsyncRec(u32, Vec<u32>),
}

/// An explicitly compiled part of a hybrid task.
#[derive(Clone, Debug)]
pub struct Part {
    /// The part's automaton over its own alphabet (the events its leaves declare); local
    /// event `i` is global event [`Part::events`]`[i]`.
    pub automaton: Automaton,
    /// Local event id → global event id (sorted: the part's alphabet in global order).
    pub events: Vec<EventId>,
    /// Per state: the instances live in it and their local states.
    pub prov: Vec<Box<[Active]>>,
}

/// A task in hybrid form.
#[derive(Clone, Debug)]
pub struct Hybrid {
    /// The task's name.
    pub task: String,
    /// Every event of the task, with the ids of the monolithic compile.
    pub alphabet: Alphabet,
    /// Every instance, in order of creation (as in the monolithic compile).
    pub instances: Vec<Instance>,
    /// The process of every instance, once each, in order of first use.
    pub processes: Vec<ProcessModel>,
    /// The source files the instances' [`Instance::file`] index.
    pub files: Vec<String>,
    /// The explicit parts, in left-to-right order.
    pub parts: Vec<Part>,
    /// The tree; node 0 is the root.
    pub nodes: Vec<HybridNode>,
}

impl Hybrid {
    /// The process model of `instance`.
    pub fn process(&self, instance: &Instance) -> Option<&ProcessModel> {
        crate::task::process_of(&self.processes, instance)
    }

    /// The total number of states of the explicit parts.
    pub fn part_states(&self) -> usize {
        self.parts.iter().map(|p| p.automaton.num_states()).sum()
    }

    /// An upper bound on the states of the monolithic automaton of node `n` (0: the
    /// task): sums for `;` and `:`, products for `||`, `#` and `::` (saturating at
    /// infinity). The state estimate `tdl run` and `tdl verify` choose their method by.
    pub fn product_bound(&self, n: u32) -> f64 {
        match &self.nodes[n as usize] {
            HybridNode::Part(p) => self.parts[*p as usize].automaton.num_states() as f64,
            HybridNode::Seq(kids) | HybridNode::Fallback(kids) => {
                kids.iter().map(|&k| self.product_bound(k)).sum()
            }
            HybridNode::Cond(a, b) => self.product_bound(*a) + self.product_bound(*b),
            HybridNode::Par(a, b) | HybridNode::Dis(a, b) => {
                self.product_bound(*a) * self.product_bound(*b)
            }
            HybridNode::AsyncRec(r, copies) => {
                copies.iter().fold(self.product_bound(*r), |acc, &c| {
                    acc * (self.product_bound(c) + 1.0)
                })
            }
        }
    }
}

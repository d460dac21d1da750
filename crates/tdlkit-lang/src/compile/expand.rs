//! The expanded task tree: task uses inlined, agent subscripts resolved, every leaf given
//! its instance name (the naming scheme of the parent module's docs).

use std::collections::HashMap;

use super::{Arg, MAX_TASK_DEPTH};
use crate::ast::{ArgKind, BinOp, BindOp, Expr, ExprKind};
use crate::diag::{codes, Diagnostic};
use crate::program::{Program, Resolved};
use crate::span::{FileId, Span};

/// A node of the expanded task: task uses inlined, agents resolved.
#[derive(Clone, Debug)]
pub enum Node {
    /// An elementary process instance.
    Leaf {
        /// Index into [`Program::processes`].
        process: usize,
        /// The agent.
        agent: String,
        /// The instance name without copy slots (`GoTo1`).
        name: String,
        /// File and span of the leaf.
        file: FileId,
        /// Span of the leaf.
        span: Span,
        /// Arguments, typed (task parameters substituted).
        args: Vec<Arg>,
        /// Bound variables.
        binds: Vec<String>,
    },
    /// `a op b op …`.
    Chain(BinOp, Vec<Node>),
    /// `left op right`.
    Bind(BindOp, Box<Node>, Box<Node>),
}

pub(crate) struct Expander<'p> {
    pub(crate) prog: &'p Program,
    pub(crate) counters: HashMap<String, u32>,
    pub(crate) depth: usize,
}

impl Expander<'_> {
    pub(crate) fn expand(
        &mut self,
        e: &Expr,
        file: FileId,
        agent: &str,
        subst: &HashMap<String, Arg>,
    ) -> Result<Node, Diagnostic> {
        match &e.kind {
            ExprKind::Leaf(l) => {
                let r = self.prog.resolve(&l.name.name).ok_or_else(|| {
                    Diagnostic::error(
                        codes::UNKNOWN_NAME,
                        format!("unknown process or task `{}`", l.name.name),
                    )
                    .with_label(file, l.name.span, "not in scope")
                })?;
                let args: Vec<Arg> = l
                    .args
                    .iter()
                    .flatten()
                    .map(|a| match &a.kind {
                        ArgKind::Ident(n) => subst
                            .get(n)
                            .cloned()
                            .unwrap_or_else(|| Arg::Name(n.clone())),
                        _ => typed(a),
                    })
                    .collect();
                match r {
                    Resolved::Process(pi, sub) => {
                        let p = &self.prog.processes()[pi];
                        let c = self.counters.entry(p.name.clone()).or_insert(0);
                        *c += 1;
                        Ok(Node::Leaf {
                            process: pi,
                            agent: sub.unwrap_or_else(|| agent.to_owned()),
                            name: format!("{}{}", p.name, c),
                            file,
                            span: e.span,
                            args,
                            binds: l.binds.iter().map(|b| b.name.clone()).collect(),
                        })
                    }
                    Resolved::Task(ti, sub) => {
                        if self.depth >= MAX_TASK_DEPTH {
                            return Err(Diagnostic::error(
                                codes::TOO_DEEP,
                                format!("tasks nested more than {MAX_TASK_DEPTH} deep"),
                            )
                            .with_label(file, l.name.span, "this use is too deep")
                            .with_help("flatten the chain of task definitions"));
                        }
                        let t = &self.prog.tasks()[ti];
                        let mut inner = HashMap::new();
                        for (p, a) in t.params.iter().zip(args.iter()) {
                            inner.insert(p.clone(), a.clone());
                        }
                        let agent = sub.unwrap_or_else(|| agent.to_owned());
                        self.depth += 1;
                        let body = t.body.clone();
                        let n = self.expand(&body, t.file, &agent, &inner);
                        self.depth -= 1;
                        n
                    }
                }
            }
            ExprKind::Chain { op, operands } => Ok(Node::Chain(
                *op,
                operands
                    .iter()
                    .map(|o| self.expand(o, file, agent, subst))
                    .collect::<Result<_, _>>()?,
            )),
            ExprKind::Binder { op, left, right } => Ok(Node::Bind(
                *op,
                Box::new(self.expand(left, file, agent, subst)?),
                Box::new(self.expand(right, file, agent, subst)?),
            )),
            ExprKind::Error => Err(
                Diagnostic::error(codes::SYNTAX, "the task has syntax errors")
                    .with_label(file, e.span, "here"),
            ),
        }
    }
}

/// A literal argument as a value (SPEC §3). A number beyond `f64` or a tuple that is
/// neither a point nor a pose has no value: it stays in source form, resolved like a
/// name (as arguments were before they were typed).
pub(crate) fn typed(a: &crate::ast::Arg) -> Arg {
    let num = |t: &str| t.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    let value = match &a.kind {
        ArgKind::Number(n) => num(n).map(Arg::Number),
        ArgKind::Str(s) => Some(Arg::Text(s.clone())),
        ArgKind::Point(cs) => {
            let xs: Option<Vec<f64>> = cs.iter().map(|c| num(c)).collect();
            match xs.as_deref() {
                Some(&[x, y]) => Some(Arg::Point([x, y])),
                Some(&[x, y, t]) => Some(Arg::Pose([x, y, t])),
                _ => None,
            }
        }
        ArgKind::Ident(n) => Some(Arg::Name(n.clone())),
    };
    value.unwrap_or_else(|| Arg::Name(a.to_source()))
}

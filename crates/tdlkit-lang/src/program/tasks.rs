//! Checking task bodies: every leaf resolved to a process or task (agent subscripts,
//! arguments, binder variables), free parameters collected, near-miss names suggested.

use std::collections::HashSet;

use super::{Program, Resolved};
use crate::ast::{ArgKind, BinOp, Expr, ExprKind, Leaf};
use crate::diag::{codes, Diagnostic};
use crate::fmt::expr_to_string;
use crate::prelude;
use crate::span::{FileId, Span};

/// Walks a task body: resolves leaves, checks arity, tracks binder scopes.
pub(super) struct Walker<'a> {
    pub(super) prog: &'a Program,
    pub(super) file: FileId,
    pub(super) diags: &'a mut Vec<Diagnostic>,
    pub(super) uses: Vec<(Resolved, Span)>,
    /// The task's name and declared parameters, for `task T(p) = …` forms.
    pub(super) declared: Option<(String, Vec<String>)>,
    /// The free identifiers seen so far (a set beside the ordered list).
    pub(super) free_seen: HashSet<String>,
}

pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(!a[i - 1].eq_ignore_ascii_case(&b[j - 1]));
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

impl Walker<'_> {
    /// `bound`: variables in scope with the span of their binding; `free`: free identifiers
    /// in first-use order; `used`: spans of bindings that were used.
    pub(super) fn walk(
        &mut self,
        e: &Expr,
        bound: &mut Vec<(String, Span)>,
        free: &mut Vec<String>,
        used: &mut HashSet<Span>,
        report: bool,
    ) {
        match &e.kind {
            ExprKind::Leaf(l) => self.leaf(l, e.span, bound, free, used, report),
            ExprKind::Chain { op, operands } => {
                let mark = bound.len();
                for (i, o) in operands.iter().enumerate() {
                    let loosest = matches!(op, BinOp::Seq | BinOp::Fallback);
                    if report && loosest && !o.parens {
                        if let ExprKind::Chain { op: inner, .. } = &o.kind {
                            self.mixed_loosest(e, *op, *inner, o.span);
                        }
                    }
                    self.walk(o, bound, free, used, report);
                    if *op == BinOp::Seq && i + 1 < operands.len() {
                        push_exports(o, bound);
                    }
                }
                bound.truncate(mark);
            }
            ExprKind::Binder { left, right, .. } => {
                self.walk(left, bound, free, used, report);
                let mark = bound.len();
                push_exports(left, bound);
                self.walk(right, bound, free, used, report);
                bound.truncate(mark);
            }
            ExprKind::Error => {}
        }
    }

    /// `W0003`: an operand of `;` or `?` (`outer`) is an unparenthesised `inner` chain.
    fn mixed_loosest(&mut self, e: &Expr, outer: BinOp, inner: BinOp, operand: Span) {
        let (o, i) = (outer.symbol(), inner.symbol());
        let note = if matches!(inner, BinOp::Seq | BinOp::Fallback) {
            format!("`;` and `?` bind equally and group from the left: `{i}` came first")
        } else {
            format!("`{i}` binds tighter than `{o}`")
        };
        let reading = expr_to_string(e);
        self.diags.push(
            Diagnostic::warning(
                codes::MIXED_SEQUENCE,
                format!("`{o}` mixed with `{i}` without parentheses"),
            )
            .with_label(
                self.file,
                operand,
                format!("this {} composition is one operand of `{o}`", inner.name()),
            )
            .with_note(note)
            .with_help(format!("write the parentheses: `{reading}`")),
        );
    }

    fn leaf(
        &mut self,
        l: &Leaf,
        span: Span,
        bound: &[(String, Span)],
        free: &mut Vec<String>,
        used: &mut HashSet<Span>,
        report: bool,
    ) {
        let nargs = l.args.as_ref().map(Vec::len).unwrap_or(0);
        for a in l.args.iter().flatten() {
            if let ArgKind::Ident(name) = &a.kind {
                if let Some((_, bspan)) = bound.iter().rev().find(|(n, _)| n == name) {
                    used.insert(*bspan);
                } else if self.free_seen.insert(name.clone()) {
                    free.push(name.clone());
                    if report {
                        if let Some((tname, params)) = &self.declared {
                            if !params.contains(name) {
                                self.diags.push(
                                    Diagnostic::warning(
                                        codes::UNDECLARED_PARAMETER,
                                        format!("`{name}` is neither bound nor a parameter of `{tname}`"),
                                    )
                                    .with_label(self.file, a.span, "free identifier")
                                    .with_help(format!(
                                        "add it to the parameters, `task {}({}) = …`, or bind it with `R<{name}>`",
                                        tname,
                                        params.iter().cloned().chain([name.clone()]).collect::<Vec<_>>().join(", ")
                                    )),
                                );
                            }
                        }
                    }
                }
            }
        }
        if !report {
            return;
        }
        let Some(r) = self.prog.resolve(&l.name.name) else {
            let mut candidates: Vec<&str> = self.prog.names.keys().map(String::as_str).collect();
            candidates.sort();
            let best = candidates
                .iter()
                .map(|c| (edit_distance(c, &l.name.name), *c))
                .filter(|(d, _)| *d <= 2)
                .min();
            let help = match best {
                Some((_, c)) => format!("did you mean `{c}`?"),
                None => format!(
                    "declare it with `process {} {{ … }}`; the prelude has {}",
                    l.name.name,
                    prelude::PROCESSES.join(", ")
                ),
            };
            self.diags.push(
                Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    format!("unknown process or task `{}`", l.name.name),
                )
                .with_label(self.file, l.name.span, "not a process or task in scope")
                .with_help(help),
            );
            return;
        };
        self.uses.push((r.clone(), l.name.span));
        let (min, max, what, name) = match &r {
            Resolved::Process(i, _) => {
                let p = &self.prog.processes[*i];
                let (min, max) = p.arity();
                (min, max, "process", p.name.clone())
            }
            Resolved::Task(i, _) => {
                let t = &self.prog.tasks[*i];
                let n = t.params.len();
                // A `T := …` task may also be used without arguments (its parameters stay free).
                let min = if t.declared_params { n } else { 0 };
                (min, Some(n), "task", t.name.clone())
            }
        };
        let ok = match &r {
            Resolved::Process(..) => nargs >= min && max.is_none_or(|m| nargs <= m),
            Resolved::Task(..) => nargs == min || Some(nargs) == max,
        };
        if !ok {
            let expected = match max {
                None => format!("at least {min}"),
                Some(m) if m == min => format!("{m}"),
                Some(m) if matches!(r, Resolved::Task(..)) => format!("0 or {m}"),
                Some(m) if min == 0 => format!("at most {m}"),
                Some(m) => format!("{min} to {m}"),
            };
            let sig = match &r {
                Resolved::Process(i, _) => {
                    let p = &self.prog.processes[*i];
                    let ps: Vec<String> = p
                        .params
                        .iter()
                        .map(|q| {
                            format!(
                                "{}{}{}",
                                q.name,
                                if q.variadic { "..." } else { "" },
                                q.default
                                    .as_ref()
                                    .map(|d| format!(" = {d}"))
                                    .unwrap_or_default()
                            )
                        })
                        .collect();
                    format!("{}({})", p.name, ps.join(", "))
                }
                Resolved::Task(i, _) => {
                    let t = &self.prog.tasks[*i];
                    format!("{}({})", t.name, t.params.join(", "))
                }
            };
            let arg_span = l
                .args
                .as_ref()
                .and_then(|a| a.first().map(|f| f.span.merge(a[a.len() - 1].span)));
            self.diags.push(
                Diagnostic::error(
                    codes::ARITY,
                    format!(
                        "{what} `{name}` takes {expected} argument{}, but {nargs} {} given",
                        if expected.ends_with(" 1") || expected == "1" {
                            ""
                        } else {
                            "s"
                        },
                        if nargs == 1 { "was" } else { "were" }
                    ),
                )
                .with_label(
                    self.file,
                    arg_span.unwrap_or(span),
                    format!("{nargs} argument{}", if nargs == 1 { "" } else { "s" }),
                )
                .with_help(format!("the signature is `{sig}`")),
            );
        }
    }
}

fn push_exports(e: &Expr, bound: &mut Vec<(String, Span)>) {
    e.for_each_leaf(&mut |l, _| {
        for b in &l.binds {
            bound.push((b.name.clone(), b.span));
        }
    });
}

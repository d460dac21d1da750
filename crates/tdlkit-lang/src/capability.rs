//! The capability check (`tdl check --platform`): a leaf whose behaviour needs a capability
//! the platform lacks is error `P0001`, at the leaf, rendered like every other diagnostic.
//!
//! What a behaviour needs is the behaviour vocabulary's (`tdlkit_ir::vocabulary`, keyed by
//! process name; a process no built-in behaviour implements needs nothing). What the
//! platform has is given as a list of [`Capability`], so the front end knows no platform.
//! One finding per leaf (a leaf of a task used by other tasks is reported once), in the
//! order of the program's tasks and of their leaves in the source.

use tdlkit_ir::vocabulary::{self, Capability};

use crate::ast::{Expr, ExprKind};
use crate::diag::{codes, Diagnostic};
use crate::program::{Program, Resolved};
use crate::span::{FileId, Span};

/// A platform by name and what it has, as the check is told.
#[derive(Clone, Copy, Debug)]
pub struct PlatformCaps<'a> {
    /// Its name (`labmate`).
    pub name: &'a str,
    /// Its capabilities.
    pub capabilities: &'a [Capability],
}

/// `P0001` for every leaf of `program`'s tasks whose behaviour needs a capability that
/// `platform` lacks. `others` are the platforms the help line may suggest (those that have
/// every missing capability).
pub fn check_platform(
    program: &Program,
    platform: PlatformCaps<'_>,
    others: &[PlatformCaps<'_>],
) -> Vec<Diagnostic> {
    let mut leaves: Vec<(FileId, Span, String, &str)> = Vec::new();
    for task in program.tasks() {
        collect(program, &task.body, task.file, &task.name, &mut leaves);
    }
    let mut out = Vec::new();
    let mut seen: Vec<(FileId, Span)> = Vec::new();
    for (file, span, process, task) in leaves {
        let missing: Vec<Capability> = vocabulary::requirements(&process)
            .iter()
            .copied()
            .filter(|c| !platform.capabilities.contains(c))
            .collect();
        if missing.is_empty() || seen.contains(&(file, span)) {
            continue;
        }
        seen.push((file, span));
        let names: Vec<&str> = missing.iter().map(|c| c.name()).collect();
        let able: Vec<&str> = others
            .iter()
            .filter(|p| missing.iter().all(|c| p.capabilities.contains(c)))
            .map(|p| p.name)
            .collect();
        let help = if able.is_empty() {
            format!("no known platform has {}", names.join(", "))
        } else {
            format!(
                "run this task on a platform that has it: {}",
                able.join(", ")
            )
        };
        out.push(
            Diagnostic::error(
                codes::PLATFORM_LACKS,
                format!(
                    "{process} needs {}, which the {} platform lacks",
                    names.join(", "),
                    platform.name
                ),
            )
            .with_label(file, span, format!("needs {}", names.join(", ")))
            .with_note(format!("in task `{task}`"))
            .with_help(help),
        );
    }
    out
}

fn collect<'p>(
    program: &Program,
    e: &Expr,
    file: FileId,
    task: &'p str,
    out: &mut Vec<(FileId, Span, String, &'p str)>,
) {
    match &e.kind {
        ExprKind::Leaf(l) => {
            if let Some(Resolved::Process(p, _)) = program.resolve(&l.name.name) {
                out.push((file, e.span, program.processes()[p].name.clone(), task));
            }
        }
        ExprKind::Chain { operands, .. } => {
            for o in operands {
                collect(program, o, file, task, out);
            }
        }
        ExprKind::Binder { left, right, .. } => {
            collect(program, left, file, task, out);
            collect(program, right, file, task, out);
        }
        ExprKind::Error => {}
    }
}

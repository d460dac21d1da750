//! The abstract syntax tree of a TDL file, with spans.
//!
//! Produced by [`crate::parser`], consumed by the checker, the formatter, the tree printer
//! and the compiler. Chains of one binary operator written without parentheses
//! (`A ; B ; C`) are one n-ary [`ExprKind::Chain`] node (left-associative in meaning), so a
//! 20 000-term sequence is a flat vector, not a 20 000-deep tree. The nesting depth of the
//! tree is bounded by the parser ([`crate::parser::MAX_DEPTH`]), so recursive passes over
//! it cannot overflow the stack.

use crate::span::{FileId, Span};

/// A name and where it was written. Names are canonical: `-` is stored as `_`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Ident {
    /// The canonical name.
    pub name: String,
    /// Where it was written.
    pub span: Span,
}

/// One parsed file.
#[derive(Clone, Debug, Default)]
pub struct Module {
    /// The file's id in the source map.
    pub file: FileId,
    /// Declarations in source order.
    pub items: Vec<Item>,
}

/// A top-level declaration.
#[derive(Clone, Debug)]
pub enum Item {
    /// `import "x.tdl";`
    Import(Import),
    /// `process Name(params) { … }`
    Process(Process),
    /// `Name := expr;` or `task Name(p, …) = expr;`
    Task(Task),
    /// `property Name = never …;` (checked by `tdl verify`, used by `tdl synth`)
    Property(Property),
}

impl Item {
    /// The span of the whole declaration.
    pub fn span(&self) -> Span {
        match self {
            Item::Import(i) => i.span,
            Item::Process(p) => p.span,
            Item::Task(t) => t.span,
            Item::Property(p) => p.span,
        }
    }
}

/// `import "path";`
#[derive(Clone, Debug)]
pub struct Import {
    /// The path as written (relative to the importing file).
    pub path: String,
    /// The span of the string literal.
    pub path_span: Span,
    /// The whole declaration.
    pub span: Span,
}

/// A process declaration: an elementary generator (SPEC §1).
#[derive(Clone, Debug)]
pub struct Process {
    /// The process name.
    pub name: Ident,
    /// Its parameters.
    pub params: Vec<Param>,
    /// The declarations inside `{ }`, in source order.
    pub decls: Vec<Decl>,
    /// The whole declaration.
    pub span: Span,
}

/// A process parameter: `goal`, `goal = (0, 0)`, or variadic `goals...`.
#[derive(Clone, Debug)]
pub struct Param {
    /// The name.
    pub name: Ident,
    /// A default value, which makes the parameter optional.
    pub default: Option<Arg>,
    /// `name...`: zero or more arguments.
    pub variadic: bool,
}

/// Which list an event declaration adds to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EventClass {
    /// `events e, …;` (local events, declared without a transition)
    Local,
    /// `shared e, …;`
    Shared,
    /// `global e, …;`
    Global,
    /// `controllable e, …;`
    Controllable,
    /// `uncontrollable e, …;`
    Uncontrollable,
}

impl EventClass {
    /// The keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            EventClass::Local => "events",
            EventClass::Shared => "shared",
            EventClass::Global => "global",
            EventClass::Controllable => "controllable",
            EventClass::Uncontrollable => "uncontrollable",
        }
    }
}

/// One declaration inside a process.
#[derive(Clone, Debug)]
pub enum DeclKind {
    /// `initial S, …;`
    Initial(Vec<Ident>),
    /// `success S, …;`
    Success(Vec<Ident>),
    /// `failure S, …;`
    Failure(Vec<Ident>),
    /// `shared e, …;` and the other event lists.
    Events(EventClass, Vec<Ident>),
    /// `A -e-> B;`; `event` is `None` for `eps`/`ε`.
    Transition {
        /// Source state.
        from: Ident,
        /// The event, `None` for ε.
        event: Option<Ident>,
        /// Target state.
        to: Ident,
    },
}

/// A declaration inside a process, with its span.
#[derive(Clone, Debug)]
pub struct Decl {
    /// What it declares.
    pub kind: DeclKind,
    /// The declaration, `;` included.
    pub span: Span,
}

/// A task definition.
#[derive(Clone, Debug)]
pub struct Task {
    /// The task name.
    pub name: Ident,
    /// Declared parameters (`task T(a, b) = …`); `None` for the paper's form `T := …`,
    /// whose parameters are its free identifiers.
    pub params: Option<Vec<Ident>>,
    /// The task expression.
    pub body: Expr,
    /// The whole declaration.
    pub span: Span,
}

/// The binary composition operators (SPEC §2), loosest first (`;` and `?` share the
/// loosest level).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BinOp {
    /// `;` sequential
    Seq,
    /// `?` fallback (an extension: the right operand runs exactly when the left one fails)
    Fallback,
    /// `||` parallel
    Par,
    /// `#` disabling
    Dis,
}

impl BinOp {
    /// The ASCII operator.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Seq => ";",
            BinOp::Fallback => "?",
            BinOp::Par => "||",
            BinOp::Dis => "#",
        }
    }

    /// The operator's name in the paper.
    pub fn name(self) -> &'static str {
        match self {
            BinOp::Seq => "sequential",
            BinOp::Fallback => "fallback",
            BinOp::Par => "parallel",
            BinOp::Dis => "disabling",
        }
    }
}

/// The binder operators: `R<v> : S`, `R<v> ;; S`, `R<v> :: S`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BindOp {
    /// `:` conditional
    Cond,
    /// `;;` synchronous recurrent
    SyncRec,
    /// `::` asynchronous recurrent
    AsyncRec,
}

impl BindOp {
    /// The ASCII operator.
    pub fn symbol(self) -> &'static str {
        match self {
            BindOp::Cond => ":",
            BindOp::SyncRec => ";;",
            BindOp::AsyncRec => "::",
        }
    }

    /// The operator's name in the paper.
    pub fn name(self) -> &'static str {
        match self {
            BindOp::Cond => "conditional",
            BindOp::SyncRec => "synchronous recurrent",
            BindOp::AsyncRec => "asynchronous recurrent",
        }
    }
}

/// A task expression.
#[derive(Clone, Debug)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Its span (parentheses included when `parens`).
    pub span: Span,
    /// Whether the source wrapped it in parentheses.
    pub parens: bool,
}

/// The kinds of task expression.
#[derive(Clone, Debug)]
pub enum ExprKind {
    /// An elementary process or task use: `GoTo_A(goal)<v>`.
    Leaf(Leaf),
    /// `a op b op c …` for one binary operator, at least two operands, left-associative.
    Chain {
        /// The operator.
        op: BinOp,
        /// The operands, at least two.
        operands: Vec<Expr>,
    },
    /// `left op right` for a binder operator; `left` is a leaf or parenthesised.
    Binder {
        /// The operator.
        op: BindOp,
        /// `R<v>`.
        left: Box<Expr>,
        /// `S(v)`.
        right: Box<Expr>,
    },
    /// A part that did not parse (a diagnostic was reported).
    Error,
}

/// A leaf of the task tree.
#[derive(Clone, Debug)]
pub struct Leaf {
    /// The name as written, e.g. `GoTo_A` (the checker splits the agent subscript).
    pub name: Ident,
    /// Arguments; `None` when written without parentheses.
    pub args: Option<Vec<Arg>>,
    /// The variables `<v, …>` bound to the values it returns.
    pub binds: Vec<Ident>,
}

/// An argument of a leaf or a default of a parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    /// The value.
    pub kind: ArgKind,
    /// Where it was written.
    pub span: Span,
}

/// Argument values (SPEC §3).
#[derive(Clone, Debug, PartialEq)]
pub enum ArgKind {
    /// A number as written (`-1.5`).
    Number(String),
    /// A string's value.
    Str(String),
    /// A point `(x, y)` (or more coordinates), numbers as written.
    Point(Vec<String>),
    /// A bound variable or a task parameter.
    Ident(String),
}

impl Arg {
    /// The argument in canonical source form.
    pub fn to_source(&self) -> String {
        match &self.kind {
            ArgKind::Number(n) => n.clone(),
            ArgKind::Str(s) => quote(s),
            ArgKind::Point(cs) => format!("({})", cs.join(", ")),
            ArgKind::Ident(i) => i.clone(),
        }
    }
}

pub use tdlkit_ir::quote;

impl Expr {
    /// Visits every leaf, left to right.
    pub fn for_each_leaf<'a>(&'a self, f: &mut dyn FnMut(&'a Leaf, Span)) {
        match &self.kind {
            ExprKind::Leaf(l) => f(l, self.span),
            ExprKind::Chain { operands, .. } => operands.iter().for_each(|o| o.for_each_leaf(f)),
            ExprKind::Binder { left, right, .. } => {
                left.for_each_leaf(f);
                right.for_each_leaf(f);
            }
            ExprKind::Error => {}
        }
    }

    /// Whether any part failed to parse.
    pub fn has_error(&self) -> bool {
        match &self.kind {
            ExprKind::Leaf(_) => false,
            ExprKind::Chain { operands, .. } => operands.iter().any(Expr::has_error),
            ExprKind::Binder { left, right, .. } => left.has_error() || right.has_error(),
            ExprKind::Error => true,
        }
    }
}

/// A property declaration: `property Name = BODY;` (docs/verify.md).
#[derive(Clone, Debug)]
pub struct Property {
    /// The property's name.
    pub name: Ident,
    /// What it states.
    pub body: PropBody,
    /// The whole declaration.
    pub span: Span,
}

/// The forms of a property.
#[derive(Clone, Debug)]
pub enum PropBody {
    /// `never F`, `never E after F`, `never E before F`.
    Never {
        /// The forbidden states or events.
        what: Formula,
        /// `after F` / `before F`: the events that open (after) or close (before) the
        /// forbidden period.
        order: Option<(Order, Formula)>,
    },
    /// `always F` (an invariant) or `always E -> G` (response).
    Always {
        /// The invariant, or the trigger events of a response.
        what: Formula,
        /// The response goal.
        then: Option<Formula>,
    },
    /// `eventually G` or `eventually G unless E`.
    Eventually {
        /// The goal: `success`, `terminate`, or events.
        goal: Formula,
        /// Events that excuse the goal (`failure` = any elementary failure).
        unless: Option<Formula>,
    },
}

/// `after` or `before` in `never E after F`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Order {
    /// `never E after F`: once `F` happened, `E` may not happen.
    After,
    /// `never E before F`: until `F` happened, `E` may not happen.
    Before,
}

impl Order {
    /// The keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            Order::After => "after",
            Order::Before => "before",
        }
    }
}

/// A boolean formula over atoms, with its span.
#[derive(Clone, Debug)]
pub struct Formula {
    /// What it is.
    pub kind: FormulaKind,
    /// Where it was written.
    pub span: Span,
    /// Whether the source wrapped it in parentheses.
    pub parens: bool,
}

/// The kinds of formula.
#[derive(Clone, Debug)]
pub enum FormulaKind {
    /// A name: `GoTo`, `GoTo1[2]`, `GoTo.moving`, `Bumper.collision`, `obst`, `success`.
    Atom(Atom),
    /// `!F`
    Not(Box<Formula>),
    /// `F && G && …`
    And(Vec<Formula>),
    /// `F || G …` or `E | F …`
    Or(Vec<Formula>),
    /// A part that did not parse.
    Error,
}

/// A name in a property: `base[slot]….member`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Atom {
    /// The base name (`GoTo`, `GoTo1`, an agent, an event label, or a keyword).
    pub base: Ident,
    /// `[j]` copy slots written after the base.
    pub slots: Vec<u32>,
    /// `.member`: a state or an event of the base.
    pub member: Option<Ident>,
}

impl Atom {
    /// The base with its slots, as instances are named: `GoTo1[2]`.
    pub fn base_text(&self) -> String {
        let mut s = self.base.name.clone();
        for j in &self.slots {
            s.push_str(&format!("[{j}]"));
        }
        s
    }

    /// The atom as written canonically.
    pub fn to_source(&self) -> String {
        match &self.member {
            Some(m) => format!("{}.{}", self.base_text(), m.name),
            None => self.base_text(),
        }
    }
}

impl Formula {
    /// Visits every atom, left to right.
    pub fn for_each_atom<'a>(&'a self, f: &mut dyn FnMut(&'a Atom, Span)) {
        match &self.kind {
            FormulaKind::Atom(a) => f(a, self.span),
            FormulaKind::Not(x) => x.for_each_atom(f),
            FormulaKind::And(v) | FormulaKind::Or(v) => v.iter().for_each(|x| x.for_each_atom(f)),
            FormulaKind::Error => {}
        }
    }
}

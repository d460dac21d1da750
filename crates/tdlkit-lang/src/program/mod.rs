//! Programs: loading files and imports, name resolution, and the checker.
//!
//! A [`Program`] is the prelude plus a root file plus everything it imports, parsed,
//! resolved and checked. It is the stage between the AST and the compiler:
//! `source → tokens → AST → **Program** → automaton`. Loading never panics and never stops
//! at the first problem: all diagnostics (syntax and checks) are collected in
//! [`Program::diagnostics`]; [`Program::has_errors`] says whether compiling is allowed.
//!
//! Names: processes and tasks share one namespace. The paper's agent subscript `GoTo_A`
//! resolves to process `GoTo` on agent `A` when `GoTo` is a process (or task) and `GoTo_A`
//! is not (the longest known prefix before an `_` wins).
//!
//! The checks live in child modules, each importing what it uses by name: `process`
//! (process declarations), `tasks` (task bodies), `properties` (`property` declarations,
//! into [`crate::props`]'s types; `props` does not depend on this module). Task selection
//! ([`Program::select_task`]) is the one rule every consumer (compiler, executor, Python)
//! asks.
//!
//! # Complexity
//! Checking is `O(n + P·(S + T))` for `n` source bytes and `P` processes of `S` states and
//! `T` transitions; recursion between tasks is found by an iterative depth-first search.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use crate::ast::{self, Expr, Item};
use crate::diag::{codes, Diagnostic};
use crate::lexer;
use crate::parser::{self, Parsed};
use crate::prelude;
use crate::span::{FileId, SourceMap, Span};
use tdlkit_automata::{Scope, Status};

/// Reads imported files. The default reads the file system.
pub trait Loader {
    /// The bytes of the file at `path`.
    ///
    /// # Errors
    /// Any I/O error; it becomes diagnostic `E0016` at the `import`.
    fn load(&mut self, path: &Path) -> std::io::Result<Vec<u8>>;
}

/// Reads files from the file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct FsLoader;

impl Loader for FsLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<Vec<u8>> {
        std::fs::read(path)
    }
}

/// In-memory files, for tests and for the Python binding's `parse(text)` with imports.
#[derive(Clone, Debug, Default)]
pub struct MemLoader {
    /// Files by path.
    pub files: HashMap<PathBuf, Vec<u8>>,
}

impl Loader for MemLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.files
            .get(path)
            .cloned()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    }
}

/// A process parameter after checking.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    /// Its name.
    pub name: String,
    /// Its default in source form, if optional.
    pub default: Option<String>,
    /// Whether it takes zero or more arguments.
    pub variadic: bool,
}

/// An event of a process declaration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EventDecl {
    /// The canonical name inside the process (`path_available`).
    pub name: String,
    /// Local, shared (per agent) or global.
    pub scope: Scope,
    /// Issued by the supervisor.
    pub controllable: bool,
    /// Its first mention.
    pub span: Span,
}

/// A checked elementary process: the generator of SPEC §1 before renaming.
#[derive(Clone, Debug)]
pub struct ProcessDef {
    /// The process name.
    pub name: String,
    /// The file that declares it.
    pub file: FileId,
    /// The span of its name.
    pub span: Span,
    /// Whether it comes from the prelude.
    pub from_prelude: bool,
    /// Its parameters.
    pub params: Vec<ParamInfo>,
    /// State names; indices are local state ids.
    pub states: Vec<String>,
    /// The first mention of each state.
    pub state_spans: Vec<Span>,
    /// The initial state (absent only in erroneous processes).
    pub initial: Option<u32>,
    /// The status of each state (`None` for non-final).
    pub status: Vec<Option<Status>>,
    /// Its events (the declared alphabet, not only those on transitions).
    pub events: Vec<EventDecl>,
    /// Transitions `(from, event index or None for ε, to)`.
    pub transitions: Vec<(u32, Option<u32>, u32)>,
}

impl ProcessDef {
    /// The range of argument counts it accepts: `(min, max)`, `max = None` if variadic.
    pub fn arity(&self) -> (usize, Option<usize>) {
        let min = self
            .params
            .iter()
            .filter(|p| p.default.is_none() && !p.variadic)
            .count();
        let max = if self.params.iter().any(|p| p.variadic) {
            None
        } else {
            Some(self.params.len())
        };
        (min, max)
    }
}

/// A task definition after checking.
#[derive(Clone, Debug)]
pub struct TaskDef {
    /// The task name.
    pub name: String,
    /// The file that declares it.
    pub file: FileId,
    /// The span of its name.
    pub span: Span,
    /// Whether parameters were declared (`task T(p) = …`) rather than implied (`T := …`).
    pub declared_params: bool,
    /// Its parameters: the declared ones, or the free identifiers in order of first use.
    pub params: Vec<String>,
    /// Its expression.
    pub body: Expr,
}

/// What a leaf name resolves to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Resolved {
    /// An elementary process (index into [`Program::processes`]) on an optional agent.
    Process(usize, Option<String>),
    /// A task (index into [`Program::tasks`]) on an optional agent.
    Task(usize, Option<String>),
}

/// A loaded, resolved and checked program.
#[derive(Clone, Debug)]
pub struct Program {
    sources: SourceMap,
    parsed: Vec<Parsed>,
    root: FileId,
    processes: Vec<ProcessDef>,
    tasks: Vec<TaskDef>,
    names: HashMap<String, Resolved>,
    properties: Vec<crate::props::PropertyDef>,
    diagnostics: Vec<Diagnostic>,
}

/// Parses one file without resolving anything (for `tdl fmt` and `tdl tree`): the source
/// map holds just that file (id 0).
pub fn parse_file(bytes: &[u8], name: &str) -> (SourceMap, Parsed) {
    let mut map = SourceMap::new();
    match lexer::decode(bytes, FileId(0)) {
        Ok(text) => {
            map.add(name, text);
            let p = parser::parse(map.file(FileId(0)).text(), FileId(0));
            (map, p)
        }
        Err(d) => {
            map.add(name, String::from_utf8_lossy(bytes).into_owned());
            (
                map,
                Parsed {
                    diagnostics: vec![d],
                    ..Default::default()
                },
            )
        }
    }
}

impl Program {
    /// Loads `path` and its imports from the file system.
    pub fn load(path: impl AsRef<Path>) -> Program {
        let path = path.as_ref();
        let mut loader = FsLoader;
        match std::fs::read(path) {
            Ok(bytes) => Self::from_bytes_with(&bytes, &path.to_string_lossy(), &mut loader),
            Err(e) => {
                let mut p = Self::from_bytes_with(b"", &path.to_string_lossy(), &mut loader);
                p.diagnostics.insert(
                    0,
                    Diagnostic::error(
                        codes::IMPORT,
                        format!("cannot read `{}`: {e}", path.display()),
                    )
                    .with_help("check the path"),
                );
                p
            }
        }
    }

    /// A program from source text named `name` (a path: imports are resolved relative to
    /// it, through the file system).
    pub fn from_source(text: &str, name: &str) -> Program {
        Self::from_bytes_with(text.as_bytes(), name, &mut FsLoader)
    }

    /// A program from raw bytes (invalid UTF-8 is diagnostic `E0001`), reading imports
    /// through `loader`.
    pub fn from_bytes_with(bytes: &[u8], name: &str, loader: &mut dyn Loader) -> Program {
        let mut b = Builder {
            sources: SourceMap::new(),
            parsed: Vec::new(),
            diags: Vec::new(),
            files: Vec::new(),
        };
        let pre = b.add_text(prelude::NAME, prelude::SOURCE.to_owned());
        debug_assert_eq!(pre, FileId(0));
        let root = b.add_bytes(name, bytes);
        b.load_imports(root, loader);
        let mut p = Program {
            sources: b.sources,
            parsed: b.parsed,
            root,
            processes: Vec::new(),
            tasks: Vec::new(),
            names: HashMap::new(),
            properties: Vec::new(),
            diagnostics: b.diags,
        };
        p.check();
        p
    }

    /// The source map (prelude is file 0, the root file is file 1).
    pub fn sources(&self) -> &SourceMap {
        &self.sources
    }

    /// The root file's id.
    pub fn root(&self) -> FileId {
        self.root
    }

    /// The parse of file `id`.
    pub fn parsed(&self, id: FileId) -> &Parsed {
        &self.parsed[id.0 as usize]
    }

    /// All diagnostics, in a stable order (by file, then position, errors first on ties).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// Every process in scope (prelude ones not shadowed, then the files'), in order.
    pub fn processes(&self) -> &[ProcessDef] {
        &self.processes
    }

    /// Every task, in source order (root file first).
    pub fn tasks(&self) -> &[TaskDef] {
        &self.tasks
    }

    /// The process named `name`.
    pub fn process(&self, name: &str) -> Option<&ProcessDef> {
        match self.names.get(name)? {
            Resolved::Process(i, _) => Some(&self.processes[*i]),
            Resolved::Task(..) => None,
        }
    }

    /// The checked `property` declarations of the program's files, in source order.
    pub fn properties(&self) -> &[crate::props::PropertyDef] {
        &self.properties
    }

    /// The property named `name`.
    pub fn property(&self, name: &str) -> Option<&crate::props::PropertyDef> {
        self.properties.iter().find(|p| p.name == name)
    }

    /// The task named `name`.
    pub fn task(&self, name: &str) -> Option<&TaskDef> {
        match self.names.get(name)? {
            Resolved::Task(i, _) => Some(&self.tasks[*i]),
            Resolved::Process(..) => None,
        }
    }

    /// Resolves a leaf name, applying the agent-subscript rule.
    pub fn resolve(&self, name: &str) -> Option<Resolved> {
        if let Some(r) = self.names.get(name) {
            return Some(r.clone());
        }
        for (i, _) in name.rmatch_indices('_') {
            let (prefix, agent) = (&name[..i], &name[i + 1..]);
            if prefix.is_empty() || agent.is_empty() {
                continue;
            }
            if let Some(r) = self.names.get(prefix) {
                return Some(match r {
                    Resolved::Process(p, _) => Resolved::Process(*p, Some(agent.to_owned())),
                    Resolved::Task(t, _) => Resolved::Task(*t, Some(agent.to_owned())),
                });
            }
        }
        None
    }

    /// Picks the task to compile: `name` (the root file's or an import's), or the only task
    /// of the root file. This is the one home of the rule: the compiler, the executor and
    /// the Python API all ask here.
    ///
    /// # Errors
    /// `E0019` if `name` is not a task (the help lists every task), or if it is `None` and
    /// the root file does not hold exactly one task (labelled at each of them; an import's
    /// tasks are offered by name).
    pub fn select_task(&self, name: Option<&str>) -> Result<&TaskDef, Diagnostic> {
        if let Some(n) = name {
            return self.task(n).ok_or_else(|| {
                Diagnostic::error(codes::NO_SUCH_TASK, format!("no task named `{n}`"))
                    .with_help(format!("the tasks are: {}", self.task_list(|_| true)))
            });
        }
        let root: Vec<&TaskDef> = self.tasks.iter().filter(|t| t.file == self.root).collect();
        let file = self.sources.file(self.root).name();
        match root.as_slice() {
            [t] => Ok(t),
            [] => {
                let help = if self.tasks.is_empty() {
                    "define one with `Name := expr;`".to_owned()
                } else {
                    format!(
                        "define one with `Name := expr;`, or name an imported one with \
                         `--task NAME`: {}",
                        self.task_list(|t| t.file != self.root)
                    )
                };
                Err(
                    Diagnostic::error(codes::NO_SUCH_TASK, format!("`{file}` defines no task"))
                        .with_help(help),
                )
            }
            [first, rest @ ..] => {
                let mut d = Diagnostic::error(
                    codes::NO_SUCH_TASK,
                    format!("`{file}` defines several tasks; name one"),
                )
                .with_label(first.file, first.span, "a task");
                for t in rest {
                    d = d.with_secondary(t.file, t.span, "another task");
                }
                Err(d.with_help(format!(
                    "pass `--task NAME`, one of: {}",
                    self.task_list(|t| t.file == self.root)
                )))
            }
        }
    }

    fn task_list(&self, keep: impl Fn(&TaskDef) -> bool) -> String {
        let v: Vec<&str> = self
            .tasks
            .iter()
            .filter(|t| keep(t))
            .map(|t| t.name.as_str())
            .collect();
        if v.is_empty() {
            "(none)".into()
        } else {
            v.join(", ")
        }
    }

    // ---- checking -----------------------------------------------------------------------

    fn check(&mut self) {
        let mut diags = std::mem::take(&mut self.diagnostics);
        // 1. Collect definitions. Prelude first, so files shadow it.
        let mut defined: HashMap<String, (FileId, Span, bool)> = HashMap::new();
        let mut process_asts: Vec<(FileId, ast::Process)> = Vec::new();
        let mut task_asts: Vec<(FileId, ast::Task)> = Vec::new();
        let mut property_asts: Vec<(FileId, ast::Property)> = Vec::new();
        // Root file first among user files so its tasks come first.
        let mut order: Vec<usize> = vec![0, self.root.0 as usize];
        order.extend((0..self.parsed.len()).filter(|&i| i != 0 && i != self.root.0 as usize));
        for &fi in &order {
            let file = FileId(fi as u32);
            let from_prelude = fi == 0;
            for item in &self.parsed[fi].module.items {
                let (name, kind_proc) = match item {
                    Item::Process(p) => (&p.name, true),
                    Item::Task(t) => (&t.name, false),
                    Item::Import(_) => continue,
                    Item::Property(p) => {
                        if !from_prelude {
                            property_asts.push((file, p.clone()));
                        }
                        continue;
                    }
                };
                if let Some(&(pf, ps, pre)) = defined.get(&name.name) {
                    if pre && !from_prelude {
                        diags.push(
                            Diagnostic::note(
                                codes::SHADOWS_PRELUDE,
                                format!(
                                    "`{}` replaces the prelude's process of that name",
                                    name.name
                                ),
                            )
                            .with_label(file, name.span, "this definition is used")
                            .with_help("rename it to keep the prelude's model in scope"),
                        );
                        process_asts.retain(|(f, p)| !(f.0 == 0 && p.name.name == name.name));
                    } else {
                        diags.push(
                            Diagnostic::error(
                                codes::DUPLICATE_DEFINITION,
                                format!("`{}` is defined twice", name.name),
                            )
                            .with_label(file, name.span, "defined again here")
                            .with_secondary(pf, ps, "first defined here")
                            .with_help(
                                "processes and tasks share one namespace; rename one of them",
                            ),
                        );
                        continue;
                    }
                }
                defined.insert(name.name.clone(), (file, name.span, from_prelude));
                match item {
                    Item::Process(p) if kind_proc => process_asts.push((file, p.clone())),
                    Item::Task(t) => task_asts.push((file, t.clone())),
                    _ => {}
                }
            }
        }
        // 2. Processes.
        for (file, p) in &process_asts {
            let def = build_process(*file, p, &mut diags);
            self.names.insert(
                def.name.clone(),
                Resolved::Process(self.processes.len(), None),
            );
            self.processes.push(def);
        }
        for (file, t) in &task_asts {
            self.names
                .insert(t.name.name.clone(), Resolved::Task(self.tasks.len(), None));
            self.tasks.push(TaskDef {
                name: t.name.name.clone(),
                file: *file,
                span: t.name.span,
                declared_params: t.params.is_some(),
                params: t
                    .params
                    .as_ref()
                    .map(|v| v.iter().map(|i| i.name.clone()).collect())
                    .unwrap_or_default(),
                body: t.body.clone(),
            });
        }
        // 3. Implicit parameters of `T := …` tasks (free identifiers, first use order).
        for ti in 0..self.tasks.len() {
            if !self.tasks[ti].declared_params {
                let mut free = Vec::new();
                {
                    let mut w = Walker {
                        prog: self,
                        file: self.tasks[ti].file,
                        diags: &mut Vec::new(),
                        uses: Vec::new(),
                        declared: None,
                        free_seen: HashSet::new(),
                    };
                    w.walk(
                        &self.tasks[ti].body,
                        &mut Vec::new(),
                        &mut free,
                        &mut HashSet::new(),
                        false,
                    );
                }
                self.tasks[ti].params = free;
            }
        }
        // 4. Task bodies.
        let mut used_processes: HashSet<usize> = HashSet::new();
        let mut edges: Vec<Vec<(usize, Span)>> = vec![Vec::new(); self.tasks.len()];
        for (ti, out_edges) in edges.iter_mut().enumerate() {
            let t = &self.tasks[ti];
            let declared = t
                .declared_params
                .then(|| (t.name.clone(), t.params.clone()));
            let mut w = Walker {
                prog: self,
                file: t.file,
                diags: &mut diags,
                uses: Vec::new(),
                declared,
                free_seen: HashSet::new(),
            };
            let mut free = Vec::new();
            let mut used_binds = HashSet::new();
            w.walk(&t.body, &mut Vec::new(), &mut free, &mut used_binds, true);
            let uses = std::mem::take(&mut w.uses);
            // Unused binder variables.
            let mut all_binds = Vec::new();
            t.body
                .for_each_leaf(&mut |l, _| all_binds.extend(l.binds.iter().cloned()));
            for b in all_binds {
                if !used_binds.contains(&b.span) {
                    diags.push(
                        Diagnostic::warning(
                            codes::UNUSED_BINDER,
                            format!("variable `{}` is never used", b.name),
                        )
                        .with_label(t.file, b.span, "bound here")
                        .with_help(format!(
                            "pass it on, e.g. `… : Servo({})`, or drop the binder `<{}>`",
                            b.name, b.name
                        )),
                    );
                }
            }
            if t.declared_params {
                for p in &t.params {
                    if !free.contains(p) {
                        diags.push(
                            Diagnostic::warning(
                                codes::UNUSED_PARAMETER,
                                format!("parameter `{p}` is never used"),
                            )
                            .with_label(t.file, t.span, format!("`{p}` is declared by this task"))
                            .with_help("remove it from the parameter list"),
                        );
                    }
                }
            }
            for (r, span) in uses {
                match r {
                    Resolved::Process(pi, _) => {
                        used_processes.insert(pi);
                    }
                    Resolved::Task(tj, _) => out_edges.push((tj, span)),
                }
            }
        }
        self.properties = properties::check_properties(self, &property_asts, &mut diags);
        self.check_recursion(&edges, &mut diags);
        self.check_event_scopes(&used_processes, &mut diags);
        // Stable order: by file, position; errors before warnings on ties.
        diags.sort_by_key(|d| {
            let (f, s) = d
                .primary()
                .map(|l| (l.file.0, l.span.start))
                .unwrap_or((0, 0));
            (f, s, d.severity)
        });
        self.diagnostics = diags;
    }

    fn check_recursion(&self, edges: &[Vec<(usize, Span)>], diags: &mut Vec<Diagnostic>) {
        // Iterative DFS with colours; report each back edge once.
        let n = self.tasks.len();
        let mut colour = vec![0u8; n]; // 0 white, 1 grey, 2 black
        let mut reported: HashSet<(usize, usize)> = HashSet::new();
        for s in 0..n {
            if colour[s] != 0 {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(s, 0)];
            colour[s] = 1;
            while let Some(&mut (v, ref mut i)) = stack.last_mut() {
                if *i < edges[v].len() {
                    let (w, span) = edges[v][*i];
                    *i += 1;
                    if colour[w] == 0 {
                        colour[w] = 1;
                        stack.push((w, 0));
                    } else if colour[w] == 1 && reported.insert((v, w)) {
                        let pos = stack.iter().position(|&(x, _)| x == w).unwrap_or(0);
                        let mut cycle: Vec<&str> = stack[pos..]
                            .iter()
                            .map(|&(x, _)| self.tasks[x].name.as_str())
                            .collect();
                        cycle.push(&self.tasks[w].name);
                        let t = &self.tasks[v];
                        let msg = if v == w {
                            format!("task `{}` uses itself", t.name)
                        } else {
                            format!(
                                "tasks `{}` and `{}` use each other",
                                self.tasks[w].name, t.name
                            )
                        };
                        diags.push(
                            Diagnostic::error(codes::RECURSIVE_TASK, msg)
                                .with_label(t.file, span, "this use closes the cycle")
                                .with_note(format!("cycle: {}", cycle.join(" → ")))
                                .with_help("a task expands in place, so it cannot contain itself; for repetition use `R<v> ;; S` or `R<v> :: S`"),
                        );
                    }
                } else {
                    colour[v] = 2;
                    stack.pop();
                }
            }
        }
    }

    fn check_event_scopes(&self, used: &HashSet<usize>, diags: &mut Vec<Diagnostic>) {
        // The first non-local declaration of each event name, and the first local one.
        let mut nonlocal: HashMap<&str, (usize, &EventDecl)> = HashMap::new();
        let mut local: HashMap<&str, (usize, &EventDecl)> = HashMap::new();
        let relevant = |i: usize| !self.processes[i].from_prelude || used.contains(&i);
        for (pi, p) in self.processes.iter().enumerate() {
            if !relevant(pi) {
                continue;
            }
            for e in &p.events {
                let map = if e.scope == Scope::Local {
                    &mut local
                } else {
                    &mut nonlocal
                };
                map.entry(e.name.as_str()).or_insert((pi, e));
            }
        }
        for (pi, p) in self.processes.iter().enumerate() {
            if !relevant(pi) {
                continue;
            }
            for e in &p.events {
                if let Some(&(qi, other)) = nonlocal.get(e.name.as_str()) {
                    if qi == pi {
                        continue;
                    }
                    let q = &self.processes[qi];
                    if e.scope == Scope::Local || e.scope != other.scope {
                        if e.scope != Scope::Local && (qi > pi) {
                            continue; // reported from the other side
                        }
                        diags.push(
                            Diagnostic::error(
                                codes::SCOPE_MISMATCH,
                                format!(
                                    "event `{}` is {} in `{}` but {} in `{}`",
                                    e.name,
                                    other.scope.as_str(),
                                    q.name,
                                    e.scope.as_str(),
                                    p.name
                                ),
                            )
                            .with_label(p.file, e.span, format!("{} here", e.scope.as_str()))
                            .with_secondary(
                                q.file,
                                other.span,
                                format!("{} here", other.scope.as_str()),
                            )
                            .with_help(format!(
                                "declare it `{} {};` in `{}` too, or rename one of them",
                                if other.scope == Scope::Global {
                                    "global"
                                } else {
                                    "shared"
                                },
                                e.name,
                                p.name
                            )),
                        );
                    } else if e.controllable != other.controllable && qi < pi {
                        diags.push(
                            Diagnostic::error(
                                codes::CONTROLLABILITY_MISMATCH,
                                format!("shared event `{}` is controllable in one process and not the other", e.name),
                            )
                            .with_label(
                                p.file,
                                e.span,
                                if e.controllable { "controllable here" } else { "uncontrollable here" },
                            )
                            .with_secondary(
                                q.file,
                                other.span,
                                if other.controllable { "controllable here" } else { "uncontrollable here" },
                            )
                            .with_help("a shared event has one issuer: declare it `controllable` or `uncontrollable` in both"),
                        );
                    }
                }
            }
            let _ = &local;
        }
    }
}

struct Builder {
    sources: SourceMap,
    parsed: Vec<Parsed>,
    diags: Vec<Diagnostic>,
    files: Vec<PathBuf>,
}

impl Builder {
    fn add_text(&mut self, name: &str, text: String) -> FileId {
        let id = self.sources.add(name, text);
        let p = parser::parse(self.sources.file(id).text(), id);
        self.diags.extend(p.diagnostics.iter().cloned());
        self.parsed.push(p);
        self.files.push(PathBuf::from(name));
        id
    }

    fn add_bytes(&mut self, name: &str, bytes: &[u8]) -> FileId {
        let next = FileId(self.sources.len() as u32);
        match lexer::decode(bytes, next) {
            Ok(text) => self.add_text(name, text.to_owned()),
            Err(d) => {
                let id = self
                    .sources
                    .add(name, String::from_utf8_lossy(bytes).into_owned());
                self.diags.push(d);
                self.parsed.push(Parsed {
                    module: ast::Module {
                        file: id,
                        items: Vec::new(),
                    },
                    ..Default::default()
                });
                self.files.push(PathBuf::from(name));
                id
            }
        }
    }

    fn load_imports(&mut self, root: FileId, loader: &mut dyn Loader) {
        let mut queue = vec![root];
        let mut seen: HashSet<PathBuf> = HashSet::new();
        seen.insert(normalise(&self.files[root.0 as usize]));
        while let Some(f) = queue.pop() {
            let base = self.files[f.0 as usize]
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default();
            let imports: Vec<ast::Import> = self.parsed[f.0 as usize]
                .module
                .items
                .iter()
                .filter_map(|i| {
                    if let Item::Import(im) = i {
                        Some(im.clone())
                    } else {
                        None
                    }
                })
                .collect();
            let mut here: HashSet<PathBuf> = HashSet::new();
            for im in imports {
                let path = base.join(&im.path);
                let key = normalise(&path);
                if !here.insert(key.clone()) {
                    self.diags.push(
                        Diagnostic::warning(
                            codes::DUPLICATE_IMPORT,
                            format!("`{}` is imported twice", im.path),
                        )
                        .with_label(f, im.path_span, "imported again here")
                        .with_help("remove this import"),
                    );
                    continue;
                }
                if !seen.insert(key) {
                    continue;
                }
                match loader.load(&path) {
                    Ok(bytes) => {
                        let id = self.add_bytes(&path.to_string_lossy(), &bytes);
                        queue.push(id);
                    }
                    Err(e) => self.diags.push(
                        Diagnostic::error(
                            codes::IMPORT,
                            format!("cannot import `{}`: {e}", im.path),
                        )
                        .with_label(f, im.path_span, format!("looked for `{}`", path.display()))
                        .with_help("import paths are relative to the importing file"),
                    ),
                }
            }
        }
    }
}

fn normalise(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| {
        let mut out = PathBuf::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir => {
                    out.pop();
                }
                c => out.push(c),
            }
        }
        out
    })
}

mod process;
mod properties;
mod tasks;

use process::build_process;
pub(crate) use tasks::edit_distance;
use tasks::Walker;

//! Bindings of the TDL front end: programs, diagnostics, compilation, trees, formatting.
//!
//! Diagnostics cross the boundary as JSON (the front end's own rendering) plus the
//! rustc-like text, so Python never re-implements either.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use tdlkit_automata::StateId;
use tdlkit_lang::{
    render_all, render_json, CompileOptions, Compiled, Diagnostic, Program, RenderOptions,
    SourceMap, TreeFormat,
};

use crate::PyAutomaton;

/// A loaded and checked TDL program.
#[pyclass(module = "tdlkit._core", name = "Program", frozen)]
pub struct PyProgram {
    inner: Program,
}

impl PyProgram {
    pub(crate) fn inner(&self) -> &Program {
        &self.inner
    }
}

#[pymethods]
impl PyProgram {
    /// Loads a file and its imports (errors become diagnostics, never exceptions).
    #[staticmethod]
    fn load(py: Python<'_>, path: &str) -> Self {
        let path = path.to_owned();
        PyProgram {
            inner: py.allow_threads(move || Program::load(path)),
        }
    }

    /// Parses source bytes named `path` (imports resolve relative to it).
    #[staticmethod]
    fn from_bytes(py: Python<'_>, source: Vec<u8>, path: &str) -> Self {
        let path = path.to_owned();
        PyProgram {
            inner: py.allow_threads(move || {
                Program::from_bytes_with(&source, &path, &mut tdlkit_lang::FsLoader)
            }),
        }
    }

    /// `(name, text)` of every file of the program: the prelude, the root file, its
    /// imports (what a run's provenance hashes).
    fn sources(&self) -> Vec<(String, String)> {
        let map = self.inner.sources();
        (0..map.len() as u32)
            .map(|i| {
                let f = map.file(tdlkit_lang::FileId(i));
                (f.name().to_owned(), f.text().to_owned())
            })
            .collect()
    }

    fn has_errors(&self) -> bool {
        self.inner.has_errors()
    }

    fn diagnostics_json(&self) -> String {
        self.inner.diagnostics_json()
    }

    #[pyo3(signature = (color=false))]
    fn render_diagnostics(&self, color: bool) -> String {
        self.inner.render_diagnostics(RenderOptions { color })
    }

    /// Raises the matching error if the program has errors.
    pub(crate) fn raise_for_errors(&self, py: Python<'_>) -> PyResult<()> {
        if self.inner.has_errors() {
            let errors: Vec<Diagnostic> = self
                .inner
                .diagnostics()
                .iter()
                .filter(|d| d.is_error())
                .cloned()
                .collect();
            return Err(crate::errors::diagnostics(
                py,
                &errors,
                self.inner.sources(),
            ));
        }
        Ok(())
    }

    /// `(name, params)` of every task of the root file and its imports.
    fn tasks(&self) -> Vec<(String, Vec<String>)> {
        self.inner
            .tasks()
            .iter()
            .map(|t| (t.name.clone(), t.params.clone()))
            .collect()
    }

    /// `(name, params)` of the task called `name`, or of the root file's only task: the
    /// front end's rule (`Program::select_task`), so Python never picks a task itself.
    #[pyo3(signature = (name=None))]
    fn select_task(&self, py: Python<'_>, name: Option<String>) -> PyResult<(String, Vec<String>)> {
        self.inner
            .select_task(name.as_deref())
            .map(|t| (t.name.clone(), t.params.clone()))
            .map_err(|d| crate::errors::diagnostics(py, &[d], self.inner.sources()))
    }

    /// `(name, from_prelude, params)` of every process in scope.
    fn processes(&self) -> Vec<(String, bool, Vec<String>)> {
        self.inner
            .processes()
            .iter()
            .map(|p| {
                (
                    p.name.clone(),
                    p.from_prelude,
                    p.params.iter().map(|q| q.name.clone()).collect(),
                )
            })
            .collect()
    }

    /// Compiles a task into its supervisor.
    #[pyo3(signature = (task=None, copies=3, minimize=false, agent=None, max_states=None))]
    fn compile(
        &self,
        py: Python<'_>,
        task: Option<String>,
        copies: u32,
        minimize: bool,
        agent: Option<String>,
        max_states: Option<usize>,
    ) -> PyResult<PyCompiled> {
        self.raise_for_errors(py)?;
        let mut opts = CompileOptions {
            copies,
            minimize,
            ..CompileOptions::default()
        };
        if let Some(a) = agent {
            opts.default_agent = a;
        }
        if let Some(m) = max_states {
            opts.max_states = m;
        }
        let result = py.allow_threads(|| self.inner.compile(task.as_deref(), &opts));
        match result {
            Ok(c) => Ok(PyCompiled::new(c, self.inner.sources())),
            Err(diags) => Err(crate::errors::diagnostics(py, &diags, self.inner.sources())),
        }
    }

    /// The parse tree of a task (the paper's Figure 6), as text or DOT.
    #[pyo3(signature = (task=None, format="text"))]
    fn tree(&self, py: Python<'_>, task: Option<String>, format: &str) -> PyResult<String> {
        self.raise_for_errors(py)?;
        let f = match format {
            "dot" => TreeFormat::Dot,
            "json" => TreeFormat::Json,
            _ => TreeFormat::Text,
        };
        self.inner
            .tree(task.as_deref(), f)
            .map_err(|d| crate::errors::diagnostics(py, &[d], self.inner.sources()))
    }
}

/// A compiled task: the supervisor plus, per state, the live instances and their spans.
#[pyclass(module = "tdlkit._core", name = "Compiled", frozen)]
pub struct PyCompiled {
    inner: Compiled,
    /// `(file, line, col)` of each instance's leaf.
    locations: Vec<(String, usize, usize)>,
}

impl PyCompiled {
    pub(crate) fn inner(&self) -> &Compiled {
        &self.inner
    }

    fn new(inner: Compiled, map: &SourceMap) -> Self {
        let locations = inner
            .instances
            .iter()
            .map(|i| {
                let f = map.file(i.file);
                let (line, col) = f.line_col(i.span.start);
                (f.name().to_owned(), line, col)
            })
            .collect();
        PyCompiled { inner, locations }
    }
}

#[pymethods]
impl PyCompiled {
    #[getter]
    fn task(&self) -> String {
        self.inner.task.clone()
    }

    #[getter]
    fn automaton(&self) -> PyAutomaton {
        PyAutomaton::wrap(self.inner.automaton.clone())
    }

    /// Instances as dicts: name, process, agent, copy, args, binds, states, file, line, col.
    fn instances<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .instances
            .iter()
            .zip(&self.locations)
            .map(|(i, (file, line, col))| {
                let d = PyDict::new(py);
                d.set_item("name", &i.name)?;
                d.set_item("process", &i.process)?;
                d.set_item("agent", &i.agent)?;
                d.set_item("copy", i.copy())?;
                d.set_item("slots", &i.slots)?;
                d.set_item(
                    "args",
                    i.args.iter().map(|a| a.to_source()).collect::<Vec<_>>(),
                )?;
                d.set_item("binds", &i.binds)?;
                d.set_item("states", &i.states)?;
                d.set_item("file", file)?;
                d.set_item("line", line)?;
                d.set_item("col", col)?;
                Ok(d)
            })
            .collect()
    }

    /// `(instance index, local state name)` of the instances live in `state`, or None
    /// without provenance (after minimisation).
    fn active(&self, state: u32) -> Option<Vec<(u32, String)>> {
        if state as usize >= self.inner.automaton.num_states() {
            return None;
        }
        self.inner.active(StateId(state)).map(|xs| {
            xs.iter()
                .map(|a| {
                    (
                        a.instance,
                        self.inner.instances[a.instance as usize].states[a.state as usize].clone(),
                    )
                })
                .collect()
        })
    }

    fn has_provenance(&self) -> bool {
        self.inner.has_provenance()
    }

    /// The listing of `tdl compile --format text`: the supervisor's states, each described
    /// by its live instances, and their moves (`tdlkit_automata::io::to_text`).
    fn listing(&self, py: Python<'_>) -> String {
        let c = &self.inner;
        py.allow_threads(|| {
            tdlkit_automata::io::to_text(&c.automaton, &format!("task {}", c.task), |s| {
                c.describe_state(s)
            })
        })
    }

    fn describe_state(&self, state: u32) -> String {
        if state as usize >= self.inner.automaton.num_states() {
            return format!("s{state}");
        }
        self.inner.describe_state(StateId(state))
    }
}

/// Formats source bytes: `(text or None, diagnostics JSON, rendered diagnostics)`.
#[pyfunction]
pub(crate) fn format_source(
    py: Python<'_>,
    source: Vec<u8>,
    path: &str,
) -> (Option<String>, String, String) {
    let f = py.allow_threads(|| tdlkit_lang::format_source(&source, path));
    let json = render_json(&f.diagnostics, &f.sources);
    let text = render_all(&f.diagnostics, &f.sources, RenderOptions { color: false });
    (f.text, json, text)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProgram>()?;
    m.add_class::<PyCompiled>()?;
    m.add_function(wrap_pyfunction!(format_source, m)?)?;
    Ok(())
}

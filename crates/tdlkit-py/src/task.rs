//! The compiled task across the binding: compiled from a program, written to and read from
//! its JSON form (`tdl compile --format ir`), and run without its source (`tdl run
//! task.json`).

use pyo3::prelude::*;
use tdlkit_lang::{CompileOptions, CompiledTask, Form};

use crate::lang::PyProgram;

/// A compiled task (either form), the one value the executor consumes.
#[pyclass(module = "tdlkit._core", name = "CompiledTask", frozen)]
pub(crate) struct PyCompiledTask {
    inner: CompiledTask,
}

impl PyCompiledTask {
    pub(crate) fn inner(&self) -> &CompiledTask {
        &self.inner
    }
}

#[pymethods]
impl PyCompiledTask {
    /// Compiles `task` of `program` (`hybrid`: the hybrid form; `max_copies`: hybrid with
    /// that many slots per `::`).
    #[staticmethod]
    #[pyo3(signature = (program, task=None, copies=3, hybrid=false))]
    fn compile(
        py: Python<'_>,
        program: &PyProgram,
        task: Option<String>,
        copies: u32,
        hybrid: bool,
    ) -> PyResult<Self> {
        let prog = program.inner();
        let opts = CompileOptions {
            copies,
            ..CompileOptions::default()
        };
        let form = if hybrid { Form::Hybrid } else { Form::Auto };
        py.allow_threads(|| prog.compile_task(task.as_deref(), &opts, form))
            .map(|inner| PyCompiledTask { inner })
            .map_err(|d| crate::errors::diagnostics(py, &d, prog.sources()))
    }

    /// Reads the JSON form; a defect raises `RunError` naming the file and the field.
    #[staticmethod]
    #[pyo3(signature = (text, path=None))]
    fn from_json(py: Python<'_>, text: &str, path: Option<String>) -> PyResult<Self> {
        match py.allow_threads(|| tdlkit_ir::from_json(text)) {
            Ok(inner) => Ok(PyCompiledTask { inner }),
            Err(e) => Err(crate::errors::compiled_task(py, &e, path.as_deref())),
        }
    }

    /// The JSON form.
    fn to_json(&self, py: Python<'_>) -> String {
        py.allow_threads(|| self.inner.to_json())
    }

    /// The task's name.
    #[getter]
    fn task(&self) -> String {
        self.inner.task().to_owned()
    }

    /// Whether it is in hybrid form.
    #[getter]
    fn is_hybrid(&self) -> bool {
        self.inner.is_hybrid()
    }

    /// The source files its instances point into.
    fn files(&self) -> Vec<String> {
        self.inner.files().to_vec()
    }

    fn __repr__(&self) -> String {
        format!(
            "CompiledTask({:?}, {}, {} instances)",
            self.inner.task(),
            if self.inner.is_hybrid() {
                "hybrid"
            } else {
                "monolithic"
            },
            self.inner.instances().len()
        )
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCompiledTask>()
}

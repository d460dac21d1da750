//! Bindings of `tdl verify` and `tdl synth`: each returns `(json, rendered text, has_errors)`
//! so Python prints or parses without re-implementing either.

use pyo3::prelude::*;

use tdlkit_verify::{synth, verify, Method, VerifyOptions};

use crate::lang::{diagnostics_error, PyProgram};

/// `(report JSON, rendered findings, has errors)` of verifying a task.
#[pyfunction]
#[pyo3(signature = (program, task=None, copies=3, strict=false, color=false, method="auto"))]
pub(crate) fn verify_task(
    py: Python<'_>,
    program: &PyProgram,
    task: Option<String>,
    copies: u32,
    strict: bool,
    color: bool,
    method: &str,
) -> PyResult<(String, String, bool)> {
    let prog = program.inner();
    program.raise_for_errors(py)?;
    let method = Method::parse(method).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "unknown method `{method}`: expected auto, monolithic or compositional"
        ))
    })?;
    let opts = VerifyOptions {
        copies,
        strict,
        method,
        ..VerifyOptions::default()
    };
    let report = py
        .allow_threads(|| verify(prog, task.as_deref(), &opts))
        .map_err(|d| diagnostics_error(py, &d, prog.sources()))?;
    Ok((
        report.to_json(),
        report.render(prog.sources(), color),
        report.has_errors(strict),
    ))
}

/// `(report JSON, rendered report, supervisor JSON, supervisor DOT, empty, plant JSON,
/// spec JSON)` of synthesis (plant and spec let tests compare with libFAUDES; the spec JSON
/// is empty for a modular set, which never builds the specifications' product). `method`:
/// `auto` (monolithic, modular beyond the state limit), `monolithic` or `modular`.
#[pyfunction]
#[pyo3(signature = (program, task, specs, copies=3, color=false, method="auto"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn synth_task(
    py: Python<'_>,
    program: &PyProgram,
    task: Option<String>,
    specs: Vec<String>,
    copies: u32,
    color: bool,
    method: &str,
) -> PyResult<(String, String, String, String, bool, String, String)> {
    let prog = program.inner();
    program.raise_for_errors(py)?;
    let method = match method {
        "auto" => Method::Auto,
        "monolithic" => Method::Monolithic,
        "modular" => Method::Compositional,
        _ => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "unknown synthesis method `{method}`: expected auto, monolithic or modular"
            )))
        }
    };
    let opts = VerifyOptions {
        copies,
        method,
        ..VerifyOptions::default()
    };
    let names: Vec<&str> = specs.iter().map(String::as_str).collect();
    let report = py
        .allow_threads(|| synth(prog, task.as_deref(), &names, &opts))
        .map_err(|d| diagnostics_error(py, &d, prog.sources()))?;
    Ok((
        report.to_json(),
        report.render(prog.sources(), color),
        report.supervisor_json(),
        report.supervisor_dot(),
        report.has_errors(false),
        tdlkit_automata::io::to_json(report.plant()),
        report
            .spec()
            .map_or_else(String::new, tdlkit_automata::io::to_json),
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(verify_task, m)?)?;
    m.add_function(wrap_pyfunction!(synth_task, m)?)?;
    Ok(())
}

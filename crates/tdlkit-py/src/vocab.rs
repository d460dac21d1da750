//! The behaviour vocabulary and the platforms, for Python: `behaviours()` (the registry of
//! `tdlkit_ir::vocabulary`, as typed objects), `failure_causes()`, `platforms()`,
//! `behaviour_requirements()`, and the capability check `check_platform()` (diagnostic
//! `P0001`, computed by `tdlkit_lang::capability` and rendered like every other diagnostic).
//!
//! Nothing here decides anything: it converts the Rust tables and findings.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use tdlkit_ir::vocabulary::{self, Capability, Cause, BEHAVIOURS};
use tdlkit_lang::capability::{check_platform as check, PlatformCaps};
use tdlkit_lang::diag::{render_all, render_json, Diagnostic, RenderOptions};
use tdlkit_sim::{platform, PLATFORM_NAMES};

use crate::lang::PyProgram;

/// One parameter of a behaviour.
#[pyclass(module = "tdlkit._core", name = "BehaviourParam", frozen, get_all)]
#[derive(Clone)]
pub struct PyParam {
    name: String,
    r#type: String,
    default: Option<String>,
    variadic: bool,
}

/// One event of a behaviour.
#[pyclass(module = "tdlkit._core", name = "BehaviourEvent", frozen, get_all)]
#[derive(Clone)]
pub struct PyEvent {
    name: String,
    controllable: bool,
    shared: bool,
}

/// A failure cause a behaviour reports, with its failure event.
#[pyclass(module = "tdlkit._core", name = "BehaviourFailure", frozen, get_all)]
#[derive(Clone)]
pub struct PyFailure {
    event: String,
    cause: String,
}

/// One built-in behaviour of the vocabulary.
#[pyclass(module = "tdlkit._core", name = "BehaviourSpec", frozen, get_all)]
#[derive(Clone)]
pub struct PySpec {
    name: String,
    in_prelude: bool,
    params: Vec<PyParam>,
    events: Vec<PyEvent>,
    needs: Vec<String>,
    failures: Vec<PyFailure>,
}

#[pymethods]
impl PySpec {
    fn __repr__(&self) -> String {
        format!("BehaviourSpec({})", self.name)
    }
}

fn names(caps: &[Capability]) -> Vec<String> {
    caps.iter().map(|c| c.name().to_owned()).collect()
}

/// The built-in behaviours, in the vocabulary's order.
#[pyfunction]
fn behaviours() -> Vec<PySpec> {
    BEHAVIOURS
        .iter()
        .map(|b| PySpec {
            name: b.name.to_owned(),
            in_prelude: b.in_prelude,
            params: b
                .params
                .iter()
                .map(|p| PyParam {
                    name: p.name.to_owned(),
                    r#type: p.ty.name().to_owned(),
                    default: p.default.map(str::to_owned),
                    variadic: p.variadic,
                })
                .collect(),
            events: b
                .events
                .iter()
                .map(|e| PyEvent {
                    name: e.name.to_owned(),
                    controllable: e.controllable,
                    shared: e.shared,
                })
                .collect(),
            needs: names(b.needs),
            failures: b
                .failures
                .iter()
                .map(|f| PyFailure {
                    event: f.event.to_owned(),
                    cause: f.cause.code().to_owned(),
                })
                .collect(),
        })
        .collect()
}

/// Every failure-cause code, in the vocabulary's order.
#[pyfunction]
fn failure_causes() -> Vec<&'static str> {
    Cause::ALL.iter().map(|c| c.code()).collect()
}

/// `(name, description, capabilities)` of every built-in platform.
#[pyfunction]
fn platforms() -> Vec<(String, String, Vec<String>)> {
    PLATFORM_NAMES
        .iter()
        .filter_map(|n| platform(n).ok())
        .map(|p| {
            (
                p.name.clone(),
                p.description.clone(),
                names(&p.capabilities()),
            )
        })
        .collect()
}

/// The capabilities a built-in behaviour needs (`door_detector`).
#[pyfunction]
fn behaviour_requirements(process: &str) -> Vec<String> {
    names(vocabulary::requirements(process))
}

/// The findings of the capability check, rendered like a program's diagnostics.
#[pyclass(module = "tdlkit._core", name = "PlatformCheck", frozen)]
pub struct PyPlatformCheck {
    diagnostics: Vec<Diagnostic>,
    map: tdlkit_lang::SourceMap,
}

impl PyPlatformCheck {
    /// The findings of a check over the program whose sources are `map`.
    pub(crate) fn new(diagnostics: Vec<Diagnostic>, map: tdlkit_lang::SourceMap) -> Self {
        Self { diagnostics, map }
    }
}

#[pymethods]
impl PyPlatformCheck {
    /// The findings as JSON, in the shape of `Program.diagnostics_json`.
    fn diagnostics_json(&self) -> String {
        render_json(&self.diagnostics, &self.map)
    }

    /// The findings rendered like rustc (empty when there are none).
    #[pyo3(signature = (color=false))]
    fn render(&self, color: bool) -> String {
        render_all(&self.diagnostics, &self.map, RenderOptions { color })
    }

    /// How many findings (each an error).
    fn __len__(&self) -> usize {
        self.diagnostics.len()
    }
}

/// `P0001` for every leaf of `program` whose behaviour needs a capability that the built-in
/// platform `platform` lacks; the help line names the platforms that have it.
#[pyfunction]
fn check_platform(program: &PyProgram, platform_name: &str) -> PyResult<PyPlatformCheck> {
    let target = platform(platform_name).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let all: Vec<(String, Vec<Capability>)> = PLATFORM_NAMES
        .iter()
        .filter_map(|n| platform(n).ok())
        .map(|p| (p.name.clone(), p.capabilities()))
        .collect();
    let others: Vec<PlatformCaps<'_>> = all
        .iter()
        .map(|(n, c)| PlatformCaps {
            name: n,
            capabilities: c,
        })
        .collect();
    let have = target.capabilities();
    let prog = program.inner();
    let diagnostics = check(
        prog,
        PlatformCaps {
            name: &target.name,
            capabilities: &have,
        },
        &others,
    );
    Ok(PyPlatformCheck {
        diagnostics,
        map: prog.sources().clone(),
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySpec>()?;
    m.add_class::<PyParam>()?;
    m.add_class::<PyEvent>()?;
    m.add_class::<PyFailure>()?;
    m.add_class::<PyPlatformCheck>()?;
    m.add_function(wrap_pyfunction!(behaviours, m)?)?;
    m.add_function(wrap_pyfunction!(failure_causes, m)?)?;
    m.add_function(wrap_pyfunction!(platforms, m)?)?;
    m.add_function(wrap_pyfunction!(behaviour_requirements, m)?)?;
    m.add_function(wrap_pyfunction!(check_platform, m)?)?;
    Ok(())
}

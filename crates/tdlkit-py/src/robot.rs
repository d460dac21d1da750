//! The robot description's view of the built-in platforms, for Python (`tdl robot describe`,
//! `tdl check --robot`): `platform_description()` gives the values a robot description file
//! holds (footprint, drive limits, sonar poses and cone, capabilities) straight from
//! `tdlkit_sim::platform`, and `check_capabilities()` runs the capability check
//! (`tdlkit_lang::capability`, diagnostic `P0001`) for a robot given by name and capability
//! list, as a description file gives them.
//!
//! Nothing here decides anything: the platform data and the check are Rust's.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use tdlkit_ir::vocabulary::Capability;
use tdlkit_lang::capability::{check_platform as check, PlatformCaps};
use tdlkit_sim::{platform, PLATFORM_NAMES};

use crate::lang::PyProgram;
use crate::vocab::PyPlatformCheck;

/// A built-in platform as a robot description holds it.
#[pyclass(module = "tdlkit._core", name = "PlatformDescription", frozen, get_all)]
pub struct PyPlatformDescription {
    name: String,
    description: String,
    /// Footprint radius, m.
    radius: f64,
    /// Largest forward speed, m/s.
    max_speed: f64,
    /// Largest turn rate, rad/s.
    max_turn: f64,
    /// Sonar transducer poses `(x, y, yaw)` in the robot frame (m, m, rad).
    sonars: Vec<(f64, f64, f64)>,
    /// Half of a sonar cone, rad (0 without sonars).
    sonar_half_width: f64,
    /// Shortest and farthest sonar range, m (0 without sonars).
    sonar_min_range: f64,
    sonar_max_range: f64,
    /// The capabilities, sorted, by vocabulary name.
    capabilities: Vec<String>,
}

/// The built-in platform `name` as a robot description holds it.
#[pyfunction]
fn platform_description(name: &str) -> PyResult<PyPlatformDescription> {
    let p = platform(name).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let sonar = p.sonar.as_ref();
    Ok(PyPlatformDescription {
        name: p.name.clone(),
        description: p.description.clone(),
        radius: p.drive.radius,
        max_speed: p.drive.max_speed,
        max_turn: p.drive.max_turn_rate,
        sonars: sonar
            .map(|s| {
                s.transducers
                    .iter()
                    .map(|t| (t.pose.x, t.pose.y, t.pose.theta))
                    .collect()
            })
            .unwrap_or_default(),
        sonar_half_width: sonar.map_or(0.0, |s| s.half_width),
        sonar_min_range: sonar.map_or(0.0, |s| s.min_range),
        sonar_max_range: sonar.map_or(0.0, |s| s.max_range),
        capabilities: p
            .capabilities()
            .iter()
            .map(|c| c.name().to_string())
            .collect(),
    })
}

/// `P0001` for every leaf of `program` whose behaviour needs a capability that the robot
/// `robot_name`, with `capabilities` (vocabulary names), lacks; the help line names the
/// built-in platforms that have it. An unknown capability name is a `ValueError`.
#[pyfunction]
fn check_capabilities(
    program: &PyProgram,
    robot_name: &str,
    capabilities: Vec<String>,
) -> PyResult<PyPlatformCheck> {
    let have: Vec<Capability> = capabilities
        .iter()
        .map(|n| {
            Capability::from_name(n)
                .ok_or_else(|| PyValueError::new_err(format!("unknown capability `{n}`")))
        })
        .collect::<PyResult<_>>()?;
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
    let prog = program.inner();
    let diagnostics = check(
        prog,
        PlatformCaps {
            name: robot_name,
            capabilities: &have,
        },
        &others,
    );
    Ok(PyPlatformCheck::new(diagnostics, prog.sources().clone()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlatformDescription>()?;
    m.add_function(wrap_pyfunction!(platform_description, m)?)?;
    m.add_function(wrap_pyfunction!(check_capabilities, m)?)?;
    Ok(())
}

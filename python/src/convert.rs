//! What every binding shares: the airframe of an `airframe=` path, a scenario by name, file or
//! text, the flight's samples as numpy arrays, and plain data as Python objects.

use braver_dynamics::{Aircraft, Airframe, AirframeError};
use braver_sim::scenario::Scenario;
use numpy::PyArray1;
use pyo3::exceptions::{PyIOError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The airframe of an `airframe=` (or `Aircraft(path)`) argument: the file's, or the embedded
/// Braver's without one. A file that cannot be read is an OSError, a bad one a ValueError
/// naming its file, line and field. A FIFO is waited for with Ctrl-C let through.
pub fn aircraft_arg(py: Python<'_>, path: Option<&std::path::Path>) -> PyResult<Aircraft> {
    let airframe = match path {
        Some(p) => crate::files::read_text(py, p)?
            .and_then(|text| Airframe::from_toml_str(&text, p))
            .map_err(|e| match e {
                AirframeError::Io { .. } => PyIOError::new_err(format!("airframe: {e}")),
                _ => PyValueError::new_err(format!("airframe: {e}")),
            })?,
        None => Airframe::default(),
    };
    Ok(Aircraft::new(airframe))
}

/// The scenario of a built-in name, a file, or (with `is_toml`) TOML text.
pub fn load_scenario(scenario: &str, is_toml: bool) -> PyResult<Scenario> {
    if is_toml {
        Scenario::from_toml_str(scenario, std::path::Path::new("<scenario text>"))
    } else {
        Scenario::load(scenario)
    }
    .map_err(|e| PyValueError::new_err(format!("scenario: {e}")))
}

/// A Rust value as the Python value of its JSON (dicts, lists, numbers, str, bool, None).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The samples as a dict of numpy arrays, one column per quantity (`simulate`, `Simulator.run`).
pub fn samples_dict<'py>(
    py: Python<'py>,
    s: &[braver_sim::Sample],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (name, get) in braver_sim::SAMPLE_COLUMNS {
        let values: Vec<f64> = s.iter().map(get).collect();
        out.set_item(name, PyArray1::from_vec(py, values))?;
    }
    Ok(out)
}

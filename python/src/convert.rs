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
/// naming its file, line and field.
pub fn aircraft_arg(path: Option<&std::path::Path>) -> PyResult<Aircraft> {
    let airframe = match path {
        Some(p) => Airframe::from_file(p).map_err(|e| match e {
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
    let column = |f: &dyn Fn(&braver_sim::Sample) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    let columns: [(&str, Vec<f64>); 28] = [
        ("t_s", column(&|x| x.t_s)),
        ("north_m", column(&|x| x.pos_ned_m[0])),
        ("east_m", column(&|x| x.pos_ned_m[1])),
        ("down_m", column(&|x| x.pos_ned_m[2])),
        ("yaw_rad", column(&|x| x.euler_rad[0])),
        ("pitch_rad", column(&|x| x.euler_rad[1])),
        ("roll_rad", column(&|x| x.euler_rad[2])),
        ("p_radps", column(&|x| x.omega_body_radps[0])),
        ("q_radps", column(&|x| x.omega_body_radps[1])),
        ("r_radps", column(&|x| x.omega_body_radps[2])),
        ("airspeed_mps", column(&|x| x.airspeed_mps)),
        ("alpha_rad", column(&|x| x.alpha_rad)),
        ("beta_rad", column(&|x| x.beta_rad)),
        ("aileron_rad", column(&|x| x.surfaces_rad[0])),
        ("elevator_rad", column(&|x| x.surfaces_rad[1])),
        ("rudder_rad", column(&|x| x.surfaces_rad[2])),
        ("throttle", column(&|x| x.throttle)),
        ("thrust_n", column(&|x| x.thrust_n)),
        ("wind_n_mps", column(&|x| x.wind_ned_mps[0])),
        ("wind_e_mps", column(&|x| x.wind_ned_mps[1])),
        ("wind_d_mps", column(&|x| x.wind_ned_mps[2])),
        ("est_yaw_rad", column(&|x| x.est_euler_rad[0])),
        ("est_pitch_rad", column(&|x| x.est_euler_rad[1])),
        ("est_roll_rad", column(&|x| x.est_euler_rad[2])),
        ("est_altitude_m", column(&|x| x.est_altitude_m)),
        ("est_airspeed_mps", column(&|x| x.est_airspeed_mps)),
        ("est_wind_n_mps", column(&|x| x.est_wind_ne_mps[0])),
        ("est_wind_e_mps", column(&|x| x.est_wind_ne_mps[1])),
    ];
    for (name, values) in columns {
        out.set_item(name, PyArray1::from_vec(py, values))?;
    }
    Ok(out)
}

//! The `mission=` argument of `braver.simulate`: a mission file's path (`.plan` or
//! `QGC WPL 110`, read by braver-flight's `mission_file`), or a list of items as dicts, each
//! checked as a mission file's item is and named by its index and key (`mission[2].lat_deg`).

use braver_flight::Home;
use braver_flight::core::mission::{MAX_MISSION_ITEMS, Mission, MissionItem, NavCommand};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// The keys an item dict may have.
const KEYS: [&str; 10] = [
    "command",
    "lat_deg",
    "lon_deg",
    "north_m",
    "east_m",
    "altitude_m",
    "airspeed_mps",
    "acceptance_radius_m",
    "loiter_radius_m",
    "loiter_time_s",
];

/// The mission of a `mission=` argument about the simulator's home.
pub fn mission_arg(obj: &Bound<'_, PyAny>) -> PyResult<Mission> {
    let home = Home::default();
    if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
        let path = crate::args::path(obj, "mission")?;
        return braver_flight::host::mission_file::load(&path, &home)
            .map_err(|e| PyValueError::new_err(format!("mission: {e}")));
    }
    let list = obj.cast::<PyList>().map_err(|_| {
        PyTypeError::new_err(format!(
            "mission must be a path or a list of item dicts, got {}",
            crate::args::type_name(obj)
        ))
    })?;
    if list.len() > MAX_MISSION_ITEMS {
        return Err(PyValueError::new_err(format!(
            "mission: {} items, more than {MAX_MISSION_ITEMS}",
            list.len()
        )));
    }
    let mut mission = Mission::new();
    for (k, entry) in list.iter().enumerate() {
        let item = item_of(&entry, k, &home)?;
        mission
            .push(item)
            .map_err(|e| PyValueError::new_err(format!("mission[{k}]: {e}")))?;
    }
    Ok(mission)
}

fn item_of(entry: &Bound<'_, PyAny>, k: usize, home: &Home) -> PyResult<MissionItem> {
    let d = entry.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "mission[{k}] must be a dict, got {}",
            crate::args::type_name(entry)
        ))
    })?;
    for key in d.keys() {
        let name: String = key.extract().unwrap_or_else(|_| format!("{key}"));
        if !KEYS.contains(&name.as_str()) {
            return Err(PyValueError::new_err(format!(
                "mission[{k}].{name}: unknown key (known: {})",
                KEYS.join(", ")
            )));
        }
    }
    let number = |key: &str| -> PyResult<Option<f64>> {
        d.get_item(key)?
            .map(|v| crate::args::number(&v, &format!("mission[{k}].{key}")))
            .transpose()
    };
    let command = match d.get_item("command")? {
        None => NavCommand::Waypoint,
        Some(c) => {
            let name = crate::args::text(&c, &format!("mission[{k}].command"))?;
            match name.as_str() {
                "waypoint" => NavCommand::Waypoint,
                "loiter_unlim" => NavCommand::LoiterUnlimited,
                "loiter_time" => NavCommand::LoiterTime,
                "return_to_launch" => NavCommand::ReturnToLaunch,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "mission[{k}].command: must be waypoint, loiter_unlim, loiter_time or \
                         return_to_launch, got {other:?}"
                    )));
                }
            }
        }
    };
    let geodetic = (number("lat_deg")?, number("lon_deg")?);
    let local = (number("north_m")?, number("east_m")?);
    let (lat_deg, lon_deg) = match (geodetic, local) {
        ((Some(lat), Some(lon)), (None, None)) => (lat, lon),
        ((None, None), (Some(n), Some(e))) => {
            for (key, v) in [("north_m", n), ("east_m", e)] {
                if !(v.is_finite() && v.abs() <= 100_000.0) {
                    return Err(PyValueError::new_err(format!(
                        "mission[{k}].{key}: must be within ±100000 m, got {v}"
                    )));
                }
            }
            home.lat_lon_deg(n, e)
        }
        ((None, None), (None, None)) if command == NavCommand::ReturnToLaunch => (0.0, 0.0),
        _ => {
            return Err(PyValueError::new_err(format!(
                "mission[{k}]: give either lat_deg and lon_deg or north_m and east_m"
            )));
        }
    };
    let or = |v: Option<f64>, d: f64| v.unwrap_or(d);
    let item = MissionItem {
        command,
        lat_deg,
        lon_deg,
        altitude_m: or(number("altitude_m")?, f64::NAN),
        airspeed_mps: or(number("airspeed_mps")?, f64::NAN),
        acceptance_radius_m: or(number("acceptance_radius_m")?, 0.0),
        loiter_radius_m: or(number("loiter_radius_m")?, 0.0),
        loiter_time_s: or(number("loiter_time_s")?, 0.0),
    };
    item.check()
        .map_err(|e| PyValueError::new_err(format!("mission[{k}].{}", key_of(&e))))?;
    Ok(item)
}

/// Turns the core's `"latitude: must ..."` into `"lat_deg: must ..."`.
fn key_of(message: &str) -> String {
    let (field, what) = message.split_once(": ").unwrap_or(("item", message));
    let key = match field {
        "latitude" => "lat_deg",
        "longitude" => "lon_deg",
        "altitude" => "altitude_m",
        "airspeed" => "airspeed_mps",
        "acceptance radius" => "acceptance_radius_m",
        "loiter radius" => "loiter_radius_m",
        "loiter time" => "loiter_time_s",
        f => f,
    };
    format!("{key}: {what}")
}

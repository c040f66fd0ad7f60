//! The flight that `simulate` and `Simulator` share: a scenario (a built-in name, a file, or
//! the default one) with the keyword options applied onto it, through the one table of options
//! that `braver sim`'s flags use too ([`OVERRIDES`]). The one place Python's flight keywords
//! become a [`SimConfig`].

use braver_flight::core::estimator::EstimatorConfig;
use braver_flight::core::mission::Mission;
use braver_flight::host::config::GainsConfig;
use braver_sim::SimConfig;
use braver_sim::scenario::Scenario;
use braver_sim::scenario::overrides::{Kind, OVERRIDES, Value, by_keyword, name_violation};
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyString};

/// A dict of one of the configuration's tables (`[gains]`, `[estimator]`) by the table's own
/// names and units, as the TOML files write it: each entry is read alone first so that a wrong
/// name or type is named by its key (`gains.roll_ks1: ...`).
fn table_arg<T: serde::de::DeserializeOwned>(table: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{table} must be a dict of the [{table}] table's names, got {}",
            obj.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    })?;
    let mut entries = serde_json::Map::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .cast::<PyString>()
            .map_err(|_| PyTypeError::new_err(format!("{table}: the names must be str")))?
            .to_string();
        let field = format!("{table}.{key}");
        let value = if value.is_instance_of::<PyBool>() {
            serde_json::Value::Bool(value.extract()?)
        } else if let Ok(text) = value.cast::<PyString>() {
            serde_json::Value::String(text.to_string())
        } else if let Ok(x) = value.extract::<f64>() {
            serde_json::Number::from_f64(x)
                .map(serde_json::Value::Number)
                .ok_or_else(|| PyValueError::new_err(format!("{field} must be finite, got {x}")))?
        } else {
            return Err(PyTypeError::new_err(format!(
                "{field} must be a number, a bool or a str"
            )));
        };
        let one = serde_json::Value::Object([(key.clone(), value.clone())].into_iter().collect());
        serde_json::from_value::<T>(one)
            .map_err(|e| PyValueError::new_err(format!("{field}: {e}")))?;
        entries.insert(key, value);
    }
    serde_json::from_value(serde_json::Value::Object(entries))
        .map_err(|e| PyValueError::new_err(format!("{table}: {e}")))
}

/// The `gains` keyword: the controller's gains by the `[gains]` table's names (`None`: the
/// defaults), checked as the table is.
pub fn gains_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<braver_flight::Gains> {
    let Some(obj) = obj else {
        return Ok(braver_flight::Gains::default());
    };
    table_arg::<GainsConfig>("gains", obj)?
        .gains()
        .map_err(|(field, message)| PyValueError::new_err(format!("{field}: {message}")))
}

/// The `estimator` keyword: the navigation estimator by the `[estimator]` table's names
/// (`None`: the defaults), checked as the table is.
pub fn estimator_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<EstimatorConfig> {
    let Some(obj) = obj else {
        return Ok(EstimatorConfig::default());
    };
    let config = table_arg::<EstimatorConfig>("estimator", obj)?;
    match config.first_violation() {
        Some((field, message)) => Err(PyValueError::new_err(format!("{field}: {message}"))),
        None => Ok(config),
    }
}

/// A keyword's value as the table's kind wants it, or a type error naming the keyword.
fn value_of(keyword: &str, kind: Kind, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let type_name = || obj.get_type().name().map_or("?".into(), |n| n.to_string());
    let wrong =
        |what: &str| PyTypeError::new_err(format!("{keyword} must be {what}, got {}", type_name()));
    let is_bool = obj.is_instance_of::<PyBool>();
    Ok(match kind {
        Kind::Number if !is_bool => Value::Number(obj.extract().map_err(|_| wrong("a number"))?),
        Kind::Number => return Err(wrong("a number")),
        Kind::Integer if !is_bool => {
            if !obj.is_instance_of::<PyInt>() {
                return Err(wrong("an int"));
            }
            // An int past i128 is out of range, not of the wrong type.
            let n: i128 = obj.extract().map_err(|_| {
                PyOverflowError::new_err(format!("{keyword} must be within 0..={}", u64::MAX))
            })?;
            Value::Integer(u64::try_from(n).map_err(|_| {
                PyOverflowError::new_err(format!(
                    "{keyword} must be within 0..={}, got {n}",
                    u64::MAX
                ))
            })?)
        }
        Kind::Integer => return Err(wrong("an int")),
        Kind::Switch(_) if is_bool => Value::Bool(obj.extract()?),
        Kind::Switch(_) => return Err(wrong("a bool")),
        Kind::Choice(_) => Value::Name(
            obj.cast::<PyString>()
                .map_err(|_| wrong("a str"))?
                .to_string(),
        ),
        Kind::Triple => {
            if obj.is_instance_of::<PyString>() {
                return Err(wrong("a sequence of three numbers north, east, down"));
            }
            // The length first, so that a long sequence is refused before it is copied.
            let n = obj
                .len()
                .map_err(|_| wrong("a sequence of three numbers north, east, down"))?;
            if n != 3 {
                return Err(PyValueError::new_err(format!(
                    "{keyword} must be three numbers north, east, down, got {n}"
                )));
            }
            let v: Vec<f64> = obj
                .extract()
                .map_err(|_| wrong("a sequence of three numbers north, east, down"))?;
            let [n, e, d] = v[..] else {
                return Err(PyValueError::new_err(format!(
                    "{keyword} must be three numbers north, east, down, got {}",
                    v.len()
                )));
            };
            Value::Triple([n, e, d])
        }
    })
}

/// The flight: `scenario` (a built-in name or a file; the default scenario, the main job, if
/// `None`) with each keyword of `options` that is not `None` applied (a keyword not in the
/// table is a type error, as Python's own), then the mission, the gains and the estimator.
/// Errors name the keyword, or the scenario's file, line and field.
pub fn flight(
    scenario: Option<&str>,
    options: Option<&Bound<'_, PyDict>>,
    mission: Option<Mission>,
    gains: Option<&Bound<'_, PyAny>>,
    estimator: Option<&Bound<'_, PyAny>>,
    function: &str,
) -> PyResult<SimConfig> {
    let mut s = match scenario {
        Some(name) => crate::convert::load_scenario(name, false)?,
        None => Scenario::default(),
    };
    if let Some(options) = options {
        for (key, value) in options.iter() {
            let key: String = key.extract()?;
            let Some(o) = by_keyword(&key) else {
                return Err(PyTypeError::new_err(format!(
                    "{function}() got an unexpected keyword argument '{key}' (its flight options: {})",
                    OVERRIDES.map(|o| o.keyword).join(", ")
                )));
            };
            if value.is_none() {
                continue;
            }
            o.set(&mut s, value_of(&key, o.kind, &value)?)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
    }
    if let Some(g) = gains {
        s.gains = table_arg::<GainsConfig>("gains", g)?;
    }
    if let Some(e) = estimator {
        s.estimator = estimator_arg(Some(e))?;
    }
    let mut loaded = s
        .load_files()
        .map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
    if mission.is_some() {
        s.mission.file = None;
        loaded.mission = mission;
    }
    s.config_with(loaded).map_err(|v| {
        // The gains and the estimator are keywords of their own, named by their tables' fields.
        if v.0.starts_with("gains.") || v.0.starts_with("estimator.") {
            return PyValueError::new_err(format!("{}: {}", v.0, v.1));
        }
        let named = name_violation(v);
        match (scenario, named.keyword) {
            (Some(name), "scenario") => {
                PyValueError::new_err(format!("scenario {name}: {}", named.message))
            }
            _ => PyValueError::new_err(named.to_string()),
        }
    })
}

/// flight_options() -> list of dicts (keyword, flag, field, unit, doc, default): the flight
/// options of `simulate` and `Simulator` (and `braver sim`'s flags), with the default
/// scenario's values.
#[pyfunction]
fn flight_options(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let defaults = Scenario::default();
    let out = PyList::empty(py);
    for o in &OVERRIDES {
        let d = PyDict::new(py);
        d.set_item("keyword", o.keyword)?;
        d.set_item("flag", o.flag)?;
        d.set_item("field", o.field)?;
        d.set_item("unit", o.unit)?;
        d.set_item("doc", o.doc)?;
        match o.get(&defaults) {
            Value::Number(x) => d.set_item("default", x)?,
            Value::Integer(n) => d.set_item("default", n)?,
            Value::Bool(b) => d.set_item("default", b)?,
            Value::Name(n) => d.set_item("default", n)?,
            Value::Triple(t) => d.set_item("default", t.to_vec())?,
        }
        out.append(d)?;
    }
    Ok(out)
}

/// scenario(name) -> dict: a scenario (a built-in name or a TOML file) whole, every field with
/// the defaults filled in, by the names of its TOML tables (`braver scenarios --show NAME
/// --json` prints the same).
#[pyfunction]
fn scenario<'py>(py: Python<'py>, name: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let s = crate::convert::load_scenario(&crate::args::text(name, "name")?, false)?;
    crate::convert::json_to_py(py, &s)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(flight_options, m)?)?;
    m.add_function(wrap_pyfunction!(scenario, m)?)?;
    Ok(())
}

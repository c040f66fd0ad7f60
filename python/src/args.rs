//! Python arguments as Rust values, the one place every binding converts them: a wrong type or
//! a value out of the Rust type's range is an error naming the argument and what it got
//! (`airspeed_mps must be a number, got str`, `order must be zero or more, got -1`,
//! `wind_ned_mps[2] must be a number, got NoneType`), never the bare text of a failed
//! extraction. Numbers are int, float or anything with `__float__` (numpy scalars), never
//! bool; vectors are any sequence of numbers (list, tuple, numpy array of any numeric dtype).
//! The domain of each value (a positive rate, an airspeed within the model's range) is the
//! core's to check.

use std::path::PathBuf;

pub use braver_io::args::Shown;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyByteArray, PyBytes, PyDict, PyFloat, PyMemoryView, PyString};

/// Most elements of a sequence argument: what a transfer function, a filter's input or a list
/// of airspeeds can sensibly hold, and a bound on what a generator such as `range(10**12)`
/// makes the binding copy.
pub const MAX_SEQUENCE_LEN: usize = 10_000_000;

/// The Python type name of `obj`, for error messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an unknown type".into())
}

fn wrong_type(name: &str, what: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!("{name} must be {what}, got {}", type_name(obj)))
}

/// A number: `t_final_s must be a number, got str`.
pub fn number(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() {
        return Err(wrong_type(name, "a number", obj));
    }
    obj.extract::<f64>()
        .map_err(|_| wrong_type(name, "a number", obj))
}

/// A number, or `default` when the argument is left out or None.
pub fn number_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    obj.map_or(Ok(default), |o| number(o, name))
}

/// A whole number of at most `max` (the Rust type's range): `n must be an integer, got float`,
/// `n must be zero or more, got -1`, `n must be at most 65535, got 70000`.
pub fn count(obj: &Bound<'_, PyAny>, name: &str, max: u64) -> PyResult<u64> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyFloat>() {
        return Err(wrong_type(name, "an integer", obj));
    }
    let index = obj
        .call_method0("__index__")
        .map_err(|_| wrong_type(name, "an integer", obj))?;
    if index.lt(0)? {
        return Err(PyValueError::new_err(format!(
            "{name} must be zero or more, got {index}"
        )));
    }
    match index.extract::<u64>() {
        Ok(v) if v <= max => Ok(v),
        _ => Err(PyValueError::new_err(format!(
            "{name} must be at most {max}, got {index}"
        ))),
    }
}

/// A `usize` (see [`count`]).
pub fn size(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    Ok(count(obj, name, usize::MAX as u64)? as usize)
}

/// A `usize`, or `default` when left out or None.
pub fn size_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: usize) -> PyResult<usize> {
    obj.map_or(Ok(default), |o| size(o, name))
}

/// A bool (True or False only; 1 and "yes" are refused): `compress must be a bool, got int`.
pub fn flag(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if !obj.is_instance_of::<PyBool>() {
        return Err(wrong_type(name, "a bool", obj));
    }
    obj.extract()
}

/// A bool, or `default` when left out or None.
pub fn flag_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: bool) -> PyResult<bool> {
    obj.map_or(Ok(default), |o| flag(o, name))
}

/// A str: `protocol must be a str, got int`.
pub fn text(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.cast::<PyString>()
        .map(|s| s.to_string())
        .map_err(|_| wrong_type(name, "a str", obj))
}

/// A str, or `default` when left out or None.
pub fn text_or(obj: Option<&Bound<'_, PyAny>>, name: &str, default: &str) -> PyResult<String> {
    obj.map_or(Ok(default.to_string()), |o| text(o, name))
}

/// A file path (a str or an `os.PathLike`): `log_path must be a path (str or os.PathLike),
/// got int`.
pub fn path(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PathBuf> {
    if obj.is_instance_of::<PyBytes>() {
        return Err(wrong_type(name, "a path (str or os.PathLike)", obj));
    }
    obj.extract::<PathBuf>()
        .map_err(|_| wrong_type(name, "a path (str or os.PathLike)", obj))
}

/// A path, or None when left out or None.
pub fn opt_path(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<PathBuf>> {
    obj.map(|o| path(o, name)).transpose()
}

/// Bytes (bytes, bytearray or memoryview): `data must be bytes, got str`.
pub fn bytes(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<u8>> {
    if let Ok(b) = obj.cast::<PyBytes>() {
        return Ok(b.as_bytes().to_vec());
    }
    if let Ok(b) = obj.cast::<PyByteArray>() {
        return Ok(b.to_vec());
    }
    if obj.is_instance_of::<PyMemoryView>() {
        let b = obj.py().get_type::<PyBytes>().call1((obj,))?;
        return Ok(b.cast::<PyBytes>()?.as_bytes().to_vec());
    }
    Err(wrong_type(name, "bytes", obj))
}

/// A dict: `message must be a dict, got list`.
pub fn dict<'a, 'py>(obj: &'a Bound<'py, PyAny>, name: &str) -> PyResult<&'a Bound<'py, PyDict>> {
    obj.cast::<PyDict>()
        .map_err(|_| wrong_type(name, "a dict", obj))
}

/// The length of a sequence argument (not a str or bytes), checked against
/// [`MAX_SEQUENCE_LEN`] before anything is copied.
fn sequence_len(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<usize> {
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(wrong_type(name, what, obj));
    }
    let n = obj.len().map_err(|_| wrong_type(name, what, obj))?;
    if n > MAX_SEQUENCE_LEN {
        return Err(PyValueError::new_err(format!(
            "{name} must hold at most {MAX_SEQUENCE_LEN} numbers, got {n}"
        )));
    }
    Ok(n)
}

/// The numbers of a sequence of known length, each named by its index when it is not one.
fn elements(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        return Ok(a.as_array().to_vec());
    }
    let mut out = Vec::with_capacity(n);
    for (i, item) in obj.try_iter()?.enumerate() {
        if i >= n {
            // A sequence whose iteration outruns its length.
            return Err(PyValueError::new_err(format!(
                "{name} yields more than its length of {n}"
            )));
        }
        out.push(number(&item?, &format!("{name}[{i}]"))?);
    }
    Ok(out)
}

/// A sequence of numbers of any length up to [`MAX_SEQUENCE_LEN`]: `num must be a sequence
/// of numbers, got str`, `num[1] must be a number, got str`.
pub fn numbers(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let n = sequence_len(obj, name, "a sequence of numbers")?;
    elements(obj, name, n)
}

/// Exactly `N` numbers, `what` saying which: `pos_ned_m must be three numbers north, east,
/// down, got 2`.
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<[f64; N]> {
    let n = sequence_len(obj, name, &format!("a sequence of {what}"))?;
    let v = if n == N {
        elements(obj, name, n)?
    } else {
        Vec::new()
    };
    <[f64; N]>::try_from(v)
        .map_err(|_| PyValueError::new_err(format!("{name} must be {what}, got {n}")))
}

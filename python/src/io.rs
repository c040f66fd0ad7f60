//! Bindings of braver-io: parse captured bytes, encode sensor messages and start-up commands,
//! write and read MCAP logs, decode Pitot reads.
//!
//! Messages cross as dicts with the same fields and units as the Rust types (a `"type"` key
//! names the message); values go through JSON, so no logic lives here.

use crate::control::{count_arg, number_arg, usize_arg};
use braver_io::Counters;
use braver_io::airspeed::{self, Ms4525, Ms4525Type};
use braver_io::chr6dm::{self, Chr6dm, Chr6dmConfig, Chr6dmMessage, Chr6dmParser};
use braver_io::framer::{Framer, Protocol};
use braver_io::gps::GpsParser;
use braver_io::mcap_log::{self, LogConfig, LogRecord, Logger};
use braver_io::nmea::{NmeaParser, NmeaSentence};
use braver_io::ubx::{self, UbxMessage, UbxParser};
use pyo3::exceptions::{PyIOError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::convert::json_to_py as to_py;

fn from_py<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let text: String = obj
        .py()
        .import("json")?
        .call_method1("dumps", (obj,))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("bad message: {e}")))
}

fn run<P: Protocol, const N: usize>(
    mut parser: Framer<P, N>,
    data: &[u8],
    chunk: usize,
) -> (Vec<P::Message>, Counters) {
    let mut out = Vec::new();
    let size = if chunk == 0 { data.len().max(1) } else { chunk };
    for part in data.chunks(size) {
        parser.feed(part, |m| out.push(m));
    }
    parser.finish(|m| out.push(m));
    (out, *parser.counters())
}

fn result<'py, M: serde::Serialize>(
    py: Python<'py>,
    (messages, counters): (Vec<M>, Counters),
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("messages", to_py(py, &messages)?)?;
    d.set_item("counters", to_py(py, &counters)?)?;
    Ok(d)
}

/// io_parse(data, protocol, chunk=0, accel_scale_mg=0.106812) -> {"messages": [...], "counters": {...}}
///
/// `protocol` is "ubx", "nmea", "gps" (UBX and NMEA interleaved) or "chr6dm"; `chunk` > 0
/// feeds the bytes that many at a time (the result must not change). `accel_scale_mg` must be
/// positive and finite (the CLI's `--accel-scale-mg` check).
#[pyfunction]
#[pyo3(signature = (data, protocol, chunk=None, accel_scale_mg=None))]
fn io_parse<'py>(
    py: Python<'py>,
    data: &[u8],
    protocol: &str,
    chunk: Option<&Bound<'py, PyAny>>,
    accel_scale_mg: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let chunk = chunk
        .map(|c| usize_arg(c, "chunk"))
        .transpose()?
        .unwrap_or(0);
    let accel_scale_mg = accel_scale_mg
        .map(|a| number_arg(a, "accel_scale_mg"))
        .transpose()?
        .unwrap_or(chr6dm::ACCEL_SCALE_MG_A);
    let config =
        Chr6dmConfig::new(accel_scale_mg).map_err(|e| PyValueError::new_err(e.to_string()))?;
    match protocol {
        "ubx" => result(py, run(UbxParser::default(), data, chunk)),
        "nmea" => result(py, run(NmeaParser::default(), data, chunk)),
        "gps" => result(py, run(GpsParser::default(), data, chunk)),
        "chr6dm" => result(py, run(Chr6dmParser::new(Chr6dm { config }), data, chunk)),
        other => Err(PyValueError::new_err(format!(
            "unknown protocol {other:?}: expected ubx, nmea, gps or chr6dm"
        ))),
    }
}

/// io_encode_ubx(message: dict) -> bytes: the complete UBX frame.
#[pyfunction]
fn io_encode_ubx<'py>(
    py: Python<'py>,
    message: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let m: UbxMessage = from_py(message)?;
    Ok(PyBytes::new(py, &m.to_bytes()))
}

/// io_encode_nmea(message: dict) -> bytes: the sentence, `$` through `\r\n`.
#[pyfunction]
fn io_encode_nmea<'py>(
    py: Python<'py>,
    message: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let m: NmeaSentence = from_py(message)?;
    let bytes = m
        .to_bytes()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyBytes::new(py, &bytes))
}

/// io_encode_chr6dm(message: dict) -> bytes: the packet (SENSOR_DATA from its mask and raw counts).
#[pyfunction]
fn io_encode_chr6dm<'py>(
    py: Python<'py>,
    message: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let m: Chr6dmMessage = from_py(message)?;
    let mut out = [0u8; 80];
    let n = m
        .encode(&mut out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyBytes::new(py, &out[..n]))
}

/// io_ubx_startup_config(meas_rate_ms, has_pvt=True) -> bytes: CFG-RATE and CFG-MSG frames;
/// meas_rate_ms of at least 25.
#[pyfunction]
#[pyo3(signature = (meas_rate_ms, has_pvt=true))]
fn io_ubx_startup_config<'py>(
    py: Python<'py>,
    meas_rate_ms: &Bound<'py, PyAny>,
    has_pvt: bool,
) -> PyResult<Bound<'py, PyBytes>> {
    let meas_rate_ms = count_arg(meas_rate_ms, "meas_rate_ms", u16::MAX as u64)? as u16;
    let mut out = [0u8; 128];
    let n = ubx::startup_config(meas_rate_ms, has_pvt, &mut out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyBytes::new(py, &out[..n]))
}

/// io_chr6dm_startup_commands(mask, rate_hz) -> bytes: SET_ACTIVE_CHANNELS, SET_BROADCAST_MODE;
/// rate_hz within 20..=300.
#[pyfunction]
fn io_chr6dm_startup_commands<'py>(
    py: Python<'py>,
    mask: &Bound<'py, PyAny>,
    rate_hz: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let mask = count_arg(mask, "mask", u16::MAX as u64)? as u16;
    let rate_hz = number_arg(rate_hz, "rate_hz")?;
    let mut out = [0u8; 32];
    let n = chr6dm::startup_commands(mask, rate_hz, &mut out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(PyBytes::new(py, &out[..n]))
}

/// io_write_log(path, records, chunk_interval_ms=500, chunk_max_messages=0, compress=True) -> stats dict.
///
/// Each record is a dict tagged by "kind" (gps, attitude, state, controller, actuators,
/// timing, counters, raw) with the fields of the Rust record; they go through the same
/// lock-free queue and writer thread as in flight.
#[pyfunction]
#[pyo3(signature = (path, records, chunk_interval_ms=500, chunk_max_messages=0, compress=true))]
fn io_write_log<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    records: &Bound<'py, PyList>,
    chunk_interval_ms: u64,
    chunk_max_messages: usize,
    compress: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let recs: Vec<LogRecord> = records
        .iter()
        .map(|r| from_py(&r))
        .collect::<PyResult<_>>()?;
    let config = LogConfig {
        queue_capacity: recs.len().max(1),
        chunk_interval: std::time::Duration::from_millis(chunk_interval_ms),
        chunk_max_messages,
        compress,
        log_time_origin_unix_ns: None,
    };
    let mut logger =
        Logger::create(&path, config).map_err(|e| PyIOError::new_err(e.to_string()))?;
    for r in recs {
        logger.log(r);
    }
    let stats = logger
        .finish()
        .map_err(|e| PyIOError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("written", stats.written)?;
    d.set_item("dropped", stats.dropped)?;
    d.set_item("chunks_closed", stats.chunks_closed)?;
    Ok(d)
}

/// io_read_log(path) -> {"messages": [{topic, schema, log_time_ns, data}], "complete": bool,
/// "stopped_by", "log_time_origin_unix_ns"}
///
/// Reads up to the last complete chunk of a truncated file; `log_time_ns` is the flight's
/// time (the file's log time less the wall-clock origin, if the log has one).
#[pyfunction]
fn io_read_log<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let log = mcap_log::read_log_file(&path).map_err(|e| PyIOError::new_err(e.to_string()))?;
    let msgs = PyList::empty(py);
    for m in &log.messages {
        let d = PyDict::new(py);
        d.set_item("topic", &m.topic)?;
        d.set_item("schema", &m.schema)?;
        d.set_item("log_time_ns", m.log_time_ns)?;
        d.set_item("data", String::from_utf8_lossy(&m.data))?;
        msgs.append(d)?;
    }
    let d = PyDict::new(py);
    d.set_item("messages", msgs)?;
    d.set_item("complete", log.complete)?;
    d.set_item("stopped_by", log.stopped_by)?;
    d.set_item("log_time_origin_unix_ns", log.log_time_origin_unix_ns)?;
    Ok(d)
}

/// io_ms4525_decode(data, p_min_psi=-1.0, p_max_psi=1.0, type_b=False) -> reading dict.
#[pyfunction]
#[pyo3(signature = (data, p_min_psi=None, p_max_psi=None, type_b=false))]
fn io_ms4525_decode<'py>(
    py: Python<'py>,
    data: &[u8],
    p_min_psi: Option<&Bound<'py, PyAny>>,
    p_max_psi: Option<&Bound<'py, PyAny>>,
    type_b: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p_min_psi = p_min_psi
        .map(|p| number_arg(p, "p_min_psi"))
        .transpose()?
        .unwrap_or(-1.0);
    let p_max_psi = p_max_psi
        .map(|p| number_arg(p, "p_max_psi"))
        .transpose()?
        .unwrap_or(1.0);
    let s = Ms4525 {
        output_type: if type_b { Ms4525Type::B } else { Ms4525Type::A },
        p_min_psi,
        p_max_psi,
    };
    let r = s
        .decode(data)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_py(py, &r)
}

/// io_true_airspeed_mps(dp_pa, p_static_pa, temp_k) -> float; ValueError naming the argument
/// for a NaN, infinite or negative ΔP, or a static pressure or temperature not above zero.
#[pyfunction]
fn io_true_airspeed_mps(
    dp_pa: &Bound<'_, PyAny>,
    p_static_pa: &Bound<'_, PyAny>,
    temp_k: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let dp_pa = number_arg(dp_pa, "dp_pa")?;
    let p_static_pa = number_arg(p_static_pa, "p_static_pa")?;
    let temp_k = number_arg(temp_k, "temp_k")?;
    airspeed::checked_true_airspeed_mps(dp_pa, p_static_pa, temp_k)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Registers the io functions on the extension module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(io_parse, m)?)?;
    m.add_function(wrap_pyfunction!(io_encode_ubx, m)?)?;
    m.add_function(wrap_pyfunction!(io_encode_nmea, m)?)?;
    m.add_function(wrap_pyfunction!(io_encode_chr6dm, m)?)?;
    m.add_function(wrap_pyfunction!(io_ubx_startup_config, m)?)?;
    m.add_function(wrap_pyfunction!(io_chr6dm_startup_commands, m)?)?;
    m.add_function(wrap_pyfunction!(io_write_log, m)?)?;
    m.add_function(wrap_pyfunction!(io_read_log, m)?)?;
    m.add_function(wrap_pyfunction!(io_ms4525_decode, m)?)?;
    m.add_function(wrap_pyfunction!(io_true_airspeed_mps, m)?)?;
    Ok(())
}

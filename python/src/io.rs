//! Bindings of braver-io: parse captured bytes, encode sensor messages and start-up commands,
//! write and read MCAP logs, decode Pitot reads.
//!
//! Messages cross as dicts with the same fields and units as the Rust types (a `"type"` key
//! names the message); values go through JSON, so no logic lives here.

use crate::args::{self, count, number};
use braver_io::Counters;
use braver_io::airspeed::{self, Ms4525, Ms4525Type};
use braver_io::chr6dm::{self, Chr6dm, Chr6dmConfig, Chr6dmMessage, Chr6dmParser};
use braver_io::crsf::CrsfParser;
use braver_io::framer::{Framer, Protocol};
use braver_io::gps::GpsParser;
use braver_io::mcap_log::{LogConfig, LogReader, LogRecord, LoggedMessage, Logger};
use braver_io::nmea::{NmeaParser, NmeaSentence};
use braver_io::sbus::SbusParser;
use braver_io::ubx::{self, UbxMessage, UbxParser};
use pyo3::exceptions::{PyIOError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use crate::convert::json_to_py as to_py;
use crate::files::{InputFile, Interrupt};

/// The message or record dict of the argument `name`, by the Rust type's fields.
fn from_py<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<T> {
    args::dict(obj, name)?;
    let text: String = obj
        .py()
        .import("json")?
        .call_method1("dumps", (obj,))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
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
/// `protocol` is "ubx", "nmea", "gps" (UBX and NMEA interleaved), "chr6dm", or an RC
/// receiver's "sbus" or "crsf"; `chunk` > 0
/// feeds the bytes that many at a time (the result must not change). `accel_scale_mg` must be
/// positive and finite (the CLI's `--accel-scale-mg` check).
#[pyfunction]
#[pyo3(signature = (data, protocol, chunk=None, accel_scale_mg=None))]
fn io_parse<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    protocol: &Bound<'py, PyAny>,
    chunk: Option<&Bound<'py, PyAny>>,
    accel_scale_mg: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let data = &args::bytes(data, "data")?[..];
    let protocol = args::text(protocol, "protocol")?;
    let chunk = args::size_or(chunk, "chunk", 0)?;
    let accel_scale_mg =
        args::number_or(accel_scale_mg, "accel_scale_mg", chr6dm::ACCEL_SCALE_MG_A)?;
    let config =
        Chr6dmConfig::new(accel_scale_mg).map_err(|e| PyValueError::new_err(e.to_string()))?;
    match protocol.as_str() {
        "ubx" => result(py, run(UbxParser::default(), data, chunk)),
        "nmea" => result(py, run(NmeaParser::default(), data, chunk)),
        "gps" => result(py, run(GpsParser::default(), data, chunk)),
        "chr6dm" => result(py, run(Chr6dmParser::new(Chr6dm { config }), data, chunk)),
        "sbus" => result(py, run(SbusParser::default(), data, chunk)),
        "crsf" => result(py, run(CrsfParser::default(), data, chunk)),
        other => Err(PyValueError::new_err(format!(
            "protocol must be ubx, nmea, gps, chr6dm, sbus or crsf, got {other:?}"
        ))),
    }
}

/// io_encode_ubx(message: dict) -> bytes: the complete UBX frame; a field no receiver sends
/// (a month of 13, a latitude past ±90°) is a ValueError naming it.
#[pyfunction]
fn io_encode_ubx<'py>(
    py: Python<'py>,
    message: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let m: UbxMessage = from_py(message, "message")?;
    let mut out = vec![0u8; m.payload_len() + 8];
    let n = m
        .encode_checked(&mut out)
        .map_err(|e| PyValueError::new_err(format!("message.{e}")))?;
    Ok(PyBytes::new(py, &out[..n]))
}

/// io_encode_nmea(message: dict) -> bytes: the sentence, `$` through `\r\n`.
#[pyfunction]
fn io_encode_nmea<'py>(
    py: Python<'py>,
    message: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let m: NmeaSentence = from_py(message, "message")?;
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
    let m: Chr6dmMessage = from_py(message, "message")?;
    let mut out = [0u8; 80];
    let n = m
        .encode(&mut out)
        .map_err(|e| PyValueError::new_err(format!("message: {e}")))?;
    Ok(PyBytes::new(py, &out[..n]))
}

/// io_ubx_startup_config(meas_rate_ms, has_pvt=True) -> bytes: CFG-RATE and CFG-MSG frames;
/// meas_rate_ms of at least 25.
#[pyfunction]
#[pyo3(signature = (meas_rate_ms, has_pvt=None))]
fn io_ubx_startup_config<'py>(
    py: Python<'py>,
    meas_rate_ms: &Bound<'py, PyAny>,
    has_pvt: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let has_pvt = args::flag_or(has_pvt, "has_pvt", true)?;
    let meas_rate_ms = count(meas_rate_ms, "meas_rate_ms", u16::MAX as u64)? as u16;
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
    let mask = count(mask, "mask", u16::MAX as u64)? as u16;
    let rate_hz = number(rate_hz, "rate_hz")?;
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
#[pyo3(signature = (path, records, chunk_interval_ms=None, chunk_max_messages=None, compress=None))]
fn io_write_log<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    records: &Bound<'py, PyAny>,
    chunk_interval_ms: Option<&Bound<'py, PyAny>>,
    chunk_max_messages: Option<&Bound<'py, PyAny>>,
    compress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let path = args::path(path, "path")?;
    let chunk_interval_ms = match chunk_interval_ms {
        Some(c) => count(c, "chunk_interval_ms", u64::MAX)?,
        None => 500,
    };
    let chunk_max_messages = args::size_or(chunk_max_messages, "chunk_max_messages", 0)?;
    let compress = args::flag_or(compress, "compress", true)?;
    let records = records.cast::<PyList>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "records must be a list of record dicts, got {}",
            args::type_name(records)
        ))
    })?;
    let recs: Vec<LogRecord> = records
        .iter()
        .enumerate()
        .map(|(i, r)| from_py(&r, &format!("records[{i}]")))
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

/// Most messages `io_read_log` holds in memory: a flight of over an hour at the simulator's
/// rates, a few hundred MB as Python objects.
const READ_LOG_MAX_MESSAGES: usize = 1_000_000;
/// Most bytes of message data, topics and schema names `io_read_log` holds.
const READ_LOG_MAX_BYTES: usize = 256 << 20;

/// A log opened for reading from Python: chunk by chunk, the bounded reader of braver-io, over
/// a file whose reads let Ctrl-C through (a FIFO that no one writes to does not hang).
pub(crate) fn open_log(
    py: Python<'_>,
    path: &std::path::Path,
) -> PyResult<(LogReader<InputFile>, Interrupt)> {
    let file = InputFile::open(path)
        .map_err(|e| PyIOError::new_err(format!("{}: {e}", path.display())))?;
    let interrupt = file.interrupt();
    let reader = py.detach(|| LogReader::new(file));
    if let Some(e) = interrupt.take() {
        return Err(e);
    }
    let reader = reader.map_err(|e| PyIOError::new_err(format!("{}: {e}", path.display())))?;
    Ok((reader, interrupt))
}

/// One message as a dict: topic, schema, log_time_ns, data (the JSON text).
fn message_dict<'py>(py: Python<'py>, m: &LoggedMessage) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("topic", &m.topic)?;
    d.set_item("schema", &m.schema)?;
    d.set_item("log_time_ns", m.log_time_ns)?;
    d.set_item("data", String::from_utf8_lossy(&m.data))?;
    Ok(d)
}

/// The next message, read with the interpreter released; a KeyboardInterrupt if Ctrl-C
/// stopped a read that waited.
fn next_message(
    py: Python<'_>,
    reader: &mut LogReader<InputFile>,
    interrupt: &Interrupt,
) -> PyResult<Option<LoggedMessage>> {
    let m = py.detach(|| reader.next_message());
    match interrupt.take() {
        Some(e) => Err(e),
        None => Ok(m),
    }
}

/// How a read ended, as `complete` and `stopped_by` (None for a whole log; why it ended early
/// for a cut or damaged one, or one with more bytes after its end).
fn end_of(reader: &LogReader<InputFile>) -> (bool, Option<String>) {
    let end = reader.end();
    (
        end.is_some_and(|e| e.complete),
        end.and_then(|e| e.stopped_by.as_ref())
            .map(|s| s.to_string()),
    )
}

/// io_read_log(path, max_messages=1000000) -> {"messages": [{topic, schema, log_time_ns,
/// data}], "complete": bool, "stopped_by": str | None, "log_time_origin_unix_ns": int | None}
///
/// Reads up to the last complete chunk of a truncated file; `log_time_ns` is the flight's
/// time (the file's log time less the wall-clock origin, if the log has one). The log is read a chunk at a time
/// with the reader's limits (as `replay`), and at most `max_messages` messages (and 256 MiB of
/// their data) are held: a longer log is a ValueError that says to stream it with
/// `io_iter_log`. Ctrl-C gets through, also while a FIFO waits for its writer.
#[pyfunction]
#[pyo3(signature = (path, max_messages=None))]
fn io_read_log<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    max_messages: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let path = args::path(path, "path")?;
    let max_messages = args::size_or(max_messages, "max_messages", READ_LOG_MAX_MESSAGES)?;
    let (mut reader, interrupt) = open_log(py, &path)?;
    let msgs = PyList::empty(py);
    let mut bytes = 0usize;
    while let Some(m) = next_message(py, &mut reader, &interrupt)? {
        bytes += m.data.len() + m.topic.len() + m.schema.len();
        if msgs.len() >= max_messages || bytes > READ_LOG_MAX_BYTES {
            let what = if bytes > READ_LOG_MAX_BYTES {
                format!("{} MiB of messages", READ_LOG_MAX_BYTES >> 20)
            } else {
                format!("{max_messages} messages (max_messages)")
            };
            return Err(PyValueError::new_err(format!(
                "{}: the log holds more than {what}, which read_log keeps in memory: read it a \
                 message at a time with braver.io.iter_log(path)",
                path.display()
            )));
        }
        msgs.append(message_dict(py, &m)?)?;
    }
    let (complete, stopped_by) = end_of(&reader);
    let d = PyDict::new(py);
    d.set_item("messages", msgs)?;
    d.set_item("complete", complete)?;
    d.set_item("stopped_by", stopped_by)?;
    d.set_item("log_time_origin_unix_ns", reader.log_time_origin_unix_ns())?;
    Ok(d)
}

/// io_iter_log(path) -> LogMessages: the messages of a log of any length, one dict at a time
/// (as `io_read_log` gives them), in the memory of one chunk. Once the iteration ends,
/// `complete` and `stopped_by` say how the log ended, and `messages` counts what was read.
#[pyfunction]
fn io_iter_log(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<PyLogMessages> {
    let path = args::path(path, "path")?;
    let (reader, interrupt) = open_log(py, &path)?;
    Ok(PyLogMessages { reader, interrupt })
}

/// The messages of a log, streamed (see `io_iter_log`).
#[pyclass(name = "LogMessages", module = "braver.io")]
pub struct PyLogMessages {
    reader: LogReader<InputFile>,
    interrupt: Interrupt,
}

#[pymethods]
impl PyLogMessages {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        next_message(py, &mut self.reader, &self.interrupt)?
            .map(|m| message_dict(py, &m))
            .transpose()
    }

    /// Whether the log ended properly (footer and end magic, nothing after); False until the
    /// iteration has ended.
    #[getter]
    fn complete(&self) -> bool {
        end_of(&self.reader).0
    }

    /// Why the read ended early (None for a whole log, or before the iteration has ended).
    #[getter]
    fn stopped_by(&self) -> Option<String> {
        end_of(&self.reader).1
    }

    /// Messages handed out so far.
    #[getter]
    fn messages(&self) -> u64 {
        self.reader.messages_read()
    }
}

/// io_ms4525_decode(data, p_min_psi=-1.0, p_max_psi=1.0, type_b=False) -> reading dict.
#[pyfunction]
#[pyo3(signature = (data, p_min_psi=None, p_max_psi=None, type_b=None))]
fn io_ms4525_decode<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    p_min_psi: Option<&Bound<'py, PyAny>>,
    p_max_psi: Option<&Bound<'py, PyAny>>,
    type_b: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let data = args::bytes(data, "data")?;
    let p_min_psi = args::number_or(p_min_psi, "p_min_psi", -1.0)?;
    let p_max_psi = args::number_or(p_max_psi, "p_max_psi", 1.0)?;
    let type_b = args::flag_or(type_b, "type_b", false)?;
    let s = Ms4525 {
        output_type: if type_b { Ms4525Type::B } else { Ms4525Type::A },
        p_min_psi,
        p_max_psi,
    };
    let r = s
        .decode(&data)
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
    let dp_pa = number(dp_pa, "dp_pa")?;
    let p_static_pa = number(p_static_pa, "p_static_pa")?;
    let temp_k = number(temp_k, "temp_k")?;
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
    m.add_function(wrap_pyfunction!(io_iter_log, m)?)?;
    m.add_class::<PyLogMessages>()?;
    m.add_function(wrap_pyfunction!(io_ms4525_decode, m)?)?;
    m.add_function(wrap_pyfunction!(io_true_airspeed_mps, m)?)?;
    Ok(())
}

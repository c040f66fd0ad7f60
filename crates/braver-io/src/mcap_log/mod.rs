//! MCAP flight logs: a lock-free logger for the control loop, a writer thread, and a streaming
//! reader that tolerates a file cut short and reads any log in bounded memory.
//!
//! The control loop owns a [`Logger`] and calls [`Logger::log`] with a [`LogRecord`], a plain
//! fixed-size value: the call copies it into a bounded wait-free ring buffer (rtrb) and returns
//! at once; when the buffer is full it counts the drop instead of waiting. The writer thread
//! pops records, serialises them to JSON and writes them to MCAP channels whose JSON Schemas
//! Foxglove understands without configuration: GPS as `foxglove.LocationFix`, attitude as
//! `foxglove.PoseInFrame` and `foxglove.FrameTransforms` (the airplane in the 3D panel), Braver's own schemas for the vehicle state, controller outputs,
//! actuator commands, loop timing and error counters, and the raw sensor bytes (base64) so a
//! flight can be replayed bit for bit.
//!
//! Crash safety: the writer closes the current chunk at least every
//! [`LogConfig::chunk_interval`] (one second at most), so a process killed mid-flight leaves a
//! file whose chunks up to the last interval are complete; the reader reads such a file up to
//! its last complete chunk.
//!
//! Time: a message's log time is its flight time (ns from the flight's start) plus, if the
//! log was written with [`LogConfig::log_time_origin_unix_ns`], the wall-clock start, which a
//! metadata record ([`TIME_METADATA`]) also holds; the messages keep the flight time in their
//! `t_ns` field. [`LogReader`] subtracts the origin, so every consumer here (replay, the
//! Python readers) sees the flight's own time axis from 0, while Foxglove shows the date.
//!
//! Reading: [`LogReader`] streams a log one chunk at a time from any [`std::io::Read`], with
//! every size bounded by [`ReadLimits`] (a chunk's decompressed size above all), and hands out
//! messages one by one, so a consumer never holds the whole log. [`read_log`] and
//! [`read_log_file`] collect every message into a [`LogContents`], for small logs and tests.
//!
//! - [`channels`]: the channel table (topic, schema, record) and the message encoder that the
//!   MCAP writer and the live server ([`crate::live`], feature `foxglove`) share;
//! - [`records`]: the records and their JSON messages;
//! - [`schemas`](mod@schemas): the channels' JSON Schemas;
//! - [`writer`]: [`Logger`] and its writer thread;
//! - [`reader`]: [`LogReader`], [`read_log`]; its limits and stops ([`ReadLimits`],
//!   [`ReadStop`]) and the records it decodes are in modules of their own.

pub mod channels;
mod read_records;
mod read_stop;
pub mod reader;
pub mod records;
pub mod schemas;
pub mod writer;

pub use channels::{CHANNELS, Channel, Encoder, Publish, TIME_METADATA, TIME_ORIGIN_KEY, topic};
pub use reader::{
    LogContents, LogEnd, LogReader, LoggedMessage, MAX_CHUNK_BYTES, ReadLimits, ReadStop, read_log,
    read_log_file,
};
pub use records::{
    ActuatorCommands, Attitude, ControllerOutput, CounterRecord, EstimatorState, EventRecord,
    GROUND_VALUES, GpsFix, GroundChange, LogRecord, LoopTiming, RAW_MAX, RawBytes, RawMessage,
    SensorId, VehicleState, base64, base64_decode,
};
pub use schemas::schemas;
pub use writer::{LogConfig, LogStats, Logger};

/// Errors of the logger and the reader.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// Creating, reading or writing the file failed.
    #[error("log file I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The MCAP library refused a record or the file is not MCAP.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A record could not be serialised.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The writer thread panicked.
    #[error("the log writer thread panicked")]
    WriterPanicked,
    /// The configuration is unusable.
    #[error("invalid log configuration: {0}")]
    Config(&'static str),
}

//! The flight log's channels, one table for the MCAP writer and the live server: each channel's
//! topic and schema, the record that fills it, and the JSON message the record becomes. Both
//! outputs take the same bytes from one [`Encoder`], so what Foxglove shows live is, message for
//! message, what the log holds.
//!
//! Foxglove's 3D panel places the airplane from the `/tf` channel (`foxglove.FrameTransforms`):
//! the fixed rotation from `world` (east, north, up: the panel draws z up) to `ned`, and the
//! airplane's pose, `ned` to `body`.

use super::records::{LogRecord, SensorId};
use super::schemas::schemas;

/// One channel of the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Topic, e.g. `/state`.
    pub topic: &'static str,
    /// Its schema's name, e.g. `braver.VehicleState`.
    pub schema_name: &'static str,
}

/// How every channel's messages are encoded.
pub const MESSAGE_ENCODING: &str = "json";
/// How every schema is written.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// The metadata record that says where a log's times start on the wall clock: a log written
/// with [`LogConfig::log_time_origin_unix_ns`](super::LogConfig::log_time_origin_unix_ns)
/// stamps each message at that origin plus its flight time, so viewers such as Foxglove place
/// the flight on the calendar, and [`LogReader`](super::LogReader) subtracts it again.
pub const TIME_METADATA: &str = "braver.time";
/// The key of [`TIME_METADATA`] holding the origin, decimal nanoseconds since the Unix epoch.
pub const TIME_ORIGIN_KEY: &str = "log_time_origin_unix_ns";

const fn ch(topic: &'static str, schema_name: &'static str) -> Channel {
    Channel { topic, schema_name }
}

/// The topics of [`CHANNELS`], by name, for readers that pick messages by topic.
pub mod topic {
    /// GPS fixes.
    pub const GPS_FIX: &str = "/gps/fix";
    /// The pose of the estimate.
    pub const ATTITUDE: &str = "/attitude";
    /// The same pose as frame transforms.
    pub const TF: &str = "/tf";
    /// The estimate.
    pub const STATE: &str = "/state";
    /// The mode flown and its set-points.
    pub const CONTROLLER: &str = "/controller";
    /// The commands.
    pub const ACTUATORS: &str = "/actuators";
    /// The loop timing.
    pub const TIMING: &str = "/timing";
    /// The parser counters.
    pub const COUNTERS: &str = "/counters";
    /// The GPS port's bytes.
    pub const RAW_GPS: &str = "/raw/gps";
    /// The AHRS port's bytes.
    pub const RAW_AHRS: &str = "/raw/ahrs";
    /// The Pitot sensor's reads.
    pub const RAW_AIRSPEED: &str = "/raw/airspeed";
    /// The RC receiver's bytes.
    pub const RAW_RC: &str = "/raw/rc";
    /// The barometer's reads (trimming then data registers).
    pub const RAW_BARO: &str = "/raw/baro";
    /// The flight's events.
    pub const EVENTS: &str = "/events";
    /// The navigation estimator.
    pub const ESTIMATOR: &str = "/estimator";
    /// A ground station's changes.
    pub const GROUND: &str = "/ground";
}

/// Every channel a flight log may hold; a record's [`LogRecord::channel`] indexes it.
pub const CHANNELS: [Channel; 16] = [
    ch(topic::GPS_FIX, "foxglove.LocationFix"),
    ch(topic::ATTITUDE, "foxglove.PoseInFrame"),
    ch(topic::TF, "foxglove.FrameTransforms"),
    ch(topic::STATE, "braver.VehicleState"),
    ch(topic::CONTROLLER, "braver.ControllerOutput"),
    ch(topic::ACTUATORS, "braver.ActuatorCommands"),
    ch(topic::TIMING, "braver.LoopTiming"),
    ch(topic::COUNTERS, "braver.ErrorCounters"),
    ch(topic::RAW_GPS, "braver.RawBytes"),
    ch(topic::RAW_AHRS, "braver.RawBytes"),
    ch(topic::RAW_AIRSPEED, "braver.RawBytes"),
    ch(topic::EVENTS, "braver.Event"),
    ch(topic::ESTIMATOR, "braver.EstimatorState"),
    ch(topic::GROUND, "braver.GroundChange"),
    ch(topic::RAW_RC, "braver.RawBytes"),
    ch(topic::RAW_BARO, "braver.RawBytes"),
];

impl LogRecord {
    /// Index of the record's channel in [`CHANNELS`].
    pub fn channel(&self) -> usize {
        match self {
            LogRecord::Gps(_) => 0,
            LogRecord::Attitude(_) => 1,
            LogRecord::Transform(_) => 2,
            LogRecord::State(_) => 3,
            LogRecord::Controller(_) => 4,
            LogRecord::Actuators(_) => 5,
            LogRecord::Timing(_) => 6,
            LogRecord::Counters(_) => 7,
            LogRecord::Raw(r) => match r.source {
                SensorId::Gps => 8,
                SensorId::Ahrs => 9,
                SensorId::Airspeed => 10,
                SensorId::Rc => 14,
                SensorId::Baro => 15,
            },
            LogRecord::Event(_) => 11,
            LogRecord::Estimator(_) => 12,
            LogRecord::Ground(_) => 13,
        }
    }

    /// The topic the record is written to.
    pub fn topic(&self) -> &'static str {
        CHANNELS[self.channel()].topic
    }
}

/// The JSON Schema of a channel.
pub fn schema_of(channel: &Channel) -> String {
    schemas()
        .into_iter()
        .find(|(name, _)| *name == channel.schema_name)
        .map(|(_, s)| s)
        .expect("every channel's schema is in the schema table")
}

/// Serialises records to their channel's JSON message into one reused buffer.
#[derive(Debug, Default)]
pub struct Encoder {
    buf: Vec<u8>,
}

impl Encoder {
    /// The message of `rec` (valid until the next call).
    pub fn encode(&mut self, rec: &LogRecord) -> Result<&[u8], serde_json::Error> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, &rec.to_json())?;
        Ok(&self.buf)
    }
}

/// A live consumer of the log's messages (the Foxglove server), called on the log's writer
/// thread for every message after the file got it. It must not block: a slow viewer may lose
/// messages, the log may not.
pub trait Publish: Send {
    /// One message of channel `CHANNELS[channel]`, stamped `log_time_ns`.
    fn publish(&mut self, channel: usize, log_time_ns: u64, message: &[u8]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_its_schema_and_topics_are_unique() {
        for (i, c) in CHANNELS.iter().enumerate() {
            let s: serde_json::Value = serde_json::from_str(&schema_of(c)).unwrap();
            assert_eq!(s["title"], c.schema_name);
            assert!(CHANNELS[i + 1..].iter().all(|d| d.topic != c.topic));
        }
    }
}

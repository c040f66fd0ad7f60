//! The records of a flight log: the plain-data [`LogRecord`] the control loop enqueues, the JSON
//! message each becomes on its MCAP channel, and the base64 of raw sensor bytes (the `base64`
//! crate's).

use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::framer::Counters;

/// Longest raw sensor read kept in one [`RawBytes`] record; longer reads are split.
pub const RAW_MAX: usize = 96;

/// Which sensor a raw byte record came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorId {
    /// The GPS port (UBX and NMEA).
    Gps,
    /// The CHR-6dm AHRS port.
    Ahrs,
    /// The Pitot sensor's I2C reads.
    Airspeed,
    /// The RC receiver's port (S.BUS or CRSF).
    Rc,
    /// The barometer's I2C reads.
    Baro,
}

impl SensorId {
    pub(crate) fn name(self) -> &'static str {
        match self {
            SensorId::Gps => "gps",
            SensorId::Ahrs => "ahrs",
            SensorId::Airspeed => "airspeed",
            SensorId::Rc => "rc",
            SensorId::Baro => "baro",
        }
    }
}

/// A GPS fix, logged as `foxglove.LocationFix`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GpsFix {
    /// Time, ns.
    pub t_ns: u64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Height above the WGS-84 ellipsoid, m.
    pub height_m: f64,
    /// Horizontal accuracy (1σ), m.
    pub h_acc_m: f64,
    /// Vertical accuracy (1σ), m.
    pub v_acc_m: f64,
    /// Fix type as in UBX NAV-PVT.
    pub fix_type: u8,
}

/// Attitude and position, logged as `foxglove.PoseInFrame` (frame `ned`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Attitude {
    /// Time, ns.
    pub t_ns: u64,
    /// Position north, east, down, m.
    pub position_ned_m: [f64; 3],
    /// Orientation quaternion body → NED, `[w, x, y, z]`.
    pub quaternion_wxyz: [f64; 4],
}

impl Attitude {
    /// From roll, pitch, yaw (rad, aerospace 3-2-1 sequence).
    pub fn from_euler(
        t_ns: u64,
        position_ned_m: [f64; 3],
        roll: f64,
        pitch: f64,
        yaw: f64,
    ) -> Self {
        let (sr, cr) = libm::sincos(roll / 2.0);
        let (sp, cp) = libm::sincos(pitch / 2.0);
        let (sy, cy) = libm::sincos(yaw / 2.0);
        Attitude {
            t_ns,
            position_ned_m,
            quaternion_wxyz: [
                cr * cp * cy + sr * sp * sy,
                sr * cp * cy - cr * sp * sy,
                cr * sp * cy + sr * cp * sy,
                cr * cp * sy - sr * sp * cy,
            ],
        }
    }
}

/// The estimated vehicle state (`braver.VehicleState`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// Time, ns.
    pub t_ns: u64,
    /// Position north, east, down, m.
    pub position_ned_m: [f64; 3],
    /// Velocity north, east, down, m/s.
    pub velocity_ned_mps: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub roll_pitch_yaw_rad: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub body_rates_radps: [f64; 3],
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
}

/// The navigation estimator's state, covariance diagonal and latest innovations
/// (`braver.EstimatorState`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimatorState {
    /// Time, ns.
    pub t_ns: u64,
    /// Position north, east, down, m.
    pub position_ned_m: [f64; 3],
    /// Velocity north, east, down, m/s.
    pub velocity_ned_mps: [f64; 3],
    /// Horizontal wind north, east, m/s.
    pub wind_ne_mps: [f64; 2],
    /// Estimated correction of the AHRS attitude (a small rotation in NED), rad.
    pub attitude_error_rad: [f64; 3],
    /// Accelerometer body-z bias, m/s².
    pub accel_bias_z_mps2: f64,
    /// Pitot scale (true airspeed over the sensor's).
    pub pitot_scale: f64,
    /// The GPS receiver's slow position error, north, east, down, m.
    pub gps_error_ned_m: [f64; 3],
    /// The barometer's altitude bias, m.
    pub baro_bias_m: f64,
    /// Covariance diagonal, in the state order above (17 variances, SI units squared).
    pub variances: [f64; 17],
    /// Latest GPS position innovation, north, east, down, m.
    pub gps_pos_innovation_m: [f64; 3],
    /// Latest GPS velocity innovation, north, east, down, m/s.
    pub gps_vel_innovation_mps: [f64; 3],
    /// Its normalised square (position).
    pub gps_pos_nis: f64,
    /// Latest Pitot innovations: the airspeed's, m/s (the Pitot's scaled airspeed minus the
    /// estimated air velocity's magnitude) …
    pub airspeed_innovation_mps: f64,
    /// … and the sideslip's (minus the estimated one), rad.
    pub sideslip_innovation_rad: f64,
    /// Their normalised square.
    pub air_nis: f64,
    /// Latest barometer altitude innovation, m.
    pub baro_innovation_m: f64,
    /// Its normalised square.
    pub baro_nis: f64,
    /// GPS positions rejected by the gate so far.
    pub gps_rejected: u64,
    /// Re-initialisations on the GPS so far.
    pub resets: u64,
}

/// The flight controller's outputs (`braver.ControllerOutput`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerOutput {
    /// Time, ns.
    pub t_ns: u64,
    /// Flight mode number.
    pub mode: u8,
    /// Commanded roll, rad.
    #[serde(deserialize_with = "null_as_nan")]
    pub roll_cmd_rad: f64,
    /// Commanded pitch, rad.
    #[serde(deserialize_with = "null_as_nan")]
    pub pitch_cmd_rad: f64,
    /// Commanded heading, rad (NaN, `null` in the JSON: the mode holds none, e.g. loiter).
    #[serde(deserialize_with = "null_as_nan")]
    pub heading_cmd_rad: f64,
    /// Commanded airspeed, m/s (NaN / `null`: none, e.g. level and open loop).
    #[serde(deserialize_with = "null_as_nan")]
    pub airspeed_cmd_mps: f64,
    /// Commanded altitude, m (NaN / `null`: none).
    #[serde(deserialize_with = "null_as_nan")]
    pub altitude_cmd_m: f64,
    /// Whether the airplane is armed (absent in older logs, which were all of flights armed
    /// throughout).
    #[serde(default = "armed_throughout")]
    pub armed: bool,
    /// Failsafe flags (bit 0 GPS lost, 1 AHRS lost, 2 Pitot lost, 3 terminated, 4 geofence,
    /// 5 RC lost, 6 the RC pilot flies; absent in older logs: none).
    #[serde(default)]
    pub failsafe: u8,
}

fn armed_throughout() -> bool {
    true
}

/// Reads a number that the JSON writer wrote as `null` because it was NaN.
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A discrete event of the flight: a sensor lost or healthy again, arming, a failsafe
/// (`braver.Event`). Static names, not formatted text, so that logging one formats nothing on
/// the loop; the flight crate defines their meaning. Read back (e.g. from Python), a name is
/// matched against [`EventRecord::NAMES`]; any other becomes `"unknown"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventRecord {
    /// Time, ns.
    pub t_ns: u64,
    /// What happened, e.g. `source_lost` (not `kind`: that key tags the record's type).
    pub event: &'static str,
    /// The source concerned (`gps`, `ahrs`, `pitot`), or empty.
    pub source: &'static str,
    /// The cause's figure (its unit depends on the kind), or NaN.
    pub value: f64,
}

impl EventRecord {
    /// Every name an event's `event` or `source` may carry.
    pub const NAMES: &'static [&'static str] = &[
        "",
        "gps",
        "ahrs",
        "pitot",
        "source_lost",
        "source_healthy",
        "armed",
        "disarmed",
        "arm_refused",
        "terminated",
        "overrun_storm",
        "fence_breach",
        "fence_clear",
        "port_lost",
        "port_reopened",
        "nav_reset",
        "rc_lost",
        "rc_regained",
        "rc_mode_changed",
        "baro_zeroed",
        "baro_lost",
        "baro_stuck",
        "baro_implausible",
        "baro_healthy",
    ];

    fn static_name(name: &str) -> &'static str {
        Self::NAMES
            .iter()
            .find(|k| **k == name)
            .copied()
            .unwrap_or("unknown")
    }
}

impl<'de> Deserialize<'de> for EventRecord {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Owned {
            t_ns: u64,
            event: String,
            source: String,
            value: Option<f64>,
        }
        let o = Owned::deserialize(d)?;
        Ok(EventRecord {
            t_ns: o.t_ns,
            event: Self::static_name(&o.event),
            source: Self::static_name(&o.source),
            value: o.value.unwrap_or(f64::NAN),
        })
    }
}

/// Numbers one [`GroundChange`] carries.
pub const GROUND_VALUES: usize = 18;

/// A change of what the airplane flies made from outside the loop (a ground station's mission,
/// current item, gains, loiter circle or home) that no other channel shows (`braver.GroundChange`), logged so that
/// replay makes it again before the same cycle. Plain numbers under a static name: the flight
/// crate defines each kind's `values` (its flight log documents them). A mission takes one
/// record per item (`index` of `count`; an empty mission one record of count 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroundChange {
    /// Time of the cycle it came before, ns.
    pub t_ns: u64,
    /// What changed: one of [`GroundChange::NAMES`].
    pub change: &'static str,
    /// Item index (missions and the current item), else 0.
    pub index: u16,
    /// Items in the mission, else 0.
    pub count: u16,
    /// The kind's numbers, unused ones NaN (written null).
    pub values: [f64; GROUND_VALUES],
}

impl GroundChange {
    /// Every kind of change.
    pub const NAMES: &'static [&'static str] =
        &["mission_item", "current_item", "gains", "loiter", "home"];
}

impl<'de> Deserialize<'de> for GroundChange {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Owned {
            t_ns: u64,
            change: String,
            index: u16,
            count: u16,
            values: Vec<Option<f64>>,
        }
        let o = Owned::deserialize(d)?;
        let change = Self::NAMES
            .iter()
            .find(|k| **k == o.change)
            .copied()
            .ok_or_else(|| serde::de::Error::custom(format!("unknown change {:?}", o.change)))?;
        if o.values.len() != GROUND_VALUES {
            return Err(serde::de::Error::custom(format!(
                "{GROUND_VALUES} values expected, got {}",
                o.values.len()
            )));
        }
        let mut values = [f64::NAN; GROUND_VALUES];
        for (v, o) in values.iter_mut().zip(o.values) {
            *v = o.unwrap_or(f64::NAN);
        }
        Ok(GroundChange {
            t_ns: o.t_ns,
            change,
            index: o.index,
            count: o.count,
            values,
        })
    }
}

/// The actuator commands sent (`braver.ActuatorCommands`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActuatorCommands {
    /// Time, ns.
    pub t_ns: u64,
    /// Aileron deflection, rad.
    #[serde(deserialize_with = "null_as_nan")]
    pub aileron_rad: f64,
    /// Elevator deflection, rad.
    #[serde(deserialize_with = "null_as_nan")]
    pub elevator_rad: f64,
    /// Rudder deflection, rad.
    #[serde(deserialize_with = "null_as_nan")]
    pub rudder_rad: f64,
    /// Throttle, 0..1.
    #[serde(deserialize_with = "null_as_nan")]
    pub throttle: f64,
}

/// Timing of one control cycle (`braver.LoopTiming`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LoopTiming {
    /// Time at the start of the cycle, ns.
    pub t_ns: u64,
    /// Cycle number.
    pub cycle: u64,
    /// Time since the previous cycle started, ns.
    pub period_ns: u64,
    /// Time spent computing this cycle, ns.
    pub compute_ns: u64,
    /// How late the cycle woke after its deadline, ns (0 in simulation; absent in older logs).
    #[serde(default)]
    pub lateness_ns: u64,
    /// Whether the cycle overran its period.
    pub overrun: bool,
    /// Whole periods before this cycle that passed with no cycle (the loop was stalled); 0 in
    /// simulation and in older logs.
    #[serde(default)]
    pub missed_periods: u32,
}

/// Parser error counters of one sensor port (`braver.ErrorCounters`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CounterRecord {
    /// Time, ns.
    pub t_ns: u64,
    /// The sensor port.
    pub source: SensorId,
    /// Messages decoded.
    pub messages: u64,
    /// Checksum errors.
    pub checksum_errors: u64,
    /// Bad-length frames.
    pub bad_length: u64,
    /// Unknown messages.
    pub unknown_messages: u64,
    /// Malformed messages.
    pub malformed: u64,
    /// Discarded bytes.
    pub discarded_bytes: u64,
}

impl CounterRecord {
    /// From a parser's counters.
    pub fn new(t_ns: u64, source: SensorId, c: &Counters) -> Self {
        CounterRecord {
            t_ns,
            source,
            messages: c.messages,
            checksum_errors: c.checksum_errors,
            bad_length: c.bad_length,
            unknown_messages: c.unknown_messages,
            malformed: c.malformed,
            discarded_bytes: c.discarded_bytes,
        }
    }
}

/// Raw sensor bytes as received (`braver.RawBytes`, data in base64).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RawBytes {
    /// Time of reception, ns.
    pub t_ns: u64,
    /// The sensor port.
    pub source: SensorId,
    /// Number of valid bytes in `data`.
    pub len: u16,
    /// The bytes; only the first `len` are valid.
    #[serde(with = "raw_data")]
    pub data: [u8; RAW_MAX],
}

mod raw_data {
    use super::RAW_MAX;
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(d: &[u8; RAW_MAX], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(d)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[u8; RAW_MAX], D::Error> {
        let v: Vec<u8> = Vec::deserialize(d)?;
        let mut out = [0u8; RAW_MAX];
        let n = v.len().min(RAW_MAX);
        out[..n].copy_from_slice(&v[..n]);
        Ok(out)
    }
}

impl RawBytes {
    /// One record of up to [`RAW_MAX`] bytes (longer input is cut; see [`Logger::log_raw`](super::Logger::log_raw)).
    pub fn new(t_ns: u64, source: SensorId, bytes: &[u8]) -> Self {
        let n = bytes.len().min(RAW_MAX);
        let mut data = [0u8; RAW_MAX];
        data[..n].copy_from_slice(&bytes[..n]);
        RawBytes {
            t_ns,
            source,
            len: n as u16,
            data,
        }
    }

    /// The valid bytes.
    pub fn bytes(&self) -> &[u8] {
        &self.data[..(self.len as usize).min(RAW_MAX)]
    }
}

/// A raw-bytes message as the log holds it (`braver.RawBytes`): what [`LogRecord::to_json`]
/// writes of a [`RawBytes`] record, read back with its bytes decoded.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub struct RawMessage {
    /// The sensor port.
    pub sensor: SensorId,
    /// The bytes (base64 in the message).
    #[serde(deserialize_with = "from_base64")]
    pub data: Vec<u8>,
}

fn from_base64<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
    let s = String::deserialize(d)?;
    base64_decode(&s).ok_or_else(|| serde::de::Error::custom("data is not base64"))
}

/// One record for the log. Plain data: enqueueing copies it and never allocates.
// Plain data on purpose: boxing the large variant would allocate on the control loop.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LogRecord {
    /// GPS fix.
    Gps(GpsFix),
    /// Attitude.
    Attitude(Attitude),
    /// The airplane's pose as frame transforms for Foxglove's 3D panel (`/tf`).
    Transform(Attitude),
    /// Vehicle state.
    State(VehicleState),
    /// Controller outputs.
    Controller(ControllerOutput),
    /// Actuator commands.
    Actuators(ActuatorCommands),
    /// Loop timing.
    Timing(LoopTiming),
    /// Parser counters.
    Counters(CounterRecord),
    /// Raw sensor bytes.
    Raw(RawBytes),
    /// A flight event.
    Event(EventRecord),
    /// The navigation estimator.
    Estimator(EstimatorState),
    /// A ground station's change.
    Ground(GroundChange),
}

impl LogRecord {
    /// Time of the record, ns.
    pub fn t_ns(&self) -> u64 {
        match self {
            LogRecord::Gps(r) => r.t_ns,
            LogRecord::Attitude(r) | LogRecord::Transform(r) => r.t_ns,
            LogRecord::State(r) => r.t_ns,
            LogRecord::Controller(r) => r.t_ns,
            LogRecord::Actuators(r) => r.t_ns,
            LogRecord::Timing(r) => r.t_ns,
            LogRecord::Counters(r) => r.t_ns,
            LogRecord::Raw(r) => r.t_ns,
            LogRecord::Event(r) => r.t_ns,
            LogRecord::Estimator(r) => r.t_ns,
            LogRecord::Ground(r) => r.t_ns,
        }
    }

    /// The JSON message written to MCAP for this record (matching its channel's schema).
    pub fn to_json(&self) -> serde_json::Value {
        let ts = |t: u64| json!({ "sec": t / 1_000_000_000, "nsec": t % 1_000_000_000 });
        match self {
            LogRecord::Gps(g) => {
                let (h, v) = (g.h_acc_m * g.h_acc_m, g.v_acc_m * g.v_acc_m);
                json!({
                    "timestamp": ts(g.t_ns),
                    "frame_id": "gps",
                    "latitude": g.lat_deg,
                    "longitude": g.lon_deg,
                    "altitude": g.height_m,
                    "position_covariance": [h, 0.0, 0.0, 0.0, h, 0.0, 0.0, 0.0, v],
                    "position_covariance_type": 2,
                    "fix_type": g.fix_type,
                })
            }
            LogRecord::Attitude(a) => {
                let [w, x, y, z] = a.quaternion_wxyz;
                let [pn, pe, pd] = a.position_ned_m;
                json!({
                    "timestamp": ts(a.t_ns),
                    "frame_id": "ned",
                    "pose": {
                        "position": { "x": pn, "y": pe, "z": pd },
                        "orientation": { "x": x, "y": y, "z": z, "w": w },
                    },
                })
            }
            LogRecord::Transform(a) => {
                let [w, x, y, z] = a.quaternion_wxyz;
                let [pn, pe, pd] = a.position_ned_m;
                let stamp = ts(a.t_ns);
                json!({
                    "transforms": [
                        {
                            "timestamp": stamp,
                            "parent_frame_id": "world",
                            "child_frame_id": "ned",
                            "translation": { "x": 0.0, "y": 0.0, "z": 0.0 },
                            // NED in ENU: north is y, east is x, down is -z; a half turn about
                            // the (1, 1, 0) diagonal.
                            "rotation": {
                                "x": std::f64::consts::FRAC_1_SQRT_2,
                                "y": std::f64::consts::FRAC_1_SQRT_2,
                                "z": 0.0,
                                "w": 0.0,
                            },
                        },
                        {
                            "timestamp": stamp,
                            "parent_frame_id": "ned",
                            "child_frame_id": "body",
                            "translation": { "x": pn, "y": pe, "z": pd },
                            "rotation": { "x": x, "y": y, "z": z, "w": w },
                        },
                    ],
                })
            }
            LogRecord::Raw(r) => json!({
                "timestamp": ts(r.t_ns),
                "sensor": r.source.name(),
                "data": base64(r.bytes()),
            }),
            other => {
                let mut v = serde_json::to_value(other).unwrap_or_default();
                if let Some(o) = v.as_object_mut() {
                    o.remove("kind");
                    o.insert("timestamp".into(), ts(other.t_ns()));
                }
                v
            }
        }
    }
}

/// Standard base64 that reads input with or without padding.
const B64: base64::engine::GeneralPurpose = base64::engine::GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    base64::engine::GeneralPurposeConfig::new()
        .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
);

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    base64::Engine::encode(&B64, bytes)
}

/// Decodes standard base64 (padding optional); `None` on a bad character.
pub fn base64_decode(s: &str) -> Option<Vec<u8>> {
    base64::Engine::decode(&B64, s).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(r: &LogRecord) -> Vec<u8> {
        serde_json::to_vec(&r.to_json()).unwrap()
    }

    #[test]
    fn messages_read_back_as_their_records() {
        let c = ControllerOutput {
            t_ns: 10,
            mode: 3,
            roll_cmd_rad: 0.1,
            pitch_cmd_rad: -0.05,
            heading_cmd_rad: f64::NAN,
            airspeed_cmd_mps: 7.0,
            altitude_cmd_m: f64::NAN,
            armed: true,
            failsafe: 4,
        };
        let back: ControllerOutput =
            serde_json::from_slice(&message(&LogRecord::Controller(c))).unwrap();
        assert!(back.heading_cmd_rad.is_nan() && back.altitude_cmd_m.is_nan());
        assert_eq!(
            (back.mode, back.airspeed_cmd_mps, back.failsafe),
            (3, 7.0, 4)
        );

        let a = ActuatorCommands {
            t_ns: 10,
            aileron_rad: 0.01,
            elevator_rad: -0.02,
            rudder_rad: 0.0,
            throttle: 0.6,
        };
        let back: ActuatorCommands =
            serde_json::from_slice(&message(&LogRecord::Actuators(a))).unwrap();
        assert_eq!(back, a);

        let raw = RawBytes::new(10, SensorId::Airspeed, &[1, 2, 3, 4]);
        let back: RawMessage = serde_json::from_slice(&message(&LogRecord::Raw(raw))).unwrap();
        assert_eq!(back.sensor, SensorId::Airspeed);
        assert_eq!(back.data, [1, 2, 3, 4]);
    }

    #[test]
    fn a_controller_message_of_an_older_log_was_armed() {
        let old = br#"{"t_ns": 0, "mode": 1, "roll_cmd_rad": 0.0, "pitch_cmd_rad": 0.0,
            "heading_cmd_rad": 0.0, "airspeed_cmd_mps": 7.0, "altitude_cmd_m": 100.0}"#;
        let c: ControllerOutput = serde_json::from_slice(old).unwrap();
        assert!(c.armed);
        assert_eq!(c.failsafe, 0);
    }
}

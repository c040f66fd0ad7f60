//! CH Robotics CHR-6dm AHRS binary protocol: framing, SENSOR_DATA scaled to SI, encoders.
//!
//! Frame: `'s' 'n' 'p' | PT | N | N data bytes | checksum u16`, all big-endian, the checksum
//! being the 16-bit sum of every byte from `'s'` through the last data byte (N + 7 bytes).
//!
//! SENSOR_DATA (0xB7) starts with the active-channel mask, then one `i16` per set bit, highest
//! bit first (bit 0 is unused). Units after scaling: angles in **radians** (`_rad`), rates in
//! rad/s (`_radps`), magnetic field in tesla (`_t`), acceleration in m/s² (`_mps2`). The
//! accelerometer scale differs between sources (0.106812 mg/LSB or 0.15387 mg/LSB): it is set
//! in [`Chr6dmConfig`], default [`ACCEL_SCALE_MG_A`].

use serde::{Deserialize, Serialize};

use crate::args::{self, InvalidArgument};
use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};

/// Largest frame: N is one byte.
pub const MAX_FRAME: usize = 255 + 7;
/// Largest data block kept for packets decoded generically ([`Chr6dmMessage::Other`]).
pub const MAX_OTHER_DATA: usize = 64;

/// Packet type: SET_ACTIVE_CHANNELS (host → device).
pub const PT_SET_ACTIVE_CHANNELS: u8 = 0x80;
/// Packet type: SET_SILENT_MODE.
pub const PT_SET_SILENT_MODE: u8 = 0x81;
/// Packet type: SET_BROADCAST_MODE.
pub const PT_SET_BROADCAST_MODE: u8 = 0x82;
/// Packet type: COMMAND_COMPLETE.
pub const PT_COMMAND_COMPLETE: u8 = 0xB0;
/// Packet type: COMMAND_FAILED.
pub const PT_COMMAND_FAILED: u8 = 0xB1;
/// Packet type: BAD_CHECKSUM.
pub const PT_BAD_CHECKSUM: u8 = 0xB2;
/// Packet type: BAD_DATA_LENGTH.
pub const PT_BAD_DATA_LENGTH: u8 = 0xB3;
/// Packet type: UNRECOGNIZED_PACKET.
pub const PT_UNRECOGNIZED_PACKET: u8 = 0xB4;
/// Packet type: BUFFER_OVERFLOW.
pub const PT_BUFFER_OVERFLOW: u8 = 0xB5;
/// Packet type: STATUS_REPORT.
pub const PT_STATUS_REPORT: u8 = 0xB6;
/// Packet type: SENSOR_DATA.
pub const PT_SENSOR_DATA: u8 = 0xB7;

/// Accelerometer scale of most drivers, mg per LSB.
pub const ACCEL_SCALE_MG_A: f64 = 0.106812;
/// Accelerometer scale of two other drivers, mg per LSB.
pub const ACCEL_SCALE_MG_B: f64 = 0.15387;
/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;

/// Parser settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Chr6dmConfig {
    /// Accelerometer scale, mg per LSB (sources disagree; see [`ACCEL_SCALE_MG_A`] and
    /// [`ACCEL_SCALE_MG_B`]).
    pub accel_scale_mg: f64,
}

impl Default for Chr6dmConfig {
    fn default() -> Self {
        Chr6dmConfig {
            accel_scale_mg: ACCEL_SCALE_MG_A,
        }
    }
}

impl Chr6dmConfig {
    /// A configuration with `accel_scale_mg` mg per LSB, which must be positive and finite.
    ///
    /// ```
    /// use braver_io::chr6dm::Chr6dmConfig;
    /// assert!(Chr6dmConfig::new(0.15387).is_ok());
    /// let e = Chr6dmConfig::new(f64::NAN).unwrap_err();
    /// assert_eq!(e.to_string(), "accel_scale_mg must be a positive finite number, got NaN");
    /// ```
    pub fn new(accel_scale_mg: f64) -> Result<Self, InvalidArgument> {
        Ok(Chr6dmConfig {
            accel_scale_mg: args::positive_finite("accel_scale_mg", accel_scale_mg)?,
        })
    }

    /// SI value of one LSB of each channel, in channel order (see [`CHANNELS`]).
    pub fn scales(&self) -> [f64; 15] {
        const RAD: f64 = core::f64::consts::PI / 180.0;
        let ang = 0.0109863 * RAD;
        let angr = 0.0137329 * RAD;
        let mag = 0.061035e-3 * 1e-4; // mGauss → gauss → tesla
        let gyro = 0.01812 * RAD;
        let acc = self.accel_scale_mg * 1e-3 * G0;
        [
            ang, ang, ang, angr, angr, angr, mag, mag, mag, gyro, gyro, gyro, acc, acc, acc,
        ]
    }
}

/// Channel names in wire order: channel `i` is mask bit `15 - i`.
pub const CHANNELS: [&str; 15] = [
    "yaw_rad",
    "pitch_rad",
    "roll_rad",
    "yaw_rate_radps",
    "pitch_rate_radps",
    "roll_rate_radps",
    "mag_x_t",
    "mag_y_t",
    "mag_z_t",
    "gyro_x_radps",
    "gyro_y_radps",
    "gyro_z_radps",
    "accel_x_mps2",
    "accel_y_mps2",
    "accel_z_mps2",
];

/// Mask bit of channel `i` (0 = yaw … 14 = accel z).
pub const fn channel_bit(i: usize) -> u16 {
    1 << (15 - i)
}

/// A SENSOR_DATA packet: the active-channel mask and raw counts, with the SI value of each
/// active channel from the accessors ([`SensorData::roll_rad`], …, or [`SensorData::value`]).
///
/// Kept as counts (48 bytes) so that a packet moves cheaply through the parser; serialised
/// (JSON, Python) it also carries every channel's SI value under the names in [`CHANNELS`].
///
/// Read back (JSON, Python) it takes the counts (`raw`), the SI values by channel name, or
/// both: SI values alone are rounded to the nearest count; given beside `raw`, each must be the
/// value its count gives (to half a count). A channel outside `mask`, an unknown name, or an
/// SI value past the count's `i16` range is refused by name, never ignored.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "SensorDataFields")]
pub struct SensorData {
    /// Active-channel mask as sent (bit 0 unused).
    pub mask: u16,
    /// Raw counts per channel in [`CHANNELS`] order; 0 for inactive channels.
    pub raw: [i16; 15],
    /// Accelerometer scale the packet was decoded with, mg per LSB.
    #[serde(default = "default_accel_scale")]
    pub accel_scale_mg: f64,
}

fn default_accel_scale() -> f64 {
    ACCEL_SCALE_MG_A
}

/// [`SensorData`] as it is read back: the counts, the SI values by channel name, or both.
#[derive(Deserialize)]
struct SensorDataFields {
    mask: u16,
    #[serde(default)]
    raw: Option<[i16; 15]>,
    #[serde(default = "default_accel_scale")]
    accel_scale_mg: f64,
    #[serde(flatten)]
    si: std::collections::BTreeMap<String, Option<f64>>,
}

impl TryFrom<SensorDataFields> for SensorData {
    type Error = String;

    fn try_from(f: SensorDataFields) -> Result<Self, String> {
        let cfg = Chr6dmConfig::new(f.accel_scale_mg).map_err(|e| e.to_string())?;
        let scales = cfg.scales();
        let mut given = [None; 15];
        for (name, value) in &f.si {
            let Some(i) = CHANNELS.iter().position(|c| c == name) else {
                return Err(format!(
                    "unknown field `{name}` (SensorData has mask, raw, accel_scale_mg and the \
                     channels {})",
                    CHANNELS.join(", ")
                ));
            };
            let Some(v) = *value else { continue };
            if f.mask & channel_bit(i) == 0 {
                return Err(format!("{name} is given but its channel is not in mask"));
            }
            let count = (v / scales[i]).round();
            if !(count.is_finite() && (i16::MIN as f64..=i16::MAX as f64).contains(&count)) {
                return Err(format!(
                    "{name} = {} is past what the channel's i16 counts carry (±{})",
                    crate::args::Shown(v),
                    crate::args::Shown(i16::MAX as f64 * scales[i])
                ));
            }
            given[i] = Some((v, count as i16));
        }
        let Some(raw) = f.raw else {
            let counts = core::array::from_fn(|i| given[i].map_or(0, |(_, c)| c));
            return Ok(SensorData::from_raw(f.mask, counts, &cfg));
        };
        for (i, g) in given.iter().enumerate() {
            if let Some((v, count)) = *g
                && count != raw[i]
            {
                return Err(format!(
                    "{} = {v} is not what raw[{i}] = {} gives ({}): give the counts or the SI \
                     value, or both alike",
                    CHANNELS[i],
                    raw[i],
                    raw[i] as f64 * scales[i]
                ));
            }
        }
        Ok(SensorData {
            mask: f.mask,
            raw,
            accel_scale_mg: cfg.accel_scale_mg,
        })
    }
}

impl Serialize for SensorData {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("SensorData", 3 + CHANNELS.len())?;
        st.serialize_field("mask", &self.mask)?;
        st.serialize_field("raw", &self.raw)?;
        st.serialize_field("accel_scale_mg", &self.accel_scale_mg)?;
        for (i, name) in CHANNELS.iter().enumerate() {
            st.serialize_field(name, &self.value(i))?;
        }
        st.end()
    }
}

macro_rules! channel_accessors {
    ($($(#[$doc:meta])* $name:ident = $i:expr;)*) => {
        $(
            $(#[$doc])*
            pub fn $name(&self) -> Option<f64> {
                self.value($i)
            }
        )*
    };
}

impl SensorData {
    /// Builds the packet from raw counts (inactive channels are ignored and kept as 0).
    pub fn from_raw(mask: u16, raw: [i16; 15], cfg: &Chr6dmConfig) -> Self {
        let mut kept = [0i16; 15];
        for (i, k) in kept.iter_mut().enumerate() {
            if mask & channel_bit(i) != 0 {
                *k = raw[i];
            }
        }
        SensorData {
            mask,
            raw: kept,
            accel_scale_mg: cfg.accel_scale_mg,
        }
    }

    /// Builds the packet from SI values (channel order of [`CHANNELS`]), rounding each to the
    /// nearest count and saturating at the `i16` range; only channels in `mask` are used.
    ///
    /// ```
    /// use braver_io::chr6dm::{Chr6dmConfig, SensorData, channel_bit};
    /// let cfg = Chr6dmConfig::default();
    /// let mut si = [0.0; 15];
    /// si[2] = 0.1; // roll, rad
    /// let d = SensorData::from_si(channel_bit(2), &si, &cfg);
    /// assert!((d.roll_rad().unwrap() - 0.1).abs() < 0.0002);
    /// assert_eq!(d.yaw_rad(), None);
    /// ```
    pub fn from_si(mask: u16, si: &[f64; 15], cfg: &Chr6dmConfig) -> Self {
        let scales = cfg.scales();
        let mut raw = [0i16; 15];
        for i in 0..15 {
            raw[i] = (si[i] / scales[i]).round() as i16;
        }
        Self::from_raw(mask, raw, cfg)
    }

    /// SI value of channel `i` ([`CHANNELS`] order), `None` when inactive or out of range.
    #[inline]
    pub fn value(&self, i: usize) -> Option<f64> {
        if i >= 15 || self.mask & channel_bit(i) == 0 {
            return None;
        }
        let scale = Chr6dmConfig {
            accel_scale_mg: self.accel_scale_mg,
        }
        .scales()[i];
        Some(self.raw[i] as f64 * scale)
    }

    /// Every channel's SI value in [`CHANNELS`] order.
    pub fn si(&self) -> [Option<f64>; 15] {
        core::array::from_fn(|i| self.value(i))
    }

    channel_accessors! {
        /// Yaw, rad.
        yaw_rad = 0;
        /// Pitch, rad.
        pitch_rad = 1;
        /// Roll, rad.
        roll_rad = 2;
        /// Yaw rate, rad/s.
        yaw_rate_radps = 3;
        /// Pitch rate, rad/s.
        pitch_rate_radps = 4;
        /// Roll rate, rad/s.
        roll_rate_radps = 5;
        /// Magnetic field x, T.
        mag_x_t = 6;
        /// Magnetic field y, T.
        mag_y_t = 7;
        /// Magnetic field z, T.
        mag_z_t = 8;
        /// Gyro x, rad/s.
        gyro_x_radps = 9;
        /// Gyro y, rad/s.
        gyro_y_radps = 10;
        /// Gyro z, rad/s.
        gyro_z_radps = 11;
        /// Acceleration x, m/s².
        accel_x_mps2 = 12;
        /// Acceleration y, m/s².
        accel_y_mps2 = 13;
        /// Acceleration z, m/s².
        accel_z_mps2 = 14;
    }

    /// Number of data bytes: 2 + 2 per active channel.
    pub fn data_len(&self) -> usize {
        2 + 2 * (self.mask & 0xFFFE).count_ones() as usize
    }
}

/// A decoded CHR-6dm packet, in either direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum Chr6dmMessage {
    /// SENSOR_DATA (0xB7).
    SensorData(SensorData),
    /// COMMAND_COMPLETE (0xB0) for the command with packet type `pt`.
    CommandComplete {
        /// Packet type of the completed command.
        pt: u8,
    },
    /// COMMAND_FAILED (0xB1) for the command with packet type `pt`.
    CommandFailed {
        /// Packet type of the failed command.
        pt: u8,
    },
    /// BAD_CHECKSUM (0xB2): the device received a command with a bad checksum.
    BadChecksum,
    /// BAD_DATA_LENGTH (0xB3).
    BadDataLength,
    /// UNRECOGNIZED_PACKET (0xB4).
    UnrecognizedPacket,
    /// BUFFER_OVERFLOW (0xB5).
    BufferOverflow,
    /// STATUS_REPORT (0xB6): self-test result.
    StatusReport {
        /// Failure bits: 0–2 accel x/y/z, 3–5 gyro x/y/z (0 = all passed).
        failures: u8,
    },
    /// SET_ACTIVE_CHANNELS (0x80, host → device).
    SetActiveChannels {
        /// Channel mask.
        mask: u16,
    },
    /// SET_SILENT_MODE (0x81, host → device).
    SetSilentMode,
    /// SET_BROADCAST_MODE (0x82, host → device).
    SetBroadcastMode {
        /// Rate byte x: rate = 20 + x·280/255 Hz.
        rate_byte: u8,
    },
    /// Any other documented packet (settings, calibration, configuration reports), undecoded.
    Other {
        /// Packet type.
        pt: u8,
        /// Data length.
        len: u8,
        /// The first `len` bytes are the data.
        #[serde(with = "other_data")]
        data: [u8; MAX_OTHER_DATA],
    },
}

/// The CHR-6dm checksum: the 16-bit sum of `bytes`.
pub fn checksum(bytes: &[u8]) -> u16 {
    // Summed in u32 (at most 262 bytes, no overflow) so that the loop vectorises.
    bytes.iter().map(|&b| b as u32).sum::<u32>() as u16
}

mod other_data {
    use super::MAX_OTHER_DATA;
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(d: &[u8; MAX_OTHER_DATA], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(d)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[u8; MAX_OTHER_DATA], D::Error> {
        let v: Vec<u8> = Vec::deserialize(d)?;
        let mut out = [0u8; MAX_OTHER_DATA];
        let n = v.len().min(MAX_OTHER_DATA);
        out[..n].copy_from_slice(&v[..n]);
        Ok(out)
    }
}

/// Broadcast rate in Hz for a SET_BROADCAST_MODE byte.
pub fn broadcast_rate_hz(rate_byte: u8) -> f64 {
    20.0 + rate_byte as f64 * 280.0 / 255.0
}

/// The SET_BROADCAST_MODE byte whose rate is nearest `hz` (clamped to 20..300 Hz).
pub fn broadcast_rate_byte(hz: f64) -> u8 {
    ((hz - 20.0) * 255.0 / 280.0).round().clamp(0.0, 255.0) as u8
}

fn is_documented(pt: u8) -> bool {
    matches!(pt, 0x01..=0x12 | 0x80..=0x97 | 0xA0 | 0xB0..=0xC8)
}

/// Errors of the CHR-6dm encoder.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EncodeError {
    /// An argument is outside what the device accepts.
    #[error(transparent)]
    Invalid(#[from] InvalidArgument),
    /// The output buffer is too small.
    #[error("output buffer of {have} bytes is too small for a {need}-byte CHR-6dm packet")]
    BufferTooSmall {
        /// Bytes needed.
        need: usize,
        /// Bytes available.
        have: usize,
    },
    /// `Other.len` is larger than [`MAX_OTHER_DATA`].
    #[error("CHR-6dm data length {0} is larger than {MAX_OTHER_DATA}")]
    DataTooLong(usize),
}

/// Writes a complete packet of type `pt` with `data` into `out`, returning its length.
///
/// ```
/// let mut out = [0u8; 16];
/// let n = braver_io::chr6dm::write_packet(0x82, &[0xFF], &mut out).unwrap();
/// assert_eq!(&out[..n], &[b's', b'n', b'p', 0x82, 1, 0xFF, 0x02, 0xD3]);
/// ```
pub fn write_packet(pt: u8, data: &[u8], out: &mut [u8]) -> Result<usize, EncodeError> {
    if data.len() > 255 {
        return Err(EncodeError::DataTooLong(data.len()));
    }
    let need = data.len() + 7;
    if out.len() < need {
        return Err(EncodeError::BufferTooSmall {
            need,
            have: out.len(),
        });
    }
    out[..3].copy_from_slice(b"snp");
    out[3] = pt;
    out[4] = data.len() as u8;
    out[5..5 + data.len()].copy_from_slice(data);
    let sum = checksum(&out[..5 + data.len()]);
    out[5 + data.len()..need].copy_from_slice(&sum.to_be_bytes());
    Ok(need)
}

impl Chr6dmMessage {
    /// Packet type byte.
    pub fn packet_type(&self) -> u8 {
        match self {
            Chr6dmMessage::SensorData(_) => PT_SENSOR_DATA,
            Chr6dmMessage::CommandComplete { .. } => PT_COMMAND_COMPLETE,
            Chr6dmMessage::CommandFailed { .. } => PT_COMMAND_FAILED,
            Chr6dmMessage::BadChecksum => PT_BAD_CHECKSUM,
            Chr6dmMessage::BadDataLength => PT_BAD_DATA_LENGTH,
            Chr6dmMessage::UnrecognizedPacket => PT_UNRECOGNIZED_PACKET,
            Chr6dmMessage::BufferOverflow => PT_BUFFER_OVERFLOW,
            Chr6dmMessage::StatusReport { .. } => PT_STATUS_REPORT,
            Chr6dmMessage::SetActiveChannels { .. } => PT_SET_ACTIVE_CHANNELS,
            Chr6dmMessage::SetSilentMode => PT_SET_SILENT_MODE,
            Chr6dmMessage::SetBroadcastMode { .. } => PT_SET_BROADCAST_MODE,
            Chr6dmMessage::Other { pt, .. } => *pt,
        }
    }

    /// A short name, e.g. `"SENSOR_DATA"`.
    pub fn name(&self) -> &'static str {
        match self {
            Chr6dmMessage::SensorData(_) => "SENSOR_DATA",
            Chr6dmMessage::CommandComplete { .. } => "COMMAND_COMPLETE",
            Chr6dmMessage::CommandFailed { .. } => "COMMAND_FAILED",
            Chr6dmMessage::BadChecksum => "BAD_CHECKSUM",
            Chr6dmMessage::BadDataLength => "BAD_DATA_LENGTH",
            Chr6dmMessage::UnrecognizedPacket => "UNRECOGNIZED_PACKET",
            Chr6dmMessage::BufferOverflow => "BUFFER_OVERFLOW",
            Chr6dmMessage::StatusReport { .. } => "STATUS_REPORT",
            Chr6dmMessage::SetActiveChannels { .. } => "SET_ACTIVE_CHANNELS",
            Chr6dmMessage::SetSilentMode => "SET_SILENT_MODE",
            Chr6dmMessage::SetBroadcastMode { .. } => "SET_BROADCAST_MODE",
            Chr6dmMessage::Other { .. } => "OTHER",
        }
    }

    fn decode(pt: u8, d: &[u8], cfg: &Chr6dmConfig) -> Result<Self, DecodeError> {
        let fixed = |n: usize| {
            if d.len() == n {
                Ok(())
            } else {
                Err(DecodeError::BadLength)
            }
        };
        Ok(match pt {
            PT_SENSOR_DATA => {
                if d.len() < 2 {
                    return Err(DecodeError::BadLength);
                }
                let mask = u16::from_be_bytes([d[0], d[1]]);
                let n = (mask & 0xFFFE).count_ones() as usize;
                fixed(2 + 2 * n)?;
                let mut raw = [0i16; 15];
                let mut at = 2;
                for (i, r) in raw.iter_mut().enumerate() {
                    if mask & channel_bit(i) != 0 {
                        *r = i16::from_be_bytes([d[at], d[at + 1]]);
                        at += 2;
                    }
                }
                Chr6dmMessage::SensorData(SensorData::from_raw(mask, raw, cfg))
            }
            PT_COMMAND_COMPLETE => {
                fixed(1)?;
                Chr6dmMessage::CommandComplete { pt: d[0] }
            }
            PT_COMMAND_FAILED => {
                fixed(1)?;
                Chr6dmMessage::CommandFailed { pt: d[0] }
            }
            PT_BAD_CHECKSUM
            | PT_BAD_DATA_LENGTH
            | PT_UNRECOGNIZED_PACKET
            | PT_BUFFER_OVERFLOW
            | PT_SET_SILENT_MODE => {
                fixed(0)?;
                match pt {
                    PT_BAD_CHECKSUM => Chr6dmMessage::BadChecksum,
                    PT_BAD_DATA_LENGTH => Chr6dmMessage::BadDataLength,
                    PT_UNRECOGNIZED_PACKET => Chr6dmMessage::UnrecognizedPacket,
                    PT_BUFFER_OVERFLOW => Chr6dmMessage::BufferOverflow,
                    _ => Chr6dmMessage::SetSilentMode,
                }
            }
            PT_STATUS_REPORT => {
                fixed(1)?;
                Chr6dmMessage::StatusReport { failures: d[0] }
            }
            PT_SET_ACTIVE_CHANNELS => {
                fixed(2)?;
                Chr6dmMessage::SetActiveChannels {
                    mask: u16::from_be_bytes([d[0], d[1]]),
                }
            }
            PT_SET_BROADCAST_MODE => {
                fixed(1)?;
                Chr6dmMessage::SetBroadcastMode { rate_byte: d[0] }
            }
            pt if is_documented(pt) => {
                if d.len() > MAX_OTHER_DATA {
                    return Err(DecodeError::BadLength);
                }
                let mut data = [0u8; MAX_OTHER_DATA];
                data[..d.len()].copy_from_slice(d);
                Chr6dmMessage::Other {
                    pt,
                    len: d.len() as u8,
                    data,
                }
            }
            _ => return Err(DecodeError::Unknown),
        })
    }

    /// Encodes the complete packet into `out`, returning its length. SENSOR_DATA is written
    /// from its raw counts.
    ///
    /// ```
    /// use braver_io::chr6dm::{Chr6dmMessage, Chr6dmParser};
    /// let cmd = Chr6dmMessage::SetActiveChannels { mask: 0xFFFE };
    /// let mut out = [0u8; 16];
    /// let n = cmd.encode(&mut out).unwrap();
    /// let mut input = &out[..n];
    /// assert_eq!(Chr6dmParser::default().next(&mut input), Some(cmd));
    /// ```
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        let mut d = [0u8; 64];
        let n = match self {
            Chr6dmMessage::SensorData(s) => {
                d[..2].copy_from_slice(&s.mask.to_be_bytes());
                let mut at = 2;
                for i in 0..15 {
                    if s.mask & channel_bit(i) != 0 {
                        d[at..at + 2].copy_from_slice(&s.raw[i].to_be_bytes());
                        at += 2;
                    }
                }
                at
            }
            Chr6dmMessage::CommandComplete { pt } | Chr6dmMessage::CommandFailed { pt } => {
                d[0] = *pt;
                1
            }
            Chr6dmMessage::StatusReport { failures } => {
                d[0] = *failures;
                1
            }
            Chr6dmMessage::SetActiveChannels { mask } => {
                d[..2].copy_from_slice(&mask.to_be_bytes());
                2
            }
            Chr6dmMessage::SetBroadcastMode { rate_byte } => {
                d[0] = *rate_byte;
                1
            }
            Chr6dmMessage::Other { len, data, .. } => {
                let len = *len as usize;
                if len > MAX_OTHER_DATA {
                    return Err(EncodeError::DataTooLong(len));
                }
                d[..len].copy_from_slice(&data[..len]);
                len
            }
            Chr6dmMessage::BadChecksum
            | Chr6dmMessage::BadDataLength
            | Chr6dmMessage::UnrecognizedPacket
            | Chr6dmMessage::BufferOverflow
            | Chr6dmMessage::SetSilentMode => 0,
        };
        write_packet(self.packet_type(), &d[..n], out)
    }

    /// Encodes into a new vector (convenience for tests and tools).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = [0u8; 64 + 7];
        let n = self.encode(&mut out).unwrap_or(0);
        out[..n].to_vec()
    }
}

/// The start-up commands: SET_ACTIVE_CHANNELS with `mask`, then SET_BROADCAST_MODE at the
/// rate nearest `rate_hz`, which must be within the device's 20..=300 Hz. Returns the bytes
/// written to `out`.
pub fn startup_commands(mask: u16, rate_hz: f64, out: &mut [u8]) -> Result<usize, EncodeError> {
    args::in_range(
        "rate_hz",
        rate_hz,
        20.0,
        300.0,
        "a broadcast rate within 20..=300 Hz",
    )?;
    let n = Chr6dmMessage::SetActiveChannels { mask }.encode(out)?;
    let m = Chr6dmMessage::SetBroadcastMode {
        rate_byte: broadcast_rate_byte(rate_hz),
    }
    .encode(&mut out[n..])?;
    Ok(n + m)
}

/// The CHR-6dm protocol for the [`Framer`], holding the scale settings.
#[derive(Debug, Clone, Copy, Default)]
pub struct Chr6dm {
    /// Scale settings used to convert SENSOR_DATA.
    pub config: Chr6dmConfig,
}

impl Protocol for Chr6dm {
    type Message = Chr6dmMessage;
    const MAX_FRAME: usize = MAX_FRAME;

    fn is_sync(b: u8) -> bool {
        b == b's'
    }

    fn classify(w: &[u8]) -> Verdict {
        if w.len() < 3 {
            return Verdict::NeedMore(3);
        }
        if w[1] != b'n' || w[2] != b'p' {
            return Verdict::Reject(Reject::NotAFrame);
        }
        if w.len() < 5 {
            return Verdict::NeedMore(5);
        }
        let n = w[4] as usize;
        let total = n + 7;
        if w.len() < total {
            return Verdict::NeedMore(total);
        }
        if checksum(&w[..5 + n]) != u16::from_be_bytes([w[5 + n], w[6 + n]]) {
            return Verdict::Reject(Reject::Checksum);
        }
        Verdict::Frame(total)
    }

    fn decode(&self, frame: &[u8]) -> Result<Chr6dmMessage, DecodeError> {
        Chr6dmMessage::decode(frame[3], &frame[5..frame.len() - 2], &self.config)
    }
}

/// A streaming CHR-6dm parser.
///
/// ```
/// use braver_io::chr6dm::{Chr6dm, Chr6dmConfig, Chr6dmParser, ACCEL_SCALE_MG_B};
/// let parser = Chr6dmParser::new(Chr6dm { config: Chr6dmConfig { accel_scale_mg: ACCEL_SCALE_MG_B } });
/// assert_eq!(parser.protocol().config.accel_scale_mg, 0.15387);
/// ```
pub type Chr6dmParser = Framer<Chr6dm, MAX_FRAME>;

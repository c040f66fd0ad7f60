//! TBS Crossfire serial protocol (CRSF), which ExpressLRS and Crossfire receivers speak to a
//! flight controller: a streaming parser of its RC channels and link statistics frames, and
//! their encoders.
//!
//! The line is 420 000 baud, 8N1, not inverted (3.3 V logic: a Pi's UART takes it directly;
//! the PL011 at `/dev/ttyAMA0` reaches 420 000 baud from its 48 MHz clock within 0.8 %). A
//! frame is
//!
//! ```text
//! address | length | type | payload (length − 2 bytes) | CRC8
//! ```
//!
//! with `length` counting type, payload and CRC (2..=62, so a frame is at most 64 bytes), and
//! the CRC the CRC-8/DVB-S2 (polynomial 0xD5, initial 0) of type and payload. The address
//! (sync) byte is the destination: 0xC8 (flight controller, what a receiver sends), 0xEA
//! (handset), 0xEC (receiver), 0xEE (transmitter module); all four are accepted.
//!
//! - `RC_CHANNELS_PACKED` (0x16): 16 channels of 11 bits, LSB first, in 22 bytes, packed as
//!   S.BUS's ([`crate::sbus::unpack_channels`]); 172..1811 for ±100 %, 992 at centre
//!   (988..2012 µs, [`crate::sbus::raw_to_us`]).
//! - `LINK_STATISTICS` (0x14), 10 bytes: uplink RSSI of both antennas (−dBm), uplink link
//!   quality (%), uplink SNR (dB), active antenna, RF mode, uplink power (an index), downlink
//!   RSSI, link quality and SNR.
//!
//! CRSF carries no failsafe flag: a receiver that loses the radio stops sending channels (its
//! "no pulses" failsafe) and reports an uplink link quality of 0. [`CrsfLinkStatistics::link_lost`]
//! says the latter; the missing channel frames are the flight core's RC time-out.
//!
//! A frame with a bad CRC is counted (`checksum_errors`) and the parser resyncs at the next
//! address byte; a known type with the wrong length is counted as `bad_length`; other types
//! (telemetry, parameters) are consumed and counted as `unknown_messages`.
//!
//! Reference: the CRSF working group's specification (github.com/crsf-wg/crsf, wiki pages
//! `CRSF_FRAMETYPE_RC_CHANNELS_PACKED` and `CRSF_FRAMETYPE_LINK_STATISTICS`), whose example
//! frame (every channel 992) is a test below, and ExpressLRS's and Betaflight's `crsf.c`.

use serde::Serialize;

use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};
use crate::sbus::{CHANNELS, pack_channels, unpack_channels};

/// Longest frame, bytes (address, length 62, and 62 bytes).
pub const MAX_FRAME: usize = 64;
/// Address of the flight controller: what a receiver sends to.
pub const ADDRESS_FLIGHT_CONTROLLER: u8 = 0xC8;
/// Address of the handset.
pub const ADDRESS_HANDSET: u8 = 0xEA;
/// Address of the receiver.
pub const ADDRESS_RECEIVER: u8 = 0xEC;
/// Address of the transmitter module.
pub const ADDRESS_TRANSMITTER: u8 = 0xEE;
/// Frame type: link statistics.
pub const TYPE_LINK_STATISTICS: u8 = 0x14;
/// Frame type: 16 packed RC channels.
pub const TYPE_RC_CHANNELS_PACKED: u8 = 0x16;
/// Payload of RC_CHANNELS_PACKED, bytes.
pub const RC_PAYLOAD_LEN: usize = 22;
/// Payload of LINK_STATISTICS, bytes.
pub const LINK_PAYLOAD_LEN: usize = 10;
/// Line rate of a receiver's CRSF output, baud.
pub const BAUD: u32 = 420_000;

/// CRC-8/DVB-S2 (polynomial 0xD5, initial value 0, no reflection, no final XOR).
pub fn crc8_dvb_s2(data: &[u8]) -> u8 {
    let mut crc = 0u8;
    for &b in data {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0xD5
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// A LINK_STATISTICS frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct CrsfLinkStatistics {
    /// Uplink RSSI of antenna 1, dBm (negative).
    pub uplink_rssi_1_dbm: i16,
    /// Uplink RSSI of antenna 2, dBm (negative).
    pub uplink_rssi_2_dbm: i16,
    /// Uplink link quality: the share of packets received, %.
    pub uplink_link_quality_pct: u8,
    /// Uplink signal-to-noise ratio, dB.
    pub uplink_snr_db: i8,
    /// The antenna in use (0 or 1).
    pub active_antenna: u8,
    /// The RF mode (packet rate) index.
    pub rf_mode: u8,
    /// The transmitter's power index (0: 0 mW, 1: 10, 2: 25, 3: 100, 4: 500, 5: 1000, 6: 2000,
    /// 7: 250, 8: 50).
    pub uplink_tx_power: u8,
    /// Downlink (telemetry) RSSI, dBm (negative).
    pub downlink_rssi_dbm: i16,
    /// Downlink link quality, %.
    pub downlink_link_quality_pct: u8,
    /// Downlink signal-to-noise ratio, dB.
    pub downlink_snr_db: i8,
}

impl CrsfLinkStatistics {
    /// Whether the receiver reports the radio link lost (uplink link quality 0).
    pub fn link_lost(&self) -> bool {
        self.uplink_link_quality_pct == 0
    }

    fn from_payload(p: &[u8]) -> Self {
        // RSSI is sent as −dBm in an unsigned byte.
        let dbm = |b: u8| -i16::from(b);
        Self {
            uplink_rssi_1_dbm: dbm(p[0]),
            uplink_rssi_2_dbm: dbm(p[1]),
            uplink_link_quality_pct: p[2],
            uplink_snr_db: p[3] as i8,
            active_antenna: p[4],
            rf_mode: p[5],
            uplink_tx_power: p[6],
            downlink_rssi_dbm: dbm(p[7]),
            downlink_link_quality_pct: p[8],
            downlink_snr_db: p[9] as i8,
        }
    }

    fn payload(&self) -> [u8; LINK_PAYLOAD_LEN] {
        let byte = |dbm: i16| (-dbm).clamp(0, 255) as u8;
        [
            byte(self.uplink_rssi_1_dbm),
            byte(self.uplink_rssi_2_dbm),
            self.uplink_link_quality_pct,
            self.uplink_snr_db as u8,
            self.active_antenna,
            self.rf_mode,
            self.uplink_tx_power,
            byte(self.downlink_rssi_dbm),
            self.downlink_link_quality_pct,
            self.downlink_snr_db as u8,
        ]
    }
}

/// A decoded CRSF frame. Serialised tagged like the other parsers' messages:
/// `{"type": "RcChannels", "channels": [...]}`, `{"type": "LinkStatistics", ...}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrsfMessage {
    /// RC_CHANNELS_PACKED: the 16 channels, raw 11-bit values (channel 1 first).
    RcChannels([u16; CHANNELS]),
    /// LINK_STATISTICS.
    LinkStatistics(CrsfLinkStatistics),
}

/// Writes one frame of `frame_type` with `payload` to `out` (which must hold payload + 4
/// bytes); returns its length.
fn write_frame(address: u8, frame_type: u8, payload: &[u8], out: &mut [u8]) -> usize {
    let n = payload.len();
    out[0] = address;
    out[1] = (n + 2) as u8;
    out[2] = frame_type;
    out[3..3 + n].copy_from_slice(payload);
    out[3 + n] = crc8_dvb_s2(&out[2..3 + n]);
    n + 4
}

/// [`CrsfMessage`]'s serialised form.
#[derive(Serialize)]
#[serde(tag = "type")]
enum Tagged<'a> {
    RcChannels { channels: &'a [u16; CHANNELS] },
    LinkStatistics(&'a CrsfLinkStatistics),
}

impl Serialize for CrsfMessage {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            CrsfMessage::RcChannels(channels) => Tagged::RcChannels { channels }.serialize(s),
            CrsfMessage::LinkStatistics(ls) => Tagged::LinkStatistics(ls).serialize(s),
        }
    }
}

impl CrsfMessage {
    /// The frame type's name in the specification (`RC_CHANNELS_PACKED`, `LINK_STATISTICS`).
    pub fn name(&self) -> &'static str {
        match self {
            CrsfMessage::RcChannels(_) => "RC_CHANNELS_PACKED",
            CrsfMessage::LinkStatistics(_) => "LINK_STATISTICS",
        }
    }

    /// The frame to the flight controller (address 0xC8): 26 bytes for channels, 14 for link
    /// statistics, in a 64-byte buffer with its length.
    pub fn to_bytes(&self) -> ([u8; MAX_FRAME], usize) {
        let mut out = [0u8; MAX_FRAME];
        let n = match self {
            CrsfMessage::RcChannels(ch) => write_frame(
                ADDRESS_FLIGHT_CONTROLLER,
                TYPE_RC_CHANNELS_PACKED,
                &pack_channels(ch),
                &mut out,
            ),
            CrsfMessage::LinkStatistics(ls) => write_frame(
                ADDRESS_FLIGHT_CONTROLLER,
                TYPE_LINK_STATISTICS,
                &ls.payload(),
                &mut out,
            ),
        };
        (out, n)
    }

    /// The frame's bytes in a vector (for tests and the simulated receiver, not the loop).
    pub fn to_vec(&self) -> Vec<u8> {
        let (b, n) = self.to_bytes();
        b[..n].to_vec()
    }
}

/// The CRSF protocol for the [`Framer`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Crsf;

impl Protocol for Crsf {
    type Message = CrsfMessage;
    const MAX_FRAME: usize = MAX_FRAME;

    fn is_sync(b: u8) -> bool {
        matches!(
            b,
            ADDRESS_FLIGHT_CONTROLLER | ADDRESS_HANDSET | ADDRESS_RECEIVER | ADDRESS_TRANSMITTER
        )
    }

    fn classify(w: &[u8]) -> Verdict {
        if w.len() < 2 {
            return Verdict::NeedMore(2);
        }
        let len = usize::from(w[1]);
        if !(2..=MAX_FRAME - 2).contains(&len) {
            return Verdict::Reject(Reject::BadLength);
        }
        let total = len + 2;
        if w.len() < total {
            return Verdict::NeedMore(total);
        }
        if crc8_dvb_s2(&w[2..total - 1]) != w[total - 1] {
            return Verdict::Reject(Reject::Checksum);
        }
        Verdict::Frame(total)
    }

    fn decode(&self, frame: &[u8]) -> Result<CrsfMessage, DecodeError> {
        let payload = &frame[3..frame.len() - 1];
        match frame[2] {
            TYPE_RC_CHANNELS_PACKED => {
                let data: &[u8; RC_PAYLOAD_LEN] =
                    payload.try_into().map_err(|_| DecodeError::BadLength)?;
                Ok(CrsfMessage::RcChannels(unpack_channels(data)))
            }
            TYPE_LINK_STATISTICS => {
                if payload.len() != LINK_PAYLOAD_LEN {
                    return Err(DecodeError::BadLength);
                }
                Ok(CrsfMessage::LinkStatistics(
                    CrsfLinkStatistics::from_payload(payload),
                ))
            }
            _ => Err(DecodeError::Unknown),
        }
    }
}

/// A streaming CRSF parser.
pub type CrsfParser = Framer<Crsf, MAX_FRAME>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The CRSF working group's example of RC_CHANNELS_PACKED: every channel at 992 (1500 µs).
    const CENTRED: [u8; 26] = [
        0xC8, 0x18, 0x16, 0xE0, 0x03, 0x1F, 0xF8, 0xC0, 0x07, 0x3E, 0xF0, 0x81, 0x0F, 0x7C, 0xE0,
        0x03, 0x1F, 0xF8, 0xC0, 0x07, 0x3E, 0xF0, 0x81, 0x0F, 0x7C, 0xAD,
    ];

    /// The example frame of the `uf-crsf` crate (`examples/local_simple.rs`): its CRC (0x42)
    /// checks the CRC-8 on other data than the centred frame's.
    const UF_CRSF_EXAMPLE: [u8; 26] = [
        0xC8, 0x18, 0x16, 0x03, 0x1F, 0x58, 0xC0, 0x07, 0x16, 0xB0, 0x80, 0x05, 0x2C, 0x60, 0x01,
        0x0B, 0xF8, 0xC0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0xFC, 0x42,
    ];

    #[test]
    fn messages_serialise_tagged_by_type() {
        let (m, _) = parse(&CENTRED);
        let json = serde_json::to_value(m[0]).unwrap();
        assert_eq!(json["type"], "RcChannels");
        assert_eq!(json["channels"], serde_json::json!([992u16; 16].to_vec()));
        assert_eq!(m[0].name(), "RC_CHANNELS_PACKED");
        let ls = CrsfMessage::LinkStatistics(CrsfLinkStatistics {
            uplink_link_quality_pct: 100,
            uplink_rssi_1_dbm: -60,
            ..Default::default()
        });
        let json = serde_json::to_value(ls).unwrap();
        assert_eq!(json["type"], "LinkStatistics");
        assert_eq!(json["uplink_link_quality_pct"], 100);
        assert_eq!(json["uplink_rssi_1_dbm"], -60);
        assert_eq!(ls.name(), "LINK_STATISTICS");
    }

    fn parse(bytes: &[u8]) -> (Vec<CrsfMessage>, crate::Counters) {
        let mut p = CrsfParser::default();
        let mut out = Vec::new();
        p.feed(bytes, |m| out.push(m));
        (out, *p.counters())
    }

    #[test]
    fn the_published_frames_decode_and_the_encoder_rebuilds_them() {
        let (msgs, c) = parse(&CENTRED);
        assert_eq!(msgs, [CrsfMessage::RcChannels([992; 16])]);
        assert_eq!(c.checksum_errors, 0);
        assert_eq!(CrsfMessage::RcChannels([992; 16]).to_vec(), CENTRED);
        let (msgs, c) = parse(&UF_CRSF_EXAMPLE);
        assert_eq!(c.messages, 1);
        let CrsfMessage::RcChannels(ch) = msgs[0] else {
            panic!("{msgs:?}")
        };
        assert_eq!(CrsfMessage::RcChannels(ch).to_vec(), UF_CRSF_EXAMPLE);
    }

    #[test]
    fn link_statistics_round_trip_and_say_when_the_link_is_lost() {
        let ls = CrsfLinkStatistics {
            uplink_rssi_1_dbm: -67,
            uplink_rssi_2_dbm: -130,
            uplink_link_quality_pct: 100,
            uplink_snr_db: -5,
            active_antenna: 1,
            rf_mode: 7,
            uplink_tx_power: 3,
            downlink_rssi_dbm: -80,
            downlink_link_quality_pct: 98,
            downlink_snr_db: 9,
        };
        let bytes = CrsfMessage::LinkStatistics(ls).to_vec();
        assert_eq!(bytes.len(), 14);
        assert_eq!(bytes[..3], [0xC8, 12, 0x14]);
        assert_eq!(bytes[3], 67, "RSSI is sent as -dBm");
        let (msgs, _) = parse(&bytes);
        assert_eq!(msgs, [CrsfMessage::LinkStatistics(ls)]);
        assert!(!ls.link_lost());
        let lost = CrsfLinkStatistics {
            uplink_link_quality_pct: 0,
            ..ls
        };
        assert!(lost.link_lost());
    }

    #[test]
    fn bad_frames_are_counted_and_skipped() {
        let mut stream = Vec::new();
        let mut bad_crc = CENTRED;
        bad_crc[10] ^= 0x40;
        stream.extend_from_slice(&bad_crc);
        // An RC frame one byte short (a known type with the wrong length, good CRC).
        let mut short = vec![0xC8, 23, 0x16];
        short.extend_from_slice(&[0u8; 21]);
        short.push(crc8_dvb_s2(&short[2..]));
        stream.extend_from_slice(&short);
        // A frame of another type (GPS telemetry, 0x02), consumed.
        let mut other = vec![0xC8, 17, 0x02];
        other.extend_from_slice(&[1u8; 15]);
        other.push(crc8_dvb_s2(&other[2..]));
        stream.extend_from_slice(&other);
        // An impossible length, then the good frame.
        stream.extend_from_slice(&[0xC8, 0xFF]);
        stream.extend_from_slice(&CENTRED);
        let (msgs, c) = parse(&stream);
        assert_eq!(msgs, [CrsfMessage::RcChannels([992; 16])]);
        assert_eq!(c.checksum_errors, 1);
        assert_eq!(c.bad_length, 2);
        assert_eq!(c.unknown_messages, 1);
        assert_eq!(c.frame_bytes, (other.len() + CENTRED.len()) as u64);
    }

    #[test]
    fn chunking_never_changes_the_output() {
        let mut stream = Vec::new();
        for k in 0..30u16 {
            let mut ch = [992u16; 16];
            ch[3] = k * 60;
            stream.extend(CrsfMessage::RcChannels(ch).to_vec());
            if k % 4 == 0 {
                stream.extend(
                    CrsfMessage::LinkStatistics(CrsfLinkStatistics {
                        uplink_link_quality_pct: k as u8,
                        ..Default::default()
                    })
                    .to_vec(),
                );
            }
            stream.extend_from_slice(&[0xC8, 0xEE, 0x00][..(k % 4) as usize]);
        }
        let (a, ca) = parse(&stream);
        for chunk in [1, 3, 13, 26, 64] {
            let mut p = CrsfParser::default();
            let mut b = Vec::new();
            for part in stream.chunks(chunk) {
                p.feed(part, |m| b.push(m));
            }
            assert_eq!(a, b, "chunk {chunk}");
            assert_eq!(*p.counters(), ca);
        }
        assert_eq!(a.len(), 30 + 8);
    }
}

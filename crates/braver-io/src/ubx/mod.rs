//! u-blox UBX binary protocol: framing, decoding to SI units, and encoding.
//!
//! Frame: `0xB5 0x62 | class | id | length u16 LE | payload | CK_A CK_B`, with a Fletcher-8
//! checksum over class through payload. Decoded: NAV-PVT (92 bytes, and 84 on u-blox 7),
//! NAV-POSLLH, NAV-VELNED, NAV-SOL, NAV-STATUS, ACK-ACK/ACK-NAK, and the CFG-RATE and
//! CFG-MSG commands this crate sends at start-up (so its own encoders can be checked; CFG-MSG
//! in its 3-byte and 8-byte forms), and the empty-payload poll of any of them but ACK.
//!
//! Units: lengths in metres, speeds in m/s, times of week and durations as integer counts as
//! on the wire (`_ms`, `_ns`). Latitude, longitude and headings stay in **degrees** (`_deg`),
//! as GPS consumers (and `foxglove.LocationFix`) expect; use `f64::to_radians` where a
//! consumer needs radians. Encoding rounds each value to the nearest wire count, so
//! `decode(encode(m)) == m` for any message that came from the wire.
//!
//! Each payload is written down once, as a table of its fields (byte offset, name, type, and
//! for a real the wire integer and its scale) from which its struct, decoder and encoder are
//! all generated, so the decoder and the encoder cannot disagree about the wire. The tables
//! are checked at compile time to cover their payload byte for byte.

use serde::{Deserialize, Serialize};

use crate::args::{self, InvalidArgument};
use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};

mod messages;
mod wire;

use messages::{Ack, FIX_TYPES};
pub use messages::{CfgMsg, CfgMsgPorts, CfgRate, NavPosllh, NavPvt, NavSol, NavStatus, NavVelned};

/// First sync byte.
pub const SYNC1: u8 = 0xB5;
/// Second sync byte.
pub const SYNC2: u8 = 0x62;
/// Largest payload accepted; longer length fields are rejected as bad length.
pub const MAX_PAYLOAD: usize = 1024;
/// Largest frame accepted.
pub const MAX_FRAME: usize = MAX_PAYLOAD + 8;

/// Message class NAV.
pub const CLASS_NAV: u8 = 0x01;
/// Message class ACK.
pub const CLASS_ACK: u8 = 0x05;
/// Message class CFG.
pub const CLASS_CFG: u8 = 0x06;
/// NAV-POSLLH message id.
pub const ID_NAV_POSLLH: u8 = 0x02;
/// NAV-STATUS message id.
pub const ID_NAV_STATUS: u8 = 0x03;
/// NAV-SOL message id.
pub const ID_NAV_SOL: u8 = 0x06;
/// NAV-PVT message id.
pub const ID_NAV_PVT: u8 = 0x07;
/// NAV-VELNED message id.
pub const ID_NAV_VELNED: u8 = 0x12;
/// CFG-MSG message id.
pub const ID_CFG_MSG: u8 = 0x01;
/// CFG-RATE message id.
pub const ID_CFG_RATE: u8 = 0x08;

/// The Fletcher-8 checksum (CK_A, CK_B) of `bytes`.
pub fn checksum(bytes: &[u8]) -> (u8, u8) {
    let (mut a, mut b) = (0u8, 0u8);
    for &x in bytes {
        a = a.wrapping_add(x);
        b = b.wrapping_add(a);
    }
    (a, b)
}

/// Shortest measurement period [`startup_config`] asks for: 25 ms (40 Hz, u-blox M8 and later).
pub const MIN_MEAS_RATE_MS: u16 = 25;

/// Errors of the UBX encoders.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EncodeError {
    /// An argument is outside what a receiver accepts.
    #[error(transparent)]
    Invalid(#[from] InvalidArgument),
    /// The output buffer is too small.
    #[error("output buffer of {have} bytes is too small for a {need}-byte UBX frame")]
    BufferTooSmall {
        /// Bytes needed.
        need: usize,
        /// Bytes available.
        have: usize,
    },
    /// The payload is longer than [`MAX_PAYLOAD`].
    #[error("UBX payload of {0} bytes is longer than {MAX_PAYLOAD}")]
    PayloadTooLong(usize),
}

/// Writes a complete UBX frame for `payload` into `out`, returning its length.
///
/// ```
/// let mut out = [0u8; 16];
/// let n = braver_io::ubx::write_frame(0x06, 0x08, &[0xC8, 0, 1, 0, 1, 0], &mut out).unwrap();
/// assert_eq!(&out[..n], &[0xB5, 0x62, 0x06, 0x08, 6, 0, 0xC8, 0, 1, 0, 1, 0, 0xDE, 0x6A]);
/// ```
pub fn write_frame(
    class: u8,
    id: u8,
    payload: &[u8],
    out: &mut [u8],
) -> Result<usize, EncodeError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(EncodeError::PayloadTooLong(payload.len()));
    }
    let need = payload.len() + 8;
    if out.len() < need {
        return Err(EncodeError::BufferTooSmall {
            need,
            have: out.len(),
        });
    }
    out[0] = SYNC1;
    out[1] = SYNC2;
    out[2] = class;
    out[3] = id;
    out[4..6].copy_from_slice(&(payload.len() as u16).to_le_bytes());
    out[6..6 + payload.len()].copy_from_slice(payload);
    let (a, b) = checksum(&out[2..6 + payload.len()]);
    out[6 + payload.len()] = a;
    out[7 + payload.len()] = b;
    Ok(need)
}

/// A decoded UBX message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum UbxMessage {
    /// NAV-PVT.
    NavPvt(NavPvt),
    /// NAV-POSLLH.
    NavPosllh(NavPosllh),
    /// NAV-VELNED.
    NavVelned(NavVelned),
    /// NAV-SOL.
    NavSol(NavSol),
    /// NAV-STATUS.
    NavStatus(NavStatus),
    /// ACK-ACK: the receiver accepted the message `class`/`id`.
    AckAck {
        /// Class of the acknowledged message.
        class: u8,
        /// Id of the acknowledged message.
        id: u8,
    },
    /// ACK-NAK: the receiver rejected the message `class`/`id`.
    AckNak {
        /// Class of the rejected message.
        class: u8,
        /// Id of the rejected message.
        id: u8,
    },
    /// CFG-RATE.
    CfgRate(CfgRate),
    /// CFG-MSG.
    CfgMsg(CfgMsg),
    /// CFG-MSG in its 8-byte form, a rate per port.
    CfgMsgPorts(CfgMsgPorts),
    /// CFG-MSG in its 2-byte form: the poll of one message's rate (the receiver answers with
    /// the 8-byte form).
    CfgMsgPoll {
        /// Class of the message whose rate is asked.
        msg_class: u8,
        /// Id of the message whose rate is asked.
        msg_id: u8,
    },
    /// A poll request: a message this crate decodes, sent with an empty payload to ask the
    /// receiver for it.
    Poll {
        /// Class of the polled message.
        class: u8,
        /// Id of the polled message.
        id: u8,
    },
}

impl UbxMessage {
    /// Message class and id.
    pub fn class_id(&self) -> (u8, u8) {
        match self {
            UbxMessage::NavPvt(_) => (CLASS_NAV, ID_NAV_PVT),
            UbxMessage::NavPosllh(_) => (CLASS_NAV, ID_NAV_POSLLH),
            UbxMessage::NavVelned(_) => (CLASS_NAV, ID_NAV_VELNED),
            UbxMessage::NavSol(_) => (CLASS_NAV, ID_NAV_SOL),
            UbxMessage::NavStatus(_) => (CLASS_NAV, ID_NAV_STATUS),
            UbxMessage::AckAck { .. } => (CLASS_ACK, 0x01),
            UbxMessage::AckNak { .. } => (CLASS_ACK, 0x00),
            UbxMessage::CfgRate(_) => (CLASS_CFG, ID_CFG_RATE),
            UbxMessage::CfgMsg(_) | UbxMessage::CfgMsgPorts(_) | UbxMessage::CfgMsgPoll { .. } => {
                (CLASS_CFG, ID_CFG_MSG)
            }
            UbxMessage::Poll { class, id } => (*class, *id),
        }
    }

    /// The u-blox name of the message, e.g. `"NAV-PVT"`.
    pub fn name(&self) -> &'static str {
        match self {
            UbxMessage::NavPvt(_) => "NAV-PVT",
            UbxMessage::NavPosllh(_) => "NAV-POSLLH",
            UbxMessage::NavVelned(_) => "NAV-VELNED",
            UbxMessage::NavSol(_) => "NAV-SOL",
            UbxMessage::NavStatus(_) => "NAV-STATUS",
            UbxMessage::AckAck { .. } => "ACK-ACK",
            UbxMessage::AckNak { .. } => "ACK-NAK",
            UbxMessage::CfgRate(_) => "CFG-RATE",
            UbxMessage::CfgMsg(_) | UbxMessage::CfgMsgPorts(_) | UbxMessage::CfgMsgPoll { .. } => {
                "CFG-MSG"
            }
            UbxMessage::Poll { .. } => "POLL",
        }
    }

    /// Decodes one payload of class `class`, id `id`.
    pub(crate) fn decode(class: u8, id: u8, p: &[u8]) -> Result<Self, DecodeError> {
        // Every decoded message except ACK can be polled with an empty payload.
        let pollable = matches!(
            (class, id),
            (
                CLASS_NAV,
                ID_NAV_PVT | ID_NAV_POSLLH | ID_NAV_VELNED | ID_NAV_SOL | ID_NAV_STATUS
            ) | (CLASS_CFG, ID_CFG_RATE | ID_CFG_MSG)
        );
        if p.is_empty() && pollable {
            return Ok(UbxMessage::Poll { class, id });
        }
        Ok(match (class, id) {
            (CLASS_NAV, ID_NAV_PVT) => UbxMessage::NavPvt(NavPvt::decode(p)?),
            (CLASS_NAV, ID_NAV_POSLLH) => UbxMessage::NavPosllh(NavPosllh::decode(p)?),
            (CLASS_NAV, ID_NAV_VELNED) => UbxMessage::NavVelned(NavVelned::decode(p)?),
            (CLASS_NAV, ID_NAV_SOL) => UbxMessage::NavSol(NavSol::decode(p)?),
            (CLASS_NAV, ID_NAV_STATUS) => UbxMessage::NavStatus(NavStatus::decode(p)?),
            (CLASS_ACK, 0x01) => {
                let ack = Ack::decode(p)?;
                UbxMessage::AckAck {
                    class: ack.class,
                    id: ack.id,
                }
            }
            (CLASS_ACK, 0x00) => {
                let nak = Ack::decode(p)?;
                UbxMessage::AckNak {
                    class: nak.class,
                    id: nak.id,
                }
            }
            (CLASS_CFG, ID_CFG_RATE) => UbxMessage::CfgRate(CfgRate::decode(p)?),
            (CLASS_CFG, ID_CFG_MSG) if p.len() == CfgMsgPorts::LEN => {
                UbxMessage::CfgMsgPorts(CfgMsgPorts::decode(p)?)
            }
            (CLASS_CFG, ID_CFG_MSG) if p.len() == Ack::LEN => {
                let poll = Ack::decode(p)?;
                UbxMessage::CfgMsgPoll {
                    msg_class: poll.class,
                    msg_id: poll.id,
                }
            }
            (CLASS_CFG, ID_CFG_MSG) => UbxMessage::CfgMsg(CfgMsg::decode(p)?),
            _ => return Err(DecodeError::Unknown),
        })
    }

    /// Length of the payload this message encodes to.
    pub fn payload_len(&self) -> usize {
        match self {
            UbxMessage::NavPvt(m) => m.encoded_len(),
            UbxMessage::NavPosllh(m) => m.encoded_len(),
            UbxMessage::NavVelned(m) => m.encoded_len(),
            UbxMessage::NavSol(m) => m.encoded_len(),
            UbxMessage::NavStatus(m) => m.encoded_len(),
            UbxMessage::AckAck { .. }
            | UbxMessage::AckNak { .. }
            | UbxMessage::CfgMsgPoll { .. } => Ack::LEN,
            UbxMessage::CfgRate(m) => m.encoded_len(),
            UbxMessage::CfgMsg(m) => m.encoded_len(),
            UbxMessage::CfgMsgPorts(m) => m.encoded_len(),
            UbxMessage::Poll { .. } => 0,
        }
    }

    /// Whether every real fits its wire field (see [`UbxMessage::encode`]); the first that
    /// does not, by name.
    fn check_fits(&self) -> Result<(), InvalidArgument> {
        match self {
            UbxMessage::NavPvt(m) => m.check_fits(),
            UbxMessage::NavPosllh(m) => m.check_fits(),
            UbxMessage::NavVelned(m) => m.check_fits(),
            UbxMessage::NavSol(m) => m.check_fits(),
            _ => Ok(()),
        }
    }

    /// Whether the message is one a receiver sends: every real fits its wire field, and the
    /// fields with a defined range are within it (NAV-PVT's date and time, latitude,
    /// longitude, fix type; NAV-STATUS's fix type). The first field that is not, by name:
    /// `month must be a month within 1..=12, got 13`. [`UbxMessage::encode`] checks only what
    /// the wire cannot carry, so that any message read from a receiver encodes back; the
    /// encoders of values from elsewhere (the Python module, tools) call this first.
    pub fn check(&self) -> Result<(), InvalidArgument> {
        self.check_fits()?;
        match self {
            UbxMessage::NavPvt(m) => m.check_ranges(),
            UbxMessage::NavStatus(m) => {
                args::in_range("gps_fix", m.gps_fix.into(), 0.0, 5.0, FIX_TYPES).map(|_| ())
            }
            _ => Ok(()),
        }
    }

    /// [`UbxMessage::check`], then [`UbxMessage::encode`].
    pub fn encode_checked(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        self.check()?;
        self.encode(out)
    }

    /// Encodes the complete frame (sync, header, payload, checksum) into `out`. A real that
    /// its wire count cannot carry (a latitude of 1e308, a NaN speed) is an error naming the
    /// field, not a saturated count; ranges a receiver keeps to are [`UbxMessage::check`]'s.
    ///
    /// ```
    /// use braver_io::ubx::{UbxMessage, UbxParser, CfgRate};
    /// let msg = UbxMessage::CfgRate(CfgRate { meas_rate_ms: 200, nav_rate: 1, time_ref: 1 });
    /// let mut out = [0u8; 64];
    /// let n = msg.encode(&mut out).unwrap();
    /// let mut parser = UbxParser::default();
    /// let mut input = &out[..n];
    /// assert_eq!(parser.next(&mut input), Some(msg));
    /// ```
    pub fn encode(&self, out: &mut [u8]) -> Result<usize, EncodeError> {
        self.check_fits()?;
        // NAV-PVT's is the longest payload encoded here.
        let mut p = [0u8; NavPvt::LEN];
        let n = match self {
            UbxMessage::NavPvt(m) => m.write_payload(&mut p),
            UbxMessage::NavPosllh(m) => m.write_payload(&mut p),
            UbxMessage::NavVelned(m) => m.write_payload(&mut p),
            UbxMessage::NavSol(m) => m.write_payload(&mut p),
            UbxMessage::NavStatus(m) => m.write_payload(&mut p),
            UbxMessage::AckAck { class, id } | UbxMessage::AckNak { class, id } => Ack {
                class: *class,
                id: *id,
            }
            .write_payload(&mut p),
            UbxMessage::CfgMsgPoll { msg_class, msg_id } => Ack {
                class: *msg_class,
                id: *msg_id,
            }
            .write_payload(&mut p),
            UbxMessage::CfgRate(m) => m.write_payload(&mut p),
            UbxMessage::CfgMsg(m) => m.write_payload(&mut p),
            UbxMessage::CfgMsgPorts(m) => m.write_payload(&mut p),
            UbxMessage::Poll { .. } => 0,
        };
        let (class, id) = self.class_id();
        write_frame(class, id, &p[..n], out)
    }

    /// Encodes the complete frame into a new vector (convenience for tests and tools).
    ///
    /// # Panics
    ///
    /// If [`UbxMessage::encode`] refuses the message (a real its wire field cannot carry):
    /// for values not known to fit, call `encode`.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = vec![0u8; self.payload_len() + 8];
        let n = self
            .encode(&mut out)
            .expect("the buffer is sized from payload_len and the reals fit their fields");
        out.truncate(n);
        out
    }
}

/// The start-up configuration for a u-blox receiver: CFG-RATE for `meas_rate_ms`, then CFG-MSG
/// enabling every NAV message this crate decodes (each at one per solution). `meas_rate_ms`
/// is at least [`MIN_MEAS_RATE_MS`].
///
/// Returns the frames concatenated in `out` and their total length.
///
/// ```
/// let mut out = [0u8; 256];
/// let n = braver_io::ubx::startup_config(200, true, &mut out).unwrap();
/// let mut parser = braver_io::ubx::UbxParser::default();
/// let mut count = 0;
/// parser.feed(&out[..n], |_| count += 1);
/// assert_eq!(count, 2); // CFG-RATE and CFG-MSG(NAV-PVT)
/// ```
///
/// With `has_pvt` false (u-blox 6: no NAV-PVT), NAV-POSLLH, NAV-VELNED, NAV-STATUS and NAV-SOL
/// are enabled instead of NAV-PVT.
pub fn startup_config(
    meas_rate_ms: u16,
    has_pvt: bool,
    out: &mut [u8],
) -> Result<usize, EncodeError> {
    if meas_rate_ms < MIN_MEAS_RATE_MS {
        return Err(EncodeError::Invalid(InvalidArgument {
            name: "meas_rate_ms",
            expected: "at least 25 ms (40 Hz, the fastest u-blox receiver)",
            got: meas_rate_ms as f64,
        }));
    }
    let mut n = UbxMessage::CfgRate(CfgRate {
        meas_rate_ms,
        nav_rate: 1,
        time_ref: 1,
    })
    .encode(out)?;
    let pvt: &[u8] = &[ID_NAV_PVT];
    let legacy: &[u8] = &[ID_NAV_POSLLH, ID_NAV_VELNED, ID_NAV_STATUS, ID_NAV_SOL];
    for &msg_id in if has_pvt { pvt } else { legacy } {
        let msg = UbxMessage::CfgMsg(CfgMsg {
            msg_class: CLASS_NAV,
            msg_id,
            rate: 1,
        });
        n += msg.encode(&mut out[n..])?;
    }
    Ok(n)
}

/// The UBX protocol for the [`Framer`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Ubx;

impl Ubx {
    pub(crate) fn classify_frame(w: &[u8]) -> Verdict {
        if w.len() < 2 {
            return Verdict::NeedMore(2);
        }
        if w[1] != SYNC2 {
            return Verdict::Reject(Reject::NotAFrame);
        }
        if w.len() < 6 {
            return Verdict::NeedMore(6);
        }
        let plen = u16::from_le_bytes([w[4], w[5]]) as usize;
        if plen > MAX_PAYLOAD {
            return Verdict::Reject(Reject::BadLength);
        }
        let total = plen + 8;
        if w.len() < total {
            return Verdict::NeedMore(total);
        }
        let (a, b) = checksum(&w[2..6 + plen]);
        if a != w[6 + plen] || b != w[7 + plen] {
            return Verdict::Reject(Reject::Checksum);
        }
        Verdict::Frame(total)
    }

    pub(crate) fn decode_frame(frame: &[u8]) -> Result<UbxMessage, DecodeError> {
        UbxMessage::decode(frame[2], frame[3], &frame[6..frame.len() - 2])
    }
}

impl Protocol for Ubx {
    type Message = UbxMessage;
    const MAX_FRAME: usize = MAX_FRAME;

    fn is_sync(b: u8) -> bool {
        b == SYNC1
    }

    fn classify(window: &[u8]) -> Verdict {
        Self::classify_frame(window)
    }

    fn decode(&self, frame: &[u8]) -> Result<UbxMessage, DecodeError> {
        Self::decode_frame(frame)
    }
}

/// A streaming UBX parser: feed bytes, take out [`UbxMessage`]s.
///
/// ```
/// use braver_io::ubx::{UbxMessage, UbxParser};
/// let ack = UbxMessage::AckAck { class: 0x06, id: 0x08 }.to_bytes();
/// let mut parser = UbxParser::default();
/// let mut out = Vec::new();
/// for b in &ack {
///     // one byte at a time, as from a slow serial port
///     parser.feed(std::slice::from_ref(b), |m| out.push(m));
/// }
/// assert_eq!(out, vec![UbxMessage::AckAck { class: 0x06, id: 0x08 }]);
/// assert_eq!(parser.counters().messages, 1);
/// ```
pub type UbxParser = Framer<Ubx, MAX_FRAME>;

//! Futaba S.BUS, the serial bus of most RC receivers (FrSky, Futaba, many ExpressLRS and
//! Crossfire receivers set to it): a streaming parser and its encoder.
//!
//! The line is 100 000 baud, 8 data bits, even parity, 2 stop bits (8E2), and **inverted**
//! (idle low). A frame is 25 bytes, sent every 14 ms (7 ms in the receivers' fast mode):
//!
//! ```text
//! 0x0F | 22 bytes: 16 channels of 11 bits, LSB first | flags | end byte
//! flags: bit 0 digital channel 17, bit 1 digital channel 18, bit 2 frame lost, bit 3 failsafe
//! end:   0x00 (S.BUS), or 0x04, 0x14, 0x24, 0x34 (S.BUS2: the telemetry slot that follows)
//! ```
//!
//! A channel's raw value is 0..2047; transmitters send 172..1811 for ±100 %, 992 at centre,
//! which is 988..2012 µs and 1500 µs of a servo pulse (`pulse = 880 + raw × 5/8`, the scaling
//! ArduPilot and Betaflight use, and the same as CRSF's: [`raw_to_us`]).
//!
//! S.BUS has no checksum: a candidate frame is one that starts with 0x0F and ends, 24 bytes
//! on, with one of the end bytes. A candidate whose end byte is wrong (a byte lost on the
//! line, or a 0x0F inside the channel data) is counted as `bad_length` and the framer resyncs
//! at the next 0x0F ([`crate::framer`]). `frame lost` is the receiver's flag that this frame
//! repeats the last good one (the radio lost a packet); `failsafe` that the radio link is down
//! and the channels are the receiver's failsafe values (or its last ones).
//!
//! **Wiring on a Raspberry Pi.** The Pi's UARTs (PL011 and mini-UART) cannot invert their RX
//! line, so an inverted S.BUS output needs a hardware inverter in front of GPIO 15 (RXD): one
//! NPN transistor (base through 10 kΩ from the receiver's S.BUS pin, collector to RXD with
//! 10 kΩ pull-up to 3.3 V, emitter to ground) or a 74HC14/74LVC1G04 gate powered at 3.3 V.
//! Some receivers offer an uninverted S.BUS pad (FrSky's "uninverted S.Port/SBUS" pads, the
//! ExpressLRS receivers' `SBUS` output with inversion off, or CRSF instead, which is not
//! inverted: [`crate::crsf`]), which connects directly at 3.3 V logic. The PL011 (`/dev/ttyAMA0`
//! with Bluetooth moved off it) does 100 000 baud 8E2 exactly; the mini-UART has no parity.
//!
//! Reference: the frame layout as decoded by PX4's `sbus.cpp` and ArduPilot's
//! `AP_RCProtocol_SBUS`; the test frame in the tests below is the one of the `sbus` crate's
//! test suite (zklapow/sbus, `tests/parse_tester.rs`).

use serde::Serialize;

use crate::framer::{DecodeError, Framer, Protocol, Reject, Verdict};

/// Length of one frame, bytes.
pub const FRAME_LEN: usize = 25;
/// The start byte.
pub const START: u8 = 0x0F;
/// Analog channels in a frame.
pub const CHANNELS: usize = 16;
/// Largest raw channel value (11 bits).
pub const RAW_MAX: u16 = 2047;
/// Raw value at the centre of the sticks (1500 µs).
pub const RAW_CENTER: u16 = 992;

/// Flag bit: digital channel 17.
pub const FLAG_CH17: u8 = 1 << 0;
/// Flag bit: digital channel 18.
pub const FLAG_CH18: u8 = 1 << 1;
/// Flag bit: the receiver lost this frame and repeats the last good one.
pub const FLAG_FRAME_LOST: u8 = 1 << 2;
/// Flag bit: the receiver is in failsafe (no radio link).
pub const FLAG_FAILSAFE: u8 = 1 << 3;

/// Whether `b` is an end byte of S.BUS or of S.BUS2.
pub fn is_end_byte(b: u8) -> bool {
    b == 0x00 || (b & 0x0F == 0x04 && b >> 4 <= 3)
}

/// The servo pulse of a raw S.BUS or CRSF channel value, µs (`880 + raw × 5/8`: 172 → 987.5,
/// 992 → 1500, 1811 → 2011.9).
pub fn raw_to_us(raw: u16) -> f64 {
    880.0 + f64::from(raw) * 0.625
}

/// The raw value nearest a servo pulse (the inverse of [`raw_to_us`], within 0..=2047; NaN
/// gives the centre).
pub fn us_to_raw(pulse_us: f64) -> u16 {
    if !pulse_us.is_finite() {
        return RAW_CENTER;
    }
    ((pulse_us - 880.0) / 0.625)
        .round()
        .clamp(0.0, f64::from(RAW_MAX)) as u16
}

/// One S.BUS frame (serialised with `"type": "SbusFrame"`, as the other parsers' messages are
/// tagged).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "type")]
pub struct SbusFrame {
    /// The 16 analog channels, raw 11-bit values (channel 1 first).
    pub channels: [u16; CHANNELS],
    /// Digital channel 17.
    pub ch17: bool,
    /// Digital channel 18.
    pub ch18: bool,
    /// The receiver lost this frame (it repeats the last good channels).
    pub frame_lost: bool,
    /// The receiver is in failsafe: the radio link is down.
    pub failsafe: bool,
}

impl Default for SbusFrame {
    /// Every channel centred, no flags.
    fn default() -> Self {
        Self {
            channels: [RAW_CENTER; CHANNELS],
            ch17: false,
            ch18: false,
            frame_lost: false,
            failsafe: false,
        }
    }
}

/// Unpacks 16 channels of 11 bits, LSB first, from 22 bytes (S.BUS and CRSF pack them alike).
pub fn unpack_channels(data: &[u8; 22]) -> [u16; CHANNELS] {
    let mut out = [0u16; CHANNELS];
    let (mut acc, mut bits, mut k) = (0u32, 0u32, 0usize);
    for &b in data {
        acc |= u32::from(b) << bits;
        bits += 8;
        if bits >= 11 {
            out[k] = (acc & 0x7FF) as u16;
            acc >>= 11;
            bits -= 11;
            k += 1;
        }
    }
    out
}

/// Packs 16 channels of 11 bits, LSB first, into 22 bytes (values above 2047 are masked).
pub fn pack_channels(channels: &[u16; CHANNELS]) -> [u8; 22] {
    let mut out = [0u8; 22];
    let (mut acc, mut bits, mut k) = (0u32, 0u32, 0usize);
    for &c in channels {
        acc |= u32::from(c & 0x7FF) << bits;
        bits += 11;
        while bits >= 8 {
            out[k] = acc as u8;
            acc >>= 8;
            bits -= 8;
            k += 1;
        }
    }
    out
}

impl SbusFrame {
    /// Its name in decoders' output (S.BUS has one kind of frame).
    pub fn name(&self) -> &'static str {
        "FRAME"
    }

    /// The frame's 25 bytes (S.BUS end byte 0x00).
    pub fn to_bytes(&self) -> [u8; FRAME_LEN] {
        let mut out = [0u8; FRAME_LEN];
        out[0] = START;
        out[1..23].copy_from_slice(&pack_channels(&self.channels));
        let flag = |on: bool, bit: u8| if on { bit } else { 0 };
        out[23] = flag(self.ch17, FLAG_CH17)
            | flag(self.ch18, FLAG_CH18)
            | flag(self.frame_lost, FLAG_FRAME_LOST)
            | flag(self.failsafe, FLAG_FAILSAFE);
        out
    }

    /// Decodes a 25-byte frame that starts with 0x0F and ends with an end byte; `None`
    /// otherwise.
    pub fn from_bytes(frame: &[u8]) -> Option<Self> {
        if frame.len() != FRAME_LEN || frame[0] != START || !is_end_byte(frame[24]) {
            return None;
        }
        let mut data = [0u8; 22];
        data.copy_from_slice(&frame[1..23]);
        let flags = frame[23];
        Some(Self {
            channels: unpack_channels(&data),
            ch17: flags & FLAG_CH17 != 0,
            ch18: flags & FLAG_CH18 != 0,
            frame_lost: flags & FLAG_FRAME_LOST != 0,
            failsafe: flags & FLAG_FAILSAFE != 0,
        })
    }

    /// The channels as servo pulses, µs ([`raw_to_us`]).
    pub fn pulses_us(&self) -> [f64; CHANNELS] {
        self.channels.map(raw_to_us)
    }
}

/// The S.BUS protocol for the [`Framer`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Sbus;

impl Protocol for Sbus {
    type Message = SbusFrame;
    const MAX_FRAME: usize = FRAME_LEN;

    fn is_sync(b: u8) -> bool {
        b == START
    }

    fn classify(w: &[u8]) -> Verdict {
        if w.len() < FRAME_LEN {
            return Verdict::NeedMore(FRAME_LEN);
        }
        if !is_end_byte(w[FRAME_LEN - 1]) {
            // No checksum: the end byte is the frame's only check.
            return Verdict::Reject(Reject::BadLength);
        }
        Verdict::Frame(FRAME_LEN)
    }

    fn decode(&self, frame: &[u8]) -> Result<SbusFrame, DecodeError> {
        SbusFrame::from_bytes(frame).ok_or(DecodeError::BadLength)
    }
}

/// A streaming S.BUS parser.
pub type SbusParser = Framer<Sbus, FRAME_LEN>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The test frame of the `sbus` crate (zklapow/sbus, `tests/parse_tester.rs`), after one
    /// byte of garbage: digital channels 17 and 18 set.
    const PUBLISHED: [u8; 26] = [
        0x00, 0x0F, 0xE0, 0x03, 0x1F, 0x58, 0xC0, 0x07, 0x16, 0xB0, 0x80, 0x05, 0x2C, 0x60, 0x01,
        0x0B, 0xF8, 0xC0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 0x00,
    ];

    #[test]
    fn the_published_frame_decodes_to_its_published_channels() {
        let mut p = SbusParser::default();
        let mut frames = Vec::new();
        p.feed(&PUBLISHED, |f| frames.push(f));
        assert_eq!(
            frames,
            [SbusFrame {
                channels: [
                    992, 992, 352, 992, 352, 352, 352, 352, 352, 352, 992, 992, 0, 0, 0, 0
                ],
                ch17: true,
                ch18: true,
                frame_lost: false,
                failsafe: false,
            }]
        );
        assert_eq!(p.counters().discarded_bytes, 1);
        // And it encodes back to the same bytes.
        assert_eq!(frames[0].to_bytes()[..], PUBLISHED[1..]);
    }

    #[test]
    fn a_frame_serialises_tagged_by_type() {
        let f = SbusFrame {
            failsafe: true,
            ..Default::default()
        };
        let json = serde_json::to_value(f).unwrap();
        assert_eq!(json["type"], "SbusFrame");
        assert_eq!(
            json["channels"],
            serde_json::json!([RAW_CENTER; 16].to_vec())
        );
        assert_eq!(
            (json["failsafe"].as_bool(), json["ch17"].as_bool()),
            (Some(true), Some(false))
        );
    }

    #[test]
    fn flags_and_every_channel_round_trip() {
        let mut f = SbusFrame::default();
        for (k, c) in f.channels.iter_mut().enumerate() {
            *c = (k as u16 * 131 + 7) & 0x7FF;
        }
        f.channels[15] = RAW_MAX;
        for flags in 0..16u8 {
            let g = SbusFrame {
                ch17: flags & 1 != 0,
                ch18: flags & 2 != 0,
                frame_lost: flags & 4 != 0,
                failsafe: flags & 8 != 0,
                ..f
            };
            assert_eq!(SbusFrame::from_bytes(&g.to_bytes()), Some(g));
            assert_eq!(g.to_bytes()[23], flags);
        }
    }

    #[test]
    fn pulses_follow_the_ardupilot_scaling() {
        assert_eq!(raw_to_us(992), 1500.0);
        assert_eq!(raw_to_us(172), 987.5);
        assert!((raw_to_us(1811) - 2011.875).abs() < 1e-12);
        assert_eq!(us_to_raw(1500.0), 992);
        assert_eq!(us_to_raw(1000.0), 192);
        assert_eq!(us_to_raw(f64::NAN), RAW_CENTER);
        assert_eq!(us_to_raw(-1e9), 0);
        assert_eq!(us_to_raw(1e9), RAW_MAX);
        for raw in 0..=RAW_MAX {
            assert_eq!(us_to_raw(raw_to_us(raw)), raw);
        }
    }

    #[test]
    fn a_cut_frame_is_counted_and_the_next_one_is_found() {
        let good = SbusFrame::default().to_bytes();
        let sbus2 = {
            let mut b = good;
            b[24] = 0x24;
            b
        };
        // A frame missing a byte in the middle, then an S.BUS2 frame, then a good one.
        let mut stream = Vec::new();
        stream.extend_from_slice(&good[..10]);
        stream.extend_from_slice(&good[11..]);
        stream.extend_from_slice(&sbus2);
        stream.extend_from_slice(&good);
        let mut p = SbusParser::default();
        let mut n = 0;
        p.feed(&stream, |f| {
            assert_eq!(f, SbusFrame::default());
            n += 1;
        });
        assert_eq!(n, 2);
        let c = p.counters();
        // The cut frame's start, and a 0x0F inside its centred channels (992 packs to
        // ... 0x81 0x0F 0x7C ...), are both tried and refused by their end bytes.
        assert_eq!(c.bad_length, 2);
        assert_eq!(c.discarded_bytes, 24);
        assert_eq!(c.frame_bytes, 50);
    }

    #[test]
    fn a_stray_start_byte_before_a_frame_without_flags_passes_one_false_frame_then_resyncs() {
        // S.BUS's weakness, without a checksum: a 0x0F inserted before a frame whose flags
        // byte is 0x00 makes a candidate whose 25th byte is that 0x00. The false frame is
        // decoded; the real one's end byte is then discarded and the frame after it is found.
        let good = SbusFrame::default().to_bytes();
        let mut stream = vec![START];
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&good);
        let mut p = SbusParser::default();
        let mut frames = Vec::new();
        p.feed(&stream, |f| frames.push(f));
        assert_eq!(frames.len(), 2);
        assert_ne!(frames[0], SbusFrame::default());
        assert_eq!(frames[1], SbusFrame::default());
        assert_eq!(p.counters().discarded_bytes, 1);
    }

    #[test]
    fn chunking_never_changes_the_output() {
        let mut stream = Vec::new();
        for k in 0..20u16 {
            let mut f = SbusFrame::default();
            f.channels[0] = k * 100;
            f.failsafe = k % 3 == 0;
            stream.extend_from_slice(&f.to_bytes());
            // Garbage between frames: a lone 0x55, or a stray start byte and a 0x55.
            let garbage: &[u8] = [&[][..], &[0x55], &[0x0F, 0x55]][(k % 3) as usize];
            stream.extend_from_slice(garbage);
        }
        let mut whole = SbusParser::default();
        let mut a = Vec::new();
        whole.feed(&stream, |f| a.push(f));
        for chunk in [1, 2, 7, 24, 25, 26] {
            let mut p = SbusParser::default();
            let mut b = Vec::new();
            for part in stream.chunks(chunk) {
                p.feed(part, |f| b.push(f));
            }
            assert_eq!(a, b, "chunk {chunk}");
            assert_eq!(p.counters(), whole.counters());
        }
        assert_eq!(a.len(), 20);
    }
}

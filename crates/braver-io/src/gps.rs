//! One u-blox GPS port carrying UBX and NMEA interleaved.
//!
//! A u-blox receiver at power-up speaks NMEA; once configured it sends UBX, and both may be
//! mixed on one port. [`GpsParser`] frames both with one buffer: a `0xB5` starts a UBX
//! candidate, a `$` an NMEA one, and everything else is discarded. Counters are shared.

use serde::{Deserialize, Serialize};

use crate::framer::{DecodeError, Framer, Protocol, Verdict};
use crate::nmea::{self, Nmea, NmeaSentence};
use crate::ubx::{self, Ubx, UbxMessage};

/// A message from a GPS port.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GpsMessage {
    /// A UBX binary message.
    Ubx(UbxMessage),
    /// An NMEA sentence.
    Nmea(NmeaSentence),
}

/// UBX and NMEA on one port, for the [`Framer`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Gps;

/// Largest frame of either protocol.
pub const MAX_FRAME: usize = if ubx::MAX_FRAME > nmea::MAX_FRAME {
    ubx::MAX_FRAME
} else {
    nmea::MAX_FRAME
};

impl Protocol for Gps {
    type Message = GpsMessage;
    const MAX_FRAME: usize = MAX_FRAME;

    fn is_sync(b: u8) -> bool {
        b == ubx::SYNC1 || b == b'$'
    }

    fn classify(window: &[u8]) -> Verdict {
        if window[0] == ubx::SYNC1 {
            Ubx::classify_frame(window)
        } else {
            Nmea::classify_frame(window)
        }
    }

    fn decode(&self, frame: &[u8]) -> Result<GpsMessage, DecodeError> {
        if frame[0] == ubx::SYNC1 {
            Ubx::decode_frame(frame).map(GpsMessage::Ubx)
        } else {
            Nmea::decode_frame(frame).map(GpsMessage::Nmea)
        }
    }
}

/// A streaming parser for a GPS port with UBX and NMEA interleaved.
///
/// ```
/// use braver_io::gps::{GpsMessage, GpsParser};
/// use braver_io::ubx::UbxMessage;
/// let mut stream = b"$GPVTG,,T,,M,0.021,N,0.039,K,A*2A\r\n".to_vec();
/// stream.extend(UbxMessage::AckNak { class: 6, id: 1 }.to_bytes());
/// let mut parser = GpsParser::default();
/// let mut got = Vec::new();
/// parser.feed(&stream, |m| got.push(m));
/// assert!(matches!(got[0], GpsMessage::Nmea(_)));
/// assert_eq!(got[1], GpsMessage::Ubx(UbxMessage::AckNak { class: 6, id: 1 }));
/// ```
pub type GpsParser = Framer<Gps, MAX_FRAME>;

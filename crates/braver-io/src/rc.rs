//! An RC receiver on a serial port, whichever protocol it speaks: S.BUS ([`crate::sbus`]) or
//! CRSF ([`crate::crsf`]), as one stream of [`RcFrame`]s with their failsafe and frame-lost
//! flags. Like every parser here it allocates nothing and gives the same frames however the
//! bytes are chunked.

use serde::{Deserialize, Serialize};

use crate::crsf::{CrsfLinkStatistics, CrsfMessage, CrsfParser};
use crate::framer::Counters;
use crate::sbus::{CHANNELS, SbusParser};

/// The receiver's serial protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RcProtocol {
    /// Futaba S.BUS: 100 000 baud 8E2, inverted on most receivers.
    #[default]
    Sbus,
    /// TBS Crossfire / ExpressLRS CRSF: 420 000 baud 8N1.
    Crsf,
}

impl RcProtocol {
    /// The protocol's line rate, baud.
    pub fn baud(&self) -> u32 {
        match self {
            RcProtocol::Sbus => 100_000,
            RcProtocol::Crsf => crate::crsf::BAUD,
        }
    }

    /// Its name in configuration files (`sbus`, `crsf`).
    pub fn name(&self) -> &'static str {
        match self {
            RcProtocol::Sbus => "sbus",
            RcProtocol::Crsf => "crsf",
        }
    }
}

/// One frame of channels from the receiver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RcFrame {
    /// The 16 channels, raw 11-bit values (channel 1 first); [`crate::sbus::raw_to_us`] gives
    /// the pulse of either protocol.
    pub channels: [u16; CHANNELS],
    /// The receiver says its radio link is down (S.BUS failsafe bit; CRSF: the last link
    /// statistics gave an uplink link quality of 0).
    pub failsafe: bool,
    /// The receiver repeats the last good channels for a lost radio packet (S.BUS only).
    pub frame_lost: bool,
}

/// Frames by their flags, on top of the framer's counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct RcCounters {
    /// Channel frames decoded.
    pub frames: u64,
    /// Of which with the failsafe flag.
    pub failsafe_frames: u64,
    /// Of which with the frame-lost flag.
    pub lost_frames: u64,
    /// CRSF link statistics frames.
    pub link_statistics: u64,
}

#[derive(Debug, Clone)]
enum Inner {
    Sbus(SbusParser),
    Crsf(CrsfParser),
}

/// A streaming parser of an RC receiver's bytes.
#[derive(Debug, Clone)]
pub struct RcParser {
    inner: Inner,
    link: Option<CrsfLinkStatistics>,
    counters: RcCounters,
}

impl RcParser {
    /// A parser of `protocol`.
    pub fn new(protocol: RcProtocol) -> Self {
        Self {
            inner: match protocol {
                RcProtocol::Sbus => Inner::Sbus(SbusParser::default()),
                RcProtocol::Crsf => Inner::Crsf(CrsfParser::default()),
            },
            link: None,
            counters: RcCounters::default(),
        }
    }

    /// The protocol it parses.
    pub fn protocol(&self) -> RcProtocol {
        match self.inner {
            Inner::Sbus(_) => RcProtocol::Sbus,
            Inner::Crsf(_) => RcProtocol::Crsf,
        }
    }

    /// Takes the next channel frame out of the stream, consuming bytes from the front of
    /// `input` (as [`crate::framer::Framer::next`]).
    pub fn next(&mut self, input: &mut &[u8]) -> Option<RcFrame> {
        let frame = match &mut self.inner {
            Inner::Sbus(p) => p.next(input).map(|f| RcFrame {
                channels: f.channels,
                failsafe: f.failsafe,
                frame_lost: f.frame_lost,
            }),
            Inner::Crsf(p) => loop {
                match p.next(input)? {
                    CrsfMessage::RcChannels(channels) => {
                        break Some(RcFrame {
                            channels,
                            failsafe: self.link.is_some_and(|l| l.link_lost()),
                            frame_lost: false,
                        });
                    }
                    CrsfMessage::LinkStatistics(ls) => {
                        self.link = Some(ls);
                        self.counters.link_statistics += 1;
                    }
                }
            },
        }?;
        self.counters.frames += 1;
        self.counters.failsafe_frames += u64::from(frame.failsafe);
        self.counters.lost_frames += u64::from(frame.frame_lost);
        Some(frame)
    }

    /// Feeds a whole slice and returns the last channel frame in it, if any (the loop flies the
    /// newest).
    pub fn feed_latest(&mut self, mut input: &[u8]) -> Option<RcFrame> {
        let mut last = None;
        while let Some(f) = self.next(&mut input) {
            last = Some(f);
        }
        last
    }

    /// The framer's counters (bytes, bad frames).
    pub fn counters(&self) -> &Counters {
        match &self.inner {
            Inner::Sbus(p) => p.counters(),
            Inner::Crsf(p) => p.counters(),
        }
    }

    /// Frames by their flags.
    pub fn rc_counters(&self) -> &RcCounters {
        &self.counters
    }

    /// The last CRSF link statistics (`None` for S.BUS or before the first).
    pub fn link_statistics(&self) -> Option<&CrsfLinkStatistics> {
        self.link.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sbus::SbusFrame;

    #[test]
    fn both_protocols_give_the_same_frames_and_flags() {
        let mut ch = [992u16; 16];
        ch[2] = 172;
        let sbus = SbusFrame {
            channels: ch,
            failsafe: true,
            ..SbusFrame::default()
        };
        let mut p = RcParser::new(RcProtocol::Sbus);
        assert_eq!(
            p.feed_latest(&sbus.to_bytes()),
            Some(RcFrame {
                channels: ch,
                failsafe: true,
                frame_lost: false
            })
        );
        assert_eq!(p.rc_counters().failsafe_frames, 1);
        let mut stream = CrsfMessage::RcChannels(ch).to_vec();
        stream.extend(
            CrsfMessage::LinkStatistics(CrsfLinkStatistics {
                uplink_link_quality_pct: 0,
                ..Default::default()
            })
            .to_vec(),
        );
        stream.extend(CrsfMessage::RcChannels(ch).to_vec());
        let mut p = RcParser::new(RcProtocol::Crsf);
        let mut input = &stream[..];
        assert!(!p.next(&mut input).unwrap().failsafe);
        assert!(p.next(&mut input).unwrap().failsafe, "after LQ 0");
        assert_eq!(p.next(&mut input), None);
        assert_eq!(
            *p.rc_counters(),
            RcCounters {
                frames: 2,
                failsafe_frames: 1,
                lost_frames: 0,
                link_statistics: 1
            }
        );
        assert_eq!(RcProtocol::Sbus.baud(), 100_000);
        assert_eq!(RcProtocol::Crsf.baud(), 420_000);
    }
}

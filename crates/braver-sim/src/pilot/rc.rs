//! A scripted safety pilot on an RC transmitter: the receiver's S.BUS or CRSF frames that the
//! hardware-in-the-loop world sends the `braver fly` child, on a pseudo-terminal of their own.
//!
//! The script is a list of segments in time order, each with the mode switch's position, the
//! sticks and the radio's state (frames, silence, or frames with the receiver's failsafe flag).
//! The sticks are either held still or flown by a pilot who levels the wings and holds the trim
//! pitch on what he sees of the airplane (its true attitude): roll stick −bank / 30°, pitch stick
//! (θ_trim − θ) / 15°, both within ±1. Frames go out at the receivers' rates: S.BUS every 14 ms,
//! CRSF every 20 ms (ExpressLRS at 50 Hz).

use braver_flight::core::rc::{RcConfig, RcMode};
use braver_io::crsf::CrsfMessage;
use braver_io::rc::RcProtocol;
use braver_io::sbus::{SbusFrame, us_to_raw};

/// Bank the levelling pilot meets with full opposite roll stick, rad.
const FULL_ROLL_BANK_RAD: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Pitch error the levelling pilot meets with full pitch stick, rad.
const FULL_PITCH_ERROR_RAD: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// What the sticks do in a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sticks {
    /// Held: roll, pitch, yaw −1..1 (+ right, nose up, right) and throttle 0..1.
    Held {
        /// Roll stick.
        roll: f64,
        /// Pitch stick.
        pitch: f64,
        /// Yaw stick.
        yaw: f64,
        /// Throttle stick.
        throttle: f64,
    },
    /// A pilot who levels the wings and holds the trim pitch, at this throttle.
    Level {
        /// Throttle stick.
        throttle: f64,
    },
}

/// The radio's state in a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Frames at the receiver's rate.
    Frames,
    /// No frames (the receiver's "no pulses" failsafe, or a cut wire).
    Silent,
    /// Frames with the receiver's failsafe flag (S.BUS) or after an uplink link quality of 0
    /// (CRSF).
    Failsafe,
}

/// One stretch of the script.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start, s of world time.
    pub start_s: f64,
    /// The mode the switch selects.
    pub mode: RcMode,
    /// The sticks.
    pub sticks: Sticks,
    /// The radio.
    pub signal: Signal,
}

/// A scripted pilot and the child's `[rc]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct RcScript {
    /// The child's receiver configuration (its protocol is the frames').
    pub config: RcConfig,
    /// The segments, in time order (before the first: silence).
    pub segments: Vec<Segment>,
}

/// The scripted pilot flying: the frames due at each instant.
#[derive(Debug, Clone)]
pub struct RcPilot {
    script: RcScript,
    period_ns: u64,
    next_ns: u64,
    frames: u64,
    link_lost_sent: bool,
}

impl RcPilot {
    /// The pilot of `script`.
    pub fn new(script: RcScript) -> Self {
        let period_ns = match script.config.protocol {
            RcProtocol::Sbus => 14_000_000,
            RcProtocol::Crsf => 20_000_000,
        };
        Self {
            script,
            period_ns,
            next_ns: 0,
            frames: 0,
            link_lost_sent: false,
        }
    }

    /// Frames sent so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    fn segment(&self, t_s: f64) -> Option<&Segment> {
        self.script.segments.iter().rev().find(|s| s.start_s <= t_s)
    }

    /// Appends to `out` the frames due by world time `t_ns`, the airplane's true Euler angles
    /// (ψ, θ, φ) being `euler_rad` and its trim pitch `trim_theta_rad`.
    pub fn frames_due(
        &mut self,
        t_ns: u64,
        euler_rad: [f64; 3],
        trim_theta_rad: f64,
        out: &mut Vec<u8>,
    ) {
        while self.next_ns <= t_ns {
            let t_s = self.next_ns as f64 / 1e9;
            self.next_ns += self.period_ns;
            let Some(seg) = self.segment(t_s).copied() else {
                continue;
            };
            if seg.signal == Signal::Silent {
                continue;
            }
            let (roll, pitch, yaw, throttle) = match seg.sticks {
                Sticks::Held {
                    roll,
                    pitch,
                    yaw,
                    throttle,
                } => (roll, pitch, yaw, throttle),
                Sticks::Level { throttle } => (
                    (-euler_rad[2] / FULL_ROLL_BANK_RAD).clamp(-1.0, 1.0),
                    ((trim_theta_rad - euler_rad[1]) / FULL_PITCH_ERROR_RAD).clamp(-1.0, 1.0),
                    0.0,
                    throttle,
                ),
            };
            let c = &self.script.config;
            let mut channels = [us_to_raw(1500.0); 16];
            channels[usize::from(c.roll.channel) - 1] = us_to_raw(c.roll.pulse_us(roll));
            channels[usize::from(c.pitch.channel) - 1] = us_to_raw(c.pitch.pulse_us(pitch));
            channels[usize::from(c.yaw.channel) - 1] = us_to_raw(c.yaw.pulse_us(yaw));
            channels[usize::from(c.throttle.channel) - 1] =
                us_to_raw(c.throttle.throttle_pulse_us(throttle));
            let switch_us = c
                .modes
                .pulse_of(seg.mode, c.mode_min_us, c.mode_max_us)
                .unwrap_or(c.mode_max_us);
            channels[usize::from(c.mode_channel) - 1] = us_to_raw(switch_us);
            let failsafe = seg.signal == Signal::Failsafe;
            match c.protocol {
                RcProtocol::Sbus => out.extend_from_slice(
                    &SbusFrame {
                        channels,
                        failsafe,
                        ..SbusFrame::default()
                    }
                    .to_bytes(),
                ),
                RcProtocol::Crsf => {
                    // The link statistics when the link's state changes, then the channels.
                    if failsafe != self.link_lost_sent {
                        self.link_lost_sent = failsafe;
                        let ls = braver_io::crsf::CrsfLinkStatistics {
                            uplink_rssi_1_dbm: if failsafe { -130 } else { -60 },
                            uplink_link_quality_pct: if failsafe { 0 } else { 100 },
                            ..Default::default()
                        };
                        out.extend(CrsfMessage::LinkStatistics(ls).to_vec());
                    }
                    out.extend(CrsfMessage::RcChannels(channels).to_vec());
                }
            }
            self.frames += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_flight::core::rc::RcLink;

    fn script(protocol: RcProtocol) -> RcScript {
        RcScript {
            config: RcConfig {
                protocol,
                ..RcConfig::default()
            },
            segments: vec![
                Segment {
                    start_s: 0.0,
                    mode: RcMode::Auto,
                    sticks: Sticks::Held {
                        roll: 0.5,
                        pitch: -0.25,
                        yaw: 0.0,
                        throttle: 0.75,
                    },
                    signal: Signal::Frames,
                },
                Segment {
                    start_s: 1.0,
                    mode: RcMode::Manual,
                    sticks: Sticks::Level { throttle: 0.5 },
                    signal: Signal::Frames,
                },
                Segment {
                    start_s: 2.0,
                    mode: RcMode::Manual,
                    sticks: Sticks::Level { throttle: 0.5 },
                    signal: Signal::Silent,
                },
            ],
        }
    }

    #[test]
    fn the_flight_core_reads_the_scripted_sticks_and_switch_back_in_both_protocols() {
        for protocol in [RcProtocol::Sbus, RcProtocol::Crsf] {
            let s = script(protocol);
            let mut pilot = RcPilot::new(s.clone());
            let mut link = RcLink::new(s.config, true);
            let mut bytes = Vec::new();
            // Banked 15° right, 5° above the trim pitch.
            let euler = [0.0, 0.1 + 5f64.to_radians(), 15f64.to_radians()];
            for k in 0..300u64 {
                let t_ns = k * 10_000_000;
                bytes.clear();
                pilot.frames_due(t_ns, euler, 0.1, &mut bytes);
                link.update(t_ns, &bytes);
                let st = *link.sticks();
                match k {
                    50 => {
                        assert_eq!(link.mode(), Some(RcMode::Auto));
                        assert!((st.roll - 0.5).abs() < 2e-3, "{protocol:?} {st:?}");
                        assert!((st.pitch + 0.25).abs() < 2e-3);
                        assert!((st.throttle - 0.75).abs() < 2e-3);
                    }
                    150 => {
                        assert_eq!(link.mode(), Some(RcMode::Manual));
                        assert!((st.roll + 0.5).abs() < 2e-3, "{st:?}");
                        assert!((st.pitch + 1.0 / 3.0).abs() < 2e-3, "{st:?}");
                    }
                    _ => {}
                }
            }
            assert!(!link.healthy(), "silent from 2 s");
            let per_s = if protocol == RcProtocol::Sbus { 72 } else { 50 };
            assert!(
                pilot.frames().abs_diff(2 * per_s) <= 1,
                "{}",
                pilot.frames()
            );
        }
    }
}

//! The safety pilot's RC receiver: its channels mapped to sticks and a mode switch, the RC
//! modes that override the automatic ones, and RC loss as a health source with its action.
//!
//! - **Sticks**: each of roll, pitch, yaw and throttle is one channel with its own pulse range
//!   (`min_us`, `trim_us`, `max_us`, `reversed`, as ArduPilot's RCn_MIN/TRIM/MAX/REVERSED),
//!   read as −1..1 about the trim (0..1 for the throttle). +1 means roll right, nose up, yaw
//!   right; a transmitter whose pulse goes the other way sets `reversed`.
//! - **Mode switch**: one channel whose pulse range `mode_min_us..mode_max_us` is cut into as
//!   many equal bands as `modes` has entries (1 to 6, as ArduPlane's six flight-mode slots),
//!   the lowest band the first entry. Each entry is `manual`, `fbwa` or `auto`.
//! - **`manual`**: the sticks straight to the surfaces and the motor, about the trim
//!   deflections (a centred stick flies the trim), within one cycle: the controller is
//!   bypassed.
//! - **`fbwa`** (ArduPlane's FLY BY WIRE A): the roll stick commands a bank within the bank
//!   limit, the pitch stick a pitch within the pitch limit about the trim pitch, both flown by
//!   the attitude law; the throttle stick is the throttle, the yaw stick the rudder.
//! - **`auto`**: the automatic mode the configuration or the ground link chose (cruise, a
//!   mission, loiter, return...). The RC modes win over the ground link and the mission.
//! - **Bumpless return**: when the surfaces pass from one source to another (manual to the
//!   controller, or between two of the controller's modes), the difference between the last
//!   commands and the new source's is added to the new commands and faded out linearly over
//!   `transition_s`, so the surfaces never jump; entering `manual` is immediate.
//! - **RC loss**: no channel frame for `timeout_s`, or frames with the receiver's failsafe
//!   flag; healthy again after good frames for `release_s`. While lost the switch and sticks
//!   are ignored and `loss_action` flies: `continue` (the automatic mode), `return` (circle
//!   home) or `glide` (wings level at the trim pitch, motor off), as ArduPlane's THR_FAILSAFE
//!   and FS_SHORT_ACTN and PX4's NAV_RCL_ACT. Arming may require the RC link
//!   (`arm_requires_rc`).
//!
//! Nothing here allocates; the receiver's bytes are parsed by braver-io's [`RcParser`].

use braver_dynamics::Controls;
use braver_io::rc::{RcFrame, RcParser, RcProtocol};
use braver_io::sbus::{CHANNELS, raw_to_us};
use serde::{Deserialize, Serialize};

/// The most positions a mode switch may have (ArduPlane's six flight-mode slots).
pub const MAX_MODES: usize = 6;

/// One stick: a channel and its pulse range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RcAxis {
    /// Receiver channel, 1..=16.
    pub channel: u8,
    /// Pulse at one end of travel, µs.
    pub min_us: f64,
    /// Pulse at the centre (for the throttle: ignored), µs.
    pub trim_us: f64,
    /// Pulse at the other end, µs.
    pub max_us: f64,
    /// Reverse the stick's direction.
    #[serde(default)]
    pub reversed: bool,
}

impl RcAxis {
    const fn stick(channel: u8) -> Self {
        Self {
            channel,
            min_us: 988.0,
            trim_us: 1500.0,
            max_us: 2012.0,
            reversed: false,
        }
    }

    /// The stick's position −1..1 about the trim.
    pub fn centred(&self, pulses_us: &[f64; CHANNELS]) -> f64 {
        let p = pulses_us[usize::from(self.channel.clamp(1, 16)) - 1];
        let x = if p >= self.trim_us {
            (p - self.trim_us) / (self.max_us - self.trim_us)
        } else {
            (p - self.trim_us) / (self.trim_us - self.min_us)
        };
        let x = x.clamp(-1.0, 1.0);
        if self.reversed { -x } else { x }
    }

    /// The pulse of a stick position −1..1 about the trim (the inverse of [`RcAxis::centred`]).
    pub fn pulse_us(&self, x: f64) -> f64 {
        let x = x.clamp(-1.0, 1.0);
        let x = if self.reversed { -x } else { x };
        if x >= 0.0 {
            self.trim_us + x * (self.max_us - self.trim_us)
        } else {
            self.trim_us + x * (self.trim_us - self.min_us)
        }
    }

    /// The pulse of a throttle 0..1 (the inverse of [`RcAxis::fraction`]).
    pub fn throttle_pulse_us(&self, x: f64) -> f64 {
        let x = x.clamp(0.0, 1.0);
        let x = if self.reversed { 1.0 - x } else { x };
        self.min_us + x * (self.max_us - self.min_us)
    }

    /// The stick's position 0..1 from `min_us` to `max_us` (the throttle).
    pub fn fraction(&self, pulses_us: &[f64; CHANNELS]) -> f64 {
        let p = pulses_us[usize::from(self.channel.clamp(1, 16)) - 1];
        let x = ((p - self.min_us) / (self.max_us - self.min_us)).clamp(0.0, 1.0);
        if self.reversed { 1.0 - x } else { x }
    }

    fn first_violation(&self, name: &'static str) -> Option<(String, String)> {
        if !(1..=16).contains(&self.channel) {
            return Some((
                format!("rc.{name}.channel"),
                format!("must be within 1..=16, got {}", self.channel),
            ));
        }
        let ok = |p: f64| p.is_finite() && (500.0..=2500.0).contains(&p);
        if !(ok(self.min_us)
            && ok(self.trim_us)
            && ok(self.max_us)
            && self.min_us < self.trim_us
            && self.trim_us < self.max_us)
        {
            return Some((
                format!("rc.{name}.min_us"),
                format!(
                    "pulses must be within 500..=2500 µs with min < trim < max, got {} / {} / {}",
                    self.min_us, self.trim_us, self.max_us
                ),
            ));
        }
        None
    }
}

/// What a position of the mode switch flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RcMode {
    /// The sticks straight to the surfaces and the motor.
    Manual,
    /// The sticks command bank and pitch; throttle and rudder direct.
    Fbwa,
    /// The automatic mode of the configuration or the ground link.
    Auto,
}

impl RcMode {
    /// Its number in events: 0 manual, 1 fbwa, 2 auto.
    pub fn number(self) -> u8 {
        self as u8
    }

    /// Its name: `manual`, `fbwa` or `auto`.
    pub fn name(self) -> &'static str {
        ["manual", "fbwa", "auto"][usize::from(self.number())]
    }
}

/// The modes of the switch's positions, lowest pulse first (1 to [`MAX_MODES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "Vec<RcMode>", into = "Vec<RcMode>")]
pub struct ModeSwitch {
    modes: [RcMode; MAX_MODES],
    len: u8,
}

impl ModeSwitch {
    /// The positions' modes.
    pub fn modes(&self) -> &[RcMode] {
        &self.modes[..usize::from(self.len)]
    }

    /// The pulse at the middle of the band of the first position flying `mode`, within
    /// `lo..hi` (`None` if no position flies it): where a pilot's switch sits.
    pub fn pulse_of(&self, mode: RcMode, lo: f64, hi: f64) -> Option<f64> {
        let n = f64::from(self.len.max(1));
        let k = self.modes().iter().position(|m| *m == mode)?;
        Some(lo + (k as f64 + 0.5) / n * (hi - lo))
    }

    /// The mode of a pulse within `lo..hi` cut into equal bands.
    pub fn mode_at(&self, pulse_us: f64, lo: f64, hi: f64) -> RcMode {
        let n = usize::from(self.len.max(1));
        let x = ((pulse_us - lo) / (hi - lo)).clamp(0.0, 1.0);
        let k = ((x * n as f64) as usize).min(n - 1);
        self.modes[k]
    }
}

impl Default for ModeSwitch {
    /// A three-position switch: manual, fbwa, auto.
    fn default() -> Self {
        Self {
            modes: [
                RcMode::Manual,
                RcMode::Fbwa,
                RcMode::Auto,
                RcMode::Auto,
                RcMode::Auto,
                RcMode::Auto,
            ],
            len: 3,
        }
    }
}

impl TryFrom<Vec<RcMode>> for ModeSwitch {
    type Error = String;
    fn try_from(v: Vec<RcMode>) -> Result<Self, String> {
        if v.is_empty() || v.len() > MAX_MODES {
            return Err(format!(
                "rc.modes must have 1..={MAX_MODES} entries, got {}",
                v.len()
            ));
        }
        let mut modes = [RcMode::Auto; MAX_MODES];
        modes[..v.len()].copy_from_slice(&v);
        Ok(Self {
            modes,
            len: v.len() as u8,
        })
    }
}

impl From<ModeSwitch> for Vec<RcMode> {
    fn from(s: ModeSwitch) -> Self {
        s.modes().to_vec()
    }
}

/// What flies while the RC link is lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RcLossAction {
    /// The automatic mode goes on (the mission, cruise...).
    Continue,
    /// Fly home and circle over it at the configured altitude.
    #[default]
    Return,
    /// Wings level at the trim pitch, motor off.
    Glide,
}

/// The `[rc]` table: the receiver, its channel map, the mode switch and RC loss.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RcConfig {
    /// The receiver's protocol: `sbus` or `crsf`.
    pub protocol: RcProtocol,
    /// The roll stick (ailerons); channel 1 by default (ArduPilot's RCMAP_ROLL).
    pub roll: RcAxis,
    /// The pitch stick (elevator); channel 2.
    pub pitch: RcAxis,
    /// The throttle stick; channel 3.
    pub throttle: RcAxis,
    /// The yaw stick (rudder); channel 4.
    pub yaw: RcAxis,
    /// The mode switch's channel, 1..=16 (8, as ArduPlane's FLTMODE_CH).
    pub mode_channel: u8,
    /// The mode switch's lowest pulse, µs.
    pub mode_min_us: f64,
    /// The mode switch's highest pulse, µs.
    pub mode_max_us: f64,
    /// The modes of the switch's positions, lowest first.
    pub modes: ModeSwitch,
    /// No channel frame for this long is an RC loss, s.
    pub timeout_s: f64,
    /// After a loss, good frames for this long make the link healthy again, s.
    pub release_s: f64,
    /// What flies while the link is lost.
    pub loss_action: RcLossAction,
    /// Arming needs a healthy RC link.
    pub arm_requires_rc: bool,
    /// The time over which a change of the surfaces' source is faded in, s.
    pub transition_s: f64,
}

impl Default for RcConfig {
    fn default() -> Self {
        Self {
            protocol: RcProtocol::Sbus,
            roll: RcAxis::stick(1),
            pitch: RcAxis::stick(2),
            throttle: RcAxis::stick(3),
            yaw: RcAxis::stick(4),
            mode_channel: 8,
            mode_min_us: 988.0,
            mode_max_us: 2012.0,
            modes: ModeSwitch::default(),
            timeout_s: 0.5,
            release_s: 0.5,
            loss_action: RcLossAction::Return,
            arm_requires_rc: false,
            transition_s: 0.5,
        }
    }
}

impl RcConfig {
    /// The first field out of range, with why (dotted names as in the configuration file).
    pub fn first_violation(&self) -> Option<(String, String)> {
        for (name, axis) in [
            ("roll", &self.roll),
            ("pitch", &self.pitch),
            ("throttle", &self.throttle),
            ("yaw", &self.yaw),
        ] {
            if let Some(v) = axis.first_violation(name) {
                return Some(v);
            }
        }
        if !(1..=16).contains(&self.mode_channel) {
            return Some((
                "rc.mode_channel".into(),
                format!("must be within 1..=16, got {}", self.mode_channel),
            ));
        }
        let ok = |p: f64| p.is_finite() && (500.0..=2500.0).contains(&p);
        if !(ok(self.mode_min_us) && ok(self.mode_max_us) && self.mode_min_us < self.mode_max_us) {
            return Some((
                "rc.mode_min_us".into(),
                format!(
                    "mode switch pulses must be within 500..=2500 µs with min < max, got {} / {}",
                    self.mode_min_us, self.mode_max_us
                ),
            ));
        }
        for (name, v, lo, hi) in [
            ("rc.timeout_s", self.timeout_s, 0.02, 10.0),
            ("rc.release_s", self.release_s, 0.0, 60.0),
            ("rc.transition_s", self.transition_s, 0.0, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((
                    name.into(),
                    format!(
                        "must be within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                ));
            }
        }
        None
    }
}

/// The pilot's sticks, normalised.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Sticks {
    /// Roll, −1..1 (+ right).
    pub roll: f64,
    /// Pitch, −1..1 (+ nose up).
    pub pitch: f64,
    /// Yaw, −1..1 (+ right).
    pub yaw: f64,
    /// Throttle, 0..1.
    pub throttle: f64,
}

/// What changed in the RC link this cycle, for the events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RcChange {
    /// The link was lost this cycle.
    pub lost: bool,
    /// The link became healthy again this cycle.
    pub regained: bool,
    /// The switch's mode changed this cycle (while healthy).
    pub mode: Option<RcMode>,
}

/// The RC link of one flight: the parser, the last frame, its health and the mode it selects.
#[derive(Debug, Clone)]
pub struct RcLink {
    config: RcConfig,
    parser: RcParser,
    last_frame: Option<RcFrame>,
    last_good_ns: Option<u64>,
    good_since_ns: Option<u64>,
    healthy: bool,
    mode: Option<RcMode>,
    sticks: Sticks,
}

impl RcLink {
    /// A link of `config`; `in_flight` starts it healthy as if a centred frame had just
    /// arrived (a simulation that starts in the air), else lost until its first frames.
    pub fn new(config: RcConfig, in_flight: bool) -> Self {
        Self {
            config,
            parser: RcParser::new(config.protocol),
            last_frame: None,
            last_good_ns: in_flight.then_some(0),
            good_since_ns: in_flight.then_some(0),
            healthy: in_flight,
            mode: None,
            sticks: Sticks::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &RcConfig {
        &self.config
    }

    /// Reads the bytes of one cycle at loop time `t_ns`, updates the health, the sticks and
    /// the switch's mode, and says what changed.
    pub fn update(&mut self, t_ns: u64, bytes: &[u8]) -> RcChange {
        let mut change = RcChange::default();
        if let Some(frame) = self.parser.feed_latest(bytes) {
            self.last_frame = Some(frame);
            if frame.failsafe {
                self.good_since_ns = None;
            } else {
                self.last_good_ns = Some(t_ns);
                self.good_since_ns.get_or_insert(t_ns);
            }
        }
        let timeout_ns = (self.config.timeout_s * 1e9) as u64;
        let fresh = self
            .last_good_ns
            .is_some_and(|t| t_ns.saturating_sub(t) <= timeout_ns);
        if !fresh {
            self.good_since_ns = None;
        }
        if self.healthy && !fresh {
            self.healthy = false;
            change.lost = true;
        } else if !self.healthy {
            let release_ns = (self.config.release_s * 1e9) as u64;
            if self
                .good_since_ns
                .is_some_and(|t| t_ns.saturating_sub(t) >= release_ns)
            {
                self.healthy = true;
                change.regained = true;
            }
        }
        let Some(frame) = self.last_frame.filter(|_| self.healthy) else {
            return change;
        };
        let pulses = frame.channels.map(raw_to_us);
        let c = &self.config;
        self.sticks = Sticks {
            roll: c.roll.centred(&pulses),
            pitch: c.pitch.centred(&pulses),
            yaw: c.yaw.centred(&pulses),
            throttle: c.throttle.fraction(&pulses),
        };
        let mode = c.modes.mode_at(
            pulses[usize::from(c.mode_channel.clamp(1, 16)) - 1],
            c.mode_min_us,
            c.mode_max_us,
        );
        if self.mode != Some(mode) {
            self.mode = Some(mode);
            change.mode = Some(mode);
        }
        change
    }

    /// The age of the last good frame at `t_ns`, s (NaN before the first).
    pub fn last_good_age_s(&self, t_ns: u64) -> f64 {
        self.last_good_ns
            .map_or(f64::NAN, |t| t_ns.saturating_sub(t) as f64 / 1e9)
    }

    /// Whether the link is healthy.
    pub fn healthy(&self) -> bool {
        self.healthy
    }

    /// The mode the switch selects while the link is healthy; `None` while lost or before the
    /// first frame.
    pub fn mode(&self) -> Option<RcMode> {
        if self.healthy { self.mode } else { None }
    }

    /// The sticks of the last good frame.
    pub fn sticks(&self) -> &Sticks {
        &self.sticks
    }

    /// The last frame decoded (with its flags).
    pub fn last_frame(&self) -> Option<&RcFrame> {
        self.last_frame.as_ref()
    }

    /// The receiver parser's counters.
    pub fn parser(&self) -> &RcParser {
        &self.parser
    }
}

/// The sticks straight to the surfaces about `trim`, within `travel_rad` (aileron, elevator,
/// rudder); `nose_up_sign` is the sign of the elevator deflection that pitches the nose up.
pub fn manual_controls(
    sticks: &Sticks,
    trim: &Controls,
    travel_rad: &nalgebra::Vector3<f64>,
    nose_up_sign: f64,
) -> Controls {
    let about = |trim: f64, x: f64, travel: f64| (trim + x * travel).clamp(-travel, travel);
    Controls {
        aileron_rad: about(trim.aileron_rad, sticks.roll, travel_rad.x),
        elevator_rad: about(trim.elevator_rad, nose_up_sign * sticks.pitch, travel_rad.y),
        rudder_rad: about(trim.rudder_rad, sticks.yaw, travel_rad.z),
        throttle: sticks.throttle.clamp(0.0, 1.0),
    }
}

/// What drives the surfaces in a cycle: the source whose change is faded in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Drive {
    /// Fixed outputs: disarmed, terminated, or the AHRS-loss glide.
    #[default]
    Fixed,
    /// The pilot's sticks straight to the surfaces.
    Manual,
    /// The controller on the pilot's bank and pitch.
    Fbwa,
    /// The controller in the automatic mode.
    Auto,
    /// The controller flying the RC-loss action.
    RcLoss,
}

impl Drive {
    /// Whether the controller computes the surfaces.
    pub fn is_controller(self) -> bool {
        matches!(self, Drive::Fbwa | Drive::Auto | Drive::RcLoss)
    }
}

/// The fade from one source of the surfaces to another (module notes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Transition {
    offset: [f64; 4],
    remaining: u32,
    cycles: u32,
}

fn to_array(c: &Controls) -> [f64; 4] {
    [c.aileron_rad, c.elevator_rad, c.rudder_rad, c.throttle]
}

impl Transition {
    /// Starts a fade from `last` (the commands of the previous cycle) to `new` (the new
    /// source's first), over `cycles` cycles.
    pub fn start(&mut self, last: &Controls, new: &Controls, cycles: u32) {
        let (a, b) = (to_array(last), to_array(new));
        for i in 0..4 {
            let d = a[i] - b[i];
            self.offset[i] = if d.is_finite() { d } else { 0.0 };
        }
        self.remaining = cycles;
        self.cycles = cycles;
    }

    /// Stops any fade (entering manual, or a fixed-output failsafe).
    pub fn cancel(&mut self) {
        self.remaining = 0;
    }

    /// Whether a fade is in progress.
    pub fn active(&self) -> bool {
        self.remaining > 0
    }

    /// The source's commands with what is left of the offset, one cycle on.
    pub fn apply(&mut self, c: Controls) -> Controls {
        if self.remaining == 0 {
            return c;
        }
        self.remaining -= 1;
        let k = f64::from(self.remaining) / f64::from(self.cycles.max(1));
        let o = self.offset.map(|x| x * k);
        Controls {
            aileron_rad: c.aileron_rad + o[0],
            elevator_rad: c.elevator_rad + o[1],
            rudder_rad: c.rudder_rad + o[2],
            throttle: (c.throttle + o[3]).clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_io::sbus::{SbusFrame, us_to_raw};

    const MS: u64 = 1_000_000;

    fn frame(roll_us: f64, mode_us: f64, failsafe: bool) -> [u8; 25] {
        let mut f = SbusFrame::default();
        f.channels[0] = us_to_raw(roll_us);
        f.channels[2] = us_to_raw(988.0);
        f.channels[7] = us_to_raw(mode_us);
        f.failsafe = failsafe;
        f.to_bytes()
    }

    #[test]
    fn sticks_and_switch_positions_map_through_their_ranges() {
        let mut link = RcLink::new(RcConfig::default(), false);
        // Lost until the release time of good frames has passed.
        assert_eq!(
            link.update(0, &frame(2012.0, 1000.0, false)),
            RcChange::default()
        );
        assert!(!link.healthy() && link.mode().is_none());
        let c = link.update(500 * MS, &frame(2012.0, 1000.0, false));
        assert!(c.regained && c.mode == Some(RcMode::Manual));
        assert!(
            (link.sticks().roll - 1.0).abs() < 1e-3,
            "{:?}",
            link.sticks()
        );
        assert!(link.sticks().throttle.abs() < 1e-3);
        for (us, mode) in [
            (1300.0, RcMode::Manual),
            (1400.0, RcMode::Fbwa),
            (1600.0, RcMode::Fbwa),
            (1700.0, RcMode::Auto),
            (2100.0, RcMode::Auto),
        ] {
            link.update(510 * MS, &frame(1500.0, us, false));
            assert_eq!(link.mode(), Some(mode), "{us} µs");
        }
        assert!(link.sticks().roll.abs() < 1e-3);
        let rev = RcAxis {
            reversed: true,
            ..RcAxis::stick(1)
        };
        let mut p = [1500.0; 16];
        p[0] = 1244.0;
        assert!((rev.centred(&p) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn silence_or_the_failsafe_flag_is_a_loss_and_good_frames_release_it() {
        let mut link = RcLink::new(RcConfig::default(), true);
        assert!(link.healthy());
        let mut lost_at = None;
        for k in 1..=100u64 {
            let bytes = if k <= 20 {
                frame(1500.0, 2000.0, false).to_vec()
            } else {
                Vec::new()
            };
            if link.update(k * 10 * MS, &bytes).lost {
                lost_at = Some(k);
            }
        }
        // Last frame at 200 ms; lost in the first cycle more than 0.5 s after it.
        assert_eq!(lost_at, Some(71));
        let mut regained_at = None;
        for k in 101..=200u64 {
            if link
                .update(k * 10 * MS, &frame(1500.0, 2000.0, false))
                .regained
            {
                regained_at = Some(k);
            }
        }
        assert_eq!(regained_at, Some(151), "after 0.5 s of good frames");
        let c = link.update(2010 * MS, &frame(1500.0, 2000.0, true));
        assert!(!c.lost, "the flag stops freshness; the time-out decides");
        let mut lost_at = None;
        for k in 202..=300u64 {
            if link.update(k * 10 * MS, &frame(1500.0, 2000.0, true)).lost {
                lost_at = Some(k);
            }
        }
        assert_eq!(lost_at, Some(251));
        assert!(link.mode().is_none());
    }

    #[test]
    fn a_fade_removes_the_step_linearly() {
        let last = Controls {
            aileron_rad: 0.2,
            elevator_rad: -0.1,
            rudder_rad: 0.0,
            throttle: 0.9,
        };
        let new = Controls {
            aileron_rad: 0.0,
            elevator_rad: 0.0,
            rudder_rad: 0.0,
            throttle: 0.4,
        };
        let mut t = Transition::default();
        t.start(&last, &new, 4);
        let out: Vec<f64> = (0..5).map(|_| t.apply(new).aileron_rad).collect();
        for (got, want) in out.iter().zip([0.15, 0.1, 0.05, 0.0, 0.0]) {
            assert!((got - want).abs() < 1e-15, "{out:?}");
        }
        assert!(!t.active());
    }

    #[test]
    fn bad_fields_are_named() {
        let c = RcConfig {
            mode_channel: 17,
            ..RcConfig::default()
        };
        assert_eq!(
            c.first_violation(),
            Some((
                "rc.mode_channel".into(),
                "must be within 1..=16, got 17".into()
            ))
        );
        let c = RcConfig {
            pitch: RcAxis {
                trim_us: 900.0,
                ..RcAxis::stick(2)
            },
            ..RcConfig::default()
        };
        assert_eq!(c.first_violation().unwrap().0, "rc.pitch.min_us");
        let e = toml::from_str::<RcConfig>("modes = []").unwrap_err();
        assert!(
            e.message()
                .contains("rc.modes must have 1..=6 entries, got 0"),
            "{e}"
        );
        let c: RcConfig =
            toml::from_str("modes = [\"fbwa\", \"auto\"]\nloss_action = \"glide\"").unwrap();
        assert_eq!(c.modes.modes(), [RcMode::Fbwa, RcMode::Auto]);
        assert_eq!(c.loss_action, RcLossAction::Glide);
        assert_eq!(RcConfig::default().first_violation(), None);
    }
}

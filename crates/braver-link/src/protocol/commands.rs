//! Commands (COMMAND_LONG and COMMAND_INT alike, by MAV_CMD number, and SET_MODE), each
//! answered by one COMMAND_ACK to the sender: at once when the link decides (a request for a
//! message, a refused mode), else when the loop's outcome comes back (arming, disarming, a
//! mode, a speed, the current item). A command Braver does not serve is answered
//! MAV_RESULT_UNSUPPORTED, whatever its number; a mode it does not understand (a custom
//! submode, the test or HIL flag, a mode number ArduPlane's table gives to a mode Braver does
//! not fly) is refused, never mapped to another.

use super::{Ground, Out, Sender, modes};
use crate::protocol::inbound::Command;
use crate::snapshot::Snapshot;
use braver_flight::Home;
use braver_flight::core::autopilot::LoiterCircle;
use braver_flight::host::ground::GroundCommand;
use mavlink::MessageData;
use mavlink::common::*;

/// MAV_CMD_DO_ORBIT.
pub const DO_ORBIT: u16 = 34;
/// MAV_CMD_DO_REPOSITION.
pub const DO_REPOSITION: u16 = 192;
/// MAV_CMD_NAV_LOITER_UNLIM as a command: loiter here.
pub const NAV_LOITER_UNLIM: u16 = 17;
/// MAV_CMD_NAV_RETURN_TO_LAUNCH.
pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
/// MAV_CMD_DO_SET_MODE.
pub const DO_SET_MODE: u16 = 176;
/// MAV_CMD_DO_CHANGE_SPEED.
pub const DO_CHANGE_SPEED: u16 = 178;
/// MAV_CMD_DO_SET_HOME.
pub const DO_SET_HOME: u16 = 179;
/// MAV_CMD_DO_SET_STANDARD_MODE.
pub const DO_SET_STANDARD_MODE: u16 = 262;
/// MAV_CMD_DO_SET_MISSION_CURRENT.
pub const DO_SET_MISSION_CURRENT: u16 = 224;
/// MAV_CMD_MISSION_START.
pub const MISSION_START: u16 = 300;
/// MAV_CMD_COMPONENT_ARM_DISARM.
pub const COMPONENT_ARM_DISARM: u16 = 400;
/// MAV_CMD_GET_HOME_POSITION.
pub const GET_HOME_POSITION: u16 = 410;
/// MAV_CMD_GET_MESSAGE_INTERVAL.
pub const GET_MESSAGE_INTERVAL: u16 = 510;
/// MAV_CMD_SET_MESSAGE_INTERVAL.
pub const SET_MESSAGE_INTERVAL: u16 = 511;
/// MAV_CMD_REQUEST_MESSAGE.
pub const REQUEST_MESSAGE: u16 = 512;
/// MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES.
pub const REQUEST_AUTOPILOT_CAPABILITIES: u16 = 520;

/// ARM_DISARM's param2 that forces a disarm in flight (ArduPilot's and PX4's magic number).
pub const FORCE_DISARM: f32 = 21196.0;

/// The base-mode flags a mode request may carry that describe a mode (ignored: the custom mode
/// says it) or the armed state (ignored: arming is its own command). MAV_MODE_FLAG_TEST and
/// MAV_MODE_FLAG_HIL_ENABLED ask for something Braver does not do and are refused.
const DESCRIPTIVE_FLAGS: u32 = 4 | 8 | 16 | 64 | 128;
/// MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.
const CUSTOM_MODE_ENABLED: u32 = 1;

/// The message ids of the streams ([`super::STREAMS`] then [`super::EXTRA_STREAMS`]).
pub const STREAM_IDS: [u32; super::ALL_STREAMS] = [
    HEARTBEAT_DATA::ID,
    SYS_STATUS_DATA::ID,
    ATTITUDE_DATA::ID,
    GLOBAL_POSITION_INT_DATA::ID,
    GPS_RAW_INT_DATA::ID,
    VFR_HUD_DATA::ID,
    SERVO_OUTPUT_RAW_DATA::ID,
    MISSION_CURRENT_DATA::ID,
    NAV_CONTROLLER_OUTPUT_DATA::ID,
    EXTENDED_SYS_STATE_DATA::ID,
    HOME_POSITION_DATA::ID,
    CURRENT_MODE_DATA::ID,
];

/// A whole number within `lo..=hi`, else `None`.
fn whole(v: f32, lo: f64, hi: f64) -> Option<u32> {
    let v = f64::from(v);
    (v.is_finite() && v.fract() == 0.0 && (lo..=hi).contains(&v)).then_some(v as u32)
}

impl Ground {
    pub(super) fn command_in(&mut self, c: &Command, from: Sender, out: &mut Out) {
        let n = c.number;
        let [p1, p2, p3, _] = c.params;
        let now = |out: &mut Out, result| Ground::ack(out, n, result, from);
        match n {
            COMPONENT_ARM_DISARM => match whole(p1, 0.0, 1.0) {
                Some(1) => self.command(out, Some((n, from)), GroundCommand::Arm),
                Some(_) => self.command(
                    out,
                    Some((n, from)),
                    GroundCommand::Disarm {
                        forced: p2 == FORCE_DISARM,
                    },
                ),
                None => {
                    Self::warn(out, &format!("ARM_DISARM param1: must be 0 or 1, got {p1}"));
                    now(out, MavResult::MAV_RESULT_DENIED);
                }
            },
            DO_SET_MODE => self.set_mode(p1, p2, p3, n, from, out),
            DO_CHANGE_SPEED => {
                if p1 != 0.0 {
                    Self::warn(out, &format!("speed type {p1} refused: only airspeed (0)"));
                    now(out, MavResult::MAV_RESULT_UNSUPPORTED);
                } else if p2 == -1.0 {
                    // "No change" in the MAVLink definition.
                    now(out, MavResult::MAV_RESULT_ACCEPTED);
                } else {
                    let v = f64::from(p2);
                    if v.is_finite() && (1.0..=60.0).contains(&v) {
                        self.params.airspeed_mps = v;
                    }
                    self.command(out, Some((n, from)), GroundCommand::ChangeAirspeed(v));
                }
            }
            MISSION_START => self.mode_by_name("AUTO", n, from, out),
            NAV_RETURN_TO_LAUNCH => self.mode_by_name("RTL", n, from, out),
            NAV_LOITER_UNLIM => self.mode_by_name("LOITER", n, from, out),
            DO_SET_MISSION_CURRENT => match whole(p1, -1.0, 65_535.0) {
                // −1: the current item stays (a reset of the mission's progress only).
                None if p1 == -1.0 => now(out, MavResult::MAV_RESULT_ACCEPTED),
                Some(seq) => {
                    if let Err(e) = self.set_current(seq as u16, Some((n, from)), out) {
                        Self::warn(out, &e);
                        now(out, MavResult::MAV_RESULT_DENIED);
                    }
                }
                None => {
                    Self::warn(out, &format!("set current: {p1} is not an item number"));
                    now(out, MavResult::MAV_RESULT_DENIED);
                }
            },
            REQUEST_MESSAGE if whole(p1, 0.0, 1e3) == Some(AVAILABLE_MODES_DATA::ID) => {
                // param2: the mode's index from 1, or 0 for every mode.
                let count = modes::available().count();
                match whole(p2, 0.0, count as f64) {
                    Some(k) => {
                        now(out, MavResult::MAV_RESULT_ACCEPTED);
                        for (i, m) in modes::available().enumerate() {
                            if k == 0 || k as usize == i + 1 {
                                out.messages.push(available_mode(m, i, count));
                            }
                        }
                    }
                    None => {
                        Self::warn(out, &format!("AVAILABLE_MODES: no mode {p2} (1..={count})"));
                        now(out, MavResult::MAV_RESULT_DENIED);
                    }
                }
            }
            DO_SET_STANDARD_MODE => match whole(p1, 1.0, 255.0).and_then(modes::of_standard) {
                Some(m) => self.select_mode(m, n, from, out),
                None => {
                    Self::warn(out, &format!("standard mode {p1}: not one Braver flies"));
                    now(out, MavResult::MAV_RESULT_UNSUPPORTED);
                }
            },
            REQUEST_MESSAGE => {
                let id = whole(p1, 0.0, 16_777_215.0);
                match id.and_then(|id| self.message_of(id)) {
                    Some(m) => {
                        now(out, MavResult::MAV_RESULT_ACCEPTED);
                        out.messages.push(m);
                    }
                    None => {
                        Self::warn(out, &format!("REQUEST_MESSAGE: message {p1} not served"));
                        now(out, MavResult::MAV_RESULT_UNSUPPORTED);
                    }
                }
            }
            REQUEST_AUTOPILOT_CAPABILITIES => {
                now(out, MavResult::MAV_RESULT_ACCEPTED);
                out.messages.push(autopilot_version());
            }
            GET_HOME_POSITION => {
                now(out, MavResult::MAV_RESULT_ACCEPTED);
                out.messages.push(self.home_position());
            }
            SET_MESSAGE_INTERVAL => {
                let stream = whole(p1, 0.0, 16_777_215.0)
                    .and_then(|id| STREAM_IDS.iter().position(|&s| s == id));
                let Some(i) = stream else {
                    Self::warn(out, &format!("message interval: {p1} is not streamed"));
                    return now(out, MavResult::MAV_RESULT_UNSUPPORTED);
                };
                let interval_us = f64::from(p2);
                let hz = if interval_us == -1.0 {
                    0.0
                } else if interval_us == 0.0 {
                    self.default_hz[i]
                } else {
                    1e6 / interval_us
                };
                // The `[mavlink]` table's bounds; the heartbeat never stops.
                let lo = if i == 0 { 0.2 } else { 0.0 };
                if !(hz.is_finite() && (lo..=50.0).contains(&hz)) || interval_us < -1.0 {
                    Self::warn(
                        out,
                        &format!("message interval {interval_us} us: not {lo}..=50 Hz"),
                    );
                    return now(out, MavResult::MAV_RESULT_DENIED);
                }
                self.hz[i] = hz;
                now(out, MavResult::MAV_RESULT_ACCEPTED);
            }
            GET_MESSAGE_INTERVAL => {
                let stream = whole(p1, 0.0, 16_777_215.0)
                    .and_then(|id| STREAM_IDS.iter().position(|&s| s == id));
                now(out, MavResult::MAV_RESULT_ACCEPTED);
                let interval_us = match stream {
                    None => 0,
                    Some(i) if self.hz[i] == 0.0 => -1,
                    Some(i) => (1e6 / self.hz[i]).round() as i32,
                };
                out.messages
                    .push(MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                        interval_us,
                        message_id: whole(p1, 0.0, 65_535.0).unwrap_or(0) as u16,
                    }));
            }
            DO_REPOSITION | DO_ORBIT => match self.circle(c) {
                Ok(cmd) => self.command(out, Some((n, from)), cmd),
                Err(why) => {
                    Self::warn(out, &why);
                    now(out, MavResult::MAV_RESULT_DENIED);
                }
            },
            DO_SET_HOME => match self.set_home_asked(c) {
                Ok(home) => self.command(out, Some((n, from)), GroundCommand::SetHome(home)),
                Err(why) => {
                    Self::warn(out, &why);
                    now(out, MavResult::MAV_RESULT_DENIED);
                }
            },
            _ => {
                Self::warn(out, &format!("command {n} is not one Braver serves"));
                now(out, MavResult::MAV_RESULT_UNSUPPORTED);
            }
        }
    }

    /// DO_REPOSITION's or DO_ORBIT's circle (COMMAND_INT: a position in a global frame).
    fn circle(&self, c: &Command) -> Result<GroundCommand, String> {
        let name = if c.number == DO_ORBIT {
            "orbit"
        } else {
            "reposition"
        };
        let Some(frame) = c.frame else {
            return Err(format!("{name}: send it as COMMAND_INT (a position)"));
        };
        let [p1, _, p3, p4] = c.params.map(f64::from);
        let (radius_m, clockwise) = if c.number == DO_ORBIT {
            if !(p4.is_nan() || p4 == 0.0) {
                return Err(format!("orbit: {p4} orbits; only 0 (forever) is flown"));
            }
            if p1.is_nan() {
                (0.0, true)
            } else {
                (p1.abs(), p1 >= 0.0)
            }
        } else {
            (if p3.is_nan() { 0.0 } else { p3 }, p4 != 1.0)
        };
        let [lat, lon, z] = c.position;
        // INT32_MAX (as degrees) in x and y: "the current position".
        let here = |v: f64| v >= f64::from(i32::MAX) / 1e7;
        let center_ne_m = if here(lat) || here(lon) {
            let s = self
                .latest
                .as_ref()
                .ok_or(format!("{name}: no position yet"))?;
            [s.pos_ned_m[0], s.pos_ned_m[1]]
        } else {
            if !(lat.abs() <= 89.0 && lon.abs() <= 180.0) {
                return Err(format!("{name}: no such point ({lat}, {lon})"));
            }
            let (n, e) = self.origin.north_east_m(lat, lon);
            [n, e]
        };
        // The loop holds altitudes above the origin.
        let altitude_m = match frame {
            _ if z.is_nan() => f64::NAN,
            0 | 5 => z - self.origin.h_msl_m,
            3 | 6 => z + self.home().h_msl_m - self.origin.h_msl_m,
            f => return Err(format!("{name}: frame {f} is not global (0, 3, 5, 6)")),
        };
        Ok(GroundCommand::LoiterAt {
            circle: LoiterCircle {
                center_ne_m,
                radius_m,
                clockwise,
            },
            altitude_m,
        })
    }

    /// DO_SET_HOME's home (COMMAND_LONG: param5..7 latitude, longitude, altitude above mean
    /// sea level; COMMAND_INT: x, y, z in a global frame, z above home in a relative one), or
    /// with param1 1 (or latitude and longitude 0) where the airplane is, as ArduPlane takes it. The loop checks it further
    /// (finite, within 50 km of the origin).
    fn set_home_asked(&self, c: &Command) -> Result<Home, String> {
        let [p1, ..] = c.params;
        let [lat, lon, z] = c.position;
        match p1 {
            1.0 => return self.home_asked(None),
            // As ArduPilot: no latitude and longitude is "here" too (0°, 0° is no airfield).
            0.0 if lat == 0.0 && lon == 0.0 => return self.home_asked(None),
            0.0 => {}
            _ => {
                return Err(format!(
                    "set home param1: 1 (here) or 0 (a position), got {p1}"
                ));
            }
        }
        let h_msl_m = match c.frame {
            None | Some(0 | 5) => z,
            Some(3 | 6) => z + self.home().h_msl_m,
            Some(f) => return Err(format!("set home: frame {f} is not global (0, 3, 5, 6)")),
        };
        self.home_asked(Some(Home {
            lat_deg: lat,
            lon_deg: lon,
            h_msl_m,
        }))
    }

    /// The home asked: `asked`, or where the airplane is (`None`, from its GPS position).
    pub(super) fn home_asked(&self, asked: Option<Home>) -> Result<Home, String> {
        if let Some(h) = asked {
            return Ok(h);
        }
        match self.latest {
            Some(s) if s.healthy[0] => {
                let (lat_deg, lon_deg) = self.origin.lat_lon_deg(s.pos_ned_m[0], s.pos_ned_m[1]);
                Ok(Home {
                    lat_deg,
                    lon_deg,
                    h_msl_m: self.origin.h_msl_m + s.altitude_m,
                })
            }
            _ => Err("set home here refused: no GPS position".into()),
        }
    }

    /// CURRENT_MODE: the mode flown (ArduPlane's number and its standard mode); the intended
    /// mode is the automatic one the switch overrides, if it does.
    pub(super) fn current_mode(&self, s: &Snapshot) -> MavMessage {
        let flown = modes::flown(s.mode, s.guided, s.rc_mode);
        let intended = modes::of_braver(s.mode, s.guided);
        MavMessage::CURRENT_MODE(CURRENT_MODE_DATA {
            custom_mode: flown.map_or(u32::MAX, |m| m.custom_mode),
            intended_custom_mode: intended.map_or(0, |m| m.custom_mode),
            standard_mode: flown.map_or(MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD, |m| {
                m.standard
            }),
        })
    }

    /// The message `id` as it stands now, for REQUEST_MESSAGE.
    fn message_of(&self, id: u32) -> Option<MavMessage> {
        if id == AUTOPILOT_VERSION_DATA::ID {
            return Some(autopilot_version());
        }
        if id == AVAILABLE_MODES_MONITOR_DATA::ID {
            // The set of modes never changes in flight: its sequence stays 0.
            return Some(MavMessage::AVAILABLE_MODES_MONITOR(
                AVAILABLE_MODES_MONITOR_DATA { seq: 0 },
            ));
        }
        let i = STREAM_IDS.iter().position(|&s| s == id)?;
        self.stream(i)
    }

    fn mode_by_name(&mut self, name: &str, n: u16, from: Sender, out: &mut Out) {
        if let Some(m) = modes::MODES.iter().find(|m| m.name == name) {
            self.command(out, Some((n, from)), GroundCommand::SetMode(m.braver));
        }
    }

    /// DO_SET_MODE's (or SET_MODE's) base mode, custom mode and custom submode.
    pub(super) fn set_mode(
        &mut self,
        base: f32,
        custom: f32,
        submode: f32,
        n: u16,
        from: Sender,
        out: &mut Out,
    ) {
        let refuse = |out: &mut Out, result, why: String| {
            Self::warn(out, &why);
            Self::ack(out, n, result, from);
        };
        let Some(flags) = whole(base, 0.0, 255.0) else {
            return refuse(
                out,
                MavResult::MAV_RESULT_UNSUPPORTED,
                format!("mode refused: base mode {base} is not flags"),
            );
        };
        if flags & CUSTOM_MODE_ENABLED == 0 {
            return refuse(
                out,
                MavResult::MAV_RESULT_UNSUPPORTED,
                format!("mode refused: base mode {flags}, no custom flag"),
            );
        }
        let unknown = flags & !(CUSTOM_MODE_ENABLED | DESCRIPTIVE_FLAGS);
        if unknown != 0 {
            return refuse(
                out,
                MavResult::MAV_RESULT_UNSUPPORTED,
                format!("mode refused: base-mode flags {unknown} (test/HIL)"),
            );
        }
        if submode != 0.0 {
            return refuse(
                out,
                MavResult::MAV_RESULT_UNSUPPORTED,
                format!("mode refused: custom submode {submode}"),
            );
        }
        let wire = whole(custom, 0.0, f64::from(u32::MAX)).and_then(modes::of_custom);
        match wire {
            Some(m) => self.select_mode(m, n, from, out),
            None => {
                let name = whole(custom, 0.0, f64::from(u32::MAX))
                    .and_then(modes::arduplane_name)
                    .map_or(String::new(), |s| format!(" ({s})"));
                refuse(
                    out,
                    MavResult::MAV_RESULT_DENIED,
                    format!("mode {custom}{name}: not a mode Braver flies"),
                );
            }
        }
    }

    /// Flies mode `m` (asked by DO_SET_MODE, SET_MODE or DO_SET_STANDARD_MODE as command `n`).
    fn select_mode(&mut self, m: &modes::WireMode, n: u16, from: Sender, out: &mut Out) {
        let refuse = |out: &mut Out, why: String| {
            Self::warn(out, &why);
            Self::ack(out, n, MavResult::MAV_RESULT_DENIED, from);
        };
        match m {
            m if m.rc_only => refuse(
                out,
                format!(
                    "mode {} ({}): only the safety pilot's switch selects it",
                    m.custom_mode, m.name
                ),
            ),
            // GUIDED without a target: circle where the airplane is, as ArduPlane does.
            m if m.guided => match self.latest.as_ref() {
                Some(s) => {
                    let cmd = GroundCommand::LoiterAt {
                        circle: LoiterCircle {
                            center_ne_m: [s.pos_ned_m[0], s.pos_ned_m[1]],
                            radius_m: 0.0,
                            clockwise: true,
                        },
                        altitude_m: f64::NAN,
                    };
                    self.command(out, Some((n, from)), cmd)
                }
                None => refuse(out, "GUIDED: no position yet".into()),
            },
            m => self.command(out, Some((n, from)), GroundCommand::SetMode(m.braver)),
        }
    }
}

/// AVAILABLE_MODES of mode `m`, the `i`-th (from 0) of `count`: its standard mode and
/// ArduPlane's number, named only if non-standard; the RC modes not selectable from the ground.
fn available_mode(m: &modes::WireMode, i: usize, count: usize) -> MavMessage {
    let standard = m.standard != MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD;
    let mut name = [0u8; 35];
    if !standard {
        name[..m.name.len()].copy_from_slice(m.name.as_bytes());
    }
    MavMessage::AVAILABLE_MODES(AVAILABLE_MODES_DATA {
        custom_mode: m.custom_mode,
        properties: if m.rc_only {
            MavModeProperty::MAV_MODE_PROPERTY_NOT_USER_SELECTABLE
        } else {
            MavModeProperty::empty()
        },
        number_modes: count as u8,
        mode_index: (i + 1) as u8,
        standard_mode: m.standard,
        mode_name: mavlink::types::CharArray::new(name),
    })
}

/// AUTOPILOT_VERSION: the protocols served and Braver's version (major.minor.patch, official
/// release type 255).
pub fn autopilot_version() -> MavMessage {
    let v = |s: &str| s.parse::<u32>().unwrap_or(0).min(255);
    let version = (v(env!("CARGO_PKG_VERSION_MAJOR")) << 24)
        | (v(env!("CARGO_PKG_VERSION_MINOR")) << 16)
        | (v(env!("CARGO_PKG_VERSION_PATCH")) << 8)
        | 255;
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        flight_sw_version: version,
        ..Default::default()
    })
}

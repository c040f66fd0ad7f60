//! The ground station's side of the conversation, as a state machine that takes messages in
//! and gives messages (and commands for the loop) out, with no sockets: commands
//! (COMMAND_LONG and SET_MODE, each answered by COMMAND_ACK, with a STATUSTEXT giving the
//! reason of a refusal), the mission protocol (upload, download, clear, set current; see the
//! MAVLink "Mission Protocol" microservice), the parameter protocol, and STATUSTEXT for the
//! loop's events.
//!
//! Commands whose outcome the loop decides (arming, mode changes, ...) go out with a token; the
//! COMMAND_ACK waits for the outcome to come back ([`Ground::outcome`]).
//!
//! SET_MODE, MISSION_REQUEST and MISSION_SET_CURRENT are deprecated in the common set but
//! ground stations still send them; the `_INT` frames are deprecated synonyms that pymavlink
//! and QGroundControl still use. Both are taken, hence the `allow(deprecated)`.
#![allow(deprecated)]

use crate::params::Params;
use crate::telemetry::statustext;
use braver_flight::Home;
use braver_flight::core::health::{Event, EventKind};
use braver_flight::core::mission::{
    MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_INT, MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, MAV_FRAME_MISSION,
    MAX_MISSION_ITEMS, Mission, MissionBuilder, WireItem,
};
use braver_flight::core::params::PARAMS;
use braver_flight::host::ground::{CommandRefusal, GroundCommand};
use mavlink::common::*;

/// Braver's system id.
pub const SYSTEM_ID: u8 = 1;
/// Braver's component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;

/// How long an upload waits for the next item before asking again, s.
pub const UPLOAD_RETRY_S: f64 = 1.0;
/// How many times it asks before giving up.
pub const UPLOAD_RETRIES: u32 = 5;

#[derive(Debug, Clone, Copy)]
struct Upload {
    count: u16,
    next: u16,
    builder: MissionBuilder,
    asked_s: f64,
    retries: u32,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    token: u32,
    command: MavCmd,
}

/// The conversation with the ground station.
#[derive(Debug, Clone)]
pub struct Ground {
    home: Home,
    params: Params,
    mission: Mission,
    upload: Option<Upload>,
    pending: Vec<Pending>,
    next_token: u32,
}

/// What handling a message produced.
#[derive(Debug, Default)]
pub struct Out {
    /// Messages to send.
    pub messages: Vec<MavMessage>,
    /// Commands for the loop, each with its token.
    pub commands: Vec<(u32, GroundCommand)>,
}

fn mav_cmd_number(c: MavCmd) -> u16 {
    c as u32 as u16
}

fn nav_mav_cmd(n: u16) -> MavCmd {
    match n {
        16 => MavCmd::MAV_CMD_NAV_WAYPOINT,
        17 => MavCmd::MAV_CMD_NAV_LOITER_UNLIM,
        19 => MavCmd::MAV_CMD_NAV_LOITER_TIME,
        20 => MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
        _ => MavCmd::MAV_CMD_DO_CHANGE_SPEED,
    }
}

fn frame_number(f: MavFrame) -> u8 {
    f as u32 as u8
}

fn mav_frame(n: u8) -> MavFrame {
    match n {
        MAV_FRAME_GLOBAL => MavFrame::MAV_FRAME_GLOBAL,
        MAV_FRAME_GLOBAL_INT => MavFrame::MAV_FRAME_GLOBAL_INT,
        MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        MAV_FRAME_MISSION => MavFrame::MAV_FRAME_MISSION,
        _ => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
    }
}

fn param_id(name: &str) -> mavlink::types::CharArray<16> {
    let mut b = [0u8; 16];
    b[..name.len()].copy_from_slice(name.as_bytes());
    mavlink::types::CharArray::new(b)
}

/// Whether a message addressed to `target` is for Braver (or for everyone).
fn for_us(target: u8) -> bool {
    target == 0 || target == SYSTEM_ID
}

impl Ground {
    /// A conversation about `home`, with the loop's parameters and mission as they start.
    pub fn new(home: Home, params: Params, mission: Mission) -> Self {
        Self {
            home,
            params,
            mission,
            upload: None,
            pending: Vec::new(),
            next_token: 1,
        }
    }

    /// The parameters as last set.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The mission as the ground last set it.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    fn command(&mut self, out: &mut Out, command: MavCmd, c: GroundCommand) {
        let token = self.next_token;
        self.next_token = self.next_token.wrapping_add(1).max(1);
        out.commands.push((token, c));
        self.pending.push(Pending { token, command });
    }

    fn ack(out: &mut Out, command: MavCmd, result: MavResult) {
        out.messages.push(MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command,
            result,
        }));
    }

    /// The loop's outcome of command `token`: its COMMAND_ACK (and the reason of a refusal).
    pub fn outcome(&mut self, token: u32, refusal: Option<CommandRefusal>, out: &mut Out) {
        let Some(k) = self.pending.iter().position(|p| p.token == token) else {
            return;
        };
        let p = self.pending.swap_remove(k);
        if p.command == MavCmd::MAV_CMD_REQUEST_MESSAGE {
            // A parameter or mission change applied: no COMMAND_ACK belongs to it.
            if let Some(r) = refusal {
                out.messages.push(statustext(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &r.to_string(),
                ));
            }
            return;
        }
        match refusal {
            None => Self::ack(out, p.command, MavResult::MAV_RESULT_ACCEPTED),
            Some(r) => {
                out.messages.push(statustext(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &r.to_string(),
                ));
                let result = match r {
                    CommandRefusal::Arm(_) => MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
                    _ => MavResult::MAV_RESULT_DENIED,
                };
                Self::ack(out, p.command, result);
            }
        }
    }

    /// A STATUSTEXT for one of the loop's events (mode changes, failsafes, link loss, items).
    pub fn event(&self, e: &Event, out: &mut Out) {
        let severity = match e.kind {
            EventKind::SourceLost
            | EventKind::Terminated
            | EventKind::OverrunStorm
            | EventKind::FenceBreach
            | EventKind::LinkLost
            | EventKind::PortLost => MavSeverity::MAV_SEVERITY_CRITICAL,
            EventKind::ArmRefused => MavSeverity::MAV_SEVERITY_WARNING,
            _ => MavSeverity::MAV_SEVERITY_INFO,
        };
        let text = e.to_string();
        // "t = 12.340 s: " is the log's prefix; the ground station stamps its own time.
        let text = text.split_once(": ").map_or(text.as_str(), |(_, t)| t);
        out.messages.push(statustext(severity, text));
    }

    /// Asks for the next item of an upload again if it is overdue (`now_s`: the link's clock).
    pub fn tick(&mut self, now_s: f64, out: &mut Out) {
        if let Some(u) = self.upload.as_mut() {
            if now_s - u.asked_s >= UPLOAD_RETRY_S {
                if u.retries >= UPLOAD_RETRIES {
                    self.upload = None;
                    out.messages.push(statustext(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        "mission upload timed out",
                    ));
                    return;
                }
                u.retries += 1;
                u.asked_s = now_s;
                out.messages.push(request_item(u.next));
            }
        }
    }

    /// Handles one message from the ground at the link's clock `now_s`.
    pub fn handle(&mut self, msg: &MavMessage, now_s: f64, out: &mut Out) {
        match msg {
            // Only ground stations' heartbeats keep the link alive.
            MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS => {
                out.commands.push((0, GroundCommand::Heartbeat));
            }
            MavMessage::COMMAND_LONG(c) if for_us(c.target_system) => self.command_long(c, out),
            MavMessage::SET_MODE(m) if for_us(m.target_system) => {
                self.set_mode(m.custom_mode, MavCmd::MAV_CMD_DO_SET_MODE, out);
            }
            MavMessage::MISSION_COUNT(c) if for_us(c.target_system) => {
                if usize::from(c.count) > MAX_MISSION_ITEMS {
                    out.messages
                        .push(mission_ack(MavMissionResult::MAV_MISSION_NO_SPACE));
                    out.messages.push(statustext(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        &format!("mission of {} items: at most {MAX_MISSION_ITEMS}", c.count),
                    ));
                } else if c.count == 0 {
                    self.set_mission(Mission::new(), out);
                    out.messages
                        .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED));
                } else {
                    self.upload = Some(Upload {
                        count: c.count,
                        next: 0,
                        builder: MissionBuilder::default(),
                        asked_s: now_s,
                        retries: 0,
                    });
                    out.messages.push(request_item(0));
                }
            }
            MavMessage::MISSION_ITEM_INT(item) if for_us(item.target_system) => {
                self.mission_item(item, now_s, out)
            }
            MavMessage::MISSION_REQUEST_LIST(r) if for_us(r.target_system) => {
                out.messages
                    .push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                        count: self.mission.len() as u16,
                        ..Default::default()
                    }));
            }
            MavMessage::MISSION_REQUEST_INT(r) if for_us(r.target_system) => {
                self.send_item(r.seq, out)
            }
            MavMessage::MISSION_REQUEST(r) if for_us(r.target_system) => self.send_item(r.seq, out),
            MavMessage::MISSION_CLEAR_ALL(r) if for_us(r.target_system) => {
                self.upload = None;
                self.set_mission(Mission::new(), out);
                out.messages
                    .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED));
            }
            MavMessage::MISSION_SET_CURRENT(r) if for_us(r.target_system) => {
                if usize::from(r.seq) < self.mission.len() {
                    self.command(
                        out,
                        MavCmd::MAV_CMD_REQUEST_MESSAGE,
                        GroundCommand::SetCurrentItem(r.seq),
                    );
                    out.messages
                        .push(MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
                            seq: r.seq,
                        }));
                } else {
                    out.messages.push(statustext(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        &format!("no mission item {}", r.seq),
                    ));
                }
            }
            MavMessage::PARAM_REQUEST_LIST(r) if for_us(r.target_system) => {
                for i in 0..Params::COUNT {
                    out.messages.push(self.param_value(i));
                }
            }
            MavMessage::PARAM_REQUEST_READ(r) if for_us(r.target_system) => {
                let index = if r.param_index >= 0 {
                    Some(r.param_index as usize).filter(|&i| i < Params::COUNT)
                } else {
                    r.param_id.to_str().ok().and_then(Params::index)
                };
                if let Some(i) = index {
                    out.messages.push(self.param_value(i));
                }
            }
            MavMessage::PARAM_SET(p) if for_us(p.target_system) => {
                let name = p.param_id.to_str().unwrap_or("");
                let Some(i) = Params::index(name) else {
                    out.messages.push(statustext(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        &format!("no parameter {name:?}"),
                    ));
                    return;
                };
                match self.params.set(i, f64::from(p.param_value)) {
                    Ok(c) => self.command(out, MavCmd::MAV_CMD_REQUEST_MESSAGE, c),
                    Err(e) => out
                        .messages
                        .push(statustext(MavSeverity::MAV_SEVERITY_WARNING, &e)),
                }
                // The value as it now stands (unchanged after a refusal), as the protocol asks.
                out.messages.push(self.param_value(i));
            }
            _ => {}
        }
    }

    fn param_value(&self, i: usize) -> MavMessage {
        MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: self.params.value(i).unwrap_or(f64::NAN) as f32,
            param_count: Params::COUNT as u16,
            param_index: i as u16,
            param_id: param_id(PARAMS[i].id),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        })
    }

    fn set_mission(&mut self, mission: Mission, out: &mut Out) {
        self.mission = mission;
        self.command(
            out,
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            GroundCommand::SetMission(mission),
        );
    }

    fn set_mode(&mut self, custom_mode: u32, command: MavCmd, out: &mut Out) {
        match u8::try_from(custom_mode) {
            Ok(n) if n < 5 => self.command(out, command, GroundCommand::SetMode(n)),
            _ => {
                out.messages.push(statustext(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &format!("no custom mode {custom_mode} (0 level .. 4 return)"),
                ));
                Self::ack(out, command, MavResult::MAV_RESULT_DENIED);
            }
        }
    }

    fn command_long(&mut self, c: &COMMAND_LONG_DATA, out: &mut Out) {
        match c.command {
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM => {
                let cmd = if c.param1 >= 0.5 {
                    GroundCommand::Arm
                } else {
                    GroundCommand::Disarm
                };
                self.command(out, c.command, cmd);
            }
            MavCmd::MAV_CMD_DO_SET_MODE => {
                if c.param1.is_finite()
                    && (c.param1 as u32
                        & MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as u32)
                        != 0
                    && c.param2.is_finite()
                    && c.param2 >= 0.0
                {
                    self.set_mode(c.param2 as u32, c.command, out);
                } else {
                    out.messages.push(statustext(
                        MavSeverity::MAV_SEVERITY_WARNING,
                        "DO_SET_MODE needs the custom-mode flag and a custom mode",
                    ));
                    Self::ack(out, c.command, MavResult::MAV_RESULT_DENIED);
                }
            }
            MavCmd::MAV_CMD_DO_CHANGE_SPEED => {
                let v = f64::from(c.param2);
                self.params.airspeed_mps = if v.is_finite() && (1.0..=60.0).contains(&v) {
                    v
                } else {
                    self.params.airspeed_mps
                };
                self.command(out, c.command, GroundCommand::ChangeAirspeed(v));
            }
            MavCmd::MAV_CMD_MISSION_START => {
                self.command(out, c.command, GroundCommand::SetMode(2));
            }
            MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH => {
                self.command(out, c.command, GroundCommand::SetMode(4));
            }
            other => Self::ack(out, other, MavResult::MAV_RESULT_UNSUPPORTED),
        }
    }

    fn mission_item(&mut self, item: &MISSION_ITEM_INT_DATA, now_s: f64, out: &mut Out) {
        let Some(u) = self.upload.as_mut() else {
            return;
        };
        if item.seq != u.next {
            // A repeat of an earlier item (our request crossed it): ask again for the one due.
            out.messages.push(request_item(u.next));
            return;
        }
        let w = WireItem {
            command: mav_cmd_number(item.command),
            frame: frame_number(item.frame),
            params: [item.param1, item.param2, item.param3, item.param4].map(f64::from),
            lat_deg: f64::from(item.x) / 1e7,
            lon_deg: f64::from(item.y) / 1e7,
            altitude_m: f64::from(item.z),
        };
        if let Err(e) = u.builder.push(&w, self.home.h_msl_m) {
            let seq = item.seq;
            self.upload = None;
            out.messages.push(statustext(
                MavSeverity::MAV_SEVERITY_WARNING,
                &format!("item {seq}: {e}"),
            ));
            let result = if e.starts_with("command") {
                MavMissionResult::MAV_MISSION_UNSUPPORTED
            } else if e.starts_with("frame") {
                MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME
            } else {
                MavMissionResult::MAV_MISSION_INVALID
            };
            out.messages.push(mission_ack(result));
            return;
        }
        u.next += 1;
        u.asked_s = now_s;
        u.retries = 0;
        if u.next < u.count {
            out.messages.push(request_item(u.next));
        } else {
            let mission = u.builder.finish();
            self.upload = None;
            self.set_mission(mission, out);
            out.messages
                .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED));
        }
    }

    fn send_item(&self, seq: u16, out: &mut Out) {
        let Some(item) = self.mission.items().get(usize::from(seq)) else {
            out.messages
                .push(mission_ack(MavMissionResult::MAV_MISSION_INVALID_SEQUENCE));
            return;
        };
        let w = WireItem::from_item(item);
        let nan0 = |v: f64| if v.is_nan() { f32::NAN } else { v as f32 };
        out.messages
            .push(MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
                param1: nan0(w.params[0]),
                param2: nan0(w.params[1]),
                param3: nan0(w.params[2]),
                param4: nan0(w.params[3]),
                x: (w.lat_deg * 1e7).round() as i32,
                y: (w.lon_deg * 1e7).round() as i32,
                z: nan0(w.altitude_m),
                seq,
                command: nav_mav_cmd(w.command),
                frame: mav_frame(w.frame),
                current: 0,
                autocontinue: 1,
                ..Default::default()
            }));
    }
}

fn request_item(seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        ..Default::default()
    })
}

fn mission_ack(result: MavMissionResult) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        mavtype: result,
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_flight::Gains;

    fn ground() -> Ground {
        Ground::new(
            Home::default(),
            Params {
                gains: Gains::default(),
                airspeed_mps: 7.0,
                altitude_m: 50.0,
            },
            Mission::new(),
        )
    }

    fn item(seq: u16, command: MavCmd, lat: f64, lon: f64) -> MavMessage {
        MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            seq,
            command,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            x: (lat * 1e7) as i32,
            y: (lon * 1e7) as i32,
            z: 50.0,
            param2: 12.0,
            ..Default::default()
        })
    }

    #[test]
    fn an_upload_asks_for_each_item_and_hands_the_mission_over() {
        let mut g = ground();
        let mut out = Out::default();
        g.handle(
            &MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 2,
                ..Default::default()
            }),
            0.0,
            &mut out,
        );
        assert!(matches!(out.messages[0], MavMessage::MISSION_REQUEST_INT(ref r) if r.seq == 0));
        g.handle(
            &item(0, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.726, -100.313),
            0.1,
            &mut out,
        );
        assert!(matches!(out.messages[1], MavMessage::MISSION_REQUEST_INT(ref r) if r.seq == 1));
        // Overdue: asked again.
        g.tick(1.2, &mut out);
        assert!(matches!(out.messages[2], MavMessage::MISSION_REQUEST_INT(ref r) if r.seq == 1));
        g.handle(
            &item(1, MavCmd::MAV_CMD_NAV_LOITER_UNLIM, 25.727, -100.313),
            1.3,
            &mut out,
        );
        assert!(matches!(
            out.messages[3],
            MavMessage::MISSION_ACK(ref a) if a.mavtype == MavMissionResult::MAV_MISSION_ACCEPTED
        ));
        let (_, GroundCommand::SetMission(m)) = out.commands[0] else {
            panic!("{:?}", out.commands)
        };
        assert_eq!(m.len(), 2);
        assert_eq!(m.items()[0].acceptance_radius_m, 12.0);
        // And it downloads back.
        let mut out = Out::default();
        g.handle(
            &MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq: 1,
                ..Default::default()
            }),
            2.0,
            &mut out,
        );
        let MavMessage::MISSION_ITEM_INT(ref back) = out.messages[0] else {
            panic!()
        };
        assert_eq!(back.command, MavCmd::MAV_CMD_NAV_LOITER_UNLIM);
        assert_eq!(back.x, 257_270_000);
    }

    #[test]
    fn a_bad_item_is_refused_with_the_reason() {
        let mut g = ground();
        let mut out = Out::default();
        g.handle(
            &MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 1,
                ..Default::default()
            }),
            0.0,
            &mut out,
        );
        g.handle(
            &item(0, MavCmd::MAV_CMD_NAV_LAND, 25.7, -100.3),
            0.1,
            &mut out,
        );
        assert!(matches!(
            out.messages.last(),
            Some(MavMessage::MISSION_ACK(a)) if a.mavtype == MavMissionResult::MAV_MISSION_UNSUPPORTED
        ));
        assert!(out.commands.is_empty());
        let mut out = Out::default();
        g.handle(
            &MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 65,
                ..Default::default()
            }),
            0.0,
            &mut out,
        );
        assert!(matches!(
            out.messages[0],
            MavMessage::MISSION_ACK(ref a) if a.mavtype == MavMissionResult::MAV_MISSION_NO_SPACE
        ));
    }

    #[test]
    fn arming_is_acknowledged_when_the_loop_says_how_it_went() {
        let mut g = ground();
        let mut out = Out::default();
        g.handle(
            &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                param1: 1.0,
                target_system: 1,
                ..Default::default()
            }),
            0.0,
            &mut out,
        );
        assert!(out.messages.is_empty());
        let (token, cmd) = out.commands[0];
        assert_eq!(cmd, GroundCommand::Arm);
        let refusal = CommandRefusal::Arm(braver_flight::core::cycle::ArmRefusal::Unhealthy(
            braver_flight::Source::Gps,
        ));
        g.outcome(token, Some(refusal), &mut out);
        let MavMessage::STATUSTEXT(ref t) = out.messages[0] else {
            panic!()
        };
        assert_eq!(
            t.text.to_str().unwrap(),
            "arming refused: gps is not healthy"
        );
        assert!(matches!(
            out.messages[1],
            MavMessage::COMMAND_ACK(ref a) if a.result == MavResult::MAV_RESULT_TEMPORARILY_REJECTED
        ));
        // Another system's command is not ours.
        let mut out = Out::default();
        g.handle(
            &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                target_system: 7,
                ..Default::default()
            }),
            0.0,
            &mut out,
        );
        assert!(out.commands.is_empty() && out.messages.is_empty());
    }
}

//! The ground station's side of the conversation, as a state machine that takes messages in
//! and gives messages (and commands for the loop) out, with no sockets: commands
//! ([`commands`]: COMMAND_LONG, COMMAND_INT and SET_MODE, each answered by COMMAND_ACK, with a
//! STATUSTEXT giving the reason of a refusal), the mission protocol ([`missions`]: upload,
//! download, clear, set current, item reached; the MAVLink "Mission Protocol" microservice),
//! the parameter protocol, the telemetry streams at their rates (changed by
//! SET_MESSAGE_INTERVAL), and STATUSTEXT for the loop's events.
//!
//! Braver speaks as an ArduPilot fixed-wing autopilot (HEARTBEAT: MAV_AUTOPILOT_ARDUPILOTMEGA,
//! MAV_TYPE_FIXED_WING), so that ground stations read its modes by ArduPlane's numbers
//! ([`modes`]) and its missions with ArduPilot's item 0 as home. Every reply goes to the
//! system and component that asked; telemetry to everyone.
//!
//! Commands whose outcome the loop decides (arming, mode changes, ...) go out with a token; the
//! COMMAND_ACK waits for the outcome to come back ([`Ground::outcome`]).
//!
//! SET_MODE, MISSION_REQUEST, MISSION_ITEM and MISSION_SET_CURRENT are deprecated in the common
//! set but ground stations still send them (the mission protocol asks a system to take
//! MISSION_ITEM too), hence the `allow(deprecated)`.
#![allow(deprecated)]

pub mod commands;
pub mod inbound;
pub mod missions;
pub mod modes;

use crate::params::Params;
use crate::snapshot::Snapshot;
use crate::telemetry::{self, Rates, STREAMS, statustext};
use braver_flight::Home;
use braver_flight::core::health::{Event, EventKind};
use braver_flight::core::mission::{
    MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_INT, MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, MAV_FRAME_MISSION,
    Mission, WireItem,
};
use braver_flight::core::params::PARAMS;
use braver_flight::host::ground::{CommandRefusal, GroundCommand};
pub use inbound::{Inbound, Received, Sender};
use mavlink::common::*;
use missions::{MAX_WIRE_ITEMS, Plan, Upload};

/// Braver's system id.
pub const SYSTEM_ID: u8 = 1;
/// Braver's component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;

/// How long an upload waits for the next item before asking again, s.
pub const UPLOAD_RETRY_S: f64 = 1.0;
/// How many times it asks before giving up.
pub const UPLOAD_RETRIES: u32 = 5;

/// The streams beyond the `[mavlink]` table's ([`STREAMS`]): EXTENDED_SYS_STATE (at the
/// SYS_STATUS rate unless set), HOME_POSITION (on request, after home moved, and on
/// SET_MESSAGE_INTERVAL) and CURRENT_MODE (at [`CURRENT_MODE_HZ`], and at once on a change).
pub const EXTRA_STREAMS: [&str; 3] = ["EXTENDED_SYS_STATE", "HOME_POSITION", "CURRENT_MODE"];
/// CURRENT_MODE's default rate, Hz (the standard-modes protocol's "nominally 0.5 Hz").
pub const CURRENT_MODE_HZ: f64 = 0.5;
/// Every stream: [`STREAMS`] then [`EXTRA_STREAMS`].
pub const ALL_STREAMS: usize = STREAMS.len() + EXTRA_STREAMS.len();

#[derive(Debug, Clone, Copy)]
struct Pending {
    token: u32,
    /// The command to acknowledge and to whom (None: a change with no COMMAND_ACK).
    ack: Option<(u16, Sender)>,
}

/// A COMMAND_ACK: the command's number (any, known to the decoder or not), its result, and the
/// system and component it goes to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ack {
    /// MAV_CMD number.
    pub command: u16,
    /// The result.
    pub result: MavResult,
    /// Who asked.
    pub to: Sender,
}

/// What handling a message produced.
#[derive(Debug, Default)]
pub struct Out {
    /// Messages to send.
    pub messages: Vec<MavMessage>,
    /// COMMAND_ACKs to send (encoded by number, [`crate::link::encode_ack`]).
    pub acks: Vec<Ack>,
    /// Commands for the loop, each with its token.
    pub commands: Vec<(u32, GroundCommand)>,
}

impl Out {
    /// Whether nothing was produced.
    pub fn is_empty(&self) -> bool {
        self.messages.is_empty() && self.acks.is_empty() && self.commands.is_empty()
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

/// The conversation with the ground stations.
#[derive(Debug, Clone)]
pub struct Ground {
    /// The navigation origin (the flight's home at the start): positions are about it.
    origin: Home,
    /// The home last announced (HOME_POSITION), and the mode (ArduPlane's number).
    home_sent: Home,
    mode_sent: Option<u32>,
    params: Params,
    plan: Plan,
    upload: Option<(Upload, Sender)>,
    min_altitude_m: f64,
    pending: Vec<Pending>,
    next_token: u32,
    latest: Option<Snapshot>,
    default_hz: [f64; ALL_STREAMS],
    hz: [f64; ALL_STREAMS],
    due_s: [f64; ALL_STREAMS],
}

impl Ground {
    /// A conversation about `home` (the flight's navigation origin; the ground may move the
    /// home, not the origin), with the loop's parameters and mission as they start, the
    /// telemetry `rates`, and uploaded waypoints refused below `min_altitude_m` above home.
    pub fn new(
        home: Home,
        params: Params,
        mission: Mission,
        rates: Rates,
        min_altitude_m: f64,
    ) -> Self {
        let mut hz = [0.0; ALL_STREAMS];
        hz[..STREAMS.len()].copy_from_slice(&rates.hz);
        hz[STREAMS.len()] = rates.hz[1];
        hz[STREAMS.len() + 2] = CURRENT_MODE_HZ;
        Self {
            origin: home,
            home_sent: home,
            mode_sent: None,
            params,
            plan: Plan::of_mission(&mission),
            upload: None,
            min_altitude_m,
            pending: Vec::new(),
            next_token: 1,
            latest: None,
            default_hz: hz,
            hz,
            due_s: [0.0; ALL_STREAMS],
        }
    }

    /// The parameters as last set.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The mission as the ground last set it.
    pub fn mission(&self) -> &Mission {
        self.plan.mission()
    }

    /// Each stream's rate now, Hz ([`STREAMS`] then [`EXTRA_STREAMS`]).
    pub fn rates_hz(&self) -> &[f64; ALL_STREAMS] {
        &self.hz
    }

    fn command(&mut self, out: &mut Out, ack: Option<(u16, Sender)>, c: GroundCommand) {
        let token = self.next_token;
        self.next_token = self.next_token.wrapping_add(1).max(1);
        out.commands.push((token, c));
        self.pending.push(Pending { token, ack });
    }

    fn ack(out: &mut Out, command: u16, result: MavResult, to: Sender) {
        out.acks.push(Ack {
            command,
            result,
            to,
        });
    }

    fn warn(out: &mut Out, text: &str) {
        statustext(MavSeverity::MAV_SEVERITY_WARNING, text, &mut out.messages);
    }

    /// The loop's outcome of command `token`: its COMMAND_ACK (and the reason of a refusal).
    pub fn outcome(&mut self, token: u32, refusal: Option<CommandRefusal>, out: &mut Out) {
        let Some(k) = self.pending.iter().position(|p| p.token == token) else {
            return;
        };
        let p = self.pending.swap_remove(k);
        if let Some(r) = refusal {
            Self::warn(out, &r.to_string());
        }
        let Some((command, to)) = p.ack else {
            return;
        };
        let result = match refusal {
            None => MavResult::MAV_RESULT_ACCEPTED,
            Some(CommandRefusal::Arm(_)) => MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            Some(_) => MavResult::MAV_RESULT_DENIED,
        };
        Self::ack(out, command, result, to);
    }

    /// The loop's event as the ground sees it: a STATUSTEXT (mode changes, failsafes, link
    /// loss, items) and, for an item reached, MISSION_ITEM_REACHED with its wire number.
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
        if e.kind == EventKind::WaypointReached {
            let seq = self.plan.seq_of(e.value as usize);
            out.messages.push(MavMessage::MISSION_ITEM_REACHED(
                MISSION_ITEM_REACHED_DATA { seq },
            ));
            let text = format!("mission item {seq} reached");
            statustext(severity, &text, &mut out.messages);
            return;
        }
        let text = e.to_string();
        // "t = 12.340 s: " is the log's prefix; the ground station stamps its own time.
        let text = text.split_once(": ").map_or(text.as_str(), |(_, t)| t);
        statustext(severity, text, &mut out.messages);
    }

    /// The loop's latest snapshot, for the streams.
    pub fn snapshot(&mut self, s: Snapshot) {
        self.latest = Some(s);
    }

    /// The message of stream `i` ([`STREAMS`], then [`EXTRA_STREAMS`]) from the latest
    /// snapshot.
    fn stream(&self, i: usize) -> Option<MavMessage> {
        let s = self.latest.as_ref()?;
        Some(match i {
            7 => self.mission_current(s),
            9 => telemetry::extended_sys_state(s),
            10 => self.home_position(),
            11 => self.current_mode(s),
            _ => telemetry::stream(i, s, &self.origin)?,
        })
    }

    /// The home now: the loop's, as its latest snapshot says (the origin before one).
    pub fn home(&self) -> Home {
        self.latest.map_or(self.origin, |s| s.home)
    }

    /// The streams due at `now_s`; at once, HOME_POSITION after home moved and HEARTBEAT and
    /// CURRENT_MODE after the mode changed (the safety pilot's switch included), so that a
    /// ground station sees a change within a cycle of the link, not at the next period.
    pub fn streams(&mut self, now_s: f64, out: &mut Out) {
        if let Some(s) = self.latest {
            if s.home != self.home_sent {
                self.home_sent = s.home;
                out.messages.push(self.home_position());
            }
            let mode = modes::flown(s.mode, s.guided, s.rc_mode).map(|m| m.custom_mode);
            if self.mode_sent.is_some() && mode != self.mode_sent {
                out.messages.push(telemetry::heartbeat(&s));
                out.messages.push(self.current_mode(&s));
            }
            self.mode_sent = mode;
        }
        for i in 0..ALL_STREAMS {
            let hz = self.hz[i];
            if hz > 0.0 && now_s >= self.due_s[i] {
                if let Some(m) = self.stream(i) {
                    out.messages.push(m);
                    self.due_s[i] = (self.due_s[i] + 1.0 / hz).max(now_s);
                }
            }
        }
    }

    fn mission_current(&self, s: &Snapshot) -> MavMessage {
        let n = self.plan.mission().len();
        let current = usize::from(s.mission_current);
        let auto = modes::flown(s.mode, s.guided, s.rc_mode).is_some_and(|m| m.name == "AUTO");
        let state = if n == 0 {
            MissionState::MISSION_STATE_NO_MISSION
        } else if current >= n {
            MissionState::MISSION_STATE_COMPLETE
        } else if auto {
            MissionState::MISSION_STATE_ACTIVE
        } else {
            MissionState::MISSION_STATE_NOT_STARTED
        };
        MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
            seq: self.plan.seq_of(current.min(n)),
            total: if n == 0 {
                u16::MAX
            } else {
                self.plan.wire_count() - 1
            },
            mission_state: state,
            mission_mode: u8::from(auto),
            ..Default::default()
        })
    }

    /// HOME_POSITION: home above mean sea level, and in the local frame about the origin.
    fn home_position(&self) -> MavMessage {
        let home = self.home();
        let (x, y) = self.origin.north_east_m(home.lat_deg, home.lon_deg);
        MavMessage::HOME_POSITION(HOME_POSITION_DATA {
            latitude: (home.lat_deg * 1e7).round() as i32,
            longitude: (home.lon_deg * 1e7).round() as i32,
            altitude: (home.h_msl_m * 1000.0).round() as i32,
            x: x as f32,
            y: y as f32,
            z: (self.origin.h_msl_m - home.h_msl_m) as f32,
            q: [1.0, 0.0, 0.0, 0.0],
            approach_x: f32::NAN,
            approach_y: f32::NAN,
            approach_z: f32::NAN,
            ..Default::default()
        })
    }

    /// Asks for the next item of an upload again if it is overdue (`now_s`: the link's clock).
    pub fn tick(&mut self, now_s: f64, out: &mut Out) {
        if let Some((u, from)) = self.upload.as_mut() {
            if now_s - u.asked_s >= UPLOAD_RETRY_S {
                if u.retries >= UPLOAD_RETRIES {
                    self.upload = None;
                    Self::warn(out, "mission upload timed out");
                    return;
                }
                u.retries += 1;
                u.asked_s = now_s;
                out.messages.push(request_item(u.next, *from));
            }
        }
    }

    /// Handles one message from the ground at the link's clock `now_s`.
    pub fn handle(&mut self, msg: &Received, now_s: f64, out: &mut Out) {
        let from = msg.from;
        match &msg.body {
            Inbound::Command(c) if for_us(c.target_system) => self.command_in(c, from, out),
            Inbound::SetMode {
                target_system,
                base_mode,
                custom_mode,
            } if for_us(*target_system) => {
                let number = commands::DO_SET_MODE;
                self.set_mode(
                    f32::from(*base_mode),
                    *custom_mode as f32,
                    0.0,
                    number,
                    from,
                    out,
                );
            }
            Inbound::Item(item) if for_us(item.target_system) => {
                self.mission_item(item, from, now_s, out)
            }
            Inbound::ParamSet {
                target_system,
                id,
                value,
                param_type,
            } if for_us(*target_system) => self.param_set(id, *value, *param_type, out),
            Inbound::Mav(m) => self.message(m, from, now_s, out),
            _ => {}
        }
    }

    fn message(&mut self, msg: &MavMessage, from: Sender, now_s: f64, out: &mut Out) {
        match msg {
            // Only ground stations' heartbeats keep the link alive.
            MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS => {
                out.commands.push((0, GroundCommand::Heartbeat));
            }
            MavMessage::MISSION_COUNT(c) if for_us(c.target_system) => {
                if self.refuse_type(c.mission_type, from, out) {
                    return;
                }
                if usize::from(c.count) > MAX_WIRE_ITEMS {
                    out.messages
                        .push(mission_ack(MavMissionResult::MAV_MISSION_NO_SPACE, from));
                    Self::warn(
                        out,
                        &format!("mission of {} items: at most {MAX_WIRE_ITEMS}", c.count),
                    );
                } else if c.count <= 1 {
                    // Nothing, or home alone: no plan.
                    self.upload = None;
                    self.set_plan(Plan::of_mission(&Mission::new()), out);
                    out.messages
                        .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED, from));
                } else {
                    let u = Upload::new(c.count, now_s, self.min_altitude_m);
                    self.upload = Some((u, from));
                    out.messages.push(request_item(0, from));
                }
            }
            MavMessage::MISSION_REQUEST_LIST(r) if for_us(r.target_system) => {
                if self.refuse_type(r.mission_type, from, out) {
                    return;
                }
                out.messages
                    .push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                        count: self.plan.wire_count(),
                        target_system: from.system,
                        target_component: from.component,
                        ..Default::default()
                    }));
            }
            MavMessage::MISSION_REQUEST_INT(r) if for_us(r.target_system) => {
                if self.refuse_type(r.mission_type, from, out) {
                    return;
                }
                self.send_item(r.seq, true, from, out)
            }
            MavMessage::MISSION_REQUEST(r) if for_us(r.target_system) => {
                if self.refuse_type(r.mission_type, from, out) {
                    return;
                }
                self.send_item(r.seq, false, from, out)
            }
            MavMessage::MISSION_CLEAR_ALL(r) if for_us(r.target_system) => {
                if r.mission_type != MavMissionType::MAV_MISSION_TYPE_ALL
                    && self.refuse_type(r.mission_type, from, out)
                {
                    return;
                }
                self.upload = None;
                self.set_plan(Plan::of_mission(&Mission::new()), out);
                out.messages
                    .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED, from));
            }
            MavMessage::MISSION_SET_CURRENT(r) if for_us(r.target_system) => {
                if let Err(e) = self.set_current(r.seq, None, out) {
                    Self::warn(out, &e);
                }
            }
            MavMessage::SET_HOME_POSITION(h) if for_us(h.target_system) => {
                // As ArduPilot: all zeros is "here"; no COMMAND_ACK (a message, not a
                // command): a refusal's reason in a STATUSTEXT, HOME_POSITION after a change.
                let asked = if h.latitude == 0 && h.longitude == 0 && h.altitude == 0 {
                    None
                } else {
                    Some(Home {
                        lat_deg: f64::from(h.latitude) / 1e7,
                        lon_deg: f64::from(h.longitude) / 1e7,
                        h_msl_m: f64::from(h.altitude) / 1e3,
                    })
                };
                match self.home_asked(asked) {
                    Ok(home) => self.command(out, None, GroundCommand::SetHome(home)),
                    Err(why) => {
                        Self::warn(out, &why);
                        out.messages.push(self.home_position());
                    }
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
            _ => {}
        }
    }

    /// Refuses a fence or rally list (MAV_MISSION_UNSUPPORTED, the plan untouched); true if
    /// it did.
    fn refuse_type(&self, t: MavMissionType, from: Sender, out: &mut Out) -> bool {
        if t == MavMissionType::MAV_MISSION_TYPE_MISSION {
            return false;
        }
        let mut ack = mission_ack(MavMissionResult::MAV_MISSION_UNSUPPORTED, from);
        if let MavMessage::MISSION_ACK(a) = &mut ack {
            a.mission_type = t;
        }
        out.messages.push(ack);
        Self::warn(
            out,
            &format!("mission type {}: only the flight plan is served", t as u32),
        );
        true
    }

    fn param_set(&mut self, name: &str, value: f32, param_type: u8, out: &mut Out) {
        let Some(i) = Params::index(name) else {
            Self::warn(out, &format!("no parameter {name:?}"));
            return;
        };
        if param_type != MavParamType::MAV_PARAM_TYPE_REAL32 as u8 {
            Self::warn(
                out,
                &format!("{name}: param_type {param_type}: Braver's are REAL32 (9)"),
            );
        } else {
            match self.params.set(i, f64::from(value)) {
                Ok(c) => self.command(out, None, c),
                Err(e) => Self::warn(out, &e),
            }
        }
        // The value as it now stands (unchanged after a refusal), as the protocol asks.
        out.messages.push(self.param_value(i));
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

    fn set_plan(&mut self, plan: Plan, out: &mut Out) {
        let mission = *plan.mission();
        self.plan = plan;
        self.command(out, None, GroundCommand::SetMission(mission));
    }

    /// Makes wire item `seq` current (the nav item it is or precedes); `ack`: the command to
    /// acknowledge. MISSION_CURRENT goes out at once.
    fn set_current(
        &mut self,
        seq: u16,
        ack: Option<(u16, Sender)>,
        out: &mut Out,
    ) -> Result<(), String> {
        let Some(index) = self.plan.index_of(seq) else {
            return Err(format!(
                "no mission item {seq} to fly (1..={})",
                self.plan.wire_count() - 1
            ));
        };
        self.command(out, ack, GroundCommand::SetCurrentItem(index as u16));
        if let Some(s) = self.latest.as_mut() {
            s.mission_current = index as u16;
        }
        if let Some(s) = self.latest {
            out.messages.push(self.mission_current(&s));
        }
        Ok(())
    }

    fn mission_item(&mut self, item: &inbound::Item, from: Sender, now_s: f64, out: &mut Out) {
        if item.mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION as u8 {
            let mut ack = mission_ack(MavMissionResult::MAV_MISSION_UNSUPPORTED, from);
            if let MavMessage::MISSION_ACK(a) = &mut ack {
                a.mission_type = MavMissionType::MAV_MISSION_TYPE_FENCE;
                if item.mission_type == 2 {
                    a.mission_type = MavMissionType::MAV_MISSION_TYPE_RALLY;
                }
            }
            out.messages.push(ack);
            return;
        }
        let home = self.home();
        let Some((u, _)) = self.upload.as_mut() else {
            return;
        };
        if item.seq != u.next {
            // A repeat of an earlier item (our request crossed it): ask again for the one due.
            out.messages.push(request_item(u.next, from));
            return;
        }
        let w = WireItem {
            command: item.command,
            frame: item.frame,
            params: item.params.map(f64::from),
            lat_deg: item.position[0],
            lon_deg: item.position[1],
            altitude_m: item.position[2],
        };
        if let Err(e) = u.take(&w, &home) {
            let seq = item.seq;
            self.upload = None;
            Self::warn(out, &format!("item {seq}: {e}"));
            let result = if e.starts_with("command") {
                MavMissionResult::MAV_MISSION_UNSUPPORTED
            } else if e.starts_with("frame") {
                MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME
            } else if e.starts_with("param1") {
                MavMissionResult::MAV_MISSION_INVALID_PARAM1
            } else if e.starts_with("param2") {
                MavMissionResult::MAV_MISSION_INVALID_PARAM2
            } else if e.starts_with("latitude") {
                MavMissionResult::MAV_MISSION_INVALID_PARAM5_X
            } else if e.starts_with("longitude") {
                MavMissionResult::MAV_MISSION_INVALID_PARAM6_Y
            } else if e.starts_with("altitude") {
                MavMissionResult::MAV_MISSION_INVALID_PARAM7
            } else {
                MavMissionResult::MAV_MISSION_INVALID
            };
            out.messages.push(mission_ack(result, from));
            return;
        }
        u.asked_s = now_s;
        u.retries = 0;
        if !u.done() {
            out.messages.push(request_item(u.next, from));
        } else if let Some((u, _)) = self.upload.take() {
            self.set_plan(u.finish(), out);
            out.messages
                .push(mission_ack(MavMissionResult::MAV_MISSION_ACCEPTED, from));
        }
    }

    fn send_item(&self, seq: u16, int: bool, to: Sender, out: &mut Out) {
        let Some(w) = self.plan.wire_item(seq, &self.home()) else {
            out.messages.push(mission_ack(
                MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                to,
            ));
            return;
        };
        out.messages.push(wire_message(&w, seq, int, to));
    }
}

/// MISSION_ITEM_INT (or the deprecated MISSION_ITEM) of wire item `w`, as it was taken. A
/// NaN param4 (a waypoint's yaw) or z ("keep the current altitude") goes out as NaN, which
/// the protocol reads as "unchanged" and Braver takes back.
fn wire_message(w: &WireItem, seq: u16, int: bool, to: Sender) -> MavMessage {
    let cmd = mav_cmd(w.command);
    // The frame it came in (a plan from a mission file: relative to home).
    let frame = match w.frame {
        MAV_FRAME_GLOBAL => MavFrame::MAV_FRAME_GLOBAL,
        MAV_FRAME_MISSION => MavFrame::MAV_FRAME_MISSION,
        MAV_FRAME_GLOBAL_INT => MavFrame::MAV_FRAME_GLOBAL_INT,
        MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        _ => MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
    };
    // Return to launch has no position: zeros, never a NaN a reader might refuse.
    let z = if w.command == 20 && !w.altitude_m.is_finite() {
        0.0
    } else {
        w.altitude_m as f32
    };
    let [param1, param2, param3, param4] = w.params.map(|v| v as f32);
    // The two messages differ only in their type and in x and y (1e-7 degrees or degrees):
    // one list of the fields for both.
    macro_rules! item {
        ($message:ident, $data:ident, $x:expr, $y:expr) => {
            MavMessage::$message($data {
                param1,
                param2,
                param3,
                param4,
                x: $x,
                y: $y,
                z,
                seq,
                command: cmd,
                target_system: to.system,
                target_component: to.component,
                frame,
                current: u8::from(seq == 0),
                autocontinue: 1,
                ..Default::default()
            })
        };
    }
    if int {
        item!(
            MISSION_ITEM_INT,
            MISSION_ITEM_INT_DATA,
            (w.lat_deg * 1e7).round() as i32,
            (w.lon_deg * 1e7).round() as i32
        )
    } else {
        item!(
            MISSION_ITEM,
            MISSION_ITEM_DATA,
            w.lat_deg as f32,
            w.lon_deg as f32
        )
    }
}

/// The MAV_CMD of a command the plan holds (only those [`missions::Upload`] takes).
fn mav_cmd(n: u16) -> MavCmd {
    match n {
        16 => MavCmd::MAV_CMD_NAV_WAYPOINT,
        17 => MavCmd::MAV_CMD_NAV_LOITER_UNLIM,
        19 => MavCmd::MAV_CMD_NAV_LOITER_TIME,
        20 => MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
        _ => MavCmd::MAV_CMD_DO_CHANGE_SPEED,
    }
}

fn request_item(seq: u16, to: Sender) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: to.system,
        target_component: to.component,
        ..Default::default()
    })
}

fn mission_ack(result: MavMissionResult, to: Sender) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        mavtype: result,
        target_system: to.system,
        target_component: to.component,
        ..Default::default()
    })
}

#[cfg(test)]
mod home_mode_tests;
#[cfg(test)]
mod tests;

//! What arrives from a ground station, in the form the conversation takes it: the sender's
//! system and component (replies are addressed to them), and the messages whose fields carry
//! enumerations (COMMAND_LONG, COMMAND_INT, SET_MODE, MISSION_ITEM, MISSION_ITEM_INT,
//! PARAM_SET) as plain numbers. A frame whose checksum is right but whose enumeration value
//! the common set's decoder does not know (a command number it has no name for, SET_MODE's
//! base mode 1, PARAM_SET's type 0) is read here from its payload bytes, at the offsets of the
//! MAVLink wire layout (fields by size, largest first; MAVLink 2's trailing zeros restored), so
//! that it is answered instead of dropped.
#![allow(deprecated)]

use mavlink::MessageData;
use mavlink::common::*;

/// Who sent a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sender {
    /// Its system id.
    pub system: u8,
    /// Its component id.
    pub component: u8,
}

/// COMMAND_LONG or COMMAND_INT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The MAV_CMD number.
    pub number: u16,
    /// The system addressed.
    pub target_system: u8,
    /// param1..param4.
    pub params: [f32; 4],
    /// param5..param7 of COMMAND_LONG; COMMAND_INT's x and y (degE7 as degrees) and z.
    pub position: [f64; 3],
    /// COMMAND_INT's frame (None for COMMAND_LONG).
    pub frame: Option<u8>,
}

/// MISSION_ITEM_INT or MISSION_ITEM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Item {
    /// The item's sequence number.
    pub seq: u16,
    /// The system addressed.
    pub target_system: u8,
    /// MAV_CMD number.
    pub command: u16,
    /// MAV_FRAME number.
    pub frame: u8,
    /// param1..param4.
    pub params: [f32; 4],
    /// Latitude and longitude, degrees (MISSION_ITEM_INT's degE7 converted), and z.
    pub position: [f64; 3],
    /// MAV_MISSION_TYPE number.
    pub mission_type: u8,
}

/// A message from the ground. Unboxed: the link thread holds a datagram's worth at a time.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Inbound {
    /// Any other message, decoded.
    Mav(MavMessage),
    /// A command.
    Command(Command),
    /// SET_MODE.
    SetMode {
        /// The system addressed.
        target_system: u8,
        /// The base-mode flags.
        base_mode: u8,
        /// The custom mode.
        custom_mode: u32,
    },
    /// A mission item of an upload.
    Item(Item),
    /// PARAM_SET.
    ParamSet {
        /// The system addressed.
        target_system: u8,
        /// The parameter's id.
        id: String,
        /// Its new value.
        value: f32,
        /// MAV_PARAM_TYPE number.
        param_type: u8,
    },
}

fn cmd_number(c: MavCmd) -> u16 {
    c as u32 as u16
}

fn frame_number(f: MavFrame) -> u8 {
    f as u32 as u8
}

impl Inbound {
    /// The normalised form of a decoded message.
    pub fn of(msg: MavMessage) -> Inbound {
        // MISSION_ITEM_INT and the deprecated MISSION_ITEM differ only in their position (1e-7
        // degrees or degrees): one list of the fields for both.
        macro_rules! item {
            ($i:ident, $position:expr) => {
                Inbound::Item(Item {
                    seq: $i.seq,
                    target_system: $i.target_system,
                    command: cmd_number($i.command),
                    frame: frame_number($i.frame),
                    params: [$i.param1, $i.param2, $i.param3, $i.param4],
                    position: $position,
                    mission_type: $i.mission_type as u32 as u8,
                })
            };
        }
        match msg {
            MavMessage::COMMAND_LONG(c) => Inbound::Command(Command {
                number: cmd_number(c.command),
                target_system: c.target_system,
                params: [c.param1, c.param2, c.param3, c.param4],
                position: [c.param5, c.param6, c.param7].map(f64::from),
                frame: None,
            }),
            MavMessage::COMMAND_INT(c) => Inbound::Command(Command {
                number: cmd_number(c.command),
                target_system: c.target_system,
                params: [c.param1, c.param2, c.param3, c.param4],
                position: [f64::from(c.x) / 1e7, f64::from(c.y) / 1e7, f64::from(c.z)],
                frame: Some(frame_number(c.frame)),
            }),
            MavMessage::SET_MODE(m) => Inbound::SetMode {
                target_system: m.target_system,
                base_mode: m.base_mode as u32 as u8,
                custom_mode: m.custom_mode,
            },
            MavMessage::MISSION_ITEM_INT(i) => item!(
                i,
                [f64::from(i.x) / 1e7, f64::from(i.y) / 1e7, f64::from(i.z)]
            ),
            MavMessage::MISSION_ITEM(i) => item!(i, [i.x, i.y, i.z].map(f64::from)),
            MavMessage::PARAM_SET(p) => Inbound::ParamSet {
                target_system: p.target_system,
                id: p.param_id.to_str().unwrap_or("").to_string(),
                value: p.param_value,
                param_type: p.param_type as u32 as u8,
            },
            other => Inbound::Mav(other),
        }
    }

    /// The message of id `id` read from its payload bytes, for the messages above whose
    /// enumeration the decoder refused; `None` for any other message.
    pub fn from_payload(id: u32, payload: &[u8]) -> Option<Inbound> {
        let mut b = [0u8; 255];
        b[..payload.len().min(255)].copy_from_slice(&payload[..payload.len().min(255)]);
        let f32_at = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        let i32_at = |o: usize| i32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        let u16_at = |o: usize| u16::from_le_bytes([b[o], b[o + 1]]);
        let params = [f32_at(0), f32_at(4), f32_at(8), f32_at(12)];
        Some(match id {
            COMMAND_LONG_DATA::ID => Inbound::Command(Command {
                number: u16_at(28),
                target_system: b[30],
                params,
                position: [f32_at(16), f32_at(20), f32_at(24)].map(f64::from),
                frame: None,
            }),
            COMMAND_INT_DATA::ID => Inbound::Command(Command {
                number: u16_at(28),
                target_system: b[30],
                params,
                position: [
                    f64::from(i32_at(16)) / 1e7,
                    f64::from(i32_at(20)) / 1e7,
                    f64::from(f32_at(24)),
                ],
                frame: Some(b[32]),
            }),
            SET_MODE_DATA::ID => Inbound::SetMode {
                custom_mode: u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                target_system: b[4],
                base_mode: b[5],
            },
            MISSION_ITEM_INT_DATA::ID | MISSION_ITEM_DATA::ID => {
                let position = if id == MISSION_ITEM_INT_DATA::ID {
                    [
                        f64::from(i32_at(16)) / 1e7,
                        f64::from(i32_at(20)) / 1e7,
                        f64::from(f32_at(24)),
                    ]
                } else {
                    [f32_at(16), f32_at(20), f32_at(24)].map(f64::from)
                };
                Inbound::Item(Item {
                    seq: u16_at(28),
                    command: u16_at(30),
                    target_system: b[32],
                    frame: b[34],
                    params,
                    position,
                    mission_type: b[37],
                })
            }
            PARAM_SET_DATA::ID => {
                let id_bytes = &b[6..22];
                let end = id_bytes.iter().position(|&c| c == 0).unwrap_or(16);
                Inbound::ParamSet {
                    value: f32_at(0),
                    target_system: b[4],
                    id: String::from_utf8_lossy(&id_bytes[..end]).into_owned(),
                    param_type: b[22],
                }
            }
            _ => return None,
        })
    }
}

/// A message with its sender.
#[derive(Debug, Clone, PartialEq)]
pub struct Received {
    /// Who sent it.
    pub from: Sender,
    /// What it says.
    pub body: Inbound,
}

impl Received {
    /// `msg` from `from`.
    pub fn new(from: Sender, msg: MavMessage) -> Self {
        Self {
            from,
            body: Inbound::of(msg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::Message;

    fn payload(m: &MavMessage) -> Vec<u8> {
        let mut b = [0u8; 255];
        let n = m.ser(mavlink::MavlinkVersion::V2, &mut b);
        b[..n].to_vec()
    }

    #[test]
    fn a_payload_reads_as_the_decoder_reads_it() {
        let cases = [
            MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                command: MavCmd::MAV_CMD_DO_SET_MODE,
                target_system: 1,
                param1: 1.0,
                param2: 12.0,
                param7: 3.5,
                ..Default::default()
            }),
            MavMessage::COMMAND_INT(COMMAND_INT_DATA {
                command: MavCmd::MAV_CMD_DO_REPOSITION,
                target_system: 1,
                frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                x: 257_260_000,
                y: -1_003_130_000,
                z: 60.0,
                param1: -1.0,
                ..Default::default()
            }),
            MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
                seq: 3,
                command: MavCmd::MAV_CMD_NAV_LOITER_TIME,
                target_system: 1,
                frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                x: 257_260_000,
                y: -1_003_130_000,
                z: 60.0,
                param1: 30.0,
                ..Default::default()
            }),
            MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
                seq: 2,
                command: MavCmd::MAV_CMD_NAV_WAYPOINT,
                target_system: 1,
                frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
                x: 25.726,
                y: -100.313,
                z: 55.0,
                mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
                ..Default::default()
            }),
            MavMessage::PARAM_SET(PARAM_SET_DATA {
                param_value: 30.0,
                target_system: 1,
                param_id: mavlink::types::CharArray::new(*b"BANK_LIM_DEG\0\0\0\0"),
                param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
                ..Default::default()
            }),
        ];
        for m in cases {
            let from_bytes = Inbound::from_payload(m.message_id(), &payload(&m)).unwrap();
            assert_eq!(from_bytes, Inbound::of(m.clone()), "{m:?}");
        }
        assert_eq!(Inbound::from_payload(HEARTBEAT_DATA::ID, &[0; 9]), None);
    }
}

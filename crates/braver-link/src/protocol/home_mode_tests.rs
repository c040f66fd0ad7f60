//! The home a ground station moves, STATUSTEXT in chunks, the safety pilot's modes on the
//! wire and the standard-modes protocol, message by message.

use super::tests::{GCS, command, ground, long, recv, texts};
use super::*;
use braver_flight::core::home::HomeRefusal;
use braver_flight::core::rc::RcMode;
use mavlink::MessageData;

/// The messages of one variant among those `out` holds, in order.
macro_rules! picked {
    ($out:expr, $variant:ident) => {
        $out.messages
            .iter()
            .filter_map(|m| match m {
                MavMessage::$variant(x) => Some(x.clone()),
                _ => None,
            })
            .collect::<Vec<_>>()
    };
}

fn command_int(command: MavCmd, frame: MavFrame, x: i32, y: i32, z: f32) -> MavMessage {
    MavMessage::COMMAND_INT(COMMAND_INT_DATA {
        command,
        frame,
        target_system: 1,
        x,
        y,
        z,
        ..Default::default()
    })
}

/// The snapshot of a flight 30 m above the origin at (100 m N, 50 m E), GPS healthy.
fn flying() -> Snapshot {
    Snapshot {
        mode: 1,
        healthy: [true; 3],
        pos_ned_m: [100.0, 50.0, -30.0],
        altitude_m: 30.0,
        ..Snapshot::default()
    }
}

#[test]
fn set_home_here_or_at_a_position_goes_to_the_loop_and_is_acknowledged_on_its_outcome() {
    let origin = Home::default();
    let mut g = ground();
    let here = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    // No position yet: refused at once, with the reason.
    let out = command(&mut g, MavCmd::MAV_CMD_DO_SET_HOME, here);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    assert_eq!(texts(&out), ["set home here refused: no GPS position"]);
    // "Here": where the airplane is, above mean sea level; acknowledged when the loop says.
    g.snapshot(flying());
    let out = command(&mut g, MavCmd::MAV_CMD_DO_SET_HOME, here);
    assert!(out.acks.is_empty());
    let (token, GroundCommand::SetHome(h)) = out.commands[0] else {
        panic!("{:?}", out.commands)
    };
    let (n, e) = origin.north_east_m(h.lat_deg, h.lon_deg);
    assert!(
        (n - 100.0).abs() < 1e-6 && (e - 50.0).abs() < 1e-6,
        "{n} {e}"
    );
    assert_eq!(h.h_msl_m, 570.0);
    let mut out = Out::default();
    g.outcome(token, None, &mut out);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(out.acks[0].to, GCS);
    // Latitude and longitude 0 is "here" as well.
    let zeros = long(MavCmd::MAV_CMD_DO_SET_HOME, [0.0; 7]);
    assert_eq!(
        recv(&mut g, zeros, 0.0).commands[0].1,
        GroundCommand::SetHome(h)
    );
    // COMMAND_INT in the relative frame: z above the home as it stands.
    let (lat, lon) = origin.lat_lon_deg(-200.0, 0.0);
    let out = recv(
        &mut g,
        command_int(
            MavCmd::MAV_CMD_DO_SET_HOME,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            (lat * 1e7).round() as i32,
            (lon * 1e7).round() as i32,
            12.0,
        ),
        0.0,
    );
    let (token, GroundCommand::SetHome(h)) = out.commands[0] else {
        panic!("{:?}", out.commands)
    };
    assert_eq!(h.h_msl_m, 552.0);
    assert!((h.lat_deg - lat).abs() < 1e-7);
    // The loop refuses one 60 km away: DENIED, the whole reason in chunks (70 characters).
    let mut out = Out::default();
    let far = CommandRefusal::Home(HomeRefusal::TooFar {
        distance_m: 60_000.0,
    });
    g.outcome(token, Some(far), &mut out);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    assert_eq!(
        texts(&out).concat(),
        "set home refused: home 60000 m from the flight's origin (at most 50000 m)"
    );
    // Neither "here" nor a position: param1 2 is refused, naming it; a local frame too.
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_DO_SET_HOME,
        [2.0, 0.0, 0.0, 0.0, 25.0, -100.0, 500.0],
    );
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    assert_eq!(
        texts(&out),
        ["set home param1: 1 (here) or 0 (a position), got 2"]
    );
    let out = recv(
        &mut g,
        command_int(
            MavCmd::MAV_CMD_DO_SET_HOME,
            MavFrame::MAV_FRAME_LOCAL_NED,
            100,
            100,
            0.0,
        ),
        0.0,
    );
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    assert_eq!(
        texts(&out),
        ["set home: frame 1 is not global (0, 3, 5, 6)"]
    );
}

#[test]
fn set_home_position_takes_a_home_and_the_new_home_is_announced_and_flown_about() {
    let origin = Home::default();
    let mut g = ground();
    g.snapshot(flying());
    let (lat, lon) = origin.lat_lon_deg(300.0, -400.0);
    let out = recv(
        &mut g,
        MavMessage::SET_HOME_POSITION(SET_HOME_POSITION_DATA {
            target_system: 1,
            latitude: (lat * 1e7).round() as i32,
            longitude: (lon * 1e7).round() as i32,
            altitude: 560_000,
            ..Default::default()
        }),
        0.0,
    );
    // A message, not a command: no COMMAND_ACK.
    assert!(out.acks.is_empty());
    let [(_, GroundCommand::SetHome(h))] = out.commands[..] else {
        panic!("{:?}", out.commands)
    };
    assert_eq!(h.h_msl_m, 560.0);
    // The loop took it: its next snapshot says so, and HOME_POSITION goes out at once.
    let mut out = Out::default();
    g.streams(0.0, &mut out);
    g.snapshot(Snapshot {
        home: h,
        ..flying()
    });
    let mut out2 = Out::default();
    g.streams(0.01, &mut out2);
    assert!(
        !out.messages
            .iter()
            .any(|m| matches!(m, MavMessage::HOME_POSITION(_)))
    );
    let homes = picked!(out2, HOME_POSITION);
    assert_eq!(homes.len(), 1);
    let p = homes[0].clone();
    assert_eq!(
        (p.latitude, p.altitude),
        ((lat * 1e7).round() as i32, 560_000)
    );
    // Within the 1e-7° (1.1 cm) of the wire's latitude and longitude.
    assert!((p.x - 300.0).abs() < 0.02 && (p.y + 400.0).abs() < 0.02 && p.z == -20.0);
    // Positions stay about the origin; the relative altitude is above the new home.
    let MavMessage::GLOBAL_POSITION_INT(gp) = telemetry::global_position(
        &Snapshot {
            home: h,
            ..flying()
        },
        &origin,
    ) else {
        panic!()
    };
    assert_eq!((gp.alt, gp.relative_alt), (570_000, 10_000));
    // A mission downloaded now has the new home as item 0.
    let out = recv(
        &mut g,
        MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
            seq: 0,
            target_system: 1,
            ..Default::default()
        }),
        0.0,
    );
    assert!(
        matches!(out.messages[0], MavMessage::MISSION_ITEM_INT(ref i) if i.z == 560.0 && i.x == p.latitude)
    );
    // All zeros is "here"; with no GPS, refused in a STATUSTEXT, the home as it stands sent.
    g.snapshot(Snapshot {
        healthy: [false, true, true],
        home: h,
        ..flying()
    });
    let out = recv(
        &mut g,
        MavMessage::SET_HOME_POSITION(SET_HOME_POSITION_DATA {
            target_system: 1,
            ..Default::default()
        }),
        0.0,
    );
    assert!(out.commands.is_empty());
    assert_eq!(texts(&out), ["set home here refused: no GPS position"]);
    assert!(
        matches!(out.messages[1], MavMessage::HOME_POSITION(ref q) if q.latitude == p.latitude)
    );
}

fn chunks(text: &str) -> Vec<(String, u16, u8)> {
    let mut out = Vec::new();
    telemetry::statustext(MavSeverity::MAV_SEVERITY_INFO, text, &mut out);
    out.iter()
        .map(|m| match m {
            MavMessage::STATUSTEXT(t) => {
                (t.text.to_str().unwrap_or("").to_string(), t.id, t.chunk_seq)
            }
            _ => panic!("{m:?}"),
        })
        .collect()
}

#[test]
fn a_long_statustext_goes_in_chunks_of_50_with_one_id() {
    // Up to 50 characters: one message, id 0.
    let short = "x".repeat(50);
    assert_eq!(chunks(&short), [(short.clone(), 0, 0)]);
    // 120: three chunks of one non-zero id, in order; the last short, so it ends the text.
    let long: String = (0..120)
        .map(|i| char::from(b'a' + (i % 26) as u8))
        .collect();
    let c = chunks(&long);
    assert_eq!(c.len(), 3);
    let id = c[0].1;
    assert_ne!(id, 0);
    assert!(
        c.iter()
            .enumerate()
            .all(|(k, x)| x.1 == id && usize::from(x.2) == k)
    );
    assert_eq!(c.iter().map(|x| x.0.as_str()).collect::<String>(), long);
    assert_eq!(c[2].0.len(), 20);
    // 100: two full chunks and an empty one that says the text ended; a new id.
    let c = chunks(&"y".repeat(100));
    assert_eq!(c.len(), 3);
    assert_ne!(c[0].1, id);
    assert_eq!((c[2].0.as_str(), c[2].2), ("", 2));
    // Beyond 150 bytes cut, never inside a character.
    let c = chunks(&"é".repeat(100));
    let joined: String = c.iter().map(|x| x.0.as_str()).collect();
    assert!(joined.chars().all(|ch| ch == 'é'), "{joined:?}");
}

#[test]
fn the_safety_pilots_modes_show_in_the_heartbeat_at_once_and_only_the_switch_selects_them() {
    let hb = |rc_mode| {
        let s = Snapshot {
            mode: 2,
            armed: true,
            rc_mode,
            ..Snapshot::default()
        };
        let MavMessage::HEARTBEAT(h) = telemetry::heartbeat(&s) else {
            panic!()
        };
        (h.custom_mode, h.base_mode.bits())
    };
    // ArduPlane's numbers and base-mode flags: custom 1, manual input 64, stabilised 16,
    // guided 8, auto 4, armed 128.
    assert_eq!(hb(Some(RcMode::Manual)), (0, 1 | 64 | 128));
    assert_eq!(hb(Some(RcMode::Fbwa)), (5, 1 | 16 | 64 | 128));
    assert_eq!(hb(None), (10, 1 | 16 | 8 | 4 | 128));
    // The switch to MANUAL in flight: HEARTBEAT and CURRENT_MODE go out at once.
    let mut g = ground();
    let auto = Snapshot {
        mode: 2,
        ..Snapshot::default()
    };
    g.snapshot(auto);
    let mut out = Out::default();
    g.streams(0.5, &mut out);
    g.snapshot(Snapshot {
        rc_mode: Some(RcMode::Manual),
        ..auto
    });
    let mut out = Out::default();
    g.streams(0.51, &mut out);
    let hb: Vec<u32> = picked!(out, HEARTBEAT)
        .iter()
        .map(|h| h.custom_mode)
        .collect();
    assert_eq!(hb, [0]);
    let c = picked!(out, CURRENT_MODE).pop().expect("CURRENT_MODE");
    // Flown MANUAL, intended AUTO (what flies when the switch goes back).
    assert_eq!((c.custom_mode, c.intended_custom_mode), (0, 10));
    // MANUAL or FBWA from the ground: refused, naming who selects them.
    for (custom, name) in [(0.0, "MANUAL"), (5.0, "FBWA")] {
        let out = command(
            &mut g,
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, custom, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert!(out.commands.is_empty());
        assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
        assert_eq!(
            texts(&out).concat(),
            format!("mode {custom} ({name}): only the safety pilot's switch selects it")
        );
    }
}

#[test]
fn available_modes_current_mode_and_set_standard_mode() {
    let mut g = ground();
    let request = |id: u32, index: f32| {
        long(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [id as f32, index, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    };
    let out = recv(&mut g, request(AVAILABLE_MODES_DATA::ID, 0.0), 0.0);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_ACCEPTED);
    let modes = picked!(out, AVAILABLE_MODES);
    assert_eq!(modes.len(), 8);
    for (k, m) in modes.iter().enumerate() {
        assert_eq!((m.number_modes, m.mode_index), (8, k as u8 + 1));
    }
    let named: Vec<_> = modes
        .iter()
        .map(|m| {
            (
                m.custom_mode,
                m.standard_mode as u32,
                m.mode_name.to_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(
        named,
        [
            (2, 0, "STABILIZE".to_string()),
            (7, 3, String::new()),
            (10, 6, String::new()),
            (12, 1, String::new()),
            (11, 5, String::new()),
            (15, 0, "GUIDED".to_string()),
            (0, 0, "MANUAL".to_string()),
            (5, 0, "FBWA".to_string()),
        ]
    );
    let not_selectable = MavModeProperty::MAV_MODE_PROPERTY_NOT_USER_SELECTABLE;
    assert!(modes[6].properties.contains(not_selectable));
    assert!(!modes[2].properties.contains(not_selectable));
    // One mode by its index; an index beyond them refused.
    let out = recv(&mut g, request(AVAILABLE_MODES_DATA::ID, 4.0), 0.0);
    assert!(
        matches!(out.messages[..], [MavMessage::AVAILABLE_MODES(ref a)] if a.custom_mode == 12)
    );
    let out = recv(&mut g, request(AVAILABLE_MODES_DATA::ID, 9.0), 0.0);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    // CURRENT_MODE and the monitor on request.
    g.snapshot(Snapshot {
        mode: 3,
        ..Snapshot::default()
    });
    let out = recv(&mut g, request(CURRENT_MODE_DATA::ID, 0.0), 0.0);
    assert!(matches!(out.messages[..], [MavMessage::CURRENT_MODE(ref c)]
        if c.custom_mode == 12 && c.standard_mode == MavStandardMode::MAV_STANDARD_MODE_POSITION_HOLD));
    let out = recv(&mut g, request(AVAILABLE_MODES_MONITOR_DATA::ID, 0.0), 0.0);
    assert!(matches!(
        out.messages[..],
        [MavMessage::AVAILABLE_MODES_MONITOR(_)]
    ));
    // DO_SET_STANDARD_MODE: mission is AUTO; land is not flown.
    let set = |m: f32| {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_DO_SET_STANDARD_MODE,
            target_system: 1,
            param1: m,
            ..Default::default()
        })
    };
    let out = recv(&mut g, set(6.0), 0.0);
    assert_eq!(out.commands[0].1, GroundCommand::SetMode(2));
    let out = recv(&mut g, set(7.0), 0.0);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_UNSUPPORTED);
    assert_eq!(texts(&out), ["standard mode 7: not one Braver flies"]);
}

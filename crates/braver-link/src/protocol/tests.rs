//! The conversation's rules, message by message.

use super::*;
use braver_flight::Gains;
use braver_flight::core::mission::MissionItem;
use mavlink::MessageData;

pub(super) const GCS: Sender = Sender {
    system: 255,
    component: 190,
};

pub(super) fn ground() -> Ground {
    Ground::new(
        Home::default(),
        Params {
            gains: Gains::default(),
            airspeed_mps: 7.0,
            altitude_m: 50.0,
        },
        Mission::new(),
        Rates::default(),
        10.0,
    )
}

pub(super) fn recv(g: &mut Ground, m: MavMessage, now_s: f64) -> Out {
    let mut out = Out::default();
    g.handle(
        &Received {
            from: GCS,
            body: Inbound::of(m),
        },
        now_s,
        &mut out,
    );
    out
}

/// COMMAND_LONG `command` with `params` from the ground station, received at 0 s.
pub(super) fn command(g: &mut Ground, command: MavCmd, params: [f32; 7]) -> Out {
    command_at(g, command, params, 0.0)
}

/// [`command`] received at `now_s`.
pub(super) fn command_at(g: &mut Ground, command: MavCmd, params: [f32; 7], now_s: f64) -> Out {
    recv(g, long(command, params), now_s)
}

pub(super) fn long(command: MavCmd, params: [f32; 7]) -> MavMessage {
    let [param1, param2, param3, param4, param5, param6, param7] = params;
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        command,
        target_system: 1,
        target_component: 1,
        param1,
        param2,
        param3,
        param4,
        param5,
        param6,
        param7,
        ..Default::default()
    })
}

pub(super) fn texts(out: &Out) -> Vec<String> {
    out.messages
        .iter()
        .filter_map(|m| match m {
            MavMessage::STATUSTEXT(t) => Some(t.text.to_str().unwrap_or("").to_string()),
            _ => None,
        })
        .collect()
}

fn item(seq: u16, command: MavCmd, lat: f64, lon: f64) -> MavMessage {
    MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
        seq,
        command,
        target_system: 1,
        frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        x: (lat * 1e7) as i32,
        y: (lon * 1e7) as i32,
        z: 50.0,
        param2: 12.0,
        ..Default::default()
    })
}

fn count(n: u16) -> MavMessage {
    MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count: n,
        target_system: 1,
        ..Default::default()
    })
}

#[test]
fn a_disarm_goes_to_the_loop_forced_only_with_21196() {
    let mut g = ground();
    let out = command(&mut g, MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [0.0; 7]);
    assert_eq!(out.commands[0].1, GroundCommand::Disarm { forced: false });
    // The loop refuses it in flight: DENIED to the sender, with the reason.
    let mut out2 = Out::default();
    g.outcome(
        out.commands[0].0,
        Some(CommandRefusal::DisarmInFlight),
        &mut out2,
    );
    assert_eq!(
        out2.acks,
        [Ack {
            command: 400,
            result: MavResult::MAV_RESULT_DENIED,
            to: GCS
        }]
    );
    assert!(texts(&out2)[0].starts_with("disarm refused: in flight"));
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [0.0, 21196.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(out.commands[0].1, GroundCommand::Disarm { forced: true });
    // Another magic number does not force it.
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [0.0, 21195.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(out.commands[0].1, GroundCommand::Disarm { forced: false });
}

#[test]
fn a_mode_braver_does_not_understand_is_refused_never_mapped() {
    let mut g = ground();
    // MAVSDK's PX4 hold and mission: base 129, main mode 4, submodes 3 and 4.
    for (base, custom, sub, result) in [
        (129.0, 4.0, 3.0, MavResult::MAV_RESULT_UNSUPPORTED),
        (129.0, 4.0, 4.0, MavResult::MAV_RESULT_UNSUPPORTED),
        (1.0, 4.0, 0.0, MavResult::MAV_RESULT_DENIED), // ACRO: not flown
        (1.0, 9.0, 0.0, MavResult::MAV_RESULT_DENIED), // no ArduPlane mode
        (1.0, 12.5, 0.0, MavResult::MAV_RESULT_DENIED),
        (0.0, 12.0, 0.0, MavResult::MAV_RESULT_UNSUPPORTED), // no custom-mode flag
        (3.0, 12.0, 0.0, MavResult::MAV_RESULT_UNSUPPORTED), // the test flag
        (33.0, 12.0, 0.0, MavResult::MAV_RESULT_UNSUPPORTED), // HIL
        (256.0, 12.0, 0.0, MavResult::MAV_RESULT_UNSUPPORTED),
        (f32::NAN, 12.0, 0.0, MavResult::MAV_RESULT_UNSUPPORTED),
    ] {
        let out = command(
            &mut g,
            MavCmd::MAV_CMD_DO_SET_MODE,
            [base, custom, sub, 0.0, 0.0, 0.0, 0.0],
        );
        assert!(out.commands.is_empty(), "{base} {custom} {sub}");
        assert_eq!(
            out.acks,
            [Ack {
                command: 176,
                result,
                to: GCS
            }],
            "{base} {custom} {sub}"
        );
        assert_eq!(texts(&out).len(), 1);
    }
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_DO_SET_MODE,
        [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(texts(&out)[0], "mode 4 (ACRO): not a mode Braver flies");
    // ArduPlane's numbers, with the armed flag or not: the loop is asked for Braver's modes.
    for (base, custom, braver) in [
        (1.0, 12.0, 3),
        (129.0, 11.0, 4),
        (217.0, 10.0, 2),
        (1.0, 7.0, 1),
        (1.0, 2.0, 0),
    ] {
        let out = command(
            &mut g,
            MavCmd::MAV_CMD_DO_SET_MODE,
            [base, custom, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(out.commands[0].1, GroundCommand::SetMode(braver));
        assert!(out.acks.is_empty());
    }
    // SET_MODE with base mode 1 (which the decoder's MAV_MODE has no name for) from its bytes.
    let mut out = Out::default();
    let body = Inbound::from_payload(
        SET_MODE_DATA::ID,
        &[12, 0, 0, 0, 1, 1], // custom mode 12, target 1, base mode 1
    )
    .unwrap();
    g.handle(&Received { from: GCS, body }, 0.0, &mut out);
    assert_eq!(out.commands[0].1, GroundCommand::SetMode(3));
}

#[test]
fn an_unknown_command_is_answered_unsupported_by_its_number() {
    let mut g = ground();
    let mut payload = [0u8; 33];
    payload[28..30].copy_from_slice(&31_999u16.to_le_bytes());
    payload[30] = 1;
    let body = Inbound::from_payload(COMMAND_LONG_DATA::ID, &payload).unwrap();
    let mut out = Out::default();
    g.handle(&Received { from: GCS, body }, 0.0, &mut out);
    assert_eq!(
        out.acks,
        [Ack {
            command: 31_999,
            result: MavResult::MAV_RESULT_UNSUPPORTED,
            to: GCS
        }]
    );
    // COMMAND_INT is served as COMMAND_LONG is: return to launch.
    let out = recv(
        &mut g,
        MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            command: MavCmd::MAV_CMD_NAV_RETURN_TO_LAUNCH,
            target_system: 1,
            ..Default::default()
        }),
        0.0,
    );
    assert_eq!(out.commands[0].1, GroundCommand::SetMode(4));
    // A PARAM_SET of type 0 is answered with the value as it stands.
    let mut payload = [0u8; 23];
    payload[..4].copy_from_slice(&99.0f32.to_le_bytes());
    payload[4] = 1;
    payload[6..18].copy_from_slice(b"BANK_LIM_DEG");
    let body = Inbound::from_payload(PARAM_SET_DATA::ID, &payload).unwrap();
    let mut out = Out::default();
    g.handle(&Received { from: GCS, body }, 0.0, &mut out);
    assert!(out.commands.is_empty());
    let Some(MavMessage::PARAM_VALUE(v)) = out.messages.last() else {
        panic!("{:?}", out.messages)
    };
    assert_eq!(v.param_id.to_str().unwrap(), "BANK_LIM_DEG");
    assert_ne!(v.param_value, 99.0);
}

#[test]
fn an_upload_asks_the_sender_for_each_item_home_first_and_keeps_every_item() {
    let mut g = ground();
    let out = recv(&mut g, count(4), 0.0);
    let MavMessage::MISSION_REQUEST_INT(r) = &out.messages[0] else {
        panic!("{:?}", out.messages)
    };
    assert_eq!((r.seq, r.target_system, r.target_component), (0, 255, 190));
    // Home (item 0), a waypoint, a speed change, a loiter.
    let out = recv(
        &mut g,
        item(0, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.725, -100.313),
        0.1,
    );
    assert!(matches!(out.messages[0], MavMessage::MISSION_REQUEST_INT(ref r) if r.seq == 1));
    recv(
        &mut g,
        item(1, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.726, -100.313),
        0.2,
    );
    // Overdue: asked again, of the sender.
    let mut out = Out::default();
    g.tick(1.3, &mut out);
    assert!(
        matches!(out.messages[0], MavMessage::MISSION_REQUEST_INT(ref r) if r.seq == 2 && r.target_system == 255)
    );
    // The deprecated MISSION_ITEM is taken too.
    recv(
        &mut g,
        MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
            seq: 2,
            command: MavCmd::MAV_CMD_DO_CHANGE_SPEED,
            target_system: 1,
            frame: MavFrame::MAV_FRAME_MISSION,
            param2: 9.0,
            param3: -1.0,
            ..Default::default()
        }),
        1.4,
    );
    let out = recv(
        &mut g,
        item(3, MavCmd::MAV_CMD_NAV_LOITER_UNLIM, 25.727, -100.313),
        1.5,
    );
    assert!(matches!(
        out.messages[0],
        MavMessage::MISSION_ACK(ref a) if a.mavtype == MavMissionResult::MAV_MISSION_ACCEPTED
            && a.target_system == 255 && a.target_component == 190
    ));
    let (_, GroundCommand::SetMission(m)) = out.commands[0] else {
        panic!("{:?}", out.commands)
    };
    assert_eq!(m.len(), 2);
    assert_eq!(m.items()[0].acceptance_radius_m, 12.0);
    assert_eq!(m.items()[1].airspeed_mps, 9.0);
    // Downloaded back: 4 items, home first, the speed change kept.
    let out = recv(
        &mut g,
        MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
            target_system: 1,
            ..Default::default()
        }),
        2.0,
    );
    assert!(
        matches!(out.messages[0], MavMessage::MISSION_COUNT(ref c) if c.count == 4 && c.target_system == 255)
    );
    let mut back = Vec::new();
    for seq in 0..4 {
        let out = recv(
            &mut g,
            MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: 1,
                ..Default::default()
            }),
            2.0,
        );
        let MavMessage::MISSION_ITEM_INT(it) = out.messages[0].clone() else {
            panic!("{:?}", out.messages)
        };
        assert_eq!((it.target_system, it.target_component), (255, 190));
        back.push(it);
    }
    assert_eq!(back[0].frame, MavFrame::MAV_FRAME_GLOBAL);
    assert_eq!(back[0].z, 540.0);
    assert_eq!(back[2].command, MavCmd::MAV_CMD_DO_CHANGE_SPEED);
    assert_eq!(back[2].param2, 9.0);
    assert_eq!(back[3].command, MavCmd::MAV_CMD_NAV_LOITER_UNLIM);
    assert_eq!(back[3].x, 257_270_000);
    // The deprecated MISSION_REQUEST gets the same item as a MISSION_ITEM, in degrees.
    let out = recv(
        &mut g,
        MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq: 3,
            target_system: 1,
            ..Default::default()
        }),
        2.0,
    );
    let MavMessage::MISSION_ITEM(it) = out.messages[0].clone() else {
        panic!("{:?}", out.messages)
    };
    assert_eq!(
        (it.seq, it.command, it.frame),
        (3, back[3].command, back[3].frame)
    );
    assert_eq!((it.x, it.y, it.z), (25.727, -100.313, back[3].z));
    assert_eq!((it.target_system, it.target_component), (255, 190));
    assert_eq!((it.current, it.autocontinue), (0, 1));
    // DO_SET_MISSION_CURRENT to the speed change makes the loiter (nav item 1) current.
    let out = command_at(
        &mut g,
        MavCmd::MAV_CMD_DO_SET_MISSION_CURRENT,
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        3.0,
    );
    assert_eq!(out.commands[0].1, GroundCommand::SetCurrentItem(1));
    let out = command_at(
        &mut g,
        MavCmd::MAV_CMD_DO_SET_MISSION_CURRENT,
        [9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        3.0,
    );
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    // The loop's "item 1 reached" is wire item 3.
    let mut out = Out::default();
    g.event(
        &Event {
            t_ns: 0,
            kind: EventKind::WaypointReached,
            source: None,
            value: 1.0,
        },
        &mut out,
    );
    assert!(matches!(out.messages[0], MavMessage::MISSION_ITEM_REACHED(ref r) if r.seq == 3));
    assert_eq!(texts(&out), ["mission item 3 reached"]);
}

#[test]
fn fence_and_rally_lists_are_refused_and_leave_the_plan() {
    let mission = Mission::from_items(&[MissionItem::waypoint(25.726, -100.313, 50.0)]).unwrap();
    let mut g = Ground::new(
        Home::default(),
        ground().params,
        mission,
        Rates::default(),
        10.0,
    );
    for t in [
        MavMissionType::MAV_MISSION_TYPE_FENCE,
        MavMissionType::MAV_MISSION_TYPE_RALLY,
    ] {
        let msgs = [
            MavMessage::MISSION_CLEAR_ALL(MISSION_CLEAR_ALL_DATA {
                target_system: 1,
                mission_type: t,
                ..Default::default()
            }),
            MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 3,
                target_system: 1,
                mission_type: t,
                ..Default::default()
            }),
            MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                mission_type: t,
                ..Default::default()
            }),
            MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq: 1,
                target_system: 1,
                mission_type: t,
                ..Default::default()
            }),
        ];
        for m in msgs {
            let out = recv(&mut g, m, 0.0);
            assert!(out.commands.is_empty());
            assert!(matches!(
                out.messages[0],
                MavMessage::MISSION_ACK(ref a) if a.mavtype == MavMissionResult::MAV_MISSION_UNSUPPORTED
                    && a.mission_type == t && a.target_system == 255
            ));
        }
    }
    // (NaN airspeeds: compared as printed.)
    assert_eq!(
        format!("{:?}", g.mission().items()),
        format!("{:?}", mission.items())
    );
}

#[test]
fn a_bad_item_is_refused_with_the_reason_naming_it() {
    let mut g = ground();
    recv(&mut g, count(2), 0.0);
    recv(
        &mut g,
        item(0, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.7, -100.3),
        0.1,
    );
    let out = recv(&mut g, item(1, MavCmd::MAV_CMD_NAV_LAND, 25.7, -100.3), 0.2);
    assert!(matches!(
        out.messages.last(),
        Some(MavMessage::MISSION_ACK(a)) if a.mavtype == MavMissionResult::MAV_MISSION_UNSUPPORTED
    ));
    assert!(texts(&out)[0].starts_with("item 1: command: 21 is not one Braver flies"));
    assert!(out.commands.is_empty());
    // Below the minimum altitude (10 m above home): refused, naming the item.
    recv(&mut g, count(2), 0.0);
    recv(
        &mut g,
        item(0, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.7, -100.3),
        0.1,
    );
    let mut low = item(1, MavCmd::MAV_CMD_NAV_WAYPOINT, 25.7, -100.3);
    if let MavMessage::MISSION_ITEM_INT(i) = &mut low {
        i.z = 3.0;
    }
    let out = recv(&mut g, low, 0.2);
    assert_eq!(
        texts(&out),
        ["item 1: altitude: 3 m < minimum 10 m above home"]
    );
    assert!(matches!(
        out.messages.last(),
        Some(MavMessage::MISSION_ACK(a)) if a.mavtype == MavMissionResult::MAV_MISSION_INVALID_PARAM7
    ));
    let out = recv(&mut g, count(300), 0.0);
    assert!(matches!(
        out.messages[0],
        MavMessage::MISSION_ACK(ref a) if a.mavtype == MavMissionResult::MAV_MISSION_NO_SPACE
    ));
}

#[test]
fn arming_is_acknowledged_to_the_sender_when_the_loop_says_how_it_went() {
    let mut g = ground();
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert!(out.messages.is_empty() && out.acks.is_empty());
    let (token, cmd) = out.commands[0];
    assert_eq!(cmd, GroundCommand::Arm);
    let refusal = CommandRefusal::Arm(braver_flight::core::cycle::ArmRefusal::Unhealthy(
        braver_flight::Source::Gps,
    ));
    let mut out = Out::default();
    g.outcome(token, Some(refusal), &mut out);
    assert_eq!(texts(&out), ["arming refused: gps is not healthy"]);
    assert_eq!(
        out.acks,
        [Ack {
            command: 400,
            result: MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            to: GCS
        }]
    );
    // Another system's command is not ours.
    let mut other = long(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, [0.0; 7]);
    if let MavMessage::COMMAND_LONG(c) = &mut other {
        c.target_system = 7;
    }
    assert!(recv(&mut g, other, 0.0).is_empty());
}

#[test]
fn state_is_published_on_request_and_intervals_change_the_streams() {
    let mut g = ground();
    g.snapshot(Snapshot {
        armed: true,
        in_flight: true,
        mode: 1,
        ..Snapshot::default()
    });
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let MavMessage::AUTOPILOT_VERSION(v) = &out.messages[0] else {
        panic!("{:?}", out.messages)
    };
    for c in [
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
    ] {
        assert!(v.capabilities.contains(c));
    }
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_ACCEPTED);
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let MavMessage::HOME_POSITION(h) = &out.messages[0] else {
        panic!("{:?}", out.messages)
    };
    assert_eq!(h.altitude, 540_000);
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [245.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert!(
        matches!(out.messages[0], MavMessage::EXTENDED_SYS_STATE(ref e)
        if e.landed_state == MavLandedState::MAV_LANDED_STATE_IN_AIR)
    );
    // Attitude at 2 Hz instead of 10: over 10 s of the link's clock, 20 of them.
    let out = command(
        &mut g,
        MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        [30.0, 500_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.rates_hz()[2], 2.0);
    let mut attitudes = 0;
    for k in 0..1000 {
        let mut out = Out::default();
        g.streams(f64::from(k) * 0.01, &mut out);
        attitudes += out
            .messages
            .iter()
            .filter(|m| matches!(m, MavMessage::ATTITUDE(_)))
            .count();
    }
    assert_eq!(attitudes, 20);
    for (p1, p2) in [(30.0, 1000.0), (0.0, -1.0), (31_999.0, 1e6)] {
        let out = command(
            &mut g,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            [p1, p2, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        assert_ne!(
            out.acks[0].result,
            MavResult::MAV_RESULT_ACCEPTED,
            "{p1} {p2}"
        );
    }
}

#[test]
fn reposition_and_orbit_circle_the_point_asked() {
    let mut g = ground();
    let home = Home::default();
    let (lat, lon) = home.lat_lon_deg(300.0, -200.0);
    let int = |command, frame, params: [f32; 4], z: f32| {
        MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            command,
            frame,
            target_system: 1,
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            x: (lat * 1e7).round() as i32,
            y: (lon * 1e7).round() as i32,
            z,
            ..Default::default()
        })
    };
    // MAVSDK's goto_location: DO_REPOSITION, altitude above sea level, the rest NaN.
    let out = recv(
        &mut g,
        int(
            MavCmd::MAV_CMD_DO_REPOSITION,
            MavFrame::MAV_FRAME_GLOBAL_INT,
            [-1.0, 1.0, f32::NAN, f32::NAN],
            600.0,
        ),
        0.0,
    );
    let GroundCommand::LoiterAt { circle, altitude_m } = out.commands[0].1 else {
        panic!("{:?}", out.commands)
    };
    assert!(
        (circle.center_ne_m[0] - 300.0).abs() < 0.02
            && (circle.center_ne_m[1] + 200.0).abs() < 0.02
    );
    assert_eq!((circle.radius_m, circle.clockwise), (0.0, true));
    assert_eq!(altitude_m, 60.0);
    // DO_ORBIT: 80 m counter-clockwise, 70 m above home.
    let out = recv(
        &mut g,
        int(
            MavCmd::MAV_CMD_DO_ORBIT,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            [-80.0, f32::NAN, 0.0, 0.0],
            70.0,
        ),
        0.0,
    );
    let GroundCommand::LoiterAt { circle, altitude_m } = out.commands[0].1 else {
        panic!("{:?}", out.commands)
    };
    assert_eq!(
        (circle.radius_m, circle.clockwise, altitude_m),
        (80.0, false, 70.0)
    );
    // Refused: a finite number of orbits, a local frame, COMMAND_LONG.
    for m in [
        int(
            MavCmd::MAV_CMD_DO_ORBIT,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            [80.0, 0.0, 0.0, 2.0],
            70.0,
        ),
        int(
            MavCmd::MAV_CMD_DO_REPOSITION,
            MavFrame::MAV_FRAME_LOCAL_NED,
            [0.0; 4],
            70.0,
        ),
        long(MavCmd::MAV_CMD_DO_REPOSITION, [0.0; 7]),
    ] {
        let out = recv(&mut g, m, 0.0);
        assert!(out.commands.is_empty());
        assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    }
}

#[test]
fn guided_circles_where_the_airplane_is_and_shows_as_guided() {
    let mut g = ground();
    let guided = [1.0, 15.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    // No position yet: refused.
    let out = command(&mut g, MavCmd::MAV_CMD_DO_SET_MODE, guided);
    assert_eq!(out.acks[0].result, MavResult::MAV_RESULT_DENIED);
    g.snapshot(Snapshot {
        mode: 1,
        pos_ned_m: [120.0, -40.0, -50.0],
        ..Snapshot::default()
    });
    let out = command(&mut g, MavCmd::MAV_CMD_DO_SET_MODE, guided);
    let GroundCommand::LoiterAt { circle, altitude_m } = out.commands[0].1 else {
        panic!("{:?}", out.commands)
    };
    assert_eq!(circle.center_ne_m, [120.0, -40.0]);
    assert!(altitude_m.is_nan());
    // Loiter about a circle the ground asked is GUIDED (15) in the heartbeat; else LOITER.
    for (guided, custom) in [(true, 15), (false, 12)] {
        let s = Snapshot {
            mode: 3,
            guided,
            ..Snapshot::default()
        };
        let MavMessage::HEARTBEAT(h) = telemetry::heartbeat(&s) else {
            panic!()
        };
        assert_eq!(h.custom_mode, custom);
    }
}

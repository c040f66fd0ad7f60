//! Independent oracle: the `ublox` crate decodes the same clean streams to the same values as
//! our parsers. (NMEA's oracle is pynmeagps, python/tests/test_io_nmea.py: the `nmea` crate's
//! pinned serde_with cannot share a lockfile with the Foxglove SDK.)

use braver_io::ubx::{self, UbxMessage, UbxParser};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use ublox::proto23::{PacketRef, Proto23};
use ublox::{ParserBuilder, UbxPacket};

fn frame(class: u8, id: u8, payload: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; payload.len() + 8];
    let n = ubx::write_frame(class, id, payload, &mut out).unwrap();
    out.truncate(n);
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Decodes `stream` with the ublox crate and checks each packet against ours, field by field.
/// Returns how many packets were compared.
fn compare_with_ublox(stream: &[u8]) -> Result<usize, TestCaseError> {
    let mut ours = Vec::new();
    UbxParser::default().feed(stream, |m| ours.push(m));
    let mut parser = ParserBuilder::new()
        .with_protocol::<Proto23>()
        .with_fixed_buffer::<2048>();
    let mut it = parser.consume_ubx(stream);
    let mut i = 0;
    while let Some(pkt) = it.next() {
        let Ok(UbxPacket::Proto23(pkt)) = pkt else {
            return Err(TestCaseError::fail(format!("ublox failed: {pkt:?}")));
        };
        let mine = ours
            .get(i)
            .ok_or_else(|| TestCaseError::fail("ublox found more packets"))?;
        match (pkt, mine) {
            (PacketRef::NavPvt(p), UbxMessage::NavPvt(m)) => {
                prop_assert_eq!(p.itow(), m.itow_ms);
                prop_assert_eq!(p.year(), m.year);
                prop_assert_eq!(p.month(), m.month);
                prop_assert_eq!(p.day(), m.day);
                prop_assert_eq!(p.hour(), m.hour);
                prop_assert_eq!(p.min(), m.min);
                prop_assert_eq!(p.sec(), m.sec);
                prop_assert_eq!(p.nanosec(), m.nano_ns);
                prop_assert_eq!(p.num_satellites(), m.num_sv);
                prop_assert_eq!(p.fix_type_raw(), m.fix_type);
                prop_assert_eq!(p.flags_raw(), m.flags);
                prop_assert!(close(p.longitude(), m.lon_deg));
                prop_assert!(close(p.latitude(), m.lat_deg));
                prop_assert!(close(p.height_above_ellipsoid(), m.height_m));
                prop_assert!(close(p.height_msl(), m.h_msl_m));
                prop_assert!(close(p.horizontal_accuracy(), m.h_acc_m));
                prop_assert!(close(p.vertical_accuracy(), m.v_acc_m));
                prop_assert!(close(p.vel_north(), m.vel_n_mps));
                prop_assert!(close(p.vel_east(), m.vel_e_mps));
                prop_assert!(close(p.vel_down(), m.vel_d_mps));
                prop_assert!(close(p.ground_speed_2d(), m.g_speed_mps));
                prop_assert!(close(p.heading_motion(), m.head_mot_deg));
                prop_assert!(close(p.speed_accuracy(), m.s_acc_mps));
                prop_assert!(close(p.heading_accuracy(), m.head_acc_deg));
                prop_assert!(close(p.pdop(), m.p_dop));
                prop_assert!(close(p.heading_vehicle(), m.head_veh_deg.unwrap()));
                prop_assert!(close(p.magnetic_declination(), m.mag_dec_deg.unwrap()));
                prop_assert!(close(
                    p.magnetic_declination_accuracy(),
                    m.mag_acc_deg.unwrap()
                ));
            }
            (PacketRef::NavPosLlh(p), UbxMessage::NavPosllh(m)) => {
                prop_assert_eq!(p.itow(), m.itow_ms);
                prop_assert!(close(p.lon_degrees(), m.lon_deg));
                prop_assert!(close(p.lat_degrees(), m.lat_deg));
                prop_assert!(close(p.height_meters(), m.height_m));
                prop_assert!(close(p.height_msl(), m.h_msl_m));
                prop_assert!(close(p.h_ack(), m.h_acc_m));
                prop_assert!(close(p.v_acc(), m.v_acc_m));
            }
            (PacketRef::NavVelNed(p), UbxMessage::NavVelned(m)) => {
                prop_assert_eq!(p.itow(), m.itow_ms);
                prop_assert!(close(p.vel_north(), m.vel_n_mps));
                prop_assert!(close(p.vel_east(), m.vel_e_mps));
                prop_assert!(close(p.vel_down(), m.vel_d_mps));
                prop_assert!(close(p.speed_3d(), m.speed_mps));
                prop_assert!(close(p.ground_speed(), m.g_speed_mps));
                prop_assert!(close(p.heading_degrees(), m.heading_deg));
                prop_assert!(close(p.speed_accuracy_estimate(), m.s_acc_mps));
                prop_assert!(close(p.course_heading_accuracy_estimate(), m.c_acc_deg));
            }
            (PacketRef::NavSol(p), UbxMessage::NavSol(m)) => {
                prop_assert_eq!(p.itow(), m.itow_ms);
                prop_assert_eq!(p.ftow_ns(), m.ftow_ns);
                prop_assert_eq!(p.week(), m.week);
                prop_assert_eq!(p.num_sv(), m.num_sv);
                prop_assert!(close(p.ecef_x(), m.ecef_x_m));
                prop_assert!(close(p.ecef_y(), m.ecef_y_m));
                prop_assert!(close(p.ecef_z(), m.ecef_z_m));
                prop_assert!(close(p.position_accuracy_estimate(), m.p_acc_m));
                prop_assert!(close(p.ecef_vx(), m.ecef_vx_mps));
                prop_assert!(close(p.ecef_vy(), m.ecef_vy_mps));
                prop_assert!(close(p.ecef_vz(), m.ecef_vz_mps));
                prop_assert!(close(p.speed_accuracy_estimate(), m.s_acc_mps));
            }
            (PacketRef::NavStatus(p), UbxMessage::NavStatus(m)) => {
                prop_assert_eq!(p.itow(), m.itow_ms);
                prop_assert_eq!(p.time_to_first_fix(), m.ttff_ms);
                prop_assert_eq!(p.uptime_ms(), m.msss_ms);
            }
            (PacketRef::AckAck(p), UbxMessage::AckAck { class, id }) => {
                prop_assert_eq!((p.class(), p.msg_id()), (*class, *id));
            }
            (PacketRef::AckNak(p), UbxMessage::AckNak { class, id }) => {
                prop_assert_eq!((p.class(), p.msg_id()), (*class, *id));
            }
            (theirs, mine) => {
                return Err(TestCaseError::fail(format!(
                    "mismatch: {theirs:?} vs {mine:?}"
                )));
            }
        }
        i += 1;
    }
    prop_assert_eq!(i, ours.len(), "we found more packets than ublox");
    Ok(i)
}

fn payload_frame() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 92).prop_map(|p| frame(1, 7, &p)),
        proptest::collection::vec(any::<u8>(), 28).prop_map(|p| frame(1, 2, &p)),
        proptest::collection::vec(any::<u8>(), 36).prop_map(|p| frame(1, 0x12, &p)),
        proptest::collection::vec(any::<u8>(), 52).prop_map(|p| frame(1, 6, &p)),
        proptest::collection::vec(any::<u8>(), 16).prop_map(|p| frame(1, 3, &p)),
        any::<[u8; 2]>().prop_map(|p| frame(5, 1, &p)),
        any::<[u8; 2]>().prop_map(|p| frame(5, 0, &p)),
    ]
}

proptest! {
    #![proptest_config(Config { cases: 300, rng_seed: RngSeed::Fixed(7), failure_persistence: None, ..Config::default() })]

    #[test]
    fn ublox_crate_agrees_on_random_nav_messages(frames in proptest::collection::vec(payload_frame(), 1..10)) {
        let stream = frames.concat();
        let n = compare_with_ublox(&stream)?;
        prop_assert_eq!(n, frames.len());
    }
}

//! Independent oracles: the `ublox` and `nmea` crates decode the same clean streams to the same
//! values as our parsers.

use braver_io::nmea::{NmeaParser, NmeaSentence};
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

/// Feeds one sentence to the `nmea` crate (without the line end it does not expect).
fn nmea_oracle(line: &[u8]) -> nmea::ParseResult {
    let s = core::str::from_utf8(line).unwrap().trim_end();
    nmea::parse_str(s).unwrap_or_else(|e| panic!("nmea crate rejected {s}: {e:?}"))
}

fn ms_of(t: impl std::fmt::Display) -> u32 {
    // chrono's NaiveTime displays as HH:MM:SS[.fff]
    let s = t.to_string();
    let (hms, frac) = s.split_once('.').unwrap_or((&s, "0"));
    let p: Vec<u32> = hms.split(':').map(|x| x.parse().unwrap()).collect();
    let frac: f64 = format!("0.{frac}").parse().unwrap();
    ((p[0] * 60 + p[1]) * 60 + p[2]) * 1000 + (frac * 1000.0).round() as u32
}

fn f32_close(a: Option<f32>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => (a as f64 - b).abs() <= tol,
        _ => false,
    }
}

/// Real u-blox output (NEO-6M and M8N captures published in driver test suites and
/// the u-blox protocol specification examples), with several talker ids.
const SENTENCES: &[&str] = &[
    "$GPGGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,*5B\r\n",
    "$GPRMC,083559.00,A,4717.11437,N,00833.91522,E,0.004,77.52,091202,,,A*57\r\n",
    "$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n",
    "$GPGSA,A,3,23,29,07,08,09,18,26,28,,,,,1.94,1.18,1.54*0D\r\n",
    "$GNGGA,001043.00,4404.14036,N,12118.85961,W,1,12,0.98,1113.0,M,-21.3,M,,*47\r\n",
    "$GNRMC,001031.00,A,4404.13993,N,12118.86023,W,0.146,,100117,,,A*7B\r\n",
    "$GNVTG,,T,,M,0.146,N,0.271,K,A*31\r\n",
];

fn with_checksum(line: &str) -> Vec<u8> {
    let body = &line[1..line.find('*').unwrap()];
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{x:02X}\r\n").into_bytes()
}

#[test]
fn nmea_crate_agrees_on_real_sentences() {
    let mut compared = 0;
    for line in SENTENCES {
        // Recompute the checksum so a typo in the table cannot hide a parser difference.
        let bytes = with_checksum(line);
        let mut input = &bytes[..];
        let mine = NmeaParser::default()
            .next(&mut input)
            .unwrap_or_else(|| panic!("we rejected {line}"));
        match (nmea_oracle(&bytes), mine) {
            (nmea::ParseResult::GGA(t), NmeaSentence::Gga(m)) => {
                assert_eq!(t.fix_time.map(ms_of), m.utc_time_ms);
                assert!((t.latitude.unwrap() - m.lat_deg.unwrap()).abs() < 1e-9);
                assert!((t.longitude.unwrap() - m.lon_deg.unwrap()).abs() < 1e-9);
                assert_eq!(t.fix_satellites, m.num_sv.map(u32::from));
                assert!(f32_close(t.hdop, m.hdop, 1e-5));
                assert!(f32_close(t.altitude, m.alt_msl_m, 1e-3));
                assert!(f32_close(t.geoid_separation, m.geoid_sep_m, 1e-4));
            }
            (nmea::ParseResult::RMC(t), NmeaSentence::Rmc(m)) => {
                assert_eq!(t.fix_time.map(ms_of), m.utc_time_ms);
                assert!((t.lat.unwrap() - m.lat_deg.unwrap()).abs() < 1e-9);
                assert!((t.lon.unwrap() - m.lon_deg.unwrap()).abs() < 1e-9);
                // nmea reports knots; we report m/s.
                assert!(f32_close(
                    t.speed_over_ground,
                    m.speed_mps.map(|v| v / braver_io::nmea::KNOT_MPS),
                    1e-6
                ));
                assert!(f32_close(t.true_course, m.course_deg, 1e-4));
                let d = m.date.unwrap();
                assert_eq!(
                    t.fix_date.unwrap().to_string(),
                    format!("{:04}-{:02}-{:02}", d.year, d.month, d.day)
                );
            }
            (nmea::ParseResult::VTG(t), NmeaSentence::Vtg(m)) => {
                assert!(f32_close(t.true_course, m.course_true_deg, 1e-4));
                assert!(f32_close(
                    t.speed_over_ground,
                    m.speed_mps.map(|v| v / braver_io::nmea::KNOT_MPS),
                    1e-6
                ));
            }
            (nmea::ParseResult::GSA(t), NmeaSentence::Gsa(m)) => {
                let ids: Vec<u32> = m.sv_ids.iter().flatten().map(|&s| s as u32).collect();
                assert_eq!(t.fix_sats_prn.as_slice(), ids.as_slice());
                assert!(f32_close(t.pdop, m.pdop, 1e-5));
                assert!(f32_close(t.hdop, m.hdop, 1e-5));
                assert!(f32_close(t.vdop, m.vdop, 1e-5));
                assert_eq!(m.nav_mode, 3);
            }
            (t, m) => panic!("mismatch on {line}: {t:?} vs {m:?}"),
        }
        compared += 1;
    }
    assert_eq!(compared, SENTENCES.len());
}

proptest! {
    #![proptest_config(Config { cases: 300, rng_seed: RngSeed::Fixed(8), failure_persistence: None, ..Config::default() })]

    /// Our encoder's GGA sentences decode in the nmea crate to the values we decode.
    #[test]
    fn nmea_crate_agrees_on_encoded_gga(
        lat in -89.99f64..89.99, lon in -179.99f64..179.99, sv in 0u8..30, alt in -400.0f64..9000.0,
        t in 0u32..86_399_990,
    ) {
        let s = NmeaSentence::Gga(braver_io::nmea::Gga {
            talker: *b"GN", utc_time_ms: Some(t / 10 * 10), lat_deg: Some(lat), lon_deg: Some(lon),
            quality: 1, num_sv: Some(sv), hdop: Some(0.9), alt_msl_m: Some(alt), geoid_sep_m: Some(47.1),
            diff_age_s: None, diff_station: None,
        });
        let bytes = s.to_bytes().unwrap();
        let mut input = &bytes[..];
        let Some(NmeaSentence::Gga(m)) = NmeaParser::default().next(&mut input) else {
            return Err(TestCaseError::fail("we rejected our own sentence"));
        };
        let nmea::ParseResult::GGA(o) = nmea_oracle(&bytes) else {
            return Err(TestCaseError::fail("nmea crate did not see a GGA"));
        };
        prop_assert!((o.latitude.unwrap() - m.lat_deg.unwrap()).abs() < 1e-9);
        prop_assert!((o.longitude.unwrap() - m.lon_deg.unwrap()).abs() < 1e-9);
        prop_assert!((m.lat_deg.unwrap() - lat).abs() < 1e-6);
        prop_assert_eq!(o.fix_time.map(ms_of), m.utc_time_ms);
        prop_assert_eq!(o.fix_satellites, Some(sv as u32));
        prop_assert!(f32_close(o.altitude, m.alt_msl_m, 1e-2));
    }
}

proptest! {
    #![proptest_config(Config { cases: 300, rng_seed: RngSeed::Fixed(9), failure_persistence: None, ..Config::default() })]

    /// RMC, VTG and GSA from our encoder: the nmea crate reads the values we read.
    #[test]
    fn nmea_crate_agrees_on_encoded_rmc_vtg_gsa(
        lat in -89.99f64..89.99, lon in -179.99f64..179.99, knots in 0.0f64..150.0,
        course in 0.0f64..359.99, day in 1u8..=28, month in 1u8..=12, year in 2000u16..2079,
        ids in proptest::collection::vec(1u16..=99, 0..12), dop in 0.5f64..20.0,
        talker in prop_oneof![Just(*b"GP"), Just(*b"GN"), Just(*b"GL")],
    ) {
        let speed = knots * braver_io::nmea::KNOT_MPS;
        let rmc = NmeaSentence::Rmc(braver_io::nmea::Rmc {
            talker, utc_time_ms: Some(12 * 3_600_000 + 34 * 60_000 + 56_780), valid: true,
            lat_deg: Some(lat), lon_deg: Some(lon), speed_mps: Some(speed), course_deg: Some(course),
            date: Some(braver_io::nmea::NmeaDate { year, month, day }), mag_var_deg: None, mode: Some(b'A'),
        });
        let mut sv_ids = [None; 12];
        for (s, id) in sv_ids.iter_mut().zip(&ids) {
            *s = Some(*id);
        }
        let gsa = NmeaSentence::Gsa(braver_io::nmea::Gsa {
            talker, op_mode: Some(b'A'), nav_mode: 3, sv_ids, pdop: Some(dop), hdop: Some(dop / 2.0),
            vdop: Some(dop / 3.0), system_id: None,
        });
        let vtg = NmeaSentence::Vtg(braver_io::nmea::Vtg {
            talker, course_true_deg: Some(course), course_mag_deg: None, speed_mps: Some(speed), mode: Some(b'A'),
        });
        for s in [rmc, gsa, vtg] {
            let bytes = s.to_bytes().unwrap();
            let mut input = &bytes[..];
            let mine = NmeaParser::default().next(&mut input).ok_or_else(|| TestCaseError::fail("we rejected it"))?;
            match (nmea_oracle(&bytes), mine) {
                (nmea::ParseResult::RMC(o), NmeaSentence::Rmc(m)) => {
                    prop_assert!((o.lat.unwrap() - m.lat_deg.unwrap()).abs() < 1e-9);
                    prop_assert!((o.lon.unwrap() - m.lon_deg.unwrap()).abs() < 1e-9);
                    prop_assert!(f32_close(o.speed_over_ground, m.speed_mps.map(|v| v / braver_io::nmea::KNOT_MPS), 1e-3));
                    prop_assert!(f32_close(o.true_course, m.course_deg, 1e-3));
                    prop_assert_eq!(o.fix_time.map(ms_of), m.utc_time_ms);
                    let d = m.date.unwrap();
                    prop_assert_eq!(o.fix_date.unwrap().to_string(), format!("{:04}-{:02}-{:02}", d.year, d.month, d.day));
                }
                (nmea::ParseResult::GSA(o), NmeaSentence::Gsa(m)) => {
                    let mine: Vec<u32> = m.sv_ids.iter().flatten().map(|&s| s as u32).collect();
                    prop_assert_eq!(o.fix_sats_prn.as_slice(), mine.as_slice());
                    prop_assert!(f32_close(o.pdop, m.pdop, 1e-4));
                    prop_assert!(f32_close(o.hdop, m.hdop, 1e-4));
                    prop_assert!(f32_close(o.vdop, m.vdop, 1e-4));
                }
                (nmea::ParseResult::VTG(o), NmeaSentence::Vtg(m)) => {
                    prop_assert!(f32_close(o.true_course, m.course_true_deg, 1e-3));
                    prop_assert!(f32_close(o.speed_over_ground, m.speed_mps.map(|v| v / braver_io::nmea::KNOT_MPS), 1e-3));
                }
                (o, m) => return Err(TestCaseError::fail(format!("mismatch: {o:?} vs {m:?}"))),
            }
        }
    }
}

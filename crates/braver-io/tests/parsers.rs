//! Example-based tests of the parsers: resynchronisation, error counters, message contents.

use braver_io::chr6dm::{self, Chr6dm, Chr6dmConfig, Chr6dmMessage, Chr6dmParser, SensorData};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::nmea::{NmeaParser, NmeaSentence};
use braver_io::ubx::{self, CfgMsg, CfgRate, NavPvt, UbxMessage, UbxParser};

fn frame(class: u8, id: u8, payload: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; payload.len() + 8];
    let n = ubx::write_frame(class, id, payload, &mut out).unwrap();
    out.truncate(n);
    out
}

fn pvt_payload() -> [u8; 92] {
    let mut p = [0u8; 92];
    p[0..4].copy_from_slice(&123_456_000u32.to_le_bytes());
    p[4..6].copy_from_slice(&2026u16.to_le_bytes());
    p[6] = 12;
    p[7] = 13;
    p[8] = 22;
    p[9] = 13;
    p[10] = 27;
    p[20] = 3;
    p[21] = 1;
    p[23] = 11;
    p[24..28].copy_from_slice(&(-1_223_456_789i32).to_le_bytes());
    p[28..32].copy_from_slice(&(473_456_789i32).to_le_bytes());
    p[32..36].copy_from_slice(&(512_345i32).to_le_bytes());
    p[36..40].copy_from_slice(&(463_210i32).to_le_bytes());
    p[48..52].copy_from_slice(&(-1_250i32).to_le_bytes());
    p[52..56].copy_from_slice(&(15_000i32).to_le_bytes());
    p[56..60].copy_from_slice(&(300i32).to_le_bytes());
    p[64..68].copy_from_slice(&(9_512_345i32).to_le_bytes());
    p[76..78].copy_from_slice(&(132u16).to_le_bytes());
    p[88..90].copy_from_slice(&(-215i16).to_le_bytes());
    p
}

#[test]
fn nav_pvt_fields_in_si_units() {
    let bytes = frame(1, 7, &pvt_payload());
    let mut input = &bytes[..];
    let Some(UbxMessage::NavPvt(m)) = UbxParser::default().next(&mut input) else {
        panic!("no NAV-PVT");
    };
    assert_eq!(m.itow_ms, 123_456_000);
    assert_eq!(
        (m.year, m.month, m.day, m.hour, m.min, m.sec),
        (2026, 12, 13, 22, 13, 27)
    );
    assert_eq!((m.fix_type, m.flags & 1, m.num_sv), (3, 1, 11));
    assert!((m.lon_deg - -122.3456789).abs() < 1e-12);
    assert!((m.lat_deg - 47.3456789).abs() < 1e-12);
    assert!((m.height_m - 512.345).abs() < 1e-12);
    assert!((m.h_msl_m - 463.210).abs() < 1e-12);
    assert!((m.vel_n_mps - -1.25).abs() < 1e-12);
    assert!((m.vel_e_mps - 15.0).abs() < 1e-12);
    assert!((m.vel_d_mps - 0.3).abs() < 1e-12);
    assert!((m.head_mot_deg - 95.12345).abs() < 1e-9);
    assert!((m.p_dop - 1.32).abs() < 1e-12);
    assert!((m.mag_dec_deg.unwrap() - -2.15).abs() < 1e-12);
    assert_eq!(UbxMessage::NavPvt(m).to_bytes(), bytes);
}

#[test]
fn nav_pvt_84_bytes_from_ublox7() {
    let p = pvt_payload();
    let bytes = frame(1, 7, &p[..84]);
    let mut input = &bytes[..];
    let Some(UbxMessage::NavPvt(m)) = UbxParser::default().next(&mut input) else {
        panic!("no NAV-PVT");
    };
    assert_eq!(m.head_veh_deg, None);
    assert_eq!(m.mag_dec_deg, None);
    assert!((m.lat_deg - 47.3456789).abs() < 1e-12);
    assert_eq!(m.payload_len(), NavPvt::LEN_V7);
    assert_eq!(UbxMessage::NavPvt(m).to_bytes(), bytes);
}

#[test]
fn good_frame_inside_a_bad_one_is_found() {
    let inner = UbxMessage::AckAck { class: 6, id: 1 }.to_bytes();
    // An outer frame claiming 20 bytes whose payload holds the whole inner frame: its checksum
    // is wrong, so scanning resumes right after its sync byte and finds the inner frame.
    let mut outer = vec![0xB5, 0x62, 0x01, 0x02, 20, 0];
    outer.extend_from_slice(&[0x11, 0x22]);
    outer.extend_from_slice(&inner);
    outer.resize(6 + 20, 0x33);
    outer.extend_from_slice(&[0xDE, 0xAD]);
    let mut parser = UbxParser::default();
    let mut got = Vec::new();
    parser.feed(&outer, |m| got.push(m));
    parser.finish(|m| got.push(m));
    assert_eq!(got, vec![UbxMessage::AckAck { class: 6, id: 1 }]);
    let c = parser.counters();
    assert_eq!(c.checksum_errors, 1);
    assert_eq!(c.frame_bytes, inner.len() as u64);
    assert_eq!(c.discarded_bytes, (outer.len() - inner.len()) as u64);
}

#[test]
fn each_error_kind_is_counted_separately() {
    let mut stream = b"garbage".to_vec(); // 7 discarded bytes
    let mut bad_ck = UbxMessage::AckAck { class: 6, id: 8 }.to_bytes();
    let n = bad_ck.len();
    bad_ck[n - 1] ^= 0xFF;
    stream.extend(&bad_ck); // checksum
    stream.extend(frame(1, 2, &[0u8; 27])); // NAV-POSLLH with 27 bytes: bad length
    stream.extend([0xB5, 0x62, 1, 7, 0xFF, 0xFF]); // length 65535: bad length
    stream.extend(frame(0x0A, 0x04, &[1, 2, 3])); // MON-VER-like: unknown
    let good = UbxMessage::CfgRate(CfgRate {
        meas_rate_ms: 100,
        nav_rate: 1,
        time_ref: 0,
    });
    stream.extend(good.to_bytes());
    let mut parser = UbxParser::default();
    let mut got = Vec::new();
    parser.feed(&stream, |m| got.push(m));
    parser.finish(|m| got.push(m));
    assert_eq!(got, vec![good]);
    let c = *parser.counters();
    assert_eq!(c.checksum_errors, 1);
    assert_eq!(c.bad_length, 2);
    assert_eq!(c.unknown_messages, 1);
    assert_eq!(c.messages, 1);
    assert_eq!(c.frame_bytes + c.discarded_bytes, stream.len() as u64);
    assert_eq!(c.frame_bytes, (11 + 14) as u64);
}

#[test]
fn startup_config_encodes_rate_and_nav_messages() {
    let mut out = [0u8; 256];
    let n = ubx::startup_config(200, false, &mut out).unwrap();
    let mut got = Vec::new();
    UbxParser::default().feed(&out[..n], |m| got.push(m));
    assert_eq!(
        got[0],
        UbxMessage::CfgRate(CfgRate {
            meas_rate_ms: 200,
            nav_rate: 1,
            time_ref: 1
        })
    );
    let ids: Vec<u8> = got[1..]
        .iter()
        .map(|m| match m {
            UbxMessage::CfgMsg(CfgMsg {
                msg_class: 1,
                msg_id,
                rate: 1,
            }) => *msg_id,
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    assert_eq!(ids, vec![0x02, 0x12, 0x03, 0x06]);
}

#[test]
fn encoder_reports_small_buffer() {
    let mut out = [0u8; 10];
    let err = UbxMessage::AckAck { class: 1, id: 2 }
        .encode(&mut out[..5])
        .unwrap_err();
    assert_eq!(err, ubx::EncodeError::BufferTooSmall { need: 10, have: 5 });
    assert!(err.to_string().contains("too small"));
}

#[test]
fn nmea_any_talker_and_fields() {
    let s = b"$GNRMC,001031.00,A,4404.13993,N,12118.86023,W,0.146,,100117,,,A*7B\r\n";
    let mut input = &s[..];
    let Some(NmeaSentence::Rmc(r)) = NmeaParser::default().next(&mut input) else {
        panic!("no RMC")
    };
    assert_eq!(&r.talker, b"GN");
    assert_eq!(r.utc_time_ms, Some((10 * 60 + 31) * 1000));
    assert!(r.valid);
    assert!((r.lat_deg.unwrap() - (44.0 + 4.13993 / 60.0)).abs() < 1e-12);
    assert!((r.lon_deg.unwrap() + (121.0 + 18.86023 / 60.0)).abs() < 1e-12);
    assert!((r.speed_mps.unwrap() - 0.146 * 1852.0 / 3600.0).abs() < 1e-12);
    assert_eq!(r.course_deg, None);
    let d = r.date.unwrap();
    assert_eq!((d.year, d.month, d.day), (2017, 1, 10));
    assert_eq!(r.mode, Some(b'A'));
}

#[test]
fn nmea_errors_are_counted() {
    let good = b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n";
    let mut stream = Vec::new();
    stream.extend_from_slice(b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*07\r\n"); // checksum
    stream.extend_from_slice(b"$GPGSV,1,1,00*79\r\n"); // unknown type
    let body = "GPGGA,xx,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,";
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    stream.extend_from_slice(format!("${body}*{x:02X}\r\n").as_bytes()); // malformed time
    stream.extend_from_slice(&[b'$'; 3]); // stray syncs
    stream.extend_from_slice(good);
    let mut p = NmeaParser::default();
    let mut got = Vec::new();
    p.feed(&stream, |m| got.push(m));
    p.finish(|m| got.push(m));
    assert_eq!(got.len(), 1);
    let c = p.counters();
    assert_eq!(
        (c.checksum_errors, c.unknown_messages, c.malformed),
        (1, 1, 1)
    );
    assert_eq!(c.frame_bytes + c.discarded_bytes, stream.len() as u64);
}

#[test]
fn ubx_and_nmea_on_one_port() {
    let mut stream =
        b"$GPGGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,*5B\r\n".to_vec();
    stream.extend(frame(1, 7, &pvt_payload()));
    stream.extend(b"\x00\xffnoise");
    stream.extend(b"$GPGSA,A,3,23,29,07,08,09,18,26,28,,,,,1.94,1.18,1.54*0D\r\n");
    let mut p = GpsParser::default();
    let mut got = Vec::new();
    for b in &stream {
        p.feed(std::slice::from_ref(b), |m| got.push(m));
    }
    assert_eq!(got.len(), 3);
    assert!(matches!(got[0], GpsMessage::Nmea(NmeaSentence::Gga(_))));
    assert!(matches!(got[1], GpsMessage::Ubx(UbxMessage::NavPvt(_))));
    assert!(matches!(got[2], GpsMessage::Nmea(NmeaSentence::Gsa(_))));
    assert_eq!(p.counters().discarded_bytes, 7);
}

#[test]
fn chr6dm_sensor_data_any_mask_scaled() {
    let cfg = Chr6dmConfig::default();
    // Roll, gyro z and accel z only.
    let mask = chr6dm::channel_bit(2) | chr6dm::channel_bit(11) | chr6dm::channel_bit(14);
    let mut raw = [0i16; 15];
    raw[2] = 1000;
    raw[11] = -2000;
    raw[14] = 9362; // ≈ 1 g at 0.106812 mg/LSB
    let msg = Chr6dmMessage::SensorData(SensorData::from_raw(mask, raw, &cfg));
    let bytes = msg.to_bytes();
    assert_eq!(bytes.len(), 7 + 2 + 3 * 2);
    // Big-endian, highest bit first: roll, gyro z, accel z.
    assert_eq!(
        &bytes[5..13],
        &[0x20, 0x12, 0x03, 0xE8, 0xF8, 0x30, 0x24, 0x92]
    );
    let mut input = &bytes[..];
    let Some(Chr6dmMessage::SensorData(d)) = Chr6dmParser::default().next(&mut input) else {
        panic!("no SENSOR_DATA")
    };
    assert!((d.roll_rad().unwrap() - 10.9863f64.to_radians()).abs() < 1e-9);
    assert!((d.gyro_z_radps().unwrap() - (-2000.0 * 0.01812f64).to_radians()).abs() < 1e-9);
    assert!((d.accel_z_mps2().unwrap() - 9362.0 * 0.106812e-3 * 9.80665).abs() < 1e-9);
    assert_eq!(d.yaw_rad(), None);
    assert_eq!(d.accel_x_mps2(), None);
    // The other accelerometer scale gives proportionally larger values.
    let alt = Chr6dm {
        config: Chr6dmConfig {
            accel_scale_mg: chr6dm::ACCEL_SCALE_MG_B,
        },
    };
    let mut input = &bytes[..];
    let Some(Chr6dmMessage::SensorData(e)) = Chr6dmParser::new(alt).next(&mut input) else {
        panic!()
    };
    assert!(
        (e.accel_z_mps2().unwrap() / d.accel_z_mps2().unwrap() - 0.15387 / 0.106812).abs() < 1e-12
    );
    assert_eq!(e.roll_rad(), d.roll_rad());
}

#[test]
fn chr6dm_replies_and_bad_length() {
    let mut stream = Vec::new();
    stream.extend(Chr6dmMessage::CommandComplete { pt: 0x82 }.to_bytes());
    stream.extend(Chr6dmMessage::CommandFailed { pt: 0x80 }.to_bytes());
    stream.extend(Chr6dmMessage::StatusReport { failures: 0b001001 }.to_bytes());
    stream.extend(Chr6dmMessage::BadChecksum.to_bytes());
    // SENSOR_DATA whose mask says 2 channels but carries 3.
    let mut bad = [0u8; 16];
    let n = chr6dm::write_packet(0xB7, &[0x00, 0x06, 0, 1, 0, 2, 0, 3], &mut bad).unwrap();
    stream.extend(&bad[..n]);
    let mut p = Chr6dmParser::default();
    let mut got = Vec::new();
    p.feed(&stream, |m| got.push(m));
    assert_eq!(
        got,
        vec![
            Chr6dmMessage::CommandComplete { pt: 0x82 },
            Chr6dmMessage::CommandFailed { pt: 0x80 },
            Chr6dmMessage::StatusReport { failures: 0b001001 },
            Chr6dmMessage::BadChecksum,
        ]
    );
    assert_eq!(p.counters().bad_length, 1);
}

#[test]
fn chr6dm_startup_commands() {
    let mut out = [0u8; 32];
    let n = chr6dm::startup_commands(0xFFFE, 100.0, &mut out).unwrap();
    let mut got = Vec::new();
    Chr6dmParser::default().feed(&out[..n], |m| got.push(m));
    let rate_byte = chr6dm::broadcast_rate_byte(100.0);
    assert_eq!(
        got,
        vec![
            Chr6dmMessage::SetActiveChannels { mask: 0xFFFE },
            Chr6dmMessage::SetBroadcastMode { rate_byte },
        ]
    );
    assert!((chr6dm::broadcast_rate_hz(rate_byte) - 100.0).abs() < 280.0 / 255.0 / 2.0 + 1e-9);
    assert_eq!(chr6dm::broadcast_rate_byte(1000.0), 255);
}

#[test]
fn reset_forgets_a_partial_frame_and_counts_it() {
    let frame = UbxMessage::AckAck { class: 6, id: 1 }.to_bytes();
    let mut p = UbxParser::default();
    let mut got = Vec::new();
    p.feed(&frame[..6], |m| got.push(m));
    assert_eq!(p.pending(), 6);
    p.reset(); // e.g. the port was reopened at another baud rate
    assert_eq!(p.pending(), 0);
    assert_eq!(p.counters().discarded_bytes, 6);
    // The rest of the old frame is garbage now; the next frame is found.
    p.feed(&frame[6..], |m| got.push(m));
    p.feed(&frame, |m| got.push(m));
    assert_eq!(got, vec![UbxMessage::AckAck { class: 6, id: 1 }]);
    let c = p.counters();
    assert_eq!(c.frame_bytes + c.discarded_bytes, 2 * frame.len() as u64);
}

/// Found by the fuzzer: a `*` too late for an 82-character sentence was judged by its checksum
/// when the bytes came at once but as "not a frame" when they came in pieces. Long sentences
/// are now rejected as bad length whatever the chunking.
#[test]
fn overlong_nmea_is_bad_length_at_any_chunking() {
    let mut s = b"$".to_vec();
    s.extend(std::iter::repeat_n(b'h', 77)); // the `*` lands at index 78: 83 characters
    s.extend_from_slice(b"*DD\r\n");
    s.extend_from_slice(b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n");
    let whole = {
        let mut p = NmeaParser::default();
        let mut n = 0;
        p.feed(&s, |_| n += 1);
        p.finish(|_| n += 1);
        (n, *p.counters())
    };
    assert_eq!(whole.0, 1);
    assert_eq!(whole.1.bad_length, 1);
    for chunk in 1..=90 {
        let mut p = NmeaParser::default();
        let mut n = 0;
        for c in s.chunks(chunk) {
            p.feed(c, |_| n += 1);
        }
        p.finish(|_| n += 1);
        assert_eq!((n, *p.counters()), whole, "chunk {chunk}");
    }
}

/// The 82-character limit is on the line as it is: a line ending in LF alone may be 82 bytes
/// (its CR LF form would be 83, one too many).
#[test]
fn an_lf_only_line_of_82_bytes_is_within_the_limit() {
    // The latitude's minutes written to more decimals than usual, to make the length.
    let head = "GPGGA,092725.00,4717.11399";
    let tail = ",N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,";
    let fill = "0".repeat(82 - 1 - head.len() - tail.len() - 4);
    let body = format!("{head}{fill}{tail}");
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    let lf = format!("${body}*{x:02X}\n").into_bytes();
    assert_eq!(lf.len(), 82);
    let crlf = format!("${body}*{x:02X}\r\n").into_bytes();
    for (line, messages, bad_length) in [(&lf, 1, 0), (&crlf, 0, 1)] {
        for chunk in 1..=line.len() {
            let mut p = NmeaParser::default();
            let mut n = 0;
            for c in line.chunks(chunk) {
                p.feed(c, |_| n += 1);
            }
            p.finish(|_| n += 1);
            let c = p.counters();
            assert_eq!((n, c.bad_length), (messages, bad_length), "chunk {chunk}");
        }
    }
}

#[test]
fn fuzzer_found_nmea_input_is_chunking_invariant() {
    // The crashing input of the nmea fuzz target (first byte: chunk size - 1).
    let data: &[u8] = include_bytes!("data/nmea-chunking.bin");
    let stream = &data[1..];
    let run = |chunk: usize| {
        let mut p = NmeaParser::default();
        let mut out = Vec::new();
        for c in stream.chunks(chunk) {
            p.feed(c, |m| out.push(m));
        }
        p.finish(|m| out.push(m));
        (out, *p.counters())
    };
    let whole = run(stream.len());
    for chunk in 1..=64 {
        assert_eq!(run(chunk), whole, "chunk {chunk}");
    }
}

/// A sentence with its checksum and CR LF.
fn nmea_line(body: &str) -> Vec<u8> {
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{x:02X}\r\n").into_bytes()
}

#[test]
fn rmc_with_empty_variation_and_a_letter_is_a_fix_without_variation() {
    // The sentence: variation empty, its E/W letter present (pynmeagps reads it).
    let line = nmea_line("GPRMC,081836,A,3751.65,S,14507.36,E,000.0,360.0,280152,,E,E,S");
    let mut p = NmeaParser::default();
    let mut input = &line[..];
    let Some(NmeaSentence::Rmc(r)) = p.next(&mut input) else {
        panic!("no RMC: {:?}", p.counters());
    };
    assert_eq!(r.mag_var_deg, None);
    assert!(r.valid);
    assert!((r.lat_deg.unwrap() + (37.0 + 51.65 / 60.0)).abs() < 1e-12);
    assert!((r.lon_deg.unwrap() - (145.0 + 7.36 / 60.0)).abs() < 1e-12);
    assert_eq!(r.mode, Some(b'E')); // E: estimated; the S after it is NMEA 4.1's nav status
    assert_eq!(p.counters().malformed, 0);
    // Both letters work; a value with a letter keeps its sign.
    for (mv, want) in [(",,W", None), ("3.5,W", Some(-3.5)), ("3.5,E", Some(3.5))] {
        let line = nmea_line(&format!(
            "GPRMC,081836,A,3751.65,S,14507.36,E,0.0,360.0,280152,{mv},A"
        ));
        let mut input = &line[..];
        let Some(NmeaSentence::Rmc(r)) = NmeaParser::default().next(&mut input) else {
            panic!("no RMC for {mv}");
        };
        assert_eq!(r.mag_var_deg, want, "{mv}");
    }
}

#[test]
fn nmea_lines_ending_in_lf_alone_are_accepted() {
    let crlf = b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n";
    let lf = b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\n";
    let mut stream = Vec::new();
    for _ in 0..3 {
        stream.extend_from_slice(lf);
        stream.extend_from_slice(crlf);
    }
    let mut want = Vec::new();
    let mut p = NmeaParser::default();
    p.feed(crlf, |m| want.push(m));
    assert_eq!(want.len(), 1);
    // Every chunking gives the six sentences, all equal to the CR LF one.
    for chunk in [1, 2, 5, stream.len()] {
        let mut p = NmeaParser::default();
        let mut got = Vec::new();
        for c in stream.chunks(chunk) {
            p.feed(c, |m| got.push(m));
        }
        p.finish(|m| got.push(m));
        assert_eq!(got, vec![want[0]; 6], "chunk {chunk}");
        let c = p.counters();
        assert_eq!((c.messages, c.discarded_bytes), (6, 0), "chunk {chunk}");
        assert_eq!(c.frame_bytes, stream.len() as u64);
    }
    // On the shared GPS port too.
    let mut g = GpsParser::default();
    let mut got = Vec::new();
    g.feed(lf, |m| got.push(m));
    assert_eq!(got, vec![GpsMessage::Nmea(want[0])]);
    // A CR not followed by LF is still no sentence end.
    let mut p = NmeaParser::default();
    p.feed(b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\rX", |_| {
        panic!("accepted CR alone")
    });
    assert_eq!(p.counters().messages, 0);
}

#[test]
fn ubx_cfg_msg_long_form_and_polls_are_messages_not_bad_length() {
    // CFG-MSG, 8 bytes: NAV-PVT once per solution on UART1 and USB.
    let long = frame(6, 1, &[1, 7, 0, 1, 0, 1, 0, 0]);
    let poll_pvt = frame(1, 7, &[]);
    let poll_rate = frame(6, 8, &[]);
    let poll_unknown = frame(0x0A, 0x04, &[]); // MON-VER poll: a message we do not decode
    let ack_empty = frame(5, 1, &[]); // an ACK is never polled: still bad length
    // CFG-MSG, 2 bytes: the poll of NAV-PVT's rate (how a receiver is asked for it).
    let poll_msg_rate = frame(6, 1, &[1, 7]);
    let mut stream = Vec::new();
    for f in [
        &long,
        &poll_pvt,
        &poll_rate,
        &poll_unknown,
        &ack_empty,
        &poll_msg_rate,
    ] {
        stream.extend_from_slice(f);
    }
    let mut p = UbxParser::default();
    let mut got = Vec::new();
    p.feed(&stream, |m| got.push(m));
    p.finish(|m| got.push(m));
    let long_msg = UbxMessage::CfgMsgPorts(ubx::CfgMsgPorts {
        msg_class: 1,
        msg_id: 7,
        rates: [0, 1, 0, 1, 0, 0],
    });
    assert_eq!(
        got,
        vec![
            long_msg,
            UbxMessage::Poll { class: 1, id: 7 },
            UbxMessage::Poll { class: 6, id: 8 },
            UbxMessage::CfgMsgPoll {
                msg_class: 1,
                msg_id: 7
            },
        ]
    );
    let c = *p.counters();
    assert_eq!((c.messages, c.unknown_messages, c.bad_length), (4, 1, 1));
    assert_eq!(got[3].to_bytes(), poll_msg_rate);
    // The encoders write the same bytes back.
    assert_eq!(long_msg.to_bytes(), long);
    assert_eq!(UbxMessage::Poll { class: 1, id: 7 }.to_bytes(), poll_pvt);
    assert_eq!(long_msg.name(), "CFG-MSG");
    assert_eq!(long_msg.class_id(), (6, 1));
}

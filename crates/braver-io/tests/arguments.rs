//! Hostile arguments to braver-io's public functions: each is an error naming the argument
//! (and, where it has one, the value), never a panic or a silently clamped result. The CLI and
//! the Python module call these same checks.

use braver_io::airspeed::{Ms4525, Ms4525Type, checked_true_airspeed_mps};
use braver_io::chr6dm::{self, Chr6dmConfig};
use braver_io::nmea::{Gga, Gsa, NmeaDate, NmeaParser, NmeaSentence, Rmc, Vtg};
use braver_io::ubx;

#[test]
fn chr6dm_accel_scale_must_be_positive_and_finite() {
    for (v, shown) in [
        (f64::NAN, "NaN"),
        (-1.0, "-1"),
        (0.0, "0"),
        (f64::INFINITY, "inf"),
    ] {
        assert_eq!(
            Chr6dmConfig::new(v).unwrap_err().to_string(),
            format!("accel_scale_mg must be a positive finite number, got {shown}")
        );
    }
    assert_eq!(Chr6dmConfig::new(0.15387).unwrap().accel_scale_mg, 0.15387);
}

#[test]
fn chr6dm_startup_rate_is_within_the_device_range() {
    let mut out = [0u8; 32];
    for (v, shown) in [
        (f64::NAN, "NaN"),
        (19.9, "19.9"),
        (301.0, "301"),
        (f64::INFINITY, "inf"),
    ] {
        assert_eq!(
            chr6dm::startup_commands(0x7FFF, v, &mut out)
                .unwrap_err()
                .to_string(),
            format!("rate_hz must be a broadcast rate within 20..=300 Hz, got {shown}")
        );
    }
    for hz in [20.0, 100.0, 300.0] {
        assert!(chr6dm::startup_commands(0x7FFF, hz, &mut out).unwrap() > 0);
    }
}

#[test]
fn ubx_startup_rate_is_at_least_25_ms() {
    let mut out = [0u8; 128];
    for ms in [0u16, 24] {
        assert_eq!(
            ubx::startup_config(ms, true, &mut out)
                .unwrap_err()
                .to_string(),
            format!(
                "meas_rate_ms must be at least 25 ms (40 Hz, the fastest u-blox receiver), got {ms}"
            )
        );
    }
    assert!(ubx::startup_config(25, true, &mut out).unwrap() > 0);
}

/// A NAV-PVT of a receiver with a 3D fix on 29 September 2014.
fn nav_pvt() -> ubx::NavPvt {
    let mut frame = [0u8; 100];
    let n = ubx::write_frame(1, 7, &[0; 92], &mut frame).unwrap();
    let mut input = &frame[..n];
    let Some(ubx::UbxMessage::NavPvt(p)) = ubx::UbxParser::default().next(&mut input) else {
        panic!("a 92-byte NAV-PVT decodes");
    };
    ubx::NavPvt {
        year: 2014,
        month: 9,
        day: 29,
        hour: 12,
        fix_type: 3,
        lat_deg: 25.65,
        lon_deg: -100.29,
        ..p
    }
}

#[test]
fn ubx_encoder_refuses_what_no_receiver_sends() {
    let good = ubx::UbxMessage::NavPvt(nav_pvt());
    let mut out = [0u8; 128];
    assert_eq!(good.encode_checked(&mut out), Ok(100));
    // What the wire cannot carry is refused by the plain encoder too (the world side's): the
    // latitude was clamped to the i32 count's 214.7°.
    let far = ubx::UbxMessage::NavPvt(ubx::NavPvt {
        lat_deg: 1e308,
        ..nav_pvt()
    });
    let e = far.encode(&mut out).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "lat_deg must be a finite value whose count of DEG_1E7 fits the field's i32, got 1e308"
        ),
        "{e}"
    );
    let nan = ubx::UbxMessage::NavPvt(ubx::NavPvt {
        g_speed_mps: f64::NAN,
        ..nav_pvt()
    });
    assert!(
        nan.encode(&mut out)
            .unwrap_err()
            .to_string()
            .starts_with("g_speed_mps must be")
    );
    // What the wire carries but no receiver sends is refused by the checked encoder.
    let cases = [
        (
            ubx::NavPvt {
                month: 13,
                ..nav_pvt()
            },
            "month must be a month within 1..=12, got 13",
        ),
        (
            ubx::NavPvt {
                month: 2,
                day: 30,
                ..nav_pvt()
            },
            "day must be a day of its month (1..=28, 29, 30 or 31), got 30",
        ),
        (
            ubx::NavPvt {
                sec: 61,
                ..nav_pvt()
            },
            "sec must be a second within 0..=60 (60: a leap second), got 61",
        ),
        (
            ubx::NavPvt {
                fix_type: 99,
                ..nav_pvt()
            },
            "fix_type must be a fix type within 0..=5 (none, dead reckoning, 2D, 3D, GNSS+DR, time only), got 99",
        ),
        (
            ubx::NavPvt {
                lat_deg: 91.0,
                ..nav_pvt()
            },
            "lat_deg must be a latitude within ±90°, got 91",
        ),
        (
            ubx::NavPvt {
                lon_deg: -180.5,
                ..nav_pvt()
            },
            "lon_deg must be a longitude within ±180°, got -180.5",
        ),
    ];
    for (pvt, want) in cases {
        let m = ubx::UbxMessage::NavPvt(pvt);
        assert_eq!(m.encode_checked(&mut out).unwrap_err().to_string(), want);
        // The plain encoder still writes it: a message read from a receiver encodes back.
        assert!(m.encode(&mut out).is_ok());
    }
    let leap = ubx::UbxMessage::NavPvt(ubx::NavPvt {
        sec: 60,
        month: 2,
        day: 29,
        year: 2016,
        ..nav_pvt()
    });
    assert!(leap.encode_checked(&mut out).is_ok());
}

#[test]
fn true_airspeed_rejects_what_is_not_a_pressure_or_temperature() {
    let cases = [
        (
            (f64::NAN, 101_325.0, 288.15),
            "dp_pa must be a differential pressure within 0..=100000 Pa, got NaN",
        ),
        (
            (-1.0, 101_325.0, 288.15),
            "dp_pa must be a differential pressure within 0..=100000 Pa, got -1",
        ),
        (
            (100.0, 0.0, 288.15),
            "p_static_pa must be a static pressure within 1..=200000 Pa, got 0",
        ),
        (
            (100.0, -5.0, 288.15),
            "p_static_pa must be a static pressure within 1..=200000 Pa, got -5",
        ),
        (
            (100.0, f64::NAN, 288.15),
            "p_static_pa must be a static pressure within 1..=200000 Pa, got NaN",
        ),
        (
            (100.0, 101_325.0, 0.0),
            "temp_k must be a temperature within 100..=500 K, got 0",
        ),
        (
            (100.0, 101_325.0, f64::INFINITY),
            "temp_k must be a temperature within 100..=500 K, got inf",
        ),
        // Finite but absurd: the density would round to 0 (and the airspeed with it).
        (
            (100.0, 101_325.0, 1e308),
            "temp_k must be a temperature within 100..=500 K, got 1e308",
        ),
        (
            (1e6, 101_325.0, 288.15),
            "dp_pa must be a differential pressure within 0..=100000 Pa, got 1000000",
        ),
    ];
    for ((dp, p, t), want) in cases {
        assert_eq!(
            checked_true_airspeed_mps(dp, p, t).unwrap_err().to_string(),
            want
        );
    }
    assert_eq!(checked_true_airspeed_mps(0.0, 101_325.0, 288.15), Ok(0.0));
}

#[test]
fn ms4525_span_must_be_an_interval() {
    let good = Ms4525::default().encode(100.0, 293.15).unwrap();
    let cases = [
        (
            (1.0, 1.0),
            "p_max_psi must be a finite pressure above p_min_psi, psi, got 1",
        ),
        (
            (2.0, 1.0),
            "p_max_psi must be a finite pressure above p_min_psi, psi, got 1",
        ),
        (
            (f64::NAN, 1.0),
            "p_min_psi must be a finite pressure, psi, got NaN",
        ),
        (
            (-1.0, f64::INFINITY),
            "p_max_psi must be a finite pressure above p_min_psi, psi, got inf",
        ),
    ];
    for ((lo, hi), want) in cases {
        let s = Ms4525 {
            output_type: Ms4525Type::A,
            p_min_psi: lo,
            p_max_psi: hi,
        };
        assert_eq!(s.decode(&good).unwrap_err().to_string(), want);
        assert_eq!(s.encode(100.0, 293.15).unwrap_err().to_string(), want);
    }
}

fn rmc() -> Rmc {
    Rmc {
        talker: *b"GP",
        utc_time_ms: Some(45_296_000),
        valid: true,
        lat_deg: Some(47.5),
        lon_deg: Some(8.25),
        speed_mps: Some(10.0 * braver_io::nmea::KNOT_MPS), // 10 knots: exact on the wire
        course_deg: Some(45.0),
        date: Some(NmeaDate {
            year: 2026,
            month: 12,
            day: 15,
        }),
        mag_var_deg: None,
        mode: Some(b'A'),
    }
}

fn gga() -> Gga {
    Gga {
        talker: *b"GN",
        utc_time_ms: Some(1_000),
        lat_deg: Some(47.5),
        lon_deg: Some(8.25),
        quality: 1,
        num_sv: Some(8),
        hdop: Some(1.0),
        alt_msl_m: Some(500.0),
        geoid_sep_m: Some(48.0),
        diff_age_s: None,
        diff_station: None,
    }
}

fn encode_err(s: NmeaSentence) -> String {
    s.to_bytes().unwrap_err().to_string()
}

#[test]
fn nmea_encoder_refuses_fields_its_parser_would_reject() {
    // Delimiters and control characters in one-character fields.
    for c in [
        b',', b'*', b'$', b'\r', b'\n', b' ', b'!', b'\\', b'^', b'~', 0x7F, 0xC3,
    ] {
        let s = NmeaSentence::Rmc(Rmc {
            mode: Some(c),
            ..rmc()
        });
        assert_eq!(encode_err(s), "NMEA field mode is out of range", "{c:#x}");
    }
    let vtg = NmeaSentence::Vtg(Vtg {
        talker: *b"GP",
        course_true_deg: Some(10.0),
        course_mag_deg: None,
        speed_mps: Some(1.0),
        mode: Some(b','),
    });
    assert_eq!(encode_err(vtg), "NMEA field mode is out of range");
    let gsa = |op_mode, hdop| Gsa {
        talker: *b"GP",
        op_mode,
        nav_mode: 3,
        sv_ids: [None; 12],
        pdop: Some(1.5),
        hdop,
        vdop: Some(1.2),
        system_id: None,
    };
    assert_eq!(
        encode_err(NmeaSentence::Gsa(gsa(Some(b'*'), Some(1.0)))),
        "NMEA field op_mode is out of range"
    );
    assert_eq!(
        encode_err(NmeaSentence::Gsa(gsa(Some(b'A'), Some(-0.5)))),
        "NMEA field hdop is out of range"
    );
    // System id 99 was written as hex "63", which reads back as 63.
    let id99 = Gsa {
        system_id: Some(99),
        ..gsa(Some(b'A'), Some(1.0))
    };
    assert_eq!(
        encode_err(NmeaSentence::Gsa(id99)),
        "NMEA field system_id is out of range"
    );
    let gps = Gsa {
        system_id: Some(1),
        ..gsa(Some(b'A'), Some(1.0))
    };
    assert!(NmeaSentence::Gsa(gps).to_bytes().is_ok());
    // An hour of 27, a negative HDOP, NaN altitude, a date of 1800-13-40.
    let late = NmeaSentence::Gga(Gga {
        utc_time_ms: Some(27 * 3_600_000),
        ..gga()
    });
    assert_eq!(encode_err(late), "NMEA field utc_time_ms is out of range");
    let hdop = NmeaSentence::Gga(Gga {
        hdop: Some(-1.0),
        ..gga()
    });
    assert_eq!(encode_err(hdop), "NMEA field hdop is out of range");
    let alt = NmeaSentence::Gga(Gga {
        alt_msl_m: Some(f64::NAN),
        ..gga()
    });
    assert_eq!(encode_err(alt), "NMEA field alt_msl_m is out of range");
    for (year, month, day) in [(1800, 13, 40), (2026, 13, 1), (2026, 1, 0), (1979, 1, 1)] {
        let s = NmeaSentence::Rmc(Rmc {
            date: Some(NmeaDate { year, month, day }),
            ..rmc()
        });
        assert_eq!(encode_err(s), "NMEA field date is out of range");
    }
    for speed_mps in [-1.0, 1e308] {
        let speed = NmeaSentence::Rmc(Rmc {
            speed_mps: Some(speed_mps),
            ..rmc()
        });
        assert_eq!(encode_err(speed), "NMEA field speed_mps is out of range");
    }
    // 31 February, 29 February of a common year; and 23:59:60 on a day without a leap second.
    for (year, month, day) in [(2026, 2, 31), (2026, 2, 29), (2100, 2, 29), (2026, 4, 31)] {
        let s = NmeaSentence::Rmc(Rmc {
            date: Some(NmeaDate { year, month, day }),
            ..rmc()
        });
        assert_eq!(
            encode_err(s),
            "NMEA field date is out of range",
            "{year}-{month}-{day}"
        );
    }
    let leap_in_december = NmeaSentence::Rmc(Rmc {
        utc_time_ms: Some(86_400_000),
        ..rmc()
    });
    assert_eq!(
        encode_err(leap_in_december),
        "NMEA field utc_time_ms is out of range"
    );
    let quality = NmeaSentence::Gga(Gga {
        quality: 10,
        ..gga()
    });
    assert_eq!(encode_err(quality), "NMEA field quality is out of range");
    let far = NmeaSentence::Gga(Gga {
        alt_msl_m: Some(1e308),
        ..gga()
    });
    assert_eq!(encode_err(far), "NMEA field alt_msl_m is out of range");
    let course = NmeaSentence::Rmc(Rmc {
        course_deg: Some(f64::INFINITY),
        ..rmc()
    });
    assert_eq!(encode_err(course), "NMEA field course_deg is out of range");
}

#[test]
fn nmea_encoder_output_is_read_back() {
    // Whatever the encoder accepts, its own parser reads back; a leap second stays 23:59:60
    // (on a day that ends in one: 30 June or 31 December).
    let leap = NmeaSentence::Rmc(Rmc {
        utc_time_ms: Some(86_400_500),
        date: Some(NmeaDate {
            year: 2016,
            month: 12,
            day: 31,
        }),
        ..rmc()
    });
    let bytes = leap.to_bytes().unwrap();
    assert!(
        std::str::from_utf8(&bytes)
            .unwrap()
            .starts_with("$GPRMC,235960.50,"),
        "{}",
        String::from_utf8_lossy(&bytes)
    );
    let mut input = &bytes[..];
    assert_eq!(NmeaParser::default().next(&mut input), Some(leap));
    for s in [NmeaSentence::Rmc(rmc()), NmeaSentence::Gga(gga())] {
        let bytes = s.to_bytes().unwrap();
        let mut input = &bytes[..];
        assert_eq!(NmeaParser::default().next(&mut input), Some(s));
    }
}

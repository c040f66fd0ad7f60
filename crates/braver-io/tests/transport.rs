//! The serial transport through a pseudo-terminal pair, the replay port, and the airspeed
//! decoders.

use std::time::{Duration, Instant};

use braver_io::airspeed::{
    self, AirspeedError, EagleTreeLaw, EagleTreeMode, EagleTreeV3, Ms4525, ThirdPartyUnit,
};
use braver_io::serial::{BytePort, ReplayPort, SerialPort};
use braver_io::ubx::{UbxMessage, UbxParser};

#[cfg(unix)]
#[test]
fn serial_port_through_a_pty_pair_never_blocks() {
    let (master, slave) = serialport::TTYPort::pair().expect("pty pair");
    let mut device = SerialPort::from_port(Box::new(master));
    let mut host = SerialPort::from_port(Box::new(slave));
    let mut buf = [0u8; 512];

    // Nothing sent yet: poll returns at once with no bytes.
    let start = Instant::now();
    assert_eq!(host.poll_read(&mut buf).unwrap(), 0);
    assert!(start.elapsed() < Duration::from_millis(50));

    // The "receiver" sends three UBX frames; the host polls and parses whatever arrived.
    let msgs: Vec<UbxMessage> = (0..3u8)
        .map(|i| UbxMessage::AckAck { class: 6, id: i })
        .collect();
    let bytes: Vec<u8> = msgs.iter().flat_map(|m| m.to_bytes()).collect();
    device.write_all(&bytes).unwrap();
    let mut parser = UbxParser::default();
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while got.len() < msgs.len() && Instant::now() < deadline {
        let n = host.poll_read(&mut buf).unwrap();
        parser.feed(&buf[..n], |m| got.push(m));
        if n == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    assert_eq!(got, msgs);

    // And the other way: the host's start-up command reaches the device.
    host.write_all(b"snp\x81\x00\x01\xC2").unwrap();
    let mut rx = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while rx.len() < 7 && Instant::now() < deadline {
        let n = device.poll_read(&mut buf).unwrap();
        rx.extend_from_slice(&buf[..n]);
    }
    assert_eq!(rx, b"snp\x81\x00\x01\xC2");
}

#[test]
fn opening_a_missing_port_is_an_error() {
    let err = SerialPort::open("/dev/braver-no-such-port", 115_200).unwrap_err();
    assert!(err.to_string().contains("/dev/braver-no-such-port"));
}

#[test]
fn replay_port_chunks() {
    let mut p = ReplayPort::new(b"abcdefg".to_vec(), 3);
    let mut buf = [0u8; 16];
    assert_eq!(p.poll_read(&mut buf).unwrap(), 3);
    assert_eq!(&buf[..3], b"abc");
    assert_eq!(p.poll_read(&mut buf[..2]).unwrap(), 2);
    assert_eq!(p.remaining(), 2);
    assert_eq!(p.poll_read(&mut buf).unwrap(), 2);
    assert_eq!(p.poll_read(&mut buf).unwrap(), 0);
    p.write_all(b"x").unwrap();
    assert_eq!(p.written, b"x");
}

#[test]
fn ms4525_status_and_invalid_codes() {
    let s = Ms4525::default();
    // Zero differential pressure is mid-scale: counts 0.5·16383 → 8191.5.
    let zero = s.encode(0.0, 298.15).unwrap();
    let r = s.decode(&zero).unwrap();
    assert!(r.dp_pa.abs() <= 0.53, "{}", r.dp_pa);
    assert_eq!(airspeed::indicated_airspeed_mps(r.dp_pa.min(0.0)), 0.0);
    // Full-scale +1 psi at counts 0.9·16383.
    let p = (0.9f64 * 16383.0).round() as u16;
    let r = s.decode(&[(p >> 8) as u8, p as u8, 0x60, 0x00]).unwrap();
    assert!((r.dp_pa - 6894.757).abs() < 1.0);
    // Temperature counts 0x300 → 0x300·200/2047 − 50 °C.
    let t = (0x6000u16 >> 5) as f64;
    assert!((r.temp_k.unwrap() - (t * 200.0 / 2047.0 - 50.0 + 273.15)).abs() < 1e-9);
    let mut stale = zero;
    stale[0] |= 0x80;
    assert_eq!(s.decode(&stale), Err(AirspeedError::Stale));
    let mut fault = zero;
    fault[0] |= 0xC0;
    assert_eq!(s.decode(&fault), Err(AirspeedError::Fault));
    let mut cmd = zero;
    cmd[0] |= 0x40;
    assert_eq!(s.decode(&cmd), Err(AirspeedError::CommandMode));
    assert_eq!(
        s.decode(&[0x3F, 0xFF, 0x60, 0]),
        Err(AirspeedError::InvalidPressure(0x3FFF))
    );
    assert_eq!(
        s.decode(&[0x00, 0x00, 0x60, 0]),
        Err(AirspeedError::InvalidPressure(0))
    );
    assert_eq!(
        s.decode(&[0x20, 0x00, 0xFF, 0xE0]),
        Err(AirspeedError::InvalidTemperature(0x7FF))
    );
    assert_eq!(
        s.decode(&[0x20, 0x00, 0x60]),
        Err(AirspeedError::BadLength {
            expected: 4,
            got: 3
        })
    );
    assert!(s.encode(1e6, 298.15).is_err());
}

#[test]
fn ms4525_round_trip_over_range() {
    let s = Ms4525::default();
    for i in -60..=60 {
        let dp = i as f64 * 100.0;
        let bytes = s.encode(dp, 288.15).unwrap();
        let r = s.decode(&bytes).unwrap();
        // One count is 2 psi / (0.8·16383) ≈ 1.05 Pa.
        assert!((r.dp_pa - dp).abs() <= 0.53, "{dp} → {}", r.dp_pa);
        assert!((r.temp_k.unwrap() - 288.15).abs() <= 0.05);
    }
}

#[test]
fn eagle_tree_laws_and_modes() {
    let raw = |v: u16| v.to_le_bytes();
    let sqrt = EagleTreeV3 {
        mode: EagleTreeMode::Raw {
            offset: 1600,
            law: EagleTreeLaw::Sqrt { k: 1.8 },
        },
    };
    let r = sqrt.decode(&raw(1700)).unwrap();
    assert!((r.ias_mps - 18.0).abs() < 1e-12); // 1.8·√100
    assert!((r.dp_pa - 0.5 * 1.225 * 18.0 * 18.0).abs() < 1e-9);
    // Below the offset (noise at rest): zero airspeed, not NaN.
    let r = sqrt.decode(&raw(1590)).unwrap();
    assert_eq!(r.ias_mps, 0.0);
    let pa = EagleTreeV3 {
        mode: EagleTreeMode::Raw {
            offset: 1600,
            law: EagleTreeLaw::CountsArePascal,
        },
    };
    let r = pa.decode(&raw(1845)).unwrap();
    assert_eq!(r.dp_pa, 245.0);
    assert!((r.ias_mps - (2.0 * 245.0 / 1.225f64).sqrt()).abs() < 1e-12);
    let tp = EagleTreeV3 {
        mode: EagleTreeMode::ThirdParty {
            unit: ThirdPartyUnit::Kmh,
        },
    };
    assert!((tp.decode(&raw(72)).unwrap().ias_mps - 20.0).abs() < 1e-12);
    assert_eq!(tp.decode(&raw(0)), Err(AirspeedError::NoReading));
    assert_eq!(
        tp.decode(&[1]),
        Err(AirspeedError::BadLength {
            expected: 2,
            got: 1
        })
    );
    for s in [sqrt, pa, tp] {
        for v in [5.0, 12.5, 25.0] {
            let back = s.decode(&s.encode(v).unwrap()).unwrap().ias_mps;
            assert!((back - v).abs() < 0.3, "{s:?} {v} → {back}");
        }
    }
    assert_eq!(EagleTreeV3::offset_from_samples(&[0, 0]), None);
}

#[test]
fn true_airspeed_depends_on_density() {
    let dp = 0.5 * 1.225 * 25.0 * 25.0;
    // At sea level standard, TAS = IAS.
    assert!((airspeed::true_airspeed_mps(dp, 101_325.0, 288.15) - 25.0).abs() < 0.01);
    // At 3000 m standard (70 108 Pa, 268.65 K) the same ΔP means a faster true airspeed.
    let tas = airspeed::true_airspeed_mps(dp, 70_108.0, 268.65);
    let rho = 70_108.0 / (287.05 * 268.65);
    assert!((tas - 25.0 * (1.225f64 / rho).sqrt()).abs() < 1e-9);
    assert_eq!(airspeed::true_airspeed_mps(-3.0, 101_325.0, 288.15), 0.0);
    assert_eq!(airspeed::true_airspeed_mps(10.0, 0.0, 288.15), 0.0);
}

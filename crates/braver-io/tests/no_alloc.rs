//! The control-loop path of braver-io allocates nothing: a counting global allocator watches
//! parsing (whole slices and one byte at a time, clean and noisy), encoding, one log
//! enqueue, and the device paths (actuator encoding and writes, Pitot polls).

use braver_io::chr6dm::{self, Chr6dmConfig, Chr6dmMessage, Chr6dmParser, SensorData};
use braver_io::gps::GpsParser;
use braver_io::mcap_log::{LogConfig, LogRecord, Logger, RawBytes, SensorId, VehicleState};
use braver_io::nmea::NmeaParser;
use braver_io::ubx::{self, UbxMessage, UbxParser};

use braver_io::i2c::{Backoff, I2cBus};
use braver_io::maestro::{self, MaestroModel, MaestroParser};
use braver_io::pca9685;
use braver_io::pitot::{I2cPitotReader, PitotReaderConfig, PitotSource};
use braver_io::pitot_link::{self, StandInPitot};
use braver_io::pwm::{DryRunOutput, MaestroOutput, Pca9685Config, Pca9685Output, PwmOutput};
use braver_io::serial::{BytePort, PortError, ReplayPort};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

fn stream() -> Vec<u8> {
    let mut s = Vec::new();
    for i in 0..50u8 {
        s.extend(UbxMessage::AckAck { class: 6, id: i }.to_bytes());
        let mut p = [i; 92];
        p[0] = 0xB5;
        let mut f = [0u8; 100];
        let n = ubx::write_frame(1, 7, &p, &mut f).unwrap();
        s.extend_from_slice(&f[..n]);
        s.extend_from_slice(b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n");
        s.extend_from_slice(&[0xB5, 0x62, 0x01, 0x07, 0x5C, 0x00, 0x11, b'$', b'G']); // cut frames
        s.extend(Chr6dmMessage::CommandComplete { pt: 0x80 }.to_bytes());
    }
    s
}

#[test]
fn parsing_allocates_nothing() {
    // The counter itself works.
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 3]))) > 0);
    let s = stream();
    let mut gps = GpsParser::default();
    let mut ubx = UbxParser::default();
    let mut nmea = NmeaParser::default();
    let mut chr = Chr6dmParser::default();
    let mut seen = 0usize;
    let n = allocations(|| {
        gps.feed(&s, |_| seen += 1);
        for b in &s {
            ubx.feed(std::slice::from_ref(b), |_| seen += 1);
            nmea.feed(std::slice::from_ref(b), |_| seen += 1);
        }
        for c in s.chunks(7) {
            chr.feed(c, |_| seen += 1);
        }
        gps.finish(|_| seen += 1);
    });
    assert_eq!(n, 0, "the parsers allocated");
    assert!(seen >= 250, "{seen}");
    assert!(gps.counters().checksum_errors + gps.counters().discarded_bytes > 0);
}

#[test]
fn encoding_allocates_nothing() {
    let cfg = Chr6dmConfig::default();
    let mut out = [0u8; 256];
    let n = allocations(|| {
        let m = UbxMessage::AckNak { class: 6, id: 1 };
        assert!(m.encode(&mut out).is_ok());
        assert!(ubx::startup_config(200, false, &mut out).is_ok());
        let d = SensorData::from_si(0xFFFE, &[0.1; 15], &cfg);
        assert!(Chr6dmMessage::SensorData(d).encode(&mut out).is_ok());
        assert!(chr6dm::startup_commands(0xFFFE, 100.0, &mut out).is_ok());
        let s = braver_io::nmea::NmeaSentence::Vtg(braver_io::nmea::Vtg {
            talker: *b"GN",
            course_true_deg: Some(12.5),
            course_mag_deg: None,
            speed_mps: Some(20.0),
            mode: Some(b'A'),
        });
        assert!(s.encode(&mut out).is_ok());
    });
    assert_eq!(n, 0, "the encoders allocated");
}

#[test]
fn log_enqueue_allocates_nothing() {
    let path = std::env::temp_dir().join(format!("braver-io-noalloc-{}.mcap", std::process::id()));
    let mut logger = Logger::create(&path, LogConfig::default()).unwrap();
    let state = LogRecord::State(VehicleState {
        t_ns: 5,
        position_ned_m: [0.0; 3],
        velocity_ned_mps: [18.0, 0.0, 0.0],
        roll_pitch_yaw_rad: [0.0; 3],
        body_rates_radps: [0.0; 3],
        airspeed_mps: 18.0,
    });
    let n = allocations(|| {
        for _ in 0..100 {
            assert!(logger.log(state));
        }
        assert!(logger.log(LogRecord::Raw(RawBytes::new(6, SensorId::Gps, b"$GPGGA"))));
        assert!(logger.log_raw(7, SensorId::Ahrs, &[0u8; 600]));
    });
    assert_eq!(n, 0, "enqueue allocated");
    assert_eq!(
        logger.finish().unwrap().written as usize,
        101 + 600usize.div_ceil(braver_io::mcap_log::RAW_MAX)
    );
    std::fs::remove_file(&path).ok();
}

/// A port that keeps the last write in a fixed buffer (ReplayPort's Vec would allocate).
struct SinkPort {
    last: [u8; 128],
    len: usize,
}

impl BytePort for SinkPort {
    fn poll_read(&mut self, _: &mut [u8]) -> Result<usize, PortError> {
        Ok(0)
    }
    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.last[..data.len()].copy_from_slice(data);
        self.len = data.len();
        Ok(())
    }
}

/// An I²C slave that always answers the same read and accepts every write.
struct ConstBus;

impl I2cBus for ConstBus {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<()> {
        buf.copy_from_slice(&[0x20, 0x00, 0x66, 0x60]);
        Ok(())
    }
    fn write(&mut self, _: &[u8]) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn device_paths_allocate_nothing() {
    let fast = Backoff {
        min_s: 0.001,
        max_s: 0.01,
    };
    let mut maestro_out = MaestroOutput::new(
        SinkPort {
            last: [0; 128],
            len: 0,
        },
        MaestroModel::Mini18,
        18,
    )
    .unwrap();
    let mut micro = MaestroOutput::new(
        SinkPort {
            last: [0; 128],
            len: 0,
        },
        MaestroModel::Micro6,
        6,
    )
    .unwrap();
    let mut pca = Pca9685Output::spawn(
        || Ok(ConstBus),
        Pca9685Config {
            backoff: fast,
            ..Pca9685Config::default()
        },
    )
    .unwrap();
    let mut dry = DryRunOutput::new(8).unwrap();
    let mut reader = I2cPitotReader::spawn(
        || Ok(ConstBus),
        PitotReaderConfig {
            rate_hz: 1000.0,
            backoff: fast,
            ..PitotReaderConfig::default()
        },
    )
    .unwrap();
    // Wait (outside the measurement) until the reader has handed something over.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while reader.stats().cycles < 5 {
        assert!(
            std::time::Instant::now() < deadline,
            "the reader never read"
        );
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let mut link = Vec::new();
    for i in 0..50u8 {
        link.extend_from_slice(&pitot_link::encode([0x20, i, 0x66, 0x60]));
        link.push(0x4D); // a stray sync byte between frames
    }
    let mut stand_in = StandInPitot::new(ReplayPort::new(link, 13));
    let mut decoder = MaestroParser::default();
    let pulses = [1500.0, 1100.0, 1900.0, 1000.0, 1250.5, 1750.0];
    let (mut polled, mut linked, mut decoded) = (0, 0, 0);
    let n = allocations(|| {
        for _ in 0..100 {
            maestro_out.write_pulses(&pulses).unwrap();
            micro.write_pulses(&pulses).unwrap();
            pca.write_pulses(&pulses).unwrap();
            dry.write_pulses(&pulses).unwrap();
            while reader.poll().is_some() {
                polled += 1;
            }
            while stand_in.poll().is_some() {
                linked += 1;
            }
            let port = maestro_out.port_mut();
            decoder.feed(&port.last[..port.len], |_| decoded += 1);
        }
        let mut out = [0u8; 64];
        assert!(maestro::set_target(2, 6000).is_ok());
        assert!(maestro::encode_targets(MaestroModel::Mini24, 0, &[6000; 24], &mut out).is_ok());
        assert!(pca9685::prescale(pca9685::INTERNAL_OSC_HZ, 50.0).is_ok());
        let mut all = [0u8; pca9685::ALL_CHANNELS_WRITE];
        assert!(pca9685::pulses_write(&[1500.0; 16], 50.0, &mut all).is_ok());
        assert!(pca9685::led_write(0, 409, 1228).is_ok());
    });
    assert_eq!(n, 0, "a device path allocated");
    assert!(polled > 0);
    assert_eq!(linked, 50);
    assert_eq!(decoded, 100);
    assert_eq!(dry.writes(), 100);
}

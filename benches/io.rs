//! Throughput of the sensor parsers, the cost of one log enqueue, and one cycle's actuator
//! encoding (Maestro).
//!
//! Run: `cargo bench --bench io -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::io::{Seek, SeekFrom, Write};

use braver_io::chr6dm::{Chr6dmConfig, Chr6dmMessage, Chr6dmParser, SensorData};
use braver_io::gps::GpsParser;
use braver_io::maestro::{self, MaestroModel, MaestroParser};
use braver_io::mcap_log::{
    Attitude, Encoder, LogConfig, LogRecord, Logger, RawBytes, SensorId, VehicleState,
};
use braver_io::nmea::NmeaParser;
use braver_io::ubx::{self, UbxParser};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// 1000 NAV-PVT frames (100 bytes each) with varying contents.
fn ubx_stream() -> Vec<u8> {
    let mut out = Vec::new();
    for i in 0..1000u32 {
        let mut p = [0u8; 92];
        for (k, b) in p.iter_mut().enumerate() {
            *b = (i as usize * 31 + k * 7) as u8;
        }
        let mut f = [0u8; 100];
        let n = ubx::write_frame(1, 7, &p, &mut f).unwrap();
        out.extend_from_slice(&f[..n]);
    }
    out
}

/// 1000 SENSOR_DATA packets with every channel (39 bytes each).
fn chr_stream() -> Vec<u8> {
    let cfg = Chr6dmConfig::default();
    let mut out = Vec::new();
    for i in 0..1000i32 {
        let mut raw = [0i16; 15];
        for (k, r) in raw.iter_mut().enumerate() {
            *r = (i * 97 + k as i32 * 1013) as i16;
        }
        out.extend(Chr6dmMessage::SensorData(SensorData::from_raw(0xFFFE, raw, &cfg)).to_bytes());
    }
    out
}

fn nmea_stream() -> Vec<u8> {
    let lines = [
        &b"$GPGGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,*5B\r\n"[..],
        b"$GPRMC,083559.00,A,4717.11437,N,00833.91522,E,0.004,77.52,091202,,,A*57\r\n",
        b"$GPVTG,77.52,T,,M,0.004,N,0.008,K,A*06\r\n",
        b"$GPGSA,A,3,23,29,07,08,09,18,26,28,,,,,1.94,1.18,1.54*0D\r\n",
    ];
    lines
        .iter()
        .cycle()
        .take(1000)
        .flat_map(|l| l.iter().copied())
        .collect()
}

fn parsers(c: &mut Criterion) {
    let mut g = c.benchmark_group("parse");
    let ubx = ubx_stream();
    g.throughput(Throughput::Bytes(ubx.len() as u64));
    g.bench_function("ubx_nav_pvt", |b| {
        b.iter(|| {
            let mut p = UbxParser::default();
            let mut n = 0u32;
            p.feed(black_box(&ubx), |m| n += black_box(&m).payload_len() as u32);
            n
        })
    });
    g.bench_function("gps_port_ubx", |b| {
        b.iter(|| {
            let mut p = GpsParser::default();
            let mut n = 0u32;
            p.feed(black_box(&ubx), |_| n += 1);
            n
        })
    });
    let chr = chr_stream();
    g.throughput(Throughput::Bytes(chr.len() as u64));
    g.bench_function("chr6dm_sensor_data", |b| {
        b.iter(|| {
            let mut p = Chr6dmParser::default();
            let mut n = 0u32;
            p.feed(black_box(&chr), |m| {
                black_box(&m);
                n += 1
            });
            n
        })
    });
    // A second of an RC receiver: 72 S.BUS frames, or 50 CRSF channel frames, as the
    // receivers send them.
    let sbus: Vec<u8> = (0..72u16)
        .flat_map(|k| {
            let mut f = braver_io::sbus::SbusFrame::default();
            f.channels[0] = 172 + k * 20;
            f.to_bytes()
        })
        .collect();
    g.throughput(Throughput::Bytes(sbus.len() as u64));
    g.bench_function("sbus_1_s", |b| {
        b.iter(|| {
            let mut p = braver_io::rc::RcParser::new(braver_io::rc::RcProtocol::Sbus);
            black_box(p.feed_latest(black_box(&sbus)))
        })
    });
    let crsf: Vec<u8> = (0..50u16)
        .flat_map(|k| {
            let mut ch = [992u16; 16];
            ch[0] = 172 + k * 30;
            braver_io::crsf::CrsfMessage::RcChannels(ch).to_vec()
        })
        .collect();
    g.throughput(Throughput::Bytes(crsf.len() as u64));
    g.bench_function("crsf_1_s", |b| {
        b.iter(|| {
            let mut p = braver_io::rc::RcParser::new(braver_io::rc::RcProtocol::Crsf);
            black_box(p.feed_latest(black_box(&crsf)))
        })
    });
    let nmea = nmea_stream();
    g.throughput(Throughput::Bytes(nmea.len() as u64));
    g.bench_function("nmea", |b| {
        b.iter(|| {
            let mut p = NmeaParser::default();
            let mut n = 0u32;
            p.feed(black_box(&nmea), |m| {
                black_box(&m);
                n += 1
            });
            n
        })
    });
    g.finish();
}

/// A seekable sink that keeps nothing, so the writer thread costs no memory.
struct Discard {
    pos: u64,
    len: u64,
}

impl Write for Discard {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pos += buf.len() as u64;
        self.len = self.len.max(self.pos);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for Discard {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.pos = match to {
            SeekFrom::Start(p) => p,
            SeekFrom::End(d) => (self.len as i64 + d) as u64,
            SeekFrom::Current(d) => (self.pos as i64 + d) as u64,
        };
        Ok(self.pos)
    }
}

fn logger(c: &mut Criterion) {
    let config = LogConfig {
        queue_capacity: 1 << 16,
        ..LogConfig::default()
    };
    let mut logger = Logger::with_writer(Discard { pos: 0, len: 0 }, config).unwrap();
    let rec = LogRecord::State(VehicleState {
        t_ns: 1,
        position_ned_m: [1.0, 2.0, -100.0],
        velocity_ned_mps: [18.0, 0.0, 0.0],
        roll_pitch_yaw_rad: [0.0, 0.05, 1.0],
        body_rates_radps: [0.0; 3],
        airspeed_mps: 18.0,
    });
    // Time only enqueues that succeed: before each batch, let the writer drain the queue
    // (it serialises JSON far slower than the loop enqueues), then push at most a queue-full.
    // The writer must drain every timed record, so keep the timed total small.
    let mut g = c.benchmark_group("logger");
    g.sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(50))
        .measurement_time(std::time::Duration::from_millis(500));
    g.bench_function("log_enqueue", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                while logger.queued() > 0 {
                    std::thread::sleep(std::time::Duration::from_micros(200));
                }
                let k = left.min(config.queue_capacity as u64 / 2);
                let start = std::time::Instant::now();
                for _ in 0..k {
                    black_box(logger.log(black_box(rec)));
                }
                total += start.elapsed();
                left -= k;
            }
            total
        })
    });
    // The writer thread's side, per record: serialise to the channel's JSON (once, for the
    // file and any live viewer), then into an MCAP chunk. A control cycle's mix: the state,
    // the pose and one sensor read of raw bytes (a UBX NAV-PVT frame, base64 in the JSON).
    let nav_pvt = ubx_stream()[..100].to_vec();
    let mix = [
        rec,
        LogRecord::Attitude(Attitude::from_euler(2, [1.0, 2.0, -100.0], 0.1, 0.05, 1.0)),
        LogRecord::Raw(RawBytes::new(3, SensorId::Gps, &nav_pvt)),
    ];
    let mut encoder = Encoder::default();
    for (name, r) in ["encode_state", "encode_pose", "encode_raw_ubx_100_bytes"]
        .iter()
        .zip(&mix)
    {
        g.bench_function(*name, |b| {
            b.iter(|| black_box(encoder.encode(black_box(r)).unwrap().len()))
        });
    }
    // The whole writer: 30 000 records queued (a queue that holds them all), drained into
    // zstd-compressed chunks and finished; timed from the first enqueue to `finish` returning,
    // which includes the writer's start (a thread) and its idle polls (2 ms at most).
    const BATCH: usize = 30_000;
    g.throughput(Throughput::Elements(BATCH as u64))
        .measurement_time(std::time::Duration::from_secs(2));
    g.bench_function("writer_30000_records", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..iters {
                let config = LogConfig {
                    queue_capacity: BATCH,
                    ..LogConfig::default()
                };
                let mut w = Logger::with_writer(Discard { pos: 0, len: 0 }, config).unwrap();
                let start = std::time::Instant::now();
                for r in mix.iter().cycle().take(BATCH) {
                    assert!(w.log(*r), "the queue holds the batch");
                }
                let stats = w.finish().unwrap();
                total += start.elapsed();
                assert_eq!(stats.written, BATCH as u64);
            }
            total
        })
    });
    g.finish();
    let dropped = logger.dropped();
    let stats = logger.finish().unwrap();
    assert_eq!(dropped, 0, "the enqueue bench must not measure drops");
    eprintln!(
        "logger: {} records written, {} dropped",
        stats.written, stats.dropped
    );
}

/// One control cycle's actuator command: 6 pulses in µs to a Maestro command (checked,
/// converted to quarter-µs, encoded), and the world's decoding of it in hardware in the loop.
fn actuators(c: &mut Criterion) {
    let mut g = c.benchmark_group("maestro");
    let pulses_us = [1500.0, 1100.0, 1900.0, 1000.0, 1250.5, 1750.0];
    let encode = |model: MaestroModel, out: &mut [u8; 64]| {
        let mut targets = [0u16; 6];
        for (ch, (t, &p)) in targets.iter_mut().zip(black_box(&pulses_us)).enumerate() {
            *t = maestro::target_from_pulse_us(ch, p).unwrap();
        }
        maestro::encode_targets(model, 0, &targets, out).unwrap()
    };
    let mut out = [0u8; 64];
    g.bench_function("encode_6_set_multiple_targets", |b| {
        b.iter(|| encode(black_box(MaestroModel::Mini12), &mut out))
    });
    g.bench_function("encode_6_set_target", |b| {
        b.iter(|| encode(black_box(MaestroModel::Micro6), &mut out))
    });
    let n = encode(MaestroModel::Mini12, &mut out);
    let cmd = out;
    g.bench_function("decode_6_set_multiple_targets", |b| {
        b.iter(|| {
            let mut p = MaestroParser::default();
            let mut k = 0u32;
            p.feed(black_box(&cmd[..n]), |m| {
                k += m.targets().map_or(0, |t| t.1.len() as u32)
            });
            k
        })
    });
    g.finish();
}

criterion_group!(benches, parsers, logger, actuators);
criterion_main!(benches);

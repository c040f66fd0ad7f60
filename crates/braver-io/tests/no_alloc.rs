//! The control-loop path of braver-io allocates nothing: a counting global allocator watches
//! parsing (whole slices and one byte at a time, clean and noisy), encoding, and one log
//! enqueue.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use braver_io::chr6dm::{self, Chr6dmConfig, Chr6dmMessage, Chr6dmParser, SensorData};
use braver_io::gps::GpsParser;
use braver_io::mcap_log::{LogConfig, LogRecord, Logger, RawBytes, SensorId, VehicleState};
use braver_io::nmea::NmeaParser;
use braver_io::ubx::{self, UbxMessage, UbxParser};

struct Counting;

thread_local! {
    // Only the measuring thread counts: the harness and the log writer allocate on theirs.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    // Per thread too, so that concurrent tests do not add to each other's counts.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds the
// GlobalAlloc contract; the counters are const-initialised thread-locals without destructors,
// so touching them never allocates or re-enters the allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same layout the caller gave us, forwarded to System.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr was allocated by System with this layout (through alloc above).
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: ptr and layout come from a previous System allocation, as the caller promises.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|n| n.get());
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|n| n.get()) - before
}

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
        euler_rad: [0.0; 3],
        body_rates_rps: [0.0; 3],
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

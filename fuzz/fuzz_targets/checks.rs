//! The checks the fuzz targets run, one function per target, shared with the corpus replay test
//! (`crates/braver-io/tests/fuzz_corpus.rs`), which feeds every committed seed to the same check
//! in `cargo test`. Any panic is a bug.
//!
//! The framer checks: the first byte of the input chooses a chunk size, the rest is the stream.
//! Whole-slice and chunked parsing must agree exactly, and every byte must be accounted for (in a
//! frame or discarded).

use braver_io::airspeed::{EagleTreeLaw, EagleTreeMode, EagleTreeV3, Ms4525, ThirdPartyUnit};
use braver_io::chr6dm::Chr6dmParser;
use braver_io::framer::{Framer, Protocol};
use braver_io::ubx::UbxParser;

/// The ubx streaming parser never panics, and chunking never changes its output.
pub fn ubx(data: &[u8]) {
    framer(UbxParser::default, data);
}

/// The nmea streaming parser never panics, and chunking never changes its output.
pub fn nmea(data: &[u8]) {
    framer(braver_io::nmea::NmeaParser::default, data);
}

/// The gps streaming parser never panics, and chunking never changes its output.
pub fn gps(data: &[u8]) {
    framer(braver_io::gps::GpsParser::default, data);
}

/// The chr6dm streaming parser never panics, and chunking never changes its output.
pub fn chr6dm(data: &[u8]) {
    framer(Chr6dmParser::default, data);
}

/// The crsf streaming parser never panics, and chunking never changes its output.
pub fn crsf(data: &[u8]) {
    framer(braver_io::crsf::CrsfParser::default, data);
}

/// The sbus streaming parser never panics, and chunking never changes its output.
pub fn sbus(data: &[u8]) {
    framer(braver_io::sbus::SbusParser::default, data);
}

fn framer<P: Protocol, const N: usize>(mk: impl Fn() -> Framer<P, N>, data: &[u8])
where
    P::Message: PartialEq + std::fmt::Debug,
{
    let Some((&c, stream)) = data.split_first() else {
        return;
    };
    let chunk = c as usize % 64 + 1;
    let mut whole = mk();
    let mut a = Vec::new();
    whole.feed(stream, |m| a.push(m));
    whole.finish(|m| a.push(m));
    let mut parts = mk();
    let mut b = Vec::new();
    for part in stream.chunks(chunk) {
        parts.feed(part, |m| b.push(m));
    }
    parts.finish(|m| b.push(m));
    assert_eq!(a, b);
    assert_eq!(whole.counters(), parts.counters());
    let c = whole.counters();
    assert_eq!(c.frame_bytes + c.discarded_bytes, stream.len() as u64);
    assert_eq!(c.messages as usize, a.len());
}

/// The Pitot decoders never panic and return finite values or an error.
pub fn airspeed(data: &[u8]) {
    if let Ok(r) = Ms4525::default().decode(data) {
        assert!(r.dp_pa.is_finite() && r.ias_mps.is_finite());
    }
    let offset = data.first().map_or(1600, |&b| 1400 + b as u16);
    for mode in [
        EagleTreeMode::Raw {
            offset,
            law: EagleTreeLaw::Sqrt { k: 1.8 },
        },
        EagleTreeMode::Raw {
            offset,
            law: EagleTreeLaw::CountsArePascal,
        },
        EagleTreeMode::ThirdParty {
            unit: ThirdPartyUnit::Mph,
        },
    ] {
        if let Ok(r) = (EagleTreeV3 { mode }).decode(data.get(1..).unwrap_or(&[])) {
            assert!(r.dp_pa.is_finite() && r.ias_mps.is_finite() && r.ias_mps >= 0.0);
        }
    }
}

/// The crash-tolerant log reader never panics on damaged files.
pub fn mcap_read(data: &[u8]) {
    let mut file = b"\x89MCAP0\r\n".to_vec();
    file.extend_from_slice(data);
    let _ = braver_io::mcap_log::read_log(&file);
    let _ = braver_io::mcap_log::read_log(data);
}

/// Decode → encode → decode. Every UBX and CHR-6dm message the parsers take out of
/// arbitrary bytes encodes (through braver-io's encoders, the simulator's sensor path) to a frame
/// that decodes to the same message, alone.
pub fn roundtrip(data: &[u8]) {
    let mut ubx = UbxParser::default();
    let mut found = Vec::new();
    ubx.feed(data, |m| found.push(m));
    for m in found {
        let mut again = UbxParser::default();
        let mut out = Vec::new();
        again.feed(&m.to_bytes(), |n| out.push(n));
        assert_eq!(out, [m], "UBX round trip");
    }
    let mut chr = Chr6dmParser::default();
    let mut found = Vec::new();
    chr.feed(data, |m| found.push(m));
    for m in found {
        let mut again = Chr6dmParser::default();
        let mut out = Vec::new();
        again.feed(&m.to_bytes(), |n| out.push(n));
        assert_eq!(out, [m], "CHR-6dm round trip");
    }
}

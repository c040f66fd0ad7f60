//! Property tests of the streaming parsers: chunking never changes the output, and random
//! corruption (flipped, inserted and deleted bytes, garbage between frames, truncation) never
//! yields a frame that was not sent, recovers every intact frame, and keeps the counters
//! consistent (every byte fed is in a frame or discarded).
//!
//! Corruption is applied at most once per frame: a single changed byte is always caught by
//! the UBX Fletcher, CHR-6dm sum and NMEA XOR checksums, whereas two changes in one frame can
//! cancel in the weaker sums. Checksums of 16 bits can still pass by chance (1 in 65536) when
//! a corrupted length makes the parser check unrelated bytes, so the seed is fixed to keep the
//! suite deterministic.

use braver_io::Counters;
use braver_io::chr6dm::{self, Chr6dmConfig, Chr6dmParser, SensorData};
use braver_io::framer::{Framer, Protocol};
use braver_io::gps::GpsParser;
use braver_io::nmea::{Gga, Gsa, NmeaParser, NmeaSentence, Rmc, Vtg};
use braver_io::ubx::{self, UbxParser};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 200,
        rng_seed: RngSeed::Fixed(0x0b5a_11e5),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Feeds `chunks` in order, then ends the stream.
fn parse_chunks<P: Protocol, const N: usize>(
    mut p: Framer<P, N>,
    chunks: &[&[u8]],
) -> (Vec<P::Message>, Counters) {
    let mut out = Vec::new();
    for c in chunks {
        p.feed(c, |m| out.push(m));
    }
    p.finish(|m| out.push(m));
    assert_eq!(p.pending(), 0);
    (out, *p.counters())
}

fn parse_all<P: Protocol, const N: usize>(
    p: Framer<P, N>,
    bytes: &[u8],
) -> (Vec<P::Message>, Counters) {
    parse_chunks(p, &[bytes])
}

/// Splits `bytes` at the given cut points (taken modulo the length).
fn split<'a>(bytes: &'a [u8], cuts: &[usize]) -> Vec<&'a [u8]> {
    if bytes.is_empty() {
        return vec![bytes];
    }
    let mut cuts: Vec<usize> = cuts.iter().map(|c| c % bytes.len()).collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut out = Vec::new();
    let mut last = 0;
    for c in cuts {
        out.push(&bytes[last..c]);
        last = c;
    }
    out.push(&bytes[last..]);
    out
}

fn is_subsequence<T: PartialEq>(small: &[T], big: &[T]) -> bool {
    let mut it = big.iter();
    small.iter().all(|s| it.any(|b| b == s))
}

// ---------- frame generators ----------

fn ubx_frame() -> impl Strategy<Value = Vec<u8>> {
    let known = prop_oneof![
        Just((1u8, 7u8, 92usize)),
        Just((1, 7, 84)),
        Just((1, 2, 28)),
        Just((1, 0x12, 36)),
        Just((1, 6, 52)),
        Just((1, 3, 16)),
        Just((5, 1, 2)),
        Just((5, 0, 2)),
        Just((6, 8, 6)),
        Just((6, 1, 3)),
    ];
    let unknown = (0usize..40).prop_map(|n| (0x0Au8, 0x04u8, n));
    prop_oneof![9 => known, 1 => unknown].prop_flat_map(|(class, id, len)| {
        proptest::collection::vec(any::<u8>(), len).prop_map(move |payload| {
            let mut out = vec![0u8; payload.len() + 8];
            let n = ubx::write_frame(class, id, &payload, &mut out).unwrap();
            out.truncate(n);
            out
        })
    })
}

fn chr_frame() -> impl Strategy<Value = Vec<u8>> {
    let sensor = (any::<u16>(), any::<[i16; 15]>()).prop_map(|(mask, raw)| {
        chr6dm::Chr6dmMessage::SensorData(SensorData::from_raw(mask, raw, &Chr6dmConfig::default()))
            .to_bytes()
    });
    let reply = (0xB0u8..=0xB1, any::<u8>()).prop_map(|(pt, c)| {
        let mut out = [0u8; 8];
        let n = chr6dm::write_packet(pt, &[c], &mut out).unwrap();
        out[..n].to_vec()
    });
    let status =
        any::<u8>().prop_map(|f| chr6dm::Chr6dmMessage::StatusReport { failures: f }.to_bytes());
    let unknown = proptest::collection::vec(any::<u8>(), 0..20).prop_map(|d| {
        let mut out = vec![0u8; d.len() + 7];
        chr6dm::write_packet(0x40, &d, &mut out).unwrap();
        out
    });
    prop_oneof![6 => sensor, 2 => reply, 1 => status, 1 => unknown]
}

fn opt<T: std::fmt::Debug + Clone>(
    s: impl Strategy<Value = T>,
) -> impl Strategy<Value = Option<T>> {
    proptest::option::weighted(0.85, s)
}

fn talker() -> impl Strategy<Value = [u8; 2]> {
    prop_oneof![
        Just(*b"GP"),
        Just(*b"GN"),
        Just(*b"GL"),
        Just(*b"GA"),
        Just(*b"BD")
    ]
}

/// Values on the encoder's grid, so that encoding then decoding is exact up to float rounding.
fn lat() -> impl Strategy<Value = f64> {
    (-89_999_999i64..=89_999_999).prop_map(|v| v as f64 / 1e6)
}
fn lon() -> impl Strategy<Value = f64> {
    (-179_999_999i64..=179_999_999).prop_map(|v| v as f64 / 1e6)
}
fn time_ms() -> impl Strategy<Value = u32> {
    (0u32..8_640_000).prop_map(|cs| cs * 10)
}
fn fixed(max: u32, decimals: i32) -> impl Strategy<Value = f64> {
    (0..=max).prop_map(move |v| v as f64 / 10f64.powi(decimals))
}

fn nmea_sentence() -> impl Strategy<Value = NmeaSentence> {
    let gga = (
        talker(),
        opt(time_ms()),
        opt((lat(), lon())),
        0u8..=8,
        opt(0u8..=40),
        opt(fixed(9999, 2)),
        opt((-5000i32..90000).prop_map(|v| v as f64 / 10.0)),
        opt((-1000i32..1000).prop_map(|v| v as f64 / 10.0)),
    )
        .prop_map(|(talker, t, ll, quality, num_sv, hdop, alt, sep)| {
            NmeaSentence::Gga(Gga {
                talker,
                utc_time_ms: t,
                lat_deg: ll.map(|x| x.0),
                lon_deg: ll.map(|x| x.1),
                quality,
                num_sv,
                hdop,
                alt_msl_m: alt,
                geoid_sep_m: sep,
                diff_age_s: None,
                diff_station: None,
            })
        });
    let rmc = (
        talker(),
        opt(time_ms()),
        any::<bool>(),
        opt((lat(), lon())),
        opt(fixed(99_999, 3)),
        opt(fixed(35_999, 2)),
        opt((1u8..=28, 1u8..=12, 2000u16..2079)),
        prop_oneof![
            Just(None),
            Just(Some(b'A')),
            Just(Some(b'D')),
            Just(Some(b'N'))
        ],
    )
        .prop_map(|(talker, t, valid, ll, knots, course, date, mode)| {
            NmeaSentence::Rmc(Rmc {
                talker,
                utc_time_ms: t,
                valid,
                lat_deg: ll.map(|x| x.0),
                lon_deg: ll.map(|x| x.1),
                speed_mps: knots.map(|k| k * braver_io::nmea::KNOT_MPS),
                course_deg: course,
                date: date.map(|(day, month, year)| braver_io::nmea::NmeaDate { year, month, day }),
                mag_var_deg: None,
                mode,
            })
        });
    let vtg = (
        talker(),
        opt(fixed(35_999, 2)),
        opt(fixed(35_999, 2)),
        opt(fixed(99_999, 3)),
    )
        .prop_map(|(talker, ct, cm, knots)| {
            NmeaSentence::Vtg(Vtg {
                talker,
                course_true_deg: ct,
                course_mag_deg: cm,
                speed_mps: knots.map(|k| k * braver_io::nmea::KNOT_MPS),
                mode: Some(b'A'),
            })
        });
    let gsa = (
        talker(),
        1u8..=3,
        proptest::collection::vec(opt(1u16..=99), 12),
        opt(fixed(9999, 2)),
        opt(fixed(9999, 2)),
        opt(fixed(9999, 2)),
    )
        .prop_map(|(talker, nav_mode, ids, p, h, v)| {
            let mut sv_ids = [None; 12];
            sv_ids.copy_from_slice(&ids);
            NmeaSentence::Gsa(Gsa {
                talker,
                op_mode: Some(b'A'),
                nav_mode,
                sv_ids,
                pdop: p,
                hdop: h,
                vdop: v,
                system_id: None,
            })
        });
    prop_oneof![gga, rmc, vtg, gsa]
}

fn nmea_frame() -> impl Strategy<Value = Vec<u8>> {
    let known = nmea_sentence().prop_map(|s| s.to_bytes().expect("generated sentences fit"));
    // A sentence type this crate does not decode, with a valid checksum.
    let unknown = "[0-9,.]{0,30}".prop_map(|body| {
        let body = format!("GPGSV,{body}");
        let x = body.bytes().fold(0u8, |a, b| a ^ b);
        format!("${body}*{x:02X}\r\n").into_bytes()
    });
    prop_oneof![8 => known, 1 => unknown]
}

// ---------- corruption ----------

#[derive(Debug, Clone)]
enum Op {
    Flip(usize, u8),
    Delete(usize),
    Insert(usize, u8),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(p, m)| Op::Flip(p, m)),
        any::<usize>().prop_map(Op::Delete),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Op::Insert(p, b)),
    ]
}

/// A stream case: frames, an optional corruption per frame, garbage before each frame, and an
/// optional truncation point.
#[derive(Debug, Clone)]
struct Case {
    frames: Vec<Vec<u8>>,
    ops: Vec<Option<Op>>,
    garbage: Vec<Vec<u8>>,
    cut: Option<usize>,
}

fn case(frame: impl Strategy<Value = Vec<u8>>) -> impl Strategy<Value = Case> {
    proptest::collection::vec(
        (
            frame,
            proptest::option::weighted(0.3, op()),
            proptest::option::weighted(0.2, proptest::collection::vec(any::<u8>(), 1..8)),
        ),
        1..16,
    )
    .prop_flat_map(|items| {
        let frames: Vec<_> = items.iter().map(|i| i.0.clone()).collect();
        let ops: Vec<_> = items.iter().map(|i| i.1.clone()).collect();
        let garbage: Vec<_> = items
            .iter()
            .map(|i| i.2.clone().unwrap_or_default())
            .collect();
        (
            Just(frames),
            Just(ops),
            Just(garbage),
            proptest::option::weighted(0.3, any::<usize>()),
        )
    })
    .prop_map(|(frames, ops, garbage, cut)| Case {
        frames,
        ops,
        garbage,
        cut,
    })
}

impl Case {
    /// The corrupted stream and, per frame, whether it is still intact in it.
    fn build(&self) -> (Vec<u8>, Vec<bool>) {
        let mut out = Vec::new();
        let mut intact = Vec::new();
        // (start, len) of each untouched frame in `out`.
        let mut spans = Vec::new();
        for ((f, op), g) in self.frames.iter().zip(&self.ops).zip(&self.garbage) {
            out.extend_from_slice(g);
            let start = out.len();
            let mut f = f.clone();
            match op {
                None => {}
                Some(Op::Flip(p, m)) => {
                    let p = p % f.len();
                    f[p] ^= m;
                }
                Some(Op::Delete(p)) => {
                    f.remove(p % f.len());
                }
                Some(Op::Insert(p, b)) => f.insert(p % (f.len() + 1), *b),
            }
            out.extend_from_slice(&f);
            spans.push((start, f.len()));
            intact.push(op.is_none());
        }
        if let Some(c) = self.cut {
            let c = c % (out.len() + 1);
            out.truncate(c);
            for (i, (s, l)) in spans.iter().enumerate() {
                if s + l > c {
                    intact[i] = false;
                }
            }
        }
        (out, intact)
    }
}

/// The corruption property for one protocol.
fn check_corruption<P: Protocol, const N: usize>(
    mk: impl Fn() -> Framer<P, N>,
    c: &Case,
) -> Result<(), TestCaseError>
where
    P::Message: PartialEq + Clone + std::fmt::Debug,
{
    // Messages of each frame when parsed clean and alone (None for unknown types).
    let per_frame: Vec<Vec<P::Message>> = c.frames.iter().map(|f| parse_all(mk(), f).0).collect();
    let clean: Vec<P::Message> = per_frame.iter().flatten().cloned().collect();
    let (stream, intact) = c.build();
    let (got, counters) = parse_all(mk(), &stream);
    let must: Vec<P::Message> = per_frame
        .iter()
        .zip(&intact)
        .filter(|(_, ok)| **ok)
        .flat_map(|(m, _)| m.iter().cloned())
        .collect();
    prop_assert!(
        is_subsequence(&got, &clean),
        "a message that was not sent: {got:?}"
    );
    prop_assert!(is_subsequence(&must, &got), "an intact frame was lost");
    prop_assert_eq!(counters.messages as usize, got.len());
    prop_assert_eq!(
        counters.frame_bytes + counters.discarded_bytes,
        stream.len() as u64
    );
    // And chunking does not matter, even for a damaged stream.
    let bytewise: Vec<&[u8]> = stream.chunks(1).collect();
    let (got1, counters1) = parse_chunks(mk(), &bytewise);
    prop_assert_eq!(&got1, &got);
    prop_assert_eq!(counters1, counters);
    Ok(())
}

fn check_chunking<P: Protocol, const N: usize>(
    mk: impl Fn() -> Framer<P, N>,
    stream: &[u8],
    cuts: &[usize],
) -> Result<(), TestCaseError>
where
    P::Message: PartialEq + Clone + std::fmt::Debug,
{
    let whole = parse_all(mk(), stream);
    let chunked = parse_chunks(mk(), &split(stream, cuts));
    prop_assert_eq!(&chunked, &whole);
    Ok(())
}

fn clean_stream(frames: &[Vec<u8>]) -> Vec<u8> {
    frames.concat()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn ubx_clean_stream_decodes_every_frame(frames in proptest::collection::vec(ubx_frame(), 1..20)) {
        let stream = clean_stream(&frames);
        let (got, c) = parse_all(UbxParser::default(), &stream);
        prop_assert_eq!(c.discarded_bytes, 0);
        prop_assert_eq!(c.checksum_errors + c.bad_length + c.malformed, 0);
        prop_assert_eq!(got.len() as u64 + c.unknown_messages, frames.len() as u64);
        prop_assert_eq!(c.frame_bytes, stream.len() as u64);
        // Re-encoding every decoded message gives back the known frames' bytes exactly.
        let known: Vec<u8> = frames.iter().filter(|f| f[2] != 0x0A).flatten().copied().collect();
        let again: Vec<u8> = got.iter().flat_map(|m| m.to_bytes()).collect();
        prop_assert_eq!(again, known);
    }

    #[test]
    fn ubx_chunking_never_changes_output(
        frames in proptest::collection::vec(ubx_frame(), 1..12),
        noise in proptest::collection::vec(any::<u8>(), 0..64),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        let mut stream = noise.clone();
        for f in &frames { stream.extend_from_slice(f); stream.extend_from_slice(&noise[..noise.len() / 3]); }
        check_chunking(UbxParser::default, &stream, &cuts)?;
    }

    #[test]
    fn ubx_corruption(c in case(ubx_frame())) {
        check_corruption(UbxParser::default, &c)?;
    }

    #[test]
    fn chr6dm_clean_stream_roundtrips(frames in proptest::collection::vec(chr_frame(), 1..20)) {
        let stream = clean_stream(&frames);
        let (got, c) = parse_all(Chr6dmParser::default(), &stream);
        prop_assert_eq!(c.discarded_bytes, 0);
        prop_assert_eq!(got.len() as u64 + c.unknown_messages, frames.len() as u64);
        let known: Vec<u8> = frames.iter().filter(|f| f[3] != 0x40).flatten().copied().collect();
        let again: Vec<u8> = got.iter().flat_map(|m| m.to_bytes()).collect();
        prop_assert_eq!(again, known);
    }

    #[test]
    fn chr6dm_chunking_never_changes_output(
        frames in proptest::collection::vec(chr_frame(), 1..12),
        noise in proptest::collection::vec(any::<u8>(), 0..64),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        let mut stream = noise.clone();
        for f in &frames { stream.extend_from_slice(f); stream.extend_from_slice(&noise[..noise.len() / 2]); }
        check_chunking(Chr6dmParser::default, &stream, &cuts)?;
    }

    #[test]
    fn chr6dm_corruption(c in case(chr_frame())) {
        check_corruption(Chr6dmParser::default, &c)?;
    }

    #[test]
    fn nmea_encode_decode_roundtrip(s in nmea_sentence()) {
        let bytes = s.to_bytes().unwrap();
        prop_assert!(bytes.len() <= 82);
        let (got, c) = parse_all(NmeaParser::default(), &bytes);
        prop_assert_eq!(c.messages, 1, "{}", String::from_utf8_lossy(&bytes));
        let back = &got[0];
        // Equal to the encoder's precision: re-encoding gives the same bytes.
        prop_assert_eq!(back.to_bytes().unwrap(), bytes);
        prop_assert_eq!(back.name(), s.name());
    }

    #[test]
    fn nmea_chunking_never_changes_output(
        frames in proptest::collection::vec(nmea_frame(), 1..12),
        noise in proptest::collection::vec(any::<u8>(), 0..64),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        let mut stream = noise.clone();
        for f in &frames { stream.extend_from_slice(f); stream.extend_from_slice(&noise[..noise.len() / 2]); }
        check_chunking(NmeaParser::default, &stream, &cuts)?;
    }

    #[test]
    fn nmea_corruption(c in case(nmea_frame())) {
        check_corruption(NmeaParser::default, &c)?;
    }

    #[test]
    fn gps_port_interleaved_corruption(c in case(prop_oneof![ubx_frame(), nmea_frame()])) {
        check_corruption(GpsParser::default, &c)?;
    }

    /// Text-like noise (long printable runs, near-limit sentences, stray `$`, `*` and line
    /// ends) is where NMEA length limits bite; chunking must still not matter.
    #[test]
    fn nmea_chunking_on_text_noise(
        segments in proptest::collection::vec(prop_oneof![
            "[ -~]{0,20}".prop_map(String::into_bytes),
            // A sentence-like run near the 82-character limit, with a checksum that may be right.
            ("[A-Z0-9,.]{70,84}", "[0-9A-F]{2}").prop_map(|(body, ck)| format!("${body}*{ck}\r\n").into_bytes()),
            nmea_frame(),
        ], 1..12),
        cuts in proptest::collection::vec(any::<usize>(), 0..30),
    ) {
        let stream = segments.concat();
        check_chunking(NmeaParser::default, &stream, &cuts)?;
        check_chunking(GpsParser::default, &stream, &cuts)?;
        let bytewise: Vec<&[u8]> = stream.chunks(1).collect();
        prop_assert_eq!(parse_chunks(NmeaParser::default(), &bytewise), parse_all(NmeaParser::default(), &stream));
    }

    #[test]
    fn parsers_never_panic_on_noise(bytes in proptest::collection::vec(any::<u8>(), 0..2000), cuts in proptest::collection::vec(any::<usize>(), 0..10)) {
        let chunks = split(&bytes, &cuts);
        let (_, c) = parse_chunks(GpsParser::default(), &chunks);
        prop_assert_eq!(c.frame_bytes + c.discarded_bytes, bytes.len() as u64);
        let (_, c) = parse_chunks(Chr6dmParser::default(), &chunks);
        prop_assert_eq!(c.frame_bytes + c.discarded_bytes, bytes.len() as u64);
    }
}

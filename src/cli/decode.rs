//! `braver decode`: decode a captured serial dump, a pipe or a live serial port, one line per
//! message, then the error counters. The first tool to reach for when a sensor misbehaves. The
//! input is streamed a block at a time, so memory stays fixed however long it runs.

use std::io::{Read, Write};
use std::path::PathBuf;

use anyhow::Context;
use braver_io::Counters;
use braver_io::chr6dm::{self, Chr6dm, Chr6dmConfig, Chr6dmParser};
use braver_io::crsf::{CrsfMessage, CrsfParser};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::nmea::NmeaParser;
use braver_io::rc::RcProtocol;
use braver_io::sbus::{SbusFrame, SbusParser};
use braver_io::serial::{BytePort, SerialPort};
use braver_io::ubx::UbxParser;
use serde_json::Value;

/// Which wire protocol the dump holds.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// Guess: whichever of the GPS (UBX + NMEA), CHR-6dm, S.BUS and CRSF parsers decodes more
    /// messages.
    Auto,
    /// u-blox UBX only.
    Ubx,
    /// NMEA 0183 only.
    Nmea,
    /// CH Robotics CHR-6dm.
    Chr6dm,
    /// A u-blox port with UBX and NMEA interleaved.
    Gps,
    /// Futaba S.BUS from an RC receiver (a serial port opened at 100 000 baud 8E2).
    Sbus,
    /// CRSF (ExpressLRS, Crossfire) from an RC receiver (420 000 baud 8N1).
    Crsf,
}

impl Protocol {
    /// The RC receiver protocol, for S.BUS and CRSF.
    fn rc(self) -> Option<RcProtocol> {
        match self {
            Protocol::Sbus => Some(RcProtocol::Sbus),
            Protocol::Crsf => Some(RcProtocol::Crsf),
            _ => None,
        }
    }
}

/// Arguments of `braver decode`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The bytes: a capture (e.g. from `cat /dev/ttyUSB0 > dump.bin`), a pipe (`-` for stdin),
    /// any character device, or with `--baud` a serial port read live. Read a block at a time
    /// and printed as it decodes, in fixed memory however long the input.
    pub file: PathBuf,
    /// Open FILE as a serial port at this baud rate (8N1, raw) and decode it live until
    /// interrupted; with `--protocol sbus` or `crsf` the port takes the protocol's line
    /// settings, and the rate must be its own (100000 or 420000).
    #[arg(long)]
    pub baud: Option<u32>,
    /// Wire protocol of the dump.
    #[arg(long, value_enum, default_value_t = Protocol::Auto)]
    pub protocol: Protocol,
    /// One JSON object per line (messages, then a final `counters` line).
    #[arg(long)]
    pub json: bool,
    /// CHR-6dm accelerometer scale, mg per LSB (sources say 0.106812 or 0.15387).
    #[arg(long, default_value_t = chr6dm::ACCEL_SCALE_MG_A, allow_negative_numbers = true)]
    pub accel_scale_mg: f64,
}

/// One decoded message: protocol name, message name and its fields as a JSON object (in the
/// order the Rust type declares them, led by the `type` tag).
pub struct Decoded {
    /// `ubx`, `nmea`, `chr6dm`, `sbus` or `crsf`.
    pub protocol: &'static str,
    /// The message name, e.g. `NAV-PVT`.
    pub name: &'static str,
    /// The fields as a JSON object.
    pub fields: String,
}

fn fields<T: serde::Serialize>(m: &T) -> String {
    serde_json::to_string(m).unwrap_or_else(|_| "{}".into())
}

fn gps(m: &GpsMessage) -> Decoded {
    match m {
        GpsMessage::Ubx(u) => Decoded {
            protocol: "ubx",
            name: u.name(),
            fields: fields(u),
        },
        GpsMessage::Nmea(n) => Decoded {
            protocol: "nmea",
            name: n.name(),
            fields: fields(n),
        },
    }
}

/// Bytes read from the input at a time: the decoder's memory does not grow with the input.
pub const BLOCK: usize = 64 << 10;
/// Bytes `--protocol auto` decodes with both parsers before it keeps the one that decoded more.
pub const PROBE: u64 = 64 << 10;

/// One of the streaming parsers.
enum Parser {
    Gps(GpsParser),
    Ubx(UbxParser),
    Nmea(NmeaParser),
    Chr6dm(Chr6dmParser),
    Sbus(SbusParser),
    Crsf(CrsfParser),
}

fn sbus(m: &SbusFrame) -> Decoded {
    Decoded {
        protocol: "sbus",
        name: m.name(),
        fields: fields(m),
    }
}

fn crsf(m: &CrsfMessage) -> Decoded {
    Decoded {
        protocol: "crsf",
        name: m.name(),
        fields: fields(m),
    }
}

fn chr(m: &chr6dm::Chr6dmMessage) -> Decoded {
    Decoded {
        protocol: "chr6dm",
        name: m.name(),
        fields: fields(m),
    }
}

impl Parser {
    /// The parser of `protocol`; `Auto` has none of its own.
    fn new(protocol: Protocol, cfg: Chr6dmConfig) -> Option<Parser> {
        Some(match protocol {
            Protocol::Auto => return None,
            Protocol::Gps => Parser::Gps(GpsParser::default()),
            Protocol::Ubx => Parser::Ubx(UbxParser::default()),
            Protocol::Nmea => Parser::Nmea(NmeaParser::default()),
            Protocol::Chr6dm => Parser::Chr6dm(Chr6dmParser::new(Chr6dm { config: cfg })),
            Protocol::Sbus => Parser::Sbus(SbusParser::default()),
            Protocol::Crsf => Parser::Crsf(CrsfParser::default()),
        })
    }

    fn feed(&mut self, bytes: &[u8], out: &mut impl FnMut(Decoded)) {
        match self {
            Parser::Gps(p) => p.feed(bytes, |m| out(gps(&m))),
            Parser::Ubx(p) => p.feed(bytes, |m| out(gps(&GpsMessage::Ubx(m)))),
            Parser::Nmea(p) => p.feed(bytes, |m| out(gps(&GpsMessage::Nmea(m)))),
            Parser::Chr6dm(p) => p.feed(bytes, |m| out(chr(&m))),
            Parser::Sbus(p) => p.feed(bytes, |m| out(sbus(&m))),
            Parser::Crsf(p) => p.feed(bytes, |m| out(crsf(&m))),
        }
    }

    fn finish(&mut self, out: &mut impl FnMut(Decoded)) {
        match self {
            Parser::Gps(p) => p.finish(|m| out(gps(&m))),
            Parser::Ubx(p) => p.finish(|m| out(gps(&GpsMessage::Ubx(m)))),
            Parser::Nmea(p) => p.finish(|m| out(gps(&GpsMessage::Nmea(m)))),
            Parser::Chr6dm(p) => p.finish(|m| out(chr(&m))),
            Parser::Sbus(p) => p.finish(|m| out(sbus(&m))),
            Parser::Crsf(p) => p.finish(|m| out(crsf(&m))),
        }
    }

    fn counters(&self) -> Counters {
        match self {
            Parser::Gps(p) => *p.counters(),
            Parser::Ubx(p) => *p.counters(),
            Parser::Nmea(p) => *p.counters(),
            Parser::Chr6dm(p) => *p.counters(),
            Parser::Sbus(p) => *p.counters(),
            Parser::Crsf(p) => *p.counters(),
        }
    }
}

/// What a streamed decode saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// The protocol decoded (`Auto` resolved).
    pub protocol: Protocol,
    /// Bytes read.
    pub bytes: u64,
    /// The parser's counters.
    pub counters: Counters,
}

/// The protocols `--protocol auto` tries, the first winning a tie.
const CANDIDATES: [Protocol; 4] = [
    Protocol::Gps,
    Protocol::Chr6dm,
    Protocol::Sbus,
    Protocol::Crsf,
];

/// `--protocol auto` while it is still deciding: every candidate, and what each decoded.
struct Probe(Vec<(Parser, Protocol, Vec<Decoded>)>);

impl Probe {
    fn new(cfg: Chr6dmConfig) -> Self {
        Probe(
            CANDIDATES
                .iter()
                .map(|&p| (Parser::new(p, cfg).expect("a candidate"), p, Vec::new()))
                .collect(),
        )
    }

    fn feed(&mut self, data: &[u8]) {
        for (parser, _, decoded) in &mut self.0 {
            parser.feed(data, &mut |d| decoded.push(d));
        }
    }

    /// The candidate that decoded most (the first of [`CANDIDATES`] on a tie), with its
    /// messages so far.
    fn pick(self) -> (Parser, Protocol, Vec<Decoded>) {
        let mut best: Option<(Parser, Protocol, Vec<Decoded>)> = None;
        for c in self.0 {
            if best.as_ref().is_none_or(|b| c.2.len() > b.2.len()) {
                best = Some(c);
            }
        }
        best.expect("candidates")
    }
}

/// Decodes `input` as it arrives, a [`BLOCK`] at a time, handing each message to `emit` and
/// calling `flush` after every block that produced any; the input is never held whole, so a
/// pipe, a serial device or `/dev/zero` decodes in fixed memory for as long as it runs.
/// `Auto` decodes the first [`PROBE`] bytes with every parser of [`CANDIDATES`] and keeps the
/// one that decoded most. Stops at the end of the input or at the first error of `emit`/`flush`.
pub fn stream(
    mut input: impl Read,
    protocol: Protocol,
    cfg: Chr6dmConfig,
    mut emit: impl FnMut(&Decoded) -> std::io::Result<()>,
    mut flush: impl FnMut() -> std::io::Result<()>,
) -> std::io::Result<Summary> {
    let mut block = vec![0u8; BLOCK];
    let mut bytes = 0u64;
    let mut probe = match Parser::new(protocol, cfg) {
        Some(_) => None,
        None => Some(Probe::new(cfg)),
    };
    let mut chosen = Parser::new(protocol, cfg).map(|p| (p, protocol));
    let mut out: Vec<Decoded> = Vec::new();
    loop {
        let n = match input.read(&mut block) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        bytes += n as u64;
        let data = &block[..n];
        if let Some(p) = probe.as_mut() {
            p.feed(data);
            if bytes >= PROBE {
                let (parser, used, decoded) = probe.take().expect("probing").pick();
                out = decoded;
                chosen = Some((parser, used));
            }
        } else if let Some((parser, _)) = chosen.as_mut() {
            parser.feed(data, &mut |d| out.push(d));
        }
        if !out.is_empty() {
            for d in out.drain(..) {
                emit(&d)?;
            }
            flush()?;
        }
    }
    if let Some(p) = probe.take() {
        let (parser, used, decoded) = p.pick();
        out = decoded;
        chosen = Some((parser, used));
    }
    let (mut parser, used) = chosen.expect("a parser is chosen by the end");
    parser.finish(&mut |d| out.push(d));
    for d in out.drain(..) {
        emit(&d)?;
    }
    Ok(Summary {
        protocol: used,
        bytes,
        counters: parser.counters(),
    })
}

/// A serial port read as a blocking stream: waits for bytes, never reports an end.
struct SerialInput(SerialPort);

impl Read for SerialInput {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        loop {
            match self.0.poll_read(buf) {
                Ok(0) => std::thread::sleep(std::time::Duration::from_millis(5)),
                Ok(n) => return Ok(n),
                Err(e) => return Err(std::io::Error::other(e)),
            }
        }
    }
}

fn text_line(d: &Decoded) -> String {
    let mut s = format!("{:<6} {:<20}", d.protocol, d.name);
    let v: Value = serde_json::from_str(&d.fields).unwrap_or(Value::Null);
    if let Some(o) = v.as_object() {
        for (k, v) in o {
            if k != "type" && !v.is_null() {
                s.push_str(&format!(" {k}={v}"));
            }
        }
    }
    s
}

/// Writes one message as a text or JSON line.
fn write_message(w: &mut impl Write, d: &Decoded, json: bool) -> std::io::Result<()> {
    if json {
        // Protocol and message name first, then the fields in their declared order.
        let head = format!(r#"{{"protocol":"{}","message":"{}""#, d.protocol, d.name);
        match d.fields.strip_prefix('{').filter(|b| *b != "}") {
            Some(rest) => writeln!(w, "{head},{rest}"),
            None => writeln!(w, "{head}}}"),
        }
    } else {
        writeln!(w, "{}", text_line(d))
    }
}

/// Writes the closing counters line.
fn write_summary(w: &mut impl Write, s: &Summary, json: bool) -> anyhow::Result<()> {
    let protocol = format!("{:?}", s.protocol).to_lowercase();
    let c = &s.counters;
    if json {
        let counters = serde_json::to_string(c)?;
        writeln!(
            w,
            r#"{{"protocol":"{protocol}","bytes":{},"counters":{counters}}}"#,
            s.bytes
        )?;
    } else {
        writeln!(
            w,
            "-- {} bytes as {protocol}: {} messages, {} checksum errors, {} bad length, {} unknown, {} malformed, {} bytes discarded",
            s.bytes,
            c.messages,
            c.checksum_errors,
            c.bad_length,
            c.unknown_messages,
            c.malformed,
            c.discarded_bytes
        )?;
    }
    Ok(())
}

/// Runs `braver decode`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    // The same check as the Python module's, under the flag's name.
    let cfg = Chr6dmConfig::new(args.accel_scale_mg).context("--accel-scale-mg")?;
    let name = args.file.display();
    let input: Box<dyn Read> = match args.baud {
        Some(0) => anyhow::bail!("--baud must be at least 1, got 0"),
        Some(baud) => {
            let path = args
                .file
                .to_str()
                .with_context(|| format!("serial port path {name} is not UTF-8"))?;
            let port = match args.protocol.rc() {
                Some(rc) if baud != rc.baud() => anyhow::bail!(
                    "--baud must be {} for --protocol {}, got {baud}",
                    rc.baud(),
                    rc.name()
                ),
                Some(rc) => SerialPort::open_rc(path, rc)?,
                None => SerialPort::open(path, baud)?,
            };
            Box::new(SerialInput(port))
        }
        None if args.file.as_os_str() == "-" => Box::new(std::io::stdin().lock()),
        None => {
            Box::new(std::fs::File::open(&args.file).with_context(|| format!("reading {name}"))?)
        }
    };
    let stdout = std::io::stdout();
    let w = std::cell::RefCell::new(std::io::BufWriter::new(stdout.lock()));
    let result = stream(
        input,
        args.protocol,
        cfg,
        |d| write_message(&mut *w.borrow_mut(), d, args.json),
        || w.borrow_mut().flush(),
    );
    let mut w = w.into_inner();
    let summary = match result {
        Ok(s) => s,
        // The reader of our output went away (`| head`): nothing left to do.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => {
            // Whether the input or stdout failed, say which file.
            return Err(anyhow::Error::new(e).context(format!("decoding {name}")));
        }
    };
    write_summary(&mut w, &summary, args.json)?;
    match w.flush() {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_io::chr6dm::Chr6dmMessage;
    use braver_io::ubx::UbxMessage;

    /// Streams `bytes` and collects every message.
    fn decode(bytes: &[u8], protocol: Protocol, cfg: Chr6dmConfig) -> (Vec<Decoded>, Summary) {
        let mut out = Vec::new();
        let s = stream(
            bytes,
            protocol,
            cfg,
            |d| {
                out.push(Decoded {
                    fields: d.fields.clone(),
                    ..*d
                });
                Ok(())
            },
            || Ok(()),
        )
        .unwrap();
        (out, s)
    }

    #[test]
    fn auto_picks_the_protocol_that_decodes() {
        let cfg = Chr6dmConfig::default();
        let chr: Vec<u8> = (0..4u8)
            .flat_map(|i| Chr6dmMessage::CommandComplete { pt: 0x80 + i }.to_bytes())
            .collect();
        let (m, s) = decode(&chr, Protocol::Auto, cfg);
        assert_eq!(
            (m.len(), s.counters.messages, s.protocol),
            (4, 4, Protocol::Chr6dm)
        );
        assert_eq!(m[0].name, "COMMAND_COMPLETE");
        let ubx = UbxMessage::AckAck { class: 6, id: 1 }.to_bytes();
        let (m, s) = decode(&ubx, Protocol::Auto, cfg);
        assert_eq!((m.len(), s.protocol), (1, Protocol::Gps));
        assert_eq!(m[0].fields, r#"{"type":"AckAck","class":6,"id":1}"#);
        assert!(text_line(&m[0]).contains("ACK-ACK"));
    }

    #[test]
    fn rc_receivers_decode_by_name_and_by_guess() {
        use braver_io::crsf::{CrsfLinkStatistics, CrsfMessage};
        use braver_io::sbus::SbusFrame;
        let cfg = Chr6dmConfig::default();
        // Ten S.BUS frames, channel 1 at full travel (1811), the last in failsafe.
        let mut frame = SbusFrame::default();
        frame.channels[0] = 1811;
        let mut sbus: Vec<u8> = (0..9).flat_map(|_| frame.to_bytes()).collect();
        frame.failsafe = true;
        sbus.extend(frame.to_bytes());
        for protocol in [Protocol::Sbus, Protocol::Auto] {
            let (m, s) = decode(&sbus, protocol, cfg);
            assert_eq!((m.len(), s.protocol), (10, Protocol::Sbus), "{protocol:?}");
            assert_eq!((m[0].protocol, m[0].name), ("sbus", "FRAME"));
            assert!(
                m[0].fields
                    .starts_with(r#"{"type":"SbusFrame","channels":[1811,992,"#)
            );
            assert!(
                m[9].fields
                    .ends_with(r#""frame_lost":false,"failsafe":true}"#)
            );
            assert!(text_line(&m[9]).contains("failsafe=true"));
        }
        // CRSF: channels and link statistics interleaved, as a receiver sends them.
        let ls = CrsfMessage::LinkStatistics(CrsfLinkStatistics {
            uplink_link_quality_pct: 0,
            ..Default::default()
        });
        let crsf: Vec<u8> = (0..5)
            .flat_map(|_| {
                let mut v = CrsfMessage::RcChannels([992; 16]).to_vec();
                v.extend(ls.to_vec());
                v
            })
            .collect();
        for protocol in [Protocol::Crsf, Protocol::Auto] {
            let (m, s) = decode(&crsf, protocol, cfg);
            assert_eq!((m.len(), s.protocol), (10, Protocol::Crsf), "{protocol:?}");
            assert_eq!(s.counters.checksum_errors, 0);
            assert_eq!((m[0].protocol, m[0].name), ("crsf", "RC_CHANNELS_PACKED"));
            assert_eq!(m[1].name, "LINK_STATISTICS");
            assert!(m[1].fields.contains(r#""uplink_link_quality_pct":0"#));
        }
    }

    /// An endless input: one ACK-ACK (its id counting up) then `gap` zero bytes, forever. It
    /// records how much has been read and the largest read asked for.
    struct Endless {
        gap: usize,
        pos: u64,
        largest_read: usize,
    }

    impl Endless {
        const FRAME: usize = 10;
        fn period(&self) -> u64 {
            (Self::FRAME + self.gap) as u64
        }
    }

    impl Read for Endless {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            self.largest_read = self.largest_read.max(buf.len());
            let mut filled = 0;
            while filled < buf.len() {
                let k = self.pos / self.period();
                let at = (self.pos % self.period()) as usize;
                let n = if at < Self::FRAME {
                    let id = k as u8;
                    let frame = UbxMessage::AckAck { class: 6, id }.to_bytes();
                    let n = (Self::FRAME - at).min(buf.len() - filled);
                    buf[filled..filled + n].copy_from_slice(&frame[at..at + n]);
                    n
                } else {
                    let n = (self.period() as usize - at).min(buf.len() - filled);
                    buf[filled..filled + n].fill(0);
                    n
                };
                filled += n;
                self.pos += n as u64;
            }
            Ok(filled)
        }
    }

    #[test]
    fn an_endless_stream_prints_as_it_reads_in_fixed_blocks() {
        // 600 messages spread over 600 * 160 KiB = 94 MiB: the old whole-file read held it all
        // (and, the input being endless, never printed a line). The count of messages bounds
        // the test, not a clock.
        const MESSAGES: u64 = 600;
        let mut input = Endless {
            gap: 160 << 10,
            pos: 0,
            largest_read: 0,
        };
        let period = input.period();
        let mut seen = 0u64;
        let mut read_at_print = Vec::new();
        let input_ref = std::cell::RefCell::new(&mut input);
        let err = stream(
            ReadRef(&input_ref),
            Protocol::Ubx,
            Chr6dmConfig::default(),
            |d| {
                assert_eq!(
                    d.fields,
                    format!(r#"{{"type":"AckAck","class":6,"id":{}}}"#, seen as u8)
                );
                read_at_print.push(input_ref.borrow().pos);
                seen += 1;
                if seen == MESSAGES {
                    // As a closed stdout would: the only way an endless input ends.
                    return Err(std::io::Error::from(std::io::ErrorKind::BrokenPipe));
                }
                Ok(())
            },
            || Ok(()),
        )
        .unwrap_err();
        assert_eq!(err.kind(), std::io::ErrorKind::BrokenPipe);
        assert_eq!(seen, MESSAGES);
        assert_eq!(input.largest_read, BLOCK);
        // Message k is printed within one block of the read that completed it.
        for (k, at) in read_at_print.iter().enumerate() {
            let end_of_frame = k as u64 * period + Endless::FRAME as u64;
            assert!(
                *at >= end_of_frame && *at < end_of_frame + BLOCK as u64,
                "message {k} printed with {at} bytes read"
            );
        }
        assert!(input.pos > 90 << 20);
    }

    /// Reads through a shared `Endless`, so the test can watch its position while streaming.
    struct ReadRef<'a, 'b>(&'a std::cell::RefCell<&'b mut Endless>);

    impl Read for ReadRef<'_, '_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            self.0.borrow_mut().read(buf)
        }
    }

    #[test]
    fn dev_zero_streams_in_blocks() {
        // 16 MiB of /dev/zero, bounded by a byte count: every byte discarded, none held.
        let zero = std::fs::File::open("/dev/zero").unwrap();
        let n = 16u64 << 20;
        let mut blocks = 0u64;
        let s = stream(
            zero.take(n),
            Protocol::Auto,
            Chr6dmConfig::default(),
            |_| panic!("zeros decoded to a message"),
            || {
                blocks += 1;
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(blocks, 0, "nothing to print, nothing flushed");
        assert_eq!(s.bytes, n);
        assert_eq!(s.protocol, Protocol::Gps);
        assert_eq!(s.counters.discarded_bytes, n);
        assert_eq!(s.counters.messages, 0);
    }

    #[test]
    fn auto_decides_on_the_probe_and_keeps_what_it_decoded() {
        // A CHR-6dm stream longer than the probe: every message comes out once, in order.
        let cfg = Chr6dmConfig::default();
        let frame = Chr6dmMessage::CommandComplete { pt: 0x80 }.to_bytes();
        let count = (3 * PROBE as usize) / frame.len();
        let bytes: Vec<u8> = (0..count).flat_map(|_| frame.clone()).collect();
        let (m, s) = decode(&bytes, Protocol::Auto, cfg);
        assert_eq!(s.protocol, Protocol::Chr6dm);
        assert_eq!((m.len(), s.counters.messages), (count, count as u64));
        assert_eq!(s.bytes, bytes.len() as u64);
        assert_eq!(s.counters.discarded_bytes, 0);
    }
}

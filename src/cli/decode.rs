//! `braver decode`: decode a captured serial dump, one line per message, then the error
//! counters. The first tool to reach for when a sensor misbehaves.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use braver_io::Counters;
use braver_io::chr6dm::{self, Chr6dm, Chr6dmConfig, Chr6dmParser};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::nmea::NmeaParser;
use braver_io::ubx::UbxParser;
use serde_json::Value;

/// Which wire protocol the dump holds.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// Guess: whichever of the GPS (UBX + NMEA) and CHR-6dm parsers decodes more messages.
    Auto,
    /// u-blox UBX only.
    Ubx,
    /// NMEA 0183 only.
    Nmea,
    /// CH Robotics CHR-6dm.
    Chr6dm,
    /// A u-blox port with UBX and NMEA interleaved.
    Gps,
}

/// Arguments of `braver decode`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The captured bytes (e.g. from `cat /dev/ttyUSB0 > dump.bin`).
    pub file: PathBuf,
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
struct Decoded {
    protocol: &'static str,
    name: &'static str,
    fields: String,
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

/// Decodes `bytes` with the chosen protocol (resolving `Auto`), returning the messages, the
/// counters and the protocol used.
fn decode(
    bytes: &[u8],
    protocol: Protocol,
    cfg: Chr6dmConfig,
) -> (Vec<Decoded>, Counters, Protocol) {
    let mut out = Vec::new();
    match protocol {
        Protocol::Auto => {
            let (g, gc, _) = decode(bytes, Protocol::Gps, cfg);
            let (c, cc, _) = decode(bytes, Protocol::Chr6dm, cfg);
            if c.len() > g.len() {
                (c, cc, Protocol::Chr6dm)
            } else {
                (g, gc, Protocol::Gps)
            }
        }
        Protocol::Gps => {
            let mut p = GpsParser::default();
            p.feed(bytes, |m| out.push(gps(&m)));
            p.finish(|m| out.push(gps(&m)));
            (out, *p.counters(), protocol)
        }
        Protocol::Ubx => {
            let mut p = UbxParser::default();
            let mut push = |m: braver_io::ubx::UbxMessage| out.push(gps(&GpsMessage::Ubx(m)));
            p.feed(bytes, &mut push);
            p.finish(&mut push);
            (out, *p.counters(), protocol)
        }
        Protocol::Nmea => {
            let mut p = NmeaParser::default();
            let mut push = |m| out.push(gps(&GpsMessage::Nmea(m)));
            p.feed(bytes, &mut push);
            p.finish(&mut push);
            (out, *p.counters(), protocol)
        }
        Protocol::Chr6dm => {
            let mut p = Chr6dmParser::new(Chr6dm { config: cfg });
            let mut push = |m: chr6dm::Chr6dmMessage| {
                out.push(Decoded {
                    protocol: "chr6dm",
                    name: m.name(),
                    fields: fields(&m),
                })
            };
            p.feed(bytes, &mut push);
            p.finish(&mut push);
            (out, *p.counters(), protocol)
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

/// Runs `braver decode`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    if !(args.accel_scale_mg.is_finite() && args.accel_scale_mg > 0.0) {
        anyhow::bail!(
            "--accel-scale-mg must be a positive number, got {}",
            args.accel_scale_mg
        );
    }
    let bytes =
        std::fs::read(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let cfg = Chr6dmConfig {
        accel_scale_mg: args.accel_scale_mg,
    };
    let (messages, counters, used) = decode(&bytes, args.protocol, cfg);
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    for d in &messages {
        if args.json {
            // Protocol and message name first, then the fields in their declared order.
            let head = format!(r#"{{"protocol":"{}","message":"{}""#, d.protocol, d.name);
            match d.fields.strip_prefix('{').filter(|b| *b != "}") {
                Some(rest) => writeln!(w, "{head},{rest}")?,
                None => writeln!(w, "{head}}}")?,
            }
        } else {
            writeln!(w, "{}", text_line(d))?;
        }
    }
    let protocol = format!("{used:?}").to_lowercase();
    if args.json {
        let counters = serde_json::to_string(&counters)?;
        writeln!(
            w,
            r#"{{"protocol":"{protocol}","bytes":{},"counters":{counters}}}"#,
            bytes.len()
        )?;
    } else {
        writeln!(
            w,
            "-- {} bytes as {protocol}: {} messages, {} checksum errors, {} bad length, {} unknown, {} malformed, {} bytes discarded",
            bytes.len(),
            counters.messages,
            counters.checksum_errors,
            counters.bad_length,
            counters.unknown_messages,
            counters.malformed,
            counters.discarded_bytes
        )?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_io::chr6dm::Chr6dmMessage;
    use braver_io::ubx::UbxMessage;

    #[test]
    fn auto_picks_the_protocol_that_decodes() {
        let cfg = Chr6dmConfig::default();
        let chr: Vec<u8> = (0..4u8)
            .flat_map(|i| Chr6dmMessage::CommandComplete { pt: 0x80 + i }.to_bytes())
            .collect();
        let (m, c, p) = decode(&chr, Protocol::Auto, cfg);
        assert_eq!((m.len(), c.messages, p), (4, 4, Protocol::Chr6dm));
        assert_eq!(m[0].name, "COMMAND_COMPLETE");
        let ubx = UbxMessage::AckAck { class: 6, id: 1 }.to_bytes();
        let (m, _, p) = decode(&ubx, Protocol::Auto, cfg);
        assert_eq!((m.len(), p), (1, Protocol::Gps));
        assert_eq!(m[0].fields, r#"{"type":"AckAck","class":6,"id":1}"#);
        assert!(text_line(&m[0]).contains("ACK-ACK"));
    }
}

//! The records of an MCAP log the reader needs to hand out messages (schemas, channels,
//! messages; MCAP specification, "Records"), decoded from a body in memory with every length
//! checked against the bytes present, and the metadata they build up.

use std::collections::HashMap;
use std::io::{self, Read};
use std::sync::Arc;

use super::read_stop::{ReadLimits, ReadStop};

pub(super) const OP_FOOTER: u8 = 0x02;
pub(super) const OP_SCHEMA: u8 = 0x03;
pub(super) const OP_CHANNEL: u8 = 0x04;
pub(super) const OP_MESSAGE: u8 = 0x05;
pub(super) const OP_CHUNK: u8 = 0x06;
pub(super) const OP_METADATA: u8 = 0x0C;

/// Bytes charged per schema or channel kept, on top of its name.
const METADATA_ENTRY_BYTES: u64 = 64;

/// One message read back from a log.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedMessage {
    /// Channel topic.
    pub topic: String,
    /// Schema name, e.g. `foxglove.LocationFix`.
    pub schema: String,
    /// Log time, ns from the flight's start: the file's log time less the log's wall-clock
    /// origin, if it has one ([`super::TIME_METADATA`]).
    pub log_time_ns: u64,
    /// The JSON message.
    pub data: Vec<u8>,
}

/// A bounds-checked little-endian reader over one record body in memory.
pub(super) struct Rd<'a>(pub(super) &'a [u8]);

impl<'a> Rd<'a> {
    pub(super) fn take(&mut self, n: u64) -> Option<&'a [u8]> {
        let n = usize::try_from(n).ok()?;
        if n > self.0.len() {
            return None;
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(head)
    }
    pub(super) fn u16(&mut self) -> Option<u16> {
        self.take(2).map(|b| u16::from_le_bytes([b[0], b[1]]))
    }
    pub(super) fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    pub(super) fn u64(&mut self) -> Option<u64> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Some(u64::from_le_bytes(a))
    }
    pub(super) fn string(&mut self) -> Option<&'a str> {
        let n = self.u32()?;
        core::str::from_utf8(self.take(n as u64)?).ok()
    }
}

/// A channel: its topic and schema id.
#[derive(Debug, Clone)]
pub(super) struct Channel {
    topic: Arc<str>,
    schema: u16,
}

/// One change to the metadata, kept to undo a chunk that turns out damaged.
pub(super) enum Undo {
    Schema(u16, Option<Arc<str>>),
    Channel(u16, Option<Channel>),
}

/// Schemas and channels seen so far, with their size charged against the limit.
#[derive(Default)]
pub(super) struct Meta {
    schemas: HashMap<u16, Arc<str>>,
    channels: HashMap<u16, Channel>,
    bytes: u64,
    /// The log's wall-clock origin, subtracted from each message's log time.
    pub(super) origin_ns: Option<u64>,
}

impl Meta {
    /// Undoes the changes in `undo`, last first (a damaged chunk's schemas and channels).
    pub(super) fn undo(&mut self, undo: Vec<Undo>) {
        for u in undo.into_iter().rev() {
            match u {
                Undo::Schema(id, Some(s)) => {
                    self.schemas.insert(id, s);
                }
                Undo::Schema(id, None) => {
                    self.schemas.remove(&id);
                }
                Undo::Channel(id, Some(c)) => {
                    self.channels.insert(id, c);
                }
                Undo::Channel(id, None) => {
                    self.channels.remove(&id);
                }
            }
        }
    }

    fn charge(&mut self, add: u64, remove: u64, limit: u64) -> bool {
        let bytes = self.bytes.saturating_sub(remove).saturating_add(add);
        if bytes > limit {
            return false;
        }
        self.bytes = bytes;
        true
    }
}

/// What a record body held.
pub(super) enum Applied {
    Nothing,
    Message(LoggedMessage),
}

/// Where a record's fields sit, for error messages.
#[derive(Clone, Copy)]
pub(super) struct At {
    /// File offset of the top-level record (the chunk, for a record inside one).
    pub(super) offset: u64,
    /// Offset inside the chunk's records, for a record inside one.
    pub(super) inner: Option<usize>,
}

impl At {
    pub(super) fn malformed(self, op: u8, what: &str) -> ReadStop {
        let reason = match self.inner {
            Some(i) => format!("{what} (at byte {i} of its chunk's records)"),
            None => what.to_string(),
        };
        ReadStop::Malformed {
            op,
            offset: self.offset,
            reason,
        }
    }
}

/// Applies one schema, channel, message or metadata record (of metadata only the time
/// origin); other records are not needed to read messages (indexes, statistics, data end,
/// attachments).
pub(super) fn apply(
    op: u8,
    body: &[u8],
    at: At,
    meta: &mut Meta,
    limits: &ReadLimits,
    undo: Option<&mut Vec<Undo>>,
) -> Result<Applied, ReadStop> {
    let mut b = Rd(body);
    let bad = |what: &str| at.malformed(op, what);
    let too_much = || ReadStop::MetadataTooLarge {
        offset: at.offset,
        limit: limits.max_metadata_bytes,
    };
    match op {
        OP_SCHEMA => {
            let id = b.u16().ok_or_else(|| bad("schema id"))?;
            let name = b.string().ok_or_else(|| bad("schema name"))?;
            let old = meta
                .schemas
                .get(&id)
                .map(|s| s.len() as u64 + METADATA_ENTRY_BYTES);
            let add = name.len() as u64 + METADATA_ENTRY_BYTES;
            if !meta.charge(add, old.unwrap_or(0), limits.max_metadata_bytes) {
                return Err(too_much());
            }
            let prev = meta.schemas.insert(id, Arc::from(name));
            if let Some(u) = undo {
                u.push(Undo::Schema(id, prev));
            }
            Ok(Applied::Nothing)
        }
        OP_CHANNEL => {
            let id = b.u16().ok_or_else(|| bad("channel id"))?;
            let schema = b.u16().ok_or_else(|| bad("channel schema id"))?;
            let topic = b.string().ok_or_else(|| bad("channel topic"))?;
            let old = meta
                .channels
                .get(&id)
                .map(|c| c.topic.len() as u64 + METADATA_ENTRY_BYTES);
            let add = topic.len() as u64 + METADATA_ENTRY_BYTES;
            if !meta.charge(add, old.unwrap_or(0), limits.max_metadata_bytes) {
                return Err(too_much());
            }
            let channel = Channel {
                topic: Arc::from(topic),
                schema,
            };
            let prev = meta.channels.insert(id, channel);
            if let Some(u) = undo {
                u.push(Undo::Channel(id, prev));
            }
            Ok(Applied::Nothing)
        }
        OP_MESSAGE => {
            let channel = b.u16().ok_or_else(|| bad("message channel id"))?;
            let _sequence = b.u32().ok_or_else(|| bad("message sequence"))?;
            let log_time_ns = b.u64().ok_or_else(|| bad("message log time"))?;
            let log_time_ns = log_time_ns
                .checked_sub(meta.origin_ns.unwrap_or(0))
                .ok_or_else(|| bad("message log time before the log's time origin"))?;
            let _publish = b.u64().ok_or_else(|| bad("message publish time"))?;
            let ch = meta
                .channels
                .get(&channel)
                .ok_or_else(|| bad(&format!("message on unknown channel {channel}")))?;
            Ok(Applied::Message(LoggedMessage {
                topic: ch.topic.to_string(),
                schema: meta
                    .schemas
                    .get(&ch.schema)
                    .map(|s| s.to_string())
                    .unwrap_or_default(),
                log_time_ns,
                data: b.0.to_vec(),
            }))
        }
        OP_METADATA => {
            let name = b.string().ok_or_else(|| bad("metadata name"))?;
            if name != super::TIME_METADATA {
                return Ok(Applied::Nothing);
            }
            let map_len = b.u32().ok_or_else(|| bad("metadata map length"))?;
            let mut map = Rd(b.take(map_len as u64).ok_or_else(|| bad("metadata map"))?);
            while !map.0.is_empty() {
                let key = map.string().ok_or_else(|| bad("metadata key"))?;
                let value = map.string().ok_or_else(|| bad("metadata value"))?;
                if key == super::TIME_ORIGIN_KEY {
                    let origin = value
                        .parse()
                        .map_err(|_| bad(&format!("time origin {value:?} is not a u64")))?;
                    meta.origin_ns = Some(origin);
                }
            }
            Ok(Applied::Nothing)
        }
        _ => Ok(Applied::Nothing),
    }
}

/// Reads into `buf` until it is full or the input ends; returns the bytes read.
pub(super) fn read_full(input: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match input.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

//! The reading side: a streaming, bounds-checked MCAP reader of our own (the mcap crate's
//! reader panics on damaged files and holds whole files in memory).
//!
//! [`LogReader`] reads from any [`Read`] one top-level record at a time. A chunk is read,
//! decompressed into at most [`ReadLimits::max_chunk_bytes`] and its CRC checked before any of
//! its messages is handed out, so a chunk counts whole or not at all; the next chunk is read
//! only when the consumer has taken every message of this one. Memory is therefore bounded by
//! one chunk (compressed and decompressed), the schemas and channels
//! ([`ReadLimits::max_metadata_bytes`]) and one top-level record
//! ([`ReadLimits::max_record_bytes`]), whatever the length of the log. Damage, a file cut
//! short or a limit passed ends the stream with the messages before it and a [`ReadStop`]
//! saying why; nothing panics.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{self, BufReader, Read};
use std::path::Path;

use super::LogError;
pub use super::read_records::LoggedMessage;
use super::read_records::{
    Applied, At, Meta, OP_CHANNEL, OP_CHUNK, OP_FOOTER, OP_MESSAGE, OP_METADATA, OP_SCHEMA, Rd,
    Undo, apply, read_full,
};
pub use super::read_stop::{MAX_CHUNK_BYTES, ReadLimits, ReadStop};

/// Longest compression name in a chunk header.
const MAX_COMPRESSION_NAME: u32 = 32;

/// How a streamed read ended.
#[derive(Debug)]
pub struct LogEnd {
    /// Whether the file ended properly (footer and end magic).
    pub complete: bool,
    /// Why reading stopped early, for a truncated or damaged file or a limit passed.
    pub stopped_by: Option<ReadStop>,
    /// Messages handed out.
    pub messages: u64,
    /// Chunks read whole.
    pub chunks: u64,
}

/// The result of reading a whole (possibly truncated) log into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct LogContents {
    /// Every message of every complete chunk, in file order.
    pub messages: Vec<LoggedMessage>,
    /// Whether the file ended properly (footer and end magic).
    pub complete: bool,
    /// Why reading stopped early, for a truncated or damaged file.
    pub stopped_by: Option<String>,
    /// The wall-clock time of the flight's time 0, ns since the Unix epoch, if the log holds it.
    pub log_time_origin_unix_ns: Option<u64>,
}

/// A streaming MCAP log reader over any [`Read`]: one chunk in memory at a time.
///
/// Iterate over it for the messages, in file order; when the iterator ends, [`LogReader::end`]
/// says whether the file was complete and, if not, why reading stopped. [`LogReader::visit`]
/// does both in one call and lets the visitor stop the read with its own error.
///
/// ```
/// use braver_io::mcap_log::{LogConfig, LogReader, LogRecord, Logger, LoopTiming};
///
/// let path = std::env::temp_dir().join(format!("braver-doc-{}.mcap", std::process::id()));
/// let mut logger = Logger::create(&path, LogConfig { chunk_max_messages: 10, ..LogConfig::default() })?;
/// for cycle in 0..25 {
///     let t_ns = cycle * 10_000_000;
///     logger.log(LogRecord::Timing(LoopTiming { t_ns, cycle, period_ns: 10_000_000, compute_ns: 1, lateness_ns: 0, overrun: false, missed_periods: 0 }));
/// }
/// logger.finish()?;
///
/// // A consumer such as replay: one message at a time, never the whole log.
/// let reader = LogReader::open(&path)?;
/// let mut last_t = 0;
/// let end = reader.visit(|m| {
///     assert_eq!(m.topic, "/timing");
///     last_t = m.log_time_ns;
///     Ok::<(), std::convert::Infallible>(())
/// });
/// let Ok(end) = end;
/// assert!(end.complete && end.stopped_by.is_none());
/// assert_eq!((end.messages, end.chunks, last_t), (25, 3, 240_000_000));
///
/// // The same as an iterator, ending with how the read ended.
/// let mut reader = LogReader::open(&path)?;
/// assert_eq!(reader.by_ref().filter(|m| m.log_time_ns >= 100_000_000).count(), 15);
/// assert!(reader.end().is_some_and(|e| e.complete));
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), braver_io::mcap_log::LogError>(())
/// ```
pub struct LogReader<R> {
    input: R,
    limits: ReadLimits,
    /// File offset of the next unread byte.
    offset: u64,
    meta: Meta,
    /// The current chunk's compressed records (or a top-level record's body).
    compressed: Vec<u8>,
    /// The current chunk's decompressed records.
    content: Vec<u8>,
    /// The current chunk's messages not yet handed out.
    pending: VecDeque<LoggedMessage>,
    end: Option<LogEnd>,
    messages: u64,
    chunks: u64,
}

impl<R> std::fmt::Debug for LogReader<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogReader")
            .field("offset", &self.offset)
            .field("limits", &self.limits)
            .field("messages", &self.messages)
            .field("chunks", &self.chunks)
            .finish_non_exhaustive()
    }
}

impl LogReader<BufReader<File>> {
    /// Opens a log file with the default [`ReadLimits`].
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LogError> {
        Self::new(BufReader::with_capacity(64 << 10, File::open(path)?))
    }
}

/// The three ways one top-level record can leave the stream.
enum Step {
    More,
    Footer,
    Eof,
}

impl<R: Read> LogReader<R> {
    /// Starts reading `input` with the default [`ReadLimits`]. Fails if `input` does not
    /// start with the MCAP magic.
    pub fn new(input: R) -> Result<Self, LogError> {
        Self::with_limits(input, ReadLimits::default())
    }

    /// Starts reading `input` with `limits`. Fails if `input` does not start with the MCAP
    /// magic.
    pub fn with_limits(mut input: R, limits: ReadLimits) -> Result<Self, LogError> {
        let mut magic = [0u8; 8];
        let n = read_full(&mut input, &mut magic)?;
        if n < magic.len() || magic[..] != *mcap::MAGIC {
            return Err(LogError::Mcap(mcap::McapError::BadMagic));
        }
        Ok(LogReader {
            input,
            limits,
            offset: magic.len() as u64,
            meta: Meta::default(),
            compressed: Vec::new(),
            content: Vec::new(),
            pending: VecDeque::new(),
            end: None,
            messages: 0,
            chunks: 0,
        })
    }

    /// The next message, or `None` at the end of the log or where reading stopped.
    pub fn next_message(&mut self) -> Option<LoggedMessage> {
        loop {
            if let Some(m) = self.pending.pop_front() {
                self.messages += 1;
                return Some(m);
            }
            if self.end.is_some() {
                return None;
            }
            let (complete, stopped_by) = match self.step() {
                Ok(Step::More) => continue,
                Ok(Step::Footer) => match self.end_magic() {
                    Ok(true) => match self.trailing() {
                        Ok(None) => (true, None),
                        Ok(Some(stop)) => (false, Some(stop)),
                        Err(e) => (false, Some(ReadStop::Io(e))),
                    },
                    Ok(false) => (false, Some(ReadStop::NoEndMagic)),
                    Err(e) => (false, Some(ReadStop::Io(e))),
                },
                Ok(Step::Eof) => (false, Some(ReadStop::NoFooter)),
                Err(stop) => (false, Some(stop)),
            };
            // Free the chunk buffers: nothing more is read.
            self.compressed = Vec::new();
            self.content = Vec::new();
            self.end = Some(LogEnd {
                complete,
                stopped_by,
                messages: self.messages,
                chunks: self.chunks,
            });
        }
    }

    /// Messages handed out so far.
    pub fn messages_read(&self) -> u64 {
        self.messages
    }

    /// The wall-clock time of the flight's time 0, ns since the Unix epoch, once read (the
    /// writer puts it before the first message), if the log holds it.
    pub fn log_time_origin_unix_ns(&self) -> Option<u64> {
        self.meta.origin_ns
    }

    /// How the read ended, once the messages have run out (`None` before).
    pub fn end(&self) -> Option<&LogEnd> {
        self.end.as_ref()
    }

    /// Hands every message to `visit`, in file order, and returns how the read ended; the
    /// first error `visit` returns stops the read and is returned.
    pub fn visit<E>(
        mut self,
        mut visit: impl FnMut(LoggedMessage) -> Result<(), E>,
    ) -> Result<LogEnd, E> {
        while let Some(m) = self.next_message() {
            visit(m)?;
        }
        Ok(self.end.take().expect("set when the messages run out"))
    }

    /// Reads the rest into memory.
    fn collect_contents(mut self) -> LogContents {
        let messages: Vec<_> = self.by_ref().collect();
        let end = self.end.take().expect("set when the messages run out");
        LogContents {
            messages,
            complete: end.complete,
            stopped_by: end.stopped_by.map(|s| s.to_string()),
            log_time_origin_unix_ns: self.meta.origin_ns,
        }
    }

    /// Whether the next 8 bytes are the end magic.
    fn end_magic(&mut self) -> io::Result<bool> {
        let mut magic = [0u8; 8];
        let n = read_full(&mut self.input, &mut magic)?;
        self.offset += n as u64;
        Ok(n == magic.len() && magic[..] == *mcap::MAGIC)
    }

    /// After the end magic: nothing more, or what follows (at most its first 8 bytes are read).
    fn trailing(&mut self) -> io::Result<Option<ReadStop>> {
        let mut next = [0u8; 8];
        let n = read_full(&mut self.input, &mut next)?;
        Ok((n > 0).then(|| ReadStop::TrailingData {
            offset: self.offset,
            another_log: n == next.len() && next[..] == *mcap::MAGIC,
        }))
    }

    /// Reads exactly `buf.len()` bytes of a record body with `left` bytes unread.
    fn body_exact(
        &mut self,
        buf: &mut [u8],
        left: &mut u64,
        op: u8,
        at: u64,
        claimed: u64,
        what: &str,
    ) -> Result<(), ReadStop> {
        if (buf.len() as u64) > *left {
            return Err(At {
                offset: at,
                inner: None,
            }
            .malformed(op, &format!("{what} runs past the record")));
        }
        let n = read_full(&mut self.input, buf)?;
        self.offset += n as u64;
        *left -= n as u64;
        if n < buf.len() {
            return Err(ReadStop::CutShort {
                op,
                offset: at,
                claimed,
            });
        }
        Ok(())
    }

    /// Reads `n` bytes into `self.compressed` (growing it as bytes arrive, so a length
    /// claimed by a file cut short is never allocated).
    fn body_into_buffer(&mut self, n: u64, op: u8, at: u64, claimed: u64) -> Result<(), ReadStop> {
        self.compressed.clear();
        let got = (&mut self.input)
            .take(n)
            .read_to_end(&mut self.compressed)? as u64;
        self.offset += got;
        if got < n {
            return Err(ReadStop::CutShort {
                op,
                offset: at,
                claimed,
            });
        }
        Ok(())
    }

    /// Skips `n` bytes without keeping them.
    fn skip(&mut self, n: u64, op: u8, at: u64, claimed: u64) -> Result<(), ReadStop> {
        let got = io::copy(&mut (&mut self.input).take(n), &mut io::sink())?;
        self.offset += got;
        if got < n {
            return Err(ReadStop::CutShort {
                op,
                offset: at,
                claimed,
            });
        }
        Ok(())
    }

    /// Reads one top-level record.
    fn step(&mut self) -> Result<Step, ReadStop> {
        let at = self.offset;
        let mut header = [0u8; 9];
        let n = read_full(&mut self.input, &mut header)?;
        self.offset += n as u64;
        if n == 0 {
            return Ok(Step::Eof);
        }
        if n < header.len() {
            return Err(ReadStop::HeaderCut { offset: at });
        }
        let op = header[0];
        let mut len8 = [0u8; 8];
        len8.copy_from_slice(&header[1..]);
        let len = u64::from_le_bytes(len8);
        match op {
            OP_CHUNK => {
                self.chunk(at, len)?;
                Ok(Step::More)
            }
            OP_SCHEMA | OP_CHANNEL | OP_MESSAGE | OP_METADATA => {
                if len > self.limits.max_record_bytes {
                    return Err(ReadStop::RecordTooLarge {
                        op,
                        offset: at,
                        len,
                        limit: self.limits.max_record_bytes,
                    });
                }
                self.body_into_buffer(len, op, at, len)?;
                let body = std::mem::take(&mut self.compressed);
                let applied = apply(
                    op,
                    &body,
                    At {
                        offset: at,
                        inner: None,
                    },
                    &mut self.meta,
                    &self.limits,
                    None,
                );
                self.compressed = body;
                if let Applied::Message(m) = applied? {
                    self.pending.push_back(m);
                }
                Ok(Step::More)
            }
            OP_FOOTER => {
                self.skip(len, op, at, len)?;
                Ok(Step::Footer)
            }
            _ => {
                self.skip(len, op, at, len)?;
                Ok(Step::More)
            }
        }
    }

    /// Reads, checks and decodes one chunk record of body length `len` at `at`, queueing its
    /// messages; nothing of a damaged chunk is kept.
    fn chunk(&mut self, at: u64, len: u64) -> Result<(), ReadStop> {
        let op = OP_CHUNK;
        let mut left = len;
        let mut fixed = [0u8; 8 + 8 + 8 + 4 + 4];
        self.body_exact(&mut fixed, &mut left, op, at, len, "chunk header")?;
        let mut r = Rd(&fixed);
        let (_start, _end) = (r.u64(), r.u64());
        let size = r.u64().unwrap_or_default();
        let crc = r.u32().unwrap_or_default();
        let name_len = r.u32().unwrap_or_default();
        if name_len > MAX_COMPRESSION_NAME {
            return Err(At {
                offset: at,
                inner: None,
            }
            .malformed(op, &format!("compression name of {name_len} bytes")));
        }
        let mut name = [0u8; MAX_COMPRESSION_NAME as usize];
        let name = &mut name[..name_len as usize];
        self.body_exact(name, &mut left, op, at, len, "compression name")?;
        let zstd = match &name[..] {
            b"" => false,
            b"zstd" => true,
            other => {
                return Err(ReadStop::BadChunk {
                    offset: at,
                    reason: format!(
                        "unsupported compression {:?}",
                        String::from_utf8_lossy(other)
                    ),
                });
            }
        };
        // The limit, before a byte of the chunk's data is read or allocated.
        if size > self.limits.max_chunk_bytes {
            return Err(ReadStop::ChunkTooLarge {
                offset: at,
                size,
                limit: self.limits.max_chunk_bytes,
            });
        }
        let mut n8 = [0u8; 8];
        self.body_exact(&mut n8, &mut left, op, at, len, "records length")?;
        let n = u64::from_le_bytes(n8);
        if n > left {
            return Err(At {
                offset: at,
                inner: None,
            }
            .malformed(op, "records run past the record"));
        }
        // The compressed data can be no longer than the worst zstd expansion of `size` bytes
        // (ZSTD_COMPRESSBOUND is size + size/256 + at most 64 + the frame header; this is above
        // it, and saturates for any limit).
        let max_stored = if zstd {
            size.saturating_add(size >> 7).saturating_add(4096)
        } else {
            size
        };
        if n > max_stored {
            return Err(ReadStop::BadChunk {
                offset: at,
                reason: format!("{n} bytes of records for {size} bytes decompressed"),
            });
        }
        self.body_into_buffer(n, op, at, len)?;
        left -= n;
        self.skip(left, op, at, len)?;

        self.content.clear();
        if zstd {
            let decoder =
                zstd::stream::read::Decoder::with_buffer(&self.compressed[..]).map_err(|e| {
                    ReadStop::BadChunk {
                        offset: at,
                        reason: format!("zstd: {e}"),
                    }
                })?;
            // One byte past the claimed size is enough to know it lied. (zstd's own window
            // buffer is reserved by the frame's window size, at most 128 MiB by zstd's default
            // limit, but only the pages the output reaches are touched.)
            decoder
                .take(size + 1)
                .read_to_end(&mut self.content)
                .map_err(|e| ReadStop::BadChunk {
                    offset: at,
                    reason: format!("zstd: {e}"),
                })?;
        } else {
            std::mem::swap(&mut self.content, &mut self.compressed);
        }
        if self.content.len() as u64 > size {
            return Err(ReadStop::ChunkOverrun {
                offset: at,
                claimed: size,
            });
        }
        if self.content.len() as u64 != size {
            return Err(ReadStop::BadChunk {
                offset: at,
                reason: format!(
                    "decompresses to {} bytes, not the {size} it claims",
                    self.content.len()
                ),
            });
        }
        if crc != 0 && crc32fast::hash(&self.content) != crc {
            return Err(ReadStop::BadChunk {
                offset: at,
                reason: "bad CRC".into(),
            });
        }
        let mut undo = Vec::new();
        match self.walk_chunk(at, &mut undo) {
            Ok(()) => {
                self.chunks += 1;
                Ok(())
            }
            Err(e) => {
                // A chunk counts whole or not at all.
                self.pending.clear();
                self.meta.undo(undo);
                Err(e)
            }
        }
    }

    /// Decodes the records of the chunk in `self.content` into `self.pending`.
    fn walk_chunk(&mut self, at: u64, undo: &mut Vec<Undo>) -> Result<(), ReadStop> {
        let data = &self.content[..];
        let mut r = Rd(data);
        while !r.0.is_empty() {
            let inner = data.len() - r.0.len();
            let here = At {
                offset: at,
                inner: Some(inner),
            };
            let (Some(op), Some(len)) = (r.take(1).map(|b| b[0]), r.u64()) else {
                return Err(here.malformed(OP_CHUNK, "record header cut"));
            };
            let Some(body) = r.take(len) else {
                return Err(here.malformed(op, &format!("cut short ({len} bytes claimed)")));
            };
            // Metadata belongs outside chunks (the MCAP spec), where a damaged chunk cannot
            // take it back.
            if op == OP_METADATA {
                continue;
            }
            if let Applied::Message(m) =
                apply(op, body, here, &mut self.meta, &self.limits, Some(undo))?
            {
                self.pending.push_back(m);
            }
        }
        Ok(())
    }
}

impl<R: Read> Iterator for LogReader<R> {
    type Item = LoggedMessage;

    fn next(&mut self) -> Option<LoggedMessage> {
        self.next_message()
    }
}

/// Reads a whole log from memory, up to its last complete chunk if the file was cut short.
///
/// Strict and bounds-checked, as [`LogReader`] (which it runs): every length is checked against
/// the bytes present, chunks are decompressed into at most [`MAX_CHUNK_BYTES`] and their CRCs
/// checked, and a chunk is taken whole or not at all. Damage ends the read with the messages
/// before it and a reason, never a panic. Fails only if `bytes` does not start like MCAP.
/// Every message is kept: for long logs stream them with [`LogReader`] instead.
pub fn read_log(bytes: &[u8]) -> Result<LogContents, LogError> {
    Ok(LogReader::new(bytes)?.collect_contents())
}

/// Reads a whole log file into memory; see [`read_log`]. The file is streamed, so only the
/// messages (not the file's bytes) are held.
pub fn read_log_file(path: impl AsRef<Path>) -> Result<LogContents, LogError> {
    Ok(LogReader::open(path)?.collect_contents())
}

//! The limits of the log reader and why a read stops: every size a file claims is checked
//! against [`ReadLimits`] before it is allocated, and damage, a file cut short, a limit passed
//! or bytes after the log's end stop the read with a [`ReadStop`] that says where and why.

use std::io;

/// Default largest decompressed chunk (the writer closes chunks far below this).
pub const MAX_CHUNK_BYTES: u64 = 64 << 20;

/// The sizes the reader accepts; anything larger ends the read with a [`ReadStop`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadLimits {
    /// Largest decompressed chunk, bytes.
    pub max_chunk_bytes: u64,
    /// Largest schema, channel or message record outside a chunk, bytes.
    pub max_record_bytes: u64,
    /// Most bytes of schema names and channel topics kept (plus 64 per entry).
    pub max_metadata_bytes: u64,
}

impl Default for ReadLimits {
    fn default() -> Self {
        ReadLimits {
            max_chunk_bytes: MAX_CHUNK_BYTES,
            max_record_bytes: 16 << 20,
            max_metadata_bytes: 16 << 20,
        }
    }
}

/// Why a read stopped before the end of a complete log.
#[derive(Debug, thiserror::Error)]
pub enum ReadStop {
    /// The file ends (at a record boundary) before the footer: a log cut short.
    #[error("file ends before the footer")]
    NoFooter,
    /// The file ends inside a record header.
    #[error("record header cut at byte {offset}")]
    HeaderCut {
        /// File offset of the record.
        offset: u64,
    },
    /// The file ends inside a record.
    #[error("record 0x{op:02x} at byte {offset} is cut short ({claimed} bytes claimed)")]
    CutShort {
        /// Record opcode.
        op: u8,
        /// File offset of the record.
        offset: u64,
        /// Body length the record claims.
        claimed: u64,
    },
    /// The footer is not followed by the end magic.
    #[error("no end magic after the footer")]
    NoEndMagic,
    /// Bytes follow the end magic: another log (two logs concatenated into one file) or other
    /// data, which a reader that stopped at the first log's end would ignore in silence.
    #[error(
        "bytes follow the log's end at byte {offset}{}: one file holds one log (are two logs concatenated?)",
        if *another_log { ", starting with the MCAP magic of another log" } else { "" }
    )]
    TrailingData {
        /// File offset of the first byte after the end magic.
        offset: u64,
        /// Whether those bytes start with the MCAP magic.
        another_log: bool,
    },
    /// A chunk claims a decompressed size above [`ReadLimits::max_chunk_bytes`].
    #[error(
        "chunk at byte {offset} decompresses to {size} bytes, more than the limit of {limit} bytes (max_chunk_bytes)"
    )]
    ChunkTooLarge {
        /// File offset of the chunk record.
        offset: u64,
        /// Decompressed size the chunk claims.
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// A chunk's compressed data decompresses to more than the size it claims.
    #[error("chunk at byte {offset} decompresses to more than the {claimed} bytes it claims")]
    ChunkOverrun {
        /// File offset of the chunk record.
        offset: u64,
        /// Decompressed size the chunk claims.
        claimed: u64,
    },
    /// A schema, channel or message record outside a chunk is above
    /// [`ReadLimits::max_record_bytes`].
    #[error(
        "record 0x{op:02x} at byte {offset} is {len} bytes, more than the limit of {limit} bytes (max_record_bytes)"
    )]
    RecordTooLarge {
        /// Record opcode.
        op: u8,
        /// File offset of the record.
        offset: u64,
        /// Its body length.
        len: u64,
        /// The limit.
        limit: u64,
    },
    /// The schemas and channels defined so far pass [`ReadLimits::max_metadata_bytes`].
    #[error(
        "schemas and channels pass the limit of {limit} bytes (max_metadata_bytes) at byte {offset}"
    )]
    MetadataTooLarge {
        /// File offset of the record that passed it.
        offset: u64,
        /// The limit.
        limit: u64,
    },
    /// A record's fields do not parse.
    #[error("malformed record 0x{op:02x} at byte {offset}: {reason}")]
    Malformed {
        /// Record opcode.
        op: u8,
        /// File offset of the record (of its chunk, for a record inside a chunk).
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// A chunk is damaged: bad CRC, bad compressed data, a size that does not match.
    #[error("chunk at byte {offset}: {reason}")]
    BadChunk {
        /// File offset of the chunk record.
        offset: u64,
        /// What is wrong.
        reason: String,
    },
    /// Reading the input failed.
    #[error("reading the log: {0}")]
    Io(#[from] io::Error),
}

impl ReadStop {
    /// Whether the read stopped at one of the [`ReadLimits`] rather than at damage or the end
    /// of a file cut short.
    pub fn is_limit(&self) -> bool {
        matches!(
            self,
            ReadStop::ChunkTooLarge { .. }
                | ReadStop::RecordTooLarge { .. }
                | ReadStop::MetadataTooLarge { .. }
        )
    }
}

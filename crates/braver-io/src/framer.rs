//! The streaming framer shared by every wire protocol.
//!
//! A [`Framer`] owns one fixed buffer of `N` bytes and a protocol `P`. Bytes are fed with
//! [`Framer::next`], which takes messages out one at a time and never allocates, blocks or
//! panics. While the framer's buffer is empty it decides on frames in the caller's slice
//! directly (no copy); only a frame cut by the end of a slice is copied into the buffer, and
//! exactly as many bytes are then taken from the next slice as the protocol needs to decide.
//! Every decision depends only on the bytes of the stream, never on where a slice ended, so the
//! output is identical however the stream is chunked.
//!
//! When a candidate frame is rejected (bad checksum, bad length, a second sync byte where it
//! cannot be, a known message with the wrong length), exactly one byte — the sync byte — is
//! discarded and scanning resumes at the next byte, so a good frame that began inside the bad
//! one is still found.

use serde::Serialize;

/// Error and traffic counters of one framer. Every byte fed is, at any time, in exactly one of
/// `frame_bytes`, `discarded_bytes` or [`Framer::pending`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Counters {
    /// Messages decoded and returned.
    pub messages: u64,
    /// Frames whose checksum did not match.
    pub checksum_errors: u64,
    /// Frames whose length field was impossible, or known messages with the wrong length.
    pub bad_length: u64,
    /// Well-formed frames (good checksum) of a message type this crate does not decode.
    pub unknown_messages: u64,
    /// Well-formed frames whose contents could not be decoded (e.g. a non-numeric NMEA field).
    pub malformed: u64,
    /// Bytes that belonged to no accepted frame: garbage between frames and the sync bytes of
    /// rejected frames.
    pub discarded_bytes: u64,
    /// Bytes of accepted frames (decoded or unknown).
    pub frame_bytes: u64,
}

impl Counters {
    /// Adds another set of counters to this one (for protocols that share a port).
    pub fn add(&mut self, other: &Counters) {
        self.messages += other.messages;
        self.checksum_errors += other.checksum_errors;
        self.bad_length += other.bad_length;
        self.unknown_messages += other.unknown_messages;
        self.malformed += other.malformed;
        self.discarded_bytes += other.discarded_bytes;
        self.frame_bytes += other.frame_bytes;
    }

    /// Total number of rejected or undecodable frames.
    pub fn errors(&self) -> u64 {
        self.checksum_errors + self.bad_length + self.unknown_messages + self.malformed
    }
}

/// Why a candidate frame was rejected at its sync byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// Not a frame at all (e.g. the second sync byte is wrong, a forbidden character).
    NotAFrame,
    /// The checksum does not match.
    Checksum,
    /// The length is impossible for this protocol.
    BadLength,
}

/// The verdict of a protocol on a window of bytes that starts with a sync byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// At least this many bytes (counted from the sync byte) are needed to decide.
    NeedMore(usize),
    /// The candidate starting at the sync byte is rejected.
    Reject(Reject),
    /// A complete frame with a good checksum, this many bytes long.
    Frame(usize),
}

/// Why a complete, checksum-valid frame did not decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// A message type this crate does not decode: the frame is consumed and counted.
    Unknown,
    /// A known message with a length it cannot have: rejected at the sync byte.
    BadLength,
    /// A known message whose fields do not parse: rejected at the sync byte.
    Malformed,
}

/// A wire protocol as seen by the [`Framer`].
///
/// `classify` must be a pure function of the window, monotonic in its length: once it returns
/// `Reject` or `Frame` for a window, it returns the same for every longer window, and
/// `NeedMore(n)` promises that fewer than `n` bytes cannot decide. `NeedMore(n)` must satisfy
/// `window.len() < n <= MAX_FRAME`.
pub trait Protocol {
    /// The decoded message type.
    type Message;
    /// The longest frame this protocol accepts, in bytes.
    const MAX_FRAME: usize;
    /// Whether `b` can start a frame.
    fn is_sync(b: u8) -> bool;
    /// Decides on the candidate frame at the start of `window` (`window[0]` is a sync byte).
    fn classify(window: &[u8]) -> Verdict;
    /// Decodes a complete frame that `classify` accepted.
    fn decode(&self, frame: &[u8]) -> Result<Self::Message, DecodeError>;
}

impl<P: Protocol + Default, const N: usize> Default for Framer<P, N> {
    fn default() -> Self {
        Self::new(P::default())
    }
}

/// A streaming framer for protocol `P` with an `N`-byte buffer (`N >= P::MAX_FRAME`).
///
/// Use it through the aliases [`crate::ubx::UbxParser`], [`crate::nmea::NmeaParser`],
/// [`crate::gps::GpsParser`] and [`crate::chr6dm::Chr6dmParser`].
#[derive(Debug, Clone)]
pub struct Framer<P, const N: usize> {
    proto: P,
    buf: [u8; N],
    len: usize,
    counters: Counters,
}

impl<P: Protocol, const N: usize> Framer<P, N> {
    const BUFFER_FITS: () = assert!(N >= P::MAX_FRAME, "framer buffer smaller than a frame");

    /// A framer for `proto`, with an empty buffer and zero counters.
    pub fn new(proto: P) -> Self {
        let () = Self::BUFFER_FITS;
        Framer {
            proto,
            buf: [0; N],
            len: 0,
            counters: Counters::default(),
        }
    }

    /// The error and traffic counters so far.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The protocol settings (e.g. the CHR-6dm accelerometer scale).
    pub fn protocol(&self) -> &P {
        &self.proto
    }

    /// Feeds a whole slice, calling `on_message` for every message decided by it.
    pub fn feed(&mut self, mut data: &[u8], mut on_message: impl FnMut(P::Message)) {
        while let Some(msg) = self.next(&mut data) {
            on_message(msg);
        }
    }

    /// Declares the end of the stream and returns the next message still in the buffer.
    ///
    /// The buffered partial frame can never complete, so its sync byte is discarded and the
    /// bytes after it are scanned again (a complete frame may start inside it). Call until it
    /// returns `None`; the buffer is then empty. Feeding more bytes afterwards starts afresh.
    pub fn next_at_end(&mut self) -> Option<P::Message> {
        while self.len > 0 {
            let mut empty: &[u8] = &[];
            if let Some(msg) = self.next(&mut empty) {
                return Some(msg);
            }
            if self.len > 0 {
                self.counters.discarded_bytes += 1;
                self.drop_front(1);
            }
        }
        None
    }

    /// Declares the end of the stream, calling `on_message` for every message still found in
    /// the buffer (see [`Framer::next_at_end`]).
    pub fn finish(&mut self, mut on_message: impl FnMut(P::Message)) {
        while let Some(msg) = self.next_at_end() {
            on_message(msg);
        }
    }

    /// Bytes held in the buffer, waiting for the rest of their frame.
    pub fn pending(&self) -> usize {
        self.len
    }

    /// Forgets the buffered partial frame (counted as discarded) and keeps the counters.
    pub fn reset(&mut self) {
        self.counters.discarded_bytes += self.len as u64;
        self.len = 0;
    }

    fn count_reject(&mut self, why: Reject) {
        match why {
            Reject::NotAFrame => {}
            Reject::Checksum => self.counters.checksum_errors += 1,
            Reject::BadLength => self.counters.bad_length += 1,
        }
        self.counters.discarded_bytes += 1;
    }

    /// Drops `k` bytes from the front of the buffer, then any bytes before the next sync byte
    /// (as discarded), so that the buffer again starts with a sync byte or is empty.
    fn drop_front(&mut self, k: usize) {
        let rest = &self.buf[k..self.len];
        match rest.iter().position(|&b| P::is_sync(b)) {
            Some(s) => {
                self.counters.discarded_bytes += s as u64;
                self.buf.copy_within(k + s..self.len, 0);
                self.len -= k + s;
            }
            None => {
                self.counters.discarded_bytes += rest.len() as u64;
                self.len = 0;
            }
        }
    }

    /// Takes the next message out of the stream, consuming bytes from the front of `input`.
    ///
    /// Returns `None` when `input` is exhausted (it is then empty) and no further message can
    /// be decided yet.
    pub fn next(&mut self, input: &mut &[u8]) -> Option<P::Message> {
        loop {
            if self.len > 0 {
                // A partial frame is buffered: decide on it, taking only the bytes needed.
                match P::classify(&self.buf[..self.len]) {
                    Verdict::NeedMore(n) => {
                        if input.is_empty() {
                            return None;
                        }
                        let need = n.saturating_sub(self.len).max(1);
                        let take = need.min(input.len()).min(N - self.len);
                        if take == 0 {
                            // Unreachable for a protocol that keeps its contract; never loop.
                            debug_assert!(false, "protocol asked for more than MAX_FRAME bytes");
                            self.count_reject(Reject::NotAFrame);
                            self.drop_front(1);
                            continue;
                        }
                        self.buf[self.len..self.len + take].copy_from_slice(&input[..take]);
                        self.len += take;
                        *input = &input[take..];
                    }
                    Verdict::Reject(why) => {
                        self.count_reject(why);
                        self.drop_front(1);
                    }
                    Verdict::Frame(total) => {
                        let total = total.min(self.len);
                        match self.proto.decode(&self.buf[..total]) {
                            Ok(msg) => {
                                self.counters.messages += 1;
                                self.counters.frame_bytes += total as u64;
                                self.drop_front(total);
                                return Some(msg);
                            }
                            Err(DecodeError::Unknown) => {
                                self.counters.unknown_messages += 1;
                                self.counters.frame_bytes += total as u64;
                                self.drop_front(total);
                            }
                            Err(DecodeError::BadLength) => {
                                self.count_reject(Reject::BadLength);
                                self.drop_front(1);
                            }
                            Err(DecodeError::Malformed) => {
                                self.counters.malformed += 1;
                                self.counters.discarded_bytes += 1;
                                self.drop_front(1);
                            }
                        }
                    }
                }
            } else {
                // Nothing buffered: work on the caller's slice without copying.
                let data = *input;
                let Some(s) = data.iter().position(|&b| P::is_sync(b)) else {
                    self.counters.discarded_bytes += data.len() as u64;
                    *input = &data[data.len()..];
                    return None;
                };
                self.counters.discarded_bytes += s as u64;
                let window = &data[s..];
                match P::classify(window) {
                    Verdict::NeedMore(_) => {
                        // The frame continues in the next slice: keep what we have.
                        let take = window.len().min(N);
                        self.buf[..take].copy_from_slice(&window[..take]);
                        self.len = take;
                        *input = &window[take..];
                    }
                    Verdict::Reject(why) => {
                        self.count_reject(why);
                        *input = &window[1..];
                    }
                    Verdict::Frame(total) => {
                        let total = total.min(window.len());
                        match self.proto.decode(&window[..total]) {
                            Ok(msg) => {
                                self.counters.messages += 1;
                                self.counters.frame_bytes += total as u64;
                                *input = &window[total..];
                                return Some(msg);
                            }
                            Err(DecodeError::Unknown) => {
                                self.counters.unknown_messages += 1;
                                self.counters.frame_bytes += total as u64;
                                *input = &window[total..];
                            }
                            Err(DecodeError::BadLength) => {
                                self.count_reject(Reject::BadLength);
                                *input = &window[1..];
                            }
                            Err(DecodeError::Malformed) => {
                                self.counters.malformed += 1;
                                self.counters.discarded_bytes += 1;
                                *input = &window[1..];
                            }
                        }
                    }
                }
            }
        }
    }
}

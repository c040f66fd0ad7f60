//! The writing side: the control loop's [`Logger`] (a copy into a wait-free ring buffer) and
//! the writer thread that serialises records to MCAP, closes a chunk at least every
//! [`LogConfig::chunk_interval`], and hands the same messages to a live server if there is one.
//!
//! A log file is synced to the storage (fdatasync) after each chunk closes, by a thread of its
//! own so that a slow card never holds up the writing: a power cut loses at most the open chunk
//! and the one being synced, about two [`LogConfig::chunk_interval`]s of flight (1 s by
//! default); a killed process loses only the open chunk (the kernel keeps what was written).
//! A writer that fails (a full or removed card) ends, and says so through
//! [`Logger::writer_failed`]; the loop's records are then dropped and counted, never waited on.

use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::LogError;
use super::channels::{
    CHANNELS, Encoder, MESSAGE_ENCODING, Publish, SCHEMA_ENCODING, TIME_METADATA, TIME_ORIGIN_KEY,
    schema_of,
};
use super::records::{LogRecord, RAW_MAX, RawBytes, SensorId};

/// Logger settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogConfig {
    /// Records the queue holds before it drops (the loop never waits).
    pub queue_capacity: usize,
    /// The longest time a chunk stays open, at most one second.
    pub chunk_interval: Duration,
    /// Also close the chunk after this many messages (0: only the timer closes chunks).
    /// Bounds the data a crash can lose at high record rates.
    pub chunk_max_messages: usize,
    /// zstd-compress chunks.
    pub compress: bool,
    /// The wall-clock time the records' time 0 is, ns since the Unix epoch: each message is
    /// stamped this plus its record's time, and a [`TIME_METADATA`] record holds it. `None`:
    /// the records' own times.
    pub log_time_origin_unix_ns: Option<u64>,
}

impl Default for LogConfig {
    fn default() -> Self {
        LogConfig {
            queue_capacity: 4096,
            chunk_interval: Duration::from_millis(500),
            chunk_max_messages: 0,
            compress: true,
            log_time_origin_unix_ns: None,
        }
    }
}

/// What the writer thread did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LogStats {
    /// Messages written to the file.
    pub written: u64,
    /// Messages handed to the live server.
    pub published: u64,
    /// Records dropped because the queue was full.
    pub dropped: u64,
    /// Chunks closed by the interval timer (plus the last one at finish).
    pub chunks_closed: u64,
}

/// The control loop's end of the log: enqueue records without waiting.
pub struct Logger {
    producer: rtrb::Producer<LogRecord>,
    dropped: Arc<AtomicU64>,
    failed: Arc<AtomicBool>,
    writer: Option<JoinHandle<Result<LogStats, LogError>>>,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("dropped", &self.dropped())
            .finish_non_exhaustive()
    }
}

impl Logger {
    /// Creates `path` and starts the writer thread.
    pub fn create(path: impl AsRef<Path>, config: LogConfig) -> Result<Logger, LogError> {
        let file = File::create(path)?;
        let sync = sync_handle(&file)?;
        Self::start_synced(Some(BufWriter::new(file)), None, config, sync)
    }

    /// Starts the writer thread on any seekable writer.
    pub fn with_writer<W: Write + Seek + Send + 'static>(
        w: W,
        config: LogConfig,
    ) -> Result<Logger, LogError> {
        Self::start(Some(w), None, config)
    }

    /// Creates `path` if given, and starts the writer thread, which also hands every message
    /// to `live` if given.
    pub fn open(
        path: Option<&Path>,
        live: Option<Box<dyn Publish>>,
        config: LogConfig,
    ) -> Result<Logger, LogError> {
        let (file, sync) = match path {
            Some(p) => {
                let file = File::create(p)?;
                let sync = sync_handle(&file)?;
                (Some(BufWriter::new(file)), sync)
            }
            None => (None, None),
        };
        Self::start_synced(file, live, config, sync)
    }

    /// Starts the writer thread writing to `w` (if any) and publishing to `live` (if any).
    pub fn start<W: Write + Seek + Send + 'static>(
        w: Option<W>,
        live: Option<Box<dyn Publish>>,
        config: LogConfig,
    ) -> Result<Logger, LogError> {
        Self::start_synced(w, live, config, None)
    }

    /// [`Logger::start`], syncing `sync` (the file under `w`) at each chunk's close.
    fn start_synced<W: Write + Seek + Send + 'static>(
        w: Option<W>,
        live: Option<Box<dyn Publish>>,
        config: LogConfig,
        sync: Option<File>,
    ) -> Result<Logger, LogError> {
        if config.queue_capacity == 0 {
            return Err(LogError::Config("queue_capacity must be at least 1"));
        }
        if config.chunk_interval > Duration::from_secs(1) || config.chunk_interval.is_zero() {
            return Err(LogError::Config("chunk_interval must be in (0, 1 s]"));
        }
        let (producer, consumer) = rtrb::RingBuffer::new(config.queue_capacity);
        let dropped = Arc::new(AtomicU64::new(0));
        let mut sinks = Sinks {
            mcap: w
                .map(|w| McapSink::new(w, config.compress, config.log_time_origin_unix_ns))
                .transpose()?,
            live,
            encoder: Encoder::default(),
            sync: sync.map(Syncer::start).transpose()?,
        };
        let d = dropped.clone();
        let failed = Arc::new(AtomicBool::new(false));
        let f = Arc::clone(&failed);
        let writer = std::thread::Builder::new()
            .name("braver-log".into())
            .spawn(move || {
                // Marks a failure however the thread ends: an error, or a panic.
                struct Failed(Arc<AtomicBool>, bool);
                impl Drop for Failed {
                    fn drop(&mut self) {
                        if !self.1 {
                            self.0.store(true, Ordering::Release);
                        }
                    }
                }
                let mut guard = Failed(f, false);
                let result = writer_loop(consumer, &mut sinks, &config, &d);
                guard.1 = result.is_ok();
                result
            })?;
        Ok(Logger {
            producer,
            dropped,
            failed,
            writer: Some(writer),
        })
    }

    /// Enqueues one record; never waits, never allocates. Returns false (and counts a drop)
    /// when the queue is full.
    #[inline]
    pub fn log(&mut self, record: LogRecord) -> bool {
        match self.producer.push(record) {
            Ok(()) => true,
            Err(_) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Enqueues raw sensor bytes, split into records of [`RAW_MAX`] bytes. Returns false if
    /// any part was dropped.
    pub fn log_raw(&mut self, t_ns: u64, source: SensorId, bytes: &[u8]) -> bool {
        let mut ok = true;
        for part in bytes.chunks(RAW_MAX) {
            ok &= self.log(LogRecord::Raw(RawBytes::new(t_ns, source, part)));
        }
        ok
    }

    /// Records waiting in the queue for the writer thread.
    pub fn queued(&self) -> usize {
        self.producer.buffer().capacity() - self.producer.slots()
    }

    /// Records dropped so far because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Whether the writer thread has failed (and ended): the records since are dropped.
    pub fn writer_failed(&self) -> bool {
        self.failed.load(Ordering::Acquire)
    }

    /// Stops the writer after it has written every queued record, and finishes the file.
    pub fn finish(mut self) -> Result<LogStats, LogError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<LogStats, LogError> {
        let Some(writer) = self.writer.take() else {
            return Ok(LogStats::default());
        };
        // Abandon the queue: replacing the producer drops the real one.
        let (dummy, _) = rtrb::RingBuffer::new(1);
        drop(std::mem::replace(&mut self.producer, dummy));
        writer.join().map_err(|_| LogError::WriterPanicked)?
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// A second handle on `file` to sync it by, if it is a regular file (a device cannot be
/// synced, and needs not be).
fn sync_handle(file: &File) -> std::io::Result<Option<File>> {
    if file.metadata()?.is_file() {
        Ok(Some(file.try_clone()?))
    } else {
        Ok(None)
    }
}

/// The MCAP writer with one channel per topic, added at its first message.
struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schema_ids: [u16; CHANNELS.len()],
    channel_ids: [Option<u16>; CHANNELS.len()],
    sequence: u32,
    /// Added to each record's time to make its log time.
    origin_ns: u64,
}

impl<W: Write + Seek> McapSink<W> {
    fn new(w: W, compress: bool, origin_ns: Option<u64>) -> Result<Self, LogError> {
        let opts = mcap::WriteOptions::new()
            .compression(if compress {
                Some(mcap::Compression::Zstd)
            } else {
                None
            })
            .profile("")
            .library("braver-io");
        let mut writer = opts.create(w)?;
        let mut schema_ids = [0u16; CHANNELS.len()];
        for (i, c) in CHANNELS.iter().enumerate() {
            // Channels sharing a schema share its record (the raw byte topics).
            schema_ids[i] = match CHANNELS[..i]
                .iter()
                .position(|d| d.schema_name == c.schema_name)
            {
                Some(j) => schema_ids[j],
                None => {
                    writer.add_schema(c.schema_name, SCHEMA_ENCODING, schema_of(c).as_bytes())?
                }
            };
        }
        if let Some(origin) = origin_ns {
            // Before any message, so that a streaming reader knows the origin from the start.
            writer.write_metadata(&mcap::records::Metadata {
                name: TIME_METADATA.into(),
                metadata: [(TIME_ORIGIN_KEY.to_string(), origin.to_string())].into(),
            })?;
        }
        Ok(McapSink {
            writer,
            schema_ids,
            channel_ids: [None; CHANNELS.len()],
            sequence: 0,
            origin_ns: origin_ns.unwrap_or(0),
        })
    }

    fn write(&mut self, channel: usize, t_ns: u64, message: &[u8]) -> Result<(), LogError> {
        let id = match self.channel_ids[channel] {
            Some(id) => id,
            None => {
                let id = self.writer.add_channel(
                    self.schema_ids[channel],
                    CHANNELS[channel].topic,
                    MESSAGE_ENCODING,
                    &Default::default(),
                )?;
                self.channel_ids[channel] = Some(id);
                id
            }
        };
        self.sequence = self.sequence.wrapping_add(1);
        let t_ns = self.origin_ns.saturating_add(t_ns);
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: self.sequence,
                log_time: t_ns,
                publish_time: t_ns,
            },
            message,
        )?;
        Ok(())
    }
}

/// Where the writer thread sends each record: the file, the live server, both or neither.
struct Sinks<W: Write + Seek> {
    mcap: Option<McapSink<W>>,
    live: Option<Box<dyn Publish>>,
    encoder: Encoder,
    /// Asks the sync thread to sync the file under the MCAP writer, after a chunk's close.
    sync: Option<Syncer>,
}

/// A thread that syncs a file to the storage whenever asked, so the writer never waits for it.
struct Syncer {
    dirty: Arc<AtomicBool>,
    alive: Arc<AtomicBool>,
    failed: Arc<AtomicBool>,
}

impl Syncer {
    fn start(file: File) -> std::io::Result<Syncer> {
        let dirty = Arc::new(AtomicBool::new(false));
        let alive = Arc::new(AtomicBool::new(true));
        let failed = Arc::new(AtomicBool::new(false));
        let (d, a, f) = (dirty.clone(), alive.clone(), failed.clone());
        std::thread::Builder::new()
            .name("braver-log-sync".into())
            .spawn(move || {
                while a.load(Ordering::Acquire) || d.load(Ordering::Acquire) {
                    if d.swap(false, Ordering::AcqRel) && file.sync_data().is_err() {
                        f.store(true, Ordering::Release);
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            })?;
        Ok(Syncer {
            dirty,
            alive,
            failed,
        })
    }

    fn request(&self) -> Result<(), LogError> {
        if self.failed.load(Ordering::Acquire) {
            return Err(LogError::Io(std::io::Error::other(
                "syncing the log to the storage failed",
            )));
        }
        self.dirty.store(true, Ordering::Release);
        Ok(())
    }
}

impl Drop for Syncer {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Release);
    }
}

impl<W: Write + Seek> Sinks<W> {
    fn write(&mut self, rec: &LogRecord, stats: &mut LogStats) -> Result<(), LogError> {
        let (channel, t) = (rec.channel(), rec.t_ns());
        let message = self.encoder.encode(rec)?;
        if let Some(m) = self.mcap.as_mut() {
            m.write(channel, t, message)?;
            stats.written += 1;
        }
        if let Some(live) = self.live.as_mut() {
            live.publish(channel, t, message);
            stats.published += 1;
        }
        Ok(())
    }

    fn close_chunk(&mut self) -> Result<(), LogError> {
        if let Some(m) = self.mcap.as_mut() {
            m.writer.flush()?;
            if let Some(s) = &self.sync {
                s.request()?;
            }
        }
        Ok(())
    }
}

fn writer_loop<W: Write + Seek>(
    mut consumer: rtrb::Consumer<LogRecord>,
    sinks: &mut Sinks<W>,
    config: &LogConfig,
    dropped: &AtomicU64,
) -> Result<LogStats, LogError> {
    let interval = config.chunk_interval;
    let max_messages = if config.chunk_max_messages == 0 {
        usize::MAX
    } else {
        config.chunk_max_messages
    };
    let mut stats = LogStats::default();
    let mut last_close = Instant::now();
    let mut unflushed = false;
    let mut in_chunk = 0usize;
    loop {
        let mut popped = false;
        while let Ok(rec) = consumer.pop() {
            sinks.write(&rec, &mut stats)?;
            popped = true;
            unflushed = true;
            in_chunk += 1;
            if in_chunk >= max_messages || last_close.elapsed() >= interval {
                break;
            }
        }
        if unflushed && (in_chunk >= max_messages || last_close.elapsed() >= interval) {
            sinks.close_chunk()?;
            stats.chunks_closed += 1;
            unflushed = false;
            in_chunk = 0;
            last_close = Instant::now();
        } else if !unflushed {
            last_close = Instant::now();
        }
        if !popped {
            if consumer.is_abandoned() && consumer.is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2).min(interval / 4));
        }
    }
    if unflushed {
        stats.chunks_closed += 1;
    }
    if let Some(m) = sinks.mcap.as_mut() {
        m.writer.finish()?;
    }
    stats.dropped = dropped.load(Ordering::Relaxed);
    Ok(stats)
}

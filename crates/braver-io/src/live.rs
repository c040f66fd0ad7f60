//! The live view: the flight log's channels ([`crate::mcap_log::channels`]) served over the
//! Foxglove WebSocket protocol by the official SDK, so Foxglove shows a flight as it happens.
//!
//! The server runs on the SDK's own tokio threads. It takes its messages from the log's writer
//! thread ([`LivePublisher`] is the writer's [`Publish`] hook), never from the control loop, and
//! each viewer has a bounded queue that drops its oldest messages when the viewer is slow: a
//! slow or absent viewer costs the loop and the log nothing. Every channel is advertised at
//! start, with the same schema and the same bytes per message as the MCAP file.

use crate::mcap_log::channels::{CHANNELS, MESSAGE_ENCODING, Publish, SCHEMA_ENCODING, schema_of};
use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use std::sync::Arc;

/// Messages a viewer's queue holds before its oldest are dropped (two seconds of a 100 Hz
/// flight's records).
pub const VIEWER_BACKLOG: usize = 4096;

/// The server could not start.
#[derive(Debug, thiserror::Error)]
#[error("the Foxglove server on {host}:{port}: {message}")]
pub struct LiveError {
    /// Host it was to listen on.
    pub host: String,
    /// Port.
    pub port: u16,
    /// What the SDK said.
    pub message: String,
}

/// A running Foxglove WebSocket server with the log's channels advertised.
pub struct LiveServer {
    handle: Option<foxglove::WebSocketServerHandle>,
    channels: Arc<[Arc<RawChannel>]>,
    // Channels live in their own context, so that two servers in one process (tests) do not
    // share channels.
    _context: Arc<Context>,
}

impl std::fmt::Debug for LiveServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveServer")
            .field("port", &self.port())
            .finish_non_exhaustive()
    }
}

impl LiveServer {
    /// Listens on `host:port` (port 0: any free port, see [`LiveServer::port`]).
    pub fn start(host: &str, port: u16) -> Result<LiveServer, LiveError> {
        let err = |message: String| LiveError {
            host: host.into(),
            port,
            message,
        };
        let context = Context::new();
        let mut channels = Vec::with_capacity(CHANNELS.len());
        for c in &CHANNELS {
            let schema = Schema::new(c.schema_name, SCHEMA_ENCODING, schema_of(c).into_bytes());
            channels.push(
                context
                    .channel_builder(c.topic)
                    .message_encoding(MESSAGE_ENCODING)
                    .schema(schema)
                    .build_raw()
                    .map_err(|e| err(e.to_string()))?,
            );
        }
        let handle = WebSocketServer::new()
            .name("braver")
            .context(&context)
            .bind(host, port)
            .message_backlog_size(VIEWER_BACKLOG)
            .start_blocking()
            .map_err(|e| err(e.to_string()))?;
        Ok(LiveServer {
            handle: Some(handle),
            channels: channels.into(),
            _context: context,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.handle.as_ref().map_or(0, |h| h.port())
    }

    /// The log writer's hook that publishes to this server.
    pub fn publisher(&self) -> LivePublisher {
        LivePublisher {
            channels: self.channels.clone(),
        }
    }

    /// Closes every connection and stops listening.
    pub fn stop(mut self) {
        self.shut_down();
    }

    fn shut_down(&mut self) {
        if let Some(h) = self.handle.take() {
            h.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.shut_down();
    }
}

/// Publishes the log's messages to a [`LiveServer`]'s viewers (on the log's writer thread).
#[derive(Clone)]
pub struct LivePublisher {
    channels: Arc<[Arc<RawChannel>]>,
}

impl Publish for LivePublisher {
    fn publish(&mut self, channel: usize, log_time_ns: u64, message: &[u8]) {
        if let Some(c) = self.channels.get(channel) {
            c.log_with_meta(
                message,
                PartialMetadata {
                    log_time: Some(log_time_ns),
                },
            );
        }
    }
}

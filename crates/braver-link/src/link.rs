//! The link thread: the transport (UDP out or in, or a serial telemetry radio), the ground
//! conversation ([`crate::protocol::Ground`]) and the telemetry streams at their rates, fed by
//! and feeding the control loop through the wait-free queues of [`crate::snapshot`]. Every
//! wait is here (a 5 ms receive time-out), none in the loop.

use crate::params::Params;
use crate::protocol::{COMPONENT_ID, Ground, Out, SYSTEM_ID};
use crate::snapshot::{LinkEnd, Snapshot};
use crate::telemetry::{Rates, STREAMS, stream};
use crate::url::LinkUrl;
use braver_flight::Home;
use braver_flight::core::mission::Mission;
use mavlink::common::MavMessage;
use mavlink::peek_reader::PeekReader;
use mavlink::{MavHeader, read_any_msg, write_v2_msg};
use std::io::{Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How the link starts.
#[derive(Debug, Clone)]
pub struct LinkConfig {
    /// Where it goes.
    pub url: LinkUrl,
    /// Telemetry rates.
    pub rates: Rates,
    /// The NED origin (positions go out as latitude and longitude).
    pub home: Home,
    /// The parameters as the loop starts with them.
    pub params: Params,
    /// The mission the loop starts with.
    pub mission: Mission,
}

/// The link could not start.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The socket or port could not be opened.
    #[error("ground link {url}: {source}")]
    Open {
        /// The address.
        url: String,
        /// Why.
        source: std::io::Error,
    },
    /// The telemetry rates are out of bounds.
    #[error("ground link: {0}")]
    Rates(String),
}

/// What the link did, when it stops.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Messages sent.
    pub sent: u64,
    /// Messages received and decoded.
    pub received: u64,
    /// Datagrams or reads that carried no decodable message.
    pub undecodable: u64,
    /// Commands that found the loop's queue full.
    pub commands_dropped: u64,
    /// Send errors (a ground station not listening on UDP gives these).
    pub send_errors: u64,
}

enum Transport {
    Udp {
        socket: UdpSocket,
        peer: Option<SocketAddr>,
        fixed_peer: bool,
    },
    Serial {
        port: Box<dyn serialport::SerialPort>,
        rx: Vec<u8>,
    },
}

impl Transport {
    fn open(url: &LinkUrl) -> std::io::Result<Self> {
        let timeout = Duration::from_millis(5);
        Ok(match url {
            LinkUrl::UdpOut(addr) => {
                let bind: SocketAddr = if addr.is_ipv4() {
                    "0.0.0.0:0".parse().expect("a literal address")
                } else {
                    "[::]:0".parse().expect("a literal address")
                };
                let socket = UdpSocket::bind(bind)?;
                socket.set_read_timeout(Some(timeout))?;
                Transport::Udp {
                    socket,
                    peer: Some(*addr),
                    fixed_peer: true,
                }
            }
            LinkUrl::UdpIn(addr) => {
                let socket = UdpSocket::bind(addr)?;
                socket.set_read_timeout(Some(timeout))?;
                Transport::Udp {
                    socket,
                    peer: None,
                    fixed_peer: false,
                }
            }
            LinkUrl::Serial { device, baud } => {
                let port = serialport::new(device, *baud)
                    .timeout(timeout)
                    .open()
                    .map_err(std::io::Error::other)?;
                Transport::Serial {
                    port,
                    rx: Vec::with_capacity(4096),
                }
            }
        })
    }

    /// Waits up to 5 ms for bytes; the messages they hold.
    fn receive(&mut self, stats: &mut LinkStats, out: &mut Vec<MavMessage>) {
        let mut buf = [0u8; 2048];
        match self {
            Transport::Udp {
                socket,
                peer,
                fixed_peer,
            } => {
                if let Ok((n, from)) = socket.recv_from(&mut buf) {
                    if !*fixed_peer {
                        *peer = Some(from);
                    }
                    let before = out.len();
                    decode(&buf[..n], out);
                    if out.len() == before {
                        stats.undecodable += 1;
                    }
                }
            }
            Transport::Serial { port, rx } => {
                if let Ok(n) = port.read(&mut buf) {
                    rx.extend_from_slice(&buf[..n]);
                    let before = out.len();
                    let used = decode(rx, out);
                    if out.len() == before && rx.len() > 1024 {
                        stats.undecodable += 1;
                        rx.clear();
                    } else {
                        rx.drain(..used);
                    }
                }
            }
        }
    }

    fn send(&mut self, bytes: &[u8], stats: &mut LinkStats) {
        let ok = match self {
            Transport::Udp { socket, peer, .. } => match peer {
                Some(p) => socket.send_to(bytes, *p).is_ok(),
                None => true,
            },
            Transport::Serial { port, .. } => port.write_all(bytes).is_ok(),
        };
        if !ok {
            stats.send_errors += 1;
        }
    }
}

/// The length of the MAVLink frame starting at `bytes[0]` (a 0xFD or 0xFE magic byte), if its
/// header has arrived: header, payload, checksum and (MAVLink 2, signed) the signature.
fn frame_len(bytes: &[u8]) -> Option<usize> {
    match bytes.first()? {
        0xFD => {
            let len = usize::from(*bytes.get(1)?);
            let signed = bytes.get(2)? & 0x01 != 0;
            Some(10 + len + 2 + if signed { 13 } else { 0 })
        }
        0xFE => Some(6 + usize::from(*bytes.get(1)?) + 2),
        _ => None,
    }
}

/// Decodes every whole MAVLink 1 or 2 message in `bytes`, resuming one byte after the magic of
/// a frame that does not decode (a bad checksum, an unknown message); returns how many bytes
/// were used up (a partial frame at the end is left for the next read).
pub fn decode(bytes: &[u8], out: &mut Vec<MavMessage>) -> usize {
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != 0xFD && bytes[i] != 0xFE {
            i += 1;
            continue;
        }
        let Some(n) = frame_len(&bytes[i..]) else {
            return i;
        };
        if i + n > bytes.len() {
            return i;
        }
        let mut reader = PeekReader::new(&bytes[i..i + n]);
        match read_any_msg::<MavMessage, _>(&mut reader) {
            Ok((_, m)) => {
                out.push(m);
                i += n;
            }
            Err(_) => i += 1,
        }
    }
    bytes.len()
}

/// Encodes `msg` as a MAVLink 2 frame from Braver (system 1, autopilot component) into `buf`.
pub fn encode(msg: &MavMessage, sequence: u8, buf: &mut Vec<u8>) -> usize {
    buf.clear();
    let header = MavHeader {
        system_id: SYSTEM_ID,
        component_id: COMPONENT_ID,
        sequence,
    };
    write_v2_msg(buf, header, msg).unwrap_or(0)
}

/// A running link thread.
#[derive(Debug)]
pub struct Link {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<LinkStats>>,
}

impl Link {
    /// Opens the transport and starts the thread on the link's end of the queues.
    pub fn spawn(config: LinkConfig, end: LinkEnd) -> Result<Link, LinkError> {
        config.rates.check().map_err(LinkError::Rates)?;
        let transport = Transport::open(&config.url).map_err(|source| LinkError::Open {
            url: format!("{:?}", config.url),
            source,
        })?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("braver-link".into())
            .spawn(move || run(config, end, transport, &flag))
            .map_err(|source| LinkError::Open {
                url: "thread".into(),
                source,
            })?;
        Ok(Link {
            stop,
            thread: Some(thread),
        })
    }

    /// Stops the thread (after its current 5 ms wait) and returns what it did.
    pub fn stop(mut self) -> LinkStats {
        self.stop.store(true, Ordering::Relaxed);
        self.thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default()
    }
}

impl Drop for Link {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(
    config: LinkConfig,
    mut end: LinkEnd,
    mut transport: Transport,
    stop: &AtomicBool,
) -> LinkStats {
    let mut stats = LinkStats::default();
    let mut ground = Ground::new(config.home, config.params, config.mission);
    let start = Instant::now();
    let mut latest: Option<Snapshot> = None;
    let mut due_s = [0.0f64; STREAMS.len()];
    let mut sequence = 0u8;
    let mut frame = Vec::with_capacity(300);
    let mut inbound = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        let mut out = Out::default();
        inbound.clear();
        transport.receive(&mut stats, &mut inbound);
        let now_s = start.elapsed().as_secs_f64();
        for m in &inbound {
            stats.received += 1;
            ground.handle(m, now_s, &mut out);
        }
        while let Ok((token, refusal)) = end.outcomes.pop() {
            ground.outcome(token, refusal, &mut out);
        }
        while let Ok(e) = end.events.pop() {
            ground.event(&e, &mut out);
        }
        while let Ok(s) = end.snapshots.pop() {
            latest = Some(s);
        }
        ground.tick(now_s, &mut out);
        if let Some(s) = latest.as_ref() {
            for (i, due) in due_s.iter_mut().enumerate() {
                let hz = config.rates.hz[i];
                if hz > 0.0 && now_s >= *due {
                    if let Some(m) = stream(i, s, &config.home) {
                        out.messages.push(m);
                    }
                    *due = (*due + 1.0 / hz).max(now_s);
                }
            }
        }
        for c in out.commands.drain(..) {
            if end.commands.push(c).is_err() {
                stats.commands_dropped += 1;
            }
        }
        for m in &out.messages {
            if encode(m, sequence, &mut frame) > 0 {
                transport.send(&frame, &mut stats);
                stats.sent += 1;
                sequence = sequence.wrapping_add(1);
            }
        }
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::common::{HEARTBEAT_DATA, MavAutopilot, MavType};

    #[test]
    fn frames_decode_back_and_garbage_is_skipped() {
        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GCS,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            ..Default::default()
        });
        let mut frame = Vec::new();
        let n = encode(&hb, 7, &mut frame);
        assert_eq!(n, frame.len());
        // MAVLink 2: 0xFD, payload length 9 (no zero truncation of a non-zero last byte? the
        // version byte 0 is truncated), sequence 7, system 1, component 1, message 0.
        assert_eq!(frame[0], 0xFD);
        assert_eq!(&frame[4..7], &[7, 1, 1]);
        let mut bytes = vec![0x55, 0xFD, 0x00];
        bytes.extend_from_slice(&frame);
        let mut corrupted = frame.clone();
        let last = corrupted.len() - 1;
        corrupted[last] ^= 0xFF;
        bytes.extend_from_slice(&corrupted);
        bytes.extend_from_slice(&frame);
        let mut out = Vec::new();
        decode(&bytes, &mut out);
        assert_eq!(out, vec![hb.clone(), hb]);
    }
}

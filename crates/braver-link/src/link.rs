//! The link thread: the transport (UDP out or in, or a serial telemetry radio), the ground
//! conversation ([`crate::protocol::Ground`]) and the telemetry streams at their rates, fed by
//! and feeding the control loop through the wait-free queues of [`crate::snapshot`]. Every
//! wait is here (a 5 ms receive time-out), none in the loop.

use crate::params::Params;
use crate::protocol::{Ack, COMPONENT_ID, Ground, Inbound, Out, Received, SYSTEM_ID, Sender};
use crate::snapshot::LinkEnd;
use crate::telemetry::Rates;
use crate::url::LinkUrl;
use braver_flight::Home;
use braver_flight::core::mission::Mission;
use mavlink::common::{COMMAND_ACK_DATA, MavMessage};
use mavlink::peek_reader::PeekReader;
use mavlink::{
    MAVLinkMessageRaw, MavHeader, Message, MessageData, calculate_crc, read_any_raw_message,
    write_v2_msg,
};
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
    /// Uploaded waypoints lower than this above home are refused, m.
    pub min_altitude_m: f64,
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

/// How long a UDP ground station that fell silent is still sent to, s: several of its
/// heartbeats (1 Hz in every ground station) missed.
pub const PEER_TIMEOUT_S: f64 = 5.0;

/// The largest UDP datagram, bytes: a datagram is read whole, however many frames it holds.
const DATAGRAM_BYTES: usize = 65_536;

/// A UDP ground station: where it is and when it was last heard (None: the `udpout` address,
/// always sent to).
#[derive(Debug, Clone, Copy)]
struct Peer {
    addr: SocketAddr,
    heard_s: Option<f64>,
}

enum Transport {
    Udp {
        socket: UdpSocket,
        peers: Vec<Peer>,
        buf: Vec<u8>,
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
                    peers: vec![Peer {
                        addr: *addr,
                        heard_s: None,
                    }],
                    buf: vec![0; DATAGRAM_BYTES],
                }
            }
            LinkUrl::UdpIn(addr) => {
                let socket = UdpSocket::bind(addr)?;
                socket.set_read_timeout(Some(timeout))?;
                Transport::Udp {
                    socket,
                    peers: Vec::new(),
                    buf: vec![0; DATAGRAM_BYTES],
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

    /// Waits up to 5 ms for bytes; the messages they hold. A UDP sender that sent a message is
    /// a ground station sent to from then on, until [`PEER_TIMEOUT_S`] of silence.
    fn receive(&mut self, now_s: f64, stats: &mut LinkStats, out: &mut Vec<Received>) {
        match self {
            Transport::Udp { socket, peers, buf } => {
                if let Ok((n, from)) = socket.recv_from(buf) {
                    let before = out.len();
                    decode(&buf[..n], true, out);
                    if out.len() == before {
                        stats.undecodable += 1;
                    } else if let Some(p) = peers.iter_mut().find(|p| p.addr == from) {
                        p.heard_s = p.heard_s.map(|_| now_s);
                    } else {
                        peers.push(Peer {
                            addr: from,
                            heard_s: Some(now_s),
                        });
                    }
                }
                peers.retain(|p| p.heard_s.is_none_or(|t| now_s - t < PEER_TIMEOUT_S));
            }
            Transport::Serial { port, rx } => {
                let mut buf = [0u8; 2048];
                if let Ok(n) = port.read(&mut buf) {
                    rx.extend_from_slice(&buf[..n]);
                    let before = out.len();
                    let used = decode(rx, false, out);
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
            Transport::Udp { socket, peers, .. } => {
                // Every peer is sent to, whether an earlier one failed or not.
                let mut ok = true;
                for p in peers.iter() {
                    ok &= socket.send_to(bytes, p.addr).is_ok();
                }
                ok
            }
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
/// a frame that does not check (a bad checksum, a false start byte); a frame whose checksum is
/// right but whose enumeration the decoder does not know is read from its bytes
/// ([`Inbound::from_payload`]). In a `datagram` (whole, nothing more to come) a frame that runs
/// past the end is a false start too; in a stream it is left for the next read. Returns how
/// many bytes were used up.
pub fn decode(bytes: &[u8], datagram: bool, out: &mut Vec<Received>) -> usize {
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != 0xFD && bytes[i] != 0xFE {
            i += 1;
            continue;
        }
        let whole = frame_len(&bytes[i..]).filter(|n| i + n <= bytes.len());
        let Some(n) = whole else {
            if datagram {
                i += 1;
                continue;
            }
            return i;
        };
        let mut reader = PeekReader::new(&bytes[i..i + n]);
        // The frame must check from its own first byte (the reader would resync past it).
        let frame = &bytes[i..i + n];
        let raw = match read_any_raw_message::<MavMessage, _>(&mut reader) {
            Ok(raw) if raw_bytes(&raw) == frame => raw,
            _ => {
                i += 1;
                continue;
            }
        };
        let from = Sender {
            system: raw.system_id(),
            component: raw.component_id(),
        };
        let body = match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
            Ok(m) => Some(Inbound::of(m)),
            Err(_) => Inbound::from_payload(raw.message_id(), raw.payload()),
        };
        match body {
            Some(body) => {
                out.push(Received { from, body });
                i += n;
            }
            // A known message with a field out of its enumeration that nothing answers: passed.
            None => i += n,
        }
    }
    bytes.len()
}

fn raw_bytes(raw: &MAVLinkMessageRaw) -> &[u8] {
    match raw {
        MAVLinkMessageRaw::V1(m) => m.raw_bytes(),
        MAVLinkMessageRaw::V2(m) => m.raw_bytes(),
    }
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

/// Encodes a COMMAND_ACK by its command's number (one the decoder may have no name for) as a
/// MAVLink 2 frame into `buf`: the payload laid out by the wire rules (command, result,
/// progress, result_param2, target system and component), its trailing zeros cut, the
/// checksum with COMMAND_ACK's CRC_EXTRA.
pub fn encode_ack(ack: &Ack, sequence: u8, buf: &mut Vec<u8>) -> usize {
    let mut payload = [0u8; 10];
    payload[..2].copy_from_slice(&ack.command.to_le_bytes());
    payload[2] = ack.result as u32 as u8;
    payload[8] = ack.to.system;
    payload[9] = ack.to.component;
    let len = payload.iter().rposition(|&b| b != 0).map_or(1, |k| k + 1);
    let id = COMMAND_ACK_DATA::ID.to_le_bytes();
    buf.clear();
    buf.extend_from_slice(&[
        0xFD,
        len as u8,
        0,
        0,
        sequence,
        SYSTEM_ID,
        COMPONENT_ID,
        id[0],
        id[1],
        id[2],
    ]);
    buf.extend_from_slice(&payload[..len]);
    let crc = calculate_crc(&buf[1..], COMMAND_ACK_DATA::EXTRA_CRC);
    buf.extend_from_slice(&crc.to_le_bytes());
    buf.len()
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
    let mut ground = Ground::new(
        config.home,
        config.params,
        config.mission,
        config.rates,
        config.min_altitude_m,
    );
    let start = Instant::now();
    let mut sequence = 0u8;
    let mut frame = Vec::with_capacity(300);
    let mut inbound = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        let mut out = Out::default();
        inbound.clear();
        let now_s = start.elapsed().as_secs_f64();
        transport.receive(now_s, &mut stats, &mut inbound);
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
            ground.snapshot(s);
        }
        ground.tick(now_s, &mut out);
        ground.streams(now_s, &mut out);
        for c in out.commands.drain(..) {
            if end.commands.push(c).is_err() {
                stats.commands_dropped += 1;
            }
        }
        for ack in &out.acks {
            encode_ack(ack, sequence, &mut frame);
            transport.send(&frame, &mut stats);
            stats.sent += 1;
            sequence = sequence.wrapping_add(1);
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
    use mavlink::common::{HEARTBEAT_DATA, MavAutopilot, MavResult, MavType};

    fn hb() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GCS,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            ..Default::default()
        })
    }

    fn bodies(out: &[Received]) -> Vec<Inbound> {
        out.iter().map(|r| r.body.clone()).collect()
    }

    #[test]
    fn frames_decode_back_and_garbage_is_skipped() {
        let mut frame = Vec::new();
        let n = encode(&hb(), 7, &mut frame);
        assert_eq!(n, frame.len());
        // MAVLink 2: 0xFD, the payload's length, flags, sequence 7, system 1, component 1.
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
        decode(&bytes, false, &mut out);
        assert_eq!(bodies(&out), vec![Inbound::Mav(hb()), Inbound::Mav(hb())]);
        assert_eq!(
            out[0].from,
            Sender {
                system: 1,
                component: 1
            }
        );
    }

    #[test]
    fn a_datagram_resyncs_after_a_false_start_and_is_read_whole() {
        let mut frame = Vec::new();
        encode(&hb(), 0, &mut frame);
        // A false start byte claiming a 255-byte payload, then 300 frames (over 4 kB).
        let mut bytes = vec![0xFD, 0xFF, 0x00];
        for _ in 0..300 {
            bytes.extend_from_slice(&frame);
        }
        assert!(bytes.len() > 2048);
        let mut out = Vec::new();
        decode(&bytes, true, &mut out);
        assert_eq!(out.len(), 300);
        // In a stream the same bytes wait for the rest of the false frame instead.
        let mut out = Vec::new();
        assert_eq!(decode(&bytes[..200], false, &mut out), 0);
    }

    #[test]
    fn an_ack_of_any_command_number_decodes_in_the_common_set() {
        let mut buf = Vec::new();
        for (command, to) in [(31_999u16, (255, 190)), (400, (0, 0))] {
            let ack = Ack {
                command,
                result: MavResult::MAV_RESULT_UNSUPPORTED,
                to: Sender {
                    system: to.0,
                    component: to.1,
                },
            };
            encode_ack(&ack, 3, &mut buf);
            let mut reader = PeekReader::new(&buf[..]);
            let raw = read_any_raw_message::<MavMessage, _>(&mut reader).unwrap();
            assert_eq!(raw.message_id(), COMMAND_ACK_DATA::ID);
            let p = raw.payload();
            let mut full = [0u8; 10];
            full[..p.len()].copy_from_slice(p);
            assert_eq!(u16::from_le_bytes([full[0], full[1]]), command);
            assert_eq!(full[2], MavResult::MAV_RESULT_UNSUPPORTED as u8);
            assert_eq!((full[8], full[9]), to);
        }
        // A known command decodes whole.
        let ack = Ack {
            command: 400,
            result: MavResult::MAV_RESULT_DENIED,
            to: Sender {
                system: 255,
                component: 190,
            },
        };
        encode_ack(&ack, 3, &mut buf);
        let mut reader = PeekReader::new(&buf[..]);
        let (_, m) = mavlink::read_any_msg::<MavMessage, _>(&mut reader).unwrap();
        let MavMessage::COMMAND_ACK(a) = m else {
            panic!("{m:?}")
        };
        assert_eq!(
            a.command,
            mavlink::common::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM
        );
        assert_eq!(a.result, MavResult::MAV_RESULT_DENIED);
        assert_eq!((a.target_system, a.target_component), (255, 190));
    }
}

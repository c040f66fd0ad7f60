//! Where the ground link goes, as MAVLink tools spell it: `udpout:HOST:PORT` (send to a ground
//! station listening there: QGroundControl and Mission Planner listen on 127.0.0.1:14550),
//! `udpin:HOST:PORT` (listen there and answer whoever sends), `serial:DEVICE:BAUD` (a telemetry
//! radio, e.g. `serial:/dev/ttyUSB0:57600`).

use std::net::{SocketAddr, ToSocketAddrs};

/// The default: QGroundControl on this machine.
pub const DEFAULT_URL: &str = "udpout:127.0.0.1:14550";

/// A parsed link address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkUrl {
    /// Send to this address (and take what it sends back).
    UdpOut(SocketAddr),
    /// Listen on this address; answer the last sender.
    UdpIn(SocketAddr),
    /// A serial device at a baud rate.
    Serial {
        /// The device path.
        device: String,
        /// Baud rate.
        baud: u32,
    },
}

/// A link address that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "link address {url:?}: {message} (udpout:HOST:PORT, udpin:HOST:PORT or serial:DEVICE:BAUD)"
)]
pub struct UrlError {
    /// The address given.
    pub url: String,
    /// What is wrong.
    pub message: String,
}

impl std::str::FromStr for LinkUrl {
    type Err = UrlError;

    fn from_str(url: &str) -> Result<Self, UrlError> {
        let bad = |message: String| UrlError {
            url: url.chars().take(200).collect(),
            message,
        };
        let (scheme, rest) = url.split_once(':').ok_or_else(|| bad("no scheme".into()))?;
        let socket = |rest: &str| -> Result<SocketAddr, UrlError> {
            let (host, port) = rest.rsplit_once(':').ok_or_else(|| bad("no port".into()))?;
            let port: u16 = port
                .parse()
                .map_err(|_| bad(format!("port {port:?} is not a number within 0..=65535")))?;
            if host.is_empty() {
                return Err(bad("no host".into()));
            }
            (host, port)
                .to_socket_addrs()
                .map_err(|e| bad(format!("host {host:?}: {e}")))?
                .next()
                .ok_or_else(|| bad(format!("host {host:?} has no address")))
        };
        match scheme {
            "udpout" => {
                let a = socket(rest)?;
                if a.port() == 0 {
                    return Err(bad("udpout needs a port other than 0".into()));
                }
                Ok(LinkUrl::UdpOut(a))
            }
            "udpin" => Ok(LinkUrl::UdpIn(socket(rest)?)),
            "serial" => {
                let (device, baud) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| bad("no baud rate".into()))?;
                let baud: u32 = baud
                    .parse()
                    .ok()
                    .filter(|b| (1200..=4_000_000).contains(b))
                    .ok_or_else(|| bad(format!("baud {baud:?} is not within 1200..=4000000")))?;
                if device.is_empty() {
                    return Err(bad("no device".into()));
                }
                Ok(LinkUrl::Serial {
                    device: device.into(),
                    baud,
                })
            }
            other => Err(bad(format!("unknown scheme {other:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_parse_and_bad_ones_say_why() {
        assert_eq!(
            DEFAULT_URL.parse::<LinkUrl>().unwrap(),
            LinkUrl::UdpOut("127.0.0.1:14550".parse().unwrap())
        );
        assert_eq!(
            "udpin:0.0.0.0:14551".parse::<LinkUrl>().unwrap(),
            LinkUrl::UdpIn("0.0.0.0:14551".parse().unwrap())
        );
        assert_eq!(
            "serial:/dev/ttyUSB0:57600".parse::<LinkUrl>().unwrap(),
            LinkUrl::Serial {
                device: "/dev/ttyUSB0".into(),
                baud: 57600
            }
        );
        for (url, why) in [
            ("tcp:1.2.3.4:5", "unknown scheme \"tcp\""),
            ("udpout:127.0.0.1:99999", "port \"99999\""),
            ("udpout:127.0.0.1:0", "other than 0"),
            ("udpout:127.0.0.1", "no port"),
            ("serial:/dev/ttyUSB0:nan", "baud \"nan\""),
            ("serial:/dev/ttyUSB0:0", "baud \"0\""),
            ("nothing", "no scheme"),
            ("udpin::14550", "no host"),
        ] {
            let e = url.parse::<LinkUrl>().unwrap_err().to_string();
            assert!(e.contains(why), "{url}: {e}");
        }
    }
}

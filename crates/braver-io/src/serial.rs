//! Serial transport: a small non-blocking byte-port trait the control loop polls, implemented
//! for real serial ports (the `serialport` crate, without its udev enumeration).
//!
//! [`BytePort::poll_read`] returns at once with whatever bytes have arrived (possibly none);
//! the loop hands them to a parser. Writes are for the short start-up commands.

use std::io::{Read, Write};
use std::time::Duration;

/// Errors of a byte port.
#[derive(Debug, thiserror::Error)]
pub enum PortError {
    /// Opening or configuring the port failed.
    #[error("serial port {path}: {source}")]
    Open {
        /// Port path.
        path: String,
        /// Cause.
        #[source]
        source: serialport::Error,
    },
    /// The port failed (e.g. a USB adapter unplugged).
    #[error("serial port: {0}")]
    Serial(#[from] serialport::Error),
    /// Reading or writing failed.
    #[error("serial I/O: {0}")]
    Io(#[from] std::io::Error),
}

/// A source and sink of bytes that never blocks the reader.
pub trait BytePort {
    /// Copies the bytes already received (at most `buf.len()`) into `buf` and returns how many;
    /// 0 when nothing has arrived. Never waits.
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError>;
    /// Writes all of `data` (start-up commands; may wait for the UART to drain).
    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError>;
    /// Writes all of `data` into the port's output buffer without waiting for it to be sent
    /// (a cycle's actuator command: a few bytes into the kernel's 4 KiB tty buffer, which only
    /// fills if the far end stops reading). By default the same as [`BytePort::write_all`].
    fn write_nowait(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.write_all(data)
    }
}

/// A serial port in 8N1 with no flow control.
pub struct SerialPort {
    port: Box<dyn serialport::SerialPort>,
}

impl std::fmt::Debug for SerialPort {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialPort")
            .field("name", &self.port.name())
            .finish_non_exhaustive()
    }
}

impl SerialPort {
    /// Opens `path` at `baud` (8N1, no flow control).
    pub fn open(path: &str, baud: u32) -> Result<SerialPort, PortError> {
        let port = serialport::new(path, baud)
            .data_bits(serialport::DataBits::Eight)
            .parity(serialport::Parity::None)
            .stop_bits(serialport::StopBits::One)
            .flow_control(serialport::FlowControl::None)
            .timeout(Duration::ZERO)
            .open()
            .map_err(|source| PortError::Open {
                path: path.to_string(),
                source,
            })?;
        Ok(SerialPort { port })
    }

    /// Opens an RC receiver's port at its protocol's line settings: S.BUS 100 000 baud 8E2
    /// (the line must reach the UART uninverted: [`crate::sbus`]), CRSF 420 000 baud 8N1.
    pub fn open_rc(path: &str, protocol: crate::rc::RcProtocol) -> Result<SerialPort, PortError> {
        let (parity, stop) = match protocol {
            crate::rc::RcProtocol::Sbus => (serialport::Parity::Even, serialport::StopBits::Two),
            crate::rc::RcProtocol::Crsf => (serialport::Parity::None, serialport::StopBits::One),
        };
        let port = serialport::new(path, protocol.baud())
            .data_bits(serialport::DataBits::Eight)
            .parity(parity)
            .stop_bits(stop)
            .flow_control(serialport::FlowControl::None)
            .timeout(Duration::ZERO)
            .open()
            .map_err(|source| PortError::Open {
                path: path.to_string(),
                source,
            })?;
        Ok(SerialPort { port })
    }

    /// Wraps an already opened port (e.g. one end of a pseudo-terminal pair in tests).
    pub fn from_port(mut port: Box<dyn serialport::SerialPort>) -> SerialPort {
        // Polls never wait (see `poll_read`); only `write_all` sets a time-out for itself.
        let _ = port.set_timeout(Duration::ZERO);
        SerialPort { port }
    }

    /// Waits up to `timeout` for bytes and copies what arrived into `buf` (0: nothing in time).
    /// For an I/O thread that may block; the control loop uses [`BytePort::poll_read`].
    pub fn read_wait(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, PortError> {
        if buf.is_empty() {
            return Ok(0);
        }
        self.port.set_timeout(timeout)?;
        let result = self.port.read(buf);
        self.port.set_timeout(Duration::ZERO)?;
        match result {
            Ok(k) => Ok(k),
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock
                    || e.kind() == std::io::ErrorKind::Interrupted =>
            {
                Ok(0)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Changes the baud rate (u-blox receivers start at 9600 and can be switched).
    pub fn set_baud_rate(&mut self, baud: u32) -> Result<(), PortError> {
        Ok(self.port.set_baud_rate(baud)?)
    }
}

impl BytePort for SerialPort {
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError> {
        if buf.is_empty() {
            return Ok(0);
        }
        // With a zero time-out the read is a ppoll that returns at once, then a read of what
        // has arrived. Unlike asking FIONREAD, the poll sees a hang-up (an unplugged USB
        // adapter, a closed pseudo-terminal) and reports it as an error, so the caller can
        // reopen the port.
        match self.port.read(buf) {
            Ok(k) => Ok(k),
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock =>
            {
                Ok(0)
            }
            Err(e) => Err(e.into()),
        }
    }

    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.port.set_timeout(Duration::from_millis(100))?;
        let result = self.port.write_all(data).and_then(|()| self.port.flush());
        self.port.set_timeout(Duration::ZERO)?;
        Ok(result?)
    }

    fn write_nowait(&mut self, data: &[u8]) -> Result<(), PortError> {
        // No flush: on a tty it is tcdrain, which waits until the UART has sent every byte
        // (4 ms for a 51-byte Maestro command at 115 200 baud). With the zero time-out, a full
        // output buffer is an error rather than a wait.
        self.port.write_all(data)?;
        Ok(())
    }
}

/// An in-memory port: replays a captured byte stream `chunk` bytes per poll, and records what
/// is written. Used by the simulator and tests in place of hardware.
#[derive(Debug, Clone, Default)]
pub struct ReplayPort {
    data: Vec<u8>,
    pos: usize,
    chunk: usize,
    /// Everything written to the port.
    pub written: Vec<u8>,
}

impl ReplayPort {
    /// A port that returns `data`, at most `chunk` bytes per poll (0 means all at once).
    pub fn new(data: Vec<u8>, chunk: usize) -> Self {
        ReplayPort {
            data,
            pos: 0,
            chunk,
            written: Vec::new(),
        }
    }

    /// Appends bytes to be received.
    pub fn push(&mut self, bytes: &[u8]) {
        self.data.extend_from_slice(bytes);
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

impl BytePort for ReplayPort {
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError> {
        let limit = if self.chunk == 0 {
            usize::MAX
        } else {
            self.chunk
        };
        let n = self.remaining().min(buf.len()).min(limit);
        buf[..n].copy_from_slice(&self.data[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }

    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.written.extend_from_slice(data);
        Ok(())
    }
}

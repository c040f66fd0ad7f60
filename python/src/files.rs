//! Input files opened from Python so that Ctrl-C gets through while they block.
//!
//! Opening a FIFO for reading blocks until a writer opens it, and reading one blocks until the
//! writer writes; inside a binding that holds (or waits for) the interpreter, Python's SIGINT
//! handler only sets a flag that nobody looks at, so `Aircraft(fifo)` or `read_log(fifo)` would
//! ignore Ctrl-C for as long as the writer keeps away. A FIFO is therefore opened with
//! `O_NONBLOCK` (which returns at once), and every wait for its data is a `poll(2)` of at most
//! 100 ms with the interpreter released, after which the signal flag is checked
//! (`Python::check_signals`). Regular files never block and are read as they are.

use std::fs::File;
use std::io::{self, Read};
use std::os::fd::AsFd;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use nix::fcntl::{FcntlArg, OFlag, fcntl};
use nix::poll::{PollFd, PollFlags, PollTimeout, poll};
use pyo3::prelude::*;

/// Longest wait between two looks at Python's signal flag, ms.
const SIGNAL_CHECK_MS: u16 = 100;

/// The KeyboardInterrupt (or other exception a signal handler raised) that stopped a read,
/// kept for the binding to raise once the reader has given up.
#[derive(Clone, Default)]
pub struct Interrupt(Arc<Mutex<Option<PyErr>>>);

impl Interrupt {
    /// The exception, if a signal stopped the read.
    pub fn take(&self) -> Option<PyErr> {
        self.0.lock().map(|mut e| e.take()).unwrap_or(None)
    }

    fn set(&self, e: PyErr) {
        if let Ok(mut slot) = self.0.lock() {
            *slot = Some(e);
        }
    }
}

/// Waits until `file` (a FIFO opened with `O_NONBLOCK`) has data or its writer has gone,
/// looking at Python's signal flag every 100 ms; an error if a signal handler raised.
fn wait_readable(file: &File, interrupt: &Interrupt) -> io::Result<()> {
    loop {
        let mut fds = [PollFd::new(file.as_fd(), PollFlags::POLLIN)];
        let ready = poll(&mut fds, PollTimeout::from(SIGNAL_CHECK_MS));
        match ready {
            Ok(0) | Err(nix::errno::Errno::EINTR) => {}
            Ok(_) => return Ok(()),
            Err(e) => return Err(io::Error::from(e)),
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            interrupt.set(e);
            return Err(io::Error::other("interrupted"));
        }
    }
}

/// An input file whose reads let Ctrl-C through (see the module's doc). Reads take the
/// interpreter for a moment every 100 ms of waiting, so call them with it released
/// (`Python::detach`).
pub struct InputFile {
    file: File,
    fifo: bool,
    interrupt: Interrupt,
    /// When Python's signal flag was last looked at (a long read of a regular file looks
    /// every 100 ms too, so that Ctrl-C stops a replay of a long log).
    checked: Instant,
}

impl InputFile {
    /// Opens `path` for reading; for a FIFO, without blocking until a writer comes.
    pub fn open(path: &Path) -> io::Result<Self> {
        let fifo = std::fs::metadata(path).is_ok_and(|m| m.file_type().is_fifo());
        let mut options = std::fs::OpenOptions::new();
        options.read(true);
        if fifo {
            options.custom_flags(OFlag::O_NONBLOCK.bits());
        }
        let file = options.open(path)?;
        if fifo {
            // Reads block again from here (each after a poll that says data is there): a
            // non-blocking read of a FIFO that no writer has opened yet would be an end of file.
            fcntl(&file, FcntlArg::F_SETFL(OFlag::empty())).map_err(io::Error::from)?;
        }
        Ok(InputFile {
            file,
            fifo,
            interrupt: Interrupt::default(),
            checked: Instant::now(),
        })
    }

    /// Waits (letting Ctrl-C through) until the file has something to read: at once for a
    /// regular file; for a FIFO, until a writer has written or gone.
    pub fn wait(&self) -> io::Result<()> {
        if self.fifo {
            wait_readable(&self.file, &self.interrupt)?;
        }
        Ok(())
    }

    /// Where the exception of a signal that stopped a read is kept.
    pub fn interrupt(&self) -> Interrupt {
        self.interrupt.clone()
    }
}

impl Read for InputFile {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.wait()?;
        if self.checked.elapsed().as_millis() >= u128::from(SIGNAL_CHECK_MS) {
            self.checked = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.interrupt.set(e);
                return Err(io::Error::other("interrupted"));
            }
        }
        self.file.read(buf)
    }
}

/// The text of a configuration file (an airframe), read as the core reads it (to at most its
/// limit) with the interpreter released and Ctrl-C let through while a FIFO waits; a
/// KeyboardInterrupt if Ctrl-C was pressed.
pub fn read_text(
    py: Python<'_>,
    path: &Path,
) -> PyResult<Result<String, braver_dynamics::toml_location::FileError>> {
    let file = match InputFile::open(path) {
        Ok(f) => f,
        Err(source) => {
            return Ok(Err(braver_dynamics::toml_location::FileError::Io {
                path: path.to_path_buf(),
                source,
            }));
        }
    };
    let interrupt = file.interrupt();
    let text = py.detach(|| braver_dynamics::toml_location::read_text_from(file, path));
    match interrupt.take() {
        Some(e) => Err(e),
        None => Ok(text),
    }
}

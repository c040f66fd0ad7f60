//! The faults a hardware-in-the-loop run injects: a device silent, garbage on the GPS port, or
//! the GPS port closed and back, each over a stretch of world time (`KIND:START_S:DURATION_S`
//! on the command line).

/// What a fault interrupts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// The GPS falls silent.
    Gps,
    /// The AHRS falls silent.
    Ahrs,
    /// The Pitot sensor falls silent.
    Pitot,
    /// Random bytes on the GPS port instead of its frames.
    Garbage,
    /// The GPS port disappears (its pseudo-terminal is closed and its path removed) and comes
    /// back on the same path, as a USB adapter unplugged and plugged in again.
    Close,
}

/// One fault: a kind over a stretch of time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Fault {
    /// What it interrupts.
    pub kind: FaultKind,
    /// Start, s after the world starts.
    pub start_s: f64,
    /// Length, s.
    pub duration_s: f64,
}

impl std::str::FromStr for Fault {
    type Err = String;

    /// `KIND:START_S:DURATION_S`, e.g. `gps:5:3`.
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<_> = s.split(':').collect();
        let [kind, start, duration] = parts[..] else {
            return Err(format!("a fault is KIND:START_S:DURATION_S, got {s:?}"));
        };
        let kind = match kind {
            "gps" => FaultKind::Gps,
            "ahrs" => FaultKind::Ahrs,
            "pitot" => FaultKind::Pitot,
            "garbage" => FaultKind::Garbage,
            "close" => FaultKind::Close,
            k => {
                return Err(format!(
                    "unknown fault kind {k:?} (gps, ahrs, pitot, garbage, close)"
                ));
            }
        };
        let num = |x: &str, name: &str| -> Result<f64, String> {
            x.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (0.0..=3600.0).contains(v))
                .ok_or_else(|| {
                    format!("fault {name} must be a number of seconds within 0..=3600, got {x:?}")
                })
        };
        Ok(Fault {
            kind,
            start_s: num(start, "start")?,
            duration_s: num(duration, "duration")?,
        })
    }
}

impl Fault {
    /// Whether the fault is on at world time `t_s`.
    pub(super) fn active(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.start_s + self.duration_s
    }
}

//! What a hardware-in-the-loop run gives: the child's report and transitions, the world's view
//! of the outputs and of its own timing, the hold errors and the true flight; or why it failed.

use std::path::PathBuf;

/// A failsafe transition the child reported.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transition {
    /// World time, s: the child's loop time plus its loop's start after the world's.
    pub t_s: f64,
    /// What happened.
    pub kind: String,
    /// The source, if any.
    pub source: Option<String>,
    /// The event's figure (e.g. the RC mode's number), if it has one.
    #[serde(default)]
    pub value: Option<f64>,
}

/// What a run gave.
#[derive(Debug, Clone, serde::Serialize)]
pub struct HilReport {
    /// Seconds the world ran.
    pub duration_s: f64,
    /// Control cycles the child ran (0 after SIGKILL: it could not report).
    pub cycles: u64,
    /// The child's loop rate, Hz.
    pub rate_hz: f64,
    /// Cycles whose work ended past the next deadline.
    pub overruns: u64,
    /// The child's wake-up lateness, 99th percentile, µs.
    pub lateness_p99_us: f64,
    /// The child's report (cycles, rate, overruns, timing), as it printed it; null after SIGKILL.
    pub fly: serde_json::Value,
    /// Every transition the child reported.
    pub transitions: Vec<Transition>,
    /// Actuator commands the world decoded.
    pub commands_received: u64,
    /// The last pulses the world received per channel, µs.
    pub last_pulses_us: Vec<f64>,
    /// The safe pulses of the configuration (motor minimum, surfaces at trim), µs.
    pub safe_pulses_us: Vec<f64>,
    /// Time from the stopping signal until the actuator port carried the safe outputs, ms
    /// (`None`: not within 0.5 s).
    pub safe_after_stop_ms: Option<f64>,
    /// The world's own worst lag behind real time at a control instant, ms: its sensor bytes
    /// were that late (a loaded machine starving the world, not the child).
    pub world_lag_max_ms: f64,
    /// Control instants at which the world lagged more than 100 ms.
    pub world_late_instants: u64,
    /// World time of the first actuator command from the child, s: its start-up (loading,
    /// opening the ports, the first frames) ends about then.
    pub first_command_s: Option<f64>,
    /// Hold errors over the last min(5 s, duration): rms altitude error (m), rms bank (deg),
    /// rms airspeed error (m/s).
    pub hold_rms_altitude_error_m: f64,
    /// See above.
    pub hold_rms_bank_deg: f64,
    /// See above.
    pub hold_rms_airspeed_error_mps: f64,
    /// The world's true flight at 10 Hz (left out of the JSON report).
    #[serde(skip)]
    pub trace: Vec<TracePoint>,
    /// The child's flight log.
    pub log_path: PathBuf,
    /// The child's standard error.
    pub fly_stderr: String,
}

/// The world's true state at an instant of a hardware-in-the-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// World time, s.
    pub t_s: f64,
    /// Altitude above home, m.
    pub altitude_m: f64,
    /// Euler angles (ψ, θ, φ), rad.
    pub euler_rad: [f64; 3],
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum HilError {
    /// Setting up failed.
    #[error("hil: {0}")]
    Setup(String),
    /// The world could not start.
    #[error(transparent)]
    Sim(#[from] crate::config::SimError),
    /// The child failed.
    #[error("braver fly exited with {status}: {stderr}")]
    Child {
        /// Its exit status.
        status: String,
        /// Its standard error.
        stderr: String,
    },
}

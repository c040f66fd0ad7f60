//! What a simulation is asked to fly and what it gives back: the configuration of one flight
//! ([`SimConfig`], the default being the main job), who flies ([`Pilot`]), the samples recorded
//! at the control rate, and why a run stops early.

use crate::pilot::range::RangeLoop;
use crate::pilot::schedule::Schedule;
use crate::world::airframe::WorldAirframe;
use crate::world::disturbance::Disturbance;
use crate::world::sensors::SensorModel;
use braver_dynamics::multistep::Integrator;
use braver_dynamics::{DynamicsError, State, TrimError};
use braver_flight::core::cycle::CycleRecord;
use braver_flight::core::health::Event;
use braver_flight::core::mission::Mission;
use braver_flight::core::nav::NavCounters;
use braver_flight::{Gains, Mode};
use braver_io::Counters;
use nalgebra::Vector3;

/// The longest simulation whose samples are kept in memory, s (about 200 bytes per control
/// cycle, so an hour at 100 Hz is 72 MB): `braver.simulate`, `Simulator.run` per call, Monte
/// Carlo runs.
pub const MAX_DURATION_S: f64 = 3600.0;
/// The longest simulation, s (a week): `braver sim` streams its samples to the log, the CSV
/// file and the summary's accumulators ([`crate::run::run_streamed`]), so its memory does not
/// grow with the duration.
pub const MAX_STREAMED_DURATION_S: f64 = 604_800.0;

/// How the airplane is flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pilot {
    /// Controls frozen at trim.
    OpenLoop,
    /// The flight controller in a mode.
    Controller(Mode),
}

/// A simulation to run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Length of the run, s.
    pub duration_s: f64,
    /// Physics rate, Hz.
    pub physics_rate_hz: u32,
    /// Control rate, Hz (divides the physics rate).
    pub control_rate_hz: u32,
    /// How the physics steps (RK4 unless asked).
    pub integrator: Integrator,
    /// Trim airspeed, m/s.
    pub airspeed_mps: f64,
    /// Initial bank away from trim, rad.
    pub initial_roll_rad: f64,
    /// Initial pitch away from trim, rad.
    pub initial_pitch_offset_rad: f64,
    /// Mean wind in NED, m/s.
    pub wind_ned_mps: Vector3<f64>,
    /// Dryden turbulence: wind speed at 20 ft, m/s (none if `None`).
    pub turbulence_w20_mps: Option<f64>,
    /// Seed of the turbulence.
    pub seed: u64,
    /// Fly the rotational gusts p_g, q_g, r_g of MIL-F-8785C too. Off by default. The paper's
    /// law cancels the airframe's roll damping with the measured (inertial) rate, so the gust's
    /// damping moment meets only the law's 4.8 1/s of damping: the main job's rms bank over its
    /// last 5 s was 8.4° with them; the natural-damping law leaves the airplane its 30 1/s,
    /// 0.93° (0.36° without them); measured before the pitch and yaw gust rates took the
    /// frozen field's signs (docs/scenarios.md).
    pub rotational_gusts: bool,
    /// Initial altitude above the origin, m (also the Dryden altitude).
    pub altitude_m: f64,
    /// Who flies.
    pub pilot: Pilot,
    /// Simulated sensors and their error model; `None` gives the controller the true state.
    pub sensors: Option<SensorModel>,
    /// The flight controller's gains.
    pub gains: Gains,
    /// The mission flown in auto (about the simulator's home, [`braver_flight::Home::default`]).
    pub mission: Option<Mission>,
    /// The simulated airplane, if it is not the controller's model.
    pub world: WorldAirframe,
    /// Set-point or open-loop control steps over time.
    pub schedule: Schedule,
    /// Wind added to the mean and the turbulence: a sine perturbation, discrete gusts.
    pub disturbance: Disturbance,
    /// The run ends when the airplane's altitude falls below this, m (`f64::NEG_INFINITY`:
    /// no ground).
    pub ground_altitude_m: f64,
    /// The navigation estimator's tuning and what the controller flies of it.
    pub estimator: braver_flight::core::estimator::EstimatorConfig,
    /// The paper's range loop setting the throttle (a scenario's `mode = "range"`), with the
    /// controller holding the attitude.
    pub range: Option<RangeLoop>,
}

/// One recorded instant (at the control rate).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Position north, east, down, m.
    pub pos_ned_m: [f64; 3],
    /// Euler angles (ψ, θ, φ), rad.
    pub euler_rad: [f64; 3],
    /// Body rates, rad/s.
    pub omega_body_radps: [f64; 3],
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Aileron, elevator, rudder, rad.
    pub surfaces_rad: [f64; 3],
    /// Throttle.
    pub throttle: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Wind in NED at this instant, m/s.
    pub wind_ned_mps: [f64; 3],
    /// What the controller was given: Euler angles, rad.
    pub est_euler_rad: [f64; 3],
    /// What the controller was given: altitude, m.
    pub est_altitude_m: f64,
    /// What the controller was given: airspeed, m/s.
    pub est_airspeed_mps: f64,
    /// The navigation estimator's wind north, east, m/s (NaN before it starts, and without
    /// sensors).
    pub est_wind_ne_mps: [f64; 2],
}

/// A number of a [`Sample`] by the name every table of samples gives it (the CSV file of
/// `braver sim --csv`, Python's arrays).
pub type SampleColumn = (&'static str, fn(&Sample) -> f64);

/// Every number of a [`Sample`], in the order the tables of samples give them: the one list of
/// sample columns.
pub const SAMPLE_COLUMNS: [SampleColumn; 28] = [
    ("t_s", |s| s.t_s),
    ("north_m", |s| s.pos_ned_m[0]),
    ("east_m", |s| s.pos_ned_m[1]),
    ("down_m", |s| s.pos_ned_m[2]),
    ("yaw_rad", |s| s.euler_rad[0]),
    ("pitch_rad", |s| s.euler_rad[1]),
    ("roll_rad", |s| s.euler_rad[2]),
    ("p_radps", |s| s.omega_body_radps[0]),
    ("q_radps", |s| s.omega_body_radps[1]),
    ("r_radps", |s| s.omega_body_radps[2]),
    ("airspeed_mps", |s| s.airspeed_mps),
    ("alpha_rad", |s| s.alpha_rad),
    ("beta_rad", |s| s.beta_rad),
    ("aileron_rad", |s| s.surfaces_rad[0]),
    ("elevator_rad", |s| s.surfaces_rad[1]),
    ("rudder_rad", |s| s.surfaces_rad[2]),
    ("throttle", |s| s.throttle),
    ("thrust_n", |s| s.thrust_n),
    ("wind_n_mps", |s| s.wind_ned_mps[0]),
    ("wind_e_mps", |s| s.wind_ned_mps[1]),
    ("wind_d_mps", |s| s.wind_ned_mps[2]),
    ("est_yaw_rad", |s| s.est_euler_rad[0]),
    ("est_pitch_rad", |s| s.est_euler_rad[1]),
    ("est_roll_rad", |s| s.est_euler_rad[2]),
    ("est_altitude_m", |s| s.est_altitude_m),
    ("est_airspeed_mps", |s| s.est_airspeed_mps),
    ("est_wind_n_mps", |s| s.est_wind_ne_mps[0]),
    ("est_wind_e_mps", |s| s.est_wind_ne_mps[1]),
];

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The configuration cannot be run.
    #[error("invalid simulation: {0}")]
    Config(String),
    /// The airframe has no trim at the requested airspeed.
    #[error("cannot start: {0}")]
    Trim(#[from] TrimError),
    /// The airplane hit the ground; the samples up to then are kept (none when streamed).
    #[error("hit the ground at t = {t_s:.2} s")]
    Ground {
        /// When, s.
        t_s: f64,
        /// Everything recorded before.
        samples: Vec<Sample>,
    },
    /// The caller asked to stop; the samples up to then are kept (none when streamed).
    #[error("interrupted at t = {t_s:.2} s")]
    Interrupted {
        /// When, s.
        t_s: f64,
        /// Everything recorded before.
        samples: Vec<Sample>,
    },
    /// The state diverged; the samples up to then are kept (none when streamed). The cause
    /// names the time and the last finite state.
    #[error("{source}")]
    Diverged {
        /// The cause, with the last finite state.
        source: DynamicsError,
        /// Everything recorded before.
        samples: Vec<Sample>,
    },
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// The trim the run started from.
    pub trim: braver_dynamics::trim::Trim,
    /// Samples at the control rate.
    pub samples: Vec<Sample>,
    /// The final state.
    pub final_state: State,
    /// What the navigator used (zero without sensors).
    pub nav: NavCounters,
    /// Framing counters of the GPS and AHRS parsers (zero without sensors).
    pub parsers: (Counters, Counters),
    /// Health and failsafe transitions, in order.
    pub events: Vec<Event>,
}

/// One control cycle of a simulation, handed to an observer (e.g. a flight log): the core's
/// record and the true state.
#[derive(Debug, Clone, Copy)]
pub struct ControlTick<'a> {
    /// What the flight core saw and decided.
    pub record: CycleRecord<'a>,
    /// The true state.
    pub state: &'a State,
}

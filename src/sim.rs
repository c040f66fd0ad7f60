//! The closed-loop simulator: the 6-DOF model of `braver-dynamics` flown by the
//! [`braver_flight::FlightController`], with wind and Dryden turbulence.
//!
//! Physics runs at a fixed step (1 kHz by default), the controller at its own rate (100 Hz),
//! which must divide the physics rate; time is an integer count of nanoseconds, never an
//! accumulated float. With sensors on (the default), the true state is turned into the bytes of
//! the GPS, the AHRS and the Pitot sensor by braver-io's encoders ([`crate::sensors`]) and read
//! back through the flight parsers by the [`braver_flight::nav::Navigator`]; the controller flies on that estimate.
//! With sensors off it sees the true state. Either way the controller runs inside the onboard
//! library's one control cycle ([`braver_flight::FlightCore`]), the same as in `braver fly` and replay. A state
//! that diverges stops the run with the last finite state; the samples recorded so far are kept
//! in the error.

use crate::disturbance::Disturbance;
use crate::schedule::Schedule;
use crate::sensors::{SensorModel, Truth};
use crate::simulator::Simulator;
use crate::world::World;
use braver_dynamics::frames::Euler;
use braver_dynamics::multistep::Integrator;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::wind::{Dryden, DrydenParams, WindModel};
use braver_dynamics::{Aircraft, Controls, DynamicsError, Environment, Loads, State, TrimError};
use braver_flight::cycle::{AIR_TEMPERATURE_K, CycleRecord};
use braver_flight::health::Event;
use braver_flight::mission::Mission;
use braver_flight::nav::NavCounters;
use braver_flight::{Gains, Measurement, Mode};
use braver_io::Counters;
use nalgebra::{UnitQuaternion, Vector3};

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
    /// 0.93° (0.36° without them).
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
    pub world: World,
    /// Set-point or open-loop control steps over time.
    pub schedule: Schedule,
    /// Wind added to the mean and the turbulence: a sine perturbation, discrete gusts.
    pub disturbance: Disturbance,
    /// The run ends when the airplane's altitude falls below this, m (`f64::NEG_INFINITY`:
    /// no ground).
    pub ground_altitude_m: f64,
    /// The navigation estimator's tuning and what the controller flies of it.
    pub estimator: braver_flight::estimator::EstimatorConfig,
    /// The paper's range loop setting the throttle (a scenario's `mode = "range"`), with the
    /// controller holding the attitude.
    pub range: Option<crate::range_pilot::RangeLoop>,
}

impl Default for SimConfig {
    /// The main job: the Braver at 7 m/s, upset by 30° of bank and 10° of pitch, in light
    /// turbulence, recovered and held in cruise by the flight controller for 30 s.
    fn default() -> Self {
        Self {
            duration_s: 30.0,
            physics_rate_hz: 1000,
            control_rate_hz: 100,
            integrator: Integrator::Rk4,
            airspeed_mps: 7.0,
            initial_roll_rad: 30f64.to_radians(),
            initial_pitch_offset_rad: 10f64.to_radians(),
            wind_ned_mps: Vector3::zeros(),
            turbulence_w20_mps: Some(3.0),
            seed: 1,
            rotational_gusts: false,
            altitude_m: 50.0,
            pilot: Pilot::Controller(Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: 0.0,
                airspeed_mps: 7.0,
            }),
            sensors: Some(SensorModel::default()),
            gains: Gains::default(),
            mission: None,
            world: World::default(),
            schedule: Schedule::default(),
            disturbance: Disturbance::default(),
            ground_altitude_m: 0.0,
            estimator: Default::default(),
            range: None,
        }
    }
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

/// The start of a flight: the trim, the upset state, and the wind (mean and Dryden, seeded)
/// stepped at the physics rate.
pub fn start(
    aircraft: &Aircraft,
    config: &SimConfig,
) -> Result<(braver_dynamics::trim::Trim, State, WindModel), SimError> {
    let t = trim(
        aircraft,
        &TrimRequest {
            airspeed_mps: config.airspeed_mps,
            flight_path_rad: 0.0,
            altitude_m: config.altitude_m,
        },
    )?;
    let state = upset(t.state, config);
    let dt_s = 1.0 / f64::from(config.physics_rate_hz.max(1));
    let wind = WindModel {
        mean_ned_mps: config.wind_ned_mps,
        turbulence: config.turbulence_w20_mps.map(|w20| {
            Dryden::new(
                DrydenParams {
                    wind_speed_at_20ft_mps: w20,
                    altitude_m: config.altitude_m,
                    airspeed_mps: config.airspeed_mps,
                    wing_span_m: aircraft.airframe().wing.span_m,
                },
                dt_s,
                config.seed,
            )
        }),
    };
    Ok((t, state, wind))
}

/// A trimmed state turned by the configuration's upset: its bank, and its pitch offset from
/// the trim pitch.
pub fn upset(mut state: State, config: &SimConfig) -> State {
    let eta0 = state.euler();
    let upset = UnitQuaternion::from_euler_angles(
        config.initial_roll_rad,
        eta0[1] + config.initial_pitch_offset_rad,
        eta0[0],
    );
    state.q_body_to_ned = upset.into_inner();
    state
}

/// The air of the next physics step at `t_s`: the wind, the added disturbance, and the
/// rotational gusts if asked for.
#[inline]
pub fn environment(wind: &mut WindModel, config: &SimConfig, t_s: f64) -> Environment {
    let env = wind.step();
    // Built whole rather than patched field by field in place: the patching compiled to
    // overlapping partial stores that the load of the result waited on (a store-forwarding
    // stall, 9 % of a bare flight's time).
    let wind_ned_mps = if config.disturbance.is_none() {
        env.wind_ned_mps
    } else {
        env.wind_ned_mps + config.disturbance.wind_ned_mps(t_s)
    };
    let gust_rates_body_radps = if config.rotational_gusts {
        env.gust_rates_body_radps
    } else {
        Vector3::zeros()
    };
    Environment {
        wind_ned_mps,
        gust_rates_body_radps,
    }
}

/// What the sensors measure of `state` at `time_ns`.
pub fn truth(
    aircraft: &Aircraft,
    state: &State,
    controls: &Controls,
    env: &Environment,
    time_ns: u64,
) -> Truth {
    InstantTruth::of(aircraft, state, controls, env).truth(aircraft, state, time_ns)
}

/// What a control instant derives from the true state once, for the sensors (or the truth
/// measurement), the controller and the sample alike: the loads and the two attitude forms
/// each need.
pub(crate) struct InstantTruth {
    pub loads: Loads,
    pub euler_rad: Euler,
    pub vel_ned_mps: Vector3<f64>,
}

impl InstantTruth {
    pub fn of(aircraft: &Aircraft, state: &State, controls: &Controls, env: &Environment) -> Self {
        Self {
            loads: aircraft.loads(state, controls, env),
            euler_rad: state.euler(),
            vel_ned_mps: state.vel_ned_mps(),
        }
    }

    /// What the sensors measure.
    pub fn truth(&self, aircraft: &Aircraft, state: &State, time_ns: u64) -> Truth {
        Truth {
            time_ns,
            pos_ned_m: state.pos_ned_m,
            vel_ned_mps: self.vel_ned_mps,
            euler_rad: self.euler_rad,
            omega_body_radps: state.omega_body_radps,
            specific_force_body_mps2: self.loads.force_body_n / aircraft.mass_kg(),
            dynamic_pressure_pa: self.loads.dynamic_pressure_pa,
            temperature_k: AIR_TEMPERATURE_K,
        }
    }
}

/// Runs a simulation of `aircraft`, keeping its samples (at most
/// [`MAX_DURATION_S`](crate::sim_options::MAX_DURATION_S) of them; stream a longer flight with
/// [`run_streamed`]).
pub fn run(aircraft: &Aircraft, config: &SimConfig) -> Result<SimResult, SimError> {
    run_observed(aircraft, config, |_| {})
}

/// Runs a simulation, calling `observer` after every control cycle.
pub fn run_observed(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
) -> Result<SimResult, SimError> {
    run_interruptible(aircraft, config, observer, || false)
}

/// Runs a simulation, calling `observer` after every control cycle and `interrupted` every
/// simulated second; when it returns true the run stops with [`SimError::Interrupted`] (a
/// Ctrl-C from Python), keeping the samples so far.
pub fn run_interruptible(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
    interrupted: impl FnMut() -> bool,
) -> Result<SimResult, SimError> {
    run_kept(aircraft, config, observer, &mut Interruptible(interrupted))
}

/// Runs a simulation with `hooks` in its loop, keeping its samples: at most
/// [`MAX_DURATION_S`](crate::sim_options::MAX_DURATION_S) of flight, since they are held in
/// memory.
pub fn run_kept(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
    hooks: &mut impl RunHooks,
) -> Result<SimResult, SimError> {
    let limit_s = crate::sim_options::MAX_DURATION_S;
    if !(config.duration_s.is_finite() && config.duration_s > 0.0 && config.duration_s <= limit_s) {
        return Err(SimError::Config(format!(
            "duration_s must be within (0, {limit_s}] s when the samples are kept in memory \
             (stream a longer flight: `braver sim --log/--csv`, or braver.Simulator.run in \
             chunks), got {} s",
            config.duration_s
        )));
    }
    let per_control = u64::from(config.physics_rate_hz / config.control_rate_hz.max(1)).max(1);
    let steps = (config.duration_s * f64::from(config.physics_rate_hz)).round() as u64;
    let mut samples = Vec::with_capacity((steps / per_control + 1) as usize);
    match run_streamed(aircraft, config, observer, hooks, |s| samples.push(*s)) {
        Ok(mut result) => {
            result.samples = samples;
            Ok(result)
        }
        Err(e) => Err(e.with_samples(samples)),
    }
}

/// What the loop of a run calls beside the physics: a Ctrl-C check, a ground link, a
/// wall-clock pacer. Each has a do-nothing default.
pub trait RunHooks {
    /// Asked once a simulated second; true stops the run with [`SimError::Interrupted`].
    fn interrupted(&mut self) -> bool {
        false
    }
    /// Before the control cycle at `t_ns` (ground commands are applied here).
    fn before_cycle(&mut self, _sim: &mut Simulator, _t_ns: u64) {}
    /// After the control cycle's physics step.
    fn after_cycle(&mut self, _sim: &Simulator) {}
}

/// Hooks that only ask a closure whether to stop.
struct Interruptible<F>(F);

impl<F: FnMut() -> bool> RunHooks for Interruptible<F> {
    fn interrupted(&mut self) -> bool {
        (self.0)()
    }
}

/// No hooks.
impl RunHooks for () {}

/// Runs a simulation in fixed memory: each sample goes to `on_sample` as it is made and none is
/// kept (the result's `samples` and an error's are empty), so a flight of any length up to
/// [`MAX_STREAMED_DURATION_S`](crate::sim_options::MAX_STREAMED_DURATION_S) can be written to
/// a log or a CSV file and measured ([`crate::metrics::MetricsAccumulator`]). The one loop of
/// every run: [`run_kept`] and the linked run ([`crate::sim_link`]) are this with a sink and
/// hooks.
pub fn run_streamed(
    aircraft: &Aircraft,
    config: &SimConfig,
    mut observer: impl FnMut(&ControlTick<'_>),
    hooks: &mut impl RunHooks,
    mut on_sample: impl FnMut(&Sample),
) -> Result<SimResult, SimError> {
    let limit_s = crate::sim_options::MAX_STREAMED_DURATION_S;
    if !(config.duration_s.is_finite() && config.duration_s > 0.0 && config.duration_s <= limit_s) {
        return Err(SimError::Config(format!(
            "duration_s must be within (0, {limit_s}] s, got {} s",
            config.duration_s
        )));
    }
    let mut sim = Simulator::new(aircraft, config)?;
    let rate = u64::from(config.physics_rate_hz);
    let steps = (config.duration_s * rate as f64).round() as u64;
    let per_control = u64::from(config.physics_rate_hz / config.control_rate_hz);
    for k in 0..steps {
        if k % rate == 0 && k > 0 && hooks.interrupted() {
            return Err(SimError::Interrupted {
                t_s: sim.time_s(),
                samples: Vec::new(),
            });
        }
        let control = k % per_control == 0;
        if control {
            hooks.before_cycle(&mut sim, k * 1_000_000_000 / rate);
        }
        match sim.advance(None, &mut observer) {
            Ok(Some(s)) => on_sample(&s),
            Ok(None) => {}
            Err(source) => {
                return Err(SimError::Diverged {
                    source,
                    samples: Vec::new(),
                });
            }
        }
        if sim.state().altitude_m() < config.ground_altitude_m {
            return Err(SimError::Ground {
                t_s: sim.time_s(),
                samples: Vec::new(),
            });
        }
        if control {
            hooks.after_cycle(&sim);
        }
    }
    let (nav, parsers) = if config.sensors.is_some() {
        let (gps, ahrs) = sim.core().nav().parser_counters();
        (*sim.core().nav_counters(), (*gps, *ahrs))
    } else {
        (
            NavCounters::default(),
            (Counters::default(), Counters::default()),
        )
    };
    Ok(SimResult {
        trim: *sim.trim(),
        samples: Vec::new(),
        final_state: *sim.state(),
        nav,
        parsers,
        events: sim.events().to_vec(),
    })
}

impl SimError {
    /// The error with `samples` as the samples recorded before it.
    fn with_samples(self, kept: Vec<Sample>) -> Self {
        match self {
            SimError::Ground { t_s, .. } => SimError::Ground { t_s, samples: kept },
            SimError::Interrupted { t_s, .. } => SimError::Interrupted { t_s, samples: kept },
            SimError::Diverged { source, .. } => SimError::Diverged {
                source,
                samples: kept,
            },
            other => other,
        }
    }
}

/// The sample of a control instant. The air data and thrust of `instant` do not depend on the
/// commands, so the loads at the instant's start serve after the controller has moved them.
pub(crate) fn sample(
    t_s: f64,
    s: &State,
    c: &Controls,
    instant: &InstantTruth,
    env: &Environment,
    m: &Measurement,
) -> Sample {
    let loads = &instant.loads;
    Sample {
        t_s,
        pos_ned_m: s.pos_ned_m.into(),
        euler_rad: instant.euler_rad.into(),
        omega_body_radps: s.omega_body_radps.into(),
        airspeed_mps: loads.air.airspeed_mps,
        alpha_rad: loads.air.alpha_rad,
        beta_rad: loads.air.beta_rad,
        surfaces_rad: [c.aileron_rad, c.elevator_rad, c.rudder_rad],
        throttle: c.throttle,
        thrust_n: loads.thrust_n,
        wind_ned_mps: env.wind_ned_mps.into(),
        est_euler_rad: m.euler_rad.into(),
        est_altitude_m: m.altitude_m,
        est_airspeed_mps: m.airspeed_mps,
        est_wind_ne_mps: [f64::NAN; 2],
    }
}

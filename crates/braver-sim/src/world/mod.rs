//! The simulated world: the airplane as it truly is (which may differ from the flight
//! controller's model of it), the air it flies in, and the sensors that turn its true state into
//! the bytes the devices send.
//!
//! [`World`] holds all of it and steps it: the true state, the wind and turbulence, the
//! integrator, the sensors. Both pairings fly the same world: the [`crate::simulator`] pairs it
//! with the onboard flight core in this process, and [`crate::hil`] with a `braver fly` child
//! on pseudo-terminals.

pub mod airframe;
pub mod baro;
pub mod battery;
pub mod disturbance;
pub mod scripted;
pub mod sensor_models;
pub mod sensors;
pub mod truth;

pub use airframe::WorldAirframe;

use crate::config::{SimConfig, SimError};
use braver_dynamics::multistep::Stepper;
use braver_dynamics::trim::{Trim, TrimRequest};
use braver_dynamics::wind::WindModel;
use braver_dynamics::{Aircraft, Controls, DynamicsError, Environment, State};
use sensors::{Home, SensorBytes, SensorSuite};
use truth::{InstantTruth, environment, start, upset};

const NS_PER_S: u64 = 1_000_000_000;

/// The seed of the sensor noise, offset from the flight's seed so that the turbulence and the
/// sensors draw from different streams.
const SENSOR_SEED_OFFSET: u64 = 0x5E45_0125;

/// The world of one flight, stepped at the physics rate.
#[derive(Debug, Clone)]
pub struct World {
    /// The simulated airplane.
    aircraft: Aircraft,
    config: SimConfig,
    state: State,
    initial_state: State,
    wind: WindModel,
    stepper: Stepper,
    sensors: Option<(SensorSuite, SensorBytes)>,
    /// The controls of the world's own trim (where a differing world has one).
    trim_controls: Controls,
    step: u64,
    dt_ns: u64,
}

impl World {
    /// The world of `config` at its start, and the trim of the controller's `model` it starts
    /// from. A world that differs from the model starts in its own trim (when it has one at
    /// that airspeed); the controller keeps the model's trim as its reference.
    pub fn new(model: &Aircraft, config: &SimConfig) -> Result<(Self, Trim), SimError> {
        if config.physics_rate_hz == 0 {
            return Err(SimError::Config("rates must be positive".into()));
        }
        let (trim, mut state, wind) = start(model, config)?;
        let aircraft = config.world.aircraft(model);
        let mut trim_controls = trim.controls;
        if !config.world.is_model() {
            let request = TrimRequest {
                airspeed_mps: config.airspeed_mps,
                flight_path_rad: 0.0,
                altitude_m: config.altitude_m,
            };
            if let Ok(t) = braver_dynamics::trim::trim(&aircraft, &request) {
                state = upset(t.state, config);
                trim_controls = t.controls;
            }
        }
        let sensors = config.sensors.map(|model| {
            let suite = SensorSuite::new(
                Home::default(),
                model,
                config.seed.wrapping_add(SENSOR_SEED_OFFSET),
            );
            (suite, SensorBytes::default())
        });
        let world = Self {
            aircraft,
            config: config.clone(),
            state,
            initial_state: state,
            wind,
            stepper: Stepper::new(config.integrator),
            sensors,
            trim_controls,
            step: 0,
            dt_ns: NS_PER_S / u64::from(config.physics_rate_hz),
        };
        Ok((world, trim))
    }

    /// The air of the step about to be taken: the wind model advances one physics step.
    pub fn air(&mut self) -> Environment {
        let t_s = self.time_s();
        environment(&mut self.wind, &self.config, t_s)
    }

    /// What the true state gives at this instant under `controls` in `env`, derived once for
    /// the sensors, the controller and the sample alike.
    pub(crate) fn instant(&self, controls: &Controls, env: &Environment) -> InstantTruth {
        InstantTruth::of(&self.aircraft, &self.state, controls, env)
    }

    /// The sensors sample this instant into their bytes ([`World::sensor_bytes`]); nothing
    /// when the world has no simulated sensors.
    pub(crate) fn sense(&mut self, instant: &InstantTruth) {
        let time_ns = self.time_ns();
        if let Some((suite, bytes)) = self.sensors.as_mut() {
            suite.sample(&instant.truth(&self.aircraft, &self.state, time_ns), bytes);
        }
    }

    /// What the sensors sent at the last instant they sampled (`None` without sensors).
    pub fn sensor_bytes(&self) -> Option<&SensorBytes> {
        self.sensors.as_ref().map(|(_, bytes)| bytes)
    }

    /// One physics step under `controls` in `env` (from [`World::air`]).
    pub fn step(&mut self, controls: &Controls, env: &Environment) -> Result<(), DynamicsError> {
        self.state = self.stepper.step(
            &self.aircraft,
            self.time_s(),
            &self.state,
            controls,
            env,
            self.dt_ns as f64 / NS_PER_S as f64,
        )?;
        self.step += 1;
        Ok(())
    }

    /// The true state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces the true state (a non-finite one is refused; the quaternion is normalised).
    pub fn set_state(&mut self, state: State) -> Result<(), SimError> {
        if !state.is_finite() || state.q_body_to_ned.norm() < 1e-9 {
            return Err(SimError::Config(
                "the state must be finite with a non-zero quaternion".into(),
            ));
        }
        self.state = state.normalized();
        // A multistep integrator's history belongs to the old trajectory.
        self.stepper.forget();
        Ok(())
    }

    /// The true state at the start.
    pub fn initial_state(&self) -> &State {
        &self.initial_state
    }

    /// The simulated airplane.
    pub fn aircraft(&self) -> &Aircraft {
        &self.aircraft
    }

    /// Whether the world simulates sensors.
    pub fn has_sensors(&self) -> bool {
        self.sensors.is_some()
    }

    /// The controls of the world's trim: the open-loop schedule's offsets are taken from them.
    pub fn trim_controls(&self) -> &Controls {
        &self.trim_controls
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// The physics step, ns.
    pub fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    /// World time, ns.
    pub fn time_ns(&self) -> u64 {
        self.step * self.dt_ns
    }

    /// World time, s.
    pub fn time_s(&self) -> f64 {
        self.time_ns() as f64 / NS_PER_S as f64
    }
}

//! The simulator a step at a time: the 6-DOF world and the onboard flight core, advanced one
//! physics step per call, either flown by the flight controller (at its control rate, on the
//! simulated sensors or the true state) or open loop on surfaces and throttle the caller sets.
//! [`crate::run()`] is a loop over [`Simulator::advance`]; Python's `braver.Simulator` is a
//! thin wrapper of this type.

use crate::config::{ControlTick, Pilot, Sample, SimConfig, SimError};
use crate::pilot::range::RangePilot;
use crate::pilot::schedule::Cursor;
use crate::world::World;
use crate::world::sensors::Home;
use crate::world::truth::InstantTruth;
use braver_dynamics::trim::Trim;
use braver_dynamics::{Aircraft, Controls, DynamicsError, Environment, State};
use braver_flight::core::cycle::{CycleInput, static_pressure_pa};
use braver_flight::core::health::Event;
use braver_flight::{CoreConfig, FlightCore, Measurement, Mode, SourceTimes, Start};

const NS_PER_S: u64 = 1_000_000_000;

/// A simulation that the caller steps: the [`World`] and the onboard flight core.
#[derive(Debug, Clone)]
pub struct Simulator {
    /// The controller's model (and the world's, unless the configuration gives another).
    aircraft: Aircraft,
    world: World,
    schedule: Cursor,
    config: SimConfig,
    trim: Trim,
    core: FlightCore,
    controls: Controls,
    per_control: u64,
    events: Vec<Event>,
    /// The paper's range loop on the throttle, when the configuration flies it.
    range: Option<RangePilot>,
}

impl Simulator {
    /// The flight of `config` (its duration is ignored here) at its start: trimmed, upset.
    pub fn new(aircraft: &Aircraft, config: &SimConfig) -> Result<Self, SimError> {
        Self::with_failsafe(aircraft, config, Default::default())
    }

    /// A simulation whose flight core flies the failsafes of `failsafe` (a battery monitor's
    /// thresholds, the GPS loss's, the Pitot checks') instead of the defaults.
    pub fn with_failsafe(
        aircraft: &Aircraft,
        config: &SimConfig,
        failsafe: braver_flight::core::health::FailsafeConfig,
    ) -> Result<Self, SimError> {
        if config.physics_rate_hz == 0 || config.control_rate_hz == 0 {
            return Err(SimError::Config("rates must be positive".into()));
        }
        if config.physics_rate_hz % config.control_rate_hz != 0 {
            return Err(SimError::Config(format!(
                "the control rate {} Hz must divide the physics rate {} Hz",
                config.control_rate_hz, config.physics_rate_hz
            )));
        }
        let (world, trim) = World::new(aircraft, config)?;
        let controls = *world.trim_controls();
        let mode = match config.pilot {
            Pilot::Controller(mode) => mode,
            // Flown by nobody: the core still reads the sensors (for the log); its commands
            // are ignored.
            Pilot::OpenLoop => Mode::Level {
                heading_rad: trim.state.euler()[0],
            },
        };
        let mut core = FlightCore::new(
            aircraft.clone(),
            trim,
            CoreConfig {
                mode,
                gains: config.gains,
                home: Home::default(),
                failsafe,
                pitot: braver_io::airspeed::Ms4525::default(),
                static_pressure_pa: static_pressure_pa(aircraft.atmosphere().density_kgpm3(0.0)),
                period_ns: NS_PER_S / u64::from(config.control_rate_hz),
                start: Start::InFlight,
                estimator: config.estimator,
                rc: None,
            },
        );
        if let Some(mission) = &config.mission {
            core.set_mission(mission);
        }
        let range = config
            .range
            .map(|r| {
                // The reference moves north at the trim's ground speed.
                RangePilot::new(
                    r,
                    aircraft,
                    f64::from(config.physics_rate_hz),
                    world.state().pos_ned_m.x,
                    config.airspeed_mps + config.wind_ned_mps.x,
                    trim.thrust_n,
                )
            })
            .transpose()
            .map_err(SimError::Config)?;
        Ok(Self {
            range,
            aircraft: aircraft.clone(),
            world,
            schedule: Cursor::default(),
            config: config.clone(),
            trim,
            core,
            controls,
            per_control: u64::from(config.physics_rate_hz / config.control_rate_hz),
            events: Vec::new(),
        })
    }

    /// Back to the start: the same trim, upset, wind seed and sensor noise seed.
    pub fn reset(&mut self) -> Result<(), SimError> {
        *self = Self::with_failsafe(&self.aircraft, &self.config, self.core.config().failsafe)?;
        Ok(())
    }

    /// One physics step. With `controls` the airplane is flown open loop on them (the flight
    /// core still reads the sensors at its rate); without, by the flight controller (or frozen
    /// at trim for the open-loop pilot). Returns the sample of a control instant, if this step
    /// began one, after handing its record to `observer`.
    pub fn advance(
        &mut self,
        controls: Option<Controls>,
        observer: &mut impl FnMut(&ControlTick<'_>),
    ) -> Result<Option<Sample>, DynamicsError> {
        let time_ns = self.world.time_ns();
        let t_s = self.world.time_s();
        let env = self.world.air();
        let mut out = None;
        if self.world.steps() % self.per_control == 0 {
            if let Pilot::Controller(_) = self.config.pilot
                && let Some(mode) =
                    self.schedule
                        .setpoints_due(&self.config.schedule, t_s, self.core.config().mode)
            {
                self.core.set_mode(mode);
            }
            let started = std::time::Instant::now();
            let on_sensors = self.world.has_sensors();
            let instant = self.world.instant(&self.controls, &env);
            self.world.sense(&instant);
            let input = match self.world.sensor_bytes() {
                None => {
                    let world = &self.world;
                    let m = truth_measurement(world.aircraft(), time_ns, world.state(), &instant);
                    self.core.cycle_measured(&m, false);
                    CycleInput {
                        t_ns: time_ns,
                        ..CycleInput::default()
                    }
                }
                Some(bytes) => {
                    let input = bytes.cycle_input(time_ns);
                    self.core.cycle(&input);
                    input
                }
            };
            match (controls, self.config.pilot) {
                (None, Pilot::Controller(_)) => self.controls = *self.core.controls(),
                (None, Pilot::OpenLoop) if !self.config.schedule.controls.is_empty() => {
                    let travel = self.world.aircraft().surface_travel_rad();
                    self.controls = self.schedule.controls_at(
                        &self.config.schedule,
                        t_s,
                        self.world.trim_controls(),
                        travel.into(),
                    );
                }
                _ => {}
            }
            if controls.is_none()
                && let Some(range) = self.range.as_mut()
            {
                let (thrust_n, throttle) = range_step(
                    range,
                    &self.aircraft,
                    &self.core,
                    self.world.state(),
                    on_sensors,
                    self.config.airspeed_mps,
                    t_s,
                );
                self.controls.throttle = throttle;
                self.core
                    .controller_mut()
                    .set_thrust_override(Some(thrust_n));
            }
            let compute_ns = started.elapsed().as_nanos() as u64;
            let mut s = sample(
                t_s,
                self.world.state(),
                &self.controls,
                &instant,
                &env,
                self.core.measurement(),
            );
            let est = self.core.nav().estimator();
            if on_sensors && est.initialised() {
                s.est_wind_ne_mps = est.wind_ne_mps().into();
            }
            out = Some(s);
            observer(&ControlTick {
                record: self.core.record(input, compute_ns, 0),
                state: self.world.state(),
            });
            while let Some(e) = self.core.pop_event() {
                self.events.push(e);
            }
        }
        if let Some(c) = controls {
            self.controls = c;
        } else if out.is_none()
            && let Some(range) = self.range.as_mut()
        {
            let (thrust_n, throttle) = range_step(
                range,
                &self.aircraft,
                &self.core,
                self.world.state(),
                self.world.has_sensors(),
                self.config.airspeed_mps,
                t_s,
            );
            self.controls.throttle = throttle;
            self.core
                .controller_mut()
                .set_thrust_override(Some(thrust_n));
        }
        self.world.step(&self.controls, &env)?;
        Ok(out)
    }

    /// The range loop's reference at `t_s` (north, m), when the configuration flies it.
    pub fn range_reference_m(&self, t_s: f64) -> Option<f64> {
        self.range.as_ref().map(|r| r.reference_m(t_s))
    }

    /// The flight core, to hand it ground commands between steps.
    pub fn core_mut(&mut self) -> &mut FlightCore {
        &mut self.core
    }

    /// The true state.
    pub fn state(&self) -> &State {
        self.world.state()
    }

    /// Replaces the true state (a non-finite one is refused; the quaternion is normalised).
    pub fn set_state(&mut self, state: State) -> Result<(), SimError> {
        self.world.set_state(state)
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.world.time_s()
    }

    /// Physics steps taken.
    pub fn steps(&self) -> u64 {
        self.world.steps()
    }

    /// Physics steps per second.
    pub fn physics_rate_hz(&self) -> u32 {
        self.config.physics_rate_hz
    }

    /// The controls flown in the last step.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// The trim the flight started from.
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// The flight core (navigator, health, controller).
    pub fn core(&self) -> &FlightCore {
        &self.core
    }

    /// Changes the mode the flight controller flies (from the next control cycle), as a
    /// ground station would.
    pub fn set_mode(&mut self, mode: Mode) {
        self.core.set_mode(mode);
    }

    /// Health and failsafe events so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The simulated airplane (the controller's model unless the configuration's world
    /// differs).
    pub fn world(&self) -> &Aircraft {
        self.world.aircraft()
    }

    /// The state at the start.
    pub fn initial_state(&self) -> &State {
        self.world.initial_state()
    }
}

/// The range loop's thrust and throttle for one physics step: on the navigation estimate's
/// north position with the sensors, else on the true one, at the measured airspeed (the
/// trim's before the first cycle has measured one).
fn range_step(
    range: &mut RangePilot,
    aircraft: &Aircraft,
    core: &FlightCore,
    state: &State,
    on_sensors: bool,
    trim_airspeed_mps: f64,
    t_s: f64,
) -> (f64, f64) {
    let m = core.measurement();
    let north_m = if on_sensors {
        m.pos_ned_m.x
    } else {
        state.pos_ned_m.x
    };
    let airspeed_mps = if m.airspeed_mps > 1.0 {
        m.airspeed_mps
    } else {
        trim_airspeed_mps
    };
    range.step(aircraft, t_s, north_m, airspeed_mps)
}

/// The true state as the controller would see it without sensors.
fn truth_measurement(
    aircraft: &Aircraft,
    time_ns: u64,
    state: &State,
    instant: &InstantTruth,
) -> Measurement {
    let loads = &instant.loads;
    Measurement {
        t_ns: time_ns,
        sources: SourceTimes {
            last_good_ns: [Some(time_ns); 3],
        },
        euler_rad: instant.euler_rad,
        omega_body_radps: state.omega_body_radps,
        altitude_m: state.altitude_m(),
        climb_rate_mps: -instant.vel_ned_mps.z,
        airspeed_mps: loads.air.airspeed_mps,
        rotor_speed_radps: state.rotor_speed_radps,
        specific_force_body_mps2: loads.force_body_n / aircraft.mass_kg(),
        pos_ned_m: state.pos_ned_m,
        vel_ned_mps: instant.vel_ned_mps,
    }
}

/// The sample of a control instant. The air data and thrust of `instant` do not depend on the
/// commands, so the loads at the instant's start serve after the controller has moved them.
fn sample(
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

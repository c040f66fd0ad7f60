//! The one control cycle, written once and called by the simulator, replay, the
//! hardware-in-the-loop child and `braver fly`:
//!
//! bytes of every port → navigator → health and failsafes → flight controller (or the
//! failsafe's fixed outputs) → commands, and a [`CycleRecord`] of everything it saw and
//! decided for the log.
//!
//! [`FlightCore::cycle`] allocates nothing, locks nothing and never blocks (a counting-allocator
//! test runs it for 10 000 cycles); it is deterministic in its inputs (the bytes and their loop
//! times), which is what makes a log replay bit for bit.

use crate::core::autopilot::Autopilot;
use crate::core::controller::{FlightController, Gains, Mode, Status, Targets};
use crate::core::estimator::{Estimator, EstimatorConfig, GpsOutcome};
use crate::core::health::{
    Event, EventKind, EventQueue, FailsafeConfig, FenceAction, Health, TerminateAction,
};
use crate::core::home::Home;
use crate::core::measurement::{Measurement, Source};
use crate::core::mission::Mission;
use crate::core::nav::{NavCounters, Navigator};
use braver_dynamics::trim::Trim;
use braver_dynamics::{Aircraft, Controls};
use braver_io::Counters;
use braver_io::airspeed::Ms4525;
use braver_io::ubx::NavPvt;
use nalgebra::Vector3;

/// Outside air temperature assumed by the Pitot conversion, K (a warm day at Monterrey). The
/// Braver has no barometer or outside-air thermometer: with the airframe's density this fixes
/// the static pressure the true airspeed is computed with.
pub const AIR_TEMPERATURE_K: f64 = 298.15;
const R_AIR: f64 = 287.052_87;

/// Static pressure at a density, Pa (ideal gas at [`AIR_TEMPERATURE_K`]).
pub fn static_pressure_pa(density_kgpm3: f64) -> f64 {
    density_kgpm3 * R_AIR * AIR_TEMPERATURE_K
}

/// How a flight starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// Already flying: armed, every sensor healthy (a simulation that starts in the air).
    InFlight,
    /// On the ground: disarmed, every sensor waiting for its first samples (`braver fly`).
    Disarmed,
}

/// Everything the core needs besides the airframe and its trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreConfig {
    /// The mode flown when armed and healthy.
    pub mode: Mode,
    /// The controller's gains.
    pub gains: Gains,
    /// The NED origin.
    pub home: Home,
    /// Failsafe time-outs and actions.
    pub failsafe: FailsafeConfig,
    /// The Pitot sensor's transfer function.
    pub pitot: Ms4525,
    /// Static pressure for the true airspeed, Pa.
    pub static_pressure_pa: f64,
    /// Nominal control period, ns (the first cycle's dt).
    pub period_ns: u64,
    /// How the flight starts.
    pub start: Start,
    /// The navigation estimator's tuning and what the controller flies of it.
    pub estimator: EstimatorConfig,
}

/// The bytes one cycle received, and when.
#[derive(Debug, Clone, Copy, Default)]
pub struct CycleInput<'a> {
    /// Loop time at the start of the cycle, ns.
    pub t_ns: u64,
    /// Bytes read from the GPS port.
    pub gps: &'a [u8],
    /// Bytes read from the AHRS port.
    pub ahrs: &'a [u8],
    /// The Pitot sensor's 4-byte reads that arrived (usually none or one).
    pub pitot: &'a [[u8; 4]],
    /// Whether the previous cycle overran its period.
    pub overran: bool,
}

/// Everything one cycle saw and decided, for the log.
#[derive(Debug, Clone, Copy)]
pub struct CycleRecord<'a> {
    /// Loop time, ns.
    pub t_ns: u64,
    /// Cycle number.
    pub cycle: u64,
    /// The bytes it read (empty when the controller was given a measurement directly).
    pub input: CycleInput<'a>,
    /// What the controller was given.
    pub measurement: &'a Measurement,
    /// The commands.
    pub controls: &'a Controls,
    /// The controller's set-points and flags.
    pub status: &'a Status,
    /// The configured mode.
    pub mode: &'a Mode,
    /// Whether armed.
    pub armed: bool,
    /// The failsafe flags ([`crate::core::health::flags`]).
    pub failsafe: u8,
    /// The GPS solution decoded this cycle, if one arrived.
    pub gps_fix: Option<&'a NavPvt>,
    /// GPS and AHRS parser counters so far.
    pub parsers: (&'a Counters, &'a Counters),
    /// The navigation estimator after this cycle.
    pub estimator: &'a Estimator,
    /// Time since the previous cycle started, ns (0 for the first).
    pub period_ns: u64,
    /// Time the cycle took, ns (as measured by the caller; 0 if not).
    pub compute_ns: u64,
    /// How late the cycle woke after its deadline, ns (0 in simulation).
    pub lateness_ns: u64,
    /// What was changed from outside the cycle (the ground link) just before it, which no
    /// other part of the record shows: the log keeps it so that replay changes it again.
    pub changed: ExternalChanges,
    /// The mission flown in auto.
    pub mission: &'a Mission,
    /// Its current item.
    pub current_item: usize,
    /// The controller's gains.
    pub gains: &'a Gains,
}

/// What changed between two cycles besides the mode and arming (which the record shows).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExternalChanges {
    /// A new mission ([`FlightCore::set_mission`]).
    pub mission: bool,
    /// A current item chosen ([`FlightCore::set_current_item`]).
    pub current_item: bool,
    /// New gains ([`FlightCore::set_gains`]).
    pub gains: bool,
}

impl ExternalChanges {
    /// Whether anything changed.
    pub fn any(&self) -> bool {
        self.mission || self.current_item || self.gains
    }
}

/// Why arming was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ArmRefusal {
    /// A sensor is not healthy.
    #[error("{} is not healthy", .0.name())]
    Unhealthy(Source),
    /// The terminate action is latched; disarm first.
    #[error("the terminate action is engaged; disarm first")]
    Terminated,
}

/// The onboard flight core: navigator, health monitor and controller of one flight.
#[derive(Debug, Clone)]
pub struct FlightCore {
    nav: Navigator,
    controller: FlightController,
    health: Health,
    config: CoreConfig,
    trim: Trim,
    armed: bool,
    cycle: u64,
    last_t_ns: Option<u64>,
    period_ns: u64,
    measurement: Measurement,
    controls: Controls,
    fix_this_cycle: bool,
    bypassed: bool,
    events: EventQueue,
    travel_rad: Vector3<f64>,
    nose_up_sign: f64,
    autopilot: Autopilot,
    changes_pending: ExternalChanges,
    changes: ExternalChanges,
}

impl FlightCore {
    /// The core of `aircraft` flying about `trim`.
    pub fn new(aircraft: Aircraft, trim: Trim, config: CoreConfig) -> Self {
        let prop = &aircraft.airframe().propulsion;
        let initial = Measurement {
            t_ns: 0,
            sources: Default::default(),
            euler_rad: trim.state.euler(),
            omega_body_radps: Vector3::zeros(),
            altitude_m: 0.0,
            climb_rate_mps: 0.0,
            airspeed_mps: trim.airspeed_mps,
            rotor_speed_radps: trim.rotor_speed_radps,
            specific_force_body_mps2: Vector3::zeros(),
            pos_ned_m: Vector3::zeros(),
            vel_ned_mps: Vector3::zeros(),
        };
        let nav = Navigator::new(
            config.home,
            config.pitot,
            &initial,
            *prop,
            aircraft.atmosphere().density_kgpm3(0.0),
            config.estimator,
        );
        let travel_rad = aircraft.surface_travel_rad();
        let qbar = 0.5 * aircraft.atmosphere().density_kgpm3(0.0) * trim.airspeed_mps.powi(2);
        let nose_up_sign = aircraft.surface_moment_per_rad(qbar).y.signum();
        let in_flight = config.start == Start::InFlight;
        Self {
            nav,
            controller: FlightController::new(aircraft, trim, config.gains),
            health: Health::new(config.failsafe, in_flight),
            config,
            trim,
            armed: in_flight,
            cycle: 0,
            last_t_ns: None,
            period_ns: 0,
            measurement: initial,
            controls: if in_flight {
                trim.controls
            } else {
                Self::safe(&trim)
            },
            fix_this_cycle: false,
            bypassed: false,
            events: EventQueue::default(),
            travel_rad,
            nose_up_sign,
            autopilot: Autopilot::default(),
            changes_pending: ExternalChanges::default(),
            changes: ExternalChanges::default(),
        }
    }

    /// Disarmed outputs: surfaces at trim, motor at minimum.
    fn safe(trim: &Trim) -> Controls {
        Controls {
            throttle: 0.0,
            ..trim.controls
        }
    }

    /// The outputs to leave on the actuators when the program stops: the disarmed ones.
    pub fn safe_controls(&self) -> Controls {
        Self::safe(&self.trim)
    }

    /// One cycle on the bytes that arrived.
    pub fn cycle(&mut self, input: &CycleInput<'_>) -> Controls {
        let t = input.t_ns;
        let dt_s = self.advance_time(t);
        // Propagate over the interval that ended now (with the throttle flown during it), then
        // take in what arrived at this instant: a fix is not propagated past its own time.
        self.nav.propagate(t, dt_s, self.controls.throttle);
        let had_fixes = self.nav.counters().gps_fixes;
        self.nav.feed_gps(t, input.gps);
        self.nav.feed_ahrs(t, input.ahrs);
        for read in input.pitot {
            self.nav.feed_pitot(t, read, self.config.static_pressure_pa);
        }
        self.fix_this_cycle = self.nav.counters().gps_fixes > had_fixes;
        if let Some(GpsOutcome::Reset { jump_m }) = self.nav.take_gps_outcome() {
            self.events.push(Event {
                t_ns: t,
                kind: EventKind::NavReset,
                source: Some(Source::Gps),
                value: jump_m,
            });
        }
        let m = self.nav.measurement();
        self.decide(m, dt_s, input.overran)
    }

    /// One cycle on a measurement given directly (a simulation's true state).
    pub fn cycle_measured(&mut self, m: &Measurement, overran: bool) -> Controls {
        self.fix_this_cycle = false;
        let dt_s = self.advance_time(m.t_ns);
        self.decide(*m, dt_s, overran)
    }

    fn advance_time(&mut self, t_ns: u64) -> f64 {
        // What was changed before this cycle belongs to its record.
        self.changes = std::mem::take(&mut self.changes_pending);
        self.period_ns = self.last_t_ns.map_or(0, |last| t_ns.saturating_sub(last));
        self.last_t_ns = Some(t_ns);
        let dt_ns = if self.period_ns == 0 {
            self.config.period_ns
        } else {
            self.period_ns
        };
        dt_ns as f64 / 1e9
    }

    fn decide(&mut self, mut m: Measurement, dt_s: f64, overran: bool) -> Controls {
        self.cycle += 1;
        self.health
            .update(&m, overran, self.armed, &mut self.events);
        let h = &self.health;
        if !h.healthy(Source::Pitot) {
            // No airspeed: the ground speed minus the estimated wind stands in for the dynamic
            // pressure the allocation and the moment cancellation need, else the trim airspeed.
            let est = self.nav.estimator();
            m.airspeed_mps = if est.initialised() {
                est.airspeed_from_wind_mps().max(1.0)
            } else if h.healthy(Source::Gps) {
                m.vel_ned_mps.norm().max(1.0)
            } else {
                self.trim.airspeed_mps
            };
        }
        self.measurement = m;
        let controls = if !self.armed {
            self.bypassed = true;
            Self::safe(&self.trim)
        } else if h.terminated() {
            self.bypassed = true;
            self.terminate_controls()
        } else if !h.healthy(Source::Ahrs) {
            self.bypassed = true;
            Controls {
                throttle: self.config.failsafe.glide_throttle,
                ..self.trim.controls
            }
        } else {
            if self.bypassed {
                // Leaving a fixed-output state: no stale integral, no stale last command.
                self.controller.reset();
                self.bypassed = false;
            }
            let (gps_ok, pitot_ok) = (h.healthy(Source::Gps), h.healthy(Source::Pitot));
            let mut targets = self.targets(&m);
            if !gps_ok {
                targets.altitude_m = None;
            }
            if !pitot_ok {
                targets.airspeed_mps = None;
            }
            self.controller
                .update_targets(self.config.mode.number(), &targets, &m, dt_s)
        };
        self.controls = controls;
        controls
    }

    fn targets(&mut self, m: &Measurement) -> Targets {
        let (mut targets, reached) = self.autopilot.targets(
            &self.config.mode,
            self.config.mode.targets(),
            &self.config.gains,
            &self.config.home,
            m,
        );
        if let Some(r) = reached {
            self.events.push(Event {
                t_ns: m.t_ns,
                kind: EventKind::WaypointReached,
                source: None,
                value: r.index as f64,
            });
        }
        if self.health.fence_breached() {
            match self
                .config
                .failsafe
                .geofence
                .map(|g| (g.action, g.ceiling_m))
            {
                Some((FenceAction::Return, ceiling_m)) => {
                    targets.heading_rad = libm::atan2(-m.pos_ned_m.y, -m.pos_ned_m.x);
                    targets.steer_heading = true;
                    targets.bank_rad = None;
                    let alt = targets.altitude_m.unwrap_or(m.altitude_m);
                    targets.altitude_m = Some(alt.min(ceiling_m - 10.0));
                }
                Some((FenceAction::Level, _)) => {
                    targets = Mode::Level { heading_rad: 0.0 }.targets()
                }
                _ => {}
            }
        }
        targets
    }

    fn terminate_controls(&self) -> Controls {
        match self.config.failsafe.terminate {
            TerminateAction::Glide => Self::safe(&self.trim),
            TerminateAction::Spiral => Controls {
                aileron_rad: self.travel_rad.x,
                elevator_rad: self.nose_up_sign * self.travel_rad.y,
                rudder_rad: self.travel_rad.z,
                throttle: 0.0,
            },
        }
    }

    /// Arms if every sensor is healthy and nothing is latched.
    pub fn request_arm(&mut self, t_ns: u64) -> Result<(), ArmRefusal> {
        if self.armed {
            return Ok(());
        }
        let refusal = if self.health.terminated() {
            Some((ArmRefusal::Terminated, None))
        } else {
            self.health
                .first_unhealthy()
                .map(|s| (ArmRefusal::Unhealthy(s), Some(s)))
        };
        if let Some((why, source)) = refusal {
            self.events.push(Event {
                t_ns,
                kind: EventKind::ArmRefused,
                source,
                value: f64::NAN,
            });
            return Err(why);
        }
        self.armed = true;
        self.controller.reset();
        self.bypassed = false;
        self.events.push(Event {
            t_ns,
            kind: EventKind::Armed,
            source: None,
            value: f64::NAN,
        });
        Ok(())
    }

    /// Disarms (motor to minimum, surfaces to trim) and clears a latched termination.
    pub fn disarm(&mut self, t_ns: u64) {
        if self.armed {
            self.armed = false;
            self.health.clear_termination();
            self.events.push(Event {
                t_ns,
                kind: EventKind::Disarmed,
                source: None,
                value: f64::NAN,
            });
        }
    }

    /// Changes the mode flown (from the ground link or a replayed log); takes effect next cycle.
    /// A change of mode number is an event (value: the new number).
    pub fn set_mode(&mut self, mode: Mode) {
        if mode != self.config.mode {
            if mode.number() != self.config.mode.number() {
                self.events.push(Event {
                    t_ns: self.last_t_ns.unwrap_or(0),
                    kind: EventKind::ModeChanged,
                    source: None,
                    value: f64::from(mode.number()),
                });
            }
            self.config.mode = mode;
        }
    }

    /// The mission flown in auto, its current item and the last guidance figures.
    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }

    /// Takes a new mission (between cycles), restarting it from its first item.
    pub fn set_mission(&mut self, mission: &Mission) {
        self.autopilot.set_mission(mission);
        self.changes_pending.mission = true;
    }

    /// Makes `index` the current mission item; false beyond the mission.
    pub fn set_current_item(&mut self, index: usize) -> bool {
        let done = self.autopilot.set_current_item(index);
        self.changes_pending.current_item |= done;
        done
    }

    /// Changes the controller's gains and guidance parameters (between cycles); the holds keep
    /// their state where the gains allow.
    pub fn set_gains(&mut self, gains: Gains) {
        self.config.gains = gains;
        self.controller.set_gains(gains);
        self.changes_pending.gains = true;
    }

    /// Whether armed.
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// The health monitor.
    pub fn health(&self) -> &Health {
        &self.health
    }

    /// The navigator.
    pub fn nav(&self) -> &Navigator {
        &self.nav
    }

    /// What the navigator used and rejected.
    pub fn nav_counters(&self) -> &NavCounters {
        self.nav.counters()
    }

    /// The flight controller, to change what it flies between cycles (its thrust override).
    pub fn controller_mut(&mut self) -> &mut FlightController {
        &mut self.controller
    }

    /// The flight controller.
    pub fn controller(&self) -> &FlightController {
        &self.controller
    }

    /// The configuration.
    pub fn config(&self) -> &CoreConfig {
        &self.config
    }

    /// The trim it flies about.
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// The last commands.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// The last measurement given to the controller.
    pub fn measurement(&self) -> &Measurement {
        &self.measurement
    }

    /// Adds an event decided outside the cycle (a ground-link loss), for the log.
    pub fn note_event(&mut self, e: Event) {
        self.events.push(e);
    }

    /// The oldest event not yet taken.
    pub fn pop_event(&mut self) -> Option<Event> {
        self.events.pop()
    }

    /// The record of the last cycle, for the log.
    pub fn record<'a>(
        &'a self,
        input: CycleInput<'a>,
        compute_ns: u64,
        lateness_ns: u64,
    ) -> CycleRecord<'a> {
        CycleRecord {
            t_ns: self.last_t_ns.unwrap_or(0),
            cycle: self.cycle.saturating_sub(1),
            input,
            measurement: &self.measurement,
            controls: &self.controls,
            status: self.controller.status(),
            mode: &self.config.mode,
            armed: self.armed,
            failsafe: self.health.flags(),
            gps_fix: if self.fix_this_cycle {
                self.nav.last_fix()
            } else {
                None
            },
            parsers: self.nav.parser_counters(),
            estimator: self.nav.estimator(),
            period_ns: self.period_ns,
            compute_ns,
            lateness_ns,
            changed: self.changes,
            mission: self.autopilot.mission(),
            current_item: self.autopilot.current_item(),
            gains: &self.config.gains,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::health::TerminateAction;
    use crate::core::measurement::SourceTimes;
    use braver_dynamics::trim::{TrimRequest, trim};

    const MS: u64 = 1_000_000;

    fn core(start: Start, terminate: TerminateAction) -> FlightCore {
        let aircraft = Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
        FlightCore::new(
            aircraft,
            t,
            CoreConfig {
                mode: Mode::Cruise {
                    altitude_m: 50.0,
                    heading_rad: 0.5,
                    airspeed_mps: 7.5,
                },
                gains: Gains::default(),
                home: Home::default(),
                failsafe: FailsafeConfig {
                    terminate,
                    ..FailsafeConfig::default()
                },
                pitot: Ms4525::default(),
                static_pressure_pa: 98_800.0,
                period_ns: 10 * MS,
                start,
                estimator: Default::default(),
            },
        )
    }

    /// Level flight at trim, 48 m up, with the last good sample of each source at `last`.
    fn measured(c: &FlightCore, t_ns: u64, last: [Option<u64>; 3]) -> Measurement {
        let t = c.trim();
        Measurement {
            t_ns,
            sources: SourceTimes { last_good_ns: last },
            euler_rad: t.state.euler(),
            omega_body_radps: Vector3::zeros(),
            altitude_m: 48.0,
            climb_rate_mps: 0.0,
            airspeed_mps: 7.0,
            rotor_speed_radps: t.rotor_speed_radps,
            specific_force_body_mps2: -(t.state.attitude().inverse()
                * Vector3::new(0.0, 0.0, braver_dynamics::atmosphere::G0_MPS2)),
            pos_ned_m: Vector3::new(0.0, 0.0, -48.0),
            vel_ned_mps: t.state.vel_ned_mps(),
        }
    }

    /// Runs 10 ms cycles to `until_ms`, each source's last sample frozen at its `stop_ms`.
    fn fly(c: &mut FlightCore, from_ms: u64, until_ms: u64, stop_ms: [u64; 3]) -> Controls {
        let mut out = *c.controls();
        for k in from_ms / 10..until_ms / 10 {
            let t = k * 10 * MS;
            let last = stop_ms.map(|s| Some(t.min(s.saturating_mul(MS))));
            out = c.cycle_measured(&measured(c, t, last), false);
        }
        out
    }

    #[test]
    fn disarmed_it_holds_the_safe_outputs_and_arms_only_when_healthy() {
        let mut c = core(Start::Disarmed, TerminateAction::Glide);
        let out = fly(&mut c, 0, 500, [u64::MAX; 3]);
        assert_eq!(out, c.safe_controls());
        assert_eq!(out.throttle, 0.0);
        assert_eq!(out.elevator_rad, c.trim().controls.elevator_rad);
        // 0.5 s of samples: not yet healthy (release 1 s): refused, naming the GPS.
        assert_eq!(
            c.request_arm(500 * MS),
            Err(ArmRefusal::Unhealthy(Source::Gps))
        );
        fly(&mut c, 500, 1100, [u64::MAX; 3]);
        assert_eq!(c.request_arm(1100 * MS), Ok(()));
        let out = fly(&mut c, 1100, 1200, [u64::MAX; 3]);
        assert!(
            out.throttle > 0.0,
            "armed, the airspeed hold drives the motor"
        );
    }

    #[test]
    fn without_the_gps_it_holds_the_trim_pitch_and_without_the_pitot_the_trim_thrust() {
        let mut c = core(Start::InFlight, TerminateAction::Glide);
        fly(&mut c, 0, 1000, [u64::MAX; 3]);
        // Below the set altitude and slow: the holds ask for more pitch and more thrust.
        let st = *c.controller().status();
        assert_eq!(st.altitude_ref_m, 50.0);
        assert!(st.euler_setpoint_rad[1] > c.trim().theta_rad);
        assert!(st.thrust_cmd_n > c.trim().thrust_n);
        // The GPS stops at 1 s: from 2.01 s the altitude hold is off and the pitch at trim.
        fly(&mut c, 1000, 2100, [1000, u64::MAX, u64::MAX]);
        let st = *c.controller().status();
        assert!(st.altitude_ref_m.is_nan());
        assert_eq!(st.euler_setpoint_rad[1], c.trim().theta_rad);
        assert_eq!(st.airspeed_ref_mps, 7.5);
        // The Pitot stops too: trim thrust.
        fly(&mut c, 2100, 3000, [1000, u64::MAX, 2100]);
        let st = *c.controller().status();
        assert!(st.airspeed_ref_mps.is_nan());
        assert_eq!(st.thrust_cmd_n, c.trim().thrust_n);
        // The heading is still steered (the AHRS gives the yaw).
        assert!(st.euler_setpoint_rad[2] != 0.0);
    }

    #[test]
    fn without_the_ahrs_it_glides_at_trim_and_losing_everything_terminates() {
        let mut c = core(Start::InFlight, TerminateAction::Spiral);
        fly(&mut c, 0, 500, [u64::MAX; 3]);
        let out = fly(&mut c, 500, 800, [u64::MAX, 500, u64::MAX]);
        let trim = c.trim().controls;
        assert_eq!(
            out,
            Controls {
                throttle: 0.0,
                ..trim
            }
        );
        assert!(!c.health().terminated());
        // Every source silent: the spiral (full aileron and rudder, nose-up elevator, motor
        // off), latched although the samples come back.
        let out = fly(&mut c, 800, 2500, [800, 500, 800]);
        assert!(c.health().terminated());
        let travel = c.controller().aircraft().surface_travel_rad();
        assert_eq!(out.aileron_rad, travel.x);
        assert_eq!(out.rudder_rad, travel.z);
        assert_eq!(out.elevator_rad.abs(), travel.y);
        assert_eq!(out.throttle, 0.0);
        let out = fly(&mut c, 2500, 4000, [u64::MAX; 3]);
        assert_eq!(out.aileron_rad, travel.x, "latched");
        // Disarming clears the latch; arming again needs health, which it has.
        c.disarm(4000 * MS);
        assert_eq!(c.request_arm(4000 * MS), Ok(()));
        let out = fly(&mut c, 4000, 4100, [u64::MAX; 3]);
        assert!(out.aileron_rad.abs() < travel.x);
    }
}

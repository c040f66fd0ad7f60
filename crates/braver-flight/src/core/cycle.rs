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

pub use crate::core::arming::ArmRefusal;
use crate::core::autopilot::{Autopilot, LoiterCircle};
use crate::core::battery::{Battery, BatteryLevel};
use crate::core::controller::{FlightController, Gains, Mode, Status, Targets};
use crate::core::estimator::{Estimator, GpsOutcome};
use crate::core::event::{Event, EventKind, EventQueue};
use crate::core::gps_loss::{GpsLoss, GpsLossStep};
use crate::core::health::{FenceAction, Health, TerminateAction};
use crate::core::home::Home;
use crate::core::measurement::{Measurement, Source};
use crate::core::mission::Mission;
use crate::core::nav::{NavCounters, Navigator};
use crate::core::pitot_check::PitotTransition;
use crate::core::rc::{Drive, RcLink, RcMode, Transition};
use braver_dynamics::trim::Trim;
use braver_dynamics::{Aircraft, Controls};
use braver_io::Counters;
use braver_io::power::PowerReading;
use braver_io::ubx::NavPvt;
use nalgebra::Vector3;

// The core's other parts, one file each: arming and disarming, its configuration, the home a
// ground station moves, and the safety pilot's part of the cycle (the RC link, its modes and
// the bumpless fade).
mod arming;
mod config;
mod home;
mod pilot;

pub use crate::core::air::{AIR_TEMPERATURE_K, static_pressure_pa};
pub use config::{CoreConfig, Start};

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
    /// The barometer's reads that arrived (trimming then data registers; usually none or one).
    pub baro: &'a [braver_io::baro::BaroRead],
    /// Bytes read from the RC receiver's port (S.BUS or CRSF).
    pub rc: &'a [u8],
    /// Whether the previous cycle overran its period.
    pub overran: bool,
    /// Whole periods skipped before this cycle because the loop woke too late for them (a
    /// stall): each counts as a late period for the overrun-storm failsafe.
    pub missed_periods: u32,
    /// The battery monitor's reading that arrived, if any.
    pub battery: Option<PowerReading>,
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
    /// The loiter circle asked before this cycle, if one was ([`ExternalChanges::loiter`]).
    pub loiter: LoiterCircle,
    /// The home ([`FlightCore::home`]).
    pub home: Home,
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
    /// A loiter circle asked ([`FlightCore::loiter_at`]).
    pub loiter: bool,
    /// Home moved ([`FlightCore::set_home`]).
    pub home: bool,
}

impl ExternalChanges {
    /// Whether anything changed.
    pub fn any(&self) -> bool {
        self.mission || self.current_item || self.gains || self.loiter || self.home
    }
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
    gps_loss: GpsLoss,
    battery: Battery,
    realtime_ok: Option<bool>,
    output_ok: bool,
    fed_bytes: bool,
    non_finite: bool,
    rc: Option<RcLink>,
    drive: Drive,
    transition: Transition,
    home: Home,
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
        let mut nav = nav;
        nav.set_pitot_check(config.failsafe.pitot, !in_flight);
        // In the air the barometer is taken as zeroed at home before take-off: home's static
        // pressure is its zero.
        nav.set_baro_check(
            config.failsafe.baro,
            in_flight.then_some(config.static_pressure_pa),
        );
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
                Self::safe_for(&trim)
            },
            fix_this_cycle: false,
            bypassed: false,
            events: EventQueue::default(),
            travel_rad,
            nose_up_sign,
            autopilot: Autopilot::default(),
            changes_pending: ExternalChanges::default(),
            changes: ExternalChanges::default(),
            gps_loss: GpsLoss::default(),
            battery: Battery::new(config.failsafe.battery),
            realtime_ok: None,
            output_ok: true,
            fed_bytes: false,
            non_finite: false,
            rc: config.rc.map(|c| RcLink::new(c, in_flight)),
            drive: Drive::Fixed,
            transition: Transition::default(),
            home: config.home,
        }
    }

    /// Disarmed outputs for a flight trimmed at `trim`: surfaces at trim, motor at minimum.
    pub fn safe_for(trim: &Trim) -> Controls {
        Controls {
            throttle: 0.0,
            ..trim.controls
        }
    }

    /// The outputs to leave on the actuators when the program stops: the disarmed ones.
    pub fn safe_controls(&self) -> Controls {
        Self::safe_for(&self.trim)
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
        for read in input.baro {
            self.nav.feed_baro(t, read);
        }
        self.nav.tick_baro(t);
        if let Some(tr) = self.nav.take_baro_transition() {
            self.events.push(tr.event_at(t));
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
        self.fed_bytes = true;
        if self.fix_this_cycle {
            self.nav.check_pitot(t, self.armed);
        }
        if let Some(tr) = self.nav.take_pitot_transition() {
            let (kind, value) = match tr {
                PitotTransition::Calibrated(pa) => (EventKind::PitotCalibrated, pa),
                PitotTransition::CalibrationFailed(pa) => (EventKind::PitotCalibrationFailed, pa),
                PitotTransition::Implausible(mps) => (EventKind::PitotImplausible, mps),
                PitotTransition::Plausible => (EventKind::PitotPlausible, f64::NAN),
            };
            self.events.push(Event {
                t_ns: t,
                kind,
                source: Some(Source::Pitot),
                value,
            });
        }
        let m = self.nav.measurement();
        self.battery_step(t, input.battery, &m);
        self.decide(m, dt_s, input.overran, input.missed_periods, input.rc)
    }

    /// The battery's reading into the low-battery failsafe: an event at each level, and the
    /// return at the second, while armed.
    fn battery_step(&mut self, t: u64, reading: Option<PowerReading>, m: &Measurement) {
        let level = self.battery.update(t, reading);
        if !self.armed {
            self.battery.clear();
            return;
        }
        let Some(level) = level else { return };
        let kind = match level {
            BatteryLevel::Ok => return,
            BatteryLevel::Low => EventKind::BatteryLow,
            BatteryLevel::Return => EventKind::BatteryReturn,
        };
        self.events.push(Event {
            t_ns: t,
            kind,
            source: None,
            value: self.battery.voltage_v(t).unwrap_or(f64::NAN),
        });
        if level == BatteryLevel::Return {
            let (alt, v) = self.config.mode.held_altitude_airspeed();
            let (altitude_m, airspeed_mps) = (
                alt.unwrap_or(m.altitude_m),
                v.unwrap_or(self.trim.airspeed_mps),
            );
            self.set_mode(Mode::Return {
                altitude_m,
                airspeed_mps,
            });
        }
    }

    /// One cycle on a measurement given directly (a simulation's true state).
    pub fn cycle_measured(&mut self, m: &Measurement, overran: bool) -> Controls {
        self.cycle_measured_rc(m, &[], overran)
    }

    /// One cycle on a measurement given directly and the RC receiver's bytes.
    pub fn cycle_measured_rc(&mut self, m: &Measurement, rc: &[u8], overran: bool) -> Controls {
        self.fix_this_cycle = false;
        let dt_s = self.advance_time(m.t_ns);
        self.decide(*m, dt_s, overran, 0, rc)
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

    fn decide(
        &mut self,
        mut m: Measurement,
        dt_s: f64,
        overran: bool,
        missed: u32,
        rc: &[u8],
    ) -> Controls {
        self.cycle += 1;
        self.health
            .update(&m, overran, missed, self.armed, &mut self.events);
        let rc_mode = self.update_rc(m.t_ns, rc);
        let (gps_ok, pitot_ok) = (
            self.health.healthy(Source::Gps),
            self.health.healthy(Source::Pitot),
        );
        let loiters = crate::core::gps_loss::applies(&self.config.mode);
        let flying = self.armed && !self.health.terminated() && loiters;
        let fs = self.config.failsafe;
        match self
            .gps_loss
            .update(&fs.gps_loss, m.t_ns, gps_ok, flying, fs.geofence.is_some())
        {
            GpsLossStep::Terminate => self.health.terminate_now(m.t_ns, &mut self.events),
            GpsLossStep::Loiter if self.gps_loss.since_ns() == Some(m.t_ns) => {
                self.events.push(Event {
                    t_ns: m.t_ns,
                    kind: EventKind::GpsLossLoiter,
                    source: Some(Source::Gps),
                    value: f64::NAN,
                });
            }
            _ => {}
        }
        if !pitot_ok {
            // No airspeed: the ground speed minus the estimated wind stands in for the dynamic
            // pressure the allocation and the moment cancellation need. Without the GPS too
            // that is dead reckoning on the accelerometers: the trim airspeed, which the
            // trim pitch and throttle flown then give (module gps_loss).
            let est = self.nav.estimator();
            m.airspeed_mps = if !gps_ok {
                self.trim.airspeed_mps
            } else if est.initialised() {
                est.airspeed_from_wind_mps().max(1.0)
            } else {
                m.vel_ned_mps.norm().max(1.0)
            };
        }
        let finite = m.is_finite();
        if !finite && !self.non_finite {
            self.events.push(Event {
                t_ns: m.t_ns,
                kind: EventKind::NonFiniteMeasurement,
                source: None,
                value: f64::NAN,
            });
        }
        self.non_finite = !finite;
        self.measurement = m;
        let h = &self.health;
        let rc_lost = self.rc.as_ref().is_some_and(|l| !l.healthy());
        let (controls, drive) = if !self.armed {
            self.bypassed = true;
            (Self::safe_for(&self.trim), Drive::Fixed)
        } else if h.terminated() {
            self.bypassed = true;
            (self.terminate_controls(), Drive::Fixed)
        } else if rc_mode == Some(RcMode::Manual) {
            // The pilot's sticks beat every failsafe but the terminate latch: manual flight
            // needs no sensor.
            self.bypassed = true;
            let sticks = self.rc.as_ref().map(|l| *l.sticks()).unwrap_or_default();
            let c = crate::core::rc::manual_controls(
                &sticks,
                &self.trim.controls,
                &self.travel_rad,
                self.nose_up_sign,
            );
            (c, Drive::Manual)
        } else if !h.healthy(Source::Ahrs) || !finite {
            self.bypassed = true;
            (
                Controls {
                    throttle: self.config.failsafe.glide_throttle,
                    ..self.trim.controls
                },
                Drive::Fixed,
            )
        } else {
            if self.bypassed {
                // Leaving a fixed-output state: no stale integral, no stale last command.
                self.controller.reset();
                self.bypassed = false;
            }
            let (mut targets, drive) = match (rc_mode, rc_lost) {
                (Some(RcMode::Fbwa), _) => (self.fbwa_targets(), Drive::Fbwa),
                (_, true) => (self.rc_loss_targets(&m), Drive::RcLoss),
                _ => (self.targets(&m), Drive::Auto),
            };
            if !gps_ok {
                // No altitude without the GPS; in the modes that fly a position, the GPS-loss
                // loiter: a fixed bank at the trim pitch.
                targets.altitude_m = None;
                // (Not in FBWA: the pilot's sticks command the bank.)
                if loiters && drive != Drive::Fbwa {
                    targets.bank_rad = Some(fs.gps_loss.bank_deg.to_radians());
                }
            }
            if !pitot_ok {
                targets.airspeed_mps = None;
            }
            let mut c =
                self.controller
                    .update_targets(self.config.mode.number(), &targets, &m, dt_s);
            // The pilot's throttle in FBWA is the pilot's, whatever the failsafes would fly.
            if !gps_ok && !pitot_ok && drive != Drive::Fbwa {
                c.throttle = fs
                    .gps_loss
                    .blind_throttle
                    .unwrap_or(self.trim.controls.throttle);
            }
            if drive == Drive::Fbwa {
                c.rudder_rad = self.fbwa_rudder();
            }
            (c, drive)
        };
        let controls = self.fade(controls, drive);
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
                    let home = self.autopilot.home();
                    let [hn, he] = home.ne_m;
                    targets.heading_rad = libm::atan2(he - m.pos_ned_m.y, hn - m.pos_ned_m.x);
                    targets.steer_heading = true;
                    targets.bank_rad = None;
                    let alt = targets.altitude_m.unwrap_or(m.altitude_m);
                    targets.altitude_m = Some(alt.min(ceiling_m - 10.0 + home.up_m));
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
            TerminateAction::Glide => Self::safe_for(&self.trim),
            TerminateAction::Spiral => Controls {
                aileron_rad: self.travel_rad.x,
                elevator_rad: self.nose_up_sign * self.travel_rad.y,
                rudder_rad: self.travel_rad.z,
                throttle: 0.0,
            },
        }
    }

    /// The battery monitor.
    pub fn battery(&self) -> &Battery {
        &self.battery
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

    /// Loiter circles `c` from the next cycle in loiter (between cycles; the ground's "go there
    /// and circle"; the caller sets the loiter mode).
    pub fn loiter_at(&mut self, c: LoiterCircle) {
        self.autopilot.loiter_at(c);
        self.changes_pending.loiter = true;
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
            failsafe: self.health.flags() | self.rc_flags(),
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
            home: self.home,
            mission: self.autopilot.mission(),
            current_item: self.autopilot.current_item(),
            gains: &self.config.gains,
            loiter: *self.autopilot.loiter_circle(),
        }
    }
}

#[cfg(test)]
#[path = "cycle_tests.rs"]
mod tests;

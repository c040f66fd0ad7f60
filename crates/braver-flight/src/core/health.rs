//! Sensor health and failsafes: a state machine per source (healthy ⇄ lost, with a time-out to
//! engage and a stretch of continuous good samples to release), and what the airplane does
//! about each loss.
//!
//! | lost | what flies | why |
//! | --- | --- | --- |
//! | GPS | the open-loop loiter at a fixed bank and the trim pitch, then the terminate action after a time-out ([`crate::core::gps_loss`]) | a heading held on the AHRS yaw without a position is a flyaway; the altitude is stale and the CHR-6dm has no barometer |
//! | Pitot | airspeed taken as the GPS ground speed (no wind estimate yet), **trim thrust** | the airspeed hold cannot be trusted without airspeed; the moment cancellation still needs a dynamic pressure |
//! | AHRS (silent or garbage), or a non-finite measurement | surfaces at trim, throttle at the configured glide value | the attitude law cannot fly without attitude; the trimmed airplane is statically stable |
//! | all three, or a storm of overruns | the configured terminate action (latched until disarmed) | nothing left to fly on, or the computer cannot keep the loop's time |
//!
//! Engagement happens in the first cycle after a source's last good sample is older than its
//! time-out (so within one cycle of it); release needs good samples for `release_s` without a
//! gap longer than the time-out. Every transition is an [`Event`] with its time and cause.
//! Staleness is decided here and only here: the controller sees a [`Measurement`] and the
//! targets this module leaves it.

pub use crate::core::event::{Event, EventKind, EventQueue};
use crate::core::home::HomeOffset;
use crate::core::measurement::{Measurement, Source};

/// What the terminate action does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TerminateAction {
    /// Motor off, surfaces at trim: a straight glide (the Braver is statically stable).
    #[default]
    Glide,
    /// Motor off, full aileron and full nose-up elevator: a steep spiral that comes down close
    /// to where it was, as ArduPlane's and PX4's flight termination do.
    Spiral,
}

/// What a geofence breach does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FenceAction {
    /// Turn towards home at the mode's altitude (below the ceiling) until back inside.
    #[default]
    Return,
    /// Wings level at the trim pitch and throttle.
    Level,
    /// The terminate action.
    Terminate,
}

/// A cylinder about home the airplane must stay in.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geofence {
    /// Horizontal distance from home, m.
    pub radius_m: f64,
    /// Altitude above home, m.
    pub ceiling_m: f64,
    /// What a breach does.
    #[serde(default)]
    pub action: FenceAction,
}

/// Time-outs and actions of the failsafes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailsafeConfig {
    /// GPS time-out, s (five missed fixes at 5 Hz).
    pub gps_timeout_s: f64,
    /// AHRS time-out, s (twenty missed packets at 100 Hz).
    pub ahrs_timeout_s: f64,
    /// Pitot time-out, s (five missed reads at 10 Hz).
    pub pitot_timeout_s: f64,
    /// A lost source is healthy again after good samples for this long, s.
    pub release_s: f64,
    /// Throttle while the AHRS is lost, 0..1.
    pub glide_throttle: f64,
    /// What the terminate action does.
    pub terminate: TerminateAction,
    /// Overrunning cycles among the last 64 that count as a storm (terminate); 0 disables.
    pub overrun_storm: u32,
    /// The optional geofence.
    pub geofence: Option<Geofence>,
    /// What the GPS loss flies, and when it terminates ([`crate::core::gps_loss`]).
    pub gps_loss: crate::core::gps_loss::GpsLossConfig,
    /// The Pitot's zero at start-up and its plausibility ([`crate::core::pitot_check`]).
    pub pitot: crate::core::pitot_check::PitotCheckConfig,
    /// The barometer's zero and health ([`crate::core::baro_check`]).
    pub baro: crate::core::baro_check::BaroCheckConfig,
    /// The low-battery failsafe; absent: no battery monitor ([`crate::core::battery`]).
    pub battery: Option<crate::core::battery::BatteryConfig>,
    /// Arm although the real-time set-up failed (a bench or a hardware-in-the-loop run).
    pub arm_without_realtime: bool,
}

impl Default for FailsafeConfig {
    fn default() -> Self {
        Self {
            gps_timeout_s: 1.0,
            ahrs_timeout_s: 0.2,
            pitot_timeout_s: 0.5,
            release_s: 1.0,
            glide_throttle: 0.0,
            terminate: TerminateAction::Glide,
            overrun_storm: 32,
            geofence: None,
            gps_loss: Default::default(),
            pitot: Default::default(),
            baro: Default::default(),
            battery: None,
            arm_without_realtime: false,
        }
    }
}

impl FailsafeConfig {
    /// The first field out of range, with why (dotted names as in the configuration file).
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        for (name, v, lo, hi) in [
            ("failsafe.gps_timeout_s", self.gps_timeout_s, 0.01, 60.0),
            ("failsafe.ahrs_timeout_s", self.ahrs_timeout_s, 0.005, 10.0),
            ("failsafe.pitot_timeout_s", self.pitot_timeout_s, 0.01, 60.0),
            ("failsafe.release_s", self.release_s, 0.0, 60.0),
            ("failsafe.glide_throttle", self.glide_throttle, 0.0, 1.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((
                    name,
                    format!(
                        "must be within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                ));
            }
        }
        if self.overrun_storm > 64 {
            return Some((
                "failsafe.overrun_storm",
                format!(
                    "must be at most 64 (cycles of 64), got {}",
                    self.overrun_storm
                ),
            ));
        }
        if let Some(g) = &self.geofence {
            if !(g.radius_m.is_finite() && g.radius_m > 10.0) {
                return Some((
                    "failsafe.geofence.radius_m",
                    format!("must be more than 10 m, got {}", g.radius_m),
                ));
            }
            if !(g.ceiling_m.is_finite() && g.ceiling_m > 5.0) {
                return Some((
                    "failsafe.geofence.ceiling_m",
                    format!("must be more than 5 m, got {}", g.ceiling_m),
                ));
            }
        }
        let more = [
            self.gps_loss.first_violation(),
            self.pitot.first_violation(),
            self.baro.first_violation(),
            self.battery.and_then(|b| b.first_violation()),
        ];
        more.into_iter().flatten().next()
    }

    fn timeout_ns(&self, source: Source) -> u64 {
        let s = match source {
            Source::Gps => self.gps_timeout_s,
            Source::Ahrs => self.ahrs_timeout_s,
            Source::Pitot => self.pitot_timeout_s,
        };
        secs_to_ns(s)
    }
}

fn secs_to_ns(s: f64) -> u64 {
    (s.max(0.0) * 1e9).round() as u64
}

/// Failsafe flags, as logged (`/controller.failsafe`).
pub mod flags {
    /// The GPS is lost.
    pub const GPS_LOST: u8 = 1;
    /// The AHRS is lost.
    pub const AHRS_LOST: u8 = 2;
    /// The Pitot sensor is lost.
    pub const PITOT_LOST: u8 = 4;
    /// The terminate action is engaged.
    pub const TERMINATED: u8 = 8;
    /// Outside the geofence.
    pub const FENCE: u8 = 16;
    /// The RC link is lost.
    pub const RC_LOST: u8 = 32;
    /// The RC pilot flies (manual or fbwa).
    pub const RC_OVERRIDE: u8 = 64;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SourceState {
    healthy: bool,
    fresh_since_ns: Option<u64>,
}

/// The health monitor of one flight.
#[derive(Debug, Clone)]
pub struct Health {
    config: FailsafeConfig,
    sources: [SourceState; 3],
    overrun_history: u64,
    terminated: bool,
    fence_breached: bool,
    home: HomeOffset,
}

impl Health {
    /// A monitor with every source lost (waiting for its first samples), or, with
    /// `start_healthy`, every source healthy (a simulation that starts in the air).
    pub fn new(config: FailsafeConfig, start_healthy: bool) -> Self {
        Self {
            config,
            sources: [SourceState {
                healthy: start_healthy,
                fresh_since_ns: None,
            }; 3],
            overrun_history: 0,
            terminated: false,
            fence_breached: false,
            home: HomeOffset::default(),
        }
    }

    /// Moves the geofence's centre and the reference of its ceiling to a new home.
    pub fn set_home(&mut self, home: HomeOffset) {
        self.home = home;
    }

    /// The configuration.
    pub fn config(&self) -> &FailsafeConfig {
        &self.config
    }

    /// Whether `source` is healthy.
    pub fn healthy(&self, source: Source) -> bool {
        self.sources[source.index()].healthy
    }

    /// The first unhealthy source, if any.
    pub fn first_unhealthy(&self) -> Option<Source> {
        Source::ALL.into_iter().find(|s| !self.healthy(*s))
    }

    /// Whether the terminate action is engaged.
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// Whether the airplane is outside the geofence.
    pub fn fence_breached(&self) -> bool {
        self.fence_breached
    }

    /// The failsafe flags ([`flags`]).
    pub fn flags(&self) -> u8 {
        let mut f = 0;
        if !self.healthy(Source::Gps) {
            f |= flags::GPS_LOST;
        }
        if !self.healthy(Source::Ahrs) {
            f |= flags::AHRS_LOST;
        }
        if !self.healthy(Source::Pitot) {
            f |= flags::PITOT_LOST;
        }
        if self.terminated {
            f |= flags::TERMINATED;
        }
        if self.fence_breached {
            f |= flags::FENCE;
        }
        f
    }

    /// Engages the terminate action now (a failsafe decided outside this monitor).
    pub(crate) fn terminate_now(&mut self, now: u64, events: &mut EventQueue) {
        if !self.terminated {
            self.terminate(now, events);
        }
    }

    fn terminate(&mut self, now: u64, events: &mut EventQueue) {
        self.terminated = true;
        events.push(Event {
            t_ns: now,
            kind: EventKind::Terminated,
            source: None,
            value: f64::NAN,
        });
    }

    /// Clears the latched terminate action (on disarming).
    pub fn clear_termination(&mut self) {
        self.terminated = false;
    }

    /// One cycle's update at `m.t_ns`: ages each source, counts `overrun`, checks the fence
    /// when `armed`; transitions go to `events`.
    pub fn update(
        &mut self,
        m: &Measurement,
        overrun: bool,
        missed_periods: u32,
        armed: bool,
        events: &mut EventQueue,
    ) {
        let now = m.t_ns;
        if missed_periods > 0 {
            events.push(Event {
                t_ns: now,
                kind: EventKind::MissedPeriods,
                source: None,
                value: f64::from(missed_periods),
            });
        }
        let release_ns = secs_to_ns(self.config.release_s);
        for source in Source::ALL {
            let timeout = self.config.timeout_ns(source);
            let age = m.sources.age_ns(source, now);
            let fresh = age.is_some_and(|a| a <= timeout);
            let st = &mut self.sources[source.index()];
            if st.healthy {
                if !fresh {
                    st.healthy = false;
                    st.fresh_since_ns = None;
                    events.push(Event {
                        t_ns: now,
                        kind: EventKind::SourceLost,
                        source: Some(source),
                        value: age.map_or(f64::NAN, |a| a as f64 / 1e9),
                    });
                }
            } else if fresh {
                let since = *st
                    .fresh_since_ns
                    .get_or_insert(m.sources.last(source).unwrap_or(now));
                if now.saturating_sub(since) >= release_ns {
                    st.healthy = true;
                    st.fresh_since_ns = None;
                    events.push(Event {
                        t_ns: now,
                        kind: EventKind::SourceHealthy,
                        source: Some(source),
                        value: f64::NAN,
                    });
                }
            } else {
                st.fresh_since_ns = None;
            }
        }
        // A skipped period is a late one: the storm rule counts the periods of the last 64 that
        // did not get their cycle on time, so a stall weighs as much as the overruns it hides.
        self.overrun_history = match missed_periods {
            0 => self.overrun_history,
            k if k >= 64 => u64::MAX,
            k => (self.overrun_history << k) | ((1u64 << k) - 1),
        };
        self.overrun_history = (self.overrun_history << 1) | u64::from(overrun);
        if !armed {
            self.fence_breached = false;
            return;
        }
        let storm = self.config.overrun_storm > 0
            && self.overrun_history.count_ones() >= self.config.overrun_storm;
        let all_lost = Source::ALL.iter().all(|s| !self.healthy(*s));
        if !self.terminated && (storm || all_lost) {
            if storm {
                events.push(Event {
                    t_ns: now,
                    kind: EventKind::OverrunStorm,
                    source: None,
                    value: f64::from(self.overrun_history.count_ones()),
                });
            }
            self.terminate(now, events);
        }
        if let Some(fence) = self.config.geofence {
            if self.healthy(Source::Gps) {
                let [hn, he] = self.home.ne_m;
                let dist = libm::hypot(m.pos_ned_m.x - hn, m.pos_ned_m.y - he);
                let height_m = m.altitude_m - self.home.up_m;
                let out = dist > fence.radius_m || height_m > fence.ceiling_m;
                // Back inside with a margin, so that the boundary does not chatter.
                let clear = dist < 0.9 * fence.radius_m && height_m < fence.ceiling_m - 5.0;
                if !self.fence_breached && out {
                    self.fence_breached = true;
                    events.push(Event {
                        t_ns: now,
                        kind: EventKind::FenceBreach,
                        source: None,
                        value: if dist > fence.radius_m {
                            dist
                        } else {
                            m.altitude_m
                        },
                    });
                    if fence.action == FenceAction::Terminate && !self.terminated {
                        self.terminate(now, events);
                    }
                } else if self.fence_breached && clear {
                    self.fence_breached = false;
                    events.push(Event {
                        t_ns: now,
                        kind: EventKind::FenceClear,
                        source: None,
                        value: dist,
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::measurement::SourceTimes;
    use nalgebra::Vector3;

    const MS: u64 = 1_000_000;

    fn measurement(t_ns: u64, last: [Option<u64>; 3]) -> Measurement {
        Measurement {
            t_ns,
            sources: SourceTimes { last_good_ns: last },
            euler_rad: Vector3::zeros(),
            omega_body_radps: Vector3::zeros(),
            altitude_m: 50.0,
            climb_rate_mps: 0.0,
            airspeed_mps: 7.0,
            rotor_speed_radps: 400.0,
            specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.8),
            pos_ned_m: Vector3::zeros(),
            vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        }
    }

    fn drain(q: &mut EventQueue) -> Vec<Event> {
        std::iter::from_fn(|| q.pop()).collect()
    }

    #[test]
    fn a_silent_gps_is_lost_in_the_first_cycle_past_its_timeout_and_released_with_hysteresis() {
        let mut h = Health::new(FailsafeConfig::default(), true);
        let mut q = EventQueue::default();
        // Cycles every 10 ms; the GPS gives its last fix at 2.000 s, AHRS and Pitot keep going.
        let mut lost_at = None;
        for k in 0..400u64 {
            let t = k * 10 * MS;
            let gps = Some(t.min(2000 * MS) / (200 * MS) * (200 * MS));
            h.update(
                &measurement(t, [gps, Some(t), Some(t)]),
                false,
                0,
                true,
                &mut q,
            );
            if lost_at.is_none() && !h.healthy(Source::Gps) {
                lost_at = Some(t);
            }
        }
        // Time-out 1 s after the 2.000 s fix: lost at the first cycle past 3.000 s.
        assert_eq!(lost_at, Some(3010 * MS));
        let events = drain(&mut q);
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].kind, EventKind::SourceLost);
        assert_eq!(events[0].source, Some(Source::Gps));
        assert!((events[0].value - 1.01).abs() < 1e-12);
        // Fixes return at 4.0 s; healthy after 1 s of them (release_s), not before.
        let mut healthy_at = None;
        for k in 400..700u64 {
            let t = k * 10 * MS;
            let gps = Some(t / (200 * MS) * (200 * MS));
            h.update(
                &measurement(t, [gps, Some(t), Some(t)]),
                false,
                0,
                true,
                &mut q,
            );
            if healthy_at.is_none() && h.healthy(Source::Gps) {
                healthy_at = Some(t);
            }
        }
        assert_eq!(healthy_at, Some(5000 * MS));
        let events = drain(&mut q);
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].kind, EventKind::SourceHealthy);
    }

    #[test]
    fn a_gap_while_recovering_restarts_the_release_time() {
        let cfg = FailsafeConfig::default();
        let mut h = Health::new(cfg, false);
        let mut q = EventQueue::default();
        // AHRS packets every 10 ms from 0 to 0.5 s, a 0.3 s gap, then again.
        for k in 0..200u64 {
            let t = k * 10 * MS;
            let ahrs = if (500 * MS..800 * MS).contains(&t) {
                Some(500 * MS)
            } else {
                Some(t)
            };
            h.update(&measurement(t, [None, ahrs, None]), false, 0, false, &mut q);
            if t < 1800 * MS {
                assert!(!h.healthy(Source::Ahrs), "healthy too early at {t}");
            }
        }
        assert!(h.healthy(Source::Ahrs));
        // Disarmed: nothing terminates although the GPS and Pitot never came.
        assert!(!h.terminated());
    }

    #[test]
    fn losing_every_source_while_armed_terminates_and_latches() {
        let mut h = Health::new(FailsafeConfig::default(), true);
        let mut q = EventQueue::default();
        for k in 0..300u64 {
            let t = k * 10 * MS;
            let last = Some(t.min(500 * MS));
            h.update(&measurement(t, [last, last, last]), false, 0, true, &mut q);
        }
        assert!(h.terminated());
        assert_eq!(
            h.flags(),
            flags::GPS_LOST | flags::AHRS_LOST | flags::PITOT_LOST | flags::TERMINATED
        );
        let kinds: Vec<_> = drain(&mut q).iter().map(|e| e.kind).collect();
        assert_eq!(
            kinds,
            [
                EventKind::SourceLost, // AHRS at 0.71 s
                EventKind::SourceLost, // Pitot at 1.01 s
                EventKind::SourceLost, // GPS at 1.51 s
                EventKind::Terminated
            ]
        );
    }

    #[test]
    fn an_overrun_storm_terminates() {
        let cfg = FailsafeConfig {
            overrun_storm: 10,
            ..FailsafeConfig::default()
        };
        let mut h = Health::new(cfg, true);
        let mut q = EventQueue::default();
        for k in 0..20u64 {
            let t = k * 10 * MS;
            h.update(&measurement(t, [Some(t); 3]), k % 2 == 0, 0, true, &mut q);
        }
        // Every other cycle overran: the tenth overrun is at cycle 18.
        assert!(h.terminated());
        let e: Vec<_> = drain(&mut q);
        assert_eq!(e[0].kind, EventKind::OverrunStorm);
        assert_eq!(e[0].t_ns, 180 * MS);
        assert_eq!(e[0].value, 10.0);
    }

    #[test]
    fn missed_periods_count_toward_the_storm_and_are_events() {
        let cfg = FailsafeConfig {
            overrun_storm: 32,
            ..FailsafeConfig::default()
        };
        let mut h = Health::new(cfg, true);
        let mut q = EventQueue::default();
        // Ten on-time cycles, then a stall of 20 periods: no storm yet (20 of 64).
        for k in 0..10u64 {
            let t = k * 10 * MS;
            h.update(&measurement(t, [Some(t); 3]), false, 0, true, &mut q);
        }
        let t = 300 * MS;
        h.update(&measurement(t, [Some(t); 3]), false, 20, true, &mut q);
        assert!(!h.terminated());
        let e = drain(&mut q);
        assert_eq!(e.len(), 1);
        assert_eq!(
            (e[0].kind, e[0].t_ns, e[0].value),
            (EventKind::MissedPeriods, t, 20.0)
        );
        // A second stall of 12 makes 32 late periods of the last 64: the storm rule sees it,
        // although no cycle ever overran.
        let t = 440 * MS;
        h.update(&measurement(t, [Some(t); 3]), false, 12, true, &mut q);
        assert!(h.terminated());
        let kinds: Vec<_> = drain(&mut q).iter().map(|e| (e.kind, e.value)).collect();
        assert_eq!(kinds[0], (EventKind::MissedPeriods, 12.0));
        assert_eq!(kinds[1], (EventKind::OverrunStorm, 32.0));
        // A stall longer than the window fills it.
        let mut h = Health::new(cfg, true);
        h.update(&measurement(0, [Some(0); 3]), false, 1000, true, &mut q);
        assert!(h.terminated());
    }

    #[test]
    fn the_geofence_breaches_and_clears_with_a_margin() {
        let cfg = FailsafeConfig {
            geofence: Some(Geofence {
                radius_m: 100.0,
                ceiling_m: 120.0,
                action: FenceAction::Return,
            }),
            ..FailsafeConfig::default()
        };
        let mut h = Health::new(cfg, true);
        let mut q = EventQueue::default();
        let mut m = measurement(0, [Some(0); 3]);
        for (north, breached) in [(50.0, false), (101.0, true), (95.0, true), (89.0, false)] {
            m.pos_ned_m.x = north;
            h.update(&m, false, 0, true, &mut q);
            assert_eq!(h.fence_breached(), breached, "at {north} m");
        }
        let e = drain(&mut q);
        assert_eq!(e.len(), 2);
        assert_eq!((e[0].kind, e[0].value), (EventKind::FenceBreach, 101.0));
        assert_eq!(e[1].kind, EventKind::FenceClear);
    }
}

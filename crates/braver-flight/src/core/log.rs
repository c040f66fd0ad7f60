//! The flight log: every control cycle of a run (simulated or real) to an MCAP file through
//! braver-io's logger, so that a flight can be plotted in Foxglove and replayed bit for bit.
//!
//! Per cycle: the raw bytes of each sensor as received (`/raw/gps`, `/raw/ahrs`,
//! `/raw/airspeed`), the estimate (`/state`), the true or estimated pose (`/attitude`,
//! foxglove.PoseInFrame, of the estimate, and the same pose as frame transforms for Foxglove's 3D
//! panel, `/tf`), the set-points (`/controller`), the commands (`/actuators`) and the
//! loop timing (`/timing`); a GPS fix (`/gps/fix`, foxglove.LocationFix) when one arrived, and
//! the parser counters (`/counters`) once a second; every health, arming and failsafe event
//! (`/events`).
//!
//! The same messages can go live to Foxglove ([`FlightLog::open`] with a
//! [`Publish`] hook, e.g. braver-io's `live` server): the log's writer thread hands them on.
//!
//! What the ground link changed before a cycle that the other channels do not show (a
//! mission, a current item, gains) goes to `/ground` ([`GroundChange`] records, their numbers
//! as [`item_values`] and [`gains_values`] lay them out), and [`GroundReplay`] makes the same
//! changes again in replay before the same cycle.
//!
//! The log is stamped with the wall clock: a message's MCAP log time is the time the log was
//! opened plus its cycle's flight time, so Foxglove's timeline shows the date of the flight;
//! the messages keep the flight time (`t_ns`), and braver-io's reader (replay, the Python
//! readers) subtracts the origin again.
//!
//! In flight the loop never waits for the log (a full queue drops and counts). A simulation
//! runs faster than real time, so there [`FlightLog::record`] can be told to wait for room in
//! the queue instead: nothing is lost.

use crate::core::autopilot::LoiterCircle;
use crate::core::controller::Gains;
use crate::core::cycle::{CycleRecord, FlightCore};
use crate::core::event::Event;
use crate::core::home::Home;
use crate::core::mission::{MAX_MISSION_ITEMS, Mission, MissionItem, NavCommand};
use crate::core::params::PARAMS;
use braver_io::mcap_log::{
    ActuatorCommands, Attitude, ControllerOutput, CounterRecord, EstimatorState, EventRecord,
    GROUND_VALUES, GpsFix, GroundChange, LogConfig, LogError, LogRecord, LogStats, LoopTiming,
    SensorId, VehicleState,
};
use braver_io::mcap_log::{Logger, Publish};
use std::path::Path;

/// Queue capacity of a flight log, records (about ten cycles' worth per slot of headroom).
const QUEUE_CAPACITY: usize = 16_384;
/// Most records one control cycle enqueues.
const RECORDS_PER_CYCLE: usize = 18;

/// A flight log being written.
pub struct FlightLog {
    logger: Logger,
    wait_for_room: bool,
    next_counters_ns: u64,
}

impl std::fmt::Debug for FlightLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FlightLog")
            .field("logger", &self.logger)
            .finish_non_exhaustive()
    }
}

impl FlightLog {
    /// Creates the MCAP file. `wait_for_room`: block when the queue is full (simulation)
    /// instead of dropping (flight).
    pub fn create(path: impl AsRef<Path>, wait_for_room: bool) -> Result<Self, LogError> {
        Self::open(Some(path.as_ref()), None, wait_for_room)
    }

    /// Creates the MCAP file if `path` is given, and hands every message to `live` if given.
    pub fn open(
        path: Option<&Path>,
        live: Option<Box<dyn Publish>>,
        wait_for_room: bool,
    ) -> Result<Self, LogError> {
        let config = LogConfig {
            queue_capacity: QUEUE_CAPACITY,
            // A simulation writes minutes of flight in a fraction of a second: without a message
            // cap its chunks would grow past what a reader accepts (64 MiB). In flight the
            // 0.5 s timer closes them first (about 450 messages at 100 Hz).
            chunk_max_messages: 4096,
            log_time_origin_unix_ns: Some(wall_clock_unix_ns()),
            ..LogConfig::default()
        };
        Ok(Self {
            logger: Logger::open(path, live, config)?,
            wait_for_room,
            next_counters_ns: 0,
        })
    }

    /// The log on any seekable writer `w` (a file the caller opened, a buffer), dropping records
    /// when its queue is full; its log times are the flight times (no wall-clock origin).
    pub fn with_writer(
        w: impl std::io::Write + std::io::Seek + Send + 'static,
    ) -> Result<Self, LogError> {
        let config = LogConfig {
            queue_capacity: QUEUE_CAPACITY,
            chunk_max_messages: 4096,
            ..LogConfig::default()
        };
        Ok(Self {
            logger: Logger::with_writer(w, config)?,
            wait_for_room: false,
            next_counters_ns: 0,
        })
    }

    fn push(&mut self, record: LogRecord) {
        self.logger.log(record);
    }

    /// Logs one control cycle.
    pub fn record(&mut self, tick: &CycleRecord<'_>) {
        if self.wait_for_room {
            let ground = if tick.changed.mission {
                tick.mission.len().max(1)
            } else {
                0
            } + 2;
            while self.logger.queued() + RECORDS_PER_CYCLE + ground > QUEUE_CAPACITY {
                std::thread::sleep(std::time::Duration::from_micros(200));
            }
        }
        let t = tick.t_ns;
        if tick.changed.any() {
            self.ground(tick);
        }
        let input = &tick.input;
        if !input.gps.is_empty() {
            self.logger.log_raw(t, SensorId::Gps, input.gps);
        }
        if !input.ahrs.is_empty() {
            self.logger.log_raw(t, SensorId::Ahrs, input.ahrs);
        }
        for read in input.pitot {
            self.logger.log_raw(t, SensorId::Airspeed, read);
        }
        for read in input.baro {
            self.logger.log_raw(t, SensorId::Baro, read);
        }
        if !input.rc.is_empty() {
            self.logger.log_raw(t, SensorId::Rc, input.rc);
        }
        if let Some(fix) = tick.gps_fix {
            self.push(LogRecord::Gps(GpsFix {
                t_ns: t,
                lat_deg: fix.lat_deg,
                lon_deg: fix.lon_deg,
                height_m: fix.height_m,
                h_acc_m: fix.h_acc_m,
                v_acc_m: fix.v_acc_m,
                fix_type: fix.fix_type,
            }));
        }
        let est = tick.estimator;
        if est.initialised() {
            let inn = est.innovations();
            let v = est.variances();
            let mut variances = [0.0; 17];
            variances.copy_from_slice(v.as_slice());
            let w = est.wind_ne_mps();
            self.push(LogRecord::Estimator(EstimatorState {
                t_ns: t,
                position_ned_m: est.pos_ned_m().into(),
                velocity_ned_mps: est.vel_ned_mps().into(),
                wind_ne_mps: [w.x, w.y],
                attitude_error_rad: est.attitude_error_rad().into(),
                accel_bias_z_mps2: est.accel_bias_z_mps2(),
                pitot_scale: est.pitot_scale(),
                gps_error_ned_m: est.gps_bias_m().into(),
                baro_bias_m: est.baro_bias_m(),
                variances,
                gps_pos_innovation_m: inn.gps_pos_m,
                gps_vel_innovation_mps: inn.gps_vel_mps,
                gps_pos_nis: inn.gps_pos_nis,
                airspeed_innovation_mps: inn.airspeed_mps,
                sideslip_innovation_rad: inn.sideslip_rad,
                air_nis: inn.air_nis,
                baro_innovation_m: inn.baro_m,
                baro_nis: inn.baro_nis,
                gps_rejected: est.counters().gps_rejected,
                resets: est.counters().resets,
            }));
        }
        let m = tick.measurement;
        self.push(LogRecord::State(VehicleState {
            t_ns: t,
            position_ned_m: m.pos_ned_m.into(),
            velocity_ned_mps: m.vel_ned_mps.into(),
            roll_pitch_yaw_rad: [m.euler_rad[2], m.euler_rad[1], m.euler_rad[0]],
            body_rates_radps: m.omega_body_radps.into(),
            airspeed_mps: m.airspeed_mps,
        }));
        let e = m.euler_rad;
        let pose = Attitude::from_euler(t, m.pos_ned_m.into(), e[2], e[1], e[0]);
        self.push(LogRecord::Attitude(pose));
        self.push(LogRecord::Transform(pose));
        // The configured mode and its set-points (what replay flies again), beside the attitude
        // set-points the controller derived from them.
        let st = tick.status;
        let sp = st.euler_setpoint_rad;
        let targets = tick.mode.targets();
        self.push(LogRecord::Controller(ControllerOutput {
            t_ns: t,
            mode: tick.mode.number(),
            roll_cmd_rad: sp[2],
            pitch_cmd_rad: sp[1],
            heading_cmd_rad: targets.heading_rad,
            airspeed_cmd_mps: targets.airspeed_mps.unwrap_or(f64::NAN),
            altitude_cmd_m: targets.altitude_m.unwrap_or(f64::NAN),
            armed: tick.armed,
            failsafe: tick.failsafe,
        }));
        let c = tick.controls;
        self.push(LogRecord::Actuators(ActuatorCommands {
            t_ns: t,
            aileron_rad: c.aileron_rad,
            elevator_rad: c.elevator_rad,
            rudder_rad: c.rudder_rad,
            throttle: c.throttle,
        }));
        self.push(LogRecord::Timing(LoopTiming {
            t_ns: t,
            cycle: tick.cycle,
            period_ns: tick.period_ns,
            compute_ns: tick.compute_ns,
            lateness_ns: tick.lateness_ns,
            // The flag the failsafes saw this cycle: the previous cycle overran (replay feeds
            // it back).
            overrun: tick.input.overran,
            missed_periods: tick.input.missed_periods,
        }));
        if t >= self.next_counters_ns {
            self.next_counters_ns = t + 1_000_000_000;
            let (gps, ahrs) = tick.parsers;
            self.push(LogRecord::Counters(CounterRecord::new(
                t,
                SensorId::Gps,
                gps,
            )));
            self.push(LogRecord::Counters(CounterRecord::new(
                t,
                SensorId::Ahrs,
                ahrs,
            )));
        }
    }

    fn ground(&mut self, tick: &CycleRecord<'_>) {
        let change = |change, index: usize, count: usize, values| {
            LogRecord::Ground(GroundChange {
                t_ns: tick.t_ns,
                change,
                index: index as u16,
                count: count as u16,
                values,
            })
        };
        let c = tick.changed;
        if c.gains {
            self.push(change("gains", 0, 0, gains_values(tick.gains)));
        }
        if c.mission {
            let items = tick.mission.items();
            if items.is_empty() {
                self.push(change("mission_item", 0, 0, [f64::NAN; GROUND_VALUES]));
            }
            for (i, item) in items.iter().enumerate() {
                self.push(change("mission_item", i, items.len(), item_values(item)));
            }
        }
        if c.current_item {
            let i = tick.current_item;
            self.push(change("current_item", i, 0, [f64::NAN; GROUND_VALUES]));
        }
        if c.loiter {
            self.push(change("loiter", 0, 0, loiter_values(&tick.loiter)));
        }
        if c.home {
            let mut v = [f64::NAN; GROUND_VALUES];
            let h = tick.home;
            v[..3].copy_from_slice(&[h.lat_deg, h.lon_deg, h.h_msl_m]);
            self.push(change("home", 0, 0, v));
        }
    }

    /// Logs a flight event.
    pub fn event(&mut self, e: &Event) {
        self.push(LogRecord::Event(EventRecord {
            t_ns: e.t_ns,
            event: e.kind.name(),
            source: e.source.map_or("", |s| s.name()),
            value: e.value,
        }));
    }

    /// Records dropped so far (zero when waiting for room).
    pub fn dropped(&self) -> u64 {
        self.logger.dropped()
    }

    /// Whether the log's writer has failed and ended (records since are dropped).
    pub fn writer_failed(&self) -> bool {
        self.logger.writer_failed()
    }

    /// Writes what is queued and closes the file.
    pub fn finish(self) -> Result<LogStats, LogError> {
        self.logger.finish()
    }
}

/// A mission item's numbers in a [`GroundChange`]: MAV_CMD, latitude and longitude (degrees),
/// altitude above home (m), airspeed (m/s), acceptance radius (m), loiter radius (m), loiter
/// time (s); the rest NaN.
pub fn item_values(item: &MissionItem) -> [f64; GROUND_VALUES] {
    let mut v = [f64::NAN; GROUND_VALUES];
    v[..8].copy_from_slice(&[
        f64::from(item.command.mav_cmd()),
        item.lat_deg,
        item.lon_deg,
        item.altitude_m,
        item.airspeed_mps,
        item.acceptance_radius_m,
        item.loiter_radius_m,
        item.loiter_time_s,
    ]);
    v
}

/// The item of [`item_values`]' numbers, checked.
pub fn item_of_values(v: &[f64; GROUND_VALUES]) -> Result<MissionItem, String> {
    let command = NavCommand::from_mav_cmd(v[0] as u16)
        .filter(|_| v[0].fract() == 0.0 && (0.0..=65535.0).contains(&v[0]))
        .ok_or_else(|| format!("no navigation command {}", v[0]))?;
    let item = MissionItem {
        command,
        lat_deg: v[1],
        lon_deg: v[2],
        altitude_m: v[3],
        airspeed_mps: v[4],
        acceptance_radius_m: v[5],
        loiter_radius_m: v[6],
        loiter_time_s: v[7],
    };
    item.check()?;
    Ok(item)
}

/// The slots of the gains record that hold the yaw axis's k_s1 and k_s2 of law (15), which no
/// parameter sets (zero: no yaw loop) but a controller built in code may fly.
pub const YAW_SLOTS: [usize; 2] = [0, 3];

/// The gains' numbers in a [`GroundChange`]: each parameter's stored value (radians for one
/// given in degrees) in its slot ([`crate::core::params::Param::log_slot`]; the attitude law's k_s1
/// and k_s2, each in the law's ψ, θ, φ order, the altitude PID, the pitch limit, the heading
/// gain, the bank limit, the airspeed PI, and L1 guidance's period, damping, loiter and
/// acceptance radii), the yaw gains in [`YAW_SLOTS`].
pub fn gains_values(g: &Gains) -> [f64; GROUND_VALUES] {
    let mut v = [f64::NAN; GROUND_VALUES];
    let [ks1, ks2] = YAW_SLOTS;
    (v[ks1], v[ks2]) = (g.attitude.ks1.x, g.attitude.ks2.x);
    for p in &PARAMS {
        if let (Some(slot), Some(x)) = (p.log_slot, p.stored(g)) {
            v[slot] = x;
        }
    }
    v
}

/// The gains of [`gains_values`]' numbers, checked as the loop checks the gains a ground
/// station sends (finite numbers, the guidance's within their ranges).
pub fn gains_of_values(v: &[f64; GROUND_VALUES]) -> Result<Gains, String> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err("gains must be finite".into());
    }
    let mut g = Gains::default();
    let [ks1, ks2] = YAW_SLOTS;
    (g.attitude.ks1.x, g.attitude.ks2.x) = (v[ks1], v[ks2]);
    for p in &PARAMS {
        if let Some(slot) = p.log_slot {
            p.set_stored(&mut g, v[slot]);
        }
    }
    g.guidance.check()?;
    Ok(g)
}

/// A loiter circle's numbers in a [`GroundChange`]: centre north and east (m), radius (m),
/// clockwise (1) or not (0); NaN after.
pub fn loiter_values(c: &LoiterCircle) -> [f64; GROUND_VALUES] {
    let mut v = [f64::NAN; GROUND_VALUES];
    v[..4].copy_from_slice(&[
        c.center_ne_m[0],
        c.center_ne_m[1],
        c.radius_m,
        f64::from(u8::from(c.clockwise)),
    ]);
    v
}

/// The loiter circle of a [`GroundChange`]'s numbers ([`loiter_values`]).
pub fn loiter_of_values(v: &[f64; GROUND_VALUES]) -> Result<LoiterCircle, String> {
    let [n, e, r, cw] = [v[0], v[1], v[2], v[3]];
    if !(n.is_finite() && e.is_finite() && r.is_finite() && r >= 0.0 && (cw == 0.0 || cw == 1.0)) {
        return Err(format!("loiter circle [{n}, {e}, {r}, {cw}] out of bounds"));
    }
    Ok(LoiterCircle {
        center_ne_m: [n, e],
        radius_m: r,
        clockwise: cw == 1.0,
    })
}

/// The ground changes of one logged cycle, gathered from its `/ground` records and made again
/// before the cycle in replay: gains, then the mission, then the current item.
#[derive(Debug, Default)]
pub struct GroundReplay {
    gains: Option<Gains>,
    items: Vec<MissionItem>,
    mission: Option<Mission>,
    current_item: Option<usize>,
    loiter: Option<LoiterCircle>,
    home: Option<Home>,
}

impl GroundReplay {
    /// Takes one record; an error says what is wrong with it.
    pub fn take(&mut self, r: &GroundChange) -> Result<(), String> {
        match r.change {
            "gains" => self.gains = Some(gains_of_values(&r.values)?),
            "mission_item" => {
                let (i, n) = (usize::from(r.index), usize::from(r.count));
                if n > MAX_MISSION_ITEMS || (n > 0 && i >= n) || i != self.items.len() {
                    return Err(format!("mission item {i} of {n} out of order"));
                }
                if n == 0 {
                    self.mission = Some(Mission::new());
                } else {
                    self.items.push(item_of_values(&r.values)?);
                    if self.items.len() == n {
                        let m = Mission::from_items(&self.items).map_err(|e| e.to_string())?;
                        self.mission = Some(m);
                        self.items.clear();
                    }
                }
            }
            "current_item" => self.current_item = Some(usize::from(r.index)),
            "loiter" => self.loiter = Some(loiter_of_values(&r.values)?),
            // Latitude and longitude (degrees), height above mean sea level (m).
            "home" => {
                self.home = Some(Home {
                    lat_deg: r.values[0],
                    lon_deg: r.values[1],
                    h_msl_m: r.values[2],
                })
            }
            other => return Err(format!("unknown change {other:?}")),
        }
        Ok(())
    }

    /// Makes the changes to `core`.
    pub fn apply(self, core: &mut FlightCore) {
        if let Some(h) = self.home {
            // Taken in flight about the same origin, so taken again; a log altered to hold
            // another departs from the flight there, which the replay's comparison shows.
            let _ = core.set_home(h);
        }
        if let Some(g) = self.gains {
            core.set_gains(g);
        }
        if let Some(m) = &self.mission {
            core.set_mission(m);
        }
        if let Some(i) = self.current_item {
            core.set_current_item(i);
        }
        if let Some(c) = self.loiter {
            core.loiter_at(c);
        }
    }
}

/// Now on the wall clock, ns since the Unix epoch (0 on a clock set before 1970).
fn wall_clock_unix_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

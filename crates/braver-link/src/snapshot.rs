//! What the control loop hands the link each cycle, and the two ends of the wait-free queues
//! between them.
//!
//! The loop's end ([`LoopEnd`]) is the only part of this crate the control thread touches:
//! [`LoopEnd::publish`] copies a [`Snapshot`] of the flight core into an `rtrb` ring and
//! [`LoopEnd::command`] takes a ground command out of another, both wait-free and allocation
//! free; a full ring drops the snapshot (counted) instead of waiting, so a link thread that is
//! slow, blocked or gone costs the loop nothing.

use braver_flight::core::guidance::GuidanceOutput;
use braver_flight::core::health::Event;
use braver_flight::core::measurement::Source;
use braver_flight::core::rc::{Drive, RcMode};
use braver_flight::host::ground::GroundCommand;
use braver_flight::{FlightCore, Home};

/// The GPS solution last decoded.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GpsInfo {
    /// u-blox fix type (0 none, 2 2-D, 3 3-D).
    pub fix_type: u8,
    /// Satellites used.
    pub num_sv: u8,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Height above mean sea level, m.
    pub h_msl_m: f64,
    /// Horizontal accuracy, m.
    pub h_acc_m: f64,
    /// Vertical accuracy, m.
    pub v_acc_m: f64,
}

/// One cycle of the flight as the ground sees it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Snapshot {
    /// Loop time, ns.
    pub t_ns: u64,
    /// Armed.
    pub armed: bool,
    /// Flying ([`braver_flight::host::ground::in_flight`]).
    pub in_flight: bool,
    /// The mode's number.
    pub mode: u8,
    /// Loiter flies a circle the ground asked (ArduPlane's GUIDED).
    pub guided: bool,
    /// Health of the GPS, AHRS and Pitot ([`Source::ALL`] order).
    pub healthy: [bool; 3],
    /// The terminate action is engaged.
    pub terminated: bool,
    /// The failsafe flags.
    pub failsafe: u8,
    /// Euler angles ψ, θ, φ, rad.
    pub euler_rad: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub omega_body_radps: [f64; 3],
    /// Position north, east, down of home, m.
    pub pos_ned_m: [f64; 3],
    /// Velocity north, east, down, m/s.
    pub vel_ned_mps: [f64; 3],
    /// Altitude above home, m.
    pub altitude_m: f64,
    /// Climb rate, m/s.
    pub climb_rate_mps: f64,
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Aileron, elevator, rudder (rad) and throttle (0..1).
    pub controls: [f64; 4],
    /// Surface travel, rad.
    pub travel_rad: [f64; 3],
    /// Attitude set-point ψ, θ, φ, rad.
    pub setpoint_euler_rad: [f64; 3],
    /// Altitude reference, m (NaN: none).
    pub altitude_ref_m: f64,
    /// Airspeed reference, m/s (NaN: none).
    pub airspeed_ref_mps: f64,
    /// The guidance's figures.
    pub guidance: GuidanceOutput,
    /// Current mission item.
    pub mission_current: u16,
    /// Mission items.
    pub mission_count: u16,
    /// The last GPS solution, if any.
    pub gps: Option<GpsInfo>,
    /// Home ([`FlightCore::home`]; the navigation origin until the ground moves it).
    pub home: Home,
    /// The safety pilot's RC mode when it flies the airplane (manual or fbwa by the
    /// transmitter's switch), else `None` (the automatic mode above flies).
    pub rc_mode: Option<RcMode>,
}

impl Snapshot {
    /// The snapshot of `core` after a cycle.
    pub fn of(core: &FlightCore) -> Self {
        let m = core.measurement();
        let st = core.controller().status();
        let c = core.controls();
        let travel = core.controller().aircraft().surface_travel_rad();
        let h = core.health();
        let ap = core.autopilot();
        Self {
            t_ns: m.t_ns,
            armed: core.armed(),
            in_flight: braver_flight::host::ground::in_flight(core),
            mode: core.config().mode.number(),
            guided: ap.guided(),
            healthy: Source::ALL.map(|s| h.healthy(s)),
            terminated: h.terminated(),
            failsafe: h.flags(),
            euler_rad: m.euler_rad.into(),
            omega_body_radps: m.omega_body_radps.into(),
            pos_ned_m: m.pos_ned_m.into(),
            vel_ned_mps: m.vel_ned_mps.into(),
            altitude_m: m.altitude_m,
            climb_rate_mps: m.climb_rate_mps,
            airspeed_mps: m.airspeed_mps,
            controls: [c.aileron_rad, c.elevator_rad, c.rudder_rad, c.throttle],
            travel_rad: travel.into(),
            setpoint_euler_rad: st.euler_setpoint_rad,
            altitude_ref_m: st.altitude_ref_m,
            airspeed_ref_mps: st.airspeed_ref_mps,
            guidance: *ap.output(),
            mission_current: ap.current_item().min(usize::from(u16::MAX)) as u16,
            mission_count: ap.mission().len() as u16,
            gps: core.nav().last_fix().map(|f| GpsInfo {
                fix_type: f.fix_type,
                num_sv: f.num_sv,
                lat_deg: f.lat_deg,
                lon_deg: f.lon_deg,
                h_msl_m: f.h_msl_m,
                h_acc_m: f.h_acc_m,
                v_acc_m: f.v_acc_m,
            }),
            home: *core.home(),
            rc_mode: match core.drive() {
                Drive::Manual => Some(RcMode::Manual),
                Drive::Fbwa => Some(RcMode::Fbwa),
                _ => None,
            },
        }
    }
}

/// Snapshots the ring holds (2 s at 100 Hz).
pub const SNAPSHOT_SLOTS: usize = 256;
/// Events the ring holds.
pub const EVENT_SLOTS: usize = 64;
/// Commands the ring holds.
pub const COMMAND_SLOTS: usize = 32;

/// The control loop's end of the link.
#[derive(Debug)]
pub struct LoopEnd {
    snapshots: rtrb::Producer<Snapshot>,
    events: rtrb::Producer<Event>,
    commands: rtrb::Consumer<(u32, GroundCommand)>,
    outcomes: rtrb::Producer<(u32, Option<braver_flight::host::ground::CommandRefusal>)>,
    dropped: u64,
}

/// The link thread's end.
#[derive(Debug)]
pub struct LinkEnd {
    /// Snapshots from the loop.
    pub snapshots: rtrb::Consumer<Snapshot>,
    /// Events from the loop.
    pub events: rtrb::Consumer<Event>,
    /// Commands to the loop, each with a token its outcome comes back with.
    pub commands: rtrb::Producer<(u32, GroundCommand)>,
    /// Outcomes of the commands (`None`: done).
    pub outcomes: rtrb::Consumer<(u32, Option<braver_flight::host::ground::CommandRefusal>)>,
}

/// The two ends of a new link's queues.
pub fn queues() -> (LoopEnd, LinkEnd) {
    let (sp, sc) = rtrb::RingBuffer::new(SNAPSHOT_SLOTS);
    let (ep, ec) = rtrb::RingBuffer::new(EVENT_SLOTS);
    let (cp, cc) = rtrb::RingBuffer::new(COMMAND_SLOTS);
    let (op, oc) = rtrb::RingBuffer::new(COMMAND_SLOTS);
    (
        LoopEnd {
            snapshots: sp,
            events: ep,
            commands: cc,
            outcomes: op,
            dropped: 0,
        },
        LinkEnd {
            snapshots: sc,
            events: ec,
            commands: cp,
            outcomes: oc,
        },
    )
}

impl LoopEnd {
    /// Hands the link this cycle's snapshot; a full ring drops it (counted). Never waits.
    pub fn publish(&mut self, snapshot: &Snapshot) {
        if self.snapshots.push(*snapshot).is_err() {
            self.dropped += 1;
        }
    }

    /// Hands the link an event (for STATUSTEXT); a full ring drops it (counted).
    pub fn event(&mut self, e: &Event) {
        if self.events.push(*e).is_err() {
            self.dropped += 1;
        }
    }

    /// The next ground command, if one is waiting. Never waits.
    pub fn command(&mut self) -> Option<(u32, GroundCommand)> {
        self.commands.pop().ok()
    }

    /// Tells the link how command `token` went (dropped if the ring is full).
    pub fn outcome(
        &mut self,
        token: u32,
        refusal: Option<braver_flight::host::ground::CommandRefusal>,
    ) {
        if self.outcomes.push((token, refusal)).is_err() {
            self.dropped += 1;
        }
    }

    /// Snapshots, events and outcomes dropped because the link did not take them.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

//! Set-up shared by the integration tests and the flight, guidance and link benches: the
//! Braver's flight core in the air at its 7 m/s trim and the configuration it starts from, a
//! measurement of steady flight and one of a manoeuvre, a mission through points about home,
//! the ground link's configuration, and the `braver` binary run as a user runs it. Included with `#[path]` (not every user needs
//! every function).
#![allow(dead_code)]

use braver_dynamics::Aircraft;
use braver_dynamics::trim::{Trim, TrimRequest, trim};
use braver_flight::core::mission::{Mission, MissionItem};
use braver_flight::{CoreConfig, FlightCore, Gains, Home, Measurement, Mode, SourceTimes, Start};
use braver_io::airspeed::Ms4525;
use nalgebra::Vector3;

/// The cruise the benches and tests fly: 50 m, north, 7 m/s.
pub const CRUISE: Mode = Mode::Cruise {
    altitude_m: 50.0,
    heading_rad: 0.0,
    airspeed_mps: 7.0,
};

/// The default airframe's level trim at 7 m/s.
pub fn trim_7() -> (Aircraft, Trim) {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).expect("the Braver trims at 7 m/s");
    (aircraft, t)
}

/// A flight core in the air (armed) about `t`, flying `mode` at 100 Hz with the default gains.
pub fn core_in_flight(aircraft: &Aircraft, t: Trim, mode: Mode) -> FlightCore {
    let config = core_config(mode, Home::default(), Default::default(), Start::InFlight);
    FlightCore::new(aircraft.clone(), t, config)
}

/// The flight core's configuration the tests start from: `mode` at 100 Hz about `home` with
/// the default gains, failsafes and estimator, the Pitot sensor `pitot`, a static pressure of
/// 97 kPa, no RC receiver, started as `start`.
pub fn core_config(mode: Mode, home: Home, pitot: Ms4525, start: Start) -> CoreConfig {
    CoreConfig {
        mode,
        gains: Gains::default(),
        home,
        failsafe: Default::default(),
        pitot,
        static_pressure_pa: 97_000.0,
        period_ns: 10_000_000,
        start,
        estimator: Default::default(),
        rc: None,
    }
}

/// A measurement of a pull-up in a turn at 7.2 m/s (banked, climbing, every rate non-zero)
/// for the flight controller's own no-allocation test and its bench.
pub fn manoeuvre() -> (Mode, Measurement) {
    let mode = Mode::Cruise {
        altitude_m: 10.0,
        heading_rad: 0.3,
        airspeed_mps: 7.5,
    };
    let m = Measurement {
        t_ns: 0,
        sources: Default::default(),
        euler_rad: Vector3::new(0.1, 0.05, 0.3),
        omega_body_radps: Vector3::new(0.1, -0.05, 0.02),
        altitude_m: 8.0,
        climb_rate_mps: 0.2,
        airspeed_mps: 7.2,
        rotor_speed_radps: 420.0,
        specific_force_body_mps2: Vector3::new(0.3, 0.05, -9.6),
        pos_ned_m: Vector3::new(100.0, 20.0, -8.0),
        vel_ned_mps: Vector3::new(7.0, 0.5, -0.2),
    };
    (mode, m)
}

/// The ground link of the tests and benches: to `url` at `rates` about `home`, its parameters
/// the default gains and the 7 m/s, 50 m cruise, no mission, 10 m the lowest altitude a
/// command may ask.
pub fn link_config(
    url: braver_link::LinkUrl,
    rates: braver_link::telemetry::Rates,
    home: Home,
) -> braver_link::LinkConfig {
    braver_link::LinkConfig {
        url,
        rates,
        home,
        params: braver_link::params::Params {
            gains: Gains::default(),
            airspeed_mps: 7.0,
            altitude_m: 50.0,
        },
        mission: Default::default(),
        min_altitude_m: 10.0,
    }
}

/// Steady flight at 7 m/s on `course_rad`, wings level at the trim pitch, at `pos_ned_m`,
/// every source good at `t_ns`.
pub fn steady(t: &Trim, t_ns: u64, pos_ned_m: Vector3<f64>, course_rad: f64) -> Measurement {
    Measurement {
        t_ns,
        sources: SourceTimes {
            last_good_ns: [Some(t_ns); 3],
        },
        euler_rad: Vector3::new(course_rad, t.theta_rad, 0.0),
        omega_body_radps: Vector3::zeros(),
        altitude_m: -pos_ned_m.z,
        climb_rate_mps: 0.0,
        airspeed_mps: 7.0,
        rotor_speed_radps: t.rotor_speed_radps,
        specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.8),
        pos_ned_m,
        vel_ned_mps: Vector3::new(7.0 * course_rad.cos(), 7.0 * course_rad.sin(), 0.0),
    }
}

/// The benches' measurement: near the first leg of a mission, a little off it, slightly
/// banked, climbing and fast.
pub fn off_track(t: &Trim) -> Measurement {
    Measurement {
        euler_rad: Vector3::new(0.05, t.theta_rad, 0.02),
        omega_body_radps: Vector3::new(0.01, 0.0, 0.0),
        altitude_m: 49.0,
        climb_rate_mps: 0.1,
        airspeed_mps: 7.1,
        specific_force_body_mps2: Vector3::new(0.1, 0.0, -9.8),
        vel_ned_mps: Vector3::new(6.9, 0.4, 0.0),
        ..steady(t, 0, Vector3::new(60.0, 4.0, -49.0), 0.0)
    }
}

/// Waypoints at `points` (north, east of home, m) and `altitude_m` above home.
pub fn through(points: &[(f64, f64)], altitude_m: f64) -> Mission {
    let home = Home::default();
    let items: Vec<MissionItem> = points
        .iter()
        .map(|&(n, e)| {
            let (lat, lon) = home.lat_lon_deg(n, e);
            MissionItem::waypoint(lat, lon, altitude_m)
        })
        .collect();
    Mission::from_items(&items).expect("a valid mission")
}

/// Runs the `braver` binary with `args`: whether it succeeded, its stdout and its stderr.
pub fn braver(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_braver"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

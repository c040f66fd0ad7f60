//! What the flight controller knows of the airplane in one cycle, with the time of each
//! source's last good sample, so that staleness is decided in one place (the health monitor,
//! [`crate::core::health`]) and not wherever a value is used.
//!
//! Quantities follow the paper's frames: η = (ψ, θ, φ) the Euler angles of eq. (1), Ω the body
//! rates, NED position and velocity of the inertial frame; SI units throughout.

use nalgebra::Vector3;

/// A sensor the navigator takes samples from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The u-blox GPS (position, velocity).
    Gps,
    /// The CHR-6dm AHRS (attitude, rates, specific force).
    Ahrs,
    /// The MS4525DO Pitot sensor (airspeed).
    Pitot,
}

impl Source {
    /// Every source, in a fixed order (the index of [`Source::index`]).
    pub const ALL: [Source; 3] = [Source::Gps, Source::Ahrs, Source::Pitot];

    /// Position in [`Source::ALL`].
    pub fn index(self) -> usize {
        match self {
            Source::Gps => 0,
            Source::Ahrs => 1,
            Source::Pitot => 2,
        }
    }

    /// Lower-case name, as in logs and configuration files.
    pub fn name(self) -> &'static str {
        match self {
            Source::Gps => "gps",
            Source::Ahrs => "ahrs",
            Source::Pitot => "pitot",
        }
    }
}

/// Time of the last good sample of each source, ns on the loop's clock (`None` before the
/// first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SourceTimes {
    /// Indexed by [`Source::index`].
    pub last_good_ns: [Option<u64>; 3],
}

impl SourceTimes {
    /// The last good sample of `source`, ns.
    pub fn last(&self, source: Source) -> Option<u64> {
        self.last_good_ns[source.index()]
    }

    /// Age of `source`'s last good sample at `now_ns` (`None` if it never gave one).
    pub fn age_ns(&self, source: Source, now_ns: u64) -> Option<u64> {
        self.last(source).map(|t| now_ns.saturating_sub(t))
    }
}

/// What the controller knows of the airplane each cycle (from the navigator, or the truth in
/// simulation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time of this estimate on the loop's clock, ns.
    pub t_ns: u64,
    /// When each source last gave a good sample.
    pub sources: SourceTimes,
    /// Euler angles η = (ψ, θ, φ), rad.
    pub euler_rad: Vector3<f64>,
    /// Body rates Ω = (p, q, r), rad/s.
    pub omega_body_radps: Vector3<f64>,
    /// Altitude above home, m.
    pub altitude_m: f64,
    /// Climb rate, m/s (up positive).
    pub climb_rate_mps: f64,
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Rotor speed, rad/s (from the ESC telemetry, or the commanded one through the motor lag).
    pub rotor_speed_radps: f64,
    /// Specific force (accelerometers) in body axes, m/s².
    pub specific_force_body_mps2: Vector3<f64>,
    /// Position in NED about home, m (horizontal from the GPS; down is −altitude).
    pub pos_ned_m: Vector3<f64>,
    /// Velocity in NED, m/s.
    pub vel_ned_mps: Vector3<f64>,
}

impl Measurement {
    /// Whether every quantity the attitude law and the holds use is finite.
    pub fn is_finite(&self) -> bool {
        self.euler_rad
            .iter()
            .chain(self.omega_body_radps.iter())
            .chain(self.specific_force_body_mps2.iter())
            .all(|x| x.is_finite())
            && self.altitude_m.is_finite()
            && self.climb_rate_mps.is_finite()
            && self.airspeed_mps.is_finite()
    }
}

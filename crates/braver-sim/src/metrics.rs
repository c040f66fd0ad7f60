//! What a flight achieved, as numbers: the hold errors over its last seconds against the
//! final set-points, the largest bank and angle of attack, the smallest airspeed margin to the
//! stall, the time spent with a control saturated, and whether it succeeded (and if not, why).
//! `braver sim` prints these; Monte Carlo campaigns ([`crate::monte_carlo`]) collect them per
//! run.

use crate::config::{Pilot, Sample, SimConfig, SimError};
use braver_dynamics::Aircraft;
use serde::Serialize;

/// The hold errors are the rms over this last part of a flight (the whole of a shorter one), s.
pub const HOLD_WINDOW_S: f64 = 5.0;

/// A flight succeeds when it ends normally with its rms altitude error below this, m ...
pub const MAX_ALTITUDE_ERROR_M: f64 = 2.0;
/// ... its rms bank below this, degrees ...
pub const MAX_BANK_RMS_DEG: f64 = 5.0;
/// ... and its rms airspeed error below this, m/s, over [`HOLD_WINDOW_S`].
pub const MAX_AIRSPEED_ERROR_MPS: f64 = 1.0;

/// How a flight ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// It ran its whole duration and held its set-points.
    Success,
    /// It ran its whole duration but a hold error is over its bound.
    HoldError,
    /// It hit the ground.
    Ground,
    /// Its state diverged.
    Diverged,
}

impl Outcome {
    /// The name in tables (`success`, `hold_error`, `ground`, `diverged`).
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::HoldError => "hold_error",
            Outcome::Ground => "ground",
            Outcome::Diverged => "diverged",
        }
    }
}

/// The numbers of one flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// How it ended.
    pub outcome: Outcome,
    /// Simulated time flown, s.
    pub flown_s: f64,
    /// The window of the hold errors, s.
    pub hold_window_s: f64,
    /// Rms altitude error over the window against the final altitude set-point, m.
    pub hold_rms_altitude_error_m: f64,
    /// Rms bank over the window, degrees.
    pub hold_rms_bank_deg: f64,
    /// Rms airspeed error over the window against the final airspeed set-point, m/s.
    pub hold_rms_airspeed_error_mps: f64,
    /// Largest |bank| of the flight, degrees.
    pub max_bank_deg: f64,
    /// Largest angle of attack of the flight, degrees.
    pub max_alpha_deg: f64,
    /// Smallest airspeed less the world's 1 g stall speed, m/s.
    pub min_stall_margin_mps: f64,
    /// Time with a surface at its travel or the throttle at 0 or 1, s.
    pub saturated_s: f64,
    /// Largest |surface deflection|, degrees.
    pub max_surface_deflection_deg: f64,
}

/// The altitude and airspeed a flight holds at its end (after its set-point steps).
pub fn final_targets(config: &SimConfig) -> (f64, f64) {
    match config.pilot {
        Pilot::Controller(mode) => {
            let mode = config
                .schedule
                .setpoints
                .iter()
                .fold(mode, |m, s| s.apply(m));
            // A mission's items each give their own altitude: the start's is the reference.
            let (alt, v) = mode.held_altitude_airspeed();
            (
                alt.unwrap_or(config.altitude_m),
                v.unwrap_or(config.airspeed_mps),
            )
        }
        Pilot::OpenLoop => (config.altitude_m, config.airspeed_mps),
    }
}

/// The world's stall speed in level flight at the start altitude, m/s: trim's
/// ([`braver_dynamics::trim::stall_speed_mps`]).
pub fn stall_speed_mps(world: &Aircraft, altitude_m: f64) -> f64 {
    braver_dynamics::trim::stall_speed_mps(
        world,
        &braver_dynamics::trim::TrimRequest {
            airspeed_mps: 1.0,
            flight_path_rad: 0.0,
            altitude_m,
        },
    )
}

/// The numbers of a flight gathered one sample at a time, so that a flight of any length is
/// measured in fixed memory (`braver sim` streams long flights through it).
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    target_altitude_m: f64,
    target_airspeed_mps: f64,
    window_start_s: f64,
    travel_rad: [f64; 3],
    stall_speed_mps: f64,
    dt_s: f64,
    n_window: usize,
    sum_sq_altitude: f64,
    sum_sq_bank: f64,
    sum_sq_airspeed: f64,
    max_surface_rad: f64,
    metrics: Metrics,
}

impl MetricsAccumulator {
    /// Ready for the samples of a flight of `config` by `world`.
    pub fn new(config: &SimConfig, world: &Aircraft) -> Self {
        let (target_altitude_m, target_airspeed_mps) = final_targets(config);
        let window_s = config.duration_s.min(HOLD_WINDOW_S);
        Self {
            target_altitude_m,
            target_airspeed_mps,
            window_start_s: config.duration_s - window_s,
            travel_rad: world.surface_travel_rad().into(),
            stall_speed_mps: stall_speed_mps(world, config.altitude_m),
            dt_s: 1.0 / f64::from(config.control_rate_hz.max(1)),
            n_window: 0,
            sum_sq_altitude: 0.0,
            sum_sq_bank: 0.0,
            sum_sq_airspeed: 0.0,
            max_surface_rad: 0.0,
            metrics: Metrics {
                outcome: Outcome::Success,
                flown_s: 0.0,
                hold_window_s: window_s,
                hold_rms_altitude_error_m: f64::NAN,
                hold_rms_bank_deg: f64::NAN,
                hold_rms_airspeed_error_mps: f64::NAN,
                max_bank_deg: 0.0,
                max_alpha_deg: f64::NEG_INFINITY,
                min_stall_margin_mps: f64::INFINITY,
                saturated_s: 0.0,
                max_surface_deflection_deg: 0.0,
            },
        }
    }

    /// Takes the next sample (in time order).
    pub fn push(&mut self, s: &Sample) {
        let m = &mut self.metrics;
        m.flown_s = s.t_s;
        if s.t_s >= self.window_start_s {
            self.n_window += 1;
            self.sum_sq_altitude += (-s.pos_ned_m[2] - self.target_altitude_m).powi(2);
            self.sum_sq_bank += s.euler_rad[2].to_degrees().powi(2);
            self.sum_sq_airspeed += (s.airspeed_mps - self.target_airspeed_mps).powi(2);
        }
        m.max_bank_deg = m.max_bank_deg.max(s.euler_rad[2].to_degrees().abs());
        m.max_alpha_deg = m.max_alpha_deg.max(s.alpha_rad.to_degrees());
        m.min_stall_margin_mps = m
            .min_stall_margin_mps
            .min(s.airspeed_mps - self.stall_speed_mps);
        let surfaces_saturated = s
            .surfaces_rad
            .iter()
            .zip(self.travel_rad.iter())
            .any(|(d, t)| d.abs() >= t - 1e-9);
        if surfaces_saturated || s.throttle <= 0.0 || s.throttle >= 1.0 {
            m.saturated_s += self.dt_s;
        }
        for d in s.surfaces_rad {
            self.max_surface_rad = self.max_surface_rad.max(d.abs());
        }
    }

    /// The numbers of the samples so far, for a flight that ended as `ended` (`None`: it ran
    /// its whole duration).
    pub fn finish(&self, ended: Option<&SimError>) -> Metrics {
        let rms = |sum: f64| (sum / self.n_window.max(1) as f64).sqrt();
        let mut m = self.metrics;
        m.hold_rms_altitude_error_m = rms(self.sum_sq_altitude);
        m.hold_rms_bank_deg = rms(self.sum_sq_bank);
        m.hold_rms_airspeed_error_mps = rms(self.sum_sq_airspeed);
        m.max_surface_deflection_deg = self.max_surface_rad.to_degrees();
        m.outcome = match ended {
            Some(SimError::Ground { .. }) => Outcome::Ground,
            Some(_) => Outcome::Diverged,
            None if m.hold_rms_altitude_error_m > MAX_ALTITUDE_ERROR_M
                || m.hold_rms_bank_deg > MAX_BANK_RMS_DEG
                || m.hold_rms_airspeed_error_mps > MAX_AIRSPEED_ERROR_MPS
                || !m.hold_rms_altitude_error_m.is_finite() =>
            {
                Outcome::HoldError
            }
            None => Outcome::Success,
        };
        m
    }
}

impl Metrics {
    /// The numbers of a flight of `config` by `world` that recorded `samples` and ended as
    /// `ended` (`None`: it ran its whole duration).
    pub fn of(
        samples: &[Sample],
        config: &SimConfig,
        world: &Aircraft,
        ended: Option<&SimError>,
    ) -> Self {
        let mut acc = MetricsAccumulator::new(config, world);
        for s in samples {
            acc.push(s);
        }
        acc.finish(ended)
    }

    /// Why it failed, in words (`None` for a success).
    pub fn reason(&self) -> Option<String> {
        match self.outcome {
            Outcome::Success => None,
            Outcome::Ground => Some(format!("hit the ground at t = {:.2} s", self.flown_s)),
            Outcome::Diverged => Some(format!("diverged at t = {:.2} s", self.flown_s)),
            Outcome::HoldError => Some(format!(
                "hold errors over the last {} s: altitude {:.2} m (bound {MAX_ALTITUDE_ERROR_M}), bank {:.2} deg (bound {MAX_BANK_RMS_DEG}), airspeed {:.2} m/s (bound {MAX_AIRSPEED_ERROR_MPS})",
                self.hold_window_s,
                self.hold_rms_altitude_error_m,
                self.hold_rms_bank_deg,
                self.hold_rms_airspeed_error_mps
            )),
        }
    }
}

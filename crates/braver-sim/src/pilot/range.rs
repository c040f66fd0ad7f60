//! The paper's range loop flown on the 6-DOF airplane (a scenario's `mode = "range"`, the
//! `paper-fig5` experiment).
//!
//! The paper (Section IV, eqs. 17–18) closes `T_c = C(s)(X_d − X)` on `m ẍ = r₁₁ T_c + f₁(t)`:
//! thrust drives the position `x` along one axis while law (15) holds the attitude. Flown as
//! written, on a fixed-wing airplane, `x_d` a constant would ask the airplane to stop at it,
//! which it cannot (it must keep flying faster than its stall speed, and a propeller cannot
//! push back: thrust lies in `[0, T_max]`). The nearest faithful loop, flown here, is the same
//! compensator on the range to a reference point moving north at the trim's ground speed,
//! `x_d(t) = x₀ + V t + Δx·1(t ≥ t_step)`: station keeping behind a moving point, where the
//! paper's linearisation about hover becomes one about steady flight, and a step of `Δx` asks
//! the airplane to gain `Δx` on the point. The attitude is held by law (15) (the
//! flight controller's holds of altitude and heading give law (15) its attitude: the paper's
//! `m ẍ = r₁₁ T_c` leaves the vertical out, and at a fixed pitch thrust would make the
//! airplane climb rather than go faster). The loop sets the throttle that gives its thrust
//! through the propeller model at the measured airspeed, and hands the thrust to the flight
//! controller in place of its airspeed hold's, so that its moment cancellation knows the
//! motor's torque.
//!
//! The loop runs at the physics rate (1 kHz by default) so that the paper's 500 Hz sensor
//! noise, a sine added to the measured range, is sampled rather than aliased to a constant as
//! it would be at the 100 Hz control rate (500 Hz is a multiple of 100 Hz). The range is the
//! true one when the controller flies on the true state, and the navigation estimate's (held
//! between control cycles) when it flies on the simulated sensors.

use braver_control::range::RangeController;
use braver_dynamics::{Aircraft, propulsion};

/// The range loop as a scenario gives it (`[pilot.range]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RangeLoop {
    /// The reference step, m (ahead of the moving point).
    pub step_m: f64,
    /// When it steps, s.
    pub step_t_s: f64,
    /// Amplitude of the sine added to the measured range, m (the paper's "2 dB": 10^(2/20)).
    pub noise_amplitude_m: f64,
    /// Its frequency, Hz.
    pub noise_frequency_hz: f64,
    /// Its phase at t = 0, rad.
    pub noise_phase_rad: f64,
}

impl Default for RangeLoop {
    /// The paper's Fig. 5: a 5 m step at 1 s, a 500 Hz wave of 2 dB on the sensor.
    fn default() -> Self {
        Self {
            step_m: 5.0,
            step_t_s: 1.0,
            noise_amplitude_m: libm::pow(10f64, 2.0 / 20.0),
            noise_frequency_hz: 500.0,
            noise_phase_rad: 0.5,
        }
    }
}

impl RangeLoop {
    /// The first field out of bounds (named as in `[pilot.range]`), and why.
    pub fn first_violation(&self, duration_s: f64) -> Option<(&'static str, String)> {
        let checks: [(&'static str, f64, f64, f64); 5] = [
            ("step_m", self.step_m, -100.0, 100.0),
            ("step_t_s", self.step_t_s, 0.0, duration_s),
            ("noise_amplitude_m", self.noise_amplitude_m, 0.0, 100.0),
            ("noise_frequency_hz", self.noise_frequency_hz, 0.0, 10_000.0),
            ("noise_phase_rad", self.noise_phase_rad, -10.0, 10.0),
        ];
        checks.into_iter().find_map(|(name, v, lo, hi)| {
            (!(v.is_finite() && (lo..=hi).contains(&v))).then(|| {
                (
                    name,
                    format!(
                        "must be a number within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                )
            })
        })
    }

    /// The reference range at `t_s` for a point that starts at `x0_m` and moves at `v_mps`.
    pub fn reference_m(&self, x0_m: f64, v_mps: f64, t_s: f64) -> f64 {
        let step = if t_s >= self.step_t_s {
            self.step_m
        } else {
            0.0
        };
        x0_m + v_mps * t_s + step
    }

    /// The sensor noise added to the measured range at `t_s`, m.
    pub fn noise_m(&self, t_s: f64) -> f64 {
        self.noise_amplitude_m
            * libm::sin(
                std::f64::consts::TAU * self.noise_frequency_hz * t_s + self.noise_phase_rad,
            )
    }
}

/// The running loop: the paper's compensator at the physics rate, thrust within `[0, T_max]`.
#[derive(Debug, Clone, Copy)]
pub struct RangePilot {
    setup: RangeLoop,
    controller: RangeController,
    x0_m: f64,
    ground_speed_mps: f64,
}

impl RangePilot {
    /// The loop at `rate_hz` for the controller's model `aircraft`, starting at the north
    /// position `x0_m` with the trim's `thrust_n` (a bumpless start), the reference moving
    /// north at `ground_speed_mps`.
    pub fn new(
        setup: RangeLoop,
        aircraft: &Aircraft,
        rate_hz: f64,
        x0_m: f64,
        ground_speed_mps: f64,
        thrust_n: f64,
    ) -> Result<Self, String> {
        let rho = aircraft.atmosphere().density_kgpm3(0.0);
        let thrust_max_n = propulsion::max_thrust_n(&aircraft.airframe().propulsion, 0.0, rho);
        let mut controller =
            RangeController::new(rate_hz, thrust_max_n).map_err(|e| e.to_string())?;
        controller.bumpless_start(thrust_n.clamp(0.0, thrust_max_n));
        Ok(Self {
            setup,
            controller,
            x0_m,
            ground_speed_mps,
        })
    }

    /// The reference range at `t_s`, m.
    pub fn reference_m(&self, t_s: f64) -> f64 {
        self.setup
            .reference_m(self.x0_m, self.ground_speed_mps, t_s)
    }

    /// One period: the thrust (N) for the measured north position `north_m` (the noise is
    /// added here), and the throttle that gives it at the measured airspeed.
    pub fn step(
        &mut self,
        aircraft: &Aircraft,
        t_s: f64,
        north_m: f64,
        airspeed_mps: f64,
    ) -> (f64, f64) {
        let measured = north_m + self.setup.noise_m(t_s);
        let thrust_n = self.controller.step(self.reference_m(t_s), measured);
        let prop = &aircraft.airframe().propulsion;
        let rho = aircraft.atmosphere().density_kgpm3(0.0);
        let throttle = propulsion::rotor_speed_for_thrust(prop, thrust_n, airspeed_mps, rho)
            .map_or(0.0, |w| {
                propulsion::throttle_for_rotor_speed(prop, w, airspeed_mps, rho).clamp(0.0, 1.0)
            });
        (thrust_n, throttle)
    }
}

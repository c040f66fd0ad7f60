//! The tables of a scenario file: the rates, the start, the pilot and its steps, the wind, the
//! sensors and the simulated airplane, with their defaults (checked by [`super::Scenario`]).

use crate::world::disturbance::{Gust, SineWind};
use crate::world::sensors::SensorNoise;
use braver_dynamics::dispersion::{COEFFICIENTS, Dispersion};
use braver_dynamics::multistep::Integrator;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Physics and control rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rates {
    /// Physics (RK4) rate, Hz, 10..=10000.
    pub physics_hz: u32,
    /// Control rate, Hz, 1..=1000, dividing the physics rate.
    pub control_hz: u32,
    /// How the physics steps: `rk4` (four evaluations a step) or `adams-bashforth-3` (one,
    /// as JSBSim's integrators; see [`braver_dynamics::multistep`]).
    pub integrator: Integrator,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            physics_hz: 1000,
            control_hz: 100,
            integrator: Integrator::Rk4,
        }
    }
}

/// The start: a trim, then an upset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Trim airspeed, m/s, 1..=60.
    pub airspeed_mps: f64,
    /// Altitude above home, m, 1..=3000 (also the Dryden altitude).
    pub altitude_m: f64,
    /// Bank, degrees, within ±180.
    pub bank_deg: f64,
    /// Pitch away from the trim pitch, degrees, within ±80.
    pub pitch_deg: f64,
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            airspeed_mps: 7.0,
            altitude_m: 50.0,
            bank_deg: 30.0,
            pitch_deg: 10.0,
        }
    }
}

/// Who flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PilotMode {
    /// Altitude, heading and airspeed holds.
    Cruise,
    /// Wings level at the trim pitch, trim throttle, heading hold.
    Level,
    /// Surfaces and throttle at trim plus the `[[pilot.control]]` steps.
    OpenLoop,
    /// The paper's range loop on the throttle (`[pilot.range]`, [`crate::pilot::range`]), the
    /// attitude set by the altitude and heading holds and held by law (15).
    Range,
    /// The mission (`[mission]`) with L1 guidance, at the pilot's airspeed.
    Auto,
    /// Circle the starting point at the pilot's altitude and airspeed.
    Loiter,
    /// Fly home and circle over it at the pilot's altitude and airspeed.
    Return,
}

impl PilotMode {
    /// Every mode by the name files, flags and keywords give it.
    pub const NAMES: [(&'static str, PilotMode); 7] = [
        ("cruise", PilotMode::Cruise),
        ("level", PilotMode::Level),
        ("auto", PilotMode::Auto),
        ("loiter", PilotMode::Loiter),
        ("return", PilotMode::Return),
        ("open-loop", PilotMode::OpenLoop),
        ("range", PilotMode::Range),
    ];

    /// The mode's name.
    pub fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, m)| *m == self)
            .map_or("cruise", |(n, _)| n)
    }
}

/// The mission flown in `auto` (`[mission]`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MissionToml {
    /// A QGroundControl `.plan` or `QGC WPL 110` file, about the simulator's home (relative to
    /// the scenario file's directory).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
}

/// A set-point step (`[[pilot.setpoint]]`); absent fields keep their value.
pub use braver_flight::core::schedule::SetPointToml;

/// An open-loop step (`[[pilot.control]]`) away from trim; absent fields keep their value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlToml {
    /// When, s.
    pub t_s: f64,
    /// Aileron away from trim, degrees.
    #[serde(default)]
    pub aileron_delta_deg: Option<f64>,
    /// Elevator away from trim, degrees.
    #[serde(default)]
    pub elevator_delta_deg: Option<f64>,
    /// Rudder away from trim, degrees.
    #[serde(default)]
    pub rudder_delta_deg: Option<f64>,
    /// Throttle away from trim.
    #[serde(default)]
    pub throttle_delta: Option<f64>,
}

/// The pilot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PilotToml {
    /// `cruise`, `level`, `open-loop` or `range`.
    pub mode: PilotMode,
    /// Altitude to hold, m (absent: the initial altitude).
    pub altitude_m: Option<f64>,
    /// Heading to hold, degrees.
    pub heading_deg: f64,
    /// Airspeed to hold, m/s (absent: the initial airspeed).
    pub airspeed_mps: Option<f64>,
    /// Set-point steps, in time order.
    pub setpoint: Vec<SetPointToml>,
    /// Open-loop steps, in time order.
    pub control: Vec<ControlToml>,
    /// The range loop (`mode = "range"` only; absent: the paper's Fig. 5 defaults).
    pub range: Option<crate::pilot::range::RangeLoop>,
}

impl Default for PilotToml {
    fn default() -> Self {
        Self {
            mode: PilotMode::Cruise,
            altitude_m: None,
            heading_deg: 0.0,
            airspeed_mps: None,
            setpoint: Vec::new(),
            control: Vec::new(),
            range: None,
        }
    }
}

/// The wind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindToml {
    /// Mean wind north, east, down, m/s (each within ±30).
    #[serde(deserialize_with = "braver_dynamics::toml_location::exact_array")]
    pub mean_ned_mps: [f64; 3],
    /// Dryden turbulence: the wind speed at 20 ft, m/s (0: none), 0..=30.
    pub turbulence_w20_mps: f64,
    /// Also fly the rotational gusts of MIL-F-8785C.
    pub rotational_gusts: bool,
    /// The sine perturbation.
    pub sine: Option<SineWind>,
    /// Discrete 1 − cos gusts.
    pub gust: Vec<Gust>,
}

impl Default for WindToml {
    fn default() -> Self {
        Self {
            mean_ned_mps: [0.0; 3],
            turbulence_w20_mps: 3.0,
            rotational_gusts: false,
            sine: None,
            gust: Vec::new(),
        }
    }
}

/// The sensors: whether the controller flies on the simulated devices' bytes, their error
/// model (`realistic`: the devices' error sources, `crate::world::sensor_models`; `white`: white noise
/// of the standard deviations below, which only this model uses).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsToml {
    /// Fly on the simulated GPS, AHRS and Pitot bytes (false: the true state).
    pub simulated: bool,
    /// `realistic` or `white`.
    pub model: String,
    /// The realistic sensors' BMP280 barometer (false: none, the GPS holds the altitude, as
    /// in a hardware-in-the-loop run; the white model has none either way).
    pub barometer: bool,
    /// GPS position, m.
    pub gps_position_m: f64,
    /// GPS velocity, m/s.
    pub gps_velocity_mps: f64,
    /// AHRS angles, degrees.
    pub ahrs_angle_deg: f64,
    /// AHRS rates, degrees/s.
    pub ahrs_rate_degps: f64,
    /// AHRS accelerometers, m/s².
    pub ahrs_accel_mps2: f64,
    /// Pitot differential pressure, Pa.
    pub pitot_pa: f64,
}

impl Default for SensorsToml {
    fn default() -> Self {
        let n = SensorNoise::default();
        Self {
            simulated: true,
            model: "realistic".into(),
            barometer: true,
            gps_position_m: n.gps_position_m,
            gps_velocity_mps: n.gps_velocity_mps,
            ahrs_angle_deg: n.ahrs_angle_rad.to_degrees(),
            ahrs_rate_degps: n.ahrs_rate_radps.to_degrees(),
            ahrs_accel_mps2: n.ahrs_accel_mps2,
            pitot_pa: n.pitot_pa,
        }
    }
}

impl SensorsToml {
    /// The noise model.
    pub fn noise(&self) -> SensorNoise {
        SensorNoise {
            gps_position_m: self.gps_position_m,
            gps_velocity_mps: self.gps_velocity_mps,
            ahrs_angle_rad: self.ahrs_angle_deg.to_radians(),
            ahrs_rate_radps: self.ahrs_rate_degps.to_radians(),
            ahrs_accel_mps2: self.ahrs_accel_mps2,
            pitot_pa: self.pitot_pa,
        }
    }
}

/// The simulated airplane, when it differs from the controller's model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldToml {
    /// Another airframe file for the world, relative to the scenario file.
    pub airframe: Option<PathBuf>,
    /// Factor on the mass, 0.1..=10.
    pub mass_scale: f64,
    /// Factor on the inertia, 0.1..=10.
    pub inertia_scale: f64,
    /// C.G. moved aft, fraction of the chord, within ±0.5.
    pub cg_shift_chord: f64,
    /// Factors on aerodynamic coefficients by name (`c_roll_p = 0.8`), 0.1..=10.
    pub aero_scale: BTreeMap<String, f64>,
}

impl Default for WorldToml {
    fn default() -> Self {
        Self {
            airframe: None,
            mass_scale: 1.0,
            inertia_scale: 1.0,
            cg_shift_chord: 0.0,
            aero_scale: BTreeMap::new(),
        }
    }
}

impl WorldToml {
    /// The dispersion, or the first unknown coefficient name.
    pub fn dispersion(&self) -> Result<Dispersion, (String, String)> {
        let mut d = Dispersion {
            mass_scale: self.mass_scale,
            inertia_scale: self.inertia_scale,
            cg_shift_chord: self.cg_shift_chord,
            ..Dispersion::default()
        };
        for (name, &k) in &self.aero_scale {
            let i = Dispersion::coefficient_index(name).ok_or_else(|| {
                let known: Vec<_> = COEFFICIENTS.iter().map(|(n, _)| *n).collect();
                (
                    format!("world.aero_scale.{name}"),
                    format!("unknown coefficient; known: {}", known.join(", ")),
                )
            })?;
            d.aero_scale[i] = k;
        }
        if let Some((field, message)) = d.first_violation() {
            return Err((format!("world.{field}"), message));
        }
        Ok(d)
    }
}

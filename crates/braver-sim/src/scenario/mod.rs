//! Scenarios: a simulated experiment as a TOML file (`braver sim --scenario FILE`,
//! `braver.simulate(scenario=...)`), or one of the built-ins by name (`braver scenarios` lists
//! them; their files are `scenarios/*.toml`, embedded at compile time).
//!
//! A scenario gives the start (a trim at an airspeed and altitude, then an upset of bank and
//! pitch), the pilot (the flight controller in a mode with a schedule of set-point steps, or
//! open loop with a schedule of surface and throttle steps away from trim), the controller's
//! gains (the same table and names as `braver fly`'s configuration), the wind (mean, Dryden
//! intensity of MIL-F-8785C, the paper's sine perturbation, 1 − cos discrete gusts), the
//! sensors, the rates and the duration, and the simulated airplane when it differs from the
//! controller's model (another airframe file, and scale factors on its mass, inertia and
//! aerodynamic coefficients and a C.G. shift). Every field but `name` has a default; the
//! default scenario is `upset-recovery`, today's main job. Unknown fields are errors, and every
//! error names `file:line:col: table.field: message`.
//!
//! This type is the one place where the options of a simulation are checked: `braver sim`'s
//! flags and `braver.simulate`'s keywords are converted into a scenario
//! ([`overrides`]).

use crate::config::MAX_STREAMED_DURATION_S;
use crate::config::{Pilot, SimConfig};
use crate::pilot::schedule::{ControlStep, Schedule};
use crate::world::airframe::WorldAirframe;
use crate::world::disturbance::Disturbance;
use crate::world::sensor_models::RealisticModel;
use crate::world::sensors::SensorModel;
use braver_dynamics::Airframe;
use braver_dynamics::toml_location::{FileError, TomlSpot, read_text};
use braver_flight::Mode;
use braver_flight::core::estimator::EstimatorConfig;
use braver_flight::core::mission::Mission;
use braver_flight::host::config::GainsConfig;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub mod overrides;
mod tables;

pub use tables::{
    ControlToml, Initial, MissionToml, PilotMode, PilotToml, Rates, SensorsToml, SetPointToml,
    WindToml, WorldToml,
};

/// The built-in scenarios: name, TOML text.
pub const BUILT_IN: [(&str, &str); 6] = [
    (
        "upset-recovery",
        include_str!("../../scenarios/upset-recovery.toml"),
    ),
    (
        "paper-fig5",
        include_str!("../../scenarios/paper-fig5.toml"),
    ),
    ("cruise", include_str!("../../scenarios/cruise.toml")),
    ("gust", include_str!("../../scenarios/gust.toml")),
    (
        "attitude-steps",
        include_str!("../../scenarios/attitude-steps.toml"),
    ),
    (
        "climbing-turn",
        include_str!("../../scenarios/climbing-turn.toml"),
    ),
];

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// What it shows.
    pub description: String,
    /// Length, s, within (0, 604 800] (a week; `braver sim` streams it; Python and Monte Carlo keep at most 3600 s in memory).
    pub duration_s: f64,
    /// Seed of the turbulence and the sensor noise.
    pub seed: u64,
    /// Physics and control rates.
    pub rates: Rates,
    /// The start.
    pub initial: Initial,
    /// The pilot.
    pub pilot: PilotToml,
    /// The controller's gains (the names of `braver fly`'s `[gains]`).
    pub gains: GainsConfig,
    /// The wind.
    pub wind: WindToml,
    /// The sensors.
    pub sensors: SensorsToml,
    /// The simulated airplane.
    pub world: WorldToml,
    /// The navigation estimator (the names of `braver fly`'s `[estimator]`).
    pub estimator: EstimatorConfig,
    /// The mission flown in `auto`.
    pub mission: MissionToml,
}

impl Default for Scenario {
    /// `upset-recovery`.
    fn default() -> Self {
        Self {
            name: "upset-recovery".into(),
            description: String::new(),
            duration_s: 30.0,
            seed: 1,
            rates: Rates::default(),
            initial: Initial::default(),
            pilot: PilotToml::default(),
            gains: GainsConfig::default(),
            wind: WindToml::default(),
            sensors: SensorsToml::default(),
            world: WorldToml::default(),
            estimator: EstimatorConfig::default(),
            mission: MissionToml::default(),
        }
    }
}

/// What a scenario's files hold, loaded: the world's airframe and the mission (or, from
/// Python, a mission given as items).
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    /// The world's airframe (`[world] airframe`).
    pub airframe: Option<Airframe>,
    /// The mission (`[mission] file`).
    pub mission: Option<Mission>,
}

impl Default for SimConfig {
    /// The main job: the default scenario (`upset-recovery`), whose every value is written
    /// once, in the scenario tables' defaults.
    fn default() -> Self {
        Scenario::default()
            .config_with(Loaded::default())
            .expect("the default scenario is within every bound")
    }
}

/// A scenario that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// No built-in of that name and no such file.
    #[error(
        "no scenario {name:?}: not a built-in ({}) and no such file",
        built_in_names()
    )]
    Unknown {
        /// What was asked for.
        name: String,
    },
    /// The file cannot be read, or a field of it is malformed, unknown or out of range (the
    /// file is `<built-in NAME>` for a built-in, `<scenario NAME>` for a checked one).
    #[error(transparent)]
    File(#[from] FileError),
}

fn built_in_names() -> String {
    BUILT_IN.map(|(n, _)| n).join(", ")
}

/// A field out of range: its dotted name and why.
pub type Violation = (String, String);

fn within(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, Violation> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err((
            field.to_string(),
            format!(
                "must be a number within {lo}..={hi} {unit}, got {}",
                braver_dynamics::toml_location::show_number(v)
            ),
        ))
    }
}

/// The lowest altitude flown or asked for, m: the simulated ground is at 0 m (home's
/// altitude), and a set-point under this flies into it.
pub const MIN_ALTITUDE_M: f64 = 1.0;
/// The highest altitude asked for, m.
const MAX_ALTITUDE_M: f64 = 3000.0;

/// An altitude set-point, refused below the ground (and past [`MAX_ALTITUDE_M`]).
fn above_ground(field: &str, altitude_m: f64) -> Result<f64, Violation> {
    if altitude_m.is_finite() && (MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&altitude_m) {
        return Ok(altitude_m);
    }
    let why = if altitude_m < MIN_ALTITUDE_M {
        " (below the ground at 0 m)"
    } else {
        ""
    };
    Err((
        field.to_string(),
        format!(
            "the altitude set-point must be within {MIN_ALTITUDE_M}..={MAX_ALTITUDE_M} m{why}, got {} m",
            braver_dynamics::toml_location::show_number(altitude_m)
        ),
    ))
}

impl Scenario {
    /// A built-in by name, or else a file.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some((name, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml_str(text, Path::new(&format!("<built-in {name}>")));
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(ScenarioError::Unknown {
                name: name_or_path.into(),
            });
        }
        Self::from_file(path)
    }

    /// Reads a scenario file.
    ///
    /// A file with no table and no key (empty, or comments only) is refused: it would fly the
    /// default scenario in silence, which is rarely what the file's author meant.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = read_text(path)?;
        if toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.is_empty()) {
            return Err(ScenarioError::File(FileError::Invalid {
                path: path.to_path_buf(),
                line: 1,
                column: 1,
                field: "file".into(),
                message: "the scenario file is empty (no table, no key); the default scenario is \
                          flown without --scenario"
                    .into(),
            }));
        }
        Self::from_toml_str(&text, path)
    }

    /// Parses and checks TOML text; `origin` names it in errors (and a relative
    /// `world.airframe` is taken from its directory).
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, ScenarioError> {
        let invalid = |at: TomlSpot| ScenarioError::File(FileError::at(origin, at));
        let mut s: Scenario =
            toml::from_str(text).map_err(|err| invalid(TomlSpot::of_parse_error(text, &err)))?;
        if let Some(dir) = origin.parent() {
            for p in [s.world.airframe.as_mut(), s.mission.file.as_mut()]
                .into_iter()
                .flatten()
            {
                if p.is_relative() {
                    *p = dir.join(&*p);
                }
            }
        }
        s.check().map_err(|(field, message): Violation| {
            invalid(TomlSpot::of_field(text, field, message))
        })?;
        Ok(s)
    }

    /// This scenario as TOML that [`Scenario::from_toml_str`] reads back.
    pub fn to_toml(&self) -> String {
        // Plain data of strings, numbers, booleans, tables and arrays: always serialisable.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Every bound, without loading the world's airframe or the mission file.
    pub fn check(&self) -> Result<(), Violation> {
        self.config_with(Loaded::default()).map(|_| ())
    }

    /// The world's airframe and the mission, loaded from their files.
    pub fn load_files(&self) -> Result<Loaded, ScenarioError> {
        let invalid = |p: &Path, field: &str, message: String| {
            ScenarioError::File(FileError::Invalid {
                path: p.to_path_buf(),
                line: 1,
                column: 1,
                field: field.into(),
                message,
            })
        };
        let airframe = match &self.world.airframe {
            Some(p) => Some(
                Airframe::from_file(p).map_err(|e| invalid(p, "world.airframe", e.to_string()))?,
            ),
            None => None,
        };
        let mission = match &self.mission.file {
            Some(p) => Some(
                braver_flight::host::mission_file::load(p, &braver_flight::Home::default())
                    .map_err(|e| invalid(p, "mission.file", e.to_string()))?,
            ),
            None => None,
        };
        Ok(Loaded { airframe, mission })
    }

    /// The simulation, loading the world's airframe and the mission file if given.
    pub fn config(&self) -> Result<SimConfig, ScenarioError> {
        let loaded = self.load_files()?;
        self.config_with(loaded).map_err(|(field, message)| {
            ScenarioError::File(FileError::Invalid {
                path: PathBuf::from(format!("<scenario {}>", self.name)),
                line: 1,
                column: 1,
                field,
                message,
            })
        })
    }

    /// The simulation with the files' contents given, or the first field out of bounds.
    pub fn config_with(&self, loaded: Loaded) -> Result<SimConfig, Violation> {
        let duration_s = within(
            "duration_s",
            self.duration_s,
            0.0,
            MAX_STREAMED_DURATION_S,
            "s",
        )?;
        if duration_s == 0.0 {
            return Err(("duration_s".into(), "must be positive".into()));
        }
        let r = self.rates;
        if !(10..=10_000).contains(&r.physics_hz) {
            return Err((
                "rates.physics_hz".into(),
                format!("must be within 10..=10000 Hz, got {}", r.physics_hz),
            ));
        }
        if !(1..=1000).contains(&r.control_hz) || r.physics_hz % r.control_hz != 0 {
            return Err((
                "rates.control_hz".into(),
                format!(
                    "must be within 1..=1000 Hz and divide the physics rate {} Hz, got {}",
                    r.physics_hz, r.control_hz
                ),
            ));
        }
        // A flight shorter than one control period has no sample to report.
        let period_s = 1.0 / f64::from(r.control_hz);
        if duration_s < period_s {
            return Err((
                "duration_s".into(),
                format!(
                    "must be at least one control period ({period_s} s at {} Hz), got {} s",
                    r.control_hz,
                    braver_dynamics::toml_location::show_number(duration_s)
                ),
            ));
        }
        let i = self.initial;
        let airspeed = within("initial.airspeed_mps", i.airspeed_mps, 1.0, 60.0, "m/s")?;
        let altitude = within(
            "initial.altitude_m",
            i.altitude_m,
            MIN_ALTITUDE_M,
            MAX_ALTITUDE_M,
            "m",
        )?;
        let bank = within("initial.bank_deg", i.bank_deg, -180.0, 180.0, "degrees")?;
        let pitch = within("initial.pitch_deg", i.pitch_deg, -80.0, 80.0, "degrees")?;
        let p = &self.pilot;
        let alt_sp = above_ground("pilot.altitude_m", p.altitude_m.unwrap_or(altitude))?;
        let heading = within("pilot.heading_deg", p.heading_deg, -360.0, 360.0, "degrees")?;
        let v_sp = within(
            "pilot.airspeed_mps",
            p.airspeed_mps.unwrap_or(airspeed),
            1.0,
            60.0,
            "m/s",
        )?;
        let setpoints = braver_flight::core::schedule::check(
            "pilot.setpoint",
            &p.setpoint,
            MAX_STREAMED_DURATION_S,
        )?;
        for (i, sp) in p.setpoint.iter().enumerate() {
            if let Some(a) = sp.altitude_m {
                above_ground("pilot.setpoint", a)
                    .map_err(|(f, m)| (f, format!("[{i}].altitude_m: {m}")))?;
            }
        }
        // The simulated ground is flat at home's altitude: a mission item below it (a global
        // frame's altitude under home's) would fly into it.
        if let Some(m) = &loaded.mission {
            for (i, item) in m.items().iter().enumerate() {
                if !item.altitude_m.is_nan() && item.altitude_m < MIN_ALTITUDE_M {
                    return Err((
                        "mission.file".into(),
                        format!(
                            "item {} is at {} m above home, below the simulated ground (at least {MIN_ALTITUDE_M} m above it)",
                            i + 1,
                            item.altitude_m
                        ),
                    ));
                }
            }
        }
        let mut controls = Vec::with_capacity(p.control.len());
        let mut last_t = 0.0;
        for c in &p.control {
            let t_s = within(
                "pilot.control.t_s",
                c.t_s,
                last_t,
                MAX_STREAMED_DURATION_S,
                "s",
            )?;
            last_t = t_s;
            let deg = |field, v: Option<f64>| {
                v.map(|v| within(field, v, -90.0, 90.0, "degrees").map(f64::to_radians))
                    .transpose()
            };
            controls.push(ControlStep {
                t_s,
                aileron_delta_rad: deg("pilot.control.aileron_delta_deg", c.aileron_delta_deg)?,
                elevator_delta_rad: deg("pilot.control.elevator_delta_deg", c.elevator_delta_deg)?,
                rudder_delta_rad: deg("pilot.control.rudder_delta_deg", c.rudder_delta_deg)?,
                throttle_delta: c
                    .throttle_delta
                    .map(|v| within("pilot.control.throttle_delta", v, -1.0, 1.0, ""))
                    .transpose()?,
            });
        }
        if p.mode != PilotMode::OpenLoop && !controls.is_empty() {
            return Err((
                "pilot.control".into(),
                "open-loop steps need mode = \"open-loop\"".into(),
            ));
        }
        if p.mode != PilotMode::Range && p.range.is_some() {
            return Err((
                "pilot.range".into(),
                "the range loop needs mode = \"range\"".into(),
            ));
        }
        let range = match p.mode {
            PilotMode::Range => {
                // The range is north, the way the trim heads.
                if heading != 0.0 {
                    return Err((
                        "pilot.heading_deg".into(),
                        format!("the range loop flies north: must be 0, got {heading}"),
                    ));
                }
                let r = p.range.unwrap_or_default();
                if let Some((field, message)) = r.first_violation(duration_s) {
                    return Err((format!("pilot.range.{field}"), message));
                }
                Some(r)
            }
            _ => None,
        };
        let heading_rad = heading.to_radians();
        let has_mission = loaded.mission.is_some() || self.mission.file.is_some();
        // A mission implies its pilot: cruise (the default) is taken as auto when there is one.
        let mode = match p.mode {
            PilotMode::Cruise if has_mission => PilotMode::Auto,
            m => m,
        };
        let pilot = match mode {
            // In range the controller's airspeed hold is not flown: the range loop sets the
            // throttle, the holds of altitude and heading give law (15) its attitude.
            PilotMode::Cruise | PilotMode::Range => Pilot::Controller(Mode::Cruise {
                altitude_m: alt_sp,
                heading_rad,
                airspeed_mps: v_sp,
            }),
            PilotMode::Level => Pilot::Controller(Mode::Level { heading_rad }),
            PilotMode::OpenLoop => Pilot::OpenLoop,
            PilotMode::Auto => Pilot::Controller(Mode::Auto { airspeed_mps: v_sp }),
            PilotMode::Loiter => Pilot::Controller(Mode::Loiter {
                altitude_m: alt_sp,
                airspeed_mps: v_sp,
            }),
            PilotMode::Return => Pilot::Controller(Mode::Return {
                altitude_m: alt_sp,
                airspeed_mps: v_sp,
            }),
        };
        if mode == PilotMode::Auto && !has_mission {
            return Err((
                "pilot.mode".into(),
                "auto needs a mission ([mission] file, --mission FILE, mission=...)".into(),
            ));
        }
        let gains = self.gains.gains()?;
        if let Some((field, message)) = self.estimator.first_violation() {
            return Err((field.into(), message));
        }
        let w = &self.wind;
        for v in w.mean_ned_mps {
            within("wind.mean_ned_mps", v, -30.0, 30.0, "m/s per axis")?;
        }
        let w20 = within(
            "wind.turbulence_w20_mps",
            w.turbulence_w20_mps,
            0.0,
            30.0,
            "m/s",
        )?;
        if let Some(s) = &w.sine {
            for v in s.amplitude_ned_mps {
                within(
                    "wind.sine.amplitude_ned_mps",
                    v,
                    -30.0,
                    30.0,
                    "m/s per axis",
                )?;
            }
            within("wind.sine.frequency_hz", s.frequency_hz, 0.0, 100.0, "Hz")?;
        }
        for g in &w.gust {
            within(
                "wind.gust.start_s",
                g.start_s,
                0.0,
                MAX_STREAMED_DURATION_S,
                "s",
            )?;
            within("wind.gust.duration_s", g.duration_s, 0.01, 600.0, "s")?;
            for v in g.amplitude_ned_mps {
                within(
                    "wind.gust.amplitude_ned_mps",
                    v,
                    -30.0,
                    30.0,
                    "m/s per axis",
                )?;
            }
        }
        let s = &self.sensors;
        for (field, v, hi) in [
            ("sensors.gps_position_m", s.gps_position_m, 100.0),
            ("sensors.gps_velocity_mps", s.gps_velocity_mps, 10.0),
            ("sensors.ahrs_angle_deg", s.ahrs_angle_deg, 30.0),
            ("sensors.ahrs_rate_degps", s.ahrs_rate_degps, 100.0),
            ("sensors.ahrs_accel_mps2", s.ahrs_accel_mps2, 10.0),
            ("sensors.pitot_pa", s.pitot_pa, 100.0),
        ] {
            within(field, v, 0.0, hi, "")?;
        }
        let model = match s.model.as_str() {
            "realistic" => {
                let mut m = RealisticModel::default();
                m.baro.enabled = s.barometer;
                SensorModel::Realistic(m)
            }
            "white" => SensorModel::White(s.noise()),
            other => {
                return Err((
                    "sensors.model".into(),
                    format!("must be realistic or white, got {other:?}"),
                ));
            }
        };
        let dispersion = self.world.dispersion()?;
        Ok(SimConfig {
            duration_s,
            physics_rate_hz: r.physics_hz,
            control_rate_hz: r.control_hz,
            integrator: r.integrator,
            airspeed_mps: airspeed,
            initial_roll_rad: bank.to_radians(),
            initial_pitch_offset_rad: pitch.to_radians(),
            wind_ned_mps: Vector3::from(w.mean_ned_mps),
            turbulence_w20_mps: (w20 > 0.0).then_some(w20),
            seed: self.seed,
            rotational_gusts: w.rotational_gusts,
            altitude_m: altitude,
            pilot,
            sensors: s.simulated.then_some(model),
            gains,
            mission: loaded.mission,
            world: WorldAirframe {
                airframe: loaded.airframe,
                dispersion,
            },
            schedule: Schedule {
                setpoints,
                controls,
            },
            disturbance: Disturbance {
                sine: w.sine,
                gusts: w.gust.clone(),
            },
            ground_altitude_m: 0.0,
            estimator: self.estimator,
            range,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::disturbance::{Gust, SineWind};

    #[test]
    fn upset_recovery_is_the_main_job() {
        let s = Scenario::load("upset-recovery").unwrap();
        assert_eq!(s.config().unwrap(), SimConfig::default());
        assert_eq!(Scenario::default().config().unwrap(), SimConfig::default());
    }

    #[test]
    fn every_built_in_loads_and_round_trips() {
        for (name, _) in BUILT_IN {
            let s = Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name, name);
            assert!(!s.description.is_empty(), "{name} has no description");
            let back = Scenario::from_toml_str(&s.to_toml(), Path::new("x.toml")).unwrap();
            assert_eq!(back, s, "{name}");
        }
    }

    #[test]
    fn a_scenario_flies_the_realistic_sensors_without_their_barometer() {
        let text = "name = \"x\"\n[sensors]\nbarometer = false\n";
        let s = Scenario::from_toml_str(text, Path::new("s.toml")).unwrap();
        let Some(SensorModel::Realistic(m)) = s.config().unwrap().sensors else {
            panic!("the realistic model");
        };
        assert!(!m.baro.enabled);
        // Everything else is the main job's, which flies the barometer.
        let mut without = SimConfig::default();
        if let Some(SensorModel::Realistic(m)) = without.sensors.as_mut() {
            assert!(m.baro.enabled);
            m.baro.enabled = false;
        }
        assert_eq!(s.config().unwrap(), without);
        let back = Scenario::from_toml_str(&s.to_toml(), Path::new("x.toml")).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn errors_name_the_line_and_the_field() {
        let bad = "name = \"x\"\n[initial]\nairspeed_mps = -7\n";
        let e = Scenario::from_toml_str(bad, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "s.toml:3:16: initial.airspeed_mps: must be a number within 1..=60 m/s, got -7"
        );
        let unknown = "name = \"x\"\n[wind]\nturbulence = 3\n";
        let e = Scenario::from_toml_str(unknown, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.toml:3:1: wind.turbulence: unknown field"),
            "{e}"
        );
        let coef = "[world.aero_scale]\nc_roll_pp = 0.8\n";
        let e = Scenario::from_toml_str(coef, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.toml:2:13: world.aero_scale.c_roll_pp: unknown coefficient"),
            "{e}"
        );
        let mixed = "[pilot]\nmode = \"cruise\"\n[[pilot.control]]\nt_s = 1\n";
        let e = Scenario::from_toml_str(mixed, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "s.toml:3:1: pilot.control: open-loop steps need mode = \"open-loop\""
        );
        let gains = "[gains]\nroll_ks1 = -9\n";
        let e = Scenario::from_toml_str(gains, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:2:12: gains.roll_ks1:"), "{e}");
        assert!(matches!(
            Scenario::load("no-such-scenario"),
            Err(ScenarioError::Unknown { .. })
        ));
    }

    #[test]
    fn hostile_values_are_refused_by_field() {
        type Set = fn(&mut Scenario, f64);
        let cases: [(&str, Set, &[f64]); 10] = [
            (
                "duration_s",
                |s, v| s.duration_s = v,
                &[0.0, -1.0, 1e7, f64::NAN, f64::INFINITY],
            ),
            (
                "initial.altitude_m",
                |s, v| s.initial.altitude_m = v,
                &[0.0, f64::NAN, 1e308],
            ),
            (
                "pilot.altitude_m",
                |s, v| s.pilot.altitude_m = Some(v),
                &[f64::NAN, -1e9],
            ),
            (
                "pilot.airspeed_mps",
                |s, v| s.pilot.airspeed_mps = Some(v),
                &[0.0, f64::INFINITY],
            ),
            (
                "wind.turbulence_w20_mps",
                |s, v| s.wind.turbulence_w20_mps = v,
                &[-1.0, f64::NAN],
            ),
            (
                "wind.sine.frequency_hz",
                |s, v| {
                    s.wind.sine = Some(SineWind {
                        amplitude_ned_mps: [1.0, 0.0, 0.0],
                        frequency_hz: v,
                    })
                },
                &[-0.1, f64::NAN, 1e9],
            ),
            (
                "wind.gust.duration_s",
                |s, v| {
                    s.wind.gust = vec![Gust {
                        start_s: 1.0,
                        duration_s: v,
                        amplitude_ned_mps: [0.0, 0.0, 1.0],
                    }]
                },
                &[0.0, -1.0, f64::NAN],
            ),
            (
                "sensors.ahrs_angle_deg",
                |s, v| s.sensors.ahrs_angle_deg = v,
                &[-1.0, f64::NAN],
            ),
            (
                "world.mass_scale",
                |s, v| s.world.mass_scale = v,
                &[0.0, -1.0, 1e3, f64::NAN],
            ),
            (
                "world.cg_shift_chord",
                |s, v| s.world.cg_shift_chord = v,
                &[0.6, f64::NAN],
            ),
        ];
        for (field, set, values) in cases {
            for &v in values {
                let mut s = Scenario::default();
                set(&mut s, v);
                let (f, m) = s.check().unwrap_err();
                assert_eq!(f, field, "{field} = {v}: {m}");
            }
        }
        let mut s = Scenario::default();
        s.pilot.setpoint = vec![
            SetPointToml {
                t_s: 5.0,
                altitude_m: Some(60.0),
                heading_deg: None,
                airspeed_mps: None,
            },
            SetPointToml {
                t_s: 2.0,
                altitude_m: Some(60.0),
                heading_deg: None,
                airspeed_mps: None,
            },
        ];
        assert_eq!(s.check().unwrap_err().0, "pilot.setpoint.t_s");
    }
}

//! The options that change one value of a flight, as people give them: `braver sim`'s flags
//! and `braver.simulate`'s (and `braver.Simulator`'s) keywords. One table, [`OVERRIDES`],
//! declares each once (its keyword, its flag, the scenario field it sets, its unit and a line
//! of doc); the CLI builds its flags from it, the Python bindings read their keywords through
//! it, and both apply the values onto a [`Scenario`], which bounds them: a flag, a keyword and
//! a scenario file accept and refuse exactly the same flights, and an error names the flag and
//! the keyword. The defaults are the scenario's own (the default scenario is the main job), so
//! none is written here.

use crate::scenario::{PilotMode, Scenario, Violation};
use braver_dynamics::multistep::Integrator;

/// What kind of value an option takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number.
    Number,
    /// A non-negative integer.
    Integer,
    /// A switch: on the command line its flag alone sets the value given here (`--no-sensors`
    /// sets `sensors` false); a keyword takes a bool.
    Switch(bool),
    /// One of these names.
    Choice(&'static [&'static str]),
    /// Three numbers (north, east, down); `N,E,D` on the command line.
    Triple,
}

/// A value of an option.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A non-negative integer.
    Integer(u64),
    /// A bool.
    Bool(bool),
    /// A name.
    Name(String),
    /// Three numbers.
    Triple([f64; 3]),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(x) => write!(f, "{x}"),
            Value::Integer(n) => write!(f, "{n}"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Name(s) => write!(f, "{s}"),
            Value::Triple([a, b, c]) => write!(f, "{a},{b},{c}"),
        }
    }
}

/// One option: the one place it is declared.
#[derive(Debug, Clone, Copy)]
pub struct Override {
    /// The Python keyword (and the option's name), e.g. `duration_s`.
    pub keyword: &'static str,
    /// The CLI flag, e.g. `--duration`.
    pub flag: &'static str,
    /// The scenario field it sets (dotted), whose check bounds it.
    pub field: &'static str,
    /// The unit, or "".
    pub unit: &'static str,
    /// The kind of value.
    pub kind: Kind,
    /// One line of doc.
    pub doc: &'static str,
    set: fn(&mut Scenario, &Value),
    get: fn(&Scenario) -> Value,
}

impl Override {
    /// The value this option has in `scenario` (the default scenario's is the default).
    pub fn get(&self, scenario: &Scenario) -> Value {
        (self.get)(scenario)
    }

    /// Sets this option in `scenario`, or says why the value is of the wrong kind (the
    /// bounds are the scenario's check).
    pub fn set(&self, scenario: &mut Scenario, value: Value) -> Result<(), OptionError> {
        let given = value.to_string();
        let wrong = |what: &str| OptionError {
            flag: self.flag,
            keyword: self.keyword,
            message: format!("must be {what}, got {given}"),
        };
        let value = match (self.kind, value) {
            (Kind::Number, Value::Integer(n)) => Value::Number(n as f64),
            (Kind::Number, v @ Value::Number(_)) => v,
            (Kind::Integer, v @ Value::Integer(_)) => v,
            (Kind::Switch(_), v @ Value::Bool(_)) => v,
            (Kind::Triple, v @ Value::Triple(_)) => v,
            (Kind::Choice(names), Value::Name(n)) => {
                if !names.contains(&n.as_str()) {
                    let list = match names.split_last() {
                        Some((last, rest)) if !rest.is_empty() => {
                            format!("{} or {last}", rest.join(", "))
                        }
                        _ => names.join(""),
                    };
                    return Err(OptionError {
                        flag: self.flag,
                        keyword: self.keyword,
                        message: format!("must be {list}, got {n:?}"),
                    });
                }
                Value::Name(n)
            }
            (Kind::Number, _) => return Err(wrong("a number")),
            (Kind::Integer, _) => return Err(wrong("a non-negative integer")),
            (Kind::Switch(_), _) => return Err(wrong("a bool")),
            (Kind::Triple, _) => return Err(wrong("three numbers north, east, down")),
            (Kind::Choice(_), _) => return Err(wrong("a name")),
        };
        (self.set)(scenario, &value);
        Ok(())
    }
}

/// An option out of bounds or of the wrong kind, named as both front ends name it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{flag} ({keyword}) {message}")]
pub struct OptionError {
    /// The CLI flag, e.g. `--duration`.
    pub flag: &'static str,
    /// The Python keyword, e.g. `duration_s`.
    pub keyword: &'static str,
    /// What is wrong.
    pub message: String,
}

fn number(v: &Value) -> f64 {
    match v {
        Value::Number(x) => *x,
        Value::Integer(n) => *n as f64,
        _ => f64::NAN,
    }
}

fn integer(v: &Value) -> u64 {
    match v {
        Value::Integer(n) => *n,
        _ => 0,
    }
}

/// A rate as the scenario's `u32`: one past `u32::MAX` saturates, which the scenario's bound
/// refuses by name.
fn rate(v: &Value) -> u32 {
    u32::try_from(integer(v)).unwrap_or(u32::MAX)
}

fn boolean(v: &Value) -> bool {
    matches!(v, Value::Bool(true))
}

fn name(v: &Value) -> &str {
    match v {
        Value::Name(s) => s,
        _ => "",
    }
}

const PILOTS: [&str; 7] = [
    "cruise",
    "level",
    "auto",
    "loiter",
    "return",
    "open-loop",
    "range",
];

const INTEGRATORS: [&str; 2] = ["rk4", "adams-bashforth-3"];

const SENSOR_MODELS: [&str; 2] = ["realistic", "white"];

/// Every option, in the order `--help` lists them.
pub const OVERRIDES: [Override; 17] = [
    Override {
        keyword: "duration_s",
        flag: "--duration",
        field: "duration_s",
        unit: "s",
        kind: Kind::Number,
        doc: "Length of the flight",
        set: |s, v| s.duration_s = number(v),
        get: |s| Value::Number(s.duration_s),
    },
    Override {
        keyword: "airspeed_mps",
        flag: "--airspeed",
        field: "initial.airspeed_mps",
        unit: "m/s",
        kind: Kind::Number,
        doc: "Trim (and held) airspeed",
        set: |s, v| {
            s.initial.airspeed_mps = number(v);
            // The held airspeed follows the trim's.
            s.pilot.airspeed_mps = None;
        },
        get: |s| Value::Number(s.initial.airspeed_mps),
    },
    Override {
        keyword: "bank_deg",
        flag: "--bank-deg",
        field: "initial.bank_deg",
        unit: "degrees",
        kind: Kind::Number,
        doc: "Initial bank",
        set: |s, v| s.initial.bank_deg = number(v),
        get: |s| Value::Number(s.initial.bank_deg),
    },
    Override {
        keyword: "pitch_deg",
        flag: "--pitch-deg",
        field: "initial.pitch_deg",
        unit: "degrees",
        kind: Kind::Number,
        doc: "Initial pitch away from trim",
        set: |s, v| s.initial.pitch_deg = number(v),
        get: |s| Value::Number(s.initial.pitch_deg),
    },
    Override {
        keyword: "pilot",
        flag: "--pilot",
        field: "pilot.mode",
        unit: "",
        kind: Kind::Choice(&PILOTS),
        doc: "Who flies: cruise (altitude, heading and airspeed holds), level, auto (the \
              mission), loiter, return, open-loop (controls at trim) or range (the paper's \
              range loop on the throttle)",
        set: |s, v| {
            if let Some((_, m)) = PilotMode::NAMES.iter().find(|(n, _)| *n == name(v)) {
                s.pilot.mode = *m;
            }
        },
        get: |s| Value::Name(s.pilot.mode.name().into()),
    },
    Override {
        keyword: "climb_m",
        flag: "--climb-m",
        field: "pilot.altitude_m",
        unit: "m",
        kind: Kind::Number,
        doc: "Altitude change to fly to (from the initial altitude)",
        set: |s, v| s.pilot.altitude_m = Some(s.initial.altitude_m + number(v)),
        get: |s| Value::Number(s.pilot.altitude_m.map_or(0.0, |a| a - s.initial.altitude_m)),
    },
    Override {
        keyword: "heading_deg",
        flag: "--heading-deg",
        field: "pilot.heading_deg",
        unit: "degrees",
        kind: Kind::Number,
        doc: "Heading to hold",
        set: |s, v| s.pilot.heading_deg = number(v),
        get: |s| Value::Number(s.pilot.heading_deg),
    },
    Override {
        keyword: "wind_ned_mps",
        flag: "--wind",
        field: "wind.mean_ned_mps",
        unit: "m/s",
        kind: Kind::Triple,
        doc: "Mean wind north, east, down",
        set: |s, v| {
            if let Value::Triple(w) = v {
                s.wind.mean_ned_mps = *w;
            }
        },
        get: |s| Value::Triple(s.wind.mean_ned_mps),
    },
    Override {
        keyword: "turbulence_w20_mps",
        flag: "--turbulence",
        field: "wind.turbulence_w20_mps",
        unit: "m/s",
        kind: Kind::Number,
        doc: "Dryden turbulence: the wind speed at 20 ft (0: none)",
        set: |s, v| s.wind.turbulence_w20_mps = number(v),
        get: |s| Value::Number(s.wind.turbulence_w20_mps),
    },
    Override {
        keyword: "seed",
        flag: "--seed",
        field: "seed",
        unit: "",
        kind: Kind::Integer,
        doc: "Seed of the turbulence and the sensor noise",
        set: |s, v| s.seed = integer(v),
        get: |s| Value::Integer(s.seed),
    },
    Override {
        keyword: "rotational_gusts",
        flag: "--rotational-gusts",
        field: "wind.rotational_gusts",
        unit: "",
        kind: Kind::Switch(true),
        doc: "Also fly the rotational gusts of MIL-F-8785C",
        set: |s, v| s.wind.rotational_gusts = boolean(v),
        get: |s| Value::Bool(s.wind.rotational_gusts),
    },
    Override {
        keyword: "physics_rate_hz",
        flag: "--physics-rate",
        field: "rates.physics_hz",
        unit: "Hz",
        kind: Kind::Integer,
        doc: "Physics rate",
        set: |s, v| s.rates.physics_hz = rate(v),
        get: |s| Value::Integer(s.rates.physics_hz.into()),
    },
    Override {
        keyword: "control_rate_hz",
        flag: "--control-rate",
        field: "rates.control_hz",
        unit: "Hz",
        kind: Kind::Integer,
        doc: "Control rate (divides the physics rate)",
        set: |s, v| s.rates.control_hz = rate(v),
        get: |s| Value::Integer(s.rates.control_hz.into()),
    },
    Override {
        keyword: "integrator",
        flag: "--integrator",
        field: "rates.integrator",
        unit: "",
        kind: Kind::Choice(&INTEGRATORS),
        doc: "How the physics steps: rk4 (four evaluations of the loads a step) or \
              adams-bashforth-3 (one a step, the family JSBSim integrates with; third order)",
        set: |s, v| {
            if let Ok(i) = name(v).parse::<Integrator>() {
                s.rates.integrator = i;
            }
        },
        get: |s| Value::Name(s.rates.integrator.name().into()),
    },
    Override {
        keyword: "sensors",
        flag: "--no-sensors",
        field: "sensors.simulated",
        unit: "",
        kind: Kind::Switch(false),
        doc: "Fly on the simulated sensors' bytes (the flag: give the controller the true state)",
        set: |s, v| s.sensors.simulated = boolean(v),
        get: |s| Value::Bool(s.sensors.simulated),
    },
    Override {
        keyword: "sensor_model",
        flag: "--sensors",
        field: "sensors.model",
        unit: "",
        kind: Kind::Choice(&SENSOR_MODELS),
        doc: "The simulated sensors' error model: realistic (Gauss-Markov GPS error and \
              latency, the AHRS filter's lean, Pitot offset and lag) or white (white noise only)",
        set: |s, v| s.sensors.model = name(v).into(),
        get: |s| Value::Name(s.sensors.model.clone()),
    },
    Override {
        keyword: "barometer",
        flag: "--no-baro",
        field: "sensors.barometer",
        unit: "",
        kind: Kind::Switch(false),
        doc: "Fly the realistic sensors without their barometer (the GPS holds the altitude, as \
              in a hardware-in-the-loop run)",
        set: |s, v| s.sensors.barometer = boolean(v),
        get: |s| Value::Bool(s.sensors.barometer),
    },
];

/// The option of a keyword.
pub fn by_keyword(keyword: &str) -> Option<&'static Override> {
    OVERRIDES.iter().find(|o| o.keyword == keyword)
}

/// A scenario field's violation, named by the option that sets it: `--scenario`'s file for
/// a field no option sets, `--config` for the gains and the estimator.
pub fn named(field: &str, message: String) -> OptionError {
    let by_field = OVERRIDES.iter().find(|o| field == o.field);
    // The held airspeed is the trim airspeed's option; the roll and pitch gains have flags of
    // their own; the estimator comes with the gains' configuration file.
    let (flag, keyword) = match (by_field, field) {
        (_, "pilot.airspeed_mps") => ("--airspeed", "airspeed_mps"),
        (_, f) if f.starts_with("gains.roll") => ("--roll-gains", "roll_gains"),
        (_, f) if f.starts_with("gains.pitch") => ("--pitch-gains", "pitch_gains"),
        (_, f) if f.starts_with("gains.") => ("--config", "gains"),
        (_, f) if f.starts_with("estimator.") => ("--config", "estimator"),
        (Some(o), _) => (o.flag, o.keyword),
        (None, _) => ("--scenario", "scenario"),
    };
    let message = if flag == "--scenario" || flag == "--config" {
        format!("{field}: {message}")
    } else {
        message
    };
    OptionError {
        flag,
        keyword,
        message,
    }
}

/// `violation` named by its option.
pub fn name_violation((field, message): Violation) -> OptionError {
    named(&field, message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;
    use crate::scenario::Loaded;

    fn flown(changes: &[(&str, Value)]) -> Result<SimConfig, OptionError> {
        let mut s = Scenario::default();
        for (keyword, v) in changes {
            by_keyword(keyword).unwrap().set(&mut s, v.clone())?;
        }
        s.config_with(Loaded::default()).map_err(name_violation)
    }

    #[test]
    fn the_default_scenario_is_the_main_job_and_its_values_are_the_options_defaults() {
        assert_eq!(flown(&[]).unwrap(), SimConfig::default());
        // Setting every option to its default changes nothing.
        let s = Scenario::default();
        let all: Vec<_> = OVERRIDES.iter().map(|o| (o.keyword, o.get(&s))).collect();
        assert_eq!(flown(&all).unwrap(), SimConfig::default());
        assert_eq!(by_keyword("bank_deg").unwrap().get(&s), Value::Number(30.0));
    }

    #[test]
    fn every_option_names_a_field_the_scenario_checks() {
        for o in &OVERRIDES {
            assert_eq!(
                named(o.field, "x".into()).keyword,
                o.keyword,
                "{}",
                o.keyword
            );
            assert!(o.flag.starts_with("--") && !o.doc.is_empty());
        }
    }

    #[test]
    fn every_hostile_value_is_refused_by_name() {
        let n = Value::Number;
        let cases: [(&str, &[Value]); 9] = [
            (
                "duration_s",
                &[
                    n(0.0),
                    n(-1.0),
                    n(1e7),
                    n(1e308),
                    n(f64::NAN),
                    n(f64::INFINITY),
                ],
            ),
            ("airspeed_mps", &[n(0.0), n(-7.0), n(1e308), n(f64::NAN)]),
            ("bank_deg", &[n(1e308), n(f64::NAN), n(181.0)]),
            ("pitch_deg", &[n(90.0), n(f64::NAN)]),
            ("climb_m", &[n(f64::NAN), n(f64::INFINITY), n(1e308)]),
            ("heading_deg", &[n(f64::NAN), n(1e9)]),
            (
                "wind_ned_mps",
                &[
                    Value::Triple([0.0, f64::NAN, 0.0]),
                    Value::Triple([0.0, 100.0, 0.0]),
                ],
            ),
            ("turbulence_w20_mps", &[n(-1.0), n(f64::NAN), n(1e3)]),
            (
                "control_rate_hz",
                &[Value::Integer(0), Value::Integer(300), Value::Integer(2000)],
            ),
        ];
        for (keyword, values) in cases {
            let o = by_keyword(keyword).unwrap();
            for v in values {
                let e = flown(&[(keyword, v.clone())]).unwrap_err().to_string();
                let name = format!("{} ({keyword})", o.flag);
                assert!(e.starts_with(&name), "{keyword} = {v}: {e}");
            }
        }
        assert_eq!(
            flown(&[("pilot", Value::Name("autopilot".into()))])
                .unwrap_err()
                .to_string(),
            "--pilot (pilot) must be cruise, level, auto, loiter, return, open-loop or range, got \"autopilot\""
        );
        for bad in ["", "gaussian", "WHITE"] {
            assert_eq!(
                flown(&[("sensor_model", Value::Name(bad.into()))])
                    .unwrap_err()
                    .to_string(),
                format!("--sensors (sensor_model) must be realistic or white, got {bad:?}")
            );
        }
        assert_eq!(
            flown(&[("bank_deg", Value::Name("x".into()))])
                .unwrap_err()
                .to_string(),
            "--bank-deg (bank_deg) must be a number, got x"
        );
        assert_eq!(
            flown(&[("physics_rate_hz", Value::Integer(u64::MAX))])
                .unwrap_err()
                .flag,
            "--physics-rate"
        );
    }

    #[test]
    fn the_guided_modes_fly_from_the_options_and_auto_needs_a_mission() {
        let e = flown(&[("pilot", Value::Name("auto".into()))]).unwrap_err();
        assert_eq!(e.flag, "--pilot");
        assert!(e.message.contains("auto needs a mission"), "{e}");
        let c = flown(&[
            ("pilot", Value::Name("loiter".into())),
            ("climb_m", Value::Number(10.0)),
        ])
        .unwrap();
        assert_eq!(
            c.pilot,
            crate::config::Pilot::Controller(braver_flight::Mode::Loiter {
                altitude_m: 60.0,
                airspeed_mps: 7.0
            })
        );
    }
}

//! Replay: a logged flight's raw sensor bytes fed again through the navigator and a flight
//! controller (the same one, or one with changed gains), cycle by cycle, and the commands it
//! gives compared with the logged ones.
//!
//! With the same controller the replay reproduces every logged command exactly (a test), so a
//! difference is the effect of the change and nothing else. The log must hold `/raw/*`,
//! `/controller` and `/actuators` (every Braver flight log does).

use crate::flight::{FlightController, Gains, Measurement, Mode};
use crate::nav::Navigator;
use crate::sensors::Home;
use crate::sim::static_pressure_pa;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Controls};
use braver_io::airspeed::Ms4525;
use braver_io::mcap_log::{LogContents, base64_decode};
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Why a log cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A message is not what its topic promises.
    #[error("log message on {topic} at t = {t_ns} ns: {what}")]
    BadMessage {
        /// The topic.
        topic: String,
        /// Its log time, ns.
        t_ns: u64,
        /// What is wrong.
        what: String,
    },
    /// The log has no control cycles to replay.
    #[error("the log holds no /controller and /actuators messages to replay")]
    Empty,
    /// The airframe cannot be trimmed at the flight's airspeed.
    #[error("cannot trim for the replay: {0}")]
    Trim(#[from] braver_dynamics::TrimError),
}

/// One replayed control cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayedCycle {
    /// Log time, ns.
    pub t_ns: u64,
    /// The commands in the log.
    pub logged: Controls,
    /// The commands of the replayed controller.
    pub replayed: Controls,
}

/// The outcome of a replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayReport {
    /// Every cycle.
    pub cycles: Vec<ReplayedCycle>,
    /// Largest |replayed − logged| of (aileron, elevator, rudder) in rad and of the throttle.
    pub max_abs_difference: [f64; 4],
    /// Time of the first cycle whose commands differ, ns.
    pub first_difference_t_ns: Option<u64>,
}

fn bad(topic: &str, t_ns: u64, what: &str) -> ReplayError {
    ReplayError::BadMessage {
        topic: topic.to_string(),
        t_ns,
        what: what.to_string(),
    }
}

fn number(v: &serde_json::Value, key: &str, topic: &str, t: u64) -> Result<f64, ReplayError> {
    match &v[key] {
        // NaN references are written as null.
        serde_json::Value::Null => Ok(f64::NAN),
        x => x
            .as_f64()
            .ok_or_else(|| bad(topic, t, &format!("field {key} is not a number"))),
    }
}

struct Cycle {
    mode: Mode,
    logged: Controls,
}

/// Replays `log` through a controller with `gains`, for `aircraft` trimmed at `airspeed_mps`
/// (the airspeed the flight was trimmed at), about `home`.
pub fn replay(
    aircraft: &Aircraft,
    log: &LogContents,
    gains: Gains,
    airspeed_mps: f64,
    home: Home,
) -> Result<ReplayReport, ReplayError> {
    let mut raw: BTreeMap<(u64, &str), Vec<u8>> = BTreeMap::new();
    let mut cycles: BTreeMap<u64, (Option<Mode>, Option<Controls>)> = BTreeMap::new();
    for m in &log.messages {
        let t = m.log_time_ns;
        let topic = m.topic.as_str();
        if !matches!(
            topic,
            "/raw/gps" | "/raw/ahrs" | "/raw/airspeed" | "/controller" | "/actuators"
        ) {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data)
            .map_err(|e| bad(topic, t, &format!("not JSON: {e}")))?;
        match topic {
            "/controller" => {
                let heading_rad = number(&v, "heading_cmd_rad", topic, t)?;
                let mode = match v["mode"].as_u64() {
                    Some(0) => Mode::Level { heading_rad },
                    Some(1) => Mode::Cruise {
                        altitude_m: number(&v, "altitude_cmd_m", topic, t)?,
                        heading_rad,
                        airspeed_mps: number(&v, "airspeed_cmd_mps", topic, t)?,
                    },
                    _ => return Err(bad(topic, t, "unknown mode")),
                };
                cycles.entry(t).or_default().0 = Some(mode);
            }
            "/actuators" => {
                let c = Controls {
                    aileron_rad: number(&v, "aileron_rad", topic, t)?,
                    elevator_rad: number(&v, "elevator_rad", topic, t)?,
                    rudder_rad: number(&v, "rudder_rad", topic, t)?,
                    throttle: number(&v, "throttle", topic, t)?,
                };
                cycles.entry(t).or_default().1 = Some(c);
            }
            _ => {
                let data = v["data"]
                    .as_str()
                    .and_then(base64_decode)
                    .ok_or_else(|| bad(topic, t, "data is not base64"))?;
                raw.entry((t, topic)).or_default().extend(data);
            }
        }
    }
    let cycles: Vec<(u64, Cycle)> = cycles
        .into_iter()
        .filter_map(|(t, (mode, logged))| {
            Some((
                t,
                Cycle {
                    mode: mode?,
                    logged: logged?,
                },
            ))
        })
        .collect();
    if cycles.is_empty() {
        return Err(ReplayError::Empty);
    }

    let t = trim(aircraft, &TrimRequest::level(airspeed_mps))?;
    let prop = &aircraft.airframe().propulsion;
    let initial = Measurement {
        euler_rad: t.state.euler(),
        omega_body_radps: Vector3::zeros(),
        altitude_m: 0.0,
        climb_rate_mps: 0.0,
        airspeed_mps,
        rotor_speed_radps: t.rotor_speed_radps,
        specific_force_body_mps2: Vector3::zeros(),
        pos_ned_m: Vector3::zeros(),
        vel_ned_mps: Vector3::zeros(),
    };
    let mut nav = Navigator::new(
        home,
        Ms4525::default(),
        &initial,
        prop.max_rotor_speed_radps,
        prop.motor_time_constant_s,
    );
    let mut controller = FlightController::new(aircraft.clone(), t, gains);
    let p_static = static_pressure_pa(aircraft.atmosphere().density_kgpm3(0.0));
    let mut out = Vec::with_capacity(cycles.len());
    let mut max = [0.0f64; 4];
    let mut first = None;
    for (k, (t_ns, cycle)) in cycles.iter().enumerate() {
        let dt_s = match (
            k.checked_sub(1).map(|j| cycles[j].0),
            cycles.get(k + 1).map(|c| c.0),
        ) {
            (Some(prev), _) => (t_ns - prev) as f64 / 1e9,
            (None, Some(next)) => (next - t_ns) as f64 / 1e9,
            (None, None) => 0.01,
        };
        if let Some(b) = raw.get(&(*t_ns, "/raw/gps")) {
            nav.feed_gps(b);
        }
        if let Some(b) = raw.get(&(*t_ns, "/raw/ahrs")) {
            nav.feed_ahrs(b);
        }
        if let Some(b) = raw.get(&(*t_ns, "/raw/airspeed")) {
            // A rejected read is counted by the navigator, as in flight.
            let _ = nav.feed_pitot(b, p_static);
        }
        let replayed = controller.update(&cycle.mode, &nav.measurement(), dt_s);
        nav.propagate(dt_s, replayed.throttle);
        let d = [
            replayed.aileron_rad - cycle.logged.aileron_rad,
            replayed.elevator_rad - cycle.logged.elevator_rad,
            replayed.rudder_rad - cycle.logged.rudder_rad,
            replayed.throttle - cycle.logged.throttle,
        ];
        for (m, x) in max.iter_mut().zip(d) {
            *m = m.max(x.abs());
        }
        if first.is_none() && d.iter().any(|x| *x != 0.0) {
            first = Some(*t_ns);
        }
        out.push(ReplayedCycle {
            t_ns: *t_ns,
            logged: cycle.logged,
            replayed,
        });
    }
    Ok(ReplayReport {
        cycles: out,
        max_abs_difference: max,
        first_difference_t_ns: first,
    })
}

//! Bindings of the closed-loop simulator (`braver_sim::run`): one call, numpy arrays out.

use braver_flight::core::log::FlightLog;
use braver_sim::{SimError, run_interruptible};
use numpy::PyArray1;
use pyo3::exceptions::{PyIOError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;

/// simulate(scenario=None, *, log_path=None, airframe=None, mission=None, gains=None,
/// estimator=None, **options) -> dict of numpy arrays
///
/// The same flight as `braver sim`: the scenario (a built-in name, see `braver.scenarios()`,
/// or a scenario TOML file; without one, upset-recovery, the main job) with the flight options
/// given as keywords applied onto it (`duration_s`, `airspeed_mps`, `bank_deg`, `pitch_deg`,
/// `pilot`, `climb_m`, `heading_deg`, `wind_ned_mps`, `turbulence_w20_mps`, `seed`,
/// `rotational_gusts`, `physics_rate_hz`, `control_rate_hz`, `integrator`, `sensors`,
/// `sensor_model`, `barometer`: `braver.flight_options()` lists them with their flags, units, docs and
/// defaults; `None` leaves one as the scenario has it). With `sensors` the controller flies on
/// the simulated GPS, AHRS and Pitot bytes read back through the flight parsers (the `est_*`
/// columns are what it saw); without, on the true state. With `log_path` the flight is also
/// written to that MCAP file (raw sensor bytes, estimate, set-points, commands, timing).
/// Samples at the control rate. A diverging run raises RuntimeError naming the last finite
/// state; hitting the ground raises RuntimeError too. `mission` (a `.plan` or `QGC WPL 110`
/// path, or a list of item dicts: `command` "waypoint" (default), "loiter_unlim",
/// "loiter_time" or "return_to_launch"; `lat_deg`/`lon_deg` or `north_m`/`east_m` of the
/// simulator's home; `altitude_m`, `airspeed_mps`, `acceptance_radius_m`, `loiter_radius_m`
/// (negative: counter-clockwise), `loiter_time_s`) is flown in auto; the result then has
/// `mission_reached_t_s`, the time each item was reached. `airframe` is the flight
/// controller's model. `gains` and `estimator` are dicts by the names and units of the
/// `[gains]` and `[estimator]` tables of `braver fly`'s configuration
/// (`{"attitude_law": "paper"}`, `{"gps_latency_s": 0.1}`); what they leave out keeps its
/// default.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, log_path=None, airframe=None, mission=None, gains=None, estimator=None, **options))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    log_path: Option<&Bound<'py, PyAny>>,
    airframe: Option<&Bound<'py, PyAny>>,
    mission: Option<Bound<'py, PyAny>>,
    gains: Option<Bound<'py, PyAny>>,
    estimator: Option<Bound<'py, PyAny>>,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = scenario.map(|s| args::text(s, "scenario")).transpose()?;
    let log_path = args::opt_path(log_path, "log_path")?;
    let airframe = args::opt_path(airframe, "airframe")?;
    if let Some(out) = &log_path {
        // The mission as a path; a list of items is no file.
        let mission_path = match &mission {
            Some(m)
                if m.is_instance_of::<pyo3::types::PyString>() || m.hasattr("__fspath__")? =>
            {
                Some(args::path(m, "mission")?)
            }
            _ => None,
        };
        let scenario_path = scenario.as_deref().map(std::path::Path::new);
        braver_io::args::output_not_an_input(
            ("log_path", out),
            &[
                ("airframe", airframe.as_deref()),
                ("mission", mission_path.as_deref()),
                ("scenario", scenario_path),
            ],
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    let mission = mission
        .as_ref()
        .map(crate::mission::mission_arg)
        .transpose()?;
    let aircraft = crate::convert::aircraft_arg(py, airframe.as_deref())?;
    let config = crate::options::flight(
        scenario.as_deref(),
        options.as_ref(),
        mission,
        gains.as_ref(),
        estimator.as_ref(),
        "simulate",
    )?;
    let mut log = match &log_path {
        Some(p) => Some(
            FlightLog::create(p, true)
                .map_err(|e| PyIOError::new_err(format!("{}: {e}", p.display())))?,
        ),
        None => None,
    };
    // The GIL is released while the flight runs; once a simulated second the run takes it
    // back to see whether Ctrl-C was pressed, and stops with a KeyboardInterrupt if so.
    let mut signal: Option<PyErr> = None;
    let outcome = py.detach(|| {
        run_interruptible(
            &aircraft,
            &config,
            |tick| {
                if let Some(log) = log.as_mut() {
                    log.record(&tick.record);
                }
            },
            || {
                Python::attach(|py| match py.check_signals() {
                    Ok(()) => false,
                    Err(e) => {
                        signal = Some(e);
                        true
                    }
                })
            },
        )
    });
    if let Some(log) = log {
        log.finish()
            .map_err(|e| PyIOError::new_err(e.to_string()))?;
    }
    if let Some(e) = signal {
        return Err(e);
    }
    let result = outcome.map_err(|e| match e {
        SimError::Diverged { .. } | SimError::Ground { .. } => {
            PyRuntimeError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    })?;
    let out = crate::convert::samples_dict(py, &result.samples)?;
    out.set_item("trim_theta_rad", result.trim.theta_rad)?;
    out.set_item("trim_alpha_rad", result.trim.alpha_rad)?;
    out.set_item("trim_throttle", result.trim.throttle)?;
    if config.mission.is_some() {
        let reached: Vec<f64> = result
            .events
            .iter()
            .filter(|e| e.kind == braver_flight::core::health::EventKind::WaypointReached)
            .map(|e| e.t_ns as f64 / 1e9)
            .collect();
        out.set_item("mission_reached_t_s", PyArray1::from_vec(py, reached))?;
    }
    Ok(out)
}

/// replay(log_path, airspeed_mps=7, roll_gains=None, pitch_gains=None, airframe=None,
/// gains=None, estimator=None) -> dict
///
/// Feeds the flight log's raw sensor bytes through the navigator and a flight controller with
/// the given gains and estimator (`gains` and `estimator` as in `simulate`: a flight flown
/// with them replays identically; then the attitude gains `roll_gains` and `pitch_gains`,
/// (k_s1, k_s2) per axis, replace what they name; default the simulator's) and returns the
/// logged and replayed commands per cycle as numpy arrays, with `first_difference_s` (None when
/// every command is identical) and `stopped_by` (None, or why a cut or damaged log ends early:
/// its complete chunks are replayed).
#[pyfunction]
#[pyo3(signature = (log_path, airspeed_mps=None, roll_gains=None, pitch_gains=None, airframe=None, gains=None, estimator=None))]
#[allow(clippy::too_many_arguments)]
fn replay<'py>(
    py: Python<'py>,
    log_path: &Bound<'py, PyAny>,
    airspeed_mps: Option<&Bound<'py, PyAny>>,
    roll_gains: Option<&Bound<'py, PyAny>>,
    pitch_gains: Option<&Bound<'py, PyAny>>,
    airframe: Option<&Bound<'py, PyAny>>,
    gains: Option<Bound<'py, PyAny>>,
    estimator: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let log_path = args::path(log_path, "log_path")?;
    let airspeed_mps = args::number_or(airspeed_mps, "airspeed_mps", 7.0)?;
    let pair = "two gains (k_s1, k_s2)";
    let roll_gains = roll_gains
        .map(|g| args::fixed::<2>(g, "roll_gains", pair))
        .transpose()?;
    let pitch_gains = pitch_gains
        .map(|g| args::fixed::<2>(g, "pitch_gains", pair))
        .transpose()?;
    let airframe = args::opt_path(airframe, "airframe")?;
    let aircraft = crate::convert::aircraft_arg(py, airframe.as_deref())?;
    let estimator = crate::options::estimator_arg(estimator.as_ref())?;
    let mut gains = crate::options::gains_arg(gains.as_ref())?;
    for (given, axis, name) in [
        (roll_gains, "roll", "roll_gains"),
        (pitch_gains, "pitch", "pitch_gains"),
    ] {
        if let Some([ks1, ks2]) = given {
            gains
                .set_attitude_axis(axis, ks1, ks2)
                .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        }
    }
    let (mut reader, interrupt) = crate::io::open_log(py, &log_path)?;
    if !(airspeed_mps.is_finite() && airspeed_mps > 0.0 && airspeed_mps < 100.0) {
        return Err(PyValueError::new_err(format!(
            "airspeed_mps must be within (0, 100) m/s, got {airspeed_mps}"
        )));
    }
    // The log streams a chunk at a time; only the per-cycle results are kept.
    let mut cycles = Vec::new();
    let setup = braver_sim::replay::ReplaySetup {
        estimator,
        ..braver_sim::replay::ReplaySetup::sim(gains, airspeed_mps)
    };
    let outcome =
        braver_sim::replay::replay_stream(&aircraft, reader.by_ref(), &setup, |c| cycles.push(*c));
    // Ctrl-C while a read waited (a FIFO's writer slow or away).
    if let Some(e) = interrupt.take() {
        return Err(e);
    }
    let stop = reader.end().and_then(|e| e.stopped_by.as_ref());
    // A second log after the first is not a log cut short: refused, not half replayed.
    if let Some(why @ braver_io::mcap_log::ReadStop::TrailingData { .. }) = stop {
        return Err(PyValueError::new_err(format!(
            "{}: {why}",
            log_path.display()
        )));
    }
    let stopped_by = stop.map(|why| why.to_string());
    let summary = outcome.map_err(|e| {
        let cut = stopped_by
            .as_deref()
            .map_or(String::new(), |w| format!(" (the log is cut short: {w})"));
        PyValueError::new_err(format!("{}: {e}{cut}", log_path.display()))
    })?;
    let report = braver_sim::replay::ReplayReport {
        cycles,
        max_abs_difference: summary.max_abs_difference,
        first_difference_t_ns: summary.first_difference_t_ns,
    };
    let c = &report.cycles;
    let out = PyDict::new(py);
    out.set_item(
        "t_s",
        PyArray1::from_vec(py, c.iter().map(|x| x.t_ns as f64 / 1e9).collect()),
    )?;
    type Field = fn(&braver_dynamics::Controls) -> f64;
    let fields: [(&str, Field); 4] = [
        ("aileron_rad", |c| c.aileron_rad),
        ("elevator_rad", |c| c.elevator_rad),
        ("rudder_rad", |c| c.rudder_rad),
        ("throttle", |c| c.throttle),
    ];
    for (name, get) in fields {
        out.set_item(
            format!("logged_{name}"),
            PyArray1::from_vec(py, c.iter().map(|x| get(&x.logged)).collect()),
        )?;
        out.set_item(
            format!("replayed_{name}"),
            PyArray1::from_vec(py, c.iter().map(|x| get(&x.replayed)).collect()),
        )?;
    }
    out.set_item(
        "first_difference_s",
        report.first_difference_t_ns.map(|t| t as f64 / 1e9),
    )?;
    // None for a whole log; why it ends early for a cut or damaged one.
    out.set_item("stopped_by", stopped_by)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    Ok(())
}

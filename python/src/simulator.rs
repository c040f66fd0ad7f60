//! Bindings of the step-wise simulator (`braver_sim::simulator::Simulator`): converts Python's
//! arguments and dicts, and calls the core.

use braver_dynamics::{Controls, State};
use braver_sim::MAX_DURATION_S;
use braver_sim::SimError;
use nalgebra::{Quaternion, Vector3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::args;

/// Most physics steps one `step` call takes (almost three hours at 1 kHz).
const MAX_STEPS: u64 = 10_000_000;

/// Simulator(scenario=None, *, airframe=None, gains=None, estimator=None, **options)
///
/// The flight of `simulate` with the same scenario and keyword options, a physics step at a
/// time; `airframe` is the flight controller's model. `step(n, controls=None)` advances n
/// steps, flown by the flight controller, or open loop on `controls` (a dict with
/// aileron_rad, elevator_rad, rudder_rad, throttle); `state` and `set_state` give and take the
/// true state as a dict; `run(duration_s)` steps with the controller and returns the same arrays
/// as `simulate` (for the flight's `duration_s` by default); `reset()` goes back to the start.
/// Ctrl-C interrupts long calls. `set_state` and `reset` restart a multistep integrator's
/// history. `gains` and `estimator` are dicts by the names of the `[gains]` and `[estimator]`
/// tables, as in `simulate`.
#[pyclass(name = "Simulator", module = "braver")]
pub struct PySimulator {
    inner: braver_sim::simulator::Simulator,
    /// The flight's length (the scenario's, or `simulate`'s default), s: `run()`'s default.
    duration_s: f64,
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The entry `key` of the `state` dict, named `state["key"]` in errors.
fn entry<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<(Bound<'py, PyAny>, String)> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("state needs {key}")))?;
    Ok((v, format!("state[\"{key}\"]")))
}

fn vec3(d: &Bound<'_, PyDict>, key: &str, what: &str) -> PyResult<Vector3<f64>> {
    let (v, name) = entry(d, key)?;
    Ok(Vector3::from(args::fixed::<3>(&v, &name, what)?))
}

/// The open-loop commands of a `controls=` dict: any of the four keys, a missing one at the
/// trim's value (`trim`), an unknown one refused by name.
fn controls_from(d: &Bound<'_, PyDict>, trim: &Controls) -> PyResult<Controls> {
    // The keys are interned Python strings, made once: `step(1, controls)` in a Python loop
    // would otherwise build four strings per step.
    let py = d.py();
    let keys = [
        intern!(py, "aileron_rad"),
        intern!(py, "elevator_rad"),
        intern!(py, "rudder_rad"),
        intern!(py, "throttle"),
    ];
    let get = |key: &Bound<'_, PyString>, at_trim: f64| -> PyResult<f64> {
        let Some(value) = d.get_item(key)? else {
            return Ok(at_trim);
        };
        // The common case first: a float needs no name built.
        match value.cast::<pyo3::types::PyFloat>() {
            Ok(f) => Ok(f.value()),
            Err(_) => args::number(&value, &format!("controls[\"{key}\"]")),
        }
    };
    let c = Controls {
        aileron_rad: get(keys[0], trim.aileron_rad)?,
        elevator_rad: get(keys[1], trim.elevator_rad)?,
        rudder_rad: get(keys[2], trim.rudder_rad)?,
        throttle: get(keys[3], trim.throttle)?,
    };
    if d.len()
        > keys
            .iter()
            .filter(|k| d.contains(*k).unwrap_or(false))
            .count()
    {
        for (key, _) in d.iter() {
            if !keys.iter().any(|k| key.eq(*k).unwrap_or(false)) {
                return Err(PyValueError::new_err(format!(
                    "controls has no key {key}; it takes aileron_rad, elevator_rad, rudder_rad and throttle (a missing one stays at trim)"
                )));
            }
        }
    }
    let surfaces_ok = [c.aileron_rad, c.elevator_rad, c.rudder_rad]
        .iter()
        .all(|x| x.is_finite() && x.abs() <= 1.0);
    if !(surfaces_ok && c.throttle.is_finite() && (0.0..=1.0).contains(&c.throttle)) {
        return Err(PyValueError::new_err(format!(
            "controls: surfaces must be within ±1 rad and throttle within 0..=1, got {c:?}"
        )));
    }
    Ok(c)
}

fn controls_dict<'py>(py: Python<'py>, c: &Controls) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("aileron_rad", c.aileron_rad)?;
    d.set_item("elevator_rad", c.elevator_rad)?;
    d.set_item("rudder_rad", c.rudder_rad)?;
    d.set_item("throttle", c.throttle)?;
    Ok(d)
}

/// Steps `n` times in a detached thread state, checking for Ctrl-C once a simulated second.
fn steps(
    py: Python<'_>,
    sim: &mut braver_sim::simulator::Simulator,
    n: u64,
    controls: Option<Controls>,
    mut keep: impl FnMut(braver_sim::Sample) + Send,
) -> PyResult<()> {
    let mut signal: Option<PyErr> = None;
    let rate = u64::from(sim.physics_rate_hz());
    let outcome = py.detach(|| {
        for k in 0..n {
            if k > 0 && k % rate == 0 {
                let stop = Python::attach(|py| py.check_signals()).err();
                if let Some(e) = stop {
                    signal = Some(e);
                    return Ok(());
                }
            }
            if let Some(s) = sim.advance(controls, &mut |_| {})? {
                keep(s);
            }
        }
        Ok(())
    });
    if let Some(e) = signal {
        return Err(e);
    }
    outcome.map_err(|e: braver_dynamics::DynamicsError| PyRuntimeError::new_err(e.to_string()))
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (scenario=None, *, airframe=None, gains=None, estimator=None, **options))]
    fn new(
        py: Python<'_>,
        scenario: Option<&Bound<'_, PyAny>>,
        airframe: Option<&Bound<'_, PyAny>>,
        gains: Option<Bound<'_, PyAny>>,
        estimator: Option<Bound<'_, PyAny>>,
        options: Option<Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let scenario = scenario.map(|s| args::text(s, "scenario")).transpose()?;
        let airframe = args::opt_path(airframe, "airframe")?;
        let aircraft = crate::convert::aircraft_arg(py, airframe.as_deref())?;
        let config = crate::options::flight(
            scenario.as_deref(),
            options.as_ref(),
            None,
            gains.as_ref(),
            estimator.as_ref(),
            "Simulator",
        )?;
        let duration_s = config.duration_s;
        let inner =
            braver_sim::simulator::Simulator::new(&aircraft, &config).map_err(value_error)?;
        Ok(Self { inner, duration_s })
    }

    /// Back to the start (the same trim, upset and seeds).
    fn reset(&mut self) -> PyResult<()> {
        self.inner.reset().map_err(value_error)
    }

    /// Advances `n` physics steps: by the flight controller, or open loop on `controls`.
    #[pyo3(signature = (n=None, controls=None))]
    fn step(
        &mut self,
        py: Python<'_>,
        n: Option<&Bound<'_, PyAny>>,
        controls: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = match n {
            Some(n) => args::count(n, "n", MAX_STEPS)?,
            None => 1,
        };
        if n == 0 {
            return Err(PyValueError::new_err(format!(
                "n must be within 1..={MAX_STEPS} physics steps, got 0"
            )));
        }
        let trim = self.inner.trim().controls;
        let controls = controls
            .map(|c| args::dict(c, "controls").and_then(|d| controls_from(d, &trim)))
            .transpose()?;
        if n == 1 {
            // One step is too short to need the thread state released.
            return self
                .inner
                .advance(controls, &mut |_| {})
                .map(|_| ())
                .map_err(|e| PyRuntimeError::new_err(e.to_string()));
        }
        steps(py, &mut self.inner, n, controls, |_| {})
    }

    /// Flies `duration_s` more (default: the flight's duration, the scenario's) with the flight
    /// controller; the samples at the control rate as `simulate` returns them.
    #[pyo3(signature = (duration_s=None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration_s: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let duration_s = args::number_or(duration_s, "duration_s", self.duration_s)?;
        if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= MAX_DURATION_S) {
            return Err(PyValueError::new_err(format!(
                "duration_s must be within (0, {MAX_DURATION_S}] s, got {duration_s}"
            )));
        }
        let n = (duration_s * f64::from(self.inner.physics_rate_hz())).round() as u64;
        let mut samples = Vec::new();
        steps(py, &mut self.inner, n, None, |s| samples.push(s))?;
        crate::convert::samples_dict(py, &samples)
    }

    /// Simulated time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    /// Physics steps taken.
    #[getter]
    fn steps_taken(&self) -> u64 {
        self.inner.steps()
    }

    /// The true state: pos_ned_m, vel_body_mps, q_body_to_ned_wxyz, omega_body_radps,
    /// rotor_speed_radps, and (derived, read only) euler_rad (ψ, θ, φ: yaw, pitch, roll, the
    /// paper's order) and the same by name, yaw_rad, pitch_rad, roll_rad.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.state();
        let d = PyDict::new(py);
        let v = |x: &Vector3<f64>| (x.x, x.y, x.z);
        d.set_item("pos_ned_m", v(&s.pos_ned_m))?;
        d.set_item("vel_body_mps", v(&s.vel_body_mps))?;
        let q = &s.q_body_to_ned;
        d.set_item("q_body_to_ned_wxyz", (q.w, q.i, q.j, q.k))?;
        d.set_item("omega_body_radps", v(&s.omega_body_radps))?;
        d.set_item("rotor_speed_radps", s.rotor_speed_radps)?;
        let eta = s.euler();
        d.set_item("euler_rad", v(&eta))?;
        d.set_item("yaw_rad", eta[0])?;
        d.set_item("pitch_rad", eta[1])?;
        d.set_item("roll_rad", eta[2])?;
        Ok(d)
    }

    /// Replaces the true state with a dict of the keys `state` gives (the derived euler_rad,
    /// yaw_rad, pitch_rad and roll_rad are ignored).
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let state = args::dict(state, "state")?;
        let (q, name) = entry(state, "q_body_to_ned_wxyz")?;
        let [w, x, y, z] = args::fixed::<4>(&q, &name, "four numbers w, x, y, z")?;
        let (rotor, name) = entry(state, "rotor_speed_radps")?;
        let s = State {
            pos_ned_m: vec3(state, "pos_ned_m", "three numbers north, east, down")?,
            vel_body_mps: vec3(state, "vel_body_mps", "three numbers x, y, z")?,
            q_body_to_ned: Quaternion::new(w, x, y, z),
            omega_body_radps: vec3(state, "omega_body_radps", "three numbers x, y, z")?,
            rotor_speed_radps: args::number(&rotor, &name)?,
        };
        self.inner.set_state(s).map_err(|e| match e {
            SimError::Config(m) => PyValueError::new_err(format!("state: {m}")),
            other => value_error(other),
        })
    }

    /// The controls flown in the last step, as a dict.
    #[getter]
    fn controls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        controls_dict(py, self.inner.controls())
    }

    /// The range loop's reference at `t_s` (north, m: a point moving at the trim's ground
    /// speed, plus the step), when the scenario flies the paper's range loop (`mode = "range"`);
    /// None otherwise.
    fn range_reference_m(&self, t_s: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
        let t_s = args::number(t_s, "t_s")?;
        if !(t_s.is_finite() && (0.0..=MAX_DURATION_S).contains(&t_s)) {
            return Err(PyValueError::new_err(format!(
                "t_s must be within 0..={MAX_DURATION_S} s, got {t_s}"
            )));
        }
        Ok(self.inner.range_reference_m(t_s))
    }

    /// The gains flown, by the `[gains]` table's names (what `gains=` takes).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let table =
            braver_flight::host::config::GainsConfig::from_gains(&self.inner.config().gains);
        crate::convert::json_to_py(py, &table)
    }

    /// The navigation estimator flown, by the `[estimator]` table's names (what `estimator=`
    /// takes).
    #[getter]
    fn estimator<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::json_to_py(py, &self.inner.config().estimator)
    }

    /// The trim's controls, as a dict (a starting point for open-loop steps).
    #[getter]
    fn trim_controls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        controls_dict(py, &self.inner.trim().controls)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()
}

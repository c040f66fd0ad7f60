//! Bindings of scenarios and Monte Carlo campaigns (`braver_sim::scenario`, `braver_sim::monte_carlo`):
//! one chunk of a campaign's runs flown in Rust on every core with the GIL released, its
//! columns as numpy arrays. `braver.monte_carlo` (python/braver/monte_carlo.py) cuts a
//! campaign into chunks, for this process or a Dask cluster.

use crate::convert::load_scenario;
use braver_sim::monte_carlo::{
    Campaign, CampaignError, Control, Dispersions, MAX_RUNS, parameters,
};
use braver_sim::scenario::BUILT_IN;
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::Ordering;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// scenarios() -> list of dicts (name, duration_s, description, toml): the built-in scenarios.
#[pyfunction]
fn scenarios(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for (name, text) in BUILT_IN {
        let s = load_scenario(name, false)?;
        let d = PyDict::new(py);
        d.set_item("name", &s.name)?;
        d.set_item("duration_s", s.duration_s)?;
        d.set_item("description", &s.description)?;
        d.set_item("toml", text)?;
        out.append(d)?;
    }
    Ok(out)
}

/// _monte_carlo_range(scenario, is_toml, specs, seed, start, stop, workers=None,
/// progress=None, airframe=None) -> dict of columns
///
/// Runs `start..stop` of the campaign of `scenario` with the dispersion specs
/// (`NAME=SIGMA`, `NAME=uniform:LO:HI`, as `braver monte-carlo -d`) on `workers` threads with
/// the GIL released; `progress(done)` is called about ten times a second; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (scenario, is_toml, specs, seed, start, stop, workers=None, progress=None, airframe=None))]
#[allow(clippy::too_many_arguments)]
fn _monte_carlo_range<'py>(
    py: Python<'py>,
    scenario: &str,
    is_toml: bool,
    specs: Vec<String>,
    seed: u64,
    start: usize,
    stop: usize,
    workers: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    airframe: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(start <= stop && stop <= MAX_RUNS) {
        return Err(value_error(format!(
            "n: runs must be within 0..={MAX_RUNS}, got {start}..{stop}"
        )));
    }
    if let Some(w) = workers
        && !(1..=1024).contains(&w)
    {
        return Err(value_error(format!(
            "workers must be within 1..=1024, got {w}"
        )));
    }
    let mut dispersions = Dispersions::default();
    for spec in &specs {
        dispersions
            .add_spec(spec)
            .map_err(|e| value_error(format!("dispersions: {e}")))?;
    }
    let base = load_scenario(scenario, is_toml)?
        .config()
        .map_err(|e| value_error(format!("scenario: {e}")))?;
    let aircraft = crate::convert::aircraft_arg(py, airframe.as_deref())?;
    let control = Control::default();
    let campaign = Campaign {
        aircraft: &aircraft,
        base: &base,
        dispersions: &dispersions,
        seed,
    };
    // The campaign runs on a thread of its own while this one, without the GIL, takes it back
    // ten times a second to report progress and to see whether Ctrl-C was pressed.
    let mut signal: Option<PyErr> = None;
    let progress: Option<Py<PyAny>> = progress.map(Bound::unbind);
    let outcome = py.detach(|| {
        std::thread::scope(|s| {
            let job = s.spawn(|| campaign.fly_range(start..stop, workers, &control));
            while !job.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(100));
                Python::attach(|py| {
                    if let Err(e) = py.check_signals() {
                        signal = Some(e);
                        control.cancel.store(true, Ordering::Relaxed);
                    } else if let Some(p) = &progress
                        && let Err(e) = p.call1(py, (control.done.load(Ordering::Relaxed),))
                    {
                        signal = Some(e);
                        control.cancel.store(true, Ordering::Relaxed);
                    }
                });
            }
            job.join()
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    let runs = match outcome {
        Ok(Ok(runs)) => runs,
        Ok(Err(e @ CampaignError::Run { .. })) => return Err(value_error(e)),
        Ok(Err(e)) => return Err(PyRuntimeError::new_err(e.to_string())),
        Err(_) => return Err(PyRuntimeError::new_err("a campaign worker panicked")),
    };
    let out = PyDict::new(py);
    let ints = |f: &dyn Fn(&braver_sim::monte_carlo::RunResult) -> u64| -> Vec<u64> {
        runs.iter().map(f).collect()
    };
    out.set_item(
        "index",
        PyArray1::from_vec(py, ints(&|r| r.params.index as u64)),
    )?;
    out.set_item("seed", PyArray1::from_vec(py, ints(&|r| r.params.seed)))?;
    let outcome: Vec<&str> = runs.iter().map(|r| r.metrics.outcome.name()).collect();
    out.set_item("outcome", outcome)?;
    // None where the run has no reason, as `refly`'s metrics give it.
    let reason: Vec<Option<String>> = runs.iter().map(|r| r.metrics.reason()).collect();
    out.set_item("reason", reason)?;
    let success: Vec<bool> = runs
        .iter()
        .map(|r| r.metrics.outcome == braver_sim::metrics::Outcome::Success)
        .collect();
    out.set_item("success", PyArray1::from_vec(py, success))?;
    for (name, get) in braver_sim::monte_carlo::runs_table::METRICS {
        let v: Vec<f64> = runs.iter().map(|r| get(&r.metrics)).collect();
        out.set_item(name, PyArray1::from_vec(py, v))?;
    }
    let names: Vec<String> =
        parameters(&braver_sim::monte_carlo::draw(&base, &dispersions, seed, 0))
            .into_iter()
            .map(|(n, _)| n)
            .collect();
    let params: Vec<Vec<(String, f64)>> = runs.iter().map(|r| parameters(&r.params)).collect();
    for (j, name) in names.iter().enumerate() {
        let v: Vec<f64> = params.iter().map(|p| p[j].1).collect();
        out.set_item(name, PyArray1::from_vec(py, v))?;
    }
    Ok(out)
}

/// _fly_params(scenario, is_toml, params, airframe=None) -> dict of numpy arrays
///
/// Flies one run of a campaign again from the parameters it recorded (`params`: a mapping
/// with the campaign's parameter columns and `seed`, e.g. one row of its result): the flight's
/// samples, as `simulate` returns them, with its metrics under `metrics`.
#[pyfunction]
#[pyo3(signature = (scenario, is_toml, params, airframe=None))]
fn _fly_params<'py>(
    py: Python<'py>,
    scenario: &str,
    is_toml: bool,
    params: Bound<'py, PyAny>,
    airframe: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = load_scenario(scenario, is_toml)?
        .config()
        .map_err(|e| value_error(format!("scenario: {e}")))?;
    let seed: u64 = params
        .get_item("seed")
        .map_err(|_| value_error("params needs seed"))?
        .extract()
        .map_err(|_| value_error("params[\"seed\"] must be a non-negative integer"))?;
    let value = |k: &str| {
        params
            .get_item(k)
            .ok()
            .and_then(|v| v.extract::<f64>().ok())
    };
    let p = braver_sim::monte_carlo::params_from(0, seed, value)
        .map_err(|e| value_error(format!("params: {e}")))?;
    let config = braver_sim::monte_carlo::run_config(&base, &p);
    if let Some((field, message)) = config.world.dispersion.first_violation() {
        return Err(value_error(format!("params: {field}: {message}")));
    }
    if let Some(message) = braver_sim::monte_carlo::run_config_violation(&config) {
        return Err(value_error(format!("params: {message}")));
    }
    let aircraft = crate::convert::aircraft_arg(py, airframe.as_deref())?;
    let world = config.world.aircraft(&aircraft);
    let (samples, metrics) = py
        .detach(|| match braver_sim::run(&aircraft, &config) {
            Ok(r) => {
                let m = braver_sim::metrics::Metrics::of(&r.samples, &config, &world, None);
                Ok((r.samples, m))
            }
            Err(
                e @ (braver_sim::SimError::Ground { .. } | braver_sim::SimError::Diverged { .. }),
            ) => {
                let samples = match &e {
                    braver_sim::SimError::Ground { samples, .. }
                    | braver_sim::SimError::Diverged { samples, .. } => samples.clone(),
                    _ => Vec::new(),
                };
                let m = braver_sim::metrics::Metrics::of(&samples, &config, &world, Some(&e));
                Ok((samples, m))
            }
            Err(e) => Err(e),
        })
        .map_err(value_error)?;
    let out = crate::convert::samples_dict(py, &samples)?;
    let m = PyDict::new(py);
    m.set_item("outcome", metrics.outcome.name())?;
    m.set_item("reason", metrics.reason())?;
    m.set_item(
        "success",
        metrics.outcome == braver_sim::metrics::Outcome::Success,
    )?;
    m.set_item("flown_s", metrics.flown_s)?;
    m.set_item(
        "hold_rms_altitude_error_m",
        metrics.hold_rms_altitude_error_m,
    )?;
    m.set_item("hold_rms_bank_deg", metrics.hold_rms_bank_deg)?;
    m.set_item(
        "hold_rms_airspeed_error_mps",
        metrics.hold_rms_airspeed_error_mps,
    )?;
    m.set_item("max_bank_deg", metrics.max_bank_deg)?;
    m.set_item("max_alpha_deg", metrics.max_alpha_deg)?;
    m.set_item("min_stall_margin_mps", metrics.min_stall_margin_mps)?;
    m.set_item("saturated_s", metrics.saturated_s)?;
    m.set_item(
        "max_surface_deflection_deg",
        metrics.max_surface_deflection_deg,
    )?;
    out.set_item("metrics", m)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(_monte_carlo_range, m)?)?;
    m.add_function(wrap_pyfunction!(_fly_params, m)?)?;
    Ok(())
}

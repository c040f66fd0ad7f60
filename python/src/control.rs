//! Bindings of braver-control: margins, Bode, step/impulse and step info of transfer
//! functions, discretisation into second-order sections, the runtime SOS filter, Butterworth
//! pre-filters, and the paper's range loop. Functions are registered on `braver._braver` with
//! a `tf_`, `sos`, `butter_` or `range_` prefix; errors of the core become `ValueError`.

use braver_control::discretize::{self, DiscreteTf, Method, Section};
use braver_control::range::{self, RangeController};
use braver_control::sos::{AntiWindup, SosFilter};
use braver_control::timeresp;
use braver_control::{ControlError, Margins, TransferFunction, butterworth, margins};
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{self, number, numbers, size};

/// Two numpy vectors (e.g. times and values).
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn err(e: ControlError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The transfer function of the `num` and `den` arguments.
fn tf(num: &Bound<'_, PyAny>, den: &Bound<'_, PyAny>) -> PyResult<TransferFunction> {
    let (num, den) = (numbers(num, "num")?, numbers(den, "den")?);
    TransferFunction::new(&num, &den).map_err(err)
}

/// The `method` argument (default Tustin), with the Tustin pre-warp frequency.
fn method(
    name: Option<&Bound<'_, PyAny>>,
    prewarp_radps: Option<&Bound<'_, PyAny>>,
) -> PyResult<Method> {
    let prewarp_radps = prewarp_radps
        .map(|p| number(p, "prewarp_radps"))
        .transpose()?;
    match args::text_or(name, "method", "tustin")?.as_str() {
        "tustin" | "bilinear" => Ok(Method::Tustin { prewarp_radps }),
        "zoh" => Ok(Method::Zoh),
        "matched" => Ok(Method::Matched),
        other => Err(PyValueError::new_err(format!(
            "method must be 'tustin', 'zoh' or 'matched', got {other:?}"
        ))),
    }
}

fn margins_dict<'py>(py: Python<'py>, m: &Margins) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let gc: Vec<(f64, f64, f64)> = m
        .gain_crossovers
        .iter()
        .map(|g| (g.omega_radps, g.phase_margin_deg, g.delay_margin_s))
        .collect();
    let pc: Vec<(f64, f64, f64)> = m
        .phase_crossovers
        .iter()
        .map(|p| (p.omega_radps, p.gain_margin, p.gain_margin_db))
        .collect();
    d.set_item("gain_crossovers", gc)?;
    d.set_item("phase_crossovers", pc)?;
    d.set_item("delay_margin_s", m.delay_margin_s)?;
    d.set_item("peak_sensitivity", m.peak_sensitivity)?;
    d.set_item(
        "peak_sensitivity_omega_radps",
        m.peak_sensitivity_omega_radps,
    )?;
    d.set_item("closed_loop_bandwidth_radps", m.closed_loop_bandwidth_radps)?;
    d.set_item("closed_loop_stable", m.closed_loop_stable)?;
    Ok(d)
}

/// tf_margins(num, den) -> dict: every gain crossover as (omega_radps, phase_margin_deg,
/// delay_margin_s), every phase crossover as (omega_radps, gain_margin, gain_margin_db),
/// delay_margin_s, peak_sensitivity(+_omega_radps), closed_loop_bandwidth_radps (-3 dB),
/// closed_loop_stable.
#[pyfunction]
fn tf_margins<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = margins(&tf(num, den)?).map_err(err)?;
    margins_dict(py, &m)
}

/// tf_bode(num, den, omega_radps) -> (magnitude, phase_deg): linear magnitude and phase
/// (degrees, unwrapped along the sweep).
#[pyfunction]
fn tf_bode<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    omega_radps: &Bound<'py, PyAny>,
) -> PyResult<ArrayPair<'py>> {
    let g = tf(num, den)?;
    let b = g.bode(&numbers(omega_radps, "omega_radps")?);
    let mag: Vec<f64> = b.iter().map(|p| p.magnitude).collect();
    let ph: Vec<f64> = b.iter().map(|p| p.phase_deg).collect();
    Ok((PyArray1::from_vec(py, mag), PyArray1::from_vec(py, ph)))
}

fn arrays<'py>(
    py: Python<'py>,
    r: Result<timeresp::Response, ControlError>,
) -> PyResult<ArrayPair<'py>> {
    let r = r.map_err(err)?;
    Ok((PyArray1::from_vec(py, r.t_s), PyArray1::from_vec(py, r.y)))
}

/// tf_step(num, den, t_final_s, n) -> (t_s, y): the exact unit-step response on n samples.
#[pyfunction]
fn tf_step<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    t_final_s: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
) -> PyResult<ArrayPair<'py>> {
    let (t_final_s, n) = (number(t_final_s, "t_final_s")?, size(n, "n")?);
    arrays(py, timeresp::step_response(&tf(num, den)?, t_final_s, n))
}

/// tf_impulse(num, den, t_final_s, n) -> (t_s, y): the exact unit-impulse response.
#[pyfunction]
fn tf_impulse<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    t_final_s: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
) -> PyResult<ArrayPair<'py>> {
    let (t_final_s, n) = (number(t_final_s, "t_final_s")?, size(n, "n")?);
    arrays(py, timeresp::impulse_response(&tf(num, den)?, t_final_s, n))
}

/// tf_step_info(num, den, t_final_s, n) -> dict: rise_time_s (10-90 %), settling_time_s (2 %),
/// overshoot_pct, peak, peak_time_s, steady_state.
#[pyfunction]
fn tf_step_info<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    t_final_s: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t_final_s, n) = (number(t_final_s, "t_final_s")?, size(n, "n")?);
    let s = timeresp::step_info(&tf(num, den)?, t_final_s, n).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("rise_time_s", s.rise_time_s)?;
    d.set_item("settling_time_s", s.settling_time_s)?;
    d.set_item("overshoot_pct", s.overshoot_pct)?;
    d.set_item("peak", s.peak)?;
    d.set_item("peak_time_s", s.peak_time_s)?;
    d.set_item("steady_state", s.steady_state)?;
    Ok(d)
}

fn sections_array<'py>(py: Python<'py>, secs: &[Section]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = secs.iter().map(|s| s.to_vec()).collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
}

fn discrete_dict<'py>(py: Python<'py>, d: &DiscreteTf) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("num", PyArray1::from_slice(py, &d.num))?;
    out.set_item("den", PyArray1::from_slice(py, &d.den))?;
    out.set_item("dt_s", d.dt_s)?;
    out.set_item("gain", d.gain)?;
    out.set_item("sos", sections_array(py, &d.sections())?)?;
    Ok(out)
}

/// tf_discretize(num, den, rate_hz, method="tustin", prewarp_radps=None) -> dict with num, den
/// (descending powers of z, den[0] = 1), dt_s, gain and sos (rows [b0 b1 b2 1 a1 a2], a pole at
/// z = 1 in its own, last, section).
#[pyfunction]
#[pyo3(signature = (num, den, rate_hz, method=None, prewarp_radps=None))]
fn tf_discretize<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    rate_hz: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    prewarp_radps: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let rate_hz = number(rate_hz, "rate_hz")?;
    let m = self::method(method, prewarp_radps)?;
    let d = discretize::discretize(&tf(num, den)?, rate_hz, m).map_err(err)?;
    discrete_dict(py, &d)
}

fn run_sos<const N: usize>(
    secs: &[Section],
    x: &[f64],
    min: f64,
    max: f64,
    aw: AntiWindup,
) -> Result<Vec<f64>, ControlError> {
    let mut f = SosFilter::<N>::new(secs)?
        .with_limits(min, max)?
        .with_anti_windup(aw);
    Ok(x.iter().map(|&v| f.step(v)).collect())
}

/// sosfilt(sos, x, min=-inf, max=inf, anti_windup=True) -> y: runs the runtime filter
/// (braver_control::sos::SosFilter, 1 to 8 sections) over x from zero state. Non-finite
/// samples hold the last output.
#[pyfunction]
#[pyo3(signature = (sos, x, min=None, max=None, anti_windup=None))]
fn sosfilt<'py>(
    py: Python<'py>,
    sos: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    min: Option<&Bound<'py, PyAny>>,
    max: Option<&Bound<'py, PyAny>>,
    anti_windup: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let min = args::number_or(min, "min", f64::NEG_INFINITY)?;
    let max = args::number_or(max, "max", f64::INFINITY)?;
    let anti_windup = args::flag_or(anti_windup, "anti_windup", true)?;
    let rows: Vec<Vec<f64>> = match sos.extract::<PyReadonlyArray2<'py, f64>>() {
        Ok(a) => a
            .as_array()
            .rows()
            .into_iter()
            .map(|r| r.to_vec())
            .collect(),
        Err(_) => {
            let text = sos.is_instance_of::<pyo3::types::PyString>();
            let rows = sos.try_iter().ok().filter(|_| !text).ok_or_else(|| {
                PyTypeError::new_err(format!(
                    "sos must be rows of 6 numbers, got {}",
                    args::type_name(sos)
                ))
            })?;
            let mut out = Vec::new();
            for (i, row) in rows.enumerate() {
                if i >= 8 {
                    return Err(PyValueError::new_err(
                        "sos must have 1 to 8 sections (rows), got more than 8",
                    ));
                }
                out.push(numbers(&row?, &format!("sos[{i}]"))?);
            }
            out
        }
    };
    let secs: Vec<Section> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            <[f64; 6]>::try_from(&r[..]).map_err(|_| {
                PyValueError::new_err(format!(
                    "sos[{i}] must be 6 numbers (b0 b1 b2 a0 a1 a2), got {}",
                    r.len()
                ))
            })
        })
        .collect::<PyResult<_>>()?;
    let x = numbers(x, "x")?;
    let aw = if anti_windup {
        AntiWindup::BackCalculation
    } else {
        AntiWindup::None
    };
    let x = &x[..];
    let y = match secs.len() {
        1 => run_sos::<1>(&secs, x, min, max, aw),
        2 => run_sos::<2>(&secs, x, min, max, aw),
        3 => run_sos::<3>(&secs, x, min, max, aw),
        4 => run_sos::<4>(&secs, x, min, max, aw),
        5 => run_sos::<5>(&secs, x, min, max, aw),
        6 => run_sos::<6>(&secs, x, min, max, aw),
        7 => run_sos::<7>(&secs, x, min, max, aw),
        8 => run_sos::<8>(&secs, x, min, max, aw),
        n => {
            return Err(PyValueError::new_err(format!(
                "sos must have 1 to 8 sections (rows), got {n}"
            )));
        }
    }
    .map_err(err)?;
    Ok(PyArray1::from_vec(py, y))
}

/// butter_lowpass(order, cutoff_hz, rate_hz) -> sos: a digital Butterworth low-pass.
#[pyfunction]
fn butter_lowpass<'py>(
    py: Python<'py>,
    order: &Bound<'py, PyAny>,
    cutoff_hz: &Bound<'py, PyAny>,
    rate_hz: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let order = size(order, "order")?;
    let cutoff_hz = number(cutoff_hz, "cutoff_hz")?;
    let rate_hz = number(rate_hz, "rate_hz")?;
    let secs = butterworth::lowpass(order, cutoff_hz, rate_hz).map_err(err)?;
    sections_array(py, &secs)
}

/// range_compensator() -> (num, den): the paper's C(s), K = 103510.
#[pyfunction]
fn range_compensator() -> (Vec<f64>, Vec<f64>) {
    let c = range::paper_compensator();
    (c.num().to_vec(), c.den().to_vec())
}

/// range_loop(mass_kg) -> (num, den): the paper's open loop C(s)/(m s^2).
#[pyfunction]
fn range_loop(mass_kg: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let mass_kg = paper_mass(mass_kg)?;
    let l = range::paper_loop(mass_kg).map_err(err)?;
    Ok((l.num().to_vec(), l.den().to_vec()))
}

/// The mass of the paper's range loop, named `mass_kg` when out of the core's range.
fn paper_mass(mass_kg: &Bound<'_, PyAny>) -> PyResult<f64> {
    let mass_kg = number(mass_kg, "mass_kg")?;
    let (lo, hi) = braver_dynamics::airframe::MASS_RANGE_KG;
    if (lo..=hi).contains(&mass_kg) {
        Ok(mass_kg)
    } else {
        Err(PyValueError::new_err(format!(
            "mass_kg must be within [{lo}, {hi}] kg (a small airplane), got {}",
            args::Shown(mass_kg)
        )))
    }
}

/// range_discrete_margins(mass_kg, rate_hz, method="tustin", delay_samples=0) -> dict: margins
/// of the discrete loop (compensator by `method`, plant by ZOH, computation delay).
#[pyfunction]
#[pyo3(signature = (mass_kg, rate_hz, method=None, delay_samples=None))]
fn range_discrete_margins<'py>(
    py: Python<'py>,
    mass_kg: &Bound<'py, PyAny>,
    rate_hz: &Bound<'py, PyAny>,
    method: Option<&Bound<'py, PyAny>>,
    delay_samples: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mass_kg = paper_mass(mass_kg)?;
    let rate_hz = number(rate_hz, "rate_hz")?;
    let delay_samples = args::size_or(delay_samples, "delay_samples", 0)?;
    let l =
        range::paper_discrete_loop(mass_kg, rate_hz, self::method(method, None)?, delay_samples)
            .map_err(err)?;
    margins_dict(py, &discretize::discrete_margins(&l).map_err(err)?)
}

/// RangeController(rate_hz, thrust_max_n, method="tustin", anti_windup=True): the paper's
/// compensator at the loop rate, thrust in [0, thrust_max_n].
#[pyclass(name = "RangeController", module = "braver")]
struct PyRangeController {
    inner: RangeController,
}

#[pymethods]
impl PyRangeController {
    #[new]
    #[pyo3(signature = (rate_hz, thrust_max_n, method=None, anti_windup=None))]
    fn new(
        rate_hz: &Bound<'_, PyAny>,
        thrust_max_n: &Bound<'_, PyAny>,
        method: Option<&Bound<'_, PyAny>>,
        anti_windup: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rate_hz = number(rate_hz, "rate_hz")?;
        let thrust_max_n = number(thrust_max_n, "thrust_max_n")?;
        let anti_windup = args::flag_or(anti_windup, "anti_windup", true)?;
        let aw = if anti_windup {
            AntiWindup::BackCalculation
        } else {
            AntiWindup::None
        };
        let inner =
            RangeController::with_method(rate_hz, thrust_max_n, self::method(method, None)?, aw)
                .map_err(err)?;
        Ok(Self { inner })
    }

    /// step(range_ref_m, range_m) -> thrust_n.
    fn step(
        &mut self,
        range_ref_m: &Bound<'_, PyAny>,
        range_m: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let range_ref_m = number(range_ref_m, "range_ref_m")?;
        Ok(self.inner.step(range_ref_m, number(range_m, "range_m")?))
    }

    /// bumpless_start(thrust_n): start at zero error holding this thrust.
    fn bumpless_start(&mut self, thrust_n: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.bumpless_start(number(thrust_n, "thrust_n")?);
        Ok(())
    }

    /// reset(): zero state.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Whether the last command was saturated.
    #[getter]
    fn saturated(&self) -> bool {
        self.inner.is_saturated()
    }
}

/// Registers the control functions on the extension module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(tf_margins, m)?)?;
    m.add_function(wrap_pyfunction!(tf_bode, m)?)?;
    m.add_function(wrap_pyfunction!(tf_step, m)?)?;
    m.add_function(wrap_pyfunction!(tf_impulse, m)?)?;
    m.add_function(wrap_pyfunction!(tf_step_info, m)?)?;
    m.add_function(wrap_pyfunction!(tf_discretize, m)?)?;
    m.add_function(wrap_pyfunction!(sosfilt, m)?)?;
    m.add_function(wrap_pyfunction!(butter_lowpass, m)?)?;
    m.add_function(wrap_pyfunction!(range_compensator, m)?)?;
    m.add_function(wrap_pyfunction!(range_loop, m)?)?;
    m.add_function(wrap_pyfunction!(range_discrete_margins, m)?)?;
    m.add_class::<PyRangeController>()?;
    Ok(())
}

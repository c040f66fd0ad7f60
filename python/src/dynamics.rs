//! Bindings of braver-dynamics: the airframe, its derivatives, trim, linearisation and modes.

use braver_dynamics::Aircraft as CoreAircraft;
use braver_dynamics::modes::{flight_modes, linearize, linearize_euler};
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::turn::{MAX_BANK_RAD, SteadyRequest, trim_steady};
use numpy::{PyArray2, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::args;

/// The airplane model: an airframe file (default: the embedded Braver) and its derived model.
#[pyclass(name = "Aircraft", module = "braver", frozen)]
pub struct PyAircraft {
    inner: CoreAircraft,
}

#[pymethods]
impl PyAircraft {
    /// Aircraft(path=None): load an airframe TOML file, or the embedded Braver.
    #[new]
    #[pyo3(signature = (path=None))]
    fn new(py: Python<'_>, path: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let path = args::opt_path(path, "path")?;
        Ok(Self {
            inner: crate::convert::aircraft_arg(py, path.as_deref())?,
        })
    }

    /// The airframe description as a dict (SI units; angles in degrees as in the file).
    fn airframe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::json_to_py(py, self.inner.airframe())
    }

    /// Every aerodynamic derivative derived from the geometry, by name.
    fn derivatives<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::json_to_py(py, self.inner.aero())
    }

    /// Every derivative at an airspeed: the coefficients and their dimensional values.
    fn derivatives_at<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let airspeed_mps = checked_airspeed(airspeed_mps)?;
        crate::convert::json_to_py(py, &self.inner.derivatives_at(airspeed_mps))
    }

    /// Body moment per radian of (aileron, elevator, rudder) at a dynamic pressure, N·m/rad;
    /// the pressure within 0..=MAX_DYNAMIC_PRESSURE_PA.
    fn surface_moment_per_rad(
        &self,
        dynamic_pressure_pa: &Bound<'_, PyAny>,
    ) -> PyResult<(f64, f64, f64)> {
        let q = args::number(dynamic_pressure_pa, "dynamic_pressure_pa")?;
        if !(q.is_finite() && (0.0..=MAX_DYNAMIC_PRESSURE_PA).contains(&q)) {
            return Err(PyValueError::new_err(format!(
                "dynamic_pressure_pa must be within 0..={MAX_DYNAMIC_PRESSURE_PA} Pa, got {}",
                args::Shown(q)
            )));
        }
        let v = self.inner.surface_moment_per_rad(q);
        Ok((v.x, v.y, v.z))
    }

    /// Trim for steady straight flight; returns a dict (radians, SI).
    #[pyo3(signature = (airspeed_mps, flight_path_rad=None))]
    fn trim<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
        flight_path_rad: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let flight_path_rad = args::number_or(flight_path_rad, "flight_path_rad", 0.0)?;
        if !(flight_path_rad.is_finite() && flight_path_rad.abs() < 1.2) {
            return Err(PyValueError::new_err(format!(
                "flight_path_rad must be within ±1.2 rad (±69 deg), got {flight_path_rad}"
            )));
        }
        let request = TrimRequest {
            airspeed_mps: checked_airspeed(airspeed_mps)?,
            flight_path_rad,
            altitude_m: 0.0,
        };
        let t = trim(&self.inner, &request).map_err(|e| PyValueError::new_err(e.to_string()))?;
        crate::convert::json_to_py(py, &t)
    }

    /// Flight modes about a level trim at an airspeed; returns a dict.
    fn modes<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = trim(
            &self.inner,
            &TrimRequest::level(checked_airspeed(airspeed_mps)?),
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let modes =
            flight_modes(&self.inner, &t).map_err(|e| PyValueError::new_err(e.to_string()))?;
        crate::convert::json_to_py(py, &modes)
    }

    /// handling_qualities(airspeeds_mps, phase="B") -> list of dicts
    ///
    /// The flight modes in level flight at each airspeed (a number or a sequence of them)
    /// against MIL-F-8785C for a Class I airplane in flight phase Category "B" or "C": per
    /// airspeed the worst `level` (1-3, None when a requirement misses Level 3), the
    /// `limiting` requirement, and every check (requirement, its Level 1-3 bounds, the value,
    /// the level it meets; a stable mode's infinite time to double is None), among them the
    /// short-period frequency against the CAP lines of §3.2.2.1.1, with `n_per_alpha_g_per_rad`
    /// and `cap_per_g_s2` (ω_sp²/(n/α)) per airspeed. `level` is the verdict against the
    /// full-size limits; `froude_scaled` gives the levels of the same modes judged as a
    /// Froude-scaled model of a 10 m Class I airplane (`reference_span_m`, `cap_per_g_s2`,
    /// `short_period_frequency_level`, `level`, `limiting`).
    #[pyo3(signature = (airspeeds_mps, phase=None))]
    fn handling_qualities<'py>(
        &self,
        py: Python<'py>,
        airspeeds_mps: Bound<'py, PyAny>,
        phase: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use braver_dynamics::handling::{Phase, handling_qualities};
        let phase = match args::text_or(phase, "phase", "B")?.as_str() {
            "B" | "b" => Phase::B,
            "C" | "c" => Phase::C,
            other => {
                return Err(PyValueError::new_err(format!(
                    "phase must be \"B\" or \"C\", got {other:?}"
                )));
            }
        };
        let speeds: Vec<f64> = match args::number(&airspeeds_mps, "airspeeds_mps") {
            Ok(v) => vec![v],
            Err(_) => args::numbers(&airspeeds_mps, "airspeeds_mps").map_err(|e| {
                if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py)
                    && !e.to_string().contains("airspeeds_mps[")
                {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "airspeeds_mps must be a number or a sequence of numbers, got {}",
                        args::type_name(&airspeeds_mps)
                    ))
                } else {
                    e
                }
            })?,
        };
        if speeds.is_empty() || speeds.len() > 1000 {
            return Err(PyValueError::new_err(format!(
                "airspeeds_mps must hold 1..=1000 airspeeds, got {}",
                speeds.len()
            )));
        }
        let mut out = Vec::with_capacity(speeds.len());
        for v in speeds {
            if !(v.is_finite() && (1.0..=100.0).contains(&v)) {
                return Err(PyValueError::new_err(format!(
                    "airspeeds_mps must be within 1..=100 m/s, got {v}"
                )));
            }
            out.push(
                handling_qualities(&self.inner, v, phase)
                    .map_err(|e| PyValueError::new_err(format!("airspeeds_mps {v}: {e}")))?,
            );
        }
        crate::convert::json_to_py(py, &out)
    }

    /// trim_steady(airspeed_mps, flight_path_rad=0.0, bank_rad=0.0) -> dict
    ///
    /// Trim for steady flight, straight or in a steady zero-sideslip turn at a bank (positive
    /// right wing down): trim's keys and bank_rad, turn_rate_radps, turn_radius_m (None when
    /// straight), rudder_rad and load_factor.
    #[pyo3(signature = (airspeed_mps, flight_path_rad=None, bank_rad=None))]
    fn trim_steady<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
        flight_path_rad: Option<&Bound<'py, PyAny>>,
        bank_rad: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = self.steady(airspeed_mps, flight_path_rad, bank_rad)?;
        crate::convert::json_to_py(py, &t)
    }

    /// linear_model(airspeed_mps, flight_path_rad=0.0, bank_rad=0.0) -> dict
    ///
    /// The linearisation about a steady trim (straight or turning) with the attitude as Euler
    /// angle perturbations: "a" (13x13) and "b" (13x4) in the state order of `LINEAR_STATE_NAMES`
    /// and the inputs of `INPUT_NAMES`, and "trim" (the dict of trim_steady).
    #[pyo3(signature = (airspeed_mps, flight_path_rad=None, bank_rad=None))]
    fn linear_model<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
        flight_path_rad: Option<&Bound<'py, PyAny>>,
        bank_rad: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = self.steady(airspeed_mps, flight_path_rad, bank_rad)?;
        let lin = linearize_euler(&self.inner, &t.trim.state, &t.trim.controls);
        let a = nalgebra::DMatrix::from_iterator(13, 13, lin.a.iter().copied());
        let b = nalgebra::DMatrix::from_iterator(13, 4, lin.b.iter().copied());
        let out = pyo3::types::PyDict::new(py);
        out.set_item("a", to_numpy(py, &a))?;
        out.set_item("b", to_numpy(py, &b))?;
        out.set_item("trim", crate::convert::json_to_py(py, &t)?)?;
        Ok(out.into_any())
    }

    /// sweep(airspeeds_mps, flight_paths_rad=0.0, banks_rad=0.0, modes=True) -> list of dicts
    ///
    /// Trims at every combination of the three axes (each a number or a sequence; airspeed
    /// outermost, bank innermost), a row per point: airspeed_mps, flight_path_rad, bank_rad,
    /// trim (trim_steady's dict, or None), modes (the modes' dict, or None) and reason (why
    /// there is no trim, or None).
    #[pyo3(signature = (airspeeds_mps, flight_paths_rad=None, banks_rad=None, modes=true))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        airspeeds_mps: Bound<'py, PyAny>,
        flight_paths_rad: Option<Bound<'py, PyAny>>,
        banks_rad: Option<Bound<'py, PyAny>>,
        modes: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let axis = |value: Option<Bound<'py, PyAny>>, name: &str| -> PyResult<Vec<f64>> {
            let Some(value) = value else {
                return Ok(vec![0.0]);
            };
            match value.extract::<f64>() {
                Ok(v) => Ok(vec![v]),
                Err(_) => value.extract::<Vec<f64>>().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "{name} must be a number or a sequence of numbers"
                    ))
                }),
            }
        };
        let speeds = axis(Some(airspeeds_mps), "airspeeds_mps")?;
        let paths = axis(flight_paths_rad, "flight_paths_rad")?;
        let banks = axis(banks_rad, "banks_rad")?;
        let rows = braver_dynamics::sweep::sweep(&self.inner, &speeds, &paths, &banks, modes)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        crate::convert::json_to_py(py, &rows)
    }

    /// (A, B) of the linearisation about a level trim, in the error state of
    /// `braver_dynamics::modes` (see `STATE_NAMES`, `INPUT_NAMES`).
    #[allow(clippy::type_complexity)]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let t = trim(
            &self.inner,
            &TrimRequest::level(checked_airspeed(airspeed_mps)?),
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let lin = linearize(&self.inner, &t.state, &t.controls);
        let a = nalgebra::DMatrix::from_iterator(13, 13, lin.a.iter().copied());
        let b = nalgebra::DMatrix::from_iterator(13, 4, lin.b.iter().copied());
        Ok((to_numpy(py, &a), to_numpy(py, &b)))
    }
}

impl PyAircraft {
    /// The steady trim of the bindings' arguments, each checked and named.
    fn steady(
        &self,
        airspeed_mps: &Bound<'_, PyAny>,
        flight_path_rad: Option<&Bound<'_, PyAny>>,
        bank_rad: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<braver_dynamics::turn::SteadyTrim> {
        let number_or_zero =
            |v: Option<&Bound<'_, PyAny>>, name: &str| v.map_or(Ok(0.0), |v| args::number(v, name));
        let flight_path_rad = number_or_zero(flight_path_rad, "flight_path_rad")?;
        let bank_rad = number_or_zero(bank_rad, "bank_rad")?;
        if !(flight_path_rad.is_finite() && flight_path_rad.abs() < 1.2) {
            return Err(PyValueError::new_err(format!(
                "flight_path_rad must be within ±1.2 rad (±69 deg), got {flight_path_rad}"
            )));
        }
        if !(bank_rad.is_finite() && bank_rad.abs() <= MAX_BANK_RAD) {
            return Err(PyValueError::new_err(format!(
                "bank_rad must be within ±{MAX_BANK_RAD:.4} rad (±75 deg), got {bank_rad}"
            )));
        }
        let request = SteadyRequest {
            airspeed_mps: checked_airspeed(airspeed_mps)?,
            flight_path_rad,
            bank_rad,
            altitude_m: 0.0,
        };
        trim_steady(&self.inner, &request).map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

fn to_numpy<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    // nalgebra is column-major; numpy's default is row-major: transpose through the shape.
    let row_major: Vec<f64> = m.transpose().iter().copied().collect();
    numpy::ndarray::Array2::from_shape_vec((m.nrows(), m.ncols()), row_major)
        .expect("the shape matches the element count")
        .to_pyarray(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAircraft>()?;
    m.add("STATE_NAMES", braver_dynamics::modes::STATE_NAMES.to_vec())?;
    m.add("INPUT_NAMES", braver_dynamics::modes::INPUT_NAMES.to_vec())?;
    m.add(
        "LINEAR_STATE_NAMES",
        braver_dynamics::modes::EULER_STATE_NAMES.to_vec(),
    )?;
    m.add("BRAVER_TOML", braver_dynamics::airframe::BRAVER_TOML)?;
    Ok(())
}

/// The dynamic pressure of the highest airspeed the methods take (100 m/s at sea level),
/// rounded up, Pa.
const MAX_DYNAMIC_PRESSURE_PA: f64 = 10_000.0;

/// The airspeed argument of every trim-based method: finite, positive and at most 100 m/s (far
/// beyond what a small UAV flies, and where the model's fixed density still holds).
fn checked_airspeed(airspeed_mps: &Bound<'_, PyAny>) -> PyResult<f64> {
    let airspeed_mps = args::number(airspeed_mps, "airspeed_mps")?;
    if airspeed_mps.is_finite() && airspeed_mps > 0.0 && airspeed_mps <= 100.0 {
        Ok(airspeed_mps)
    } else {
        Err(PyValueError::new_err(format!(
            "airspeed_mps must be within (0, 100] m/s, got {}",
            args::Shown(airspeed_mps)
        )))
    }
}

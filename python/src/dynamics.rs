//! Bindings of braver-dynamics: the airframe, its derivatives, trim, linearisation and modes.

use braver_dynamics::Aircraft as CoreAircraft;
use braver_dynamics::modes::{flight_modes, linearize};
use braver_dynamics::trim::{TrimRequest, trim};
use numpy::{PyArray2, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
    fn new(path: Option<std::path::PathBuf>) -> PyResult<Self> {
        Ok(Self {
            inner: crate::convert::aircraft_arg(path.as_deref())?,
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
        airspeed_mps: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let airspeed_mps = checked_airspeed(airspeed_mps)?;
        crate::convert::json_to_py(py, &self.inner.derivatives_at(airspeed_mps))
    }

    /// Body moment per radian of (aileron, elevator, rudder) at a dynamic pressure, N·m/rad.
    fn surface_moment_per_rad(&self, dynamic_pressure_pa: f64) -> (f64, f64, f64) {
        let v = self.inner.surface_moment_per_rad(dynamic_pressure_pa);
        (v.x, v.y, v.z)
    }

    /// Trim for steady straight flight; returns a dict (radians, SI).
    #[pyo3(signature = (airspeed_mps, flight_path_rad=0.0))]
    fn trim<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: f64,
        flight_path_rad: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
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
    fn modes<'py>(&self, py: Python<'py>, airspeed_mps: f64) -> PyResult<Bound<'py, PyAny>> {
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
    /// and `cap_per_g_s2` (ω_sp²/(n/α)) per airspeed.
    #[pyo3(signature = (airspeeds_mps, phase="B"))]
    fn handling_qualities<'py>(
        &self,
        py: Python<'py>,
        airspeeds_mps: Bound<'py, PyAny>,
        phase: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        use braver_dynamics::handling::{Phase, handling_qualities};
        let phase = match phase {
            "B" | "b" => Phase::B,
            "C" | "c" => Phase::C,
            other => {
                return Err(PyValueError::new_err(format!(
                    "phase must be \"B\" or \"C\", got {other:?}"
                )));
            }
        };
        let speeds: Vec<f64> = match airspeeds_mps.extract::<f64>() {
            Ok(v) => vec![v],
            Err(_) => airspeeds_mps.extract::<Vec<f64>>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "airspeeds_mps must be a number or a sequence of numbers",
                )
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

    /// (A, B) of the linearisation about a level trim, in the error state of
    /// `braver_dynamics::modes` (see `STATE_NAMES`, `INPUT_NAMES`).
    #[allow(clippy::type_complexity)]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        airspeed_mps: f64,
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
    m.add("BRAVER_TOML", braver_dynamics::airframe::BRAVER_TOML)?;
    Ok(())
}

/// The airspeed argument of every trim-based method: finite, positive and at most 100 m/s (far
/// beyond what a small UAV flies, and where the model's fixed density still holds).
fn checked_airspeed(airspeed_mps: f64) -> PyResult<f64> {
    if airspeed_mps.is_finite() && airspeed_mps > 0.0 && airspeed_mps <= 100.0 {
        Ok(airspeed_mps)
    } else {
        Err(PyValueError::new_err(format!(
            "airspeed_mps must be within (0, 100] m/s, got {airspeed_mps}"
        )))
    }
}

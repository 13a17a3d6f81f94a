//! The translational estimator for Python: step by step (predict, correct) as firmware uses it,
//! or over whole arrays in Rust with the GIL released (`run`).

use numpy::ndarray::{self as ndarray, Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use arc_core::sensing::translational::{EstimatorConfig, TranslationalEstimator};

use crate::arrays::{arg_dt, vector};
use crate::dict::{defaults_dict, read_table};
use crate::errors::{param, ShapeError};

/// The estimator's configuration: defaults with the dict's overrides by name, validated.
pub fn estimator_config(d: Option<&Bound<'_, PyDict>>) -> PyResult<EstimatorConfig> {
    let mut c = EstimatorConfig::default();
    if let Some(d) = d {
        read_table(d, "estimator", &mut c, EstimatorConfig::param_mut)?;
    }
    c.validate().map_err(param)?;
    Ok(c)
}

/// The estimator's default parameters, as a dict.
#[pyfunction]
pub fn estimator_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    defaults_dict::<EstimatorConfig>(py)
}

/// Position, velocity and bias estimates of one period.
type Estimate = ([f64; 3], [f64; 3], [f64; 3]);

#[pyclass(module = "quadarc", name = "TranslationalEstimator")]
pub struct PyTranslationalEstimator {
    inner: TranslationalEstimator,
}

#[pymethods]
impl PyTranslationalEstimator {
    /// A filter stepped every `dt` s; `params` override `quadarc.estimator_defaults()`.
    #[new]
    #[pyo3(signature = (dt, **params))]
    fn new(
        #[pyo3(from_py_with = arg_dt)] dt: f64,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let cfg = estimator_config(params)?;
        Ok(Self {
            inner: TranslationalEstimator::new(cfg, dt).map_err(param)?,
        })
    }

    /// One control period with the world-frame acceleration (3,) measured over it (m/s²).
    fn predict(&mut self, accel: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.predict(vector::<3>(accel, "accel")?);
        Ok(())
    }

    /// A motion-capture position (3,) arriving now, taken `latency` ago; True if fused (a
    /// non-finite frame, or a second one in a period, changes nothing).
    fn correct(&mut self, position: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(self.inner.correct(vector::<3>(position, "position")?))
    }

    /// Position, velocity and bias estimates now.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.position())
    }
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.velocity())
    }
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.bias())
    }

    /// Each axis's covariance of [p, v, b] on the delayed horizon, as a (3, 3, 3) array (axis,
    /// row, column).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        Ok(full_covariances(&self.inner.covariance())?.into_pyarray(py))
    }

    /// The latency compensated, in control periods.
    #[getter]
    fn delay_steps(&self) -> usize {
        self.inner.delay_steps()
    }

    /// What the last frame did: innovation, its variance, NIS and the counters.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.status();
        let d = PyDict::new(py);
        d.set_item("innovation", s.innovation.to_vec())?;
        d.set_item("innovation_variance", s.innovation_variance.to_vec())?;
        d.set_item("nis", s.nis)?;
        d.set_item("fused", s.fused)?;
        d.set_item("rejected", s.rejected)?;
        d.set_item("unusable", s.unusable)?;
        d.set_item("resets", s.resets)?;
        d.set_item("accel_rejected", s.accel_rejected)?;
        d.set_item("last_fused", s.last_fused)?;
        Ok(d)
    }

    /// Run over N periods in Rust: `accel` (N, 3) world-frame accelerations (row 0 unused: the
    /// filter starts at period 0), `frames` (N, 3) positions arriving at each period (NaN rows:
    /// no frame), each taken `latency` earlier. Returns a dict of arrays: `position`,
    /// `velocity`, `bias` (N, 3) after each period, `prior_covariance` (N, 3, 3, 3) before the
    /// period's frame, `nis` (N,), `innovation` and `innovation_variance` (N, 3) (NaN without
    /// a frame) and `fused` (N,).
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        accel: PyReadonlyArray2<'py, f64>,
        frames: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (a, fr) = (accel.as_array(), frames.as_array());
        if a.ncols() != 3 || fr.ncols() != 3 || a.nrows() != fr.nrows() {
            return Err(ShapeError::new_err(format!(
                "accel and frames must both be (N, 3), got {:?} and {:?}",
                a.shape(),
                fr.shape()
            )));
        }
        let rows = |m: ndarray::ArrayView2<'_, f64>| -> Vec<[f64; 3]> {
            m.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect()
        };
        let (a, fr) = (rows(a), rows(fr));
        let n = a.len();
        let f = &mut self.inner;
        let out = py.detach(move || {
            let mut est: Vec<Estimate> = Vec::with_capacity(n);
            let mut prior = Vec::with_capacity(n);
            let mut nis = Vec::with_capacity(n);
            let mut fused = Vec::with_capacity(n);
            let mut innov = Vec::with_capacity(n);
            for (k, (ak, zk)) in a.iter().zip(&fr).enumerate() {
                if k > 0 {
                    f.predict(*ak);
                }
                prior.push(f.covariance());
                let has_frame = zk.iter().any(|v| !v.is_nan());
                let ok = has_frame && f.correct(*zk);
                nis.push(if has_frame { f.status().nis } else { f64::NAN });
                let st = f.status();
                innov.push(if has_frame {
                    (st.innovation, st.innovation_variance)
                } else {
                    ([f64::NAN; 3], [f64::NAN; 3])
                });
                fused.push(ok);
                est.push((f.position(), f.velocity(), f.bias()));
            }
            (est, prior, nis, fused, innov)
        });
        let (est, prior, nis, fused, innov) = out;
        let d = PyDict::new(py);
        let cols = |sel: fn(&Estimate) -> [f64; 3]| {
            Array2::from_shape_vec((n, 3), est.iter().flat_map(sel).collect())
        };
        let shape = |e: ndarray::ShapeError| ShapeError::new_err(e.to_string());
        d.set_item("position", cols(|e| e.0).map_err(shape)?.into_pyarray(py))?;
        d.set_item("velocity", cols(|e| e.1).map_err(shape)?.into_pyarray(py))?;
        d.set_item("bias", cols(|e| e.2).map_err(shape)?.into_pyarray(py))?;
        let mut pc = Vec::with_capacity(n * 27);
        for p in &prior {
            pc.extend(full_covariances(p)?.iter().copied());
        }
        let pc = ndarray::Array4::from_shape_vec((n, 3, 3, 3), pc).map_err(shape)?;
        d.set_item("prior_covariance", pc.into_pyarray(py))?;
        d.set_item("nis", Array1::from(nis).into_pyarray(py))?;
        let y = Array2::from_shape_vec((n, 3), innov.iter().flat_map(|v| v.0).collect());
        let s = Array2::from_shape_vec((n, 3), innov.iter().flat_map(|v| v.1).collect());
        d.set_item("innovation", y.map_err(shape)?.into_pyarray(py))?;
        d.set_item("innovation_variance", s.map_err(shape)?.into_pyarray(py))?;
        d.set_item("fused", Array1::from(fused).into_pyarray(py))?;
        Ok(d)
    }
}

/// The six stored numbers of each axis as full symmetric 3×3 matrices.
fn full_covariances(p: &[[f64; 6]; 3]) -> PyResult<Array3<f64>> {
    let mut out = Vec::with_capacity(27);
    for [pp, pv, pb, vv, vb, bb] in p {
        out.extend([*pp, *pv, *pb, *pv, *vv, *vb, *pb, *vb, *bb]);
    }
    Array3::from_shape_vec((3, 3, 3), out).map_err(|e| ShapeError::new_err(e.to_string()))
}

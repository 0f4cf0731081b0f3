//! `RobotParams` and `Cell`.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use core::geometry::Cell;
use core::params::FIELDS;
use latticeweld_core as core;

use crate::error::IntoPy;

/// Model parameters (Table 1 defaults, SI units). Immutable; `replace(**kw)` makes a copy.
#[pyclass(name = "RobotParams", module = "latticeweld._core", frozen)]
#[derive(Clone)]
pub struct PyRobotParams {
    pub inner: core::RobotParams,
}

fn params_with(
    mut p: core::RobotParams,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<core::RobotParams> {
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let value: f64 = v
                .extract()
                .map_err(|_| core::Error::invalid(&name, &v, "a number"))
                .py()?;
            p.set(&name, value).py()?;
        }
    }
    p.validate().py()?;
    Ok(p)
}

macro_rules! params_getters {
    ($($field:ident),* $(,)?) => {
        #[pymethods]
        impl PyRobotParams {
            #[new]
            #[pyo3(signature = (**kwargs))]
            fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Ok(Self { inner: params_with(core::RobotParams::default(), kwargs)? })
            }

            /// A copy with some fields replaced.
            #[pyo3(signature = (**kwargs))]
            fn replace(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Ok(Self { inner: params_with(self.inner.clone(), kwargs)? })
            }

            /// Field names, units and sources: [(name, unit, source)].
            #[staticmethod]
            fn fields() -> Vec<(&'static str, &'static str, &'static str)> {
                FIELDS.iter().map(|f| (f.0, f.1, f.3)).collect()
            }

            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                for f in FIELDS {
                    d.set_item(f.0, self.inner.get(f.0).py()?)?;
                }
                Ok(d)
            }

            fn __repr__(&self) -> String {
                let body: Vec<String> = FIELDS.iter().map(|f| format!("{}={}", f.0, self.inner.get(f.0).unwrap_or(f64::NAN))).collect();
                format!("RobotParams({})", body.join(", "))
            }

            fn __eq__(&self, other: &Self) -> bool {
                self.inner == other.inner
            }

            fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
                let cls = py.import("latticeweld._core")?.getattr("_params_from_dict")?;
                Ok((cls, PyTuple::new(py, [self.to_dict(py)?])?))
            }

            $(
                #[getter]
                fn $field(&self) -> f64 { self.inner.$field }
            )*
        }
    };
}

params_getters!(
    b,
    a,
    d,
    r_w,
    r_p,
    l_ts,
    l_s,
    m_c,
    m_w,
    i_c,
    i_m,
    i_w,
    j_slider,
    d_slider,
    l_torch,
    l_rear,
    l_prox,
    r_body,
    wheel_friction,
    slider_friction,
    magnet_hold,
);

#[pyfunction]
pub fn _params_from_dict(d: &Bound<'_, PyDict>) -> PyResult<PyRobotParams> {
    Ok(PyRobotParams {
        inner: params_with(core::RobotParams::default(), Some(d))?,
    })
}

/// A rectangular lattice cell [x_min, x_max] × [y_min, y_max], m.
#[pyclass(name = "Cell", module = "latticeweld._core", frozen)]
#[derive(Clone)]
pub struct PyCell {
    pub inner: Cell,
}

#[pymethods]
impl PyCell {
    #[new]
    #[pyo3(signature = (x_min=0.0, x_max=1.0, y_min=-0.5, y_max=0.5))]
    fn new(x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Cell::new(x_min, x_max, y_min, y_max).py()?,
        })
    }
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let c = &self.inner;
        (c.x_min, c.x_max, c.y_min, c.y_max)
    }
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Cell(x_min={}, x_max={}, y_min={}, y_max={})",
            c.x_min, c.x_max, c.y_min, c.y_max
        )
    }
}

//! The one mapping from core errors (and panics) to Python exceptions.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::False;
use pyo3::{PyClass, PyErr};

use latticeweld_core as core;

/// `InvalidState` becomes RuntimeError, every other core error ValueError.
pub fn to_py(e: core::Error) -> PyErr {
    match e {
        core::Error::InvalidState(msg) => PyRuntimeError::new_err(msg),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Runs `f`, turning a Rust panic into a Python RuntimeError instead of unwinding into Python.
pub fn guarded<T>(f: impl FnOnce() -> core::Result<T>) -> pyo3::PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in latticeweld core: {msg}"
            )))
        }
    }
}

/// A core result as a Python one.
pub trait IntoPy<T> {
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPy<T> for core::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}

/// Exclusive access to `slf` for a call that releases the GIL. A second thread calling in
/// meanwhile gets this RuntimeError instead of pyo3's bare "Already borrowed".
pub fn exclusive<'py, T: PyClass<Frozen = False>>(
    slf: &Bound<'py, T>,
    class: &str,
) -> PyResult<PyRefMut<'py, T>> {
    slf.try_borrow_mut().map_err(|_| busy(class))
}

/// Shared access to `slf` (a read such as a snapshot), with the same message as
/// [`exclusive`] while another thread holds it.
pub fn shared<'py, T: PyClass<Frozen = False>>(
    slf: &Bound<'py, T>,
    class: &str,
) -> PyResult<PyRef<'py, T>> {
    slf.try_borrow().map_err(|_| busy(class))
}

fn busy(class: &str) -> PyErr {
    PyRuntimeError::new_err(format!(
        "this {class} is in use by another thread (a step or reset is running): \
         use one env per thread, or guard it with a lock"
    ))
}

//! `Robot`: the bare plant, one RK4 step at a time.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::geometry::{ray_readings, tip_geometry, Cell};
use core::plant::{check_dt, state_from_slice, torque_from_slice, Plant, State};
use latticeweld_core as core;

use crate::error::{guarded, IntoPy};
use crate::params::{PyCell, PyRobotParams};

/// The bare plant: state [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts] (SI).
#[pyclass(name = "Robot", module = "latticeweld._core")]
pub struct PyRobot {
    plant: Plant,
    state: State,
    cell: Cell,
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (params=None, state=None, cell=None))]
    fn new(
        params: Option<PyRef<'_, PyRobotParams>>,
        state: Option<Vec<f64>>,
        cell: Option<PyRef<'_, PyCell>>,
    ) -> PyResult<Self> {
        let params = params.map(|p| p.inner.clone()).unwrap_or_default();
        let state = match state {
            Some(s) => state_from_slice(&s).py()?,
            None => [0.0; 9],
        };
        Ok(Self {
            plant: Plant::new(params).py()?,
            state,
            cell: cell
                .map(|c| c.inner)
                .unwrap_or(Cell::new(0.0, 1.0, -0.5, 0.5).expect("valid")),
        })
    }

    /// One RK4 step of `dt` seconds with torques [tau_r, tau_l, tau_s] held constant.
    #[pyo3(signature = (tau, dt=0.01))]
    fn step(&mut self, py: Python<'_>, tau: Vec<f64>, dt: f64) -> PyResult<()> {
        let tau = torque_from_slice(&tau).py()?;
        check_dt(dt).py()?;
        let (plant, mut x) = (&self.plant, self.state);
        let x = py.detach(|| {
            guarded(|| {
                plant.rk4_step(&mut x, &tau, dt);
                Ok(x)
            })
        })?;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(core::Error::InvalidState(
                "the step produced a non-finite state (numerical blow-up); state unchanged".into(),
            ))
            .py();
        }
        self.state = x;
        Ok(())
    }

    #[getter]
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.state)
    }

    #[setter]
    fn set_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        self.state = state_from_slice(&state).py()?;
        Ok(())
    }

    #[getter]
    fn params(&self) -> PyRobotParams {
        PyRobotParams {
            inner: self.plant.params.clone(),
        }
    }

    #[getter]
    fn cell(&self) -> PyCell {
        PyCell { inner: self.cell }
    }

    /// Noise-free sensor readings and tip geometry in the robot's cell (SI units).
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = &self.plant.params;
        let rays = ray_readings(p, &self.cell, &self.state);
        let geo = tip_geometry(p, &self.cell, &self.state);
        let eta = [self.state[5], self.state[6]];
        let d = PyDict::new(py);
        d.set_item("x_s", rays.x_s_raw.clamp(0.0, p.l_s))?;
        d.set_item("x_s_raw", rays.x_s_raw)?;
        d.set_item("rear", rays.rear_raw.clamp(0.0, p.l_rear))?;
        d.set_item("prox", rays.prox_raw.clamp(0.0, p.l_prox))?;
        d.set_item("theta_r", self.state[3])?;
        d.set_item("theta_l", self.state[4])?;
        d.set_item("dtheta_r", eta[0])?;
        d.set_item("dtheta_l", eta[1])?;
        d.set_item("x_ts", self.state[7])?;
        d.set_item("dx_ts", self.state[8])?;
        d.set_item("heading", self.state[2])?;
        d.set_item("tip", (geo.tip[0], geo.tip[1]))?;
        d.set_item("seam_error", geo.seam_error)?;
        d.set_item("weld_speed", geo.weld_speed)?;
        d.set_item("forward_speed", self.plant.forward_speed(eta))?;
        d.set_item("yaw_rate", self.plant.yaw_rate(eta))?;
        Ok(d)
    }

    /// Kinetic energy (6) plus the slider rotor's, J.
    fn kinetic_energy(&self) -> f64 {
        self.plant.kinetic_energy(&self.state)
    }

    /// Max |A(q) q̇| over constraints (2)–(4), m/s.
    fn constraint_residual(&self) -> f64 {
        self.plant.constraint_residual(&self.state)
    }

    /// Wheel torques of the computed-torque law (25) for wheel accelerations u_p.
    fn computed_torque(&self, u_p: Vec<f64>) -> PyResult<(f64, f64)> {
        if u_p.len() != 2 {
            return Err(core::Error::shape(
                "u_p",
                "2 wheel accelerations (rad/s^2)",
                format!("{} values", u_p.len()),
            ))
            .py();
        }
        core::error::check_finite("u_p", &u_p).py()?;
        let t = self.plant.computed_torque(
            self.state[2],
            [self.state[5], self.state[6]],
            [u_p[0], u_p[1]],
        );
        Ok((t[0], t[1]))
    }
}

"""The bare plant from Python: parameters, state, stepping, sensors, bad input."""

import pickle

import latticeweld as lw
import numpy as np
import pytest


def nominal_state():
    # P0 255 mm from the West wall, heading +Y, slider at 175 mm: tip on the seam.
    return [0.255, 0.01, np.pi / 2, 0.0, 0.0, 0.2, 0.2, 0.175, 0.0]


def test_params_defaults_overrides_and_errors():
    p = lw.RobotParams()
    assert (p.m_c, p.b, p.i_w, p.j_slider) == (16.9, 0.1045, 4.96e-4, 100.0)
    assert lw.RobotParams(m_c=18.0).m_c == 18.0
    assert p.replace(d=0.02).d == 0.02 and p.d == 0.01
    with pytest.raises(ValueError, match=r"m_c.*\(0, inf\)"):
        lw.RobotParams(m_c=-1.0)
    with pytest.raises(ValueError, match="i_w"):
        lw.RobotParams(i_w=float("nan"))
    with pytest.raises(ValueError, match="unknown name 'mass'"):
        lw.RobotParams(mass=3.0)
    assert pickle.loads(pickle.dumps(lw.RobotParams(m_c=17.0))) == lw.RobotParams(m_c=17.0)
    names = [f[0] for f in lw.RobotParams.fields()]
    assert set(p.to_dict()) == set(names)


def test_robot_step_moves_forward_at_wheel_speed():
    robot = lw.Robot(lw.RobotParams(), state=nominal_state())
    assert robot.state.dtype == np.float64 and robot.state.shape == (9,)
    for _ in range(100):
        robot.step(tau=[0.0, 0.0, 0.0], dt=0.01)
    # Equal wheel speeds: straight line at v = r_w * 0.2 = 5 mm/s, no rotation.
    s = robot.state
    assert s[1] == pytest.approx(0.01 + 0.005, rel=1e-6)
    assert s[2] == pytest.approx(np.pi / 2, abs=1e-12)
    assert robot.constraint_residual() < 1e-12


def test_robot_sensors_follow_eq23():
    robot = lw.Robot(state=nominal_state(), cell=lw.Cell(0.0, 1.0, -0.5, 0.5))
    s = robot.sensors()
    assert s["x_s"] == pytest.approx(0.08, abs=1e-12)
    assert s["seam_error"] == pytest.approx(0.0, abs=1e-12)
    assert s["weld_speed"] == pytest.approx(0.005, rel=1e-9)


@pytest.mark.parametrize(
    "tau, dt, match",
    [
        ([0.0, 0.0], 0.01, "tau"),
        ([0.0, float("nan"), 0.0], 0.01, r"tau\[1\]"),
        ([0.0, 0.0, 0.0], 0.0, r"dt.*\(0, 1\]"),
        ([0.0, 0.0, 0.0], float("inf"), "dt"),
    ],
)
def test_bad_step_input_raises_and_keeps_state(tau, dt, match):
    robot = lw.Robot(state=nominal_state())
    before = robot.state.copy()
    with pytest.raises(ValueError, match=match):
        robot.step(tau=tau, dt=dt)
    np.testing.assert_array_equal(robot.state, before)
    robot.step(tau=[0.0, 0.0, 0.0])  # still usable


def test_bad_state_raises():
    with pytest.raises(ValueError, match="9 values"):
        lw.Robot(state=[0.0] * 8)
    robot = lw.Robot(state=nominal_state())
    with pytest.raises(ValueError, match=r"state\[2\]"):
        robot.state = [0, 0, float("inf"), 0, 0, 0, 0, 0, 0]
    np.testing.assert_array_equal(robot.state, nominal_state())


def test_energy_is_conserved_without_torque_or_damping():
    robot = lw.Robot(lw.RobotParams(d_slider=0.0), state=[0.3, 0.2, 0.4, 0, 0, 1.0, -0.7, 0.1, 0.002])
    e0 = robot.kinetic_energy()
    for _ in range(2000):
        robot.step([0.0, 0.0, 0.0])
    assert abs(robot.kinetic_energy() - e0) / e0 < 1e-9


def test_computed_torque_gives_the_commanded_wheel_accelerations():
    robot = lw.Robot(state=[0.3, 0.2, 0.4, 0, 0, 1.0, -0.7, 0.1, 0.0])
    u = [0.3, -0.2]
    tau = robot.computed_torque(u)
    w0 = robot.state[5:7].copy()
    dt = 1e-4
    robot.step([tau[0], tau[1], 0.0], dt=dt)
    np.testing.assert_allclose((robot.state[5:7] - w0) / dt, u, rtol=1e-3)

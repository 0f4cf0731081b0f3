"""Gymnasium environments of the lattice-welding robot. The logic is in Rust (``_core``)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core

__all__ = ["LatticeWeldEnv", "CornerTurnEnv", "StraightSeamEnv", "OBS_TABLE", "check_action"]

#: (name, measurement, unit, scale) of each observation component.
OBS_TABLE = [
    ("x_s", "seam-tracking sensor distance", "m", "l_s = 0.1 m"),
    ("rear", "rear compensating sensor distance", "m", "l_rear = 0.4 m"),
    ("prox", "front proximity sensor distance", "m", "l_prox = 0.5 m"),
    ("heading", "heading relative to the first seam", "rad", "pi/2"),
    ("dtheta_r", "right wheel speed (encoder)", "rad/s", "1 rad/s"),
    ("dtheta_l", "left wheel speed (encoder)", "rad/s", "1 rad/s"),
    ("x_ts", "slider position (encoder)", "m", "l_ts = 0.3 m"),
    ("dx_ts", "slider speed (encoder)", "m/s", "0.01 m/s"),
    ("v_weld", "weld speed from measured signals (eq 20)", "m/s", "v_ref"),
    ("v_ref", "reference weld speed", "m/s", "0.01 m/s"),
]


def check_action(action: Any) -> np.ndarray:
    """Converts an action to a float32 array of shape (3,), or raises ValueError."""
    if (
        type(action) is np.ndarray
        and action.dtype == np.float32
        and action.shape == (3,)
        and action.flags.c_contiguous
    ):
        return action
    try:
        a = np.asarray(action, dtype=np.float32)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"invalid action: expected 3 numbers, got {action!r}") from exc
    if a.shape != (3,):
        raise ValueError(f"invalid action: expected shape (3,), got {a.shape}")
    return np.ascontiguousarray(a)


class LatticeWeldEnv(gym.Env[np.ndarray, np.ndarray]):
    """Common shell of the lattice-welding envs; see :class:`CornerTurnEnv`."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    _task = "corner_turn"

    def __init__(self, render_mode: str | None = None, **config: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"invalid render_mode = {render_mode!r}: valid values are None, 'rgb_array', 'human'"
            )
        self._config = dict(config)
        self._core = _core.CoreEnv(self._task, **config)
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": round(1.0 / self._core.control_dt)}
        self.observation_space = spaces.Box(self._core.obs_low, self._core.obs_high, (10,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
        self._renderer = None
        self._seeded = False
        self._started = False
        if render_mode is not None:
            self._core.keep_bead = True

    # -- Gymnasium API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(
                f"invalid options = {options!r}: this env takes its options as constructor "
                "keyword arguments (see the docstring)"
            )
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        self._seeded = True
        obs, info = self._core.reset(None if seed is None else int(seed) % 2**64)
        self._started = True
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action: Any):
        a = check_action(action)
        obs, reward, terminated, truncated, info = self._core.step(a)
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode='rgb_array' or 'human'.")
            return None
        from .render import TopViewRenderer

        if self._renderer is None:
            self._renderer = TopViewRenderer(self.render_mode, fps=self.metadata["render_fps"])
        return self._renderer.draw(self._core)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- extras ------------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """True plant state [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts] (SI); not observed."""
        return self._core.state

    def episode_metrics(self) -> dict[str, Any]:
        """Metrics of the current (or just finished) episode, e.g. after Gymnasium's
        ``TimeLimit`` truncated it (which the env itself does not see)."""
        return self._core.episode_metrics()

    @property
    def plant_params(self) -> _core.RobotParams:
        """The plant's parameters this episode (differ from nominal under ``mismatch``)."""
        return self._core.params

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_core"] = self._core.snapshot()
        state["_renderer"] = None
        return state

    def __setstate__(self, state):
        snapshot = state.pop("_core")
        self.__dict__.update(state)
        self._core = _core.CoreEnv(self._task, **self._config)
        self._core.restore(snapshot)


_DOC_COMMON = """
    ## Action Space

    ``Box(-1, 1, (3,), float32)``. Values outside [-1, 1] are clipped; NaN, inf or a wrong
    shape raise ``ValueError`` and leave the env unchanged.

    | Index | action_mode="torque" (default)          | action_mode="computed_torque" (eq 25)      |
    |-------|-----------------------------------------|--------------------------------------------|
    | 0     | right wheel torque / tau_wheel_max (N m) | right wheel acceleration / u_p_max (rad/s²) |
    | 1     | left wheel torque / tau_wheel_max (N m)  | left wheel acceleration / u_p_max (rad/s²)  |
    | 2     | slider input / tau_slider_max (N m)      | slider input / tau_slider_max (N m)         |

    Limits: ``tau_wheel_max = 0.1`` N m, ``tau_slider_max = 400`` N m (the paper's slider
    units, where J = 100 kg m²), ``u_p_max = 8`` rad/s². In computed-torque mode the wheel
    torques are computed with the nominal model and the measured wheel speeds, then clipped to
    ``tau_wheel_max``. The analytic controllers stay inside these limits in nominal runs.

    ## Observation Space

    ``Box(low, high, (10,), float32)``: what the robot measures, divided by a scale and
    clipped into the box.

    | Index | Observation                              | Unit  | Scale         | Bounds      |
    |-------|------------------------------------------|-------|---------------|-------------|
    | 0     | seam-tracking sensor x_s (eq 23)         | m     | l_s = 0.1 m   | [0, 1]      |
    | 1     | rear compensating sensor                 | m     | 0.4 m         | [0, 1]      |
    | 2     | front proximity sensor                   | m     | 0.5 m         | [0, 1]      |
    | 3     | heading relative to the first seam       | rad   | pi/2          | [-2, 2]     |
    | 4     | right wheel speed                        | rad/s | 1 rad/s       | [-20, 20]   |
    | 5     | left wheel speed                         | rad/s | 1 rad/s       | [-20, 20]   |
    | 6     | slider position x_ts                     | m     | l_ts = 0.3 m  | [-0.5, 1.5] |
    | 7     | slider speed                             | m/s   | 0.01 m/s      | [-20, 20]   |
    | 8     | weld speed from measured signals (eq 20) | m/s   | v_ref         | [-20, 20]   |
    | 9     | reference weld speed                     | m/s   | 0.01 m/s      | [0, 5]      |

    ## Rewards

    Per control step, identical for every policy:
    ``r = progress - 0.5 min((v_weld - v_ref)² / v_ref², 4) - 0.5 min(e_seam² / (1 mm)², 4)
    - 0.05 |a|²/3 - [failure] (50 + 0.5 × remaining steps)``, where ``progress`` is the seam
    length welded this step divided by ``v_ref · control_dt`` (1 at the reference speed,
    clipped to [-1, 1], so welding faster earns nothing), and the speed and seam terms are
    mean squares over the step's physics substeps while welding (weld-speed errors within
    2 mm of a corner point are not scored: the seam's tangent is undefined there). A failure
    also pays the weld-speed penalty of standing still (0.5 per step) for the rest of
    ``max_episode_steps``, so ending an episode early never beats standing still.

    ## Episode End

    * ``terminated`` with success: the tip reaches the end of the seam section.
    * ``terminated`` with failure (``info["termination_reason"]``): ``seam_lost`` (seam
      error beyond ``seam_lost_bound`` = 15 mm while welding), ``sensor_saturated`` (the seam
      sensor reads its range l_s), ``slider_limit`` (x_ts outside [0, l_ts]),
      ``wall_contact`` (slider head at the wall, or the body circle of radius 0.15 m touches
      one), ``left_cell``, ``numerical_blowup`` (``info["numerical_blowup"] = True``; the
      observation is the last finite one).
    * ``truncated``: the time limit (``max_episode_steps``).

    ## Info

    Every step: ``seam_error_mm``, ``weld_speed_mm_s`` (true, from geometry), ``tip_position``
    (tuple (x, y), m), ``phase`` (0 approach, 1 first seam, 2 second seam, 3 done), ``progress_m``. At the
    end: ``episode_metrics`` (completed, seam_rms_mm, seam_max_mm, speed_rmse_mm_s,
    speed_max_err_mm_s, duration_s, energy_j, constraint_violation_m_s, episode_return, steps,
    termination_reason) and ``termination_reason``.

    ## Arguments

    ``gymnasium.make(id, render_mode=None, **config)`` with, all optional:

    * ``control_dt`` (s, default 0.1; a whole multiple of ``physics_dt``), ``physics_dt``
      (s, default 0.01, the paper's), ``max_episode_steps``;
    * ``action_mode``: ``"torque"`` or ``"computed_torque"``; ``tau_wheel_max``,
      ``tau_slider_max``, ``u_p_max``; ``v_ref`` (m/s, default 0.0075); ``seam_lost_bound`` (m);
    * ``noise``: scale of the typical sensor noise (0 off, 1 typical), or a dict of std devs
      per channel (``x_s``, ``rear``, ``prox`` in m, ``heading`` in rad, ``wheel_speed`` in
      rad/s, ``slider_position`` in m, ``slider_speed`` in m/s);
    * ``mismatch``: relative spread (≤ 0.5) of the plant's masses, inertias and frictions
      around the nominal model the analytic controllers use, drawn per episode;
    * ``wheel_friction`` (N m s/rad), ``slider_friction`` (N s/m): viscous disturbances;
    * ``init_spread``: scale of the wide initial-state spread (adds ±5 mm position, ±3°
      heading, ±5 mm slider, ±0.05 rad/s wheel speeds per unit);
    * ``params``: dict overriding nominal Table 1 parameters (see ``latticeweld.RobotParams``).

    Invalid values raise ``ValueError`` naming the argument and its valid range.

    ## Version History

    * v0: initial release.
"""


class CornerTurnEnv(LatticeWeldEnv):
    __doc__ = (
        """
    ## Description

    The two-wheeled lattice-welding robot of Jeon, Kim & Park (2002) welds a full 90° inside
    corner. It starts at rest at the turning point, 255 mm from both walls of the cell's
    North-West corner, heading along the first (West) wall with the torch tip on its seam.
    The task is to turn in place so that the tip sweeps the first seam, the corner, and the
    second (North) seam — 2 × 255 mm of seam, about 68 s at the reference weld speed of
    7.5 mm/s — keeping the tip on the seam and the weld speed at the reference.
"""
        + _DOC_COMMON.replace(
            "## Episode End",
            """## Starting State

    Nominal: P0 at (255 mm, 255 mm from the North wall), heading 90°, x_ts = 175 mm, at rest.
    Always a small uniform seeded spread: ±1 mm on each P0 coordinate, ±0.5° heading,
    ±1 mm slider, ±0.01 rad/s wheel speeds; ``init_spread`` widens it.

    ## Episode End""",
        )
        + """
    Registered as ``LatticeWeld/CornerTurn-v0`` with ``max_episode_steps=1200`` (120 s).
"""
    )
    _task = "corner_turn"


class StraightSeamEnv(LatticeWeldEnv):
    __doc__ = (
        """
    ## Description

    The robot acquires the start point and welds a straight seam along a wall, from the
    conditions of the paper's Fig. 5: mass centre at (257 mm, 0), heading 80°, slider at
    175 mm, at rest, the wall at X = 0. The arc starts when the tip passes Y = 80 mm and the
    section ends at Y = 380 mm (300 mm of seam, 40 s at 7.5 mm/s).
"""
        + _DOC_COMMON.replace(
            "## Episode End",
            """## Starting State

    Nominal as above; always a small uniform seeded spread of ±1 mm on each coordinate, ±0.5°
    heading, ±1 mm slider, ±0.01 rad/s wheel speeds; ``init_spread`` widens it.

    ## Episode End""",
        )
        + """
    The seam-lost bound applies only while welding (after Y = 80 mm).
    Registered as ``LatticeWeld/StraightSeam-v0`` with ``max_episode_steps=800`` (80 s).
"""
    )
    _task = "straight_seam"

"""Types of the closed string sets, the step info and the episode metrics, for type checkers
(mypy, pyright) and for readers. The values themselves come from the core's tables
(:mod:`latticeweld.spec`); ``tests/test_spec.py`` checks that these types list the same names.
"""

from __future__ import annotations

import sys
from typing import Literal, TypedDict

import numpy as np
import numpy.typing as npt

if sys.version_info >= (3, 11):
    from typing import Unpack
else:  # the package supports CPython 3.10 (abi3-py310)
    from typing_extensions import Unpack

__all__ = [
    "Unpack",
    "TaskName",
    "SectionMetrics",
    "Variant",
    "AutoresetModeName",
    "PaperScenario",
    "TurnDerivative",
    "BenchActions",
    "ActionMode",
    "Residual",
    "Sampling",
    "TerminationReason",
    "StepInfo",
    "EpisodeMetrics",
    "RenderMode",
    "NoiseChannel",
    "EpisodeOptions",
    "EnvOptions",
    "VectorResetOptions",
]

#: Core task names (``CoreEnv(task, ...)``).
TaskName = Literal[
    "corner_turn", "corner_turn_v1", "corner_turn_v2", "corner_turn_v3", "straight_seam", "lattice_cell"
]
Variant = Literal["paper", "tuned", "tuned_band"]
RenderMode = Literal["rgb_array", "human"]
AutoresetModeName = Literal["next_step", "same_step", "disabled"]
PaperScenario = Literal["straight", "turning"]
TurnDerivative = Literal["implicit", "backward_difference"]
BenchActions = Literal["random", "paper"]
ActionMode = Literal["torque", "computed_torque"]
Residual = Literal["none", "paper", "tuned"]
Sampling = Literal["substep", "control_step"]
TerminationReason = Literal[
    "running",
    "success",
    "seam_lost",
    "sensor_saturated",
    "slider_limit",
    "wall_contact",
    "left_cell",
    "numerical_blowup",
    "time_limit",
    "left_turning_point",
    "seam_out_of_tolerance",
    "speed_out_of_band",
]


NoiseChannel = Literal["x_s", "rear", "prox", "heading", "wheel_speed", "slider_position", "slider_speed"]
Range = tuple[float, float]


class EpisodeOptions(TypedDict, total=False):
    """Options that may change between episodes (``reset(options=...)``, ``set_options``):
    each option not fixed at construction, its ``<name>_range`` draw where it has one, and
    ``noise`` per channel. Units and ranges: :data:`latticeweld.spec.OPTIONS`."""

    max_episode_steps: int
    v_ref: float
    v_ref_range: Range
    seam_lost_bound: float
    noise: float | dict[NoiseChannel, float]
    noise_range: Range
    mismatch: float
    mismatch_range: Range
    measurement_delay: int
    measurement_delay_range: Range
    actuator_lag: float
    actuator_lag_range: Range
    encoder_counts: int
    encoder_counts_range: Range
    wheel_friction: float
    slider_friction: float
    magnet_hold: float
    init_spread: float
    init_spread_range: Range
    turn_offset: float
    turn_offset_range: Range
    start_rotation: float
    start_rotation_range: Range
    turn_point_tolerance: float
    cell_width: float
    cell_width_range: Range
    cell_length: float
    cell_length_range: Range


class EnvOptions(EpisodeOptions, total=False):
    """Every option an env takes at construction: the episode options, those fixed at
    construction, and nominal parameter overrides (``params={"m_c": 18.0}``)."""

    control_dt: float
    physics_dt: float
    action_mode: ActionMode
    sampling: Sampling
    tau_wheel_max: float
    tau_slider_max: float
    u_p_max: float
    residual: Residual
    residual_scale: float
    params: dict[str, float]


class VectorResetOptions(EpisodeOptions, total=False):
    """``reset(options=...)`` of a vector env: the episode options and which envs to reset."""

    reset_mask: npt.NDArray[np.bool_] | list[bool]


class StepInfo(TypedDict):
    """Per-step info of a single env (true quantities, not observed)."""

    seam_error_mm: float
    weld_speed_mm_s: float
    tip_position: tuple[float, float]
    phase: int
    progress_m: float
    p0_drift_mm: float
    torque: npt.NDArray[np.float64]
    applied_action: npt.NDArray[np.float32]


class SectionMetrics(TypedDict):
    """One entry of ``section_metrics()``: a straight run or a corner of the seam."""

    section: str
    seam_rms_mm: float
    seam_max_mm: float
    speed_rmse_mm_s: float
    time_s: float
    p0_drift_max_mm: float
    energy_j: float


class EpisodeMetrics(TypedDict):
    """``info["episode_metrics"]`` of a single env."""

    completed: bool
    acceptable_weld: bool
    seam_rms_mm: float
    seam_max_mm: float
    seam_max_settled_mm: float
    speed_rmse_mm_s: float
    speed_max_err_mm_s: float
    speed_max_err_settled_mm_s: float
    duration_s: float
    energy_j: float
    constraint_violation_m_s: float
    p0_drift_max_mm: float
    closure_gap_mm: float
    straight_seam_rms_mm: float
    apex_seam_max_mm: float
    vertex_seam_max_mm: float
    apex_over_bound: float
    v_ref_mm_s: float
    corners_done: int
    episode_return: float
    steps: int
    termination_code: int
    termination_reason: TerminationReason

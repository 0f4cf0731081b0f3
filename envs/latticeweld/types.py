"""Types of the closed string sets, the step info and the episode metrics, for type checkers
(mypy, pyright) and for readers.

Generated from the core's tables by ``python -m latticeweld._typegen``: do not edit; change
the table in the core and regenerate (``tests/test_spec.py`` checks that this file is current).
Units and valid ranges: :data:`latticeweld.spec.OPTIONS`, ``METRICS``, ``STEP_INFO``.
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
    "Variant",
    "RenderMode",
    "AutoresetModeName",
    "PaperScenario",
    "TurnDerivative",
    "BenchActions",
    "ActionMode",
    "Sampling",
    "Residual",
    "TerminationReason",
    "NoiseChannel",
    "Range",
    "EpisodeOptions",
    "EnvOptions",
    "VectorResetOptions",
    "StepInfo",
    "SectionMetrics",
    "EpisodeMetrics",
]

#: Core task names (``CoreEnv(task, ...)``).
TaskName = Literal[
    "corner_turn",
    "corner_turn_v1",
    "corner_turn_v2",
    "corner_turn_v3",
    "straight_seam",
    "lattice_cell",
]
#: Analytic controllers (``AnalyticPolicy(variant, ...)``).
Variant = Literal["paper", "tuned", "tuned_band"]
#: Render modes.
RenderMode = Literal["rgb_array", "human"]
#: Vector envs' autoreset modes, by name.
AutoresetModeName = Literal["next_step", "same_step", "disabled"]
#: The paper's simulations (``paper_simulation``).
PaperScenario = Literal["straight", "turning"]
#: How the turning law's derivative is realised.
TurnDerivative = Literal["implicit", "backward_difference"]
#: Actions of the benchmark rollouts.
BenchActions = Literal["random", "paper"]
#: Values of the ``action_mode`` option.
ActionMode = Literal["torque", "computed_torque"]
#: Values of the ``sampling`` option.
Sampling = Literal["substep", "control_step"]
#: Values of the ``residual`` option.
Residual = Literal["none", "paper", "tuned", "mpc"]
#: Episode outcomes, in the order of their codes.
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
#: Sensor channels of ``noise={channel: std}``.
NoiseChannel = Literal["x_s", "rear", "prox", "heading", "wheel_speed", "slider_position", "slider_speed"]
#: A ``<name>_range`` option: (low, high), drawn per episode.
Range = tuple[float, float]


class EpisodeOptions(TypedDict, total=False):
    """Options that may change between episodes (``reset(options=...)``, ``set_options``):
    each option not fixed at construction, its ``<name>_range`` draw where it has one, and
    ``noise`` per channel."""

    #: steps before truncation (the task's registered limit; each step is action_period long when that is
    #: set); steps, valid whole numbers in [1, 4000000000)
    max_episode_steps: int
    #: reference weld speed (default 0.0075); m/s, valid (0, 0.05]
    v_ref: float
    #: v_ref drawn uniformly per episode in [low, high]
    v_ref_range: Range
    #: seam error beyond which the seam counts as lost (default 0.015; at most l_torch); m, valid (0,
    #: 0.08]
    seam_lost_bound: float
    #: scale of the typical sensor noise (0 off, 1 typical); noise.<channel> sets one std dev; valid [0,
    #: inf]
    noise: float | dict[NoiseChannel, float]
    #: noise drawn uniformly per episode in [low, high]
    noise_range: Range
    #: relative spread of the plant's masses, inertias and frictions around nominal, drawn per episode;
    #: valid [0, 0.5]
    mismatch: float
    #: mismatch drawn uniformly per episode in [low, high]
    mismatch_range: Range
    #: whole control periods between a measurement and the observation that shows it (0 off;
    #: measurement_delay_range draws uniformly between whole ends and rounds); control periods, valid
    #: whole numbers in [0, 11)
    measurement_delay: int
    #: measurement_delay drawn uniformly per episode in [low, high]
    measurement_delay_range: Range
    #: first-order time constant of the wheel and slider actuators on the commanded torques (0 off); s,
    #: valid [0, 1]
    actuator_lag: float
    #: actuator_lag drawn uniformly per episode in [low, high]
    actuator_lag_range: Range
    #: wheel-encoder counts per revolution; the wheel speeds become count differences over the control
    #: period (0 off: ideal encoders); counts/rev, valid [0, 10000000]
    encoder_counts: float
    #: encoder_counts drawn uniformly per episode in [low, high]
    encoder_counts_range: Range
    #: viscous wheel-axle friction of the plant (a disturbance; default 0); N m s/rad, valid [0, 1]
    wheel_friction: float
    #: viscous slider-rack friction of the plant (a disturbance; default 0); N s/m, valid [0, 10000]
    slider_friction: float
    #: holding force of the paper's electric magnet on P0's forward motion while turning (0 off; the
    #: wheels' traction limit is 2 tau_wheel_max / r_w = 8 N); N, valid [0, 100]
    magnet_hold: float
    #: scale of the wide initial-state spread; valid [0, 3]
    init_spread: float
    #: init_spread drawn uniformly per episode in [low, high]
    init_spread_range: Range
    #: turning offset x0 from both walls (corner tasks; feasible range from the body radius and the
    #: slider's reach, see docs/model.md); m, valid (0, 1]
    turn_offset: float
    #: turn_offset drawn uniformly per episode in [low, high]
    turn_offset_range: Range
    #: CornerTurn: start this far into the turn, at rest at the turning point with the tip on the seam (0,
    #: the default: the paper's start); a training aid, drawn per episode with start_rotation_range; rad,
    #: valid [0, 1.5]
    start_rotation: float
    #: start_rotation drawn uniformly per episode in [low, high]
    start_rotation_range: Range
    #: CornerTurn: start rolling forward with both wheels at start_speed x v_ref / r_w, as a cell hands
    #: the turn over at the weld speed (0, the default: at rest, the paper's start); the weld-speed band
    #: then holds from (1 - start_speed) x the start-up window (from the first step at 1 or more); drawn
    #: per episode with start_speed_range; valid [0, 1.5]
    start_speed: float
    #: start_speed drawn uniformly per episode in [low, high]
    start_speed_range: Range
    #: episode end when the true P0 leaves the turning point by more than this (0 off; v1 default 0.02);
    #: m, valid [0, 0.2]
    turn_point_tolerance: float
    #: LatticeCell: inside width, West to East wall (default 1; at least 2 x0 + 0.2 m); m, valid [0.5,
    #: 1.5]
    cell_width: float
    #: cell_width drawn uniformly per episode in [low, high]
    cell_width_range: Range
    #: LatticeCell: inside length, South to North wall (default 1; at least 2 x0 + 0.38 m); m, valid [0.5,
    #: 1.5]
    cell_length: float
    #: cell_length drawn uniformly per episode in [low, high]
    cell_length_range: Range


class EnvOptions(EpisodeOptions, total=False):
    """Every option an env takes at construction: the episode options, those fixed at
    construction, and nominal parameter overrides (``params={"m_c": 18.0}``)."""

    #: control period; a whole multiple of physics_dt (default 0.1); s, valid (0, 1]
    control_dt: float
    #: how often the agent acts: each action is held over this many seconds of control steps, a whole
    #: number of them, and a step reports them as one (0, the default: every control step); a residual's
    #: base still acts every control step; s, valid [0, 1]
    action_period: float
    #: RK4 step (default 0.01, the paper's sampling time); s, valid (0, 0.05]
    physics_dt: float
    #: 'torque' or 'computed_torque' (eq 25); valid one of 'torque', 'computed_torque'
    action_mode: ActionMode
    #: 'substep' (default) or 'control_step': where the seam metrics, the reward's sums and the
    #: episode-end checks are sampled; valid one of 'substep', 'control_step'
    sampling: Sampling
    #: wheel torque limit (default 0.1); N m, valid (0, inf]
    tau_wheel_max: float
    #: slider input limit, in the paper's units where J = 100 kg m^2 (default 400); N m, valid (0, inf]
    tau_slider_max: float
    #: wheel acceleration limit in computed-torque mode (default 8); rad/s^2, valid (0, inf]
    u_p_max: float
    #: analytic controller added to the policy's action: 'none', 'paper', 'tuned' or 'mpc' (the measured
    #: MPC at its default settings; computed-torque actions, CornerTurn tasks); valid one of 'none',
    #: 'paper', 'tuned', 'mpc'
    residual: Residual
    #: action = clip(base + residual_scale * policy action) when residual is set (default 0.1); valid (0,
    #: 2]
    residual_scale: float
    #: nominal parameter overrides (RobotParams fields)
    params: dict[str, float]


class VectorResetOptions(EpisodeOptions, total=False):
    """``reset(options=...)`` of a vector env: the episode options and which envs to reset."""

    #: the envs to reset (all when absent)
    reset_mask: npt.NDArray[np.bool_] | list[bool]


class StepInfo(TypedDict):
    """Per-step info of a single env (true quantities, not observed)."""

    #: true seam error at the end of the step (mm)
    seam_error_mm: float
    #: true weld speed along the seam at the end of the step (mm/s)
    weld_speed_mm_s: float
    #: torch tip (x, y) (m)
    tip_position: tuple[float, float]
    #: 0 approach, 1 first seam, 2 second seam, 3 section done
    phase: int
    #: arc length welded along the seam section (m)
    progress_m: float
    #: distance of the true P0 from the turning point (0 without one) (mm)
    p0_drift_mm: float
    #: applied torques [tau_r, tau_l, tau_s] this step (N m)
    torque: npt.NDArray[np.float64]
    #: the action the plant received, after residual and clipping
    applied_action: npt.NDArray[np.float32]


class SectionMetrics(TypedDict):
    """One entry of ``section_metrics()``: a straight run or a corner of the seam."""

    #: the section's name
    section: str
    #: RMS seam error while welding the section (mm)
    seam_rms_mm: float
    #: largest |seam error| in the section (mm)
    seam_max_mm: float
    #: RMS weld-speed error in the section (mm/s)
    speed_rmse_mm_s: float
    #: time the tip spent welding the section (s)
    time_s: float
    #: largest P0 distance from the turning point (corners) (mm)
    p0_drift_max_mm: float
    #: actuator energy while the tip was in the section (J)
    energy_j: float


class EpisodeMetrics(TypedDict):
    """``info["episode_metrics"]`` of a single env."""

    #: the tip reached the end of the seam section
    completed: bool
    #: completed, seam_max_settled_mm within 1.5 mm and speed_max_err_settled_mm_s within 10% of v_ref
    #: (the default weld tolerances)
    acceptable_weld: bool
    #: RMS seam error while welding (mm)
    seam_rms_mm: float
    #: largest |seam error| while welding (mm)
    seam_max_mm: float
    #: largest |seam error| after the 5 s start-up window from the episode's start (mm)
    seam_max_settled_mm: float
    #: RMS weld-speed error while welding (2 mm corner exclusion) (mm/s)
    speed_rmse_mm_s: float
    #: largest |weld-speed error| while welding (mm/s)
    speed_max_err_mm_s: float
    #: largest |weld-speed error| after the start-up window (5 s from the start and from each corner
    #: handover; 2 mm corner exclusion) (mm/s)
    speed_max_err_settled_mm_s: float
    #: episode length (s)
    duration_s: float
    #: integral of sum |tau_i omega_i| over wheels and slider rotor (J)
    energy_j: float
    #: largest |A(q) q_dot| (constraints (2)-(4)) (m/s)
    constraint_violation_m_s: float
    #: largest distance of the true P0 from the turning point (mm)
    p0_drift_max_mm: float
    #: seam left unwelded at the end (LatticeCell: the gap where the bead should close; 0 when closed)
    #: (mm)
    closure_gap_mm: float
    #: RMS seam error on the straight runs, outside the turning zones (mm)
    straight_seam_rms_mm: float
    #: largest |seam error| in the corners' turning zones (the apex) (mm)
    apex_seam_max_mm: float
    #: largest |seam error| while the tip is within 10 mm of arc of a corner's vertex (the apex alone)
    #: (mm)
    vertex_seam_max_mm: float
    #: vertex_seam_max_mm over the apex lower bound v_ref^2 / (8 a_max) (docs/model.md 8.4)
    apex_over_bound: float
    #: the episode's reference weld speed (mm/s)
    v_ref_mm_s: float
    #: corners whose turning zone the bead front has passed
    corners_done: int
    #: sum of rewards
    episode_return: float
    #: control steps taken
    steps: int
    #: the Outcome code of termination_reason
    termination_code: int
    #: the outcome's name
    termination_reason: TerminationReason

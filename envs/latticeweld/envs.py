"""Gymnasium environments of the lattice-welding robot. The logic is in Rust (``_core``);
spaces, tables and docs come from the core's tables through :mod:`latticeweld.spec`."""

from __future__ import annotations

import importlib.util
import sys
from types import FrameType
from typing import Any, cast, get_args

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import TimeLimit

from . import _core
from ._checks import check_seed, merge_options, replay_options
from ._shell import check_own_task, check_render_mode, render_fps, spaces_of
from .spec import (
    LATEST_BY_KIND,
    OBS_CHANNELS,
    TASK_BY_NAME,
    V_REF_CHANNEL,
    V_WELD_CHANNEL,
    metrics_table,
    obs_table,
    options_table,
    outcomes_table,
)
from .types import (
    EnvOptions,
    EpisodeMetrics,
    EpisodeOptions,
    RenderMode,
    SectionMetrics,
    TaskName,
    Unpack,
)

__all__ = ["LatticeWeldEnv", "CornerTurnEnv", "StraightSeamEnv", "LatticeCellEnv", "check_action"]


def check_action(action: Any) -> np.ndarray:
    """Converts an action to a float32 array of shape (3,), or raises ValueError."""
    if (
        type(action) is np.ndarray
        and action.dtype == np.float32
        and action.shape == (3,)
        and action.flags.c_contiguous
    ):
        return action
    a = np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"invalid action: expected 3 real numbers, got {action!r} (dtype {a.dtype})")
    if a.shape != (3,):
        raise ValueError(f"invalid action: expected shape (3,), got {a.shape}")
    return as_float32_actions(a)


def as_float32_actions(a: np.ndarray) -> np.ndarray:
    """A numeric array as C-contiguous float32. Finite values beyond float32's range are
    clipped like any out-of-range value (the core clips to [-1, 1]) instead of being cast to
    inf; NaN and inf pass through, for the core to reject."""
    if a.dtype == np.float32:
        # Already float32: nothing to clip before the cast (the core clips), no copy.
        return np.ascontiguousarray(a)
    a64 = a.astype(np.float64)
    a64 = np.where(np.isfinite(a64), np.clip(a64, -2.0, 2.0), a64)
    return np.ascontiguousarray(a64, dtype=np.float32)


#: ``rgb_array`` is drawn with numpy (the base install); ``human`` opens a pygame window and is
#: offered where pygame is installed (the ``render`` extra), so Gymnasium's checker passes on
#: a plain install.
HUMAN_RENDERING = importlib.util.find_spec("pygame") is not None
RENDER_MODES = [m for m in get_args(RenderMode) if HUMAN_RENDERING or m != "human"]


class LatticeWeldEnv(gym.Env[np.ndarray, np.ndarray]):
    """Common shell of the lattice-welding envs; see :class:`CornerTurnEnv`."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 10}
    _task = LATEST_BY_KIND["corner_turn"].name

    def __init__(
        self,
        render_mode: RenderMode | None = None,
        task: TaskName | None = None,
        **config: Unpack[EnvOptions],
    ):
        if render_mode == "human" and not HUMAN_RENDERING:
            raise ImportError(
                "render_mode='human' opens a window with pygame; install it with "
                "`pip install latticeweld[render]` (render_mode='rgb_array' needs nothing extra)"
            )
        check_render_mode(render_mode, self.metadata["render_modes"])
        if task is not None:
            check_own_task(type(self), task, "env_class")
            self._task = task
        self._config = dict(config)
        self._core = _core.CoreEnv(cast(TaskName, self._task), **config)
        spec = self._core.env_spec
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": render_fps(spec)}
        self.observation_space, self.action_space = spaces_of(spec)
        self._renderer: Any = None
        self._seeded = False
        # The latest value per option set after construction (replayed by pickles).
        self._option_log: dict[str, Any] = {}
        # Whether the user chose max_episode_steps (then it wins over a TimeLimit's limit).
        self._limit_chosen = "max_episode_steps" in config
        if render_mode is not None:
            self._core.keep_bead = True

    # -- Gymnasium API -----------------------------------------------------------------
    def reset(  # type: ignore[override]  # options typed by name (EpisodeOptions)
        self, *, seed: int | None = None, options: EpisodeOptions | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode. ``options`` changes per-episode options (``EPISODE_OPTIONS`` in
        :mod:`latticeweld.spec`: weld speed, noise, mismatch, start spread, turning offset,
        their ``_range`` draws, …) from this episode on; they stay in effect until changed.
        Options fixed at construction raise ``ValueError`` and change nothing.
        ``max_episode_steps`` chosen here or at construction is applied as given; under a
        Gymnasium ``TimeLimit`` (``gym.make``) it must not exceed the wrapper's limit, which
        otherwise sets it, so that the env ends the episode at that step with its metrics."""
        if seed is not None:
            seed = check_seed(seed)
        if options and "reset_mask" in options:
            raise ValueError(
                "invalid option 'reset_mask': it is a vector-env option (LatticeWeldVectorEnv.reset); "
                "a single env resets as a whole"
            )
        limit = _time_limit_of_caller(self)
        requested = (options or {}).get("max_episode_steps")
        if limit is not None and requested is not None and not isinstance(requested, bool):
            if isinstance(requested, (int, np.integer)) and requested > limit:
                raise ValueError(
                    f"invalid max_episode_steps = {requested!r}: the TimeLimit wrapper around this env "
                    f"truncates at {limit} steps; valid range is [1, {limit}] (pass max_episode_steps "
                    "to gymnasium.make for a longer limit)"
                )
        if options:
            self.set_options(**options)  # first: a refused option changes nothing
        super().reset(seed=seed)
        if limit is not None and not self._limit_chosen and limit != self._core.env_spec.max_episode_steps:
            # A TimeLimit (gym.make's max_episode_steps) sets the env's own limit unless the
            # user chose one: the env then ends the episode at that step, with its metrics.
            self._set_options(max_episode_steps=limit)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        self._seeded = True
        obs, info = self._core.reset(None if seed is None else int(seed) % 2**64)
        if self.render_mode == "human":
            self.render()
        return obs, cast(dict[str, Any], info)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = check_action(action)
        obs, reward, terminated, truncated, info = self._core.step(a)
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:  # type: ignore[override]  # one frame, rgb_array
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
    def set_options(self, **options: Unpack[EpisodeOptions]) -> None:
        """Changes per-episode options from the next reset on (see :meth:`reset`)."""
        self._set_options(**options)
        if "max_episode_steps" in options:
            self._limit_chosen = True

    def _set_options(self, **options: Any) -> None:
        self._core.set_options(**options)
        merge_options(self._option_log, options)

    @property
    def state(self) -> np.ndarray:
        """True plant state [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts] (SI); not observed."""
        return self._core.state

    def episode_metrics(self) -> EpisodeMetrics:
        """Metrics of the current (or just finished) episode, e.g. after Gymnasium's
        ``TimeLimit`` truncated it (which the env itself does not see)."""
        return self._core.episode_metrics()

    @property
    def bead(self) -> np.ndarray:
        """The bead laid so far (recorded with a ``render_mode``): rows (tip x, tip y, seam
        error), m, one per welding substep."""
        return self._core.bead

    @property
    def cell(self) -> tuple[float, float, float, float]:
        """This episode's cell (x_min, x_max, y_min, y_max), m: the walls' roots."""
        return self._core.cell

    @property
    def plant_params(self) -> _core.RobotParams:
        """The plant's parameters this episode (differ from nominal under ``mismatch``)."""
        return self._core.params

    def measured(self, observation: np.ndarray) -> dict[str, float]:
        """An observation decoded into the robot's measurements (SI units, by channel name):
        observation × scale, up to clipping and float32 rounding."""
        scale = self._core.env_spec.obs_scale.copy()
        obs = np.asarray(observation, np.float64)
        if obs.shape != scale.shape:
            raise ValueError(f"invalid observation: expected shape {scale.shape}, got {obs.shape}")
        # The weld speed is scaled by the episode's v_ref, which the v_ref channel shows.
        scale[V_WELD_CHANNEL] = obs[V_REF_CHANNEL] * scale[V_REF_CHANNEL]
        return {ch[0]: float(v) for ch, v in zip(OBS_CHANNELS, obs * scale, strict=False)}

    @property
    def options(self) -> dict[str, Any]:
        """Every option's value (defaults included)."""
        return self._core.env_spec.options()

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_core"] = self._core.snapshot()
        state["_renderer"] = None
        return state

    def __setstate__(self, state):
        snapshot = state.pop("_core")
        self.__dict__.update(state)
        self._core = _core.CoreEnv(cast(TaskName, self._task), **self._config)
        for call in replay_options(self._option_log):
            self._core.set_options(**call)
        self._core.restore(snapshot)


def _time_limit_of_caller(env: gym.Env) -> int | None:
    """The step limit of a Gymnasium ``TimeLimit`` whose ``reset`` is calling ``env.reset``
    (the smallest, if several), found on the call stack: the env itself never sees it.
    ``gymnasium.make`` takes ``max_episode_steps`` for its wrapper and gives the env a spec
    without it, so this lookup is what lets ``make(id, max_episode_steps=N)`` end episodes at
    N with their metrics instead of ignoring N or truncating without them."""
    limit = None
    frame: FrameType | None = sys._getframe(2)
    for _ in range(_WRAPPER_FRAMES):
        if frame is None:
            break
        owner = frame.f_locals.get("self")
        if isinstance(owner, TimeLimit) and owner.unwrapped is env:
            k = owner._max_episode_steps
            limit = k if limit is None else min(limit, k)
        frame = frame.f_back
    return limit


#: Frames searched: gym.make's wrapper stack (checker, order, time limit, their
#: ``super().reset`` calls) is well inside this.
_WRAPPER_FRAMES = 16


def _docstring(description: str, starting_state: str, episode_end: str, versions: str, obs_dim: int) -> str:
    """An env docstring in Gymnasium's section order, with the tables from the core."""
    return f"""
    ## Description
{description}
    ## Action Space

    ``Box(-1, 1, (3,), float32)``. Values outside [-1, 1] are clipped; NaN, inf, a
    non-numeric dtype or a wrong shape raise ``ValueError`` and leave the env unchanged.

    | Index | action_mode="torque" (default)          | action_mode="computed_torque" (eq 25)      |
    |-------|-----------------------------------------|--------------------------------------------|
    | 0     | right wheel torque / tau_wheel_max (N m) | right wheel acceleration / u_p_max (rad/s²) |
    | 1     | left wheel torque / tau_wheel_max (N m)  | left wheel acceleration / u_p_max (rad/s²)  |
    | 2     | slider input / tau_slider_max (N m)      | slider input / tau_slider_max (N m)         |

    Limits: ``tau_wheel_max = 0.1`` N m, ``tau_slider_max = 400`` N m (the paper's slider
    units, where J = 100 kg m²), ``u_p_max = 8`` rad/s². In computed-torque mode the wheel
    torques are computed with the nominal model and the measured wheel speeds, then clipped to
    ``tau_wheel_max``. With ``residual="paper"``, ``"tuned"`` or ``"mpc"`` (the measured MPC;
    computed-torque actions only) the plant receives ``clip(a_base + residual_scale · a)``;
    ``info["applied_action"]`` is what it received.

    ## Observation Space

    ``Box(low, high, ({obs_dim},), float32)``: what the robot measures, divided by a scale and
    clipped into the box.

{obs_table(obs_dim)}

    ## Rewards

    Per control step, identical for every policy; docs/envs.md derives every version.

    * v0: ``progress - 0.5 min((v_weld - v_ref)²/v_ref², 4) - 0.5 min(e²/(1 mm)², 4)
      - 0.05 |a|²/3``, failure ``50 + 0.5 × (steps left − 1)``; weld-speed errors within
      2 mm of a corner are not scored.
    * v1: ``front - 0.5 mean min((Ḟ - v_ref)²/v_ref², 1) - 0.5 mean p(e)`` with ``front``
      the advance of the bead front (the largest progress so far) over ``v_ref · control_dt``,
      clipped to [0, 1], ``Ḟ`` the front's rate per physics substep (standing still, going
      back and re-welding all pay 0.5, the corner included) and ``p(e) = ln(1 + e²/(0.5
      mm)²) / ln(1 + e_lost²/(0.5 mm)²)`` in [0, 1]. Every step scores in [-1, 1]; a failure
      costs 50 + 1 per step left (ending early never beats continuing), a success earns 0.5
      per step left (finishing at v_ref beats welding slowly or racing, but only with a clean
      seam: with a few mm of seam error racing scores as well or better).
    * v2: v1 with a success reward of 50, once: welding at v_ref is the best return for every
      seam error and discount (unit tests on the pure function).
    * v3: v2's form with penalties scaled by the welding tolerance: ``min((Ḟ - v_ref)²/(0.1
      v_ref)², 1)`` (outside the ±10% band a step scores as standing still) and ``min(e²/(1.5
      mm)², 1)``. Slowing or parking never beats welding in the band, leaving the band never
      pays, failing early never beats continuing (unit tests on the pure function).

    ## Starting State
{starting_state}
    ## Episode End

    * ``terminated``: ``info["termination_reason"]`` (and ``info["termination_code"]``) say why;
      ``numerical_blowup`` also sets ``info["numerical_blowup"] = True`` and keeps the last
      finite observation.
    * The checks run after every physics substep (0.01 s). With ``sampling="control_step"``
      they, the seam metrics and the reward's sums run once per control step instead: about
      1.3× faster, the same plant and observations, an episode ends at the same step or
      later (a bound crossed and recrossed within one control period goes unseen). Train
      and report with the default (docs/envs.md, "Sampling").

{outcomes_table()}

{episode_end}
    ## Info

    Every step: ``seam_error_mm``, ``weld_speed_mm_s`` (true, from geometry), ``tip_position``
    (m), ``phase`` (0 approach, 1 first seam, 2 second seam, 3 done), ``progress_m``,
    ``p0_drift_mm``, ``torque`` (applied, N m), ``applied_action``. At the end:
    ``episode_metrics``:

{metrics_table()}

    ## Arguments

    ``gymnasium.make(id, render_mode=None, **options)``; ``params`` is a dict of nominal
    Table 1 overrides (``latticeweld.RobotParams``), ``noise`` a scale or a dict of std devs
    per channel (``x_s``, ``rear``, ``prox``, ``heading``, ``wheel_speed``,
    ``slider_position``, ``slider_speed``). ``<option>_range=(low, high)`` draws the option
    per episode, seeded (domain randomisation). Invalid values raise ``ValueError`` naming
    the option and its valid range. Built directly (``CornerTurnEnv(task=..., **options)``),
    ``task`` picks the version and defaults to the family's latest
    (``latticeweld.spec.LATEST_BY_KIND``); an analytic policy built without an env assumes
    the latest corner too and names the version an observation of another size belongs to.

{options_table()}

    ## Version History
{versions}"""


class CornerTurnEnv(LatticeWeldEnv):
    __doc__ = _docstring(
        description="""
    The two-wheeled lattice-welding robot of Jeon, Kim & Park (2002) welds a full 90° inside
    corner. It starts at rest at the turning point, ``turn_offset`` = x0 = 255 mm from both
    walls of the cell's North-West corner, heading along the first (West) wall with the torch
    tip on its seam. The task is to turn in place so that the tip sweeps the first seam, the
    corner, and the second (North) seam (2 × 255 mm of seam, about 68 s at the reference
    weld speed of 7.5 mm/s), keeping the tip on the seam and the weld speed at the reference.
    v1 and later make turning in place a constraint: the episode ends when the true P0 leaves
    the turning point by more than ``turn_point_tolerance`` (20 mm), and the robot observes its
    own odometric estimate of that displacement (dead-reckoned from its noisy encoders and
    heading) and its clock. v3 makes the acceptable weld the task: after the start-up window
    (5 s, or until the bead has advanced v_ref × 5 s if that is first: it excuses a start,
    never a fast weld) the episode ends when the seam error leaves ±1.5 mm or the weld speed leaves
    v_ref ± 10% (``latticeweld.spec.WELD_TOLERANCES``), so a completed v3 episode is an
    acceptable weld, and the robot observes its job settings, v_ref and the turning offset.
    (v3 observes the supervisor channels of LatticeCell too; in CornerTurn they read 0.)
""",
        starting_state="""
    Nominal: P0 at the turning point (x0, x0 from the North wall), heading 90°,
    x_ts = x0 − l_torch, at rest. Always a small uniform seeded spread: ±1 mm on each P0
    coordinate, ±0.5° heading, ±1 mm slider, ±0.01 rad/s wheel speeds; ``init_spread`` widens it.
    ``start_rotation`` = θ (rad, < 1.5; drawable per episode with ``start_rotation_range``)
    starts the robot θ into its turn instead, at rest at the turning point with the slider
    reaching the seam (x_ts = x0 / max(cos θ, sin θ) − l_torch): a start-state curriculum for
    training; the benchmark and validation start at θ = 0. ``start_speed`` = s (≤ 1.5;
    drawable with ``start_speed_range``) starts it rolling forward instead of at rest, both
    wheels at s × v_ref / r_w more than the spread, as a LatticeCell supervisor hands a turn
    over at the weld speed; the weld-speed band then holds from (1 − s) × the start-up
    window, in time and in length (from the first step at s ≥ 1), as it does after a cell's
    handover into a corner.
""",
        episode_end="""
    * ``terminated`` (v3): ``seam_out_of_tolerance`` or ``speed_out_of_band`` when a welding
      tolerance breaks after the start-up window (the speed band is not applied within 2 mm
      of the vertex, nor for 5 s after the corner handover). The band is narrow against an
      exploration that adds white noise to computed-torque actions (wheel accelerations): the
      noise walks the weld speed out of it soon after the window ends. Measured with
      ``benchmarks/exploration_noise.py`` on nominal episodes, ``dagger_mpc`` welds 100% at a
      standard deviation of 0.002 of the action, 50% at 0.005 and none at 0.018, each episode
      then ending at about 5 s; a PPO actor's default log-std of 0 is a deviation of 1.
    * ``truncated``: the time limit. Registered as ``LatticeWeld/CornerTurn-v0`` to ``-v3``,
      all with ``max_episode_steps=1200`` (120 s).
""",
        versions="""
    * v3: the acceptable weld as episode end and reward (the v3 reward, outcomes
      ``seam_out_of_tolerance`` and ``speed_out_of_band``); observation channel 15, the job's
      turning offset (channels 13 and 14, LatticeCell's supervisor state, read 0). The
      ``start_speed`` option (all versions; 0 by default, which keeps every version's
      results) came later without a version change, and so did the start-up window's bound
      in length (a fault fixed: a policy could weld the whole corner inside the window,
      racing; a start from rest reaches neither bound's end before 5 s, so the analytic and
      shipped policies' episodes are unchanged).
    * v2: the v2 reward (a success earns 50 once instead of 0.5 per step left, which paid for
      racing once the seam error reached a few mm); everything else as v1. The
      ``start_rotation`` option (all versions; 0 by default) is new. The ``sampling``
      option (its default keeps every version's results) came without a version change.
    * v1: ``turn_point_tolerance = 0.02`` m by default (failure ``left_turning_point``, on the
      true P0); observation channels 10–12 (odometric P0 displacement along and across the
      first seam, elapsed time); the v1 reward (the v0 reward's five faults fixed, see
      docs/envs.md); ``residual``, ``turn_offset``, ``magnet_hold`` and ``<option>_range``
      options (v0 accepts them too, all off by default there).
    * v0: initial release (unchanged, so that old results reproduce).
""",
        obs_dim=TASK_BY_NAME["corner_turn_v3"].obs_dim,
    )
    _task = LATEST_BY_KIND["corner_turn"].name


class StraightSeamEnv(LatticeWeldEnv):
    __doc__ = _docstring(
        description="""
    The robot acquires the start point and welds a straight seam along a wall, from the
    conditions of the paper's Fig. 5: mass centre at (257 mm, 0), heading 80°, slider at
    175 mm, at rest, the wall at X = 0. The arc starts when the tip passes Y = 80 mm and the
    section ends at Y = 380 mm (300 mm of seam, 40 s at 7.5 mm/s).
""",
        starting_state="""
    Nominal as above; always a small uniform seeded spread of ±1 mm on each coordinate, ±0.5°
    heading, ±1 mm slider, ±0.01 rad/s wheel speeds; ``init_spread`` widens it.
""",
        episode_end="""
    * ``truncated``: the time limit. The seam-lost bound applies only while welding (after
      Y = 80 mm). Registered as ``LatticeWeld/StraightSeam-v0`` with ``max_episode_steps=800`` (80 s).
""",
        versions="""
    * v0: initial release.
""",
        obs_dim=TASK_BY_NAME["straight_seam"].obs_dim,
    )
    _task = LATEST_BY_KIND["straight_seam"].name


class LatticeCellEnv(LatticeWeldEnv):
    __doc__ = _docstring(
        description="""
    The robot welds a whole rectangular lattice cell (paper §1: the inside corners of a ship's
    egg-box blocks): ``cell_width`` × ``cell_length`` (default 1 m × 1 m, each up to 1.5 m and
    at least 2 x0 + 0.2 m and 2 x0 + 0.38 m), walls on all four sides. It starts as in the
    paper's straight run (Fig. 5) near the South end of the West wall, acquires the seam,
    welds the West wall, turns in place at the North-West corner (P0 at ``turn_offset`` = x0
    from both walls), welds the North wall, and so on clockwise through all four corners,
    until the bead closes where it started: about 4 m of seam and 530 s at 7.5 mm/s in the
    default cell. While the tip is in a corner's turning zone (x0 before to x0 after the
    vertex), the episode ends when the true P0 leaves that corner's turning point by more
    than ``turn_point_tolerance`` (20 mm).

    The observation adds what the robot itself knows from its own Fig. 4 supervisor: the
    number of corners turned and whether it is turning (its proximity trigger starts a turn,
    its heading reaching the next seam ends it). The heading is relative to the current seam
    by that count, and the odometry and clock restart at each trigger, so that a CornerTurn-v1
    corner skill sees at each corner what CornerTurn-v1 showed it.
""",
        starting_state="""
    Fig. 5's start, 100 mm north of the South-West turning point: Pc 2 mm outside the line
    x0 (257 mm for the default x0), heading 80°, slider 175 mm, at rest; the arc starts when
    the tip passes 80 mm further north, which is also where the bead must close. The small
    seeded spread of the other tasks (±1 mm, ±0.5°, ±1 mm slider, ±0.01 rad/s) always;
    ``init_spread`` widens it.
""",
        episode_end="""
    * ``terminated`` with ``success`` when the bead closes (the bead front reaches the start
      of the bead); ``info["section_metrics"]`` then lists every straight run and corner
      (``latticeweld.spec.SECTION_METRICS``) beside ``info["episode_metrics"]``.
    * ``truncated``: the time limit. Registered as ``LatticeWeld/LatticeCell-v0`` with
      ``max_episode_steps=9000`` (900 s: a 1.5 m × 1.5 m cell, 6 m of seam in 800 s, plus the
      approach); raise it for slower welds.
    * ``magnet_hold`` is refused: the magnet model holds P0 all episode, a cell needs it
      switched per corner.
""",
        versions="""
    * v0: initial release (the CornerTurn-v1 reward, constraint and option set).
""",
        obs_dim=TASK_BY_NAME["lattice_cell"].obs_dim,
    )
    _task = LATEST_BY_KIND["lattice_cell"].name

    def section_metrics(self) -> list[SectionMetrics]:
        """Metrics of every straight run and corner of the current (or last) episode."""
        return self._core.section_metrics()

"""Type stubs of the Rust extension ``latticeweld._core`` (checked with ``mypy.stubtest``)."""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "RobotParams",
    "Cell",
    "Robot",
    "CoreEnv",
    "EnvSpec",
    "BatchEnv",
    "AnalyticPolicy",
    "BatchPolicy",
    "MpcPolicy",
    "ObservationPredictor",
    "acceptable_weld",
    "apex_bound_mm",
    "weld_speed_channel",
    "paper_simulation",
    "paper_claims",
    "_params_from_dict",
    "_bench_rust_rollout",
    "_bench_physics_only",
    "_env_size_bytes",
    "_bench_parallel_reference",
    "PAPER_COLUMNS",
    "TASKS",
    "OBS_CHANNELS",
    "METRICS",
    "OUTCOMES",
    "STEP_INFO",
    "VARIANTS",
    "TURN_DERIVATIVES",
    "AUTORESET_MODES",
    "PAPER_SCENARIOS",
    "BENCH_ACTIONS",
    "OPTIONS",
    "NOISE_CHANNELS",
    "SECTION_METRICS",
    "MPC_SETTINGS",
    "WELD_TOLERANCES",
    "BASE_OBS_DIM",
    "MAX_OBS_DIM",
    "ACT_DIM",
    "VERTEX_STEPS_BOUND",
    "__version__",
]

from latticeweld.types import AutoresetModeName as _AutoresetModeName
from latticeweld.types import BenchActions as _BenchActions
from latticeweld.types import EpisodeMetrics as _EpisodeMetrics
from latticeweld.types import PaperScenario as _Scenario
from latticeweld.types import SectionMetrics as _SectionMetrics
from latticeweld.types import StepInfo as _StepInfo
from latticeweld.types import TaskName as _TaskName
from latticeweld.types import TurnDerivative as _TurnDerivative
from latticeweld.types import Variant as _Variant

PAPER_COLUMNS: list[str]
#: Rows of the core's task table (``latticeweld.spec.TaskSpec`` fields).
TASKS: list[dict[str, Any]]
OBS_CHANNELS: list[tuple[str, str, str, str, float, float]]
METRICS: list[tuple[str, str, str, str]]
OUTCOMES: list[tuple[str, str]]
STEP_INFO: list[tuple[str, str, str, str]]
OPTIONS: list[tuple[str, str, str, str, bool, bool]]
NOISE_CHANNELS: list[str]
VARIANTS: list[str]
TURN_DERIVATIVES: list[str]
AUTORESET_MODES: list[str]
PAPER_SCENARIOS: list[str]
BENCH_ACTIONS: list[str]
SECTION_METRICS: list[tuple[str, str, str]]
#: (name, default, valid range, meaning) of every MPC setting.
MPC_SETTINGS: list[tuple[str, float, str, str]]
#: (name, default, unit, meaning) of every acceptable-weld tolerance.
WELD_TOLERANCES: list[tuple[str, float, str, str]]
BASE_OBS_DIM: int
MAX_OBS_DIM: int
ACT_DIM: int
#: The bound (control steps) the observation predictor's vertex-steps feature is clipped to.
VERTEX_STEPS_BOUND: float
__version__: str

@final
class RobotParams:
    """Model parameters (Table 1 defaults, SI units). Immutable; ``replace(**kw)`` copies."""

    def __new__(cls, **kwargs: float) -> RobotParams: ...
    def replace(self, **kwargs: float) -> RobotParams: ...
    @staticmethod
    def fields() -> list[tuple[str, str, str]]: ...
    def to_dict(self) -> dict[str, float]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, tuple[dict[str, float]]]: ...
    @property
    def b(self) -> float: ...
    @property
    def a(self) -> float: ...
    @property
    def d(self) -> float: ...
    @property
    def r_w(self) -> float: ...
    @property
    def r_p(self) -> float: ...
    @property
    def l_ts(self) -> float: ...
    @property
    def l_s(self) -> float: ...
    @property
    def m_c(self) -> float: ...
    @property
    def m_w(self) -> float: ...
    @property
    def i_c(self) -> float: ...
    @property
    def i_m(self) -> float: ...
    @property
    def i_w(self) -> float: ...
    @property
    def j_slider(self) -> float: ...
    @property
    def d_slider(self) -> float: ...
    @property
    def l_torch(self) -> float: ...
    @property
    def l_rear(self) -> float: ...
    @property
    def l_prox(self) -> float: ...
    @property
    def r_body(self) -> float: ...
    @property
    def wheel_friction(self) -> float: ...
    @property
    def slider_friction(self) -> float: ...
    @property
    def magnet_hold(self) -> float: ...

def _params_from_dict(d: dict[str, float]) -> RobotParams: ...

@final
class Cell:
    """A rectangular lattice cell [x_min, x_max] x [y_min, y_max], m."""

    def __new__(
        cls, x_min: float = 0.0, x_max: float = 1.0, y_min: float = ..., y_max: float = 0.5
    ) -> Cell: ...
    @property
    def bounds(self) -> tuple[float, float, float, float]: ...

@final
class Robot:
    """The bare plant; state [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts] (SI)."""

    def __new__(
        cls,
        params: RobotParams | None = None,
        state: list[float] | npt.ArrayLike | None = None,
        cell: Cell | None = None,
    ) -> Robot: ...
    def step(self, tau: list[float] | npt.ArrayLike, dt: float = 0.01) -> None: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    @state.setter
    def state(self, value: list[float] | npt.ArrayLike) -> None: ...
    @property
    def params(self) -> RobotParams: ...
    @property
    def cell(self) -> Cell: ...
    def sensors(self) -> dict[str, Any]: ...
    def kinetic_energy(self) -> float: ...
    def constraint_residual(self) -> float: ...
    def computed_torque(self, u_p: list[float] | npt.ArrayLike) -> tuple[float, float]: ...

def paper_simulation(
    scenario: _Scenario,
    variant: _Variant = "paper",
    duration: float | None = None,
    dt: float = 0.01,
    turn_derivative: _TurnDerivative = "implicit",
) -> dict[str, npt.NDArray[np.float64]]: ...
def paper_claims() -> list[tuple[str, str, str, str, float, float]]: ...
def _bench_rust_rollout(
    task: _TaskName,
    num_envs: int,
    num_threads: int,
    steps: int,
    actions: _BenchActions = "random",
    seed: int = 0,
    **kwargs: Any,
) -> float: ...
def _bench_physics_only(
    task: _TaskName, num_envs: int, num_threads: int, steps: int, seed: int = 0
) -> float: ...
def _env_size_bytes(task: _TaskName) -> int: ...
def _bench_parallel_reference(iterations: int, num_threads: int) -> tuple[float, float]: ...

@final
class EnvSpec:
    """What an env shell needs to build its spaces, read from the config."""

    @property
    def obs_low(self) -> npt.NDArray[np.float32]: ...
    @property
    def obs_high(self) -> npt.NDArray[np.float32]: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def obs_scale(self) -> npt.NDArray[np.float64]: ...
    @property
    def control_dt(self) -> float: ...
    @property
    def step_dt(self) -> float: ...
    @property
    def max_episode_steps(self) -> int: ...
    @property
    def task(self) -> str: ...
    @property
    def env_id(self) -> str: ...
    def options(self) -> dict[str, Any]: ...

@final
class CoreEnv:
    """One env instance (the Gymnasium classes wrap it)."""

    def __new__(cls, task: _TaskName, **kwargs: Any) -> CoreEnv: ...
    @property
    def env_spec(self) -> EnvSpec: ...
    def set_options(self, **options: Any) -> None: ...
    def reset(self, seed: int | None = None) -> tuple[npt.NDArray[np.float32], _StepInfo]: ...
    def step(
        self, action: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    def episode_metrics(self) -> _EpisodeMetrics: ...
    def section_metrics(self) -> list[_SectionMetrics]: ...
    @property
    def cell(self) -> tuple[float, float, float, float]: ...
    @property
    def seam_path(self) -> list[tuple[float, float]]: ...
    @property
    def turning_point(self) -> tuple[float, float] | None: ...
    @property
    def params(self) -> RobotParams: ...
    @property
    def keep_bead(self) -> None: ...
    @keep_bead.setter
    def keep_bead(self, value: bool) -> None: ...
    @property
    def bead(self) -> npt.NDArray[np.float64]:
        """One row (tip x, tip y, seam error) per welding substep, m."""
    def snapshot(self) -> bytes:
        """The env's exact state as bytes (for pickling); `restore` takes it back."""
    def restore(self, snapshot: bytes) -> None:
        """Restores a snapshot of an env with the same config; on error nothing changes."""
    def __copy__(self) -> CoreEnv: ...
    def __deepcopy__(self, memo: Any) -> CoreEnv: ...

@final
class BatchEnv:
    """N envs stepped in one call across threads."""

    def __new__(
        cls,
        task: _TaskName,
        num_envs: int,
        num_threads: int | None = None,
        autoreset_mode: _AutoresetModeName = "next_step",
        **kwargs: Any,
    ) -> BatchEnv: ...
    @property
    def env_spec(self) -> EnvSpec: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int: ...
    @num_threads.setter
    def num_threads(self, value: int) -> None: ...
    def set_options(self, mask: list[bool] | None = None, **options: Any) -> None: ...
    def reset(
        self, seeds: list[int] | None = None, mask: list[bool] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, npt.NDArray[Any]]]: ...
    def step(
        self, actions: npt.NDArray[np.float32]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, Any],
        npt.NDArray[np.float32],
        npt.NDArray[np.bool_],
    ]: ...
    def env_state(self, i: int) -> npt.NDArray[np.float64]: ...
    def section_metrics(self, i: int) -> list[_SectionMetrics]: ...
    def env_copy(self, i: int) -> CoreEnv: ...
    def set_keep_bead(self, i: int, on: bool) -> None: ...
    def snapshots(self) -> list[bytes]:
        """Snapshots of every env (for pickling the vector env)."""
    def restore(self, snapshots: list[bytes]) -> None:
        """Restores snapshots of every env; on error nothing changes."""

@final
class AnalyticPolicy:
    """The paper's or the tuned controller on one env's observations."""

    def __new__(cls, variant: _Variant, task: _TaskName, **kwargs: Any) -> AnalyticPolicy: ...
    def reset(self) -> None: ...
    def act(self, obs: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]: ...
    @property
    def phase(self) -> int: ...

@final
class BatchPolicy:
    """Analytic policies for N envs, in Rust across threads."""

    def __new__(
        cls, variant: _Variant, task: _TaskName, num_envs: int, num_threads: int | None = None, **kwargs: Any
    ) -> BatchPolicy: ...
    def predict(
        self, obs: npt.NDArray[np.float32], episode_start: list[bool] | None = None
    ) -> npt.NDArray[np.float32]: ...

@final
class MpcPolicy:
    """The nonlinear MPC for N envs, in Rust across threads: ``variant`` "mpc" acts on
    observations, "mpc_oracle" on the true states of a ``BatchEnv`` or ``CoreEnv``."""

    def __new__(
        cls,
        variant: str,
        task: _TaskName,
        num_envs: int,
        num_threads: int | None = None,
        settings: dict[str, float] | None = None,
        **kwargs: Any,
    ) -> MpcPolicy: ...
    @property
    def num_envs(self) -> int: ...
    def settings(self) -> dict[str, float]: ...
    def predict(
        self,
        obs: npt.NDArray[np.float32],
        episode_start: list[bool] | None = None,
        active: list[bool] | None = None,
    ) -> npt.NDArray[np.float32]: ...
    def predict_true(
        self, env: BatchEnv | CoreEnv, episode_start: list[bool] | None = None
    ) -> npt.NDArray[np.float32]: ...
    def record_applied(self, actions: npt.NDArray[np.float32]) -> None: ...
    def stats(self) -> dict[str, npt.NDArray[Any]]: ...

@final
class ObservationPredictor:
    """The MPC's observer for N envs as observations predicted to now: the wheel speeds
    filtered against the nominal model, the measurement delay predicted over (a Smith
    predictor), the weld-speed channel recomputed; for CornerTurn tasks in computed-torque
    action mode. ``rate_gain``: the filter's gain per control step (default: the MPC's);
    ``estimated_pose``: the pose sensors' channels from the observer's EKF pose;
    ``vertex_steps``: one more column, the control steps at v_ref the estimated tip is short of
    the corner's vertex along the seam (negative past it, clipped to ±``VERTEX_STEPS_BOUND``)."""

    def __new__(
        cls,
        task: _TaskName,
        num_envs: int,
        rate_gain: float | None = None,
        estimated_pose: bool = False,
        vertex_steps: bool = False,
        **kwargs: Any,
    ) -> ObservationPredictor: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def out_dim(self) -> int: ...
    def predict(
        self, obs: npt.NDArray[np.float32], episode_start: list[bool] | None = None
    ) -> npt.NDArray[np.float32]: ...
    def restart(self, obs: npt.NDArray[np.float32], rows: list[bool]) -> npt.NDArray[np.float32]: ...
    def record(self, actions: npt.NDArray[np.float32]) -> None: ...
    def reset(self) -> None: ...

def acceptable_weld(
    completed: bool,
    seam_max_settled_mm: float,
    speed_max_err_settled_mm_s: float,
    v_ref: float,
    seam_mm: float | None = None,
    speed_band: float | None = None,
) -> bool: ...
def apex_bound_mm(task: _TaskName, **kwargs: Any) -> float: ...
def weld_speed_channel(
    task: _TaskName, obs: npt.NDArray[np.float32], **kwargs: Any
) -> npt.NDArray[np.float32]: ...

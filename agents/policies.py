"""Every predictor the agents evaluate: the analytic controllers and the MPC (from the
package), learned SB3 models with their frozen observation statistics, the hybrid cell
policies, and ``load_policy``, which builds any of them by name or run directory."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal, NamedTuple, cast

import numpy as np

from agents.common import (
    AGENTS,
    DEFAULT_ENV,
    IMITATED,
    IMITATION_ENV,
    imitated_dir,
    pretrained_dir,
    run_files,
    split_env_kwargs,
)

#: Rows per forward pass of a learned policy's deterministic inference (see LearnedPolicy.predict).
INFERENCE_CHUNK = 64

#: The env a hybrid's corner skill was trained on.
CORNER_SKILL_ENV = DEFAULT_ENV

#: The analytic policies (no training): the paper's controllers, the tuned controller, its
#: band-holding variant, the MPC on measurements and the MPC on the true state (an upper
#: reference, labelled as such in every table).
ANALYTIC = ("paper", "tuned", "tuned_band", "mpc", "mpc_oracle")
#: Policies that read the true state: never a fair competitor.
ORACLES = ("mpc_oracle",)
#: The analytic controllers a learned policy can correct (its ``residual``): the action is
#: clip(base + residual_scale × learned), as the env's ``residual`` option composes it, but
#: the base runs in the policy, so that the policy's observer is told the applied action.
RESIDUAL_BASES = ("paper", "tuned", "tuned_band")
#: ``residual_scale``'s valid range: the env option's (0, 2].
MAX_RESIDUAL_SCALE = 2.0


def check_residual(residual: str | None, residual_scale: float) -> None:
    """Refuses a residual base that is not an analytic controller, or a scale outside (0, 2]."""
    if residual is not None and residual not in RESIDUAL_BASES:
        raise ValueError(
            f"invalid residual = {residual!r}: valid values are None or one of {list(RESIDUAL_BASES)}"
        )
    scale_ok = isinstance(residual_scale, (int, float)) and not isinstance(residual_scale, bool)
    if not (scale_ok and 0.0 < residual_scale <= MAX_RESIDUAL_SCALE):
        raise ValueError(
            f"invalid residual_scale = {residual_scale!r}: valid range is (0, {MAX_RESIDUAL_SCALE:g}]"
        )


def compose_residual(base: np.ndarray, learned: np.ndarray, scale: float) -> np.ndarray:
    """The applied action of a residual policy: clip(base + scale × learned, -1, 1), the
    learned action clipped to [-1, 1] first, as the env's actuation composes a residual."""
    a = np.clip(np.asarray(learned, np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base, np.float64) + scale * a, -1.0, 1.0).astype(np.float32)


def with_base_action(space: Any) -> Any:
    """A residual policy's input space: its other inputs, then the base's action in [-1, 1]^3
    (residual policy learning feeds the base's action to the residual, Silver et al. 2018:
    the base's internal state, its phase and integrators, is not in the observation)."""
    import gymnasium as gym

    low = np.concatenate([space.low, -np.ones(3, np.float32)])
    high = np.concatenate([space.high, np.ones(3, np.float32)])
    return gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


def residual_target(base: np.ndarray, expert: np.ndarray, scale: float) -> np.ndarray:
    """The learned action that makes a residual policy apply `expert` on top of `base`:
    (expert - base) / scale, clipped to the action box (exact wherever it is inside it)."""
    gap = (np.asarray(expert, np.float64) - np.asarray(base, np.float64)) / scale
    return np.clip(gap, -1.0, 1.0).astype(np.float32)


def parse_mpc(name: str) -> tuple[bool, dict[str, float]] | None:
    """(oracle, settings) of an MPC policy name ("mpc", "mpc_oracle", "mpc:w_speed=1,..."), else None."""
    base, _, args = name.partition(":")
    if base not in ("mpc", "mpc_oracle"):
        return None
    settings: dict[str, float] = {}
    for item in filter(None, args.split(",")):
        key, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"invalid MPC setting {item!r} in {name!r}: expected name=value")
        try:
            settings[key] = float(value)
        except ValueError:
            raise ValueError(f"invalid MPC setting {item!r} in {name!r}: {value!r} is not a number") from None
    return base == "mpc_oracle", settings


@contextmanager
def one_torch_thread() -> Iterator[None]:
    """Learned inference on one torch thread while the env's pool steps on the cores: torch's
    own threads only contend with it (on this machine's 2 busy cores a 100-env batch of
    dagger_mpc takes 2.4x as long on two threads: ``benchmarks/inference_threads.py``). The
    actions are the same bit for bit. Restores the thread count after; a no-op without torch."""
    import sys

    torch = sys.modules.get("torch")
    if torch is None:
        yield
        return
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def load_policy(name: str, env_id: str = DEFAULT_ENV, venv=None):
    import latticeweld as lw

    target = venv if venv is not None else env_id
    if name in ("paper", "tuned", "tuned_band"):
        return lw.AnalyticPolicy(cast(Literal["paper", "tuned", "tuned_band"], name), target)
    mpc = parse_mpc(name)
    if mpc is not None:
        return lw.MpcPolicy(target, oracle=mpc[0], settings=mpc[1])
    if name in HYBRIDS:
        return HybridCellPolicy(load_policy(HYBRIDS[name], CORNER_SKILL_ENV))
    if name.startswith(HYBRID_PREFIX):  # any corner skill: an agent, an MPC or a run directory
        return HybridCellPolicy(load_policy(name[len(HYBRID_PREFIX) :], CORNER_SKILL_ENV))
    if name in IMITATED:
        path = imitated_dir(name)
    else:
        path = pretrained_dir(name, env_id) if name in AGENTS else Path(name)
    if (path / "rllib_checkpoint.json").exists():  # a checkpoint of agents.rllib_ppo
        return RLlibPolicy.load(path)
    if not run_files(path)[0].exists():
        if name in AGENTS:
            hint = f"train one with `python -m agents.train --agent {name} --export`"
        else:
            valid = [*ANALYTIC, *AGENTS, *IMITATED, *HYBRIDS, "mpc:<setting>=<value>,...", "hybrid:<skill>"]
            hint = f"valid policies are {valid}, or the directory of a training run"
        raise FileNotFoundError(f"no trained model at {path}: {hint}")
    return LearnedPolicy(path)


def policy_env(predictor: Any, env_id: str) -> str:
    """The env a policy is evaluated on: `env_id`, unless the policy was trained on a task
    with another observation (a CornerTurn-v3 policy on a v2 benchmark); then its own. The
    seeded episodes (plant, start, disturbances) are the same on every CornerTurn version."""
    import latticeweld as lw

    own = getattr(predictor, "env_id", None)
    by_id = lw.spec.TASK_BY_ID
    if own in by_id and env_id in by_id and by_id[own].obs_dim != by_id[env_id].obs_dim:
        return own
    return env_id


def algo_class(algo: str):
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


#: The options of agents.rllib_ppo's training envs (so of its checkpoints' evaluation envs).
RLLIB_ENV_OPTIONS: dict[str, Any] = {"action_mode": "computed_torque"}


class RLlibPolicy:
    """An RLlib RLModule with SB3's ``predict``: deterministic actions are the Gaussian's
    mean, clipped to the action box. ``env_kwargs`` are the training env's options."""

    def __init__(self, module, obs_stats: tuple[np.ndarray, np.ndarray] | None = None):
        self.module = module
        self.env_kwargs = dict(RLLIB_ENV_OPTIONS)
        self.obs_stats = obs_stats

    @classmethod
    def load(cls, path: Path) -> RLlibPolicy:
        """The policy of a checkpoint `train` saved, with its observation statistics."""
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(path).resolve()
        module = RLModule.from_checkpoint(path / "learner_group" / "learner" / "rl_module" / "default_policy")
        stats = path / "obs_stats.npz"
        if not stats.exists():
            return cls(module)
        with np.load(stats) as s:
            return cls(module, (s["mean"], s["var"]))

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        import torch

        obs = np.asarray(observation, np.float32)
        x = obs.reshape(-1, obs.shape[-1])
        if self.obs_stats is not None:  # the training envs' normaliser, frozen
            mean, var = self.obs_stats
            x = ((x - mean) / np.sqrt(var + 1e-8)).astype(np.float32)
        batch = torch.from_numpy(np.ascontiguousarray(x))
        with torch.no_grad():
            out = self.module.forward_inference({"obs": batch})
        inputs = out["action_dist_inputs"].numpy()
        mean = inputs[:, : inputs.shape[1] // 2]
        if not deterministic:
            std = np.exp(inputs[:, inputs.shape[1] // 2 :])
            mean = mean + std * np.random.default_rng().standard_normal(mean.shape)
        actions = np.clip(mean, -1.0, 1.0).astype(np.float32)
        return actions.reshape(*obs.shape[:-1], 3), None


class History:
    """A policy's input with memory: each env's observation, then its ``depth`` previous
    observations and, with ``actions``, the ``depth`` actions it applied last (newest first).
    Both are what a robot has: its own measurements and its own commands. An episode's start
    fills the past with its first observation and zero actions."""

    def __init__(self, depth: int, actions: bool = True):
        if depth < 0:
            raise ValueError(f"history must be >= 0, got {depth}")
        self.depth, self.actions = depth, actions
        self._obs: np.ndarray | None = None  # (depth, n, obs_dim)
        self._act: np.ndarray | None = None  # (depth, n, act_dim)

    def features(self, obs: np.ndarray, episode_start: np.ndarray | None, act_dim: int = 3) -> np.ndarray:
        if self.depth == 0:
            return obs
        n = len(obs)
        if self._obs is None or self._act is None or self._obs.shape[1:] != obs.shape:
            self._obs = np.repeat(obs[None], self.depth, axis=0)
            self._act = np.zeros((self.depth, n, act_dim), np.float32)
        elif episode_start is None:
            raise ValueError("a policy with history needs episode_start at every step")
        else:
            rows = np.asarray(episode_start, bool)
            self._obs[:, rows] = obs[rows]
            self._act[:, rows] = 0.0
        past = [*self._obs, *self._act] if self.actions else [*self._obs]
        return np.concatenate([obs, *past], axis=1).astype(np.float32)

    @property
    def started(self) -> bool:
        """Whether the history holds a batch (the first ``features`` call starts one)."""
        return self._obs is not None

    def push(self, obs: np.ndarray, action: np.ndarray) -> None:
        """Records the observation acted on and the action applied to it."""
        if self.depth == 0 or self._obs is None or self._act is None:
            return
        self._obs = np.concatenate([obs[None], self._obs[:-1]])
        self._act = np.concatenate([np.asarray(action, np.float32)[None], self._act[:-1]])

    def reset(self) -> None:
        self._obs = self._act = None


class ObserverSettings(NamedTuple):
    """How a policy reads its observations through an :class:`ObservationPredictor`: the
    wheel-speed filter's gain, the pose channels from the EKF (``estimated_pose``) and the
    vertex-steps feature; a run's meta records them under these names."""

    gain: float
    estimated_pose: bool = False
    vertex_steps: bool = False

    def predictor(self, env: Any = IMITATION_ENV) -> ObservationPredictor:
        return ObservationPredictor(self.gain, env, self.estimated_pose, self.vertex_steps)


class ObservationPredictor:
    """The MPC's observer (docs/model.md §10) for a learned policy, through the core's
    :class:`latticeweld._core.ObservationPredictor`: each wheel's speed is predicted from the
    wheel acceleration the policy commanded (its computed-torque action times ``u_p_max``,
    exact on the nominal plant under eq 25), through the configured actuator lag, and
    corrected towards the encoder's reading by ``gain`` per control step; on a robot with a
    measurement delay, the change the nominal model predicts over the delay (from the EKF
    pose on the job's map and the commands since) is added to every measured channel, as a
    Smith predictor does. The weld-speed channel is recomputed from the result (eq 20); an
    episode's first observation is taken as it is (no command acted on it yet). With
    ``estimated_pose``, the pose sensors' channels (seam, proximity, rear, heading) are read
    from the EKF's pose estimate, as the MPC plans from it, instead of the measurement. With
    ``vertex_steps``, one feature follows the channels: the control steps at the episode's
    v_ref the EKF's torch tip is short of the corner's vertex along the seam (negative past
    it, clipped to ±``latticeweld._core.VERTEX_STEPS_BOUND``), the timing of the apex's slider reversal made
    explicit. What it needs is what a robot has: its encoders, its sensors, its job's map and
    its own commands.

    :meth:`configure` reads the config of the env acted on (a latticeweld env or vector env
    in computed-torque action mode, or an env id: its defaults): its period, limits, delay
    and lag, as the MPC does."""

    def __init__(
        self,
        gain: float,
        env: Any = IMITATION_ENV,
        estimated_pose: bool = False,
        vertex_steps: bool = False,
    ):
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"invalid wheel_speed_filter = {gain!r}: valid values are in (0, 1]")
        self.gain = float(gain)
        self.estimated_pose = bool(estimated_pose)
        self.vertex_steps = bool(vertex_steps)
        self._core: Any = None
        self.configure(env)

    @property
    def settings(self) -> ObserverSettings:
        return ObserverSettings(self.gain, self.estimated_pose, self.vertex_steps)

    def space(self, observation_space: Any) -> Any:
        """The box of :meth:`features`: `observation_space`, then the features' bounds."""
        import gymnasium as gym

        if not self.vertex_steps:
            return observation_space
        from latticeweld._core import VERTEX_STEPS_BOUND

        bound = np.float32(VERTEX_STEPS_BOUND)
        low = np.append(observation_space.low, -bound).astype(np.float32)
        high = np.append(observation_space.high, bound).astype(np.float32)
        return gym.spaces.Box(low, high, dtype=np.float32)

    def configure(self, env: Any) -> ObservationPredictor:
        import latticeweld as lw

        task, config = lw.spec.task_of(env)
        if isinstance(env, str):  # an id has no options: its defaults, in the predictor's action mode
            config = {"action_mode": "computed_torque"}
        self._task, self._config = cast(Any, task.name), dict(config)
        # The core refuses what it cannot predict (another task kind, torque actions) here,
        # not at the first observation; the batch is sized then.
        self._make(1)
        self._core = None
        return self

    def features(self, obs: np.ndarray, episode_start: np.ndarray | None) -> np.ndarray:

        obs = np.ascontiguousarray(obs, np.float32)
        if self._core is None or self._core.num_envs != len(obs):
            self._core = self._make(len(obs))
            episode_start = None
        starts = None if episode_start is None else [bool(s) for s in np.asarray(episode_start).reshape(-1)]
        return cast(np.ndarray, self._core.predict(obs, starts))

    def restart(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """The first observations of the new episodes of the envs flagged in `rows`, each
        read as :meth:`features` reads an episode's first (its predictor starts afresh); the
        other envs are untouched and their rows returned as given. For a vector env that resets
        an env inside its step: the old episode's last observation goes through
        :meth:`features`, the new one's first through this."""
        obs = np.ascontiguousarray(obs, np.float32)
        if self._core is None or self._core.num_envs != len(obs):
            raise ValueError(
                f"invalid obs of {len(obs)} envs: restart follows features on the same batch of envs"
            )
        return cast(np.ndarray, self._core.restart(obs, [bool(r) for r in np.asarray(rows).reshape(-1)]))

    def _make(self, num_envs: int) -> Any:
        from latticeweld import _core

        return _core.ObservationPredictor(
            self._task,
            num_envs,
            rate_gain=self.gain,
            estimated_pose=self.estimated_pose,
            vertex_steps=self.vertex_steps,
            **self._config,
        )

    def push(self, action: np.ndarray) -> None:
        """Records the actions applied to the last observation."""
        if self._core is not None:
            self._core.record(np.ascontiguousarray(action, np.float32))

    def reset(self) -> None:
        self._core = None


def member_file(params: Path, index: int) -> Path:
    """Member `index` (1, 2, ...) of an ensemble run; member 0 is the run's model file."""
    return params / f"member_{index}.zip"


class Ensemble:
    """SB3 models fitted to the same data, acting as one: the deterministic action is the
    members' mean (each clipped to the action box), which averages out the fit's variance
    between initialisations; a stochastic action is a uniform mixture (each row one member's
    sample). The ``predict`` of an SB3 model, on normalised inputs."""

    def __init__(self, members: list[Any], seed: int = 0):
        if not members:
            raise ValueError("invalid ensemble: it needs at least one member, got 0")
        self.members = list(members)
        self._rng = np.random.default_rng(seed)

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        each = [m.predict(observation, state, episode_start, deterministic)[0] for m in self.members]
        actions = np.stack(each).clip(-1.0, 1.0)
        if deterministic:
            return actions.mean(axis=0).astype(np.float32), None
        rows = actions.reshape(len(self.members), -1, actions.shape[-1])
        pick = self._rng.integers(len(self.members), size=rows.shape[1])
        return rows[pick, np.arange(rows.shape[1])].reshape(actions.shape[1:]).astype(np.float32), None


def deterministic_network(model: Any) -> Any:
    """SB3's deterministic ``predict`` of a PPO (or A2C) or SAC model on a flat Box
    observation, as its network's torch operations alone: the same operations in the same order
    (so the same bits) without predict's per-call checks and distribution objects, which cost
    a small network most of its inference time. A function of a float32 batch, or None for any
    other model (gSDE, another extractor, an ensemble), which then acts through its ``predict``."""
    import torch as th
    from gymnasium import spaces
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from stable_baselines3.sac.policies import SACPolicy

    policy = getattr(model, "policy", None)
    boxes = isinstance(getattr(model, "observation_space", None), spaces.Box) and isinstance(
        getattr(model, "action_space", None), spaces.Box
    )
    if not boxes:
        return None
    if (
        isinstance(policy, ActorCriticPolicy)
        and not policy.use_sde
        and isinstance(policy.action_dist, DiagGaussianDistribution)
        and isinstance(policy.pi_features_extractor, FlattenExtractor)
        and not policy.squash_output
    ):

        def network(x: Any) -> Any:  # ActorCriticPolicy._predict: the Gaussian's mode
            return policy.action_net(policy.mlp_extractor.forward_actor(policy.pi_features_extractor(x)))

    elif (
        isinstance(policy, SACPolicy)
        and not policy.actor.use_sde
        and isinstance(policy.actor.features_extractor, FlattenExtractor)
    ):
        actor = policy.actor

        def network(x: Any) -> Any:  # the squashed Gaussian's mode
            return th.tanh(actor.mu(actor.latent_pi(actor.features_extractor(x))))

    else:
        return None
    low, high = model.action_space.low, model.action_space.high
    policy.set_training_mode(False)

    def act(batch: np.ndarray) -> np.ndarray:
        with th.no_grad():
            action = network(th.as_tensor(batch, device=policy.device).float()).cpu().numpy()
        # BasePolicy.predict's own post-processing, to the bit.
        return policy.unscale_action(action) if policy.squash_output else np.clip(action, low, high)

    return act


class LearnedPolicy:
    """A trained SB3 model plus its VecNormalize statistics, with SB3's ``predict`` signature,
    acting on raw env observations (the statistics are applied here, frozen). A run trained
    with ``history`` (its meta's config) acts on the observation and its :class:`History`;
    one trained with ``wheel_speed_filter`` (a gain, ``estimated_pose`` and ``vertex_steps``) reads its
    observations through an :class:`ObservationPredictor` (:meth:`bind` configures it for the
    env acted on).

    ``model_dir`` is an RL Zoo run directory (``<EnvName>.zip`` and ``<EnvName>/`` with
    meta.json and the statistics); a run whose config has ``ensemble`` K > 1 acts as an
    :class:`Ensemble` of the zip and the K − 1 members ``<EnvName>/member_<i>.zip``.
    ``env_kwargs`` are the options fixed at construction the policy was trained with (action
    mode, residual): an evaluation builds its env with them, on top of the scenario's options.

    A run with ``residual`` (one of :data:`RESIDUAL_BASES`, in its meta's config) corrects
    that analytic controller: the base acts on the raw observation (:meth:`bind` configures
    it for the env), the network reads the base's action after its other inputs
    (:func:`with_base_action`), the policy applies clip(base + ``residual_scale`` × network
    action), and its History and observer are told that applied action.
    """

    def __init__(
        self,
        model_dir: Path | None = None,
        device: str = "cpu",
        *,
        model=None,
        obs_rms=None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        env_kwargs: dict[str, Any] | None = None,
        history: int = 0,
        history_actions: bool = True,
        wheel_speed_filter: float | None = None,
        estimated_pose: bool = False,
        vertex_steps: bool = False,
        residual: str | None = None,
        residual_scale: float = 1.0,
    ):
        self.obs_mean: np.ndarray | None = None
        self.obs_var: np.ndarray | None = None
        self._network_of: tuple[Any, Any] | None = None
        self.clip, self.eps = clip_obs, epsilon
        self.history = History(history, history_actions)
        self.observer = (
            None
            if wheel_speed_filter is None
            else ObservationPredictor(
                wheel_speed_filter, estimated_pose=estimated_pose, vertex_steps=vertex_steps
            )
        )
        if model is not None:
            self.model, self.env_kwargs, self.meta = model, dict(env_kwargs or {}), {}
            self._set_residual(residual, residual_scale, IMITATION_ENV)
            if obs_rms is not None:
                self.obs_mean, self.obs_var = np.asarray(obs_rms.mean), np.asarray(obs_rms.var)
            return
        model_file, params = run_files(Path(model_dir))  # type: ignore[arg-type]
        meta_file = params / "meta.json"
        try:
            meta = json.loads(meta_file.read_text())
            algo = meta["algo"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ValueError(
                f"invalid run {model_dir}: {meta_file} is not a readable run record ({exc})"
            ) from None
        self.meta = meta
        #: The env the policy was trained on (its observation is that task's).
        self.env_id: str | None = meta.get("env_id")
        self.env_kwargs = split_env_kwargs(meta["config"].get("env_kwargs", {}))[0]
        config = meta["config"]
        self.history = History(int(config.get("history", 0)), bool(config.get("history_actions", True)))
        gain = config.get("wheel_speed_filter")
        env_id = self.env_id or DEFAULT_ENV
        estimated = bool(config.get("estimated_pose", False))
        vertex = bool(config.get("vertex_steps", False))
        self.observer = None if gain is None else ObservationPredictor(float(gain), env_id, estimated, vertex)
        try:
            self._set_residual(config.get("residual"), float(config.get("residual_scale", 1.0)), env_id)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"invalid run {model_dir}: {exc}") from None
        size = config.get("ensemble", 1)
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise ValueError(f"invalid run {model_dir}: its ensemble must be an integer >= 1, got {size!r}")
        files = [model_file, *(member_file(params, i) for i in range(1, size))]
        members = []
        for file in files:
            try:
                members.append(algo_class(algo).load(file, device=device))
            except Exception as exc:  # SB3 raises several types for a damaged or missing zip
                raise ValueError(f"invalid model file {file}: cannot be loaded ({exc})") from None
        self.model = members[0] if size == 1 else Ensemble(members)
        self._load_normalization(params, meta)

    def _set_residual(self, residual: str | None, scale: float, env_id: str) -> None:
        import latticeweld as lw

        check_residual(residual, scale)
        self.residual, self.residual_scale = residual, float(scale)
        self.base = (
            None
            if residual is None
            else lw.AnalyticPolicy(
                cast(Literal["paper", "tuned", "tuned_band"], residual), env_id, **self.env_kwargs
            )
        )

    def _load_normalization(self, params: Path, meta: dict[str, Any]) -> None:
        """The observation statistics the policy was trained with: the JSON, else SB3's
        pickle; a run trained with ``norm_obs`` and neither file is refused."""
        norm, pkl = params / "vecnormalize.json", params / "vecnormalize.pkl"
        if norm.exists():
            stats = json.loads(norm.read_text())
            mean, var = stats["mean"], stats["var"]
            self.clip, self.eps = float(stats["clip_obs"]), float(stats["epsilon"])
        elif pkl.exists():
            import pickle

            with pkl.open("rb") as f:
                vec_normalize = pickle.load(f)
            mean, var = vec_normalize.obs_rms.mean, vec_normalize.obs_rms.var
            self.clip, self.eps = float(vec_normalize.clip_obs), float(vec_normalize.epsilon)
        else:
            normalize = meta.get("config", {}).get("normalize") or {}
            if isinstance(normalize, dict) and normalize.get("norm_obs", True) and normalize:
                raise ValueError(
                    f"invalid run {params}: trained with observation normalisation, but neither "
                    "vecnormalize.json nor vecnormalize.pkl is there"
                )
            return
        self.obs_mean, self.obs_var = np.asarray(mean, np.float64), np.asarray(var, np.float64)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_mean is None or self.obs_var is None:
            return obs
        return normalize_observation(obs, self.obs_mean, self.obs_var, self.clip, self.eps)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        obs = np.asarray(observation, np.float32)
        stateful = self.observer is not None or self.history.depth > 0 or self.base is not None
        if stateful and obs.ndim == 1:  # one env's observation: a batch of one
            start = None if episode_start is None else np.asarray(episode_start, bool).reshape(1)
            action, state = self.predict(obs[None], state, start, deterministic)
            return action[0], state
        if stateful and obs.ndim != 2:
            raise ValueError(f"a policy with memory acts on (obs_dim,) or (n, obs_dim), got {obs.shape}")
        base = None if self.base is None else self.base.predict(obs, episode_start=episode_start)[0]
        if self.observer is not None:
            obs = self.observer.features(obs, episode_start)
        if self.history.depth:
            if episode_start is None and self.history.started:
                episode_start = np.zeros(len(obs), bool)
            x = self.history.features(obs, episode_start)
        else:
            x = obs
        if base is not None:  # a residual reads its base's action after its other inputs
            x = np.hstack([x, base])
        if not deterministic or x.ndim != 2:
            action, state = self.model.predict(
                self.normalize(x), state, episode_start, deterministic=deterministic
            )
            action = np.clip(action, -1.0, 1.0).astype(np.float32)
        else:
            action = self.deterministic_action(x)
        if base is not None:
            action = compose_residual(base, action, self.residual_scale)
        self.history.push(obs, action)
        if self.observer is not None:
            self.observer.push(action)
        return action, state

    def deterministic_action(self, x: np.ndarray) -> np.ndarray:
        """The deterministic action for a batch of inputs ``x`` (observations as the policy reads
        them: through its observer and History, if any), without touching its memory."""
        # Fixed-shape chunks, zero-padded: a row's action then depends on that row only, not
        # on how many envs share the batch (torch picks other kernels for other shapes), so a
        # benchmark split into blocks of seeds reproduces the single run bit for bit.
        z = self.normalize(x)
        n = len(z)
        padded = np.zeros((-(-n // INFERENCE_CHUNK) * INFERENCE_CHUNK, z.shape[1]), np.float32)
        padded[:n] = z
        act = self._network()
        chunks = [act(padded[i : i + INFERENCE_CHUNK]) for i in range(0, len(padded), INFERENCE_CHUNK)]
        return np.clip(np.concatenate(chunks)[:n], -1.0, 1.0).astype(np.float32)

    def _network(self) -> Any:
        """The model's deterministic action function: :func:`deterministic_network` where it
        reproduces the model's ``predict`` on a probe batch, else ``predict`` itself. Cached
        per model object."""
        if self._network_of is not None and self._network_of[0] is self.model:
            return self._network_of[1]

        def predict(batch: np.ndarray) -> np.ndarray:
            return self.model.predict(batch, deterministic=True)[0]

        act = deterministic_network(self.model)
        if act is not None:
            dim = self.model.observation_space.shape[0]
            probe = np.random.default_rng(0).normal(0.0, 3.0, (INFERENCE_CHUNK, dim)).astype(np.float32)
            if not np.array_equal(act(probe), predict(probe)):
                act = None
        self._network_of = (self.model, act or predict)
        return self._network_of[1]

    def bind(self, env: Any) -> LearnedPolicy:
        """Configures the observation predictor (if any) for `env`'s period, limits, delay and
        lag, and the residual's base (if any) for its action mode, limits and job settings."""
        if self.observer is not None:
            self.observer.configure(env)
        if self.base is not None:
            self.base = self.base.bind(env)
        return self

    def reset(self) -> None:
        if self.base is not None:
            self.base.reset()
        self.history.reset()
        if self.observer is not None:
            self.observer.reset()


def normalize_observation(
    obs: np.ndarray, mean: np.ndarray, var: np.ndarray, clip: float, epsilon: float
) -> np.ndarray:
    """VecNormalize's observation transform with frozen statistics: (obs − mean) / √(var + ε),
    clipped to ±clip; the one normaliser of the learned policies and of their training."""
    return np.clip((obs - mean) / np.sqrt(var + epsilon), -clip, clip).astype(np.float32)


def save_vecnormalize_json(vec_normalize, path: Path) -> None:
    """Observation statistics in a small, portable JSON (the pickle is saved alongside)."""
    rms = vec_normalize.obs_rms
    path.write_text(
        json.dumps(
            {
                "mean": rms.mean.tolist(),
                "var": rms.var.tolist(),
                "count": float(rms.count),
                "clip_obs": float(vec_normalize.clip_obs),
                "epsilon": float(vec_normalize.epsilon),
            },
            indent=1,
        )
    )


#: Hybrid LatticeCell policies: name -> the CornerTurn agent (on DEFAULT_ENV) used as the corner skill.
HYBRIDS = {
    "hybrid_ppo": "ppo",
    "hybrid_ppo_dr": "ppo_dr",
    "hybrid_mpc": "mpc",
    "hybrid_dagger": "dagger_mpc",
    "hybrid_dagger_rolling": "dagger_rolling",
}
#: ``hybrid:<skill>`` is the hybrid with any CornerTurn policy load_policy knows as its corner
#: skill (``hybrid:runs/dagger_mpc/ppo/LatticeWeld-CornerTurn-v3_1``).
HYBRID_PREFIX = "hybrid:"
#: Options of a cell env that the MPC corner skill's CornerTurn config takes over: the action's
#: meaning, the timing, the speed, the turning offset and what the robot knows of itself.
MPC_SKILL_OPTIONS = (
    "action_mode",
    "control_dt",
    "physics_dt",
    "tau_wheel_max",
    "tau_slider_max",
    "u_p_max",
    "v_ref",
    "turn_offset",
    "measurement_delay",
    "measurement_delay_range",
    "actuator_lag",
    "actuator_lag_range",
    "encoder_counts",
    "encoder_counts_range",
    "params",
)


class HybridCellPolicy:
    """LatticeCell with a learned corner skill: the analytic supervisor (``straight``, the
    tuned one by default) runs every step, so its own Fig. 4 state stays current, and its
    straight law and slider loop act on the straights; while the robot's supervisor is
    turning (the observation's ``turning`` channel), the CornerTurn policy ``corner`` acts
    on the first channels, which mean at each corner what CornerTurn-v1 and v2 meant (heading to the
    seam being left, odometry and clock since the proximity trigger).

    ``env_kwargs`` are the corner skill's construction options (its action mode): the cell
    env is built with them, and :meth:`bind` configures the analytic part for it.

    The corner skill may be the MPC (``latticeweld.MpcPolicy``), which keeps a plan and an
    estimate per env: it is reset when a turn starts and steps only while the robot turns,
    on a CornerTurn config with the cell's action mode, timing, speed and turning offset.
    A learned skill that reads its observations through the MPC's observer (``dagger_mpc``)
    gets an observer of its own on the same CornerTurn config (v3: the job's turning offset
    is its last channel, and the robot's corner counter and turning flag read 0, as in a
    CornerTurn episode), reset when a turn starts and told the actions applied.
    """

    def __init__(self, corner: Any, straight: str = "tuned", env: Any = None):
        import latticeweld as lw
        from latticeweld.spec import OBS_CHANNELS, TASK_BY_NAME, task_of

        self.corner = corner
        self.straight_variant = straight
        self.env_kwargs = dict(getattr(corner, "env_kwargs", {}))
        self._straight = None if env is None else lw.AnalyticPolicy(straight, env)  # type: ignore[arg-type]
        self._turning = [c[0] for c in OBS_CHANNELS].index("turning")
        self._corner_dim = TASK_BY_NAME["corner_turn_v2"].obs_dim
        self._mpc = None
        self._observer: ObservationPredictor | None = None
        self._skill_tail = np.zeros(0, np.float32)
        self._was_turning: np.ndarray | None = None
        observer = getattr(corner, "observer", None)
        if observer is not None and corner.history.depth:
            raise ValueError("invalid corner skill: one with a History cannot act in the cell")
        base = getattr(corner, "residual", None)
        if base is not None:
            raise ValueError(
                f"invalid corner skill: one that corrects the {base!r} controller (residual = "
                f"{base!r}) would need that controller's corner state in the cell; valid skills "
                "act alone (residual None)"
            )
        residual = self.env_kwargs.get("residual", "none")
        if residual not in ("none", None):
            raise ValueError(
                f"invalid corner skill: one trained as a residual (residual = {residual!r}) acts "
                "on top of a controller inside its env, which the cell env does not have; valid "
                "skills act alone (residual 'none')"
            )
        period = self.env_kwargs.get("action_period")
        if period:
            raise ValueError(
                f"invalid corner skill: one trained with action_period = {period!r} "
                "acts once per action period, and the cell's straight law acts at every control step; "
                "valid skills act every control step (action_period 0)"
            )
        if env is not None and (isinstance(corner, lw.MpcPolicy) or observer is not None):
            config = {k: v for k, v in task_of(env)[1].items() if k in MPC_SKILL_OPTIONS}
        if isinstance(corner, lw.MpcPolicy) and env is not None:
            self._mpc = lw.MpcPolicy("LatticeWeld/CornerTurn-v2", settings=corner.settings, **config)
        elif observer is not None and env is not None:
            skill_task = TASK_BY_NAME[cast(Any, task_of(corner.env_id)[0]).name]
            skill_env = lw.CornerTurnEnv(task=cast(Any, skill_task.name), **config)
            # Past the channels the cell shares, what a CornerTurn episode of this config shows:
            # its turning offset, and a corner count and turning flag of 0.
            self._skill_tail = skill_env.reset(seed=0)[0][self._corner_dim : skill_task.obs_dim]
            self._observer = observer.settings.predictor(skill_env)

    def bind(self, env: Any) -> HybridCellPolicy:
        return HybridCellPolicy(self.corner, self.straight_variant, env)

    def reset(self) -> None:
        if self._straight is not None:
            self._straight.reset()

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        if self._straight is None:
            raise RuntimeError("HybridCellPolicy: call bind(env) first, with the LatticeCell env")
        obs = np.asarray(observation, np.float32)
        actions, _ = self._straight.predict(obs, episode_start=episode_start)
        batch = obs.reshape(-1, obs.shape[-1])
        out = np.array(actions, np.float32).reshape(-1, 3)
        turning = batch[:, self._turning] > 0.5
        if self._mpc is not None:
            started = turning & ~self._turned_last_step(turning, episode_start)
            skill = self._mpc.predict_active(batch[:, : self._corner_dim], started, turning)
            out[turning] = skill[turning]
        elif self._observer is not None:
            # Envs not turning restart their observer every step: a turn starts fresh.
            restart = ~(turning & self._turned_last_step(turning, episode_start))
            tail = np.broadcast_to(self._skill_tail, (len(batch), len(self._skill_tail)))
            seen = self._observer.features(np.hstack([batch[:, : self._corner_dim], tail]), restart)
            if turning.any():  # a row's action depends on that row only (deterministic_action)
                out[turning] = self.corner.deterministic_action(seen[turning])
            self._observer.push(out)
        elif turning.any():
            out[turning], _ = self.corner.predict(batch[turning, : self._corner_dim], deterministic=True)
        self._was_turning = turning
        return out.reshape(np.shape(actions)), None

    def _turned_last_step(self, turning: np.ndarray, episode_start: np.ndarray | None) -> np.ndarray:
        """Which envs were turning at the last step of their current episode."""
        was = self._was_turning
        if was is None or was.shape != turning.shape:
            was = np.zeros_like(turning)
        if episode_start is not None:
            was = was & ~np.asarray(episode_start, bool).reshape(-1)
        return was

"""Shared pieces of the agents: configs, learned policies as predictors."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent
CONFIGS = ROOT / "configs"
PRETRAINED = ROOT / "pretrained"
DEFAULT_ENV = "LatticeWeld/CornerTurn-v2"


@dataclass(frozen=True)
class Agent:
    """A trainable agent: its config is agents/configs/<name>.yml; its shipped model is RL
    Zoo's run ``agents/pretrained/<algo>/<EnvName>_<exp_id>``."""

    name: str
    algo: str
    exp_id: int
    summary: str


AGENTS: dict[str, Agent] = {
    a.name: a
    for a in (
        Agent("ppo", "ppo", 1, "PPO, computed-torque actions"),
        Agent("ppo_dr", "ppo", 2, "PPO trained on weld speeds and turning offsets drawn per episode"),
        Agent("residual_ppo", "ppo", 3, "PPO residual on the paper's controller, trained under mismatch"),
        Agent("sac", "sac", 1, "SAC, computed-torque actions"),
    )
}

#: Policies learned by imitation (``agents.imitate``), not from an RL Zoo config; shipped as
#: runs ``agents/pretrained/<algo>/<EnvName>_<exp_id>`` of their own env, CornerTurn-v3.
IMITATION_ENV = "LatticeWeld/CornerTurn-v3"
IMITATED: dict[str, Agent] = {
    "dagger_mpc": Agent(
        "dagger_mpc",
        "ppo",
        1,
        "DAgger from the MPC (true state) onto an observation-only policy, CornerTurn-v3",
    )
}


def imitated_dir(name: str) -> Path:
    a = IMITATED[name]
    return run_dir(PRETRAINED, a.algo, IMITATION_ENV, a.exp_id)


#: Rows per forward pass of a learned policy's deterministic inference (see LearnedPolicy.predict).
INFERENCE_CHUNK = 64

#: This project's own keys of a config (under ``latticeweld:``, which RL Zoo ignores): checkpoint
#: selection, the residual's zero start, and per-episode options of a share of the training envs
#: only (a training aid such as a start-state curriculum; validation and the benchmark never see
#: them).
OWN_KEYS = ("eval_freq", "eval_episodes", "zero_init_actor", "train_only_env_kwargs", "train_only_share")

#: Keys of an RL Zoo config section that are not the algorithm's keyword arguments.
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "env_wrapper", "frame_stack")


def plain_doc(doc: str | None) -> str:
    """A module docstring for --help: reStructuredText's double backticks removed."""
    return (doc or "").replace("``", "")


def env_name(env_id: str) -> str:
    """RL Zoo's file name of an env id (huggingface_sb3.EnvironmentName): "/" becomes "-"."""
    return env_id.replace("/", "-")


def run_dir(folder: Path, algo: str, env_id: str, exp_id: int) -> Path:
    """RL Zoo's run directory: <folder>/<algo>/<EnvName>_<exp_id>."""
    return Path(folder) / algo / f"{env_name(env_id)}_{exp_id}"


def next_run_dir(folder: Path, algo: str, env_id: str) -> Path:
    """The next free run directory, numbered as RL Zoo numbers them."""
    ids = [
        int(p.name.rsplit("_", 1)[1])
        for p in (Path(folder) / algo).glob(f"{env_name(env_id)}_*")
        if p.name.rsplit("_", 1)[1].isdigit()
    ]
    return run_dir(folder, algo, env_id, max(ids, default=0) + 1)


def pretrained_dir(agent: str, env_id: str = DEFAULT_ENV) -> Path:
    a = AGENTS[agent]
    return run_dir(PRETRAINED, a.algo, env_id, a.exp_id)


def run_files(run: Path) -> tuple[Path, Path]:
    """(model file, params directory) of an RL Zoo run directory: <EnvName>.zip and <EnvName>/."""
    name = Path(run).name.rsplit("_", 1)[0]
    return Path(run) / f"{name}.zip", Path(run) / name


def load_config(agent: str, env_id: str = DEFAULT_ENV, path: Path | None = None) -> dict[str, Any]:
    """The RL Zoo config section of `agent` for `env_id` (agents/configs/<agent>.yml), with
    this project's own keys for it (under ``latticeweld:``) merged in."""
    if agent not in AGENTS:
        raise ValueError(f"invalid agent = {agent!r}: valid values are {sorted(AGENTS)}")
    return config_section(path or CONFIGS / f"{agent}.yml", env_id)


def config_section(path: Path, env_id: str) -> dict[str, Any]:
    """The section for `env_id` of an RL Zoo config file, with this project's own keys for
    it (under ``latticeweld:``) merged in."""
    with open(path) as f:
        all_cfg = yaml.safe_load(f) or {}
    if env_id not in all_cfg:
        envs = sorted(k for k in all_cfg if k != "latticeweld")
        raise ValueError(f"no config for {env_id!r} in {path}; available: {envs}")
    return {**all_cfg[env_id], **(all_cfg.get("latticeweld") or {}).get(env_id, {})}


#: Options fixed at construction that set how an env samples its metrics and checks, not
#: what a policy sees or does: training envs are built with them, validation and evaluation
#: never are (they use the default, as the benchmark does).
TRAINING_SETTINGS = ("sampling",)


def split_env_kwargs(env_kwargs: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(interface, distribution) of a training env's options: the options fixed at construction
    (action mode, residual; the policy needs them wherever it runs) and the per-episode ones
    (disturbances, draws; the training distribution, also the validation scenario). The
    `TRAINING_SETTINGS` are in neither."""
    from latticeweld.spec import EPISODE_OPTIONS

    def per_episode(k: str) -> bool:
        return k in EPISODE_OPTIONS or k.startswith("noise")

    kept = {k: v for k, v in env_kwargs.items() if k not in TRAINING_SETTINGS}
    interface = {k: v for k, v in kept.items() if not per_episode(k)}
    return interface, {k: v for k, v in kept.items() if per_episode(k)}


def algo_class(algo: str):
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


class LearnedPolicy:
    """A trained SB3 model plus its VecNormalize statistics, with SB3's ``predict`` signature,
    acting on raw env observations (the statistics are applied here, frozen).

    ``model_dir`` is an RL Zoo run directory (``<EnvName>.zip`` and ``<EnvName>/`` with
    meta.json and the statistics). ``env_kwargs`` are the options fixed at construction the
    policy was trained with (action mode, residual): an evaluation builds its env with them,
    on top of the scenario's options.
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
    ):
        self.obs_mean: np.ndarray | None = None
        self.obs_var: np.ndarray | None = None
        self.clip, self.eps = clip_obs, epsilon
        if model is not None:
            self.model, self.env_kwargs, self.meta = model, dict(env_kwargs or {}), {}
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
        try:
            self.model = algo_class(algo).load(model_file, device=device)
        except Exception as exc:  # SB3 raises several types for a damaged zip
            raise ValueError(f"invalid model file {model_file}: cannot be loaded ({exc})") from None
        self._load_normalization(params, meta)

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
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.eps)
        return np.clip(z, -self.clip, self.clip).astype(np.float32)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        obs = np.asarray(observation, np.float32)
        if not deterministic or obs.ndim != 2:
            action, state = self.model.predict(
                self.normalize(obs), state, episode_start, deterministic=deterministic
            )
            return np.clip(action, -1.0, 1.0).astype(np.float32), state
        # Fixed-shape chunks, zero-padded: a row's action then depends on that row only, not
        # on how many envs share the batch (torch picks other kernels for other shapes), so a
        # benchmark split into blocks of seeds reproduces the single run bit for bit.
        z = self.normalize(obs)
        n = len(z)
        padded = np.zeros((-(-n // INFERENCE_CHUNK) * INFERENCE_CHUNK, z.shape[1]), np.float32)
        padded[:n] = z
        chunks = [
            self.model.predict(padded[i : i + INFERENCE_CHUNK], deterministic=True)[0]
            for i in range(0, len(padded), INFERENCE_CHUNK)
        ]
        return np.clip(np.concatenate(chunks)[:n], -1.0, 1.0).astype(np.float32), None

    def reset(self) -> None:
        pass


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
HYBRIDS = {"hybrid_ppo": "ppo", "hybrid_ppo_dr": "ppo_dr", "hybrid_mpc": "mpc"}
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
        self._was_turning: np.ndarray | None = None
        if isinstance(corner, lw.MpcPolicy) and env is not None:
            config = {k: v for k, v in task_of(env)[1].items() if k in MPC_SKILL_OPTIONS}
            self._mpc = lw.MpcPolicy("LatticeWeld/CornerTurn-v2", settings=corner.settings, **config)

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
            was = self._was_turning
            if was is None or was.shape != turning.shape:
                was = np.zeros_like(turning)
            if episode_start is not None:
                was = was & ~np.asarray(episode_start, bool).reshape(-1)
            started = turning & ~was
            skill = self._mpc.predict_active(batch[:, : self._corner_dim], started, turning)
            out[turning] = skill[turning]
            self._was_turning = turning
        elif turning.any():
            out[turning], _ = self.corner.predict(batch[turning, : self._corner_dim], deterministic=True)
        return out.reshape(np.shape(actions)), None

"""Shared pieces of the agents: the registry of agents, run and model paths (RL Zoo's layout), and configs."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent
CONFIGS = ROOT / "configs"
PRETRAINED = ROOT / "pretrained"
DEFAULT_ENV = "LatticeWeld/CornerTurn-v2"
#: The envs an agent without an env of its own is shipped for. CornerTurn-v3's slots
#: (agents/pretrained/<algo>/LatticeWeld-CornerTurn-v3_<exp id>) belong to the agents shipped
#: for it alone and to the imitated policies, whose exp ids would collide with theirs.
SHARED_ENVS = ("LatticeWeld/CornerTurn-v0", "LatticeWeld/CornerTurn-v1", DEFAULT_ENV)


@dataclass(frozen=True)
class Agent:
    """A trainable agent: its config is agents/configs/<name>.yml; its shipped model is RL
    Zoo's run ``agents/pretrained/<algo>/<EnvName>_<exp_id>``, of ``env_id`` when the agent
    is shipped for that env only (its task observes what it needs), else of the env asked for."""

    name: str
    algo: str
    exp_id: int
    summary: str
    env_id: str | None = None

    @property
    def envs(self) -> tuple[str, ...]:
        """The envs the agent's models are shipped for: its own, else :data:`SHARED_ENVS`."""
        return (self.env_id,) if self.env_id else SHARED_ENVS


AGENTS: dict[str, Agent] = {
    a.name: a
    for a in (
        Agent("ppo", "ppo", 1, "PPO"),
        Agent("ppo_dr", "ppo", 2, "PPO trained on weld speeds and turning offsets drawn per episode"),
        Agent("residual_ppo", "ppo", 3, "PPO residual on the paper's controller, trained under mismatch"),
        Agent("sac", "sac", 1, "SAC"),
        Agent(
            "residual_mpc",
            "ppo",
            3,
            "PPO residual on the measured MPC, trained over weld speeds, turning offsets, "
            "disturbances and the robot as built, CornerTurn-v3",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
        Agent(
            "ppo_dr_v3",
            "ppo",
            5,
            "PPO from scratch on CornerTurn-v3, trained over weld speeds, turning offsets, "
            "disturbances and the robot as built",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
        Agent(
            "residual_tuned",
            "ppo",
            4,
            "PPO residual on the tuned controller, trained over weld speeds, turning offsets, "
            "disturbances and the robot as built, CornerTurn-v3",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
        Agent(
            "ppo_from_dagger",
            "ppo",
            6,
            "PPO fine-tuning of dagger_mpc on its own distribution, through its observer, CornerTurn-v3",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
        Agent(
            "sac_from_dagger",
            "sac",
            2,
            "SAC fine-tuning of dagger_mpc on its own distribution, through its observer, with a "
            "prior at its actions, CornerTurn-v3",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
        Agent(
            "sac_residual_mpc",
            "sac",
            1,
            "SAC residual on the measured MPC, residual_mpc's distribution, CornerTurn-v3",
            env_id="LatticeWeld/CornerTurn-v3",
        ),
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
        "DAgger from the MPC on the robot's measurements onto an observation-only policy, CornerTurn-v3",
    ),
    "dagger_rolling": Agent(
        "dagger_rolling",
        "ppo",
        2,
        "the cell's learned corner skill, CornerTurn-v3: the same run as dagger_mpc, whose recipe "
        "trains on rolling starts (a cell's handover) in a rollout set of their own",
    ),
}


def imitated_dir(name: str) -> Path:
    a = IMITATED[name]
    return run_dir(PRETRAINED, a.algo, IMITATION_ENV, a.exp_id)


#: This project's own keys of a config (under ``latticeweld:``, which RL Zoo ignores): checkpoint
#: selection, the residual's zero start and critic warm-up (the actor held fixed for that
#: many steps), SAC's prior at the base or the init_policy's action (``action_prior_std``,
#: train.regularise_toward_base),
#: per-episode options of a share of the training envs only (a training aid such as a
#: start-state curriculum; validation and the benchmark never see them), and construction
#: options of sets of the training envs (``train_env_sets``: another control period) or of
#: the validation episodes only (``validation_env_sets``); the policy a PPO or SAC fine-tuning
#: starts from (``init_policy``: its actor, its observation statistics frozen, and its observation
#: predictor); the observation predictor a run reads through (``wheel_speed_filter``, a gain,
#: ``estimated_pose`` and ``vertex_steps``: the init_policy's, or the config's own; the run's
#: meta records them).
OWN_KEYS = (
    "eval_freq",
    "eval_episodes",
    "zero_init_actor",
    "critic_warmup_steps",
    "action_prior_std",
    "train_only_env_kwargs",
    "train_env_sets",
    "validation_env_sets",
    "train_only_share",
    "init_policy",
    "wheel_speed_filter",
    "estimated_pose",
    "vertex_steps",
)

#: Keys of an RL Zoo config section that are not the algorithm's keyword arguments.
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "env_wrapper", "frame_stack")


def progress(
    iterable: Any = None, total: int | None = None, desc: str = "", unit: str = "it", disable: bool = False
) -> Any:
    """A progress bar with an ETA on stderr (tqdm, as SB3's own), off when stderr is not a
    terminal, so logs and CI output stay clean. Print through ``bar.write`` beside it."""
    import sys

    from tqdm import tqdm  # type: ignore[import-untyped]

    off = disable or not sys.stderr.isatty()
    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, disable=off)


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
    """The next free run directory: one past the largest <EnvName>_<digits> in <folder>/<algo>,
    RL Zoo's rule (rl_zoo3.utils.get_latest_run_id; the `agents` extra does not install RL Zoo)."""
    pattern = re.compile(re.escape(env_name(env_id)) + r"_(\d+)")
    ids = [int(m[1]) for p in (Path(folder) / algo).glob("*") if (m := pattern.fullmatch(p.name))]
    return run_dir(folder, algo, env_id, max(ids, default=0) + 1)


def pretrained_dir(agent: str, env_id: str = DEFAULT_ENV) -> Path:
    """The shipped model's run directory of `agent` for `env_id` (its own env if it has one);
    a ValueError for an env the agent is not shipped for, whose slot is another agent's."""
    a = AGENTS[agent]
    env_id = a.env_id or env_id
    if env_id not in a.envs:
        raise ValueError(f"invalid env_id = {env_id!r} for agent {agent!r}: valid values are {list(a.envs)}")
    return run_dir(PRETRAINED, a.algo, env_id, a.exp_id)


def shipped_slots() -> dict[Path, str]:
    """Every run directory a shipped model may have, and the agent (or imitated policy) it is
    for; no two share one (tests/test_agents.py)."""
    slots = [(pretrained_dir(a, e), a) for a, agent in AGENTS.items() for e in agent.envs]
    slots += [(imitated_dir(name), name) for name in IMITATED]
    owners: dict[Path, str] = {}
    for path, name in slots:
        if owners.setdefault(path, name) != name:
            raise RuntimeError(f"{path} is the slot of both {owners[path]!r} and {name!r}")
    return owners


def run_files(run: Path, env_id: str | None = None) -> tuple[Path, Path]:
    """(model file, params directory) of an RL Zoo run directory: <EnvName>.zip and <EnvName>/,
    named after the env (RL Zoo's layout) whatever the directory is called. A writer gives
    `env_id`; a reader finds the name in the run (the one <X>.zip beside an <X>/), else takes
    RL Zoo's <EnvName>_<exp id> directory name."""
    run = Path(run)
    if env_id is not None:
        name = env_name(env_id)
    else:
        found = sorted(z.stem for z in run.glob("*.zip") if (run / z.stem).is_dir())
        name = found[0] if len(found) == 1 else run.name.rsplit("_", 1)[0]
    return run / f"{name}.zip", run / name


def agent_env(agent: str) -> str:
    """The env an agent trains on by default: its own (``Agent.env_id``), else DEFAULT_ENV."""
    if agent not in AGENTS:
        raise ValueError(f"invalid agent = {agent!r}: valid values are {sorted(AGENTS)}")
    return AGENTS[agent].env_id or DEFAULT_ENV


def load_config(agent: str, env_id: str | None = None, path: Path | None = None) -> dict[str, Any]:
    """The RL Zoo config section of `agent` for `env_id` (default: :func:`agent_env`) in
    agents/configs/<agent>.yml, with this project's own keys for it (under ``latticeweld:``)
    merged in."""
    default = agent_env(agent)
    return config_section(path or CONFIGS / f"{agent}.yml", env_id or default)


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

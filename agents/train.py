"""Train a corner-turning agent with stable-baselines3 on the native batched env.

    .venv/bin/python -m agents.train --agent ppo [--env LatticeWeld/CornerTurn-v2] [--seed 0]
        [--timesteps N] [--out DIR] [--export]

Agents: ppo, ppo_dr (PPO with per-episode weld-speed and turning-offset draws), sac,
residual_ppo (PPO on the env's ``residual="paper"`` option), residual_mpc (PPO on
``residual="mpc"``, on CornerTurn-v3, its default env; ``critic_warmup_steps`` holds the
actor at its zero start while the critic learns), residual_tuned (the same on
``residual="tuned"``), ppo_dr_v3 (PPO from scratch on CornerTurn-v3's training distribution),
sac_residual_mpc (SAC on residual_mpc's residual; the critic warm-up holds SAC's actor too),
ppo_from_dagger (PPO fine-tuning of the imitated dagger_mpc: ``init_policy``), sac_from_dagger
(the same with SAC, its prior at dagger_mpc's actions).
Hyperparameters come from agents/configs/<agent>.yml, in RL Zoo's format (``rl_zoo3.train``
reads the same file). Every ``eval_freq`` steps the current policy runs 100 seeded
validation episodes of the training distribution (seeds disjoint from the benchmark's) on
the native batched env with the training VecNormalize statistics; the checkpoint with the
best (acceptable-weld rate, completion, return) is the run's model
(agents.evaluate.selection_key). The config's ``train_only_env_kwargs`` (under
``latticeweld:``; a start-state curriculum for PPO and SAC, and optionally
``sampling: control_step``) go to the training envs only, never to validation;
``train_env_sets`` gives shares of the training envs construction options of their own (a
control period), ``validation_env_sets`` (the same form) shares of the validation episodes
only, and ``action_prior_std`` measures SAC's soft objective against a prior at
its residual's base, or with an ``init_policy`` at that policy's action
(:func:`regularise_toward_base`). ``init_policy`` (an imitated agent's name or a run
directory) starts a PPO or SAC agent as that policy (agents.warm_start): its actor network, its
observation statistics (frozen), and its observation predictor, through which the training
envs and the validation are read (:func:`make_observed_venv_class`); the critic is the new
model's own, and ``critic_warmup_steps`` lets it learn the policy's returns first. The run directory is laid
out as RL Zoo's (``runs/<agent>/<algo>/<EnvName>_<N>``, so ``rl_zoo3.enjoy -f runs/<agent>``
plays it): ``<EnvName>.zip`` and ``best_model.zip`` (the selected checkpoint),
``last_model.zip``, and ``<EnvName>/`` with vecnormalize.pkl (and .json) of the selected
checkpoint, last_vecnormalize.pkl, config.yml, args.yml, eval.csv (the learning curve) and
meta.json (budget, wall time, selected checkpoint, versions). ``--export`` copies the run to
agents/pretrained/<algo>/<EnvName>_<exp id of the agent>.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.cli_args import non_negative_int, positive_int, run_command
from agents.common import (
    AGENTS,
    DEFAULT_ENV,
    OWN_KEYS,
    TRAINING_SETTINGS,
    ZOO_KEYS,
    agent_env,
    load_config,
    next_run_dir,
    plain_doc,
    pretrained_dir,
    run_files,
    split_env_kwargs,
)
from agents.policies import ObserverSettings, algo_class, save_vecnormalize_json
from agents.warm_start import (
    init_policy_kwargs,
    load_init_policy,
    warm_start_actor,
)


def make_concat_venv_class():
    """SB3 VecEnvs side by side as one, env i of the whole the i-th of the parts in order:
    training envs built with different construction options (``train_env_sets``), which one
    batched env cannot mix (its config is one)."""
    from stable_baselines3.common.vec_env import VecEnv

    class ConcatVecEnv(VecEnv):
        def __init__(self, parts: list[Any]):
            first = parts[0]
            for part in parts[1:]:
                if (
                    part.observation_space != first.observation_space
                    or part.action_space != first.action_space
                ):
                    raise ValueError("invalid train_env_sets: every set must have the same spaces")
            self.parts = parts
            self._starts = np.cumsum([0] + [p.num_envs for p in parts])
            super().__init__(int(self._starts[-1]), first.observation_space, first.action_space)

        def _split(self, indices: Any) -> list[tuple[Any, list[int]]]:
            chosen = list(self._get_indices(indices))
            out = []
            for k, part in enumerate(self.parts):
                lo, hi = self._starts[k], self._starts[k + 1]
                mine = [int(i - lo) for i in chosen if lo <= i < hi]
                if mine:
                    out.append((part, mine))
            return out

        def reset(self) -> Any:
            return np.concatenate([p.reset() for p in self.parts])

        def seed(self, seed: int | None = None) -> list[Any]:
            # Each part's envs continue the whole's numbering: env i gets seed + i.
            return [
                s
                for k, p in enumerate(self.parts)
                for s in p.seed(None if seed is None else seed + int(self._starts[k]))
            ]

        def step_async(self, actions: np.ndarray) -> None:
            for k, p in enumerate(self.parts):
                p.step_async(actions[self._starts[k] : self._starts[k + 1]])

        def step_wait(self) -> Any:
            results = [p.step_wait() for p in self.parts]
            obs, rewards, dones, infos = zip(*results, strict=True)
            return (
                np.concatenate(obs),
                np.concatenate(rewards),
                np.concatenate(dones),
                [i for x in infos for i in x],
            )

        def close(self) -> None:
            for p in self.parts:
                p.close()

        def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
            return [v for p, mine in self._split(indices) for v in p.get_attr(attr_name, mine)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            for p, mine in self._split(indices):
                p.set_attr(attr_name, value, mine)

        def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
            return [
                v
                for p, mine in self._split(indices)
                for v in p.env_method(method_name, *args, indices=mine, **kwargs)
            ]

        def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
            return [v for p, mine in self._split(indices) for v in p.env_is_wrapped(wrapper_class, mine)]

    return ConcatVecEnv


def make_timed_venv_class():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class TimedVecEnv(VecEnvWrapper):
        """Accumulates the wall time spent inside the env (reset and step)."""

        def __init__(self, venv):
            super().__init__(venv)
            self.env_seconds = 0.0
            self._t0 = 0.0

        def reset(self):
            t0 = time.perf_counter()
            obs = self.venv.reset()
            self.env_seconds += time.perf_counter() - t0
            return obs

        def step_async(self, actions):
            self._t0 = time.perf_counter()
            self.venv.step_async(actions)

        def step_wait(self):
            out = self.venv.step_wait()
            self.env_seconds += time.perf_counter() - self._t0
            return out

    return TimedVecEnv


def make_observed_venv_class():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class ObservedVecEnv(VecEnvWrapper):
        """A latticeweld VecEnv's observations read through an :class:`ObservationPredictor`
        (the MPC's observer), as a :class:`LearnedPolicy` with that predictor reads them when
        it acts; the actions stepped are recorded to it. In a step that ends an episode, the
        old episode's last observation (``terminal_observation``) and the new one's first are
        each read as the policy would read them."""

        def __init__(self, venv, observer: ObserverSettings):
            predictor = observer.predictor(venv)
            super().__init__(venv, observation_space=predictor.space(venv.observation_space))
            self.observer = predictor

        def reset(self):
            obs = self.venv.reset()
            return self.observer.features(obs, np.ones(self.num_envs, bool))

        def step_async(self, actions):
            self.observer.push(np.asarray(actions, np.float32))
            self.venv.step_async(actions)

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            done = np.asarray(dones, bool)
            ended = np.flatnonzero(done)
            last = np.array(obs, np.float32)
            for i in ended:
                last[i] = infos[i]["terminal_observation"]
            features = self.observer.features(last, None)
            for i in ended:
                infos[i]["terminal_observation"] = features[i].copy()
            if len(ended):
                features[done] = self.observer.restart(obs, done)[done]
            return features, rewards, dones, infos

    return ObservedVecEnv


def training_observer(cfg: dict[str, Any], init_policy: Any = None) -> ObserverSettings | None:
    """The observation predictor a run reads through: the config's ``wheel_speed_filter``,
    ``estimated_pose`` and ``vertex_steps``, or the init_policy's (a config may repeat those,
    not change them). None without either. Refused on a residual env, where the predictor
    would be told the policy's action instead of the applied sum."""
    gain = cfg.get("wheel_speed_filter")
    flags = {name: cfg.get(name) for name in ("estimated_pose", "vertex_steps")}
    for name, value in flags.items():
        if value is not None and not isinstance(value, bool):
            raise ValueError(f"invalid {name} = {value!r}: valid values are true and false")
    if gain is not None and (
        isinstance(gain, bool) or not isinstance(gain, (int, float)) or not 0 < gain <= 1
    ):
        raise ValueError(f"invalid wheel_speed_filter = {gain!r}: valid values are numbers in (0, 1]")
    if init_policy is not None:
        theirs = None if init_policy.observer is None else init_policy.observer.settings
        asked = {"wheel_speed_filter": gain, **flags}
        for (name, value), own in zip(asked.items(), theirs or (None, None, None), strict=True):
            if value is not None and value != own:
                raise ValueError(
                    f"invalid {name} = {value!r}: the init_policy reads through {own!r}, as the run does"
                )
        return theirs
    if gain is None:
        for name, value in flags.items():
            if value:
                raise ValueError(f"invalid {name} = True: it needs a wheel_speed_filter")
        return None
    residual = (cfg.get("env_kwargs") or {}).get("residual", "none")
    if residual != "none":
        raise ValueError(
            f"invalid wheel_speed_filter = {gain!r} with residual = {residual!r}: the predictor "
            "would be told the policy's action, not the applied sum"
        )
    return ObserverSettings(float(gain), bool(flags["estimated_pose"]), bool(flags["vertex_steps"]))


def validation_blocks(scenario: dict, episodes: int, sets: Any = None) -> list[tuple[dict, int, int]]:
    """The validation's (options, episodes, first seed offset) blocks: the training
    distribution `scenario`, and each of `sets` (``train_env_sets``, then
    ``validation_env_sets``) with its options on its share of the `episodes` (at least one),
    on consecutive seeds."""
    shares = [(dict(x["env_kwargs"]), max(1, round(float(x["share"]) * episodes))) for x in sets or []]
    rest = max(1, episodes - sum(n for _, n in shares))
    blocks, offset = [], 0
    for options, n in [({}, rest), *shares]:
        blocks.append(({**scenario, **options}, n, offset))
        offset += n
    return blocks


def make_selection_callback(
    venv_norm,
    env_kwargs,
    out: Path,
    eval_freq: int,
    episodes: int,
    env_id: str,
    scenario: dict,
    sets: Any = None,
    observer: ObserverSettings | None = None,
):
    """Evaluates the policy every `eval_freq` steps on seeded validation episodes of the
    training distribution (`scenario`; each of `sets` on its share of the episodes:
    :func:`validation_blocks`) and saves the best checkpoint; the VecNormalize
    statistics are read from the training env at each evaluation (kept in sync). With
    `observer` the policy reads its observations through it, as it trains."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.evaluate import (
        CURVE_STATS,
        SELECTION_STATS,
        evaluate,
        selection_key,
        summarize,
        write_curve,
    )
    from agents.policies import LearnedPolicy
    from agents.scenarios import VALIDATION_SEED_BASE

    class SelectByEvaluation(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows: list[dict] = []
            #: The selected checkpoint's validation (SELECTION_STATS) and its rank.
            self.best: dict[str, float] | None = None
            self.best_key: tuple[float, ...] = selection_key(None)
            self.best_step = 0
            self._next = eval_freq

        def _on_step(self) -> bool:
            if self.num_timesteps >= self._next:
                self._next += eval_freq
                self.evaluate_now()
            return True

        def evaluate_now(self) -> None:
            t0 = time.perf_counter()
            policy = LearnedPolicy(
                model=self.model,
                obs_rms=venv_norm.obs_rms,
                clip_obs=venv_norm.clip_obs,
                epsilon=venv_norm.epsilon,
                env_kwargs=env_kwargs,
                wheel_speed_filter=None if observer is None else observer.gain,
                estimated_pose=observer is not None and observer.estimated_pose,
                vertex_steps=observer is not None and observer.vertex_steps,
            )
            rows = [
                r
                for options, n, offset in validation_blocks(scenario, episodes, sets)
                for r in evaluate(policy, options, n, env_id, seed_base=VALIDATION_SEED_BASE + offset)
            ]
            s = summarize(rows)
            row = {
                "timesteps": int(self.num_timesteps),
                "wall_s": round(time.perf_counter() - train_t0, 1),
                "eval_s": round(time.perf_counter() - t0, 2),
                **{k: s[k] for k in CURVE_STATS},
            }
            self.rows.append(row)
            key = selection_key(s)
            if self.best is None or key > self.best_key:
                self.best_key, self.best_step = key, int(self.num_timesteps)
                self.best = {k: s[k] for k in SELECTION_STATS}
                model_file, params = run_files(out, env_id)
                self.model.save(model_file)
                shutil.copy(model_file, out / "best_model.zip")
                venv_norm.save(str(params / "vecnormalize.pkl"))
                save_vecnormalize_json(venv_norm, params / "vecnormalize.json")
            write_curve(run_files(out, env_id)[1] / "eval.csv", self.rows)
            self.logger.record("eval/acceptable_rate", s["acceptable_rate"])
            self.logger.record("eval/completion_rate", s["completion_rate"])
            self.logger.record("eval/episode_return", s["episode_return"])
            print(
                f"  {row['timesteps']:>9} steps {row['wall_s']:>6.0f} s: "
                f"acceptable {s['acceptable_rate']:.0%}, completion {s['completion_rate']:.0%}, "
                f"return {s['episode_return']:.0f}, seam {s['seam_rms_mm']:.3f} mm",
                flush=True,
            )

    train_t0 = time.perf_counter()
    return SelectByEvaluation()


def actor_parameters(model: Any) -> Iterator[Any]:
    """The parameters that set a policy's actions: PPO's policy layers, action head and
    log-std; SAC's actor (its layers, mean and log-std heads)."""
    policy = model.policy
    if hasattr(policy, "actor"):
        yield from policy.actor.parameters()
    else:
        yield from policy.mlp_extractor.policy_net.parameters()
        yield from policy.action_net.parameters()
        yield policy.log_std


def zero_init_actor(model: Any, log_std: float) -> None:
    """A residual agent starts as its analytic base: the mean action is 0. SAC's log-std is
    a head of its own (SB3 reads ``log_std_init`` only with gSDE); it starts at `log_std`
    for every state, as PPO's does."""
    import torch

    with torch.no_grad():
        if hasattr(model.policy, "actor"):
            actor = model.policy.actor
            actor.mu.weight.zero_()
            actor.mu.bias.zero_()
            actor.log_std.weight.zero_()
            actor.log_std.bias.fill_(log_std)
        else:
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()


def regularise_toward_base(model: Any, std: float, base: Any = None) -> None:
    """SAC's soft objective relative to a prior at the base's action: its log-probability
    becomes log π(a) − log p(a), with p a Gaussian of standard deviation `std` per action
    component centred at `base(obs)` (a function of the actor's input batch), or at the zero
    action, a residual agent's base, without one. The actor's loss and the critic's soft
    target then charge ``ent_coef`` × KL(π ‖ p) instead of rewarding entropy alone: the critic
    learns the base's returns from actions near it, and the prior charges the actions far
    from them. On sac_residual_mpc it slows the actor's drift from its base but does not stop
    it (docs/benchmark.md). Training only: acting, saving and loading are SB3's."""
    actor = model.policy.actor
    log_prob_of = actor.action_log_prob

    def action_log_prob(obs: Any) -> Any:
        actions, log_prob = log_prob_of(obs)
        offset = actions if base is None else actions - base(obs)
        return actions, log_prob + (offset**2).sum(dim=1) / (2.0 * std**2)

    actor.action_log_prob = action_log_prob


def frozen_actor(model: Any) -> Any:
    """The deterministic action of a copy of `model`'s SAC actor as it is now, its parameters
    frozen: the prior's centre for a fine-tuning (the actor as its init_policy)."""
    import torch

    frozen = model.policy.make_actor()
    frozen.load_state_dict(model.policy.actor.state_dict())
    frozen.set_training_mode(False)
    for p in frozen.parameters():
        p.requires_grad_(False)

    def act(obs: Any) -> Any:
        with torch.no_grad():
            return frozen(obs, deterministic=True)

    return act


def make_critic_warmup_callback(steps: int):
    """Holds the actor (:func:`actor_parameters`) fixed for the first `steps` steps, so that
    the critic learns the analytic base's returns before the policy moves (a residual agent's
    burn-in: an untrained critic would move a zero-initialised residual away from its base
    at random)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class CriticWarmup(BaseCallback):
        def _set_trainable(self, trainable: bool) -> None:
            for p in actor_parameters(self.model):
                p.requires_grad_(trainable)

        def _on_training_start(self) -> None:
            self._set_trainable(self.num_timesteps >= steps)

        def _on_rollout_start(self) -> None:
            if self.num_timesteps >= steps:
                self._set_trainable(True)

        def _on_step(self) -> bool:
            return True

    return CriticWarmup()


def check_env_sets(name: str, sets: Any) -> None:
    """``train_env_sets`` and ``validation_env_sets``: lists of {share, env_kwargs} mappings."""
    if not isinstance(sets, list) or not all(
        isinstance(x, dict) and set(x) == {"share", "env_kwargs"} for x in sets
    ):
        raise ValueError(
            f"invalid {name} = {sets!r}: valid values are lists of {{share, env_kwargs}} mappings"
        )
    shares = [x["share"] for x in sets]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < 1 for v in shares):
        raise ValueError(f"invalid {name} shares {shares}: valid values are numbers in (0, 1)")
    if sum(shares) >= 1:
        raise ValueError(
            f"invalid {name} shares {shares}: their sum must stay below 1, leaving the rest a share"
        )


def training_envs(
    env_id: str,
    num_envs: int,
    kwargs: dict[str, Any],
    sets: Any = None,
    observer: ObserverSettings | None = None,
) -> Any:
    """The training VecEnv: one batched env of `num_envs`, or with ``train_env_sets`` (a list
    of ``{share, env_kwargs}``: construction options such as ``control_dt`` for that share of
    the envs) the sets' batched envs side by side, the rest on the config's options first.
    With `observer` each batched env's observations are read through an
    :class:`ObservationPredictor` configured for it."""
    from latticeweld.sb3 import LatticeWeldVecEnv

    def batched(n: int, options: dict[str, Any]) -> Any:
        venv = LatticeWeldVecEnv(env_id, num_envs=n, **options)
        return venv if observer is None else make_observed_venv_class()(venv, observer)

    if not sets:
        return batched(num_envs, kwargs)
    check_env_sets("train_env_sets", sets)
    counts = [round(float(x["share"]) * num_envs) for x in sets]
    rest = num_envs - sum(counts)
    if any(c < 1 for c in counts) or rest < 1:
        raise ValueError(
            f"invalid train_env_sets shares {[x['share'] for x in sets]}: each set and the rest need at "
            f"least one of the {num_envs} envs"
        )
    parts = [batched(rest, kwargs)]
    parts += [batched(c, {**kwargs, **x["env_kwargs"]}) for c, x in zip(counts, sets, strict=True)]
    return make_concat_venv_class()(parts)


def train(
    agent: str,
    env_id: str | None = None,
    seed: int = 0,
    timesteps: int | None = None,
    out: Path | None = None,
    export: bool = False,
    torch_threads: int = 1,
    progress_bar: bool = True,
    config: Path | None = None,
) -> Path:
    import latticeweld
    import torch
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    env_id = env_id or agent_env(agent)
    if export:  # refused now, not after training, where the slot is another's
        own = AGENTS[agent].env_id
        if own is not None and env_id != own:
            raise ValueError(
                f"invalid env_id = {env_id!r} for exporting {agent!r}: valid values are [{own!r}]"
            )
        pretrained_dir(agent, env_id)
    cfg = load_config(agent, env_id, config)
    algo = AGENTS[agent].algo
    warmup = cfg.get("critic_warmup_steps", 0)
    if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
        raise ValueError(f"invalid critic_warmup_steps = {warmup!r}: valid values are integers >= 0")
    if warmup and algo not in ("ppo", "sac"):
        raise ValueError(
            f"invalid critic_warmup_steps = {warmup}: only PPO and SAC agents have one (got {algo})"
        )
    if cfg.get("validation_env_sets"):
        check_env_sets("validation_env_sets", cfg["validation_env_sets"])
    prior_std = cfg.get("action_prior_std")
    if prior_std is not None:
        if (
            isinstance(prior_std, bool)
            or not isinstance(prior_std, (int, float))
            or not 0 < prior_std < math.inf
        ):
            raise ValueError(
                f"invalid action_prior_std = {prior_std!r}: valid values are numbers in (0, inf)"
            )
        if algo != "sac":
            raise ValueError(f"invalid action_prior_std = {prior_std}: only SAC agents have one (got {algo})")
    init_policy = None
    if cfg.get("init_policy") is not None:
        init_policy = load_init_policy(cfg["init_policy"], env_id)
    observer = training_observer(cfg, init_policy)
    # The run acts as it trained: LearnedPolicy finds the predictor in its meta.
    cfg = {
        **cfg,
        "wheel_speed_filter": None if observer is None else observer.gain,
        "estimated_pose": observer is not None and observer.estimated_pose,
        "vertex_steps": observer is not None and observer.vertex_steps,
    }
    timesteps = int(timesteps or cfg["n_timesteps"])
    out = Path(out or next_run_dir(Path("runs") / agent, algo, env_id))
    model_file, params = run_files(out, env_id)
    params.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(torch_threads)
    # The training env's options: the interface (action mode, residual) goes with the policy
    # wherever it is evaluated; the per-episode rest is the training distribution, on which
    # checkpoints are also validated.
    env_kwargs = dict(cfg.get("env_kwargs", {}))
    interface, distribution = split_env_kwargs(env_kwargs)
    train_only = dict(cfg.get("train_only_env_kwargs") or {})
    # A training setting (sampling) is fixed at construction: every training env gets it.
    settings = {k: train_only.pop(k) for k in list(train_only) if k in TRAINING_SETTINGS}
    not_per_episode = split_env_kwargs(train_only)[0]
    if not_per_episode:
        raise ValueError(
            f"invalid train_only_env_kwargs = {sorted(not_per_episode)}: "
            "only per-episode options (latticeweld.spec.EPISODE_OPTIONS) and "
            f"{list(TRAINING_SETTINGS)} may differ between training and validation"
        )

    raw = training_envs(
        env_id, int(cfg["n_envs"]), {**env_kwargs, **settings}, cfg.get("train_env_sets"), observer
    )
    # The training-only options go to the first train_only_share of the envs; the others keep
    # the validation distribution.
    share = float(cfg.get("train_only_share", 1.0))
    if not 0.0 < share <= 1.0:
        raise ValueError(f"invalid train_only_share = {share}: valid range is (0, 1]")
    curriculum_envs = list(range(max(1, round(share * raw.num_envs))))
    for name, value in train_only.items():
        raw.set_attr(name, value, indices=curriculum_envs)
    raw.seed(seed)
    timed = make_timed_venv_class()(raw)
    normalize = dict(cfg.get("normalize") or {})
    if "gamma" in cfg:  # as RL Zoo does: the return is normalised with the agent's discount
        normalize["gamma"] = cfg["gamma"]
    if init_policy is not None and init_policy.obs_mean is not None:
        if not normalize.get("norm_obs", True):
            raise ValueError(
                "invalid normalize.norm_obs = False: the init_policy reads normalised observations"
            )
        normalize.update(clip_obs=init_policy.clip, epsilon=init_policy.eps)
    venv = VecNormalize(VecMonitor(timed), **normalize)
    kwargs: dict[str, Any] = {k: v for k, v in cfg.items() if k not in ZOO_KEYS and k not in OWN_KEYS}
    log_std_init = float((cfg.get("policy_kwargs") or {}).get("log_std_init", 0.0))
    if init_policy is not None:
        if init_policy.obs_mean is not None:
            from agents.frozen_stats import FrozenRunningMeanStd

            frozen: Any = FrozenRunningMeanStd(init_policy.obs_mean, init_policy.obs_var)
            venv.obs_rms = frozen
        # The network is the initial policy's; the config may set only what it does not fix.
        kwargs["policy_kwargs"] = init_policy_kwargs(init_policy, algo, kwargs.get("policy_kwargs") or {})
    policy: Any = cfg.get("policy", "MlpPolicy")
    if init_policy is not None and algo == "sac":
        if policy != "MlpPolicy":
            raise ValueError(f"invalid policy = {policy!r}: a SAC fine-tuning's valid value is 'MlpPolicy'")
        from agents.clipped_mean_sac import ClippedMeanSACPolicy

        # MlpPolicy with a mean head the init policy's actor copies into (warm_start_actor).
        policy = ClippedMeanSACPolicy
    model = algo_class(algo)(
        policy,
        venv,
        seed=seed,
        device="cpu",
        tensorboard_log=str(out / "tb"),
        verbose=0,
        **kwargs,
    )
    if init_policy is not None:
        if model.observation_space != init_policy.model.observation_space:
            raise ValueError(
                f"invalid init_policy = {cfg['init_policy']!r}: its observation space "
                f"{init_policy.model.observation_space} is not the env's {model.observation_space}"
            )
        if cfg.get("zero_init_actor"):
            raise ValueError("invalid zero_init_actor = True: the actor starts as the init_policy")
        warm_start_actor(model, init_policy, log_std_init)
    if cfg.get("zero_init_actor"):
        zero_init_actor(model, log_std_init)
    if prior_std is not None:
        # A fine-tuning's prior is centred at its initial policy, a residual's at its base.
        regularise_toward_base(model, float(prior_std), None if init_policy is None else frozen_actor(model))
    selection = make_selection_callback(
        venv,
        interface,
        out,
        int(cfg.get("eval_freq", 100_000)),
        int(cfg.get("eval_episodes", 100)),
        env_id,
        distribution,
        [*(cfg.get("train_env_sets") or []), *(cfg.get("validation_env_sets") or [])],
        observer,
    )
    callbacks = [selection]
    if warmup:
        callbacks.append(make_critic_warmup_callback(warmup))
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=callbacks, progress_bar=progress_bar)
    wall = time.perf_counter() - t0
    if not selection.rows or selection.rows[-1]["timesteps"] != model.num_timesteps:
        selection.num_timesteps = model.num_timesteps
        selection.evaluate_now()
    model.save(out / "last_model.zip")
    venv.save(str(params / "last_vecnormalize.pkl"))
    first_95 = next((r for r in selection.rows if r["completion_rate"] >= 0.95), None)
    meta = {
        "agent": agent,
        "algo": algo,
        "env_id": env_id,
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": round(wall, 1),
        "env_time_s": round(timed.env_seconds, 2),
        "env_share_of_wall_time": round(timed.env_seconds / wall, 4),
        "selected_timesteps": selection.best_step,
        "selected_validation": selection.best,
        "first_95pct": first_95,
        "n_envs": int(cfg["n_envs"]),
        "torch_threads": torch_threads,
        "command": " ".join(["python -m agents.train", *(sys.argv[1:] if __name__ == "__main__" else [])]),
        "config": cfg,
        "versions": {
            "latticeweld": latticeweld.__version__,
            "stable_baselines3": __import__("stable_baselines3").__version__,
            "torch": torch.__version__,
            "python": platform.python_version(),
        },
        "machine": f"{platform.machine()}, {__import__('os').cpu_count()} cores",
    }
    (params / "meta.json").write_text(json.dumps(meta, indent=1))
    write_zoo_files(params, cfg, algo, env_id, seed, timesteps)
    print(
        f"{agent} on {env_id}: {meta['timesteps']} steps in {wall:.0f} s; selected the checkpoint at "
        f"{selection.best_step} steps (validation {selection.best}); saved to {out}"
    )
    if export:
        export_run(out, agent, env_id)
    return out


def export_run(run: Path, agent: str, env_id: str = DEFAULT_ENV) -> Path:
    """Ships a run's selected checkpoint as the agent's model:
    agents/pretrained/<algo>/<EnvName>_<exp id>/, replacing what was there."""
    model_file, params = run_files(run, env_id)
    dest = pretrained_dir(agent, env_id)
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    shutil.copy(model_file, dest / model_file.name)
    # The selected checkpoint only: the last one's statistics stay with the run.
    shutil.copytree(params, dest / params.name, ignore=shutil.ignore_patterns("last_*"))
    print(f"exported the selected checkpoint of {run} to {dest}")
    return dest


def write_zoo_files(params: Path, cfg: dict, algo: str, env_id: str, seed: int, timesteps: int) -> None:
    """config.yml and args.yml as RL Zoo writes them, so that rl_zoo3.enjoy and record_video
    rebuild the env (env_kwargs) and its normalisation."""
    zoo = {k: v for k, v in sorted(cfg.items()) if k not in OWN_KEYS}
    (params / "config.yml").write_text(yaml.safe_dump(zoo, sort_keys=True))
    args = {
        "algo": algo,
        "env": env_id,
        "env_kwargs": cfg.get("env_kwargs", {}),
        "eval_env_kwargs": None,
        "gym_packages": ["latticeweld"],
        "n_timesteps": timesteps,
        "seed": seed,
        "trained_with": "agents.train (native batched VecEnv)",
    }
    (params / "args.yml").write_text(yaml.safe_dump(args, sort_keys=True))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.train",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--agent",
        choices=sorted(AGENTS),
        required=True,
        help="agent to train (its config is agents/configs/<agent>.yml)",
    )
    ap.add_argument("--env", default=None, help=f"env id (default: the agent's own, {DEFAULT_ENV} for most)")
    ap.add_argument("--seed", type=non_negative_int, default=0, help="training seed (default 0)")
    ap.add_argument("--timesteps", type=positive_int, default=None, help="override the config's n_timesteps")
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="run directory (default runs/<agent>/<algo>/<EnvName>_<next id>)",
    )
    ap.add_argument(
        "--export", action="store_true", help="copy the run to agents/pretrained/ (RL Zoo layout)"
    )
    ap.add_argument(
        "--torch-threads",
        type=positive_int,
        default=1,
        help="torch threads (default 1: the env uses the other core)",
    )
    ap.add_argument("--no-progress-bar", action="store_true", help="no progress bar (for logs)")
    ap.add_argument(
        "--config", type=Path, default=None, help="a config file other than agents/configs/<agent>.yml"
    )
    args = ap.parse_args(argv)
    train(
        args.agent,
        args.env,
        args.seed,
        args.timesteps,
        args.out,
        args.export,
        args.torch_threads,
        not args.no_progress_bar,
        args.config,
    )


if __name__ == "__main__":
    run_command(main, "python -m agents.train")

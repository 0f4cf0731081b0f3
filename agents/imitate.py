"""Learned corners by imitation: DAgger from the MPC onto a policy that sees only the robot's
observations, on ``LatticeWeld/CornerTurn-v3``.

The expert is ``mpc_oracle`` (default): a deterministic solve from the true state, so it can
label any state the learner visits. With ``--expert mpc`` it is the measured MPC, the one that
acts on the same observations as the learner: its observer is told the actions actually applied
(``MpcPolicy.record_applied``), so its labels are what it would do on the robot's measurements
of the learner's states. The learner is an SB3 PPO policy (an MLP on the normalised
observation) trained by regression on the expert's actions; it acts on the observation alone,
as every other policy does (with ``--history``, also on its past observations and actions:
:class:`agents.policies.History`; with ``--wheel-speed-filter``, on its observations through
the MPC's observer: wheel speeds filtered against its own commands, and on a robot with a
measurement delay every channel predicted over the delay,
:class:`agents.policies.ObservationPredictor`; with ``--vertex-steps``, also on the control
steps its estimated torch tip is short of the corner's vertex). Round 0 rolls out the expert; each later round
rolls out the learner (mixed with the expert at probability ``beta``, halved per round), labels
every visited state with the expert, aggregates and refits, the learning rate decaying over
each refit. With ``--action-noise STD`` every applied rollout action is perturbed by Gaussian
noise, each state still labelled with the expert's clean action (DART); with
``--band-relative`` each state weighs 1/v_ref² in the refits, the band being ±10% of v_ref; with
``--asinh-scale F`` the refits compare actions on the scale asinh(a / s), s = F × each
channel's median |expert action| (``--asinh-mix`` keeps part of the plain comparison). With
``--ensemble K`` the learner is K such policies, each initialised from its own seed and fitted
to the same data, acting with their mean action (:class:`agents.policies.Ensemble`). Each round
is validated on the acceptable-weld rate (v3 completion) over seeded validation episodes of the
training distribution, of the benchmark's generalisation extremes (weld speeds, turning
offsets, the rolling start of a cell's handover) and of five of its disturbances (noise, the
robot as built, the magnet, friction, the initial spread); the best round is kept (the worst
case first, then the mean, over every case but ``--select-without``'s).

    python -m agents.imitate --seed 0 [--export]

The shipped ``dagger_mpc`` (and ``dagger_rolling``, the same run) is ``--seed 3 --rounds 16
--distribution as_built_disturbed_handover --history 0 --wheel-speed-filter 0.25
--estimated-pose --expert mpc:w_speed=20 --vertex-steps --asinh-scale 30 --start-weight 5
--start-window 0.15`` (docs/benchmark.md). ``--validate RUN...`` re-validates finished runs on
``--val-episodes`` episodes per case and ranks them by the same rule, to choose between runs
whose selected rounds tie.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any, cast

import numpy as np
from latticeweld import markdown
from latticeweld.spec import OBS_CHANNEL_INDEX, OBS_CHANNELS

from agents.cli_args import non_negative_int, positive_float, positive_int, run_command, unit_interval
from agents.common import IMITATED, IMITATION_ENV, imitated_dir, next_run_dir, run_files
from agents.policies import (
    RESIDUAL_BASES,
    check_residual,
    compose_residual,
    normalize_observation,
    residual_target,
    save_vecnormalize_json,
    with_base_action,
)
from agents.scenarios import AS_BUILT_RANGES, GENERALISATION, SCENARIOS, TRAINING_COMMON

ENV_ID = IMITATION_ENV
#: The policy's interface, fixed at construction: the wheel accelerations of the
#: computed-torque law (25) and the slider input, as the project's PPO agents act.
INTERFACE: dict[str, Any] = {"action_mode": "computed_torque"}
#: The training distributions, drawn per episode, each with its rollout sets: (share of the
#: envs, options on top). ``narrow``: weld speeds 4-12 mm/s, the whole feasible turning-offset
#: range, sensor noise up to 0.5, plant mismatch and start spread, on the ideal robot.
#: ``wide``: noise up to the benchmark's 1.0, and besides the ideal robot a quarter of robots
#: as built (a measurement delay of 0 or 1 control period, actuator lag up to 10 ms,
#: 15000-40000-count encoders) and a quarter turning with the paper's magnet holding P0 (a
#: plant option, not drawable per episode). ``noisy``: ``narrow`` with noise up to 1.0.
#: ``lagged``: ``noisy`` on robots with actuator lag up to 10 ms and counting encoders (the
#: robot as built without its measurement delay). ``as_built``: ``lagged``, half of the envs
#: with a measurement delay of one control period (a set of its own: the robot knows its
#: delay, and the observer predicts over it). ``as_built_magnet``: ``as_built`` with a fifth
#: of the envs turning with the magnet. ``as_built_disturbed``: ``as_built_magnet`` with two
#: more sets, viscous wheel and slider friction below and above the benchmark's (0.0005 and
#: 0.0015 N m s/rad, 1 and 3 N s/m: plant options, not drawable per episode).
#: ``as_built_disturbed_spread``: ``as_built_disturbed`` with start spreads up to 1.5 (the
#: benchmark's 1.0 inside the range instead of at its edge). ``as_built_disturbed_rolling``:
#: ``as_built_disturbed`` with starts rolling at 0-1 × the weld speed (``start_speed``), from
#: rest to a LatticeCell supervisor's handover. ``as_built_disturbed_handover``:
#: ``as_built_disturbed`` with a set of its own for the rolling starts, without the placement
#: spread: a cell hands a turn over from a settled straight seam, and correcting a placement
#: error while the speed band already holds swings the torch out of it (the MPC welds 18% of
#: rolling starts with a start spread of 1.0, 100% without: benchmarks/rolling_start_feasibility.py).

#: Noise up to 1.0 on robots with actuator lag and counting encoders (no measurement delay).
_LAGGED: dict[str, Any] = {
    **TRAINING_COMMON,
    "noise_range": (0.0, 1.0),
    "actuator_lag_range": AS_BUILT_RANGES["actuator_lag_range"],
    "encoder_counts_range": AS_BUILT_RANGES["encoder_counts_range"],
}
#: The rollout sets of ``as_built_disturbed``: the ideal robot, the one-period delay, the magnet,
#: and friction below and above the benchmark's.
_DISTURBED_SETS: tuple[tuple[float, dict[str, Any]], ...] = (
    (0.3, {}),
    (0.3, {"measurement_delay": 1}),
    (0.2, {"magnet_hold": 5.0}),
    (0.1, {"wheel_friction": 0.0005, "slider_friction": 1.0}),
    (0.1, {"wheel_friction": 0.0015, "slider_friction": 3.0}),
)
DISTRIBUTIONS: dict[str, tuple[dict[str, Any], tuple[tuple[float, dict[str, Any]], ...]]] = {
    "narrow": ({**TRAINING_COMMON, "noise_range": (0.0, 0.5)}, ((1.0, {}),)),
    "noisy": ({**TRAINING_COMMON, "noise_range": (0.0, 1.0)}, ((1.0, {}),)),
    "lagged": (
        _LAGGED,
        ((1.0, {}),),
    ),
    "as_built": (
        _LAGGED,
        ((0.5, {}), (0.5, {"measurement_delay": 1})),
    ),
    "as_built_magnet": (
        _LAGGED,
        ((0.4, {}), (0.4, {"measurement_delay": 1}), (0.2, {"magnet_hold": 5.0})),
    ),
    "as_built_disturbed": (
        _LAGGED,
        _DISTURBED_SETS,
    ),
    "as_built_disturbed_spread": (
        {**_LAGGED, "init_spread_range": (0.0, 1.5)},
        _DISTURBED_SETS,
    ),
    "as_built_disturbed_rolling": (
        {**_LAGGED, "start_speed_range": (0.0, 1.0)},
        _DISTURBED_SETS,
    ),
    "as_built_disturbed_handover": (
        _LAGGED,
        (
            (0.25, {}),
            (0.25, {"measurement_delay": 1}),
            (0.15, {"magnet_hold": 5.0}),
            *_DISTURBED_SETS[3:],
            (0.15, {"start_speed_range": (0.0, 1.0), "init_spread_range": (0.0, 0.0)}),
        ),
    ),
    "wide": (
        {**TRAINING_COMMON, "noise_range": (0.0, 1.0)},
        ((0.5, {}), (0.25, AS_BUILT_RANGES), (0.25, {"magnet_hold": 5.0})),
    ),
}
DEFAULT_DISTRIBUTION = "narrow"
#: The experts: the MPC on the true state, or on the robot's observations (its observer told
#: the actions applied).
EXPERT_TEXT = {
    "mpc_oracle": "the MPC on the true state",
    "mpc": "the MPC on the robot's observations, its observer told the actions applied",
}
EXPERTS = tuple(EXPERT_TEXT)
DEFAULT_EXPERT = "mpc_oracle"


def expert_of(name: str) -> tuple[bool, dict[str, float]]:
    """(oracle, MPC settings) of an expert's name: an EXPERTS name, optionally with MPC
    settings after a colon, as ``agents.evaluate`` names MPC variants (``mpc:w_speed=15``)."""
    from agents.policies import parse_mpc

    parsed = parse_mpc(name)
    if parsed is None:
        raise ValueError(
            f"expert must be one of {list(EXPERTS)}, either optionally with MPC settings "
            f"('mpc:w_speed=15,horizon_blocks=12'), got {name!r}"
        )
    return parsed


#: Past observations and actions the policy sees besides the observation (agents.policies.History).
DEFAULT_HISTORY = 0
#: Validation: the training distribution, and the extremes and disturbances the benchmark
#: tests (seeds of their own).
VALIDATION: dict[str, dict[str, Any]] = {
    "distribution": {},  # the run's training distribution
    "nominal": {},
    "v_ref_5": {"v_ref": 0.005},
    "v_ref_10": {"v_ref": 0.010},
    "x0_low": {"turn_offset": 0.17},
    "x0_high": {"turn_offset": 0.26},
    "noise": SCENARIOS["sensor_noise"],
    "realistic": SCENARIOS["realistic"],
    "magnet": SCENARIOS["magnet"],
    "friction": SCENARIOS["friction"],
    "init_spread": SCENARIOS["init_spread"],
    "rolling": GENERALISATION["rolling_start"],
}
#: Each round's refit: Adam with the learning rate decayed linearly from LR_START to LR_END
#: over the round's epochs, so a round ends at a settled fit rather than at a noisy iterate.
LR_START, LR_END = 1e-3, 1e-5
NET_ARCH = [256, 256]
#: The MLP's hidden activation (``--activation``): SB3's default tanh, or ReLU, whose
#: piecewise-linear fit follows the MPC's sharp slider reversal at the apex more closely (a
#: held-out fit of the same DAgger data: docs/benchmark.md).
ACTIVATIONS = ("tanh", "relu")
DEFAULT_ACTIVATION = "tanh"
#: The apex of the corner, where the weld speed leaves its band when a learned corner fails:
#: the heading channel (heading / (π/2)) is -0.5 there (45°) at every weld speed, turning
#: offset and start spread (the MPC's seam-error peak, seeded episodes); --apex-weight
#: weighs the states within APEX_WINDOW of it more in each refit.
HEADING_CHANNEL = OBS_CHANNEL_INDEX["heading"]
APEX_HEADING, APEX_WINDOW = -0.5, 0.05
#: The first seconds of an episode, where a rolling start (a cell's handover) leaves the
#: speed band when a learned corner fails it (docs/benchmark.md): --start-weight weighs the
#: states whose elapsed-time channel is under the start window (--start-window, default
#: START_WINDOW_S) more in each refit.
ELAPSED_CHANNEL = OBS_CHANNEL_INDEX["elapsed"]
ELAPSED_SCALE_S = float(OBS_CHANNELS[ELAPSED_CHANNEL][3].split()[0])  # the channel's scale, "60 s"
START_WINDOW_S = 2.0
#: The longest start window, s: the elapsed-time channel's range.
MAX_START_WINDOW_S = ELAPSED_SCALE_S
#: The largest ``--action-noise`` (a standard deviation of the applied action, in the action's
#: units): at 0.018 no weld of ``dagger_mpc`` outlives the start-up window (docs/benchmark.md,
#: "Exploration the speed band survives"), so the bound leaves room and refuses nonsense.
MAX_ACTION_NOISE = 0.1
#: The episode's v_ref, which --band-relative weighs each state by (its channel's scale, "0.01 m/s").
V_REF_CHANNEL = OBS_CHANNEL_INDEX["v_ref"]
V_REF_SCALE_M_S = float(OBS_CHANNELS[V_REF_CHANNEL][3].split()[0])
#: The smallest scale of ``--asinh-scale`` (in the action's units), so a channel the expert
#: mostly leaves at zero is not compared on an infinitely steep scale.
MIN_ASINH_SCALE = 1e-6
#: Member i of an ensemble is initialised from seed + i * MEMBER_SEED_STRIDE.
MEMBER_SEED_STRIDE = 10_000
#: The observation normalisation's clip and epsilon (VecNormalize's defaults), saved with the run.
CLIP_OBS, OBS_EPSILON = 10.0, 1e-8


class _Obs:
    """Running observation statistics in VecNormalize's form (mean, var, count)."""

    def __init__(self, data: np.ndarray):
        self.mean = data.mean(axis=0).astype(np.float64)
        self.var = data.var(axis=0).astype(np.float64) + 1e-8  # a floor: no channel of zero spread
        self.count = float(len(data))


def _unclipped_base_action(rms: _Obs) -> None:
    """A residual's base-action inputs (the last three) normalised to a scale at which the
    whole action box fits inside the clip: the base's rare large actions, which the residual
    has to undo (the tuned controller's at the apex), lie beyond CLIP_OBS of their own
    standard deviations, and clipped there the learner could not see them."""
    rms.mean[-3:] = 0.0
    rms.var[-3:] = (1.0 / CLIP_OBS) ** 2 - OBS_EPSILON  # |a| <= 1 maps inside (-CLIP_OBS, CLIP_OBS)


def _normalize(obs: np.ndarray, rms: _Obs) -> np.ndarray:
    return normalize_observation(obs, rms.mean, rms.var, CLIP_OBS, OBS_EPSILON)


def _rollout(
    venv,
    expert,
    learner,
    memory,
    observer,
    beta: float,
    steps: int,
    rng: np.random.Generator,
    seed: int,
    action_noise: float = 0.0,
    base=None,
    residual_scale: float = 1.0,
):
    """The inputs (observation, filtered, and its History) of the states the mixed policy
    visits, and the expert's action in each. With ``action_noise`` > 0 the applied action is
    the mixed policy's plus N(0, action_noise²) per component, clipped to the action space
    (DART, Laskey et al. 2017): the rollouts visit the states just off the policy's path, and
    each is labelled with the expert's clean action there. With a ``base`` controller the
    learner is a residual on it: it reads the base's action after its other inputs, applies
    clip(base + residual_scale × its action), and each state is labelled with the learned
    action that applies the expert's (agents.policies.residual_target)."""
    memory.reset()
    obs, _ = venv.reset(seed=seed)
    start = np.ones(venv.num_envs, bool)
    xs, ys = [], []
    for _ in range(steps):
        expert_action, _ = expert.predict(obs, episode_start=start)
        base_action = None if base is None else base.predict(obs, episode_start=start)[0]
        seen = obs if observer is None else observer.features(obs, start)
        x = memory.features(seen, start)
        if base_action is not None:
            x = np.hstack([x, base_action])
        xs.append(x.copy())
        ys.append(
            expert_action.copy()
            if base_action is None
            else residual_target(base_action, expert_action, residual_scale)
        )
        action = expert_action
        if learner is not None:
            own = learner(x)
            if base_action is not None:
                own = compose_residual(base_action, own, residual_scale)
            use_expert = rng.random(venv.num_envs) < beta
            action = np.where(use_expert[:, None], expert_action, own).astype(np.float32)
        if action_noise > 0.0:
            noise = rng.normal(0.0, action_noise, action.shape)
            action = np.clip(action + noise, -1.0, 1.0).astype(np.float32)
        # The applied action, noise included, is what the History, the observer and the
        # measured expert's observer are told, as a robot's observer is told its commands.
        memory.push(seen, action)
        if observer is not None:
            observer.push(action)
        if not expert.oracle:
            expert.record_applied(action)
        obs, _, terminated, truncated, _ = venv.step(action)
        start = terminated | truncated
    return np.concatenate(xs), np.concatenate(ys)


def _model(
    seed: int,
    obs_space,
    history: int,
    history_actions: bool,
    activation: str = DEFAULT_ACTIVATION,
    residual: bool = False,
):
    """An SB3 PPO model whose policy takes the observation and its History (and, for a
    residual, the base's action after them)."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    act = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    past_actions = history if history_actions else 0
    low = np.concatenate([obs_space.low] * (history + 1) + [act.low] * past_actions)
    high = np.concatenate([obs_space.high] * (history + 1) + [act.high] * past_actions)
    inputs = gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
    if residual:
        inputs = with_base_action(inputs)

    class Shell(gym.Env):  # the spaces only: the model is fitted by regression, never stepped
        observation_space, action_space = inputs, act

    layer = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[activation]
    kwargs = {"net_arch": NET_ARCH, "activation_fn": layer}
    return PPO("MlpPolicy", Shell(), seed=seed, learning_rate=LR_START, policy_kwargs=kwargs)


def sample_weights(
    x: np.ndarray,
    apex_weight: float,
    start_weight: float,
    band_relative: bool = False,
    start_window_s: float = START_WINDOW_S,
) -> np.ndarray | None:
    """Per-sample weights of a refit, mean 1: ``apex_weight`` for the states whose heading
    channel is within APEX_WINDOW of the apex's (APEX_HEADING), times ``start_weight`` for
    the states within ``start_window_s`` of the episode's start (the elapsed-time channel), times,
    with ``band_relative``, 1 / v_ref² of the state's episode (the v_ref channel); None when
    every state weighs alike."""
    if apex_weight == 1.0 and start_weight == 1.0 and not band_relative:
        return None
    near = np.abs(x[:, HEADING_CHANNEL] - APEX_HEADING) < APEX_WINDOW
    early = x[:, ELAPSED_CHANNEL] * ELAPSED_SCALE_S < start_window_s
    w = np.where(near, apex_weight, 1.0) * np.where(early, start_weight, 1.0)
    if band_relative:
        # An error in a wheel-acceleration command gives the same weld-speed error at any
        # v_ref, while the band is ±10% of v_ref: weigh the squared error by the band's 1/v_ref².
        w = w / np.square(x[:, V_REF_CHANNEL].astype(np.float64) * V_REF_SCALE_M_S)
    return (w / w.mean()).astype(np.float32)


def apex_weights(x: np.ndarray, apex_weight: float) -> np.ndarray | None:
    """:func:`sample_weights` with the apex's weight alone."""
    return sample_weights(x, apex_weight, 1.0)


def _fit(
    policy,
    x: np.ndarray,
    y: np.ndarray,
    epochs: int,
    rng: np.random.Generator,
    lr_end: float = LR_END,
    lr_start: float = LR_START,
    sample_weight: np.ndarray | None = None,
    asinh_scale: float | None = None,
    asinh_mix: float = 1.0,
) -> float:
    """Regression of the policy's mean action on the expert's, each action weighted by the
    inverse of its spread in the data (the slider input varies less than the wheels'), each
    sample by ``sample_weight`` (mean 1; None: all alike); the learning rate decays linearly
    from ``lr_start`` to ``lr_end`` over the epochs. With ``asinh_scale`` F both actions are
    compared on the scale asinh(a / s), s = F × the channel's median |expert action|
    (:func:`asinh_scales`): the apex's saturated reversals no longer outweigh the small
    corrections of the approach to it, where the speed band is lost. ``asinh_mix`` m < 1 keeps
    (1 - m) of the plain comparison beside m of that one, each weighted by its own spread."""
    import torch

    opt = policy.optimizer
    xt = torch.as_tensor(x)
    scales = None if asinh_scale is None else asinh_scales(y, asinh_scale).astype(y.dtype)
    scale = None if scales is None else torch.as_tensor(scales)

    def compare(a: Any) -> Any:
        return a if scale is None else torch.asinh(a / scale)

    y_compared = y if scales is None else np.arcsinh(y / scales)
    yt = torch.as_tensor(y_compared)
    st = None if sample_weight is None else torch.as_tensor(sample_weight)[:, None]
    weight = _spread_weight(y_compared)
    # The plain comparison beside the asinh one: (targets, weight), or None.
    plain = (torch.as_tensor(y), _spread_weight(y)) if scales is not None and asinh_mix < 1.0 else None
    batches = -(-len(x) // 512)
    total, done = epochs * batches, 0
    loss_value = 0.0
    for _ in range(epochs):
        order = torch.as_tensor(rng.permutation(len(x)))
        for i in range(0, len(x), 512):
            for group in opt.param_groups:
                group["lr"] = lr_start + (lr_end - lr_start) * done / max(total - 1, 1)
            batch = order[i : i + 512]
            action = policy.get_distribution(xt[batch]).distribution.mean
            err = ((compare(action) - yt[batch]) ** 2) * weight
            if plain is not None:
                y_plain, plain_weight = plain
                err = asinh_mix * err + (1.0 - asinh_mix) * ((action - y_plain[batch]) ** 2) * plain_weight
            loss = (err if st is None else err * st[batch]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_value = float(loss.detach())
            done += 1
    return loss_value


def _spread_weight(y: np.ndarray) -> Any:
    """Each action channel's weight in a refit: the inverse of its squared spread in ``y``."""
    import torch

    return torch.as_tensor(1.0 / (y.std(axis=0) + 1e-3) ** 2, dtype=torch.float32)


def asinh_scales(y: np.ndarray, factor: float) -> np.ndarray:
    """Per action channel, ``factor`` × its median |expert action| in ``y`` (floored at
    MIN_ASINH_SCALE): the size below which ``--asinh-scale`` counts an error absolutely."""
    return np.maximum(factor * np.median(np.abs(y), axis=0), MIN_ASINH_SCALE)


def _counts(num_envs: int, sets: tuple[tuple[float, dict[str, Any]], ...]) -> list[int]:
    counts = [max(1, round(share * num_envs)) for share, _ in sets]
    counts[0] += num_envs - sum(counts)
    return counts


def _split(num_envs: int, sets: tuple[tuple[float, dict[str, Any]], ...]) -> list[int]:
    """Envs per rollout set: their shares, at least one each."""
    counts = _counts(num_envs, sets)
    if counts[0] < 1:
        fewest = next(n for n in range(len(sets), 1000) if _counts(n, sets)[0] >= 1)
        raise ValueError(
            f"num_envs must be at least {fewest} (at least one env per rollout set, at their shares), "
            f"got {num_envs}"
        )
    return counts


def rollout_envs(distribution: str, num_envs: int) -> list[Any]:
    """One single-threaded CornerTurn-v3 vector env per rollout set of the distribution, in
    the policy's interface, the envs split by the sets' shares (same-step autoreset)."""
    import latticeweld as lw
    from gymnasium.vector import AutoresetMode

    train_options, sets = DISTRIBUTIONS[distribution]
    return [
        lw.CornerTurnVectorEnv(
            num_envs=n,
            num_threads=1,
            task="corner_turn_v3",
            autoreset_mode=AutoresetMode.SAME_STEP,
            **INTERFACE,
            **{**train_options, **extra},  # a set's options replace the distribution's
        )
        for n, (_, extra) in zip(_split(num_envs, sets), sets, strict=True)
    ]


def imitate(
    seed: int = 0,
    rounds: int = 10,
    num_envs: int = 32,
    steps: int = 1500,
    epochs: int = 15,
    val_episodes: int = 32,
    out: Path | None = None,
    export: bool | str = False,
    distribution: str = DEFAULT_DISTRIBUTION,
    history: int = DEFAULT_HISTORY,
    history_actions: bool = True,
    lr_end: float = LR_END,
    wheel_speed_filter: float | None = None,
    lr_decay: float = 1.0,
    expert: str = DEFAULT_EXPERT,
    estimated_pose: bool = False,
    ensemble: int = 1,
    apex_weight: float = 1.0,
    activation: str = DEFAULT_ACTIVATION,
    start_weight: float = 1.0,
    action_noise: float = 0.0,
    band_relative: bool = False,
    asinh_scale: float | None = None,
    asinh_mix: float = 1.0,
    select_without: tuple[str, ...] = (),
    vertex_steps: bool = False,
    start_window_s: float = START_WINDOW_S,
    residual: str | None = None,
    residual_scale: float = 1.0,
) -> Path:
    import latticeweld as lw
    import torch

    from agents.policies import Ensemble, History, LearnedPolicy, ObserverSettings, member_file

    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"distribution must be one of {sorted(DISTRIBUTIONS)}, got {distribution!r}")
    if estimated_pose and wheel_speed_filter is None:
        raise ValueError(
            "invalid estimated_pose = True: it reads the observer's pose, so it needs wheel_speed_filter"
        )
    if vertex_steps and wheel_speed_filter is None:
        raise ValueError(
            "invalid vertex_steps = True: it reads the observer's pose, so it needs wheel_speed_filter"
        )
    oracle, expert_settings = expert_of(expert)
    if isinstance(ensemble, bool) or not isinstance(ensemble, int) or ensemble < 1:
        raise ValueError(f"invalid ensemble = {ensemble!r}: valid values are integers >= 1")
    if not apex_weight >= 1.0:
        raise ValueError(f"invalid apex_weight = {apex_weight}: valid values are >= 1 (1: every state alike)")
    if not start_weight >= 1.0:
        raise ValueError(
            f"invalid start_weight = {start_weight}: valid values are >= 1 (1: every state alike)"
        )
    if not 0.0 < start_window_s <= MAX_START_WINDOW_S:
        raise ValueError(
            f"invalid start_window_s = {start_window_s}: valid values are in (0, {MAX_START_WINDOW_S:g}] s"
        )
    if start_window_s != START_WINDOW_S and start_weight == 1.0:
        raise ValueError(
            f"invalid start_window_s = {start_window_s}: it sets the window start_weight weighs, "
            "so it needs start_weight > 1"
        )
    if activation not in ACTIVATIONS:
        raise ValueError(f"invalid activation = {activation!r}: valid values are {list(ACTIVATIONS)}")
    if not 0.0 <= action_noise <= MAX_ACTION_NOISE:
        raise ValueError(
            f"invalid action_noise = {action_noise}: valid range is [0, {MAX_ACTION_NOISE}] "
            "(a standard deviation in the action's units; 0: no noise)"
        )
    if asinh_scale is not None and not (np.isfinite(asinh_scale) and asinh_scale > 0.0):
        raise ValueError(
            f"invalid asinh_scale = {asinh_scale}: valid values are finite and > 0 "
            "(a factor of each action channel's median |expert action|; None: actions compared as they are)"
        )
    if not 0.0 < asinh_mix <= 1.0 or (asinh_mix != 1.0 and asinh_scale is None):
        raise ValueError(
            f"invalid asinh_mix = {asinh_mix}: valid range is (0, 1], and a value below 1 needs "
            "asinh_scale (the share of the asinh comparison beside the plain one)"
        )
    unknown = [c for c in select_without if c not in VALIDATION]
    repeated = len(set(select_without)) != len(select_without)
    if unknown or repeated or len(set(select_without)) >= len(VALIDATION):
        raise ValueError(
            f"invalid select_without = {list(select_without)}: valid values are distinct validation "
            f"cases, at least one left to select by, of {list(VALIDATION)}"
        )
    if not 0 < lr_decay <= 1:
        raise ValueError(f"invalid lr_decay = {lr_decay}: valid values are in (0, 1]")
    check_residual(residual, residual_scale)
    if residual is None and residual_scale != 1.0:
        raise ValueError(
            f"invalid residual_scale = {residual_scale}: it scales the correction of a residual, "
            "so it needs residual"
        )
    train_options, sets = DISTRIBUTIONS[distribution]
    validation = {**VALIDATION, "distribution": train_options}
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    venvs = rollout_envs(distribution, num_envs)
    experts = [lw.MpcPolicy(v, oracle=oracle, settings=expert_settings) for v in venvs]
    bases = [None if residual is None else lw.AnalyticPolicy(cast(Any, residual), v) for v in venvs]
    observing = (
        None
        if wheel_speed_filter is None
        else ObserverSettings(wheel_speed_filter, estimated_pose, vertex_steps)
    )
    # The learner's inputs: the observation, then the observer's features.
    inputs_space = venvs[0].single_observation_space
    if observing is not None:
        inputs_space = observing.predictor(venvs[0]).space(inputs_space)
    # Member 0 has the run's seed (an ensemble of one is the single policy); member i > 0 its own.
    members = [
        _model(
            seed + MEMBER_SEED_STRIDE * i,
            inputs_space,
            history,
            history_actions,
            activation,
            residual is not None,
        )
        for i in range(ensemble)
    ]
    acting = members[0] if ensemble == 1 else Ensemble(members)
    out = Path(out or next_run_dir(Path("runs") / "dagger_mpc", "ppo", ENV_ID))
    model_file, params = run_files(out, ENV_ID)
    params.mkdir(parents=True, exist_ok=True)

    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    rms: _Obs | None = None
    log: list[dict[str, Any]] = []
    best: tuple[tuple[float, float], int] = ((-1.0, -1.0), -1)
    for k in range(rounds):
        learner = None
        if k > 0 and rms is not None:
            frozen = rms

            def learner(x: np.ndarray, frozen: _Obs = frozen) -> np.ndarray:
                action, _ = acting.predict(_normalize(x, frozen), deterministic=True)
                return np.clip(action, -1.0, 1.0).astype(np.float32)

        beta = 0.5**k
        for j, (venv, teacher, base) in enumerate(zip(venvs, experts, bases, strict=True)):
            memory = History(history, history_actions)
            observer = None if observing is None else observing.predictor(venv)
            x, y = _rollout(
                venv,
                teacher,
                learner,
                memory,
                observer,
                beta,
                steps,
                rng,
                seed * 1000 + 100 * j + k,
                action_noise,
                base,
                residual_scale,
            )
            xs.append(x)
            ys.append(y)
        data_x, data_y = np.concatenate(xs), np.concatenate(ys)
        if rms is None:
            rms = _Obs(data_x)
            if residual is not None:
                _unclipped_base_action(rms)
        # Round k's refit starts at LR_START * lr_decay**k (not below lr_end): later rounds refine
        # the fit to the aggregated data instead of restarting it from a large step.
        lr_start = max(LR_START * lr_decay**k, lr_end)
        inputs = _normalize(data_x, rms)
        sample_weight = sample_weights(data_x, apex_weight, start_weight, band_relative, start_window_s)
        # The members' mean loss (each fitted in its own order of the same data).
        fits = [
            _fit(
                m.policy, inputs, data_y, epochs, rng, lr_end, lr_start, sample_weight, asinh_scale, asinh_mix
            )
            for m in members
        ]
        loss = float(np.mean(fits))
        predictor = LearnedPolicy(
            model=acting,
            obs_rms=rms,
            env_kwargs=INTERFACE,
            history=history,
            history_actions=history_actions,
            wheel_speed_filter=wheel_speed_filter,
            estimated_pose=estimated_pose,
            vertex_steps=vertex_steps,
            residual=residual,
            residual_scale=residual_scale,
        )
        rates = validation_rates(predictor, validation, val_episodes)
        score = selection_score(rates, select_without)
        log.append(
            {
                "round": k,
                "samples": len(data_x),
                "loss": loss,
                "wall_s": round(time.perf_counter() - t0, 1),
                **rates,
            }
        )
        print(
            f"round {k}: {len(data_x)} samples, loss {loss:.4f}, acceptable "
            + ", ".join(f"{n} {r:.0%}" for n, r in rates.items())
        )
        if score > best[0]:
            best = (score, k)
            members[0].save(model_file)
            for i, member in enumerate(members[1:], start=1):
                member.save(member_file(params, i))
            _save_stats(rms, params / "vecnormalize.json")
    wall = time.perf_counter() - t0
    meta = {
        "agent": "dagger_mpc" if residual is None else f"dagger_residual_{residual}",
        "algo": "ppo",
        "env_id": ENV_ID,
        "seed": seed,
        "rounds": rounds,
        "selected_round": best[1],
        "selected_validation": log[best[1]],
        "history": log,
        "wall_time_s": round(wall, 1),
        "torch_threads": 1,
        "config": {
            "expert": expert,
            "env_kwargs": INTERFACE,
            "distribution": distribution,
            "train_options": train_options,
            "train_sets": [{"share": share, **extra} for share, extra in sets],
            "history": history,
            "history_actions": history_actions,
            "wheel_speed_filter": wheel_speed_filter,
            "estimated_pose": estimated_pose,
            "vertex_steps": vertex_steps,
            "learning_rate": [LR_START, lr_end],
            "lr_decay": lr_decay,
            "net_arch": NET_ARCH,
            "activation": activation,
            "ensemble": ensemble,
            "apex_weight": apex_weight,
            "start_weight": start_weight,
            "start_window_s": start_window_s,
            "action_noise": action_noise,
            "band_relative": band_relative,
            "asinh_scale": asinh_scale,
            "asinh_mix": asinh_mix,
            "select_without": list(select_without),
            "residual": residual,
            "residual_scale": residual_scale,
            "normalize": {},
        },
        "command": (
            f"python -m agents.imitate --seed {seed} --distribution {distribution} --history {history}"
            + ("" if rounds == 10 else f" --rounds {rounds}")
            + ("" if history_actions else " --no-history-actions")
            + ("" if lr_end == LR_END else f" --lr-end {lr_end}")
            + ("" if lr_decay == 1.0 else f" --lr-decay {lr_decay}")
            + ("" if wheel_speed_filter is None else f" --wheel-speed-filter {wheel_speed_filter}")
            + (" --estimated-pose" if estimated_pose else "")
            + (" --vertex-steps" if vertex_steps else "")
            + ("" if expert == DEFAULT_EXPERT else f" --expert {expert}")
            + ("" if ensemble == 1 else f" --ensemble {ensemble}")
            + ("" if apex_weight == 1.0 else f" --apex-weight {apex_weight:g}")
            + ("" if activation == DEFAULT_ACTIVATION else f" --activation {activation}")
            + ("" if start_weight == 1.0 else f" --start-weight {start_weight:g}")
            + ("" if start_window_s == START_WINDOW_S else f" --start-window {start_window_s:g}")
            + ("" if action_noise == 0.0 else f" --action-noise {action_noise:g}")
            + (" --band-relative" if band_relative else "")
            + ("" if asinh_scale is None else f" --asinh-scale {asinh_scale:g}")
            + ("" if asinh_mix == 1.0 else f" --asinh-mix {asinh_mix:g}")
            + ("" if not select_without else " --select-without " + " ".join(select_without))
            + ("" if residual is None else f" --residual {residual}")
            + ("" if residual_scale == 1.0 else f" --residual-scale {residual_scale:g}")
        ),
        "machine": "x86_64, 2 cores",
    }
    (params / "meta.json").write_text(json.dumps(meta, indent=1, default=str))
    print(
        f"{meta['agent']} seed {seed}: {rounds} rounds in {wall:.0f} s; selected round {best[1]} "
        f"(validation acceptable rate{' without ' + ', '.join(select_without) if select_without else ''}: "
        f"worst case {best[0][0]:.0%}, mean {best[0][1]:.0%}); saved to {out}"
    )
    for venv in venvs:
        venv.close()
    write_card(out)
    if export:
        _export(out, "dagger_mpc" if export is True else str(export))
    return out


def _save_stats(rms: _Obs, path: Path) -> None:
    class _Shell:  # VecNormalize's attributes, as save_vecnormalize_json reads them
        obs_rms = rms
        clip_obs = CLIP_OBS
        epsilon = OBS_EPSILON

    save_vecnormalize_json(_Shell, path)


def _export(run: Path, agent: str = "dagger_mpc") -> Path:
    import shutil

    if agent not in IMITATED:
        raise ValueError(f"invalid export = {agent!r}: valid values are {list(IMITATED)}")
    dest = imitated_dir(agent)
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(run, dest)
    # The shipped copy is that agent: its meta and card say so.
    meta_file = run_files(dest)[1] / "meta.json"
    meta = json.loads(meta_file.read_text())
    meta["agent"] = agent
    meta_file.write_text(json.dumps(meta, indent=1, default=str))
    write_card(dest)
    print(f"exported {run} to {dest}")
    return dest


def write_card(run: Path) -> Path:
    """The run's card at the end of training (README.md): :func:`card_text`. A shipped run's
    card adds its evaluation (``python -m agents.model_card``)."""
    meta = json.loads((run_files(Path(run))[1] / "meta.json").read_text())
    card = Path(run) / "README.md"
    card.write_text(card_text(meta))
    return card


def _activation_text(meta: dict[str, Any]) -> str:
    return f", {meta['config'].get('activation', DEFAULT_ACTIVATION)}"


def card_text(meta: dict[str, Any]) -> str:
    """An imitation run's recipe, from its meta.json, and every round's validation
    acceptable-weld rates, the selected round marked."""
    # The cases the run was validated on, in VALIDATION's order.
    cases = [c for c in VALIDATION if c in meta["history"][0]]
    expert = meta["config"].get("expert", DEFAULT_EXPERT)  # runs before the option: the oracle
    base = expert.partition(":")[0]
    lines = [
        f"# {meta.get('agent', 'dagger_mpc')} (seed {meta['seed']}) on {meta['env_id']}",
        "",
        f"DAgger from `{expert}` ({EXPERT_TEXT[base]}"
        + ("" if base == expert else ", with the settings after the colon (latticeweld.spec.MPC_SETTINGS)")
        + ") onto "
        + (
            f"an ensemble of {size} observation-only PPO policies acting with their mean action "
            f"(each an MLP {meta['config']['net_arch']}{_activation_text(meta)}, computed-torque actions; "
            "member 0 is the zip, "
            "the others `member_<i>.zip` beside meta.json)"
            if (size := meta["config"].get("ensemble", 1)) > 1
            else f"an observation-only PPO policy (MLP {meta['config']['net_arch']}{_activation_text(meta)}, "
            "computed-torque actions)"
        )
        + f"; `{meta['command']}`, "
        f"{meta['wall_time_s']} s on {meta['machine']}. Training distribution: "
        f"`{meta['config']['train_options']}`, in rollout sets (share of the envs, options on top) "
        f"`{meta['config'].get('train_sets', [{'share': 1.0}])}`."
        + (
            " It reads its observations through the MPC's observer "
            "(`agents.policies.ObservationPredictor`): "
            f"the wheel speeds filtered (gain {gain}), the weld speed recomputed from them, and on a robot "
            "with a measurement delay every channel predicted over the delay"
            + (
                "; the pose sensors' channels read from the observer's EKF pose"
                if meta["config"].get("estimated_pose")
                else ""
            )
            + (
                "; after the channels, the control steps at v_ref its estimated tip is short of the "
                "corner's vertex."
                if meta["config"].get("vertex_steps")
                else "."
            )
            if (gain := meta["config"].get("wheel_speed_filter")) is not None
            else ""
        )
        + (
            f" Every applied rollout action carries N(0, {noise:g}²) noise per component, the labels "
            "the expert's clean actions (DART)."
            if (noise := meta["config"].get("action_noise", 0.0))
            else ""
        )
        + (
            " Each state weighs 1/v_ref² of its episode in the refits (errors against the speed band)."
            if meta["config"].get("band_relative")
            else ""
        )
        + (
            f" The refits compare actions on the scale asinh(a / s), s = {scale:g} × each channel's "
            "median |expert action|"
            + (
                f" ({mix:g} of the loss; the plain comparison the rest)."
                if (mix := meta["config"].get("asinh_mix", 1.0)) != 1.0
                else "."
            )
            if (scale := meta["config"].get("asinh_scale")) is not None
            else ""
        )
        + (
            f" The policy is a residual on the `{base_controller}` controller: it reads the base's "
            f"action after its other inputs, applies clip(base + "
            f"{meta['config'].get('residual_scale', 1.0):g} × its action), and is fitted to the action "
            "that applies the expert's."
            if (base_controller := meta["config"].get("residual")) is not None
            else ""
        ),
        "",
        "Validation acceptable-weld rate per round (v3 completion; seeds 20000+, not the benchmark's); "
        "the selected round is the best worst case, then the best mean, over the cases"
        + (f" but {', '.join(left)}" if (left := meta["config"].get("select_without")) else "")
        + ":",
        "",
    ]
    rows = []
    for h in meta["history"]:
        mark = " (selected)" if h["round"] == meta["selected_round"] else ""
        rows.append([f"{h['round']}{mark}", h["samples"], *(f"{h[c]:.0%}" for c in cases)])
    lines += markdown.table(["round", "samples", *cases], rows)
    return "\n".join(lines) + "\n"


def report(runs: list[Path]) -> str:
    """A markdown table of DAgger runs, one row per run from its meta.json: the selected
    round, its validation per case, the first round at >= 95% nominal and the wall time."""
    metas = [json.loads((run_files(Path(run))[1] / "meta.json").read_text()) for run in runs]
    # The cases of every run, in VALIDATION's order ("—" where a run was not validated on one).
    cases = [c for c in VALIDATION if any(c in m["selected_validation"] for m in metas)]
    rows = []
    for meta in metas:
        sel = meta["selected_validation"]
        first = next((h for h in meta["history"] if h["nominal"] >= 0.95), None)
        nominal = [f"{h['nominal']:.0%}" for h in meta["history"]]
        rows.append(
            f"| {meta['seed']} | {meta['selected_round']} | "
            + " / ".join(f"{100 * sel[c]:.0f}" if c in sel else "—" for c in cases)
            + f" | {', '.join(nominal)} | "
            + (f"{first['round']} ({first['wall_s']:.0f})" if first else "never")
            + f" | {meta['wall_time_s']:.0f} |"
        )
    head = [
        "| seed | selected round | validation (%): " + " / ".join(cases) + " | nominal per round "
        "| first round ≥ 95% nominal (wall s) | wall s |",
        "|---|---|---|---|---|---|",
    ]
    return "\n".join(head + rows)


def validation_rates(policy: Any, cases: dict[str, dict[str, Any]], episodes: int) -> dict[str, float]:
    """The acceptable-weld rate per validation case on its first ``episodes`` validation
    episodes (seeds 20000+)."""
    from agents.evaluate import evaluate, summarize
    from agents.scenarios import VALIDATION_SEED_BASE

    return {
        name: summarize(evaluate(policy, options, episodes, ENV_ID, seed_base=VALIDATION_SEED_BASE))[
            "acceptable_rate"
        ]
        for name, options in cases.items()
    }


def selection_score(rates: dict[str, float], select_without: Any = ()) -> tuple[float, float]:
    """The rounds' selection rule: the worst case first, then the mean, over the validation
    cases but ``select_without``'s (validated and logged all the same)."""
    kept = [r for name, r in rates.items() if name not in select_without]
    return min(kept), float(np.mean(kept))


def revalidate(run: Path, episodes: int) -> dict[str, float]:
    """A finished run's acceptable-weld rate per validation case, on ``episodes`` validation
    episodes per case: the training's validation (seeds 20000+ and the run's own training
    distribution), so at the run's own ``--val-episodes`` it is its selected round's, and at
    more episodes a superset of those seeds."""
    from agents.policies import load_policy

    meta = json.loads((run_files(Path(run))[1] / "meta.json").read_text())
    if "train_options" not in meta["config"]:
        raise ValueError(
            f"invalid run = {str(run)!r}: its meta.json has no train_options (a run of an older "
            "agents.imitate), so its training distribution cannot be validated"
        )
    # JSON stores the drawn ranges as lists; the envs take them as pairs.
    train_options = {
        k: tuple(v) if isinstance(v, list) else v for k, v in meta["config"]["train_options"].items()
    }
    cases = {**VALIDATION, "distribution": train_options}
    validated = {name: options for name, options in cases.items() if name in meta["selected_validation"]}
    return validation_rates(load_policy(str(run)), validated, episodes)


def validation_table(runs: list[Path], episodes: int) -> str:
    """A markdown table of finished runs re-validated on ``episodes`` episodes per case
    (:func:`revalidate`), best first by the rounds' selection rule: the worst case, then the
    mean, over the cases but each run's ``--select-without``. It ranks runs whose selected
    rounds tie on the training's validation."""
    scored = []
    for run in runs:
        meta = json.loads((run_files(Path(run))[1] / "meta.json").read_text())
        rates = revalidate(run, episodes)
        score = selection_score(rates, meta["config"].get("select_without", []))
        scored.append((score, str(run), meta, rates))
    scored.sort(key=lambda s: s[0], reverse=True)
    cases = [c for c in VALIDATION if any(c in s[3] for s in scored)]
    rows = [
        [
            run,
            meta["seed"],
            meta["selected_round"],
            *(f"{100 * rates[c]:.0f}" if c in rates else "—" for c in cases),
            f"{100 * worst:.1f}",
            f"{100 * mean:.2f}",
        ]
        for (worst, mean), run, meta, rates in scored
    ]
    head = ["run", "seed", "selected round", *cases, "worst case (%)", "mean (%)"]
    return f"{episodes} validation episodes per case (seeds 20000+), best first:\n\n" + "\n".join(
        markdown.table(head, rows)
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m agents.imitate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=non_negative_int, default=0, help="training seed (default 0)")
    ap.add_argument("--rounds", type=positive_int, default=10, help="DAgger rounds (default 10)")
    ap.add_argument("--envs", type=positive_int, default=32, help="envs per rollout (default 32)")
    ap.add_argument(
        "--steps",
        type=positive_int,
        default=1500,
        help="steps per round and env (default 1500: whole episodes)",
    )
    ap.add_argument(
        "--val-episodes", type=positive_int, default=32, help="validation episodes per case (default 32)"
    )
    ap.add_argument(
        "--distribution",
        choices=sorted(DISTRIBUTIONS),
        default=DEFAULT_DISTRIBUTION,
        help=f"training distribution (default {DEFAULT_DISTRIBUTION})",
    )
    ap.add_argument(
        "--history",
        type=non_negative_int,
        default=DEFAULT_HISTORY,
        help=f"past observations and actions the policy sees (default {DEFAULT_HISTORY})",
    )
    ap.add_argument(
        "--no-history-actions",
        action="store_true",
        help="the history holds past observations only, not the actions applied",
    )
    ap.add_argument(
        "--lr-end",
        type=positive_float,
        default=LR_END,
        help=f"learning rate at the end of each refit, from {LR_START} (default {LR_END}; "
        f"{LR_START}: constant)",
    )
    ap.add_argument(
        "--lr-decay",
        type=unit_interval,
        default=1.0,
        metavar="FACTOR",
        help=f"round k's refit starts at {LR_START} * FACTOR**k, not below the end rate "
        "(default 1: every refit starts at the same rate)",
    )
    ap.add_argument(
        "--wheel-speed-filter",
        type=unit_interval,
        default=None,
        metavar="GAIN",
        help="read the observations through the MPC's observer (agents.policies.ObservationPredictor), "
        "its wheel-speed filter at this gain per step (the MPC's is 0.25; default: the raw observations)",
    )
    ap.add_argument(
        "--estimated-pose",
        action="store_true",
        help="with --wheel-speed-filter: the pose sensors' channels (seam, proximity, rear, heading) "
        "read from the observer's EKF pose, as the MPC plans from it",
    )
    ap.add_argument(
        "--vertex-steps",
        action="store_true",
        help="with --wheel-speed-filter: one more input, the control steps at v_ref the observer's "
        "estimated torch tip is short of the corner's vertex along the seam (negative past it)",
    )
    ap.add_argument(
        "--expert",
        default=DEFAULT_EXPERT,
        metavar="{" + ",".join(EXPERTS) + "}[:SETTING=VALUE,...]",
        help=f"the MPC variant that labels the states, optionally with MPC settings "
        f"(latticeweld.spec.MPC_SETTINGS), e.g. mpc:w_speed=15 (default {DEFAULT_EXPERT})",
    )
    ap.add_argument(
        "--ensemble",
        type=positive_int,
        default=1,
        metavar="K",
        help="fit K policies (initialised from their own seeds) to the same data each round and act "
        "with their mean action (agents.policies.Ensemble; default 1: one policy)",
    )
    ap.add_argument(
        "--apex-weight",
        type=positive_float,
        default=1.0,
        metavar="W",
        help="weigh the states near the corner's apex (heading within "
        f"{APEX_WINDOW:g} of {APEX_HEADING:g} x pi/2) W times the others in each refit (default 1)",
    )
    ap.add_argument(
        "--start-weight",
        type=positive_float,
        default=1.0,
        metavar="W",
        help="weigh the states of each episode's first seconds (--start-window; where a rolling "
        "start leaves the speed band) W times the others in each refit (default 1)",
    )
    ap.add_argument(
        "--start-window",
        type=positive_float,
        default=START_WINDOW_S,
        metavar="S",
        help=f"the start window --start-weight weighs, s of elapsed time (default {START_WINDOW_S:g}; "
        f"at most {MAX_START_WINDOW_S:g})",
    )
    ap.add_argument(
        "--action-noise",
        type=float,
        default=0.0,
        metavar="STD",
        help="add N(0, STD^2) to every applied action of the rollouts, the labels staying the expert's "
        f"clean actions (DART; in the action's units, at most {MAX_ACTION_NOISE:g}; default 0: none)",
    )
    ap.add_argument(
        "--band-relative",
        action="store_true",
        help="weigh each state by 1/v_ref^2 of its episode in each refit, so an action error counts "
        "against that episode's weld-speed band (+-10%% of v_ref)",
    )
    ap.add_argument(
        "--asinh-scale",
        type=positive_float,
        default=None,
        metavar="F",
        help="compare the learner's and the expert's actions on the scale asinh(a / s) in each refit, "
        "s = F x each channel's median |expert action|, so the small corrections count as much as "
        "the apex's large inputs (default: compared as they are)",
    )
    ap.add_argument(
        "--asinh-mix",
        type=float,
        default=1.0,
        metavar="M",
        help="with --asinh-scale: the asinh comparison's share of the loss, the plain comparison "
        "the rest (in (0, 1]; default 1: the asinh comparison alone)",
    )
    ap.add_argument(
        "--select-without",
        nargs="+",
        choices=list(VALIDATION),
        default=[],
        metavar="CASE",
        help="validation cases left out of the round selection's worst case and mean (still "
        f"validated and logged; one or more of {list(VALIDATION)}; default: none)",
    )
    ap.add_argument(
        "--residual",
        choices=RESIDUAL_BASES,
        default=None,
        help="learn a residual on this analytic controller: the policy applies clip(base + "
        "residual_scale x its action), and is fitted to the action that applies the expert's "
        "(default: none, the policy acts alone)",
    )
    ap.add_argument(
        "--residual-scale",
        type=positive_float,
        default=1.0,
        metavar="K",
        help="the residual's scale K in (0, 2] (default 1; needs --residual)",
    )
    ap.add_argument(
        "--activation",
        choices=ACTIVATIONS,
        default=DEFAULT_ACTIVATION,
        help=f"the MLP's hidden activation (default {DEFAULT_ACTIVATION}, SB3's)",
    )
    ap.add_argument("--out", type=Path, default=None, help="run directory (default runs/dagger_mpc/...)")
    ap.add_argument(
        "--export",
        nargs="?",
        const="dagger_mpc",
        choices=list(IMITATED),
        default=None,
        metavar="AGENT",
        help=f"ship the run as this agent (one of {list(IMITATED)}; default dagger_mpc)",
    )
    ap.add_argument(
        "--export-run",
        type=Path,
        metavar="RUN",
        help="only ship a finished run as the --export agent",
    )
    ap.add_argument("--card", type=Path, metavar="RUN", help="only write the model card of a run")
    ap.add_argument("--report", type=Path, nargs="+", metavar="RUN", help="only print a table of runs")
    ap.add_argument(
        "--validate",
        type=Path,
        nargs="+",
        metavar="RUN",
        help="only re-validate finished runs on --val-episodes episodes per case and rank them by the "
        "rounds' selection rule (to choose between runs whose selected rounds tie)",
    )
    a = ap.parse_args(argv)
    if a.report:
        print(report(a.report))
        return
    if a.validate:
        print(validation_table(a.validate, a.val_episodes))
        return
    if a.card:
        print(write_card(a.card))
        return
    if a.export_run:
        _export(a.export_run, a.export or "dagger_mpc")
        return
    imitate(
        a.seed,
        a.rounds,
        a.envs,
        a.steps,
        val_episodes=a.val_episodes,
        out=a.out,
        export=a.export or False,
        distribution=a.distribution,
        history=a.history,
        history_actions=not a.no_history_actions,
        lr_end=a.lr_end,
        wheel_speed_filter=a.wheel_speed_filter,
        lr_decay=a.lr_decay,
        expert=a.expert,
        estimated_pose=a.estimated_pose,
        ensemble=a.ensemble,
        apex_weight=a.apex_weight,
        activation=a.activation,
        start_weight=a.start_weight,
        start_window_s=a.start_window,
        action_noise=a.action_noise,
        band_relative=a.band_relative,
        asinh_scale=a.asinh_scale,
        asinh_mix=a.asinh_mix,
        select_without=tuple(a.select_without),
        vertex_steps=a.vertex_steps,
        residual=a.residual,
        residual_scale=a.residual_scale,
    )


if __name__ == "__main__":
    run_command(main, "python -m agents.imitate")

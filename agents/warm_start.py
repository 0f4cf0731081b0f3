"""A fine-tuning's start (``init_policy``): the imitated policy it starts from, loaded and checked,
and its actor copied into the new PPO or SAC model.

PPO's actor is the init policy's own network (a Gaussian's mean), copied. SAC's actor squashes
its mean through tanh; a fine-tuning SAC uses :class:`agents.clipped_mean_sac.ClippedMeanSACPolicy`,
whose mean head undoes the squash inside the action box, so the same copy acts as the init
policy does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.common import DEFAULT_ENV


def load_init_policy(name: Any, env_id: str) -> Any:
    """The policy a fine-tuning starts from (``init_policy``): an imitated agent's name
    (``dagger_mpc``: its shipped run) or a run directory, loaded as a :class:`LearnedPolicy`.
    It must be an SB3 PPO policy of `env_id`'s task with one network, no history and no
    residual base."""
    from agents.common import IMITATED, imitated_dir
    from agents.policies import LearnedPolicy

    if not isinstance(name, str) or not name:
        raise ValueError(
            f"invalid init_policy = {name!r}: valid values are {sorted(IMITATED)} or a run directory"
        )
    path = imitated_dir(name) if name in IMITATED else Path(name)
    if not path.is_dir():
        raise ValueError(
            f"invalid init_policy = {name!r}: valid values are {sorted(IMITATED)} or a run directory "
            f"({path} is not one)"
        )
    policy = LearnedPolicy(path)
    own_env = policy.env_id or DEFAULT_ENV
    if own_env != env_id:
        raise ValueError(f"invalid init_policy = {name!r}: it acts on {own_env}, not on {env_id}")
    if (
        policy.meta.get("algo") != "ppo"
        or policy.history.depth
        or policy.meta["config"].get("ensemble", 1) != 1
    ):
        raise ValueError(
            f"invalid init_policy = {name!r}: valid policies are single PPO networks without a history"
        )
    if policy.residual is not None:
        raise ValueError(
            f"invalid init_policy = {name!r}: it corrects the {policy.residual!r} controller (residual), "
            "which a fine-tuning's network alone does not; valid policies act alone"
        )
    return policy


def init_policy_kwargs(init: Any, algo: str, asked: dict[str, Any]) -> dict[str, Any]:
    """The new model's ``policy_kwargs``: the init policy's network fixes the actor's layers
    and activation, and the config may set only what they do not fix (a SAC critic's ``qf``
    layers, the log-std). PPO takes its ``net_arch`` whole; SAC its ``pi`` layers."""
    fixed = dict(init.model.policy_kwargs)
    layers = list(fixed.pop("net_arch"))
    asked = dict(asked)
    if algo == "sac":
        arch = asked.pop("net_arch", {})
        if not isinstance(arch, dict) or list(arch.get("pi", layers)) != layers:
            raise ValueError(
                f"invalid policy_kwargs net_arch = {arch!r}: the actor's layers are the init_policy's, "
                f"{{pi: {layers}}}"
            )
        fixed["net_arch"] = {"pi": layers, "qf": list(arch.get("qf", layers))}
    else:
        fixed["net_arch"] = layers
    clash = sorted(k for k in asked if k in fixed and asked[k] != fixed[k])
    if clash:
        theirs = ", ".join(f"{k}: {fixed[k]!r}" for k in clash)
        raise ValueError(f"invalid policy_kwargs {clash}: the init_policy's are {{{theirs}}}")
    return {**fixed, **asked}


def warm_start_actor(model: Any, init: Any, log_std: float) -> None:
    """`model`'s actor set to `init`'s, its log-std to `log_std` in every state; the critic stays
    `model`'s own (an imitated policy's is untrained). PPO: the policy layers and action head
    copied. SAC (a :class:`ClippedMeanSACPolicy`): the same layers into its ``latent_pi`` and
    the head into its mean's linear layer; its log-std head is zero but for its bias."""
    import torch

    src, dst = init.model.policy, model.policy
    with torch.no_grad():
        if hasattr(dst, "actor"):
            from agents.clipped_mean_sac import ClippedMeanActor

            if not isinstance(dst.actor, ClippedMeanActor):
                raise ValueError("a SAC fine-tuning's policy must be a ClippedMeanSACPolicy")
            actor: Any = dst.actor  # mu is Sequential(Linear, InverseTanh); log_std a Linear
            actor.latent_pi.load_state_dict(src.mlp_extractor.policy_net.state_dict())
            actor.mu[0].load_state_dict(src.action_net.state_dict())
            actor.log_std.weight.zero_()
            actor.log_std.bias.fill_(log_std)
            return
        for a, b in (
            (src.mlp_extractor.policy_net, dst.mlp_extractor.policy_net),
            (src.action_net, dst.action_net),
        ):
            b.load_state_dict(a.state_dict())
        dst.log_std.fill_(log_std)

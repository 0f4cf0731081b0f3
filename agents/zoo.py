"""RL Zoo's scripts with the latticeweld envs registered.

    .venv/bin/python -m agents.zoo record_video --algo ppo --env LatticeWeld/CornerTurn-v1 \\
        -f agents/pretrained --exp-id 1 -n 1300 -o out/videos

It runs the script through :mod:`latticeweld.zoo` (the envs registered, which
``rl_zoo3.record_video`` and ``enjoy`` cannot do themselves).

``train`` through the shim also applies the config's training-only options
(``train_only_env_kwargs`` under ``latticeweld:``, such as the start-state curriculum) as
``agents.train`` does: to the training envs, not to RL Zoo's evaluation envs. It passes them
as ``--env-kwargs`` (with the section's own ``env_kwargs``) and the section's ``env_kwargs``
alone as ``--eval-env-kwargs``. A command line that sets either flag itself is run
unchanged. A config that starts from a policy (``init_policy``, as ``ppo_from_dagger``
does) is refused: RL Zoo would train it from scratch instead; ``python -m agents.train``
runs it.

    .venv/bin/python -m agents.zoo train --algo ppo --env LatticeWeld/CornerTurn-v2 \
        --gym-packages latticeweld -conf agents/configs/ppo.yml
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from agents.cli_args import run_command


def _flag_value(args: list[str], names: tuple[str, ...]) -> str | None:
    for i, a in enumerate(args):
        if a in names and i + 1 < len(args):
            return args[i + 1]
        for n in names:
            if a.startswith(n + "="):
                return a[len(n) + 1 :]
    return None


def _kwargs_args(flag: str, kwargs: dict[str, Any]) -> list[str]:
    # RL Zoo's StoreDict evaluates each "key:value" token, so values go in as Python literals.
    return [flag, *(f"{k}:{v!r}" for k, v in kwargs.items())]


def curriculum_args(args: list[str]) -> list[str]:
    """RL Zoo ``train`` arguments that give the training envs the config's training-only
    options and the evaluation envs the section's ``env_kwargs`` only (none when the config
    has no training-only options, or the arguments set either kwargs flag)."""
    from latticeweld.spec import TASK_BY_ID

    from agents.common import config_section

    if any(a.split("=")[0] in ("--env-kwargs", "--eval-env-kwargs") for a in args):
        return []
    conf, env_id = _flag_value(args, ("-conf", "--conf-file")), _flag_value(args, ("--env",))
    if conf is None or env_id is None:
        return []
    try:
        section = config_section(Path(conf), env_id)
    except ValueError:  # no section for this env: RL Zoo reports that itself
        return []
    train_only = dict(section.get("train_only_env_kwargs") or {})
    if not train_only:
        return []
    base = dict(section.get("env_kwargs") or {})
    evaluation = dict(base)
    if not evaluation and env_id in TASK_BY_ID:
        # RL Zoo evaluates with the training kwargs when the evaluation's are empty; the
        # registered time limit, given explicitly, changes nothing and keeps them apart.
        evaluation = {"max_episode_steps": TASK_BY_ID[env_id].max_episode_steps}
    training = _kwargs_args("--env-kwargs", {**base, **train_only})
    return training + _kwargs_args("--eval-env-kwargs", evaluation)


def init_policy_of(args: list[str]) -> str | None:
    """The ``init_policy`` of the config section RL Zoo ``train`` arguments name, if any."""
    from agents.common import config_section

    conf, env_id = _flag_value(args, ("-conf", "--conf-file")), _flag_value(args, ("--env",))
    if conf is None or env_id is None:
        return None
    try:
        return config_section(Path(conf), env_id).get("init_policy")
    except ValueError:
        return None


def main(argv: list[str] | None = None) -> None:
    from latticeweld.zoo import SCRIPTS, run

    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in SCRIPTS:
        sys.exit(f"usage: python -m agents.zoo {{{','.join(SCRIPTS)}}} [RL Zoo arguments]\n{__doc__}")
    script, rest = args[0], args[1:]
    if script == "train":
        start = init_policy_of(rest)
        if start is not None:
            sys.exit(
                f"invalid config: it starts from init_policy = {start!r}, which RL Zoo cannot do "
                "(it would train from scratch); run it with python -m agents.train --agent <agent>"
            )
        rest = rest + curriculum_args(rest)
    run(script, rest)


if __name__ == "__main__":
    run_command(main, "python -m agents.zoo")

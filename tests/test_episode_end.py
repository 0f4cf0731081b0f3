"""An episode's end info is the same whichever way the env is stepped: the single env, the
Gymnasium vector env (masked arrays) and the SB3 VecEnv (per-env dicts)."""

import latticeweld as lw
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from latticeweld._episode_end import EPISODE_END_KEYS

SEED = 7
# Episodes the tuned controller completes, and v3 episodes it fails under sensor noise (a
# welding tolerance breaks after start-up): both kinds of end are compared.
CASES = [
    ("corner_turn_v3", 0, {}),
    ("corner_turn_v2", 1, {}),
    ("corner_turn_v3", 2, {"noise": 1.0}),
    ("corner_turn_v3", 5, {"noise": 1.5}),
]


def _actions(task: str, seed: int, options: dict) -> tuple[list[np.ndarray], dict]:
    """The tuned controller's actions over one seeded episode, and the single env's end info."""
    env = lw.CornerTurnEnv(task=task, **options)
    obs, _ = env.reset(seed=seed)
    policy = lw.TunedPolicy(env)
    actions = []
    while True:
        a, _ = policy.predict(obs[None], episode_start=np.array([not actions]), deterministic=True)
        actions.append(a[0])
        obs, _, terminated, truncated, info = env.step(a[0])
        if terminated or truncated:
            return actions, info


@pytest.mark.parametrize(("task", "seed", "options"), CASES)
def test_the_single_env_the_vector_env_and_sb3_end_an_episode_with_the_same_info(task, seed, options):
    from latticeweld.sb3 import LatticeWeldVecEnv

    actions, single = _actions(task, seed, options)
    end = {k: single[k] for k in EPISODE_END_KEYS}

    vec = lw.CornerTurnVectorEnv(num_envs=2, task=task, autoreset_mode=AutoresetMode.SAME_STEP, **options)
    vec.reset(seed=[seed, seed + 100])
    for a in actions:
        *_, info = vec.step(np.stack([a, a]))
    final = info["final_info"]
    assert info["_final_info"][0] and all(final["_" + k][0] for k in EPISODE_END_KEYS)
    from_vector = {
        "episode_metrics": {k: v[0] for k, v in final["episode_metrics"].items() if not k.startswith("_")},
        **{k: final[k][0] for k in EPISODE_END_KEYS if k != "episode_metrics"},
    }

    sb3 = LatticeWeldVecEnv(task, num_envs=2, **options)
    sb3.seed(seed)
    sb3.reset()
    for a in actions:
        _, _, dones, infos = sb3.step(np.stack([a, a]))
    assert dones[0]
    from_sb3 = {k: infos[0][k] for k in EPISODE_END_KEYS}

    assert (
        set(end["episode_metrics"]) == set(from_vector["episode_metrics"]) == set(from_sb3["episode_metrics"])
    )
    for other in (from_vector, from_sb3):
        assert other["termination_reason"] == end["termination_reason"]
        assert other["termination_code"] == end["termination_code"]
        assert other["numerical_blowup"] == end["numerical_blowup"]
        for k, v in end["episode_metrics"].items():
            assert other["episode_metrics"][k] == v, k

"""Gymnasium ids of tasktune's environments, registered when `tasktune` is imported."""

from __future__ import annotations

import gymnasium as gym

ENTRY_POINTS = {
    "tasktune/Position-v0": "tasktune.rl.envs:PositionEnv",
    "tasktune/PositionSim-v0": "tasktune.rl.envs:PositionSimEnv",
    "tasktune/GenericPosition-v0": "tasktune.rl.envs:GenericPositionEnv",
}
ENV_IDS: tuple[str, ...] = tuple(ENTRY_POINTS)


def register_envs() -> None:
    for env_id, entry_point in ENTRY_POINTS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry_point)

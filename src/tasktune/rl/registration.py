"""Gymnasium ids of tasktune's environments, registered when `tasktune` is imported.

Every id has a time limit (`max_episode_steps`), so any RL client gets the episodes `tasktune
train` uses; pass `max_episode_steps=` to `gym.make` for another one.
"""

from __future__ import annotations

import gymnasium as gym

MAX_EPISODE_STEPS = 20
ENTRY_POINTS = {
    "tasktune/Position-v0": "tasktune.rl.envs:PositionEnv",
    "tasktune/PositionSim-v0": "tasktune.rl.envs:PositionSimEnv",
    "tasktune/GenericPosition-v0": "tasktune.rl.envs:GenericPositionEnv",
    "tasktune/GenericPositionSim-v0": "tasktune.rl.envs:GenericPositionSimEnv",
    "tasktune/GraspForces-v0": "tasktune.rl.force_envs:GraspForcesEnv",
    "tasktune/GraspForcesSim-v0": "tasktune.rl.force_envs:GraspForcesSimEnv",
    "tasktune/InsertionForces-v0": "tasktune.rl.force_envs:InsertionForcesEnv",
    "tasktune/InsertionForcesSim-v0": "tasktune.rl.force_envs:InsertionForcesSimEnv",
    "tasktune/PegInHoleForces-v0": "tasktune.rl.force_envs:PegInHoleForcesEnv",
    "tasktune/PegInHoleForcesSim-v0": "tasktune.rl.force_envs:PegInHoleForcesSimEnv",
    "tasktune/ContainerInsertionForces-v0": "tasktune.rl.force_envs:ContainerInsertionForcesEnv",
    "tasktune/ContainerInsertionForcesSim-v0": "tasktune.rl.force_envs:ContainerInsertionForcesSimEnv",
    "tasktune/HexagonInsertionForces-v0": "tasktune.rl.force_envs:HexagonInsertionForcesEnv",
    "tasktune/HexagonInsertionForcesSim-v0": "tasktune.rl.force_envs:HexagonInsertionForcesSimEnv",
    "tasktune/LidInsertionForces-v0": "tasktune.rl.force_envs:LidInsertionForcesEnv",
    "tasktune/LidInsertionForcesSim-v0": "tasktune.rl.force_envs:LidInsertionForcesSimEnv",
}
ENV_IDS: tuple[str, ...] = tuple(ENTRY_POINTS)
# The simulator-backed twin of each fictitious environment (same spaces, PyBullet every step).
SIM_TWINS = {
    "tasktune/Position-v0": "tasktune/PositionSim-v0",
    "tasktune/GenericPosition-v0": "tasktune/GenericPositionSim-v0",
    "tasktune/GraspForces-v0": "tasktune/GraspForcesSim-v0",
    "tasktune/InsertionForces-v0": "tasktune/InsertionForcesSim-v0",
    "tasktune/PegInHoleForces-v0": "tasktune/PegInHoleForcesSim-v0",
    "tasktune/ContainerInsertionForces-v0": "tasktune/ContainerInsertionForcesSim-v0",
    "tasktune/HexagonInsertionForces-v0": "tasktune/HexagonInsertionForcesSim-v0",
    "tasktune/LidInsertionForces-v0": "tasktune/LidInsertionForcesSim-v0",
}


def register_envs() -> None:
    for env_id, entry_point in ENTRY_POINTS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry_point, max_episode_steps=MAX_EPISODE_STEPS)

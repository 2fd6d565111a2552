"""Registering tasktune's ids with Gymnasium: every id has a time limit (`max_episode_steps`), so any RL
client gets the episodes `tasktune train` uses; pass `max_episode_steps=` to `gym.make` for another."""

from __future__ import annotations

import gymnasium as gym

from .ids import MAX_EPISODE_STEPS, REGISTRATIONS


def register_envs() -> None:
    for env_id, (entry_point, kwargs) in REGISTRATIONS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry_point, max_episode_steps=MAX_EPISODE_STEPS, kwargs=kwargs)


register_envs()

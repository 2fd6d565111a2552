"""tasktune: find the execution parameters of robot tasks by trial and error in simulation."""

from .rl.registration import ENV_IDS, register_envs

register_envs()

__all__ = ["ENV_IDS"]

"""Gymnasium ids of tasktune's environments, as data (no Gymnasium import): each fictitious id, its entry
point and keyword arguments; the simulator-backed twin of each is derived, `Sim` before the version,
every step executed in a cell (cell="pybullet"; `cell=NAME` to gym.make for another backend)."""

from __future__ import annotations

MAX_EPISODE_STEPS = 20  # every id's time limit (gym's max_episode_steps), the trainings' and evaluations'
EVALUATION_SEED = 12345  # the first episode seed of a model's evaluation (tasktune evaluate, bench rl and the
#                          benchmarks that set other policies or conditions on the same episodes)
POSITION = "tasktune.rl.envs:PositionEnv"
FORCES = "tasktune.rl.force_envs:ForceEnv"
GENERIC_FORCES = "tasktune.rl.generic_force_env:GenericInsertionForcesEnv"
FICTITIOUS: dict[str, tuple[str, dict]] = {
    "tasktune/Position-v0": (POSITION, {}),
    "tasktune/GenericPosition-v0": (POSITION, {"generic": True}),
    "tasktune/GraspForces-v0": (FORCES, {"kind": "grasp"}),
    "tasktune/InsertionForces-v0": (FORCES, {"kind": "insertion"}),
    "tasktune/PegInHoleForces-v0": (FORCES, {"kind": "peg-in-hole"}),
    "tasktune/ContainerInsertionForces-v0": (FORCES, {"kind": "container-insertion"}),
    "tasktune/HexagonInsertionForces-v0": (FORCES, {"kind": "hexagon-insertion"}),
    "tasktune/LidInsertionForces-v0": (FORCES, {"kind": "lid-insertion"}),
    "tasktune/GenericInsertionForces-v0": (GENERIC_FORCES, {}),
}
# The ids whose simulator-backed twin executes a task file given as `task=` (`evaluate --sim --task`).
TASK_FILE_IDS = ("tasktune/GenericInsertionForcesSim-v0",)


def sim_id(env_id: str) -> str:
    """tasktune/Position-v0 -> tasktune/PositionSim-v0."""
    name, _, version = env_id.rpartition("-")
    return f"{name}Sim-{version}"


SIM_TWINS = {env_id: sim_id(env_id) for env_id in FICTITIOUS}
REGISTRATIONS: dict[str, tuple[str, dict]] = {}
for _id, (_entry, _kwargs) in FICTITIOUS.items():
    REGISTRATIONS[_id] = (_entry, _kwargs)
    REGISTRATIONS[SIM_TWINS[_id]] = (_entry, {**_kwargs, "cell": "pybullet"})
ENV_IDS: tuple[str, ...] = tuple(REGISTRATIONS)

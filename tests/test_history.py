"""History-free executions: an execution's result is a function of its task, parameters and scenario
only, bit for bit, whatever its process executed before.

A fresh process executes each reference job in a cell of its own; this process executes about two hundred
varied jobs in one cell per task (random parameters over the whole bounds, collisions, missed grasps,
jammed and seated insertions, partial executions of the assembly, displaced objects, generic shapes),
then the references. Each execution is fingerprinted by every simulation step's complete state (joint
positions and velocities, every body's pose and velocity, the contact list in the order PyBullet keeps
it) and by its judged result: one differing bit anywhere fails the test.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest

from tasktune.task.execution import Executor
from tasktune.rl.cell_model import ObjectGeometry
from tasktune.rl.generic_tasks import generic_task
from tasktune.spec.loader import load_task

GENERIC = {"generic-box": ObjectGeometry("box", 0.025, 0.08), "generic-cone": ObjectGeometry("cone", 0.03, 0.1)}


def task_of(name: str):
    return generic_task(GENERIC[name]) if name in GENERIC else load_task(name)


def fingerprint(executor: Executor, params, vision, until=None, displacement=None) -> str:
    """SHA-256 of every step's state and of the judged result of one execution."""
    digest, cell = hashlib.sha256(), executor.cell
    bullet = cell.bullet

    def record() -> None:
        joints = bullet.getJointStates(cell.robot.body, range(bullet.getNumJoints(cell.robot.body)))
        digest.update(np.array([s[:2] for s in joints]).tobytes())
        for obj in cell.objects.values():
            digest.update(np.array(bullet.getBasePositionAndOrientation(obj.body)[0]).tobytes())
            digest.update(np.array(bullet.getBaseVelocity(obj.body)[0]).tobytes())
        digest.update(repr([c[1:5] + c[8:10] for c in bullet.getContactPoints()]).encode())

    cell.world.step_hooks.append(record)
    try:
        result = executor.execute(params, vision, until_action=until, displacement=displacement)
    finally:
        cell.world.step_hooks.remove(record)
    digest.update(json.dumps(result.summary() | {"wall_time_s": 0}, sort_keys=True).encode())
    for name, history in sorted(result.forces.items()):
        digest.update(name.encode() + np.ascontiguousarray(history).tobytes())
    return digest.hexdigest()


def references(name: str) -> list[tuple]:
    """Jobs near success and at it, seeded: (params, vision error, until action, displacement)."""
    space, rng = task_of(name).space, np.random.default_rng(7)
    nominal = space.to_vector(space.defaults)
    jobs = [(space.defaults, (0.0, 0.0), None, None)]
    for _ in range(2):
        near = space.clip(nominal + rng.uniform(-0.3, 0.3, space.dim) * space.delta_max)[0]
        jobs.append((space.to_dict(near), tuple(rng.uniform(-0.002, 0.002, 2)), None, None))
    if name == "assembly":
        jobs += [(space.defaults, (0.0, 0.0), 1, None), (space.defaults, (0.0, 0.0), None, {"holder": (0.001, 0.0)})]
    return jobs


def varied(name: str, count: int, seed: int) -> list[tuple]:
    """Jobs anywhere in the bounds: most fail (collisions, missed grasps, jams), some succeed."""
    space, rng = task_of(name).space, np.random.default_rng(seed)
    nominal, jobs = space.to_vector(space.defaults), []
    actions = len(task_of(name).spec.actions)
    for k in range(count):
        spread = (0.3, 1.0, 3.0)[k % 3]
        params = space.clip(nominal + rng.uniform(-spread, spread, space.dim) * space.delta_max)[0]
        until = int(rng.integers(0, actions)) if actions > 1 and k % 2 else None
        moved = {"holder": tuple(rng.uniform(-0.003, 0.003, 2))} if name == "assembly" and k % 5 == 0 else None
        jobs.append((space.to_dict(params), tuple(rng.uniform(-0.005, 0.005, 2)), until, moved))
    return jobs


TASKS = {"peg-in-hole": 100, "assembly": 40, "generic-box": 25, "generic-cone": 25}  # varied executions each

FRESH = """
import json, sys
sys.path.insert(0, sys.argv[1])
from test_history import TASKS, fingerprint, references, task_of
from tasktune.task.execution import Executor
out = {}
for name in TASKS:
    task = task_of(name)
    prints = []
    for job in references(name):
        with Executor(task) as executor:  # a cell of its own for every reference
            prints.append(fingerprint(executor, *job))
    out[name] = prints
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def fresh(request, once_per_session) -> dict[str, list[str]]:
    """The references' fingerprints from a fresh process."""
    def make():
        tests = str(request.path.parent)
        done = subprocess.run([sys.executable, "-c", FRESH, tests], capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        return json.loads(done.stdout.strip().splitlines()[-1])

    return once_per_session("history-fresh", make)


@pytest.mark.parametrize("name", list(TASKS))
def test_an_execution_after_hundreds_of_others_is_the_one_a_fresh_process_gives(name, fresh):
    task = task_of(name)
    with Executor(task) as executor:
        outcomes = [executor.execute(p, v, until_action=u, displacement=d) for p, v, u, d in varied(name, TASKS[name], 1)]
        again = [fingerprint(executor, *job) for job in references(name)]
    kinds = {"an action seated": sum(any(a.success for a in r.actions) for r in outcomes),
             "collided": sum(r.collided for r in outcomes),
             "missed": sum(not r.grasped and not r.collided for r in outcomes)}
    assert all(kinds.values()), f"the history must hold seated parts, collisions and missed grasps: {kinds}"
    assert again == fresh[name]


def test_the_fingerprint_sees_a_tenth_of_a_micrometre():
    """The check above can fail: a vision error 1e-7 m apart gives another fingerprint."""
    task = load_task("peg-in-hole")
    with Executor(task) as executor:
        a = fingerprint(executor, task.space.defaults, (0.0, 0.0))
        b = fingerprint(executor, task.space.defaults, (1e-7, 0.0))
        c = fingerprint(executor, task.space.defaults, (0.0, 0.0))
    assert a != b and a == c


def test_a_watched_execution_is_the_execution():
    """The robot's visual meshes (loaded for pictures only) change nothing of the physics: a filmed execution
    and an unfilmed one are the same to the last bit."""
    from tasktune.cell.pybullet.camera import GifCamera

    task = load_task("peg-in-hole")
    params = {"insert.x": 0.0015, "grasp.y": 0.002}
    with Executor(task) as plain, Executor(task, visual=True) as visual:
        camera = GifCamera(task.spec.camera)
        unwatched = fingerprint(plain, params, (0.001, 0.0))
        watched = fingerprint(visual, params, (0.001, 0.0))
        plain.execute(params, (0.001, 0.0), camera=camera)
    assert watched == unwatched
    assert len(camera.frames) > 5 and np.asarray(camera.frames[0]).std() > 10  # it filmed the scene, not a blank

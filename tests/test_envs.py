"""The Gymnasium environments: registered ids pass the env checker, seeds reproduce, eq. (6)
regions, termination on success, and the fictitious cell against PyBullet on canonical cases."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tasktune
from tasktune.rl.cell_model import SHAPES, Layout, ObjectGeometry
from tasktune.rl.envs import GenericPositionEnv, PositionEnv, generic_clearance, hole_depth_for, nominal_parameters


def test_every_registered_id_passes_the_env_checker():
    assert set(tasktune.ENV_IDS) == {"tasktune/Position-v0", "tasktune/PositionSim-v0", "tasktune/GenericPosition-v0"}
    for env_id in tasktune.ENV_IDS:
        env = gym.make(env_id)
        check_env(env.unwrapped, skip_render_check=True)
        env.close()


@pytest.mark.parametrize("env_id", ["tasktune/Position-v0", "tasktune/GenericPosition-v0"])
def test_same_seed_same_episode(env_id):
    def rollout(seed):
        env = gym.make(env_id, vision_error=True)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        trace = [obs]
        for _ in range(5):
            obs, reward, *_ = env.step(env.action_space.sample())
            trace += [obs, np.array([reward])]
        return np.concatenate(trace)

    assert np.array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))


def test_terminates_on_success_and_truncates_at_the_step_limit():
    env = PositionEnv(max_steps=4)
    env.reset(seed=0, options={"params": env.space.defaults})
    _, reward, terminated, truncated, info = env.step(np.zeros(6))
    assert terminated and not truncated and info["is_success"] and reward > 0.99
    env.reset(seed=0, options={"params": {**env.space.defaults, "insert.x": 0.01}})
    for _ in range(4):
        _, reward, terminated, truncated, info = env.step(np.zeros(6))
    assert truncated and not terminated and not info["is_success"]
    assert 0.3 <= reward < 0.99  # grasped, jammed on the rim


def test_actions_are_scaled_by_delta_max_and_clipped_to_bounds():
    env = PositionEnv()
    env.reset(seed=0, options={"params": env.space.defaults})
    env.step(np.array([0.5, 0, 0, 0, 0, 0]))
    assert env.params[0] == pytest.approx(0.005)
    for _ in range(10):
        env.step(np.ones(6))
    assert np.allclose(env.params, env.space.high)


def test_fictitious_reward_regions():
    env = PositionEnv()
    ok, jam, lands, misses = (env.execute(np.array(x)) for x in (
        [0, 0, 0.085, 0, 0, 0.1], [0, 0, 0.085, 0.01, 0, 0.1], [0, 0.02, 0.085, 0, 0, 0.1], [0.04, 0, 0.085, 0, 0, 0.1]))
    assert ok.inserted and ok.reward > jam.reward >= 0.3
    assert lands.collided and not lands.grasped and -0.3 <= lands.reward <= 0.3
    assert not misses.grasped and not misses.collided and misses.reward < -0.3


@pytest.mark.parametrize("params", [
    {}, {"insert.x": 0.01}, {"grasp.y": 0.02}, {"grasp.x": 0.04}, {"grasp.z": 0.115},
    {"grasp.x": 0.005, "insert.x": 0.005}, {"grasp.y": 0.005},
])
def test_fictitious_cell_agrees_with_pybullet_on_canonical_cases(params, executor):
    env = PositionEnv()
    values = {**env.space.defaults, **params}
    model = env.execute(env.space.to_vector(values))
    sim = executor.execute(values)
    assert (model.grasped, model.collided, model.inserted) == (sim.grasped, sim.collided, sim.inserted)


@pytest.mark.parametrize("shape", SHAPES)
def test_generic_nominal_parameters_succeed_for_every_shape(shape):
    obj = ObjectGeometry(shape, 0.025, 0.05 if shape == "sphere" else 0.09)
    env = GenericPositionEnv()
    env.reset(seed=0)
    env.geometry = obj
    env.layout = Layout(env.layout.object_frame, env.layout.hole_frame, hole_depth_for(obj), generic_clearance(obj))
    assert env.execute(nominal_parameters(obj)).inserted


def test_generic_observation_carries_the_object():
    env = GenericPositionEnv()
    seen = set()
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        one_hot = obs[12:16]
        assert one_hot.sum() == 1.0
        seen.add(SHAPES[int(np.argmax(one_hot))])
        assert obs[16] == pytest.approx(env.geometry.radius / 0.035)
    assert seen == set(SHAPES)

"""The Gymnasium environments as any RL client meets them: registered ids with time limits, both env
checkers, seeds that reproduce, the reward that trains (eq. 6 in info), rendering and video, vector
envs, and the fictitious cell against PyBullet on canonical cases."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import tasktune
from tasktune.rl.cell_model import SHAPES, Layout, ObjectGeometry
from tasktune.rl.envs import REWARD_OFFSET, PositionEnv
from tasktune.rl.ids import sim_id
from tasktune.rl.generic_tasks import generic_clearance, hole_depth_for, nominal_parameters

FICTITIOUS = ["tasktune/Position-v0", "tasktune/GenericPosition-v0"]


def test_every_id_is_registered_with_a_time_limit():
    assert {"tasktune/Position-v0", "tasktune/PositionSim-v0", "tasktune/GenericPosition-v0",
            "tasktune/GenericPositionSim-v0"} <= set(tasktune.ENV_IDS)
    for env_id in tasktune.ENV_IDS:
        assert gym.spec(env_id).max_episode_steps == 20, env_id


# The assembly's simulator-backed twins execute the whole assembly before their insertion (a second of
# PyBullet per reset or step, 14 resets in Gymnasium's checker): their class, backend and picture are the
# ones PegInHoleForcesSim passes both checkers with, so they are checked on what they alone produce.
ASSEMBLY_SIM = {sim_id(f): f for f in (f"tasktune/{part}InsertionForces-v0" for part in ("Container", "Hexagon", "Lid"))}


def assert_renders(env):
    env.reset(seed=0)
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.shape[:2] == (240, 320) and image.std() > 10  # a picture, not a blank
    assert set(env.metadata["render_modes"]) == {"rgb_array", "human"}


# One id of each env class and backend has Gymnasium's checker render in every declared mode (2 to 5 s an
# id: "human" opens the PyBullet GUI); every id renders its rgb_array picture.
RENDER_MODES_CHECKED = {i for base in ("Position", "PegInHoleForces", "GenericInsertionForces")
                        for i in (f"tasktune/{base}-v0", sim_id(f"tasktune/{base}-v0"))}


@pytest.mark.parametrize("env_id", [i for i in tasktune.ENV_IDS if i not in ASSEMBLY_SIM])
def test_every_id_passes_both_env_checkers_and_renders(env_id, display):
    """Gymnasium's checker also renders in every declared mode: "human" opens the PyBullet GUI on the
    virtual display."""
    env = gym.make(env_id, render_mode="rgb_array")
    gym_check_env(env.unwrapped, skip_render_check=env_id not in RENDER_MODES_CHECKED)
    sb3_check_env(env.unwrapped, warn=True)
    assert_renders(env)
    env.close()


@pytest.mark.parametrize("env_id", sorted(ASSEMBLY_SIM))
def test_an_assembly_twin_has_its_checked_twins_spaces_and_returns_what_they_allow(env_id):
    """Gymnasium's own passive checkers on what PyBullet returns (types, shapes, bounds, finite values),
    with the spaces of the fictitious twin that passed both checkers."""
    from gymnasium.utils.passive_env_checker import env_reset_passive_checker, env_step_passive_checker

    fictitious = gym.make(ASSEMBLY_SIM[env_id])  # the fictitious twin sim_id derived this id from
    env = gym.make(env_id, render_mode="rgb_array")
    assert env.observation_space == fictitious.observation_space and env.action_space == fictitious.action_space
    obs, _ = env_reset_passive_checker(env.unwrapped, seed=0)
    obs, *_ = env_step_passive_checker(env.unwrapped, env.action_space.sample())
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    assert_renders(env)
    env.close()
    fictitious.close()


@pytest.mark.parametrize("env_id", tasktune.ENV_IDS)
def test_same_seed_same_episode(env_id):
    def rollout(seed, steps):
        env = gym.make(env_id, vision_error=True)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        trace = [obs]
        for _ in range(steps):
            obs, reward, *_ = env.step(env.action_space.sample())
            trace += [obs, np.array([reward])]
        env.close()
        return np.concatenate(trace)

    steps = 5 if env_id in FICTITIOUS else 2
    first = rollout(3, steps)
    assert np.array_equal(first, rollout(3, steps))
    assert not np.array_equal(first, rollout(4, steps))


def test_the_reward_is_eq6_plus_the_offset_and_eq6_stays_in_info():
    """Eq. (6) written out for two end states of the fictitious cell, from the task's geometry: a peg
    seated on the hole's floor (grasped: 1 - d_ot = 1) and one held 1 cm off the axis on the rim of the
    7 cm deep hole (d_ot = 0.01 across + 0.07 down)."""
    env = gym.make("tasktune/Position-v0")
    env.reset(seed=0, options={"params": env.unwrapped.space.defaults})
    _, reward, terminated, truncated, info = env.step(np.zeros(6))
    assert terminated and not truncated and info["is_success"]
    assert info["eq6"] == pytest.approx(1.0) and reward == pytest.approx(info["eq6"] + REWARD_OFFSET)
    raw = gym.make("tasktune/Position-v0", reward_offset=0.0)
    raw.reset(seed=0, options={"params": {**raw.unwrapped.space.defaults, "insert.x": 0.01}})
    _, reward, terminated, _, info = raw.step(np.zeros(6))
    assert not terminated and info["grasped"] and not info["inserted"]
    assert reward == info["eq6"] == pytest.approx(1 - (0.01 + 0.07))


def test_terminates_on_success_and_the_registration_truncates_at_the_step_limit():
    env = gym.make("tasktune/Position-v0", max_episode_steps=4)
    env.reset(seed=0, options={"params": {**env.unwrapped.space.defaults, "insert.x": 0.01}})
    outcomes = [env.step(np.zeros(6))[2:4] for _ in range(4)]
    assert outcomes == [(False, False)] * 3 + [(False, True)]


def test_holding_the_peg_forever_earns_less_than_succeeding():
    """The failure of a standard client on raw eq. (6): 20 steps holding a jammed peg out-earned one
    success. With the env's reward, finishing at once is worth more than any unfinished episode."""
    env = PositionEnv()
    jammed = env.execute(env.space.to_vector({**env.space.defaults, "insert.x": 0.01}))
    success = env.execute(env.nominal())
    discounted_hold = sum(0.9**k * (jammed.reward + REWARD_OFFSET) for k in range(20))
    assert success.reward + REWARD_OFFSET > discounted_hold
    assert sum(0.9**k * jammed.reward for k in range(20)) > success.reward  # raw eq. (6) rewards holding


def test_actions_are_scaled_by_delta_max_and_clipped_to_bounds():
    env = PositionEnv()
    env.reset(seed=0, options={"params": env.space.defaults})
    env.step(np.array([0.5, 0, 0, 0, 0, 0]))
    assert env.params[0] == pytest.approx(0.005)
    for _ in range(10):
        env.step(np.ones(6))
    assert np.allclose(env.params, env.space.high)


def test_record_video_films_an_episode(tmp_path):
    """RecordVideo films an episode: one MP4 with a frame for the reset and one per step, each the
    camera's 320 x 240 picture of the scene (not blank), the gripper moving between them."""
    from gymnasium.wrappers import RecordVideo
    from moviepy import VideoFileClip

    env = RecordVideo(gym.make("tasktune/Position-v0", render_mode="rgb_array", max_episode_steps=3),
                      str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=1)
    env.action_space.seed(1)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        steps, done = steps + 1, terminated or truncated
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1
    with VideoFileClip(str(videos[0])) as clip:
        frames = [np.asarray(f, dtype=float) for f in clip.iter_frames()]
    assert len(frames) == steps + 1 and frames[0].shape == (240, 320, 3)
    assert all(f.std() > 10 for f in frames)
    assert np.abs(frames[0] - frames[-1]).mean() > 0.5


def test_a_vector_env_of_pybullet_cells_runs_in_subprocesses_deterministically():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    def trace(vec_env_cls):
        # "module:id" makes every worker import tasktune (and so register its ids) before gym.make
        env = make_vec_env("tasktune:tasktune/PositionSim-v0", n_envs=2, seed=5, vec_env_cls=vec_env_cls,
                           env_kwargs={"vision_error": True})
        obs = [env.reset()]
        rng = np.random.default_rng(0)
        for _ in range(2):
            obs.append(env.step(rng.uniform(-1, 1, (2, 6)).astype(np.float32))[0])
        env.close()
        return np.concatenate(obs)

    parallel = trace(SubprocVecEnv)
    assert not np.array_equal(parallel[0], parallel[1])  # two workers, two episodes
    assert np.array_equal(parallel, trace(DummyVecEnv))  # each worker's cell gives what one process gives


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
    env = PositionEnv(generic=True)
    env.reset(seed=0)
    env.variant.geometry = obj
    env.variant.layout = Layout(env.layout.object_frame, env.layout.hole_frame, hole_depth_for(obj),
                                generic_clearance(obj))
    assert env.execute(nominal_parameters(obj)).inserted


def test_generic_observation_carries_the_object():
    env = PositionEnv(generic=True)
    seen = set()
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        one_hot = obs[12:16]
        assert one_hot.sum() == 1.0
        seen.add(SHAPES[int(np.argmax(one_hot))])
        assert obs[16] == pytest.approx(env.geometry.radius / 0.035)
    assert seen == set(SHAPES)

"""Baselines that learned nothing (`tasktune bench baselines`): the zero action and random actions, measured
by the same episode loop as the trained models."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from tasktune.bench.baselines import policies_on, run_baselines
from tasktune.rl.baselines import RandomPolicy, ZeroPolicy

ROOT = Path(__file__).resolve().parents[1]


def test_the_baselines_act_as_their_names_say():
    env = gym.make("tasktune/Position-v0")
    zero = ZeroPolicy(env.observation_space, env.action_space)
    assert np.array_equal(zero.predict(env.observation_space.sample())[0], np.zeros(env.action_space.shape))
    draws = [RandomPolicy(env.observation_space, env.action_space, seed=4).predict(None)[0] for _ in range(2)]
    assert np.array_equal(draws[0], draws[1])  # seeded: the same first draw
    policy = RandomPolicy(env.observation_space, env.action_space, seed=4)
    actions = np.array([policy.predict(None)[0] for _ in range(200)])
    assert env.action_space.contains(actions[0]) and np.all(actions >= env.action_space.low)
    uniform = (env.action_space.high - env.action_space.low) / np.sqrt(12)  # a uniform draw's spread
    assert np.allclose(actions.std(axis=0), uniform, rtol=0.2)
    env.close()


def test_the_position_model_beats_what_its_environment_gives_away(tmp_path):
    """Without a vision error the programmed parameters (the zero action) never insert and random
    proposals rarely do; the trained Position model does in one step."""
    results = policies_on(ROOT / "models" / "position", 20, vision_error=False)
    assert results["zero"]["success_rate"] == 0.0
    assert results["random"]["success_rate"] <= 0.2
    assert results["model"]["success_rate"] == 1.0 and results["model"]["required_steps_median"] == 1.0
    report = run_baselines(episodes=5, models=("position",), root=ROOT / "models", out=tmp_path / "b.json",
                           progress=False)
    assert json.loads((tmp_path / "b.json").read_text())["rows"][0]["zero_success_rate"] == 0.0
    assert "| position | no | 100 % (1) | 0 % |" in report["markdown"]

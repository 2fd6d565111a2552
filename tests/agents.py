"""A trained agent's episodes, rolled out by the tests themselves, to check what the evaluating commands
report against episodes they did not run."""

import numpy as np
import pytest


def rollouts(agent, env_id: str, env_kwargs: dict, max_steps: int, episodes: int, seed: int) -> list[tuple[bool, int]]:
    """The agent's deterministic episodes, rolled out here: episode k seeded seed + k, its steps until it
    succeeds or the step limit; (success, steps) per episode."""
    import gymnasium as gym

    env = gym.make(env_id, max_episode_steps=max_steps, **env_kwargs)
    out = []
    for k in range(episodes):
        observation, _ = env.reset(seed=seed + k)
        steps, done, info = 0, False, {}
        while not done:
            action, _ = agent.predict(observation, deterministic=True)
            observation, _, terminated, truncated, info = env.step(action)
            steps, done = steps + 1, terminated or truncated
        out.append((bool(info["is_success"]), steps))
    env.close()
    return out


def assert_report_of(report: dict, episodes: list[tuple[bool, int]], cap: int) -> None:
    """An evaluation report's numbers, from episodes rolled out independently (a failure counted at `cap`
    steps in the median that counts failures)."""
    solved = [steps for ok, steps in episodes if ok]
    assert report["required_steps_median_counting_failures"] == float(np.median([s if ok else cap
                                                                                 for ok, s in episodes]))
    assert report["episodes"] == len(episodes)
    assert report["success_rate"] == pytest.approx(len(solved) / len(episodes))
    assert report["success_rate_within_5"] == pytest.approx(sum(s <= 5 for s in solved) / len(episodes))
    assert report["required_steps_median"] == (float(np.median(solved)) if solved else None)
    assert report["required_steps_max"] == (max(solved) if solved else None)

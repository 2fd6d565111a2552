"""Learning from the recording read backwards (rl/baselines.NearestRecordedPolicy) before TD3 explores.

The nearest recorded history demonstrates first: its proposals, with the run's exploration noise, are
executed in the training environment and stored in TD3's replay buffer, and they count as learning
steps like any other execution. The actor is then cloned from its noise-free proposals at the states
the demonstrations visited (behaviour cloning), and the target actor copied from it. Whatever TD3
learns afterwards starts from there, with a replay buffer that already holds successes.

What the recording cannot teach is how the simulator's histories differ from it: with
`twin_demonstrations`, the actor's own noisy proposals are then executed in the env's PyBullet twin,
which labels each state with the correction it knows (it drew the errors), and the actor is cloned on
them (learn_in_twin)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..errors import TaskTuneError
from . import registration  # noqa: F401  (the ids, for gym.make)
from .baselines import NearestRecordedPolicy
from .ids import SIM_TWINS


def demonstrator(env) -> NearestRecordedPolicy:
    """The lookup of the training env's recording (built once per session: it reads the whole grid)."""
    try:
        return NearestRecordedPolicy(env.envs[0])
    except ValueError as exc:
        raise TaskTuneError(f"demonstrations: {exc}") from None


def demonstrate(agent, env, lookup, steps: int, noise_std: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """`steps` executions of the lookup's noisy proposals into the agent's replay buffer; the visited
    observations and the lookup's noise-free proposals there."""
    rng = np.random.default_rng(seed)
    observations, proposals, episodes = [], [], []
    obs = env.reset() if agent._last_obs is None else agent._last_obs  # a later chunk goes on mid-episode
    start = agent.num_timesteps
    for step in range(1, steps + 1):
        proposal, _ = lookup.predict(obs[0])
        observations.append(obs[0].copy())
        proposals.append(proposal)
        noisy = np.clip(proposal + rng.normal(0.0, noise_std, proposal.shape), -1.0, 1.0)
        action = noisy.astype(env.action_space.dtype)[None]
        new_obs, rewards, dones, infos = env.step(action)
        next_obs = new_obs.copy()
        if dones[0]:  # the vector env has reset: the buffer wants the episode's last observation
            next_obs[0] = infos[0]["terminal_observation"]
            episodes.append((infos[0]["episode"]["r"], infos[0]["episode"]["l"], infos[0].get("is_success", False)))
        agent.replay_buffer.add(obs, next_obs, action, rewards, dones, infos)
        obs = new_obs
        if step % LOG_EVERY == 0 or step == steps:
            _log_rollouts(agent.logger, episodes[-100:], start + step)
    agent._last_obs = obs  # TD3 goes on from where the demonstrations left the environment
    agent.num_timesteps += steps
    return np.array(observations), np.array(proposals)


def learn_from_demonstrations(agent, env, lookup, shown: dict[str, np.ndarray], steps: int, noise_std: float,
                              cloning_steps: int, batch_size: int, seed: int) -> None:
    """One chunk: `steps` more demonstrations, then the actor cloned further on all of them so far
    (`shown`, kept in the checkpoint). Each chunk's generators are seeded by where it starts, so a
    resumed run draws what an uninterrupted one does."""
    chunk_seed = seed + agent.num_timesteps
    observations, proposals = demonstrate(agent, env, lookup, steps, noise_std, chunk_seed)
    extend(shown, observations=observations, proposals=proposals)
    clone(agent, shown["observations"], shown["proposals"], cloning_steps, batch_size, chunk_seed)


def extend(shown: dict[str, np.ndarray], **arrays: np.ndarray) -> None:
    """Add a chunk's arrays to all the earlier chunks' (kept in the checkpoint, cloned on as a whole)."""
    for name, new in arrays.items():
        shown[name] = new if name not in shown else np.concatenate([shown[name], new])


LOG_EVERY = 500  # steps between the demonstrations' rollout statistics in the training log
TWIN_SEEDS = 1_000_000  # the twin's episodes are seeded from here (per training seed): none is an evaluation's


def twin(config):
    """The training env's PyBullet twin, as the evaluation in PyBullet makes it."""
    if config.env_id not in SIM_TWINS:
        raise TaskTuneError(f"twin_demonstrations: {config.env_id} has no PyBullet twin")
    env = gym.make(SIM_TWINS[config.env_id], max_episode_steps=config.max_steps, **config.env_kwargs)
    if not hasattr(env.unwrapped, "correction"):
        env.close()
        raise TaskTuneError(f"twin_demonstrations: {config.env_id} does not know its correction (a force model's does)")
    return env


def learn_in_twin(agent, env, shown: dict, steps: int, noise_std: float, cloning_steps: int, batch_size: int,
                  seed: int) -> None:
    """One chunk in the PyBullet twin: `steps` executions of the actor's own noisy proposals, each state
    labelled with the twin's true correction, then the actor cloned on all the twin's states so far.
    A chunk starts a fresh episode, seeded by its count, so a resumed run executes what an
    uninterrupted one does (an episode a chunk cut short is not continued)."""
    observations, corrections, episode, done = [], [], shown.get("episodes", 0), 0
    while done < steps:
        episode_seed = TWIN_SEEDS * (seed + 1) + episode
        noise = np.random.default_rng(episode_seed)
        obs, _ = env.reset(seed=episode_seed)
        finished = False
        while not finished and done < steps:
            observations.append(obs.copy())
            corrections.append(env.unwrapped.correction())
            action, _ = agent.predict(obs, deterministic=True)
            noisy = np.clip(action + noise.normal(0.0, noise_std, action.shape), -1.0, 1.0)
            obs, _, terminated, truncated, _ = env.step(noisy.astype(env.action_space.dtype))
            done, finished = done + 1, terminated or truncated
        episode += 1
    shown["episodes"] = episode
    extend(shown, observations=np.array(observations), corrections=np.array(corrections))
    agent.num_timesteps += steps
    clone(agent, shown["observations"], shown["corrections"], cloning_steps, batch_size, seed + agent.num_timesteps)


def _log_rollouts(logger, episodes: list[tuple[float, int, bool]], timesteps: int) -> None:
    """The last finished episodes' statistics under SB3's own keys, so the learning curve shows them."""
    if episodes:
        rewards, lengths, successes = zip(*episodes)
        logger.record("rollout/ep_rew_mean", float(np.mean(rewards)))
        logger.record("rollout/ep_len_mean", float(np.mean(lengths)))
        logger.record("rollout/success_rate", float(np.mean(successes)))
    logger.record("time/total_timesteps", timesteps)
    logger.dump(timesteps)


def clone(agent, observations: np.ndarray, proposals: np.ndarray, gradient_steps: int, batch_size: int,
          seed: int) -> None:
    """Behaviour cloning of the actor (mean squared error to the proposals, the actor's own optimizer);
    the target actor becomes a copy. The last batch's loss goes to the training log."""
    import torch

    actor = agent.policy.actor
    inputs, targets = torch.as_tensor(observations), torch.as_tensor(proposals)
    generator = torch.Generator().manual_seed(seed)
    loss = torch.tensor(float("nan"))
    for _ in range(gradient_steps):
        batch = torch.randint(len(inputs), (batch_size,), generator=generator)
        loss = ((actor(inputs[batch]) - targets[batch]) ** 2).mean()
        actor.optimizer.zero_grad()
        loss.backward()
        actor.optimizer.step()
    agent.policy.actor_target.load_state_dict(actor.state_dict())
    agent.logger.record("train/cloning_loss", float(loss.detach()))
    agent.logger.dump(agent.num_timesteps)

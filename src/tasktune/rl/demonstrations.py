"""Learning from the recording read backwards (rl/baselines.NearestRecordedPolicy) before TD3 explores.

The nearest recorded history demonstrates first: its proposals, with the run's exploration noise, are
executed in the training environment and stored in TD3's replay buffer, and they count as learning
steps like any other execution. The actor is then cloned from its noise-free proposals at the states
the demonstrations visited (behaviour cloning), and the target actor copied from it. Whatever TD3
learns afterwards starts from there, with a replay buffer that already holds successes."""

from __future__ import annotations

import numpy as np

from ..errors import TaskTuneError
from .baselines import NearestRecordedPolicy


def demonstrate(agent, env, steps: int, noise_std: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """`steps` executions of the lookup's noisy proposals into the agent's replay buffer; the visited
    observations and the lookup's noise-free proposals there."""
    try:
        lookup = NearestRecordedPolicy(env.envs[0])
    except ValueError as exc:
        raise TaskTuneError(f"demonstrations: {exc}") from None
    rng = np.random.default_rng(seed)
    observations, proposals = [], []
    obs = env.reset()
    for _ in range(steps):
        proposal, _ = lookup.predict(obs[0])
        observations.append(obs[0].copy())
        proposals.append(proposal)
        noisy = np.clip(proposal + rng.normal(0.0, noise_std, proposal.shape), -1.0, 1.0)
        action = noisy.astype(env.action_space.dtype)[None]
        new_obs, rewards, dones, infos = env.step(action)
        next_obs = new_obs.copy()
        if dones[0]:  # the vector env has reset: the buffer wants the episode's last observation
            next_obs[0] = infos[0]["terminal_observation"]
        agent.replay_buffer.add(obs, next_obs, action, rewards, dones, infos)
        obs = new_obs
    agent._last_obs = obs  # TD3 goes on from where the demonstrations left the environment
    agent.num_timesteps += steps
    return np.array(observations), np.array(proposals)


def clone(agent, observations: np.ndarray, proposals: np.ndarray, gradient_steps: int, batch_size: int,
          seed: int) -> float:
    """Behaviour cloning of the actor (mean squared error to the proposals, the actor's own optimizer);
    the target actor becomes a copy. Returns the last batch's loss."""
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
    return float(loss.detach())

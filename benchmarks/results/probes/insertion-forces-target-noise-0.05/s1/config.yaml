model: insertion-forces
env_id: tasktune/InsertionForces-v0
env_kwargs:
  vision_error: true
seed: 1
total_timesteps: 30000
max_steps: 20
learning_rate: 0.001
learning_rate_final: null
buffer_size: 200000
learning_starts: 1000
batch_size: 256
tau: 0.005
gamma: 0.9
train_freq: 1
gradient_steps: 1
policy_delay: 2
action_noise_std: 0.1
target_policy_noise: 0.05
net_arch:
- 256
- 256
eval_freq: 2500
eval_episodes: 100
torch_threads: 1
demonstrations: 0
cloning_steps: 0
twin_demonstrations: 0

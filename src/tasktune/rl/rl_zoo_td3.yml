# RL Zoo (rl_zoo3) hyperparameters for tasktune's position models: the same TD3 settings as
# tasktune/rl/hyperparams.yaml. The reward is the environment's own and the time limit its
# registration's (20 steps). Usage:
#   python -m rl_zoo3.train --algo td3 --env tasktune/Position-v0 --gym-packages tasktune \
#       --conf-file $(python -c 'import tasktune.bench.rl_zoo as z; print(z.zoo_file())')
tasktune/Position-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  policy_delay: 2
  noise_type: normal
  noise_std: 0.2
  policy_kwargs: dict(net_arch=[128, 128])
  env_kwargs:
    vision_error: false
tasktune/GenericPosition-v0:
  n_timesteps: 200000
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  policy_delay: 2
  noise_type: normal
  noise_std: 0.2
  policy_kwargs: dict(net_arch=[128, 128])
  env_kwargs:
    vision_error: false

# RL Zoo (rl_zoo3) SAC hyperparameters for tasktune's position models, generated from
# tasktune/rl/hyperparams.yaml by `python -m tasktune.rl.zoo` (the settings `tasktune train`
# uses). The reward is the environment's own and the time limit its registration's
# (20 steps). Usage:
#   python -m rl_zoo3.train --algo sac --env tasktune/Position-v0 --gym-packages tasktune \
#       --conf-file $(python -c 'import tasktune.rl.zoo as z; print(z.zoo_file("sac"))')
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
  policy_kwargs: dict(net_arch=[128, 128])
  env_kwargs:
    vision_error: false

# TD3 hyperparameters (Stable-Baselines3), as in rl-baselines3-zoo: a default block, one block per
# model overriding it. `tasktune train MODEL` saves the merged block next to the model (config.yaml).
# The reward is the environment's own (eq. 6 plus its reward_offset, see tasktune/rl/envs.py).
default:
  total_timesteps: 50000
  max_steps: 20                  # episode time limit
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.9
  train_freq: 1
  gradient_steps: 1
  policy_delay: 2
  action_noise_std: 0.2          # Gaussian exploration noise, in action units ([-1, 1])
  net_arch: [128, 128]           # twice the steps per second of [256, 256] on one core
  eval_freq: 2500                # evaluation and checkpoint every this many steps
  eval_episodes: 100
  torch_threads: 1

position:
  env_id: tasktune/Position-v0
  env_kwargs: {vision_error: false}   # the paper trains it without vision errors: it cannot see them
  total_timesteps: 30000

generic-position:
  env_id: tasktune/GenericPosition-v0
  env_kwargs: {vision_error: false}
  total_timesteps: 200000             # full success from 60,000 (paper: 2,250,000)
  eval_freq: 20000

# The force models learn from the recordings (`tasktune record`), with eq. (7) and vision errors.
grasp-forces:
  env_id: tasktune/GraspForces-v0
  env_kwargs: {vision_error: true}
  total_timesteps: 45000
  net_arch: [256, 256]

insertion-forces:
  env_id: tasktune/InsertionForces-v0
  env_kwargs: {vision_error: true}
  total_timesteps: 40000
  net_arch: [256, 256]
  action_noise_std: 0.1          # 0.2 left it oscillating between 93 and 100 % (measured)

peg-in-hole-forces:
  env_id: tasktune/PegInHoleForces-v0
  # "in-hand": the 1 mm recordings made with the peg held off-centre too; "composed" (the centred recordings
  # through the in-hand offset) misread an off-centre peg in PyBullet (diagnostics/sim_gap.py), and the
  # paper's 5 mm joint recording ("joint") left it at 60-70 % success after 140,000 steps (measured)
  env_kwargs: {vision_error: true, source: in-hand}
  total_timesteps: 190000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 10000

# The assembly's insertion models (paper: 4,000-5,000 steps for the container parts, 20,000 for the hexagon).
# memory 1: flat faces tell the direction of an offset, hardly its size, so the previous execution is
# observed too; distance_unit 0.01: eq. (7)'s distances in cm (in metres the hexagon stayed at 2 %
# after 20,000 steps, in cm it reached 98 % by 47,500; measured); success_level 0.75: success only a
# quarter millimetre inside the recorded region's edge (the nearest-point rule trained a hexagon model
# to 100 % that reached 84 % in PyBullet, failing at the region's edge; measured). The stricter rule
# slows learning: the hexagon keeps the nearest-point rule, its shipped model was trained so.
assembly-container-insertion:
  env_id: tasktune/ContainerInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01, success_level: 0.75}
  total_timesteps: 100000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 2500

# Models learned from their recordings read backwards (rl/demonstrations.py): 5,000 executions of the
# lookup's proposals with the exploration noise, in chunks of 500, after each of which the actor is
# cloned further from its noise-free proposals (evaluated after each: the curve over demonstrations).
# No TD3 update follows: TD3 going on from the container's clone took it from 99 % to 0 % within
# 500 steps (benchmarks/results/cloned/td3-after-cloning).
insertion-forces-cloned:
  env_id: tasktune/InsertionForces-v0
  env_kwargs: {vision_error: true}
  total_timesteps: 5000
  demonstrations: 5000
  cloning_steps: 1000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 500

# The whole peg-in-hole's lookup read from the in-hand recordings (source: in-hand, rl/in_hand.py): the
# grasp and the insertion realised by the commanded parameters, the insertion at nine holds of the peg.
peg-in-hole-forces-cloned: &peg-in-hole-forces-cloned
  env_id: tasktune/PegInHoleForces-v0
  env_kwargs: {vision_error: true, source: in-hand}
  total_timesteps: 5000
  demonstrations: 5000
  cloning_steps: 1000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 500

# The same clone (its entry merged in, `<<`), then 1,000 PyBullet executions of its own proposals in the twin, each state labelled
# with the true correction (rl/demonstrations.learn_in_twin): what the recordings cannot teach.
peg-in-hole-forces-twin:
  <<: *peg-in-hole-forces-cloned
  total_timesteps: 6000
  twin_demonstrations: 1000

assembly-container-insertion-cloned:
  env_id: tasktune/ContainerInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01, success_level: 0.75}
  total_timesteps: 5000
  demonstrations: 5000
  cloning_steps: 1000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 500

assembly-hexagon-insertion-cloned:
  env_id: tasktune/HexagonInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01}
  total_timesteps: 5000
  demonstrations: 5000
  cloning_steps: 1000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 500

# The lid's clone needs twice the container's demonstrations: 92 % of fictitious episodes after 5,000
# (PyBullet: 20 of 20, median 5), 96 % after 10,000 (20 of 20, median 4); TD3 updates after the
# demonstrations undo the clone (0-47 % up to 20,000 steps).
assembly-lid-insertion-cloned: &assembly-lid-insertion-cloned
  env_id: tasktune/LidInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01, success_level: 0.75}
  total_timesteps: 10000
  demonstrations: 10000
  cloning_steps: 1000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 500

# The lid's clone, then 1,000 PyBullet executions of its own proposals in the twin, labelled with the
# true correction (as peg-in-hole-forces-twin): seed 1 of the clone went from 91 % to 100 % of 100
# PyBullet episodes.
assembly-lid-insertion-twin:
  <<: *assembly-lid-insertion-cloned
  total_timesteps: 11000
  twin_demonstrations: 1000

assembly-hexagon-insertion:  # the nearest-point rule: with success_level 0.75 it was at 31 % after 50,000 steps
  env_id: tasktune/HexagonInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01}
  total_timesteps: 60000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 2500

assembly-lid-insertion:
  env_id: tasktune/LidInsertionForces-v0
  env_kwargs: {vision_error: true, memory: 1, distance_unit: 0.01, success_level: 0.75}
  total_timesteps: 100000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 2500

# The generalist (rl/generic_force_env.py): round, square and hexagonal parts, 40-60 mm wide, 1.5-3 mm
# of clearance per side, from 12 recordings of 400 points (`tasktune record generic-insertion`).
# Insertion forces' settings (no memory, distances in metres): see `tasktune bench ablations --only
# generalist-memory` for the assembly models' settings instead.
generic-insertion-forces:
  env_id: tasktune/GenericInsertionForces-v0
  env_kwargs: {vision_error: true}
  total_timesteps: 100000
  net_arch: [256, 256]
  action_noise_std: 0.1
  eval_freq: 5000

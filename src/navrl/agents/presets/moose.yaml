# Hyper-parameter presets for navrl/Moose-v0 (issue 6, seed 003), per algorithm.
# Every value can be overridden: navrl train --env navrl/Moose-v0 --algo ppo --sensing lidar-body \
#   --set env.curriculum.enabled=false --set env.stuck=progress ...
# so each of issue 6's changes (curriculum, stuck detector, shaping, algorithm, observation frame)
# is measured on its own against this file's defaults.
env_id: navrl/Moose-v0

# Seed 003 III-F as it was: A2C, learning rate 1e-4, gamma 0.99, entropy 0.01, an MLP with two
# hidden layers, ~100,000 steps per map cycling through maps (one world at a time: 64 robots x
# 1,563 batch steps = 100k steps, then the next world), the paper's reward, observation (sensing
# lidar: GPS, IMU, goal, 4-layer lidar) and stuck detector. Run with --sensing lidar.
# SB3's MlpPolicy gives the actor and the critic each their own [64, 64] (tanh) network; the
# paper's shared ReLU trunk is not expressible in a preset.
a2c:
  num_envs: 64
  torch_threads: 1
  eval_every: 250000
  checkpoint_every: 250000
  env: {pool: {size: 1, refresh_every_steps: 1563}}
  hyperparams:
    n_steps: 5
    learning_rate: 1.0e-4
    gamma: 0.99
    ent_coef: 0.01
    policy_kwargs: {net_arch: [64, 64]}

# navrl's learner: PPO on the body-frame observation with the lidar (--sensing lidar-body) and
# the success-driven curriculum of near goals on gentle copies of the worlds; seed 003's reward
# and stuck detector unchanged. Measured on moose-10x10 (2.5 M steps each, README "Moose-v0"):
# the body frame is what makes learning work (PPO on seed 003's absolute coordinates: 0 %); the
# progress stuck detector (env.stuck=progress) lets slow climbs go on but scores lower (86 vs 91 %)
# under the protocol's own stuck rule, so it is off here.
ppo:
  num_envs: 128
  torch_threads: 1
  eval_every: 250000
  checkpoint_every: 250000
  env:
    pool: {size: 8, refresh_every_steps: 20000}
    curriculum: {enabled: true, window_episodes: 200, promote_success: 0.7}
  hyperparams:
    n_steps: 64
    batch_size: 2048
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.0
    policy_kwargs: {net_arch: [64, 64]}

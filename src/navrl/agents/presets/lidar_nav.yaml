# Hyper-parameter presets for navrl/LidarNav-v0 (issue 7, seed 002), per algorithm.
# Train with navrl train, the scenario by name (it sets the sensing), for a wall-clock budget:
#   navrl train --env navrl/LidarNav-v0 --algo sac --scenario lidar-15 --timesteps 10000000 \
#       --set max_minutes=10 --out DIR
# (scenarios: no-obstacles, range-15, lidar-15, lidar-15-down-10; --scenario X is --set env.scenario=X).
# GoalFrameFeatures (navrl.agents.lidar_features) computes the goal's distance and bearing from the
# observation; without it SAC and PPO stayed below 10 % success in 1 M steps.
# Seed 002 trained with SB3 defaults for 2 M steps; these are sized for 10 minutes on a 2-core CPU:
# a batched env, small MLPs on one torch thread (DESIGN.md, "Speed facts"). Training adds a dense
# progress term (2 per metre of approach; seed 002's 3.2.4 tried dense rewards): with the sparse
# reward alone PPO learned in 300k steps only to stand still (0 % success, every episode timed out).
env_id: navrl/LidarNav-v0

sac:
  num_envs: 32
  torch_threads: 1
  env: {progress_reward: 2.0}
  hyperparams:
    learning_rate: 1.0e-3
    buffer_size: 300000
    learning_starts: 5000
    batch_size: 512
    train_freq: 1
    gradient_steps: 2
    gamma: 0.99
    tau: 0.01
    policy_kwargs: {net_arch: [128, 128], features_extractor_class: 'navrl.agents.lidar_features:GoalFrameFeatures'}

ppo:
  num_envs: 256
  torch_threads: 1
  env: {progress_reward: 2.0}
  hyperparams:
    n_steps: 64
    batch_size: 4096
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.0
    policy_kwargs: {net_arch: [128, 128], features_extractor_class: 'navrl.agents.lidar_features:GoalFrameFeatures'}

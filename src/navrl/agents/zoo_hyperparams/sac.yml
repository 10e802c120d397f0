# RL Zoo 3 hyperparameters (sac) for navrl's envs, generated from navrl's presets
# (src/navrl/agents/presets/*.yaml) by: navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams
# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`
# registers with the preset's env options (its sensing included), so RL Zoo's training and
# evaluation envs get the same options without --env-kwargs. Train, e.g.:
#   python -m rl_zoo3.train --algo sac --env navrl-zoo/LidarNav-sac-range-10-v0 \
#       --gym-packages navrl.agents.zoo -conf sac.yml --num-threads 1 --seed 0
# Env options of each id:
#   navrl-zoo/LidarNav-sac-range-10-v0: {'progress_reward': 2.0, 'sensing': 'range-10'}
#   navrl-zoo/LidarNav-sac-lidar-100-v0: {'progress_reward': 2.0, 'sensing': 'lidar-100'}
#   navrl-zoo/LidarNav-sac-lidar-100-to-10-v0: {'progress_reward': 2.0, 'sensing': 'lidar-100-to-10'}

navrl-zoo/LidarNav-sac-range-10-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.001
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 512
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.01
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)
navrl-zoo/LidarNav-sac-lidar-100-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.001
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 512
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.01
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)
navrl-zoo/LidarNav-sac-lidar-100-to-10-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.001
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 512
  train_freq: 4
  gradient_steps: 2
  gamma: 0.99
  tau: 0.01
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)

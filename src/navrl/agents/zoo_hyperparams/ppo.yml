# RL Zoo 3 hyperparameters (ppo) for navrl's envs, generated from navrl's presets
# (src/navrl/agents/presets/*.yaml) by: navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams
# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`
# registers with the preset's env options (its sensing included), so RL Zoo's training and
# evaluation envs get the same options without --env-kwargs. Train, e.g.:
#   python -m rl_zoo3.train --algo ppo --env navrl-zoo/RoughTerrain-ppo-zero-v0 \
#       --gym-packages navrl.agents.zoo -conf ppo.yml --num-threads 1 --seed 0
# Env options of each id:
#   navrl-zoo/RoughTerrain-ppo-zero-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'zero'}
#   navrl-zoo/RoughTerrain-ppo-immediate-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'immediate'}
#   navrl-zoo/RoughTerrain-ppo-local-centered-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-centered'}
#   navrl-zoo/RoughTerrain-ppo-local-ahead-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-ahead'}
#   navrl-zoo/Moose-ppo-lidar-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'curriculum': {'enabled': True, 'window_episodes': 200, 'promote_success': 0.7}, 'sensing': 'lidar'}
#   navrl-zoo/Moose-ppo-zero-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'curriculum': {'enabled': True, 'window_episodes': 200, 'promote_success': 0.7}, 'sensing': 'zero'}
#   navrl-zoo/Moose-ppo-lidar-body-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'curriculum': {'enabled': True, 'window_episodes': 200, 'promote_success': 0.7}, 'sensing': 'lidar-body'}
#   navrl-zoo/Moose-ppo-zero-body-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'curriculum': {'enabled': True, 'window_episodes': 200, 'promote_success': 0.7}, 'sensing': 'zero-body'}
#   navrl-zoo/LidarNav-ppo-range-10-v0: {'progress_reward': 2.0, 'sensing': 'range-10'}
#   navrl-zoo/LidarNav-ppo-lidar-100-v0: {'progress_reward': 2.0, 'sensing': 'lidar-100'}
#   navrl-zoo/LidarNav-ppo-lidar-100-to-10-v0: {'progress_reward': 2.0, 'sensing': 'lidar-100-to-10'}
#   navrl-zoo/IndoorExplore-ppo-O1-v0: {'sensing': 'O1'}
#   navrl-zoo/IndoorExplore-ppo-O2-full-v0: {'sensing': 'O2-full'}
#   navrl-zoo/IndoorExplore-ppo-O2-filtered-v0: {'sensing': 'O2-filtered'}
#   navrl-zoo/IndoorExplore-ppo-S-full-v0: {'sensing': 'S-full'}
#   navrl-zoo/IndoorExplore-ppo-S-filtered-v0: {'sensing': 'S-filtered'}
#   navrl-zoo/UAVGoalNav-ppo-O1-v0: {'preset': 'randomized', 'sensing': 'O1'}
#   navrl-zoo/UAVGoalNav-ppo-O1-full-v0: {'preset': 'randomized', 'sensing': 'O1-full'}
#   navrl-zoo/UAVGoalNav-ppo-O2-v0: {'preset': 'randomized', 'sensing': 'O2'}
#   navrl-zoo/UAVGoalNav-ppo-state-v0: {'preset': 'randomized', 'sensing': 'state'}
#   navrl-zoo/WaypointNav3D-ppo-depth-v0: {'sensing': 'depth'}
#   navrl-zoo/WaypointNav3D-ppo-paper-depth-v0: {'sensing': 'depth'}
#   navrl-zoo/WaypointExplore-ppo-paper-toys-crop-v0: {'sensing': 'crop'}
#   navrl-zoo/WaypointExplore-ppo-paper-office-crop-v0: {'sensing': 'crop'}
#   navrl-zoo/WaypointExplore-ppo-crop-v0: {'sensing': 'crop'}

navrl-zoo/RoughTerrain-ppo-zero-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-ppo-immediate-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-ppo-local-centered-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0006
  n_steps: 1024
  batch_size: 4096
  n_epochs: 2
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch=[64, 64], features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''PatchStateExtractor'']).PatchStateExtractor, features_extractor_kwargs={''layout'':
    ''patchify'', ''channels'': [4]})'
navrl-zoo/RoughTerrain-ppo-local-ahead-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0006
  n_steps: 1024
  batch_size: 4096
  n_epochs: 2
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch=[64, 64], features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''PatchStateExtractor'']).PatchStateExtractor, features_extractor_kwargs={''layout'':
    ''patchify'', ''channels'': [4]})'
navrl-zoo/Moose-ppo-lidar-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-ppo-zero-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-ppo-lidar-body-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-ppo-zero-body-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/LidarNav-ppo-range-10-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 2048
  batch_size: 4096
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)
navrl-zoo/LidarNav-ppo-lidar-100-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 2048
  batch_size: 4096
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)
navrl-zoo/LidarNav-ppo-lidar-100-to-10-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 2048
  batch_size: 4096
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: dict(net_arch=[128, 128], features_extractor_class=__import__('navrl.agents.lidar_features', fromlist=['GoalFrameFeatures']).GoalFrameFeatures)
navrl-zoo/IndoorExplore-ppo-O1-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/IndoorExplore-ppo-O2-full-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/IndoorExplore-ppo-O2-filtered-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/IndoorExplore-ppo-S-full-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/IndoorExplore-ppo-S-filtered-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/UAVGoalNav-ppo-O1-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, log_std_init=-0.5)'
navrl-zoo/UAVGoalNav-ppo-O1-full-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, log_std_init=-0.5)'
navrl-zoo/UAVGoalNav-ppo-O2-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, log_std_init=-0.5)'
navrl-zoo/UAVGoalNav-ppo-state-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.995
  gae_lambda: 0.95
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''stable_baselines3.common.torch_layers'', fromlist=[''FlattenExtractor'']).FlattenExtractor,
    log_std_init=-0.5)'
navrl-zoo/WaypointNav3D-ppo-depth-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 1024
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  vf_coef: 0.5
  policy_kwargs: 'dict(net_arch={''pi'': [64], ''vf'': [64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/WaypointNav3D-ppo-paper-depth-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 1
  learning_rate: 1.0e-05
  n_steps: 2048
  batch_size: 128
  n_epochs: 8
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  target_kl: 0.03
  vf_coef: 0.5
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [32], ''vf'': []}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''Seed004Encoder'']).Seed004Encoder, features_extractor_kwargs={''channels'':
    [16, 32, 64], ''kernel_size'': 3, ''padding'': 1, ''max_pool'': [True, True, False], ''activation'': ''leaky_relu'', ''vector'': [32, 32], ''shared'': [32, 32]})'
navrl-zoo/WaypointExplore-ppo-paper-toys-crop-v0:
  n_timesteps: 1126400
  policy: MultiInputPolicy
  n_envs: 1
  learning_rate: 2.0e-06
  n_steps: 512
  batch_size: 64
  n_epochs: 16
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  vf_coef: 0.5
  ent_coef: 0.01
  target_kl: null
  policy_kwargs: 'dict(net_arch={''pi'': [32, 32, 32], ''vf'': [32, 32]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/WaypointExplore-ppo-paper-office-crop-v0:
  n_timesteps: 307200
  policy: MultiInputPolicy
  n_envs: 1
  learning_rate: 1.0e-08
  n_steps: 512
  batch_size: 128
  n_epochs: 8
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  vf_coef: 0.05
  ent_coef: 0.5
  target_kl: 0.1
  policy_kwargs: 'dict(net_arch={''pi'': [32, 32, 32], ''vf'': [32, 32]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'
navrl-zoo/WaypointExplore-ppo-crop-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 1024
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  vf_coef: 0.5
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [32, 32, 32], ''vf'': [32, 32]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64})'

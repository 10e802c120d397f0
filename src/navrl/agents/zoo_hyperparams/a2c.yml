# RL Zoo 3 hyperparameters (a2c) for navrl's envs, generated from navrl's presets
# (src/navrl/agents/presets/*.yaml) by: navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams
# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`
# registers with the preset's env options (its sensing included), so RL Zoo's training and
# evaluation envs get the same options without --env-kwargs. Train, e.g.:
#   python -m rl_zoo3.train --algo a2c --env navrl-zoo/RoughTerrain-a2c-zero-v0 \
#       --gym-packages navrl.agents.zoo -conf a2c.yml --num-threads 1 --seed 0
# Env options of each id:
#   navrl-zoo/RoughTerrain-a2c-zero-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'zero'}
#   navrl-zoo/RoughTerrain-a2c-immediate-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'immediate'}
#   navrl-zoo/RoughTerrain-a2c-local-centered-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-centered'}
#   navrl-zoo/RoughTerrain-a2c-local-ahead-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-ahead'}
#   navrl-zoo/Moose-a2c-lidar-v0: {'pool': {'size': 1, 'refresh_every_steps': 1563}, 'sensing': 'lidar'}
#   navrl-zoo/Moose-a2c-zero-v0: {'pool': {'size': 1, 'refresh_every_steps': 1563}, 'sensing': 'zero'}
#   navrl-zoo/Moose-a2c-lidar-body-v0: {'pool': {'size': 1, 'refresh_every_steps': 1563}, 'sensing': 'lidar-body'}
#   navrl-zoo/Moose-a2c-zero-body-v0: {'pool': {'size': 1, 'refresh_every_steps': 1563}, 'sensing': 'zero-body'}

navrl-zoo/RoughTerrain-a2c-zero-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0007
  n_steps: 256
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-a2c-immediate-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0007
  n_steps: 256
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-a2c-local-centered-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0007
  n_steps: 256
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-a2c-local-ahead-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0007
  n_steps: 256
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-a2c-lidar-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0001
  n_steps: 40
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-a2c-zero-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0001
  n_steps: 40
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-a2c-lidar-body-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0001
  n_steps: 40
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/Moose-a2c-zero-body-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0001
  n_steps: 40
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64

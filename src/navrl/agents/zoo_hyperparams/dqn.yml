# RL Zoo 3 hyperparameters (dqn) for navrl's envs, generated from navrl's presets
# (src/navrl/agents/presets/*.yaml) by: navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams
# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`
# registers with the preset's env options (its sensing included), so RL Zoo's training and
# evaluation envs get the same options without --env-kwargs. Train, e.g.:
#   python -m rl_zoo3.train --algo dqn --env navrl-zoo/RoughTerrain-dqn-zero-v0 \
#       --gym-packages navrl.agents.zoo -conf dqn.yml --num-threads 1 --seed 0
# Env options of each id:
#   navrl-zoo/RoughTerrain-dqn-zero-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'zero'}
#   navrl-zoo/RoughTerrain-dqn-immediate-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'immediate'}
#   navrl-zoo/RoughTerrain-dqn-local-centered-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-centered'}
#   navrl-zoo/RoughTerrain-dqn-local-ahead-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-ahead'}

navrl-zoo/RoughTerrain-dqn-zero-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0005
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  target_update_interval: 2000
  exploration_fraction: 0.2
  exploration_final_eps: 0.02
  gamma: 0.99
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-dqn-immediate-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 8
  learning_rate: 0.0005
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  target_update_interval: 2000
  exploration_fraction: 0.2
  exploration_final_eps: 0.02
  gamma: 0.99
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-dqn-local-centered-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0005
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  target_update_interval: 2000
  exploration_fraction: 0.2
  exploration_final_eps: 0.02
  gamma: 0.99
  policy_kwargs:
    net_arch:
    - 64
    - 64
navrl-zoo/RoughTerrain-dqn-local-ahead-v0:
  n_timesteps: 1000000
  policy: MultiInputPolicy
  n_envs: 8
  learning_rate: 0.0005
  buffer_size: 200000
  learning_starts: 5000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  target_update_interval: 2000
  exploration_fraction: 0.2
  exploration_final_eps: 0.02
  gamma: 0.99
  policy_kwargs:
    net_arch:
    - 64
    - 64

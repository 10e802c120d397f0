# RL Zoo 3 hyperparameters (ppo_lstm) for navrl's envs, generated from navrl's presets
# (src/navrl/agents/presets/*.yaml) by: navrl zoo-hyperparams src/navrl/agents/zoo_hyperparams
# Do not edit: change the preset and regenerate. Each key is an env id that `import navrl.agents.zoo`
# registers with the preset's env options (its sensing included), so RL Zoo's training and
# evaluation envs get the same options without --env-kwargs. Train, e.g.:
#   python -m rl_zoo3.train --algo ppo_lstm --env navrl-zoo/RoughTerrain-recurrent-ppo-zero-v0 \
#       --gym-packages navrl.agents.zoo -conf ppo_lstm.yml --num-threads 1 --seed 0
# Env options of each id:
#   navrl-zoo/RoughTerrain-recurrent-ppo-zero-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'zero'}
#   navrl-zoo/RoughTerrain-recurrent-ppo-immediate-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'immediate'}
#   navrl-zoo/RoughTerrain-recurrent-ppo-local-centered-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-centered'}
#   navrl-zoo/RoughTerrain-recurrent-ppo-local-ahead-v0: {'pool': {'size': 8, 'refresh_every_steps': 20000}, 'sensing': 'local-ahead'}
#   navrl-zoo/IndoorExplore-recurrent-ppo-O1-v0: {'preset': 'a2-o1-rnn', 'sensing': 'O1'}
#   navrl-zoo/IndoorExplore-recurrent-ppo-O2-full-v0: {'preset': 'a2-o1-rnn', 'sensing': 'O2-full'}
#   navrl-zoo/IndoorExplore-recurrent-ppo-O2-filtered-v0: {'preset': 'a2-o1-rnn', 'sensing': 'O2-filtered'}
#   navrl-zoo/IndoorExplore-recurrent-ppo-S-full-v0: {'preset': 'a2-o1-rnn', 'sensing': 'S-full'}
#   navrl-zoo/IndoorExplore-recurrent-ppo-S-filtered-v0: {'preset': 'a2-o1-rnn', 'sensing': 'S-filtered'}

navrl-zoo/RoughTerrain-recurrent-ppo-zero-v0:
  n_timesteps: 1000000
  policy: MlpLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
    lstm_hidden_size: 64
navrl-zoo/RoughTerrain-recurrent-ppo-immediate-v0:
  n_timesteps: 1000000
  policy: MlpLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
    lstm_hidden_size: 64
navrl-zoo/RoughTerrain-recurrent-ppo-local-centered-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
    lstm_hidden_size: 64
navrl-zoo/RoughTerrain-recurrent-ppo-local-ahead-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 2048
  n_epochs: 4
  gamma: 0.99
  ent_coef: 0.01
  policy_kwargs:
    net_arch:
    - 64
    - 64
    lstm_hidden_size: 64
navrl-zoo/IndoorExplore-recurrent-ppo-O1-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64}, lstm_hidden_size=128, n_lstm_layers=1)'
navrl-zoo/IndoorExplore-recurrent-ppo-O2-full-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64}, lstm_hidden_size=128, n_lstm_layers=1)'
navrl-zoo/IndoorExplore-recurrent-ppo-O2-filtered-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64}, lstm_hidden_size=128, n_lstm_layers=1)'
navrl-zoo/IndoorExplore-recurrent-ppo-S-full-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64}, lstm_hidden_size=128, n_lstm_layers=1)'
navrl-zoo/IndoorExplore-recurrent-ppo-S-filtered-v0:
  n_timesteps: 1000000
  policy: MultiInputLstmPolicy
  n_envs: 8
  learning_rate: 0.0003
  n_steps: 448
  batch_size: 896
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  policy_kwargs: 'dict(net_arch={''pi'': [128, 64], ''vf'': [128, 64]}, features_extractor_class=__import__(''navrl.agents.extractors'', fromlist=[''ImageStackExtractor'']).ImageStackExtractor, features_extractor_kwargs={''features'':
    64}, lstm_hidden_size=128, n_lstm_layers=1)'

# Hyper-parameter presets for navrl/IndoorExplore-v0 (issue 16, seed 001), per algorithm.
# The env preset picks seed 001's model (a1-o1, a1-o2-full, a2-o1, a2-o2-filtered; a2-o1-rnn with
# recurrent-ppo; small), the rest of the env is overridable field by field:
#   navrl train --env navrl/IndoorExplore-v0 --algo ppo --set env.preset=a2-o1 \
#       --set env.world.procedural_worlds=200 --set env.world.spawn_poses=0 --out DIR
# Seed 001 (4.2.2, 5.2.2): actor and critic MLPs of 128 and 64 units, categorical actions, two
# pretrained ResNet18 encoders (weights this project cannot download: small CNNs sized to the inputs
# instead, ImageStackExtractor: one patch embedding per entry), and the fix that made it converge:
# "the batch size was increased from 256 to 3500 interactions" per update. Here an update takes
# 32 robots x 112 steps = 3,584 samples, in 4 minibatches of 896, 4 epochs.
# num_envs: a 2-core CPU renders ~15-20 k camera images per second while the learner, not the
# env, sets the pace (DESIGN.md, "Speed facts"); 32 rows keep a rollout to ~0.2 s of env time.
# gamma 0.99 (a 100-step, 25 s horizon: the area reward is dense); ent_coef 0.01 keeps the
# primitives mixed early on (the seed gives neither).
env_id: navrl/IndoorExplore-v0

ppo:
  num_envs: 32
  torch_threads: 1
  eval_every: 200000
  checkpoint_every: 200000
  hyperparams:
    n_steps: 112
    batch_size: 896
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
    policy_kwargs:
      net_arch: {pi: [128, 64], vf: [128, 64]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

# O1 + A2 + RNN (seed 001: an RNN between the feature extractors and the actor-critic heads, on the
# concatenated features): sb3-contrib's RecurrentPPO with one 128-unit LSTM, the same heads.
recurrent-ppo:
  num_envs: 32
  torch_threads: 1
  eval_every: 200000
  checkpoint_every: 200000
  env: {preset: a2-o1-rnn}
  hyperparams:
    n_steps: 112
    batch_size: 896
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    policy_kwargs:
      net_arch: {pi: [128, 64], vf: [128, 64]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}
      lstm_hidden_size: 128
      n_lstm_layers: 1

# DAgger (navrl.agents.dagger): the same network learns to act like the frontier explorer on its own
# states. The teacher reads the drone's own map through planner_info and re-plans every step (its
# action is then a function of the map, which the student sees as its crop); the student sees only
# the observation. 32 rows x 128 steps = 4,096 labelled states per iteration; the teacher's share of the
# actions starts at 1 and falls by 0.8 per iteration (3 % after 16 iterations, 65 k states).
dagger:
  num_envs: 32
  torch_threads: 1
  eval_every: 200000
  checkpoint_every: 200000
  hyperparams:
    teacher: frontier
    teacher_options: {replan: always}  # indoor-explore-val: 96 % in 483 steps vs 93 % in 636 (benchmarks/frontier_replan.py)
    beta: 1.0
    beta_decay: 0.8
    capacity: 300000
    bc_epochs: 2.0
    done_keep: 0.05
    n_steps: 128
    batch_size: 256
    learning_rate: 3.0e-4
    policy_kwargs:
      net_arch: {pi: [128, 64], vf: [128, 64]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

# Hyper-parameter presets for navrl/WaypointNav3D-v0 (issue 18, seed 004 local navigation), per algorithm.
# Training flies office variants 0-63 with endless waypoints (a termination draws the next one; an episode
# ends at a collision or after 512 steps, the code's); the kept model is selected on waypoint-nav-3d-val
# (one waypoint per case, eval_test_set: auto) and reported on waypoint-nav-3d-200:
#   navrl train --env navrl/WaypointNav3D-v0 --algo ppo --sensing depth --timesteps 20000000 \
#       --set max_minutes=30 --out DIR
# Baselines on the same sets: waypoint-a-star (privileged upper bound), waypoint-reactive (depth only).
env_id: navrl/WaypointNav3D-v0

# navrl's preset, sized for speed on a 2-core CPU: the learner sets the pace (DESIGN.md, "Speed facts"), so
# a small patch encoder for the 64 x 64 depth (ImageStackExtractor: 4 x 4 patches to 16 channels, a 3 x 3
# stride-2 convolution to 32, Linear to 64; the goal vector through a Linear to 64), heads of 64, and large
# updates: 64 robots x 64 steps = 4,096 samples, 4 minibatches of 1,024, 4 epochs. gamma 0.99 (a 100-step
# horizon: a waypoint 5-10 m away takes 30-80 moves), lr 3e-4 (the seed's 1e-5 is for 2,700 epochs of 2,048
# steps, ~5.5 M samples; issue 18 asks for <= 30 minutes). Sized, not tuned: the lead's training run tunes it.
ppo:
  num_envs: 64
  torch_threads: 1
  eval_every: 250000
  checkpoint_every: 500000
  hyperparams:
    n_steps: 64
    batch_size: 1024
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
    vf_coef: 0.5
    policy_kwargs:
      net_arch: {pi: [64], vf: [64]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

# Seed 004's own (Tables 3.2-3.3 and the code's parameters file): PPO gamma 0.99, lambda 0.95, clip 0.2,
# lr 1e-5, 2,700 epochs x 2,048 steps (5.53 M steps), minibatch 128, 8 passes, KL stop 0.03, value 0.5,
# entropy 0.01, one environment. Network: a visual encoder of 3 x 3 convolutions [16, 32, 64], padding 1,
# max-pooling after the first two (code: max_pool_config [true, true, false]), LeakyReLU; a vector encoder
# [32, 32] for the goal; concatenated, shared layers [32, 32]; a categorical head [32] and a one-unit critic.
# In SB3 terms: the encoders and the shared layers are the features extractor (Seed004Encoder, which navrl
# does not have yet: the lead adds it to navrl.agents.extractors), then net_arch pi [32], vf [].
# navrl train selects presets by algorithm name: run this one with --algo ppo and the fields below as
# --set overrides until train.py can pick a named preset.
ppo-paper:
  num_envs: 1
  torch_threads: 1
  eval_every: 204800
  checkpoint_every: 204800
  hyperparams:
    n_steps: 2048
    batch_size: 128
    n_epochs: 8
    learning_rate: 1.0e-5
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    target_kl: 0.03
    vf_coef: 0.5
    ent_coef: 0.01
    policy_kwargs:
      net_arch: {pi: [32], vf: []}
      features_extractor_class: navrl.agents.extractors:Seed004Encoder
      features_extractor_kwargs:
        channels: [16, 32, 64]
        kernel_size: 3
        padding: 1
        max_pool: [true, true, false]
        activation: leaky_relu
        vector: [32, 32]
        shared: [32, 32]

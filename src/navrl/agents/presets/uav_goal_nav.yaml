# Hyper-parameter presets for navrl/UAVGoalNav-v0 (issue 17, seed 001 Task 1), per algorithm.
# Train on the randomized layouts (the issue's goals are on the uav-goal-nav-100 test set; the run
# selects its kept model on uav-goal-nav-val), for a wall-clock budget:
#   navrl train --env navrl/UAVGoalNav-v0 --algo ppo --sensing O2 --timesteps 20000000 \
#       --set max_minutes=30 --out DIR
# (--set env.preset=paper trains on the seed's single fixed scene instead.)
# Seed 001 (4.2.1): PPO, a CNN for the images, vector observations flattened, actor and critic MLPs of
# 128 and 64 units, independent Gaussians for (v_x, v_y, w_z). ImageStackExtractor: a small patch-CNN
# per image entry (depth, semantics) and a Linear for the state vector (DESIGN.md, "Speed facts": the
# learner sets the pace, so the encoder is sized to the 48 x 64 input, not an Atari network).
# Rate: an env step is 0.016 s (62.5 Hz, the seed's); a flight to a goal 4-9 m away takes 300-600
# steps, so gamma 0.995 (a 200-step, 3.2 s horizon: the +10 goal reward 400 steps ahead still counts
# 0.13) with GAE lambda 0.95. An update takes 64 robots x 128 steps = 8,192 samples (2 s of flight per
# robot), 4 minibatches of 2,048, 4 epochs. log_std_init -0.5 (std 0.6): the controller's 0.4 s
# reference filter averages per-step noise away, so a wider Gaussian mostly jitters in place.
# The seed gives no hyper-parameters; these are sized, not tuned (the lead's training run tunes them).
env_id: navrl/UAVGoalNav-v0

ppo:
  num_envs: 64
  torch_threads: 1
  env: {preset: randomized}
  eval_every: 500000
  checkpoint_every: 500000
  hyperparams:
    n_steps: 128
    batch_size: 2048
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.995
    gae_lambda: 0.95
    ent_coef: 0.0
    clip_range: 0.2
    policy_kwargs:
      net_arch: {pi: [128, 64], vf: [128, 64]}
      features_extractor_class: ImageStackExtractor
      log_std_init: -0.5
  sensing:
    state:  # no camera: a flat Box observation, flattened into the MLPs
      hyperparams:
        policy_kwargs: {features_extractor_class: FlattenExtractor}

# Hyper-parameter presets for navrl/WaypointExplore-v0 (issue 18, seed 004 §3.5, Tables 3.4-3.5).
# Seed 004's global planner: a visual encoder conv [16, 32, 64] 3 x 3 without pooling on the map crop,
# shared layers [32, 32], a Gaussian head [32] with a softplus std (SB3's PPO: a state-independent
# log-std instead; ImageStackExtractor sized to the crop stands in for the conv stack).
#   navrl train --env navrl/WaypointExplore-v0 --algo ppo-paper-toys --out DIR
env_id: navrl/WaypointExplore-v0

# Table 3.5, "Naive" (toy maps): 2,200 epochs x 512 steps, minibatch 64, 16 passes, no KL stop.
ppo-paper-toys:
  num_envs: 1
  torch_threads: 1
  total_timesteps: 1126400
  hyperparams:
    n_steps: 512
    batch_size: 64
    n_epochs: 16
    learning_rate: 2.0e-6
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    vf_coef: 0.5
    ent_coef: 0.01
    target_kl: null
    policy_kwargs:
      net_arch: {pi: [32, 32, 32], vf: [32, 32]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

# Table 3.5, "Viktoria" (office, pre-trained navigator): 600 epochs x 512, minibatch 128, 8 passes, KL 0.1,
# value 0.05, entropy 0.5, lr 1e-8 (which barely moves the weights).
ppo-paper-office:
  num_envs: 1
  torch_threads: 1
  total_timesteps: 307200
  hyperparams:
    n_steps: 512
    batch_size: 128
    n_epochs: 8
    learning_rate: 1.0e-8
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    vf_coef: 0.05
    ent_coef: 0.5
    target_kl: 0.1
    policy_kwargs:
      net_arch: {pi: [32, 32, 32], vf: [32, 32]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

# navrl: the same network, a batch of 64 rows, a normal learning rate (untuned: the lead's training issue).
ppo:
  num_envs: 64
  torch_threads: 1
  eval_every: 100000
  checkpoint_every: 100000
  hyperparams:
    n_steps: 64
    batch_size: 1024
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    vf_coef: 0.5
    ent_coef: 0.01
    policy_kwargs:
      net_arch: {pi: [32, 32, 32], vf: [32, 32]}
      features_extractor_class: ImageStackExtractor
      features_extractor_kwargs: {features: 64}

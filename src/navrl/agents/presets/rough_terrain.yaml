# Hyper-parameter presets for navrl/RoughTerrain-v0, per algorithm (RL-Zoo style).
# `sensing:` entries override the algorithm's values for one sensing input. Every value can be
# overridden from the command line: navrl train ... --set hyperparams.learning_rate=1e-3
# Batched env, large minibatches, few epochs and small networks decide speed on a 2-core CPU
# (DESIGN.md, "Speed facts").
env_id: navrl/RoughTerrain-v0

ppo:
  num_envs: 256
  torch_threads: 1
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    n_steps: 32
    batch_size: 2048
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    policy_kwargs: {net_arch: [64, 64]}
  sensing:
    # The elevation patch through a patch embedding (navrl.agents.extractors, layout "patchify":
    # one 4 x 4 stride-4 convolution, 4 channels, then the Linear): ~3x cheaper to train than the
    # three-convolution "coarse" CNN, and the learner's time decides the pace here (it runs near
    # the CPU's matrix speed). 4 channels train 18 % faster than 8 and reached 94 % vs 93 % on
    # local-ahead after 5 M steps. Two epochs over 4,096-sample minibatches at twice the learning
    # rate: half the update time for the same success after 300k steps (issue 4 note). One torch
    # thread: a second one gains nothing on 2 cores and collapses when anything else runs.
    local-centered: &patch_policy
      hyperparams:
        n_epochs: 2
        batch_size: 4096
        learning_rate: 6.0e-4
        policy_kwargs:
          net_arch: [64, 64]
          features_extractor_class: PatchStateExtractor
          features_extractor_kwargs: {layout: patchify, channels: [4]}
    local-ahead: *patch_policy

a2c:
  num_envs: 256
  torch_threads: 1
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    n_steps: 8
    learning_rate: 7.0e-4
    gamma: 0.99
    ent_coef: 0.01
    policy_kwargs: {net_arch: [64, 64]}

dqn:
  num_envs: 64
  torch_threads: 1
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    learning_rate: 5.0e-4
    buffer_size: 200000
    learning_starts: 5000
    batch_size: 256
    train_freq: 1
    gradient_steps: 4
    target_update_interval: 2000
    exploration_fraction: 0.2
    exploration_final_eps: 0.02
    gamma: 0.99
    policy_kwargs: {net_arch: [64, 64]}

# Rainbow (navrl.agents.rainbow): the dqn entry's budget with C51 over [-10, 80] (the rings pay
# ~26 in all, the goal 50: a support of [-20, 20] clipped every goal), dueling, double-Q, 3-step
# returns and prioritised replay. A probe on immediate sensing with 256 envs, one gradient step of
# 512 per batch step and lr 1e-3 reached 71 % of rough-terrain-100 after 500k steps (35 s), then
# drifted to ~60 % by 3 M; not tuned further (the seed's agent is rainbow-lstm below).
rainbow:
  num_envs: 64
  torch_threads: 1
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    learning_rate: 5.0e-4
    buffer_size: 200000
    learning_starts: 5000
    batch_size: 256
    train_freq: 1
    gradient_steps: 4
    target_update_interval: 2000
    exploration_fraction: 0.2
    exploration_final_eps: 0.02
    gamma: 0.99
    n_step: 3
    v_min: -10.0
    v_max: 80.0
    policy_kwargs: {net_arch: [64, 64]}

recurrent-ppo:
  num_envs: 256
  torch_threads: 1
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    n_steps: 32
    batch_size: 2048
    n_epochs: 4
    learning_rate: 3.0e-4
    gamma: 0.99
    ent_coef: 0.01
    policy_kwargs: {net_arch: [64, 64], lstm_hidden_size: 64}

# Rainbow-LSTM (navrl.agents.rainbow_lstm), seed 000's agent: encoder -> LSTM 64 -> FC 64 -> dueling
# C51 heads; sequences of 8 burn-in + 16 learnt steps, 32 sequences (512 learnt steps) per gradient
# step, one gradient step per batch step of 256 rows (replay ratio 2). Values: C51 over [-10, 80]
# (the rings pay ~26 in all, the goal 50). A checkpoint pickles the whole replay buffer (2.6 GB
# with the patch, ~9 s to write; 0.6 GB without): every 1 M steps, not every 100k, which had
# halved the local runs' pace (3.5k -> 8k steps/s each, two runs on the two cores).
rainbow-lstm:
  num_envs: 256
  torch_threads: 1
  eval_every: 250000
  checkpoint_every: 1000000
  env: {pool: {size: 8, refresh_every_steps: 20000}}
  hyperparams:
    learning_rate: 5.0e-4
    buffer_size: 1000000
    learning_starts: 20000
    batch_size: 32
    burn_in: 8
    sequence_length: 16
    lstm_hidden_size: 64
    train_freq: 1
    gradient_steps: 1
    target_update_interval: 8000
    exploration_fraction: 0.1
    exploration_final_eps: 0.02
    gamma: 0.99
    n_step: 3
    v_min: -10.0
    v_max: 80.0
    policy_kwargs: {net_arch: [64, 64]}
  sensing:
    # seed 000's self-attention modules on every input (navrl.agents.extractors): sigmoid gates
    # on the state vector; for the elevation patch a softmax over the cells of the patch
    # embedding (and the gates on the state). Gate scale 2 with the last layers at zero: attention
    # starts as the identity (the network without it) instead of halving every state input; with
    # the seed's plain sigmoid (scale 1) the immediate agent reached 77 % against 85 % without.
    # `--set hyperparams.policy_kwargs.features_extractor_kwargs.attention=false` trains the same
    # network without them.
    zero: &state_attention
      hyperparams:
        policy_kwargs:
          net_arch: [64, 64]
          features_extractor_class: StateAttentionExtractor
          features_extractor_kwargs: {attention: true, gate_scale: 2.0}
    immediate: *state_attention
    # The patch makes each gradient step ~4x dearer (the learner sets the pace): one gradient step
    # per two batch steps (replay ratio 1) and a 300k buffer (each step stores two 4 KB patches).
    # The learning rate falls linearly to a tenth over `timesteps` (12 M: the end of a 27-minute
    # run here): at a constant 5e-4 the periodic evaluations swung between 88 and 95 %.
    local-centered: &patch_attention
      hyperparams:
        learning_rate: {start: 5.0e-4, end: 5.0e-5}
        train_freq: 2
        buffer_size: 300000
        policy_kwargs:
          net_arch: [64, 64]
          features_extractor_class: PatchStateExtractor
          features_extractor_kwargs: {layout: patchify, channels: [4], attention: true, attention_gate_scale: 2.0}
    local-ahead: *patch_attention
    # seed 000's extended architecture (issue 20): the same network, its state 6 columns wider
    # (the previous step's dx, dy, dpsi in the previous body frame and the previous action one-hot)
    local-ahead+odom: *patch_attention
  # `dynamics:` entries apply when the run's env.dynamics names them (after the sensing entry, before
  # the command line's overrides). slip: seed 000's physics experiment (Table II), for the original
  # (--sensing local-ahead) and the extended (--sensing local-ahead+odom) agent alike:
  #   navrl train --algo rainbow-lstm --sensing local-ahead --set env.dynamics=slip --out runs/rl-slip-original
  #   navrl train --algo rainbow-lstm --sensing local-ahead+odom --set env.dynamics=slip --out runs/rl-slip-extended
  # trained on the batched slip model with mu drawn per episode from U(0.1, 1.0) (physics.friction:
  # train); the periodic evaluations run rough-terrain-val under the same dynamics and friction range
  # (navrl.eval.training: each case draws its mu from the case's seeded generator, the same on every
  # evaluation), so the kept model is the one best over the whole friction range. Table II then
  # evaluates both in MuJoCo at the three levels (benchmarks/table_ii.py).
  # Measured (issue 20): local-ahead+odom on slip trains at 5.7k steps per CPU-second after learning
  # starts (171,520 steps in 30.3 s of one core, with the machine loaded), so 12 M steps take ~35 min of
  # one core plus 24 validation runs; max_minutes stops a slower run inside the hour.
  dynamics:
    slip:
      env: {dynamics: slip, physics: {friction: train}}
      timesteps: 12000000
      eval_every: 500000
      max_minutes: 58

#!/usr/bin/env bash
# Regenerates results/moose-10x10 (issue 6): trains the learned policies, ships them (navrl export), evaluates
# every method on the moose-10x10 test set. Run from the repository root. Each training run
# takes 3 to 6 minutes on the 2-core development machine.
# The last command alone (navrl eval with the shipped agents) regenerates the table exactly.
set -euo pipefail
navrl=.venv/bin/navrl
train() { nice -n 5 "$navrl" train --env navrl/Moose-v0 --no-progress "$@"; }

# seed 003's A2C as it was (preset a2c: lr 1e-4, gamma 0.99, entropy 0.01, [64, 64], ~100 k steps
# per map cycling through maps, the paper's observation, reward and stuck detector), 3 M steps
train --algo a2c --sensing lidar --timesteps 3000000 --set eval_every=1000000 --out runs/moose-a2c-paper
# navrl's learner (preset ppo): PPO, body-frame observation + lidar, curriculum, seed 003's stuck detector
train --algo ppo --sensing lidar-body --timesteps 5000000 --set eval_every=1000000 --out runs/moose-ppo
# the same without the curriculum
train --algo ppo --sensing lidar-body --timesteps 5000000 --set eval_every=1000000 \
    --set env.curriculum.enabled=false --out runs/moose-ppo-no-curriculum

if [[ ${ABLATIONS:-0} == 1 ]]; then  # the README's one-change-at-a-time runs (success from their evaluations)
    train --algo ppo --sensing lidar-body --timesteps 2500000 --set eval_every=500000 --out runs/moose-ppo-2.5m
    train --algo ppo --sensing lidar-body --timesteps 2500000 --set eval_every=500000 \
        --set env.curriculum.enabled=false --out runs/moose-ppo-no-curriculum-2.5m
    train --algo ppo --sensing lidar-body --timesteps 2500000 --set eval_every=500000 \
        --set env.stuck=progress --out runs/moose-ppo-progress-stuck
    train --algo ppo --sensing lidar-body --timesteps 2500000 --set eval_every=500000 \
        --set env.stuck=progress --set env.curriculum.enabled=false --out runs/moose-ppo-progress-stuck-no-curriculum
    train --algo ppo --sensing lidar --timesteps 2500000 --set eval_every=500000 \
        --set env.stuck=progress --out runs/moose-ppo-world-frame
    train --algo a2c --sensing lidar-body --timesteps 2500000 --set eval_every=500000 \
        --set env.stuck=progress --set env.curriculum.enabled=true --out runs/moose-a2c-fixed
    train --algo ppo --sensing lidar-body --timesteps 2500000 --set eval_every=500000 \
        --set env.shaping_weight=0.025 --out runs/moose-ppo-shaping
fi

# ship each run's last model (navrl export, the one shipping path), labelled with the policy spec
# that reruns it, as the committed table prints it
for run in moose-a2c-paper moose-ppo moose-ppo-no-curriculum; do
    "$navrl" export "runs/$run" --name "$run" --model final --label "agent:$run"
done

"$navrl" eval --test-set moose-10x10 --policy greedy --policy a-star --policy agent:moose-a2c-paper \
    --policy agent:moose-ppo-no-curriculum --policy agent:moose-ppo --out results/moose-10x10

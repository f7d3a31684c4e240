#!/usr/bin/env bash
# Reproduces policies/ppo_gru.pt from scratch (policies/README.md, "ppo_gru.pt"): ten stages, each resuming the last
# (--resume continues the iteration count, weights, optimizer, reward scaler and random streams). The first three
# stages train under the environment's former rules (experiments/former_rules.yaml); before the eighth the network is
# widened to take the radar contacts, every new weight zero. About 3 h on a 2-core machine. Run from the repository
# root.
set -euo pipefail

train() { marine-marl train --algo ppo-gru --seed 0 "$@"; }
stages=experiments/ppo_gru

train --steps 5000000 --out runs/ppo_gru_s0 --config experiments/former_rules.yaml
train --steps 15000000 --out runs/ppo_gru_s0 --resume --config experiments/former_rules.yaml
train --steps 25000000 --out runs/ppo_gru_s0 --resume --config experiments/former_rules.yaml
train --steps 28000000 --out runs/ppo_gru_s0 --resume --config "$stages/04_finetune.yaml"
train --steps 40009728 --out runs/ppo_gru_s0 --resume --config "$stages/05_settle.yaml"
train --steps 48005120 --out runs/ppo_gru_s0 --resume --config "$stages/06_caution.yaml"
train --steps 56000512 --out runs/ppo_gru_s0 --resume --config "$stages/07_horizon.yaml"
mkdir -p runs/ppo_gru_ct
marine-marl checkpoint add-contacts runs/ppo_gru_s0/checkpoint.pt runs/ppo_gru_ct/checkpoint.pt
train --steps 72000000 --out runs/ppo_gru_ct --resume --config "$stages/08_contacts.yaml"
train --steps 88000000 --out runs/ppo_gru_ct --resume --config "$stages/09_clearance.yaml"
train --steps 104000000 --out runs/ppo_gru_ct --resume --config "$stages/10_route.yaml"
cp runs/ppo_gru_ct/checkpoint.pt policies/ppo_gru.pt

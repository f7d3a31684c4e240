#!/usr/bin/env bash
# Reproduces policies/fleet_gru.pt from scratch (policies/README.md, "fleet_gru.pt"): policies/ppo_gru.pt's ten stages
# (experiments/ppo_gru/train.sh, about 3 h), then three stages in which each ship of every training water may be the
# policy's: with probability 0.5 (11_ippo.yaml, 10 M agent-steps; 12_ippo.yaml, 20 M more; about 45 min together),
# then 0.75 (13_ippo.yaml, 30 M more; about an hour beside another training run).
# Run from the repository root.
set -euo pipefail

train() { marine-marl train --algo ppo-gru --seed 0 --out runs/fleet_gru --resume "$@"; }

bash experiments/ppo_gru/train.sh
mkdir -p runs/fleet_gru
cp runs/ppo_gru_ct/checkpoint.pt runs/fleet_gru/checkpoint.pt
train --steps 114005632 --config experiments/fleet/11_ippo.yaml
train --steps 134108160 --config experiments/fleet/12_ippo.yaml
train --steps 164162432 --config experiments/fleet/13_ippo.yaml
cp runs/fleet_gru/checkpoint.pt policies/fleet_gru.pt

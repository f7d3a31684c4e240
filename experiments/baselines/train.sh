#!/usr/bin/env bash
# Reproduces the baselines of Fig. 8 and Table 7, policies/ppo_mlp.pt, ppo_lstm.pt and ddpg.pt (policies/README.md,
# "ppo_mlp.pt, ppo_lstm.pt, ddpg.pt"): the seed-0 run of each, 1 M environment steps, the default config under the
# environment's former rules (experiments/former_rules.yaml). A few minutes each on a 2-core machine. Run from the
# repository root.
set -euo pipefail

for algo in ppo-mlp ppo-lstm ddpg; do
    marine-marl train --algo "$algo" --steps 1000000 --seed 0 --out "runs/fig8_${algo}_s0" \
        --config experiments/former_rules.yaml
    cp "runs/fig8_${algo}_s0/checkpoint.pt" "policies/${algo//-/_}.pt"
done

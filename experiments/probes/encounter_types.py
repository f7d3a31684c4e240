"""How does the env type the own ship's encounters, against the judge? The own ship driven by a checkpoint on every
n-th benchmark scenario; for each encounter the judge judged, the env's type (its first non-empty
``World.enc_state.encounter`` in the encounter's window) and the judge's verdict on Rule 14. With ``--waters RECIPE``
instead: the share of the own ship's pair-steps of each env type in that recipe's training waters, the own ship
sailing straight at the free speed (docs/experiments.md, "Typed at the onset of risk").

    python experiments/probes/encounter_types.py [--policy policies/ppo_gru.pt] [--classify-at risk] [--every 3]
    python experiments/probes/encounter_types.py --waters experiments/probes/finetune_colregs_onset.yaml
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np
import torch

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import World
from marine_marl.errors import read_yaml_mapping
from marine_marl.evaluation.runner import episode_metrics, run_episode
from marine_marl.scenario import load_scenario
from marine_marl.sensing.encounter import Encounter

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--policy", default="policies/ppo_gru.pt", help="checkpoint driving the own ship")
parser.add_argument("--classify-at", default="action_area", choices=["action_area", "risk"])
parser.add_argument("--every", type=int, default=3, help="take every n-th of the 150 scenarios")
parser.add_argument("--waters", type=Path, help="a training recipe: tally its training waters' types instead")
args = parser.parse_args()
torch.set_num_threads(1)

if args.waters:
    from marine_marl.env.training import TrainingWatersConfig, training_env

    waters = {**read_yaml_mapping(args.waters, "training recipe")["waters"], "n_envs": 64}
    env = training_env(TrainingWatersConfig(**waters), seed=0)
    env.reset(0)
    w, counts, n = env.world, Counter(), 0
    for _ in range(200):
        action = np.zeros((w.n_envs, env.act_dim))
        action[:, 1] = 0.4  # [-1, 1] units: the speed the free speed gets anyway
        env.step(action)
        own = w.enc_state.encounter[np.arange(w.n_envs), w.own]
        counts.update({Encounter(k).name: int((own == k).sum()) for k in range(1, len(Encounter))})
        n += w.n_envs
    print({k: round(v / n, 3) for k, v in counts.items()}, "of the own ship's pair-steps")
    raise SystemExit

log = []
events = World._events


def logged(self, *a):
    log.append((self.t, self.enc_state.encounter[0, 0].copy()))
    return events(self, *a)


World._events = logged
config = EnvConfig(encounter={"classify_at": args.classify_at})
tally = Counter()
for path in sorted(Path("scenarios/benchmark").glob("*.yaml"))[:: args.every]:
    log.clear()
    sc = load_scenario(path)
    assert sc.ships[0].role == "own"
    metrics = episode_metrics(run_episode(sc, {sc.ships[0].id: f"policy:{args.policy}"}, config=config))
    for e in metrics["colregs"]["encounters"]:
        if e["ship"] != sc.ships[0].id or e["verdict"] == "not_judged":
            continue
        j = [s.id for s in sc.ships].index(e["other"])
        seen = [int(enc[j]) for t, enc in log if e["risk_from_s"] <= t <= e["cpa_s"] and enc[j]]
        tally[e["type"], Encounter(seen[0]).name.lower() if seen else "none", e["rules"]["14"]["verdict"]] += 1
print("| judge's type | env's type | Rule 14 | encounters |\n|---|---|---|---|")
for (judge, env_type, rule_14), k in sorted(tally.items()):
    print(f"| {judge} | {env_type} | {rule_14} | {k} |")

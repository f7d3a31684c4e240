"""A probe of a policy in the four Table 3 encounters with the own ship steered for its goal's bearing at 14 kn (the
scripted autopilot) until the TS first enters its action area, and the policy in command from then on (its recurrent
state fed every observation all along). It shows how the policy meets each encounter when it has not borne away
before it (docs/benchmarks.md, "Why the Table 3 encounters were judged wrongly").

    python policies/hold_course.py policies/ppo_gru.pt
"""

import sys

import numpy as np

from marine_marl.controllers.autopilot import Autopilot
from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome, World
from marine_marl.evaluation.runner import with_controllers
from marine_marl.learning.checkpoint import Policy
from marine_marl.scenario import load_scenario
from marine_marl.sensing.encounter import Compliance, Encounter

TABLE3 = ["head_on", "crossing_give_way", "overtaking", "crossing_stand_on"]


def hold_then_policy(policy_path, scenario_path) -> dict:
    """The episode's encounter as judged at the entry, the steps judged compliant and violating, the closest range to
    the TS (nm) and the own ship's outcome."""
    policy = Policy.load(policy_path)
    w = World([with_controllers(load_scenario(scenario_path), {"os": "external"})], EnvConfig())
    w.reset(0)
    own, ts = int(w.own[0]), 1 - int(w.own[0])  # Table 3: the own ship and one TS
    driven = np.zeros((1, w.n_ships), bool)
    driven[0, own] = True
    autopilot = Autopilot(w.vessels)
    entered, judged, closest = False, Encounter.NONE, np.inf
    steps = {Compliance.COMPLIANT: 0, Compliance.VIOLATION: 0}
    while w.active[0, own]:
        action = np.zeros((1, w.n_ships, 2))
        action[0, own] = policy.act(w.observations(policy.contacts)[0, own : own + 1])[0]
        entered |= bool(w.report.n_in_action_area[0, own])
        if not entered:
            rudder = autopilot.rudder_deg(w.heading, w.heading + w.heading_error, w.sog_kn, w.max_rudder_deg, w.dt_s)
            action[0, own] = rudder[0, own], 14.0
        w.step(action, driven)
        judged = judged or Encounter(int(w.enc_state.encounter[0, own, ts]))
        compliance = int(w.report.compliance[0, own, ts])
        steps[compliance] = steps.get(compliance, 0) + 1
        closest = min(closest, float(w.report.range_nm[0, own, ts]))
    return {
        "judged": judged.name.lower(),
        "compliant": steps[Compliance.COMPLIANT],
        "violating": steps[Compliance.VIOLATION],
        "closest_nm": closest,
        "outcome": Outcome.NAMES[w.outcome[0, own]],
    }


if __name__ == "__main__":
    for name in TABLE3:
        r = hold_then_policy(sys.argv[1], f"scenarios/table3_{name}.yaml")
        print(
            f"{name:18s} judged {r['judged']:18s} compliant {r['compliant']:3d} violating {r['violating']:3d} "
            f"closest {r['closest_nm']:.2f} nm  {r['outcome']}"
        )

"""A probe: the benchmark scenarios with the own ship given its route as a voyage plan, the turning points of the
generator's route (``water_route`` at the generator's reach clearance) as waypoints, steered for in sight
(docs/model.md, "Waypoints and the voyage plan"). The benchmark itself gives the goal alone, as the paper does.

    python policies/routed_set.py OUT_DIR && marine-marl benchmark --algos ppo-gru --set OUT_DIR --out runs/bm_routed
"""

import sys
from pathlib import Path

import yaml

from marine_marl.scenario import load_scenario
from marine_marl.scenario.generate import GeneratorConfig, water_route


def main(out_dir: str) -> None:
    cfg, out = GeneratorConfig(), Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted(Path("scenarios/benchmark").glob("*.yaml")):
        sc = load_scenario(path)
        own = sc.own_ship
        route = water_route(sc.chart(), own.start, own.goal, cfg.os_goal.reach_clearance_nm, cfg.route_cell_nm)
        doc = yaml.safe_load(path.read_text())
        doc["map"] = str((path.parent / doc["map"]).resolve())
        if len(route) > 2:
            doc["ships"][0]["waypoints"] = [[round(float(x), 4), round(float(y), 4)] for x, y in route[1:-1]]
            doc["ships"][0]["waypoints_in_sight"] = True
        (out / path.name).write_text(yaml.safe_dump(doc, sort_keys=False))


if __name__ == "__main__":
    main(sys.argv[1])

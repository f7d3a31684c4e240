"""Generated restricted waters and scenarios: training waters (§4.2, Fig. 7) and held-out evaluation sets (§4.4).

A generated chart is a square box with shores (a meandering coastline along one or two sides), islands (star-shaped
polygons) and channel walls (two roughly parallel shores around a narrow passage), mixed at random. Navigable water is
one connected polygon with no passage narrower than ``min_passage_nm``. Geometry is built with shapely once, when the
waters are generated; the simulator only sees the chart's segments.

Every draw is deterministic per (purpose, seed): ``SeedSequence([PURPOSES[purpose], seed])``. Training and evaluation
seeds therefore never give the same waters. Waters depend on the seed only, ships on the seed and the TS count, so an
evaluation set puts its 2-, 4- and 6-TS scenarios in the same waters (§4.4). ``place_ships`` puts the OS and its TSs in
any chart, generated or real; the purpose ``"benchmark"`` is the seed space of the chart-derived benchmark waters
(``maps/build_benchmark_waters.py``).

By concern: ``waters`` (the generated charts), ``goals`` (the set scope of a goal), ``placement`` (the OS, its route
and the TSs), ``scenarios`` (scenarios and evaluation sets), ``writing`` (scenario files); the OS's route search is
``marine_marl.geo.route_search``.

Example::

    import numpy as np
    from marine_marl.scenario.generate import eval_set, generate_scenario, sample_goal, write_scenario

    sc = generate_scenario(seed=3, n_ts=4, purpose="train")
    chart = sc.chart()                                   # the generated waters (sc.map is None)
    rng = np.random.default_rng(0)
    new_goal = sample_goal(chart, sc.own_ship.goal, rng)  # the next goal after the OS arrives (§4.2)
    write_scenario(sc, "out/train_3.yaml")               # YAML + out/train_3.geojson, for validate / plot
    bench = eval_set(50)                                 # 50 waters x (2, 4, 6) TSs, purpose "eval"
"""

from marine_marl.geo.route_search import water_route
from marine_marl.scenario.generate.base import GenerationError, Purpose
from marine_marl.scenario.generate.goals import GoalConfig, GoalSampler, sample_goal
from marine_marl.scenario.generate.placement import GeneratorConfig, meet_again, place_ships
from marine_marl.scenario.generate.scenarios import eval_set, generate_scenario, scenario_in
from marine_marl.scenario.generate.waters import WatersConfig, generate_waters
from marine_marl.scenario.generate.writing import write_scenario

__all__ = [
    "GenerationError",
    "GeneratorConfig",
    "GoalConfig",
    "GoalSampler",
    "Purpose",
    "WatersConfig",
    "eval_set",
    "generate_scenario",
    "generate_waters",
    "meet_again",
    "place_ships",
    "sample_goal",
    "scenario_in",
    "water_route",
    "write_scenario",
]

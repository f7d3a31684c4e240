"""Scenarios in generated waters (training and the held-out evaluation sets of §4.4) or in any chart."""

from __future__ import annotations

from marine_marl.geo.chart import Chart
from marine_marl.scenario.generate.base import Purpose
from marine_marl.scenario.generate.placement import GeneratorConfig, place_ships
from marine_marl.scenario.generate.waters import drawn_waters
from marine_marl.scenario.schema import Origin, Scenario
from marine_marl.vessel.disturbances import Disturbances


def generate_scenario(seed: int, n_ts: int, purpose: Purpose = "train", cfg: GeneratorConfig | None = None) -> Scenario:
    """A scenario in the generated waters of (purpose, seed): the OS (``os``, external, 14 kn) and ``n_ts`` TSs
    (``ts1``..) that meet it on its route head-on, crossing from either side or being overtaken (``place_ships``).

    The chart is attached to the scenario (``scenario.chart()``; ``map`` stays None): use ``write_scenario`` to get
    files.
    """
    cfg = cfg or GeneratorConfig()
    if n_ts < 0:
        raise ValueError(f"n_ts must be >= 0, got {n_ts}")
    chart, kinds = drawn_waters(int(seed), purpose, cfg.waters)
    return scenario_in(
        chart,
        cfg.waters.origin,
        seed,
        n_ts,
        purpose,
        cfg,
        name=f"gen_{purpose}_{seed}_ts{n_ts}",
        about=f"Generated restricted waters ({purpose} seed {seed}: {kinds}",
    )


def scenario_in(
    chart: Chart,
    origin: tuple[float, float],
    seed: int,
    n_ts: int,
    purpose: Purpose = "train",
    cfg: GeneratorConfig | None = None,
    name: str | None = None,
    about: str | None = None,
) -> Scenario:
    """A scenario in ``chart`` (its local plane at ``origin`` = (lat, lon)) with the ships ``place_ships`` draws for
    (purpose, seed), the chart attached; ``about`` opens the description."""
    cfg = cfg or GeneratorConfig()
    name = name or f"{chart.name}_{purpose}_{seed}_ts{n_ts}"
    about = about or f"Chart {chart.name} ({purpose} seed {seed}"
    ships, encounters = place_ships(chart, seed, n_ts, purpose, cfg)
    own = ships[0]
    blocked = "" if chart.segment_clear(own.start, own.goal) else ", straight route blocked"
    return Scenario(
        name=name,
        description=f"{about}{blocked}); {n_ts} TSs: {', '.join(encounters) or 'none'}",
        origin=Origin(lat=origin[0], lon=origin[1]),
        disturbances=Disturbances.table2() if cfg.weather else Disturbances(),
        ships=ships,
    ).with_chart(chart)


def eval_set(n_waters: int, ts_counts=(2, 4, 6), seed0: int = 0, cfg: GeneratorConfig | None = None) -> list[Scenario]:
    """The held-out benchmark of §4.4: ``n_waters`` evaluation waters (seeds seed0..), each with one scenario per TS
    count, in that order; a scenario's waters are shared (one Chart) across its TS counts."""
    return [generate_scenario(seed0 + i, n, "eval", cfg) for i in range(n_waters) for n in ts_counts]

"""``marine-marl run``: one episode of a scenario, with its metrics, trajectory and figure."""

from __future__ import annotations

import sys

import click
from tqdm import tqdm

from marine_marl.errors import InputError


def _read_env(ctx, param, path):
    """The EnvConfig of an ``--env`` file, or None for the defaults."""
    from marine_marl.env.config import read_env_config

    return None if path is None else read_env_config(path)


env_option = click.option(
    "--env",
    "env",
    type=click.Path(dir_okay=False, exists=True),
    callback=_read_env,
    help="YAML file of environment settings (EnvConfig fields, e.g. 'speed_authority: "
    "action_area'); default: those of docs/model.md.",
)


ray_option = click.option(
    "--ray",
    "ray",
    metavar="auto|ADDRESS",
    help="Run the episodes as tasks on a Ray cluster: auto (the one `ray start` started on this machine, or "
    "RAY_ADDRESS) or its address, HOST:PORT or ray://HOST:10001; every node must see these files at the same paths "
    "(docs/integrations.md). Needs the integrations extra.",
)


def _agents(specs) -> dict[str, str]:
    out = {}
    for spec in specs:
        sid, sep, name = spec.partition("=")
        if not sep or not sid or not name:
            raise InputError(f"--agent {spec!r}: expected ID=CONTROLLER, e.g. os=colregs")
        out[sid] = name
    return out


def _roles(specs, default: dict[str, str] | None = None) -> dict[str, str]:
    """``--agents ROLE=CONTROLLER`` as role -> controller (``Scenario.with_roles``), each checked before any work."""
    from pathlib import Path

    from marine_marl.controllers import controller_problem
    from marine_marl.scenario.schema import ROLES

    roles = _agents(specs) if specs else dict(default or {})
    for role, spec in roles.items():
        if role not in ROLES:
            raise InputError(f"unknown role {role!r}; roles are {', '.join(ROLES)}", key="--agents")
        problem = controller_problem(spec, Path.cwd())
        if problem:
            raise InputError(problem.problem, key=f"--agents {role}")
    return roles


agents_option = click.option(
    "--agents",
    "--agent",  # evaluate's former name for os=
    "roles",
    multiple=True,
    metavar="ROLE=CONTROLLER",
    help="Run the ships of a role with this controller (repeatable): os the own ship, ts every TS, all every ship "
    "(os and ts stand over all); e.g. --agents all=policy:policies/ppo_gru.pt, --agents ts=colregs. With ts or all, "
    "each episode lasts until every ship has ended, and every ship's goal, collisions and COLREGs verdicts are "
    "reported.",
)


@click.command()
@click.argument("scenario_path", type=click.Path(dir_okay=False))
@click.option(
    "--agent",
    "agents",
    multiple=True,
    metavar="ID=CONTROLLER",
    help="Drive a ship with this controller instead of its scenario's (repeatable).",
)
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0), help="Seed of the sea state.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Folder for the records.")
@click.option("--quiet", is_flag=True, help="Print nothing but errors and warnings: no progress bar, no summary.")
@click.option(
    "--html",
    is_flag=True,
    help="Also write episode.html, a self-contained replay page: the chart and tracks with a time slider, the ship "
    "domains, action areas and encounter verdicts at that time, the own ship's rudder and speed.",
)
@env_option
def run(scenario_path, agents, seed, out_dir, quiet, html, env):
    """Run one episode; write metrics.json, trajectory.csv, trajectory.geojson, track_points.geojson and episode.png
    (and with --html, episode.html) into OUT.

    The episode lasts until every ship has ended; to end it with the own ship, give an --env file with
    'episode_end: own' (configs/own_episode.yaml)."""
    from pathlib import Path

    from marine_marl.env.config import EnvConfig
    from marine_marl.evaluation.records import prepare_out_dir, write_episode
    from marine_marl.evaluation.runner import run_episode
    from marine_marl.scenario import load_scenario
    from marine_marl.viz.replay import write_replay_page

    sc = load_scenario(scenario_path)
    earlier = prepare_out_dir(out_dir)  # before the simulation, which may take long
    page = Path(out_dir, "episode.html")
    if html and page.exists():
        earlier.append(page)
    config = env or EnvConfig()
    with tqdm(total=sc.max_steps, desc=sc.name, unit="step", leave=False, disable=quiet) as bar:
        ep = run_episode(sc, _agents(agents), seed=seed, config=config, progress=bar.update)
    try:
        metrics = write_episode(ep, out_dir)
        if html:
            write_replay_page(ep, metrics, config, page)
    except OSError as e:  # a full disk, say: each record is its earlier self or whole
        raise InputError(f"cannot write the records: {e.strerror or e}", file=out_dir) from None
    if earlier:
        click.echo(f"overwrote {', '.join(map(str, earlier))}", err=True)
    if quiet:
        return
    for sid, m in metrics["ships"].items():
        verdicts = ", ".join(
            f"{o}: {r['encounter']['type']} {r['encounter']['verdict']}"
            for o, r in m["ships"].items()
            if "encounter" in r
        )
        closest = min(
            (r["min_distance_nm"] for r in m["ships"].values() if r["min_distance_nm"] is not None),
            default=float("nan"),
        )
        click.echo(
            f"{sid:5s} {m['outcome']:9s} {m['time_s']:6.0f} s  {m['path_length_nm']:5.2f} nm  "
            f"closest ship {closest:.3f} nm  land {m['min_distance_to_land_nm']:.3f} nm"
            + (f"  [{verdicts}]" if verdicts else "")
        )
    click.echo(
        f"wrote {out_dir}/metrics.json, trajectory.csv, trajectory.geojson, track_points.geojson, episode.png"
        + (", episode.html" if html else "")
    )


@click.command()
@agents_option
@click.option("--waters", "n_waters", default=100, show_default=True, help="Evaluation waters per TS count.")
@click.option(
    "--ts", "ts_counts", multiple=True, type=int, default=(2, 4, 6), show_default=True, help="TS counts (repeatable)."
)
@click.option("--seed0", default=0, show_default=True, help="First evaluation-waters seed.")
@click.option(
    "--purpose",
    type=click.Choice(["eval", "train"]),
    default="eval",
    show_default=True,
    help="Held-out evaluation waters, or the training waters (for comparison).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
@ray_option
@env_option
def evaluate(roles, n_waters, ts_counts, seed0, purpose, as_json, ray, env):
    """Success of an own-ship controller (default: --agents os=colregs) in held-out generated waters with 2, 4 and 6
    TSs; with --agents ts=... or all=..., every ship's too."""
    import json

    from marine_marl.evaluation.heldout import evaluate_heldout

    agents = _roles(roles, default={"os": "colregs"})
    res = evaluate_heldout(agents, n_waters, tuple(ts_counts), seed0, config=env, purpose=purpose, ray=ray)
    if as_json:
        click.echo(json.dumps(res, indent=2))
        return
    for n_ts, r in res.items():
        line = (
            f"{n_ts} TSs: success {r['goal']}/{r['episodes']} = {r['success_rate']:.2f}  collision "
            f"{r['collision']}  grounding {r['grounding']}  timeout {r['timeout']}"
        )
        if r.get("fleet_success_rate") is not None:  # episodes that ran until every ship's end
            compliance = r["fleet_colregs_compliance"]
            line += (
                f"  every ship at goal {r['fleet_success_rate']:.2f}  ships in collisions {r['ship_collisions']}  "
                f"every ship's COLREGs {'—' if compliance is None else format(compliance, '.2f')} "
                f"({r['fleet_encounters_judged']} encounters)"
            )
        click.echo(line)


@click.command()
@click.option(
    "--algos", multiple=True, help="Algorithms (repeatable): ddpg, ppo, ppo-lstm, ppo-gru, dwa, apf, vo. Default: all."
)
@click.option(
    "--set",
    "set_name",
    default="benchmark",
    show_default=True,
    help="A folder of scenario files, or a name under scenarios/.",
)
@click.option("--workers", default=2, show_default=True, help="Worker processes (without --ray).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Results folder.")
@click.option(
    "--ts-collisions",
    "ts_collisions",
    is_flag=True,
    help="Scripted TSs collide with each other even where a scenario sets ts_pass_through (the benchmark's "
    "scenarios do: its TSs hold their courses, as the paper's).",
)
@agents_option
@ray_option
@env_option
def benchmark(algos, set_name, workers, as_json, out_dir, ts_collisions, roles, ray, env):
    """Every algorithm on every scenario of a set (§4.4): Table 7 as Markdown, CSV and JSON, and Fig. 13.

    Each algorithm drives the own ship; --agents ts=... runs the TSs by another controller. --agents all=... or
    os=... sets the own ship's controller itself: then there is one row, 'agents', and no --algos."""
    import json
    from pathlib import Path

    from marine_marl.evaluation.benchmark import ALGORITHMS, run_benchmark, summarise, table7_markdown, write_results

    unknown = set(algos) - set(ALGORITHMS)
    if unknown:
        raise InputError(f"unknown algorithm(s) {sorted(unknown)}; known: {', '.join(ALGORITHMS)}", key="--algos")
    folder = Path(set_name) if Path(set_name).is_dir() else Path("scenarios") / set_name
    paths = sorted(folder.glob("*.yaml"))
    if not paths:
        raise InputError(f"no scenario files in {folder}", key="--set")
    agents = _roles(roles)
    names = list(algos) or list(ALGORITHMS)
    controllers = None
    own = agents.get("os", agents.get("all"))
    if own is not None:
        if algos:
            raise InputError("--agents os= or all= sets the own ship's controller: leave out --algos", key="--agents")
        names, controllers = ["agents"], {"agents": own}
    try:
        with tqdm(total=len(paths) * len(names), desc="benchmark", unit="episode") as bar:
            records = run_benchmark(
                paths,
                names,
                out_dir,
                workers=workers,
                progress=bar.update,
                config=env,
                ts_pass_through=False if ts_collisions else None,
                ray=ray,
                controllers=controllers,
                agents=agents,
            )
    except KeyboardInterrupt:  # SIGINT or SIGTERM; the workers are gone (on Ray: the job ended, its tasks stopped)
        click.echo(f"interrupted: the finished jobs are kept in {out_dir}/episodes; run again to go on", err=True)
        sys.exit(130)
    table = summarise(records)
    write_results(table, out_dir)
    click.echo(json.dumps(table, indent=2) if as_json else table7_markdown(table))
    click.echo(f"wrote {out_dir}/table7.md, table7.csv, table7.json, fig13.png")


@click.command()
@click.option(
    "--policy",
    default="policies/ppo_gru.pt",
    show_default=True,
    type=click.Path(dir_okay=False),
    help="The own ship's trained policy.",
)
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Results folder.")
@env_option
def reproduce(policy, out_dir, env):
    """The verification experiments of §4.3: Figs. 9-12 and the Table 3 encounter times beside the paper's."""
    import json
    from pathlib import Path

    from marine_marl.evaluation.reproduce import reproduce as run_all
    from marine_marl.evaluation.reproduce import reproduction_markdown

    rows = run_all(out_dir, policy, config=env)
    table = reproduction_markdown(rows)
    Path(out_dir, "reproduction.md").write_text(table)
    Path(out_dir, "reproduction.json").write_text(json.dumps(rows, indent=2) + "\n")
    click.echo(table)
    click.echo(f"wrote {out_dir}/fig9a.png ... fig12.png, reproduction.md, reproduction.json")

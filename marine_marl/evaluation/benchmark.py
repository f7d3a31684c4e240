"""The comparative experiment of §4.4: every algorithm on every scenario of a set, as Table 7 and Fig. 13.

Work is cut into jobs (one algorithm, one TS count, a chunk of scenarios) that run batched in worker processes, or
as tasks on a Ray cluster (``distributed``); each finished job is written to ``OUT/episodes/`` at once (atomically),
so an interrupted run resumes without redoing them. An interrupt (SIGINT, SIGTERM or an error) cancels the jobs not
started and terminates the workers.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import threading
import warnings
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from marine_marl.controllers import absolute_spec
from marine_marl.env.config import EnvConfig
from marine_marl.errors import InputError
from marine_marl.evaluation.batch import fleet_figures, run_batch
from marine_marl.evaluation.distributed import ray_tasks
from marine_marl.files import write_atomic
from marine_marl.scenario import load_scenario

# Table 7's algorithms and VO, each as the own ship's controller
ALGORITHMS = {
    "ddpg": "policy:policies/ddpg.pt",
    "ppo": "policy:policies/ppo_mlp.pt",
    "ppo-lstm": "policy:policies/ppo_lstm.pt",
    "ppo-gru": "policy:policies/ppo_gru.pt",
    "dwa": "dwa",
    "apf": "apf",
    "vo": "vo",
}
LABELS = {
    "ddpg": "DDPG",
    "ppo": "PPO",
    "ppo-lstm": "PPO-LSTM",
    "ppo-gru": "PPO-GRU",
    "dwa": "DWA",
    "apf": "APF",
    "vo": "VO",
}
PAPER_TABLE7 = {
    "ddpg": (45, 34, 22),
    "ppo": (49, 40, 37),
    "ppo-lstm": (50, 45, 41),
    "ppo-gru": (50, 49, 45),
    "dwa": (41, 21, 8),
    "apf": (40, 17, 11),
}  # successes of 50 with 2, 4, 6 TSs


def _start_worker() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C reaches the workers too: the parent alone handles it
    # one torch thread per worker (before torch is first imported), unless the caller chose: workers of two threads
    # each oversubscribe the cores, and a batch of one gains nothing from a second thread
    os.environ.setdefault("OMP_NUM_THREADS", "1")


def _job(args) -> list[dict]:
    algo, controller, agents, paths, root, env, ts_pass_through = args

    roles = {role: absolute_spec(spec, Path(root)) for role, spec in {**agents, "os": controller}.items()}
    scenarios = [load_scenario(p) for p in paths]
    if ts_pass_through is not None:
        scenarios = [sc.model_copy(update={"ts_pass_through": ts_pass_through}) for sc in scenarios]
    return [
        {"algo": algo, "ts_pass_through": sc.ts_pass_through, **r}
        for sc, r in zip(scenarios, run_batch(scenarios, roles, config=EnvConfig.model_validate(env)))
    ]


def run_benchmark(
    scenario_paths: list[Path],
    algos: list[str],
    out_dir,
    workers: int = 2,
    chunk: int = 10,
    root: Path | None = None,
    progress=None,
    config=None,
    ts_pass_through: bool | None = None,
    ray: str | None = None,
    controllers: dict[str, str] | None = None,
    agents: dict[str, str] | None = None,
) -> list[dict]:
    """Every algorithm on every scenario, in an env of ``config`` (an EnvConfig; None: the defaults); returns all
    episode records. ``ts_pass_through`` overrides every scenario's setting (None: each file's own). Finished jobs are
    read back, not rerun: OUT/env.json and OUT/scenarios.json record the settings they ran under, and other settings
    in the same OUT are an error. ``ray``: a Ray cluster's address (``distributed.ray_tasks``) to run the jobs on
    instead of ``workers`` local processes; the files and records are the same. ``controllers``: algorithm name ->
    controller spec, in place of ``ALGORITHMS``' (e.g. a checkpoint of one's own as ``policy:PATH``). ``agents``: role
    -> controller spec for the other ships (``Scenario.with_roles``: ``ts``, ``all``), the algorithm driving the own
    ship; with ``ts`` or ``all``, each episode lasts until every ship has ended (``batch.run_batch``)."""

    out = Path(out_dir)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    env = (config or EnvConfig()).model_dump(mode="json")
    _same_settings(out / "env.json", env, "environment config")
    agents = dict(agents or {})
    overrides = {"ts_pass_through": ts_pass_through, **({"agents": agents} if agents else {})}
    _same_settings(out / "scenarios.json", overrides, "scenario overrides")
    root = Path(root or Path.cwd())
    by_count: dict[int, list[Path]] = {}
    for p in sorted(scenario_paths):
        by_count.setdefault(len(load_scenario(p).ships) - 1, []).append(p)
    jobs, results = [], {}  # results: chunk file -> its records, in the order of algos and TS counts
    for algo in algos:
        for n_ts, paths in sorted(by_count.items()):
            for k in range(0, len(paths), chunk):
                done = out / "episodes" / f"{algo}_ts{n_ts}_{k // chunk:03d}.json"
                recs = _read_json(done) if done.is_file() else None
                if recs is None and done.is_file():
                    warnings.warn(f"{done} is unreadable (cut short?): running its scenarios again", stacklevel=2)
                results[done] = recs  # None: filled in below, in its place
                if recs is None:
                    jobs.append(
                        (
                            done,
                            (
                                algo,
                                (controllers or ALGORITHMS)[algo],
                                agents,
                                [str(Path(p).absolute()) for p in paths[k : k + chunk]],  # a Ray worker has its own cwd
                                str(root),
                                env,
                                ts_pass_through,
                            ),
                        )
                    )
                elif progress:
                    progress(len(paths[k : k + chunk]))
    if jobs:
        with _finished(_job, [a for _, a in jobs], workers, ray) as finished:
            for i, recs in finished:
                done = jobs[i][0]
                write_atomic(done, json.dumps(recs))  # a job is either finished on disk or not at all
                results[done] = recs
                if progress:
                    progress(len(recs))
    return [r for recs in results.values() for r in recs]  # the same order whether resumed or not


def _same_settings(path: Path, settings: dict, what: str) -> None:
    """Record ``settings`` in ``path``, or refuse if the episodes already there ran under others."""
    saved = _read_json(path) if path.is_file() else settings
    if saved is None:
        raise InputError(
            f"unreadable, so the {what} of the episodes here is unknown; use another --out (or delete it if they ran "
            "under these settings)",
            file=str(path),
        )
    if saved != settings:
        raise InputError(
            f"this results folder holds episodes run under another {what}; use another --out", file=str(path)
        )
    write_atomic(path, json.dumps(settings, indent=2) + "\n")


@contextmanager
def _finished(fn, args: list, workers: int, ray: str | None):
    """(index in ``args``, ``fn``'s result) of each job as it finishes: Ray tasks on the cluster at ``ray``, else
    this machine's pool of ``workers`` processes (in order)."""
    if ray is None:
        with _pool(workers) as pool:
            yield enumerate(pool.map(fn, args))
    else:
        with ray_tasks(fn, args, ray) as finished:
            yield finished


@contextmanager
def _pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of spawned workers that an exception, KeyboardInterrupt included, shuts down at once: the jobs not
    started are cancelled and the workers terminated. SIGTERM is raised as KeyboardInterrupt meanwhile (main thread
    only), so that it too takes them down rather than leave them running."""
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), initializer=_start_worker)
    catch = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler) if catch else None
    try:
        yield pool
    except BaseException:
        procs = list((pool._processes or {}).values())  # no public way before Python 3.14's terminate_workers
        manager = pool._executor_manager_thread  # once shut down, it joins the workers itself
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        if manager is not None:  # a join here beside its own would race it for the exit codes (one gets ECHILD)
            manager.join()
        for p in procs:
            p.join()
        raise
    else:
        pool.shutdown()
    finally:
        if catch:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _read_json(path: Path):
    """The JSON in ``path``, or None where it cannot be read or parsed."""
    try:
        return json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None


def summarise(records: list[dict]) -> dict:
    """Per algorithm and TS count: successes, rates of each ending, mean time to goal, COLREGs compliance (the share of
    the OS's encounters the judge judged in which she kept every rule that applied, pooled over the episodes, and how
    many it judged), the per-step compliance of the env (the mean per episode of the share of encounter-steps that
    complied: what the reward saw, not a COLREGs verdict), min CPA; and of every ship (``batch.fleet_figures``)."""
    table: dict[str, dict[int, dict]] = {}
    for algo in dict.fromkeys(r["algo"] for r in records):
        for n_ts in sorted({r["n_ts"] for r in records if r["algo"] == algo}):
            rs = [r for r in records if r["algo"] == algo and r["n_ts"] == n_ts]
            n = len(rs)
            goal = [r for r in rs if r["outcome"] == "goal"]
            steps = [r["step_compliance"] for r in rs if r["step_compliance"] is not None]
            encounters = sum(r["encounters_judged"] for r in rs)
            cpa = [r["min_cpa_nm"] for r in rs if r["min_cpa_nm"] is not None]
            table.setdefault(algo, {})[n_ts] = {
                "episodes": n,
                "successes": len(goal),
                "success_rate": len(goal) / n,
                **{f"{e}_rate": sum(r["outcome"] == e for r in rs) / n for e in ("collision", "grounding", "timeout")},
                "mean_time_to_goal_s": float(np.mean([r["time_s"] for r in goal])) if goal else None,
                "colregs_compliance": sum(r["encounters_compliant"] for r in rs) / encounters if encounters else None,
                "encounters_judged": encounters,
                "step_compliance": float(np.mean(steps)) if steps else None,
                "min_cpa_nm": float(np.min(cpa)) if cpa else None,
                "ts_pass_through_share": sum(r["ts_pass_through"] for r in rs) / n,
                **fleet_figures(rs),
            }
    return table


def table7_markdown(table: dict) -> str:
    """Table 7's layout (successes/rate per TS count and algorithm), then the other measures."""
    algos = list(table)
    counts = sorted({n for t in table.values() for n in t})
    lines = ["| TS number | " + " | ".join(LABELS.get(a, a) for a in algos) + " |", "|---|" + "---|" * len(algos)]
    for n in counts:
        cells = [
            f"{table[a][n]['successes']}/{table[a][n]['success_rate']:.2f}" if n in table[a] else "—" for a in algos
        ]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "| algorithm | TSs | collision | grounding | timeout | mean time to goal (s) | COLREGs compliance "
        "(encounters judged) | per-step compliance | min CPA (nm) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for a in algos:
        for n, s in table[a].items():

            def fmt(v, spec):
                return "—" if v is None else format(v, spec)

            lines.append(
                f"| {LABELS.get(a, a)} | {n} | {s['collision_rate']:.2f} | {s['grounding_rate']:.2f} | "
                f"{s['timeout_rate']:.2f} | {fmt(s['mean_time_to_goal_s'], '.0f')} | "
                f"{fmt(s['colregs_compliance'], '.2f')} ({s['encounters_judged']}) | "
                f"{fmt(s['step_compliance'], '.2f')} | {fmt(s['min_cpa_nm'], '.3f')} |"
            )
    lines += _fleet_markdown(table)
    shares = {s["ts_pass_through_share"] for t in table.values() for s in t.values()}
    reading = (
        "scripted TSs pass through each other (ts_pass_through)"
        if shares == {1.0}
        else "scripted TSs collide with each other"
        if shares == {0.0}
        else "mixed: some scenarios with ts_pass_through, some without"
    )
    lines += ["", f"TS-TS meetings: {reading}."]
    return "\n".join(lines) + "\n"


def _fleet_markdown(table: dict) -> list[str]:
    """Every ship's figures, where the records have them: both sides of each encounter."""
    rows = [(a, n, s) for a in table for n, s in table[a].items() if s.get("fleet_encounters_judged") is not None]
    if not rows:
        return []

    def share(v, n):
        return f"{'—' if v is None else format(v, '.2f')} ({n})"

    lines = [
        "",
        "| algorithm | TSs | every ship at goal | ships in a ship-ship collision | TSs' COLREGs compliance "
        "(encounters judged) | every ship's COLREGs compliance (encounters judged) |",
        "|---|---|---|---|---|---|",
    ]
    for a, n, s in rows:
        goal = "— (the own ship's episode)" if s["fleet_success_rate"] is None else f"{s['fleet_success_rate']:.2f}"
        lines.append(
            f"| {LABELS.get(a, a)} | {n} | {goal} | {s['ship_collisions']} | "
            f"{share(s['ts_colregs_compliance'], s['ts_encounters_judged'])} | "
            f"{share(s['fleet_colregs_compliance'], s['fleet_encounters_judged'])} |"
        )
    return lines


def write_results(table: dict, out_dir) -> None:
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    (out / "table7.md").write_text(table7_markdown(table))
    (out / "table7.json").write_text(json.dumps(table, indent=2) + "\n")
    with open(out / "table7.csv", "w", newline="") as f:
        w = csv.writer(f)
        keys = [
            "episodes",
            "successes",
            "success_rate",
            "collision_rate",
            "grounding_rate",
            "timeout_rate",
            "mean_time_to_goal_s",
            "colregs_compliance",
            "encounters_judged",
            "step_compliance",
            "min_cpa_nm",
            "ts_pass_through_share",
            "fleet_success_rate",
            "ship_collisions",
            "ts_colregs_compliance",
            "ts_encounters_judged",
            "fleet_colregs_compliance",
            "fleet_encounters_judged",
        ]
        w.writerow(["algorithm", "n_ts", *keys])
        for a, t in table.items():
            for n, s in t.items():
                w.writerow([a, n, *[s.get(k) for k in keys]])  # results made before fleet figures lack those
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for a, t in table.items():
        n = sorted(t)
        ax.plot(n, [t[k]["success_rate"] for k in n], marker="o", label=LABELS.get(a, a))
    ax.set_xlabel("number of TSs")
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.set_title("Success rate by algorithm (cf. Fig. 13)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig13.png", dpi=110)
    plt.close(fig)

"""Scale-out on Ray: on a local Ray cluster this test starts (a head node of 2 CPUs), ``benchmark --ray`` and
``evaluate --ray`` give what they give without it, and RLlib trains an iteration with an env runner on the cluster
(docs/integrations.md, "Running on a Ray cluster")."""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.errors import InputError
from marine_marl.evaluation.distributed import ray_tasks

ROOT = Path(__file__).resolve().parent.parent
BENCHMARK = ["b01_s2751_w05705_ts2", "b01_s2751_w05705_ts4", "b02_n2496_e08968_ts2"]  # 2 TS counts: 2 jobs


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster():
    """The address of a Ray head node of this module's own. Its own temp dir, so that no other process's
    ``ray.init()`` finds it, and its own ports; stopped by its process (``ray start --block`` takes its Ray processes
    down on SIGTERM), not ``ray stop``, which stops every Ray on the machine."""
    temp = tempfile.mkdtemp(prefix="mmray")  # short: Ray's socket paths under it must fit in 107 characters
    log = Path(temp, "head.log")
    port = _free_port()
    ports = ["--ray-client-server-port", "--dashboard-port", "--dashboard-agent-listen-port"]
    head = subprocess.Popen(
        [str(Path(sys.executable).with_name("ray")), "start", "--head", "--block", "--num-cpus", "2"]
        + ["--port", str(port), "--temp-dir", temp, "--disable-usage-stats", "--include-dashboard", "false"]
        + [a for p in ports for a in (p, str(_free_port()))],
        stdout=log.open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,  # its own process group, which the finaliser can end by id
    )
    try:
        deadline = time.monotonic() + 60
        while "Ray runtime started" not in log.read_text():
            assert head.poll() is None and time.monotonic() < deadline, f"ray start failed:\n{log.read_text()}"
            time.sleep(0.2)
        yield f"127.0.0.1:{port}"
    finally:
        head.terminate()
        try:
            head.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(head.pid, signal.SIGKILL)
            head.wait()
        shutil.rmtree(temp, ignore_errors=True)


def _cli(*args):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return res


def test_benchmark_and_evaluate_give_the_same_with_ray(cluster, tmp_path):
    scenarios = tmp_path / "set"
    scenarios.mkdir()
    for name in BENCHMARK:  # the map paths made absolute, as the copies live elsewhere
        text = (ROOT / "scenarios/benchmark" / f"{name}.yaml").read_text()
        (scenarios / f"{name}.yaml").write_text(text.replace("../../maps/", f"{ROOT}/maps/"))
    algos = ["--algos", "apf"]  # the cheapest
    _cli("benchmark", *algos, "--set", scenarios, "--workers", 2, "--out", tmp_path / "local")
    _cli("benchmark", *algos, "--set", scenarios, "--ray", cluster, "--out", tmp_path / "ray")
    for name in ("table7.json", "table7.md"):
        assert (tmp_path / "ray" / name).read_text() == (tmp_path / "local" / name).read_text()
    episodes = sorted(p.name for p in (tmp_path / "local" / "episodes").iterdir())
    assert sorted(p.name for p in (tmp_path / "ray" / "episodes").iterdir()) == episodes
    assert episodes == ["apf_ts2_000.json", "apf_ts4_000.json"]
    kept = tmp_path / "local" / "episodes" / episodes[1]
    before = kept.stat().st_mtime_ns
    (tmp_path / "local" / "episodes" / episodes[0]).unlink()  # resumed on Ray: that job alone runs again
    _cli("benchmark", *algos, "--set", scenarios, "--ray", cluster, "--out", tmp_path / "local")
    assert kept.stat().st_mtime_ns == before
    assert (tmp_path / "local" / "table7.json").read_text() == (tmp_path / "ray" / "table7.json").read_text()

    evaluate = ["evaluate", "--agent", "os=apf", "--waters", 1, "--ts", 2, "--ts", 4, "--json"]
    local = json.loads(_cli(*evaluate).stdout)
    assert json.loads(_cli(*evaluate, "--ray", cluster).stdout) == local
    assert list(local) == ["2", "4"] and local["2"]["episodes"] == 1


def test_results_come_back_as_tasks_finish(cluster):
    with ray_tasks(lambda s: time.sleep(s) or s, [1.0, 0.0], cluster) as finished:
        assert list(finished) == [(1, 0.0), (0, 1.0)]


def test_a_task_whose_worker_died_is_run_again(cluster, tmp_path):
    first = tmp_path / "first attempt"

    def dies_once(x):
        if not first.exists():
            first.touch()
            os._exit(1)  # as a worker killed or its node lost
        return x

    with ray_tasks(dies_once, [7], cluster) as finished:
        assert list(finished) == [(0, 7)]


def test_bad_input_in_a_task_is_said_as_without_ray(cluster):
    from marine_marl.evaluation.heldout import evaluate_heldout

    said = []
    for ray in (None, cluster):  # past the command's own check: the error is raised in the task
        with pytest.raises(InputError) as e:
            evaluate_heldout({"os": f"policy:{Path.cwd() / 'nowhere.pt'}"}, 1, (2,), ray=ray)
        said.append(str(e.value))
    assert said[0] == said[1] == f"<input>: --agents os: policy checkpoint not found: '{Path.cwd() / 'nowhere.pt'}'"
    res = CliRunner().invoke(main, ["evaluate", "--agent", "os=policy:nowhere.pt", "--waters", 1, "--ray", cluster])
    assert res.exit_code == 1
    assert (
        res.stderr.strip().splitlines()[-1] == "error: <input>: --agents os: policy checkpoint not found: 'nowhere.pt'"
    )


def test_unreachable_cluster_is_an_input_error():
    with pytest.raises(InputError, match="--ray: cannot reach a Ray cluster at 127.0.0.1:1"):
        with ray_tasks(abs, [0], "127.0.0.1:1"):
            pass
    res = CliRunner().invoke(main, ["evaluate", "--waters", 1, "--ts", 2, "--ray", "nowhere"])
    assert res.exit_code == 1 and "expected auto, HOST:PORT or ray://HOST:PORT" in res.output


def test_rllib_iteration_with_an_env_runner_on_the_cluster(cluster):
    import ray
    import torch

    from marine_marl.integrations.rllib import ppo_config
    from marine_marl.scenario import load_scenario

    head_on = load_scenario(ROOT / "scenarios/table3_head_on.yaml").model_copy(update={"max_steps": 20})
    threads, sigterm = torch.get_num_threads(), signal.getsignal(signal.SIGTERM)
    ray.init(address=cluster, log_to_driver=False)
    try:
        config = (
            ppo_config(head_on, num_env_runners=1)
            .env_runners(rollout_fragment_length=32)
            .training(train_batch_size_per_learner=64, minibatch_size=32, num_epochs=1)
            .rl_module(model_config={"fcnet_hiddens": [16]})
        )
        algo = config.build_algo()
        try:
            result = algo.train()
            (runner,) = algo.env_runner_group.foreach_env_runner(lambda r: os.getpid(), local_env_runner=False)
        finally:
            algo.stop()
    finally:
        ray.shutdown()
        torch.set_num_threads(threads)
        signal.signal(signal.SIGTERM, sigterm)  # ray.init's handler (sys.exit) outlives shutdown
    assert runner != os.getpid()  # sampled in the cluster's actor, not here
    assert result["env_runners"]["num_env_steps_sampled_lifetime"] >= 64
    assert result["env_runners"]["num_episodes"] >= 1

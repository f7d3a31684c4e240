"""The evaluation's jobs as Ray tasks on a cluster (``benchmark --ray``, ``evaluate --ray``).

The driver, this process, keeps the job list, writes the files and makes the table; each job is a task
(``ray.remote(num_cpus=1)``) on whichever worker has a free CPU, and its result comes back as the task's return
value, collected as tasks finish (``ray.wait``). A task whose worker process or node died is run again
(``MAX_RETRIES``); an error raised by the job itself is not retried but reported, as from a worker process.

Files: a job names its scenario files and checkpoints by absolute paths, so every worker must see the driver's files
at the same paths: one machine, or a filesystem shared by every node and mounted alike (docs/integrations.md,
"Running on a Ray cluster", describes the alternative, Ray's ``runtime_env`` working_dir). Ray is imported only here,
only when a command is given ``--ray``.
"""

from __future__ import annotations

import importlib
import signal
import socket
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

from marine_marl.errors import InputError, MarineMarlError

MAX_RETRIES = 3  # reruns of a task whose worker died: Ray's default, set so that the docs hold if it changes
REACH_TIMEOUT_S = 5.0  # ray.init waits minutes on an address where nothing listens


@contextmanager
def ray_tasks(fn: Callable, args: Sequence, address: str) -> Iterator[Iterator[tuple[int, object]]]:
    """``fn(a)`` for each ``a`` of ``args`` as Ray tasks on the cluster at ``address`` ("auto", HOST:PORT or
    ray://HOST:PORT); yields an iterator of (index in ``args``, result) in the order the tasks finish. ``fn`` is
    pickled to the workers: a module-level function is imported there, from the package each node has installed.
    Leaving the block, an exception or KeyboardInterrupt included, disconnects, which ends this job and so the tasks
    still running; SIGTERM is raised as KeyboardInterrupt meanwhile (main thread only), as with the benchmark's
    process pool."""
    ray = _import_ray()
    _check_reachable(address)
    catch = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGTERM) if catch else None
    try:
        ray.init(address=address)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise InputError(f"cannot connect to the Ray cluster at {address}: {e}", key="--ray") from None
    if catch:
        signal.signal(signal.SIGTERM, signal.default_int_handler)  # ray.init's own handler exits without cancelling
    try:
        task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(_task)
        yield _as_finished(ray, {task.remote(fn, a): i for i, a in enumerate(args)})
    finally:
        ray.shutdown()  # ends this job: Ray stops its tasks still running (ray.cancel may crash 2.61 in a race)
        if catch:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _as_finished(ray, pending: dict) -> Iterator[tuple[int, object]]:
    """(index, result) of each task of ``pending`` (ref -> index) as it finishes."""
    while pending:
        (ref,), _ = ray.wait(list(pending), num_returns=1)
        bad_input, result = ray.get(ref)
        if bad_input:
            raise result  # the project's own error, whole: its file, key and line as without Ray
        yield pending.pop(ref), result


def _task(fn: Callable, arg) -> tuple[bool, object]:
    """What a task runs: (False, ``fn(arg)``), or (True, the project's own error), which is said as without Ray
    rather than as a worker's traceback (the errors pickle whole)."""
    try:
        return False, fn(arg)
    except MarineMarlError as e:
        return True, e


def _import_ray():
    try:
        import ray
    except ImportError:
        raise InputError(
            "Ray is not installed: pip install 'marine-marl[integrations]' (constraints.txt pins the tested version)",
            key="--ray",
        ) from None
    return ray


def _check_reachable(address: str) -> None:
    """An InputError now, rather than ray.init's minutes of retrying, where nothing listens at ``address``."""
    target = address
    if address == "auto":
        services = importlib.import_module("ray._private.services")  # private, but what ray.init itself calls
        try:  # what ray.init(address="auto") reads: RAY_ADDRESS, else the cluster `ray start` last started here
            target = services.canonicalize_bootstrap_address_or_die("auto")
        except ConnectionError as e:
            raise InputError(f"auto: no running Ray cluster found on this machine ({e})", key="--ray") from None
    host, _, port = target.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise InputError(f"{address!r}: expected auto, HOST:PORT or ray://HOST:PORT", key="--ray")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=REACH_TIMEOUT_S).close()
    except OSError as e:
        raise InputError(
            f"cannot reach a Ray cluster at {target} ({e.strerror or e}); start one with `ray start --head` or give "
            "the address it printed",
            key="--ray",
        ) from None

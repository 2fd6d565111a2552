"""Processes in parallel: the one local process pool (spawned, so no worker inherits a parent's PyBullet
or Ray state) that executions, benchmark processes, soak groups and recordings run on, and Ray tasks
on a cluster. Both hand back concurrent.futures Futures, so one loop serves both."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable

from ..errors import TaskTuneError


def spawn_pool(workers: int, initializer: Callable | None = None, initargs: tuple = ()) -> ProcessPoolExecutor:
    """`workers` spawned processes, each set up by `initializer(*initargs)`."""
    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=initializer,
                               initargs=initargs)


class LocalProcesses:
    """`workers` spawned processes."""

    def __init__(self, workers: int):
        self.workers = workers
        self.pool = spawn_pool(workers)

    def submit(self, fn: Callable, *args: Any) -> Future:
        return self.pool.submit(fn, *args)

    def close(self) -> None:
        self.pool.shutdown(cancel_futures=True)


class RayProcesses:
    """Ray tasks of one CPU each, on the cluster at `address` (or RAY_ADDRESS, or a local Ray)."""

    def __init__(self, workers: int | None = None, address: str | None = None):
        ray = connect_ray(workers, address)
        self.ray = ray
        self.workers = int(ray.available_resources().get("CPU", 1))
        self._remote: dict[Callable, Any] = {}

    def submit(self, fn: Callable, *args: Any) -> Future:
        remote = self._remote.setdefault(fn, self.ray.remote(num_cpus=1)(fn))
        return remote.remote(*args).future()

    def close(self) -> None:
        pass


def connect_ray(workers: int | None = None, address: str | None = None):
    """Join the cluster at `address` (or RAY_ADDRESS), or start a local Ray on this machine's loopback."""
    address = address or os.environ.get("RAY_ADDRESS")
    if not address:  # Ray reads this when it is imported: set after, a local Ray bound every interface
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise TaskTuneError("Ray needs the extra: pip install 'tasktune[ray]'") from exc
    if not ray.is_initialized():
        if address:
            _join(ray, address)
        else:  # a local Ray; RAY_TMPDIR points its session files somewhere disposable
            _keep_on_loopback()
            ray.init(num_cpus=workers or os.cpu_count(), log_to_driver=False, include_dashboard=False,
                     _temp_dir=os.environ.get("RAY_TMPDIR"))
    return ray


def address_problem(address: str) -> str | None:
    """What is wrong with a Ray cluster's address as written, if anything (checked before any work starts)."""
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if address != "auto" and not (sep and host and port.isdigit()):
        return f"expected HOST:PORT (or 'auto'), got '{address}'"
    return None


def _join(ray, address: str) -> None:
    """ray.init on a cluster, with a malformed or unreachable address as one line."""
    if (problem := address_problem(address)) is not None:
        raise TaskTuneError(f"--ray-address: {problem}")
    try:
        ray.init(address=address, log_to_driver=False)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise TaskTuneError(f"--ray-address {address}: could not join the Ray cluster "
                            f"({' '.join(str(exc).split())[:200]})") from None


def _keep_on_loopback() -> None:
    """A Ray imported before the variable was set (by the caller, say) read it as unset: tell it now
    (`services.get_node_ip_address` reads the constant when it runs)."""
    from ray._private import ray_constants

    if os.environ.get("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER") == "0":
        ray_constants.ENABLE_RAY_CLUSTER = False


def processes(workers: int, ray: bool = False, address: str | None = None):
    """`workers` processes at once: a local pool, or a local Ray of `workers` CPUs (a cluster at
    `address` brings its own CPUs)."""
    return RayProcesses(workers, address) if (ray or address) else LocalProcesses(workers)

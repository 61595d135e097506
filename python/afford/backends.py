"""Where a collection's shard work runs: in this process (``"local"``) or as Ray tasks
(``"ray"``, the optional extra ``ray``) on a local or remote cluster (issue 16).

A shard's content is a pure function of the config and the shard's rows, so where it is
computed does not change a byte: the tasks only compute, and the driver writes each shard
through the same :class:`afford.data.store.DatasetWriter` in shard order. A partly computed
shard therefore never reaches the manifest; a task whose worker dies is retried by Ray
(``max_retries``); and a driver interrupted (Ctrl-C, SIGKILL) leaves the committed shards, from
which the same command resumes, whichever backend it then uses.
"""

from __future__ import annotations

import contextlib
import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

from afford.exceptions import InvalidParameterError

__all__ = ["BACKENDS", "RAY_HINT", "check_backend", "map_in_order", "ray_cluster"]

BACKENDS: tuple[str, ...] = ("local", "ray")
"""The values of ``backend`` (``--backend``)."""

RAY_HINT = "pip install 'afford[ray]'"
"""How to get the ``ray`` backend."""

#: Retries of a task whose worker process died (Ray's default is 3 as well; stated so the
#: guarantee does not depend on it).
MAX_RETRIES = 3

_T = TypeVar("_T")
_R = TypeVar("_R")


def check_backend(backend: Any, address: Any = None) -> str:
    """``backend`` checked (and Ray importable for ``"ray"``), before anything is created.

    Raises
    ------
    afford.InvalidParameterError
        An unknown backend, an ``address`` without ``backend="ray"``, or ``"ray"`` without the
        extra installed (the message says how to install it).
    """
    if backend not in BACKENDS:
        raise InvalidParameterError(f"invalid backend = {backend!r}: must be one of {', '.join(BACKENDS)}")
    if address is not None and backend != "ray":
        raise InvalidParameterError(f"invalid address = {address!r}: only the ray backend connects to a cluster")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError as e:
            raise InvalidParameterError(f"invalid backend = 'ray': ray is not installed ({RAY_HINT})") from e
    return str(backend)


@contextlib.contextmanager
def ray_cluster(address: str | None = None, cpus: int | None = None) -> Iterator[None]:
    """Connected to Ray for the block: to the cluster at ``address``, to the one this process
    is already connected to, or else to a local cluster of ``cpus`` CPUs (default: all) started
    here and shut down on leaving."""
    import logging

    import ray

    if ray.is_initialized():
        yield
        return
    if address is not None:
        ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
    else:
        ray.init(num_cpus=cpus or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
    try:
        yield
    finally:
        ray.shutdown()


def map_in_order(
    fn: Callable[[_T], _R],
    items: Iterable[_T],
    *,
    backend: str = "local",
    address: str | None = None,
    cpus: int | None = None,
) -> Iterator[_R]:
    """``fn(item)`` for each item, yielded in the items' order.

    ``"local"`` calls ``fn`` here, one item at a time (``fn`` parallelises inside). ``"ray"``
    runs each call as a one-CPU Ray task (retried up to :data:`MAX_RETRIES` times if its worker
    dies), keeping twice the cluster's CPUs in flight, and yields each result as soon as it and
    every earlier one are done. ``fn`` must be a module-level function and ``items`` picklable.
    """
    if backend == "local":
        for item in items:
            yield fn(item)
        return
    import ray

    with ray_cluster(address, cpus):
        task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(fn)
        window = max(2, 2 * int(ray.cluster_resources().get("CPU", 1)))
        pending: deque[Any] = deque()
        try:
            for item in items:
                pending.append(task.remote(item))
                if len(pending) >= window:
                    yield ray.get(pending.popleft())
            while pending:
                yield ray.get(pending.popleft())
        finally:
            for ref in pending:  # an interrupted driver leaves no task running for nothing
                ray.cancel(ref, force=True)


def __dir__() -> list[str]:
    return sorted(__all__)

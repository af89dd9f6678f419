"""Where the simulate stage's chunks run: joblib's loky pool here, or a dask.distributed cluster.

One call, `map_chunks`, for both, so the stages never change with the executor. Both paths go through
`joblib.Parallel`: locally with the loky backend, on dask through joblib's dask backend (the
backend mechanism is what keeps the caller unaware of the cluster). Results stream back unordered, so
`on_result` (cache write, progress bar) runs in the client as soon as any chunk finishes, and a sweep
interrupted at chunk 150 of 194 keeps the 150 it already wrote. dask is imported lazily: the local
path works without the `dask` extra.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import joblib

from pipeline.config import ExecutorConfig, ExecutorKind

T = TypeVar("T")
R = TypeVar("R")


def _indexed(index: int, fn: Callable[[T], R], chunk: T) -> tuple[int, R]:
    """Tag a result with its chunk index: results arrive in completion order, not chunk order."""
    return index, fn(chunk)


class _Opaque:
    """Hides a chunk from joblib's dask backend, which scatters any weakref-able argument over 1 kB
    (a DataFrame slice, an array) to one worker: scattered data has no recipe, so if that worker dies
    the task that needs it can never run. Inside this (unsized, unweakref-able... see `__slots__`)
    wrapper the chunk travels with its task, and dask can rerun the task anywhere."""

    __slots__ = ("value",)

    def __init__(self, value: Any):
        self.value = value


def _indexed_opaque(index: int, fn: Callable[[T], R], chunk: _Opaque) -> tuple[int, R]:
    return index, fn(chunk.value)


def map_chunks(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig,
               on_result: Callable[[int, R], None] | None = None) -> list[R]:
    """Run fn(chunk) for every chunk, in parallel; call on_result(index, result) in the CLIENT process as
    each chunk finishes (any order: the caller writes its cache and advances a progress bar there);
    return the results in chunk order.

    `fn` must be a picklable top-level function (or a partial of one); it runs in worker processes,
    possibly on other machines. Its exceptions reach the caller with their original type and message.
    """
    kind = ExecutorKind(cfg.kind)
    results: dict[int, R] = {}
    for index, result in _stream(fn, chunks, cfg, kind):
        if index in results:  # a rescheduled duplicate must not be cached or counted twice
            continue
        results[index] = result
        if on_result is not None:
            on_result(index, result)
    missing = [i for i in range(len(chunks)) if i not in results]
    if missing:
        raise RuntimeError(f"executor returned no result for chunks {missing[:10]}")
    return [results[i] for i in range(len(chunks))]


def _stream(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig,
            kind: ExecutorKind) -> Iterator[tuple[int, R]]:
    if not chunks:
        return
    if kind is ExecutorKind.local:
        if cfg.n_jobs == 1 or len(chunks) == 1:  # no pool: no start-up cost, plain tracebacks, pdb works
            yield from (_indexed(i, fn, chunk) for i, chunk in enumerate(chunks))
            return
        yield from _parallel(delayed_calls=[joblib.delayed(_indexed)(i, fn, c) for i, c in enumerate(chunks)],
                             n_jobs=cfg.n_jobs, backend="loky")
        return
    with _dask_client(cfg) as client, joblib.parallel_config(backend="dask", client=client):
        calls = [joblib.delayed(_indexed_opaque)(i, fn, _Opaque(c)) for i, c in enumerate(chunks)]
        # n_jobs=-1: every thread of the cluster; pre_dispatch="all": hand the scheduler every chunk at
        # once so workers that join mid-sweep get work and a dead worker's chunks are simply rescheduled.
        yield from _parallel(calls, n_jobs=-1, backend=None, pre_dispatch="all")


def _parallel(delayed_calls: list, n_jobs: int, backend: str | None,
              pre_dispatch: str = "2*n_jobs") -> Iterator[tuple[int, Any]]:
    # batch_size=1: chunks are already coarse (seconds each); auto-batching would only delay on_result.
    parallel = joblib.Parallel(n_jobs=n_jobs, backend=backend, return_as="generator_unordered",
                               batch_size=1, pre_dispatch=pre_dispatch)
    gen = parallel(delayed_calls)
    try:
        yield from gen
    finally:  # on an exception in on_result or a KeyboardInterrupt, abort the pool instead of draining it
        gen.close()


@contextlib.contextmanager
def _dask_client(cfg: ExecutorConfig) -> Iterator[Any]:
    """A Client on `cfg.address`, or on a private LocalCluster; both are closed on any exit.

    Closing our Client also releases its futures, so an interrupted sweep stops using a shared cluster.
    """
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError("executor.kind=dask needs dask.distributed: pip install .[dask]") from e
    with contextlib.ExitStack() as stack:
        if cfg.address:
            client = stack.enter_context(Client(cfg.address))
        else:
            cluster = stack.enter_context(LocalCluster(
                n_workers=cfg.n_workers, threads_per_worker=cfg.threads_per_worker, processes=True,
                dashboard_address=":0"))  # :0 = a free port; two sweeps on one machine do not collide
            client = stack.enter_context(Client(cluster))
        print(f"dask dashboard: {_dashboard_link(client)}", file=sys.stderr)
        yield client


def _dashboard_link(client: Any) -> str:
    try:
        link = client.dashboard_link
    except (KeyError, AttributeError):
        link = None
    return link or "unavailable (the scheduler needs bokeh)"

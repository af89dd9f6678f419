"""Where the simulate stage's chunks run: joblib's loky pool here, or a dask.distributed cluster.

One call, `map_chunks`, for both, so the stages never change with the executor. Both paths go through
`joblib.Parallel`: locally with the loky backend, on dask through joblib's dask backend. Results stream
back unordered, so `on_result` (cache write, progress bar) runs in the client as soon as any chunk
finishes, and an interrupted sweep keeps every chunk it already wrote. dask is imported lazily: the
local path works without the `dask` extra.
"""

from __future__ import annotations

import contextlib
import sys
import warnings
from collections.abc import Callable, Generator, Iterator, Sequence
from typing import Any, Generic, TypeVar

import joblib

from pipeline.config import ExecutorConfig, ExecutorKind

T = TypeVar("T")
R = TypeVar("R")


def _indexed(index: int, fn: Callable[[T], R], chunk: T) -> tuple[int, R]:
    """Tag a result with its chunk index: results arrive in completion order, not chunk order."""
    return index, fn(chunk)


class _Task(Generic[T, R]):
    """fn and chunk, shipped inside the task itself.

    joblib's dask backend scatters every weak-referenceable argument over 1 kB (a DataFrame slice, an
    array) to ONE worker; scattered data has no recipe, so when that worker dies the task that needs
    it is cancelled ("lost scattered data") and the whole map fails. This slotted class has no
    `__weakref__`, so it is never scattered, and dask can rerun a dead worker's task anywhere.
    """

    __slots__ = ("fn", "chunk")

    def __init__(self, fn: Callable[[T], R], chunk: T):
        self.fn, self.chunk = fn, chunk

    def __call__(self) -> R:
        return self.fn(self.chunk)


def _indexed_task(index: int, task: _Task[T, R]) -> tuple[int, R]:
    return index, task()


def map_chunks(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig,
               on_result: Callable[[int, R], None] | None = None) -> list[R]:
    """Run fn(chunk) for every chunk, in parallel; call on_result(index, result) in the CLIENT process as
    each chunk finishes (any order: the caller writes its cache and advances a progress bar there);
    return the results in chunk order.

    `fn` must be a picklable top-level function (or a partial of one): it runs in worker processes,
    possibly on other machines. Its exceptions reach the caller with their original type and message;
    an exception in `on_result`, or Ctrl-C, stops the pool without waiting for the remaining chunks.
    """
    results: dict[int, R] = {}
    with _closing(_stream(fn, chunks, cfg)) as stream:
        for index, result in stream:
            results[index] = result
            if on_result is not None:
                on_result(index, result)
    return [results[i] for i in range(len(chunks))]


def _stream(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig
            ) -> Generator[tuple[int, R], None, None]:
    if not chunks:
        return
    if ExecutorKind(cfg.kind) is ExecutorKind.local:
        if cfg.n_jobs == 1 or len(chunks) == 1:  # no pool: no start-up cost, plain tracebacks, pdb works
            yield from (_indexed(i, fn, chunk) for i, chunk in enumerate(chunks))
        else:
            yield from _parallel([joblib.delayed(_indexed)(i, fn, c) for i, c in enumerate(chunks)],
                                 n_jobs=cfg.n_jobs, backend="loky", pre_dispatch="2*n_jobs")
        return
    with _dask_client(cfg) as client, joblib.parallel_config(backend="dask", client=client):
        # n_jobs=-1: every thread of the cluster. pre_dispatch="all": the scheduler holds every chunk
        # (a few hundred small tasks), so workers that join mid-sweep get work at once.
        yield from _parallel([joblib.delayed(_indexed_task)(i, _Task(fn, c)) for i, c in enumerate(chunks)],
                             n_jobs=-1, backend=None, pre_dispatch="all")


def _parallel(calls: list, n_jobs: int, backend: str | None, pre_dispatch: str) -> Iterator[tuple[int, Any]]:
    # batch_size=1: chunks are already coarse (seconds each); auto-batching would only delay on_result.
    return joblib.Parallel(n_jobs=n_jobs, backend=backend, return_as="generator_unordered", batch_size=1,
                           pre_dispatch=pre_dispatch)(calls)


@contextlib.contextmanager
def _closing(stream: Generator[tuple[int, R], None, None]) -> Iterator[Iterator[tuple[int, R]]]:
    """Close the stream now, in this thread, on any exit: joblib then aborts the pending chunks instead
    of draining them. Its warning that it cancelled them is intended here (the caller sees its own
    error), so it is silenced. Ctrl-C while joblib waits is handled by joblib itself."""
    try:
        yield stream
    finally:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*tasks? which were still being processed", category=UserWarning)
            stream.close()


@contextlib.contextmanager
def _dask_client(cfg: ExecutorConfig) -> Iterator[Any]:
    """A Client on `cfg.address`, or on a private LocalCluster; closed on any exit, Ctrl-C included.

    Closing our Client releases its futures, so an interrupted sweep stops occupying a shared cluster.
    """
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError("executor.kind=dask needs dask.distributed: pip install .[dask]") from e
    with contextlib.ExitStack() as stack:
        if cfg.address:
            client = stack.enter_context(Client(cfg.address))
        else:
            cluster = stack.enter_context(LocalCluster(  # loopback only; port 0: two sweeps never collide
                n_workers=cfg.n_workers, threads_per_worker=cfg.threads_per_worker, processes=True, host="127.0.0.1",
                dashboard_address="127.0.0.1:0"))
            client = stack.enter_context(Client(cluster))
        print(f"dask dashboard: {_dashboard_link(client)}", file=sys.stderr)
        yield client


def _dashboard_link(client: Any) -> str:
    try:
        link = client.dashboard_link
    except (KeyError, AttributeError):  # a remote scheduler without bokeh has no dashboard service
        link = None
    return link or "unavailable (the scheduler needs bokeh)"

"""Where the simulate stage's chunks run: joblib's loky pool here, or a dask.distributed cluster.

One call, `map_chunks`, for both, so the stages never change with the executor. Locally the chunks go
through `joblib.Parallel` with the loky backend; on dask they are submitted to the Client one future
per chunk. Results stream back unordered, so `on_result` (cache write, progress bar) runs in the client
as soon as any chunk finishes, and an interrupted sweep keeps every chunk it already wrote. dask is
imported lazily: the local path works without the `dask` extra.

A worker process that dies (a segfault in the C extension, the OOM killer) is reported as
`WorkerCrashed`, saying which tasks it can be blamed on, after every result that did arrive was
passed to `on_result`; what to retry is the caller's decision (`pipeline.execution.runner`).
"""

from __future__ import annotations

import asyncio
import contextlib
import importlib.util
import logging
import os
import signal
import sys
import tempfile
import uuid
import warnings
from collections.abc import Callable, Generator, Iterator, Sequence
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import resource_tracker
from pathlib import Path
from typing import Any, Generic, TypeVar

import joblib
from joblib.parallel import LokyBackend

from pipeline.config import ExecutorConfig, ExecutorKind
from pipeline.execution.interrupts import raise_lost_interrupt

T = TypeVar("T")
R = TypeVar("R")

# On our own LocalCluster a task that was running on two workers that died is given up (KilledWorker),
# as the local pool gives up after two deaths; an attached cluster keeps its scheduler's setting.
DASK_ALLOWED_FAILURES = 1


class WorkerCrashed(RuntimeError):
    """A worker process died before some tasks finished (their results are lost, the others arrived).

    `deaths`: task index -> worker deaths that task certainly caused (it ran alone on the pool; on dask,
    it was the only task and dask counted them before giving up on it, KilledWorker). `suspects`: tasks
    that were running (or, on dask, queued) on a worker that died beside other tasks, so any of them may
    have caused it; run them one at a time to find out.
    """

    def __init__(self, reason: str, deaths: dict[int, int] | None = None, suspects: set[int] | None = None):
        super().__init__(reason)
        self.reason = reason
        self.deaths = dict(deaths or {})
        self.suspects = set(suspects or ())


def ignore_ctrl_c() -> None:
    """Worker initializer: Ctrl-C reaches the whole process group, but stopping is the client's job (it
    ends the pool); a worker interrupted on its own would only print a traceback. The worker started with
    Ctrl-C held back (`_ctrl_c_held`): ignoring it drops one that arrived during its imports."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextlib.contextmanager
def _ctrl_c_held() -> Iterator[None]:
    """Hold Ctrl-C back in this thread while it starts worker processes: they and the pool's threads
    inherit the blocked signal, so no worker is interrupted before `ignore_ctrl_c`; a Ctrl-C that came
    meanwhile reaches this thread as the block lifts."""
    resource_tracker.ensure_running()  # started later, the standard library's tracker would unblock Ctrl-C
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)


def _indexed(index: int, fn: Callable[[T], R], chunk: T) -> tuple[int, R]:
    """Tag a result with its chunk index: results arrive in completion order, not chunk order."""
    return index, fn(chunk)


def _tracked(marks: str, index: int, fn: Callable[[T], R], chunk: T) -> tuple[int, R]:
    """`_indexed`, leaving a file named after the task in `marks` while it runs: after a worker died,
    the files left over name the tasks that were running (loky workers share the client's disk)."""
    mark = Path(marks) / str(index)
    with contextlib.suppress(OSError):  # the client gave up on this map and removed the directory
        mark.write_text(str(os.getpid()))
    result = fn(chunk)
    mark.unlink(missing_ok=True)
    return index, result


class _Task(Generic[T, R]):
    """fn and chunk, shipped inside the task itself: one small self-contained task per chunk that dask
    can rerun on any worker when the one running it dies (no scattered data that dies with a worker)."""

    __slots__ = ("fn", "chunk")

    def __init__(self, fn: Callable[[T], R], chunk: T):
        self.fn, self.chunk = fn, chunk

    def __call__(self) -> R:
        return self.fn(self.chunk)


def _indexed_task(index: int, task: _Task[T, R]) -> tuple[int, R]:
    return index, task()


def map_chunks(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig,
               on_result: Callable[[int, R], None] | None = None, isolate: bool = False) -> list[R]:
    """Run fn(chunk) for every chunk, in parallel; call on_result(index, result) in the CLIENT process as
    each chunk finishes (any order: the caller writes its cache and advances a progress bar there);
    return the results in chunk order.

    `fn` must be a picklable top-level function (or a partial of one): it runs in worker processes,
    possibly on other machines. Its exceptions reach the caller with their original type and message;
    an exception in `on_result`, or Ctrl-C, stops the pool without waiting for the remaining chunks.
    A dying worker raises `WorkerCrashed` once the results that did arrive went through `on_result`.

    A single chunk, or `n_jobs=1`, runs in this process (no start-up cost, plain tracebacks, pdb works),
    where a segfault takes the caller with it; `isolate=True` sends a single chunk to the pool too.
    """
    results: dict[int, R] = {}
    with _closing(_stream(fn, chunks, cfg, isolate)) as stream:
        for index, result in stream:
            results[index] = result
            if on_result is not None:
                on_result(index, result)
            raise_lost_interrupt()  # once the chunk is stored
    return [results[i] for i in range(len(chunks))]


def _stream(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig, isolate: bool
            ) -> Generator[tuple[int, R], None, None]:
    if not chunks:
        return
    if ExecutorKind(cfg.kind) is ExecutorKind.local:
        if cfg.n_jobs == 1 or (len(chunks) == 1 and not isolate):
            yield from (_indexed(i, fn, chunk) for i, chunk in enumerate(chunks))
        else:
            yield from _loky(fn, chunks, cfg.n_jobs)
        return
    yield from _dask(fn, chunks, cfg)


SCHEDULER_TIMEOUT = 3.0  # [s] for a scheduler to answer before the sweep starts


def dask_problem(cfg: ExecutorConfig) -> str | None:
    """Why the dask executor cannot run, found before any work (one line, None if it can): dask.distributed
    not installed, or no scheduler completing dask's handshake at `address` within SCHEDULER_TIMEOUT (dask's
    client waits 30 s, then raises; a bare TCP connect is not enough, as a proxy may accept any)."""
    if ExecutorKind(cfg.kind) is not ExecutorKind.dask:
        return None
    if importlib.util.find_spec("distributed") is None:
        return "executor.kind=dask: needs dask.distributed, which is not installed: pip install .[dask]"
    if not cfg.address:
        return None
    from distributed.comm import connect

    async def handshake() -> None:
        comm = await connect(cfg.address, timeout=SCHEDULER_TIMEOUT)
        await comm.close()

    try:
        asyncio.run(handshake())
    except Exception as err:  # refused, timed out, a malformed address, or a reply that is not dask's
        why = _first_line(err) if isinstance(err, OSError | ValueError) else (
            f"what answers is not a dask scheduler: {type(err).__name__}")
        return f"executor.address={cfg.address}: no dask scheduler reachable ({why})"
    return None


def worker_count(cfg: ExecutorConfig) -> int:
    """How many chunks run at once: loky's processes (n_jobs < 0 counts back from all cores, as joblib
    does) or the dask LocalCluster's threads (for a remote scheduler the same numbers, a guess)."""
    if cfg.kind == ExecutorKind.dask:
        return max(1, cfg.n_workers * cfg.threads_per_worker)
    return max(1, joblib.cpu_count() + 1 + cfg.n_jobs if cfg.n_jobs < 0 else cfg.n_jobs)


def _loky(fn: Callable[[T], R], chunks: Sequence[T], n_jobs: int) -> Generator[tuple[int, R], None, None]:
    with tempfile.TemporaryDirectory(prefix="jumpwire-running-", ignore_cleanup_errors=True) as marks:
        calls = [joblib.delayed(_tracked)(marks, i, fn, c) for i, c in enumerate(chunks)]
        # batch_size=1: chunks are already coarse (seconds each); auto-batching would only delay on_result.
        parallel = joblib.Parallel(n_jobs=n_jobs, backend=LokyBackend(initializer=ignore_ctrl_c),
                                   return_as="generator_unordered", batch_size=1, pre_dispatch="2*n_jobs")
        try:
            with _ctrl_c_held():
                outputs = parallel(calls)  # starts the workers and dispatches the first chunks, waits for none
            yield from outputs
        except BrokenProcessPool as err:  # loky's TerminatedWorkerError is one
            running = {int(name) for name in os.listdir(marks) if name.isdigit()}
            codes = next((line.split("are", 1)[-1].strip() for line in str(err).splitlines() if "exit codes" in line),
                         "")
            reason = f"{type(err).__name__}, exit codes {codes}" if codes else _first_line(err)
            if len(running) == 1:
                raise WorkerCrashed(reason, deaths={running.pop(): 1}) from err
            if not running and len(chunks) == 1:  # died before or after its mark: still the only task
                raise WorkerCrashed(reason, deaths={0: 1}) from err
            raise WorkerCrashed(reason, suspects=running) from err


def _first_line(err: BaseException) -> str:
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__


def _dask(fn: Callable[[T], R], chunks: Sequence[T], cfg: ExecutorConfig) -> Generator[tuple[int, R], None, None]:
    from distributed import KilledWorker, as_completed

    with _dask_client(cfg) as client:
        run = uuid.uuid4().hex
        # Every chunk at once: the scheduler holds them all (a few hundred small tasks), so workers that
        # join mid-sweep get work at once.
        futures = {client.submit(_indexed_task, i, _Task(fn, c), key=f"jumpwire-chunk-{i}-{run}", pure=False): i
                   for i, c in enumerate(chunks)}
        deaths: dict[int, int] = {}
        try:
            for future in as_completed(futures):
                if future.status == "error" and isinstance(future.exception(), KilledWorker):
                    killed = future.exception()
                    deaths[futures[future]] = getattr(killed, "allowed_failures", DASK_ALLOWED_FAILURES) + 1
                    continue
                yield future.result()  # re-raises the task's own exception
        finally:
            client.cancel(list(futures))
        if deaths:
            reason = f"KilledWorker: dask gave up on {len(deaths)} task(s) whose workers died"
            if len(chunks) == 1:
                raise WorkerCrashed(reason, deaths=deaths)
            # dask also blames the tasks merely queued on a dying worker: only a task alone is certain.
            raise WorkerCrashed(reason, suspects=set(deaths))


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


class _Session:
    """The Dask clients a command keeps open, by where they run (`session`)."""

    def __init__(self) -> None:
        self.stack = contextlib.ExitStack()
        self.clients: dict[tuple[str | None, int, int], Any] = {}


_session: _Session | None = None


@contextlib.contextmanager
def session() -> Iterator[None]:
    """Keep every Dask client (and its LocalCluster) open until the block ends: the stages of one command
    share one cluster, started and announced once; outside a session each `map_chunks` has its own."""
    global _session
    if _session is not None:  # nested: the outer session keeps them
        yield
        return
    _session = _Session()
    try:
        with _session.stack:
            yield
    finally:
        _session = None


@contextlib.contextmanager
def _dask_client(cfg: ExecutorConfig) -> Iterator[Any]:
    """The session's client for `cfg` (`session`), else one of its own, closed on any exit."""
    if _session is None:
        with _open_client(cfg) as client:
            yield client
        return
    where = (cfg.address, cfg.n_workers, cfg.threads_per_worker)
    if where not in _session.clients:
        _session.clients[where] = _session.stack.enter_context(_open_client(cfg))
    yield _session.clients[where]


@contextlib.contextmanager
def _open_client(cfg: ExecutorConfig) -> Iterator[Any]:
    """A Client on `cfg.address`, or on a private LocalCluster; closed on any exit, Ctrl-C included.

    Closing our Client releases its futures, so an interrupted sweep stops occupying a shared cluster.
    distributed's own log says only warnings (its INFO lines would bury the progress bars).
    """
    try:
        import dask
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError("executor.kind=dask needs dask.distributed: pip install .[dask]") from e
    logging.getLogger("distributed").setLevel(logging.WARNING)
    with contextlib.ExitStack() as stack:
        if cfg.address:
            client = stack.enter_context(Client(cfg.address))
        else:
            with dask.config.set({"distributed.scheduler.allowed-failures": DASK_ALLOWED_FAILURES}):
                cluster = stack.enter_context(LocalCluster(  # loopback only; port 0: two sweeps never collide
                    n_workers=cfg.n_workers, threads_per_worker=cfg.threads_per_worker, processes=True,
                    host="127.0.0.1", dashboard_address="127.0.0.1:0"))
            client = stack.enter_context(Client(cluster))
        print(f"dask dashboard: {_dashboard_link(client)}", file=sys.stderr)
        yield client


def _dashboard_link(client: Any) -> str:
    try:
        link = client.dashboard_link
    except (KeyError, AttributeError):  # a remote scheduler without bokeh has no dashboard service
        link = None
    return link or "unavailable (the scheduler needs bokeh)"

r"""Where the runs execute: in this process, or on Dask distributed.

Both executors are context managers with one method, :meth:`imap_unordered`, which runs
``fn(*args)`` for every task and yields ``(index, result)`` as runs finish (in any order);
an infrastructure failure of one task (a worker that died running it, a cancelled
future) is yielded as the exception object instead of a result, so the caller records
it and goes on.

* :class:`InProcessExecutor` — a plain loop, no Dask (debugging, tests, profiling).
* :class:`DaskExecutor` — Dask distributed.  By default an embedded
  :class:`distributed.LocalCluster` with one worker *process* per core, one thread each
  (``workers=N`` for N); with ``scheduler="tcp://HOST:PORT"`` the tasks go, unchanged, to
  an existing cluster (``dask scheduler`` + ``dask worker`` on other machines, each with
  the same mmdyn installed — checked on entry).  Tasks are submitted in a window of
  about two per worker thread, so a long sweep keeps a short queue and a resumed one
  starts at once.  On exit — normal, error or Ctrl-C — pending tasks are cancelled, the
  client closed and an embedded cluster shut down (its worker processes end with it).
  The embedded cluster listens on 127.0.0.1 only: its scheduler, nannies, workers and
  their HTTP servers (the dashboard is off unless asked, and then on 127.0.0.1 too).

:func:`make_executor` picks one from the command-line options.
"""

from __future__ import annotations

import contextlib
import logging
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..exceptions import AddressError, ExecutorStateError, SweepError

__all__ = [
    "InProcessExecutor",
    "DaskExecutor",
    "Executor",
    "make_executor",
    "worker_info",
    "scheduler_address",
    "LOCAL_HOST",
    "SCHEDULER_PROTOCOLS",
]

#: The address every socket of the embedded LocalCluster binds.
LOCAL_HOST = "127.0.0.1"
#: The protocols of a Dask scheduler address mmdyn accepts (``HOST:PORT`` means tcp://).
SCHEDULER_PROTOCOLS = ("tcp", "tls", "ucx", "ws", "wss")


def scheduler_address(text: str) -> str:
    """A ``--scheduler`` value as Dask's address: ``tcp://HOST:PORT``, ``tls://HOST:PORT``
    (also ucx, ws, wss) kept, ``HOST:PORT`` → ``tcp://HOST:PORT``; anything else (an
    ``http://`` dashboard address, no port …) raises :class:`~mmdyn.exceptions.AddressError`."""
    forms = "tcp://HOST:PORT, tls://HOST:PORT or HOST:PORT (e.g. tcp://10.0.0.5:8786)"
    t = str(text).strip()
    proto, sep, rest = t.partition("://")
    if sep:
        if proto.lower() not in SCHEDULER_PROTOCOLS:
            hint = (
                " (that is a web address, e.g. the dashboard's; the scheduler's port is usually 8786)"
                if proto.lower() in ("http", "https")
                else ""
            )
            raise AddressError(f"--scheduler {text!r}: {proto}:// is not a Dask scheduler protocol{hint}; give {forms}")
        if not rest or rest.startswith(":") or "/" in rest.rstrip("/"):
            raise AddressError(f"--scheduler {text!r}: no host; give {forms}")
        return t.rstrip("/")
    host, colon, port = t.rpartition(":")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536 or "/" in t:
        raise AddressError(f"--scheduler {text!r}: not a scheduler address; give {forms}")
    return f"tcp://{t}"


def worker_info() -> dict[str, Any]:
    """What a worker runs (sent to every worker on entry): mmdyn version, host, pid."""
    import platform
    import socket

    import mmdyn

    return {"mmdyn": mmdyn.__version__, "python": platform.python_version(), "host": socket.gethostname(),
            "pid": os.getpid()}  # fmt: skip


class InProcessExecutor:
    """Runs every task here, one after the other (no Dask)."""

    description = "in-process (no Dask)"
    nthreads = 1

    def __enter__(self) -> InProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def imap_unordered(self, fn: Callable, tasks: Sequence[tuple], keys: Sequence[str] | None = None
                       ) -> Iterator[tuple[int, Any]]:  # fmt: skip
        """``(i, fn(*tasks[i]))`` for each task in order, an exception ``fn`` raised yielded as its
        outcome (``keys`` is accepted for the Dask executor's signature and not used)."""
        for i, args in enumerate(tasks):
            try:
                outcome = fn(*args)
            except Exception as exc:  # as the Dask executor does: the caller records it
                outcome = exc
            yield i, outcome


#: Settings of the embedded cluster's workers.  Dask's nannies start workers with
#: MALLOC_TRIM_THRESHOLD_=65536 (to hand memory back to the OS): a simulation is a Python
#: loop of many small numpy allocations and ran about 10 % slower with it (A/B in one
#: process, 5 repetitions); each worker also samples its task threads' stacks every 10 ms
#: for the dashboard's profile, which a sweep does not need.  An existing cluster (``--scheduler``)
#: keeps its own settings.
_LOCAL_CONFIG = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
}


class DaskExecutor:
    """Dask distributed: an embedded LocalCluster (default) or an existing scheduler.

    Args:
        workers: worker processes of the embedded cluster (default: ``os.cpu_count()``).
        scheduler: address of an existing scheduler (``tcp://HOST:PORT``); then ``workers``
            must be None.
        timeout: seconds to wait for the scheduler and for a first worker.
        dashboard: start the embedded cluster's dashboard (on a free port).
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, *, timeout: float = 30.0,
                 dashboard: bool = False) -> None:  # fmt: skip
        if scheduler is not None and workers is not None:
            raise SweepError(
                "--workers sizes the embedded LocalCluster; with --scheduler the cluster's own workers "
                "run the tasks: give one of the two"
            )
        if workers is not None and int(workers) < 1:
            raise SweepError(f"--workers {workers}: need at least 1 worker (or --in-process to run without Dask)")
        if scheduler is not None:
            scheduler = scheduler_address(scheduler)
        self.workers = None if workers is None else int(workers)
        self.scheduler = scheduler
        self.timeout = float(timeout)
        self.dashboard = dashboard
        self.cluster = None
        self.client = None
        self.nthreads = 0
        self.description = ""
        self.dashboard_link: str | None = None
        self._pending: list = []

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self) -> DaskExecutor:
        try:
            self._start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _start(self) -> None:
        from ..optional import require

        require(["dask", "distributed"], feature="a Dask sweep (leave it with --in-process)", extra="cluster")
        from distributed import Client, LocalCluster

        if self.scheduler is None:
            import dask

            n = self.workers or os.cpu_count() or 1
            with dask.config.set(_LOCAL_CONFIG):
                self.cluster = LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, silence_logs=logging.ERROR,
                    # every socket on loopback: scheduler, nannies, workers (host=), the scheduler's HTTP server
                    # (health, metrics; the dashboard if asked) and the workers' on a free local port
                    # (dashboard_address=":0" alone would serve on every interface)
                    host=LOCAL_HOST, dashboard_address=f"{LOCAL_HOST}:0", worker_dashboard_address=f"{LOCAL_HOST}:0",
                    scheduler_kwargs=None if self.dashboard else {"dashboard": False},
                )  # fmt: skip
            self.client = Client(self.cluster, timeout=self.timeout)
            where = "embedded LocalCluster"
        else:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout)
            except (OSError, TimeoutError) as exc:
                raise SweepError(
                    f"cannot reach the Dask scheduler at {self.scheduler} within {self.timeout:g} s ({exc}); start one "
                    f"with `dask scheduler` and workers with `dask worker {self.scheduler}`, or leave out --scheduler "
                    f"to use an embedded LocalCluster"
                ) from None
            where = f"Dask scheduler {self.scheduler}"
        try:
            self.client.wait_for_workers(1, timeout=self.timeout)
        except TimeoutError:
            raise SweepError(
                f"{where}: no worker joined within {self.timeout:g} s; start some with "
                f"`dask worker {self.scheduler or '<address>'}`"
            ) from None
        self._check_workers(where)
        self.nthreads = sum(self.client.nthreads().values())
        nw = len(self.client.nthreads())
        self.description = (
            f"{where}: {nw} worker{'s' if nw != 1 else ''}, {self.nthreads} thread{'s' if self.nthreads != 1 else ''}"
        )
        if self.dashboard:
            self.dashboard_link = self.client.dashboard_link

    def _check_workers(self, where: str) -> None:
        import mmdyn

        try:
            info = self.client.run(worker_info)
        except Exception as exc:
            raise SweepError(
                f"{where}: the workers cannot run mmdyn tasks ({type(exc).__name__}: {exc}); install mmdyn "
                f"{mmdyn.__version__} (with its dependencies) in every worker's environment"
            ) from None
        bad = {addr: i["mmdyn"] for addr, i in info.items() if i["mmdyn"] != mmdyn.__version__}
        if bad:
            raise SweepError(
                f"{where}: workers run another mmdyn version than this one ({mmdyn.__version__}): {bad}; "
                f"install the same version everywhere"
            )

    def close(self) -> None:
        """Cancel what is pending, close the client, shut the embedded cluster down."""
        if self.client is not None and self._pending:
            with contextlib.suppress(Exception):
                self.client.cancel(self._pending, force=True)
        self._pending = []
        with _quiet():
            if self.client is not None:
                with contextlib.suppress(Exception):
                    self.client.close(timeout=10)
            if self.cluster is not None:
                with contextlib.suppress(Exception):
                    self.cluster.close(timeout=20)
        self.client = None
        self.cluster = None

    # ------------------------------------------------------------------ tasks
    def imap_unordered(self, fn: Callable, tasks: Sequence[tuple], keys: Sequence[str] | None = None
                       ) -> Iterator[tuple[int, Any]]:  # fmt: skip
        """``(i, fn(*tasks[i]))`` as the tasks finish on the cluster (any order; about two per worker
        thread in flight); a task's exception, or the failure of its worker, is yielded as its
        outcome.  ``keys`` name the tasks on the dashboard (default: their indices)."""
        from distributed import as_completed

        if self.client is None:
            raise ExecutorStateError(
                "DaskExecutor used outside its `with` block (not started, or closed): run "
                "the tasks inside `with make_executor(...) as ex:`"
            )
        if not tasks:
            return
        prefix = f"mmdyn-{getattr(fn, '__name__', 'task')}-{uuid.uuid4().hex[:8]}"
        keys = [str(i) for i in range(len(tasks))] if keys is None else list(keys)
        window = max(4, 2 * max(1, self.nthreads))
        index: dict = {}
        ac = as_completed()
        nxt = 0

        def submit() -> None:
            nonlocal nxt
            fut = self.client.submit(fn, *tasks[nxt], key=f"{prefix}-{nxt}-{keys[nxt]}", retries=0)
            index[fut] = nxt
            self._pending.append(fut)
            ac.add(fut)
            nxt += 1

        while nxt < len(tasks) and nxt < window:
            submit()
        for fut in ac:
            i = index.pop(fut)
            try:
                outcome = fut.result()
            except Exception as exc:  # the worker died, the task was cancelled …
                outcome = exc
            with contextlib.suppress(ValueError):
                self._pending.remove(fut)
            fut.release()
            if nxt < len(tasks):
                submit()
            yield i, outcome


#: Either executor (what :func:`make_executor` returns and ``executor=`` arguments take).
Executor = InProcessExecutor | DaskExecutor


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Keep distributed's shutdown chatter (closed comms, cancelled tasks) off the terminal."""
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, lv in zip(loggers, levels):
            lg.setLevel(lv)


def make_executor(*, workers: int | None = None, scheduler: str | None = None, in_process: bool = False,
                  dashboard: bool = False) -> Executor:  # fmt: skip
    """The executor the options ask for (``in_process`` excludes the other two)."""
    if in_process:
        if workers is not None or scheduler is not None:
            raise SweepError("--in-process runs without Dask: leave out --workers and --scheduler")
        return InProcessExecutor()
    return DaskExecutor(workers=workers, scheduler=scheduler, dashboard=dashboard)

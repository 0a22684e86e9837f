"""Running a campaign's tasks on dask.distributed, recording each result as it comes.

Contract: :func:`run_tasks` submits every task that the store does not hold
as done to a dask cluster (an embedded :class:`distributed.LocalCluster` by
default, or an existing scheduler), a bounded window at a time, and, in the
client, as each future completes: writes the run's files atomically into
its folder under the results folder, then records the run in the store in
one transaction (a Ctrl-C arriving meanwhile waits until both are done). A
run that crashed, or whose worker died, is submitted again until it has
had ``1 + retries`` attempts, each failed one recorded with its error; then
it is recorded as failed. A bad input (a RobtestError in the run) is
recorded as failed at once: the same input would fail the same way. On
Ctrl-C the tasks in flight are cancelled and the store is left as it was
after the last recorded result, so running again resumes.

The embedded cluster: worker processes bound to 127.0.0.1, one thread each
(a plan's CP-SAT search runs its own threads, ``run.plan.workers``), no
dashboard unless asked, the scheduler in this process with
``allowed-failures`` 0 and ``worker-saturation`` 1.0: tasks wait on the
scheduler and each worker holds one at a time, so a lost worker fails
exactly the task it was running and the client, not the scheduler, counts
every attempt. dask is an optional dependency: this module imports it
only when a cluster is needed (:func:`distributed`).
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
import traceback
import uuid
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import CampaignError
from ..io import write_outputs
from .kinds import FAILED, Outcome
from .store import STORE_NAME, ResultStore
from .tasks import Task, campaign_tasks, execute_task

__all__ = [
    "ClusterOptions",
    "CampaignProgress",
    "RunReport",
    "INSTALL_HINT",
    "distributed",
    "local_cluster",
    "open_client",
    "run_tasks",
    "run_campaign",
    "ordered_map",
    "pending_tasks",
    "describe_cluster",
    "write_graph_file",
]

INSTALL_HINT = "pip install 'robtest[campaign]'"

#: Seconds to reach an existing scheduler before giving up.
CONNECT_TIMEOUT_S = 10

#: What closing a cluster or cancelling futures may raise while it shuts down
#: (a lost connection is an OSError, dask's CommClosedError included).
_SHUTDOWN_ERRORS = (OSError, TimeoutError, RuntimeError)


def distributed():
    """The ``distributed`` module; CampaignError saying how to install it when it is missing."""
    try:
        import distributed as module
    except ModuleNotFoundError as exc:
        if exc.name not in ("distributed", "dask"):
            raise
        raise CampaignError(
            f"running tasks on a cluster needs dask.distributed, which is not installed: {INSTALL_HINT}"
        ) from None
    return module


@dataclass(frozen=True)
class ClusterOptions:
    """Where tasks run: ``jobs`` worker processes of an embedded cluster (None: one per
    core), or the existing cluster at ``scheduler``; ``dashboard`` serves the embedded
    cluster's dashboard on 127.0.0.1 (a free port)."""

    jobs: int | None = None
    scheduler: str | None = None
    dashboard: bool = False


@contextlib.contextmanager
def local_cluster(n_workers: int | None = None, dashboard: bool = False):
    """An embedded LocalCluster as described in the module's contract; closed on exit."""
    dask_distributed = distributed()
    import dask

    n = n_workers or os.cpu_count() or 1
    config = {
        "distributed.scheduler.allowed-failures": 0,
        "distributed.scheduler.worker-saturation": 1.0,
    }
    with dask.config.set(config):
        cluster = dask_distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0" if dashboard else None,
            silence_logs=logging.CRITICAL,
            preload=["robtest.campaign.worker"],  # workers leave Ctrl-C to this process
        )
    try:
        yield cluster
    finally:
        with contextlib.suppress(*_SHUTDOWN_ERRORS):
            cluster.close(timeout=10)


@contextlib.contextmanager
def open_client(options: ClusterOptions = ClusterOptions()):
    """A dask Client on the cluster ``options`` names; closed on exit (with the cluster it started)."""
    dask_distributed = distributed()
    if options.scheduler:
        try:
            client = dask_distributed.Client(options.scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise CampaignError(f"--scheduler {options.scheduler}: cannot connect ({exc})") from None
        try:
            yield client
        finally:
            with contextlib.suppress(*_SHUTDOWN_ERRORS):
                client.close()
        return
    with local_cluster(options.jobs, options.dashboard) as cluster:
        client = dask_distributed.Client(cluster)
        try:
            yield client
        finally:
            with contextlib.suppress(*_SHUTDOWN_ERRORS):
                client.close()


@dataclass(frozen=True)
class CampaignProgress:
    """Where a campaign stands: tasks ``done`` (this run), ``failed`` (this run),
    ``running``, ``queued``; ``skipped`` were done before; ``left_s`` estimated."""

    total: int
    skipped: int
    done: int
    failed: int
    running: int
    queued: int
    retried: int
    elapsed_s: float
    left_s: float | None = None


@dataclass(frozen=True)
class RunReport:
    """What :func:`run_tasks` did."""

    total: int
    skipped: int
    done: int
    failed: int
    retried: int
    elapsed_s: float
    failures: tuple[tuple[str, str], ...] = field(default=())  # (label, error)


def pending_tasks(tasks: list[Task], store: ResultStore, results: Path, retry_failed: bool = False) -> list[Task]:
    """The tasks still to run: not in the store, failed (with ``retry_failed``), or whose files are gone."""
    records = store.records(t.key for t in tasks)
    todo = []
    seen = set()
    for task in tasks:
        if task.key in seen:
            continue  # the same inputs twice: one run
        seen.add(task.key)
        record = records.get(task.key)
        if record is None:
            todo.append(task)
        elif record.status == FAILED:
            if retry_failed:
                todo.append(task)
        elif any(not (results / record.folder / name).is_file() for name in record.files):
            todo.append(task)
    return todo


@contextlib.contextmanager
def _large_tasks_expected():
    """Silence dask's advice to scatter data sent with a task: each task's data is its own,
    sent once (a scene, a range's cost slices), so scattering it first would only add a trip."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Sending large graph", category=UserWarning)
        yield


class _Deferred:
    """Holds Ctrl-C until the block ends, so that a result is written and recorded whole."""

    def __init__(self):
        self.caught = False
        self.previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._catch)
        return self

    def _catch(self, signum, frame) -> None:
        self.caught = True

    def __exit__(self, kind, value, tb) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        if self.caught and kind is None:
            raise KeyboardInterrupt


def _error_text(exc: BaseException) -> str:
    name = type(exc).__name__
    if name == "KilledWorker":
        return "the worker running it died (KilledWorker)"
    text = str(exc).strip()
    return f"{name}: {text}" if text else name


def run_tasks(
    tasks: list[Task],
    store: ResultStore,
    client,
    results: str | Path,
    *,
    retries: int = 2,
    campaign: str | None = None,
    retry_failed: bool = False,
    on_progress: Callable[[CampaignProgress], None] | None = None,
    window: int | None = None,
) -> RunReport:
    """Run the tasks not done yet on ``client``'s cluster, recording each as it completes.

    Parameters
    ----------
    tasks : list of Task
    store : ResultStore
    client : distributed.Client
    results : str or Path
        The results folder; each run's files go into ``results / task.folder``.
    retries : int
        Attempts after the first for a run that crashed or lost its worker.
    campaign : str, optional
        Recorded with each run.
    retry_failed : bool
        Run again the runs the store holds as failed.
    on_progress : callable, optional
        Called with a :class:`CampaignProgress` after each event.
    window : int, optional
        Tasks in flight at most (default: three per cluster thread, plus two).

    Returns
    -------
    RunReport

    Raises
    ------
    KeyboardInterrupt
        After cancelling what was in flight; every result recorded stays.
    """
    dask_distributed = distributed()
    results = Path(results)
    began = time.monotonic()
    todo = pending_tasks(tasks, store, results, retry_failed)
    unique = len({t.key for t in tasks})
    skipped = unique - len(todo)
    attempts = {}
    for task in todo:
        if retry_failed:
            store.forget_attempts(task.key)
        attempts[task.key] = store.attempt_count(task.key)
    queue = deque(todo)
    in_flight: dict = {}
    durations: list[float] = []
    counts = {"done": 0, "failed": 0, "retried": 0}
    failures: list[tuple[str, str]] = []
    threads = _Threads(client)

    def progress() -> None:
        if on_progress is None:
            return
        slots = max(1, threads.count())
        running = min(len(in_flight), slots)
        left = None
        if durations:
            mean = sum(durations) / len(durations)
            left = mean * (len(queue) + len(in_flight)) / slots
        on_progress(CampaignProgress(
            total=unique, skipped=skipped, done=counts["done"], failed=counts["failed"],
            running=running, queued=len(queue) + len(in_flight) - running,
            retried=counts["retried"], elapsed_s=time.monotonic() - began, left_s=left,
        ))

    def finish(task: Task, outcome: Outcome) -> None:
        """Write the run's files, then record it: both, or (after a crash) neither."""
        with _Deferred():
            names = []
            if outcome.files:
                folder = results / task.folder
                write_outputs({folder / name: content for name, content in outcome.files.items()},
                              folders=[folder])  # the run's own folder, created as needed
                names = list(outcome.files)
            store.record(task, outcome, attempts[task.key], names, campaign)
        if outcome.status == FAILED:
            counts["failed"] += 1
            failures.append((task.label, outcome.error or ""))
        else:
            counts["done"] += 1
            durations.append(outcome.time_s)

    # Scenes that did not load fail without a worker: nothing to run.
    for task in [t for t in queue if t.scene is None]:
        queue.remove(task)
        attempts[task.key] += 1
        finish(task, execute_task(task))

    completed = dask_distributed.as_completed()

    def submit_more() -> None:
        # About three tasks per cluster thread in flight, submitted together:
        # a group of tasks that large is queued on the scheduler, which hands
        # each worker its next task the moment it is free (no trip through
        # this client) and never more than one at a time, so that a worker
        # that dies fails only the task it was running.
        limit = window or 3 * max(1, threads.count(fresh=True)) + 2
        batch = []
        while queue and len(in_flight) + len(batch) < limit:
            batch.append(queue.popleft())
        if not batch:
            return
        keys = [f"robtest-task-{t.key[:16]}-{uuid.uuid4().hex[:8]}" for t in batch]
        with _large_tasks_expected():
            futures = client.map(execute_task, batch, key=keys, pure=False)
        for future, task in zip(futures, batch):
            in_flight[future] = task
            completed.add(future)

    try:
        submit_more()
        progress()
        while in_flight:
            future = next(completed)
            task = in_flight.pop(future)
            attempts[task.key] += 1
            if future.status == "finished":
                outcome = future.result()
                future.release()
                finish(task, outcome)
            else:
                exc = future.exception() if future.status == "error" else None
                error = _error_text(exc) if exc is not None else f"the task was {future.status} by the cluster"
                detail = "".join(traceback.format_exception(exc)) if exc is not None else None
                future.release()
                with _Deferred():
                    store.record_attempt(task.key, attempts[task.key], error, detail)
                if attempts[task.key] <= retries:
                    counts["retried"] += 1
                    queue.appendleft(task)
                else:
                    finish(task, Outcome(status=FAILED, error=f"{error} ({attempts[task.key]} attempts)"))
            submit_more()
            progress()
    finally:
        if in_flight:
            with contextlib.suppress(*_SHUTDOWN_ERRORS):
                client.cancel(list(in_flight), force=True)
    return RunReport(
        total=unique, skipped=skipped, done=counts["done"], failed=counts["failed"],
        retried=counts["retried"], elapsed_s=time.monotonic() - began, failures=tuple(failures),
    )


class _Threads:
    """The cluster's worker threads, asked of the scheduler at most once a second."""

    def __init__(self, client):
        self.client = client
        self._count = 0
        self._asked = -1e9

    def count(self, fresh: bool = False) -> int:
        now = time.monotonic()
        if fresh or now - self._asked >= 1.0:
            self._asked = now
            with contextlib.suppress(*_SHUTDOWN_ERRORS):
                self._count = sum(self.client.nthreads().values())
        return self._count


def run_campaign(
    campaign,
    cluster: ClusterOptions = ClusterOptions(),
    *,
    client=None,
    retry_failed: bool = False,
    on_progress: Callable[[CampaignProgress], None] | None = None,
    tasks: list[Task] | None = None,
    on_cluster: Callable[[str], None] | None = None,
) -> RunReport:
    """Run (or resume) ``campaign``: its tasks on a cluster, results into its store.

    Parameters
    ----------
    campaign : Campaign
    cluster : ClusterOptions
        Where to run when no ``client`` is given.
    client : distributed.Client, optional
        An open client to use (and leave open).
    retry_failed : bool
        Run again what the store holds as failed.
    tasks : list of Task, optional
        The campaign's tasks when already expanded (:func:`campaign_tasks`).
    on_cluster : callable, optional
        Called with one line saying where the tasks run (workers, dashboard).

    Returns
    -------
    RunReport
        When nothing is left to run, no cluster is started.
    """
    tasks = campaign_tasks(campaign) if tasks is None else tasks
    results = Path(campaign.results)
    with ResultStore(results / STORE_NAME) as store:
        if not pending_tasks(tasks, store, results, retry_failed):
            unique = len({t.key for t in tasks})
            return RunReport(total=unique, skipped=unique, done=0, failed=0, retried=0, elapsed_s=0.0)
        opened = contextlib.nullcontext(client) if client is not None else open_client(cluster)
        with opened as active:
            if on_cluster is not None:
                on_cluster(describe_cluster(active))
            return run_tasks(tasks, store, active, results, retries=campaign.retries,
                             campaign=campaign.name, retry_failed=retry_failed, on_progress=on_progress)


def describe_cluster(client) -> str:
    """``dask cluster tcp://127.0.0.1:40079: 2 workers, 2 threads`` (and its dashboard, if any)."""
    threads = client.nthreads()
    text = (f"dask cluster {client.scheduler.address}: {len(threads)} workers, "
            f"{sum(threads.values())} threads")
    info = client.scheduler_info()
    if info.get("services", {}).get("dashboard"):
        text += f", dashboard {client.dashboard_link}"
    return text


def ordered_map(client, window: int | None = None, retries: int = 2) -> Callable[[Callable, Iterable], Iterator]:
    """A ``map`` over ``client``'s cluster that yields results in order, ``window`` tasks ahead.

    For :func:`robtest.graph.columnar.write_columnar`: jobs are made and
    submitted only as results are taken, so the client holds at most
    ``window`` jobs and results at a time. A job that fails (or whose worker
    dies) is submitted again up to ``retries`` times, then its error raises here.
    """

    def run(fn: Callable, jobs: Iterable) -> Iterator:
        ahead = window or max(2, 2 * sum(client.nthreads().values()))
        pending: deque = deque()  # [job, future, attempts]
        try:
            for job in jobs:
                with _large_tasks_expected():
                    pending.append([job, client.submit(fn, job, pure=False), 1])
                if len(pending) >= ahead:
                    yield _take(client, fn, pending.popleft(), retries)
            while pending:
                yield _take(client, fn, pending.popleft(), retries)
        finally:
            if pending:
                with contextlib.suppress(*_SHUTDOWN_ERRORS):
                    client.cancel([entry[1] for entry in pending], force=True)

    return run


def _take(client, fn: Callable, entry: list, retries: int):
    """The result of ``entry``'s future, submitting its job again while it fails."""
    wait = distributed().wait
    while True:
        job, future, tries = entry
        wait([future])
        if future.status == "finished" or tries > retries:
            try:
                return future.result()  # raises the job's error once retries are spent
            finally:
                future.release()
        future.release()
        with _large_tasks_expected():
            entry[1:] = [client.submit(fn, job, pure=False), tries + 1]


def write_graph_file(scene, target, cluster: ClusterOptions | None = None, **options):
    """Build ``scene``'s graph in row ranges into the columnar file ``target``.

    With ``cluster`` None the ranges are built one after the other in this
    process (no dask needed); else each range is a task on that cluster and
    the file is written in order as results come. ``options`` go to
    :func:`robtest.graph.columnar.write_columnar`.

    Returns
    -------
    ColumnarInfo
    """
    from ..graph.columnar import write_columnar

    if cluster is None:
        return write_columnar(scene, target, **options)
    with open_client(cluster) as client:
        return write_columnar(scene, target, run=ordered_map(client), **options)

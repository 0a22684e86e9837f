"""Stopping a search early on request, from another thread or a signal handler.

Contract: :func:`requested` tells whether ``options.stop`` is set.
:func:`call_watching` runs a blocking native call (CP-SAT's or GLOP's solve)
in a worker thread while the calling thread waits in short, interruptible
steps: a Python signal handler (which only ever runs in the main thread)
can then set the stop event during the call, and the native solver is asked
to stop at once through its own ``interrupt`` function. The call's result,
or its exception, comes back to the caller. :func:`cp_solver` makes every
CP-SAT solver robtest uses, one that leaves the signals alone.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor, wait
from typing import Any, Callable

__all__ = ["requested", "call_watching", "cp_solver", "POLL_S"]

#: Seconds between two looks at the stop event while a native call runs.
POLL_S = 0.02


def cp_solver():
    """A CP-SAT solver that leaves SIGINT to its host (``catch_sigint_signal`` off).

    With CP-SAT's default, a solve takes SIGINT and, when it ends, puts the
    system's default action back in place (measured with OR-Tools 9.15),
    whatever handler Python had: the next Ctrl-C then killed robtest (status
    -2, found by the random-interruption test) instead of reaching its
    handler. robtest stops a solve itself (:func:`call_watching`).
    """
    from ortools.sat.python import cp_model

    solver = cp_model.CpSolver()
    solver.parameters.catch_sigint_signal = False
    return solver


def requested(stop) -> bool:
    """True when ``stop`` (a :class:`threading.Event` or None) is set."""
    return stop is not None and stop.is_set()


def call_watching(call: Callable[[], Any], stop, interrupt: Callable[[], Any]) -> Any:
    """``call()``, asking ``interrupt()`` once if ``stop`` is set meanwhile.

    Parameters
    ----------
    call : callable
        The blocking call; it must release the GIL (native solvers do).
    stop : threading.Event or None
        Without one, ``call()`` runs in this thread.
    interrupt : callable
        Asks the running call to return early (thread-safe); called once,
        also when this thread unwinds from an exception (KeyboardInterrupt).

    Returns
    -------
    object
        What ``call()`` returned.

    Examples
    --------
    >>> import threading, time
    >>> stop, done = threading.Event(), threading.Event()
    >>> timer = threading.Timer(0.05, stop.set)
    >>> timer.start()
    >>> call_watching(lambda: done.wait(5), stop, done.set)  # True: stopped early
    True
    """
    if stop is None:
        return call()
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="robtest-solver") as pool:
        future = pool.submit(call)
        try:
            while not future.done():
                wait([future], timeout=POLL_S)
                if stop.is_set():
                    break
        finally:
            if not future.done():
                interrupt()  # asked to stop, or this thread is unwinding
        return future.result()

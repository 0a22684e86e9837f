"""Interruptions (Ctrl-C, SIGTERM) as exceptions, and what a command does about them.

Contract: inside :func:`signals_handled` (the command line runs every
command in it), SIGINT raises :class:`KeyboardInterrupt` and SIGTERM raises
:class:`~robtest.errors.Terminated` (a KeyboardInterrupt) in the main thread,
so that ``except KeyboardInterrupt`` and ``finally`` blocks handle both alike
and the command line can end with status 130 or 143. A command that can do
better than stopping dead says so:

- :func:`on_interruption` runs an action while an interruption passes
  through a block (to save what is done), then lets it go on;
- :func:`deferred_interruption` lets a block finish its work: the first
  signal calls the block's ``stop`` (to ask a search for its best so far)
  instead of raising, the block goes on (to write what it has, marked as
  interrupted: :func:`pending`), and the interruption is raised when the
  block ends. A second signal raises at once;
- :func:`stop_on_interruption` is the usual way to keep work: it yields a
  :class:`threading.Event` that the first signal sets (a search's stop
  request), so that a command (``plan``, and later ``suite`` and
  ``campaign``) writes what its work returned before it ends with 130/143;
- :func:`interruptions_held` holds both signals for a few steps that must
  all happen or none (the renames that put a command's files in place) and
  delivers them when the block ends.

Signals are delivered to the main thread between two Python bytecodes: code
running in a C extension (a solver) sees them only when it returns to
Python, which is why ``stop`` exists.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from .errors import Terminated

__all__ = [
    "EXIT_STATUS",
    "signals_handled",
    "on_interruption",
    "deferred_interruption",
    "stop_on_interruption",
    "pending",
    "interruptions_held",
    "interruption_for",
    "forget_unhandled_interruption",
]

#: Exit status of a command ended by a signal: 128 + the signal's number, as shells report it.
EXIT_STATUS = {signal.SIGINT: 128 + signal.SIGINT, signal.SIGTERM: 128 + signal.SIGTERM}

_HANDLED = (signal.SIGINT, signal.SIGTERM)


@dataclass
class _Deferral:
    stop: Callable[[], None]
    signum: int | None = None


#: Innermost last; only the main thread touches it (signals are delivered there).
_deferrals: list[_Deferral] = []


def interruption_for(signum: int) -> KeyboardInterrupt:
    """The exception that stands for signal ``signum`` (SIGINT or SIGTERM)."""
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def forget_unhandled_interruption() -> None:
    """Tell Python that the last KeyboardInterrupt was handled, so that it exits with the status given.

    A KeyboardInterrupt raised while an extension module runs Python code
    through the C API (the signal arriving while scipy imports a compiled
    module) sets the interpreter's "unhandled KeyboardInterrupt" flag even
    when robtest catches it later; at exit Python then kills itself with
    SIGINT (status -2), not robtest's 130. Running any code through the same
    API (``PyRun_SimpleString``) clears the flag: CPython resets it before
    every such run. Found by the random-interruption test.
    """
    import ctypes

    ctypes.pythonapi.PyRun_SimpleString(b"pass")


def _handler(signum: int, frame) -> None:
    if _deferrals and _deferrals[-1].signum is None:
        deferral = _deferrals[-1]
        deferral.signum = signum
        deferral.stop()
        return
    raise interruption_for(signum)


@contextmanager
def signals_handled() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise (see the module's contract).

    Outside the main thread (where Python cannot set handlers) nothing is
    changed. The previous handlers are restored when the block ends.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {signum: signal.signal(signum, _handler) for signum in _HANDLED}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


@contextmanager
def on_interruption(action: Callable[[KeyboardInterrupt], None]) -> Iterator[None]:
    """Run ``action(exc)`` when an interruption passes through the block, then re-raise it.

    A second interruption during ``action`` ends it and propagates instead.

    Examples
    --------
    >>> saved = []
    >>> try:
    ...     with on_interruption(lambda exc: saved.append(type(exc).__name__)):
    ...         raise KeyboardInterrupt
    ... except KeyboardInterrupt:
    ...     pass
    >>> saved
    ['KeyboardInterrupt']
    """
    try:
        yield
    except KeyboardInterrupt as exc:
        action(exc)
        raise


@contextmanager
def deferred_interruption(stop: Callable[[], None]) -> Iterator[None]:
    """Let the block finish: the first signal calls ``stop()`` and is raised when the block ends.

    ``stop`` runs inside the signal handler: it must be quick (set a flag,
    ask a solver to stop). A second signal, or one while ``stop`` runs,
    raises at once. An exception of the block itself wins over the
    deferred interruption.
    """
    deferral = _Deferral(stop)
    _deferrals.append(deferral)
    try:
        yield
    finally:
        _deferrals.remove(deferral)
    if deferral.signum is not None:
        raise interruption_for(deferral.signum)


@contextmanager
def stop_on_interruption() -> Iterator[threading.Event]:
    """A block that keeps its work: the first SIGINT or SIGTERM sets the event it yields.

    Give the event to the work (``plan_scene(..., stop=event)``: a search
    returns its best so far), write what the work returned with
    :func:`robtest.io.write_outputs` (all or nothing), and the interruption is
    raised when the block ends: the command exits 130 or 143 with its
    results on disk. A second signal raises at once; the writer then leaves
    either every file or none.

    Examples
    --------
    >>> import os, signal
    >>> try:
    ...     with signals_handled(), stop_on_interruption() as stop:
    ...         os.kill(os.getpid(), signal.SIGTERM)
    ...         work = "stopped early" if stop.wait(5) else "ran to its end"
    ...         saved = f"saved: {work}"
    ... except KeyboardInterrupt as exc:
    ...     ended = type(exc).__name__
    >>> saved, ended
    ('saved: stopped early', 'Terminated')
    """
    stop = threading.Event()
    with deferred_interruption(stop.set):
        yield stop


def pending() -> int | None:
    """The signal a :func:`deferred_interruption` block has received and will raise, or None."""
    for deferral in reversed(_deferrals):
        if deferral.signum is not None:
            return deferral.signum
    return None


@contextmanager
def interruptions_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM while the block runs; deliver them when it ends.

    For a few quick steps that must all happen or none (renaming a command's
    files into place): a signal received meanwhile, even a second one, waits
    for the block, then goes to the handlers that were in place before (a
    :func:`deferred_interruption`'s ``stop``, robtest's exceptions, or
    Python's own), in the order received. Outside the main thread (where
    Python runs no signal handler) nothing is held.

    Examples
    --------
    >>> import os, signal
    >>> steps = []
    >>> try:
    ...     with signals_handled(), interruptions_held():
    ...         os.kill(os.getpid(), signal.SIGINT)
    ...         steps.append("done")
    ... except KeyboardInterrupt:
    ...     steps.append("interrupted")
    >>> steps
    ['done', 'interrupted']
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame) -> None:
        received.append(signum)

    previous = {signum: signal.signal(signum, hold) for signum in _HANDLED}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            # None: a handler set outside Python, which cannot be put back; the default stands in
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        for signum in received:
            signal.raise_signal(signum)

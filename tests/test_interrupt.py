"""Interruptions as exceptions, and what a block of code does about them (real signals)."""

from __future__ import annotations

import os
import signal
import time

import pytest

from robtest.errors import Terminated
from robtest.interrupt import (
    EXIT_STATUS,
    deferred_interruption,
    on_interruption,
    pending,
    signals_handled,
)


def wait_until(condition, timeout_s: float = 10.0) -> None:
    """Sleep (a signal's handler runs when a sleep is cut short) until ``condition()``."""
    end = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < end, "the signal was not handled"
        time.sleep(0.001)


def never() -> bool:
    return False


def test_exit_statuses_are_128_plus_the_signal():
    assert EXIT_STATUS == {signal.SIGINT: 130, signal.SIGTERM: 143}


@pytest.mark.parametrize("signum, raised", [(signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, Terminated)])
def test_a_signal_raises_its_exception_and_the_handlers_come_back(signum, raised):
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    with pytest.raises(raised) as info:
        with signals_handled():
            os.kill(os.getpid(), signum)
            wait_until(never)
    assert type(info.value) is raised
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before


def test_an_action_runs_while_the_interruption_passes_then_it_goes_on():
    seen = []
    with pytest.raises(Terminated):
        with signals_handled(), on_interruption(lambda exc: seen.append(type(exc))):
            os.kill(os.getpid(), signal.SIGTERM)
            wait_until(never)
    assert seen == [Terminated]


def test_a_deferred_interruption_stops_the_work_lets_it_finish_then_is_raised():
    stopped, finished = [], []
    with pytest.raises(KeyboardInterrupt):
        with signals_handled(), deferred_interruption(lambda: stopped.append(True)):
            os.kill(os.getpid(), signal.SIGINT)
            wait_until(lambda: stopped)
            assert pending() == signal.SIGINT  # the block can mark what it writes as interrupted
            finished.append(True)
    assert finished == [True] and pending() is None


def test_a_second_signal_raises_at_once():
    finished = []
    with pytest.raises(Terminated):
        with signals_handled(), deferred_interruption(lambda: None):
            os.kill(os.getpid(), signal.SIGINT)
            wait_until(lambda: pending() is not None)
            os.kill(os.getpid(), signal.SIGTERM)
            wait_until(never)
            finished.append(True)
    assert finished == []


def test_the_blocks_own_error_wins_over_a_deferred_interruption():
    with pytest.raises(ValueError):
        with signals_handled(), deferred_interruption(lambda: None):
            os.kill(os.getpid(), signal.SIGINT)
            wait_until(lambda: pending() is not None)
            raise ValueError("the block failed")


def test_an_interruption_handled_is_forgotten_by_the_interpreter():
    """A KeyboardInterrupt raised in code an extension runs sets CPython's "unhandled" flag; at exit
    Python would then kill itself by SIGINT (status -2) although robtest handled it and said 130."""
    import ctypes
    import io
    import sys

    from robtest.interrupt import forget_unhandled_interruption

    try:
        flag = ctypes.c_int.in_dll(ctypes.pythonapi, "_Py_UnhandledKeyboardInterrupt")
    except ValueError:
        pytest.skip("this Python keeps the flag elsewhere")
    saved, sys.stderr = sys.stderr, io.StringIO()  # PyRun_SimpleString prints the traceback
    try:
        ctypes.pythonapi.PyRun_SimpleString(b"raise KeyboardInterrupt")
    finally:
        sys.stderr = saved
    assert flag.value == 1
    forget_unhandled_interruption()
    assert flag.value == 0

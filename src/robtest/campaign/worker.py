"""Set-up of the embedded cluster's worker processes (a dask preload module).

Contract: a worker process of the embedded cluster ignores SIGINT. Ctrl-C in a
terminal reaches every process of the foreground group, workers included; the
campaign's own process handles it (cancels, records, closes the cluster), and a
worker that stopped on its own would only print a traceback and die early.
"""

from __future__ import annotations

import signal
import threading


def dask_setup(worker) -> None:
    """Called by dask in each worker process as it starts."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)

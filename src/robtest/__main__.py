import signal
import sys

from .cli import main

# The guard matters: dask's worker processes start by importing the main module.
if __name__ == "__main__":
    # Outside main() a signal changes nothing: before it nothing has begun, and after it the
    # work is done, written and said. Ignored there, it cannot end the process by its default
    # action in the instant between main's own handlers and the exit (a status of -2, not 130).
    # main() puts its handlers in place for its whole run, and its children get the defaults.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    sys.exit(main())

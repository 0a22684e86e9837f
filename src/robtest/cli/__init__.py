"""Command line: argument parsing, one library call, and one exit-status contract.

Contract: every command is a module ``robtest.cli.<name>`` with
``DESCRIPTION``, ``add_arguments(parser)`` and ``run(args) -> int``, listed
in :data:`COMMANDS`. Only the command being run is imported, so that
``robtest --help`` and ``robtest NAME --help`` load no solver and no numpy.
:func:`main` is the only way out, with the status of :data:`EXIT_STATUSES`:

- 0: done (``check``: every move passes);
- 1: a verdict of failure (``check``) or a proved infeasibility (``plan``);
- 2: bad input or a refused request (:class:`~robtest.errors.RobtestError`,
  and argparse's own errors): its message, no traceback;
- 3: an internal error (:class:`~robtest.errors.InternalError`, or any
  other exception that escapes a command: MemoryError, RecursionError, an
  OSError robtest did not turn into a message, ...): a message asking for a
  report; the traceback only with ``--debug``;
- 130 / 143: interrupted by SIGINT (Ctrl-C) / SIGTERM: one line
  (:mod:`robtest.interrupt` says how a command keeps its work).

A reader that closes the pipe early (``robtest graph ... | head``) ends the
command quietly with status 0.
"""

from __future__ import annotations

import argparse
import errno
import sys
import traceback
from dataclasses import dataclass
from importlib import import_module

from .. import __version__
from ..errors import InternalError, RobtestError, Terminated
from ..interrupt import EXIT_STATUS, forget_unhandled_interruption, signals_handled
from ..limits import MEMORY_FRACTION, memory_budget
from .args import memory_size

__all__ = ["Command", "COMMANDS", "EXIT_STATUSES", "build_parser", "main"]


@dataclass(frozen=True)
class Command:
    """One command: its line in ``robtest --help`` and what its memory grows with."""

    help: str
    memory: str


#: Command name -> Command, in the order ``--help`` lists them; the code is ``robtest.cli.<name>``.
COMMANDS: dict[str, Command] = {
    "demo": Command("run the bundled example cell end to end",
                    "the demo's cell is small: free some memory"),
    "graph": Command("build the reachability graph of a scene",
                     "the graph holds n x n moves for n points: try fewer points"),
    "plan": Command("find the trajectory of maximum cost",
                    "the graph and the search grow with n x n for n points: try fewer points"),
    "suite": Command("choose several diverse trajectories that together cover the cell",
                     "the graph and every trajectory's search grow with n x n for n points: "
                     "try fewer points or trajectories"),
    "simulate": Command("write the execution log a plan would give, with faults if asked",
                        "the log has one sample per period of the whole motion: try a longer "
                        "--period-ms, or a fault that slows the motion less"),
    "check": Command("judge an execution log against a plan (exit 0 pass, 1 fail)",
                     "the log is held whole: try a shorter log"),
    "report": Command("write the HTML report of a run (plan, cell, graph, verdict)",
                      "the report holds the graph's moves and the log: try fewer points or a shorter log"),
    "random": Command("write a random scene",
                      "the scene grows with --points: try fewer points"),
    "campaign": Command("run many scenes, arms and runs as dask tasks, resuming",
                        "the campaign's scenes are held by the client: try fewer or smaller scenes"),
    "bench": Command("run a benchmark",
                     "the benchmark's instances grow with their sizes: try smaller sizes"),
}

#: Exit status -> what it means (``robtest --help`` and docs/cli.md show this table).
EXIT_STATUSES: dict[int, str] = {
    0: "success (check: every move passes)",
    1: "a verdict of failure (check: a move fails) or a proved infeasibility (plan)",
    2: "bad input or a refused request (a named limit, a file that would be overwritten)",
    3: "internal error: a bug of robtest, please report it (--debug shows the traceback)",
    EXIT_STATUS[2]: "interrupted (Ctrl-C)",
    EXIT_STATUS[15]: "terminated (SIGTERM)",
}

_DESCRIPTION = """\
Stress tests for robot arms: build the reachability graph of a scene, find the
trajectory of maximum cost, write it as a robot program, and check what the
robot really did."""

MAX_MEMORY_HELP = (
    "the most memory a command may plan to use, e.g. 4G, 512M or 80%% (of this machine); "
    f"default {MEMORY_FRACTION * 100:.0f}%% of this machine's memory. What would need more is "
    "refused before it starts (status 2)"
)

#: At most this much of an unexpected exception's text is shown.
_MAX_MESSAGE = 500


def _epilog() -> str:
    rows = "\n".join(f"  {status:<4} {meaning}" for status, meaning in EXIT_STATUSES.items())
    return f"exit status:\n{rows}\n\n`robtest COMMAND --help` describes each command."


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``robtest``; only ``command`` (when named) gets its own options.

    The other commands are listed with their help line, so that ``--help``
    and the error for an unknown command read as usual.
    """
    parser = argparse.ArgumentParser(
        prog="robtest",
        description=_DESCRIPTION,
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"robtest {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an error (for a bug report)")
    parser.add_argument("--max-memory", type=memory_size, metavar="SIZE", help=MAX_MEMORY_HELP)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, entry in COMMANDS.items():
        if name != command:
            sub.add_parser(name, help=entry.help)
            continue
        module = import_module(f"{__name__}.{name}")
        p = sub.add_parser(name, help=entry.help, description=module.DESCRIPTION)
        module.add_arguments(p)
        # also after the command; SUPPRESS keeps a value given before it
        p.add_argument("--max-memory", type=memory_size, metavar="SIZE", default=argparse.SUPPRESS,
                       help=MAX_MEMORY_HELP)
        p.set_defaults(func=module.run)
    return parser


def _command_in(argv: list[str]) -> str | None:
    """The command ``argv`` names: its first word that is neither an option nor an option's value."""
    words = iter(argv)
    for word in words:
        if word in _OPTIONS_WITH_VALUE:
            next(words, None)
        elif not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


#: robtest's own options (before the command) that take their value as the next word.
_OPTIONS_WITH_VALUE = ("--max-memory",)


def main(argv: list[str] | None = None) -> int:
    """Run one command; return its exit status (see the module's contract)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command_in(argv)
    debug = "--debug" in argv[: argv.index(command)] if command else "--debug" in argv
    prefix = f"robtest {command}" if command else "robtest"
    try:
        with signals_handled():
            parser = build_parser(command)
            args = parser.parse_args(argv)
            if not getattr(args, "func", None):
                parser.print_help()
                return 2
            with memory_budget(getattr(args, "max_memory", None)):
                status = int(args.func(args) or 0)
            sys.stdout.flush()  # a closed pipe shows here, where it is handled
            return status
    except BrokenPipeError:
        # The reader (`| head`) left: nothing more to say, and no traceback.
        sys.stdout = None
        return 0
    except Terminated:
        print(f"{prefix}: terminated", file=sys.stderr)
        forget_unhandled_interruption()  # handled: the exit status is ours
        return EXIT_STATUS[15]
    except KeyboardInterrupt:
        print(f"{prefix}: interrupted", file=sys.stderr)
        forget_unhandled_interruption()
        return EXIT_STATUS[2]
    except Exception as exc:  # the one place every escaping error is turned into a status
        signal_exc = _interruption_under(exc)
        if signal_exc is not None:
            terminated = isinstance(signal_exc, Terminated)
            print(f"{prefix}: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
            forget_unhandled_interruption()
            return EXIT_STATUS[15 if terminated else 2]
        if debug:
            traceback.print_exc()
        status, message = _explained(exc, command)
        print(f"{prefix}: {message}", file=sys.stderr)
        return status


def _interruption_under(exc: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM an error wraps, if any.

    A signal that arrives while a compiled extension initialises comes back
    as that extension's ImportError ("initialization failed", the signal's
    exception as its cause): it is still the user's interruption.
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _explained(exc: Exception, command: str | None) -> tuple[int, str]:
    """The exit status and the message for ``exc``."""
    if isinstance(exc, RobtestError) and not isinstance(exc, InternalError):
        return exc.exit_status, str(exc)
    if isinstance(exc, MemoryError):
        what = _shortened(str(exc)) or "no detail"
        hint = COMMANDS[command].memory if command else "try a smaller input"
        return 3, (f"out of memory ({what}): this machine's memory ran out. What to change: {hint}. "
                   + _REPORT.format(version=__version__, what="have refused this input first"))
    if isinstance(exc, RecursionError):
        return 3, ("internal error: the input is nested deeper than robtest can follow "
                   "(Python's recursion limit). "
                   + _REPORT.format(version=__version__, what="have refused it with a message"))
    if isinstance(exc, InternalError):
        return exc.exit_status, f"internal error: {exc}. " + _REPORT.format(
            version=__version__, what="never do this")
    if isinstance(exc, OSError):
        code = errno.errorcode.get(exc.errno, "") if exc.errno is not None else ""
        where = f"{exc.filename}: " if exc.filename is not None else ""
        what = exc.strerror or _shortened(str(exc)) or type(exc).__name__
        return 3, (f"internal error: a system call failed: {where}{what}"
                   + (f" ({code})" if code else "") + ". "
                   + _REPORT.format(version=__version__, what="have said so in its own words"))
    text = _shortened(str(exc))
    return 3, (f"internal error: {type(exc).__name__}" + (f": {text}" if text else "") + ". "
               + _REPORT.format(version=__version__, what="never do this"))


_REPORT = ("robtest {version} should {what}: please report it with the command line and "
           "its input files (`robtest --debug ...` shows the traceback)")


def _shortened(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= _MAX_MESSAGE else text[: _MAX_MESSAGE - 3] + "..."


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The command line as a whole: help, version, the parser of one command, closed pipes."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from robtest import __version__
from robtest.cli import COMMANDS, EXIT_STATUSES, build_parser, main

EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "robtest" / "examples"


def test_help_lists_every_command_and_the_exit_statuses(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for name, command in COMMANDS.items():
        first_words = " ".join(command.help.split()[:3])
        assert re.search(rf"^    {name} +{re.escape(first_words)}", out, re.MULTILINE), name
    assert "exit status:" in out
    for status, meaning in EXIT_STATUSES.items():
        assert f"  {status:<4} {meaning}" in out
    assert sorted(EXIT_STATUSES) == [0, 1, 2, 3, 130, 143]


def test_every_command_module_has_what_the_registry_needs():
    for name in COMMANDS:
        parser = build_parser(name)
        sub = next(a for a in parser._actions if a.dest == "command")
        command = sub.choices[name]
        assert command.description and command.get_default("func") is not None, name


def test_version(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert __version__ in capsys.readouterr().out


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_bad_option_value_exits_2_without_traceback(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["plan", str(EXAMPLES / "fig3.yaml"), "--time-limit", "-1"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--time-limit: must be > 0, got -1" in err and "Traceback" not in err


def test_a_reader_that_leaves_early_gets_no_traceback():
    proc = subprocess.Popen(
        [sys.executable, "-m", "robtest", "graph", str(EXAMPLES / "cell.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0
    assert "Traceback" not in err


@pytest.mark.parametrize("signal_exc, status, word", [("KeyboardInterrupt", 130, "interrupted"),
                                                      ("Terminated", 143, "terminated")])
def test_a_signal_during_an_extensions_import_is_an_interruption(monkeypatch, capsys, signal_exc, status, word):
    """A signal while a compiled module initialises comes back as its ImportError (pybind11's
    "initialization failed", the signal's exception as its cause): status 130/143, not 3."""
    import robtest.cli.graph as graph_command
    from robtest import errors

    def interrupted_import(args):
        try:
            raise getattr(errors, signal_exc, KeyboardInterrupt)()
        except KeyboardInterrupt as exc:
            raise ImportError("initialization failed") from exc

    monkeypatch.setattr(graph_command, "run", interrupted_import)
    assert main(["graph", "any.yaml"]) == status
    err = capsys.readouterr().err
    assert err == f"robtest graph: {word}\n"


def test_an_import_error_of_its_own_is_still_an_internal_error(monkeypatch, capsys):
    import robtest.cli.graph as graph_command

    def broken(args):
        raise ImportError("initialization failed")

    monkeypatch.setattr(graph_command, "run", broken)
    assert main(["graph", "any.yaml"]) == 3
    assert "internal error" in capsys.readouterr().err

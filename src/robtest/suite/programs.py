"""Everything ``robtest suite -o DIR`` writes: the suite file, one result file and program per
trajectory, and a RAPID module that runs the trajectories in order.

Contract: :func:`suite_outputs` returns the files by name, in the order
they are listed: ``suite.json`` (the suite file), ``trajectory-<k>.json``
(trajectory k's result file, what ``robtest check`` and ``robtest
simulate`` take alone), ``graph.json``, and for each target and trajectory
the program the target's emitter writes (:func:`robtest.emit.get_emitter`,
module ``<program.module>_<k>``).

RAPID, where one program can call another: the trajectory modules are
written *callable* (:func:`callable_rapid`): the emitter's module with its
``PROC main()`` renamed ``robtest_suite_<k>``, its module-level data made
``LOCAL`` (so that the K modules, which name the same points, load together
in one task) and its closing ``Stop;``/``EXIT;`` left out (the run goes on
to the next trajectory); and ``<program.module>_suite.mod``
(:func:`rapid_runner`) holds the only ``main``: it calls them in order,
or only trajectory k when its ``PERS num robtest_only`` is set to k (one log
per trajectory, for ``robtest check``), then stops. Other languages get one
stand-alone program per trajectory.
"""

from __future__ import annotations

import re

from .. import __version__
from ..emit import DEFAULT_TARGETS, SUFFIXES, get_emitter, program_file_names
from ..emit.options import GRAPH_NAME
from ..errors import EmitError
from ..graph.model import Graph
from ..io import json_text
from .result import Suite

__all__ = ["suite_outputs", "suite_output_names", "callable_rapid", "rapid_runner", "SUITE_NAME",
           "trajectory_file", "runner_module", "suite_routine"]

#: The suite file's name in the output folder.
SUITE_NAME = "suite.json"

#: RAPID's longest identifier.
_MAX_IDENTIFIER = 32

_INDENT = "    "

#: Module-level data declarations that RAPID would share with every module of the task.
_GLOBAL_DATA = re.compile(r"^(\s*)(CONST|PERS|VAR)\s")


def trajectory_file(index: int) -> str:
    """The result file of trajectory ``index`` (1-based) in the output folder."""
    return f"trajectory-{index}.json"


def runner_module(module: str) -> str:
    """The RAPID runner's module name for a program ``module`` (cut to 32 characters).

    Examples
    --------
    >>> runner_module("robtest_trajectory")
    'robtest_trajectory_suite'
    """
    return module[: _MAX_IDENTIFIER - len("_suite")] + "_suite"


def suite_routine(index: int) -> str:
    """The routine that runs trajectory ``index`` in a callable RAPID module."""
    return f"robtest_suite_{index}"


def callable_rapid(text: str, routine: str) -> str:
    """The emitter's RAPID module ``text`` made callable from another module (see the module).

    Raises
    ------
    EmitError
        The text has not exactly one ``PROC main()``, or already uses ``routine``.

    Examples
    --------
    >>> text = "MODULE m\\n    CONST robtarget p := [[0,0,0]];\\n    PROC main()\\n        MoveL p, v100, fine, tool0;\\n        Stop;\\n        EXIT;\\n    ENDPROC\\nENDMODULE\\n"
    >>> print(callable_rapid(text, "run_1"), end="")
    MODULE m
        LOCAL CONST robtarget p := [[0,0,0]];
        PROC run_1()
            MoveL p, v100, fine, tool0;
        ENDPROC
    ENDMODULE
    """
    if re.search(rf"\b{re.escape(routine)}\b", text, re.IGNORECASE):
        raise EmitError(f"RAPID suite: the module already names {routine!r}; cannot make it callable")
    lines = text.split("\n")
    mains = [k for k, line in enumerate(lines) if line.strip() == "PROC main()"]
    if len(mains) != 1:
        raise EmitError(f"RAPID suite: expected one PROC main() in the emitted module, found {len(mains)}")
    first = mains[0]
    end = next((k for k in range(first, len(lines)) if lines[k].strip() == "ENDPROC"), None)
    if end is None:
        raise EmitError("RAPID suite: the emitted module's PROC main() has no ENDPROC")
    head = [_GLOBAL_DATA.sub(r"\1LOCAL \2 ", line) for line in lines[:first]]
    body = lines[first + 1:end]
    drop = {k for k, line in enumerate(body) if line.strip() in ("Stop;", "EXIT;")}
    for k in sorted(drop):  # the comments that introduce the end go with it
        j = k - 1
        while j >= 0 and j not in drop and body[j].strip().startswith("!"):
            drop.add(j)
            j -= 1
    body = [line for k, line in enumerate(body) if k not in drop]
    indent = lines[first][: len(lines[first]) - len(lines[first].lstrip())]
    return "\n".join(head + [f"{indent}PROC {routine}()"] + body + lines[end:])


def rapid_runner(module: str, scene: str, count: int) -> str:
    """The RAPID module whose ``main`` runs the ``count`` callable trajectories in order.

    Examples
    --------
    >>> text = rapid_runner("robtest_trajectory", "cell", 2)
    >>> [line.strip() for line in text.splitlines() if "robtest_suite_" in line and "!" not in line]
    ['robtest_suite_1;', 'robtest_suite_2;']
    """
    name = runner_module(module)
    body = _INDENT * 2
    lines = [
        f"MODULE {name}",
        _INDENT + f"! Generated by robtest {__version__} from scene {_quoted(scene)}",
        _INDENT + f"! the suite's {count} trajectories, in order; robtest_only = k runs trajectory k alone",
        "",
        _INDENT + "LOCAL PERS num robtest_only := 0;",
        "",
        _INDENT + "PROC main()",
    ]
    for k in range(1, count + 1):
        lines += [
            body + f"IF robtest_only = 0 OR robtest_only = {k} THEN",
            body + _INDENT + f'TPWrite "robtest suite: trajectory {k} of {count}";',
            body + _INDENT + f"{suite_routine(k)};",
            body + "ENDIF",
        ]
    lines += [body + "Stop;", body + "EXIT;", _INDENT + "ENDPROC", "ENDMODULE"]
    return "\n".join(lines) + "\n"


def _quoted(text: str) -> str:
    """A scene name as a one-line comment may hold it (ASCII, JSON-quoted)."""
    import json

    return json.dumps(text, ensure_ascii=True)


def _program_files(target: str, module: str, program) -> dict[str, str]:
    """File name -> text of one emitted program (one text, or one per file of the target)."""
    texts = (program,) if isinstance(program, str) else tuple(program)
    return dict(zip(program_file_names(module, [target]), texts, strict=True))


def suite_outputs(suite: Suite, graph: Graph, module: str, targets=DEFAULT_TARGETS,
                  deterministic: bool = False) -> dict:
    """The files of one suite, by file name (see the module's contract); ``module`` is the
    scene's ``program.module`` (the runner is ``<module>_suite``).

    Raises
    ------
    EmitError
        An unknown target, or a program setting a target cannot write.
    """
    emitters = [(target, get_emitter(target)) for target in targets]
    files: dict[str, str | bytes] = {SUITE_NAME: json_text(suite.to_dict(deterministic=deterministic))}
    for k, plan in enumerate(suite.trajectories, start=1):
        files[trajectory_file(k)] = json_text(plan.to_dict(deterministic=deterministic))
    files[GRAPH_NAME] = json_text(graph.to_dict())
    for target, emit in emitters:
        for k, plan in enumerate(suite.trajectories, start=1):
            program = emit(plan)
            if target == "rapid":
                program = callable_rapid(program, suite_routine(k))
            files.update(_program_files(target, plan.program.module, program))
        if target == "rapid" and suite.trajectories:
            files[f"{runner_module(module)}{SUFFIXES['rapid']}"] = rapid_runner(
                module, suite.scene, len(suite.trajectories))
    return files


def suite_output_names(module: str, count: int | None, targets=DEFAULT_TARGETS) -> list[str]:
    """The file names :func:`suite_outputs` writes for ``count`` trajectories (None: not known
    before the search, only the fixed names)."""
    from .run import trajectory_module

    names = [SUITE_NAME, GRAPH_NAME]
    for k in range(1, (count or 0) + 1):
        names.append(trajectory_file(k))
        names += program_file_names(trajectory_module(module, k), targets)
    if count and "rapid" in targets:
        names.append(f"{runner_module(module)}{SUFFIXES['rapid']}")
    return names

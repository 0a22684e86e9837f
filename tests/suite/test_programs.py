"""One program per trajectory and the RAPID module running them in order: names, callable
modules that load together in one task, the runner's calls, and the moves of each program the
same as the stand-alone emitter's."""

from __future__ import annotations

import json
import re
from importlib.resources import files

import pytest

from robtest.emit import get_emitter
from robtest.emit.options import GRAPH_NAME
from robtest.errors import EmitError
from robtest.plan import plan_from_dict
from robtest.scene.load import load_scene
from robtest.scene.model import SuiteSpec
from robtest.scene.rapid import robtargets_from_text
from robtest.suite import suite_scene
from robtest.suite.programs import (SUITE_NAME, callable_rapid, rapid_runner, runner_module,
                                    suite_output_names, suite_outputs)

MODULE = "trajectories_test"


@pytest.fixture(scope="module")
def outputs():
    scene = load_scene(files("robtest") / "examples" / "fig3.yaml")
    suite, graph = suite_scene(scene, SuiteSpec(trajectories=3, time_limit_s=5), deterministic=True)
    return suite, suite_outputs(suite, graph, MODULE, deterministic=True)


def _code(text: str) -> list[str]:
    """The statements of a RAPID module, comments and blank lines left out."""
    return [line.split("!")[0].strip() for line in text.splitlines() if line.split("!")[0].strip()]


def _moves(text: str) -> list[str]:
    """The targets of the module's motion statements (the way to the start, then each move)."""
    return re.findall(r"^\s*Move[LJ] (\w+),", text, flags=re.MULTILINE)


def test_the_files_are_the_names_announced(outputs):
    suite, out = outputs
    assert list(out) == [SUITE_NAME, "trajectory-1.json", "trajectory-2.json", "trajectory-3.json", GRAPH_NAME,
                         *(f"{MODULE}_{k}.mod" for k in (1, 2, 3)), f"{MODULE}_suite.mod",
                         *(f"{MODULE}_{k}.script" for k in (1, 2, 3))]
    assert set(out) == set(suite_output_names(MODULE, 3))
    assert set(suite_output_names(MODULE, None)) == {SUITE_NAME, GRAPH_NAME}
    for k, plan in enumerate(suite.trajectories, start=1):
        assert plan_from_dict(json.loads(out[f"trajectory-{k}.json"])).path == plan.path


def test_each_rapid_module_is_the_emitters_moves_made_callable(outputs):
    suite, out = outputs
    emit = get_emitter("rapid")
    for k, plan in enumerate(suite.trajectories, start=1):
        alone, text = emit(plan), out[f"{MODULE}_{k}.mod"]
        code = _code(text)
        assert code[0] == f"MODULE {MODULE}_{k}" and code[-1] == "ENDMODULE"
        assert "PROC main()" not in code and code.count(f"PROC robtest_suite_{k}()") == 1
        assert "Stop;" not in code and "EXIT;" not in code
        assert _moves(text) == _moves(alone) == list(plan.path)
        # module-level data is LOCAL: the modules name the same points and load together
        proc = code.index(f"PROC robtest_suite_{k}()")
        data = [line for line in code[1:proc] if re.match(r"(LOCAL\s+)?(CONST|PERS|VAR)\s", line)]
        assert data and all(line.startswith("LOCAL ") for line in data)
        assert [(t.name, t.at.tolist()) for t in robtargets_from_text(text)] == \
               [(t.name, t.at.tolist()) for t in robtargets_from_text(alone)]
        # the stand-alone trajectory's statements are kept, in order, but for its end
        kept = [line for line in _code(alone) if line not in ("Stop;", "EXIT;", "PROC main()")]
        assert [line.removeprefix("LOCAL ") for line in code if line != f"PROC robtest_suite_{k}()"] == \
               [line.removeprefix("LOCAL ") for line in kept]


def test_the_runner_calls_each_trajectory_once_in_order(outputs):
    suite, out = outputs
    runner = out[f"{MODULE}_suite.mod"]
    code = _code(runner)
    assert code[0] == f"MODULE {runner_module(MODULE)}" and code[-1] == "ENDMODULE"
    calls = [line[:-1] for line in code if re.fullmatch(r"robtest_suite_\d+;", line)]
    assert calls == [f"robtest_suite_{k}" for k in (1, 2, 3)]
    guards = [line for line in code if line.startswith("IF robtest_only")]
    assert guards == [f"IF robtest_only = 0 OR robtest_only = {k} THEN" for k in (1, 2, 3)]
    assert code[-4:-2] == ["Stop;", "EXIT;"]
    # across the whole task: one main, each routine defined once, each call defined
    modules = [text for name, text in out.items() if name.endswith(".mod")]
    procs = [line for text in modules for line in _code(text) if line.startswith("PROC ")]
    assert procs.count("PROC main()") == 1
    defined = [p[5:-2] for p in procs]
    assert len(defined) == len(set(defined)) and set(calls) <= set(defined)
    names = [_code(text)[0] for text in modules]
    assert len(names) == len(set(names))


def test_urscript_programs_are_the_emitters_own(outputs):
    suite, out = outputs
    emit = get_emitter("urscript")
    for k, plan in enumerate(suite.trajectories, start=1):
        assert out[f"{MODULE}_{k}.script"] == emit(plan)


def test_targets_and_determinism(outputs):
    suite, out = outputs
    scene = load_scene(files("robtest") / "examples" / "fig3.yaml")
    again, graph = suite_scene(scene, SuiteSpec(trajectories=3, time_limit_s=5), deterministic=True)
    assert suite_outputs(again, graph, MODULE, deterministic=True) == out
    only = suite_outputs(again, graph, MODULE, targets=("urscript",), deterministic=True)
    assert not any(name.endswith(".mod") for name in only)


def test_a_module_that_cannot_be_made_callable_is_refused():
    with pytest.raises(EmitError, match="expected one PROC main"):
        callable_rapid("MODULE m\nENDMODULE\n", "robtest_suite_1")
    with pytest.raises(EmitError, match="already names 'robtest_suite_1'"):
        callable_rapid("MODULE m\n    PROC robtest_suite_1()\n    ENDPROC\n    PROC main()\n    ENDPROC\nENDMODULE\n",
                       "robtest_suite_1")
    assert runner_module("m" * 40) == "m" * 26 + "_suite" and len(runner_module("m" * 40)) == 32
    assert "robtest_suite_12;" in rapid_runner("m", "a \"quoted\" scene", 12)

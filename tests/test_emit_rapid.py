"""RAPID emitter: golden modules, structure, identifiers, round trip through the reader.

The structural checker below is written independently of the emitter (its
own tokenizer and RAPID tables) so that it can catch what the emitter gets
wrong; the tests at the end prove that it flags each kind of broken module.

Golden files live in tests/golden/; regenerate them after an intended change
with ``ROBTEST_REGENERATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_emit_rapid.py
tests/test_emit_urscript.py`` and review the diff.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from robtest.emit.rapid import emit_rapid, is_rapid_identifier, rapid_point_names
from robtest.errors import EmitError
from robtest.plan import Plan, Waypoint
from robtest.scene.model import ProgramSpec, SearchSpec
from robtest.scene.rapid import robtargets_from_text

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("ROBTEST_REGENERATE_GOLDEN") == "1"

# -- fixed plans ------------------------------------------------------------------


def make_plan(points, program=None, scene="test", status="optimal", cost=None, bound=None):
    """A Plan over ``points`` = [(name, at, orientation|None), ...] in path order."""
    waypoints = tuple(Waypoint(n, tuple(float(v) for v in at), q) for n, at, q in points)
    if cost is None and len(waypoints) > 1:
        at = np.array([w.at for w in waypoints])
        cost = float(np.linalg.norm(np.diff(at, axis=0), axis=1).sum())
    return Plan(
        scene=scene,
        status=status,
        cost=cost,
        bound=cost if bound is None else bound,
        path=tuple(w.name for w in waypoints),
        waypoints=waypoints,
        program=program or ProgramSpec(),
        search=SearchSpec(),
    )


def fig3_plan() -> Plan:
    """Traj2 of the paper's Fig. 3: p10 -> p20 -> p60, v500, fine, tool0."""
    return make_plan(
        [("p10", (-300, -100, 300), None), ("p20", (-200, 438, 300), None), ("p60", (244, -69, 98), None)],
        ProgramSpec(module="trajectories_test", speed="v500", zone="fine", tool="tool0"),
        scene="fig3",
    )


def awkward_plan() -> Plan:
    """Names that need mapping, own orientations, a custom speed, a zone and a work object."""
    long_a = "station_" + "a" * 25  # 33 characters
    long_b = "station_" + "a" * 24 + "b"  # 33 characters, same first 32
    return make_plan(
        [
            ("pick 1", (512.25, -250.0, 250.5), (0.0, 0.0, 1.0, 0.0)),
            ("P10", (100.0, 200.0, 300.0), (0.707107, 0.0, 0.707107, 0.0)),
            ("p10", (-100.0, 200.0, 300.0), None),
            ("10", (0.0004, -0.0004, 1000.0), None),
            ("MODULE", (300.0, 300.0, 300.0), None),
            ("gripper", (350.0, 300.0, 300.0), None),
            (long_a, (400.0, 0.0, 600.0), None),
            (long_b, (410.0, 0.0, 600.0), None),
            ("pick_1", (600.0, 0.0, 100.0), None),
            ("pick 1", (512.25, -250.0, 250.5), (0.0, 0.0, 1.0, 0.0)),
        ],
        ProgramSpec(module="awkward_names", speed=123.4567, zone="z10", tool="gripper", wobj="table_wobj",
                    orientation=(0.5, 0.5, 0.5, 0.5)),
        scene='cell "B"\nsecond line',
        status="feasible",
        bound=99999.0,
    )


# -- an independent structural check of a RAPID module ----------------------------

RESERVED = set(
    "ALIAS AND BACKWARD CASE CONNECT CONST DEFAULT DIV DO ELSE ELSEIF ENDFOR ENDFUNC ENDIF "
    "ENDMODULE ENDPROC ENDRECORD ENDTEST ENDTRAP ENDWHILE ERROR EXIT FALSE FOR FROM FUNC GOTO IF "
    "INOUT LOCAL MOD MODULE NOSTEPIN NOT NOVIEW OR PERS PROC RAISE READONLY RECORD RETRY RETURN "
    "STEP SYSMODULE TASK TEST THEN TO TRAP TRUE TRYNEXT UNDO VAR VIEWONLY WHILE WITH XOR".split()
)
SPEEDS = {f"v{n}" for n in (5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800,
                            1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000)} | {"vmax"}
ZONES = {"fine", "z0", "z1", "z5", "z10", "z15", "z20", "z30", "z40", "z50", "z60", "z80", "z100",
         "z150", "z200"}
NUM = r"-?\d+(?:\.\d+)?"
ROBTARGET_VALUE = re.compile(
    rf"\[\[{NUM},{NUM},{NUM}\],\[{NUM},{NUM},{NUM},{NUM}\],\[0,0,0,0\],\[9E9,9E9,9E9,9E9,9E9,9E9\]\]\Z"
)


def structure_problems(text: str, tool: str, wobj: str | None = None) -> list[str]:
    """Everything wrong with a module's structure (empty when it is sound)."""
    problems = []
    lines = [ln.split("!")[0].strip() for ln in text.splitlines()]
    code = [ln for ln in lines if ln]
    if not code or not re.fullmatch(r"MODULE [A-Za-z]\w*", code[0]):
        problems.append("does not start with MODULE name")
    if not code or code[-1] != "ENDMODULE":
        problems.append("does not end with ENDMODULE")
    depth = []
    declared: dict[str, str] = {}  # lower name -> kind
    used: set[str] = set()
    moves = 0
    for ln in code:
        word = ln.split()[0]
        if word in ("MODULE", "PROC"):
            depth.append(word)
            continue
        if word in ("ENDMODULE", "ENDPROC"):
            opener = "MODULE" if word == "ENDMODULE" else "PROC"
            if not depth or depth.pop() != opener:
                problems.append(f"unbalanced {word}")
            continue
        if not ln.endswith(";"):
            problems.append(f"statement without ';': {ln}")
            continue
        decl = re.fullmatch(r"CONST (robtarget|speeddata) (\S+) := (.*);", ln)
        if decl:
            kind, name, value = decl.groups()
            if len(name) > 32 or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name) or name.upper() in RESERVED:
                problems.append(f"invalid identifier {name}")
            if name.lower() in declared:
                problems.append(f"duplicate identifier {name}")
            declared[name.lower()] = kind
            if kind == "robtarget" and not ROBTARGET_VALUE.match(value):
                problems.append(f"malformed robtarget {name}")
            if kind == "speeddata" and not re.fullmatch(rf"\[{NUM},500,5000,1000\]", value):
                problems.append(f"malformed speeddata {name}")
            if depth != ["MODULE"]:
                problems.append(f"declaration of {name} outside the module level")
            continue
        if ln == "ConfL\\Off;":
            continue
        move = re.fullmatch(r"MoveL (.*);", ln)
        if not move:
            problems.append(f"unexpected statement: {ln}")
            continue
        moves += 1
        if depth != ["MODULE", "PROC"]:
            problems.append("MoveL outside a PROC")
        args = [a.strip() for a in move.group(1).split(",")]
        if len(args) != 4:
            problems.append(f"MoveL with {len(args)} arguments: {ln}")
            continue
        target, speed, zone, tool_arg = args
        if declared.get(target.lower()) != "robtarget":
            problems.append(f"MoveL to undeclared robtarget {target}")
        used.add(target.lower())
        if speed not in SPEEDS and declared.get(speed.lower()) != "speeddata":
            problems.append(f"MoveL speed {speed} is not speeddata")
        if zone not in ZONES:
            problems.append(f"MoveL zone {zone} is not zonedata")
        expected_tool = tool + (f"\\WObj:={wobj}" if wobj else "")
        if tool_arg != expected_tool:
            problems.append(f"MoveL tool {tool_arg}, expected {expected_tool}")
    if depth:
        problems.append(f"unclosed {' '.join(depth)}")
    unused = [n for n, k in declared.items() if k == "robtarget" and n not in used]
    if unused:
        problems.append(f"declared but not used: {unused}")
    if moves == 0:
        problems.append("no MoveL")
    return problems


def move_targets(text: str) -> list[str]:
    return re.findall(r"^\s*MoveL (\w+),", text, flags=re.MULTILINE)


# -- golden files -----------------------------------------------------------------


@pytest.mark.parametrize("name, plan_factory", [("fig3_traj2.mod", fig3_plan), ("awkward_names.mod", awkward_plan)])
def test_rapid_matches_golden(name, plan_factory):
    text = emit_rapid(plan_factory())
    golden = GOLDEN / name
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


def test_fig3_module_is_the_papers_program():
    text = emit_rapid(fig3_plan())
    assert text.splitlines()[0] == "MODULE trajectories_test"
    assert move_targets(text) == ["p10", "p20", "p60"]
    assert "    CONST robtarget p20 := [[-200,438,300],[0,1,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];" in text
    assert "        MoveL p20, v500, fine, tool0;" in text
    assert text.index("ConfL\\Off;") < text.index("MoveL")


# -- structure ----------------------------------------------------------------------


@pytest.mark.parametrize("plan_factory", [fig3_plan, awkward_plan])
def test_emitted_modules_are_sound(plan_factory):
    plan = plan_factory()
    text = emit_rapid(plan)
    assert structure_problems(text, plan.program.tool, plan.program.wobj) == []
    names = rapid_point_names(plan)
    assert move_targets(text) == [names[n] for n in plan.path]


def test_each_distinct_point_is_declared_once_and_revisits_reuse_it():
    plan = awkward_plan()
    text = emit_rapid(plan)
    declared = re.findall(r"CONST robtarget (\w+)", text)
    assert len(declared) == len(set(plan.path)) == len(plan.path) - 1
    assert move_targets(text)[0] == move_targets(text)[-1]


def test_custom_speed_is_declared_and_used():
    text = emit_rapid(awkward_plan())
    assert "CONST speeddata robtest_speed := [123.457,500,5000,1000];" in text
    assert all(line.split(",")[1].strip() == "robtest_speed" for line in text.splitlines() if "MoveL" in line)
    assert "\\WObj:=table_wobj;" in text


def test_numbers_are_fixed_form_never_repr():
    text = emit_rapid(awkward_plan())
    values = re.findall(r"CONST robtarget \w+ := (.*);", text)
    numbers = [n for v in values for n in re.findall(r"[^\[\],]+", v)]
    assert len(numbers) == 17 * len(values)
    for n in numbers:
        assert n == "9E9" or re.fullmatch(r"-?(0|[1-9]\d*)(\.\d*[1-9])?", n), n
        assert n != "-0"
    assert "[[0,0,1000]," in text  # 0.0004 and -0.0004 round to 0, never "-0"
    assert "[[512.25,-250,250.5],[0,0,1,0]," in text
    assert "[0.5,0.5,0.5,0.5]" in text  # the program's orientation for points without their own


def test_header_names_scene_status_cost_without_date_and_on_comment_lines():
    plan = awkward_plan()
    text = emit_rapid(plan)
    header = [ln for ln in text.splitlines() if ln.strip().startswith("!")]
    assert any("robtest" in ln and '"cell \\"B\\"\\nsecond line"' in ln for ln in header)
    assert any("status feasible" in ln and f"cost {plan.cost:.3f}".rstrip("0") in ln for ln in header)
    assert not re.search(r"\d{4}-\d{2}-\d{2}", text)
    assert emit_rapid(awkward_plan()) == text


# -- identifiers ------------------------------------------------------------------


def test_mapping_is_deterministic_valid_unique_and_reported():
    plan = awkward_plan()
    names = rapid_point_names(plan)
    assert names["P10"] == "P10"  # valid names keep theirs ...
    assert names["pick_1"] == "pick_1"  # ... even when a mapped name would have taken it
    assert names["p10"] == "p10_2"  # equal to P10 (visited first) but for case: RAPID ignores case
    assert names["pick 1"] == "pick_1_2"
    assert names["10"] == "p10_3"
    assert names["MODULE"] == "MODULE_2"
    assert names["gripper"] == "gripper_2"  # the module's own tool
    long_a, long_b = "station_" + "a" * 25, "station_" + "a" * 24 + "b"
    assert names[long_a] == long_a[:32]
    assert len(names[long_b]) == 32 and names[long_b].endswith("_2")
    idents = list(names.values())
    assert all(is_rapid_identifier(i) for i in idents)
    assert len({i.lower() for i in idents}) == len(idents)
    text = emit_rapid(plan)
    for original, ident in names.items():
        if original != ident:
            assert re.search(rf'^\s*!\s+"{re.escape(original)}" -> {ident}$', text, flags=re.MULTILINE)
    assert rapid_point_names(awkward_plan()) == names


@pytest.mark.parametrize(
    "name, ok",
    [("p10", True), ("a" * 32, True), ("a" * 33, False), ("10p", False), ("_p", False), ("p-1", False),
     ("PROC", False), ("endmodule", False), ("Xor", False), ("ümlaut", False), ("", False)],
)
def test_identifier_rules(name, ok):
    assert is_rapid_identifier(name) is ok


@pytest.mark.parametrize("reserved", ["MODULE", "proc", "EndProc", "VAR", "xor", "TRUE"])
def test_reserved_words_are_mapped(reserved):
    plan = make_plan([(reserved, (1, 2, 3), None), ("b", (4, 5, 6), None)])
    ident = rapid_point_names(plan)[reserved]
    assert ident.upper() not in {"MODULE", "PROC", "ENDPROC", "VAR", "XOR", "TRUE"}
    assert structure_problems(emit_rapid(plan), "tool0") == []


def test_names_the_module_uses_are_not_given_to_points():
    program = ProgramSpec(module="cell", speed="v100", zone="z5", tool="tool0", wobj="wobj0")
    points = [(n, (k, 0, 0), None) for k, n in enumerate(["main", "CELL", "v100", "Z5", "wobj0", "robtest_speed"])]
    names = rapid_point_names(make_plan(points, program))
    assert all(ident != original for original, ident in names.items() if original != "robtest_speed")
    assert names["robtest_speed"] == "robtest_speed"  # only reserved when the speed is a number


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("module", "my module", "program.module"),
        ("module", "MODULE", "program.module"),
        ("tool", "tool-0", "program.tool"),
        ("wobj", "w" * 33, "program.wobj"),
        ("speed", "v123", "unknown speeddata"),
        ("speed", -5.0, "must be > 0"),
        ("zone", "z7", "unknown zonedata"),
    ],
)
def test_unwritable_settings_raise(field, value, message):
    plan = fig3_plan()
    program = ProgramSpec(**{**plan.program.__dict__, field: value})
    with pytest.raises(EmitError, match=message):
        emit_rapid(Plan(**{**plan.__dict__, "program": program}))


def test_empty_plan_raises():
    with pytest.raises(EmitError, match="no trajectory"):
        emit_rapid(make_plan([], status="infeasible"))


# -- round trip through the reader -------------------------------------------------


@pytest.mark.parametrize("plan_factory", [fig3_plan, awkward_plan])
def test_round_trip_points_and_order(plan_factory):
    plan = plan_factory()
    names = rapid_point_names(plan)
    targets = robtargets_from_text(emit_rapid(plan))
    first_visits = list(dict.fromkeys(plan.path))
    assert [t.name for t in targets] == [names[n] for n in first_visits]
    by_name = {w.name: w for w in plan.waypoints}
    for original, target in zip(first_visits, targets):
        w = by_name[original]
        np.testing.assert_allclose(target.at, w.at, atol=5e-4)
        expected_q = np.array(w.orientation or plan.program.orientation, float)
        np.testing.assert_allclose(target.orientation, expected_q / np.linalg.norm(expected_q), atol=2e-6)


def test_round_trip_random_plans():
    rng = np.random.default_rng(7)
    for _ in range(20):
        n = int(rng.integers(1, 12))
        at = rng.uniform(-2000, 2000, size=(n, 3))
        q = rng.normal(size=(n, 4))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        plan = make_plan([(f"pt{k}", at[k], tuple(q[k])) for k in range(n)])
        text = emit_rapid(plan)
        assert structure_problems(text, "tool0") == []
        targets = robtargets_from_text(text)
        np.testing.assert_allclose(np.array([t.at for t in targets]), at, atol=5e-4)
        np.testing.assert_allclose(np.array([t.orientation for t in targets]), q, atol=2e-6)


# -- the checker catches broken modules --------------------------------------------


def _good() -> str:
    return emit_rapid(fig3_plan())


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda t: t.replace("MoveL p20, v500, fine, tool0;", "MoveL p20, fine, v500, tool0;"), "not speeddata"),
        (lambda t: t.replace("MoveL p20, v500, fine, tool0;", "MoveL v500, p20, fine, tool0;"), "undeclared"),
        (lambda t: t.replace("MoveL p20, v500, fine, tool0;", "MoveL p20, v500, tool0, fine;"), "zone"),
        (lambda t: re.sub(r"\s*CONST robtarget p60 .*\n", "\n", t), "undeclared robtarget p60"),
        (lambda t: t.replace("CONST robtarget p60", "CONST robtarget P20"), "duplicate identifier"),
        (lambda t: t.replace("p60", "60p"), "invalid identifier"),
        (lambda t: t.replace("p60", "p" * 33), "invalid identifier"),
        (lambda t: t.replace("ENDPROC\n", ""), "unbalanced ENDMODULE"),
        (lambda t: t.replace("ENDMODULE\n", ""), "does not end with ENDMODULE"),
        (lambda t: t.replace("MoveL p60, v500, fine, tool0;", "MoveL p60, v500, fine, tool0"), "without ';'"),
        (lambda t: t.replace("[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]", "[0,0,0,0]]", 1), "malformed robtarget"),
    ],
)
def test_structure_check_catches(mutate, expected):
    broken = mutate(_good())
    assert broken != _good()
    assert any(expected in p for p in structure_problems(broken, "tool0")), structure_problems(broken, "tool0")


def test_programs_are_ascii_even_for_non_ascii_names():
    from robtest.emit.urscript import emit_urscript

    plan = make_plan([("Bördel-1", (1, 2, 3), None), ("点", (4, 5, 6), None)], scene="Zelle ü")
    for text in (emit_rapid(plan), emit_urscript(plan)):
        assert text.isascii()
    names = rapid_point_names(plan)
    assert names == {"Bördel-1": "B_rdel_1", "点": "p_"}
    assert '!   "B\\u00f6rdel-1" -> B_rdel_1' in emit_rapid(plan)

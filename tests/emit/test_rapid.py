"""RAPID emitter: golden modules, an independent grammar, structure, identifiers, round trip.

The structure checker (tests/program_readers.py) is written apart from the
emitter, with its own tables; the mutation tests show it rejects each kind of
broken module. rapidchecker (PyPI, a pyparsing grammar of RAPID by other
authors) parses every module as a second, independent grammar. Golden files
live in tests/golden/ (see its README to regenerate them).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from robtest.emit.rapid import PREDEFINED_NAMES, check_program, emit_rapid, is_rapid_identifier, rapid_point_names
from robtest.errors import EmitError
from robtest.scene.model import FrameSpec, MoveSetting, Payload, ProgramSpec
from robtest.scene.rapid import read_rapid_module, robtargets_from_text

from emit_plans import GOLDEN, REGENERATE, arm_rapid_plan, awkward_plan, fig3_plan, make_plan
from program_readers import (matrix_from_quaternion, rapid_jointtarget, rapid_moves, rapid_structure,
                             rotation_angle)


PLANS = {"fig3_traj2.mod": fig3_plan, "awkward_names.mod": awkward_plan, "arm_irb2400.mod": arm_rapid_plan}


def rapid_grammar_problems(text: str) -> list[str]:
    """rapidchecker's grammar (4-space indentation, upper-case keywords): its syntax errors."""
    from rapidchecker.config import CONFIG

    CONFIG.indentation_size = 4
    from rapidchecker.check import check_format

    return [str(e) for e in check_format(text)]


# -- golden files -----------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(PLANS))
def test_rapid_matches_golden(name):
    text = emit_rapid(PLANS[name]())
    golden = GOLDEN / name
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", sorted(PLANS))
def test_every_module_passes_an_independent_grammar_and_the_structure_check(name):
    text = emit_rapid(PLANS[name]())
    assert rapid_grammar_problems(text) == []
    assert rapid_structure(text) == []


def test_fig3_module_is_the_papers_program_reached_by_a_joint_move():
    text = emit_rapid(fig3_plan())
    assert text.splitlines()[0] == "MODULE trajectories_test"
    assert rapid_moves(text) == [("MoveJ", "p10", "v500", "fine"), ("MoveL", "p20", "v500", "fine"),
                                 ("MoveL", "p60", "v500", "fine")]
    assert "    LOCAL CONST robtarget p20 := [[-200,438,300],[0,1,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];" in text
    assert "no joints were planned" in text.split("\n        MoveJ p10")[0].splitlines()[-1]
    assert text.index("ConfL\\Off;") < text.index("MoveJ")
    assert text.rstrip().endswith("Stop;\n        EXIT;\n    ENDPROC\nENDMODULE")


def test_an_arm_plan_starts_by_its_joints_with_the_planned_confdata_checked():
    plan = arm_rapid_plan()
    text = emit_rapid(plan)
    moves = rapid_moves(text)
    assert moves[0] == ("MoveAbsJ", "robtest_start", "v500", "fine")
    np.testing.assert_allclose(rapid_jointtarget(text, "robtest_start"), plan.waypoints[0].joints, atol=1e-6)
    assert "ConfL\\On;" in text and "ConfJ\\On;" in text and "ConfL\\Off" not in text
    assert "p10" not in {t for _, t, _, _ in moves[1:]}  # the start is reached by its joints only
    targets = {t.name: t for t in robtargets_from_text(text)}
    for w in plan.waypoints[1:]:
        assert targets[w.name].config == w.config
    # per-move settings: p30 at 250 mm/s and z50; p40 from p30 at v200 with the default zone; last fine
    assert moves[1:] == [("MoveL", "p20", "v500", "z10"), ("MoveL", "p30", "robtest_speed", "z50"),
                         ("MoveL", "p40", "v200", "z10"), ("MoveL", "p50", "v500", "fine")]
    assert "LOCAL CONST speeddata robtest_speed := [250,500,5000,1000];" in text
    assert "LOCAL PERS tooldata tGripper := [TRUE,[[0,0,150],[1,0,0,0]],[2.5,[0,0,80],[1,0,0,0],0,0,0]];" in text


def test_acceleration_is_what_the_simulator_models():
    plan = fig3_plan()
    text = emit_rapid(dataclasses.replace(plan, program=dataclasses.replace(plan.program, acceleration_mm_s2=1234.5)))
    assert "AccSet 100, 100;" in text
    assert "PathAccLim TRUE\\AccMax:=1.2345, TRUE\\DecelMax:=1.2345;" in text


# -- round trip through the importer -------------------------------------------------


@pytest.mark.parametrize("name", sorted(PLANS))
def test_round_trip_through_the_importer(name):
    """What robtest writes, its RAPID importer reads back: the same poses in the base frame and configurations."""
    plan = PLANS[name]()
    text = emit_rapid(plan)
    module = read_rapid_module(text)
    assert module.skipped == ()
    names = rapid_point_names(plan)
    by_ident = {t.name: t for t in module.targets}
    start_by_joints = plan.waypoints[0].joints is not None
    for k, w in enumerate(plan.waypoints):
        if k == 0 and start_by_joints and w.name not in plan.path[1:]:
            assert names[w.name] not in by_ident
            continue
        target = by_ident[names[w.name]]
        assert np.max(np.abs(target.at - np.array(w.at))) < 0.01
        q = w.orientation or plan.program.orientation
        assert rotation_angle(matrix_from_quaternion(target.orientation), matrix_from_quaternion(q)) < 1e-6
        assert target.config == (w.config or (0, 0, 0, 0))


def test_the_tool_and_work_object_are_read_back():
    plan = awkward_plan()
    module = read_rapid_module(emit_rapid(plan))
    np.testing.assert_allclose(module.tools["gripper"].frame[:3, 3], [0, 0, 150])
    assert module.tools["gripper"].mass_kg == 0.001
    wobj = module.wobjs["table_wobj"]
    assert wobj.fixed
    np.testing.assert_allclose(wobj.frame[:3, 3], [100, -50, 20])
    frame = plan.program.wobj_frame
    assert rotation_angle(wobj.frame, matrix_from_quaternion(frame.orientation)) < 1e-7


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
    assert names[long_a] == long_a[:32]  # identifiers over 32 characters are cut ...
    assert len(names[long_b]) == 32 and names[long_b].endswith("_2")  # ... and kept apart
    idents = list(names.values())
    assert all(is_rapid_identifier(i) for i in idents)
    assert len({i.lower() for i in idents}) == len(idents)
    text = emit_rapid(plan)
    for original, ident in names.items():
        if original != ident:
            assert re.search(rf'^\s*!\s+"{re.escape(original)}" -> {ident}$', text, flags=re.MULTILINE)
    assert rapid_point_names(awkward_plan()) == names


@pytest.mark.parametrize("name", ["v200", "pi", "wobj0", "tool0", "MoveJ", "movel", "Offs", "z10", "fine",
                                  "robtarget", "main", "MAIN", "robtest_start", "Stop", "CRobT"])
def test_points_named_as_rapid_predefines_or_the_module_declares_are_mapped(name):
    plan = make_plan([(name, (1, 2, 3), None), ("b", (4, 5, 6), None)], ProgramSpec(module="cell"))
    ident = rapid_point_names(plan)[name]
    assert ident != name and ident.lower() != name.lower()
    text = emit_rapid(plan)
    assert rapid_structure(text) == [] and rapid_grammar_problems(text) == []


@pytest.mark.parametrize(
    "name, ok",
    [("p10", True), ("a" * 32, True), ("a" * 33, False), ("10p", False), ("_p", False), ("p-1", False),
     ("PROC", False), ("endmodule", False), ("Xor", False), ("ümlaut", False), ("", False)],
)
def test_identifier_rules(name, ok):
    assert is_rapid_identifier(name) is ok


@pytest.mark.parametrize(
    "settings, path, message",
    [
        ({"module": "main"}, ("program", "module"), "is also the routine main"),
        ({"module": "Main"}, ("program", "module"), "is also the routine main"),
        ({"module": "v200"}, ("program", "module"), "a name RAPID predefines"),
        ({"module": "my module"}, ("program", "module"), "not a RAPID identifier"),
        ({"module": "m" * 33}, ("program", "module"), "not a RAPID identifier"),
        ({"module": "MODULE"}, ("program", "module"), "not a RAPID identifier"),
        ({"module": "robtest_start"}, ("program", "module"), "the start's jointtarget"),
        ({"module": "robtest_speed_2"}, ("program", "module"), "the speeds the module declares"),
        ({"tool": "pi", "tool_frame": FrameSpec()}, ("program", "tool"), "a name RAPID predefines"),
        ({"tool": "gripper"}, ("program", "tool"), "the TCP of 'gripper' is unknown"),
        ({"wobj": "wobj0", "wobj_frame": FrameSpec((1.0, 0.0, 0.0))}, ("program", "wobj"), "cannot be moved"),
        ({"wobj": "MoveL"}, ("program", "wobj"), "a name RAPID predefines"),
        ({"module": "cell", "wobj": "Cell"}, ("program", "wobj"), "RAPID needs distinct names"),
        ({"payload": Payload(1.0)}, ("program", "payload"), "tool0's load cannot change"),
        ({"speed": "v123"}, ("program", "speed"), "unknown speeddata"),
        ({"speed": -5.0}, ("program", "speed"), "must be > 0"),
        ({"zone": "z7"}, ("program", "zone"), "unknown zonedata"),
        ({"moves": (MoveSetting("a", zone="z7"),)}, ("program", "moves", 0, "zone"), "unknown zonedata"),
        ({"acceleration_mm_s2": 50.0}, ("program", "acceleration"), "at least 0.1 m/s^2"),
    ],
)
def test_unwritable_settings_are_refused_where_they_are(settings, path, message):
    program = ProgramSpec(**settings)
    problems = check_program(program)
    assert any(p == path and message in m for p, m in problems), problems
    plan = fig3_plan()
    with pytest.raises(EmitError, match=re.escape(".".join(map(str, problems[0][0])))):
        emit_rapid(dataclasses.replace(plan, program=program))


def test_an_arm_of_another_vendor_is_refused():
    from robtest.arm.catalog import arm_by_name
    from robtest.arm.model import ArmSetup

    problems = check_program(ProgramSpec(), ArmSetup(arm_by_name("kuka_kr6_r900_2")))
    assert problems == [(("arm",), "target rapid writes ABB programs; kuka_kr6_r900_2 is made by KUKA")]


def test_predefined_names_cover_the_issues_examples():
    assert {"v200", "pi", "wobj0", "movej", "tool0", "offs"} <= PREDEFINED_NAMES


def test_empty_plan_raises():
    with pytest.raises(EmitError, match="no trajectory"):
        emit_rapid(make_plan([], status="infeasible"))


# -- numbers, header, text ---------------------------------------------------------


def test_numbers_are_fixed_form_never_repr():
    text = emit_rapid(awkward_plan())
    values = re.findall(r"LOCAL CONST robtarget \w+ := (.*);", text)
    numbers = [n for v in values for n in re.findall(r"[^\[\],]+", v)]
    assert len(numbers) == 17 * len(values)
    for n in numbers:
        assert n == "9E9" or re.fullmatch(r"-?(0|[1-9]\d*)(\.\d*[1-9])?", n), n
        assert n != "-0"


def test_header_names_scene_status_cost_without_date_and_on_comment_lines():
    plan = awkward_plan()
    text = emit_rapid(plan)
    header = [ln for ln in text.splitlines() if ln.strip().startswith("!")]
    assert any("robtest" in ln and '"cell \\"B\\"\\nsecond line"' in ln for ln in header)
    assert any("status feasible" in ln and "cost 3692.47" in ln for ln in header)
    assert not re.search(r"\d{4}-\d{2}-\d{2}", text)
    assert emit_rapid(awkward_plan()) == text


def test_programs_are_ascii_even_for_non_ascii_names():
    from robtest.emit.urscript import emit_urscript

    plan = make_plan([("Bördel-1", (1, 2, 3), None), ("点", (4, 5, 6), None)], scene="Zelle ü")
    for text in (emit_rapid(plan), emit_urscript(plan)):
        assert text.isascii()
    assert rapid_point_names(plan) == {"Bördel-1": "B_rdel_1", "点": "p_"}
    assert '!   "B\\u00f6rdel-1" -> B_rdel_1' in emit_rapid(plan)


# -- the checkers reject broken modules --------------------------------------------


def _good() -> str:
    return emit_rapid(arm_rapid_plan())


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda t: t.replace("MoveL p20, v500, z10,", "MoveL p20, z10, v500,"), "not speeddata"),
        (lambda t: t.replace("MoveL p20, v500, z10,", "MoveL v500, p20, z10,"), "undeclared robtarget"),
        (lambda t: t.replace("MoveL p20, v500, z10,", "MoveL p20, v500, tGripper,"), "zone"),
        (lambda t: re.sub(r"\s*LOCAL CONST robtarget p40 .*\n", "\n", t), "undeclared robtarget p40"),
        (lambda t: t.replace("LOCAL CONST robtarget p40", "LOCAL CONST robtarget P20"), "duplicate identifier"),
        (lambda t: t.replace("p40", "40p"), "invalid identifier"),
        (lambda t: t.replace("p40", "p" * 33), "invalid identifier"),
        (lambda t: t.replace("p40", "v200"), "invalid identifier"),
        (lambda t: t.replace("LOCAL CONST robtarget p40", "CONST robtarget p40"), "not a LOCAL declaration"),
        (lambda t: t.replace("LOCAL PERS tooldata", "LOCAL CONST tooldata"), "declared CONST"),
        (lambda t: re.sub(r"\s*LOCAL PERS tooldata .*\n", "\n", t), "tool tGripper is not declared"),
        (lambda t: re.sub(r"\s*LOCAL PERS wobjdata .*\n", "\n", t), "work object wTable is not declared"),
        (lambda t: t.replace("[2.5,[0,0,80]", "[0,[0,0,80]"), "without mass"),
        (lambda t: t.replace("ENDPROC\n", ""), "unclosed PROC"),
        (lambda t: t.replace("ENDMODULE\n", ""), "does not end with ENDMODULE"),
        (lambda t: t.replace("        Stop;\n", ""), "does not end with Stop; EXIT;"),
        (lambda t: t.replace("        EXIT;\n", ""), "does not end with Stop; EXIT;"),
        (lambda t: t.replace("MoveAbsJ robtest_start\\NoEOffs", "MoveL robtest_start"), "undeclared robtarget"),
        (lambda t: t.replace("MoveL p20", "MoveJ p20"), "a joint move after the start"),
        (lambda t: t.replace("        PathAccLim", "        ! PathAccLim"), "no PathAccLim"),
        (lambda t: t.replace("MoveL p50, v500, fine", "MoveL p50, v500, z10"), "the last move is not fine"),
        (lambda t: t.replace("MODULE arm_cell", "MODULE main"), "a module named main"),
        (lambda t: t.replace("MoveL p40, v200, z10, tGripper\\WObj:=wTable;",
                             "MoveL p40, v200, z10, tGripper\\WObj:=wTable"), "without ';'"),
        (lambda t: t.replace("[9E9,9E9,9E9,9E9,9E9,9E9]]", "]", 2), "malformed"),
    ],
)
def test_structure_check_rejects(mutate, expected):
    broken = mutate(_good())
    assert broken != _good()
    assert any(expected in p for p in rapid_structure(broken)), rapid_structure(broken)


@pytest.mark.parametrize(
    "mutate",
    [
        lambda t: t.replace("MoveL p20, v500, z10,", "MoveL p20 v500, z10,"),
        lambda t: t.replace("ENDPROC", "ENDPRC"),
        lambda t: t.replace("LOCAL CONST robtarget p40 :=", "LOCAL CONST robtarget p40 ="),
        lambda t: t.replace("PROC main()", "PROC main("),
        lambda t: t.replace("[[0,0,150],[1,0,0,0]]", "[[0,0,150],[1,0,0,0]"),
        lambda t: t.replace("        AccSet 100, 100;", "      AccSet 100, 100;"),
    ],
)
def test_the_independent_grammar_rejects_broken_modules(mutate):
    broken = mutate(_good())
    assert broken != _good() and rapid_grammar_problems(broken) != []

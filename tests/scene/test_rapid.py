"""Reading robtargets from an existing RAPID module (scene points ``{rapid: FILE.mod}``)."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.errors import SceneError
from robtest.scene.rapid import read_robtargets, robtargets_from_text

from scene_cases import problems_of, write_scene_with

EXTAX = "[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]"

# The way RobotStudio writes a module: header, mixed storage classes, comments,
# a declaration over several lines, a robtarget inside a routine, lower-case keywords.
STUDIO_MODULE = f"""MODULE Module1
    ! targets taught on the cell, 2026-12-01
    CONST robtarget Target_10:=[[500,-250,250],[0,0,1,0],[0,0,0,0],{EXTAX}];
    VAR robtarget Target_20 := [[650.5,0,300],[0.707106781,0,0.707106781,0],[-1,0,-1,0],{EXTAX}]; ! a comment
    PERS robtarget Target_30:=[[ 500 , 250 , 250 ],
                              [0, 1, 0, 0],    ! pointing down
                              [0,0,0,0],
                              [9E9,9E9,9E9,9E9,9E9,9E9]];
    LOCAL CONST robtarget Home:=[[0,0,1.2E3],[1,0,0,0],[0,0,0,0],{EXTAX}];
    CONST string note := "not a robtarget ! CONST robtarget fake := [[1]];";
    ! CONST robtarget commented_out := [[1,2,3],[1,0,0,0],[0,0,0,0],{EXTAX}];
    const jointtarget j1 := [[0,0,0,0,30,0],{EXTAX}];
    PROC main()
        const robtarget local_one := [[-1,-2,-3],[0,0,0,1],[0,0,0,0],{EXTAX}];
        MoveL Target_10, v1000, fine, tool0\\WObj:=wobj0;
    ENDPROC
ENDMODULE
"""


def test_reads_every_robtarget_with_its_line():
    targets = robtargets_from_text(STUDIO_MODULE)
    assert [t.name for t in targets] == ["Target_10", "Target_20", "Target_30", "Home", "local_one"]
    assert [t.line for t in targets] == [3, 4, 5, 9, 14]
    np.testing.assert_array_equal(targets[1].at, [650.5, 0, 300])
    np.testing.assert_array_equal(targets[2].at, [500, 250, 250])
    np.testing.assert_array_equal(targets[3].at, [0, 0, 1200])
    assert targets[2].orientation == (0.0, 1.0, 0.0, 0.0)
    assert targets[4].orientation == (0.0, 0.0, 0.0, 1.0)
    assert abs(np.linalg.norm(targets[1].orientation) - 1) < 1e-15  # normalised


def test_tuple_shape_is_the_agreed_one():
    name, at, orientation, line, config = robtargets_from_text(STUDIO_MODULE)[0]
    assert (name, at.shape, len(orientation), line, config) == ("Target_10", (3,), 4, 3, (0, 0, 0, 0))
    assert robtargets_from_text(STUDIO_MODULE)[1].config == (-1, 0, -1, 0)


def test_reads_a_file_in_latin1(tmp_path):
    path = tmp_path / "old.mod"
    path.write_bytes(("MODULE old\n ! Bördeln\n" + STUDIO_MODULE.split("\n", 1)[1]).encode("latin-1"))
    assert len(read_robtargets(path)) == 5


def test_missing_file_names_it(tmp_path):
    with pytest.raises(SceneError, match=r"nope\.mod: no such file"):
        read_robtargets(tmp_path / "nope.mod")


def test_a_module_without_targets_gives_none():
    assert robtargets_from_text("MODULE m\nPROC main()\nENDPROC\nENDMODULE\n") == []


OK = f"[[1,2,3],[1,0,0,0],[0,0,0,0],{EXTAX}]"


@pytest.mark.parametrize(
    "declaration, message",
    [
        ("VAR robtarget p := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,x,9E9,9E9,9E9]];",
         "line 2: p: value is not a literal"),
        ("CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0.5,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];",
         "line 2: p: confdata .* must be whole numbers"),
        (f"CONST robtarget p := [[1,2],[1,0,0,0],[0,0,0,0],{EXTAX}];", "line 2: p: trans needs 3 numbers, got 2"),
        (f"CONST robtarget p := [[1,2,3],[1,0,0],[0,0,0,0],{EXTAX}];", "line 2: p: rot needs 4 numbers, got 3"),
        ("CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0,0,0]];", "line 2: p: a robtarget has 4 parts"),
        (f"CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0,0],{EXTAX}];", "robconf needs 4 numbers"),
        ("CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9]];", "extax needs 6 numbers"),
        (f"CONST robtarget p := [[1,2,3],[2,0,0,0],[0,0,0,0],{EXTAX}];", "line 2: p: orientation .* is not a unit"),
        (f"CONST robtarget p := [[1,2,3] [1,0,0,0],[0,0,0,0],{EXTAX}];", "line 2: p: missing ','"),
        (f"CONST robtarget p := [[1,2,3],,[1,0,0,0],[0,0,0,0],{EXTAX}];", "misplaced ','"),
        (f"CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0,0,0],{EXTAX}]]];", "unexpected text after"),
        (f"CONST robtarget p := [[1,2,3],[1,0,0,0],[0,0,0,0],{EXTAX};", "line 2: p: unbalanced"),
        (f"CONST robtarget p := {OK}\nCONST num n := 1;", "line 2: robtarget declaration does not end with ';'"),
        (f"CONST robtarget p{{3}} := [{OK},{OK}];", "line 2: p: the value does not have the array's 3 robtargets"),
        (f"CONST robtarget p{{x}} := [{OK}];", "line 2: p: array dimensions {x} are not numbers"),
        (f"CONST robtarget := {OK};", "line 2: robtarget declaration has no valid name"),
        (f"CONST robtarget 9p := {OK};", "line 2: robtarget declaration has no valid name"),
    ],
)
def test_malformed_declarations_are_reported_with_their_line(declaration, message):
    with pytest.raises(SceneError, match=message) as info:
        robtargets_from_text(f"MODULE m\n{declaration}\nENDMODULE\n", source="cell.mod")
    assert str(info.value).startswith("cell.mod: ")


def test_multiline_problem_is_reported_where_it_is():
    text = "MODULE m\nCONST robtarget p := [[1,2,3],\n  [1,0,0,0],\n  [0,0,0,0],\n  [9E9,9E9,x,9E9,9E9,9E9]];\nENDMODULE\n"
    with pytest.raises(SceneError, match="line 5: p: value is not a literal"):
        robtargets_from_text(text)


def test_every_problem_is_reported_at_once():
    text = "\n".join([
        "MODULE m",
        "VAR robtarget a;",
        f"CONST robtarget b := {OK};",
        f"CONST robtarget B := {OK};",
        "CONST robtarget c := RelTool(b,0,0,1);",
        f"CONST robtarget d := [[1,2],[1,0,0,0],[0,0,0,0],{EXTAX}];",
        "ENDMODULE",
    ])
    with pytest.raises(SceneError) as info:
        robtargets_from_text(text, strict=True)
    problems = info.value.problems
    assert len(problems) == 4
    assert problems[0].startswith("line 4: robtarget B is declared again (as b at line 3")
    assert problems[1].startswith("line 6: d: trans needs 3 numbers")
    assert problems[2] == "line 2: a: no value (strict: every target must be read)"
    assert problems[3].startswith("line 5: c: computed by 'RelTool(b,0,0,1)'")


def test_scene_points_from_a_rapid_module(tmp_path):
    """The scene loader's hook: ``points: {rapid: FILE.mod}``."""
    from robtest.scene.load import load_scene

    (tmp_path / "cell.mod").write_text(STUDIO_MODULE.replace("[0,0,1.2E3]", "[0,0,900]"), encoding="utf-8")
    (tmp_path / "scene.yaml").write_text(
        "robtest: 1\nname: from-rapid\nworkspace: {sphere: {center: [0, 0, 0], radius: 2000}}\n"
        "points: {rapid: cell.mod}\n",
        encoding="utf-8",
    )
    scene = load_scene(tmp_path / "scene.yaml")
    assert scene.names == ("Target_10", "Target_20", "Target_30", "Home", "local_one")
    np.testing.assert_array_equal(scene.points[1].at, [650.5, 0, 300])
    assert scene.points[2].orientation == (0.0, 1.0, 0.0, 0.0)


def test_bad_rapid_module_is_reported_with_its_lines(tmp_path):
    (tmp_path / "bad.mod").write_text(
        "MODULE m\n  CONST robtarget t1 := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
        "  CONST robtarget t2 := [[1,2],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\nENDMODULE\n"
    )
    data = write_scene_with(tmp_path, points={"rapid": "bad.mod"})
    problems = problems_of(data, tmp_path=tmp_path)
    assert any(re.search(r"bad\.mod:3", p) for p in problems), problems


def test_missing_rapid_module(tmp_path):
    data = write_scene_with(tmp_path, points={"rapid": "none.mod"})
    problems = problems_of(data, tmp_path=tmp_path)
    assert any(re.search(r"points\.rapid: no such file: .*none\.mod", p) for p in problems), problems


# --- reading at scale, and what is no module -------------------------------------------


@pytest.mark.slow
def test_twenty_thousand_targets_are_read_with_their_lines():
    """Lines by bisection over line starts, checked against counting newlines (the old way)."""
    rng = np.random.default_rng(5)
    lines = ["MODULE big", "    ! generated"]
    expected = []
    for i in range(20_000):
        x, y, z = (float(v) for v in rng.integers(-900, 900, 3))
        if i % 97 == 0:
            lines.append(f"    ! target {i} follows")
        lines.append(f"    CONST robtarget t{i} := [[{x},{y},{z}],[0,1,0,0],[0,0,0,0],{EXTAX}];")
        expected.append((f"t{i}", [x, y, z], len(lines)))
    lines.append("ENDMODULE")
    text = "\n".join(lines) + "\n"
    targets = robtargets_from_text(text)
    assert [(t.name, t.at.tolist(), t.line) for t in targets] == expected
    offsets = [text.index(f"robtarget t{i} ") for i in (0, 9_999, 19_999)]
    assert [text.count("\n", 0, o) + 1 for o in offsets] == [targets[i].line for i in (0, 9_999, 19_999)]


NUMBER = st.one_of(
    st.integers(-10**6, 10**6).map(str),
    st.floats(-1e6, 1e6, allow_nan=False).map(repr),
    st.sampled_from(["9E9", "9E+09", "1.5e-3", ".5", "-0", "+3."]),
)


@given(
    st.lists(NUMBER, min_size=3, max_size=3), st.lists(NUMBER, min_size=4, max_size=4),
    st.lists(NUMBER, min_size=10, max_size=10), st.sampled_from(["", " ", "\n  ", "\t"]),
)
@settings(max_examples=60)
def test_any_spacing_of_a_literal_reads_the_numbers_written(trans, rot, rest, space):
    def part(numbers):
        return "[" + f",{space}".join(numbers) + space + "]"

    quaternion = ["1", "0", "0", "0"] if all(float(v) == 0 for v in rot) else rot
    value = "[" + ",".join(part(p) for p in (trans, quaternion, rest[:4], rest[4:])) + "]"
    text = f"MODULE m\nCONST robtarget p :={space}{value};\nENDMODULE\n"
    q = np.array([float(v) for v in quaternion])
    try:
        (target,) = robtargets_from_text(text)
    except SceneError as exc:  # only a quaternion that is not a unit one is refused
        assert abs(np.linalg.norm(q) - 1) > 1e-3 and "is not a unit quaternion" in str(exc)
        return
    assert target.at.tolist() == [float(v) for v in trans]
    np.testing.assert_allclose(target.orientation, q / np.linalg.norm(q), rtol=1e-15)


def test_a_declaration_without_semicolon_on_one_line_stops_at_the_next():
    text = f"MODULE m\nCONST robtarget p := {OK} CONST robtarget q := {OK};\nENDMODULE\n"
    with pytest.raises(SceneError) as info:
        robtargets_from_text(text)
    assert info.value.problems == ["line 2: robtarget declaration does not end with ';'"]


@pytest.mark.parametrize("source, why", [
    ("/proc/self/environ", "not a text file (it holds NUL bytes)"),
    ("/dev/zero", "is a character device, not a regular file"),
])
def test_what_is_no_module_is_refused_without_printing_it(source, why, tmp_path):
    if not os.path.exists(source):
        pytest.skip(f"{source} does not exist here")
    with pytest.raises(SceneError) as info:
        read_robtargets(source)
    assert str(info.value) == f"{source}: {why}"
    data = write_scene_with(tmp_path, points={"rapid": source})
    assert problems_of(data, tmp_path=tmp_path)[0].endswith(f"points.rapid: {why}: {source}")


def test_a_module_beyond_the_size_limit_is_refused(tmp_path):
    (tmp_path / "m.mod").write_text(STUDIO_MODULE)
    with pytest.raises(SceneError, match=r"m\.mod: is larger than the limit of 100 bytes"):
        read_robtargets(tmp_path / "m.mod", max_bytes=100)


# --- real modules: values robtest evaluates, what it leaves out, tools and work objects ------

REAL_MODULE = f"""MODULE Cell
    PERS tooldata tGripper := [TRUE,[[0,0,150],[1,0,0,0]],[2.5,[0,0,80],[1,0,0,0],0,0,0]];
    PERS wobjdata wTable := [FALSE,TRUE,"",[[800,100,200],[0.7071068,0,0,0.7071068]],[[10,0,0],[1,0,0,0]]];
    PERS wobjdata wHeld := [TRUE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
    PERS wobjdata wConveyor := [FALSE,FALSE,"CNV1",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
    CONST robtarget pHome := [[500,0,600],[0,0,1,0],[0,0,0,0],{EXTAX}];
    CONST robtarget pAbove := Offs(pHome, 0, -20.5, +100);
    CONST robtarget pSame := pHome;
    CONST robtarget pTable := [[100,50,0],[0,1,0,0],[1,0,-1,1],{EXTAX}];
    CONST robtarget pRow{{3}} := [[[0,0,0],[1,0,0,0],[0,0,0,0],{EXTAX}],
                                 [[10,0,0],[1,0,0,0],[0,0,0,0],{EXTAX}],
                                 [[20,0,0],[1,0,0,0],[0,0,0,0],{EXTAX}]];
    CONST robtarget pGrid{{2,2}} := [[[[1,1,0],[1,0,0,0],[0,0,0,0],{EXTAX}],[[1,2,0],[1,0,0,0],[0,0,0,0],{EXTAX}]],
                                    [[[2,1,0],[1,0,0,0],[0,0,0,0],{EXTAX}],[[2,2,0],[1,0,0,0],[0,0,0,0],{EXTAX}]]];
    VAR robtarget pTaught;
    VAR robtarget pBuffer{{4}};
    CONST robtarget pTool := RelTool(pHome, 0, 0, 10);
    CONST robtarget pLater := Offs(pNext, 1, 0, 0);
    CONST robtarget pNext := [[1,1,1],[1,0,0,0],[0,0,0,0],{EXTAX}];
    CONST robtarget pElse := Offs(pMissing, 1, 0, 0);
    CONST robtarget pHeld := [[1,1,1],[1,0,0,0],[0,0,0,0],{EXTAX}];
    CONST robtarget pElsewhere := [[1,1,1],[1,0,0,0],[0,0,0,0],{EXTAX}];
    PROC main()
        MoveJ pHome, v1000, z50, tGripper;
        MoveL pTable, v200, fine, tGripper\\WObj:=wTable;
        MoveL Offs(pRow{{2}}, 0, 0, 5), v200, fine, tGripper \\WObj := wTable;
        MoveL pHeld, v200, fine, tGripper\\WObj:=wHeld;
        MoveL pElsewhere, v200, fine, tGripper\\WObj:=wOther;
        pTaught := CRobT();
    ENDPROC
ENDMODULE
"""


def test_a_real_module_is_read_with_its_frames_arrays_and_offsets():
    from robtest.scene.rapid import read_rapid_module
    from scipy.spatial.transform import Rotation

    module = read_rapid_module(REAL_MODULE, source="cell.mod")
    by = {t.name: t for t in module.targets}
    assert list(by) == ["pHome", "pAbove", "pSame", "pTable", "pRow{1}", "pRow{2}", "pRow{3}", "pGrid{1,1}",
                        "pGrid{1,2}", "pGrid{2,1}", "pGrid{2,2}", "pLater", "pNext"]
    np.testing.assert_allclose(by["pAbove"].at, [500, -20.5, 700])
    assert by["pAbove"].orientation == by["pHome"].orientation
    np.testing.assert_array_equal(by["pSame"].at, by["pHome"].at)
    np.testing.assert_allclose(by["pLater"].at, [2, 1, 1])  # Offs of a target declared after it
    # pTable is in wTable: world = uframe @ oframe @ target, computed here by hand
    u = Rotation.from_quat([0.7071068, 0, 0, 0.7071068], scalar_first=True)
    expected = np.array([800, 100, 200]) + u.apply(np.array([10, 0, 0]) + np.array([100, 50, 0]))
    np.testing.assert_allclose(by["pTable"].at, expected, atol=1e-6)
    turned = u * Rotation.from_quat([0, 1, 0, 0], scalar_first=True)
    angle = (turned.inv() * Rotation.from_quat(by["pTable"].orientation, scalar_first=True)).magnitude()
    assert angle < 1e-9
    assert by["pTable"].config == (1, 0, -1, 1)
    # pRow{2} is used (inside an Offs) with wTable: the whole element is in that frame
    np.testing.assert_allclose(by["pRow{2}"].at, np.array([800, 100, 200]) + u.apply([20, 0, 0]), atol=1e-6)
    np.testing.assert_array_equal(by["pRow{1}"].at, [0, 0, 0])
    np.testing.assert_array_equal(by["pGrid{2,1}"].at, [2, 1, 0])
    assert {name for name in module.tools} == {"tgripper"}
    np.testing.assert_array_equal(module.tools["tgripper"].frame[:3, 3], [0, 0, 150])
    assert module.tools["tgripper"].mass_kg == 2.5
    assert module.wobjs["wtable"].fixed and not module.wobjs["wheld"].fixed and not module.wobjs["wconveyor"].fixed


def test_what_cannot_be_read_is_named_in_a_warning_each():
    from robtest.scene.rapid import read_rapid_module

    skipped = read_rapid_module(REAL_MODULE).skipped
    messages = [message for _, message in skipped]
    assert messages == [
        "pTaught: no value; left out",
        "pBuffer{4}: an array without values; left out",
        "pTool: computed by 'RelTool(pHome, 0, 0, 10)', which robtest cannot evaluate; left out",
        "pElse: computed from a target the module does not declare ('Offs(pMissing, 1, 0, 0)'); left out",
        "pHeld: its work object wHeld moves (held by the robot or coordinated with a unit); left out",
        "pElsewhere: its work object wOther is not declared in the module; left out",
    ]
    assert [line for line, _ in skipped] == [15, 16, 17, 20, 21, 22]


def test_strict_makes_every_left_out_target_a_problem():
    with pytest.raises(SceneError) as info:
        robtargets_from_text(REAL_MODULE, source="cell.mod", strict=True)
    assert len(info.value.problems) == 6
    assert info.value.problems[0] == "line 15: pTaught: no value (strict: every target must be read)"
    assert str(info.value).startswith("cell.mod: ")


def test_a_target_used_with_two_work_objects_is_left_out():
    from robtest.scene.rapid import read_rapid_module

    text = ('PERS wobjdata w1 := [FALSE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];\n'
            f"CONST robtarget p := {OK};\nPROC main()\n MoveL p, v1, fine, tool0\\WObj:=w1;\n"
            " MoveL p, v1, fine, tool0;\nENDPROC\n")
    module = read_rapid_module(text)
    assert module.targets == () and module.skipped[0][1].startswith("p: used with the work objects w1, wobj0")


def test_a_scene_warns_of_what_its_module_left_out_and_keeps_the_confdata(tmp_path):
    from robtest.scene.load import load_scene

    (tmp_path / "cell.mod").write_text(REAL_MODULE, encoding="utf-8")
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 3000}}\n"
                          "points: {rapid: cell.mod}\n", encoding="utf-8")
    scene = load_scene(scene_file)
    assert len(scene.points) == 13
    assert scene.points[3].config == (1, 0, -1, 1)
    assert scene.warnings[0] == f"{tmp_path / 'cell.mod'}:15: pTaught: no value; left out"
    assert len(scene.warnings) == 6
    scene_file.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 3000}}\n"
                          "points: {rapid: cell.mod, strict: true}\n", encoding="utf-8")
    with pytest.raises(SceneError) as info:
        load_scene(scene_file)
    assert info.value.problems[0] == f"{tmp_path / 'cell.mod'}:15: pTaught: no value (strict: every target must be read)"
    scene_file.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 3000}}\n"
                          "points: {rapid: cell.mod, strict: 1, strikt: true}\n", encoding="utf-8")
    with pytest.raises(SceneError) as info:
        load_scene(scene_file)
    text = "\n".join(info.value.problems)
    assert "points.strikt: unknown key 'strikt' (did you mean 'strict'?)" in text


def test_a_scene_refuses_a_strict_that_is_no_boolean(tmp_path):
    from robtest.scene.load import load_scene

    (tmp_path / "cell.mod").write_text(REAL_MODULE, encoding="utf-8")
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 3000}}\n"
                          "points: {rapid: cell.mod, strict: 1}\n", encoding="utf-8")
    with pytest.raises(SceneError, match=r"scene\.yaml:3: points\.strict: must be true or false, got 1"):
        load_scene(scene_file)

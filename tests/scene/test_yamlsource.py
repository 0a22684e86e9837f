"""Reading scene text: YAML 1.2 numbers, lines kept, hostile structure refused with its line."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from robtest.errors import SceneError
from robtest.scene import load_scene, scene_from_dict
from robtest.scene.limits import MAX_ALIAS_NODES, MAX_DEPTH, MAX_STRING_CHARS, ReadLimits
from robtest.scene.yamlsource import parse_document

from scene_cases import problems_of, scene_summary

# --- numbers as written: the YAML 1.2 core schema --------------------------------

# The YAML 1.2.2 specification's own example of the core schema (Example 10.9
# and the tag resolution table of 10.3.2), with the values it gives.
SPEC_EXAMPLE = """\
A null: null
Also a null: # Empty
Not a null: ""
Booleans: [ true, True, false, FALSE ]
Integers: [ 0, 0o7, 0x3A, -19 ]
Floats: [ 0., -0.0, .5, +12e03, -2E+05 ]
Also floats: [ .inf, -.Inf, +.INF ]
"""
SPEC_VALUES = {
    "A null": None,
    "Also a null": None,
    "Not a null": "",
    "Booleans": [True, True, False, False],
    "Integers": [0, 7, 58, -19],
    "Floats": [0.0, -0.0, 0.5, 12000.0, -200000.0],
    "Also floats": [math.inf, -math.inf, math.inf],
}


def test_the_specification_example_reads_as_it_says():
    data = parse_document(SPEC_EXAMPLE, "spec.yaml").data
    assert data == SPEC_VALUES
    assert [type(v) for v in data["Integers"]] == [int] * 4
    assert [type(v) for v in data["Floats"]] == [float] * 5
    assert math.isnan(parse_document("x: .NaN", "s").data["x"])


@pytest.mark.parametrize(
    "text, value",
    [
        ("0250", 250),        # YAML 1.1 (PyYAML's safe_load): octal 168
        ("-0100", -100),      # YAML 1.1: -64
        ("1:30", "1:30"),     # YAML 1.1: base 60, 90
        ("6_00", "6_00"),     # YAML 1.1: 600
        ("0b101", "0b101"),   # YAML 1.1: 5
        ("0o17", 15),         # YAML 1.1: the string '0o17'
        ("1e3", 1000.0),      # YAML 1.1: the string '1e3'
        ("yes", "yes"), ("no", "no"), ("on", "on"), ("off", "off"),  # YAML 1.1: booleans
        ("2001-12-14", "2001-12-14"),  # YAML 1.1: a date
        ("+12", 12), ("1.", 1.0), ("'0250'", "0250"), ("!!int '0250'", 250),
        ("!!float '12'", 12.0), ("!!str 12", "12"), ("! 12", "12"),
        ("!!python/name:os.system x", "x"),  # an unknown tag builds nothing
    ],
)
def test_scalars_follow_yaml_1_2_not_1_1(text, value):
    got = parse_document(f"x: {text}\n", "s.yaml").data["x"]
    assert got == value and type(got) is type(value)


def test_a_point_reaches_the_robot_program_as_written(tmp_path):
    from robtest.emit.rapid import emit_rapid
    from robtest.plan import plan_scene

    (tmp_path / "s.yaml").write_text(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n"
        "points: [{name: a, at: [0250, 0100, 0]}, {name: b, at: [-0300, 0, 0010]}]\n"
    )
    scene = load_scene(tmp_path / "s.yaml")
    assert scene.positions.tolist() == [[250, 100, 0], [-300, 0, 10]]
    plan, _ = plan_scene(scene)
    program = emit_rapid(plan)
    assert "CONST robtarget a := [[250,100,0]," in program
    assert "CONST robtarget b := [[-300,0,10]," in program


def test_yaml_1_1_forms_are_reported_with_their_line(tmp_path):
    problems = problems_of(text=(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n"
        "points:\n  - {name: a, at: [1:30, 6_00, 0]}\n"
    ), tmp_path=tmp_path)
    file = tmp_path / "scene.yaml"
    assert problems == [
        f"{file}:4: points[0].at[0]: must be a number, got '1:30'",
        f"{file}:4: points[0].at[1]: must be a number, got '6_00'",
    ]


def test_a_yaml_1_1_directive_is_refused(tmp_path):
    head = "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\npoints: [{name: a, at: [0250, 0, 0]}]\n"
    problems = problems_of(text="%YAML 1.1\n---\n" + head, tmp_path=tmp_path)
    assert len(problems) == 1 and re.match(r".*scene\.yaml:1: %YAML 1\.1: scenes are read as YAML 1\.2", problems[0])
    (tmp_path / "ok.yaml").write_text("%YAML 1.2\n---\n" + head)
    assert load_scene(tmp_path / "ok.yaml").positions.tolist() == [[250, 0, 0]]


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=8), inner, max_size=5),
    max_leaves=30,
)


@given(JSON_VALUES, st.sampled_from([None, 1, "\t"]))
def test_json_reads_as_the_json_module_reads_it(value, indent):
    text = json.dumps({"v": value}, indent=indent)
    assert parse_document(text, "s.json", json_text=True).data == json.loads(text)


@given(JSON_VALUES, st.sampled_from([None, 1]), st.booleans())
def test_json_read_by_the_json_reader_has_the_yaml_readings_data_and_lines(value, indent, ascii_only):
    # JSON is read by Python's reader unless the YAML reading must decide; both give the same document
    text = json.dumps({"v": value, "w": [value]}, indent=indent, ensure_ascii=ascii_only)
    if "\\ud" in text.lower():
        return  # UTF-16 escapes: YAML text has no such escape (the JSON reading decodes them)
    if any(c in text for c in "\x85\u2028\u2029"):
        return  # YAML's line breaks, folded to a space in a quoted string: the JSON reading keeps them
    fast = parse_document(text, "s.json", json_text=True)
    assert fast.data == json.loads(text) and not fast.problems
    try:
        careful = parse_document(text, "s.json")
    except SceneError:
        assert dict(fast.lines) == {}  # YAML cannot read it (a control character): no lines to give
        return
    assert fast.data == careful.data
    assert dict(fast.lines) == careful.lines


@pytest.mark.parametrize("text, problem", [
    ('{"a": 1,\n "a": 2}', "2: a: duplicate key (first on line 1)"),
    ('{"a": [' + "[" * MAX_DEPTH + "]" * MAX_DEPTH + "]}", "collections nested deeper"),
    ('{"a": "' + "x" * (MAX_STRING_CHARS + 1) + '"}', "beyond the limit"),
    ('{"a": NaN}', None),  # not JSON: the YAML reading decides, as before
])
def test_json_that_the_json_reader_cannot_vouch_for_is_read_as_before(text, problem):
    try:
        doc = parse_document(text, "s.json", json_text=True)
    except SceneError as exc:
        assert problem is not None and problem in str(exc), exc
        return
    if problem is None:
        assert doc.data == {"a": "NaN"}  # YAML's reading of the bare word
    else:
        assert any(problem in f"{line}: {message}" for line, message in doc.problems), doc.problems


def test_a_large_result_files_lines_are_those_of_the_yaml_reading():
    points = [{"name": f"p{k}", "at": [k, 2.5, -1e-7]} for k in range(3000)]
    text = json.dumps({"robtest": 1, "waypoints": points}, indent=2)
    doc = parse_document(text, "plan.json", json_text=True)
    assert doc.data["waypoints"][2999]["at"] == [2999, 2.5, -1e-7]
    assert doc.lines[("waypoints", 2, "at")] == parse_document(text, "plan.json").lines[("waypoints", 2, "at")]


# --- anchors, aliases and merge keys ----------------------------------------------


def test_yaml_anchors_and_merge_keys_read_as_safe_load_does(tmp_path):
    text = """\
robtest: 1
name: shelves
workspace: {sphere: {center: [0, 0, 0], radius: 1000}}
zones:
  - {name: low, box: &shelf {center: [500, 0, 100], size: [100, 100, 20], orientation: [1, 0, 0, 0]}}
  - {name: high, box: {<<: *shelf, center: [500, 0, 300], size: [100, 100, 40]}}
  - {name: copy, box: *shelf}
points: [{name: a, at: [0, 0, 500]}]
"""
    path = tmp_path / "s.yaml"
    path.write_text(text)
    scene = load_scene(path)
    reference = scene_from_dict(yaml.safe_load(text), source=str(path))
    assert scene_summary(scene) == scene_summary(reference)
    assert [z.shape.half_size.tolist() for z in scene.zones] == [[50, 50, 10], [50, 50, 20], [50, 50, 10]]
    assert [z.shape.center.tolist()[2] for z in scene.zones] == [100, 300, 100]


@pytest.mark.parametrize(
    "text",
    [
        "m: {<<: [{a: 1, b: 2}, {b: 3, c: 4}], d: 7}\n",
        "m:\n  <<: [{a: 1, b: 2}, {b: 3, c: 4}]\n  <<: {c: 5, d: 6}\n  d: 7\n",
        "base: &b {x: 1, <<: {y: 2}}\nm: {<<: *b, z: 3, x: 0}\n",
        "a: &a [1, {b: &b 2}]\nm: [*a, *b, *a]\n",
    ],
)
def test_merges_and_aliases_match_safe_load(text):
    assert parse_document(text, "s.yaml").data == yaml.safe_load(text)


def test_an_alias_keeps_the_lines_of_what_it_names():
    doc = parse_document("a: &a\n  x: 1\n  y: [2, 3]\nb: *a\nc:\n  - *a\n", "s.yaml")
    assert doc.lines[("b",)] == 4 and doc.lines[("c", 0)] == 6
    assert doc.lines[("b", "y")] == 3 and doc.lines[("c", 0, "x")] == 2


def test_bad_merge_key(tmp_path):
    text = "robtest: 1\nworkspace: {sphere: {<<: 3, center: [0,0,0], radius: 9}}\npoints: [{name: a, at: [0,0,0]}]\n"
    problems = problems_of(text=text, tmp_path=tmp_path)
    assert problems == [
        f"{tmp_path / 'scene.yaml'}:2: workspace.sphere: a merge key '<<' must name a mapping or a list of mappings"
    ]


@pytest.mark.parametrize(
    "text, message",
    [
        ("a: *nowhere\n", r"s\.yaml:1: invalid YAML: found undefined alias 'nowhere'"),
        ("a: &a [1, *a]\n", r"s\.yaml:1: a\[1\]: alias \*a is inside the collection it names"),
    ],
    ids=["undefined", "recursive"],
)
def test_bad_aliases_are_refused_with_their_line(text, message):
    with pytest.raises(SceneError, match=message):
        parse_document(text, "s.yaml")


# --- limits on structure ----------------------------------------------------------------

# 1 KB that unfolds into 10**9 strings: "billion laughs".
LAUGHS = "robtest: 1\n" + 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{b}: &{b} [{', '.join([f'*{a}'] * 10)}]\n" for a, b in zip("abcdefgh", "bcdefghi")
) + "workspace: {sphere: {center: [0, 0, 0], radius: 1000}}\npoints: *i\n"


def test_billion_laughs_is_refused_at_its_line(tmp_path):
    problems = problems_of(text=LAUGHS, tmp_path=tmp_path)
    assert len(LAUGHS) < 1100
    assert len(problems) == 1, problems
    assert problems[0] == (f"{tmp_path / 'scene.yaml'}:6: e[7]: aliases (here *d) would add more than "
                           f"{MAX_ALIAS_NODES} values to the scene; write the values out or use fewer aliases")


def test_billion_laughs_stays_within_256_mb_in_a_real_process(tmp_path):
    (tmp_path / "laughs.yaml").write_text(LAUGHS)
    limit = 256 * 2**20
    code = (
        "import resource, sys\n"
        f"resource.setrlimit(resource.RLIMIT_DATA, ({limit}, {limit}))\n"
        "from robtest.cli import main\n"
        "sys.exit(main(['graph', sys.argv[1]]))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path / "laughs.yaml")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "laughs.yaml:6: e[7]: aliases (here *d) would add more than" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


def test_aliases_up_to_the_limit_are_read():
    text = "a: &a [1, 2, 3, 4]\nb: [*a, *a]\n"  # each alias adds 5 values
    assert parse_document(text, "s", limits=ReadLimits(max_alias_nodes=10)).data["b"] == [[1, 2, 3, 4]] * 2
    with pytest.raises(SceneError, match=r"s:2: b\[1\]: aliases \(here \*a\) would add more than 9 values"):
        parse_document(text, "s", limits=ReadLimits(max_alias_nodes=9))


@pytest.mark.parametrize("style", ["flow", "block"])
def test_nesting_deeper_than_the_limit_is_refused(style):
    def nested(depth):
        if style == "flow":
            return "name: " + "[" * depth + "]" * depth + "\n"
        return "name:\n" + "".join("  " * i + "-\n" for i in range(depth))

    assert parse_document(nested(MAX_DEPTH - 1), "s.yaml").data["name"] is not None
    with pytest.raises(SceneError, match=rf"^s\.yaml:\d+: name(\[0\])*(\.\.\.)?: collections nested deeper than {MAX_DEPTH}"):
        parse_document(nested(MAX_DEPTH), "s.yaml")


def test_very_deep_nesting_in_a_name_is_a_located_problem(tmp_path):
    depth = 100_000  # libyaml stops at 1000 by itself; the message is ours either way
    problems = problems_of(text="robtest: 1\nname: " + "[" * depth + "]" * depth + "\n", tmp_path=tmp_path)
    assert len(problems) == 1, problems
    assert re.match(rf".*scene\.yaml:2: (name.*: )?collections nested deeper than {MAX_DEPTH} levels$",
                    problems[0]), problems


def test_a_string_longer_than_the_limit_is_refused():
    assert parse_document("name: " + "x" * MAX_STRING_CHARS, "s").data["name"] == "x" * MAX_STRING_CHARS
    with pytest.raises(SceneError, match=rf"s:1: name: a string of {MAX_STRING_CHARS + 1} characters"):
        parse_document("name: " + "x" * (MAX_STRING_CHARS + 1), "s")


def test_an_integer_of_thousands_of_digits_is_not_finite(tmp_path):
    problems = problems_of(text=(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n"
        f"points: [{{name: a, at: [0, 0, 0]}}]\nclearance: {'9' * 5000}\n"
    ), tmp_path=tmp_path)
    assert len(problems) == 1 and "clearance: must be a finite number" in problems[0], problems


# --- syntax ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, pattern",
    [
        ("robtest: 1\nzones: [\n  {name: a\n", r"scene\.yaml:4: invalid YAML: "),
        ("robtest: 1\n  workspace: 3\n", r"scene\.yaml:2: invalid YAML: mapping values are not allowed"),
        ("robtest: 1\n---\nrobtest: 1\n", r"scene\.yaml:2: invalid YAML: a second document starts here"),
    ],
    ids=["unclosed", "bad indent", "two documents"],
)
def test_yaml_syntax_errors_have_a_line(text, pattern, tmp_path):
    problems = problems_of(text=text, tmp_path=tmp_path)
    assert any(re.search(pattern, p) for p in problems), problems


def test_python_tags_are_not_executed(tmp_path):
    text = (
        "robtest: 1\nname: !!python/object/apply:os.system ['echo hacked']\n"
        "workspace: {sphere: {center: [0,0,0], radius: 9}}\npoints: [{name: a, at: [0,0,0]}]\n"
    )
    problems = problems_of(text=text, tmp_path=tmp_path)
    assert problems == [f"{tmp_path / 'scene.yaml'}:2: name: must be a string, got a list of 1"]


def test_invalid_json_has_a_line(tmp_path):
    problems = problems_of(text='{\n\t"robtest": 1,\n\t"points": [\n}\n', tmp_path=tmp_path, name="s.json")
    assert len(problems) == 1 and re.match(r".*s\.json:4: invalid JSON: ", problems[0]), problems


def test_duplicate_key_in_json(tmp_path):
    text = '{"robtest": 1,\n "robtest": 1,\n "workspace": {"sphere": {"center": [0,0,0], "radius": 9}},\n' \
           ' "points": [{"name": "a", "at": [0,0,0]}]}\n'
    problems = problems_of(text=text, tmp_path=tmp_path, name="s.json")
    assert problems == [f"{tmp_path / 's.json'}:2: robtest: duplicate key (first on line 1)"]


def test_duplicate_top_level_key_names_both_lines(tmp_path):
    text = "robtest: 1\nclearance: 5\nworkspace: {sphere: {center: [0,0,0], radius: 9}}\n" \
           "points: [{name: a, at: [0,0,0]}]\nclearance: 6\n"
    problems = problems_of(text=text, tmp_path=tmp_path)
    assert problems == [f"{tmp_path / 'scene.yaml'}:5: clearance: duplicate key (first on line 2)"]


def test_complex_keys_are_unknown_keys_not_crashes(tmp_path):
    doc = parse_document("? [1, 2]\n: 3\n? {a: 1}\n: 4\n", "s.yaml")
    assert doc.data == {"<sequence>": 3, "<mapping>": 4}

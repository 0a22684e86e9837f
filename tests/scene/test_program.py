"""The program section's tables and their one conversion, used by the emitters and the simulator."""

from __future__ import annotations

import pytest

from robtest.errors import EmitError, PlanFileError, RobtestError
from robtest.scene.program import (
    PREDEFINED_SPEEDS_MM_S,
    VMAX,
    ZONE_RADII_MM,
    is_predefined_speed,
    speed_mm_s,
    zone_radius_mm,
)


def test_abbs_predefined_data():
    assert len(PREDEFINED_SPEEDS_MM_S) == 25 and len(ZONE_RADII_MM) == 15
    # the number after v is the speed, after z the radius (z0 and fine excepted)
    assert all(speed_mm_s(name) == float(name[1:]) for name in PREDEFINED_SPEEDS_MM_S)
    assert all(zone_radius_mm(name) == float(name[1:]) for name in ZONE_RADII_MM if name not in ("z0", "fine"))
    assert (zone_radius_mm("z0"), zone_radius_mm("fine")) == (0.3, 0.0)
    assert is_predefined_speed(VMAX) and is_predefined_speed("v5") and not is_predefined_speed(5.0)


@pytest.mark.parametrize("speed, value", [("v1000", 1000.0), (123.5, 123.5), (7, 7.0)])
def test_speeds_convert_to_mm_per_s(speed, value):
    assert speed_mm_s(speed) == value


@pytest.mark.parametrize("speed, message", [
    (VMAX, "vmax depends on the robot and has no value in mm/s"),
    ("v123", "unknown speeddata 'v123'"),
    (True, "expected a speeddata name or mm/s, got True"),
    (0, "must be > 0 mm/s, got 0"),
    (float("inf"), "must be > 0 mm/s, got inf"),
])
@pytest.mark.parametrize("error", [EmitError, PlanFileError])
def test_a_speed_without_a_value_raises_the_callers_error(speed, message, error):
    with pytest.raises(error, match=message):
        speed_mm_s(speed, error)


@pytest.mark.parametrize("zone", ["z3", None, 10])
def test_an_unknown_zone_raises_the_callers_error(zone):
    with pytest.raises(EmitError, match="program.zone: unknown zonedata"):
        zone_radius_mm(zone, EmitError)
    with pytest.raises(RobtestError):
        zone_radius_mm(zone)


# --- the section's frames, payload and per-move settings -----------------------------------

SCENE_HEAD = """robtest: 1
workspace: {sphere: {center: [0, 0, 0], radius: 2000}}
points:
  - {name: a, at: [0, 0, 500]}
  - {name: b, at: [300, 0, 500]}
  - {name: c, at: [300, 300, 500]}
"""


def load_text(tmp_path, text):
    from robtest.scene.load import load_scene

    path = tmp_path / "cell.yaml"
    path.write_text(SCENE_HEAD + text)
    return load_scene(path)


def test_frames_payload_and_moves_are_read(tmp_path):
    scene = load_text(tmp_path, """program:
  tool: {name: tGripper, at: [0, 0, 150]}
  wobj: {name: wTable, at: [800, 0, 0], orientation: [0.7071068, 0, 0, 0.7071068]}
  payload: {mass: 2.5, cog: [0, 0, 80]}
  moves:
    - {to: b, speed: v200, zone: z10}
    - {to: c, from: b, speed: 150}
""")
    program = scene.program
    assert (program.tool, program.tool_frame.at) == ("tGripper", (0.0, 0.0, 150.0))
    assert program.wobj == "wTable" and program.wobj_frame.at == (800.0, 0.0, 0.0)
    assert abs(program.wobj_frame.orientation[0] - 0.7071068 / 1.0000000082) < 1e-6
    assert (program.payload.mass_kg, program.payload.cog_mm) == (2.5, (0.0, 0.0, 80.0))
    from robtest.scene.program import move_settings

    assert move_settings(program, ["a", "b", "c"]) == [("v200", "z10"), (150.0, "fine")]


def test_the_result_file_keeps_them(tmp_path):
    from robtest.plan import Plan, Waypoint, plan_from_dict
    from robtest.scene.model import SearchSpec

    scene = load_text(tmp_path, """program:
  tool: {name: tGripper, at: [0, 0, 150]}
  wobj: wTable
  payload: {mass: 2.5}
  moves: [{to: b, zone: z50}]
""")
    plan = Plan("cell", "optimal", 1.0, 1.0, ("a", "b"),
                (Waypoint("a", (0.0, 0.0, 500.0)), Waypoint("b", (300.0, 0.0, 500.0))), scene.program, SearchSpec())
    data = plan.to_dict()
    assert data["program"]["tool"] == {"name": "tGripper", "at": [0.0, 0.0, 150.0], "orientation": [1.0, 0.0, 0.0, 0.0]}
    assert data["program"]["wobj"] == "wTable" and data["program"]["moves"] == [{"to": "b", "zone": "z50"}]
    assert plan_from_dict(data).program == scene.program


@pytest.mark.parametrize("text, message", [
    ("program: {moves: [{to: x, speed: v200}]}", "cell.yaml:7: program.moves[0].to: unknown point 'x'"),
    ("program: {moves: [{to: a}]}", "cell.yaml:7: program.moves[0]: gives neither speed nor zone"),
    ("program: {moves: [{to: a, zone: z7}]}", "cell.yaml:7: program.moves[0].zone: must be a zonedata, got 'z7'"),
    ("program: {moves: [{to: a, sped: v100}]}", "program.moves[0].sped: unknown key 'sped' (did you mean 'speed'?)"),
    ("program: {moves: [{to: b, speed: v100}, {to: b, zone: z5}]}",
     "program.moves[1]: the move to 'b' is already set by moves[0]"),
    ("program: {moves: {to: b}}", "program.moves: must be a list of {to, from, speed, zone}"),
    ("program: {payload: {mass: 0}}", "program.payload.mass: must be > 0, got 0"),
    ("program: {payload: {cog: [0, 0, 1]}}", "program.payload.mass: required, missing"),
    ("program: {wobj: {at: [1, 2, 3]}}", "program.wobj: a frame needs its name: {name, at, orientation}"),
    ("program: {tool: {name: t, orientation: [2, 0, 0, 0]}}", "program.tool.orientation: quaternion"),
    ("program: {wobj: {name: 9w}}", "program.wobj.name: must be an identifier"),
])
def test_bad_settings_are_located(tmp_path, text, message):
    from robtest.errors import SceneError

    with pytest.raises(SceneError) as info:
        load_text(tmp_path, text + "\n")
    assert any(message in p for p in info.value.problems), info.value.problems

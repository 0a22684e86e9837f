"""The plan pipeline and its result file: scene -> graph -> search, end to end, and reading it back."""

from __future__ import annotations

import copy
import itertools
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robtest.bench.instances import random_scene
from robtest.errors import EmitError, PlanFileError, SceneError
from robtest.io import json_text
from robtest.plan import check_request, path_cost, plan_from_dict, plan_scene, read_plan, search_spec_with
from robtest.scene import load_scene, scene_from_dict
from robtest.scene.yamlsource import format_path
from robtest.solve import SOLVERS

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "robtest" / "examples"


@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_result_file_follows_the_contract(solver):
    scene = load_scene(EXAMPLES / "fig3.yaml")
    plan, graph = plan_scene(scene, solver=solver)
    data = plan.to_dict()
    assert data["robtest"] == 1 and data["scene"] == "fig3"
    assert data["status"] == "optimal"
    assert data["path"] == [w["name"] for w in data["waypoints"]]
    index = [scene.names.index(n) for n in data["path"]]
    assert data["cost"] == pytest.approx(path_cost(scene.cost, index), abs=1e-6)
    assert data["bound"] >= data["cost"] and data["gap"] == pytest.approx(0.0, abs=1e-9)
    assert data["graph"] == {"points": 6, "arcs": graph.n_arcs, "density": round(graph.density, 6)}
    for w, i in zip(data["waypoints"], index):
        assert w["at"] == pytest.approx(scene.points[i].at.tolist())
    assert set(data["time"]) == {"reach_s", "solve_s", "total_s"}


def test_both_solvers_agree_on_the_bundled_cell():
    scene = load_scene(EXAMPLES / "cell.yaml")
    costs = {name: plan_scene(scene, solver=name)[0].cost for name in sorted(SOLVERS)}
    assert len({round(c, 3) for c in costs.values()}) == 1, costs


def test_result_file_reads_back_as_the_same_plan():
    scene = load_scene(EXAMPLES / "cell.yaml")
    plan, _ = plan_scene(scene)
    data = plan.to_dict(deterministic=True)
    again = plan_from_dict(json.loads(json.dumps(data))).to_dict(deterministic=True)
    for key in ("scene", "status", "path", "waypoints", "program", "search", "check", "graph"):
        assert again[key] == data[key], key


def test_a_file_that_is_no_result_file_is_refused():
    with pytest.raises(PlanFileError, match="not a robtest result file"):
        plan_from_dict({"status": "optimal"})
    with pytest.raises(PlanFileError, match=r"waypoints\[0\]\.at: must be a list of 3 numbers, got a list of 2"):
        plan_from_dict({"robtest": 1, "status": "optimal", "waypoints": [{"name": "a", "at": [1, 2]}]})


def test_overrides_replace_the_scene_search_and_unknown_points_are_refused():
    scene = load_scene(EXAMPLES / "fig3.yaml")
    spec = search_spec_with(scene.search, start="p10", end="p60", time_limit_s=None)
    assert (spec.start, spec.end, spec.time_limit_s) == ("p10", "p60", scene.search.time_limit_s)
    plan, _ = plan_scene(scene, spec)
    assert plan.path[0] == "p10" and plan.path[-1] == "p60"
    with pytest.raises(SceneError, match=r"^search\.start: no point named 'p99'$"):
        plan_scene(scene, search_spec_with(scene.search, start="p99"))


def test_min_cost_out_of_reach_is_infeasible_and_has_no_path():
    scene = load_scene(EXAMPLES / "fig3.yaml")
    best = plan_scene(scene)[0].cost
    plan, _ = plan_scene(scene, search_spec_with(scene.search, min_cost=best + 1.0))
    assert plan.status == "infeasible" and plan.path == () and plan.cost is None


def test_time_contract_holds_end_to_end_on_300_points():
    scene = scene_from_dict(random_scene(300, 8, seed=4))
    limit = 3.0
    plan, graph = plan_scene(scene, search_spec_with(scene.search, time_limit_s=limit))
    assert plan.total_s <= limit + 0.5  # the contract, graph building and imports included
    assert plan.status in ("feasible", "optimal") and len(plan.path) > 2
    assert plan.bound >= plan.cost
    assert np.isfinite(graph.cost[graph.arcs]).all()


def test_deterministic_command_writes_the_same_bytes(tmp_path):
    outputs = []
    for k in range(2):
        out = tmp_path / f"plan{k}.json"
        subprocess.run(
            [sys.executable, "-m", "robtest", "plan", str(EXAMPLES / "cell.yaml"),
             "--deterministic", "--quiet", "--json", str(out)],
            check=True,
        )
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]
    assert json.loads(outputs[0])["time"] == {"reach_s": 0.0, "solve_s": 0.0, "total_s": 0.0}


# -- reading a result file back, as a scene is read -----------------------------------------


@pytest.fixture(scope="module")
def result() -> dict:
    """A result file using every field: orientations, a work object, thresholds, stats."""
    scene = scene_from_dict({
        "robtest": 1,
        "name": "rich",
        "workspace": {"sphere": {"center": [0, 0, 0], "radius": 1000}},
        "points": [
            {"name": "a", "at": [300, 0, 0], "orientation": [0, 0, 1, 0]},
            {"name": "b", "at": [0, 300, 0]},
            {"name": "c", "at": [-300, 0, 0], "orientation": [0.7071068, 0, 0.7071068, 0]},
            {"name": "d", "at": [0, -300, 50]},
        ],
        "search": {"start": "a", "time_limit": 2},
        "program": {"module": "m", "speed": 250, "zone": "z10", "tool": "t", "wobj": "w",
                    "acceleration": 1500},
        "check": {"max_deviation": 2.5, "max_delay": 0.3},
    })
    plan, _ = plan_scene(scene, solver="dfs")
    data = plan.to_dict()
    assert data["stats"] and data["program"]["wobj"] == "w" and data["check"]["max_delay"] == 0.3
    return data


def write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "plan.json"
    path.write_text(json_text(data), encoding="utf-8")
    return path


def test_a_result_file_reads_back_whole(tmp_path, result):
    plan = read_plan(write(tmp_path, result))
    again = plan.to_dict()
    assert json_text(again) == json_text(result)  # every field, the times and stats included


def test_problems_are_all_reported_with_their_lines(tmp_path, result):
    data = copy.deepcopy(result)
    data["search"]["min_cost"] = "abc"
    data["waypoints"][1]["at"] = [0, "x", 0]
    data["program"]["speed"] = "v2050"
    data["colour"] = "red"
    path = write(tmp_path, data)
    lines = path.read_text().splitlines()

    def line_of(text: str) -> int:
        return next(k for k, line in enumerate(lines, 1) if text in line)

    at_line = line_of('[0, "x", 0]')
    with pytest.raises(PlanFileError) as info:
        read_plan(path)
    assert info.value.problems == [
        f"{path}:{at_line}: waypoints[1].at[1]: must be a number, got 'x'",
        f"{path}:{line_of('speed')}: program.speed: must be a speeddata name or a number in mm/s, "
        "got 'v2050' (did you mean 'v200'?)",
        f"{path}:{line_of('min_cost')}: search.min_cost: must be a number, got 'abc'",
        f"{path}:{line_of('colour')}: colour: unknown key 'colour' (allowed: robtest, status, "
        "waypoints, scene, cost, bound, gap, path, arm, program, search, check, arm_setup, solver, graph, time, "
            "stats)",
    ]


@pytest.mark.parametrize("text, message", [
    ("", "not a robtest result file"),
    ("[1, 2]", "not a robtest result file"),
    ('{"robtest": 1, "status": "optimal",\n "waypoints": [}', r"plan\.json:2: invalid JSON"),
    ('{"robtest": 2, "status": "optimal", "waypoints": []}', "plan.json:1: robtest: unsupported result file version 2"),
    ('{"robtest": 1, "status": "optimal", "status": "unknown", "waypoints": []}', "plan.json:1: status: duplicate key"),
])
def test_a_file_that_is_not_a_result_file(tmp_path, text, message):
    path = tmp_path / "plan.json"
    path.write_text(text)
    with pytest.raises(PlanFileError, match=message):
        read_plan(path)


def test_unreadable_files_are_named(tmp_path):
    with pytest.raises(PlanFileError, match="none.json: no such file"):
        read_plan(tmp_path / "none.json")
    with pytest.raises(PlanFileError, match="is a folder"):
        read_plan(tmp_path)
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe\x00{")
    with pytest.raises(PlanFileError, match="not a UTF-8 text file"):
        read_plan(tmp_path / "bin.json")


def leaves(value, path=()):
    """Every path into ``value`` (mappings and lists included), the root excepted."""
    if path:
        yield path
    if isinstance(value, dict):
        for key, item in value.items():
            yield from leaves(item, path + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from leaves(item, path + (index,))


def replaced(data, path, value):
    out = copy.deepcopy(data)
    target = out
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    return out


#: Values put in place of each field in turn; the string is found on its line.
DAMAGES = {"text": "DAMAGED", "negative": -1, "boolean": True, "null": None, "list": [], "mapping": {}}


def at(data, path):
    for part in path:
        data = data[part]
    return data


def removed(data, path):
    out = copy.deepcopy(data)
    del at(out, path[:-1])[path[-1]]
    return out


@pytest.mark.slow
def test_every_field_damaged_in_turn_is_named_with_its_line_or_read_as_written(tmp_path, result):
    rejected = 0
    for path in leaves(result):
        for damage, value in DAMAGES.items():
            file = write(tmp_path, replaced(result, path, value))
            try:
                plan = read_plan(file)
            except PlanFileError as exc:
                text = str(exc)
                named = {format_path(path[:k]) for k in range(1, len(path) + 1)}
                if path[0] == "waypoints":
                    named.add("path")  # the result file repeats the waypoints' names there
                assert any(f": {n}: " in text or f": {n}[" in text for n in named), (path, damage, text)
                assert all(re.match(rf"{re.escape(str(file))}:\d+: ", p) for p in exc.problems), text
                if damage == "text" and f": {format_path(path)}: " in text:
                    line = next(k for k, l in enumerate(file.read_text().splitlines(), 1) if "DAMAGED" in l)
                    assert f"{file}:{line}: {format_path(path)}: " in text, (path, text)
                rejected += 1
                continue
            # accepted: the value is read as written, or (null, an empty list or mapping) as absent
            again = plan.to_dict()
            try:
                kept = at(again, path) == value
            except (KeyError, IndexError):
                kept = False
            if not kept:
                assert damage in ("null", "list", "mapping"), (format_path(path), damage)
                assert again == read_plan(write(tmp_path, removed(result, path))).to_dict(), path
    assert rejected > 300


JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-10**20, 10**20) | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_damage_is_a_located_message_or_a_plan(tmp_path, result, data):
    paths = list(leaves(result))
    damaged = copy.deepcopy(result)
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        try:
            damaged = replaced(damaged, path, data.draw(JSON))
        except (KeyError, IndexError, TypeError):
            continue  # an earlier damage removed the way there
    file = write(tmp_path, damaged)
    try:
        plan = read_plan(file)
    except PlanFileError as exc:
        assert all(p.startswith(f"{file}") for p in exc.problems), exc.problems
    else:
        json_text(plan.to_dict())  # what was accepted can be written again


def test_a_damaged_plan_through_simulate_is_status_2_with_the_field(tmp_path, result):
    data = copy.deepcopy(result)
    data["search"]["min_cost"] = "abc"
    file = write(tmp_path, data)
    done = subprocess.run([sys.executable, "-m", "robtest", "simulate", str(file), "-o",
                           str(tmp_path / "log.csv")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert re.fullmatch(rf"robtest simulate: {re.escape(str(file))}:\d+: search\.min_cost: "
                        r"must be a number, got 'abc'\n", done.stderr)
    assert not (tmp_path / "log.csv").exists()

# --- every check before the search, located ------------------------------------------

SETTINGS = "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n" \
           "points: [{name: a, at: [0, 0, 0]}, {name: b, at: [100, 0, 0]}]\nprogram:\n"

UNWRITABLE = [
    # (target, program section line, the message's start)
    ("urscript", "speed: vmax", "program.speed: vmax depends on the robot"),
    ("urscript", "module: def", "program.module: 'def' is not a URScript name"),
    ("urscript", "module: movel", "program.module: 'movel' is a name the program calls"),
    ("rapid", "module: main", "program.module: 'main' is also the routine main"),
    ("rapid", "module: MODULE", "program.module: 'MODULE' is not a RAPID identifier"),
    ("rapid", "module: pi", "program.module: 'pi' is a name RAPID predefines"),
    ("rapid", "wobj: robtest_trajectory", "program.wobj: 'robtest_trajectory' is also program.module"),
]


@pytest.mark.parametrize("target, setting, message", UNWRITABLE)
def test_what_a_target_cannot_write_is_refused_before_the_search_at_its_line(target, setting, message, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SETTINGS + f"  {setting}\n")
    scene = load_scene(path)
    with pytest.raises(SceneError) as info:
        check_request(scene, targets=(target,))
    assert info.value.problems == [f"{path}:5: {message}" + info.value.problems[0].split(message, 1)[1]]
    assert info.value.problems[0].endswith(f"(target {target})")
    other = ({"rapid", "urscript"} - {target}).pop()
    if setting != "module: movel":  # RAPID has its MoveL, ignoring case
        check_request(scene, targets=(other,))  # what one language cannot write, the other can


@pytest.mark.parametrize("target, setting, message", UNWRITABLE)
def test_the_emitter_refuses_the_same_setting_with_the_same_message(target, setting, message, tmp_path):
    from robtest.emit import get_emitter

    path = tmp_path / "s.yaml"
    path.write_text(SETTINGS + f"  {setting}\n")
    scene = load_scene(path)
    plan, _ = plan_scene(scene)
    with pytest.raises(EmitError, match="^" + re.escape(message)):
        get_emitter(target)(plan)


def test_the_plan_command_refuses_before_searching_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import robtest.plan as command  # the command imports it when it runs

    def no_search(*args, **kwargs):
        raise AssertionError("searched although the request was refused")

    monkeypatch.setattr(command, "plan_scene", no_search)
    (tmp_path / "s.yaml").write_text(SETTINGS + "  speed: vmax\n")
    from robtest.cli import main

    assert main(["plan", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 's.yaml'}:5: program.speed: vmax depends on the robot" in err
    assert not (tmp_path / "out").exists()
    # with RAPID only, vmax is fine: the search runs (and is stopped here: an internal error, 3)
    assert main(["plan", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "out"), "--target", "rapid", "-q"]) == 3
    assert "searched although the request was refused" in capsys.readouterr().err


def test_overrides_are_checked_and_named_without_a_line(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SETTINGS + "  speed: v100\n")
    scene = load_scene(path)
    with pytest.raises(SceneError) as info:
        check_request(scene, search_spec_with(scene.search, start="z", end="bb", min_cost=1e300))
    assert info.value.problems == [
        "search.start: no point named 'z'",
        "search.end: no point named 'bb' (did you mean 'b'?)",
        "search.min_cost: must be <= 1e+13 (the bound on costs), got 1e+300",
    ]


# --- a start equal to the end: a closed loop ----------------------------------------


def best_closed_loop(cost: np.ndarray, start: int) -> float | None:
    """The costliest cycle through ``start`` visiting every other point at most once, by enumeration."""
    others = [i for i in range(len(cost)) if i != start]
    best = None
    for size in range(1, len(others) + 1):
        for middle in itertools.permutations(others, size):
            cycle = (start, *middle, start)
            steps = [cost[a, b] for a, b in zip(cycle, cycle[1:])]
            if all(np.isfinite(steps)) and (best is None or sum(steps) > best):
                best = sum(steps)
    return best


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_a_start_equal_to_the_end_is_the_best_closed_loop(seed, solver):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    matrix = [[None if i == j or rng.random() < 0.3 else float(rng.integers(1, 100)) for j in range(n)]
              for i in range(n)]
    data = {
        "robtest": 1,
        "workspace": {"sphere": {"center": [0, 0, 0], "radius": 1000}},
        "points": [{"name": f"q{i}", "at": [10.0 * i, 0, 0]} for i in range(n)],
        "cost": {"matrix": matrix},
        "search": {"start": "q0", "end": "q0", "time_limit": 5},
    }
    scene = scene_from_dict(data)
    plan, graph = plan_scene(scene, solver=solver)
    expected = best_closed_loop(graph.cost, 0)
    if expected is None:
        assert plan.status == "infeasible" and plan.path == ()
        return
    assert plan.status == "optimal"
    assert plan.cost == pytest.approx(expected)
    assert plan.path[0] == plan.path[-1] == "q0" and "q0" not in plan.path[1:-1]
    assert len(set(plan.path[1:-1])) == len(plan.path) - 2 >= 1
    index = [scene.names.index(name) for name in plan.path]
    assert path_cost(scene.cost, index) == pytest.approx(expected)
    assert plan.graph_points == n  # the result names the scene's graph, not the split one


def test_an_arms_joints_and_configuration_read_back_as_written():
    data = {"robtest": 1, "status": "optimal", "arm": "abb_irb2400",
            "waypoints": [{"name": "a", "at": [900.0, 0.0, 800.0], "joints": [0.0, 10.5, -3.25, 181.0, 45.0, -370.0],
                           "config": [0, 2, -5, 1]},
                          {"name": "b", "at": [900.0, 100.0, 800.0], "joints": [6.3, 10.0, -3.0, 180.0, 44.0, -371.0],
                           "config": [0, 1, -5, 1]}]}
    plan = plan_from_dict(data)
    assert plan.arm == "abb_irb2400"
    assert plan.waypoints[0].joints == (0.0, 10.5, -3.25, 181.0, 45.0, -370.0)
    assert plan.waypoints[1].config == (0, 1, -5, 1)
    again = plan_from_dict(plan.to_dict())
    assert again.waypoints == plan.waypoints and again.arm == plan.arm
    # a plan without an arm writes neither key
    plain = plan_from_dict({"robtest": 1, "status": "optimal", "waypoints": [{"name": "a", "at": [0, 0, 0]}]})
    out = plain.to_dict()
    assert "arm" not in out and set(out["waypoints"][0]) == {"name", "at"}


@pytest.mark.parametrize("waypoint, message", [
    ({"joints": [1, 2, 3]}, "waypoints[0].joints: must be a list of 6 numbers"),
    ({"config": [0, 0.5, 1, 4]}, "waypoints[0].config[1]: must be an integer"),
    ({"config": "0,0,1,4"}, "waypoints[0].config: must be a list of 4 integers"),
])
def test_damaged_joints_or_configuration_are_located(waypoint, message):
    with pytest.raises(PlanFileError, match=re.escape(message)):
        plan_from_dict({"robtest": 1, "status": "optimal", "waypoints": [{"name": "a", "at": [0, 0, 0], **waypoint}]})


# --- plans with an arm ----------------------------------------------------------------------------

from dense_moves import follow  # noqa: E402

from oracle import best_loop_free_cost, enumerate_trajectories  # noqa: E402
from robtest.arm.kinematics import ArmKinematics, pose_matrices  # noqa: E402
from robtest.bench.kinematics import random_cell  # noqa: E402
from robtest.arm.kinematics import poses_from_matrices  # noqa: E402

ARM_CELL = EXAMPLES / "cell_irb2400.yaml"


def arm_cell(tmp_path, extra="", replace=()):
    text = ARM_CELL.read_text()
    for old, new in replace:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "cell.yaml"
    path.write_text(text + extra)
    return load_scene(path)


def dense_plan(scene, plan, n=1500):
    """Each move of ``plan`` followed densely by an independent IK from its waypoint's joints."""
    kin = ArmKinematics.of(scene.arm)
    w = plan.waypoints
    tcp = pose_matrices([p.at for p in w], [p.orientation for p in w])
    speed = float(scene.program.speed[1:]) if isinstance(scene.program.speed, str) else scene.program.speed
    return [follow(kin, tcp[k], tcp[k + 1], w[k].joints, scene.arm.margins, speed, 500, n=n)
            for k in range(len(w) - 1)]


@pytest.mark.parametrize("cost", ["distance", "joint_travel", "time"])
def test_the_bundled_arm_cell_plans_a_joint_path_inside_the_limits(cost, tmp_path):
    scene = arm_cell(tmp_path, replace=[("clearance: 20", f"clearance: 20\ncost: {cost}")])
    plan, graph = plan_scene(scene, deterministic=True)
    assert plan.status == "optimal" and len(plan.path) == len(scene.points)  # every target, proved best
    assert plan.arm == "abb_irb2400" and plan.arm_setup is scene.arm
    kin = ArmKinematics.of(scene.arm)
    joints = np.array([w.joints for w in plan.waypoints])
    assert np.array_equal(np.array([w.config for w in plan.waypoints]), kin.confdata(joints))
    moves = dense_plan(scene, plan)
    whole = [moves[0].joints[0]]
    for k, d in enumerate(moves):
        # an independent IK, followed by continuity from the waypoint's joints: nothing outside the
        # limits with their margin, no singularity margin crossed, no joint beyond its speed
        assert not d.lost and d.jump < 5, k
        assert min(d.limit, d.shoulder, d.elbow, d.wrist) >= -1e-6, k
        assert d.rate <= 1.03, k
        assert np.allclose(d.joints[-1], joints[k + 1], atol=1e-3), k
        whole.extend(d.joints[1:])
    whole = np.array(whole)
    arm, margin = scene.arm.arm, scene.arm.margins.joint_deg
    # axis 1 over the whole trajectory, unwrapped by continuity: within its limits (no winding)
    assert whole[:, 0].min() >= arm.lower_deg[0] + margin - 1e-6
    assert whole[:, 0].max() <= arm.upper_deg[0] - margin + 1e-6
    assert np.all(whole >= arm.lower_deg + margin - 1e-6) and np.all(whole <= arm.upper_deg - margin + 1e-6)
    if cost == "joint_travel":  # recomputed from the dense path: the joints' total variation
        travel = sum(np.abs(np.diff(d.joints, axis=0)).sum() for d in moves)
        assert plan.cost == pytest.approx(travel, rel=2e-3)
    if cost == "time":  # the trapezoid of each move at v500 and 2000 mm/s^2 (nothing slows these)
        expected = 0.0
        for k in range(len(plan.waypoints) - 1):
            a, b = np.array(plan.waypoints[k].at), np.array(plan.waypoints[k + 1].at)
            qa, qb = (np.array(plan.waypoints[i].orientation) for i in (k, k + 1))
            turn = 2 * np.degrees(np.arccos(min(1.0, abs(float(qa @ qb)))))
            length = 500 * max(np.linalg.norm(b - a) / 500, turn / 500)
            expected += length / 500 + 500 / 2000 if length >= 500**2 / 2000 else 2 * np.sqrt(length / 2000)
        assert plan.cost == pytest.approx(expected, rel=1e-6)


def small_arm_scene(n, seed, **extra):
    """n reachable points of the bench's random cell of an IRB 2400."""
    from robtest.arm.catalog import arm_by_name
    from robtest.arm.model import Margins
    from robtest.arm.reach import branch_reasons

    poses = random_cell(4 * n, seed)
    reasons = branch_reasons(ArmKinematics(arm_by_name("abb_irb2400")), poses, Margins())
    poses = poses[[any(r is None for r in row) for row in reasons]][:n]
    at, q = poses_from_matrices(poses)
    data = {"robtest": 1, "workspace": {"sphere": {"center": [0, 0, 600], "radius": 3000}},
            "points": [{"name": f"p{i}", "at": a.tolist(), "orientation": o.tolist()} for i, (a, o) in
                       enumerate(zip(at, q))],
            "arm": "abb_irb2400", "program": {"speed": 500}, **extra}
    return scene_from_dict(data)


@pytest.mark.parametrize("solver", sorted(SOLVERS))
@pytest.mark.parametrize("seed, cost, search", [
    (1, "distance", {}),
    (2, "joint_travel", {}),
    (3, "distance", {"start": "p0"}),
    (4, "time", {"start": "p1", "end": "p3"}),
    (5, "joint_travel", {"start": "p2", "end": "p2"}),
])
def test_grouped_plans_are_the_best_node_paths(solver, seed, cost, search):
    scene = small_arm_scene(6, seed, cost=cost, search={"time_limit": 20, **search})
    plan, graph = plan_scene(scene, solver=solver, deterministic=True)
    names = scene.names
    start = None if "start" not in search else names.index(search["start"])
    end = None if "end" not in search else names.index(search["end"])
    best = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    if not np.isfinite(best):
        assert plan.status == "infeasible"
        return
    assert plan.status == "optimal" and plan.cost == pytest.approx(best, rel=1e-9, abs=1e-6)
    assert graph.grouped and graph.n > graph.n_points  # several configurations per point


@pytest.mark.slow
def test_grouped_plans_with_two_visits_are_the_best_by_enumeration():
    scene = small_arm_scene(4, 7, search={"time_limit": 30, "max_visits": 2})
    plan, graph = plan_scene(scene, deterministic=True)
    best = max(c for _, c in enumerate_trajectories(graph.cost, max_visits=2, groups=graph.groups))
    assert plan.status == "optimal" and plan.cost == pytest.approx(best, rel=1e-9)


def test_an_arm_plans_result_file_is_enough_to_read_the_arm_again(tmp_path):
    scene = arm_cell(tmp_path)
    plan, _ = plan_scene(scene, deterministic=True)
    data = json.loads(json_text(plan.to_dict(deterministic=True)))
    assert data["arm"] == "abb_irb2400" and data["arm_setup"]["arm"] == "abb_irb2400"
    assert data["arm_setup"]["tool"] == {"at": [40.0, 0.0, 330.0], "orientation": [0.984808, 0.0, 0.173648, 0.0]}
    assert data["arm_setup"]["kinematics"] == {"joint_margin": 2.0, "wrist_margin": 5.0, "shoulder_margin": 100.0,
                                               "elbow_margin": 5.0, "joint_speed": "block"}
    again = plan_from_dict(data)
    assert json_text(again.to_dict(deterministic=True)) == json_text(data)
    assert again.arm_setup.arm.name == "abb_irb2400" and again.arm_setup.margins == scene.arm.margins
    assert np.allclose(again.arm_setup.tool.matrix, scene.arm.tool.matrix, atol=1e-6)


def test_an_inline_arm_is_written_whole(tmp_path):
    inline = ("arm:\n  name: my2400\n  opw: {a1: 100, a2: -135, b: 0, c1: 615, c2: 705, c3: 755, c4: 85}\n"
              "  offsets: [0, 0, -90, 0, 0, 0]\n"
              "  limits: {lower: [-180, -100, -60, -200, -120, -400], upper: [180, 110, 65, 200, 120, 400]}\n"
              "  speeds: [150, 150, 150, 360, 360, 450]\n  accelerations: [500, 500, 500, 900, 900, 1200]\n")
    scene = arm_cell(tmp_path, replace=[("arm: abb_irb2400\n", inline)])
    plan, _ = plan_scene(scene, deterministic=True)
    data = json.loads(json_text(plan.to_dict()))
    assert data["arm"] == "my2400" and data["arm_setup"]["arm"]["opw"]["c3"] == 755.0
    arm = plan_from_dict(data).arm_setup.arm
    assert arm.name == "my2400" and arm.opw == scene.arm.arm.opw
    for key in ("offsets_deg", "lower_deg", "upper_deg", "max_speed_dps", "max_accel_dps2"):
        assert np.array_equal(getattr(arm, key), getattr(scene.arm.arm, key)), key


@pytest.mark.parametrize("change, message", [
    (lambda d: d["arm_setup"].update(arm="abb_irb240"), "arm_setup.arm: unknown arm 'abb_irb240'"),
    (lambda d: d["arm_setup"].update(arm="abb_irb120_3_58"),
     "arm_setup.arm: names the arm 'abb_irb120_3_58', the result's arm is 'abb_irb2400'"),
    (lambda d: d["arm_setup"]["kinematics"].update(wrist_margin=-1), "arm_setup.kinematics.wrist_margin: must be >= 0"),
    (lambda d: d["arm_setup"].pop("arm"), "arm_setup.arm: required, missing"),
    (lambda d: d["waypoints"][2].pop("joints"), "arm_setup: with an arm every waypoint has its joints; waypoint 2"),
])
def test_a_damaged_arm_setup_is_located(change, message, tmp_path):
    plan, _ = plan_scene(arm_cell(tmp_path), deterministic=True)
    data = json.loads(json_text(plan.to_dict()))
    change(data)
    with pytest.raises(PlanFileError) as info:
        plan_from_dict(data)
    assert any(message in p for p in info.value.problems), info.value.problems


@pytest.mark.parametrize("cost", ["joint_travel", "time"])
def test_a_directed_configuration_graph_is_searched_as_directed(cost):
    from robtest.graph.arm import ArcFilter
    from robtest.graph.build import build_graph

    scene = small_arm_scene(6, 11, cost=cost, search={"time_limit": 20})

    def one_way(batch):  # moves towards a lower point index are refused (as a one-way cell would)
        points = batch.graph_nodes.point
        return np.where(points[batch.target] < points[batch.source], 0, -1)

    graph = build_graph(scene, arc_filters=[ArcFilter(("one way",), one_way)])
    assert not graph.symmetric and graph.n_arcs > 0
    plan, _ = plan_scene(scene, graph=graph, deterministic=True)
    best = best_loop_free_cost(graph.cost, groups=graph.groups)
    assert plan.status == "optimal" and plan.cost == pytest.approx(best, rel=1e-9)
    index = [scene.names.index(n) for n in plan.path]
    assert index == sorted(index)  # only moves up the point order

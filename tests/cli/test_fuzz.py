"""Fuzzing the commands: whatever the command line, log or result file, the exit contract holds.

Each example runs ``robtest`` in this process (as ``python -m robtest`` would,
argparse's exits included) in a fresh output folder that holds files of the
user's, and asserts only the contract: status 0, 1 or 2 (never 3, never a
traceback), no temporary file left, nothing written on status 2, the user's
files untouched unless ``--force`` asked, every new file complete and in its
folder's manifest, the inputs never changed. The budget is hypothesis's
profile: 15 examples a target in the normal suite, 10,000 with ``make fuzz``
(``ROBTEST_HYPOTHESIS_PROFILE=fuzz``, tests/conftest.py). ``demo`` and
``bench`` are left out: their work is long by design and takes no input file.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_strategies import command_lines, damaged_logs, damaged_meshes, damaged_results
from processes import DATA, EXAMPLES
from robtest.cli import main
from robtest.io import MANIFEST_NAME, TEMP_SUFFIX

pytestmark = pytest.mark.fuzz

_FUZZING = os.environ.get("ROBTEST_HYPOTHESIS_PROFILE") == "fuzz"
_FUZZ = settings() if _FUZZING else settings(
    max_examples=15, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

#: The user's own files in every output folder (name -> bytes).
FOREIGN = {"foreign.txt": b"the user's notes\n", "foreign.json": b'{"mine": true}\n'}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Every input file the strategies name, valid and damaged (see fuzz_strategies)."""
    from robtest.bench.instances import random_scene, scene_yaml

    d = tmp_path_factory.mktemp("inputs")
    shutil.copy(EXAMPLES / "fig3.yaml", d / "fig3.yaml")
    shutil.copy(EXAMPLES / "cell.yaml", d / "cell.yaml")
    (d / "small.yaml").write_text(scene_yaml(random_scene(12, 3, seed=1)))
    (d / "bad.yaml").write_text((EXAMPLES / "fig3.yaml").read_text().replace("radius: 600", "radius: -5"))
    (d / "empty.yaml").write_text("")
    (d / "binary.yaml").write_bytes(bytes(range(256)))
    shutil.copy(DATA / "logs" / "plan-square.json", d / "plan.json")
    assert _run(["plan", str(d / "fig3.yaml"), "--solver", "dfs", "--json", str(d / "fig3-plan.json")])[0] == 0
    result = json.loads((d / "plan.json").read_text())
    (d / "interrupted.json").write_text(json.dumps({**result, "status": "feasible", "interrupted": True}))
    (d / "damaged.json").write_text(json.dumps({**result, "search": {"min_cost": "abc"}}))
    (d / "truncated.json").write_text((d / "plan.json").read_text()[:200])
    (d / "list.json").write_text("[1, 2]")
    assert _run(["graph", str(d / "fig3.yaml"), "--json", str(d / "graph.json")])[0] == 0
    assert _run(["simulate", str(d / "plan.json"), "-o", str(d / "pass.csv")])[0] == 0
    assert _run(["simulate", str(d / "plan.json"), "-o", str(d / "fail.csv"), "--fault", "miss:2"])[0] == 0
    shutil.copy(DATA / "logs" / "ur-rtde-record.csv", d / "rtde.csv")
    shutil.copy(DATA / "logs" / "abb-rapid-logger.txt", d / "abb.txt")
    shutil.copy(DATA / "logs" / "generic-semicolon-m-ms.csv", d / "semicolon.csv")
    _arm_and_mesh_inputs(d)
    (d / "bad.csv").write_text("t,x,y\n0,0,0\n")
    (d / "empty.csv").write_text("")
    (d / MANIFEST_NAME).unlink(missing_ok=True)  # nothing here is robtest's: all are inputs
    return d


def _arm_and_mesh_inputs(d: Path) -> None:
    """The arm's scenes, plans and joint logs; mesh zone scenes with whole and damaged files."""
    import trimesh

    shutil.copy(EXAMPLES / "cell_irb2400.yaml", d / "arm.yaml")
    shutil.copy(DATA / "scenes" / "kuka_cell.yaml", d / "kuka.yaml")
    assert _run(["plan", str(d / "arm.yaml"), "-q", "--json", str(d / "arm-plan.json")])[0] == 0
    arm = json.loads((d / "arm-plan.json").read_text())
    arm["waypoints"][1]["joints"] = [0, 1, 2]
    (d / "arm-damaged.json").write_text(json.dumps(arm))
    assert _run(["simulate", str(d / "arm-plan.json"), "-o", str(d / "joints.csv")])[0] == 0
    assert _run(["simulate", str(d / "arm-plan.json"), "-o", str(d / "joints-fail.csv"),
                 "--fault", "joint-offset:2:3"])[0] == 0
    shutil.copy(DATA / "logs" / "abb-joints-only.txt", d / "abb-joints.txt")
    shutil.copy(DATA / "logs" / "abb-motion-program-exec.csv", d / "mpe.csv")
    stl = trimesh.creation.box(extents=(100, 100, 100)).export(file_type="stl")
    (d / "box.stl").write_bytes(stl)
    (d / "box-truncated.stl").write_bytes(stl[: len(stl) // 2])
    (d / "box-garbage.stl").write_bytes(b"solid x\nfacet normal 0 0 nan\nouter loop\nvertex 1 2\n")
    fig3 = (EXAMPLES / "fig3.yaml").read_text()
    for name, file in [("mesh", "box.stl"), ("mesh-truncated", "box-truncated.stl"),
                       ("mesh-garbage", "box-garbage.stl"), ("mesh-missing", "no-such.stl"),
                       ("mesh-device", "/dev/zero")]:
        zone = f"  - name: part\n    mesh: {{file: {file}, pose: {{at: [0, 300, 300]}}}}\n"
        (d / f"{name}.yaml").write_text(fig3.replace("zones:\n", "zones:\n" + zone))


def _run(argv: list[str]) -> tuple[int, str, str]:
    """``robtest ARGV`` in this process: (status, stdout, stderr), argparse's exits as statuses."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    return status, out.getvalue(), err.getvalue()


def _digests(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _fill(words: list[str], inputs: Path, out: Path) -> list[str]:
    filled = [w.replace("{in}", str(inputs)).replace("{out}", str(out)) for w in words]
    first_input = next((w for w in filled if w.startswith(str(inputs) + os.sep)), str(out / "none"))
    return [first_input if w == "@input" else w for w in filled]


def check_contract(argv: list[str], inputs: Path) -> int:
    """Run ``argv`` (templates) in a fresh output folder and assert the contract; the status."""
    before_inputs = _digests(inputs)
    with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp:
        out = Path(tmp)
        for name, data in FOREIGN.items():
            (out / name).write_bytes(data)
        (out / "foreign_dir").mkdir()
        before = _digests(out)
        filled = _fill(argv, inputs, out)
        with contextlib.chdir(out):  # a relative output path lands in the output folder, never here
            status, stdout, stderr = _run(filled)
        assert status in (0, 1, 2), (filled, status, stderr)
        assert "Traceback" not in stderr and "internal error" not in stderr, (filled, stderr)
        after = _digests(out)
        assert not [p for p in out.rglob("*") if p.name.endswith(TEMP_SUFFIX)], filled
        if status == 2:
            assert after == before, (filled, stderr)  # a refusal writes nothing
        if "--force" not in filled:
            assert all(after.get(name) == digest for name, digest in before.items()), (filled, stderr)
        for name, digest in after.items():
            if name in before and before[name] == digest:
                continue
            path = out / name
            manifest = json.loads((path.parent / MANIFEST_NAME).read_text()) if path.name != MANIFEST_NAME \
                else None
            if manifest is not None:  # every new file is robtest's, complete, as its manifest says
                assert manifest["files"].get(path.name) == digest, (filled, name)
    assert _digests(inputs) == before_inputs, filled  # an input is never written
    return status


@pytest.mark.parametrize("command", ["graph", "plan", "suite", "simulate", "check", "random", "report"])
def test_every_command_line_keeps_the_exit_contract(inputs, command):
    if command == "report":
        pytest.importorskip("plotly")

    @_FUZZ
    @given(command_lines(command))
    def run(argv):
        check_contract(argv, inputs)

    run()


def _valid_logs() -> dict[str, bytes]:
    """Every log format robtest reads, as recorded (tests/data/logs) and as simulated."""
    from robtest.check import parse_fault, simulate
    from robtest.check.trace import csv_from_trace
    from robtest.plan import read_plan

    logs = {name: (DATA / "logs" / name).read_bytes() for name in (
        "ur-rtde-record.csv", "abb-rapid-logger.txt", "generic-semicolon-m-ms.csv",
        "ur-rtde-joints-only.csv", "abb-joints-only.txt", "abb-motion-program-exec.csv")}
    plan = read_plan(DATA / "logs" / "plan-square.json")
    logs["pass.csv"] = csv_from_trace(simulate(plan)).encode()
    logs["fail.csv"] = csv_from_trace(simulate(plan, [parse_fault("miss:2")])).encode()
    return logs


@_FUZZ
@given(damaged_logs(_valid_logs()))
def test_a_damaged_log_is_judged_or_refused(inputs, log):
    name, data = log
    with tempfile.TemporaryDirectory(prefix="fuzz-log-") as tmp:
        path = Path(tmp) / name
        path.write_bytes(data)
        check_contract(["check", "{in}/plan.json", str(path), "--json", "{out}/r.json",
                        "--junit", "{out}/r.xml"], inputs)


@_FUZZ
@given(damaged_results({"square": json.loads((DATA / "logs" / "plan-square.json").read_text())}))
def test_a_damaged_result_file_is_read_or_refused(inputs, result):
    from robtest.emit import EMITTERS, get_emitter
    from robtest.errors import EmitError, PlanFileError
    from robtest.plan import read_plan

    name, data = result
    with tempfile.TemporaryDirectory(prefix="fuzz-plan-") as tmp:
        path = Path(tmp) / f"{name}.json"
        path.write_bytes(data)
        try:
            plan = read_plan(path)
        except PlanFileError as exc:  # refused: every problem located in the file
            assert all(p.startswith(str(path)) for p in exc.problems), exc.problems
            plan = None
        if plan is not None:
            for target in EMITTERS:  # a plan that reads is a program, or a named refusal
                try:
                    get_emitter(target)(plan)
                except EmitError:
                    pass
        check_contract(["simulate", str(path), "-o", "{out}/log.csv", "--period-ms", "50"], inputs)
        check_contract(["check", str(path), "{in}/pass.csv", "--json", "{out}/r.json"], inputs)


def _valid_meshes() -> dict[str, bytes]:
    """A watertight box as binary STL, ASCII STL and OBJ (millimetres)."""
    import trimesh

    box = trimesh.creation.box(extents=(100, 100, 100))
    return {"box.stl": box.export(file_type="stl"),
            "ascii.stl": box.export(file_type="stl_ascii").encode(),
            "box.obj": box.export(file_type="obj").encode()}


@_FUZZ
@given(damaged_meshes(_valid_meshes()))
def test_a_scene_with_a_damaged_mesh_zone_is_built_or_refused_at_its_file(inputs, mesh):
    name, data = mesh
    with tempfile.TemporaryDirectory(prefix="fuzz-mesh-") as tmp:
        folder = Path(tmp)
        (folder / name).write_bytes(data)
        zone = f"  - name: part\n    mesh: {{file: {name}, pose: {{at: [0, 300, 300]}}}}\n"
        scene = folder / "mesh.yaml"
        scene.write_text((EXAMPLES / "fig3.yaml").read_text().replace("zones:\n", "zones:\n" + zone))
        status, _, stderr = _run(["graph", str(scene)])
        assert status in (0, 2) and "Traceback" not in stderr, stderr
        if status == 2:  # located at the scene's mesh line
            assert f"{scene}:9: zones[0].mesh" in stderr, stderr
        check_contract(["plan", str(scene), "--solver", "dfs", "--time-limit", "0.3", "-q", "-o", "{out}/run",
                        "--target", "rapid,abb_mpe"], inputs)


@_FUZZ
@given(st.data())
def test_a_damaged_joint_log_is_judged_or_refused_through_the_plans_arm(inputs, data):
    logs = {name: (inputs / name).read_bytes() for name in ("joints.csv", "joints-fail.csv")}
    name, log = data.draw(damaged_logs(logs))
    with tempfile.TemporaryDirectory(prefix="fuzz-joints-") as tmp:
        path = Path(tmp) / name
        path.write_bytes(log)
        check_contract(["check", "{in}/arm-plan.json", str(path), "--json", "{out}/r.json"], inputs)

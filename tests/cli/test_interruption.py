"""Ctrl-C and SIGTERM end a command with 130 and 143 and one line, never a traceback."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from processes import EXAMPLES

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")

# The command's run, replaced: says it is running, then works until stopped.
WAITING = """
import time
import robtest.cli.graph as command
def run(args):
    print("ready", flush=True)
    time.sleep(60)
command.run = run
"""

# A command that keeps its work: the first signal stops the work, the result is written.
KEEPING = """
import time
from pathlib import Path
import robtest.cli.graph as command
from robtest.interrupt import deferred_interruption, pending
def run(args):
    stopped = []
    with deferred_interruption(lambda: stopped.append(True)):
        print("ready", flush=True)
        while not stopped:
            time.sleep(0.01)
        Path(args.json).write_text(f"best so far, interrupted by signal {pending()}")
    return 0
command.run = run
"""


def start(prelude: str, *args) -> subprocess.Popen:
    script = f"import sys\n{prelude}\nfrom robtest.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    proc = subprocess.Popen([sys.executable, "-c", script, *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "ready\n"
    return proc


def ended(proc: subprocess.Popen) -> tuple[int, str]:
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


@pytest.mark.parametrize("signum, status, line", [
    (signal.SIGINT, 130, "robtest graph: interrupted\n"),
    (signal.SIGTERM, 143, "robtest graph: terminated\n"),
])
def test_a_signal_ends_the_command_with_its_status_and_one_line(signum, status, line):
    proc = start(WAITING, "graph", EXAMPLES / "fig3.yaml")
    proc.send_signal(signum)
    assert ended(proc) == (status, line)


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_command_that_defers_the_interruption_writes_its_work_first(tmp_path, signum, status):
    out = tmp_path / "best.txt"
    proc = start(KEEPING, "graph", EXAMPLES / "fig3.yaml", "--json", out)
    proc.send_signal(signum)
    code, err = ended(proc)
    assert code == status and "Traceback" not in err
    assert out.read_text() == f"best so far, interrupted by signal {int(signum)}"


def test_a_second_signal_stops_at_once_without_the_work(tmp_path):
    out = tmp_path / "best.txt"
    never_stops = KEEPING.replace("lambda: stopped.append(True)", "lambda: print('asked', flush=True)")
    proc = start(never_stops, "graph", EXAMPLES / "fig3.yaml", "--json", out)
    proc.send_signal(signal.SIGINT)
    assert proc.stdout.readline() == "asked\n"  # the first was taken as a request to stop
    proc.send_signal(signal.SIGINT)
    code, err = ended(proc)
    assert (code, err) == (130, "robtest graph: interrupted\n")
    assert not out.exists()


def handles_sigterm(pid: int) -> bool:
    """True once the process has a handler for SIGTERM (robtest installs it before any work)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    return False


@pytest.mark.slow
@pytest.mark.parametrize("signum, status, line", [
    (signal.SIGINT, 130, "robtest plan: interrupted\n"),
    (signal.SIGTERM, 143, "robtest plan: terminated\n"),
])
def test_a_real_search_interrupted_writes_its_best_so_far_then_ends(tmp_path, signum, status, line):
    from robtest.bench.instances import random_scene, scene_yaml

    scene = tmp_path / "cell.yaml"
    scene.write_text(scene_yaml(random_scene(60, 3, seed=2)))
    out = tmp_path / "plan.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "robtest", "plan", str(scene), "--solver", "dfs",
         "--time-limit", "15", "--json", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not handles_sigterm(proc.pid):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.01)
    time.sleep(1.0)  # into the search
    proc.send_signal(signum)
    code, err = ended(proc)
    assert (code, err.splitlines()[-1] + "\n") == (status, line)
    result = json.loads(out.read_text())
    assert result["interrupted"] is True and result["status"] in ("feasible", "optimal")
    assert result["bound"] >= result["cost"] > 0


# -- plan keeps its work: SIGINT or SIGTERM at a random moment of `plan -o DIR` --------------


def folder_state(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.exists() else {}


def complete_result(folder: Path, points: int) -> dict:
    """Check that ``folder`` holds one whole, consistent plan; return what it says."""
    import hashlib
    import json

    from robtest.emit import DEFAULT_TARGETS, program_files
    from robtest.io import MANIFEST_NAME
    from robtest.plan import read_plan

    plan = read_plan(folder / "plan.json")  # read back by robtest, validated like a scene
    assert plan.status in ("optimal", "feasible") and plan.path, plan.status
    assert plan.bound is not None and plan.bound >= plan.cost > 0  # with its proved bound
    result = json.loads((folder / "plan.json").read_text())
    module = plan.program.module
    programs = program_files(plan, DEFAULT_TARGETS)
    names = {"plan.json", "graph.json", "plan.png", *programs, MANIFEST_NAME}
    assert {p.name for p in folder.iterdir()} == names  # no temporary file, nothing missing
    for name, text in programs.items():  # the programs are this plan's
        assert (folder / name).read_text() == text, name
    graph = json.loads((folder / "graph.json").read_text())
    assert len(graph["points"]) == points
    assert len(graph["arcs"]) == plan.graph_arcs
    manifest = json.loads((folder / MANIFEST_NAME).read_text())
    assert "pending" not in manifest
    assert manifest["files"] == {n: hashlib.sha256((folder / n).read_bytes()).hexdigest()
                                 for n in names - {MANIFEST_NAME}}
    return result


@pytest.mark.slow
def test_sigint_at_a_random_moment_of_a_500_point_plan_leaves_nothing_or_a_whole_result(tmp_path):
    """20 tries: SIGINT (one or two, or SIGTERM) at a random moment from start-up to the last write."""
    import random

    from robtest.bench.instances import random_scene, scene_yaml

    scene = tmp_path / "cell.yaml"
    scene.write_text(scene_yaml(random_scene(500, 6, seed=5)))
    command = [sys.executable, "-m", "robtest", "plan", str(scene), "--time-limit", "3", "-q"]
    earlier = tmp_path / "earlier"  # an earlier whole result, to be replaced whole or kept whole
    done = subprocess.run([*command, "--solver", "dfs", "--time-limit", "1", "-o", str(earlier)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    complete_result(earlier, 500)
    rng = random.Random(11)
    outcomes = []
    for attempt in range(20):
        out = tmp_path / f"try{attempt}"
        if attempt % 2:
            shutil.copytree(earlier, out)
        before = folder_state(out)
        signum = signal.SIGTERM if attempt % 5 == 4 else signal.SIGINT
        twice = attempt % 3 == 2
        proc = subprocess.Popen([*command, "-o", str(out)], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while not handles_sigterm(proc.pid):
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.005)
        time.sleep(rng.uniform(0.0, 6.0))  # from reading the scene to writing the picture
        proc.send_signal(signum)
        if twice:
            time.sleep(rng.uniform(0.0, 0.3))
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        assert "Traceback" not in err, err
        assert proc.returncode in (0, 130, 143), (proc.returncode, err)
        after = folder_state(out)
        how = f"exit {proc.returncode}" + (", two signals" if twice else "")
        if after == before:
            outcomes.append(f"unchanged ({how})")
            continue
        result = complete_result(out, 500)
        if result.get("interrupted"):
            assert proc.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[signum] or twice
            outcomes.append(f"best so far, {result['status']} ({how})")
        else:
            outcomes.append(f"whole search, {result['status']} ({how})")
    print("outcomes:", *sorted(outcomes), sep="\n  ")
    assert len(outcomes) == 20


# -- signals in the write phase of `plan -o`: the folder's files are replaced together or not at all


def _signal_when(where: str, *signals: str) -> str:
    """A prelude that sends ``signals`` to the process itself at ``where`` of its writing."""
    kills = "".join(f"    os.kill(os.getpid(), signal.{s})\n" for s in signals)
    if where == "rename":  # while the files are renamed into place
        return ("import os, signal\nreal = os.replace\nsent = []\n"
                "def replace(src, dst):\n    if not sent and str(dst).endswith('plan.json'):\n"
                "        sent.append(1)\n" + kills.replace("    os.kill", "        os.kill")
                + "    real(src, dst)\nos.replace = replace\n")
    return ("import os, signal\nimport robtest.io as io\nreal = io._write_all\ncalls = []\n"  # temporaries
            "def write(fd, data):\n    calls.append(1)\n    if len(calls) == 2:\n"
            + kills.replace("    os.kill", "        os.kill") + "    real(fd, data)\nio._write_all = write\n")


@pytest.fixture
def earlier_plan(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "robtest", "plan", str(EXAMPLES / "fig3.yaml"), "--solver",
                           "dfs", "--start", "p10", "-q", "-o", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out


@pytest.mark.parametrize("where, signals, status, replaced", [
    ("rename", ["SIGTERM"], 143, True),               # held: every file replaced, then terminated
    ("rename", ["SIGTERM", "SIGINT"], 130, True),     # even a second signal waits for the renames
    ("temporaries", ["SIGTERM"], 143, True),          # the first asks to stop: the files are finished
    ("temporaries", ["SIGTERM", "SIGINT"], 130, False),  # the second stops at once: nothing replaced
])
def test_a_signal_while_plan_writes_replaces_its_files_together_or_not_at_all(
        earlier_plan, where, signals, status, replaced):
    from processes import robtest_with

    before = folder_state(earlier_plan)
    done = robtest_with(_signal_when(where, *signals), "plan", EXAMPLES / "fig3.yaml", "--solver", "dfs",
                        "--start", "p20", "-q", "-o", earlier_plan)
    assert done.returncode == status, done.stderr
    assert "Traceback" not in done.stderr
    after = folder_state(earlier_plan)
    if not replaced:
        assert after == before
        return
    result = complete_result(earlier_plan, 6)
    assert result["path"][0] == "p20"  # the new plan, with its own programs (complete_result checks them)

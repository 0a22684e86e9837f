"""Every command's files, through real processes: the user's files kept, robtest's replaced,
missing and read-only folders named, a full disk leaving nothing partial (issue 11)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from processes import DATA, EXAMPLES, robtest
from robtest.io import MANIFEST_NAME, TEMP_SUFFIX

PLAN = DATA / "logs" / "plan-square.json"
FIG3 = EXAMPLES / "fig3.yaml"
ARM_CELL = EXAMPLES / "cell_irb2400.yaml"
KUKA = DATA / "scenes" / "kuka_cell.yaml"
FANUC = DATA / "scenes" / "fanuc_cell.yaml"


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    shutil.copy(PLAN, d / "plan.json")
    assert robtest("simulate", d / "plan.json", "-o", d / "log.csv").returncode == 0
    assert robtest("plan", ARM_CELL, "-q", "--json", d / "arm-plan.json").returncode == 0
    return d


# command -> (arguments with {i} the inputs and {o} the output folder, the files it writes there)
COMMANDS = {
    "graph --json": (["graph", FIG3, "--json", "{o}/graph.json"], ["graph.json"]),
    "plan --json": (["plan", FIG3, "--solver", "dfs", "--json", "{o}/plan.json"], ["plan.json"]),
    "plan -o": (["plan", FIG3, "--solver", "dfs", "-q", "-o", "{o}"], ["plan.png"]),
    "simulate -o": (["simulate", "{i}/plan.json", "-o", "{o}/log.csv"], ["log.csv"]),
    "check --junit": (["check", "{i}/plan.json", "{i}/log.csv", "--junit", "{o}/r.xml"], ["r.xml"]),
    "check --json": (["check", "{i}/plan.json", "{i}/log.csv", "--json", "{o}/r.json"], ["r.json"]),
    "check --plot": (["check", "{i}/plan.json", "{i}/log.csv", "--plot", "{o}/r.png"], ["r.png"]),
    "random -o": (["random", "-o", "{o}/scene.yaml"], ["scene.yaml"]),
    "graph --npz": (["graph", FIG3, "--npz", "{o}/g.npz"], ["g.npz"]),
    "graph --npz --json --plot": (["graph", FIG3, "--npz", "{o}/g.npz", "--json", "{o}/g.json", "--plot",
                                   "{o}/g.png"], ["g.npz", "g.json", "g.png"]),
    "graph arm --json": (["graph", ARM_CELL, "--json", "{o}/arm-graph.json"], ["arm-graph.json"]),
    "plan -o krl": (["plan", KUKA, "-q", "-o", "{o}", "--target", "krl"], ["kcell.src", "kcell.dat"]),
    "plan -o fanuc": (["plan", FANUC, "-q", "-o", "{o}", "--target", "fanuc"], ["fcell.ls"]),
    "plan -o abb_mpe": (["plan", ARM_CELL, "-q", "-o", "{o}", "--target", "rapid,abb_mpe"],
                        ["cell_stress.mod", "cell_stress_abb_mpe.py"]),
    "suite --json": (["suite", FIG3, "--time-limit", "2", "-q", "--json", "{o}/suite.json"], ["suite.json"]),
    "plan -o suite": (["suite", FIG3, "--time-limit", "2", "-q", "-o", "{o}"],
                      ["suite.json", "trajectory-1.json", "trajectories_test_suite.mod"]),
    "simulate --json": (["simulate", "{i}/plan.json", "-o", "{o}/log.csv", "--json", "{o}/sim.json"],
                        ["log.csv", "sim.json"]),
    "simulate arm": (["simulate", "{i}/arm-plan.json", "-o", "{o}/joints.csv", "--json", "{o}/arm.json"],
                     ["joints.csv", "arm.json"]),
    "demo -o": (["demo", "-o", "{o}"], ["plan.json"]),
}


def argv(case, inputs, out, *extra):
    args, _ = COMMANDS[case]
    return [str(a).format(i=inputs, o=out) for a in args] + list(extra)


def temporaries(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if p.name.endswith(TEMP_SUFFIX)]


@pytest.mark.parametrize("case", list(COMMANDS))
def test_a_users_file_is_kept_unless_forced_and_robtests_own_is_replaced(case, inputs, tmp_path):
    _, names = COMMANDS[case]
    for name in names:
        (tmp_path / name).write_bytes(b"the user's own\n")
    refused = robtest(*argv(case, inputs, tmp_path), cwd=tmp_path)
    assert refused.returncode == 2, refused.stderr
    assert "did not write" in refused.stderr and "--force" in refused.stderr
    assert str(tmp_path / names[0]) in refused.stderr and "Traceback" not in refused.stderr
    assert all((tmp_path / n).read_bytes() == b"the user's own\n" for n in names)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)  # nothing else written
    forced = robtest(*argv(case, inputs, tmp_path, "--force"), cwd=tmp_path)
    assert forced.returncode in (0, 1), forced.stderr  # check's verdict may be 1
    assert all((tmp_path / n).read_bytes() != b"the user's own\n" for n in names)
    again = robtest(*argv(case, inputs, tmp_path), cwd=tmp_path)  # robtest's now: no --force needed
    assert again.returncode == forced.returncode, again.stderr
    manifest = json.loads((tmp_path / MANIFEST_NAME).read_text())
    assert set(names) <= set(manifest["files"])
    assert temporaries(tmp_path) == []


@pytest.mark.parametrize("case", [c for c in COMMANDS if not c.startswith(("plan -o", "demo -o"))])
def test_a_missing_folder_is_named_with_status_2(case, inputs, tmp_path):
    missing = tmp_path / "no" / "such"
    done = robtest(*argv(case, inputs, missing), cwd=tmp_path)
    assert done.returncode == 2
    assert f"{missing}: no such folder (create it first)" in done.stderr
    assert "Traceback" not in done.stderr and list(tmp_path.iterdir()) == []


def test_an_output_folder_is_created(tmp_path):
    out = tmp_path / "new" / "out"
    done = robtest(*argv("plan -o", "", out))
    assert done.returncode == 0, done.stderr
    assert (out / "plan.json").is_file()


def test_an_output_over_an_input_is_refused_even_with_force(inputs, tmp_path):
    plan = tmp_path / "plan.json"
    shutil.copy(inputs / "plan.json", plan)
    for force in ([], ["--force"]):
        done = robtest("simulate", plan, "-o", plan, *force)
        assert done.returncode == 2 and "also an input" in done.stderr
    assert plan.read_bytes() == (inputs / "plan.json").read_bytes()


def test_a_device_is_never_replaced(inputs):
    done = robtest("simulate", inputs / "plan.json", "-o", "/dev/null", "--force")
    assert done.returncode == 2 and "not a regular file" in done.stderr
    assert Path("/dev/null").is_char_device()


# -- a full or read-only disk, for real: a small file system of this process's own ---------

DRIVER = textwrap.dedent("""
    import json, subprocess, sys, hashlib
    from pathlib import Path
    mount, size, ro, steps = sys.argv[1], sys.argv[2], sys.argv[3] == "ro", json.loads(sys.argv[4])
    options = f"size={size}" + (",ro" if ro else "")
    subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", mount], check=True)
    results = []
    for step in steps:
        if step[0] == "fill":  # leave about step[1] bytes free
            free = Path(mount)
            import os
            st = os.statvfs(mount)
            room = st.f_bavail * st.f_frsize - int(step[1])
            with open(Path(mount) / "filler", "wb") as fh:
                fh.write(b"x" * max(room, 0))
            continue
        done = subprocess.run([sys.executable, "-m", "robtest", *step], capture_output=True, text=True)
        files = {str(p.relative_to(mount)): hashlib.sha256(p.read_bytes()).hexdigest()
                 for p in sorted(Path(mount).rglob("*")) if p.is_file() and p.name != "filler"}
        results.append({"status": done.returncode, "stderr": done.stderr, "files": files})
    print(json.dumps(results))
""")


def on_small_disk(tmp_path, size: str, steps, read_only=False):
    """Run robtest ``steps`` (argument lists, or ``["fill", bytes_left]``) on a tmpfs of ``size``."""
    if shutil.which("unshare") is None:
        pytest.skip("needs unshare(1) for a private file system")
    mount = tmp_path / "disk"
    mount.mkdir()
    steps = [[str(a).format(m=mount) for a in step] for step in steps]
    done = subprocess.run(["unshare", "-rm", sys.executable, "-c", DRIVER, str(mount), size,
                           "ro" if read_only else "rw", json.dumps(steps)],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0 and ("Operation not permitted" in done.stderr or "mount" in done.stderr):
        pytest.skip(f"cannot mount a private file system here: {done.stderr.strip()[:200]}")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.slow
def test_a_full_disk_leaves_the_folder_as_it_was(tmp_path):
    plan = ["plan", FIG3, "--solver", "dfs", "-q", "-o", "{m}/out"]
    first, full, fresh = on_small_disk(tmp_path, "1m", [
        plan,
        ["fill", 20_000],  # the next plan's picture does not fit
        [*plan, "--max-visits", "2"],
        ["plan", FIG3, "--solver", "dfs", "-q", "-o", "{m}/other"],
    ])
    assert first["status"] == 0, first["stderr"]
    assert len([f for f in first["files"] if not f.endswith(MANIFEST_NAME)]) == 5
    for failed in (full, fresh):
        assert failed["status"] == 2, failed["stderr"]
        assert "no space left on the device" in failed["stderr"]
        assert "nothing was written" in failed["stderr"] and "Traceback" not in failed["stderr"]
        assert failed["files"] == first["files"]  # every old file, byte for byte; nothing new


def test_a_read_only_file_system_is_named_with_status_2(tmp_path):
    results = on_small_disk(tmp_path, "64k", [
        ["random", "-o", "{m}/scene.yaml"],
        ["plan", FIG3, "--solver", "dfs", "-q", "-o", "{m}/out"],
        ["graph", FIG3, "--json", "{m}/graph.json"],
    ], read_only=True)
    for done in results:
        assert done["status"] == 2, done["stderr"]
        assert "read-only file system" in done["stderr"] and "Traceback" not in done["stderr"]
        assert done["files"] == {}


@pytest.mark.parametrize("args", [["graph", FIG3, "--plot", "{o}/a.out", "--npz", "{o}/a.out"],
                                  ["graph", FIG3, "--json", "{o}/a.out", "--plot", "{o}/./a.out"],
                                  ["plan", FIG3, "--solver", "dfs", "-q", "-o", "{o}", "--json", "{o}/plan.json"]])
def test_one_file_named_for_two_outputs_is_refused_before_the_work(args, tmp_path):
    """Found by the fuzzer (graph --plot X --npz X: the second entry replaced the first, status 3)."""
    done = robtest(*[str(a).format(o=tmp_path) for a in args])
    assert done.returncode == 2 and "named for two outputs of one command" in done.stderr, done.stderr
    assert list(tmp_path.iterdir()) == []

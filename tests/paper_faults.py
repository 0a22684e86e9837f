"""A ``bench paper`` run kind for tests only: the real one, after crashing or killing its worker.

Workers import this module (tests/ is on their path: they start from the test
process). Which runs fail, how and how many times is read from ``faults.json``
in the folder named by the environment variable :data:`FOLDER_VARIABLE`
(set before the cluster starts, so that its workers inherit it): ``{"round":
NAME, "faults": {"SIZE-SEED-METHOD": ["crash" | "die", TIMES]}}``. Attempts are
counted in marker files there, since the attempts of one run may happen in
different processes.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

from robtest.campaign.paper import execute
from robtest.campaign.kinds import RunKind

FOLDER_VARIABLE = "ROBTEST_TEST_PAPER_FAULTS"

#: What a test puts in robtest.campaign.paper.RUNNER.
RUNNER = "paper_faults:FAULTY"


def set_faults(folder: Path, round_name: str, faults: dict) -> None:
    """Make the runs named in ``faults`` fail from now on (a new ``round_name`` counts afresh)."""
    (folder / "faults.json").write_text(json.dumps({"round": round_name, "faults": faults}))


def _attempt(folder: Path, name: str) -> int:
    """Number of this attempt (1-based) of the run ``name``, counted in marker files."""
    k = 1
    while True:
        try:
            (folder / f"{name}.{k}").open("x").close()
            return k
        except FileExistsError:
            k += 1


def faulty(scene, settings):
    folder = Path(os.environ[FOLDER_VARIABLE])
    plan = json.loads((folder / "faults.json").read_text())
    name = f"{settings.size}-{settings.seed}-{settings.method}"
    if name in plan["faults"]:
        how, times = plan["faults"][name]
        if _attempt(folder, f"{plan['round']}.{name}") <= times:
            if how == "die":
                os.kill(os.getpid(), signal.SIGKILL)
            raise RuntimeError(f"crash of {name}")
    return execute(scene, settings)


FAULTY = RunKind("faulty", lambda f: None, faulty)

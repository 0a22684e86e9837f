"""Run kinds for campaign tests only: runs that crash, or kill their own worker, a set number of times.

Workers import this module (tests/ is on their path: they start from the test
process). Each counts its attempts in marker files, since the attempts of one
run may happen in different processes.
"""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path

from robtest.campaign.kinds import Outcome, RunKind
from robtest.scene.fields import Field


@dataclass(frozen=True)
class FaultSettings:
    """Fail the first ``times`` attempts of each scene's run; markers go in ``folder``."""

    times: int
    folder: str


def parse(f: Field) -> FaultSettings | None:
    if not f.mapping(required=("times", "folder")):
        return None
    times = f.at("times").integer(minimum=0)
    folder = f.at("folder").text()
    return None if times is None or folder is None else FaultSettings(times, folder)


def _attempt(scene, settings: FaultSettings) -> int:
    """Number of this attempt (1-based) of ``scene``'s run, counted in marker files."""
    folder = Path(settings.folder)
    folder.mkdir(parents=True, exist_ok=True)
    k = 1
    while True:
        try:
            (folder / f"{scene.name}.{k}").open("x").close()
            return k
        except FileExistsError:
            k += 1


def _done(scene) -> Outcome:
    return Outcome(status="built", cost=float(len(scene.points)), time_s=0.01,
                   files={"done.txt": f"{scene.name}\n"})


def crash(scene, settings: FaultSettings) -> Outcome:
    if _attempt(scene, settings) <= settings.times:
        raise RuntimeError(f"crash of {scene.name}")
    return _done(scene)


def die(scene, settings: FaultSettings) -> Outcome:
    if _attempt(scene, settings) <= settings.times:
        os.kill(os.getpid(), signal.SIGKILL)
    return _done(scene)


CRASH = RunKind("crash", parse, crash)
DIE = RunKind("die", parse, die)

#: What a test adds to robtest.campaign.kinds.RUN_KINDS.
KINDS = {"crash": "campaign_helpers:CRASH", "die": "campaign_helpers:DIE"}


def die_once_then(marker: str, fn):
    """``fn`` as a job function whose first call in all processes kills its worker."""

    def job(arg):
        try:
            Path(marker).open("x").close()
        except FileExistsError:
            return fn(arg)
        os.kill(os.getpid(), signal.SIGKILL)

    return job

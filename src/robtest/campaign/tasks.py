"""A campaign's runs as tasks: what each one runs on, its key, and the function a worker calls.

Contract: :func:`campaign_tasks` expands a campaign into one :class:`Task`
per scene x arm x run kind, in the file's order. A task's ``key`` is the
SHA-256 of its inputs: the scene's content hash (:func:`content_hash` of the
validated scene: every point, zone, cost and setting, wherever they were
read from, but not the file's name), the arm, the run kind, the settings'
hash and the robtest version; the same inputs give the same key on every
machine, and any change gives a new one. A scene that does not load gives
tasks that carry its error instead of a scene (keyed by the file's bytes).

:func:`execute_task` is what a worker runs: a plain function of the task
(the scene travels in it, so workers need no access to the campaign's
files), returning an :class:`~robtest.campaign.kinds.Outcome`, never raising
for a bad input (a :class:`~robtest.errors.RobtestError` becomes a failed
outcome marked ``final``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import socket
import struct
import time
from dataclasses import dataclass
from pathlib import PurePosixPath

import numpy as np

from .. import __version__
from ..errors import RobtestError
from ..scene.model import Scene
from .arms import apply_arm
from .kinds import FAILED, RUN_KINDS, Outcome, run_kind_at

__all__ = ["Task", "campaign_tasks", "execute_task", "content_hash", "settings_json", "task_key"]


@dataclass(frozen=True, eq=False)
class Task:
    """One run of a campaign.

    ``label`` names the scene in the campaign (its file relative to the
    campaign file, or ``random-N-K-S``), ``scene_name`` the scene's own name,
    ``source`` where it comes from; ``runner`` the ``"module:attribute"`` of
    its run kind; ``scene`` is None when it did not load, ``load_error`` then
    says why. ``folder`` is the run's folder relative to the results folder.
    """

    key: str
    label: str
    scene_name: str
    source: str
    arm: str | None
    kind: str
    runner: str
    settings: object
    settings_json: str
    scene_hash: str
    settings_hash: str
    version: str
    scene: Scene | None
    load_error: str | None = None

    @property
    def folder(self) -> str:
        arm = f"{_slug(self.arm)}-" if self.arm else ""
        return str(PurePosixPath(_slug(self.label)) / f"{arm}{self.kind}-{self.key[:12]}")


def _slug(text: str) -> str:
    """A name safe as one folder name on every system.

    Examples
    --------
    >>> _slug("cells/a b.yaml")
    'cells-a_b.yaml'
    """
    text = text.replace("/", "-").replace("\\", "-").replace(" ", "_")
    text = re.sub(r"[^A-Za-z0-9._-]", "_", text).strip(".")
    return text[:80] or "scene"


#: Fields that say where a scene was read from (its file, the lines of its
#: values), not what it holds: two files of the same content are one scene.
_WHERE_NOT_WHAT = ("source", "lines")


def _feed(h, value) -> None:
    """Feed ``value`` to the hash ``h`` with its type, so that different values never collide."""
    if value is None or isinstance(value, (bool, int, str)):
        h.update(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, float):
        h.update(b"float:" + struct.pack("<d", value) + b";")
    elif isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        h.update(f"ndarray:{array.dtype.str}:{array.shape};".encode())
        h.update(array.tobytes())
    elif isinstance(value, np.generic):
        _feed(h, value.item())
    elif isinstance(value, (tuple, list)):
        h.update(f"{type(value).__name__}:{len(value)}[".encode())
        for item in value:
            _feed(h, item)
        h.update(b"]")
    elif isinstance(value, dict):
        h.update(f"dict:{len(value)}{{".encode())
        for key in sorted(value, key=repr):
            _feed(h, key)
            _feed(h, value[key])
        h.update(b"}")
    elif dataclasses.is_dataclass(value):
        h.update(f"{type(value).__name__}(".encode())
        for f in dataclasses.fields(value):
            if f.name in _WHERE_NOT_WHAT:
                continue
            _feed(h, f.name)
            _feed(h, getattr(value, f.name))
        h.update(b")")
    else:
        raise TypeError(f"cannot hash a {type(value).__name__}")


def content_hash(value) -> str:
    """SHA-256 of ``value``'s content: dataclasses, arrays, containers and scalars.

    Dataclass fields named ``source`` are left out (a scene's file name).

    Examples
    --------
    >>> import numpy as np
    >>> content_hash({"a": np.zeros(2)}) == content_hash({"a": np.zeros(2)})
    True
    >>> content_hash((1,)) == content_hash((1.0,))
    False
    """
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()


def settings_json(settings) -> str:
    """The settings as canonical JSON (sorted keys), as stored and hashed."""
    return json.dumps(dataclasses.asdict(settings), sort_keys=True, separators=(",", ":"))


def task_key(scene_hash: str, arm: str | None, kind: str, settings_hash: str, version: str = __version__) -> str:
    """The key of a run: SHA-256 of its inputs' hashes, arm, kind and robtest version."""
    text = json.dumps([scene_hash, arm, kind, settings_hash, version], separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def campaign_tasks(campaign) -> list[Task]:
    """Every run of ``campaign``: scenes x arms x run kinds, in the file's order.

    Each scene is loaded here, once (its content hash is part of the key);
    one that does not load gives tasks carrying its error.
    """
    tasks = []
    for source in campaign.scenes:
        try:
            scene = source.load()
            scene_hash, name, error = content_hash(scene), scene.name, None
        except RobtestError as exc:
            scene, error = None, str(exc)
            scene_hash = "unloadable:" + source.unreadable_hash()
            name = PurePosixPath(source.label).stem
        for arm in campaign.arms:
            for run in campaign.runs:
                text = settings_json(run.settings)
                settings_hash = hashlib.sha256(text.encode()).hexdigest()
                tasks.append(Task(
                    key=task_key(scene_hash, arm, run.kind, settings_hash),
                    label=source.label,
                    scene_name=name,
                    source=source.source,
                    arm=arm,
                    kind=run.kind,
                    runner=RUN_KINDS[run.kind],
                    settings=run.settings,
                    settings_json=text,
                    scene_hash=scene_hash,
                    settings_hash=settings_hash,
                    version=__version__,
                    scene=scene,
                    load_error=error,
                ))
    return tasks


def execute_task(task: Task) -> Outcome:
    """Run one task (in a worker): its run kind on its scene, with its arm.

    Returns
    -------
    Outcome
        With ``worker`` (host and process), ``started``/``finished`` (Unix
        time). A bad input gives ``status`` :data:`FAILED` with the message
        as ``error``; a crash raises (the caller retries it).
    """
    started = time.time()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    if task.scene is None:
        outcome = Outcome(status=FAILED, error=task.load_error)
    else:
        try:
            outcome = run_kind_at(task.runner).execute(apply_arm(task.scene, task.arm), task.settings)
        except RobtestError as exc:
            outcome = Outcome(status=FAILED, error=str(exc))
    return dataclasses.replace(outcome, worker=worker, started=started, finished=time.time())

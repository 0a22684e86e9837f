"""Everything ``robtest plan -o DIR`` writes, and writing it without harm.

Contract: :func:`plan_outputs` returns the files of one plan by name: the
result file ``plan.json``, the graph file ``graph.json``, one program per
target (``<module>.mod``, ``<module>.script``, ...; none when the plan has no
trajectory) and the picture ``plan.png``. :func:`output_dir_files` decides
where they go in a folder and refuses, before anything is written, to replace
a file robtest did not write there: the folder keeps a manifest
(:data:`MANIFEST_NAME`) of each file robtest wrote with its SHA-256, and a
file that is absent from it, or whose content changed since, is the user's;
``force`` replaces it anyway. Writing itself is :func:`robtest.io.write_outputs`
(all or nothing, atomic per file).
"""

from __future__ import annotations

import hashlib
import json
from contextlib import nullcontext
from pathlib import Path

from ..errors import OutputError
from ..graph.model import Graph
from ..io import json_text
from ..plan import Plan
from ..scene.model import Scene
from . import DEFAULT_TARGETS, get_emitter, program_file_names, program_files
from .options import GRAPH_NAME, MANIFEST_NAME, PICTURE_NAME, REPORT_NAME, RESULT_NAME, PictureOptions
from .picture import plan_picture

__all__ = [
    "plan_outputs",
    "output_dir_files",
    "output_names",
    "check_output_dir",
    "write_output_dir",
    "MANIFEST_NAME",
    "RESULT_NAME",
    "GRAPH_NAME",
    "PICTURE_NAME",
    "REPORT_NAME",
]



def plan_outputs(
    plan: Plan,
    graph: Graph,
    scene: Scene,
    targets=DEFAULT_TARGETS,
    deterministic: bool = False,
    picture: PictureOptions = PictureOptions(),
    steps=None,
) -> dict[str, str | bytes]:
    """The files of one plan, by file name, in the order they should be listed.

    Parameters
    ----------
    plan, graph, scene
        What :func:`robtest.plan.plan_scene` used and returned.
    targets : sequence of str
        Names in :data:`robtest.emit.EMITTERS`.
    deterministic : bool
        Zero the timings in the result file (byte-identical reruns).
    picture : PictureOptions
        What the picture names and draws (:mod:`.picture`).
    steps : callable, optional
        ``steps(name)`` gives a context manager entered around each step
        (``"files"``: the result file, graph file and programs; ``"drawing"``:
        the picture), for a caller that times or shows them.

    Returns
    -------
    dict
        File name -> text or PNG bytes. Programs are left out when the plan
        has no trajectory.

    Raises
    ------
    EmitError
        An unknown target, or a program setting that target cannot write.
    """
    emitters = [(target, get_emitter(target)) for target in targets]
    step = steps or (lambda name: nullcontext())
    with step("files"):
        files: dict[str, str | bytes] = {
            RESULT_NAME: json_text(plan.to_dict(deterministic=deterministic)),
            GRAPH_NAME: json_text(graph.to_dict()),
        }
        files.update(program_files(plan, [target for target, _ in emitters]))
    with step("drawing"):
        files[PICTURE_NAME] = plan_picture(scene, graph, plan, picture)
    return files


def output_dir_files(directory: str | Path, files: dict[str, str | bytes],
                     force: bool = False) -> dict[Path, str | bytes]:
    """Where ``files`` go in ``directory``, with the updated manifest last.

    Parameters
    ----------
    directory : str or Path
        The output folder (created when written if missing).
    files : dict
        File name (no folders) -> content, as from :func:`plan_outputs`.
    force : bool
        Replace files robtest did not write (or that changed since).

    Returns
    -------
    dict
        Path -> content, ready for :func:`robtest.io.write_outputs`.

    Raises
    ------
    OutputError
        ``directory`` is a file, or (without ``force``) some files exist and
        are not robtest's: all of them are named, and nothing is written.
    """
    folder = Path(directory)
    check_output_dir(folder, files, force)
    manifest = _read_manifest(folder)
    kept = {name: digest for name, digest in manifest.items()
            if name not in files and (folder / name).is_file()}
    written = {name: _digest(_as_bytes(content)) for name, content in files.items()}
    new_manifest = {"robtest": 1, "files": dict(sorted({**kept, **written}.items()))}
    out: dict[Path, str | bytes] = {folder / name: content for name, content in files.items()}
    out[folder / MANIFEST_NAME] = json_text(new_manifest)
    return out


def output_names(module: str, targets=DEFAULT_TARGETS) -> list[str]:
    """Every file name :func:`plan_outputs` may return for a program ``module`` and ``targets``."""
    return [RESULT_NAME, GRAPH_NAME, *program_file_names(module, targets), PICTURE_NAME]


def check_output_dir(directory: str | Path, names, force: bool = False) -> None:
    """Raise unless every file of ``names`` in ``directory`` may be (re)written.

    Call it before a long search so that a refusal comes first; the check is
    repeated when the files are written.

    Raises
    ------
    OutputError
        ``directory`` is a file, or (without ``force``) some of ``names``
        exist and are not robtest's: all of them are named.
    """
    folder = Path(directory)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: exists and is not a folder")
    if force:
        return
    manifest = _read_manifest(folder)
    conflicts = []
    for name in names:
        path = folder / name
        if path.exists() and not (path.is_file() and manifest.get(name) == _digest(path.read_bytes())):
            conflicts.append(str(path))
    if conflicts:
        raise OutputError(
            "not overwriting files that robtest did not write (or that changed since): "
            + ", ".join(conflicts) + "; use --force to replace them"
        )


def write_output_dir(directory: str | Path, files: dict[str, str | bytes],
                     force: bool = False) -> list[Path]:
    """Write ``files`` into ``directory`` (see :func:`output_dir_files`).

    Returns
    -------
    list of Path
        The files written, the manifest left out.
    """
    from ..io import write_outputs

    written = write_outputs(output_dir_files(directory, files, force))
    return [p for p in written if p.name != MANIFEST_NAME]


def _read_manifest(folder: Path) -> dict[str, str]:
    """File name -> SHA-256 of what robtest wrote; empty when there is no usable manifest."""
    try:
        data = json.loads((folder / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}  # without a manifest nothing in the folder is known to be ours
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict):
        return {}
    return {str(k): v for k, v in files.items() if isinstance(v, str)}


def _as_bytes(content: str | bytes) -> bytes:
    return content.encode("utf-8") if isinstance(content, str) else content


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()

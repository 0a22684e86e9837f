"""Everything ``robtest plan -o DIR`` writes, and writing it without harm.

Contract: :func:`plan_outputs` returns the files of one plan by name: the
result file ``plan.json``, the graph file ``graph.json``, the programs of
each target (``<module>.mod``, ``<module>.script``, KRL's ``.src`` and
``.dat``, ...; none when the plan has no trajectory) and the picture
``plan.png``. :func:`write_output_dir` puts them
in a folder through :func:`robtest.io.write_outputs`: all or nothing, never
over a file robtest did not write there (the folder's manifest,
:data:`MANIFEST_NAME`, says which are robtest's) unless ``force``, and as one
set: the files of an earlier plan in that folder that this one does not
write (the programs of a trajectory that no longer exists) go with it.
:func:`check_output_dir` applies the same rules before a long search.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path

from ..graph.model import Graph
from ..io import Chunks, check_outputs, json_bytes, json_chunks, write_outputs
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
    "OUTPUT_SET",
]

#: The name under which a folder's manifest groups the files of one plan.
OUTPUT_SET = "plan"


def plan_outputs(
    plan: Plan,
    graph: Graph | None,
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
        What :func:`robtest.plan.plan_scene` used and returned (a graph of
        None: the result file alone).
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
        File name -> text, PNG bytes, or :class:`robtest.io.Chunks` (the
        graph file, made while it is written). Programs are left out when
        the plan has no trajectory.

    Raises
    ------
    EmitError
        An unknown target, or a program setting that target cannot write.
    """
    emitters = [(target, get_emitter(target)) for target in targets]
    step = steps or (lambda name: nullcontext())
    with step("files"):
        files: dict[str, str | bytes | Chunks] = {
            RESULT_NAME: json_bytes(plan.to_dict(deterministic=deterministic)),
        }
        if graph is None:  # the time ran out while building it: the result file says so
            return files
        files[GRAPH_NAME] = Chunks(lambda: json_chunks(graph.file_data()))  # made while written
        files.update(program_files(plan, [target for target, _ in emitters]))
    with step("drawing"):
        files[PICTURE_NAME] = plan_picture(scene, graph, plan, picture)
    return files


def output_dir_files(directory: str | Path, files: dict) -> dict[Path, object]:
    """Path in ``directory`` -> content, for each file name of ``files``."""
    folder = Path(directory)
    return {folder / name: content for name, content in files.items()}


def output_names(module: str, targets=DEFAULT_TARGETS) -> list[str]:
    """Every file name :func:`plan_outputs` may return for a program ``module`` and ``targets``."""
    return [RESULT_NAME, GRAPH_NAME, *program_file_names(module, targets), PICTURE_NAME]


def check_output_dir(directory: str | Path, names, force: bool = False, inputs=()) -> None:
    """Raise unless every file of ``names`` may be (re)written in ``directory``.

    Call it before a long search so that a refusal comes first; the check is
    repeated when the files are written.

    Raises
    ------
    OutputError
        ``directory`` is a file, or (without ``force``) some of ``names``
        exist and are not robtest's: all of them are named.
    """
    check_outputs(output_dir_files(directory, dict.fromkeys(names)), force=force,
                  folders=[directory], inputs=inputs)


def write_output_dir(directory: str | Path, files: dict, force: bool = False,
                     inputs=()) -> list[Path]:
    """Write ``files`` (name -> content) into ``directory`` as one set; the paths written.

    Raises
    ------
    OutputError
        A refusal (see :func:`check_output_dir`) or a file that could not be
        written: nothing was changed.
    """
    return write_outputs(output_dir_files(directory, files), force=force, folders=[directory],
                         inputs=inputs, output_set=OUTPUT_SET)

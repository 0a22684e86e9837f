"""Robot programs from a plan: one module per robot language.

Contract: an emitter is a function ``emit(plan)`` that returns the whole
program of a :class:`robtest.plan.Plan` with a non-empty path: its text, or,
for a language whose programs are several files (KUKA's ``.src`` and
``.dat``), a tuple of texts in the order of its suffixes (deterministic: the
same plan gives the same text), or raises :class:`~robtest.errors.EmitError`
saying which setting cannot be written. :data:`EMITTERS` maps a target name
(``--target``) to its emitter, imported only when used (the command line
lists the names without loading numpy), :data:`SUFFIXES` to the file name
suffix (or suffixes) its programs use and :data:`PROGRAM_CHECKS` to
``check(program, arm) -> [(path, message), ...]``: what of a scene's
``program`` section (and of its arm, an
:class:`~robtest.arm.model.ArmSetup` or None) that target cannot write,
found before any search (the emitter itself raises the first of them).
:func:`program_files` and :func:`program_file_names` name the files.
"""

from __future__ import annotations

from importlib import import_module
from typing import Callable

from ..errors import EmitError

__all__ = [
    "EMITTERS",
    "SUFFIXES",
    "PROGRAM_CHECKS",
    "DEFAULT_TARGETS",
    "VENDOR_TARGETS",
    "default_targets",
    "get_emitter",
    "get_program_check",
    "program_files",
    "program_file_names",
]

#: target name -> ``"module:function"`` of an ``emit(plan)``.
EMITTERS: dict[str, str] = {
    "rapid": "robtest.emit.rapid:emit_rapid",
    "urscript": "robtest.emit.urscript:emit_urscript",
    "krl": "robtest.emit.krl:emit_krl",
    "fanuc": "robtest.emit.fanuc:emit_fanuc",
    "abb_mpe": "robtest.emit.abb_mpe:emit_abb_mpe",
}

#: target name -> program file suffix, or suffixes for a program of several files.
SUFFIXES: dict[str, str | tuple[str, ...]] = {
    "rapid": ".mod",
    "urscript": ".script",
    "krl": (".src", ".dat"),
    "fanuc": ".ls",
    "abb_mpe": "_abb_mpe.py",
}

#: The targets ``robtest plan -o`` writes unless told otherwise, for a scene without an arm.
DEFAULT_TARGETS: tuple[str, ...] = ("rapid", "urscript")

#: The target written by default for an arm of each vendor (``Arm.vendor``).
VENDOR_TARGETS: dict[str, str] = {"ABB": "rapid", "Universal Robots": "urscript", "KUKA": "krl", "FANUC": "fanuc"}


def default_targets(arm_setup) -> tuple[str, ...]:
    """The targets ``plan -o`` writes unless told: the arm's vendor's language, else :data:`DEFAULT_TARGETS`.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.model import ArmSetup
    >>> default_targets(None), default_targets(ArmSetup(arm_by_name("kuka_kr16_2")))
    (('rapid', 'urscript'), ('krl',))
    """
    if arm_setup is None or arm_setup.arm.vendor not in VENDOR_TARGETS:
        return DEFAULT_TARGETS
    return (VENDOR_TARGETS[arm_setup.arm.vendor],)

#: target name -> ``"module:function"`` of a ``check(program, arm) -> [(path, message), ...]``
#: (empty: it can write every setting).
PROGRAM_CHECKS: dict[str, str] = {
    "rapid": "robtest.emit.rapid:check_program",
    "urscript": "robtest.emit.urscript:check_program",
    "krl": "robtest.emit.krl:check_program",
    "fanuc": "robtest.emit.fanuc:check_program",
    "abb_mpe": "robtest.emit.abb_mpe:check_program",
}


def _load(registry: dict[str, str], target: str) -> Callable:
    try:
        module, _, function = registry[target].partition(":")
    except (KeyError, TypeError):
        raise EmitError(f"unknown target {target!r} (known: {', '.join(sorted(EMITTERS))})") from None
    return getattr(import_module(module), function)


def get_emitter(target: str) -> Callable:
    """The emitter registered as ``target``.

    Raises
    ------
    EmitError
        No emitter has that name.
    """
    return _load(EMITTERS, target)


def get_program_check(target: str) -> Callable:
    """The ``check(program, arm)`` of the emitter registered as ``target`` (see :data:`PROGRAM_CHECKS`).

    Raises
    ------
    EmitError
        No emitter has that name.
    """
    return _load(PROGRAM_CHECKS, target)


def _suffixes(target: str) -> tuple[str, ...]:
    get_emitter(target)  # an unknown target is an EmitError here too
    suffix = SUFFIXES[target]
    return (suffix,) if isinstance(suffix, str) else suffix


def program_file_names(module: str, targets) -> list[str]:
    """The file names the programs of ``targets`` take for a program called ``module``.

    Examples
    --------
    >>> program_file_names("cell", ["rapid", "krl"])
    ['cell.mod', 'cell.src', 'cell.dat']
    """
    return [f"{module}{suffix}" for target in targets for suffix in _suffixes(target)]


def program_files(plan, targets) -> dict[str, str]:
    """The programs of ``plan`` for ``targets``, by file name (none without a trajectory).

    Raises
    ------
    EmitError
        An unknown target, or a setting a target cannot write.
    """
    files: dict[str, str] = {}
    if not plan.path:
        return files
    for target in targets:
        texts = get_emitter(target)(plan)
        texts = (texts,) if isinstance(texts, str) else tuple(texts)
        for suffix, text in zip(_suffixes(target), texts, strict=True):
            files[f"{plan.program.module}{suffix}"] = text
    return files

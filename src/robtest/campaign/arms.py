"""Arms in a campaign: the names a campaign may use, and a scene planned with one.

Contract: a campaign's ``arms:`` are names of the arm catalog
(:data:`ARM_CATALOG` names the function listing them); each scene runs once
per arm, the scene given to the run kind being ``apply_arm(scene, name)``
(:data:`ARM_APPLY`). Both are ``"module:function"`` entries imported on first
use: until a robtest version provides them, a campaign naming arms is
refused at validation with a located message, and nothing runs.
"""

from __future__ import annotations

from importlib import import_module

from ..scene.fields import Field, did_you_mean
from ..scene.model import Scene

__all__ = ["ARM_CATALOG", "ARM_APPLY", "arm_names", "check_arms", "apply_arm"]

#: ``"module:function"`` returning the catalog's arm names.
ARM_CATALOG = "robtest.arm.catalog:arm_names"

#: ``"module:function"`` ``(scene, name) -> Scene``: the scene planned with that arm.
ARM_APPLY = "robtest.arm.scene:scene_with_arm"


def _resolve(entry: str):
    """The function an entry names, or None when this robtest does not have it."""
    module, _, name = entry.partition(":")
    try:
        return getattr(import_module(module), name)
    except ModuleNotFoundError as exc:
        if exc.name is not None and module.startswith(exc.name):
            return None  # the module (or its package) is not there: not in this version
        raise
    except AttributeError:
        return None


def arm_names() -> tuple[str, ...] | None:
    """The catalog's arm names, or None when this robtest cannot plan with arms."""
    catalog, apply = _resolve(ARM_CATALOG), _resolve(ARM_APPLY)
    if catalog is None or apply is None:
        return None
    return tuple(catalog())


def check_arms(f: Field, names: list[str]) -> None:
    """Report each of ``names`` (the items of ``f``) the catalog does not have."""
    known = arm_names()
    if known is None:
        f.report("planning with an arm is not available in this version of robtest; remove 'arms'")
        return
    for item, name in zip(f.items(), names):
        if name not in known:
            item.report(f"unknown arm {name!r}{did_you_mean(name, known)}")


def apply_arm(scene: Scene, name: str | None) -> Scene:
    """``scene`` as written when ``name`` is None, else planned with the arm ``name``."""
    return scene if name is None else _resolve(ARM_APPLY)(scene, name)

"""Loading a scene file (YAML or JSON) into a validated :class:`~.model.Scene`.

Contract: :func:`load_scene` and :func:`scene_from_dict` either return a
Scene that satisfies every rule of the scene format (docs/scene-format.md) or
raise one :class:`~robtest.errors.SceneError` listing every problem found,
each located as ``file:line: path: message`` (``cell.yaml:12:
zones[2].radius: must be > 0, got -5``); problems in a file the scene refers
to (a CSV table) carry that file's name and line. Relative file names resolve
against the scene file's folder. Reading stays within a
:class:`~.limits.ReadLimits` (file sizes, YAML structure, the memory of the
scene's ``n x n`` arrays, refused before they are allocated). Nothing is
written anywhere.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import SceneError
from ..geometry.points import point_distance
from ..geometry.status import FREE, zone_status
from ..shapes import workspace_kinds, zone_kinds
from .arm import ARM_KEYS, check_reach, parse_arm
from .costs import parse_cost
from .fields import Field, Problems, describe, format_number
from .files import FileAccess, read_file_text
from .limits import DEFAULT_LIMITS, MAX_LENGTH_MM, ReadLimits, format_bytes, pair_memory_bytes
from ..arm.moves import arm_blockers
from .links import ARM_LINKS_KEY, parse_arm_links
from .model import Scene, Zone
from .program import VMAX
from .points import PointEntry, parse_points, unique_points
from .sections import parse_check, parse_program, parse_search
from .suite import parse_suite
from .yamlsource import parse_document

__all__ = ["load_scene", "scene_from_dict", "FORMAT_VERSION", "RESERVED_ZONE_NAMES"]

#: The ``robtest:`` version this loader reads.
FORMAT_VERSION = 1

#: Names the graph file uses for blockers that are not zones.
RESERVED_ZONE_NAMES = ("workspace", "cost")

_REQUIRED = ("robtest", "workspace", "points")
_OPTIONAL = ("name", "zones", "clearance", "cost", "search", "program", "check", "suite") + ARM_KEYS + (ARM_LINKS_KEY,)


def load_scene(path: str | Path, *, limits: ReadLimits | None = None) -> Scene:
    """Read and validate the scene file at ``path``.

    Parameters
    ----------
    path : str or Path
        A YAML file, or JSON (``.json``); messages name it as given.
    limits : ReadLimits, optional
        What reading may cost (:data:`~.limits.DEFAULT_LIMITS`).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        With every problem of the scene, or why the file cannot be read.

    Examples
    --------
    >>> from importlib.resources import files
    >>> scene = load_scene(files("robtest") / "examples" / "fig3.yaml")
    >>> scene.name, len(scene.points), scene.cost.shape
    ('fig3', 6, (6, 6))
    """
    limits = limits or DEFAULT_LIMITS
    path = Path(path)
    name = str(path)
    text, why = read_file_text(path, limits.max_file_bytes)
    if text is None:
        raise SceneError([f"{name}: {why.replace('not a file', 'not a scene file')}"])
    doc = parse_document(text, name, json_text=path.suffix.lower() == ".json", limits=limits)
    problems = Problems(file=name, lines=doc.lines)
    for line, message in doc.problems:
        problems.add_in_file(name, line, message)
    return _build(doc.data, problems, path.parent, name, path.stem, limits)


def scene_from_dict(
    data: dict,
    base_dir: str | Path | None = None,
    source: str | None = None,
    *,
    limits: ReadLimits | None = None,
) -> Scene:
    """Validate plain scene data (as parsed from YAML or JSON).

    Parameters
    ----------
    data : dict
        The scene's content.
    base_dir : str or Path, optional
        Folder that relative file names (CSV tables, point files) resolve against;
        the current folder when None.
    source : str, optional
        How to name the scene in messages; also ``Scene.source``.
    limits : ReadLimits, optional
        What reading the files it names may cost (:data:`~.limits.DEFAULT_LIMITS`).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        With every problem found (located by path; no lines without a file).

    Examples
    --------
    >>> scene = scene_from_dict({
    ...     "robtest": 1,
    ...     "workspace": {"sphere": {"center": [0, 0, 0], "radius": 100}},
    ...     "points": [{"name": "a", "at": [0, 0, 0]}, {"name": "b", "at": [30, 40, 0]}],
    ... })
    >>> float(scene.cost[0, 1])
    50.0
    """
    problems = Problems(file=source)
    base = Path(base_dir) if base_dir is not None else None
    return _build(data, problems, base, source, "scene", limits or DEFAULT_LIMITS)


def _build(
    data, problems: Problems, base_dir: Path | None, source: str | None, default_name: str,
    limits: ReadLimits,
) -> Scene:
    root = Field(data, (), problems, FileAccess(base_dir, limits.max_file_bytes))
    if not isinstance(data, dict):
        # not the text itself: a file given as a scene by mistake is not printed
        what = ("nothing (an empty file?)" if data is None else
                f"a text of {len(data)} characters" if isinstance(data, str) else describe(data))
        root.report(f"a scene must be a mapping (robtest: 1, workspace, points, ...), got {what}")
        problems.raise_if_any()
    root.mapping(required=_REQUIRED, optional=_OPTIONAL)
    _check_version(root.at("robtest"))
    name = root.at("name").text(default=default_name)
    workspace = _parse_kind(root.at("workspace"), workspace_kinds(), "workspace")
    zones = _parse_zones(root.at("zones"))
    clearance = root.at("clearance").number(minimum=0, maximum=MAX_LENGTH_MM, default=0.0)
    entries = parse_points(root.at("points"), base_dir, limits)
    _check_placement(entries, workspace, zones, clearance)
    entries = unique_points(entries)
    _check_memory(root.at("points"), len(entries), limits)
    points = tuple(entry.point for entry in entries)
    names = tuple(p.name for p in points)
    positions = np.stack([p.at for p in points]) if points else np.zeros((0, 3))
    cost_kind, cost, arm_cost = parse_cost(root.at("cost"), names, positions, base_dir, limits)
    search = parse_search(root.at("search"), names)
    program = parse_program(root.at("program"), names=names)
    check = parse_check(root.at("check"))
    suite = parse_suite(root.at("suite"))
    arm = parse_arm(root)
    _check_arm_needs(root, arm, arm_cost, program)
    arm_links = parse_arm_links(root, arm is not None, tuple(z.name for z in zones if z is not None))
    check_reach(entries, arm, program.orientation)
    problems.raise_if_any()
    return Scene(
        name=name,
        workspace=workspace,
        zones=tuple(zones),
        clearance=clearance,
        points=points,
        cost=cost,
        cost_kind=cost_kind,
        search=search,
        program=program,
        check=check,
        suite=suite,
        source=source,
        lines=problems.lines,
        arm=arm,
        arm_cost=arm_cost,
        arm_links=arm_links,
        warnings=tuple(problems.warnings),
    )


def _check_arm_needs(root: Field, arm, arm_cost, program) -> None:
    """What an arm's scene needs beyond its own sections (and what a scene without one may not ask)."""
    has_arm = not root.at("arm").missing  # a bad arm is reported already: no second message
    if arm_cost is not None and not has_arm:
        root.at("cost").report(f"{arm_cost.kind} is a cost of the arm's motion: it needs an arm: section")
    if arm is None:
        return
    reasons = set(arm_blockers())
    for item in root.at("zones").items():
        name = item.at("name")
        if isinstance(name.value, str) and name.value in reasons:
            name.report(f"{name.value!r} is reserved with an arm (the graph file names blocked moves so), "
                        "choose another name")
    if program.speed == VMAX:
        root.at("program").at("speed").report(
            "vmax depends on the robot and has no value in mm/s: with an arm every move is decided at "
            "the programmed speed, give it as a number of mm/s or a speeddata name v5 ... v7000")


def _check_version(f: Field) -> None:
    if f.missing:
        return  # reported as a missing required key
    version = f.integer()
    if version is not None and version != FORMAT_VERSION:
        f.report(f"unsupported format version {version} (this robtest reads {FORMAT_VERSION})")


def _parse_kind(f: Field, kinds: dict, what: str, extra: tuple[str, ...] = ()):
    """The one shape of ``kinds`` (key -> :class:`~robtest.shapes.ShapeKind`) named by a
    key of the mapping at ``f`` (besides ``extra`` keys)."""
    if f.missing or not f.mapping(optional=tuple(kinds) + extra):
        return None
    given = [key for key in f.value if key in kinds]
    if len(given) != 1:
        if len(given) > 1:
            f.report(f"must have exactly one {what} kind, got {', '.join(given)}")
        elif all(key in extra for key in f.value):
            f.report(f"must have a {what} kind: one of {', '.join(kinds)}")
        return None
    return kinds[given[0]].parse(f.at(given[0]))


def _check_memory(f: Field, n_points: int, limits: ReadLimits) -> None:
    """Refuse, at once, a scene whose ``n x n`` arrays would not fit in the memory limit."""
    need = pair_memory_bytes(n_points, limits)
    limit, named = limits.memory_limit()
    if need > limit:
        f.report(
            f"{n_points} points need about {format_bytes(need)} for the costs and the graph "
            f"({limits.pair_bytes} bytes for each of the {n_points}x{n_points} pairs), beyond {named}: "
            "use fewer points, or raise the limit (--max-memory)"
        )
        f.problems.raise_if_any()


def _parse_zones(f: Field) -> list[Zone]:
    if f.missing or f.value is None:
        return []
    if not isinstance(f.value, list):
        f.report(f"must be a list of zones, got {describe(f.value)}")
        return []
    zones = []
    first: dict[str, int] = {}
    for i, item in enumerate(f.items()):
        if not isinstance(item.value, dict):
            item.report(f"a zone must be a mapping {{name, KIND: {{...}}}}, got {describe(item.value)}")
            continue
        name = item.at("name").text()
        if name is not None:
            if name in RESERVED_ZONE_NAMES:
                item.at("name").report(f"{name!r} is reserved (the graph file uses it), choose another name")
                name = None
            elif name in first:
                item.at("name").report(f"duplicate zone name {name!r} (first at zones[{first[name]}])")
                name = None
            else:
                first[name] = i
        shape = _parse_kind(item, zone_kinds(), "zone", extra=("name",))
        if name is not None and shape is not None:
            zones.append(Zone(name=name, shape=shape))
    return zones


def _check_placement(entries: list[PointEntry], workspace, zones: list[Zone], clearance) -> None:
    """Report each point outside the workspace, inside a zone or within ``clearance`` of one.

    A kind that knows containment but no distance (``implicit``) gives an
    infinite distance outside; its zone test on the point then says whether
    the point is within the clearance.
    """
    entries = [e for e in entries if e.usable]
    if not entries:
        return
    positions = np.stack([e.point.at for e in entries])
    if workspace is not None:
        beyond = point_distance(workspace, positions)
        for k in np.flatnonzero(beyond > 0):
            how_far = (
                f" ({format_number(round(float(beyond[k]), 3))} mm beyond it)"
                if np.isfinite(beyond[k]) else ""  # an implicit region gives no distance
            )
            entries[k].report(f"point {entries[k].point.name!r} is outside the workspace{how_far}")
    if clearance is None:
        clearance = 0.0  # reported already; points inside a zone are still wrong
    for zone in zones:
        distance = point_distance(zone.shape, positions)
        near = distance <= clearance
        unknown = np.flatnonzero(np.isinf(distance))
        if clearance > 0 and unknown.size:
            p = positions[unknown]
            near[unknown] = zone_status(zone.shape, p, p, clearance) != FREE
        for k in np.flatnonzero(near):
            point = entries[k].point.name
            if distance[k] == 0:
                entries[k].report(f"point {point!r} is inside zone {zone.name!r}")
            elif np.isinf(distance[k]):
                entries[k].report(
                    f"point {point!r} is within the clearance {format_number(clearance)} mm "
                    f"of zone {zone.name!r}"
                )
            else:
                entries[k].report(
                    f"point {point!r} is {format_number(round(float(distance[k]), 3))} mm from "
                    f"zone {zone.name!r}, within the clearance {format_number(clearance)} mm"
                )


"""The ``arm_links`` section: the arm's link capsules as a scene adjusts them.

Contract: :func:`parse_arm_links` reads ``arm_links: {LINK: {radius: mm,
enabled: bool}, self_collision: bool, resolution: mm, ignore_zones: [ZONE, ...]}`` into a
:class:`~robtest.collide.links.LinkSpec` (LINK one of ``base``, ``shoulder``,
``upper_arm``, ``forearm``, ``wrist``, ``tool``). Without the section an arm
scene checks every link with the default radii
(:func:`robtest.collide.links.default_radii`); the section needs an ``arm:``.
Radii are >= 0 and within 1 km; the resolution (how close to touching an
undecided move may be) is > 0, 1 mm by default. ``ignore_zones`` names zones
of the scene the links are not checked against (the TCP still is): a zone
that stands for the arm's own body, as the paper's cells draw it.
"""

from __future__ import annotations

from ..collide.links import LINKS, LinkSpec
from .fields import Field, describe
from .limits import MAX_LENGTH_MM

__all__ = ["ARM_LINKS_KEY", "parse_arm_links"]

#: The scene's key this module reads.
ARM_LINKS_KEY = "arm_links"

_OPTIONS = ("self_collision", "resolution", "ignore_zones")


def _boolean(f: Field, default: bool) -> bool | None:
    if f.missing:
        return default
    if not isinstance(f.value, bool):
        f.report(f"must be true or false, got {describe(f.value)}")
        return None
    return f.value


def _zone_names(f: Field, known: tuple[str, ...]) -> tuple[str, ...] | None:
    if f.missing:
        return ()
    if not isinstance(f.value, list):
        f.report(f"must be a list of zone names, got {describe(f.value)}")
        return None
    names, ok = [], True
    for k, name in enumerate(f.value):
        if name not in known:
            f.at(k).report(f"no zone named {describe(name)} in the scene")
            ok = False
        else:
            names.append(name)
    return tuple(names) if ok else None


def parse_arm_links(root: Field, has_arm: bool, zone_names: tuple[str, ...] = ()) -> LinkSpec | None:
    """The scene's link settings (None without ``arm_links:``, or after a problem).

    Examples
    --------
    >>> from robtest.scene.fields import Problems
    >>> problems = Problems()
    >>> spec = parse_arm_links(Field({"arm_links": {"forearm": {"radius": 80}, "base": {"enabled": False}}},
    ...                              (), problems), has_arm=True)
    >>> spec.radii, spec.disabled, spec.self_collision, problems.items
    ({'forearm': 80.0}, ('base',), True, [])
    >>> _ = parse_arm_links(Field({"arm_links": {"forarm": {"radius": -1}}}, (), problems), True)
    >>> problems.items
    ["arm_links.forarm: unknown key 'forarm' (did you mean 'forearm'?)"]
    """
    f = root.at(ARM_LINKS_KEY)
    if f.missing:
        return None
    if not has_arm:
        if root.at("arm").missing:
            f.report("needs an arm: section (a catalog name or inline parameters)")
        return None
    if not f.mapping(optional=LINKS + _OPTIONS):
        return None
    radii, disabled, ok = {}, [], True
    for name in LINKS:
        g = f.at(name)
        if g.missing or not g.mapping(optional=("radius", "enabled")):
            ok &= g.missing
            continue
        radius = g.at("radius").number(minimum=0, maximum=MAX_LENGTH_MM, default=None)
        enabled = _boolean(g.at("enabled"), True)
        if (radius is None and not g.at("radius").missing) or enabled is None:
            ok = False
            continue
        if radius is not None:
            radii[name] = radius
        if not enabled:
            disabled.append(name)
    self_collision = _boolean(f.at("self_collision"), True)
    resolution = f.at("resolution").number(above=0, maximum=MAX_LENGTH_MM, default=LinkSpec.resolution_mm)
    ignore = _zone_names(f.at("ignore_zones"), zone_names)
    if not ok or self_collision is None or resolution is None or ignore is None:
        return None
    return LinkSpec(radii=radii, disabled=tuple(disabled), self_collision=self_collision, resolution_mm=resolution,
                    ignore_zones=ignore)

"""The ``suite`` section of a scene: what ``robtest suite`` covers.

Contract: :func:`parse_suite` reads the optional section into a
:class:`~.model.SuiteSpec`, reporting every problem located:
``trajectories`` an integer in 1 .. :data:`MAX_TRAJECTORIES`;
``until_covered`` ``true`` (every reachable item), ``false`` or a share in
(0, 1], not together with ``trajectories``; ``cover`` one of
:data:`COVER_KINDS`; ``near`` (mm, for ``cover: zones``) > 0;
``min_quality`` in [0, 1]; ``time_limit`` > 0 s.

Examples
--------
>>> from robtest.scene.fields import Field, Problems
>>> parse_suite(Field({"trajectories": 4, "cover": "points"}, ("suite",), Problems()))
SuiteSpec(trajectories=4, until_covered=None, cover='points', near_mm=100.0, min_quality=None, time_limit_s=None)
"""

from __future__ import annotations

from .fields import Field, describe, did_you_mean
from .limits import MAX_LENGTH_MM
from .model import SuiteSpec

__all__ = ["parse_suite", "COVER_KINDS", "MAX_TRAJECTORIES", "SUITE_KEYS"]

#: What a suite can cover (the names of :data:`robtest.suite.coverage.COVERAGES`):
#: the moves as segments (a move and its reverse once), the moves each way,
#: the points, the moves passing near a zone, an arm's configurations.
COVER_KINDS = ("moves", "directed-moves", "points", "zones", "configurations")

#: The most trajectories a suite may ask for.
MAX_TRAJECTORIES = 10_000

#: The keys of the section.
SUITE_KEYS = ("trajectories", "until_covered", "cover", "near", "min_quality", "time_limit")


def parse_suite(f: Field) -> SuiteSpec:
    """The ``suite`` section (defaults for what is absent)."""
    default = SuiteSpec()
    if f.missing or not f.mapping(optional=SUITE_KEYS):
        return default
    count = f.at("trajectories").integer(minimum=1, maximum=MAX_TRAJECTORIES, default=None)
    until = _until_covered(f.at("until_covered"))
    if until is not None and not f.at("trajectories").missing:
        f.at("until_covered").report("give trajectories or until_covered, not both")
    cover = f.at("cover").text(default=default.cover)
    if cover is not None and cover not in COVER_KINDS:
        hint = did_you_mean(cover, COVER_KINDS) or f" (one of {', '.join(COVER_KINDS)})"
        f.at("cover").report(f"unknown coverage {cover!r}{hint}")
        cover = None
    near = f.at("near").number(above=0, maximum=MAX_LENGTH_MM, default=default.near_mm)
    quality = f.at("min_quality").number(minimum=0, maximum=1, default=None)
    limit = f.at("time_limit").number(above=0, default=None)
    return SuiteSpec(
        trajectories=count,
        until_covered=until,
        cover=cover or default.cover,
        near_mm=default.near_mm if near is None else near,
        min_quality=quality,
        time_limit_s=limit,
    )


def _until_covered(f: Field) -> float | None:
    """``true`` -> 1.0, ``false``/absent -> None, a share in (0, 1] as it is."""
    if f.missing or f.value is False:
        return None
    if f.value is True:
        return 1.0
    if not isinstance(f.value, (int, float)) or isinstance(f.value, bool):
        f.report(f"must be true, false or a share in (0, 1], got {describe(f.value)}")
        return None
    return f.number(above=0, maximum=1)

"""Reading a campaign file into a validated :class:`Campaign`.

Contract: :func:`load_campaign` either returns a Campaign whose every part
can be run, or raises one :class:`~robtest.errors.SceneError` listing every
problem of the file, each located as ``file:line: path: message``
(``nightly.yaml:4: scenes[1]: no file matches 'cells/*.yml'``), with the
same reader and messages as scene files. Nothing is run or written.

The file (docs/campaigns.md)::

    robtest: 1
    name: nightly                       # optional; the file's stem by default
    scenes:                             # required, in this order
      - cells/*.yaml                    # files or globs, relative to this file
      - random: {points: [20, 50], zones: 4, seeds: [1, 2, 3]}
      - paper: {points: [10, 12], seeds: [10000, 10001]}   # the paper's kind of instance
    arms: [abb_irb2400]                 # optional: each scene with each arm
    run: {plan: {time_limit: 5}}        # one or more run kinds with their settings
    results: results/                   # the store and the run folders (default results/)
    retries: 2                          # attempts after the first for a crash or a lost worker

Scene entries are a string (a file or a glob; ``**`` descends folders) or a
mapping with one key of :data:`SCENE_SOURCES`; run kinds are the keys of
:data:`robtest.campaign.kinds.RUN_KINDS`.
"""

from __future__ import annotations

import glob
import hashlib
from dataclasses import dataclass
from pathlib import Path

from ..bench.instances import paper_scene, random_scene
from ..errors import SceneError
from ..scene.fields import Field, Problems, describe, unknown_key_message
from ..scene.load import load_scene, scene_from_dict
from ..scene.model import Scene
from ..scene.yamlsource import parse_document
from .arms import check_arms
from .kinds import RUN_KINDS, get_run_kind

__all__ = [
    "Campaign",
    "RunSpec",
    "SceneFile",
    "RandomScene",
    "PaperScene",
    "SCENE_SOURCES",
    "FORMAT_VERSION",
    "DEFAULT_RETRIES",
    "load_campaign",
    "campaign_from_dict",
]

#: The ``robtest:`` version of campaign files this reader reads.
FORMAT_VERSION = 1

#: Attempts after the first for a run that crashed or whose worker died.
DEFAULT_RETRIES = 2

#: Zones of a generated scene when ``random`` does not say (as ``robtest random``).
DEFAULT_RANDOM_ZONES = 6

_KEYS = ("robtest", "name", "scenes", "arms", "run", "results", "retries")


@dataclass(frozen=True)
class SceneFile:
    """A scene file; ``label`` is its path relative to the campaign file (``cells/a.yaml``)."""

    path: Path
    label: str

    @property
    def source(self) -> str:
        return self.label

    def load(self) -> Scene:
        """The validated scene; SceneError with its located problems."""
        return load_scene(self.path)

    def unreadable_hash(self) -> str:
        """A hash of what the file holds, for a scene that does not load."""
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            data = f"unreadable: {exc.strerror}".encode()
        return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class RandomScene:
    """A generated scene (:func:`robtest.bench.instances.random_scene`)."""

    points: int
    zones: int
    seed: int

    @property
    def label(self) -> str:
        return f"random-{self.points}-{self.zones}-{self.seed}"

    @property
    def source(self) -> str:
        return f"random: {{points: {self.points}, zones: {self.zones}, seed: {self.seed}}}"

    def load(self) -> Scene:
        return scene_from_dict(random_scene(self.points, self.zones, self.seed), source=self.label)

    def unreadable_hash(self) -> str:
        return hashlib.sha256(self.source.encode()).hexdigest()


@dataclass(frozen=True)
class PaperScene:
    """The paper's kind of instance (:func:`robtest.bench.instances.paper_scene`)."""

    points: int
    seed: int

    @property
    def label(self) -> str:
        return f"paper-{self.points}-{self.seed}"

    @property
    def source(self) -> str:
        return f"paper: {{points: {self.points}, seed: {self.seed}}}"

    def load(self) -> Scene:
        return scene_from_dict(paper_scene(self.points, self.seed), source=self.label)

    def unreadable_hash(self) -> str:
        return hashlib.sha256(self.source.encode()).hexdigest()


@dataclass(frozen=True)
class RunSpec:
    """One run kind of the campaign and its validated settings."""

    kind: str
    settings: object


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file.

    ``scenes`` in the order the file names them (a file named twice once);
    ``arms`` the arm names, or ``(None,)`` for the scenes as written;
    ``results`` the folder of the store and the run folders.
    """

    name: str
    source: str | None
    scenes: tuple
    arms: tuple
    runs: tuple[RunSpec, ...]
    results: Path
    retries: int = DEFAULT_RETRIES


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate the campaign file at ``path``.

    Raises
    ------
    SceneError
        Every problem of the file, located; or why it cannot be read.
    """
    path = Path(path)
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise SceneError([f"{name}: no such file"]) from None
    except IsADirectoryError:
        raise SceneError([f"{name}: is a folder, not a campaign file"]) from None
    except UnicodeDecodeError:
        raise SceneError([f"{name}: not a UTF-8 text file"]) from None
    except OSError as exc:
        raise SceneError([f"{name}: cannot read ({exc.strerror})"]) from None
    doc = parse_document(text, name, json_text=path.suffix.lower() == ".json")
    problems = Problems(file=name, lines=doc.lines)
    for line, message in doc.problems:
        problems.add_in_file(name, line, message)
    return _build(doc.data, problems, path.parent, name, path.stem)


def campaign_from_dict(data: dict, base_dir: str | Path = ".", source: str | None = None) -> Campaign:
    """Validate plain campaign data; relative names resolve against ``base_dir``.

    Examples
    --------
    >>> c = campaign_from_dict({"robtest": 1, "scenes": [{"random": {"points": [5, 6], "seeds": 1}}],
    ...                         "run": {"plan": {"time_limit": 2}}})
    >>> [s.label for s in c.scenes], c.runs[0].kind, c.retries
    (['random-5-6-1', 'random-6-6-1'], 'plan', 2)
    """
    return _build(data, Problems(file=source), Path(base_dir), source, "campaign")


def _build(data, problems: Problems, base: Path, source: str | None, default_name: str) -> Campaign:
    root = Field(data, (), problems)
    if not isinstance(data, dict):
        what = "nothing (an empty file?)" if data is None else describe(data)
        root.report(f"a campaign must be a mapping (robtest: 1, scenes, run, ...), got {what}")
        problems.raise_if_any()
    root.mapping(required=("robtest", "scenes", "run"), optional=_KEYS)
    version = root.at("robtest")
    if not version.missing:
        number = version.integer()
        if number is not None and number != FORMAT_VERSION:
            version.report(f"unsupported format version {number} (this robtest reads {FORMAT_VERSION})")
    name = root.at("name").text(default=default_name)
    scenes = _parse_scenes(root.at("scenes"), base)
    arms = _parse_arms(root.at("arms"))
    runs = _parse_runs(root.at("run"))
    results = root.at("results").text(default="results")
    retries = root.at("retries").integer(minimum=0, default=DEFAULT_RETRIES)
    problems.raise_if_any()
    return Campaign(
        name=name,
        source=source,
        scenes=tuple(scenes),
        arms=arms,
        runs=tuple(runs),
        results=(base / results),
        retries=retries,
    )


def _parse_scenes(f: Field, base: Path) -> list:
    if f.missing:
        return []
    if not isinstance(f.value, list) or not f.value:
        f.report(f"must be a non-empty list of scene files, globs or generated scenes, got {describe(f.value)}")
        return []
    scenes: list = []
    seen: set = set()
    for item in f.items():
        if isinstance(item.value, str):
            found = _scene_files(item, base)
        elif isinstance(item.value, dict):
            found = _generated(item)
        else:
            item.report(f"must be a file name, a glob or a mapping like {{random: {{...}}}}, got {describe(item.value)}")
            found = []
        for scene in found:
            key = scene.path.resolve() if isinstance(scene, SceneFile) else scene
            if key not in seen:  # overlapping globs name a file once
                seen.add(key)
                scenes.append(scene)
    return scenes


def _scene_files(f: Field, base: Path) -> list[SceneFile]:
    pattern = f.value
    if not pattern.strip():
        f.report("must not be empty")
        return []
    if glob.has_magic(pattern):
        full = str(base / pattern) if not Path(pattern).is_absolute() else pattern
        paths = sorted(Path(p) for p in glob.glob(full, recursive=True) if Path(p).is_file())
        if not paths:
            f.report(f"no file matches {pattern!r} (relative to {base})")
        return [SceneFile(p, _label(p, base)) for p in paths]
    path = base / pattern
    if not path.exists():
        f.report(f"no such file {pattern!r} (relative to {base})")
        return []
    if not path.is_file():
        f.report(f"{pattern!r} is a folder; name its files or a glob such as '{pattern.rstrip('/')}/*.yaml'")
        return []
    return [SceneFile(path, _label(path, base))]


def _label(path: Path, base: Path) -> str:
    try:
        return path.resolve().relative_to(base.resolve()).as_posix()
    except ValueError:
        return path.as_posix()


def _generated(f: Field) -> list:
    keys = list(f.value)
    if len(keys) != 1 or keys[0] not in SCENE_SOURCES:
        for key in keys:
            if key not in SCENE_SOURCES:
                f.at(key).report(unknown_key_message(key, tuple(SCENE_SOURCES), "scene source"))
        if len(keys) != 1 and all(k in SCENE_SOURCES for k in keys):
            f.report(f"must hold exactly one of {', '.join(SCENE_SOURCES)}")
        return []
    return SCENE_SOURCES[keys[0]](f.at(keys[0]))


def _one_or_many(f: Field, minimum: int, default=None) -> list[int]:
    """An integer or a non-empty list of integers, each >= ``minimum``."""
    if f.missing and default is not None:
        return [default]
    if isinstance(f.value, list):
        if not f.value:
            f.report("must not be an empty list")
            return []
        values = [item.integer(minimum=minimum) for item in f.items()]
        return [] if None in values else list(dict.fromkeys(values))
    value = f.integer(minimum=minimum)
    return [] if value is None else [value]


def _random_scenes(f: Field) -> list[RandomScene]:
    """``random: {points: N or [...], zones: K or [...], seeds: S or [...]}``: every combination."""
    if not f.mapping(required=("points",), optional=("zones", "seeds")):
        if f.missing or f.value is None:
            f.report("must be a mapping {points: ..., zones: ..., seeds: ...}")
        return []
    points = _one_or_many(f.at("points"), 1)
    zones = _one_or_many(f.at("zones"), 0, DEFAULT_RANDOM_ZONES)
    seeds = _one_or_many(f.at("seeds"), 0, 0)
    return [RandomScene(p, z, s) for p in points for z in zones for s in seeds]


def _paper_scenes(f: Field) -> list[PaperScene]:
    """``paper: {points: N or [...], seeds: S or [...]}``: every combination."""
    if not f.mapping(required=("points",), optional=("seeds",)):
        if f.missing or f.value is None:
            f.report("must be a mapping {points: ..., seeds: ...}")
        return []
    points = _one_or_many(f.at("points"), 1)
    seeds = _one_or_many(f.at("seeds"), 0, 0)
    return [PaperScene(p, s) for p in points for s in seeds]


#: Mapping key of a generated scene entry -> its reader (a Field -> scene sources).
SCENE_SOURCES = {
    "random": _random_scenes,
    "paper": _paper_scenes,
}


def _parse_arms(f: Field) -> tuple:
    if f.missing or f.value is None:
        return (None,)
    if not isinstance(f.value, list) or not f.value:
        f.report(f"must be a non-empty list of arm names, got {describe(f.value)}")
        return (None,)
    names = [item.text() for item in f.items()]
    if None in names:
        return (None,)
    check_arms(f, names)
    for item, name in zip(f.items(), names):
        if names.index(name) != item.path[-1]:
            item.report(f"arm {name!r} is named twice")
    return tuple(dict.fromkeys(names))


def _parse_runs(f: Field) -> list[RunSpec]:
    if f.missing:
        return []
    if not isinstance(f.value, dict) or not f.value:
        f.report(f"must be a mapping of run kinds ({', '.join(RUN_KINDS)}) to their settings, "
                 f"got {describe(f.value)}")
        return []
    runs = []
    for kind in f.value:
        if kind not in RUN_KINDS:
            f.at(kind).report(unknown_key_message(kind, tuple(RUN_KINDS), "run kind"))
            continue
        settings = get_run_kind(kind).parse(f.at(kind))
        if settings is not None:
            runs.append(RunSpec(kind, settings))
    return runs

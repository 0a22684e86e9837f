"""Targets from an existing RAPID module: its robtargets, in the base frame, with their confdata.

Contract: :func:`read_rapid_module` reads every ``[LOCAL|TASK] CONST|VAR|PERS
robtarget|tooldata|wobjdata name[{dims}] [:= value];`` of a module (keywords
in any case, a declaration may span lines, ``!`` starts a comment outside
strings) into a :class:`RapidModule`:

- **targets**, in the order they are declared, as ``(name, at (3,) float mm,
  orientation (w, x, y, z) unit, line, config (cf1, cf4, cf6, cfx))`` in the
  controller's world frame: a target that a move instruction of the module
  uses with ``\\WObj:=W`` is converted through ``W``'s user and object frames
  (``world = uframe @ oframe @ target``); a target used with no work object,
  or with ``wobj0``, or never used, is in the world frame already.
- **values**: a literal ``[[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],[eax,...]]``;
  the name of another target (a copy); ``Offs(p, dx, dy, dz)`` of a target
  ``p`` of the module with literal numbers (``p`` moved by ``dx, dy, dz`` mm
  in its own frame, orientation and confdata kept); an array
  ``name{n} := [[...], ...]`` gives ``name{1}`` ... ``name{n}`` (``{n, m}``:
  ``name{i,j}``).
- **skipped**: a target without a value (``VAR robtarget p;``), given by any
  other expression (a function of the program's state, ``RelTool``, a
  target not in the module), or used with a work object that is not declared
  in the module or that moves (held by the robot, or coordinated with a
  mechanical unit): each is named in a warning ``(line, message)``, or, with
  ``strict``, is a problem.
- **tools** and **wobjs**: the module's ``tooldata`` (TCP frame in the
  flange frame, mass kg, centre of gravity mm) and ``wobjdata``, by name
  ignoring case.

Malformed declarations (a literal of the wrong shape, a quaternion that is
not a unit one, a missing ``;``, names repeated up to case) are always
problems: every one is reported at once, each with its line, in one
:class:`~robtest.errors.SceneError` naming the file. The confdata of a
target is kept as the configuration it wants (``Point.config``). Reading is
linear in the module's length (20,000 targets load in well under a second)
and refuses what is not a regular text file of at most ``max_bytes``; a
message never quotes the file beyond a short excerpt of a declaration.
"""

from __future__ import annotations

import bisect
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import SceneError
from ..tolerances import QUATERNION_NORM_TOLERANCE
from .files import read_file_text
from .limits import MAX_FILE_BYTES

__all__ = [
    "RapidTarget",
    "RapidTool",
    "RapidWobj",
    "RapidModule",
    "read_robtargets",
    "read_module_text",
    "read_rapid_module",
    "robtargets_from_text",
]

#: Component names and sizes of a robtarget literal, in order.
_FIELDS = (("trans", 3), ("rot", 4), ("robconf", 4), ("extax", 6))

_TYPES = ("robtarget", "tooldata", "wobjdata")
_DECLARATION = re.compile(
    r"(?<![A-Za-z0-9_])(?:(?:LOCAL|TASK)\s+)?(?:CONST|VAR|PERS)\s+(robtarget|tooldata|wobjdata)(?![A-Za-z0-9_])",
    re.IGNORECASE,
)
#: A new statement starting on a later line means the declaration lost its ';'.
_NEXT_STATEMENT = re.compile(
    r"\n\s*(?:LOCAL|TASK|CONST|VAR|PERS|PROC|FUNC|TRAP|RECORD|ENDMODULE|ENDPROC)(?![A-Za-z0-9_])",
    re.IGNORECASE,
)
_HEAD = re.compile(r"\s*([A-Za-z][A-Za-z0-9_]*)?\s*(\{[^}]*\})?\s*(:=)?", re.DOTALL)
_NUMBER = r"\s*([+-]?\s*(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*"
#: A literal robtarget as controllers write it, every number captured: the
#: common case, read by one match (the tokenizer below explains any other).
_LITERAL = re.compile(
    r"\s*\[" + r",".join(r"\s*\[" + ",".join([_NUMBER] * size) + r"\]\s*" for _, size in _FIELDS) + r"\]\s*"
)
_TOKEN = re.compile(
    r"\s*(?:(?P<number>[+-]?\s*(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<string>\"[^\"\n]*\")"
    r"|(?P<word>[A-Za-z][A-Za-z0-9_]*)|(?P<punct>[\[\],()])|(?P<other>\S))"
)
_OFFS = re.compile(
    r"\s*Offs\s*\(\s*([A-Za-z][A-Za-z0-9_]*(?:\{[^}]*\})?)\s*," + r"\s*,".join([_NUMBER] * 3) + r"\)\s*\Z",
    re.IGNORECASE,
)
_REFERENCE = re.compile(r"\s*([A-Za-z][A-Za-z0-9_]*(?:\{[\s\d,]*\})?)\s*\Z")
_MOVE = re.compile(
    r"(?<![A-Za-z0-9_])(?:Move(?:L|J|C|LDO|JDO|CDO|LSync|JSync|CSync|LAO|JAO|CAO|LGO|JGO|CGO)|Search[LJC]"
    r"|Trigg(?:L|J|C|LIOs|JIOs))(?![A-Za-z0-9_])([^;]*);",
    re.IGNORECASE,
)
_WOBJ_ARGUMENT = re.compile(r"\\\s*WObj\s*:=\s*([A-Za-z][A-Za-z0-9_]*)", re.IGNORECASE)
_WORD = re.compile(r"[A-Za-z][A-Za-z0-9_]*(?:\{[\s\d,]*\})?")
_BOOL = {"true": True, "false": False}


class RapidTarget(NamedTuple):
    """One robtarget: ``at`` ``(3,) float`` mm in the world frame, ``orientation`` (w, x, y, z), confdata."""

    name: str
    at: np.ndarray
    orientation: tuple[float, float, float, float]
    line: int
    config: tuple[int, int, int, int] = (0, 0, 0, 0)


@dataclass(frozen=True, eq=False)
class RapidTool:
    """A tooldata: the TCP ``frame`` ``(4, 4)`` in the flange frame (mm), ``mass_kg``, ``cog_mm`` ``(3,)``."""

    name: str
    frame: np.ndarray
    mass_kg: float
    cog_mm: np.ndarray
    robhold: bool
    line: int


@dataclass(frozen=True, eq=False)
class RapidWobj:
    """A wobjdata: ``frame`` ``(4, 4)`` = user frame @ object frame, in the world frame (mm)."""

    name: str
    frame: np.ndarray
    fixed: bool
    line: int


@dataclass(frozen=True, eq=False)
class RapidModule:
    """What :func:`read_rapid_module` found (see the module docstring)."""

    targets: tuple[RapidTarget, ...]
    skipped: tuple[tuple[int, str], ...] = ()
    tools: dict = field(default_factory=dict)
    wobjs: dict = field(default_factory=dict)


class _Raw(NamedTuple):
    """A target's value in its own frame, before conversion."""

    name: str
    at: np.ndarray
    orientation: tuple
    config: tuple
    line: int


def read_module_text(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> tuple[str | None, str | None]:
    """``(text, None)`` of a RAPID module (UTF-8, else Latin-1), or ``(None, why)``.

    Examples
    --------
    >>> read_module_text("/dev/urandom")
    (None, 'is a character device, not a regular file')
    """
    return read_file_text(path, max_bytes, encodings=("utf-8", "latin-1"))


def read_robtargets(path: str | Path, max_bytes: int = MAX_FILE_BYTES, strict: bool = False) -> list[RapidTarget]:
    """The robtargets of the RAPID module file at ``path`` (see :func:`read_rapid_module`).

    Parameters
    ----------
    path : str or Path
        A ``.mod`` / ``.modx`` / ``.sys`` / ``.prg`` text file (UTF-8, or
        Latin-1 as older controllers write).
    max_bytes : int
        Larger files are refused.
    strict : bool
        Targets that cannot be read (no value, an expression) are problems
        rather than left out.

    Returns
    -------
    list of RapidTarget
        In declaration order, in the world frame.

    Raises
    ------
    SceneError
        The file cannot be read, or declarations are malformed (each problem
        as ``line N: ...``), or two targets have the same name ignoring case.
    """
    text, why = read_module_text(path, max_bytes)
    if text is None:
        raise SceneError([why], source=str(path))
    return list(read_rapid_module(text, source=str(path), strict=strict).targets)


def robtargets_from_text(text: str, source: str | None = None, strict: bool = False) -> list[RapidTarget]:
    """The robtargets of RAPID module ``text`` (see :func:`read_rapid_module`).

    Examples
    --------
    >>> t = robtargets_from_text("CONST robtarget a := [[1,2,3],[1,0,0,0],[0,0,-1,1],"
    ...                          "[9E9,9E9,9E9,9E9,9E9,9E9]];")
    >>> t[0].name, t[0].at.tolist(), t[0].orientation, t[0].config
    ('a', [1.0, 2.0, 3.0], (1.0, 0.0, 0.0, 0.0), (0, 0, -1, 1))
    """
    return list(read_rapid_module(text, source=source, strict=strict).targets)


def read_rapid_module(text: str, source: str | None = None, strict: bool = False) -> RapidModule:
    """The targets, tools and work objects of RAPID module ``text``.

    Parameters
    ----------
    text : str
        The module's text.
    source : str, optional
        Names the module in messages.
    strict : bool
        Skipped targets are problems.

    Returns
    -------
    RapidModule

    Raises
    ------
    SceneError
        Every malformed declaration (and, with ``strict``, every skipped
        target), each as ``line N: ...``.

    Examples
    --------
    >>> m = read_rapid_module('''
    ... PERS wobjdata table := [FALSE,TRUE,"",[[100,0,0],[1,0,0,0]],[[0,0,10],[1,0,0,0]]];
    ... CONST robtarget a := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];
    ... CONST robtarget b := Offs(a, 0, 0, 50);
    ... VAR robtarget c;
    ... PROC main()
    ...   MoveL b, v100, fine, tool0\\\\WObj:=table;
    ... ENDPROC''')
    >>> [(t.name, t.at.tolist()) for t in m.targets], m.skipped
    ([('a', [1.0, 2.0, 3.0]), ('b', [101.0, 2.0, 63.0])], ((5, 'c: no value; left out'),))
    """
    code = _without_comments(text)
    line_of = _LineIndex(code)
    problems: list[str] = []
    skipped: list[tuple[int, str]] = []
    raws: dict[str, _Raw] = {}  # lower-case name -> value in its own frame
    order: list[str] = []
    pending: list[tuple[str, str, int]] = []  # (name, expression, line) to resolve
    tools: dict[str, RapidTool] = {}
    wobjs: dict[str, RapidWobj] = {}
    first_line: dict[str, tuple[str, int]] = {}
    matches = list(_DECLARATION.finditer(code))
    # a declaration ends before the next one starts: no search looks beyond it
    bounds = [m.start() for m in matches[1:]] + [len(code)]
    for match, bound in zip(matches, bounds):
        line = line_of(match.start())
        kind = match.group(1).lower()
        parsed = _declaration(code, match.end(), bound, line, kind, problems, line_of)
        if parsed is None:
            continue
        name, dims, value_at, end = parsed
        names = _element_names(name, dims)
        for element in names:
            key = element.lower()
            if key in first_line:
                other, other_line = first_line[key]
                problems.append(f"line {line}: {kind} {element} is declared again "
                                f"(as {other} at line {other_line}; RAPID ignores case)")
                break
            first_line[key] = (element, line)
        else:
            if kind == "robtarget":
                _robtargets(code, value_at, end, names, dims, line, raws, order, pending, skipped, problems,
                            line_of)
            elif value_at is None:
                problems.append(f"line {line}: {name}: no value (':= [...]' is needed)")
            else:
                _frame_data(code, value_at, end, name, kind, line, tools, wobjs, problems, line_of)
    _resolve(pending, raws, order, skipped)
    uses = _wobj_uses(code, line_of, {n: raws[n] for n in raws})
    placed: list[tuple[_Raw, RapidWobj | None]] = []
    for key in order:
        raw = raws[key]
        frames = uses.get(key, set())
        if len(frames) > 1:
            skipped.append((raw.line, f"{raw.name}: used with the work objects {', '.join(sorted(frames, key=str.lower))}; "
                                      "left out (a target has one frame)"))
            continue
        wobj = next(iter(frames), "wobj0")
        found = None
        if wobj.lower() != "wobj0":
            found = wobjs.get(wobj.lower())
            if found is None:
                skipped.append((raw.line, f"{raw.name}: its work object {wobj} is not declared in the module; "
                                          "left out"))
                continue
            if not found.fixed:
                skipped.append((raw.line, f"{raw.name}: its work object {found.name} moves (held by the robot "
                                          "or coordinated with a unit); left out"))
                continue
        placed.append((raw, found))
    targets = _in_world(placed)
    skipped.sort(key=lambda item: item[0])
    if strict:
        problems += [f"line {line}: {message.rsplit('; left out', 1)[0]} (strict: every target must be read)"
                     for line, message in skipped]
    if problems:
        raise SceneError(problems, source=source)
    return RapidModule(tuple(targets), tuple(skipped), tools, wobjs)


def _declaration(code, start, bound, line, kind, problems, line_of):
    """``(name, dims, value start or None, end)`` of one declaration, or None after a problem."""
    # without its ';' a declaration runs into the next statement: look no further than that
    lost = _NEXT_STATEMENT.search(code, start, bound)
    end = code.find(";", start, bound if lost is None else lost.start())
    if end < 0:
        problems.append(f"line {line}: {kind} declaration does not end with ';'")
        return None
    head = _HEAD.match(code, start, end)
    name, array, assign = head.group(1), head.group(2), head.group(3)
    if name is None:
        problems.append(f"line {line}: {kind} declaration has no valid name")
        return None
    dims = None
    if array is not None:
        try:
            dims = tuple(int(d) for d in array[1:-1].split(","))
        except ValueError:
            problems.append(f"line {line}: {name}: array dimensions {array.strip()} are not numbers")
            return None
        if not dims or any(d < 1 for d in dims) or math.prod(dims) > 1_000_000:
            problems.append(f"line {line}: {name}: array dimensions {array.strip()} are not read")
            return None
    if assign is None:
        rest = code[head.end():end].strip()
        if rest:
            problems.append(f"line {line}: {name}: unexpected {rest[:20]!r}")
            return None
        return name, dims, None, end
    return name, dims, head.end(), end


def _element_names(name: str, dims) -> list[str]:
    if dims is None:
        return [name]
    return [f"{name}{{{','.join(str(i) for i in index)}}}"
            for index in itertools.product(*(range(1, d + 1) for d in dims))]


def _robtargets(code, value_at, end, names, dims, line, raws, order, pending, skipped, problems, line_of):
    if value_at is None:
        if dims is None:
            skipped.append((line, f"{names[0]}: no value; left out"))
        else:
            array = f"{names[0].split('{')[0]}{{{','.join(str(d) for d in dims)}}}"
            skipped.append((line, f"{array}: an array without values; left out"))
        return
    if dims is None:
        literal = _LITERAL.fullmatch(code, value_at, end)
        if literal is not None:
            numbers = [float(text.replace(" ", "")) for text in literal.groups()]
            if all(math.isfinite(v) for v in numbers):
                raw = _raw_target(names[0], numbers[0:3], numbers[3:7], numbers[7:11], line, problems)
                if raw is not None:
                    raws[names[0].lower()] = raw
                    order.append(names[0].lower())
                return
        expression = code[value_at:end]
        if not expression.lstrip().startswith("["):
            pending.append((names[0], expression, line))
            order.append(names[0].lower())
            return
    value, error = _aggregate(code, value_at, end)
    if error is not None:
        problems.append(f"line {line_of(error[0])}: {names[0].split('{')[0]}: {error[1]}")
        return
    elements = _array_elements(value, dims) if dims is not None else [value]
    if elements is None:
        problems.append(f"line {line}: {names[0].split('{')[0]}: the value does not have the array's "
                        f"{'x'.join(str(d) for d in dims)} robtargets")
        return
    for element, item in zip(names, elements):
        shape_error = _check_fields(item)
        if shape_error is not None:
            problems.append(f"line {line}: {element}: {shape_error}")
            continue
        raw = _raw_target(element, item[0], item[1], item[2], line, problems)
        if raw is not None:
            raws[element.lower()] = raw
            order.append(element.lower())


def _array_elements(value, dims):
    """The robtargets of a nested array value, in index order, or None for a wrong shape."""
    out = [value]
    for d in dims:
        nxt = []
        for item in out:
            if not isinstance(item, list) or len(item) != d:
                return None
            nxt.extend(item)
        out = nxt
    return out


def _raw_target(name, trans, rot, conf, line, problems) -> _Raw | None:
    q = np.array(rot, dtype=float)
    with np.errstate(over="ignore"):  # a huge component: the norm is inf, and reported
        norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        problems.append(f"line {line}: {name}: orientation {list(rot)} is not a unit quaternion (norm {norm:.6g})")
        return None
    if not all(float(c).is_integer() and abs(c) < 1e6 for c in conf):
        problems.append(f"line {line}: {name}: confdata {list(conf)} must be whole numbers")
        return None
    orientation = tuple(float(c) for c in q / norm)
    return _Raw(name, np.array(trans, dtype=float), orientation, tuple(int(c) for c in conf), line)


def _resolve(pending, raws, order, skipped) -> None:
    """Resolve copies and ``Offs`` of known targets, in any order; the rest is skipped."""
    left = list(pending)
    while left:
        progress = False
        still = []
        for name, expression, line in left:
            offs = _OFFS.match(expression)
            reference = offs.group(1) if offs else (_REFERENCE.match(expression).group(1)
                                                    if _REFERENCE.match(expression) else None)
            if reference is None:
                skipped.append((line, f"{name}: computed by {_excerpt(expression)}, which robtest cannot evaluate; "
                                      "left out"))
                continue
            base = raws.get(_canonical(reference))
            if base is None:
                still.append((name, expression, line))
                continue
            delta = np.zeros(3) if offs is None else np.array([float(offs.group(i).replace(" ", "")) for i in (2, 3, 4)])
            raws[name.lower()] = _Raw(name, base.at + delta, base.orientation, base.config, line)
            progress = True
        if not progress:
            for name, expression, line in still:
                skipped.append((line, f"{name}: computed from a target the module does not declare "
                                      f"({_excerpt(expression)}); left out"))
            break
        left = still
    known = set(raws)
    order[:] = [key for key in order if key in known]


def _canonical(reference: str) -> str:
    return re.sub(r"\s+", "", reference).lower()


def _excerpt(expression: str) -> str:
    text = " ".join(expression.split())
    return repr(text if len(text) <= 30 else text[:27] + "...")


def _wobj_uses(code, line_of, raws) -> dict[str, set[str]]:
    """Target (lower-case) -> the work objects (as first written) the module's moves use it with."""
    uses: dict[str, set[str]] = {}
    for move in _MOVE.finditer(code):
        arguments = move.group(1)
        found = _WOBJ_ARGUMENT.search(arguments)
        wobj = found.group(1) if found else "wobj0"
        for word in _WORD.finditer(_WOBJ_ARGUMENT.sub(" ", arguments)):
            key = _canonical(word.group(0))
            if key in raws:
                names = uses.setdefault(key, set())
                if wobj.lower() not in {name.lower() for name in names}:
                    names.add(wobj)
    return uses


def _frame_data(code, value_at, end, name, kind, line, tools, wobjs, problems, line_of) -> None:
    value, error = _aggregate(code, value_at, end)
    if error is not None:
        problems.append(f"line {line_of(error[0])}: {name}: {error[1]}")
        return
    try:
        if kind == "tooldata":
            robhold, (trans, rot), load = value
            mass, cog = load[0], load[1]
            frame = _pose_matrix(trans, rot)
            tools[name.lower()] = RapidTool(name, frame, float(mass), np.array(cog, dtype=float), bool(robhold), line)
        else:
            robhold, ufprog, ufmec, (utrans, urot), (otrans, orot) = value
            frame = _pose_matrix(utrans, urot) @ _pose_matrix(otrans, orot)
            moving = bool(robhold) or not bool(ufprog) or ufmec != 0
            wobjs[name.lower()] = RapidWobj(name, frame, not moving, line)
    except (TypeError, ValueError) as exc:
        what = "[robhold,[[x,y,z],[q]],[mass,[cog],...]]" if kind == "tooldata" else \
            "[robhold,ufprog,ufmec,[[x,y,z],[q]],[[x,y,z],[q]]]"
        problems.append(f"line {line}: {name}: not a literal {kind} {what} ({exc})")


def _pose_matrix(trans, rot) -> np.ndarray:
    if len(trans) != 3 or len(rot) != 4 or not all(isinstance(v, float) for v in [*trans, *rot]):
        raise ValueError("a pose is [[x,y,z],[q1,q2,q3,q4]]")
    q = np.array(rot, dtype=float)
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise ValueError(f"orientation {list(rot)} is not a unit quaternion")
    out = np.eye(4)
    out[:3, :3] = Rotation.from_quat(q / norm, scalar_first=True).as_matrix()
    out[:3, 3] = trans
    return out


def _in_world(placed) -> list[RapidTarget]:
    """The targets in the world frame: each through its work object, all of one object at once."""
    at = np.array([raw.at for raw, _ in placed]).reshape(-1, 3)
    q = np.array([raw.orientation for raw, _ in placed]).reshape(-1, 4)
    by_wobj: dict[int, list[int]] = {}
    for k, (_, wobj) in enumerate(placed):
        if wobj is not None:
            by_wobj.setdefault(id(wobj), []).append(k)
    frames = {id(wobj): wobj.frame for _, wobj in placed if wobj is not None}
    for key, rows in by_wobj.items():
        frame = frames[key]
        turn = Rotation.from_matrix(frame[:3, :3])
        at[rows] = turn.apply(at[rows]) + frame[:3, 3]
        q[rows] = (turn * Rotation.from_quat(q[rows], scalar_first=True)).as_quat(scalar_first=True, canonical=True)
    return [RapidTarget(raw.name, at[k].copy(), tuple(float(c) for c in q[k]) if placed[k][1] is not None
                        else raw.orientation, raw.line, raw.config)
            for k, (raw, _) in enumerate(placed)]


def _aggregate(code: str, start: int, end: int):
    """Parse ``[...]`` of numbers, TRUE/FALSE and strings between ``start`` and ``end``.

    Returns ``(value, None)`` or ``(None, (offset, message))``. A string is
    read as the number of characters it holds (the reader blanks their text).
    """
    stack: list[list] = []
    result = None
    pos = start
    expect_value = True
    while True:
        token = _TOKEN.match(code, pos, end)
        if token is None:
            break
        at = token.start(token.lastgroup)
        pos = token.end()
        kind = token.lastgroup
        text = token.group(kind)
        if kind == "other" or (kind == "word" and text.lower() not in _BOOL) or text in ("(", ")"):
            return None, (at, "value is not a literal [[x,y,z],[q1,q2,q3,q4],[...],[...]] "
                              f"(found {code[at:at + 20].split(';')[0].strip()!r})")
        if result is not None:
            return None, (at, "unexpected text after the value")
        if kind in ("number", "string", "word"):
            if not stack or not expect_value:
                return None, (at, f"misplaced value {text.replace(' ', '')}")
            if kind == "number":
                value = float(text.replace(" ", ""))
                if not math.isfinite(value):
                    return None, (at, f"number {text} is not finite")
            elif kind == "string":
                value = len(text) - 2  # its characters were blanked: only the length is left
            else:
                value = _BOOL[text.lower()]
            stack[-1].append(value)
            expect_value = False
        elif text == "[":
            if stack and not expect_value:
                return None, (at, "missing ',' before '['")
            stack.append([])
            expect_value = True
        elif text == "]":
            if not stack or (expect_value and stack[-1]):
                return None, (at, "unbalanced or misplaced ']'")
            done = stack.pop()
            if stack:
                stack[-1].append(done)
                expect_value = False
            else:
                result = done
        else:  # ","
            if not stack or expect_value:
                return None, (at, "misplaced ','")
            expect_value = True
    if stack or result is None:
        return None, (start, "unbalanced '[' in the value")
    return result, None


def _check_fields(value) -> str | None:
    if not isinstance(value, list) or len(value) != len(_FIELDS) or not all(isinstance(v, list) for v in value):
        return "a robtarget has 4 parts [trans, rot, robconf, extax]"
    for (name, size), part in zip(_FIELDS, value):
        if len(part) != size or not all(isinstance(c, float) for c in part):
            return f"{name} needs {size} numbers, got {len(part)}"
    return None


def _without_comments(text: str) -> str:
    """``text`` with ``!`` comments and the inside of strings blanked, offsets and lines kept.

    A string may hold ``!`` or text that looks like a declaration; neither is code.
    RAPID strings stay on one line and write a quote inside as ``""``, which
    toggles twice here and so needs no special case.
    """
    out = []
    for line in text.split("\n"):
        if '"' not in line:  # most lines: no string, so the first '!' starts a comment
            cut = line.find("!")
            out.append(line if cut < 0 else line[:cut] + " " * (len(line) - cut))
            continue
        chars = list(line)
        in_string = False
        for k, char in enumerate(line):
            if char == '"':
                in_string = not in_string
            elif in_string:
                chars[k] = " "
            elif char == "!":
                chars[k:] = " " * (len(line) - k)
                break
        out.append("".join(chars))
    return "\n".join(out)


class _LineIndex:
    """1-based line of an offset in ``code``, by bisection over its line starts (linear overall)."""

    def __init__(self, code: str):
        self.starts = [m.end() for m in re.finditer("\n", code)]

    def __call__(self, offset: int) -> int:
        return bisect.bisect_right(self.starts, offset) + 1

"""ABB RAPID: a plan as a module a controller loads and runs as planned.

Contract: :func:`emit_rapid` writes ``MODULE <program.module>`` ...
``ENDMODULE``: a header comment (generator, version, scene, status, cost
and bound; no date, so the text is the same on every run), then ``LOCAL``
declarations only, so that nothing clashes with another module of the task:

- ``LOCAL PERS tooldata <program.tool>`` from the TCP (the arm's ``tool:``
  or ``program.tool``'s frame; ``[TRUE, [[x,y,z],[q]], [mass, [cog],
  [1,0,0,0], 0, 0, 0]]``, the load from ``program.payload``, else
  tool0's ``0.001 kg``), unless the tool is ``tool0``;
- ``LOCAL PERS wobjdata <program.wobj>``: user frame = the work object in the
  controller's world frame, object frame identity (``wobj0`` is used as
  ABB's own, the world frame);
- ``LOCAL CONST speeddata robtest_speed_K`` for each speed given in mm/s
  (``[mm/s, 500, 5000, 1000]``, the other components of every ``vN``);
- ``LOCAL CONST jointtarget robtest_start`` (the start's planned joints, deg,
  winding included) when the plan has joints;
- one ``LOCAL CONST robtarget`` per distinct point a ``MoveL``/``MoveJ``
  goes to, in order of first visit: mm with 3 decimals in the work object's
  frame (converted exactly from the scene frame: ``target = wobj^-1 @
  world^-1 @ scene pose``), the quaternion scalar first with 8 decimals,
  the planned confdata ``[cf1, cf4, cf6, cfx]`` (zeros without an arm), no
  external axes (``9E9``).

``PROC main()`` sets ``AccSet 100, 100;`` and ``PathAccLim TRUE\\AccMax:=a,
TRUE\\DecelMax:=a;`` (``a = program.acceleration`` in m/s^2: the TCP
acceleration ``robtest simulate`` models), ``ConfL\\On; ConfJ\\On;`` when
every waypoint has a planned configuration (else ``ConfL\\Off; ConfJ\\Off;``:
the confdata written is zero, which the controller must not enforce), reaches
the start by ``MoveAbsJ robtest_start\\NoEOffs, ...`` (or, without joints,
by a ``MoveJ`` said so in a comment), then one ``MoveL ToPoint, Speed, Zone,
Tool\\WObj:=wobj;`` per move with the move's speed and zone (``program.moves``
overrides; the last move is ``fine``), and ends with ``Stop;`` then
``EXIT;``: a stop at the last point, and, if started again, the end of the
program rather than a new cycle whose first move would leave the planned
path (in continuous run mode the controller restarts ``main`` after its last
line).

Identifiers follow RAPID's rules: an ASCII letter first, then letters, digits
and ``_``, at most 32 characters, no reserved word, no predefined name
(:data:`PREDEFINED_NAMES`: data such as ``v200``, ``z10``, ``tool0``,
``wobj0``, ``pi``; instructions such as ``MoveJ``; functions such as
``Offs``; data types), unique regardless of case (RAPID ignores case), and no
clash with the names the module declares. Point names that break a rule are
*mapped* deterministically (see :func:`rapid_point_names`) and the map is
written as a comment (names quoted as JSON strings with non-ASCII escaped:
controllers read modules as Latin-1, and a comment must stay on one line);
the module, tool and work object names cannot be mapped: they are refused
(:func:`check_program`), before any search.
"""

from __future__ import annotations

import json
import re

import numpy as np

from ..arm.kinematics import poses_from_matrices
from ..arm.model import ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import is_predefined_speed, setting_paths, speed_mm_s, zone_radius_mm
from .common import (check_arm, check_tool, first_problem, header_lines, plan_arm_setup, program_setup,
                     setting_problems)
from .numbers import DEGREE_DECIMALS, MM_DECIMALS, QUATERNION_DECIMALS, fixed

__all__ = [
    "emit_rapid",
    "check_program",
    "rapid_point_names",
    "is_rapid_identifier",
    "RESERVED_WORDS",
    "PREDEFINED_NAMES",
    "MAX_IDENTIFIER_LENGTH",
    "CUSTOM_SPEED_NAME",
    "START_NAME",
    "MIN_ACCELERATION_MM_S2",
]

#: RAPID's reserved words (RAPID kernel reference, "Reserved words"), upper case.
RESERVED_WORDS = frozenset(
    """ALIAS AND BACKWARD CASE CONNECT CONST DEFAULT DIV DO ELSE ELSEIF ENDFOR
    ENDFUNC ENDIF ENDMODULE ENDPROC ENDRECORD ENDTEST ENDTRAP ENDWHILE ERROR EXIT
    FALSE FOR FROM FUNC GOTO IF INOUT LOCAL MOD MODULE NOSTEPIN NOT NOVIEW OR
    PERS PROC RAISE READONLY RECORD RETRY RETURN STEP SYSMODULE TASK TEST THEN TO
    TRAP TRUE TRYNEXT UNDO VAR VIEWONLY WHILE WITH XOR""".split()
)

#: Names RAPID predefines (RAPID reference: Instructions, Functions, Data types, and the
#: predefined data of speeddata, zonedata, tooldata, wobjdata, loaddata, stoppointdata, num):
#: a point, module, tool or work object of that name would hide or clash with it.
PREDEFINED_NAMES = frozenset(name.lower() for name in (
    # predefined data
    "v5 v10 v20 v30 v40 v50 v60 v80 v100 v150 v200 v300 v400 v500 v600 v800 v1000 v1500 v2000 "
    "v2500 v3000 v4000 v5000 v6000 v7000 vmax vrot1 vrot2 vrot5 vrot10 vrot20 vrot50 vrot100 "
    "vlin10 vlin20 vlin50 vlin100 vlin200 vlin500 vlin1000 "
    "fine z0 z1 z5 z10 z15 z20 z30 z40 z50 z60 z80 z100 z150 z200 "
    "tool0 wobj0 load0 loadid inpos20 inpos50 inpos100 stoptime0_5 stoptime1_0 stoptime1_5 "
    "fllwtime0_5 fllwtime1_0 fllwtime1_5 pi diskhome "
    # data types
    "num dnum bool string byte robtarget jointtarget speeddata zonedata tooldata wobjdata loaddata "
    "confdata pose pos orient robjoint extjoint stoppointdata triggdata signaldi signaldo signalai "
    "signalao signalgi signalgo intnum clock iodev dir errnum errstr mecunit tpnum "
    # instructions
    "MoveL MoveJ MoveAbsJ MoveC MoveExtJ MoveLDO MoveJDO MoveCDO MoveLSync MoveJSync MoveCSync "
    "SearchL SearchJ SearchC TriggL TriggJ TriggC ConfL ConfJ AccSet PathAccLim VelSet SingArea "
    "GripLoad Stop StopMove StartMove EXIT Break WaitTime WaitUntil WaitDI WaitDO TPWrite TPErase "
    "TPReadNum TPReadFK SetDO SetAO SetGO PulseDO Reset Set Incr Decr Add Clear ProcCall "
    "ErrWrite RestoPath StorePath Open Close Write Load UnLoad "
    # functions
    "Offs RelTool CRobT CJointT CPos CTool CWObj CalcRobT CalcJointT Abs Sqrt Sin Cos Tan ASin "
    "ACos ATan ATan2 Exp Pow Round Trunc NumToStr StrToVal ValToStr StrLen StrPart OrientZYX "
    "EulerZYX PoseInv PoseMult PoseVect DOutput Present Dim MirPos Distance"
).split())

MAX_IDENTIFIER_LENGTH = 32

#: The speeddata declared for a speed given in mm/s: this, ``_2``, ``_3``, ... in order of first use.
CUSTOM_SPEED_NAME = "robtest_speed"

#: The jointtarget of the start.
START_NAME = "robtest_start"

#: PathAccLim's smallest AccMax/DecelMax (RAPID reference: 0.1 m/s^2).
MIN_ACCELERATION_MM_S2 = 100.0

#: Routine and instructions the module declares or calls: no point, module, tool or work object
#: may take these names.
_ROUTINE_NAMES = ("main",)

#: The other components of a custom speeddata: those of every predefined vN.
_SPEED_ORI_DEG_S, _SPEED_LEAX_MM_S, _SPEED_REAX_DEG_S = 500, 5000, 1000

#: tool0's load, for a declared tool without a payload (RAPID needs a mass > 0).
_NO_LOAD = "[0.001,[0,0,0.001],[1,0,0,0],0,0,0]"

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
_NOT_IDENTIFIER_CHAR = re.compile(r"[^A-Za-z0-9_]")
_EXTERNAL_AXES = "[9E9,9E9,9E9,9E9,9E9,9E9]"

_INDENT = "    "


def is_rapid_identifier(name: str) -> bool:
    """True when ``name`` is a valid RAPID identifier that is not a reserved word.

    Examples
    --------
    >>> is_rapid_identifier("p10"), is_rapid_identifier("10p"), is_rapid_identifier("Module")
    (True, False, False)
    """
    return (
        isinstance(name, str)
        and len(name) <= MAX_IDENTIFIER_LENGTH
        and _IDENTIFIER.match(name) is not None
        and name.upper() not in RESERVED_WORDS
    )


def rapid_point_names(plan: Plan) -> dict[str, str]:
    """The RAPID identifier of every distinct point of ``plan.path``.

    A point keeps its name when it is a valid identifier, not reserved, not
    predefined by RAPID, not used by the module itself and not equal,
    ignoring case, to a name kept before it in the path. Any other name is
    mapped: characters outside ``[A-Za-z0-9_]`` become ``_``, a ``p`` is put
    in front when it does not start with a letter, it is cut to 32
    characters, and ``_2``, ``_3``, ... is appended (cutting further) until
    it is free. Names that are already valid are placed first, so a valid
    name never loses its name to a mapped one.

    Parameters
    ----------
    plan : Plan

    Returns
    -------
    dict
        Point name -> identifier, in order of first visit.

    Raises
    ------
    EmitError
        The module, tool or work object name is not a valid identifier.

    Examples
    --------
    >>> from robtest.plan import Plan, Waypoint
    >>> from robtest.scene.model import ProgramSpec, SearchSpec
    >>> names = ["p10", "P10", "pick 1", "MODULE", "7", "v200", "pi", "MoveJ"]
    >>> plan = Plan("s", "optimal", 0.0, 0.0, tuple(names),
    ...             tuple(Waypoint(n, (0.0, 0.0, 0.0)) for n in names), ProgramSpec(), SearchSpec())
    >>> rapid_point_names(plan)  # doctest: +NORMALIZE_WHITESPACE
    {'p10': 'p10', 'P10': 'P10_2', 'pick 1': 'pick_1', 'MODULE': 'MODULE_2', '7': 'p7',
     'v200': 'v200_2', 'pi': 'pi_2', 'MoveJ': 'MoveJ_2'}
    """
    taken = {name.lower() for name in _module_names(plan)}
    taken.update(word.lower() for word in RESERVED_WORDS)
    taken.update(PREDEFINED_NAMES)
    distinct = list(dict.fromkeys(plan.path))
    kept: dict[str, str] = {}
    for name in distinct:
        if is_rapid_identifier(name) and name.lower() not in taken:
            kept[name] = name
            taken.add(name.lower())
    mapped: dict[str, str] = {}
    for name in distinct:
        if name in kept:
            continue
        identifier = _free_identifier(_sanitized(name), taken)
        taken.add(identifier.lower())
        mapped[name] = identifier
    return {name: kept.get(name) or mapped[name] for name in distinct}


def check_program(program: ProgramSpec, arm: ArmSetup | None = None) -> list[tuple[tuple, str]]:
    """What of ``program`` (and the scene's ``arm``) RAPID cannot write, as ``(path, message)`` pairs.

    The module, tool and work object must be RAPID identifiers, not reserved
    words, not predefined by RAPID (``tool0`` and ``wobj0`` excepted, used
    as ABB's own), distinct from each other and from what the module declares
    (``main``, the speeds, ``robtest_start``), ignoring case as RAPID does;
    every speed and zone must be known; the acceleration at least 100 mm/s^2
    (PathAccLim's least); the tool's TCP known (:func:`~.common.check_tool`);
    a payload needs a declared tool (tool0's load cannot change); ``wobj0``
    cannot be moved; an arm must be ABB's.

    Examples
    --------
    >>> check_program(ProgramSpec(module="Main", tool="robtest_trajectory"))  # doctest: +NORMALIZE_WHITESPACE
    [(('program', 'module'), "'Main' is also the routine main; RAPID needs distinct names, ignoring case"),
     (('program', 'tool'), "the TCP of 'robtest_trajectory' is unknown: give its frame (program.tool: {name,
      at, orientation}, in the flange frame), or use an arm's tool: section")]
    """
    problems = []
    given = [("module", program.module), ("tool", program.tool)]
    if program.wobj is not None:
        given.append(("wobj", program.wobj))
    valid = []
    for key, name in given:
        if not is_rapid_identifier(name):
            problems.append((("program", key),
                             f"{name!r} is not a RAPID identifier (a letter, then letters, digits or _, "
                             f"at most {MAX_IDENTIFIER_LENGTH} characters, not a reserved word)"))
        elif name.lower() in PREDEFINED_NAMES and (key, name.lower()) not in (("tool", "tool0"),
                                                                                ("wobj", "wobj0")):
            problems.append((("program", key), f"{name!r} is a name RAPID predefines; choose another"))
        else:
            valid.append((key, name))
    speeds, zones = setting_paths(program)
    problems += setting_problems([(path, speed) for path, speed in speeds if not is_predefined_speed(speed)],
                                 speed_mm_s)
    problems += setting_problems(zones, zone_radius_mm)
    if not program.acceleration_mm_s2 >= MIN_ACCELERATION_MM_S2:
        problems.append((("program", "acceleration"),
                         f"PathAccLim takes at least 0.1 m/s^2 (100 mm/s^2), got {program.acceleration_mm_s2!r}"))
    taken = {name.lower(): f"the routine {name}" for name in _ROUTINE_NAMES}
    taken[START_NAME] = f"the start's jointtarget {START_NAME}"
    for key, name in valid:
        if name.lower() in taken or name.lower().startswith(CUSTOM_SPEED_NAME):
            what = taken.get(name.lower(), "the name of the speeds the module declares")
            problems.append((("program", key), f"{name!r} is also {what}; RAPID needs distinct names, "
                                               "ignoring case"))
        else:
            taken[name.lower()] = f"program.{key}"
    problems += check_tool(program, arm)
    if program.payload is not None and program.tool == "tool0":
        problems.append((("program", "payload"), "tool0's load cannot change: name the tool (program.tool) "
                                                 "to declare one that carries the payload"))
    if program.wobj is not None and program.wobj.lower() == "wobj0" and program.wobj_frame is not None:
        problems.append((("program", "wobj"), "wobj0 is ABB's world frame and cannot be moved; name the "
                                              "work object"))
    problems += check_arm("rapid", arm)
    return problems


def emit_rapid(plan: Plan) -> str:
    """The RAPID module of ``plan``.

    Parameters
    ----------
    plan : Plan
        A plan with a non-empty path.

    Returns
    -------
    str
        The module's text, lines ending in ``\\n``.

    Raises
    ------
    EmitError
        The plan has no trajectory, or a program setting cannot be written
        (see :func:`check_program`), or a coordinate is not finite.
    """
    setup = program_setup(plan)
    program = plan.program
    first_problem(check_program(program, plan_arm_setup(plan)))
    names = rapid_point_names(plan)
    speed_names = _speed_names([program.speed] + [speed for speed, _ in setup.moves])
    tool = program.tool + (f"\\WObj:={program.wobj}" if program.wobj else "")
    targets = setup.in_wobj()
    at, quaternions = poses_from_matrices(targets)
    configs = setup.configs
    joints = setup.joints

    lines = [f"MODULE {program.module}"]
    lines += [_INDENT + "! " + text for text in header_lines(plan)]
    renamed = {name: ident for name, ident in names.items() if name != ident}
    if renamed:
        lines.append(_INDENT + "! point names mapped to RAPID identifiers:")
        lines += [_INDENT + f"!   {json.dumps(name)} -> {ident}" for name, ident in renamed.items()]
    lines.append("")
    if program.tool != "tool0":
        lines.append(_INDENT + f"LOCAL PERS tooldata {program.tool} := [TRUE,{_pose(setup.tcp)},{_load(program)}];")
    if setup.wobj is not None and program.wobj.lower() != "wobj0":
        lines.append(_INDENT + f"LOCAL PERS wobjdata {program.wobj} := "
                               f"[FALSE,TRUE,\"\",{_pose(setup.wobj)},[[0,0,0],[1,0,0,0]]];")
    for speed, name in speed_names.items():
        if not is_predefined_speed(speed):
            components = [fixed(speed_mm_s(speed, EmitError), MM_DECIMALS)]
            components += [str(v) for v in (_SPEED_ORI_DEG_S, _SPEED_LEAX_MM_S, _SPEED_REAX_DEG_S)]
            lines.append(_INDENT + f"LOCAL CONST speeddata {name} := [{','.join(components)}];")
    if joints is not None:
        values = ",".join(fixed(q, DEGREE_DECIMALS) for q in joints[0])
        lines.append(_INDENT + f"LOCAL CONST jointtarget {START_NAME} := [[{values}],{_EXTERNAL_AXES}];")
    declared = set()
    for k, waypoint in enumerate(plan.waypoints):
        if (k == 0 and joints is not None) or waypoint.name in declared:
            continue
        declared.add(waypoint.name)
        config = "0,0,0,0" if configs is None else ",".join(str(int(c)) for c in configs[k])
        lines.append(_INDENT + f"LOCAL CONST robtarget {names[waypoint.name]} := "
                               f"{_robtarget(at[k], quaternions[k], config)};")
    lines.append("")
    body = _INDENT * 2
    acceleration = fixed(program.acceleration_mm_s2 / 1000.0, 6)
    lines.append(_INDENT + "PROC main()")
    lines.append(body + "! the TCP acceleration robtest simulate models, in m/s^2")
    lines.append(body + "AccSet 100, 100;")
    lines.append(body + f"PathAccLim TRUE\\AccMax:={acceleration}, TRUE\\DecelMax:={acceleration};")
    if configs is not None:
        lines.append(body + "! the planned arm configuration at every target")
        lines.append(body + "ConfL\\On;")
        lines.append(body + "ConfJ\\On;")
    else:
        lines.append(body + "! no arm configuration was planned: the controller keeps the closest one")
        lines.append(body + "ConfL\\Off;")
        lines.append(body + "ConfJ\\Off;")
    start_speed = speed_names[program.speed]
    if joints is not None:
        lines.append(body + "! to the start: a joint move to its planned joints")
        lines.append(body + f"MoveAbsJ {START_NAME}\\NoEOffs, {start_speed}, fine, {tool};")
    else:
        lines.append(body + "! to the start: a joint move (MoveJ), not a planned move: no joints were planned")
        lines.append(body + f"MoveJ {names[plan.path[0]]}, {start_speed}, fine, {tool};")
    lines.append(body + f"! the trajectory: {len(plan.path) - 1} moves")
    for name, (speed, zone) in zip(plan.path[1:], setup.moves):
        lines.append(body + f"MoveL {names[name]}, {speed_names[speed]}, {zone}, {tool};")
    lines.append(body + "! the end: stop at the last point; started again, the program ends instead of")
    lines.append(body + "! driving back to the start by an unplanned move")
    lines.append(body + "Stop;")
    lines.append(body + "EXIT;")
    lines.append(_INDENT + "ENDPROC")
    lines.append("ENDMODULE")
    return "\n".join(lines) + "\n"


def _speed_names(speeds) -> dict:
    """Speed setting -> its speeddata name: predefined names as they are, mm/s numbered in order."""
    out: dict = {}
    custom = 0
    for speed in speeds:
        if speed in out:
            continue
        if is_predefined_speed(speed):
            out[speed] = speed
        else:
            custom += 1
            out[speed] = CUSTOM_SPEED_NAME if custom == 1 else f"{CUSTOM_SPEED_NAME}_{custom}"
    return out


def _module_names(plan: Plan) -> list[str]:
    """Names the module declares or refers to; the first three must be identifiers."""
    program = plan.program
    fixed_names = [("program.module", program.module), ("program.tool", program.tool)]
    if program.wobj is not None:
        fixed_names.append(("program.wobj", program.wobj))
    for where, name in fixed_names:
        if not is_rapid_identifier(name):
            raise EmitError(
                f"{where}: {name!r} is not a RAPID identifier (a letter, then letters, digits "
                f"or _, at most {MAX_IDENTIFIER_LENGTH} characters, not a reserved word)"
            )
    speeds = _speed_names([program.speed] + [m.speed for m in program.moves if m.speed is not None])
    return [name for _, name in fixed_names] + list(speeds.values()) + [START_NAME, *_ROUTINE_NAMES]


def _sanitized(name: str) -> str:
    text = _NOT_IDENTIFIER_CHAR.sub("_", name)
    if not text[:1].isascii() or not text[:1].isalpha():
        text = "p" + text
    return text[:MAX_IDENTIFIER_LENGTH]


def _free_identifier(base: str, taken: set[str]) -> str:
    if base.lower() not in taken and base.upper() not in RESERVED_WORDS:
        return base
    k = 2
    while True:
        suffix = f"_{k}"
        candidate = base[: MAX_IDENTIFIER_LENGTH - len(suffix)] + suffix
        if candidate.lower() not in taken:
            return candidate
        k += 1


def _quaternion_text(q) -> str:
    return ",".join(fixed(c, QUATERNION_DECIMALS) for c in q)


def _pose(matrix: np.ndarray) -> str:
    """``[[x,y,z],[q1,q2,q3,q4]]`` of a ``(4, 4)`` frame."""
    at, q = poses_from_matrices(matrix[None])
    return f"[[{','.join(fixed(v, MM_DECIMALS) for v in at[0])}],[{_quaternion_text(q[0])}]]"


def _load(program: ProgramSpec) -> str:
    if program.payload is None:
        return _NO_LOAD
    cog = ",".join(fixed(v, MM_DECIMALS) for v in program.payload.cog_mm)
    return f"[{fixed(program.payload.mass_kg, 6)},[{cog}],[1,0,0,0],0,0,0]"


def _robtarget(at, quaternion, config: str) -> str:
    position = ",".join(fixed(v, MM_DECIMALS) for v in at)
    return f"[[{position}],[{_quaternion_text(quaternion)}],[{config}],{_EXTERNAL_AXES}]"

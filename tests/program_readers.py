"""Readers of the programs robtest writes, written apart from the emitters, for round trips.

Each reader parses a program with its own patterns and its own rotation
conversions (Rodrigues' formula, Euler angles multiplied out by hand) and
returns plain numbers: poses as ``(4, 4)`` matrices in mm, joints in degrees.
Besides the values, each has a structure checker (``*_structure``) that
lists what breaks the language's layout; the mutation tests feed it broken
programs.
"""

from __future__ import annotations

import importlib.util
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


# --- rotations, by hand --------------------------------------------------------------------


def rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def matrix_from_quaternion(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_from_rotation_vector(r) -> np.ndarray:
    """Rodrigues' formula."""
    r = np.asarray(r, float)
    angle = np.linalg.norm(r)
    if angle < 1e-15:
        return np.eye(3)
    k = r / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def pose(rotation, at) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = at
    return out


def rotation_angle(a, b) -> float:
    """The angle (rad) of the rotation between two rotation matrices."""
    c = (np.trace(np.asarray(a)[:3, :3].T @ np.asarray(b)[:3, :3]) - 1.0) / 2.0
    return float(math.acos(max(-1.0, min(1.0, c))))


# --- URScript ------------------------------------------------------------------------------


@dataclass
class URProgram:
    name: str
    tcp: np.ndarray
    payload: tuple | None
    start_joints: np.ndarray | None
    start_pose: np.ndarray | None
    moves: list = field(default_factory=list)  # (pose mm, a m/s^2, v m/s, r m)


def _ur_pose(text: str) -> np.ndarray:
    values = [float(v) for v in text.split(",")]
    assert len(values) == 6, text
    return pose(matrix_from_rotation_vector(values[3:]), np.array(values[:3]) * 1000.0)


def read_urscript(text: str) -> URProgram:
    lines = text.split("\n")
    name = re.fullmatch(r"def ([A-Za-z_]\w*)\(\):", lines[0]).group(1)
    tcp = payload = start_joints = start_pose = None
    moves = []
    for line in lines[1:]:
        code = line.split("#", 1)[0].strip()
        if not code or code == "end":
            continue
        if m := re.fullmatch(r"set_tcp\(p\[([^\]]*)\]\)", code):
            tcp = _ur_pose(m.group(1))
        elif m := re.fullmatch(rf"set_payload\(({NUMBER}), \[([^\]]*)\]\)", code):
            payload = (float(m.group(1)), [float(v) * 1000 for v in m.group(2).split(",")])
        elif m := re.fullmatch(rf"movej\(\[([^\]]*)\], a=({NUMBER}), v=({NUMBER})\)", code):
            start_joints = np.degrees([float(v) for v in m.group(1).split(",")])
        elif m := re.fullmatch(rf"movej\(p\[([^\]]*)\], a=({NUMBER}), v=({NUMBER})\)", code):
            start_pose = _ur_pose(m.group(1))
        elif m := re.fullmatch(rf"movel\(p\[([^\]]*)\], a=({NUMBER}), v=({NUMBER}), r=({NUMBER})\)", code):
            moves.append((_ur_pose(m.group(1)), float(m.group(2)), float(m.group(3)), float(m.group(4))))
        else:
            raise ValueError(f"unknown URScript line {line!r}")
    return URProgram(name, tcp, payload, start_joints, start_pose, moves)


def urscript_structure(text: str) -> list[str]:
    """What breaks a program for the script port: ``def`` first, ``end`` last, known calls only."""
    problems = []
    lines = text.split("\n")
    if not re.fullmatch(r"def [A-Za-z_]\w*\(\):", lines[0]):
        problems.append("the first line is not 'def name():'")
    if text.rstrip("\n").split("\n")[-1] != "end":
        problems.append("the last line is not 'end'")
    if not text.endswith("\n"):
        problems.append("no newline at the end")
    if sum(1 for ln in lines if ln.startswith("def ")) != 1 or sum(1 for ln in lines if ln.strip() == "end") != 1:
        problems.append("not exactly one def ... end")
    for number, line in enumerate(lines[1:-2], start=2):
        code = line.split("#", 1)[0].strip()
        if line and not line.startswith("  "):
            problems.append(f"line {number}: not indented inside def")
        if code and not re.fullmatch(r"(movej|movel|set_tcp|set_payload)\((.*)\)", code):
            problems.append(f"line {number}: unexpected statement {code!r}")
        if code.count("(") != code.count(")") or code.count("[") != code.count("]"):
            problems.append(f"line {number}: unbalanced brackets")
        if "speedl" in code:
            problems.append(f"line {number}: speedl")
    try:
        program = read_urscript(text)
    except (ValueError, AttributeError, AssertionError) as exc:
        return problems + [f"unreadable: {exc}"]
    radii = [r for _, _, _, r in program.moves]
    if radii and radii[-1] != 0:
        problems.append("the last move blends")
    ends = [program.start_pose if program.start_pose is not None else None] + [m[0] for m in program.moves]
    for k in range(1, len(program.moves)):
        if ends[k] is None:
            continue
        before = np.linalg.norm(ends[k][:3, 3] - ends[k - 1][:3, 3]) if ends[k - 1] is not None else np.inf
        after = np.linalg.norm(ends[k + 1][:3, 3] - ends[k][:3, 3])
        if radii[k - 1] * 1000 > min(before, after) / 2 + 1e-6:
            problems.append(f"move {k}: blend {radii[k - 1]} m beyond half a neighbouring move")
    return problems


# --- KRL -----------------------------------------------------------------------------------


def krl_frame(text: str) -> np.ndarray:
    values = dict((k, float(v)) for k, v in re.findall(rf"([XYZABC]) ({NUMBER})", text))
    assert set(values) == set("XYZABC"), text
    return pose(rot_z(values["A"]) @ rot_y(values["B"]) @ rot_x(values["C"]),
                [values["X"], values["Y"], values["Z"]])


@dataclass
class KRLProgram:
    name: str
    start_joints: np.ndarray
    tool: np.ndarray
    base: np.ndarray | None
    load: tuple | None
    acceleration: float
    moves: list = field(default_factory=list)  # (point name, pose, vel m/s, cdis mm or None)
    comments: dict = field(default_factory=dict)


def read_krl(src: str, dat: str) -> KRLProgram:
    data = {}
    comments = {}
    for line in dat.split("\n")[1:-2]:
        if line.startswith(";"):
            continue
        m = re.fullmatch(r"DECL (AXIS|FRAME) (\w+)=(\{[^}]*\})(?: ; (.*))?", line)
        if m is None:
            raise ValueError(f"unknown .dat line {line!r}")
        data[m.group(2)] = (m.group(1), m.group(3))
        comments[m.group(2)] = m.group(4)
    name = re.match(r"DEF (\w+)\( \)", src).group(1)
    start = tool = base = load = None
    acceleration = None
    vel = cdis = None
    moves = []
    for line in src.split("\n")[1:]:
        code = line.split(";", 1)[0].strip()
        if not code or code == "END" or code.startswith("BAS ("):
            continue
        if m := re.fullmatch(r"\$TOOL = (\w+)", code):
            tool = krl_frame(data[m.group(1)][1])
        elif m := re.fullmatch(r"\$BASE = (\$?\w+)", code):
            base = None if m.group(1) == "$NULLFRAME" else krl_frame(data[m.group(1)][1])
        elif m := re.fullmatch(rf"\$LOAD = \{{M ({NUMBER}),CM (\{{[^}}]*\}}),J \{{X 0,Y 0,Z 0\}}\}}", code):
            load = (float(m.group(1)), krl_frame(m.group(2))[:3, 3])
        elif m := re.fullmatch(rf"\$ACC\.CP = ({NUMBER})", code):
            acceleration = float(m.group(1))
        elif m := re.fullmatch(rf"\$VEL\.CP = ({NUMBER})", code):
            vel = float(m.group(1))
        elif m := re.fullmatch(rf"\$APO\.CDIS = ({NUMBER})", code):
            cdis = float(m.group(1))
        elif m := re.fullmatch(r"PTP (\w+)", code):
            kind, value = data[m.group(1)]
            assert kind == "AXIS"
            axes = dict(re.findall(rf"(A\d) ({NUMBER})", value))
            start = np.array([float(axes[f"A{i}"]) for i in range(1, 7)])
        elif m := re.fullmatch(r"LIN (\w+)( C_DIS)?", code):
            moves.append((m.group(1), krl_frame(data[m.group(1)][1]), vel, cdis if m.group(2) else None))
        else:
            raise ValueError(f"unknown .src line {line!r}")
    return KRLProgram(name, start, tool, base, load, acceleration, moves, comments)


def krl_structure(src: str, dat: str) -> list[str]:
    problems = []
    src_lines = src.rstrip("\n").split("\n")
    dat_lines = dat.rstrip("\n").split("\n")
    m = re.fullmatch(r"DEF (\w{1,24})\( \)", src_lines[0])
    if m is None:
        problems.append("the .src does not start with 'DEF name( )'")
    if src_lines[-1] != "END":
        problems.append("the .src does not end with END")
    d = re.fullmatch(r"DEFDAT (\w{1,24})", dat_lines[0])
    if d is None or dat_lines[-1] != "ENDDAT":
        problems.append("the .dat is not DEFDAT name ... ENDDAT")
    if m and d and m.group(1).lower() != d.group(1).lower():
        problems.append("DEF and DEFDAT names differ")
    if sum(1 for ln in src_lines if re.match(r"\s*PTP ", ln)) != 1:
        return problems + ["not exactly one PTP (the start)"]
    try:
        program = read_krl(src, dat)
    except (ValueError, AttributeError, AssertionError, KeyError) as exc:
        return problems + [f"unreadable: {exc}"]
    ptp = next(i for i, ln in enumerate(src_lines) if ln.startswith("PTP "))
    first_lin = next((i for i, ln in enumerate(src_lines) if ln.startswith("LIN ")), len(src_lines))
    if first_lin < ptp:
        problems.append("a LIN before the PTP to the start")
    for label in ("$TOOL", "$BASE", "$ACC.CP"):
        at = next((i for i, ln in enumerate(src_lines) if ln.startswith(label + " =")), None)
        if at is None or at > ptp:
            problems.append(f"{label} not set before the motion")
    if program.moves and program.moves[-1][3] is not None:
        problems.append("the last LIN approximates")
    if any(vel is None for _, _, vel, _ in program.moves):
        problems.append("a LIN before $VEL.CP is set")
    for i, (name, _, _, cdis) in enumerate(program.moves):
        if cdis is not None and not 0 < cdis:
            problems.append(f"LIN {name}: C_DIS with $APO.CDIS {cdis}")
    return problems


# --- FANUC TP ------------------------------------------------------------------------------


@dataclass
class FanucProgram:
    name: str
    instructions: list
    positions: dict  # index -> dict(uf, ut, config, joints | matrix)
    line_count: int


def read_fanuc(text: str) -> FanucProgram:
    sections = re.split(r"^/(PROG|ATTR|MN|POS|END)\b", text, flags=re.MULTILINE)
    name = re.match(r"\s+(\w+)", sections[2]).group(1)
    attributes = sections[4]
    line_count = int(re.search(r"LINE_COUNT\t= (\d+);", attributes).group(1))
    instructions = []
    for line in sections[6].strip("\n").split("\n"):
        m = re.fullmatch(r"\s*(\d+):  (.*) ;", line)
        instructions.append((int(m.group(1)), m.group(2)))
    positions = {}
    for block in re.finditer(r"P\[(\d+)\]\{\n   GP1:\n(.*?)\n\};", sections[8], flags=re.DOTALL):
        body = block.group(2)
        entry = {"uf": int(re.search(r"UF : (\d+)", body).group(1)), "ut": int(re.search(r"UT : (\d+)", body).group(1))}
        if "CONFIG" in body:
            entry["config"] = re.search(r"CONFIG : '([^']*)'", body).group(1)
            v = {k: float(x) for k, x in re.findall(rf"\b([XYZWPR]) = ({NUMBER}) (?:mm|deg)", body)}
            entry["matrix"] = pose(rot_z(v["R"]) @ rot_y(v["P"]) @ rot_x(v["W"]), [v["X"], v["Y"], v["Z"]])
        else:
            j = dict(re.findall(rf"J(\d)= ({NUMBER}) deg", body))
            entry["joints"] = np.array([float(j[str(i)]) for i in range(1, 7)])
        positions[int(block.group(1))] = entry
    return FanucProgram(name, instructions, positions, line_count)


def fanuc_structure(text: str) -> list[str]:
    problems = []
    order = re.findall(r"^/(PROG|ATTR|MN|POS|END)\b", text, flags=re.MULTILINE)
    if order != ["PROG", "ATTR", "MN", "POS", "END"]:
        return [f"sections {order}, not /PROG /ATTR /MN /POS /END"]
    try:
        program = read_fanuc(text)
    except (AttributeError, KeyError, ValueError) as exc:
        return [f"unreadable: {exc}"]
    numbers = [n for n, _ in program.instructions]
    if numbers != list(range(1, len(numbers) + 1)):
        problems.append("line numbers are not 1, 2, ...")
    if program.line_count != len(numbers):
        problems.append(f"LINE_COUNT {program.line_count} but {len(numbers)} lines")
    used = []
    for n, instruction in program.instructions:
        if instruction.startswith("!") or instruction in ("UFRAME_NUM=0", "UTOOL_NUM=1"):
            continue
        m = re.fullmatch(r"(J|L) P\[(\d+)\] (\d+)(%|mm/sec) (FINE|CNT\d+)", instruction)
        if m is None:
            problems.append(f"line {n}: unknown instruction {instruction!r}")
            continue
        if (m.group(1) == "J") != (m.group(4) == "%"):
            problems.append(f"line {n}: {m.group(1)} with {m.group(4)}")
        used.append(int(m.group(2)))
    if set(used) != set(program.positions):
        problems.append(f"positions used {sorted(set(used))} but declared {sorted(program.positions)}")
    for i, entry in program.positions.items():
        if "config" in entry and not re.fullmatch(r"[NF] [UD] [TB], -?\d+, -?\d+, -?\d+", entry["config"]):
            problems.append(f"P[{i}]: CONFIG {entry['config']!r}")
    return problems


# --- abb_motion_program_exec ---------------------------------------------------------------


def load_abb_mpe(text: str, tmp_path: Path, name: str = "exported_abb_mpe"):
    """Import the exported script as a module (abb_motion_program_exec must be installed)."""
    path = tmp_path / f"{name}.py"
    path.write_text(text, encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules.pop(name, None)
    spec.loader.exec_module(module)
    return module


# --- RAPID ---------------------------------------------------------------------------------

RAPID_RESERVED = set(
    "ALIAS AND BACKWARD CASE CONNECT CONST DEFAULT DIV DO ELSE ELSEIF ENDFOR ENDFUNC ENDIF "
    "ENDMODULE ENDPROC ENDRECORD ENDTEST ENDTRAP ENDWHILE ERROR EXIT FALSE FOR FROM FUNC GOTO IF "
    "INOUT LOCAL MOD MODULE NOSTEPIN NOT NOVIEW OR PERS PROC RAISE READONLY RECORD RETRY RETURN "
    "STEP SYSMODULE TASK TEST THEN TO TRAP TRUE TRYNEXT UNDO VAR VIEWONLY WHILE WITH XOR".split()
)
RAPID_SPEEDS = {f"v{n}" for n in (5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800,
                                  1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000)} | {"vmax"}
RAPID_ZONES = {"fine", "z0", "z1", "z5", "z10", "z15", "z20", "z30", "z40", "z50", "z60", "z80", "z100",
               "z150", "z200"}
#: A few of RAPID's predefined names (data, instructions, functions) no declaration may take.
RAPID_PREDEFINED = {n.lower() for n in RAPID_SPEEDS | RAPID_ZONES} | {
    "tool0", "wobj0", "load0", "pi", "main", "movel", "movej", "moveabsj", "movec", "offs", "reltool",
    "crobt", "cjointt", "stop", "accset", "pathacclim", "confl", "confj", "robtarget", "jointtarget",
    "speeddata", "zonedata", "tooldata", "wobjdata", "num", "bool", "string"}
_N = r"-?\d+(?:\.\d+)?"
_TRANS = rf"\[{_N},{_N},{_N}\]"
_QUAT = rf"\[{_N},{_N},{_N},{_N}\]"
_EXTAX = r"\[9E9,9E9,9E9,9E9,9E9,9E9\]"
RAPID_VALUES = {
    "robtarget": re.compile(rf"\[{_TRANS},{_QUAT},\[-?\d+,-?\d+,-?\d+,-?\d+\],{_EXTAX}\]\Z"),
    "jointtarget": re.compile(rf"\[\[{_N},{_N},{_N},{_N},{_N},{_N}\],{_EXTAX}\]\Z"),
    "speeddata": re.compile(rf"\[{_N},500,5000,1000\]\Z"),
    "tooldata": re.compile(rf"\[TRUE,\[{_TRANS},{_QUAT}\],\[(\d+(?:\.\d+)?),{_TRANS},\[1,0,0,0\],0,0,0\]\]\Z"),
    "wobjdata": re.compile(rf'\[FALSE,TRUE,"",\[{_TRANS},{_QUAT}\],\[\[0,0,0\],\[1,0,0,0\]\]\]\Z'),
}
_STORAGE = {"robtarget": "CONST", "jointtarget": "CONST", "speeddata": "CONST", "tooldata": "PERS",
            "wobjdata": "PERS"}


def rapid_identifier_ok(name: str) -> bool:
    return (len(name) <= 32 and re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name) is not None
            and name.upper() not in RAPID_RESERVED)


def rapid_structure(text: str) -> list[str]:
    """Everything wrong with a module robtest writes (empty when it is sound)."""
    problems = []
    code = [ln.split("!")[0].strip() for ln in text.splitlines()]
    code = [ln for ln in code if ln]
    head = re.fullmatch(r"MODULE ([A-Za-z]\w*)", code[0]) if code else None
    if head is None:
        return ["does not start with MODULE name"]
    module = head.group(1)
    if code[-1] != "ENDMODULE":
        problems.append("does not end with ENDMODULE")
    if module.lower() == "main":
        problems.append("a module named main")
    declared: dict[str, str] = {}
    used: set[str] = set()
    in_proc = False
    body: list[str] = []
    procs = 0
    for ln in code[1:-1]:
        if ln == "PROC main()":
            if in_proc or procs:
                problems.append("more than one PROC or nested PROC")
            in_proc, procs = True, procs + 1
            continue
        if ln == "ENDPROC":
            if not in_proc:
                problems.append("unbalanced ENDPROC")
            in_proc = False
            continue
        if not ln.endswith(";"):
            problems.append(f"statement without ';': {ln}")
            continue
        if in_proc:
            body.append(ln[:-1])
            continue
        decl = re.fullmatch(r"LOCAL (CONST|PERS) (\w+) (\w+) := (.*);", ln)
        if decl is None:
            problems.append(f"not a LOCAL declaration at module level: {ln}")
            continue
        storage, kind, name, value = decl.groups()
        if kind not in RAPID_VALUES:
            problems.append(f"unexpected data type {kind}")
            continue
        if storage != _STORAGE[kind]:
            problems.append(f"{kind} {name} declared {storage}")
        if not rapid_identifier_ok(name) or name.lower() in RAPID_PREDEFINED or name.lower() == module.lower():
            problems.append(f"invalid identifier {name}")
        if name.lower() in declared:
            problems.append(f"duplicate identifier {name}")
        declared[name.lower()] = kind
        m = RAPID_VALUES[kind].match(value)
        if m is None:
            problems.append(f"malformed {kind} {name}")
        elif kind == "tooldata" and not float(m.group(1)) > 0:
            problems.append(f"tooldata {name} without mass")
    if in_proc:
        problems.append("unclosed PROC")
    if procs != 1:
        problems.append("no PROC main()")
    motions = []
    for statement in body:
        m = re.fullmatch(r"(MoveAbsJ|MoveJ|MoveL) (\w+)(\\NoEOffs)?, (\w+), (\w+), (\w+)(?:\\WObj:=(\w+))?", statement)
        if m is None:
            if statement in ("AccSet 100, 100", "ConfL\\On", "ConfL\\Off", "ConfJ\\On", "ConfJ\\Off", "Stop", "EXIT"):
                motions.append(statement)
                continue
            acc = re.fullmatch(rf"PathAccLim TRUE\\AccMax:=({_N}), TRUE\\DecelMax:=({_N})", statement)
            if acc and float(acc.group(1)) >= 0.1 and acc.group(1) == acc.group(2):
                motions.append("PathAccLim")
                continue
            problems.append(f"unexpected statement: {statement}")
            continue
        instruction, target, noeoffs, speed, zone, tool, wobj = m.groups()
        motions.append(instruction)
        wanted = "jointtarget" if instruction == "MoveAbsJ" else "robtarget"
        if declared.get(target.lower()) != wanted:
            problems.append(f"{instruction} to undeclared {wanted} {target}")
        if (noeoffs is not None) != (instruction == "MoveAbsJ"):
            problems.append(f"{instruction} {target}: \\NoEOffs misplaced")
        if speed not in RAPID_SPEEDS and declared.get(speed.lower()) != "speeddata":
            problems.append(f"{instruction} speed {speed} is not speeddata")
        if zone not in RAPID_ZONES:
            problems.append(f"{instruction} zone {zone} is not zonedata")
        if tool != "tool0" and declared.get(tool.lower()) != "tooldata":
            problems.append(f"{instruction} tool {tool} is not declared")
        if wobj is not None and wobj != "wobj0" and declared.get(wobj.lower()) != "wobjdata":
            problems.append(f"{instruction} work object {wobj} is not declared")
        used.update(n.lower() for n in (target, speed, tool, wobj or "wobj0"))
    moves = [i for i, s in enumerate(motions) if s in ("MoveAbsJ", "MoveJ", "MoveL")]
    if not moves or motions[moves[0]] not in ("MoveAbsJ", "MoveJ"):
        problems.append("the start is not reached by a joint move")
    if any(motions[i] != "MoveL" for i in moves[1:]):
        problems.append("a joint move after the start")
    if motions[-2:] != ["Stop", "EXIT"]:
        problems.append("main does not end with Stop; EXIT;")
    for needed in ("AccSet 100, 100", "PathAccLim"):
        if needed not in motions[:moves[0] if moves else None]:
            problems.append(f"no {needed} before the motion")
    if not any(s.startswith("ConfL") for s in motions[:moves[0] if moves else None]):
        problems.append("no ConfL before the motion")
    last = [s for s in body if s.startswith("MoveL ")]
    if last and last[-1].split(",")[2].strip() != "fine":
        problems.append("the last move is not fine")
    unused = [n for n in declared if n not in used]
    if unused:
        problems.append(f"declared but not used: {unused}")
    return problems


def rapid_moves(text: str) -> list[tuple[str, str, str, str]]:
    """``(instruction, target, speed, zone)`` of every motion instruction, in order."""
    return re.findall(r"^\s*(MoveAbsJ|MoveJ|MoveL) (\w+)(?:\\NoEOffs)?, (\w+), (\w+),", text, flags=re.MULTILINE)


def rapid_jointtarget(text: str, name: str) -> np.ndarray:
    m = re.search(rf"jointtarget {name} := \[\[([^\]]*)\]", text)
    return np.array([float(v) for v in m.group(1).split(",")])

"""Hypothesis strategies for what is not scene reading: command lines, execution logs, result files.

``command_lines(name)`` draws the argument list of one command from the
command's own parser (every option it has, other helpers' included), with
values a careful user gives and values a careless or hostile one gives, then
mutates some of them (a dropped or repeated word, an unknown option, an
option without its value). Paths are templates filled in by the test:
``{in}`` the folder of input files, ``{out}`` a fresh output folder,
``@input`` the first file the command reads. ``damaged_logs()`` and
``damaged_results()`` draw the bytes of logs (CSV, UR RTDE, ABB RAPID
logger) and result files, valid ones and ones broken at 1-4 places.
"""

from __future__ import annotations

import copy
import json

from hypothesis import strategies as st

# -- command lines -----------------------------------------------------------------------------

#: Inputs the test's folder holds, by kind (file names in ``{in}``).
SCENES = ["fig3.yaml", "cell.yaml", "small.yaml", "bad.yaml", "empty.yaml", "binary.yaml", "missing.yaml",
          # an arm's (ABB and KUKA), mesh zones (whole, truncated, garbage, missing, not a mesh)
          "arm.yaml", "kuka.yaml", "mesh.yaml", "mesh-truncated.yaml", "mesh-garbage.yaml",
          "mesh-missing.yaml", "mesh-device.yaml"]
PLANS = ["plan.json", "fig3-plan.json", "interrupted.json", "damaged.json", "truncated.json",
         "list.json", "missing.json", "arm-plan.json", "arm-damaged.json"]
LOGS = ["pass.csv", "fail.csv", "rtde.csv", "abb.txt", "semicolon.csv", "bad.csv", "empty.csv",
        "missing.csv", "joints.csv", "joints-fail.csv", "abb-joints.txt", "mpe.csv"]
GRAPHS = ["graph.json", "plan.json", "missing.json"]

_INPUTS = {"scene": SCENES, "plan": PLANS, "log": LOGS, "graph": GRAPHS}

_ODD_PATHS = ["{in}", "{out}", "/dev/null", "", "-", "{out}/missing/x", "/proc/self/status"]

#: Output paths: fresh names, the user's own files and folder, missing folders, devices, an input.
OUTPUTS = ["{out}/a.json", "{out}/b.csv", "{out}/c.xml", "{out}/d.png", "{out}/e.svg", "{out}/f.html",
           "{out}/g.yaml", "{out}/sub", "{out}/foreign.txt", "{out}/foreign.json", "{out}/foreign_dir",
           "{out}/missing/x.json", "{out}", "/dev/null", "@input"]

_NUMBERS = ["0", "1", "2", "-1", "0.5", "3.5", "1e-9", "1e-300", "1e9", "1e300", "1e400", "nan", "inf",
            "-inf", "abc", "", "1,5", "0x10", "١٢", "10" * 40]
#: Time limits stay short, so that a drawn command line ends within a second.
_TIMES = ["0.05", "0.1", "0.3", "0", "-1", "nan", "inf", "1e-9", "abc", ""]
_WHOLE = ["0", "1", "2", "3", "10", "-1", "1.5", "1e3", "999999999999999999999", "x", ""]
_SIZES = ["256M", "1G", "64K", "500", "1", "50%", "0", "-1G", "lots", "1e30", ""]
_NAMES = ["p10", "p20", "p1", "a", "t", "x", "robot", "", " ", "é", "p10 p20", "x" * 300, "--", "\x00"]
_FAULTS = [f"{kind}{amount}" for kind in ("miss", "slow", "lag", "overshoot", "offset", "noise", "stop",
                                          "wobble", "")
           for amount in ("", ":0", ":1", ":0.5", ":2", ":-1", ":1e9", ":1e-9", ":nan", ":x", ":99")] + [
    f"{kind}{joint}{amount}" for kind in ("joint-slow", "joint-lag", "joint-offset", "joint-noise")
    for joint in ("", ":1", ":6", ":0", ":7", ":x") for amount in ("", ":0.5", ":1e9", ":-1", ":nan")]
_TARGETS = ["rapid", "urscript", "rapid,urscript", "urscript, rapid", "kuka", "", ",", "rapid,rapid",
            "krl", "fanuc", "abb_mpe", "krl,fanuc,abb_mpe", "rapid,abb_mpe", "rapid,urscript,krl,fanuc,abb_mpe"]
_COLUMNS = ["x,y,z", "X_m,Y_m,Z_m", "x,y", "a,b,c,d", ",,", "t,x,y"]
_UNITS = ["mm,s", "m,ms", "m", "mm", "deg", "rad", "in", "mm,s,deg", "", "x=1"]

#: Option destination -> its pool of values, where the destination says more than the type.
_BY_DEST = {
    "time_limit": _TIMES, "timeout": _TIMES, "max_memory": _SIZES, "fault": _FAULTS, "target": _TARGETS,
    "columns": _COLUMNS, "joint_columns": _COLUMNS + ["j1,j2,j3,j4,j5,j6"],
    "orientation_columns": _COLUMNS + ["qw,qx,qy,qz"], "units": _UNITS,
    "points": _WHOLE + ["100000000", "40"], "zones": _WHOLE + ["100000000"], "seed": _WHOLE + ["-5"], "workers": _WHOLE,
    "start": _NAMES, "end": _NAMES, "time_column": _NAMES, "delimiter": [",", ";", "\\t", "tab", "space",
                                                                         "", "ab", "\n"],
}
_OUTPUT_DESTS = {"json", "junit", "plot", "output", "output_dir", "report", "npz"}


def _pool(action) -> list[str]:
    dest = action.dest
    if dest in _BY_DEST:
        return _BY_DEST[dest]
    if dest in _INPUTS:
        return [f"{{in}}/{name}" for name in _INPUTS[dest]] + _ODD_PATHS
    if dest in _OUTPUT_DESTS:
        return OUTPUTS
    if action.choices:
        return [str(c) for c in action.choices] + ["", "nope", str(list(action.choices)[0]).upper()]
    name = getattr(action.type, "__name__", "")
    if "whole" in name or name == "parse" or action.type is int:
        return _WHOLE
    if "float" in name:
        return _NUMBERS
    return _NAMES + _NUMBERS


def _command_parser(name: str):
    from robtest.cli import build_parser

    parser = build_parser(name)
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices[name]


@st.composite
def command_lines(draw, name: str) -> list[str]:
    """The arguments after ``robtest`` for command ``name``: valid, odd, then perhaps mutated."""
    parser = _command_parser(name)
    words: list[str] = [name]
    options: list[list[str]] = []
    for action in parser._actions:
        if action.dest in ("help",):
            continue
        pool = _pool(action)
        if not action.option_strings:  # a positional: almost always there
            if draw(st.integers(0, 19)):
                words.append(draw(st.sampled_from(pool)))
            continue
        flag = draw(st.sampled_from(action.option_strings))
        times = draw(st.sampled_from([0, 0, 1, 1, 2] if action.dest == "fault" else [0, 0, 1]))
        for _ in range(times):
            if action.nargs == 0:
                options.append([flag])
            elif action.nargs == "?" and draw(st.booleans()):
                options.append([flag])
            else:
                options.append([flag, draw(st.sampled_from(pool))])
    options = draw(st.permutations(options)) if options else options
    for option in options:
        words.extend(option)
    if draw(st.integers(0, 3)) == 0:  # the memory limit before the command, as a user may put it
        words[:0] = ["--max-memory", draw(st.sampled_from(_SIZES))]
    return draw(_mutated(words))


@st.composite
def _mutated(draw, words: list[str]) -> list[str]:
    words = list(words)
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 2]))):
        how = draw(st.sampled_from(["drop", "repeat", "insert", "swap"]))
        k = draw(st.integers(0, max(len(words) - 1, 0)))
        if how == "drop" and len(words) > 1:
            del words[k]
        elif how == "repeat" and words:
            words.insert(k, words[k])
        elif how == "insert":
            words.insert(k, draw(st.sampled_from(["--nope", "-", "--", "-x", "--json", "-o", "--force",
                                                  "--help", "extra", "{out}/z.json"])))
        elif how == "swap" and len(words) > 1:
            j = draw(st.integers(0, len(words) - 1))
            words[k], words[j] = words[j], words[k]
    return words


# -- execution logs ----------------------------------------------------------------------------

_FIELDS = ["", "nan", "inf", "-inf", "1e400", "-1e308", "abc", "0x10", "1,5", "١٢", "1e-320", "9" * 400,
           "+", "-", ".", "1.2.3", " 1 ", "\t", '"1"', "NULL"]


@st.composite
def damaged_logs(draw, valid: dict[str, bytes]) -> tuple[str, bytes]:
    """``(name, bytes)``: one of the ``valid`` logs (name -> bytes) unchanged or broken at 1-4 places."""
    name = draw(st.sampled_from(sorted(valid)))
    data = valid[name]
    if draw(st.integers(0, 4)) == 0:
        return name, data
    lines = data.split(b"\n")
    for _ in range(draw(st.integers(1, 4))):
        how = draw(st.sampled_from(["truncate", "drop line", "repeat line", "field", "garbage line",
                                    "delimiter", "header", "bom", "crlf", "nul", "reverse", "scale time",
                                    "binary", "only header", "empty"]))
        k = draw(st.integers(0, max(len(lines) - 1, 0)))
        if how == "truncate":
            text = b"\n".join(lines)
            lines = text[: draw(st.integers(0, len(text)))].split(b"\n")
        elif how == "drop line" and lines:
            del lines[k]
        elif how == "repeat line" and lines:
            lines.insert(k, lines[k])
        elif how == "field" and lines:
            sep = b" " if b"," not in lines[k] and b";" not in lines[k] else (b";" if b";" in lines[k] else b",")
            fields = lines[k].split(sep)
            j = draw(st.integers(0, len(fields) - 1))
            fields[j] = draw(st.sampled_from(_FIELDS)).encode()
            lines[k] = sep.join(fields)
        elif how == "garbage line":
            lines.insert(k, draw(st.text(max_size=40)).encode("utf-8", "surrogatepass"))
        elif how == "delimiter" and lines:
            lines[k] = lines[k].replace(b",", b";").replace(b" ", b",")
        elif how == "header" and lines:
            lines[0] = draw(st.sampled_from([b"t,x,y", b"t,x,y,z,z", b"time,a,b,c", b"", b"# comment",
                                             b"t,x,y,z\xff", lines[0] + b",extra"]))
        elif how == "bom":
            lines[0] = b"\xef\xbb\xbf" + lines[0] if lines else b"\xef\xbb\xbf"
        elif how == "crlf":
            lines = [line + b"\r" for line in lines]
        elif how == "nul" and lines:
            lines[k] = lines[k][:3] + b"\x00" + lines[k][3:]
        elif how == "reverse":
            lines = lines[:1] + lines[1:][::-1]
        elif how == "scale time" and len(lines) > 2:
            lines[k] = b"1e30" + lines[k][lines[k].find(b","):] if b"," in lines[k] else lines[k]
        elif how == "binary":
            return name, draw(st.binary(max_size=200))
        elif how == "only header":
            lines = lines[:1]
        elif how == "empty":
            return name, b""
    return name, b"\n".join(lines)


# -- result files ------------------------------------------------------------------------------

_VALUES = [None, True, False, 0, -1, 1, 2**70, 1e308, -1e308, 1e-320, 0.5, "", "abc", "p10", "optimal",
           "feasible", [], {}, [0, 0, 0], [1, 0, 0, 0], [0, 0], [[1]], {"x": 1}, "x" * 10_000]


def _places(value, path=()):
    yield path
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _places(v, path + (k,))
    elif isinstance(value, list):
        for k, v in enumerate(value):
            yield from _places(v, path + (k,))


@st.composite
def damaged_results(draw, valid: dict[str, dict]) -> tuple[str, bytes]:
    """``(name, bytes)``: one of the ``valid`` result files (name -> data), as JSON, perhaps broken.

    Broken in its data (a value replaced, a key removed or added, lists in
    lists) or in its text (cut, not UTF-8, a NaN, a second document, nesting
    beyond any recursion limit).
    """
    name = draw(st.sampled_from(sorted(valid)))
    data = copy.deepcopy(valid[name])
    for _ in range(draw(st.sampled_from([0, 1, 1, 2, 3, 4]))):
        places = [p for p in _places(data) if p]
        if not places:
            break
        path = draw(st.sampled_from(places))
        parent = data
        for key in path[:-1]:
            parent = parent[key]
        how = draw(st.sampled_from(["value", "value", "remove", "add", "nested", "duplicate"]))
        if how == "value":
            parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(_VALUES)))
        elif how == "remove":
            del parent[path[-1]]
        elif how == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["colour", "interrupted", "stats", "robtest", "ñ"]))] = \
                copy.deepcopy(draw(st.sampled_from(_VALUES)))
        elif how == "nested":
            nested: object = 1
            for _ in range(draw(st.sampled_from([2, 10, 50]))):
                nested = [nested]
            parent[path[-1]] = nested
        elif how == "duplicate" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[path[-1]]))
    try:
        text = json.dumps(data, indent=2).encode()
    except (ValueError, RecursionError):
        text = b"{"
    how = draw(st.sampled_from(["none"] * 6 + ["cut", "latin-1", "nan", "two", "bom", "nul", "deep"]))
    if how == "deep":  # nesting beyond any recursion limit, written as text
        depth = draw(st.sampled_from([100, 3000, 100_000]))
        text = text.replace(b'"p10"', b"[" * depth + b"1" + b"]" * depth, 1)
    elif how == "cut":
        text = text[: draw(st.integers(0, len(text)))]
    elif how == "latin-1":
        text = text.replace(b'"', b'"\xe9', 1)
    elif how == "nan":
        text = text.replace(b"0.0", b"NaN", 1)
    elif how == "two":
        text = text + b"\n{}"
    elif how == "bom":
        text = b"\xef\xbb\xbf" + text
    elif how == "nul":
        text = text[:10] + b"\x00" + text[10:]
    return name, text


# -- mesh files --------------------------------------------------------------------------------


@st.composite
def damaged_meshes(draw, valid: dict[str, bytes]) -> tuple[str, bytes]:
    """``(name, bytes)``: one of the ``valid`` mesh files (STL, OBJ) unchanged or broken at 1-3 places."""
    name = draw(st.sampled_from(sorted(valid)))
    data = bytearray(valid[name])
    if draw(st.integers(0, 4)) == 0:
        return name, bytes(data)
    for _ in range(draw(st.integers(1, 3))):
        how = draw(st.sampled_from(["truncate", "bytes", "text", "number", "count"]))
        k = draw(st.integers(0, max(len(data) - 1, 0)))
        if how == "truncate":
            del data[k:]
        elif how == "bytes":
            data[k:k + 4] = draw(st.binary(min_size=1, max_size=4))
        elif how == "text":
            data[k:k] = draw(st.sampled_from([b"nan ", b"1e400 ", b"\n", b"v 1 2\n", b"f 1 2 99\n",
                                              b"facet normal\n", b"endsolid\n", b"\x00"]))
        elif how == "number":  # a float of a binary STL set to something odd
            at = 84 + 4 * draw(st.integers(0, 8))
            data[at:at + 4] = draw(st.sampled_from([b"\x00\x00\xc0\x7f", b"\x00\x00\x80\x7f",
                                                    b"\xff\xff\x7f\x7f", b"\x00\x00\x00\x00"]))
        elif how == "count":  # a binary STL's triangle count
            data[80:84] = draw(st.sampled_from([b"\x00\x00\x00\x00", b"\xff\xff\xff\xff",
                                                b"\x01\x00\x00\x00", b"\x00\x00\x00\x10"]))
    return name, bytes(data)

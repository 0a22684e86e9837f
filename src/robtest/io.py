"""Output files: JSON at disk speed, written all or nothing, never over a user's file unasked.

Contract:

- :func:`json_text` / :func:`json_bytes` / :func:`json_chunks` give every
  JSON file robtest writes one stable layout (indented by two spaces, a list
  of plain values on one line: a graph of a million arcs is a million short
  lines), encoded by orjson. :class:`Rows` is a list of flat rows held as
  columns (a graph's arcs), encoded block by block into the same bytes as
  the list itself without a Python object per row, so that writing a graph
  file needs a fraction of the graph's own memory.
- :func:`write_outputs` is the one way robtest writes files. Every file of
  one command is written to a temporary file in its own folder and synced;
  only when all of them are complete are they renamed into place, together,
  with SIGINT and SIGTERM held (:func:`robtest.interrupt.interruptions_held`)
  and the folders synced. Any failure before that (a full disk, a read-only
  folder, an interruption) removes the temporary files and leaves every
  existing file as it was: a command's files are all written or none.
- Ownership: each folder robtest writes into keeps a manifest
  (:data:`MANIFEST_NAME`) of the files robtest wrote there, with their
  SHA-256. A file may be replaced only when the manifest says robtest wrote
  it and its content has not changed since; any other existing file (the
  user's, or one edited since, or a symbolic link) is refused, every one
  named, unless ``force``. Folders, devices, pipes and the command's own
  input files are never replaced. :func:`check_outputs` applies the same
  rules without writing (before a long search).
- Every refusal or failure is an :class:`~robtest.errors.OutputError` that
  names the path (exit status 2).
"""

from __future__ import annotations

import errno
import hashlib
import math
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import orjson

from .errors import OutputError
from .interrupt import interruptions_held

if TYPE_CHECKING:  # numpy is imported only where rows are encoded: start-up stays light
    import numpy as np

__all__ = [
    "Rows",
    "Chunks",
    "Streamed",
    "json_text",
    "json_bytes",
    "json_chunks",
    "read_json",
    "write_outputs",
    "check_outputs",
    "rounded",
    "FILE_DECIMALS",
    "MANIFEST_NAME",
    "TEMP_SUFFIX",
]

#: Decimals of the numbers robtest writes into its JSON files: a micrometre, a microsecond.
FILE_DECIMALS = 6

#: The file in each output folder that lists what robtest wrote there.
MANIFEST_NAME = ".robtest-manifest.json"

#: Temporary files end so; only a killed process (SIGKILL, power loss) leaves one behind.
TEMP_SUFFIX = ".robtest-tmp"

#: Bytes of encoded rows per chunk: large for numpy's speed, small next to any graph.
CHUNK_BYTES = 8 * 2**20


def rounded(value: float | None, digits: int = FILE_DECIMALS) -> float | None:
    """``value`` rounded for a result file (None stays None): the same number, the same text.

    Examples
    --------
    >>> rounded(2.0 / 3.0), rounded(None), rounded(7, 0)
    (0.666667, None, 7.0)
    """
    return None if value is None else round(float(value), digits)


# -- JSON ----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Rows:
    """A JSON list of flat rows, held as columns and encoded block by block.

    Attributes
    ----------
    columns : tuple
        One entry per column: a tuple of texts (the column holds indices
        into it) or None (the column holds numbers).
    blocks : callable
        ``blocks()`` yields the rows block after block, each block a tuple
        of one ``(k,)`` array per column (int indices, or numbers).

    The text is the one the same list of lists would have.

    Examples
    --------
    >>> import numpy as np
    >>> rows = Rows((("a", "b"), None), lambda: [(np.array([0, 1]), np.array([1.5, 2.0]))])
    >>> print(json_text({"arcs": rows}), end="")
    {
      "arcs": [
        ["a", 1.5],
        ["b", 2.0]
      ]
    }
    """

    columns: tuple[tuple[str, ...] | None, ...]
    blocks: Callable[[], Iterable[tuple[np.ndarray, ...]]]


@dataclass(frozen=True, eq=False)
class Chunks:
    """File content written piece by piece, never held whole: ``make()`` yields its bytes.

    Iterating it again makes the content again.
    """

    make: Callable[[], Iterable[bytes]]

    def __iter__(self) -> Iterator[bytes]:
        return iter(self.make())

    def __bytes__(self) -> bytes:
        return b"".join(self.make())


@dataclass(frozen=True, eq=False)
class Streamed:
    """File content a function writes into the open temporary file: ``write(file)``.

    For formats whose writer needs a file it can seek in (a zip archive such
    as a columnar ``.npz`` graph): ``file`` is a binary file open for reading
    and writing, positioned at its start; what ``write`` leaves in it is the
    content. ``write`` is called once, when :func:`write_outputs` writes.
    """

    write: Callable[[BinaryIO], object]


def json_text(data) -> str:
    """``data`` as stable, indented JSON text ending in a newline.

    A list of plain values (a position, an arc ``[from, to, cost]``) stays on
    one line, so that a graph of a million arcs is a million short lines.
    Numbers are written as Python writes them (``1e-05``, ``0.1``); NaN and
    infinities are refused (ValueError), as JSON has no such numbers.

    Examples
    --------
    >>> print(json_text({"arcs": [["a", "b", 1.5]], "n": 2}), end="")
    {
      "arcs": [
        ["a", "b", 1.5]
      ],
      "n": 2
    }
    """
    return json_bytes(data).decode("utf-8")


def json_bytes(data) -> bytes:
    """:func:`json_text` as UTF-8 bytes."""
    return b"".join(json_chunks(data))


def json_chunks(data) -> Iterator[bytes]:
    """:func:`json_text` as UTF-8 bytes, in pieces of about :data:`CHUNK_BYTES` or less.

    A :class:`Rows` anywhere in ``data`` is encoded block by block, so the
    whole text is never in memory at once.

    Raises
    ------
    ValueError
        A float that is NaN or infinite.
    TypeError
        A value JSON cannot hold, or a text that is not valid Unicode.
    """
    pending: list[bytes] = []
    size = 0
    for piece in _layout(data):
        blocks = [piece] if isinstance(piece, bytes) else _rows(*piece)
        for block in blocks:
            pending.append(block)
            size += len(block)
            if size >= CHUNK_BYTES:
                yield b"".join(pending)
                pending, size = [], 0
    pending.append(b"\n")
    yield b"".join(pending)


def _layout(data) -> list:
    """The text of ``data`` in the layout of the module's contract, as a list of pieces.

    Each piece is bytes, or ``(rows, indent)`` where a :class:`Rows` is to be
    encoded (block by block, by :func:`_rows`). Built by appending to one
    list (three times faster than generators nested as deep as the data),
    every scalar joined to the text before it: a bytes object from orjson
    holds about 4 KB whatever its length, and 300,000 of them kept in a
    list took 600 MB to write a check report of 4 MB.
    """
    out: list = []
    _append(data, b"", out)
    return out


def _append(value, indent: bytes, out: list) -> None:
    if isinstance(value, dict):
        if not value:
            out.append(b"{}")
            return
        inner = indent + b"  "
        before = b"{\n" + inner
        for key, item in value.items():
            _member(before + _string(str(key)) + b": ", item, inner, out)
            before = b",\n" + inner
        out.append(b"\n" + indent + b"}")
    elif isinstance(value, Rows):
        out.append((value, indent))
    elif _is_array(value):
        _append(value.tolist(), indent, out)
    elif isinstance(value, (list, tuple)):
        if all(_is_plain(v) for v in value):
            out.append(b"[" + b", ".join(map(_scalar, value)) + b"]")
            return
        inner = indent + b"  "
        before = b"[\n" + inner
        for item in value:
            _member(before, item, inner, out)
            before = b",\n" + inner
        out.append(b"\n" + indent + b"]")
    else:
        out.append(_scalar(value))


def _member(head: bytes, item, inner: bytes, out: list) -> None:
    """``head``, then ``item`` at ``inner``: one piece when the item is plain."""
    if _is_plain(item):
        out.append(head + _scalar(item))
    else:
        out.append(head)
        _append(item, inner, out)


#: Types written by :func:`_scalar` alone, found without an ``isinstance`` chain.
_PLAIN = frozenset((str, int, float, bool, type(None)))


def _is_plain(value) -> bool:
    """True for a value written on its own (no dict, list, tuple, :class:`Rows` or array)."""
    return type(value) in _PLAIN or (not isinstance(value, (dict, list, tuple, Rows))
                                     and not _is_array(value))


_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def _is_array(value) -> bool:
    """True for a numpy array (written as the list it holds); numpy is not imported for it."""
    numpy = sys.modules.get("numpy")
    return numpy is not None and isinstance(value, numpy.ndarray)

#: Between these magnitudes (and at 0) orjson writes a float as Python does
#: (shortest digits, no exponent); outside, Python's ``1e-05`` and ``1e+16``
#: are orjson's ``0.00001`` and ``1e16`` or ``1e+16`` (by version), so Python writes those.
_POSITIONAL = (1e-4, 1e16)


def _string(text: str) -> bytes:
    try:
        return orjson.dumps(text)
    except orjson.JSONEncodeError:
        raise TypeError(f"text {text[:40]!r} is not valid Unicode (it holds a lone surrogate)") from None


def _scalar(value) -> bytes:
    """One plain value, written as Python's json module writes it."""
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"Out of range float values are not JSON compliant: {value!r}")
        if value and not _POSITIONAL[0] <= abs(value) < _POSITIONAL[1]:
            return float.__repr__(value).encode()
    elif isinstance(value, int) and not isinstance(value, bool) and not -2**63 <= value < 2**64:
        return int.__repr__(value).encode()  # beyond orjson's 64 bits
    try:
        return orjson.dumps(value, option=_NUMPY)
    except orjson.JSONEncodeError as exc:
        raise TypeError(f"cannot write {value!r} as JSON: {exc}") from None


def _rows(rows: Rows, indent: bytes) -> Iterator[bytes]:
    """The text of a :class:`Rows`: ``[``, one row a line at ``indent`` + 2, ``]``."""
    import numpy as np
    tables: dict[int, np.ndarray] = {}  # a table of texts used by two columns is encoded once
    for texts in rows.columns:
        if texts is not None and id(texts) not in tables:
            # copied: orjson's bytes hold about 4 KB each (80 MB for 20,000 names)
            tables[id(texts)] = _fixed([bytes(memoryview(_string(t))) for t in texts])
    labels = [None if texts is None else tables[id(texts)] for texts in rows.columns]
    start = b",\n" + indent + b"  ["
    first = True
    for block in rows.blocks():
        if len(block) != len(labels):
            raise ValueError(f"a block of {len(block)} columns for {len(labels)}")
        count = len(block[0])
        if count == 0:
            continue
        # the width of a row bounds the rows per pass, so that a pass stays near CHUNK_BYTES
        width = len(start) + 2 * len(labels) + sum(
            24 if table is None else table.shape[1] for table in labels)
        step = max(1, CHUNK_BYTES // width)
        for lo in range(0, count, step):
            text = _encode_rows([column[lo: lo + step] for column in block], labels, start)
            yield b"[" + text[1:] if first else text  # the first row has no comma before it
            first = False
    yield b"[]" if first else b"\n" + indent + b"]"


def _fixed(texts: list[bytes]) -> np.ndarray:
    """``(len(texts), width) uint8``: each text left-aligned, padded with zero bytes."""
    import numpy as np

    table = np.array(texts, dtype=bytes) if texts else np.zeros(0, "S1")  # numpy finds the widest
    return table.view(np.uint8).reshape(len(texts), -1)


def _encode_rows(columns: list[np.ndarray], labels: list, start: bytes) -> bytes:
    """Rows ``start`` + ``a, b, c`` + ``]``: fixed-width byte fields, then the padding dropped.

    Neither encoded texts nor numbers hold a zero byte (JSON writes NUL as
    ``\\u0000``), so removing the zero padding leaves exactly the rows.
    """
    import numpy as np

    fields: list[np.ndarray] = [np.frombuffer(start, np.uint8)]
    for k, (column, table) in enumerate(zip(columns, labels)):
        if k:
            fields.append(np.frombuffer(b", ", np.uint8))
        fields.append(_numbers(column) if table is None else table[column])
    fields.append(np.frombuffer(b"]", np.uint8))
    count = len(columns[0])
    out = np.empty((count, sum(f.shape[-1] for f in fields)), np.uint8)
    at = 0
    for f in fields:
        out[:, at: at + f.shape[-1]] = f
        at += f.shape[-1]
    flat = out.ravel()
    return flat[flat != 0].tobytes()


def _numbers(values: np.ndarray) -> np.ndarray:
    """``(k, width) uint8``: each number as Python's json module writes it, zero-padded."""
    import numpy as np

    values = np.asarray(values)
    if values.dtype.kind == "f":
        bad = ~np.isfinite(values)
        if bad.any():
            raise ValueError("Out of range float values are not JSON compliant: "
                             f"{float(values[bad][0])!r}")
    elif values.dtype.kind not in "iu":
        raise TypeError(f"a column of numbers holds {values.dtype}")
    texts = orjson.dumps(values, option=_NUMPY)[1:-1].split(b",")
    if values.dtype.kind == "f":
        size = np.abs(values)
        outside = (size > 0) & ((size < _POSITIONAL[0]) | (size >= _POSITIONAL[1]))
        for k in np.flatnonzero(outside).tolist():
            texts[k] = float.__repr__(float(values[k])).encode()
    return _fixed(texts)


def read_json(path: str | Path, error=OutputError) -> dict:
    """Parse a JSON file, raising ``error`` with the file and line on failure.

    A pipe or a device is refused before reading; a file larger than the
    memory limit is refused too.
    """
    from .limits import memory_limit
    from .scene.files import read_file_bytes

    p = Path(path)
    data, why = read_file_bytes(p, memory_limit()[0])
    if data is None:
        raise error(f"{p}: {why}")
    try:
        return orjson.loads(data)
    except orjson.JSONDecodeError as exc:
        raise error(f"{p}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None


# -- writing -------------------------------------------------------------------------------------


Content = str | bytes | Chunks | Streamed


@dataclass
class _Manifest:
    """What robtest wrote in one folder: file name -> SHA-256, and each file's size.

    ``pending`` holds the digests of files being put in place: after a crash
    in the middle, both the old and the new content count as robtest's.
    ``sets`` names groups of files that are replaced together (``plan -o``).
    """

    files: dict[str, str] = field(default_factory=dict)
    sizes: dict[str, int] = field(default_factory=dict)
    pending: dict[str, str] = field(default_factory=dict)
    sets: dict[str, list[str]] = field(default_factory=dict)

    def owns(self, name: str, path: Path, size: int) -> bool:
        digests = {d for d in (self.files.get(name), self.pending.get(name)) if d}
        if not digests:
            return False
        if name in self.sizes and self.sizes[name] != size and not self.pending.get(name):
            return False  # changed since: no need to read it
        return _file_digest(path) in digests

    def data(self) -> dict:
        out: dict = {"robtest": 1, "files": dict(sorted(self.files.items())),
                     "sizes": dict(sorted(self.sizes.items()))}
        if self.pending:
            out["pending"] = dict(sorted(self.pending.items()))
        if self.sets:
            out["sets"] = {k: sorted(v) for k, v in sorted(self.sets.items())}
        return out


def _read_manifest(folder: Path) -> _Manifest:
    """The folder's manifest; empty when there is none or it is damaged (then nothing is ours)."""
    try:
        data = orjson.loads((folder / MANIFEST_NAME).read_bytes())
    except (OSError, orjson.JSONDecodeError):
        return _Manifest()
    if not isinstance(data, dict):
        return _Manifest()

    def table(key, kind) -> dict:
        value = data.get(key)
        if not isinstance(value, dict):
            return {}
        return {str(k): v for k, v in value.items() if isinstance(v, kind) and not isinstance(v, bool)}

    sets = {k: [str(n) for n in v] for k, v in table("sets", list).items()}
    return _Manifest(table("files", str), table("sizes", int), table("pending", str), sets)


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(2**20), b""):
                h.update(block)
    except OSError:
        return ""
    return h.hexdigest()


@dataclass
class _Target:
    path: Path
    content: Content | None  # None: an earlier output of the set, removed if it is still ours
    temp: Path | None = None
    backup: Path | None = None
    digest: str = ""
    size: int = 0
    existed: bool = False
    placed: bool = False


def check_outputs(paths: Iterable[str | Path], *, force: bool = False,
                  folders: Iterable[str | Path] = (), inputs: Iterable[str | Path] = ()) -> None:
    """Raise unless every one of ``paths`` may be written (the rules of the module's contract).

    Call it before long work, so that a refusal comes first;
    :func:`write_outputs` checks again when it writes.

    Parameters
    ----------
    paths : iterable of str or Path
        The files a command will write.
    force : bool
        Replace existing files robtest did not write (or that changed since).
    folders : iterable of str or Path
        Output folders the command may create (``-o DIR``); any other file's
        folder must exist.
    inputs : iterable of str or Path
        Files the command reads: never replaced.

    Raises
    ------
    OutputError
        Every conflict, each path named.
    """
    targets = _targets([(p, b"") for p in paths])  # pairs: the same path twice is seen, not merged
    _check(targets, force, _creatable(folders), [Path(p) for p in inputs], {})


def write_outputs(files: Mapping[str | Path, Content], *, force: bool = False,
                  folders: Iterable[str | Path] = (), inputs: Iterable[str | Path] = (),
                  output_set: str | None = None, known: Iterable[str | Path] = ()) -> list[Path]:
    """Write every ``path -> content`` of one command, all or nothing; return the paths written.

    Parameters
    ----------
    files : mapping
        Path -> text (written as UTF-8), bytes, :class:`Chunks` or :class:`Streamed`.
    force, folders, inputs
        As for :func:`check_outputs`.
    output_set : str, optional
        The name of a group of files replaced together in each of
        ``folders`` (``"plan"``: what ``plan -o DIR`` writes): the files of
        that group an earlier run wrote there and this one does not write
        (the programs of a trajectory that no longer exists) are removed
        with the rest, when they are still robtest's.
    known : iterable of str or Path
        Files of ``files`` the caller has read and recognised as robtest's by
        their content (a benchmark's runs file it resumes): replaced like
        files of the manifest.

    Returns
    -------
    list of Path
        The files written, in the order given (manifests left out).

    Raises
    ------
    OutputError
        A refusal (see :func:`check_outputs`), or a file that could not be
        written (a full disk, a read-only folder): nothing was changed.
    """
    targets = _targets(files)
    if not targets:
        return []
    creatable = _creatable(folders)
    input_paths = [Path(p) for p in inputs]
    known_paths = {Path(os.path.abspath(p)) for p in known}
    manifests = {folder: _read_manifest(folder) for folder in _folders_of(targets) if folder.is_dir()}
    _check(targets, force, creatable, input_paths, manifests, known_paths)
    created = _make_folders(_folders_of(targets))
    handles: dict[Path, int] = {}
    try:
        for folder in sorted(_folders_of(targets)):
            handles[folder] = _lock(folder)
        # Under the lock another robtest cannot change what we checked.
        manifests = {folder: _read_manifest(folder) for folder in handles}
        _check(targets, force, creatable, input_paths, manifests, known_paths)
        stale = _stale(targets, creatable, output_set, manifests)
        _write_all_or_nothing(targets + stale, manifests, output_set, creatable, handles)
    except BaseException:
        with interruptions_held():
            for folder in reversed(created):
                try:
                    folder.rmdir()
                except OSError:
                    pass  # not empty: something else is in it now
        raise
    finally:
        for fd in handles.values():
            os.close(fd)
    return [t.path for t in targets]


def _targets(files: Mapping | Iterable[tuple]) -> list[_Target]:
    targets: list[_Target] = []
    seen: dict[Path, str] = {}
    for path, content in (files.items() if isinstance(files, Mapping) else files):
        p = Path(path)
        if p.name in ("", ".", "..") or p.name == MANIFEST_NAME:
            raise OutputError(f"{p}: not a file name robtest can write")
        key = Path(os.path.abspath(p))
        if key in seen:
            raise OutputError(f"{p}: named for two outputs of one command")
        seen[key] = str(p)
        targets.append(_Target(p, content))
    return targets


def _folders_of(targets: list[_Target]) -> list[Path]:
    return list(dict.fromkeys(_folder(t.path) for t in targets))


def _folder(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _creatable(folders) -> list[Path]:
    return [Path(os.path.abspath(f)) for f in folders]


def _check(targets, force: bool, creatable: list[Path], inputs: list[Path], manifests,
           known: set[Path] = frozenset()) -> None:
    """Raise OutputError naming every target that may not be written."""
    hard: list[str] = []
    foreign: list[str] = []
    for folder in _folders_of(targets):
        problem = _folder_problem(folder, creatable)
        if problem:
            raise OutputError(problem)
    for t in targets:
        try:
            st = os.lstat(t.path)
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise OutputError(f"{t.path}: cannot look at it ({exc.strerror})") from None
        if stat.S_ISDIR(st.st_mode):
            hard.append(f"{t.path}: is a folder")
        elif not (stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode)):
            hard.append(f"{t.path}: is not a regular file (a device, pipe or socket); "
                        "robtest writes regular files only")
        elif any(_same_file(t.path, i) for i in inputs):
            hard.append(f"{t.path}: is also an input of this command; write to another file")
        elif force or (stat.S_ISREG(st.st_mode) and Path(os.path.abspath(t.path)) in known):
            continue
        elif stat.S_ISLNK(st.st_mode):
            foreign.append(str(t.path))
        else:
            folder = _folder(t.path)
            manifest = manifests.get(folder)
            if manifest is None:
                manifest = manifests[folder] = _read_manifest(folder)
            if not manifest.owns(t.path.name, t.path, st.st_size):
                foreign.append(str(t.path))
    if hard:
        raise OutputError("; ".join(hard))
    if foreign:
        raise OutputError(
            "not overwriting files that robtest did not write (or that changed since): "
            + ", ".join(foreign) + "; use --force to replace them")


def _folder_problem(folder: Path, creatable: list[Path]) -> str | None:
    """Why files cannot go into ``folder`` (None: they can, or it may be created)."""
    if folder.is_dir():
        return _unwritable(folder)
    if folder.exists() or folder.is_symlink():
        return f"{folder}: exists and is not a folder"
    here = Path(os.path.abspath(folder))
    if any(here == c or c in here.parents for c in creatable):
        parent = here.parent
        while not parent.exists() and not parent.is_symlink():
            parent = parent.parent
        if not parent.is_dir():
            return f"{parent}: exists and is not a folder"
        return _unwritable(parent)
    return f"{folder}: no such folder (create it first)"


def _unwritable(folder: Path) -> str | None:
    """Why nothing can be written into the existing ``folder``, or None."""
    if os.access(folder, os.W_OK | os.X_OK):
        return None
    reason = _WRITE_ERRORS[errno.EROFS if _read_only(folder) else errno.EACCES]
    return f"{folder}: cannot write into this folder ({reason})"


def _read_only(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _make_folders(folders: list[Path]) -> list[Path]:
    """Create the missing ``folders`` (and parents); return those created, outermost first."""
    created: list[Path] = []
    for folder in folders:
        missing = []
        here = Path(os.path.abspath(folder))
        while not here.exists():
            missing.append(here)
            here = here.parent
        for path in reversed(missing):
            try:
                path.mkdir()
            except FileExistsError:
                continue
            except OSError as exc:
                for done in reversed(created):
                    try:
                        done.rmdir()
                    except OSError:
                        pass
                what = _WRITE_ERRORS.get(exc.errno, exc.strerror)
                raise OutputError(f"{path}: cannot create this folder ({what})") from None
            created.append(path)
    return created


def _lock(folder: Path) -> int:
    """An open descriptor of ``folder``, locked against other robtest processes writing there."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError as exc:
        raise OutputError(f"{folder}: cannot open this folder ({exc.strerror})") from None
    try:
        import fcntl

        fcntl.flock(fd, fcntl.LOCK_EX)
    except (ImportError, OSError):
        pass  # no locks on this system or file system: robtest processes must not overlap there
    except BaseException:
        os.close(fd)
        raise
    return fd


def _stale(targets, creatable, output_set, manifests) -> list[_Target]:
    """The files of ``output_set`` an earlier run left in ``creatable`` folders, still robtest's."""
    if output_set is None:
        return []
    written = {Path(os.path.abspath(t.path)) for t in targets}
    stale = []
    for folder, manifest in manifests.items():
        if Path(os.path.abspath(folder)) not in creatable:
            continue
        for name in manifest.sets.get(output_set, []):
            path = folder / name
            if Path(os.path.abspath(path)) in written or not path.is_file() or path.is_symlink():
                continue
            if manifest.owns(name, path, path.stat().st_size):
                stale.append(_Target(path, None))
    return stale


def _write_all_or_nothing(targets: list[_Target], manifests, output_set, creatable, handles) -> None:
    """Temporary files first (all of them), then every rename at once; undo on any failure."""
    extra: list[Path] = []  # temporary manifests and backups, removed in every case
    try:
        for t in targets:
            t.existed = t.path.exists()
            if t.content is not None:
                t.temp, t.digest, t.size = _write_temp(t.path, t.content)
            if t.existed:
                t.backup = _backup(t.path)
                if t.backup:
                    extra.append(t.backup)
        steps = []
        for folder in handles:
            mine = [t for t in targets if _folder(t.path) == folder]
            before = manifests[folder]
            after = _Manifest(dict(before.files), dict(before.sizes), {}, dict(before.sets))
            for t in mine:
                name = t.path.name
                if t.content is None:
                    after.files.pop(name, None)
                    after.sizes.pop(name, None)
                else:
                    after.files[name], after.sizes[name] = t.digest, t.size
            if output_set is not None and Path(os.path.abspath(folder)) in creatable:
                after.sets[output_set] = [t.path.name for t in mine if t.content is not None]
            intent = _Manifest(before.files, before.sizes,
                               {t.path.name: t.digest for t in mine if t.content is not None},
                               before.sets)
            manifest_path = folder / MANIFEST_NAME
            intent_temp = _write_temp(manifest_path, json_bytes(intent.data()))[0]
            final_temp = _write_temp(manifest_path, json_bytes(after.data()))[0]
            extra += [intent_temp, final_temp]
            steps.append((folder, manifest_path, intent_temp, final_temp, mine))
    except BaseException as exc:
        with interruptions_held():
            _remove([t.temp for t in targets] + extra)
        if isinstance(exc, OSError):
            raise OutputError(_write_error(exc) + "; nothing was written") from None
        raise
    with interruptions_held():
        try:
            for folder, manifest_path, intent_temp, final_temp, mine in steps:
                os.replace(intent_temp, manifest_path)
                os.fsync(handles[folder])  # the intent is on disk before any file changes
                for t in mine:
                    if t.content is None:
                        os.unlink(t.path)
                    else:
                        os.replace(t.temp, t.path)
                    t.placed = True
                os.replace(final_temp, manifest_path)
                os.fsync(handles[folder])
        except BaseException as exc:
            undone = _undo(targets)
            _remove([t.temp for t in targets if not t.placed] + extra)
            if not isinstance(exc, OSError):
                raise
            raise OutputError(_write_error(exc) + ("; nothing was changed" if undone else
                              "; some files could not be put back: check the folder")) from None
        _remove(extra)


def _write_temp(path: Path, content: Content) -> tuple[Path, str, int]:
    """Write ``content`` to a new temporary file beside ``path``, synced: (its path, SHA-256, size)."""
    folder = _folder(path)
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        mode = 0o666 & ~_umask()
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.name[:80]}.", suffix=TEMP_SUFFIX, dir=folder)
    except OSError as exc:
        exc.filename = str(path)  # the user named this file, not the temporary one
        raise
    temp = Path(name)
    h = hashlib.sha256()
    size = 0
    try:
        os.fchmod(fd, mode)
        if isinstance(content, Streamed):
            size = _write_streamed(fd, content, h)
        else:
            for chunk in _chunks_of(content):
                h.update(chunk)
                size += len(chunk)
                _write_all(fd, chunk)
        os.fsync(fd)
    except BaseException as exc:
        os.close(fd)
        temp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            exc.filename = str(path)
        raise
    os.close(fd)
    return temp, h.hexdigest(), size


def _write_streamed(fd: int, content: Streamed, h) -> int:
    """Let ``content`` write into ``fd``, then read it back into ``h``: the size written."""
    with os.fdopen(os.dup(fd), "w+b") as fh:
        content.write(fh)
        fh.flush()
        fh.seek(0)
        size = 0
        while chunk := fh.read(CHUNK_BYTES):
            h.update(chunk)
            size += len(chunk)
    return size


def _chunks_of(content: Content) -> Iterable[bytes]:
    if isinstance(content, str):
        return (content.encode("utf-8"),)
    if isinstance(content, (bytes, bytearray, memoryview)):
        return (bytes(content),)
    return content


def _write_all(fd: int, data: bytes) -> None:
    """Every byte of ``data`` to ``fd`` (os.write may take only part of it)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _backup(path: Path) -> Path | None:
    """A second name for the existing ``path`` (a hard link), to put it back if the renames fail."""
    name = tempfile.mktemp(prefix=f".{path.name[:80]}.", suffix=".backup" + TEMP_SUFFIX,
                           dir=_folder(path))
    try:
        os.link(path, name, follow_symlinks=False)
    except OSError:
        return None  # a file system without hard links: the renames are still atomic one by one
    return Path(name)


def _undo(targets: list[_Target]) -> bool:
    """Put back what the renames changed; True when every file is as it was."""
    ok = True
    for t in reversed(targets):
        if not t.placed:
            continue
        try:
            if t.backup is not None:
                os.replace(t.backup, t.path)
            elif not t.existed:
                os.unlink(t.path)
            else:
                ok = False
        except OSError:
            ok = False
    return ok


def _remove(paths) -> None:
    for p in paths:
        if p is not None:
            try:
                os.unlink(p)
            except OSError:
                pass  # already gone


#: errno -> what to tell the user about a file that could not be written.
_WRITE_ERRORS = {
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "the disk quota is used up",
    errno.EROFS: "it is on a read-only file system",
    errno.EACCES: "no permission to write there",
    errno.EPERM: "no permission to write there",
    errno.ENAMETOOLONG: "the file name is too long",
    errno.EFBIG: "the file is too large for this file system",
}


def _write_error(exc: OSError) -> str:
    where = exc.filename if exc.filename is not None else "an output file"
    what = _WRITE_ERRORS.get(exc.errno, exc.strerror or str(exc))
    return f"{where}: cannot write ({what})"

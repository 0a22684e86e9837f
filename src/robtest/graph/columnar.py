"""The reachability graph as a columnar file, written and read block by block.

Contract: a columnar graph file (``.npz``: a zip archive of ``.npy`` arrays,
readable with ``numpy.load`` alone and never with pickle) holds what the
graph file of the contract (``robtest graph --json``) holds: the points,
every arc ``from -> to`` with its cost, and every other ordered pair with its
first blocker. :func:`read_columnar` reads it back into the same
:class:`~robtest.graph.model.Graph` as :func:`~robtest.graph.build.build_graph`
gives (per-zone times aside). The same graph cut into the same blocks gives
the same bytes: members come in row order, with a fixed date, uncompressed.

Arrays (``n`` points, ``b`` blockers, ``m`` blocks)::

    format        ()       str      "robtest graph columnar 1"
    points        (n,)     str      point names
    positions     (n, 3)   float64  mm
    blockers      (b,)     str      "workspace", the zones in scene order, "cost"
    rows          (m, 2)   int64    each block's rows [start, end)
    stats_name    (b - 1,) str      workspace and zones: how their pairs were decided
    stats_counts  (b - 1, 3) int64  free, blocked, undecided unordered segments
    stats_time_s  (b - 1,) float64  seconds spent (0 when written deterministic)
    stats_method  (b - 1,) str
    bNNNNNN_arc_from, bNNNNNN_arc_to          (a,) int32    block NNNNNN's arcs
    bNNNNNN_arc_cost                          (a,) float64  their costs
    bNNNNNN_blocked_from, bNNNNNN_blocked_to  (c,) int32    its other ordered pairs
    bNNNNNN_blocked_code                      (c,) int16    index into ``blockers``

Block k holds both ordered moves ``i -> j`` and ``j -> i`` of every pair
``i < j`` with ``i`` in ``rows[k]``, so the blocks together hold each
ordered pair of distinct points exactly once (the diagonal is not stored:
no move to itself, blocked by ``cost``).

:func:`write_columnar` builds a scene's graph in row ranges
(:func:`robtest.graph.build.build_rows`) and writes each as it comes, so
neither the builder nor the writer holds the whole graph: memory grows with
a range, not with n^2 (the scene's own cost matrix aside). The ranges are
:class:`RowsJob` values that any ``map`` can run (one process, or tasks on a
cluster: :mod:`robtest.campaign.engine`).
"""

from __future__ import annotations

import os
import tempfile
import zipfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..errors import GraphFileError, OutputError
from .build import DEFAULT_BLOCK_PAIRS, build_rows, pair_blocks
from .model import Graph, ZoneStats

__all__ = [
    "FORMAT",
    "DEFAULT_JOB_PAIRS",
    "ArcBlock",
    "RowsJob",
    "ColumnarInfo",
    "ColumnarWriter",
    "row_ranges",
    "rows_jobs",
    "run_rows_job",
    "write_columnar",
    "write_graph_columnar",
    "read_columnar",
    "iter_columnar",
    "columnar_info",
]

FORMAT = "robtest graph columnar 1"

#: Unordered pairs per row range (one task): about 90 bytes of job, result
#: and temporaries per pair were measured, so about 90 MB per job whatever
#: the scene's size.
DEFAULT_JOB_PAIRS = 1_000_000

#: Date of every member, so that the same content gives the same bytes.
_DATE = (1980, 1, 1, 0, 0, 0)


@dataclass(frozen=True, eq=False)
class ArcBlock:
    """The ordered moves of one block: arcs with their costs, the rest with their blocker.

    ``arc_from``, ``arc_to`` ``(a,) int32`` and ``arc_cost`` ``(a,) float64``;
    ``blocked_from``, ``blocked_to`` ``(c,) int32`` and ``blocked_code``
    ``(c,) int16`` (an index into the graph's blockers).
    """

    arc_from: np.ndarray
    arc_to: np.ndarray
    arc_cost: np.ndarray
    blocked_from: np.ndarray
    blocked_to: np.ndarray
    blocked_code: np.ndarray

    @property
    def moves(self) -> int:
        return len(self.arc_from) + len(self.blocked_from)


def _block(i: np.ndarray, j: np.ndarray, cost_ij, cost_ji, code_ij, code_ji) -> ArcBlock:
    """The moves ``i -> j`` then ``j -> i`` of pairs ``(i, j)``, split into arcs (code < 0) and the rest."""
    arc_ij, arc_ji = code_ij < 0, code_ji < 0
    off_ij, off_ji = ~arc_ij, ~arc_ji

    def both(a, b, mask_a, mask_b, dtype):
        return np.concatenate([a[mask_a], b[mask_b]]).astype(dtype, copy=False)

    return ArcBlock(
        arc_from=both(i, j, arc_ij, arc_ji, np.int32),
        arc_to=both(j, i, arc_ij, arc_ji, np.int32),
        arc_cost=both(cost_ij, cost_ji, arc_ij, arc_ji, np.float64),
        blocked_from=both(i, j, off_ij, off_ji, np.int32),
        blocked_to=both(j, i, off_ij, off_ji, np.int32),
        blocked_code=both(code_ij, code_ji, off_ij, off_ji, np.int16),
    )


def row_ranges(n: int, job_pairs: int = DEFAULT_JOB_PAIRS) -> list[tuple[int, int]]:
    """Consecutive row ranges ``[start, end)`` of about ``job_pairs`` pairs ``i < j`` each.

    Row ``i`` has ``n - 1 - i`` pairs; every range has at least one row, and
    together they cover rows ``0 .. n - 2``.

    Examples
    --------
    >>> row_ranges(5, job_pairs=4)
    [(0, 1), (1, 2), (2, 4)]
    >>> row_ranges(1)
    []
    """
    ranges = []
    row = 0
    while row < n - 1:
        end, count = row, 0
        while end < n - 1 and (count == 0 or count + (n - 1 - end) <= job_pairs):
            count += n - 1 - end
            end += 1
        ranges.append((row, end))
        row = end
    return ranges


@dataclass(frozen=True, eq=False)
class RowsJob:
    """Everything needed to decide the moves of rows ``[row_start, row_end)``, and nothing more.

    ``positions`` ``(n, 3) float`` mm; ``cost_out`` ``(r, n - row_start)`` is
    ``cost[row_start:row_end, row_start:]`` and ``cost_in`` (same shape) is
    ``cost[row_start:, row_start:row_end].T`` (NaN: no arc), so that a job
    never carries the whole cost matrix.
    """

    workspace: object
    zones: tuple
    clearance: float
    positions: np.ndarray
    row_start: int
    row_end: int
    cost_out: np.ndarray
    cost_in: np.ndarray
    cost_code: int
    block_pairs: int = DEFAULT_BLOCK_PAIRS


@dataclass(frozen=True, eq=False)
class RowsResult:
    """A :class:`RowsJob` done: its moves and how its pairs were decided."""

    row_start: int
    row_end: int
    block: ArcBlock
    zone_stats: tuple[ZoneStats, ...]


def rows_jobs(scene, job_pairs: int = DEFAULT_JOB_PAIRS, block_pairs: int = DEFAULT_BLOCK_PAIRS) -> Iterator[RowsJob]:
    """The jobs of ``scene``'s graph in row order, each made only when asked for."""
    positions = scene.positions.astype(float)
    cost = np.asarray(scene.cost, dtype=float)
    cost_code = len(scene.zones) + 1
    for start, end in row_ranges(len(positions), job_pairs):
        yield RowsJob(
            workspace=scene.workspace,
            zones=tuple(scene.zones),
            clearance=float(scene.clearance),
            positions=positions,
            row_start=start,
            row_end=end,
            cost_out=np.ascontiguousarray(cost[start:end, start:]),
            cost_in=np.ascontiguousarray(cost[start:, start:end].T),
            cost_code=cost_code,
            block_pairs=block_pairs,
        )


def run_rows_job(job: RowsJob) -> RowsResult:
    """Decide every ordered move of the job's rows (a task: a plain function of its job)."""
    verdicts = build_rows(
        job.workspace, job.zones, job.clearance, job.positions,
        job.row_start, job.row_end, job.block_pairs,
    )
    rows, columns = job.cost_out.shape
    # the pairs i < j of the rows, row by row: the upper part of the (row, column) slices
    upper = np.arange(columns)[None, :] > np.arange(rows)[:, None]
    cost_ij, cost_ji = job.cost_out[upper], job.cost_in[upper]
    first = verdicts.first
    geometric = first >= 0

    def codes(cost):
        return np.where(geometric, first, np.where(np.isnan(cost), job.cost_code, -1)).astype(np.int16)

    block = _block(verdicts.i, verdicts.j, cost_ij, cost_ji, codes(cost_ij), codes(cost_ji))
    return RowsResult(job.row_start, job.row_end, block, verdicts.zone_stats)


def _graph_block(graph: Graph, start: int, end: int) -> ArcBlock:
    """The block of rows ``[start, end)`` of an already built graph, in the order jobs use."""
    parts = list(pair_blocks(graph.n, max(1, graph.n * max(1, end - start)), start, end))
    if not parts:
        empty = np.zeros(0, dtype=np.int32)
        return _block(empty, empty, np.zeros(0), np.zeros(0), empty, empty)
    i = np.concatenate([p[0] for p in parts])
    j = np.concatenate([p[1] for p in parts])
    code_ij, code_ji = graph.blocked_by[i, j], graph.blocked_by[j, i]
    return _block(i, j, graph.cost[i, j], graph.cost[j, i], code_ij, code_ji)


@dataclass(frozen=True)
class ColumnarInfo:
    """What a columnar graph holds, without its moves: enough for a summary.

    Has the :class:`~robtest.graph.model.Graph` attributes a summary reads
    (``n``, ``n_arcs``, ``density``, ``blocked_counts()``, ``zone_stats``).
    """

    names: tuple[str, ...]
    blockers: tuple[str, ...]
    n_arcs: int
    blocked: tuple[int, ...]
    zone_stats: tuple[ZoneStats, ...]
    blocks: int

    @property
    def n(self) -> int:
        return len(self.names)

    @property
    def density(self) -> float:
        """arcs / (n (n - 1)), the paper's Rho."""
        n = self.n
        return self.n_arcs / (n * (n - 1)) if n > 1 else 0.0

    def blocked_counts(self) -> dict[str, int]:
        """Ordered pairs each blocker rules out, in ``blockers`` order."""
        return dict(zip(self.blockers, self.blocked))


class ColumnarWriter:
    """Writes a columnar graph file block by block; all or nothing.

    Parameters
    ----------
    target : str, Path or binary file
        A path is written through a temporary file beside it and renamed
        into place by :meth:`close`; an exception inside ``with`` leaves no
        file. A file object is written as it is.
    names : sequence of str
    positions : (n, 3) float
    blockers : sequence of str
    """

    def __init__(self, target: str | Path | BinaryIO, names, positions, blockers):
        self._path = None
        self._tmp = None
        if isinstance(target, (str, Path)):
            self._path = Path(target)
            try:
                self._path.parent.mkdir(parents=True, exist_ok=True)
                fd, self._tmp = tempfile.mkstemp(prefix=f".{self._path.name}.", dir=self._path.parent)
            except OSError as exc:
                raise OutputError(f"{self._path}: cannot write ({exc.strerror})") from None
            fh = os.fdopen(fd, "wb")
        else:
            fh = target
        self._fh = fh
        self._zip = zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_STORED, allowZip64=True)
        self._blockers = tuple(blockers)
        if len(self._blockers) > np.iinfo(np.int16).max:
            raise OutputError(f"{target}: more than {np.iinfo(np.int16).max} blockers do not fit the format")
        self._rows: list[tuple[int, int]] = []
        self._arcs = 0
        self._blocked = np.zeros(len(self._blockers), dtype=np.int64)
        self._names = tuple(names)
        self._put("format", np.array(FORMAT))
        self._put("points", np.array(self._names, dtype=str) if self._names else np.zeros(0, dtype="<U1"))
        self._put("positions", np.asarray(positions, dtype=np.float64).reshape(-1, 3))
        self._put("blockers", np.array(self._blockers, dtype=str))

    def _put(self, name: str, array: np.ndarray) -> None:
        info = zipfile.ZipInfo(f"{name}.npy", date_time=_DATE)
        info.compress_type = zipfile.ZIP_STORED
        info.external_attr = 0o644 << 16
        with self._zip.open(info, "w", force_zip64=True) as member:
            array = array if array.flags.c_contiguous else np.ascontiguousarray(array)
            np.lib.format.write_array(member, array, allow_pickle=False)

    def add(self, rows: tuple[int, int], block: ArcBlock) -> None:
        """Write the block of rows ``[start, end)``."""
        k = len(self._rows)
        self._rows.append((int(rows[0]), int(rows[1])))
        prefix = f"b{k:06d}_"
        for field in ("arc_from", "arc_to", "arc_cost", "blocked_from", "blocked_to", "blocked_code"):
            self._put(prefix + field, getattr(block, field))
        self._arcs += len(block.arc_from)
        self._blocked += np.bincount(block.blocked_code, minlength=len(self._blockers))[: len(self._blockers)]

    def close(self, zone_stats=()) -> ColumnarInfo:
        """Write the block index and ``zone_stats``; move the file into place."""
        stats = tuple(zone_stats)
        self._put("rows", np.array(self._rows, dtype=np.int64).reshape(-1, 2))
        self._put("stats_name", np.array([s.name for s in stats], dtype=str).reshape(-1))
        self._put("stats_counts", np.array([[s.free, s.blocked, s.undecided] for s in stats],
                                           dtype=np.int64).reshape(-1, 3))
        self._put("stats_time_s", np.array([s.time_s for s in stats], dtype=np.float64))
        self._put("stats_method", np.array([s.method for s in stats], dtype=str).reshape(-1))
        self._zip.close()
        if self._path is not None:
            self._fh.close()
            try:
                os.chmod(self._tmp, 0o644)
                os.replace(self._tmp, self._path)
            except OSError as exc:
                Path(self._tmp).unlink(missing_ok=True)
                raise OutputError(f"{self._path}: cannot write ({exc.strerror})") from None
            self._tmp = None
        return ColumnarInfo(self._names, self._blockers, self._arcs,
                            tuple(int(c) for c in self._blocked), stats, len(self._rows))

    def discard(self) -> None:
        """Drop what was written (a path target leaves no file)."""
        if self._tmp is not None:
            self._zip.close()
            self._fh.close()
            Path(self._tmp).unlink(missing_ok=True)
            self._tmp = None

    def __enter__(self) -> "ColumnarWriter":
        return self

    def __exit__(self, kind, value, tb) -> None:
        if kind is not None:
            self.discard()


def _summed_stats(total: list | None, stats: tuple[ZoneStats, ...]) -> list:
    if total is None:
        return list(stats)
    return [
        replace(t, free=t.free + s.free, blocked=t.blocked + s.blocked,
                undecided=t.undecided + s.undecided, time_s=t.time_s + s.time_s)
        for t, s in zip(total, stats)
    ]


def write_columnar(
    scene,
    target: str | Path | BinaryIO,
    *,
    job_pairs: int = DEFAULT_JOB_PAIRS,
    block_pairs: int = DEFAULT_BLOCK_PAIRS,
    run: Callable[[Callable, Iterable], Iterable] = map,
    deterministic: bool = False,
    on_block: Callable[[int, int], None] | None = None,
) -> ColumnarInfo:
    """Build ``scene``'s graph in row ranges and write it as a columnar file.

    Parameters
    ----------
    scene : Scene
    target : str, Path or binary file
    job_pairs : int
        Pairs per row range (one job); memory grows with it.
    block_pairs : int
        Segments tested at once inside a job.
    run : callable
        ``run(fn, jobs)`` yields ``fn(job)`` for each job, in order (the
        built-in ``map`` by default; a cluster's ordered map to spread the
        jobs over processes or machines).
    deterministic : bool
        Zero the per-zone times, so that the same scene gives the same bytes.
    on_block : callable, optional
        ``on_block(done, total)`` after each block is written.

    Returns
    -------
    ColumnarInfo

    Raises
    ------
    OutputError
        The scene has an arm (its graph's nodes are configurations).

    Examples
    --------
    >>> import io
    >>> from robtest.scene.load import scene_from_dict
    >>> from robtest.bench.instances import random_scene
    >>> scene = scene_from_dict(random_scene(30, 4, seed=1))
    >>> buffer = io.BytesIO()
    >>> info = write_columnar(scene, buffer, job_pairs=100)
    >>> info.blocks, info.n_arcs == read_columnar(io.BytesIO(buffer.getvalue())).n_arcs
    (5, True)
    """
    if scene.arm is not None:
        from ..errors import OutputError

        raise OutputError("a scene with an arm has a configuration graph (nodes per point), which the "
                          "columnar file does not hold yet: write it with --json")
    n = len(scene.points)
    blockers = ("workspace",) + tuple(z.name for z in scene.zones) + ("cost",)
    total = len(row_ranges(n, job_pairs))
    stats = None
    with ColumnarWriter(target, scene.names, scene.positions, blockers) as writer:
        for done, result in enumerate(run(run_rows_job, rows_jobs(scene, job_pairs, block_pairs)), 1):
            writer.add((result.row_start, result.row_end), result.block)
            stats = _summed_stats(stats, result.zone_stats)
            if on_block is not None:
                on_block(done, total)
        if stats is None:  # fewer than two points: no pair at all
            stats = list(build_rows(scene.workspace, scene.zones, scene.clearance,
                                    scene.positions, 0, 0).zone_stats)
        if deterministic:
            stats = [replace(s, time_s=0.0) for s in stats]
        return writer.close(stats)


def write_graph_columnar(
    graph: Graph, target: str | Path | BinaryIO, job_pairs: int = DEFAULT_JOB_PAIRS,
    deterministic: bool = False,
) -> ColumnarInfo:
    """Write an already built graph; the same bytes as :func:`write_columnar` of its scene.

    ``deterministic`` zeroes the per-zone times (as :func:`write_columnar` does).
    """
    stats = graph.zone_stats
    if deterministic:
        stats = tuple(replace(s, time_s=0.0) for s in stats)
    with ColumnarWriter(target, graph.names, graph.positions, graph.blockers) as writer:
        for start, end in row_ranges(graph.n, job_pairs):
            writer.add((start, end), _graph_block(graph, start, end))
        return writer.close(stats)


# -- reading ---------------------------------------------------------------


class _Archive:
    """An open columnar file, its arrays checked as they are read."""

    def __init__(self, source: str | Path | BinaryIO):
        self.name = str(source) if isinstance(source, (str, Path)) else "graph file"
        try:
            self.npz = np.load(source, allow_pickle=False)
        except FileNotFoundError:
            raise GraphFileError(f"{self.name}: no such file") from None
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise GraphFileError(f"{self.name}: not a columnar graph file ({exc})") from None
        if not hasattr(self.npz, "files") or "format" not in self.npz.files:
            self.close()
            raise GraphFileError(f"{self.name}: not a columnar graph file (no 'format' array)")
        fmt = self.get("format")
        fmt = str(fmt.reshape(-1)[0]) if fmt.size == 1 else repr(fmt)
        if fmt != FORMAT:
            self.close()
            raise GraphFileError(f"{self.name}: format {fmt!r}, this robtest reads {FORMAT!r}")

    def get(self, key: str) -> np.ndarray:
        try:
            return self.npz[key]
        except KeyError:
            raise GraphFileError(f"{self.name}: damaged, array {key!r} is missing") from None
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise GraphFileError(f"{self.name}: damaged, array {key!r} cannot be read ({exc})") from None

    def rows(self) -> np.ndarray:
        return self.get("rows").reshape(-1, 2)

    def block(self, k: int, n: int, b: int) -> ArcBlock:
        prefix = f"b{k:06d}_"
        block = ArcBlock(*(self.get(prefix + f) for f in (
            "arc_from", "arc_to", "arc_cost", "blocked_from", "blocked_to", "blocked_code")))
        for group in (("arc_from", "arc_to", "arc_cost"), ("blocked_from", "blocked_to", "blocked_code")):
            if len({getattr(block, f).shape for f in group}) != 1 or getattr(block, group[0]).ndim != 1:
                raise GraphFileError(f"{self.name}: damaged, {prefix}{'/'.join(group)} differ in length")
        for field in ("arc_from", "arc_to", "blocked_from", "blocked_to"):
            values = getattr(block, field)
            if values.size and (values.min() < 0 or values.max() >= n):
                raise GraphFileError(f"{self.name}: damaged, {prefix}{field} has a point index beyond {n}")
        codes = block.blocked_code
        if codes.size and (codes.min() < 0 or codes.max() >= b):
            raise GraphFileError(f"{self.name}: damaged, {prefix}blocked_code beyond the {b} blockers")
        return block

    def stats(self) -> tuple[ZoneStats, ...]:
        names = self.get("stats_name")
        counts = self.get("stats_counts").reshape(-1, 3)
        times = self.get("stats_time_s")
        methods = self.get("stats_method")
        return tuple(
            ZoneStats(str(nm), int(c[0]), int(c[1]), int(c[2]), float(t), str(m))
            for nm, c, t, m in zip(names, counts, times, methods)
        )

    def close(self) -> None:
        self.npz.close()


def iter_columnar(source: str | Path | BinaryIO) -> Iterator[ArcBlock]:
    """The blocks of a columnar graph file one at a time (memory: one block).

    Raises
    ------
    GraphFileError
    """
    archive = _Archive(source)
    try:
        n, b = len(archive.get("points")), len(archive.get("blockers"))
        for k in range(len(archive.rows())):
            yield archive.block(k, n, b)
    finally:
        archive.close()


def columnar_info(source: str | Path | BinaryIO) -> ColumnarInfo:
    """Points, blockers, counts and zone statistics of a columnar graph file.

    Raises
    ------
    GraphFileError
    """
    archive = _Archive(source)
    try:
        names = tuple(str(s) for s in archive.get("points"))
        blockers = tuple(str(s) for s in archive.get("blockers"))
        rows = archive.rows()
        arcs = 0
        blocked = np.zeros(len(blockers), dtype=np.int64)
        for k in range(len(rows)):
            block = archive.block(k, len(names), len(blockers))
            arcs += len(block.arc_from)
            blocked += np.bincount(block.blocked_code, minlength=len(blockers))
        return ColumnarInfo(names, blockers, arcs, tuple(int(c) for c in blocked),
                            archive.stats(), len(rows))
    finally:
        archive.close()


def read_columnar(source: str | Path | BinaryIO) -> Graph:
    """Read a columnar graph file into a :class:`~robtest.graph.model.Graph`.

    Raises
    ------
    GraphFileError
        The file is missing, damaged, not one robtest wrote, or does not
        hold every ordered pair exactly once.
    """
    archive = _Archive(source)
    try:
        names = tuple(str(s) for s in archive.get("points"))
        positions = archive.get("positions").astype(float).reshape(-1, 3)
        blockers = tuple(str(s) for s in archive.get("blockers"))
        n, b = len(names), len(blockers)
        if len(positions) != n or b < 2:
            raise GraphFileError(f"{archive.name}: damaged, {len(positions)} positions for {n} points")
        cost = np.full((n, n), np.nan)
        blocked_by = np.full((n, n), -2, dtype=np.int32)  # -2: not given yet
        np.fill_diagonal(blocked_by, b - 1)
        for k in range(len(archive.rows())):
            block = archive.block(k, n, b)
            cost[block.arc_from, block.arc_to] = block.arc_cost
            blocked_by[block.arc_from, block.arc_to] = -1
            blocked_by[block.blocked_from, block.blocked_to] = block.blocked_code
        if (blocked_by == -2).any():
            raise GraphFileError(f"{archive.name}: damaged, some ordered pairs are missing")
        return Graph(
            names=names,
            positions=positions,
            cost=cost,
            blocked_by=blocked_by,
            blockers=blockers,
            zone_stats=archive.stats(),
        )
    finally:
        archive.close()

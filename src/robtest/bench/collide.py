"""``robtest bench collide``: the arm's links and mesh zones, arcs decided per second.

Contract: one run measures, in the same process (so under the same load):

- for a cell of 100 and of 300 points (an IRB 2400 with a 150 mm tool; the
  points of ``robtest bench kinematics``; 10 primitive zones and 2 mesh zones
  of 4,096 and 5,120 triangles placed at random in the arm's reach, away
  from the points): the TCP graph (points' segments against the zones), the
  arm's certified decision of the free pairs and the node arcs, then the
  link check of every node arc the TCP test left free (:class:`~robtest.collide.arcs.LinkFilter`):
  arcs and paths (a move on a branch) decided per second, wall and CPU
  seconds, IK samples and distance tests per path, how many paths were free,
  blocked by a witness or at the resolution;
- the cost of one segment against a mesh zone (coal, after the box, ball
  and vertex pre-tests) and against the primitives, on random segments
  about each zone at the clearance and at a clearance grown to 100 mm;
- the sweep against a sampled check of a subset of the first cell's paths:
  the slot's IK every 1 mm of TCP travel and 0.2 degrees of tool turn, the
  capsules tested exactly at every sample. Counted: paths the sweep accepts
  that a sample blocks (must be 0), paths the sweep blocks that the samples
  do not (how many of those at the resolution), and the time per path.

Figures are timings on a shared machine: compare them within one run.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from ..arm.catalog import arm_by_name
from ..arm.configurations import node_arcs, point_nodes
from ..arm.kinematics import ArmKinematics
from ..arm.model import ArmSetup, Frame
from ..arm.moves import decide_moves
from ..arm.rates import BranchPaths
from ..collide.arcs import LinkFilter
from ..collide.links import link_segments
from ..collide.meshes import decode_mesh
from ..collide.sweep import sweep_moves
from ..geometry.points import point_distance
from ..geometry.segments import segment_segment_sq_distance
from ..geometry.status import BLOCKED, FREE, UNDECIDED, zone_status
from ..graph.build import build_graph
from ..scene.model import Point, Scene, Zone
from ..shapes import Box, Capsule, Cylinder, Sphere, kind_of
from .kinematics import random_cell

__all__ = ["collide_cell", "measure", "report", "sampled_links"]

#: The bench's clearance, mm.
CLEARANCE = 5.0

#: How far every zone keeps from every point, mm (the tool's capsule and the clearance fit).
_POINT_GAP = 40.0


def collide_cell(n: int, seed: int) -> Scene:
    """The bench's scene (see the module's contract)."""
    rng = np.random.default_rng(seed)
    tcp = random_cell(n, seed)
    at = tcp[:, :3, 3]
    down = Rotation.from_matrix(tcp[:, :3, :3]).as_quat(scalar_first=True)
    zones: list[Zone] = []

    def place(make):
        while True:
            centre = np.array([rng.uniform(300, 1500), rng.uniform(-1000, 1000), rng.uniform(0, 1700)])
            shape = make(centre)
            # away from the points and from the arm's base
            if point_distance(shape, at).min() > _POINT_GAP and np.hypot(*centre[:2]) > 450:
                return shape

    makers = [
        lambda c: Box(c, rng.uniform(30, 120, 3), Rotation.random(random_state=rng.integers(1 << 30)).as_matrix()),
        lambda c: Sphere(c, rng.uniform(30, 110)),
        lambda c: Cylinder(c, c + np.array([0.0, 0.0, rng.uniform(150, 500)]), rng.uniform(20, 60)),
        lambda c: Capsule(c, c + rng.normal(0, 250, 3), rng.uniform(15, 45)),
    ]
    for k in range(10):
        zones.append(Zone(f"zone{k}", place(makers[k % len(makers)])))
    ring = trimesh.creation.torus(major_radius=140, minor_radius=35, major_sections=64, minor_sections=32)
    ball = trimesh.creation.icosphere(subdivisions=4, radius=90)
    for k, shape in enumerate((ring, ball)):
        data = shape.export(file_type="stl")
        turn = Rotation.random(random_state=rng.integers(1 << 30)).as_matrix()
        zones.append(Zone(f"mesh{k}", place(lambda c: decode_mesh(data, f"mesh{k}.stl", 1.0, turn, c))))
    setup = ArmSetup(arm_by_name("abb_irb2400"), tool=Frame(at=np.array([0.0, 0.0, 150.0])))
    points = tuple(Point(f"p{k}", at[k], tuple(float(v) for v in down[k])) for k in range(n))
    cost = np.linalg.norm(at[:, None] - at[None], axis=2)
    np.fill_diagonal(cost, np.nan)
    return Scene(name=f"bench-collide-{n}", workspace=Sphere(np.zeros(3), 3000.0), zones=tuple(zones),
                 clearance=CLEARANCE, points=points, cost=cost, arm=setup)


class _Batch:
    """The node arcs the link filter is asked about (the configuration graph's arc batch)."""

    def __init__(self, kin, nodes, tcp, source, target, slot, move, reverse):
        self.kin, self.graph_nodes = kin, nodes
        self.source, self.target, self.slot, self.move, self.reverse = source, target, slot, move, reverse
        self.start_tcp = tcp[nodes.point[source]]
        self.end_tcp = tcp[nodes.point[target]]


class _Pairs:
    """The decided pairs, as node arcs want them."""

    def __init__(self, first, second, results):
        self.first, self.second, self.results = first, second, results


def _cell_figures(scene: Scene):
    setup = scene.arm
    kin = ArmKinematics.of(setup)
    tcp = np.stack([np.eye(4)] * len(scene.points))
    tcp[:, :3, 3] = scene.positions
    tcp[:, :3, :3] = Rotation.from_quat([p.orientation for p in scene.points], scalar_first=True).as_matrix()
    t0 = time.perf_counter()
    graph = build_graph(replace(scene, arm=None, arm_links=None))  # the points' own test, without the arm
    tcp_s = time.perf_counter() - t0
    i, j = np.triu_indices(len(tcp), 1)
    free = graph.blocked_by[i, j] < 0
    first, second = i[free], j[free]
    t0 = time.perf_counter()
    solutions = kin.solve(tcp)
    results = decide_moves(kin, tcp[first], tcp[second], setup.margins, 1000.0, 500.0,
                           start_joints=solutions[first], end_joints=solutions[second])
    nodes = point_nodes(kin, tcp, setup.margins)
    arcs = node_arcs(kin, nodes, _Pairs(first, second, results), setup.margins)
    arm_s = time.perf_counter() - t0
    batch = _Batch(kin, nodes, tcp, arcs.source, arcs.target, nodes.slot[arcs.source], arcs.pair, arcs.reverse)
    links = LinkFilter(scene)
    t0, c0 = time.perf_counter(), time.process_time()
    verdict = links(batch)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    paths = int(links.counts.sum())
    figures = {
        "points": len(tcp), "tcp_free_pairs": int(free.sum()), "pairs": len(i),
        "tcp_graph_seconds": round(tcp_s, 3), "arm_seconds": round(arm_s, 3),
        "arcs": len(verdict), "arcs_kept": int(np.sum(verdict < 0)), "paths": paths,
        "paths_free": int(links.counts[0]), "paths_blocked": int(links.counts[1]),
        "paths_undecided": int(links.counts[2]),
        "seconds": round(wall, 3), "cpu_seconds": round(cpu, 3),
        "arcs_per_s": round(len(verdict) / wall), "paths_per_s": round(paths / wall),
        "samples_per_path": round(links.samples / max(paths, 1), 2),
        "tests_per_path": round(links.tests / max(paths, 1), 1),
    }
    return figures, (kin, links, first, second, results, tcp)


def _segment_costs(scene: Scene, rng, count: int = 4000) -> dict:
    """µs per segment of each zone's test, on random segments about it, at two clearances."""
    out = {}
    for zone in scene.zones:
        kind = kind_of(zone.shape)
        low, high = kind.bounds(zone.shape)
        centre, size = (low + high) / 2, float(np.linalg.norm(high - low))
        a = centre + rng.normal(0, size / 2, (count, 3))
        b = a + rng.normal(0, size / 3, (count, 3))
        row = {}
        for clearance in (CLEARANCE, 100.0):
            t0 = time.perf_counter()
            codes = zone_status(zone.shape, a, b, clearance)
            row[f"us_at_{clearance:g}_mm"] = round((time.perf_counter() - t0) / count * 1e6, 2)
            row[f"blocked_at_{clearance:g}_mm"] = round(float(np.mean(codes != FREE)), 3)
        out[zone.name] = {"kind": kind.name, **row}
    return out


def sampled_links(kin, model, zones, clearance: float, start, end, slot: int, step_mm: float = 1.0,
                  step_deg: float = 0.2) -> tuple[bool, float]:
    """``(clear, least gap mm)`` of one path sampled every ``step_mm`` of TCP travel and
    ``step_deg`` of tool turn, the slot's IK at each sample, the capsules tested exactly."""
    base_inv = kin.base_inverse
    a, b = base_inv @ start, base_inv @ end
    length = np.linalg.norm(b[:3, 3] - a[:3, 3])
    turn = Rotation.from_matrix(a[:3, :3]).inv() * Rotation.from_matrix(b[:3, :3])
    n = int(max(np.ceil(length / step_mm), np.ceil(np.degrees(turn.magnitude()) / step_deg), 1)) + 1
    t = np.linspace(0, 1, n)
    tcp = np.zeros((n, 4, 4))
    tcp[:, :3, :3] = a[:3, :3] @ Rotation.from_rotvec(t[:, None] * turn.as_rotvec()).as_matrix()
    tcp[:, :3, 3] = a[:3, 3] + t[:, None] * (b[:3, 3] - a[:3, 3])
    tcp[:, 3, 3] = 1
    joints = kin.solve(kin.base @ tcp)[:, slot]
    p, q = link_segments(model, kin, joints)
    gap = np.inf
    for _, shape in zones:
        for k in range(len(model)):
            sq = kind_of(shape).segment_sq_distance(shape, p[:, k], q[:, k])
            gap = min(gap, float(np.sqrt(sq.min())) - model.radius[k] - clearance)
    for i, j in model.self_pairs:
        sq = segment_segment_sq_distance(p[:, i], q[:, i], p[:, j], q[:, j])
        gap = min(gap, float(np.sqrt(sq.min())) - model.radius[i] - model.radius[j])
    return gap > 0, gap


def _compare(state, scene: Scene, rng, count: int, seconds_per_path: float) -> dict:
    kin, links, first, second, results, tcp = state
    move, slot = np.nonzero(results.followed)
    pick = np.sort(rng.choice(len(move), size=min(count, len(move)), replace=False))
    move, slot = move[pick], slot[pick]
    zones = [(z.name, z.shape) for z in scene.zones]
    paths = BranchPaths(kin, tcp[first], tcp[second], scene.arm.margins)
    verdict = sweep_moves(links.model, paths, move, slot, zones, scene.clearance)
    t0 = time.perf_counter()
    sampled = [sampled_links(kin, links.model, zones, scene.clearance, tcp[first[m]], tcp[second[m]], s)
               for m, s in zip(move, slot)]
    sampled_s = time.perf_counter() - t0
    clear = np.array([c for c, _ in sampled])
    accepted = verdict.status == FREE
    return {
        "paths": len(move), "sampled_seconds": round(sampled_s, 2),
        "sweep_speedup": round((sampled_s / max(len(move), 1)) / max(seconds_per_path, 1e-12), 1),
        "both_accept": int(np.sum(clear & accepted)),
        "sweep_accepts_sampled_blocks": int(np.sum(accepted & ~clear)),
        "sampled_accepts_sweep_blocks": int(np.sum(clear & ~accepted)),
        "of_which_at_resolution": int(np.sum(clear & (verdict.status == UNDECIDED))),
        "of_which_witnessed": int(np.sum(clear & (verdict.status == BLOCKED))),
    }


def measure(sizes=(100, 300), seed: int = 1, compare: int = 200) -> dict:
    """Every figure of the benchmark as a plain dict (see the module's contract)."""
    rng = np.random.default_rng(seed)
    figures = {"arm": "abb_irb2400", "seed": seed, "zones": 10, "meshes": 2, "cells": []}
    kept = None
    for n in sizes:
        scene = collide_cell(n, seed)
        cell, state = _cell_figures(scene)
        figures["cells"].append(cell)
        if kept is None:
            kept = (scene, state, cell)
    scene, state, cell = kept
    figures["segment_costs"] = _segment_costs(scene, rng)
    if compare:
        figures["compare"] = _compare(state, scene, rng, compare, cell["seconds"] / max(cell["paths"], 1))
    return figures


def report(f: dict) -> str:
    """The figures as a few readable lines."""
    lines = [f"robtest bench collide: {f['arm']} with a 150 mm tool, {f['zones']} zones and {f['meshes']} meshes, "
             f"seed {f['seed']}"]
    for c in f["cells"]:
        lines += [
            f"  {c['points']:4d} points    TCP graph {c['tcp_graph_seconds']:.2f} s ({c['tcp_free_pairs']} of "
            f"{c['pairs']} pairs free); the arm's decision and node arcs {c['arm_seconds']:.2f} s",
            f"               links: {c['arcs']} arcs ({c['paths']} paths) in {c['seconds']:.2f} s (CPU "
            f"{c['cpu_seconds']:.2f} s): {c['arcs_per_s']} arcs/s, {c['paths_per_s']} paths/s; "
            f"{c['samples_per_path']:.1f} IK samples and {c['tests_per_path']:.0f} distance tests per path",
            f"               paths free {c['paths_free']}, blocked by a witness {c['paths_blocked']}, at the "
            f"resolution {c['paths_undecided']}; arcs kept {c['arcs_kept']}",
        ]
    lines.append("  one segment against a zone (us; at the 5 mm clearance / grown to 100 mm):")
    for name, row in f["segment_costs"].items():
        lines.append(f"    {name:7s} {row['kind']:8s} {row['us_at_5_mm']:7.2f} / {row['us_at_100_mm']:7.2f}")
    c = f.get("compare")
    if c:
        lines += [
            f"  sampled check   {c['paths']} paths at 1 mm / 0.2 deg steps in {c['sampled_seconds']:.1f} s: both accept "
            f"{c['both_accept']}; the sweep decides a path {c['sweep_speedup']:.0f}x faster",
            f"                  sampled accepts, sweep blocks: {c['sampled_accepts_sweep_blocks']} "
            f"({c['of_which_at_resolution']} at the resolution, {c['of_which_witnessed']} by a witness between samples)",
            f"                  sweep accepts, sampled blocks: {c['sweep_accepts_sampled_blocks']}   (must be 0)",
        ]
    lines.append("  (timings on a shared machine: compare within one run)")
    return "\n".join(lines)

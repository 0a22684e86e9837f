"""``robtest bench kinematics``: IK throughput, moves decided per second, proof against sampling.

Contract: one run measures, in the same process (so under the same load):

- IK targets per second: every branch of random reachable poses of the arm,
  in one batch (py-opw-kinematics on every core);
- moves decided per second with the guarantee (:func:`~robtest.arm.moves.decide_moves`)
  for every unordered pair of a random cell of 100 and of 300 points (wall
  and CPU seconds, IK samples per move);
- the proof against a sampled check at 1 mm steps (and 1 degree of tool
  rotation) on a random subset of the 100-point cell's moves: each branch
  followed from the same start through the IK at every sample, checked for
  reach, margins, limits and speed (rates by finite differences). Counted:
  (move, branch) pairs the sampled check accepts that the proof blocks
  (with how many of those the proof blocked without a witness, at its
  resolution), and pairs the proof accepts that the sampled check blocks
  (must be 0).

- the configuration graph (:mod:`robtest.graph.arm`) of a scene of each
  size, its points the cell's reachable ones: nodes, arcs, wall and CPU
  seconds, and the peak of the memory allocated while building
  (tracemalloc, in a second build: tracing slows a build twofold);
- a plan with an arm: the graph of ``plan_points`` points searched by
  CP-SAT within ``plan_time_limit`` seconds counted from the start of the
  graph's build (the plan's time contract): status, gap, seconds.

The cell: points uniformly in a box in front of the arm (x 500..1300,
y -700..700, z 200..1200 mm for the IRB 2400), the tool pointing down tilted
by up to about 20 degrees and turned about its axis by up to 55 degrees.
Figures are timings on a shared machine: compare them within one run.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial.transform import Rotation

from ..arm.catalog import arm_by_name
from ..arm.kinematics import BRANCHES, ArmKinematics, pose_matrices, wrap_deg
from ..arm.model import Margins
from ..arm.moves import decide_moves
from ..arm.reach import singularity_measures

__all__ = ["measure", "report", "random_cell", "sampled_check", "arm_cell_scene"]


def random_cell(n: int, seed: int) -> np.ndarray:
    """``(n, 4, 4)`` TCP poses of the bench's cell (see the module's contract)."""
    rng = np.random.default_rng(seed)
    at = np.column_stack([rng.uniform(500, 1300, n), rng.uniform(-700, 700, n), rng.uniform(200, 1200, n)])
    tilt = Rotation.from_rotvec(np.column_stack([rng.normal(0, 0.2, n), rng.normal(0, 0.2, n),
                                                 rng.uniform(-0.3 * np.pi, 0.3 * np.pi, n)]))
    down = Rotation.from_quat([0, 1, 0, 0], scalar_first=True)
    return pose_matrices(at, (tilt * down).as_quat(scalar_first=True))


def arm_cell_scene(arm_name: str, n: int, seed: int, v_tcp: float, time_limit_s: float = 10.0):
    """A scene of ``n`` points of the bench's cell that the arm reaches (drawn until there are n)."""
    from ..arm.kinematics import poses_from_matrices
    from ..arm.reach import branch_reasons
    from ..scene.load import scene_from_dict

    kin = ArmKinematics(arm_by_name(arm_name))
    draw = 2 * n
    while True:
        poses = random_cell(draw, seed)
        usable = [any(why is None for why in row) for row in branch_reasons(kin, poses, Margins())]
        if sum(usable) >= n or draw > 100 * n:
            break
        draw *= 2
    at, q = poses_from_matrices(poses[usable][:n])
    return scene_from_dict({
        "robtest": 1, "name": f"{arm_name}_{n}",
        "workspace": {"sphere": {"center": [0, 0, 600], "radius": 3000}},
        "points": [{"name": f"p{i}", "at": a.tolist(), "orientation": o.tolist()} for i, (a, o) in enumerate(zip(at, q))],
        "arm": arm_name, "program": {"speed": v_tcp}, "search": {"time_limit": time_limit_s},
    })


def _graph_figures(scene) -> tuple[dict, object]:
    import tracemalloc

    from ..graph.build import build_graph

    t0, c0 = time.perf_counter(), time.process_time()
    graph = build_graph(scene)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # the peak from a second build: tracing every allocation doubles the time of the first
    tracemalloc.start()
    try:
        build_graph(scene)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    arm = next(s for s in graph.zone_stats if s.name == "arm")
    return {"points": graph.n_points, "nodes": graph.n, "arcs": graph.n_arcs, "seconds": round(wall, 3),
            "cpu_seconds": round(cpu, 3), "proof_seconds": round(arm.time_s, 3),
            "peak_mb": round(peak / 1e6, 1)}, graph


def _plan_figures(scene, graph, build_s: float, time_limit_s: float) -> dict:
    from ..plan import plan_scene, search_spec_with

    spec = search_spec_with(scene.search, time_limit_s=max(1.0, time_limit_s - build_s))
    plan, _ = plan_scene(scene, spec, graph=graph)
    return {"points": graph.n_points, "nodes": graph.n, "time_limit": time_limit_s, "status": plan.status,
            "gap": None if plan.gap is None else round(plan.gap, 6), "visited": len(plan.path),
            "graph_seconds": round(build_s, 3), "search_seconds": round(plan.solve_s, 3),
            "seconds": round(build_s + plan.total_s, 3)}


def sampled_check(kin: ArmKinematics, start, end, start_joints, margins: Margins, v_tcp: float,
                  v_ori: float, step_mm: float = 1.0, step_deg: float = 1.0) -> np.ndarray:
    """``(m, 8) bool``: each branch followed at samples every ``step_mm`` shows no violation.

    The branch is the slot's solution at each sample, unwrapped from
    ``start_joints`` ``(m, 8, 6)``; a step of a joint beyond 90 degrees
    between samples is a change of branch (blocked).
    """
    arm = kin.arm
    out = np.zeros((len(start), BRANCHES), dtype=bool)
    base_inv = kin.base_inverse
    for k in range(len(start)):
        a, b = base_inv @ start[k], base_inv @ end[k]
        length = np.linalg.norm(b[:3, 3] - a[:3, 3])
        turn = Rotation.from_matrix(a[:3, :3]).inv() * Rotation.from_matrix(b[:3, :3])
        angle = np.degrees(turn.magnitude())
        n = int(max(np.ceil(length / step_mm), np.ceil(angle / step_deg), 1)) + 1
        t = np.linspace(0, 1, n)
        tcp = np.zeros((n, 4, 4))
        tcp[:, :3, :3] = a[:3, :3] @ Rotation.from_rotvec(t[:, None] * turn.as_rotvec()).as_matrix()
        tcp[:, :3, 3] = a[:3, 3] + t[:, None] * (b[:3, 3] - a[:3, 3])
        tcp[:, 3, 3] = 1
        flange = tcp @ np.linalg.inv(kin.tool)
        q = kin.solve_flange(flange)  # (n, 8, 6)
        shoulder, elbow, wrist = singularity_measures(kin, flange, q)
        steps = wrap_deg(np.diff(q, axis=0))
        path = start_joints[k][None] + np.concatenate([np.zeros((1, BRANCHES, 6)), np.cumsum(steps, axis=0)])
        duration = max(length / v_tcp, angle / v_ori)
        dt = duration / (n - 1) if n > 1 else 1.0
        with np.errstate(invalid="ignore"):
            fine = (
                ~np.isnan(q[..., 0]).any(axis=0)
                & (shoulder >= margins.shoulder_mm).all(axis=0)
                & (elbow >= margins.elbow_deg).all(axis=0)
                & (wrist >= margins.wrist_deg).all(axis=0)
                & (path >= arm.lower_deg + margins.joint_deg).all(axis=(0, 2))
                & (path <= arm.upper_deg - margins.joint_deg).all(axis=(0, 2))
                & (np.abs(steps) <= 90).all(axis=(0, 2))
                & (np.abs(steps) / dt <= arm.max_speed_dps).all(axis=(0, 2))
            )
        out[k] = fine & ~np.isnan(start_joints[k, :, 0])
    return out


def _decide(kin, tcp, margins, v_tcp, v_ori):
    first, second = np.triu_indices(len(tcp), 1)
    t0, c0 = time.perf_counter(), time.process_time()
    solutions = kin.solve(tcp)
    result = decide_moves(kin, tcp[first], tcp[second], margins, v_tcp, v_ori,
                          start_joints=solutions[first], end_joints=solutions[second])
    return time.perf_counter() - t0, time.process_time() - c0, result, first, second


def measure(arm_name: str, sizes, seed: int, v_tcp: float, compare: int, ik_targets: int,
            plan_points: int = 100, plan_time_limit: float = 30.0) -> dict:
    """Every figure of the benchmark as a plain dict (see the module's contract; ``plan_points`` 0: no plan)."""
    arm = arm_by_name(arm_name)
    kin = ArmKinematics(arm)
    margins = Margins()
    v_ori = 500.0  # RAPID's v_ori of the predefined speeddata
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.lower_deg, arm.upper_deg, size=(ik_targets, 6))
    flange = kin.flange(q)
    t0 = time.perf_counter()
    kin.solve_flange(flange)
    ik_s = time.perf_counter() - t0
    figures = {"arm": arm_name, "seed": seed, "speed_mm_s": v_tcp,
               "ik": {"targets": ik_targets, "seconds": round(ik_s, 3), "targets_per_s": round(ik_targets / ik_s)},
               "cells": []}
    kept = None
    for n in sizes:
        tcp = random_cell(n, seed)
        wall, cpu, result, first, second = _decide(kin, tcp, margins, v_tcp, v_ori)
        moves = len(first)
        counts = {"accepted": int(np.sum(result.ok)), "blocked_witnessed": int(np.sum(~result.ok & result.proved)),
                  "blocked_at_resolution": int(np.sum(~result.proved))}
        figures["cells"].append({
            "points": n, "moves": moves, "branches": moves * BRANCHES, "seconds": round(wall, 3),
            "cpu_seconds": round(cpu, 3), "moves_per_s": round(moves / wall),
            "samples_per_move": round(result.samples / moves, 2), **counts,
        })
        if kept is None:
            kept = (tcp, result, first, second)
    tcp, result, first, second = kept
    pick = np.sort(rng.choice(len(first), size=min(compare, len(first)), replace=False))
    t0 = time.perf_counter()
    sampled = sampled_check(kin, tcp[first[pick]], tcp[second[pick]], result.start[pick], margins, v_tcp, v_ori)
    sampled_s = time.perf_counter() - t0
    proof = result.ok[pick]
    usable = ~np.isnan(result.start[pick, :, 0])
    sampled_only = sampled & ~proof & usable
    first_cell = figures["cells"][0]
    figures["compare"] = {
        "moves": int(len(pick)), "branches": int(usable.sum()), "sampled_seconds": round(sampled_s, 2),
        # the same moves by sampling and by the proof (the proof's time per move of the first cell)
        "proof_speedup": round((sampled_s / max(len(pick), 1)) / (first_cell["seconds"] / first_cell["moves"]), 1),
        "both_accept": int(np.sum(sampled & proof)),
        "sampled_accepts_proof_blocks": int(sampled_only.sum()),
        "of_which_at_resolution": int(np.sum(sampled_only & ~result.proved[pick])),
        "proof_accepts_sampled_blocks": int(np.sum(proof & ~sampled)),
    }
    figures["graphs"] = []
    planned = None
    for n in sorted(set(sizes) | ({plan_points} if plan_points else set())):
        scene = arm_cell_scene(arm_name, n, seed, v_tcp)
        row, graph = _graph_figures(scene)
        if n in sizes:
            figures["graphs"].append(row)
        if n == plan_points:
            planned = _plan_figures(scene, graph, row["seconds"], plan_time_limit)
        del graph
    if planned is not None:
        figures["plan"] = planned
    return figures


def report(f: dict) -> str:
    """The figures as a few readable lines."""
    ik, c = f["ik"], f["compare"]
    lines = [
        f"robtest bench kinematics: {f['arm']}, seed {f['seed']}, TCP speed {f['speed_mm_s']:g} mm/s",
        f"  IK              {ik['targets_per_s'] / 1e3:.0f} k targets/s (all 8 branches, {ik['targets']} poses "
        f"in {ik['seconds']:.2f} s)   target >= 100 k/s",
    ]
    for cell in f["cells"]:
        lines.append(
            f"  {cell['points']:4d} points    {cell['moves']} moves x 8 branches decided in {cell['seconds']:.2f} s "
            f"(CPU {cell['cpu_seconds']:.2f} s): {cell['moves_per_s']} moves/s, {cell['samples_per_move']:.1f} "
            f"IK samples per move; {cell['accepted']} accepted, {cell['blocked_witnessed']} blocked by a witness, "
            f"{cell['blocked_at_resolution']} at the resolution")
    lines += [
        f"  sampled check   {c['moves']} moves ({c['branches']} branches) at 1 mm steps in {c['sampled_seconds']:.1f} s: "
        f"both accept {c['both_accept']}; the proof decides a move {c['proof_speedup']:.0f}x faster",
        f"                  sampled accepts, proof blocks: {c['sampled_accepts_proof_blocks']} "
        f"({c['of_which_at_resolution']} of them at the proof's resolution)",
        f"                  proof accepts, sampled blocks: {c['proof_accepts_sampled_blocks']}   (must be 0)",
        "  targets: 100 points < 2 s, 300 points < 10 s (timings on a shared machine: compare within one run)",
    ]
    for g in f.get("graphs", []):
        lines.append(
            f"  graph {g['points']:4d} pts  {g['nodes']} nodes, {g['arcs']} arcs in {g['seconds']:.2f} s "
            f"(CPU {g['cpu_seconds']:.2f} s, the proof {g['proof_seconds']:.2f} s), peak {g['peak_mb']:.0f} MB")
    p = f.get("plan")
    if p is not None:
        gap = "no gap" if p["gap"] is None else f"gap {100 * p['gap']:.2f}%"
        lines.append(
            f"  plan  {p['points']:4d} pts  {p['status']}, {gap}, {p['visited']} points visited in {p['seconds']:.1f} s "
            f"(graph {p['graph_seconds']:.1f} s, search {p['search_seconds']:.1f} s)   target: optimal or gap <= 0.5% "
            f"in {p['time_limit']:g} s")
    return "\n".join(lines)

"""``robtest random``: write a random scene (same seed, same file)."""

from __future__ import annotations

import argparse

from .args import whole_number

DESCRIPTION = (
    "Write a random work cell as a scene file: the robot's own body as a central "
    "cylinder, zones of every kind, points uniform in the workspace outside every zone."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=whole_number(1), default=20, metavar="N", help="points (default 20)")
    p.add_argument("--zones", type=whole_number(0), default=6, metavar="K",
                   help="zones, the robot's body included (default 6)")
    p.add_argument("--seed", type=whole_number(0), default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="scene file to write (YAML)")
    p.add_argument("--force", action="store_true", help="replace FILE even if robtest did not write it")


def run(args: argparse.Namespace) -> int:
    from ..bench.instances import random_scene, scene_yaml
    from ..io import check_outputs, write_outputs

    check_outputs([args.output], force=args.force)
    data = random_scene(args.points, args.zones, args.seed)
    command = f"robtest random --points {args.points} --zones {args.zones} --seed {args.seed}"
    write_outputs({args.output: scene_yaml(data, comment=f"written by: {command}")}, force=args.force)
    print(f"wrote {args.output} ({args.points} points, {args.zones} zones)")
    return 0

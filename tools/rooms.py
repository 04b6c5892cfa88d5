#!/usr/bin/env python3
"""Counts the rooms of a generated world that a run's robot entered.

Usage: tools/rooms.py WORLD RUN_DIR [RUN_DIR ...]   (WORLD: office or corridor)
A room counts as entered when the robot's centre (trajectory.csv x, y) was at least
`--depth` metres inside the room's inner wall faces (default 0.3 m: the 0.6 m body
is then wholly past the door). The room boxes come from tools/gen_worlds.py (ROOMS).
Prints one line per run ("entered N of M" and the unvisited rooms), then the union.
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_worlds  # noqa: E402


def rooms_of(world):
    gen_worlds.ROOMS.clear()
    {"office": gen_worlds.office, "corridor": gen_worlds.corridor}[world]()
    return gen_worlds.ROOMS[world]


def entered(rooms, traj, depth):
    hit = set()
    with open(traj) as f:
        for row in csv.DictReader(f):
            x, y = float(row["x"]), float(row["y"])
            for k, (x0, x1, y0, y1) in enumerate(rooms):
                if x0 + depth <= x <= x1 - depth and y0 + depth <= y <= y1 - depth:
                    hit.add(k)
    return hit


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("world", choices=("office", "corridor"))
    ap.add_argument("runs", nargs="+", help="run directories (with trajectory.csv)")
    ap.add_argument("--depth", type=float, default=0.3, help="m past the wall faces that counts as inside")
    args = ap.parse_args()
    rooms = rooms_of(args.world)
    union = set()
    for run in args.runs:
        hit = entered(rooms, os.path.join(run, "trajectory.csv"), args.depth)
        union |= hit
        missing = [k for k in range(len(rooms)) if k not in hit]
        print("%s: entered %d of %d rooms; not entered: %s" % (run, len(hit), len(rooms), missing))
    if len(args.runs) > 1:
        print("union: entered %d of %d rooms" % (len(union), len(rooms)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Writes a large synthetic building (default ~2,900 m^2 at 0.05 m/px) as map_server YAML + PGM, for
measuring world-build and render time:  python3 sim_bridge/plans/make_large_plan.py OUT_DIR [SIDE_M]

A square floor of SIDE_M x SIDE_M metres (default 54, i.e. 2,916 m^2) cut into a grid of 6 m rooms with
doors, and a few pieces of furniture per room (deterministic).
"""
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_plans as mp  # noqa: E402


def main():
    out = sys.argv[1]
    side = float(sys.argv[2]) if len(sys.argv) > 2 else 54.0
    rng = random.Random(42)
    c = mp.Canvas(side, side)
    c.shell()
    step = 6.0
    n = int(side // step)
    for i in range(1, n):
        doors = [j * step + step / 2 for j in range(n)]
        c.hwall(0.0, side, i * step, doors=doors)
        c.vwall(i * step, 0.0, side, doors=doors)
    for i in range(n):
        for j in range(n):
            for _ in range(3):
                w, h = rng.uniform(0.4, 1.8), rng.uniform(0.4, 1.2)
                x = i * step + rng.uniform(0.6, step - 0.6 - w)
                y = j * step + rng.uniform(0.6, step - 0.6 - h)
                c.furniture(x, y, w, h)
    name = "large"
    c.write(out, name, "ralc synthetic large plan")
    print("%s: %dx%d px, building %.0f m2" % (os.path.join(out, name + ".yaml"), c.cols, c.rows, side * side))


if __name__ == "__main__":
    main()

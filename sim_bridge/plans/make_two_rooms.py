#!/usr/bin/env python3
"""Writes two_rooms.yaml / two_rooms.pgm: a small built-in plan for quick explorations and CI.

Two rooms (4.75 x 4.0 m and 3.15 x 4.0 m) joined by a 0.9 m door, a 0.6 m box in the first; walls 0.1 m;
5 cm cells, origin (0, 0). Run from this directory: python3 make_two_rooms.py
"""
RES = 0.05
W, H = int(round(8.4 / RES)), int(round(4.4 / RES))
grid = [[205] * W for _ in range(H)]  # unknown outside the building


def fill(x0, y0, x1, y1, v):
    for r in range(int(round(y0 / RES)), int(round(y1 / RES))):
        for c in range(int(round(x0 / RES)), int(round(x1 / RES))):
            grid[r][c] = v


fill(0.2, 0.2, 8.2, 4.2, 254)  # free inside
for x0, y0, x1, y1 in [(0.1, 0.1, 8.3, 0.2), (0.1, 4.2, 8.3, 4.3), (0.1, 0.1, 0.2, 4.3), (8.2, 0.1, 8.3, 4.3),
                       (4.95, 0.2, 5.05, 1.6), (4.95, 2.5, 5.05, 4.2),  # the inner wall, door at y 1.6 .. 2.5
                       (2.2, 2.6, 2.8, 3.2)]:                            # the box
    fill(x0, y0, x1, y1, 0)
with open("two_rooms.pgm", "wb") as f:
    f.write(b"P5\n# ralc test plan: two rooms and a door\n%d %d\n255\n" % (W, H))
    for r in range(H - 1, -1, -1):
        f.write(bytes(grid[r]))
with open("two_rooms.yaml", "w") as f:
    f.write("image: two_rooms.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n")

#!/usr/bin/env python3
"""Writes a large office floor (50 x 24 m, ~1,200 m^2 built, over 1,000 m^2 free) as map_server YAML + PGM
at 0.05 m/px, for issue #9's "one building over 1,000 m^2 must finish" check on a plan the stack was not
tuned on:  python3 sim_bridge/plans/make_office_floor.py OUT_DIR

Two east-west corridors (2 m wide) joined by a north-south one in the middle; a row of offices south of
the south corridor, a band of rooms between the corridors (doors to both), a row north of the north
corridor with a canteen; an open-plan area in each row. Desks, cabinets, tables (deterministic, no random).
Not committed as a map: the generator is the record (docs/results.md runs it).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_plans as mp  # noqa: E402

W, H = 50.0, 24.0


def rooms_between(edges):
    return list(zip(edges[:-1], edges[1:]))


def desks(c, x0, x1, y0, y1, door_side):
    """Two desks against the wall away from the door and a cabinet in a corner of a room."""
    w = x1 - x0
    yd = y0 + 0.3 if door_side == "north" else y1 - 1.1
    c.furniture(x0 + 0.4, yd, min(1.6, w / 2 - 0.6), 0.8)
    if w > 4.0:
        c.furniture(x1 - 2.0, yd, 1.6, 0.8)
    yc = y1 - 1.5 if door_side == "north" else y0 + 0.3
    c.furniture(x1 - 0.7, yc, 0.45, 1.2)


def main():
    out = sys.argv[1]
    c = mp.Canvas(W, H)
    c.shell()
    # Corridors: south one y 7-9, north one y 15-17, joined at x 24-26.
    south_rooms = rooms_between([0.0, 6.0, 12.0, 18.0, 24.0, 36.0, 41.0, 45.5, 50.0])
    mid_rooms = rooms_between([0.0, 7.0, 14.0, 24.0]) + rooms_between([26.0, 33.0, 40.0, 50.0])
    north_rooms = rooms_between([0.0, 5.5, 11.0, 16.5, 29.0, 35.0, 41.0, 50.0])

    def centres(rooms, skip=()):
        doors = []
        for a, b in rooms:
            if (a, b) in skip:
                continue
            if b - a > 9.0:  # open plan / canteen: two doors
                doors += [a + 2.0, b - 2.0]
            else:
                doors.append((a + b) / 2)
        return doors

    c.hwall(0.0, W, 7.0, doors=centres(south_rooms))
    c.hwall(0.0, 24.0, 9.0, doors=centres([r for r in mid_rooms if r[1] <= 24.0]))
    c.hwall(26.0, W, 9.0, doors=centres([r for r in mid_rooms if r[0] >= 26.0]))
    # The middle band's rooms open to the north corridor too, except the two small west ones and one east.
    c.hwall(0.0, 24.0, 15.0, doors=centres([r for r in mid_rooms if r[1] <= 24.0], skip=[(0.0, 7.0), (7.0, 14.0)]))
    c.hwall(26.0, W, 15.0, doors=centres([r for r in mid_rooms if r[0] >= 26.0], skip=[(33.0, 40.0)]))
    c.hwall(0.0, W, 17.0, doors=centres(north_rooms))
    c.vwall(24.0, 9.0, 15.0)
    c.vwall(26.0, 9.0, 15.0)
    for a, _ in south_rooms[1:]:
        c.vwall(a, 0.0, 7.0)
    for a, _ in mid_rooms[1:]:
        if a != 26.0:  # the north-south corridor's east wall, drawn above
            c.vwall(a, 9.0, 15.0)
    for a, _ in north_rooms[1:]:
        c.vwall(a, 17.0, H)
    # Furniture.
    for a, b in south_rooms:
        if b - a > 9.0:  # open plan: two rows of desk pairs
            for x in (a + 1.0, a + 4.5, a + 8.0):
                c.furniture(x, 1.2, 1.6, 1.4)
                c.furniture(x, 4.2, 1.6, 1.4)
        else:
            desks(c, a, b, 0.0, 7.0, "north")
    for a, b in mid_rooms:
        if b - a > 9.0:  # meeting room: a long table
            c.furniture(a + 2.5, 11.3, b - a - 5.0, 1.4)
        else:
            desks(c, a, b, 9.0, 15.0, "south")
    for a, b in north_rooms:
        if b - a > 9.0:  # canteen: tables and a counter
            for x in (a + 1.5, a + 5.0, a + 8.5):
                c.furniture(x, 19.5, 1.2, 1.2)
            c.furniture(a + 0.5, H - 1.0, b - a - 1.0, 0.6)
        else:
            desks(c, a, b, 17.0, H, "south")
    name = "office_floor"
    free = c.write(out, name, "ralc office floor, 50 x 24 m")
    print("%s: %dx%d px, %.0f m2 free, building %.0f m2" % (os.path.join(out, name + ".yaml"), c.cols, c.rows,
                                                            free, W * H))


if __name__ == "__main__":
    main()

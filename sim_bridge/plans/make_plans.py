#!/usr/bin/env python3
"""Generates the built-in floor plans (map_server YAML + PGM) from the layouts below.

Run from the repository root:  python3 sim_bridge/plans/make_plans.py
The outputs (home.pgm/yaml, office.pgm/yaml) are committed; this script documents how they were made.
Coordinates in metres, x right, y up, origin at the outer corner of the building.
Pixel values: 254 free, 0 occupied, 205 unknown (outside the building).
"""
import os

RES = 0.05
MARGIN = 0.5
WALL = 0.2    # outer walls
INNER = 0.12  # interior walls
DOOR = 0.9


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.cols = int(round((w + 2 * MARGIN) / RES))
        self.rows = int(round((h + 2 * MARGIN) / RES))
        self.px = [[205] * self.cols for _ in range(self.rows)]  # rows from the bottom

    def fill(self, x0, y0, x1, y1, value):
        c0 = int(round((x0 + MARGIN) / RES)); c1 = int(round((x1 + MARGIN) / RES))
        r0 = int(round((y0 + MARGIN) / RES)); r1 = int(round((y1 + MARGIN) / RES))
        for r in range(max(0, r0), min(self.rows, r1)):
            row = self.px[r]
            for c in range(max(0, c0), min(self.cols, c1)):
                row[c] = value

    def wall(self, x0, y0, x1, y1):
        self.fill(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1), 0)

    def door(self, x0, y0, x1, y1):
        self.fill(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1), 254)

    def hwall(self, x0, x1, y, doors=()):
        """A horizontal interior wall from x0 to x1 centred on y, with door openings centred at `doors`."""
        self.wall(x0, y - INNER / 2, x1, y + INNER / 2)
        for d in doors:
            self.door(d - DOOR / 2, y - INNER / 2, d + DOOR / 2, y + INNER / 2)

    def vwall(self, x, y0, y1, doors=()):
        self.wall(x - INNER / 2, y0, x + INNER / 2, y1)
        for d in doors:
            self.door(x - INNER / 2, d - DOOR / 2, x + INNER / 2, d + DOOR / 2)

    def shell(self):
        self.fill(0, 0, self.w, self.h, 0)
        self.fill(WALL, WALL, self.w - WALL, self.h - WALL, 254)

    def furniture(self, x, y, w, h):
        """A piece of furniture with its lower-left corner at (x, y)."""
        self.fill(x, y, x + w, y + h, 0)

    def write(self, out_dir, name, comment):
        """Writes OUT_DIR/NAME.pgm (with `comment` in its header) and NAME.yaml; returns the free area, m^2."""
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, name + ".pgm"), "wb") as f:
            f.write(b"P5\n# %s\n%d %d\n255\n" % (comment.encode(), self.cols, self.rows))
            for r in reversed(range(self.rows)):  # top image row = highest y
                f.write(bytes(self.px[r]))
        with open(os.path.join(out_dir, name + ".yaml"), "w") as f:
            f.write("image: %s.pgm\nresolution: %.2f\norigin: [%.2f, %.2f, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % (name, RES, -MARGIN, -MARGIN))
        return sum(row.count(254) for row in self.px) * RES * RES

    def save(self, name, description):
        """A built-in plan, next to this script."""
        here = os.path.dirname(os.path.abspath(__file__))
        free = self.write(here, name, "ralc built-in plan: " + description)
        print("%s: %dx%d px, %.1f m2 free, building %.1f m2" % (name, self.cols, self.rows, free, self.w * self.h))


def home():
    """~150 m2 home: living room, kitchen with dining, hall, three bedrooms, bathroom."""
    c = Canvas(15.5, 10.0)
    c.shell()
    # The hall (y 4.5-6) runs east-west and connects everything.
    c.hwall(8.0, 15.5, 4.5, doors=[11.5])             # kitchen | hall
    c.vwall(8.0, 0.0, 6.0, doors=[2.5, 5.25])          # living | kitchen, living | hall
    c.hwall(0.0, 15.5, 6.0, doors=[2.5, 7.0, 10.7, 13.7])  # bedrooms and bathroom open onto the hall / living
    c.vwall(5.0, 6.0, 10.0)
    c.vwall(9.5, 6.0, 10.0)
    c.vwall(12.0, 6.0, 10.0)
    # Living room: sofa, coffee table, TV stand, armchair, bookshelf (feature-poor long wall on the west).
    c.furniture(1.0, 0.6, 2.2, 0.9)
    c.furniture(1.6, 2.0, 1.0, 0.6)
    c.furniture(1.0, 4.9, 2.0, 0.4)
    c.furniture(4.5, 0.8, 0.8, 0.8)
    c.furniture(7.4, 0.5, 0.35, 1.6)
    # Kitchen: counters along two walls, island, dining table.
    c.furniture(8.3, 0.25, 3.5, 0.6)
    c.furniture(14.7, 0.25, 0.6, 2.8)
    c.furniture(9.6, 2.0, 1.6, 0.8)
    c.furniture(12.4, 1.6, 1.4, 0.9)
    # Bedroom 1 (west): bed, wardrobe, desk.
    c.furniture(0.3, 7.6, 2.0, 1.6)
    c.furniture(3.9, 9.1, 0.9, 0.6)
    c.furniture(0.3, 6.25, 1.2, 0.6)
    # Bedroom 2: bed, wardrobe.
    c.furniture(5.8, 8.0, 1.6, 1.8)
    c.furniture(8.6, 6.3, 0.6, 1.4)
    # Bathroom: tub, sink.
    c.furniture(9.7, 8.9, 1.7, 0.75)
    c.furniture(11.3, 6.3, 0.5, 0.6)
    # Bedroom 3 (east): bed, desk.
    c.furniture(13.4, 7.8, 1.8, 1.6)
    c.furniture(12.2, 9.2, 1.0, 0.5)
    c.save("home", "home, ~150 m2, 6 rooms")


def office():
    """~210 m2 office: a central corridor with rooms on both sides, a meeting room and an open space."""
    c = Canvas(21.0, 10.0)
    c.shell()
    c.hwall(0.0, 21.0, 4.0, doors=[2.0, 6.5, 11.0, 17.5])
    c.hwall(0.0, 21.0, 6.0, doors=[2.0, 6.5, 12.5, 18.5])
    # South rooms: 0-4.5, 4.5-9, 9-14 (meeting), 14-21 (open space).
    for x in (4.5, 9.0, 14.0):
        c.vwall(x, 0.0, 4.0)
    # North rooms: 0-4.5, 4.5-9, 9-16 (open space), 16-21.
    for x in (4.5, 9.0, 16.0):
        c.vwall(x, 6.0, 10.0)
    # Desks and cabinets.
    for x0 in (0.6, 5.1):
        c.furniture(x0, 0.3, 1.6, 0.8)
        c.furniture(x0 + 2.3, 2.6, 0.5, 1.2)
        c.furniture(x0, 9.0, 1.6, 0.8)
        c.furniture(x0 + 2.3, 6.3, 0.5, 1.2)
    c.furniture(10.2, 1.3, 2.6, 1.2)    # meeting table
    c.furniture(9.3, 0.3, 0.4, 0.4)
    for x0 in (15.0, 17.5):              # open space south: desk pairs
        c.furniture(x0, 0.8, 1.6, 1.4)
    c.furniture(20.3, 0.3, 0.5, 3.2)
    for x0 in (10.0, 12.6):              # open space north
        c.furniture(x0, 7.6, 1.6, 1.4)
    c.furniture(9.3, 9.3, 2.0, 0.45)
    c.furniture(17.0, 8.8, 2.0, 0.9)     # kitchenette counter
    c.furniture(20.2, 6.4, 0.6, 1.6)
    c.save("office", "office, ~210 m2, corridor + 8 rooms")


if __name__ == "__main__":
    home()
    office()

#!/usr/bin/env python3
"""Generates the default world, sim/worlds/lab: a lab with offices and
corridors in the spirit of Fig. 5 of Galindo et al. (MARCA), as a ROS
map_server map (lab.yaml + lab.pgm, 0.05 m cells) and its places file.

Standard library only. The generated files are committed; rerun after editing
the tables below:  python3 sim/tools/gen_lab_world.py --out sim/worlds/lab
"""
import argparse
import math
import os

RES = 0.05                 # m per cell
ORIGIN = (-0.5, -0.5)      # map frame of the lower-left pixel corner
SIZE = (41.0, 25.0)        # m; a 0.5 m band of unknown around the building
BUILDING = (0.0, 0.0, 40.0, 24.0)
OCCUPIED, FREE, UNKNOWN = 0, 254, 205

# Free space carved out of the solid building: (name, x0, y0, x1, y1).
# Walls are what is left between them (0.2 m thick).
ROOMS = [
    ("corridor-1", 0.3, 10.1, 39.7, 11.9),
    ("corridor-2", 26.1, 11.9, 27.9, 23.7),
    ("Juan's office", 0.3, 0.3, 5.9, 9.9),
    ("lab", 6.1, 0.3, 17.9, 9.9),
    ("Javier's office", 18.1, 0.3, 23.9, 9.9),
    ("meeting room", 24.1, 0.3, 31.9, 9.9),
    ("kitchen", 32.1, 0.3, 39.7, 9.9),
    ("seminar room", 0.3, 12.1, 12.9, 23.7),
    ("printer room", 13.1, 12.1, 19.9, 23.7),
    ("Cristina's office", 20.1, 12.1, 25.9, 17.9),
    ("Ana's office", 20.1, 18.1, 25.9, 23.7),
    ("workshop", 28.1, 12.1, 39.7, 20.9),
    ("elevator", 28.1, 21.1, 30.9, 23.7),
]

# Doors: (name, between, axis, wall coordinate, from, to, state, critical, opener).
# axis 'h': the door sits in a horizontal wall at y = wall, spanning x from..to;
# axis 'v': in a vertical wall at x = wall, spanning y from..to.
DOORS = [
    ("door-juan", ("corridor-1", "Juan's office"), "h", 10.0, 2.5, 3.5, "open", False, False),
    ("door-lab", ("corridor-1", "lab"), "h", 10.0, 11.5, 12.7, "open", False, True),
    ("door-javier", ("corridor-1", "Javier's office"), "h", 10.0, 20.5, 21.5, "open", False, False),
    # Narrow: 0.80 m for a 0.70 m chair. The paper's critical obstacle.
    ("door-meeting", ("corridor-1", "meeting room"), "h", 10.0, 27.4, 28.6, "open", True, False),
    ("door-kitchen", ("corridor-1", "kitchen"), "h", 10.0, 35.0, 36.0, "open", False, False),
    ("door-seminar", ("corridor-1", "seminar room"), "h", 12.0, 6.0, 7.2, "open", False, False),
    ("door-printer", ("corridor-1", "printer room"), "h", 12.0, 16.0, 17.0, "open", False, False),
    ("door-cristina", ("corridor-1", "Cristina's office"), "h", 12.0, 22.5, 23.5, "open", False, False),
    ("door-ana", ("corridor-2", "Ana's office"), "v", 26.0, 20.4, 21.6, "open", False, False),
    ("door-workshop", ("corridor-2", "workshop"), "v", 28.0, 15.0, 16.2, "open", False, True),
    ("door-elevator", ("corridor-2", "elevator"), "v", 28.0, 22.0, 23.0, "closed", False, True),
]

# Furniture inside rooms (occupied rectangles drawn after carving).
# The U of cabinets in the lab opens south, towards the lab's usual start
# pose, and faces the door north of it: a purely reactive navigator heading
# for door-lab from the south enters the U and is trapped (local minimum).
FURNITURE = [
    ("lab U top", 10.6, 6.0, 13.6, 6.3),
    ("lab U west", 10.6, 3.8, 10.9, 6.3),
    ("lab U east", 13.3, 3.8, 13.6, 6.3),
    ("lab bench", 15.5, 7.5, 17.9, 8.3),
    ("seminar table", 4.0, 16.0, 9.0, 19.0),
    ("workshop bench", 32.0, 15.5, 38.0, 16.5),
]

AREAS = [
    ("building", None),
    ("south-wing", "building"),
    ("north-wing", "building"),
    ("east-wing", "building"),
]

# name, kind, pose, parent, radius
PLACES = [
    ("corridor-1", "corridor", (14.0, 11.0, 0.0), "building", 1.0),
    ("corridor-2", "corridor", (27.0, 17.0, math.pi / 2), "building", 1.0),
    ("Juan's office", "room", (3.0, 6.0, -math.pi / 2), "south-wing", 0.6),
    ("lab", "room", (8.0, 8.0, 0.0), "south-wing", 0.6),
    ("charging dock", "dock", (16.5, 1.2, -math.pi / 2), "lab", 0.3),
    ("Javier's office", "room", (21.0, 6.0, -math.pi / 2), "south-wing", 0.6),
    ("meeting room", "room", (28.0, 6.0, -math.pi / 2), "south-wing", 0.6),
    ("kitchen", "room", (35.5, 6.0, -math.pi / 2), "south-wing", 0.6),
    ("seminar room", "room", (6.6, 14.0, math.pi / 2), "north-wing", 0.6),
    ("printer room", "room", (16.5, 15.0, math.pi / 2), "north-wing", 0.6),
    ("Cristina's office", "room", (23.0, 15.0, math.pi / 2), "north-wing", 0.6),
    ("Ana's office", "room", (23.0, 21.0, math.pi), "north-wing", 0.6),
    ("workshop", "room", (31.0, 15.6, 0.0), "east-wing", 0.6),
    ("elevator", "elevator", (29.5, 22.5, 0.0), "east-wing", 0.4),
]
LINKS = [("corridor-1", "corridor-2")]
CORRIDOR_PATHS = {
    "corridor-1": [(0.8, 11.0), (39.2, 11.0)],
    "corridor-2": [(27.0, 11.0), (27.0, 23.2)],
}


def cells(v):
    return int(round(v / RES))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="output folder")
    args = ap.parse_args()
    w, h = cells(SIZE[0]), cells(SIZE[1])
    img = [[UNKNOWN] * w for _ in range(h)]  # img[row][col], row 0 = top

    def fill(x0, y0, x1, y1, value):
        c0, c1 = cells(x0 - ORIGIN[0]), cells(x1 - ORIGIN[0])
        r0, r1 = cells(y0 - ORIGIN[1]), cells(y1 - ORIGIN[1])  # rows from the bottom
        for r in range(r0, r1):
            row = img[h - 1 - r]
            for c in range(c0, c1):
                row[c] = value

    fill(*BUILDING, OCCUPIED)
    for _, x0, y0, x1, y1 in ROOMS:
        fill(x0, y0, x1, y1, FREE)
    for _, _, axis, wall, a, b, *_ in DOORS:
        if axis == "h":
            fill(a, wall - 0.15, b, wall + 0.15, FREE)
        else:
            fill(wall - 0.15, a, wall + 0.15, b, FREE)
    for _, x0, y0, x1, y1 in FURNITURE:
        fill(x0, y0, x1, y1, OCCUPIED)

    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "lab.pgm"), "wb") as f:
        f.write(b"P5\n# MARCA default world (sim/tools/gen_lab_world.py), 0.05 m/cell\n")
        f.write(b"%d %d\n255\n" % (w, h))
        for row in img:
            f.write(bytes(row))
    with open(os.path.join(args.out, "lab.yaml"), "w") as f:
        f.write("# MARCA default world: generated by sim/tools/gen_lab_world.py\n")
        f.write("image: lab.pgm\nresolution: %.2f\norigin: [%.1f, %.1f, 0.0]\n" % (RES, ORIGIN[0], ORIGIN[1]))
        f.write("negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")

    def q(s):
        return '"' + s.replace('"', '\\"') + '"'

    with open(os.path.join(args.out, "places.yaml"), "w") as f:
        f.write("# Places of the default world: generated by sim/tools/gen_lab_world.py\n")
        f.write("# (the same tables draw lab.pgm, so doors and rooms line up with the map).\n")
        f.write("areas:\n")
        for name, parent in AREAS:
            f.write("  - name: %s\n" % q(name))
            if parent:
                f.write("    parent: %s\n" % q(parent))
        f.write("places:\n")
        for name, kind, (x, y, th), parent, radius in PLACES:
            f.write("  - name: %s\n    kind: %s\n    pose: [%.2f, %.2f, %.4f]\n    parent: %s\n    radius: %.2f\n"
                    % (q(name), kind, x, y, th, q(parent), radius))
            if name in CORRIDOR_PATHS:
                pts = ", ".join("[%.2f, %.2f]" % p for p in CORRIDOR_PATHS[name])
                f.write("    path: [%s]\n" % pts)
        f.write("doors:\n")
        for name, between, axis, wall, a, b, state, critical, opener in DOORS:
            if axis == "h":
                seg = ((a, wall), (b, wall))
            else:
                seg = ((wall, a), (wall, b))
            f.write("  - name: %s\n    between: [%s, %s]\n" % (q(name), q(between[0]), q(between[1])))
            f.write("    segment: [[%.2f, %.2f], [%.2f, %.2f]]\n" % (seg[0][0], seg[0][1], seg[1][0], seg[1][1]))
            f.write("    state: %s\n    critical: %s\n    opener: %s\n"
                    % (state, "true" if critical else "false", "true" if opener else "false"))
        f.write("links:\n")
        for a, b in LINKS:
            f.write("  - between: [%s, %s]\n" % (q(a), q(b)))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Generates four test worlds that look like SLAM output (slam_toolbox, gmapping).

  ward   a hospital ward, 0.03 m cells: a 2.2 m corridor with a cart and a
         parked bed in the map, patient rooms on both sides, a nurses' station
  home   an apartment, 0.05 m cells: hallway, living room, open kitchen,
         bedroom and bathroom behind 0.8 m (critical) doors, furniture drawn
         as a laser sees it (an outline, unknown inside)
  depot  a warehouse, 0.03 m cells, 30 m x 50 m: racks, 1.5/1.8/2.0 m aisles,
         a 3 m main aisle, a cross aisle, a loading area, an office
  floor  a whole hospital floor, 0.05 m cells, 82 m x 62 m: a ring of
         corridors, a central corridor, a lift lobby, courtyards, ~100 rooms

Each world is a ROS map_server map (<name>.yaml + <name>.pgm: P5, 0 occupied,
254 free, 205 unknown, trinary mode) and a places.yaml (areas, places, doors,
links: docs/world-format.md). The SLAM texture: ragged wall edges (+-1 cell,
sometimes 2), occupied bands about 0.15 m thick (+1 ragged cell) seen from the
free side with unknown behind them, furniture as a 1-2 cell ragged outline with unknown
inside, rooms the mapping robot only looked into through their door (a fan of
free space, walls only where the laser reached), closed rooms (a notch in the
corridor wall), unknown shadows behind furniture, isolated occupied/unknown
speckle near walls. Walls are closed: with every listed door shut, no place can
reach a place it is not linked to.

Standard library only, deterministic (each world has its own fixed seed).

  python3 sim/tools/gen_slam_worlds.py --out sim/worlds --scenarios sim/scenarios
  python3 sim/tools/gen_slam_worlds.py --out sim/worlds --world ward
  python3 sim/tools/gen_slam_worlds.py --out sim/worlds --check      (files only)
  python3 sim/tools/gen_slam_worlds.py --out sim/worlds --png /tmp/slam-png

Generating always checks what it wrote (--check alone re-reads the files):
every place pose free with >= 0.6 m clearance to occupied/unknown cells, every
door segment's ends on wall cells and its middle free, the PGM's size equal to
the world's metres / resolution, the places within the agents' limits (64
places and areas, 32 doors, 40-byte names), every place reachable over the
place graph, the walls closed, and the scenario's route on the grid (0.40 m
clearance), whose length sets the scenario's duration (route / 0.4 m/s + 60 s).
"""
import argparse
import bisect
import heapq
import json
import math
import os
import random
import re
import struct
import sys
import zlib

OCCUPIED, FREE, UNKNOWN = 0, 254, 205
WORLDS = ("ward", "home", "depot", "floor")
MAX_PLACES, MAX_DOORS, NAME_BYTES = 64, 32, 40  # agents/world/include/marca/agents/world/world.hpp
PLACE_CLEARANCE_M = 0.6
ROUTE_CLEARANCE_M = 0.40
ROUTE_SPEED_MPS = 0.4


# --------------------------------------------------------------------------
# Raster layers: rows of bytes (0/1), row 0 = the lowest y (map frame), as in
# nav_msgs/OccupancyGrid; the PGM writer flips them.
# --------------------------------------------------------------------------

class Canvas:
    def __init__(self, res, w, h, origin, rng):
        self.res, self.w, self.h = res, w, h
        self.ox, self.oy = origin
        self.rng = rng
        self.free = [bytearray(w) for _ in range(h)]
        self.furn = [bytearray(w) for _ in range(h)]
        self.shadow = [bytearray(w) for _ in range(h)]
        self.protect = [bytearray(w) for _ in range(h)]
        self.unseen = [bytearray(w) for _ in range(h)]   # inside a room, never in the laser's view
        self.tmp = [bytearray(w) for _ in range(h)]

    def col(self, x):
        return int(round((x - self.ox) / self.res))

    def row(self, y):
        return int(round((y - self.oy) / self.res))

    def cell_of(self, x, y):
        return int(math.floor((x - self.ox) / self.res)), int(math.floor((y - self.oy) / self.res))

    def centre(self, c, r):
        return self.ox + (c + 0.5) * self.res, self.oy + (r + 0.5) * self.res

    def plain(self, layer, x0, y0, x1, y1, value=1):
        c0, c1 = max(0, self.col(x0)), min(self.w, self.col(x1))
        r0, r1 = max(0, self.row(y0)), min(self.h, self.row(y1))
        if c1 <= c0:
            return
        fill = bytes([value]) * (c1 - c0)
        for r in range(r0, r1):
            layer[r][c0:c1] = fill

    def _profile(self, n, out, inn):
        """Edge offsets in cells along an edge: runs of 0, -1, +1, rarely -2
        (+ = the free space reaches further into the wall), plus single-cell
        pits and bumps."""
        rng = self.rng
        vals = []
        while len(vals) < n:
            run = rng.randint(3, 24)
            u = rng.random()
            if u < 0.50:
                v = 0
            elif u < 0.72:
                v = -1
            elif u < 0.93:
                v = 1
            else:
                v = -2
            vals.extend([v] * run)
        vals = vals[:n]
        for i in range(n):
            if rng.random() < 0.05:
                vals[i] += rng.choice((-1, 1))
        return [max(-inn, min(out, v)) for v in vals]

    def ragged(self, layer, x0, y0, x1, y1, value=1, out=1, inn=2):
        """A rectangle whose four edges jitter by up to `out` cells outwards and
        `inn` cells inwards along their length."""
        c0, c1, r0, r1 = self.col(x0), self.col(x1), self.row(y0), self.row(y1)
        nr, nc = r1 - r0 + 2 * out, c1 - c0 + 2 * out
        if nr <= 0 or nc <= 0:
            return
        left, right = self._profile(nr, out, inn), self._profile(nr, out, inn)
        bottom, top = self._profile(nc, out, inn), self._profile(nc, out, inn)
        for k in range(nr):
            r = r0 - out + k
            if r < 0 or r >= self.h:
                continue
            a, b = max(0, c0 - left[k]), min(self.w, c1 + right[k])
            if b <= a:
                continue
            row = layer[r]
            if r0 + inn <= r < r1 - inn:
                row[a:b] = bytes([value]) * (b - a)
            else:
                for c in range(a, b):
                    j = c - (c0 - out)
                    if r0 - bottom[j] <= r < r1 + top[j]:
                        row[c] = value

    def peek(self, rect, door, viewpoints):
        """Free space of a room the robot only looked into: the ragged room
        rectangle as seen through the door opening from the viewpoints."""
        tmp = self.tmp
        x0, y0, x1, y1 = rect
        self.ragged(tmp, x0, y0, x1, y1, 1)
        for r in range(max(0, self.row(y0) - 2), min(self.h, self.row(y1) + 2)):
            self.unseen[r][:] = bytes(a | b for a, b in zip(self.unseen[r], tmp[r])) if any(tmp[r]) else self.unseen[r]
        axis, wall, a, b = door
        margin = 0.5 * self.res
        c0, c1 = max(0, self.col(x0) - 2), min(self.w, self.col(x1) + 2)
        r0, r1 = max(0, self.row(y0) - 2), min(self.h, self.row(y1) + 2)
        for r in range(r0, r1):
            trow, frow = tmp[r], self.free[r]
            for c in range(c0, c1):
                if not trow[c]:
                    continue
                trow[c] = 0
                x, y = self.centre(c, r)
                for vx, vy in viewpoints:
                    if axis == "h":
                        if (y - wall) * (vy - wall) >= 0:
                            continue
                        t = (wall - vy) / (y - vy)
                        xi = vx + (x - vx) * t
                        if a + margin < xi < b - margin:
                            frow[c] = 1
                            break
                    else:
                        if (x - wall) * (vx - wall) >= 0:
                            continue
                        t = (wall - vx) / (x - vx)
                        yi = vy + (y - vy) * t
                        if a + margin < yi < b - margin:
                            frow[c] = 1
                            break


# Row masks as Python integers, one byte per cell (0/1): fast OR/AND/shift.

def to_ints(rows):
    return [int.from_bytes(r, "big") for r in rows]


def dilate1(rows, full):
    """Chebyshev dilation by one cell."""
    hd = [(x | (x << 8) | (x >> 8)) & full for x in rows]
    n = len(hd)
    return [hd[r] | (hd[r - 1] if r > 0 else 0) | (hd[r + 1] if r + 1 < n else 0) for r in range(n)]


def dilate_disc(rows, full, k):
    """Euclidean disc dilation by k cells."""
    n = len(rows)
    widths = [int(math.floor(math.sqrt(max(0.0, (k + 0.5) ** 2 - dy * dy)))) for dy in range(k + 1)]
    need = sorted(set(widths))
    hd = {}
    for r, x in enumerate(rows):
        acc, have = x, 0
        for wdt in need:
            while have < wdt:
                have += 1
                acc |= (x << (8 * have)) | (x >> (8 * have))
            hd[(r, wdt)] = acc & full
    out = []
    for r in range(n):
        acc = 0
        for dy in range(-k, k + 1):
            rr = r + dy
            if 0 <= rr < n:
                acc |= hd[(rr, widths[abs(dy)])]
        out.append(acc)
    return out


def noise_rows(rng, w, h, block, p):
    """Blocky random mask (runs of `block` cells), 1 with probability p."""
    out = []
    nb = (w + block - 1) // block
    coarse_row = None
    for r in range(h):
        if r % block == 0:
            coarse = bytes(1 if rng.random() < p else 0 for _ in range(nb))
            coarse_row = int.from_bytes(b"".join(bytes([v]) * block for v in coarse)[:w], "big")
        out.append(coarse_row)
    return out


# --------------------------------------------------------------------------
# A world: its layout tables and the SLAM rendering.
# --------------------------------------------------------------------------

def local_rect(rect, side, u0, v0, u1, v1):
    """Room-local rectangle -> map rectangle. u runs along the door wall, v
    from the door wall into the room; `side` is where the door wall is."""
    x0, y0, x1, y1 = rect
    if side == "N":
        return (x0 + u0, y1 - v1, x0 + u1, y1 - v0)
    if side == "S":
        return (x0 + u0, y0 + v0, x0 + u1, y0 + v1)
    if side == "E":
        return (x1 - v1, y0 + u0, x1 - v0, y0 + u1)
    return (x0 + v0, y0 + u0, x0 + v1, y0 + u1)


def local_pt(rect, side, u, v):
    x0, y0, x1, y1 = rect
    if side == "N":
        return (x0 + u, y1 - v)
    if side == "S":
        return (x0 + u, y0 + v)
    if side == "E":
        return (x1 - v, y0 + u)
    return (x0 + v, y0 + u)


INWARD = {"N": -math.pi / 2, "S": math.pi / 2, "E": math.pi, "W": 0.0}


class World:
    def __init__(self, name, res, size_m, origin, seed, title):
        self.name, self.res, self.size_m, self.origin, self.seed, self.title = name, res, size_m, origin, seed, title
        self.w = int(round(size_m[0] / res))
        self.h = int(round(size_m[1] / res))
        self.rng = random.Random(seed)
        self.cv = Canvas(res, self.w, self.h, origin, self.rng)
        self.areas, self.places, self.doors, self.links = [], [], [], []
        self.blocks = []          # rectangles cleared of free space last (door frames)
        self.corridors = []       # corridor rectangles: speckle only along their walls
        self.open_rooms = []      # (rect, n): a few speckles in the open
        self.scenario = None
        self.widths = []          # (label, axis, at, lo, hi): free width to report
        self.base = 5 if res < 0.04 else 3   # occupied band seen from the free side: 0.15 m
        self.speckle_density = 0.5           # per m2 of free space within 0.3 m of walls

    # ---- layout primitives ----
    def area(self, name, parent=None):
        self.areas.append((name, parent))

    def place(self, name, kind, pose, parent, radius=0.6, path=None):
        self.places.append(dict(name=name, kind=kind, pose=pose, parent=parent, radius=radius, path=path))

    def link(self, a, b):
        self.links.append((a, b))

    def room(self, rect, ragged=True):
        if ragged:
            self.cv.ragged(self.cv.free, *rect)
        else:
            self.cv.plain(self.cv.free, *rect)

    def corridor(self, rect):
        self.room(rect)
        self.corridors.append(rect)

    def furniture(self, rect):
        self.cv.ragged(self.cv.furn, *rect, out=1, inn=1)

    def shadow(self, rect):
        self.cv.plain(self.cv.shadow, *rect)

    def protect(self, rect):
        self.cv.plain(self.cv.protect, *rect)

    def opening(self, axis, wall, a, b, thick):
        """A doorway through a wall (free, straight jambs); returns the
        segment across it, its ends on the jamb cells at the wall's middle."""
        cv, res = self.cv, self.res
        depth = thick / 2 + 3 * res
        if axis == "h":
            cv.plain(cv.free, a, wall - depth, b, wall + depth)
            ca, cb = cv.col(a), cv.col(b)
            rw = int(math.floor((wall - cv.oy) / res))
            y = cv.oy + (rw + 0.5) * res
            seg = ((cv.ox + (ca - 0.5) * res, y), (cv.ox + (cb + 0.5) * res, y))
            self.protect((a - 0.5, wall - 0.7, b + 0.5, wall + 0.7))
        else:
            cv.plain(cv.free, wall - depth, a, wall + depth, b)
            ra, rb = cv.row(a), cv.row(b)
            cw = int(math.floor((wall - cv.ox) / res))
            x = cv.ox + (cw + 0.5) * res
            seg = ((x, cv.oy + (ra - 0.5) * res), (x, cv.oy + (rb + 0.5) * res))
            self.protect((wall - 0.7, a - 0.5, wall + 0.7, b + 0.5))
        return seg

    def door(self, name, between, axis, wall, a, b, thick, state="open", critical=False, opener=False):
        seg = self.opening(axis, wall, a, b, thick)
        self.doors.append(dict(name=name, between=between, segment=seg, state=state, critical=critical,
                               opener=opener))
        return seg

    def frame_door(self, name, between, axis, at, lo, hi, stub=0.15, thick=0.2, state="open", critical=False,
                   opener=False):
        """A door across a corridor (fire doors): wall stubs `stub` deep on both
        sides, the segment between their middles."""
        cv, res = self.cv, self.res
        if axis == "v":   # at x = at, the corridor runs east-west between y = lo and hi
            self.blocks.append((at - thick / 2, lo - 0.1, at + thick / 2, lo + stub))
            self.blocks.append((at - thick / 2, hi - stub, at + thick / 2, hi + 0.1))
            rb, rt = cv.row(lo + stub), cv.row(hi - stub)
            cw = int(math.floor((at - cv.ox) / res))
            x = cv.ox + (cw + 0.5) * res
            seg = ((x, cv.oy + (rb - 0.5) * res), (x, cv.oy + (rt + 0.5) * res))
            self.protect((at - 0.7, lo, at + 0.7, hi))
        else:
            self.blocks.append((lo - 0.1, at - thick / 2, lo + stub, at + thick / 2))
            self.blocks.append((hi - stub, at - thick / 2, hi + 0.1, at + thick / 2))
            cb, ct = cv.col(lo + stub), cv.col(hi - stub)
            rw = int(math.floor((at - cv.oy) / res))
            y = cv.oy + (rw + 0.5) * res
            seg = ((cv.ox + (cb - 0.5) * res, y), (cv.ox + (ct + 0.5) * res, y))
            self.protect((lo, at - 0.7, hi, at + 0.7))
        self.doors.append(dict(name=name, between=between, segment=seg, state=state, critical=critical,
                               opener=opener))

    def side_room(self, rect, side, thick, door_u, style, state="visited", name=None, corridor=None,
                  parent=None, door_name=None, corridor_half=1.1, door_state="open", critical=False):
        """A room whose door wall is on `side` (the corridor beyond it). door_u:
        (u0, u1) of the opening along that wall. style: patient | office | store |
        empty. state: visited (drawn whole) | peeked (seen through the door from
        the corridor) | closed (door shut while mapping: a notch in the wall)."""
        x0, y0, x1, y1 = rect
        U = (x1 - x0) if side in "NS" else (y1 - y0)
        D = (y1 - y0) if side in "NS" else (x1 - x0)
        if side == "N":
            axis, wall, base = "h", y1 + thick / 2, x0
        elif side == "S":
            axis, wall, base = "h", y0 - thick / 2, x0
        elif side == "E":
            axis, wall, base = "v", x1 + thick / 2, y0
        else:
            axis, wall, base = "v", x0 - thick / 2, y0
        a, b = base + door_u[0], base + door_u[1]
        if state == "closed":
            # The corridor side of the shut door: a recess two cells deep.
            n = {"N": 1, "S": -1, "E": 1, "W": -1}[side]
            face = wall + n * thick / 2
            if axis == "h":
                self.cv.plain(self.cv.free, a, min(face, face - n * 2 * self.res), b, max(face, face - n * 2 * self.res))
            else:
                self.cv.plain(self.cv.free, min(face, face - n * 2 * self.res), a, max(face, face - n * 2 * self.res), b)
            return None
        if state == "peeked":
            n = {"N": 1, "S": -1, "E": 1, "W": -1}[side]
            off = thick / 2 + corridor_half
            mid = (a + b) / 2
            vps = []
            reach = min(1.6, 0.3 * U)
            for du in (-reach, 0.0, reach):
                if axis == "h":
                    vps.append((mid + du, wall + n * off))
                else:
                    vps.append((wall + n * off, mid + du))
            self.cv.peek(rect, (axis, wall, a, b), vps)
            self.opening(axis, wall, a, b, thick)
            return None
        self.room(rect)
        if name is not None:
            self.door(door_name or ("door " + name), [corridor, name], axis, wall, a, b, thick, state=door_state,
                      critical=critical)
        else:
            self.opening(axis, wall, a, b, thick)
        door_low = door_u[0] < U / 2
        pose_uv = (U / 2, min(2.3, D / 2))
        if style == "patient" and D >= 4.8 and U >= 3.4:
            for u0 in (0.45, U - 1.35):
                self.furniture(local_rect(rect, side, u0, D - 2.1, u0 + 0.9, D + 0.1))
            self.furniture(local_rect(rect, side, 1.45, D - 0.45, 1.9, D + 0.1))
            self.furniture(local_rect(rect, side, U - 1.9, D - 0.45, U - 1.45, D + 0.1))
            # The wardrobe stands against the side wall away from the door, so the
            # door wall is seen from the room too; a shadow where it meets the wall.
            wu = (U - 0.6, U + 0.1) if door_low else (-0.1, 0.6)
            self.furniture(local_rect(rect, side, wu[0], 0.25, wu[1], 1.35))
            su = (wu[0] - 0.12, wu[0]) if door_low else (wu[1], wu[1] + 0.12)
            self.shadow(local_rect(rect, side, su[0], 1.35, su[1], 1.6))
            if self.rng.random() < 0.6:   # a visitor's chair by the window
                cu = U / 2 + self.rng.uniform(-0.3, 0.3)
                self.furniture(local_rect(rect, side, cu - 0.22, D - 0.75, cu + 0.23, D - 0.3))
            pose_uv = (U / 2, min(2.2, D - 3.1))
        elif style == "office" and D >= 3.0:
            self.furniture(local_rect(rect, side, 0.3, D - 0.8, min(U - 0.3, 2.1), D + 0.1))
            self.furniture(local_rect(rect, side, 0.6, D - 1.3, 1.05, D - 0.85))
            su = (U - 0.5, U + 0.1) if door_low else (-0.1, 0.5)
            self.furniture(local_rect(rect, side, su[0], 1.4, su[1], max(1.5, D - 1.2)))
            pose_uv = (U / 2, min(1.9, D - 1.9))
        elif style == "store":
            self.furniture(local_rect(rect, side, -0.1, 0.9, 0.55, D + 0.1))
            self.furniture(local_rect(rect, side, U - 0.55, 0.9, U + 0.1, D + 0.1))
            pose_uv = (U / 2, min(1.6, D / 2))
        self.open_rooms.append((rect, self.rng.randint(1, 3)))
        if name is not None:
            x, y = local_pt(rect, side, *pose_uv)
            self.place(name, "room", (x, y, INWARD[side]), parent, 0.6)
        return None

    # ---- rendering ----
    def render(self):
        cv, w, h, rng = self.cv, self.w, self.h, self.rng
        for rect in self.blocks:
            cv.plain(cv.free, *rect, value=0)
        full = int.from_bytes(b"\x01" * w, "big")
        free = to_ints(cv.free)
        # Furniture only stands in carved space: it never eats a wall.
        furn = [u & f for u, f in zip(to_ints(cv.furn), free)]
        shad = to_ints(cv.shadow)
        unseen = to_ints(cv.unseen)
        F = [f & (full ^ (u | s)) for f, u, s in zip(free, furn, shad)]
        S = [s & (full ^ u) & f for f, u, s in zip(free, furn, shad)]
        seen = [a | b for a, b in zip(F, S)]
        # Structure (walls) is what is neither seen, furniture, nor the unseen
        # inside of a room looked into through its door.
        struct_ = [full ^ (a | u | n) for a, u, n in zip(seen, furn, unseen)]
        # Walls are drawn from what was seen and from furniture standing against
        # them (the laser saw the wall past its ends); shadows are explicit.
        d = [a | u for a, u in zip(seen, furn)]
        for _ in range(self.base):
            d = dilate1(d, full)
        d_more = dilate1(d, full)
        nz_wall = noise_rows(rng, w, h, 3, 0.5)
        occ = [(a | (b & nz)) & st for a, b, nz, st in zip(d, d_more, nz_wall, struct_)]
        e1 = dilate1(F, full)
        e2 = dilate1(e1, full)
        nz_furn = noise_rows(rng, w, h, 2, 0.45)
        occ = [o | ((a | (b & nz)) & u) for o, a, b, nz, u in zip(occ, e1, e2, nz_furn, furn)]
        table = bytes([UNKNOWN, FREE, OCCUPIED, OCCUPIED] + [UNKNOWN] * 252)
        final = [bytearray((f | (o << 1)).to_bytes(w, "big").translate(table)) for f, o in zip(F, occ)]
        self._speckle(final, F, full)
        return final

    def _speckle(self, final, F, full):
        cv, rng, res = self.cv, self.rng, self.res
        for x0, y0, x1, y1 in self.corridors:   # corridors: only along the walls
            inset = 0.12
            cv.plain(cv.protect, x0 + inset, y0 + inset, x1 - inset, y1 - inset)
        for p in self.places:
            x, y, _ = p["pose"]
            self.protect((x - 0.95, y - 0.95, x + 0.95, y + 0.95))
        # The way through every door: a mapping robot drives through doors, so
        # SLAM has seen the floor in front of them clear on both sides.
        for d in self.doors:
            (ax, ay), (bx, by) = d["segment"]
            cx, cy = (ax + bx) / 2.0, (ay + by) / 2.0
            self.protect((cx - 1.0, cy - 1.6, cx + 1.0, cy + 1.6) if abs(ay - by) < abs(ax - bx)
                         else (cx - 1.6, cy - 1.0, cx + 1.6, cy + 1.0))
        prot = to_ints(cv.protect)
        notfree = [full ^ f for f in F]
        near = notfree
        for _ in range(max(1, int(round(0.3 / res)))):
            near = dilate1(near, full)
        cand = [(n & f & (full ^ p)).to_bytes(self.w, "big") for n, f, p in zip(near, F, prot)]
        count = sum(r.count(1) for r in cand)
        target = int(round(count * res * res * self.speckle_density))
        placed, tries = 0, 0
        while placed < target and tries < target * 200:
            tries += 1
            r, c = rng.randrange(self.h), rng.randrange(self.w)
            if cand[r][c]:
                final[r][c] = OCCUPIED if rng.random() < 0.7 else UNKNOWN
                placed += 1
        prot_b = [p.to_bytes(self.w, "big") for p in prot]
        for (x0, y0, x1, y1), n in self.open_rooms:
            for _ in range(n):
                for _try in range(50):
                    c = rng.randrange(max(0, cv.col(x0 + 0.4)), max(1, cv.col(x1 - 0.4)))
                    r = rng.randrange(max(0, cv.row(y0 + 0.4)), max(1, cv.row(y1 - 0.4)))
                    if 0 <= r < self.h and 0 <= c < self.w and final[r][c] == FREE and not prot_b[r][c]:
                        final[r][c] = OCCUPIED if rng.random() < 0.6 else UNKNOWN
                        break
        self.speckles = placed


# --------------------------------------------------------------------------
# The four worlds.
# --------------------------------------------------------------------------

def build_ward():
    W = World("ward", 0.03, (30.0, 15.72), (-0.48, -0.48), 2311,
              "hospital ward: 2.2 m corridor with a cart and a parked bed, 13 patient rooms, nurses' station")
    rng = W.rng
    W.area("ward")
    W.area("south side", "ward")
    W.area("north side", "ward")
    cy0, cy1 = 6.3, 8.5                      # the corridor, 2.2 m
    W.corridor((0.15, cy0, 28.9, cy1))
    W.place("corridor", "corridor", (14.5, 7.4, 0.0), "ward", 1.0, [(0.6, 7.4), (28.45, 7.4)])
    wall = 0.15
    slot_w = (28.9 - 0.15 - 6 * wall) / 7
    slots = [(0.15 + i * (slot_w + wall), 0.15 + i * (slot_w + wall) + slot_w) for i in range(7)]
    south_names = ["room %d" % n for n in (1, 3, 5, 7, 9, 11, 13)]
    north_names = ["room 2", "room 4", "room 6", None, "room 8", "room 10", "room 12"]
    for i, (x0, x1) in enumerate(slots):
        dw = rng.choice((1.0, 1.1, 1.2))
        u = (slot_w - 0.45 - dw, slot_w - 0.45) if i % 2 == 0 else (0.45, 0.45 + dw)
        W.side_room((x0, 0.15, x1, cy0 - wall), "N", wall, u, "patient", name=south_names[i], corridor="corridor",
                    parent="south side")
        if north_names[i] is None:
            continue
        dw = rng.choice((1.0, 1.1, 1.2))
        u = (slot_w - 0.45 - dw, slot_w - 0.45) if i % 2 == 0 else (0.45, 0.45 + dw)
        W.side_room((x0, cy1 + wall, x1, 14.6), "S", wall, u, "patient", name=north_names[i], corridor="corridor",
                    parent="north side")
    # Nurses' station (north slot 3): open to the corridor over 3 m, a counter
    # with a staff gap at its east end, a medication room behind it.
    sx0, sx1 = slots[3]
    W.room((sx0, cy1 + wall, sx1, 12.9))
    W.opening("h", cy1 + wall / 2, sx0 + 0.45, sx1 - 0.5, wall)
    W.furniture((sx0 - 0.1, 10.4, sx1 - 1.05, 11.0))
    W.furniture((sx0 + 0.5, 12.3, sx0 + 2.5, 13.0))
    W.furniture((sx0 + 1.0, 11.7, sx0 + 1.45, 12.15))
    W.shadow((sx0 + 2.5, 12.78, sx0 + 2.75, 12.9))
    W.open_rooms.append(((sx0, 11.0, sx1, 12.9), 3))
    W.place("nurses' station", "room", ((sx0 + sx1) / 2, 9.6, math.pi / 2), "north side", 0.6)
    W.link("corridor", "nurses' station")
    W.side_room((sx0, 13.05, sx1, 14.6), "S", wall, (slot_w - 1.4, slot_w - 0.5), "store", state="peeked",
                corridor_half=0.9)
    # In the corridor, as SLAM saw them: a cart against the south wall (0.65 m
    # deep with its blur: ~1.5 m stays free) and a parked bed against the
    # north wall (2.1 x 0.9 m: >= 1.2 m stays free), with the shadows they cast.
    cart = (8.3, cy0 - 0.1, 9.5, cy0 + 0.67)
    bed = (23.2, cy1 - 0.9, 25.3, cy1 + 0.1)
    W.furniture(cart)
    W.furniture(bed)
    W.shadow((9.5, cy0, 9.78, cy0 + 0.12))
    W.shadow((22.95, cy1 - 0.1, 23.2, cy1))
    W.protect((cart[0] - 1.2, cy0, cart[2] + 1.2, cy1))
    W.protect((bed[0] - 1.2, cy0, bed[2] + 1.2, cy1))
    W.widths = [("beside the cart", "x", cart[0], cart[2], (cy0 - 0.2, cy1 + 0.2)),
                ("beside the bed", "x", bed[0], bed[2], (cy0 - 0.2, cy1 + 0.2)),
                ("corridor", "x", 2.0, 7.0, (cy0 - 0.2, cy1 + 0.2))]
    W.scenario = dict(start="room 1", goal="room 12", seed=17,
                      description="SLAM-like hospital ward: from room 1 (west end, south) along the 2.2 m "
                                  "corridor past the cart (about 1.5 m left free) and the parked bed (about "
                                  "1.25 m left free) to room 12 (east end, north)")
    return W


def build_home():
    W = World("home", 0.05, (14.0, 10.0), (-0.5, -0.5), 4127,
              "apartment: hallway, living room, open kitchen, bedroom and bathroom behind 0.8 m doors")
    W.area("apartment")
    t = 0.2
    hall = (0.2, 3.95, 7.0, 5.45)            # 1.5 m hallway
    kitchen = (0.2, 0.2, 3.8, hall[1] - t)
    bedroom = (0.2, hall[3] + t, 4.4, 8.8)
    bath = (4.4 + t, hall[3] + t, 7.0, 8.8)
    living_s = (kitchen[2] + t, 0.2, 12.8, hall[1] - t)   # the living room is an L:
    living_e = (7.0 + t, 3.5, 12.8, 8.8)                   # south part and east part
    W.corridor(hall)
    for r in (kitchen, bedroom, bath, living_s, living_e):
        W.room(r)
    hy = (hall[1] + hall[3]) / 2
    W.place("hallway", "corridor", (3.0, hy, 0.0), "apartment", 0.8, [(0.8, hy), (6.6, hy)])
    W.place("entrance", "other", (1.05, hy, 0.0), "hallway", 0.5)
    W.place("living room", "room", (5.7, 2.85, -math.pi / 2), "apartment", 0.6)
    W.place("kitchen", "room", (2.2, 2.2, math.pi), "apartment", 0.6)
    W.place("bedroom", "room", (2.95, 6.5, math.pi / 2), "apartment", 0.6)
    W.place("bathroom", "room", (5.7, 6.75, math.pi / 2), "apartment", 0.6)
    wy_n, wy_s = hall[3] + t / 2, hall[1] - t / 2
    # The living-room door in the hallway's side wall: the chair turns through it.
    W.door("door living room", ["hallway", "living room"], "h", wy_s, 5.2, 6.2, t)
    W.door("door bedroom", ["hallway", "bedroom"], "h", wy_n, 3.3, 4.1, t, critical=True)
    W.door("door bathroom", ["hallway", "bathroom"], "h", wy_n, 5.3, 6.1, t, critical=True)
    W.opening("v", kitchen[2] + t / 2, 1.0, 2.6, t)     # kitchen <-> living room, 1.6 m, no door
    W.link("living room", "kitchen")
    # Furniture as a laser sees it: an outline, unknown inside.
    W.furniture((11.9, 4.6, 12.9, 6.8))                 # sofa against the east wall
    W.furniture((10.45, 5.1, 11.1, 6.3))                # coffee table
    W.furniture((8.6, 8.4, 10.4, 8.9))                  # TV unit
    W.furniture((7.8, 6.2, 8.6, 7.0))                   # armchair
    W.furniture((9.2, 0.1, 11.2, 0.5))                  # bookshelf
    # Dining table on the way from the door to the kitchen opening: the route
    # passes north-west of it (>= 1.2 m between it and the wall by the opening).
    W.furniture((4.9, 0.9, 6.5, 1.8))
    for x0 in (5.05, 5.85):                             # its chairs (south and east sides)
        W.furniture((x0, 0.35, x0 + 0.45, 0.8))
    W.furniture((6.6, 1.1, 7.05, 1.55))
    W.furniture((4.1, 0.1, 4.5, 0.5))                   # a plant pot in the corner
    W.furniture((0.1, 0.1, 3.0, 0.8))                   # kitchen counter (L)
    W.furniture((0.1, 0.8, 0.8, 2.9))
    W.furniture((0.1, 2.95, 0.85, 3.85))                # fridge
    W.shadow((0.85, 3.55, 1.15, 3.75))
    W.furniture((0.1, 6.8, 1.9, 8.9))                   # bed, head against the north wall
    W.furniture((1.95, 8.35, 2.4, 8.9))                 # night table
    W.furniture((3.8, 7.0, 4.5, 8.9))                   # wardrobe
    W.shadow((3.55, 8.6, 3.8, 8.8))
    W.furniture((4.5, 8.05, 6.3, 8.9))                  # bath tub
    W.furniture((6.45, 7.2, 7.1, 7.85))                 # toilet
    W.furniture((6.55, 6.15, 7.1, 6.75))                # washbasin
    W.shadow((12.55, 6.8, 12.8, 7.1))
    W.shadow((11.2, 0.2, 11.45, 0.35))
    W.open_rooms += [(living_e, 4), (living_s, 2), (kitchen, 1), (bedroom, 1)]
    W.widths = [("hallway", "x", 1.5, 6.5, (hall[1] - 0.2, hall[3] + 0.2)),
                ("door bedroom", "y", 5.25, 5.75, (3.0, 4.4)),
                ("door bathroom", "y", 5.25, 5.75, (5.0, 6.4)),
                ("door living room", "y", 3.65, 4.05, (4.9, 6.5)),
                ("kitchen opening", "x", 3.75, 4.05, (0.6, 3.0)),
                ("between the table and the hallway wall", "x", 4.9, 6.5, (1.0, 3.9))]
    W.scenario = dict(start="entrance", goal="kitchen", seed=5,
                      description="SLAM-like apartment: from the entrance along the 1.5 m hallway, a turn "
                                  "through the 1.0 m living-room door in its side wall, then past the dining "
                                  "table and through the 1.6 m kitchen opening; no critical door on the way")
    return W


def build_depot():
    W = World("depot", 0.03, (30.0, 50.0), (-0.48, -0.48), 7741,
              "warehouse: racks with 1.5/1.8/2.0 m aisles, 3 m main aisle, cross aisle, loading area, office")
    rng = W.rng
    W.area("depot")
    xe, ye = 28.9, 48.9                      # free space east and north edges
    load = (0.15, 0.15, 20.5, 7.0)
    office = (20.7, 0.15, xe, 7.0)
    hall = (0.15, 7.2, xe, ye)
    main = (7.2, 10.2)                       # main aisle, 3 m
    south_block = (main[1], 23.7)            # bays 1..5 (2.7 m)
    cross = (23.7, 26.1)                     # cross aisle, 2.4 m
    north_block = (cross[1], ye + 0.1)       # racks to the north wall: dead-end aisles
    W.room(load)
    W.room(office)
    W.room(hall)
    W.corridors += [(0.15, main[0], xe, main[1]), (0.15, cross[0], xe, cross[1])]
    # (the aisles join W.corridors below: no speckle in their middle either)
    # Dock doors: recesses in the south wall.
    for k in range(4):
        W.room((1.5 + 4.5 * k, -0.12, 4.5 + 4.5 * k, 0.3), ragged=False)
    # Openings loading area <-> main aisle (no doors), the office door.
    W.opening("h", 7.1, 2.0, 6.0, 0.2)
    W.opening("h", 7.1, 12.0, 16.0, 0.2)
    W.door("office door", ["loading area", "office"], "v", 20.6, 3.0, 4.0, 0.2)
    # Racks: a wall rack, six back-to-back pairs (1.1 + 0.1 flue + 1.1 m), a wall rack.
    aisle_w = [1.5, 1.8, 1.8, 2.0, 1.5, 2.0, 1.8]
    racks = []
    x = 0.15
    racks.append((x - 0.15, x + 1.0))
    x += 1.0
    aisles = []
    for k, aw in enumerate(aisle_w):
        aisles.append((x, x + aw))
        x += aw
        if k + 1 < len(aisle_w):
            racks.append((x, x + 2.3))
            x += 2.3
    racks.append((x, xe + 0.15))             # the east wall rack, 1.2 m deep + the gap behind it
    for ax0, ax1 in aisles:
        W.corridors += [(ax0, south_block[0], ax1, south_block[1]), (ax0, north_block[0], ax1, ye)]
    bay = 2.7
    for (y0, y1) in (south_block, north_block):
        for (rx0, rx1) in racks:
            W.furniture((rx0, y0, rx1, y1))
            # Uprights and pallets overhanging the beam: bumps into the aisles.
            yy = y0
            while yy < y1 - 0.3:
                for xf in (rx0, rx1):
                    if 0.3 < xf < xe - 0.3:
                        W.furniture((xf - 0.06, yy, xf + 0.06, yy + 0.09))
                yy += bay
            for _ in range(int((y1 - y0) / 3)):
                yy = rng.uniform(y0 + 0.3, y1 - 1.5)
                ln = rng.uniform(0.4, 1.2)
                xf = rng.choice((rx0, rx1))
                if 0.3 < xf < xe - 0.3:
                    W.furniture((xf - 0.05, yy, xf + 0.05, yy + ln))
            # Empty bottom pallet positions: the laser saw into the rack there.
            yy = y0
            while yy < y1 - bay + 0.01:
                for slot in (0, 1):
                    for xf, sgn in ((rx0, 1), (rx1, -1)):
                        if not (0.3 < xf < xe - 0.3) or rng.random() > 0.15:
                            continue
                        depth = rng.uniform(0.35, 0.95 if rx1 - rx0 > 2.0 else 0.8)
                        ya, yb = yy + 0.12 + slot * 1.25, yy + 0.12 + slot * 1.25 + 1.15
                        xa, xb = (xf - 0.06, xf + depth) if sgn > 0 else (xf - depth, xf + 0.06)
                        W.cv.ragged(W.cv.furn, xa, ya, xb, yb, value=0, out=1, inn=1)
                yy += bay
    # Loading area: pallets staged in front of docks 1, 2 and 4, a forklift.
    for k in (0, 1, 3):
        for j in range(2):
            px = 1.7 + 4.5 * k + j * 1.4
            W.furniture((px, 1.0, px + 1.2, 2.0))
    W.furniture((0.05, 3.0, 1.05, 6.2))                  # pallets along the west wall
    W.furniture((17.6, 3.6, 18.8, 5.9))                  # parked forklift
    W.shadow((0.15, 6.2, 0.35, 6.45))
    # Office: desks on the east wall, a meeting table, a cupboard.
    W.furniture((28.1, 1.0, xe + 0.1, 5.8))
    W.furniture((27.3, 2.2, 27.75, 2.65))
    W.furniture((23.6, 1.8, 25.6, 3.0))
    W.furniture((20.6, 0.05, 22.4, 0.6))
    W.open_rooms += [(load, 4), (office, 3)]
    W.place("loading area", "room", (14.6, 4.3, math.pi / 2), "depot", 1.0)
    W.place("office", "room", (22.6, 5.1, 0.0), "depot", 0.6)
    W.place("main aisle", "corridor", (14.5, sum(main) / 2, 0.0), "depot", 1.0,
            [(0.7, sum(main) / 2), (xe - 0.5, sum(main) / 2)])
    W.place("cross aisle", "corridor", (14.5, sum(cross) / 2, 0.0), "depot", 1.0,
            [(0.7, sum(cross) / 2), (xe - 0.5, sum(cross) / 2)])
    W.link("main aisle", "loading area")
    for k, (ax0, ax1) in enumerate(aisles):
        xc = (ax0 + ax1) / 2
        n = k + 1
        W.place("aisle %d" % n, "corridor", (xc, (south_block[0] + south_block[1]) / 2, math.pi / 2), "depot", 0.8,
                [(xc, main[0] + 0.6), (xc, cross[1] - 0.6)])
        W.link("main aisle", "aisle %d" % n)
        W.place("aisle %d" % (n + 10), "corridor", (xc, (north_block[0] + ye) / 2, math.pi / 2), "depot", 0.8,
                [(xc, cross[0] + 0.6), (xc, ye - 0.6)])
    W.link("aisle 4", "cross aisle")
    for k in range(len(aisles)):
        W.link("cross aisle", "aisle %d" % (k + 11))
    ax3 = sum(aisles[2]) / 2
    W.place("aisle 3, bay 5", "other", (ax3, south_block[0] + 4.5 * bay, math.pi / 2), "aisle 3", 0.4)
    W.place("aisle 6, bay 2", "other", (sum(aisles[5]) / 2, south_block[0] + 1.5 * bay, math.pi / 2), "aisle 6", 0.4)
    W.place("aisle 14, bay 7", "other", (sum(aisles[3]) / 2, north_block[0] + 6.5 * bay, math.pi / 2), "aisle 14",
            0.4)
    W.widths = [("aisle %d" % (k + 1), "y", south_block[0] + 0.5, south_block[1] - 0.5,
                 (aisles[k][0] - 0.3, aisles[k][1] + 0.3)) for k in range(len(aisles))]
    W.widths.append(("main aisle", "x", 1.0, 20.0, (main[0] - 0.3, main[1] + 0.3)))
    W.scenario = dict(start="loading area", goal="aisle 3, bay 5", seed=23,
                      description="SLAM-like warehouse: from the loading area north through an opening into "
                                  "the 3 m main aisle, west along it, then a turn north into aisle 3 (1.8 m "
                                  "between ragged racks) to bay 5, the last bay before the cross aisle")
    return W


def split(lo, hi, rng, wmin, wmax, wall):
    """Cuts [lo, hi] into rooms of wmin..wmax with walls between them."""
    out = []
    x = lo
    while hi - x > wmax + wall + wmin:
        wdt = rng.uniform(wmin, wmax)
        out.append((x, x + wdt))
        x += wdt + wall
    rest = hi - x
    if rest > wmax:
        out.append((x, x + (rest - wall) / 2))
        out.append((x + (rest - wall) / 2 + wall, hi))
    else:
        out.append((x, hi))
    return out


def build_floor():
    W = World("floor", 0.05, (82.0, 62.0), (-0.5, -0.5), 9001,
              "hospital floor: ring of corridors, central corridor, lift lobby, courtyards, ~100 rooms")
    rng = W.rng
    for a, p in (("hospital floor", None), ("west wing", "hospital floor"), ("east wing", "hospital floor"),
                 ("north wing", "hospital floor"), ("south wing", "hospital floor"), ("core", "hospital floor")):
        W.area(a, p)
    t = 0.2
    X0, X1, Y0, Y1 = 0.2, 80.8, 0.2, 60.8
    S = (6.2, 6.2, 74.8, 8.6)                # corridors: (x0, y0, x1, y1)
    N = (6.2, 52.4, 74.8, 54.8)
    Wc = (6.2, 6.2, 8.5, 54.8)
    E = (72.5, 6.2, 74.8, 54.8)
    C = (8.2, 29.35, 72.8, 31.65)
    for r in (S, N, Wc, E, C):
        W.corridor(r)
    cyc = (C[1] + C[3]) / 2
    wxc, exc = (Wc[0] + Wc[2]) / 2, (E[0] + E[2]) / 2
    syc, nyc = (S[1] + S[3]) / 2, (N[1] + N[3]) / 2
    W.place("central corridor", "corridor", (40.5, cyc, 0.0), "core", 1.0, [(wxc, cyc), (exc, cyc)])
    W.place("west corridor", "corridor", (wxc, 40.0, math.pi / 2), "west wing", 1.0,
            [(wxc, syc), (wxc, nyc)])
    W.place("east corridor", "corridor", (exc, 20.0, math.pi / 2), "east wing", 1.0,
            [(exc, syc), (exc, nyc)])
    W.place("south corridor", "corridor", (40.5, syc, 0.0), "south wing", 1.0, [(wxc, syc), (exc, syc)])
    W.place("north corridor", "corridor", (40.5, nyc, 0.0), "north wing", 1.0, [(wxc, nyc), (exc, nyc)])
    W.link("central corridor", "west corridor")
    W.link("central corridor", "east corridor")
    W.link("west corridor", "south corridor")
    W.link("west corridor", "north corridor")

    # Which rooms are places (by door centre nearest these targets), in door-list order:
    # the mission's two doors first (the Sentry slows at the first 16 doors only).
    rooms = []   # (band, rect, side, door_u, style)

    def band(name, lo, hi, fixed_lo, fixed_hi, side, horizontal, style_mix, wmin=3.6, wmax=4.4, skip=()):
        for a, b in split(lo, hi, rng, wmin, wmax, t):
            if any(a < s1 and b > s0 for s0, s1 in skip):
                continue
            rect = (a, fixed_lo, b, fixed_hi) if horizontal else (fixed_lo, a, fixed_hi, b)
            U = b - a
            dw = rng.choice((1.0, 1.1, 1.2))
            u = (0.45, 0.45 + dw) if rng.random() < 0.5 else (U - 0.45 - dw, U - 0.45)
            rooms.append(dict(band=name, rect=rect, side=side, u=u, style=rng.choice(style_mix)))

    pat = ("patient", "patient", "patient", "office", "store")
    # Outer rows between the ring's ends; the four corners (stairs, shafts)
    # were never mapped and stay unknown.
    band("south-outer", S[0], S[2], Y0, S[1] - t, "N", True, pat)
    band("north-outer", N[0], N[2], N[3] + t, Y1, "S", True, pat)
    band("west-outer", S[1], N[3], X0, Wc[0] - t, "E", False, pat)
    band("east-outer", S[1], N[3], E[2] + t, X1, "W", False, pat)
    inner_depth = 5.8
    band("south-inner", Wc[2] + t, E[0] - t, S[3] + t, S[3] + t + inner_depth, "S", True, pat)
    band("north-inner", Wc[2] + t, E[0] - t, N[1] - t - inner_depth, N[1] - t, "N", True, pat)
    iy0, iy1 = S[3] + t + inner_depth + t, N[1] - t - inner_depth - t
    st_w = (22.0, 25.6)                      # nurses' stations (in the west/east inner bands)
    band("west-inner", iy0, C[1] - t, Wc[2] + t, Wc[2] + t + inner_depth, "W", False, pat, skip=[st_w])
    band("west-inner", C[3] + t, iy1, Wc[2] + t, Wc[2] + t + inner_depth, "W", False, pat)
    band("east-inner", iy0, C[1] - t, E[0] - t - inner_depth, E[0] - t, "E", False, pat, skip=[st_w])
    band("east-inner", C[3] + t, iy1, E[0] - t - inner_depth, E[0] - t, "E", False, pat)
    # The core: lift lobby north of the central corridor, lifts, stairs, plant
    # room; service rooms south of it.
    core = (33.6, 47.4)
    lobby = (37.0, C[3] - 0.2, 44.0, 36.0)
    W.room(lobby)
    W.place("lift lobby", "room", (40.5, 34.0, math.pi / 2), "core", 0.8)
    W.link("central corridor", "lift lobby")
    lifts = [(37.4, 39.9), (41.1, 43.6)]
    core_rooms = []
    core_rooms.append(dict(band="core", rect=(core[0], C[3] + t, lobby[0] - t, 38.6), side="E",
                           u=(1.6, 2.7), style="empty", state="closed"))
    core_rooms.append(dict(band="core", rect=(lobby[2] + t, C[3] + t, core[1], 38.6), side="W",
                           u=(1.6, 2.6), style="store", state="peeked"))
    for a, b in split(core[0], core[1], rng, 4.0, 5.0, t):
        core_rooms.append(dict(band="core", rect=(a, 24.4, b, C[1] - t), side="N",
                               u=(0.45, 1.45), style=rng.choice(("store", "office")), state=None))
    # Nurses' stations: alcoves open to the west/east corridors, with a counter.
    wst = (Wc[2] + t, st_w[0], Wc[2] + t + 3.9, st_w[1])
    est = (E[0] - t - 3.9, st_w[0], E[0] - t, st_w[1])
    W.room(wst)
    W.room(est)
    W.opening("v", Wc[2] + t / 2, st_w[0] + 0.4, st_w[1] - 0.4, t)
    W.opening("v", E[0] - t / 2, st_w[0] + 0.4, st_w[1] - 0.4, t)
    W.furniture((wst[0] + 2.1, wst[1] - 0.1, wst[0] + 2.7, wst[3] - 1.0))
    W.furniture((est[2] - 2.7, est[1] - 0.1, est[2] - 2.1, est[3] - 1.0))
    W.furniture((wst[2] - 0.6, wst[1] + 0.4, wst[2] + 0.1, wst[3] - 0.6))
    W.furniture((est[0] - 0.1, est[1] + 0.4, est[0] + 0.6, est[3] - 0.6))
    W.place("west nurses' station", "room", (wst[0] + 1.05, (wst[1] + wst[3]) / 2, 0.0), "west wing", 0.6)
    W.place("east nurses' station", "room", (est[2] - 1.05, (est[1] + est[3]) / 2, math.pi), "east wing", 0.6)
    W.link("west corridor", "west nurses' station")
    W.link("east corridor", "east nurses' station")

    def door_centre(r):
        x0, y0, x1, y1 = r["rect"]
        base = x0 if r["side"] in "NS" else y0
        return base + (r["u"][0] + r["u"][1]) / 2

    def pick(band_name, target):
        cands = [r for r in rooms if r["band"] == band_name and "name" not in r
                 and r["style"] in ("patient", "office")]
        return min(cands, key=lambda r: abs(door_centre(r) - target))

    wing_of = {"west": ("west wing", "west corridor"), "east": ("east wing", "east corridor"),
               "north": ("north wing", "north corridor"), "south": ("south wing", "south corridor")}
    chosen = []
    # (band, target along the band, name, wing)
    wants = [("west-outer", cyc, "room W2", "west"), ("east-outer", cyc, "room E2", "east")]
    wants += [("west-outer", 14.0, "room W1", "west"), ("west-outer", 44.0, "room W3", "west"),
              ("west-outer", 50.0, "room W4", "west"), ("west-inner", 18.0, "room W5", "west"),
              ("west-inner", 36.0, "room W6", "west")]
    wants += [("east-outer", 14.0, "room E1", "east"), ("east-outer", 44.0, "room E3", "east"),
              ("east-outer", 50.0, "room E4", "east"), ("east-inner", 18.0, "room E5", "east"),
              ("east-inner", 36.0, "room E6", "east")]
    wants += [("north-outer", x, "room N%d" % (k + 1), "north") for k, x in enumerate((16.0, 30.0, 52.0, 64.0))]
    wants += [("north-inner", x, "room N%d" % (k + 5), "north") for k, x in enumerate((24.0, 58.0))]
    wants += [("south-outer", x, "room S%d" % (k + 1), "south") for k, x in enumerate((16.0, 30.0, 52.0, 64.0))]
    wants += [("south-inner", x, "room S%d" % (k + 5), "south") for k, x in enumerate((24.0, 58.0))]
    for band_name, target, name, wing in wants:
        r = pick(band_name, target)
        r["name"], r["wing"] = name, wing
        if r["style"] not in ("patient", "office"):
            r["style"] = "patient"
        chosen.append(r)
    for r in chosen:
        area, corr = wing_of[r["wing"]]
        W.side_room(r["rect"], r["side"], t, r["u"], r["style"], name=r["name"], corridor=corr, parent=area,
                    door_name="door " + r["name"])
    # Fire doors close the ring at the east corners (the links make a tree).
    W.frame_door("fire door south-east", ["south corridor", "east corridor"], "v", E[0] - 1.0, S[1], S[3])
    W.frame_door("fire door north-east", ["north corridor", "east corridor"], "v", E[0] - 1.0, N[1], N[3])
    for k, (lx0, lx1) in enumerate(lifts):
        W.room((lx0, 36.2, lx1, 38.6))
        W.door("lift %d door" % (k + 1), ["lift lobby", "lift %d" % (k + 1)], "h", 36.1, lx0 + 0.65, lx1 - 0.65, t,
               state="closed", opener=True)
        W.place("lift %d" % (k + 1), "elevator", ((lx0 + lx1) / 2, 37.4, math.pi / 2), "core", 0.4)
    # The rest of the rooms: visited, looked into from the corridor, or shut.
    for r in rooms + core_rooms:
        if "name" in r:
            continue
        state = r.get("state") or rng.choices(("visited", "peeked", "closed"), (0.45, 0.35, 0.2))[0]
        x0, y0, x1, y1 = r["rect"]
        base = x0 if r["side"] in "NS" else y0
        a = base + r["u"][0]
        fd = E[0] - 1.0
        if r["side"] in "NS" and abs(a - fd) < 2.0:
            state = "closed"
        W.side_room(r["rect"], r["side"], t, r["u"], r["style"] if state == "visited" else "empty", state=state)
    W.widths = [("west corridor", "y", 12.0, 28.0, (Wc[0] - 0.3, Wc[2] + 0.3)),
                ("central corridor", "x", 15.0, 33.0, (C[1] - 0.3, C[3] + 0.3)),
                ("south corridor", "x", 12.0, 70.0, (S[1] - 0.3, S[3] + 0.3))]
    W.scenario = dict(start="room W2", goal="room E2", seed=31,
                      description="SLAM-like hospital floor: from room W2 in the west wing through its door, "
                                  "up the west corridor, along the 2.3 m central corridor past the lift lobby, "
                                  "down the east corridor and through room E2's door in the east wing")
    return W


BUILDERS = {"ward": build_ward, "home": build_home, "depot": build_depot, "floor": build_floor}


# --------------------------------------------------------------------------
# Files: writing, and reading back what we wrote (a YAML subset).
# --------------------------------------------------------------------------

def q(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_world(W, final, out):
    folder = os.path.join(out, W.name)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, W.name + ".pgm"), "wb") as f:
        f.write(b"P5\n# MARCA SLAM-like test world '%s' (sim/tools/gen_slam_worlds.py), %.2f m/cell\n"
                % (W.name.encode(), W.res))
        f.write(b"%d %d\n255\n" % (W.w, W.h))
        for r in range(W.h - 1, -1, -1):
            f.write(bytes(final[r]))
    with open(os.path.join(folder, W.name + ".yaml"), "w") as f:
        f.write("# MARCA SLAM-like test world '%s': %s\n" % (W.name, W.title))
        f.write("# Generated by sim/tools/gen_slam_worlds.py (seed %d); do not edit by hand.\n" % W.seed)
        f.write("image: %s.pgm\nresolution: %.2f\norigin: [%.2f, %.2f, 0.0]\n" % (W.name, W.res, W.origin[0],
                                                                                   W.origin[1]))
        f.write("negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")
    with open(os.path.join(folder, "places.yaml"), "w") as f:
        f.write("# Places of the SLAM-like world '%s': generated by sim/tools/gen_slam_worlds.py\n" % W.name)
        f.write("# (the same tables draw %s.pgm: door segments span their openings jamb to jamb).\n" % W.name)
        f.write("areas:\n")
        for name, parent in W.areas:
            f.write("  - name: %s\n" % q(name))
            if parent:
                f.write("    parent: %s\n" % q(parent))
        f.write("places:\n")
        for p in W.places:
            x, y, th = p["pose"]
            f.write("  - name: %s\n    kind: %s\n    pose: [%.2f, %.2f, %.4f]\n    parent: %s\n    radius: %.2f\n"
                    % (q(p["name"]), p["kind"], x, y, th, q(p["parent"]), p["radius"]))
            if p["path"]:
                f.write("    path: [%s]\n" % ", ".join("[%.2f, %.2f]" % pt for pt in p["path"]))
        f.write("doors:\n")
        for d in W.doors:
            (x0, y0), (x1, y1) = d["segment"]
            f.write("  - name: %s\n    between: [%s, %s]\n" % (q(d["name"]), q(d["between"][0]), q(d["between"][1])))
            f.write("    segment: [[%.3f, %.3f], [%.3f, %.3f]]\n" % (x0, y0, x1, y1))
            f.write("    state: %s\n    critical: %s\n    opener: %s\n"
                    % (d["state"], "true" if d["critical"] else "false", "true" if d["opener"] else "false"))
        f.write("links:\n")
        for a, b in W.links:
            f.write("  - between: [%s, %s]\n" % (q(a), q(b)))


def write_scenario(W, route_len, out, scen_dir):
    s = W.scenario
    start = next(p for p in W.places if p["name"] == s["start"])
    x, y, th = start["pose"]
    duration = int(math.ceil((route_len / ROUTE_SPEED_MPS + 60.0) / 10.0) * 10)
    map_rel = os.path.relpath(os.path.join(out, W.name, W.name + ".yaml"), scen_dir)
    places_rel = os.path.relpath(os.path.join(out, W.name, "places.yaml"), scen_dir)
    os.makedirs(scen_dir, exist_ok=True)
    with open(os.path.join(scen_dir, "realworld_%s.yaml" % W.name), "w") as f:
        f.write("# SLAM-like world '%s' (sim/worlds/README.md): generated by sim/tools/gen_slam_worlds.py.\n"
                % W.name)
        f.write("# Start at '%s', goal '%s'; the route on the grid (0.40 m clearance) is %.1f m,\n"
                % (s["start"], s["goal"], route_len))
        f.write("# so duration_s = %.1f / %.1f m/s + 60 s, rounded up to 10 s.\n" % (route_len, ROUTE_SPEED_MPS))
        f.write("name: realworld_%s\n" % W.name)
        f.write("description: %s\n" % q(s["description"]))
        f.write("map: %s\nplaces: %s\n" % (map_rel, places_rel))
        f.write("start: [%.2f, %.2f, %.4f]\n" % (x, y, th))
        f.write("goal: %s\n" % q(s["goal"]))
        f.write("seed: %d\nduration_s: %d\nbattery_soc_pct: 85\n" % (s["seed"], duration))
        f.write("commands:\n  - at_s: 1.0\n    say: %s\n" % q("go to " + s["goal"]))


def scalar(v):
    if v == "":
        return None
    try:
        return json.loads(v)
    except ValueError:
        return v


def parse_simple_yaml(path):
    """The YAML subset these files use: top-level keys, lists of flat maps,
    JSON-compatible flow values."""
    root, cur_list, item = {}, None, None
    with open(path) as f:
        for raw in f:
            line = raw.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            indent = len(line) - len(line.lstrip())
            s = line.strip()
            if indent == 0:
                k, _, v = s.partition(":")
                v = v.strip()
                if v == "":
                    root[k] = []
                    cur_list = root[k]
                else:
                    root[k] = scalar(v)
                continue
            if s.startswith("- "):
                item = {}
                cur_list.append(item)
                s = s[2:]
            k, _, v = s.partition(":")
            item[k.strip()] = scalar(v.strip())
    return root


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    pos += 1
    assert tokens[0] == b"P5", "%s: not a binary PGM" % path
    w, h, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert maxval == 255, "%s: maxval %d" % (path, maxval)
    raster = data[pos:]
    assert len(raster) == w * h, "%s: %d bytes of raster for %dx%d" % (path, len(raster), w, h)
    rows = [raster[(h - 1 - r) * w:(h - r) * w] for r in range(h)]   # row 0 = bottom
    return w, h, rows


# --------------------------------------------------------------------------
# Checks.
# --------------------------------------------------------------------------

class Grid:
    def __init__(self, w, h, res, origin, rows):
        self.w, self.h, self.res = w, h, res
        self.ox, self.oy = origin
        self.rows = rows

    def cell(self, x, y):
        return int(math.floor((x - self.ox) / self.res)), int(math.floor((y - self.oy) / self.res))

    def value(self, x, y):
        c, r = self.cell(x, y)
        if 0 <= c < self.w and 0 <= r < self.h:
            return self.rows[r][c]
        return None

    def clearance(self, x, y, limit):
        """Distance from (x, y) to the nearest non-free cell centre's square, up to limit."""
        c, r = self.cell(x, y)
        k = int(math.ceil(limit / self.res)) + 1
        best = limit
        for rr in range(r - k, r + k + 1):
            for cc in range(c - k, c + k + 1):
                if 0 <= rr < self.h and 0 <= cc < self.w and self.rows[rr][cc] == FREE:
                    continue
                # distance to the cell's square
                cx0, cy0 = self.ox + cc * self.res, self.oy + rr * self.res
                dx = max(cx0 - x, 0.0, x - (cx0 + self.res))
                dy = max(cy0 - y, 0.0, y - (cy0 + self.res))
                best = min(best, math.hypot(dx, dy))
        return best


def free_width(g, axis, lo, hi, span):
    """Narrowest free run across a passage: for every column (axis 'x': the
    passage runs along x between lo and hi, measured in y over span) or row."""
    res = g.res
    best = None
    if axis == "x":
        c0, c1 = g.cell(lo, 0)[0], g.cell(hi, 0)[0]
        r0, r1 = g.cell(0, span[0])[1], g.cell(0, span[1])[1]
        for c in range(c0, c1 + 1):
            runs, n = [], 0
            for r in range(r0, r1 + 1):
                if g.rows[r][c] == FREE:
                    n += 1
                else:
                    if n:
                        runs.append(n)
                    n = 0
            if n:
                runs.append(n)
            m = max(runs) if runs else 0
            best = m if best is None else min(best, m)
    else:
        r0, r1 = g.cell(0, lo)[1], g.cell(0, hi)[1]
        c0, c1 = g.cell(span[0], 0)[0], g.cell(span[1], 0)[0]
        for r in range(r0, r1 + 1):
            row = g.rows[r][c0:c1 + 1]
            runs = [len(m.group(0)) for m in re.finditer(bytes([FREE]) + b"+", row)]
            m = max(runs) if runs else 0
            best = m if best is None else min(best, m)
    return (best or 0) * res


def components(free_rows, w):
    """8-connected components of free cells by runs; returns a lookup."""
    parent = []

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    runs = []
    prev = []
    for row in free_rows:
        cur = []
        for m in re.finditer(b"\x01+", row):
            idx = len(parent)
            parent.append(idx)
            cur.append((m.start(), m.end(), idx))
        j = 0
        for s, e, idx in cur:
            while j < len(prev) and prev[j][1] < s:   # prev run ends (exclusive) before s - 1 + 1
                j += 1
            k = j
            while k < len(prev) and prev[k][0] <= e:
                a, b = find(prev[k][2]), find(idx)
                if a != b:
                    parent[a] = b
                k += 1
        runs.append(cur)
        prev = cur

    def comp(c, r):
        starts = [s for s, _, _ in runs[r]]
        k = bisect.bisect_right(starts, c) - 1
        if k >= 0 and runs[r][k][0] <= c < runs[r][k][1]:
            return find(runs[r][k][2])
        return None
    return comp


def route(g, start, goal, clearance_m):
    """A* over a ~0.1 m lattice of cells with `clearance_m` to every non-free
    cell, then string-pulled; returns (length_m, points) or (None, [])."""
    w, h, res = g.w, g.h, g.res
    full = int.from_bytes(b"\x01" * w, "big")
    blocked = [int.from_bytes(row.translate(bytes([0 if v == FREE else 1 for v in range(256)])), "big")
               for row in g.rows]
    k = int(math.ceil(clearance_m / res))
    infl = dilate_disc(blocked, full, k)
    ok = [(full ^ b).to_bytes(w, "big") for b in infl]
    f = max(1, int(round(0.1 / res)))
    nw, nh = w // f, h // f

    def node_ok(i, j):
        return ok[j * f + f // 2][i * f + f // 2] == 1

    def nearest(x, y):
        c, r = g.cell(x, y)
        i0, j0 = c // f, r // f
        for rad in range(0, 8):
            for j in range(j0 - rad, j0 + rad + 1):
                for i in range(i0 - rad, i0 + rad + 1):
                    if 0 <= i < nw and 0 <= j < nh and node_ok(i, j):
                        return i, j
        return None
    s, t = nearest(*start), nearest(*goal)
    if s is None or t is None:
        return None, []
    step = f * res
    INF = float("inf")
    gsc = [INF] * (nw * nh)
    came = [-1] * (nw * nh)
    closed = bytearray(nw * nh)
    si, ti = s[1] * nw + s[0], t[1] * nw + t[0]
    gsc[si] = 0.0
    heap = [(0.0, si)]
    nb = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
          (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
    tx, ty = t
    while heap:
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = 1
        if u == ti:
            break
        ui, uj = u % nw, u // nw
        for di, dj, cst in nb:
            vi, vj = ui + di, uj + dj
            if not (0 <= vi < nw and 0 <= vj < nh):
                continue
            v = vj * nw + vi
            if closed[v] or not node_ok(vi, vj):
                continue
            ng = gsc[u] + cst * step
            if ng < gsc[v]:
                gsc[v] = ng
                came[v] = u
                hh = math.hypot(vi - tx, vj - ty) * step
                heapq.heappush(heap, (ng + hh, v))
    if not closed[ti]:
        return None, []
    path = []
    u = ti
    while u != -1:
        i, j = u % nw, u // nw
        path.append(g.ox + (i * f + f // 2 + 0.5) * res)
        path.append(g.oy + (j * f + f // 2 + 0.5) * res)
        u = came[u]
    pts = [start] + [(path[2 * n], path[2 * n + 1]) for n in range(len(path) // 2 - 1, -1, -1)] + [goal]

    def visible(a, b):
        d = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(1, int(d / (res * 0.5)))
        for m in range(n + 1):
            x = a[0] + (b[0] - a[0]) * m / n
            y = a[1] + (b[1] - a[1]) * m / n
            c, r = g.cell(x, y)
            if not (0 <= c < w and 0 <= r < h) or ok[r][c] != 1:
                return False
        return True
    # String pulling: from each kept point on to the last one still in sight.
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = i + 1
        while j + 1 < len(pts) and visible(pts[i], pts[j + 1]):
            j += 1
        out.append(pts[j])
        i = j
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(out, out[1:]))
    return length, out


def check_world(name, out, scen_dir=None, png_dir=None, expect=None):
    """Re-reads a world's files and asserts the properties in the module
    docstring. Returns (report dict, list of errors)."""
    errors = []
    folder = os.path.join(out, name)
    m = parse_simple_yaml(os.path.join(folder, name + ".yaml"))
    res = float(m["resolution"])
    origin = (float(m["origin"][0]), float(m["origin"][1]))
    if m.get("mode") != "trinary" or int(m.get("negate", 0)) != 0:
        errors.append("map mode must be trinary, negate 0")
    w, h, rows = read_pgm(os.path.join(folder, m["image"]))
    g = Grid(w, h, res, origin, rows)
    rep = {"name": name, "w": w, "h": h, "res": res, "cells": w * h, "size_m": (w * res, h * res)}
    if expect is not None:
        ew, eh = int(round(expect[0] / res)), int(round(expect[1] / res))
        if (w, h) != (ew, eh):
            errors.append("PGM is %dx%d, expected %dx%d for %.2f x %.2f m at %.2f m" % (w, h, ew, eh, expect[0],
                                                                                          expect[1], res))
    hist = [0] * 256
    for row in rows:
        for v in (OCCUPIED, FREE, UNKNOWN):
            hist[v] += row.count(v)
    if sum(hist) != w * h:
        errors.append("PGM holds values other than 0, 205, 254")
    rep["free"], rep["occupied"], rep["unknown"] = hist[FREE], hist[OCCUPIED], hist[UNKNOWN]

    P = parse_simple_yaml(os.path.join(folder, "places.yaml"))
    areas, places, doors, links = P.get("areas") or [], P["places"], P.get("doors") or [], P.get("links") or []
    rep["areas"], rep["places"], rep["doors"], rep["links"] = len(areas), len(places), len(doors), len(links)
    names = [a["name"] for a in areas] + [p["name"] for p in places] + [d["name"] for d in doors]
    if len(set(names)) != len(names):
        errors.append("duplicate names")
    if len(places) + len(areas) > MAX_PLACES:
        errors.append("%d places + %d areas > %d" % (len(places), len(areas), MAX_PLACES))
    if len(doors) > MAX_DOORS:
        errors.append("%d doors > %d" % (len(doors), MAX_DOORS))
    for n in names:
        if len(n.encode()) > NAME_BYTES:
            errors.append("name '%s' longer than %d bytes" % (n, NAME_BYTES))
    pl = {p["name"]: p for p in places}
    area_names = {a["name"] for a in areas}
    min_clear = 9.0
    for p in places:
        x, y, _ = p["pose"]
        if g.value(x, y) != FREE:
            errors.append("place '%s' at (%.2f, %.2f) is not on a free cell" % (p["name"], x, y))
            continue
        cl = g.clearance(x, y, 1.0)
        min_clear = min(min_clear, cl)
        if cl < PLACE_CLEARANCE_M:
            errors.append("place '%s' at (%.2f, %.2f): clearance %.2f m < %.2f" % (p["name"], x, y, cl,
                                                                                  PLACE_CLEARANCE_M))
        if p.get("parent") and p["parent"] not in pl and p["parent"] not in area_names:
            errors.append("place '%s': unknown parent" % p["name"])
        for pt in p.get("path") or []:
            if g.value(*pt) != FREE:
                errors.append("place '%s': path point (%.2f, %.2f) not free" % (p["name"], pt[0], pt[1]))
    rep["min_place_clearance"] = min_clear
    rep["min_room_clearance"] = min([g.clearance(p["pose"][0], p["pose"][1], 1.0) for p in places
                                     if p["kind"] == "room"] or [0.0])
    widths = []
    for d in doors:
        (x0, y0), (x1, y1) = d["segment"]
        for x, y in ((x0, y0), (x1, y1)):
            if g.value(x, y) != OCCUPIED:
                errors.append("door '%s': end (%.3f, %.3f) is not on a wall cell (%s)" % (d["name"], x, y,
                                                                                          g.value(x, y)))
        if g.value((x0 + x1) / 2, (y0 + y1) / 2) != FREE:
            errors.append("door '%s': middle is not free" % d["name"])
        # the opening between the jamb cells is clear
        n = int(math.hypot(x1 - x0, y1 - y0) / (res / 2))
        clear = 0
        for k in range(n + 1):
            if g.value(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) == FREE:
                clear += 1
        widths.append(math.hypot(x1 - x0, y1 - y0) - res)
        if clear < (n + 1) - 7:   # only the jamb cells at both ends may be walls
            errors.append("door '%s': opening not clear" % d["name"])
        for b in d["between"]:
            if b not in pl:
                errors.append("door '%s' names unknown place '%s'" % (d["name"], b))
    rep["door_widths"] = (min(widths), max(widths)) if widths else None

    # Place graph as firmware/team/src/world_files.cpp builds it: parents,
    # links turned into containment, door edges.
    parent = {p["name"]: p.get("parent") for p in places}
    parent.update({a["name"]: a.get("parent") for a in areas})

    def traversable(n):
        return n is not None and n in pl

    def ancestors(n):
        seen = []
        while n is not None and n not in seen:
            seen.append(n)
            n = parent.get(n)
        return seen
    for lk in links:
        a, b = lk["between"]
        if not traversable(parent.get(b)) and b not in ancestors(a):
            parent[b] = a
        elif not traversable(parent.get(a)) and a not in ancestors(b):
            parent[a] = b
        else:
            errors.append("link %s - %s cannot become containment (world_files would refuse it)" % (a, b))
    adj = {p["name"]: set() for p in places}
    soft = {p["name"]: set() for p in places}   # without doors
    for p in places:
        par = parent[p["name"]]
        if traversable(par):
            adj[p["name"]].add(par)
            adj[par].add(p["name"])
            soft[p["name"]].add(par)
            soft[par].add(p["name"])
    for d in doors:
        a, b = d["between"]
        if a in adj and b in adj:
            adj[a].add(b)
            adj[b].add(a)

    def reach(graph, s):
        seen, todo = {s}, [s]
        while todo:
            u = todo.pop()
            for v in graph[u]:
                if v not in seen:
                    seen.add(v)
                    todo.append(v)
        return seen
    first = places[0]["name"]
    r_all = reach(adj, first)
    for p in places:
        if p["name"] not in r_all:
            errors.append("place '%s' is not reachable over the place graph" % p["name"])

    # Walls closed: shut every listed door, label the free space; two places
    # share a component only if the door-less graph joins them.
    free_rows = [bytearray(row.translate(bytes([1 if v == FREE else 0 for v in range(256)]))) for row in rows]
    for d in doors:
        (x0, y0), (x1, y1) = d["segment"]
        n = int(math.hypot(x1 - x0, y1 - y0) / (res / 3)) + 1
        for k in range(n + 1):
            c, r = g.cell(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n)
            for dc, dr in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                if 0 <= r + dr < h and 0 <= c + dc < w:
                    free_rows[r + dr][c + dc] = 0
    comp = components(free_rows, w)
    groups = {}
    for p in places:
        x, y, _ = p["pose"]
        c, r = g.cell(x, y)
        groups.setdefault(comp(c, r), []).append(p["name"])
    for cid, members in groups.items():
        s_reach = reach(soft, members[0])
        for mbr in members[1:]:
            if mbr not in s_reach:
                errors.append("walls leak: '%s' and '%s' connect with every door shut" % (members[0], mbr))
    for p in places:
        for q_ in soft[p["name"]]:
            c1 = comp(*g.cell(*p["pose"][:2]))
            c2 = comp(*g.cell(*pl[q_]["pose"][:2]))
            if c1 != c2:
                errors.append("'%s' and '%s' are linked/contained but not connected in the map" % (p["name"], q_))
    rep["free_components_doors_shut"] = len(groups)

    # Scenario: start pose free with clearance, goal a place, route on the grid.
    rep["route_m"] = None
    pts = []
    sc_path = os.path.join(scen_dir, "realworld_%s.yaml" % name) if scen_dir else None
    if sc_path and os.path.exists(sc_path):
        S = parse_simple_yaml(sc_path)
        sx, sy, sth = S["start"]
        if g.value(sx, sy) != FREE or g.clearance(sx, sy, 1.0) < PLACE_CLEARANCE_M:
            errors.append("scenario start (%.2f, %.2f) not free with %.1f m clearance" % (sx, sy, PLACE_CLEARANCE_M))
        if S["goal"] not in pl:
            errors.append("scenario goal '%s' is not a place" % S["goal"])
        else:
            gp = pl[S["goal"]]["pose"]
            length, pts = route(g, (sx, sy), (gp[0], gp[1]), ROUTE_CLEARANCE_M)
            if length is None:
                errors.append("no grid route with %.2f m clearance from the start to '%s'" % (ROUTE_CLEARANCE_M,
                                                                                           S["goal"]))
            else:
                rep["route_m"] = length
                need = int(math.ceil((length / ROUTE_SPEED_MPS + 60.0) / 10.0) * 10)
                if int(S["duration_s"]) < need:
                    errors.append("scenario duration %s s < %d s" % (S["duration_s"], need))
        rep["start"], rep["goal"], rep["duration_s"] = S["start"], S["goal"], S["duration_s"]
        rep["say"] = S["commands"][0]["say"]
    if png_dir:
        render_png(g, places, doors, pts, os.path.join(png_dir, name + ".png"))
    return rep, errors


def render_png(g, places, doors, route_pts, path):
    w, h = g.w, g.h
    pal = {FREE: (254, 254, 254), OCCUPIED: (0, 0, 0), UNKNOWN: (205, 205, 205)}
    lut = bytearray(256 * 3)
    for v, rgb in pal.items():
        lut[3 * v:3 * v + 3] = bytes(rgb)
    img = []
    for r in range(h - 1, -1, -1):
        row = g.rows[r]
        img.append(bytearray(b"".join(bytes(lut[3 * v:3 * v + 3]) for v in row)))

    def put(x, y, rgb, rad=0):
        c, r = g.cell(x, y)
        for dr in range(-rad, rad + 1):
            for dc in range(-rad, rad + 1):
                cc, rr = c + dc, r + dr
                if 0 <= cc < w and 0 <= rr < h:
                    img[h - 1 - rr][3 * cc:3 * cc + 3] = bytes(rgb)

    def line(a, b, rgb, rad=0):
        d = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(1, int(d / (g.res * 0.5)))
        for k in range(n + 1):
            put(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n, rgb, rad)
    for a, b in zip(route_pts, route_pts[1:]):
        line(a, b, (230, 0, 200), 1)
    for d in doors:
        (x0, y0), (x1, y1) = d["segment"]
        line((x0, y0), (x1, y1), (255, 140, 0) if d.get("critical") else (0, 90, 255), 1)
    for p in places:
        x, y, th = p["pose"]
        if p.get("path"):
            for a, b in zip(p["path"], p["path"][1:]):
                line(a, b, (0, 170, 0), 0)
        put(x, y, (220, 0, 0), 3)
        line((x, y), (x + 0.4 * math.cos(th), y + 0.4 * math.sin(th)), (220, 0, 0), 1)
    raw = b"".join(b"\x00" + bytes(r) for r in img)

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def print_report(rep, errors, extra=None):
    print("%s: %d x %d cells = %d (%.2f M), %.2f m/cell, %.2f x %.2f m" % (
        rep["name"], rep["w"], rep["h"], rep["cells"], rep["cells"] / 1e6, rep["res"], rep["size_m"][0],
        rep["size_m"][1]))
    print("  cells: free %d, occupied %d, unknown %d" % (rep["free"], rep["occupied"], rep["unknown"]))
    print("  %d places + %d areas = %d (max %d), %d doors (max %d), %d links; min place clearance %.2f m" % (
        rep["places"], rep["areas"], rep["places"] + rep["areas"], MAX_PLACES, rep["doors"], MAX_DOORS,
        rep["links"], rep["min_place_clearance"]))
    print("  min clearance of a room's pose %.2f m" % rep["min_room_clearance"])
    if rep["door_widths"]:
        print("  door openings %.2f .. %.2f m" % rep["door_widths"])
    print("  free components holding places with every listed door shut: %d" % rep["free_components_doors_shut"])
    if rep.get("start") is not None:
        print("  scenario: start %s -> '%s', %s, duration %s s; route %s" % (
            rep["start"], rep["goal"], rep["say"], rep["duration_s"],
            "%.1f m" % rep["route_m"] if rep["route_m"] else "NONE"))
    for line in extra or []:
        print("  " + line)
    for e in errors:
        print("  ERROR: " + e)
    print("  %s" % ("OK" if not errors else "%d error(s)" % len(errors)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("--out", required=True, help="worlds folder (a subfolder per world), e.g. sim/worlds")
    ap.add_argument("--world", choices=WORLDS, action="append", help="only this world (repeatable)")
    ap.add_argument("--scenarios", help="also write realworld_<world>.yaml here, e.g. sim/scenarios "
                                        "(--check reads them from here)")
    ap.add_argument("--check", action="store_true", help="only check the files already in --out")
    ap.add_argument("--png", help="render each checked map with places, doors and route to this folder")
    args = ap.parse_args()
    worlds = args.world or list(WORLDS)
    failed = False
    for name in worlds:
        W = BUILDERS[name]()
        extra = []
        if not args.check:
            final = W.render()
            write_world(W, final, args.out)
            extra.append("speckle near walls: %d cells" % W.speckles)
            if args.scenarios:
                # The route decides the scenario's duration: measure it on the map just written.
                m = parse_simple_yaml(os.path.join(args.out, name, name + ".yaml"))
                w, h, rows = read_pgm(os.path.join(args.out, name, name + ".pgm"))
                g = Grid(w, h, W.res, W.origin, rows)
                st = next(p for p in W.places if p["name"] == W.scenario["start"])["pose"]
                gl = next(p for p in W.places if p["name"] == W.scenario["goal"])["pose"]
                length, _ = route(g, st[:2], gl[:2], ROUTE_CLEARANCE_M)
                write_scenario(W, length if length is not None else 0.0, args.out, args.scenarios)
        rep, errors = check_world(name, args.out, args.scenarios, args.png, expect=W.size_m)
        w, h, rows = read_pgm(os.path.join(args.out, name, name + ".pgm"))
        g = Grid(w, h, W.res, W.origin, rows)
        for label, axis, lo, hi, span in W.widths:
            extra.append("narrowest free width %s: %.2f m" % (label, free_width(g, axis, lo, hi, span)))
        print_report(rep, errors, extra)
        failed = failed or bool(errors)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Generates examples/trans-panel.json: a realistic shipbuilding sub-assembly
cell modelled on a trans-panel welding line (e.g. NKK's ten-robot gantry line).

The cell:

* a 16000 x 8000 mm welding table under a gantry carrying 10 overhead robots,
  R1..R5 along the front row (y 0..4000) and R6..R10 along the back row
  (y 4000..8000); each robot owns a 3200 x 4000 mm area;
* each robot's reach is its own area expanded by 400 mm into every
  neighbouring area and clipped to the table, so neighbours share ~800 mm
  boundary bands and diagonal neighbours share 800 x 800 mm corner patches;
* each robot's home is the centre of its area and its service position (wire
  cutter, nozzle cleaner, torch turn station) sits on the gantry rail at the
  outer table edge of its own area;
* three trans panels (flat plates with longitudinal stiffeners and transverse
  webs): P1 and P3 lie along the front and back rows of the left three areas
  (P3 turned through 180 degrees), P2 stands upright (rotated 90 degrees)
  across both rows of the right two areas.

Weld lines are fillet welds:

* stiffener-to-plate welds run along each longitudinal; a longitudinal is cut
  into separate weld lines at every area boundary and area centre it crosses,
  so that no line is longer than one robot's reach allows (and never longer
  than 2000 mm);
* web-to-plate welds run across the panel at each transverse web frame,
  between adjacent stiffeners (leaving a 60 mm slot clearance on each side)
  and from the outer stiffeners to the panel edges, where that strip is wide
  enough for a weld of at least 200 mm.

Coordinates in the output are local to each workpiece; the generator designs
every line in local coordinates and uses the inverse placement transform only
to find where the world area boundaries fall along a stiffener.

Without options it is deterministic with no randomness. Run from anywhere:

    python3 examples/generate_trans_panel.py

It writes examples/trans-panel.json next to this script (2-space indent).

Scaled cells (the grid option): `--columns C --rows R` tiles the 5 x 2 block
of robot areas above into C columns x R rows of 3200 x 4000 mm areas, a
(3200 C) x (4000 R) mm table with C R robots; C must be a multiple of 5 and R
of 2. The three panels are repeated in every 5 x 2 block. Robots of the first
and last rows keep their service station on the table edge; robots of the
interior rows have no table edge, so their station is inside their own area,
1000 mm from its centre towards the nearer table edge (half-way between the
centre and the area's edge). `--seed S` moves every stiffener and web frame
of every block by a multiple of 10 mm up to +-150 mm, drawn from Python's
`random.Random(S)`, so that the blocks differ; `--frames-per-bay N` adds N - 1
evenly spaced web frames between neighbouring frames (denser panels, more
welds). For example:

    python3 examples/generate_trans_panel.py --columns 10 --rows 4 --seed 1 \
        --out examples/trans-panel-C10R4.json
"""

import argparse
import json
import math
import os
import random

# ---------------------------------------------------------------- the cell

BLOCK_W = 16000  # one 5 x 2 block of areas, the original cell
BLOCK_H = 8000
BLOCK_COLS = 5
BLOCK_ROWS = 2
AREA_W = BLOCK_W // BLOCK_COLS  # 3200
AREA_H = BLOCK_H // BLOCK_ROWS  # 4000
# The grid, set by main() from the options; the defaults are the original cell.
COLS = BLOCK_COLS
ROWS = BLOCK_ROWS
TABLE_W = AREA_W * COLS
TABLE_H = AREA_H * ROWS
OVERLAP = 400  # how far a reach extends into each neighbouring area
SERVICE_INSET = 250  # distance of the service station from the table edge

DEFAULTS = {
    "travel_speed": 300.0,
    "weld_speed": 8.0,
    "descend_time": 2.0,
    "sense_time": 4.0,
    "ascend_time": 2.0,
    "service_time": 12.0,
}

INTERFERENCE = {"enabled": True, "delta_along": 500.0, "delta_across": 500.0}

MIN_WELD = 200  # shortest weld line worth programming, mm
SLOT = 60  # clearance of a web weld from a stiffener (scallop / slot), mm


def robots():
    """R1..R5 on the front row (left to right), R6..R10 on the back row."""
    out = []
    for row in range(ROWS):
        for col in range(COLS):
            n = row * COLS + col + 1
            x0, x1 = col * AREA_W, (col + 1) * AREA_W
            y0, y1 = row * AREA_H, (row + 1) * AREA_H
            reach_min = [max(0, x0 - OVERLAP), max(0, y0 - OVERLAP)]
            reach_max = [min(TABLE_W, x1 + OVERLAP), min(TABLE_H, y1 + OVERLAP)]
            cx, cy = (x0 + x1) // 2, (y0 + y1) // 2
            # The torch station sits on the outer rail of the robot's own area;
            # an interior row has no rail, so it sits inside the area.
            if row == 0:
                sy = SERVICE_INSET
            elif row == ROWS - 1:
                sy = TABLE_H - SERVICE_INSET
            elif row < ROWS / 2:
                sy = cy - AREA_H // 4
            else:
                sy = cy + AREA_H // 4
            out.append(
                {
                    "id": f"R{n}",
                    "home": [cx, cy],
                    "reach": {"min": reach_min, "max": reach_max},
                    "service_position": [cx, sy],
                    "return_home": True,
                }
            )
    return out


# ---------------------------------------------------------- the transforms


def rot(deg):
    """Exact (sin, cos) for multiples of 90 degrees."""
    r = deg % 360
    table = {0: (0, 1), 90: (1, 0), 180: (0, -1), 270: (-1, 0)}
    if r in table:
        return table[r]
    a = math.radians(r)
    return math.sin(a), math.cos(a)


def to_world(origin, deg, p):
    s, c = rot(deg)
    return (origin[0] + c * p[0] - s * p[1], origin[1] + s * p[0] + c * p[1])


def to_local(origin, deg, p):
    s, c = rot(deg)
    dx, dy = p[0] - origin[0], p[1] - origin[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def cut_coords(total, step):
    """World coordinates of every area boundary and area centre along an axis."""
    half = step // 2
    return [k * half for k in range(1, 2 * (total // step))]


# ----------------------------------------------------------- the panels


def panel(pid, origin, deg, length, breadth, stiffeners, frames, edge_webs=True):
    """One trans panel.

    length, breadth: plate size along local x and local y (mm);
    stiffeners: local y of each longitudinal (running the full length);
    frames: local x of each transverse web frame;
    edge_webs: also weld each web from the outer stiffeners to the plate
      edges (where that strip is at least MIN_WELD wide).
    """
    welds = []
    # Longitudinals: local x from 0 to length at local y = sy. Find the world
    # axis they run along and cut them at area boundaries and area centres.
    ex = to_world((0, 0), deg, (1, 0))  # world direction of local +x
    if abs(ex[0]) > 0.5:
        world_cuts = cut_coords(TABLE_W, AREA_W)
        axis = 0
    else:
        world_cuts = cut_coords(TABLE_H, AREA_H)
        axis = 1
    for i, sy in enumerate(stiffeners, start=1):
        cuts = []
        for wc in world_cuts:
            # local x where the line's world coordinate on `axis` equals wc
            w0 = to_world(origin, deg, (0, sy))[axis]
            d = ex[axis]
            lx = (wc - w0) / d
            if 0 < lx < length:
                cuts.append(int(round(lx)))
        xs = [0] + sorted(cuts) + [length]
        for j in range(len(xs) - 1):
            welds.append(
                {
                    "id": f"{pid}-S{i:02d}{chr(ord('a') + j)}",
                    "start": [xs[j], sy],
                    "end": [xs[j + 1], sy],
                }
            )
    # Transverse webs: at each frame, between adjacent stiffeners. Alternate
    # the welding direction frame by frame, as a welder would.
    ys = sorted(stiffeners)
    spans = [(ys[k] + SLOT, ys[k + 1] - SLOT) for k in range(len(ys) - 1)]
    if edge_webs:
        spans = [(0, ys[0] - SLOT)] + spans + [(ys[-1] + SLOT, breadth)]
    # A strip too narrow for a fillet weld of useful length gets none.
    spans = [(a, b) for a, b in spans if b - a >= MIN_WELD]
    for f, fx in enumerate(frames, start=1):
        for k, (a, b) in enumerate(spans, start=1):
            start, end = ([fx, a], [fx, b]) if f % 2 else ([fx, b], [fx, a])
            welds.append({"id": f"{pid}-W{f:02d}-{k}", "start": start, "end": end})
    return {"id": pid, "origin": list(origin), "rotation_deg": deg, "welds": welds}


def jittered(values, rng, low, high):
    """Each value moved by a multiple of 10 mm up to +-150 mm, kept in
    (low, high) and at least 300 mm from its neighbours; unchanged without rng."""
    if rng is None:
        return list(values)
    out = []
    for v in values:
        w = v + 10 * rng.randint(-15, 15)
        floor = out[-1] + 300 if out else low + 100
        out.append(min(max(w, floor), high - 100))
    return out


def denser(frames, length, per_bay):
    """per_bay - 1 extra frames evenly spaced in every bay between frames."""
    if per_bay <= 1:
        return frames
    out = []
    for a, b in zip(frames, frames[1:]):
        out += [a + (b - a) * k // per_bay for k in range(per_bay)]
    return out + [frames[-1]]


def block_panels(block, dx, dy, rng, per_bay):
    """The three panels of one 5 x 2 block whose lower-left corner is (dx, dy)."""
    specs = [
        # P1: front row, left three areas, world x 400..9200, y 400..3800.
        dict(
            origin=(400, 400),
            deg=0,
            length=8800,
            breadth=3400,
            stiffeners=[300, 1000, 1700, 2400, 3250],
            frames=[550, 1650, 2750, 3850, 4950, 6050, 7150, 8250],
        ),
        # P2: upright across both rows of the right two areas. Rotated 90
        # degrees: local +x is world +y and local +y is world -x. World x
        # 10600..15600, y 400..7600.
        dict(
            origin=(15600, 400),
            deg=90,
            length=7200,
            breadth=5000,
            stiffeners=[500, 1500, 2500, 3500, 4500],
            frames=[600, 1800, 3000, 4200, 5400, 6600],
        ),
        # P3: back row, left three areas, turned through 180 degrees: world
        # x 9200..400 and y 7600..4200.
        dict(
            origin=(9200, 7600),
            deg=180,
            length=8800,
            breadth=3400,
            stiffeners=[400, 1200, 2000, 3250],
            frames=[550, 1650, 2750, 3850, 4950, 6050, 7150, 8250],
        ),
    ]
    out = []
    for i, spec in enumerate(specs, start=1):
        pid = f"P{3 * block + i}"
        stiffeners = jittered(spec["stiffeners"], rng, 0, spec["breadth"])
        frames = jittered(spec["frames"], rng, 0, spec["length"])
        frames = denser(frames, spec["length"], per_bay)
        origin = (spec["origin"][0] + dx, spec["origin"][1] + dy)
        out.append(panel(pid, origin, spec["deg"], spec["length"], spec["breadth"], stiffeners, frames))
    return out


def workpieces(rng=None, per_bay=1):
    out = []
    for by in range(ROWS // BLOCK_ROWS):
        for bx in range(COLS // BLOCK_COLS):
            block = by * (COLS // BLOCK_COLS) + bx
            out += block_panels(block, bx * BLOCK_W, by * BLOCK_H, rng, per_bay)
    return out


def layout(name, rng=None, per_bay=1):
    return {
        "name": name,
        "table": {"width": TABLE_W, "height": TABLE_H},
        "defaults": DEFAULTS,
        "interference": INTERFERENCE,
        "robots": robots(),
        "workpieces": workpieces(rng, per_bay),
    }


def main():
    global COLS, ROWS, TABLE_W, TABLE_H
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--columns", type=int, default=BLOCK_COLS, help="robot areas across, a multiple of 5")
    parser.add_argument("--rows", type=int, default=BLOCK_ROWS, help="robot areas deep, a multiple of 2")
    parser.add_argument("--seed", type=int, help="jitter stiffeners and frames of every block with this seed")
    parser.add_argument("--frames-per-bay", type=int, default=1, help="web frames per bay between frames")
    parser.add_argument("--out", help="output file (default: examples/trans-panel.json)")
    args = parser.parse_args()
    if args.columns < BLOCK_COLS or args.columns % BLOCK_COLS or args.rows < BLOCK_ROWS or args.rows % BLOCK_ROWS:
        parser.error("--columns must be a positive multiple of 5 and --rows of 2")
    if args.frames_per_bay < 1:
        parser.error("--frames-per-bay must be at least 1")
    COLS, ROWS = args.columns, args.rows
    TABLE_W, TABLE_H = AREA_W * COLS, AREA_H * ROWS
    rng = None if args.seed is None else random.Random(args.seed)
    original = (COLS, ROWS) == (BLOCK_COLS, BLOCK_ROWS) and rng is None and args.frames_per_bay == 1
    if original:
        name = "trans-panel: 10-robot trans-panel welding line, 3 stiffened panels"
    else:
        name = f"trans-panel C{COLS}R{ROWS}: {COLS * ROWS} robots, {COLS // BLOCK_COLS} x {ROWS // BLOCK_ROWS} blocks"
        if args.seed is not None:
            name += f", seed {args.seed}"
        if args.frames_per_bay > 1:
            name += f", {args.frames_per_bay} frames per bay"
    here = os.path.dirname(os.path.abspath(__file__))
    path = args.out or os.path.join(here, "trans-panel.json")
    doc = layout(name, rng, args.frames_per_bay)
    with open(path, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    n = sum(len(w["welds"]) for w in doc["workpieces"])
    print(f"wrote {path}: {COLS * ROWS} robots, {n} welds")


if __name__ == "__main__":
    main()

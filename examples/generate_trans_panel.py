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

Deterministic: no randomness. Run from anywhere:

    python3 examples/generate_trans_panel.py

It writes examples/trans-panel.json next to this script (2-space indent).
"""

import json
import math
import os

# ---------------------------------------------------------------- the cell

TABLE_W = 16000
TABLE_H = 8000
COLS = 5
ROWS = 2
AREA_W = TABLE_W // COLS  # 3200
AREA_H = TABLE_H // ROWS  # 4000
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
            # The torch station sits on the outer rail of the robot's own area.
            sy = SERVICE_INSET if row == 0 else TABLE_H - SERVICE_INSET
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


def workpieces():
    # P1: front row, left three areas, world x 400..9200, y 400..3800.
    p1 = panel(
        "P1",
        origin=(400, 400),
        deg=0,
        length=8800,
        breadth=3400,
        stiffeners=[300, 1000, 1700, 2400, 3250],
        frames=[550, 1650, 2750, 3850, 4950, 6050, 7150, 8250],
    )
    # P2: upright across both rows of the right two areas. Rotated 90 degrees:
    # local +x is world +y and local +y is world -x. World x 10600..15600,
    # y 400..7600.
    p2 = panel(
        "P2",
        origin=(15600, 400),
        deg=90,
        length=7200,
        breadth=5000,
        stiffeners=[500, 1500, 2500, 3500, 4500],
        frames=[600, 1800, 3000, 4200, 5400, 6600],
    )
    # P3: back row, left three areas, turned through 180 degrees: world
    # x 9200..400 and y 7600..4200.
    p3 = panel(
        "P3",
        origin=(9200, 7600),
        deg=180,
        length=8800,
        breadth=3400,
        stiffeners=[400, 1200, 2000, 3250],
        frames=[550, 1650, 2750, 3850, 4950, 6050, 7150, 8250],
    )
    return [p1, p2, p3]


def layout():
    return {
        "name": "trans-panel: 10-robot trans-panel welding line, 3 stiffened panels",
        "table": {"width": TABLE_W, "height": TABLE_H},
        "defaults": DEFAULTS,
        "interference": INTERFERENCE,
        "robots": robots(),
        "workpieces": workpieces(),
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "trans-panel.json")
    with open(path, "w") as f:
        json.dump(layout(), f, indent=2)
        f.write("\n")
    n = sum(len(w["welds"]) for w in layout()["workpieces"])
    print(f"wrote {path}: {n} welds")


if __name__ == "__main__":
    main()

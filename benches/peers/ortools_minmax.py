#!/usr/bin/env python3
"""OR-Tools routing peer for weldpath's quality benchmark.

Solves the TSP (--robots 1) or the min-max multiple TSP (--robots M > 1: every
robot starts and ends at the depot, node 1, and the longest route is minimised)
on a TSPLIB EUC_2D instance with OR-Tools' routing solver, then re-measures the
routes with unrounded Euclidean distances and prints one JSON line on stdout:

    {"instance": ..., "robots": M, "value": ..., "time_s": ..., "status": ...,
     "routes": [[1-based node ids, depot excluded], ...]}

usage: python3 benches/peers/ortools_minmax.py INSTANCE.tsp --robots M
           --time-limit SECONDS [--scale 1000]

Errors go to stderr with exit code 2.
"""

import argparse
import json
import math
import os
import sys
import time


class PeerError(Exception):
    pass


def parse_tsplib(path):
    """Return the list of (x, y) coordinates of a TSPLIB EUC_2D instance, node 1 first."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise PeerError(f"cannot read {path}: {e}") from e

    header = {}
    coords = {}
    in_coords = False
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line:
            continue
        if in_coords:
            if line == "EOF":
                break
            parts = line.split()
            if len(parts) != 3:
                # Another section begins (e.g. DISPLAY_DATA_SECTION): coordinates are over.
                if parts[0].isalpha() or parts[0].endswith("_SECTION"):
                    break
                raise PeerError(f"{path}:{lineno}: expected 'index x y', got {line!r}")
            try:
                idx = int(parts[0])
                x, y = float(parts[1]), float(parts[2])
            except ValueError as e:
                raise PeerError(f"{path}:{lineno}: bad coordinate line {line!r}") from e
            if idx in coords:
                raise PeerError(f"{path}:{lineno}: node {idx} given twice")
            coords[idx] = (x, y)
            continue
        if line == "EOF":
            break
        if line.startswith("NODE_COORD_SECTION"):
            in_coords = True
            continue
        if ":" in line:
            key, _, value = line.partition(":")
            header[key.strip().upper()] = value.strip()

    ewt = header.get("EDGE_WEIGHT_TYPE", "").upper()
    if ewt != "EUC_2D":
        raise PeerError(f"{path}: EDGE_WEIGHT_TYPE must be EUC_2D, got {ewt or 'none'!r}")
    if not coords:
        raise PeerError(f"{path}: no NODE_COORD_SECTION entries")
    n = len(coords)
    if sorted(coords) != list(range(1, n + 1)):
        raise PeerError(f"{path}: node indices must be 1..{n}")
    if "DIMENSION" in header:
        try:
            dim = int(header["DIMENSION"])
        except ValueError as e:
            raise PeerError(f"{path}: bad DIMENSION {header['DIMENSION']!r}") from e
        if dim != n:
            raise PeerError(f"{path}: DIMENSION is {dim} but {n} coordinates were read")
    return [coords[i] for i in range(1, n + 1)]


def euclid(a, b):
    return math.hypot(a[0] - b[0], a[1] - b[1])


def route_length(pts, route):
    """Unrounded length of depot -> route... -> depot (route holds 0-based node indices)."""
    total = 0.0
    prev = 0
    for node in route:
        total += euclid(pts[prev], pts[node])
        prev = node
    total += euclid(pts[prev], pts[0])
    return total


def solve(pts, robots, time_limit, scale):
    try:
        from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    except ImportError as e:
        raise PeerError(f"cannot import ortools ({e}); pip install -r benches/peers/requirements.txt") from e

    n = len(pts)
    # Unrounded Euclidean distances, scaled and rounded to int for the solver only.
    matrix = [[int(round(euclid(pts[i], pts[j]) * scale)) for j in range(n)] for i in range(n)]

    manager = pywrapcp.RoutingIndexManager(n, robots, 0)
    routing = pywrapcp.RoutingModel(manager)
    # RegisterTransitMatrix evaluates the matrix in C++ (indexed by node), so the
    # search is not slowed by a Python callback per arc evaluation.
    transit = routing.RegisterTransitMatrix(matrix)
    routing.SetArcCostEvaluatorOfAllVehicles(transit)

    if robots > 1:
        # A route has at most n arcs (depot -> n-1 nodes -> depot), so this bounds any route.
        capacity = max(1, n * max(max(row) for row in matrix))
        routing.AddDimension(transit, 0, capacity, True, "Distance")
        dist = routing.GetDimensionOrDie("Distance")
        dist.SetGlobalSpanCostCoefficient(100)
        # Empty routes (start -> end directly) are allowed by default: no vehicle is forced.

    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    # The routing search parameters have no thread/worker setting: the routing
    # local search runs on one thread (default).
    secs = int(time_limit)
    params.time_limit.seconds = secs
    params.time_limit.nanos = int(round((time_limit - secs) * 1e9))

    solution = routing.SolveWithParameters(params)
    status_code = routing.status()
    try:
        status = routing_enums_pb2.RoutingSearchStatus.Value.Name(status_code)
    except (ValueError, AttributeError):
        status = str(status_code)
    if solution is None:
        raise PeerError(f"OR-Tools found no solution (status {status})")

    routes = []
    for v in range(robots):
        route = []
        index = solution.Value(routing.NextVar(routing.Start(v)))
        while not routing.IsEnd(index):
            route.append(manager.IndexToNode(index))
            index = solution.Value(routing.NextVar(index))
        routes.append(route)
    return routes, status


def main(argv=None):
    t0 = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("instance", help="TSPLIB EUC_2D .tsp file (depot = node 1)")
    ap.add_argument("--robots", type=int, required=True, help="number of robots (vehicles)")
    ap.add_argument("--time-limit", type=float, required=True, help="solver time limit, seconds")
    ap.add_argument("--scale", type=float, default=1000.0,
                    help="distance multiplier before rounding to int (default 1000)")
    args = ap.parse_args(argv)  # argparse exits with code 2 on bad usage

    try:
        if args.robots < 1:
            raise PeerError("--robots must be >= 1")
        if not (args.time_limit > 0) or math.isinf(args.time_limit):
            raise PeerError("--time-limit must be a positive number of seconds")
        if not (args.scale > 0) or math.isinf(args.scale):
            raise PeerError("--scale must be positive")
        pts = parse_tsplib(args.instance)
        if len(pts) < 2:
            raise PeerError("instance needs at least 2 nodes")
        routes, status = solve(pts, args.robots, args.time_limit, args.scale)

        visited = sorted(node for r in routes for node in r)
        if visited != list(range(1, len(pts))):
            raise PeerError("solver routes do not visit every non-depot node exactly once")
        value = max(route_length(pts, r) for r in routes)
        name = os.path.basename(args.instance)
        if name.endswith(".tsp"):
            name = name[: -len(".tsp")]
        out = {
            "instance": name,
            "robots": args.robots,
            "value": value,
            "time_s": round(time.perf_counter() - t0, 3),
            "status": status,
            "routes": [[node + 1 for node in r] for r in routes],
        }
    except PeerError as e:
        print(f"ortools_minmax: error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 - any solver failure is a peer error
        print(f"ortools_minmax: error: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

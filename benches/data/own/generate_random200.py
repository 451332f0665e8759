#!/usr/bin/env python3
"""Writes rand200.tsp: weldpath's own min-max mTSP instance for the quality benchmark.

200 nodes with integer coordinates drawn uniformly from [0, 1000] x [0, 1000] by Python's
`random.Random(20261215)` (Mersenne Twister; `randrange` is stable across Python 3 versions),
x then y for each node in turn. Node 1 is the depot, like in the LKH-3 mTSP set. The file is
TSPLIB EUC_2D, so `examples/quality.rs` and the OR-Tools peer read it like the others.

usage: python3 benches/data/own/generate_random200.py > benches/data/own/rand200.tsp
"""

import random

SEED = 20261215
NODES = 200
SIDE = 1000


def main():
    rng = random.Random(SEED)
    print("NAME : rand200")
    print(f"COMMENT : {NODES} uniform random nodes in [0, {SIDE}]^2, random.Random({SEED}); depot node 1")
    print("TYPE : TSP")
    print(f"DIMENSION : {NODES}")
    print("EDGE_WEIGHT_TYPE : EUC_2D")
    print("NODE_COORD_SECTION")
    for i in range(1, NODES + 1):
        x = rng.randrange(0, SIDE + 1)
        y = rng.randrange(0, SIDE + 1)
        print(f"{i} {x} {y}")
    print("EOF")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Reads the matrices and scalars of OpenCV FileStorage YAML calibrations (lapar calibrate's
output, OpenCV's sample intrinsics) and prints them as one JSON object, for
bench/run_benchmarks.sh's calibration part.

    calibration_json.py NAME=FILE.yml [NAME=FILE.yml ...] > calibrations.json

Each NAME gets {"matrices": {"M1": [...], ...}, "scalars": {"rms": ..., ...}}, matrices as flat
row-major lists. Python standard library only.
"""
import json
import re
import sys

MATRIX = re.compile(r"^(\w+): !!opencv-matrix\s+rows: (\d+)\s+cols: (\d+)\s+dt: \w+\s+"
                    r"data: \[([^\]]*)\]", re.M)
SCALAR = re.compile(r"^(\w+): (-?[0-9.]+(?:[eE][-+]?\d+)?)\s*$", re.M)


def read(path):
    try:
        text = open(path).read()
    except OSError as e:
        sys.exit(f"calibration_json: {path}: {e}")
    matrices = {m.group(1): [float(x) for x in m.group(4).replace("\n", " ").split(",")
                             if x.strip()]
                for m in MATRIX.finditer(text)}
    scalars = {m.group(1): float(m.group(2)) for m in SCALAR.finditer(text)}
    if not matrices:
        sys.exit(f"calibration_json: {path}: no !!opencv-matrix entries (not FileStorage YAML?)")
    return {"file": path, "matrices": matrices, "scalars": scalars}


def main(argv):
    if not argv:
        sys.exit(__doc__)
    out = {}
    for item in argv:
        name, sep, path = item.partition("=")
        if not sep:
            sys.exit(f"calibration_json: {item}: expected NAME=FILE")
        out[name] = read(path)
    print(json.dumps({"calibrations": out}))


if __name__ == "__main__":
    main(sys.argv[1:])

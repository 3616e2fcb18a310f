#!/usr/bin/env python3
"""The local renderer's speed against another build's: the median ratio of
GPU frame times per shading mode and light count, over the sweep's cases
(tessellations x shininess), from the sweep.csv files of `shadelab bench`
runs taken one after the other on one machine.

    tools/compare-sweeps.py NEW_1/sweep.csv,NEW_2/sweep.csv BASE_1/sweep.csv,BASE_2/sweep.csv

Run i of one side is paired with run i of the other; a case's ratio is the
median over the pairs, a cell the median over its cases. Below 1: faster.
"""
import csv
import statistics
import sys


def load(path):
    with open(path, newline="") as f:
        return {
            (r["shading"], int(r["lights"]), int(r["tessellation"]), r["shininess"]):
            float(r["gpu_median_ms"])
            for r in csv.DictReader(f)
        }


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    new = [load(p) for p in sys.argv[1].split(",")]
    base = [load(p) for p in sys.argv[2].split(",")]
    if len(new) != len(base):
        sys.exit("give as many runs of each side")
    cells = {}
    for case in base[0]:
        ratios = [n[case] / b[case] for n, b in zip(new, base)]
        cells.setdefault(case[:2], []).append(statistics.median(ratios))
    modes = ["Flat", "Gouraud", "Phong"]
    lights = sorted({c[1] for c in cells})
    print("| mode | " + " | ".join(f"{n} light{'s' if n > 1 else ''}" for n in lights) + " |")
    print("| --- |" + " --- |" * len(lights))
    for mode in modes:
        row = [f"{statistics.median(cells[(mode, n)]):.2f}" for n in lights]
        print(f"| {mode} | " + " | ".join(row) + " |")
    worst = max(statistics.median(v) for v in cells.values())
    print(f"\nworst cell: {worst:.2f}")


if __name__ == "__main__":
    main()

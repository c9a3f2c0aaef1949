#!/usr/bin/env python3
"""compare_runs.py A/runs.csv B/runs.csv: the same rows and values, timing columns aside.

Timing columns are those that measure wall time on the machine that ran the run: names ending
in _s, and efficiency (coverage gained per second). Exits 1 naming the first difference."""
import csv
import sys


def timing(col):
    return col.endswith("_s") or col == "efficiency"


a = list(csv.reader(open(sys.argv[1], newline="")))
b = list(csv.reader(open(sys.argv[2], newline="")))
if not a or a[0] != b[0]:
    sys.exit(f"compare_runs: headers differ:\n  {a[:1]}\n  {b[:1]}")
if len(a) != len(b):
    sys.exit(f"compare_runs: {len(a) - 1} rows in {sys.argv[1]}, {len(b) - 1} in {sys.argv[2]}")
header = a[0]
kept = [i for i, c in enumerate(header) if not timing(c)]
if len(a) < 2:
    sys.exit("compare_runs: no rows")
for r, (ra, rb) in enumerate(zip(a[1:], b[1:]), start=2):
    for i in kept:
        if ra[i] != rb[i]:
            sys.exit(f"compare_runs: line {r}, column {header[i]}: {ra[i]!r} vs {rb[i]!r}")
print(f"compare_runs: {len(a) - 1} rows equal in {len(kept)} of {len(header)} columns "
      f"({len(header) - len(kept)} timing columns aside)")

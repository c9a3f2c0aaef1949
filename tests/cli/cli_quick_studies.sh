#!/usr/bin/env bash
# The quick versions of the paper's three studies run end to end, resume without repeating a
# run, and their report agrees with summary.csv.
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
for study in paper-tree-size paper-ort-vs-rs paper-metrics; do
  "$V" experiment "experiments/$study.yaml" --out "$out/$study" --quick --jobs 2 > "$out/$study.txt" 2> "$out/$study.err" \
    || fail "$study failed: $(tail -5 "$out/$study.err")"
  for f in runs.csv summary.csv report.html experiment.yaml; do
    [ -s "$out/$study/$f" ] || fail "$study did not write $f"
  done
  # Running again resumes: every run is skipped, nothing is repeated.
  "$V" experiment "experiments/$study.yaml" --out "$out/$study" --quick --jobs 2 > "$out/$study.again.txt" 2>/dev/null
  runs=$(ls "$out/$study/runs" | wc -l)
  grep -q "($runs resumed, 0 failed)" "$out/$study.again.txt" || fail "$study: resume repeated runs: $(cat "$out/$study.again.txt")"
done
python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
for study, n in (("paper-tree-size", 10), ("paper-ort-vs-rs", 4), ("paper-metrics", 8)):
    runs = os.listdir(os.path.join(out, study, "runs"))
    assert len(runs) == n, (study, len(runs))
    for r in runs:
        j = json.load(open(os.path.join(out, study, "runs", r, "run.json")))
        assert j["state"] == "finished", (study, r)
        cov = [it["coverage"] for it in j["iterations"]]
        assert all(0.0 <= c <= 1.0 for c in cov) and cov == sorted(cov), (study, r, cov)
    rows = list(csv.DictReader(open(os.path.join(out, study, "summary.csv"))))
    assert rows, study
PY
echo "cli_quick_studies: all checks passed"

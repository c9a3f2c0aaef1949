#!/usr/bin/env bash
# vantage experiment for other schedulers: --list-runs plus --run ID, driven by GNU parallel,
# give the local runner's runs.csv; --status; --config/--set/--threads; bad input names what
# is wrong and exits non-zero.
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"; out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
X="$here/slurm-sweep.yaml"
rm -rf "$out"; mkdir -p "$out"

# --list-runs: one id per line, in run-list order (the first sweep key slowest, the seed fastest).
"$V" experiment "$X" --quick --list-runs > "$out/ids.txt"
expected="planner=ort_metric=vuv_seed=1
planner=ort_metric=vuv_seed=2
planner=ort_metric=fig_seed=1
planner=ort_metric=fig_seed=2
planner=rs_metric=vuv_seed=1
planner=rs_metric=vuv_seed=2
planner=rs_metric=fig_seed=1
planner=rs_metric=fig_seed=2"
[ "$(cat "$out/ids.txt")" = "$expected" ] || fail "--list-runs printed: $(cat "$out/ids.txt")"
[ "$("$V" experiment "$X" --list-runs | wc -l)" -eq 40 ] || fail "--list-runs without --quick is not 40 runs"

# The local runner, as the reference.
"$V" experiment "$X" --quick --out "$out/local" --jobs 2 > /dev/null 2> "$out/local.err" \
  || fail "local runner failed: $(tail -5 "$out/local.err")"

# GNU parallel: every run through --run, then `report` gathers the tables.
if command -v parallel > /dev/null; then
  parallel --will-cite -j 2 "$V" experiment "$X" --quick --out "$out/parallel" --run {} --threads 1 \
    < "$out/ids.txt" > "$out/parallel.txt" 2>&1 || fail "parallel --run failed: $(tail -5 "$out/parallel.txt")"
else
  echo "cli_experiment_runs: GNU parallel is not installed; a shell loop drives --run instead" >&2
  while read -r id; do "$V" experiment "$X" --quick --out "$out/parallel" --run "$id" --threads 1; done \
    < "$out/ids.txt" > "$out/parallel.txt" 2>&1
fi
[ ! -e "$out/parallel/runs.csv" ] || fail "--run wrote runs.csv (only report gathers)"
"$V" report "$out/parallel" > "$out/report.txt" || fail "report failed"
grep -q "(8 of 8 runs)" "$out/report.txt" || fail "report: $(cat "$out/report.txt")"
python3 "$here/compare_runs.py" "$out/local/runs.csv" "$out/parallel/runs.csv"
cmp "$out/local/experiment.yaml" "$out/parallel/experiment.yaml" || fail "the two folders resolved different specs"
# --run on a finished run does nothing; --status counts every run done.
"$V" experiment "$X" --quick --out "$out/parallel" --run planner=rs_metric=fig_seed=2 | grep -q "already finished" \
  || fail "--run repeated a finished run"
"$V" experiment "$X" --quick --out "$out/parallel" --status > "$out/status.txt"
grep -q "8 runs: 8 done, 0 pending, 0 failed" "$out/status.txt" || fail "--status: $(cat "$out/status.txt")"

# --status lists what is pending and failed.
rm -rf "$out/parallel/runs/planner=ort_metric=fig_seed=1"
echo "killed by the scheduler" > "$out/parallel/runs/planner=rs_metric=vuv_seed=2/error.txt"
"$V" experiment "$X" --quick --out "$out/parallel" --status > "$out/status2.txt"
grep -q "8 runs: 6 done, 1 pending, 1 failed" "$out/status2.txt" || fail "--status: $(cat "$out/status2.txt")"
grep -q "pending: planner=ort_metric=fig_seed=1" "$out/status2.txt" || fail "--status: $(cat "$out/status2.txt")"
grep -q "failed: planner=rs_metric=vuv_seed=2: killed by the scheduler" "$out/status2.txt" \
  || fail "--status: $(cat "$out/status2.txt")"
# report lists both in failures.csv (and the local runner then reruns exactly those two).
"$V" report "$out/parallel" > /dev/null
grep -q "^planner=ort_metric=fig_seed=1,.*,missing," "$out/parallel/failures.csv" || fail "failures.csv: $(cat "$out/parallel/failures.csv")"
grep -q "^planner=rs_metric=vuv_seed=2,.*,failed,killed by the scheduler" "$out/parallel/failures.csv" \
  || fail "failures.csv: $(cat "$out/parallel/failures.csv")"
"$V" experiment "$X" --quick --out "$out/parallel" --jobs 2 > "$out/resume.txt" 2>/dev/null
grep -q "8 runs (6 resumed, 0 failed)" "$out/resume.txt" || fail "resume: $(cat "$out/resume.txt")"

# A run folder of another config is refused, naming it.
cp -r "$out/local/runs/planner=ort_metric=vuv_seed=1/." "$out/parallel/runs/planner=ort_metric=vuv_seed=2/"
expect_error 2 "runs/planner=ort_metric=vuv_seed=2: recon.seed is 1 in the folder, 2 in the spec" -- \
  "$V" experiment "$X" --quick --out "$out/parallel"

# --config, --set and --threads.
printf 'planner: {step: 0.25}\n' > "$out/c.yaml"
"$V" experiment "$X" --quick --config "$out/c.yaml" --set recon.max_scans=2 --threads 1 --out "$out/set" \
  --run planner=ort_metric=vuv_seed=1 > /dev/null
grep -q "step: 0.25" "$out/set/experiment.yaml" || fail "--config did not reach experiment.yaml"
grep -q "max_scans: 2" "$out/set/experiment.yaml" || fail "--set did not reach experiment.yaml"
grep -q '"threads": 1' "$out/set/runs/planner=ort_metric=vuv_seed=1/run.json" || fail "--threads did not reach the run"
expect_error 2 "--list-runs, --status and --run: give one of them" -- "$V" experiment "$X" --out "$out/set" --status --run x
expect_error 2 "holds a different experiment" -- "$V" experiment "$X" --quick --out "$out/set" --run planner=ort_metric=vuv_seed=1

# Bad input: the argument, file or key named, non-zero exit.
expect_error 2 "--set planner.planner=ort: 'planner.planner' is swept" -- "$V" experiment "$X" --quick --list-runs --set planner.planner=ort
expect_error 2 "--set recon.seed=4: seeds come from" -- "$V" experiment "$X" --list-runs --set recon.seed=4
expect_error 2 "--run: .* has no run 'planner=xyz_seed=1'" -- "$V" experiment "$X" --quick --out "$out/local" --run planner=xyz_seed=1
expect_error 2 "--partition needs --executor slurm" -- "$V" experiment "$X" --out "$out/x" --partition debug
expect_error 2 "--no-wait needs --executor slurm" -- "$V" experiment "$X" --out "$out/x" --no-wait
expect_error 2 "--jobs applies to --executor local" -- "$V" experiment "$X" --out "$out/x" --executor slurm --jobs 2
expect_error 2 "--time: got '1h'" -- "$V" experiment "$X" --out "$out/x" --executor slurm --time 1h
expect_error 2 "--out is required" -- "$V" experiment "$X" --run planner=ort_metric=vuv_seed=1
expect_error 2 "--status: .* holds no experiment yet" -- "$V" experiment "$X" --out "$out/nothing" --status
expect_error 2 "executor" -- "$V" experiment "$X" --out "$out/x" --executor pbs
echo "cli_experiment_runs: all checks passed"

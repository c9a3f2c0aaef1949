#!/usr/bin/env bash
# vantage reconstruct on SIGINT / SIGTERM: exit 130, run.json "interrupted"; --resume goes on to
# the uninterrupted run's folder (every file byte for byte, run.json but for timings).
# Usage: cli_resume.sh VANTAGE_BINARY WORK_DIR
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"
W="$2"
rm -rf "$W" && mkdir -p "$W"
COMPARE="$(dirname "$0")/compare_run_folders.py"
PY=/usr/bin/python3
ARGS=(--scans 6 --set sensor.width=80 --set sensor.height=60 --set planner.adaptive=false --set planner.vertices=400)

"$V" reconstruct "${ARGS[@]}" --out "$W/reference" > "$W/reference.log"

# Interrupts a run once its run.json holds $2 scans, with signal $1; then resumes it.
interrupt_and_resume() {
  local signal="$1" scans="$2" dir="$W/run_$1_$2"
  "$V" reconstruct "${ARGS[@]}" --out "$dir" > "$dir.log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 600); do
    if [ -f "$dir/run.json" ] && [ "$($PY -c "import json,sys; print(len(json.load(open(sys.argv[1]))['iterations']))" "$dir/run.json" 2>/dev/null || echo 0)" -ge "$scans" ]; then
      break
    fi
    sleep 0.05
  done
  kill "-$signal" "$pid"
  local rc=0
  wait "$pid" || rc=$?
  if [ "$rc" -eq 0 ]; then
    echo "note: the run finished before SIG$signal arrived; nothing to resume" >&2
  else
    [ "$rc" -eq 130 ] || fail "SIG$signal: exit $rc, expected 130: $(tail -3 "$dir.log")"
    grep -q "vantage reconstruct --resume $dir" "$dir.log" || fail "SIG$signal: no resume hint: $(tail -3 "$dir.log")"
    [ "$($PY -c "import json,sys; print(json.load(open(sys.argv[1]))['state'])" "$dir/run.json")" = interrupted ] ||
      fail "SIG$signal: run.json is not 'interrupted'"
    [ ! -e "$dir/map.ot" ] || fail "SIG$signal: an interrupted run has a final map.ot"
    "$V" reconstruct --resume "$dir" > "$dir.resume.log" || fail "--resume failed: $(tail -3 "$dir.resume.log")"
    grep -q "^resuming $dir after scan" "$dir.resume.log" || fail "--resume does not say where it resumes"
  fi
  "$PY" "$COMPARE" "$W/reference" "$dir" || fail "SIG$signal after $scans scans: the resumed run differs from the uninterrupted one"
}
interrupt_and_resume INT 2
interrupt_and_resume TERM 4

# vantage experiment --run (a Slurm array task): SIGTERM (Slurm's time limit) ends the run as
# interrupted (exit 130, no error.txt); running it again resumes it to the uninterrupted run.
cat > "$W/sweep.yaml" <<YAML
name: resume-sweep
base:
  scene: {object: bunny}
  sensor: {width: 80, height: 60}
  planner: {adaptive: false, vertices: 400}
  recon: {max_scans: 6}
sweep:
  utility.metric: [fig]
seeds: {count: 1, first: 1}
YAML
id=$("$V" experiment "$W/sweep.yaml" --list-runs)
"$V" experiment "$W/sweep.yaml" --out "$W/exp_ref" --run "$id" > /dev/null
run="$W/exp/runs/$id"
"$V" experiment "$W/sweep.yaml" --out "$W/exp" --run "$id" > "$W/exp.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  if [ -f "$run/run.json" ] && [ "$($PY -c "import json,sys; print(len(json.load(open(sys.argv[1]))['iterations']))" "$run/run.json" 2>/dev/null || echo 0)" -ge 2 ]; then
    break
  fi
  sleep 0.05
done
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
if [ "$rc" -ne 0 ]; then
  [ "$rc" -eq 130 ] || fail "experiment --run on SIGTERM: exit $rc, expected 130: $(tail -3 "$W/exp.log")"
  grep -q "running it again resumes it" "$W/exp.log" || fail "experiment --run: no resume hint: $(cat "$W/exp.log")"
  [ ! -e "$run/error.txt" ] || fail "an interrupted run is recorded as failed: $(cat "$run/error.txt")"
  "$V" experiment "$W/sweep.yaml" --out "$W/exp" --status | grep -q "interrupted" ||
    fail "--status does not say the run was interrupted: $("$V" experiment "$W/sweep.yaml" --out "$W/exp" --status)"
  "$V" experiment "$W/sweep.yaml" --out "$W/exp" --run "$id" > /dev/null || fail "the second attempt failed"
  $PY -c "import json,sys; assert json.load(open(sys.argv[1]))['resumed_after'], 'not resumed'" "$run/run.json" ||
    fail "the second attempt started over instead of resuming"
else
  echo "note: the experiment run finished before SIGTERM arrived" >&2
fi
"$PY" "$COMPARE" "$W/exp_ref/runs/$id" "$run" || fail "the resumed experiment run differs from the uninterrupted one"

# An unfinished run's folder run again without --resume: started over, with a note saying so.
"$V" reconstruct "${ARGS[@]}" --out "$W/run_again" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do [ -f "$W/run_again/run.json" ] && break; sleep 0.05; done
kill -INT "$pid"; wait "$pid" || true
if [ "$($PY -c "import json,sys; print(json.load(open(sys.argv[1]))['state'])" "$W/run_again/run.json")" = interrupted ]; then
  "$V" reconstruct "${ARGS[@]}" --out "$W/run_again" > /dev/null 2> "$W/run_again.err"
  grep -q "holds an unfinished run of this config (interrupted); starting it over" "$W/run_again.err" ||
    fail "no note on starting an unfinished run over: $(cat "$W/run_again.err")"
  "$PY" "$COMPARE" "$W/reference" "$W/run_again" || fail "the run started over differs from the reference"
fi

# A finished run: nothing to do; bad uses: a clear error, exit 2.
"$V" reconstruct --resume "$W/reference" | grep -q "finished already" || fail "--resume of a finished run"
expect_error 2 "is not a run folder" -- "$V" reconstruct --resume "$W/nothing"
expect_error 2 "--scans: --resume continues the run" -- "$V" reconstruct --resume "$W/reference" --scans 3
echo "cli_resume: ok"

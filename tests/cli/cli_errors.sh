#!/usr/bin/env bash
# Bad input gets a clear error and a non-zero exit, and nothing that looks like a result.
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

expect_error 2 "unknown information metric.*fig.*sig.*vuv.*rsv|'nope'.*fig, sig, vuv, rsv" -- "$V" reconstruct --metric nope --out "$tmp/a"
expect_error 2 "planner.*'nope'.*ort.*rs|'nope'.*'ort', 'rs'" -- "$V" reconstruct --planner nope --out "$tmp/b"
[ ! -e "$tmp/a/run.json" ] || fail "a failed run wrote run.json"
expect_error 2 "arm_joint2.*(out of its limits|outside)" -- "$V" reconstruct --set "robot.initial_state=[-1.7,0,0,0,3.0,-1.57,0,0]" --out "$tmp/c"
expect_error 2 "initial_state.*in collision" -- "$V" reconstruct --set "robot.initial_state=[0,0,0,0,1.57,-1.57,0,0]" --out "$tmp/d"
expect_error 2 "does not see the object box" -- "$V" reconstruct --set "robot.initial_state=[-1.7,0,3.14159,0,1.57,-1.57,0,0]" --out "$tmp/e"
expect_error 2 "has 3 values.*8 moving joints" -- "$V" reconstruct --set "robot.initial_state=[1,2,3]" --out "$tmp/f"
expect_error 2 "unknown key 'planner.verts'" -- "$V" reconstruct --set planner.verts=5 --out "$tmp/g"
printf 'sensor:\n  width: -3\n' > "$tmp/bad.yaml"
expect_error 2 "bad.yaml: key 'sensor.width': got '-3'" -- "$V" reconstruct --config "$tmp/bad.yaml" --out "$tmp/h"
expect_error 2 "none.ply.*does not exist" -- "$V" reconstruct --object "$tmp/none.ply" --out "$tmp/i"
: > "$tmp/empty.obj"
expect_error 2 "empty.obj" -- "$V" reconstruct --object "$tmp/empty.obj" --out "$tmp/j"
expect_error 2 "robots/nope|nope" -- "$V" reconstruct --robot nope --out "$tmp/k"
expect_error 2 "--state.*'abc' is not a number" -- "$V" plan --map "$tmp/bad.yaml" --state "abc"
echo "cli_errors: all checks passed"

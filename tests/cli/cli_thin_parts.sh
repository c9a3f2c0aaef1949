#!/usr/bin/env bash
# Issue 15, item 3: on the stick figure (limbs of 16 mm in 2 cm voxels) the paper's setup with the
# free flyer stops for lack of information after 2 scans at 46 % coverage, with no unknown voxel
# left although the limbs' far sides were never seen; the run says so. With the unseen faces of
# thin parts (utility.unseen_faces: thin, the default) the same run does not stop there and covers more.
set -euo pipefail
V="$1"; out="$2"
source "$(dirname "$0")/lib.sh"
rm -rf "$out"; mkdir -p "$out"
common=(--config configs/paper.yaml --robot free_flyer --object stick_figure --seed 5 --scans 5 --threads 2)
"$V" reconstruct "${common[@]}" --set utility.unseen_faces=none --out "$out/none" > "$out/none.txt"
"$V" reconstruct "${common[@]}" --set utility.unseen_faces=thin --out "$out/thin" > "$out/thin.txt"
grep -q "^stopped: no_information after 2 scans" "$out/none.txt" || fail "none: expected a no_information stop after 2 scans: $(grep stopped "$out/none.txt")"
grep -Eq "; [1-9][0-9]* occupied voxels there with a side not yet looked at" "$out/none.txt" || fail "none: the run does not say which sides are left: $(grep 'left unknown' "$out/none.txt")"
grep -q "utility.unseen_faces=thin counts them" "$out/none.txt" || fail "none: no advice on the thin parts"
grep -q "^stopped: max_scans after 5 scans" "$out/thin.txt" || fail "thin: expected 5 scans: $(grep stopped "$out/thin.txt")"
python3 - "$out/none/run.json" "$out/thin/run.json" <<'PY' || fail "run.json"
import json, sys
none, thin = (json.load(open(p)) for p in sys.argv[1:3])
sn, st = none["summary"], thin["summary"]
assert sn["status"] == "no_information" and sn["object_region_unknown_voxels"] == 0, sn
assert sn["object_region_unseen_face_voxels"] > 0, sn
# The same first scan (the start state); then the thin rule keeps going where the paper's utility
# saw nothing.
assert none["iterations"][0]["coverage"] == thin["iterations"][0]["coverage"]
assert thin["iterations"][-1]["coverage"] > none["iterations"][-1]["coverage"] + 0.1, (
    thin["iterations"][-1]["coverage"], none["iterations"][-1]["coverage"])
assert all(i["best_utility"] > 0 for i in thin["iterations"][1:])
PY
echo "cli_thin_parts: ok"

#!/usr/bin/env bash
# Robots as vendors ship them (issue 19): the two example robots of data/robots/examples load from
# their URDFs (package:// meshes, REP-103 optical camera frames, joints without velocity limits)
# and reconstruct the bunny to at least 90 % in 15 scans; the run carries their visual geometry
# for the viewer. Seed 1, 15 scans: 95.4 % (rover_arm, whose config sets utility.distance: none)
# and 91.2 % (pantilt_rover, the defaults) (docs/robots.md).
#   cli_vendor_robots.sh VANTAGE OUT_DIR ROBOT    (ROBOT: rover_arm or pantilt_rover)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"; OUT="$2"; ROBOT="$3"
rm -rf "$OUT"; mkdir -p "$OUT"

"$V" reconstruct --config "data/robots/examples/$ROBOT.yaml" --set recon.max_scans=15 --out "$OUT/run" \
  > "$OUT/stdout.txt" 2> "$OUT/stderr.txt" || fail "$ROBOT: reconstruct failed: $(cat "$OUT/stderr.txt")"
grep -q "warning: .*joint '.*' has no velocity limit" "$OUT/stderr.txt" || fail "$ROBOT: no default-velocity warning"
python3 - "$OUT/run" "$ROBOT" <<'PY'
import json, os, sys
run, robot = sys.argv[1], sys.argv[2]
r = json.load(open(os.path.join(run, 'run.json')))
s = r['summary']
assert s['scans'] == 15, s
assert s['final_coverage'] >= 0.90, f"{robot}: coverage {s['final_coverage']:.4f} < 0.90 at 15 scans"
assert r['config']['robot']['sensor_convention'] == 'optical'
links = json.load(open(os.path.join(run, 'robot.json')))['links']
visual = [g for l in links for g in l.get('visual', [])]
meshes = [g for g in visual if g['type'] == 'mesh']
assert len(meshes) >= 4 and any(g['type'] == 'cylinder' for g in visual), visual
for g in meshes:
    assert os.path.getsize(os.path.join(run, g['file'])) > 0, g
collision = [g for l in links for g in l['geometry'] if g['type'] == 'mesh']
assert collision and all(g['spheres'] for g in collision), collision
print(f"{robot}: {s['final_coverage'] * 100:.2f} % at 15 scans")
PY
echo "cli_vendor_robots $ROBOT: all checks passed"

#!/usr/bin/env bash
# Everything seen is an obstacle, through the CLI: a wall integrated with `vantage integrate`
# lands in MAP.env.ot beside the map, and `vantage plan --map MAP.ot` reads it back (a start in
# the wall is exit 2 naming the environment; beside it plans); a bad scene.obstacles entry is exit 2
# naming the key.
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"

# 80,000 points of a wall at y = -0.8 (x in [-2.5, -0.9], z in [0.05, 1.5]), world frame.
{
  printf 'ply\nformat ascii 1.0\nelement vertex 80000\nproperty float x\nproperty float y\nproperty float z\nend_header\n'
  awk 'BEGIN { for (k = 0; k < 200; ++k) for (i = 0; i < 400; ++i) printf "%.5f -0.8 %.5f\n", -2.5 + 1.6 * i / 399, 0.05 + 1.45 * k / 199 }'
} > "$out/wall.ply"
"$V" integrate --cloud "$out/wall.ply" --frame world --sensor-pose "-1.7 0.2 1.0 0 0 0 1" --out "$out/map.ot" > "$out/integrate.txt"
[ -f "$out/map.env.ot" ] || fail "vantage integrate wrote no map.env.ot beside map.ot"

expect_error 2 "--state is in collision .* with the environment" -- \
  "$V" plan --map "$out/map.ot" --state "-1.7 -0.8 0 0 1.57 -1.57 0 0" --vertices 300
# Beside it the tree grows (W_box is all unknown, so no view registers: no_information, exit 3), and
# the wall stops some of its edges.
"$V" plan --map "$out/map.ot" --state "-1.7 -0.2 0 0 1.57 -1.57 0 0" --vertices 300 > "$out/beside.txt" 2>&1 || true
grep -q "^status      no_information" "$out/beside.txt" || fail "plan from beside the wall: $(cat "$out/beside.txt")"
grep -q "rejected by .*the environment" "$out/beside.txt" || fail "the wall rejected no edge: $(cat "$out/beside.txt")"

# Without the environment file the wall is gone (a map from another tool): the same start plans.
mv "$out/map.env.ot" "$out/kept.env.ot"
"$V" plan --map "$out/map.ot" --state "-1.7 -0.8 0 0 1.57 -1.57 0 0" --vertices 300 > "$out/nowall.txt" 2>&1 || true
grep -q "^status      no_information" "$out/nowall.txt" || fail "plan without map.env.ot knows the wall: $(cat "$out/nowall.txt")"

# A bad obstacle: exit 2 naming the key.
printf 'scene:\n  obstacles:\n    - {type: box, size: [1, 1, 1]}\n    - {type: box, size: [1, 0, 1]}\n' > "$out/bad.yaml"
expect_error 2 "scene\.obstacles\[1\]\.size" -- "$V" plan --config "$out/bad.yaml" --map "$out/map.ot" --state "-1.7 0 0 0 1.57 -1.57 0 0"
printf 'scene:\n  obstacles:\n    - {type: mesh, mesh: %s/none.stl}\n' "$out" > "$out/mesh.yaml"
expect_error 2 "scene\.obstacles\[0\]\.mesh" -- "$V" plan --config "$out/mesh.yaml" --map "$out/map.ot" --state "-1.7 0 0 0 1.57 -1.57 0 0"
echo "cli_environment: ok"

#!/usr/bin/env bash
# The main job: reconstruct the default object (the Stanford bunny) with the default robot (the
# 8-DOF mobile manipulator), the ORT planner and the FIG metric, and write the run folder.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${1:-build}"
OUT="runs/demo"
"$BUILD_DIR/apps/vantage/vantage" reconstruct --out "$OUT" "${@:2}"
echo
echo "Run folder: $OUT (run.json, cloud.ply, map.ot; open map.ot in octovis)."
echo "View it in the browser: $BUILD_DIR/apps/vantage/vantage view $OUT"

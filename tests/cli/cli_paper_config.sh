#!/usr/bin/env bash
# configs/paper.yaml gives exactly the paper's planner and utility (Vantage's defaults before issue
# 16), whatever the defaults are now (since issue 16 they are the combination of configs/fast.yaml): a run with it equals, map.ot byte for byte and scan for scan,
# a run that sets every planner and utility key of that setup on the command line; and the file
# pins every key of the two sections, so a key added later cannot slip in with a new default.
set -euo pipefail
V="$1"
out="$2"
source "$(dirname "$0")/lib.sh"
rm -rf "$out" && mkdir -p "$out"

# Every planner.*, utility.* and recon.stall_* key that `vantage config` prints is in configs/paper.yaml.
python3 - "$V" configs/paper.yaml <<'PY' || fail "configs/paper.yaml does not pin every planner and utility key"
import subprocess, sys, yaml
cfg = yaml.safe_load(subprocess.run([sys.argv[1], "config"], check=True, capture_output=True, text=True).stdout)
paper = yaml.safe_load(open(sys.argv[2]))
missing = [f"{s}.{k}" for s in ("planner", "utility") for k in cfg[s] if k not in (paper.get(s) or {})]
missing += [f"recon.{k}" for k in cfg["recon"] if k.startswith("stall_") and k not in (paper.get("recon") or {})]
if missing:
    print("missing in configs/paper.yaml:", ", ".join(missing)); sys.exit(1)
PY

# configs/fast.yaml spells out the defaults (the combination of issue 16): it changes no key.
"$V" config > "$out/defaults.yaml"
"$V" config --config configs/fast.yaml > "$out/fast.yaml"
diff "$out/defaults.yaml" "$out/fast.yaml" > "$out/fast.diff" || fail "configs/fast.yaml differs from the defaults: $(cat "$out/fast.diff")"

# The paper's setup spelled out key by key (the pre-issue-16 defaults).
explicit=(--set planner.planner=ort --set planner.step=0.3 --set planner.screen=true
  --set planner.screen_keep=0.5 --set planner.screen_min=64 --set planner.screen_max=128
  --set planner.shortcut=false --set planner.adaptive=false --set planner.view_bias=0
  --set planner.time_budget_s=0 --set planner.max_failed_extensions=0
  --set utility.metric=fig --set utility.min_overlap=0.5 --set utility.distance=none
  --set utility.full_rays=false --set utility.ray_spacing=0.6 --set utility.screen_spacing=1.25
  --set utility.near_factor=false --set utility.unseen_faces=none --set recon.stall_scans=0)
small=(--scans 4 --set planner.vertices=3000 --seed 2 --threads 2)
"$V" reconstruct --config configs/paper.yaml "${small[@]}" --out "$out/paper" > /dev/null
"$V" reconstruct "${explicit[@]}" "${small[@]}" --out "$out/explicit" > /dev/null
cmp -s "$out/paper/map.ot" "$out/explicit/map.ot" || fail "map.ot of --config configs/paper.yaml differs from the explicit paper setup"
python3 - "$out/paper/run.json" "$out/explicit/run.json" <<'PY' || fail "per-scan records differ"
import json, sys
a, b = (json.load(open(p))["iterations"] for p in sys.argv[1:3])
assert len(a) == len(b) == 4, (len(a), len(b))
for x, y in zip(a, b):
    for k in ("coverage", "path_length", "best_utility", "state", "t_move_s"):
        assert x[k] == y[k], (x["scan"], k, x[k], y[k])
PY
echo "cli_paper_config: ok"

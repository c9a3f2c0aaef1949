#!/usr/bin/env bash
# Untrusted input (issue 14): every case ends in a clear error (exit 2, a message naming the file,
# key or argument), within 10 s and 1 GB, never a crash (134/139) or an internal error (70).
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# bounded CODE PATTERN -- COMMAND...: expect_error, plus at most 10 s and 1 GB (peak RSS of the
# command and its children, by GNU time when present).
bounded() {
  local code="$1" pattern="$2"; shift 3
  local err rc
  if [ -x /usr/bin/time ]; then
    err=$(/usr/bin/time -f "%e %M" -o "$tmp/usage" timeout 10 "$@" 2>&1 >/dev/null) && rc=0 || rc=$?
    read -r secs kb < <(tail -n 1 "$tmp/usage") || true
    awk -v s="${secs:-0}" 'BEGIN { exit !(s < 10) }' || fail "'$*' took $secs s"
    [ "${kb:-0}" -lt 1048576 ] || fail "'$*' peaked at $kb KB"
  else
    err=$(timeout 10 "$@" 2>&1 >/dev/null) && rc=0 || rc=$?
  fi
  [ "$rc" -eq "$code" ] || fail "'$*' exited $rc, expected $code; stderr: $err"
  echo "$err" | tr "\n" " " | grep -Eq -- "$pattern" || fail "'$*': stderr does not match '$pattern': $err"
}
R() { bounded 2 "$1" -- "$V" reconstruct --scans 1 "${@:2}"; }

# --- meshes (--object FILE) ---
H='ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n'
printf "${H}0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 9\n" > "$tmp/index.ply"
printf "${H}0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 -1\n" > "$tmp/negative.ply"
{ printf 'ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nelement face 80\nproperty list uchar int vertex_indices\nend_header\n'
  head -c 4000 /dev/urandom; } > "$tmp/random.ply"
printf "${H}" | head -c 70 > "$tmp/cut-header.ply"
printf 'OFF\n100 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$tmp/few.off"
{ printf 'OFF\n353535235358 1 0\n'; head -c 280 /dev/zero | tr '\0' '0'; echo; } > "$tmp/OutOfMemory.off"
for f in index.ply negative.ply random.ply cut-header.ply few.off OutOfMemory.off; do
  R "mesh file '$tmp/$f'" --object "$tmp/$f" --out "$tmp/out-$f"
  [ ! -e "$tmp/out-$f/run.json" ] || fail "$f: a failed run wrote run.json"
done
# A half-truncated binary PLY (a generated sphere of 20,480 faces written by vantage itself).
"$V" reconstruct --object sphere --scans 1 --set sensor.width=32 --set sensor.height=24 --out "$tmp/sphere-run" >/dev/null
ply="$tmp/sphere-run/object.ply"
if [ -s "$ply" ]; then
  head -c $(( $(stat -c %s "$ply") / 2 )) "$ply" > "$tmp/half.ply"
  R "half.ply" --object "$tmp/half.ply" --out "$tmp/out-half"
fi

# --- exceptions that are not vantage::Error, strict numbers ---
printf 'scene:\n  object: {a: 1}\n' > "$tmp/map-value.yaml"
bounded 2 "map-value.yaml: key 'scene.object'" -- "$V" config --config "$tmp/map-value.yaml"
printf 'planner:\n  vertices: [1, 2]\n' > "$tmp/seq-value.yaml"
bounded 2 "seq-value.yaml: key 'planner.vertices'" -- "$V" config --config "$tmp/seq-value.yaml"
for seed in 18446744073709551616 1e30 1e3 0x10; do
  bounded 2 "key 'recon.seed': got '$seed'" -- "$V" config --set "recon.seed=$seed"
done
bounded 2 "one line" -- "$V" config --set $'planner.step=0.2\nplanner:\n  vertices: 5'
printf 'planner:\n  vertices: 100\n  vertices: 200\n' > "$tmp/dup.yaml"
bounded 2 "dup.yaml: key 'planner.vertices' appears twice" -- "$V" config --config "$tmp/dup.yaml"
bounded 2 "--vertices|vertices" -- "$V" reconstruct --vertices 1e30 --out "$tmp/v"

# --- estimates before work ---
R "grid cells of W_box.*--force" --set map.resolution=0.001 --out "$tmp/e1"
R "ground-truth points.*--force" --object sphere --set eval.gt_density=1e9 --out "$tmp/e2"
R "ray-cell updates per scan.*--force" --object sphere --set sensor.width=4096 --set sensor.height=4096 --out "$tmp/e3"
R "tree vertices.*--force" --object sphere --vertices 10000000 --out "$tmp/e4"
printf 'name: big\nbase: {scene: {object: sphere}}\nseeds: {count: 1000000}\n' > "$tmp/million.yaml"
bounded 2 "1000000 runs.*--force" -- "$V" experiment "$tmp/million.yaml" --out "$tmp/x1"
printf 'name: huge\nseeds: {count: 1000000000000}\n' > "$tmp/huge.yaml"
bounded 2 "huge.yaml: key 'seeds.count'" -- "$V" experiment "$tmp/huge.yaml" --out "$tmp/x2"
printf 'name: e\nseeds: {count: 1e12}\n' > "$tmp/e12.yaml"
bounded 2 "e12.yaml: key 'seeds.count'" -- "$V" experiment "$tmp/e12.yaml" --out "$tmp/x3"
# --force passes the estimate (and goes on to the next check: here the bad robot).
bounded 2 "robot URDF" -- "$V" reconstruct --force --object sphere --set eval.gt_density=1e9 --robot "$tmp/none.urdf" --out "$tmp/e5"

# --- damaged files ---
"$V" scan --object sphere --pose -1 0 0.78 0 0.2 0 --set sensor.width=64 --set sensor.height=48 --out "$tmp/scan" >/dev/null
S="-1.7 0 0 0 1.57 -1.57 0 0"
for m in map.ot; do
  full="$tmp/scan/$m"; size=$(stat -c %s "$full")
  head -c $(( size / 2 )) "$full" > "$tmp/half-$m"
  bounded 2 "half-$m.*(truncated|nodes)" -- "$V" plan --map "$tmp/half-$m" --state "$S" --set scene.object=sphere
  python3 - "$full" "$tmp/flip-$m" <<'PY'
import random, sys
d = bytearray(open(sys.argv[1], 'rb').read()); start = d.find(b'\ndata\n') + 6; random.seed(1)
for _ in range(30): d[random.randrange(start, len(d))] ^= 1 << random.randrange(8)
open(sys.argv[2], 'wb').write(d)
PY
  bounded 2 "flip-$m" -- "$V" plan --map "$tmp/flip-$m" --state "$S" --set scene.object=sphere
done
sed 's|<origin xyz="0 0 0" rpy="0 0 0"/>|<origin xyz="nan 0 0" rpy="0 0 0"/>|' data/robots/free_flyer.urdf > "$tmp/nan.urdf"
grep -q nan "$tmp/nan.urdf" || fail "the test URDF has no nan"
R "nan.urdf" --object sphere --robot "$tmp/nan.urdf" --out "$tmp/u"

# --- vendor URDFs (issue 19): meshes, the sensor link and its convention, xacro ---
sed 's|<sphere radius="0.05"/>|<mesh filename="package://flyer/meshes/body.stl"/>|' data/robots/free_flyer.urdf > "$tmp/mesh-missing.urdf"
grep -q "package://flyer" "$tmp/mesh-missing.urdf" || fail "the test URDF has no mesh"
R "mesh-missing.urdf.*link 'sensor' <collision><mesh filename=\"package://flyer/meshes/body.stl\">.*not found; looked for .*robot.mesh_path" \
  --object sphere --robot "$tmp/mesh-missing.urdf" --out "$tmp/m1"
mkdir -p "$tmp/flyer/meshes"; head -c 3000 /dev/urandom > "$tmp/flyer/meshes/body.stl"
R "mesh-missing.urdf.*link 'sensor' <collision>.*body.stl" --object sphere --robot "$tmp/mesh-missing.urdf" --out "$tmp/m2"
R "free_flyer.urdf.*key 'robot.sensor_link': no link named 'camera_optical_frame'; the links are world, " \
  --object sphere --robot free_flyer --set robot.sensor_link=camera_optical_frame --out "$tmp/m3"
R "key 'robot.sensor_convention': got 'ros', expected one of: x_forward, optical" \
  --object sphere --set robot.sensor_convention=ros --out "$tmp/m4"
cp data/robots/free_flyer.urdf "$tmp/flyer.urdf.xacro"
R "flyer.urdf.xacro.*xacro robot.urdf.xacro > robot.urdf" --object sphere --robot "$tmp/flyer.urdf.xacro" --out "$tmp/m5"
R "key 'robot.mesh_spheres'" --object sphere --set robot.mesh_spheres=0 --out "$tmp/m6"

# --- export-view follows no links out of the run folder ---
mkdir -p "$tmp/viewer"; echo '<!doctype html>' > "$tmp/viewer/index.html"
ln -s /etc "$tmp/sphere-run/etc"
"$V" export-view "$tmp/sphere-run" "$tmp/export" --viewer "$tmp/viewer" >/dev/null
[ ! -e "$tmp/export/run/etc" ] || fail "export-view copied a link to /etc"
[ -f "$tmp/export/run/run.json" ] || fail "export-view wrote no run.json"

# --- reconstruct --out into another run ---
printf 'old\n' > "$tmp/sphere-run/scans/stale.txt"
bounded 2 "not empty.*--overwrite" -- "$V" reconstruct --object box --scans 1 --out "$tmp/sphere-run"
"$V" reconstruct --object box --scans 1 --set sensor.width=32 --set sensor.height=24 --overwrite --out "$tmp/sphere-run" >/dev/null
[ ! -e "$tmp/sphere-run/scans/stale.txt" ] || fail "--overwrite left the old run's files"
[ -f "$tmp/sphere-run/run.json" ] || fail "--overwrite wrote no run.json"
# The same run again is fine without --overwrite.
"$V" reconstruct --object box --scans 1 --set sensor.width=32 --set sensor.height=24 --out "$tmp/sphere-run" >/dev/null
# --overwrite never clears the current folder (run inside the test's own run folder, so a
# regression could only clear that).
(cd "$tmp/sphere-run" && bounded 2 "refusing to clear" -- "$V" reconstruct --object sphere --scans 1 --overwrite --out .)
[ -f "$tmp/sphere-run/run.json" ] || fail "--overwrite --out . cleared the current folder"

# --- exit codes are documented ---
"$V" --help | grep -q "70 internal error" || fail "--help does not document the exit codes"
echo "cli_robustness: all checks passed"

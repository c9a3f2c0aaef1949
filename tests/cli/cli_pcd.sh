#!/usr/bin/env bash
# vantage integrate --cloud x.pcd: PCL's format gives the map the same cloud gives as PLY (ascii,
# binary and binary_compressed, extra fields skipped, NaN points skipped), the VIEWPOINT is the
# sensor pose when none is given, an organized PCD's NaN pixels clear along their pixel rays (from
# --intrinsics or the sensor preset) as the same rays given as --misses do, and bad files are exit
# code 2 naming the file and the field. The files are written byte by byte (Python's struct only).
set -euo pipefail
source "$(dirname "$0")/lib.sh"
V="$1"; out="$2"; PY="${3:-python3}"
rm -rf "$out"; mkdir -p "$out"

"$PY" - "$out" <<'PYEOF'
import math, struct, sys
out = sys.argv[1]
nan = float("nan")

def header(fields, size, typ, count, w, h, data, vp="0 0 0 1 0 0 0", points=None):
    return ("VERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT %d\nVIEWPOINT %s\nPOINTS %d\nDATA %s\n"
            % (fields, size, typ, count, w, h, vp, w * h if points is None else points, data)).encode()

def lzf_literals(raw):  # an LZF stream of literal runs only (control byte n - 1, then n bytes)
    s = b""
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        s += bytes([len(chunk) - 1]) + chunk
    return s

def write(name, data):
    open(out + "/" + name, "wb").write(data)

# The two points of cli_integrate.sh's two.ply (sensor frame) and a NaN point, with an rgb field.
pts = [(1.0, 0.0, 0.0), (1.2, 0.1, 0.0), (nan, nan, nan)]
write("two.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 0 0\n1.2 0.1 0\n")
write("two_ascii.pcd", header("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", 3, 1, "ascii") +
      b"1 0 0 16711680\n1.2 0.1 0 255\nnan nan nan 0\n")
write("two_binary.pcd", header("x rgb y z", "4 4 4 4", "F U F F", "1 1 1 1", 3, 1, "binary") +
      b"".join(struct.pack("<fIff", p[0], 7, p[1], p[2]) for p in pts))
soa = b"".join(struct.pack("<3f", *[p[k] for p in pts]) for k in range(3))  # column-wise
lzf = lzf_literals(soa)
write("two_compressed.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary_compressed") +
      struct.pack("<II", len(lzf), len(soa)) + lzf)
# The sensor pose "0 -1 0.6 0 0 0.7071068 0.7071068" (x y z qx qy qz qw) as PCL's VIEWPOINT
# (tx ty tz qw qx qy qz).
write("two_viewpoint.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "ascii", "0 -1 0.6 0.7071068 0 0 0.7071068") +
      b"1 0 0\n1.2 0.1 0\nnan nan nan\n")

# An organized 3 x 2 cloud (row-major), two NaN pixels: (u, v) = (2, 0) and (0, 1).
fx, fy, cx, cy = 8.0, 8.0, 1.0, 0.5
grid = [(1.0, 0.0, 0.0), (1.1, 0.0, 0.02), None, None, (1.05, -0.05, -0.05), (1.0, -0.1, -0.05)]
body = b"".join(struct.pack("<3f", *(p if p else (nan, nan, nan))) for p in grid)
write("organized.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 2, "binary") + body)
returns = [p for p in grid if p]
def ply(points):
    return (b"ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nend_header\n" % len(points) +
            b"".join(b"%.9g %.9g %.9g\n" % p for p in points))
write("organized_returns.ply", ply(returns))
def ray(k, u, v, d):  # pixel (u, v)'s ray at depth d along the axis (sensor frame)
    fx, fy, cx, cy = k
    return (d, -(u - cx) * d / fx, -(v - cy) * d / fy)
# At map.max_range 2 with fx = fy = 8 the rays' points are exact in float: (2, -0.25, 0.125) and
# (2, 0.25, -0.125), so the PLY's misses are the very points the organized cloud's pixels give.
d = 2.0
write("organized_misses.ply", ply([ray((fx, fy, cx, cy), 2, 0, d), ray((fx, fy, cx, cy), 0, 1, d)]))
# The sensor preset's rays for a 3 x 2 sensor (sensor.fov_h 0.77, fov_v 0.61): cx = (w - 1) / 2,
# fx = (w - 1) / (2 tan(fov_h / 2)), likewise rows, worked out here as --intrinsics.
preset = ((3 - 1) / (2 * math.tan(0.77 / 2)), (2 - 1) / (2 * math.tan(0.61 / 2)), 1.0, 0.5)
open(out + "/preset_intrinsics.txt", "w").write("%.17g %.17g %.17g %.17g" % preset)

# Bad files.
good = header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii")
write("bad_points.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii", points=3) + b"1 0 0\n1 0 0\n")
write("bad_type.pcd", header("x y z", "4 4 4", "F F X", "1 1 1", 1, 1, "ascii") + b"1 0 0\n")
write("bad_viewpoint.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii", "0 0 0 nan 0 0 0") + b"1 0 0\n")
write("bad_compressed.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary_compressed") +
      struct.pack("<II", len(lzf), len(soa)) + lzf[:-5])
write("bad_stream.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "binary_compressed") +
      struct.pack("<II", 35, len(soa)) + lzf[:33] + b"\x3f\xff")  # a back-reference 8192 bytes back after 32
write("identity.pcd", good + b"1 0 0\n")
PYEOF

pose=(--sensor-pose "0 -1 0.6 0 0 0.7071068 0.7071068")
"$V" integrate --cloud "$out/two.ply" "${pose[@]}" --out "$out/two_ply.ot" > "$out/two_ply.txt"
grep -q "occupied 2," "$out/two_ply.txt" || fail "the PLY's two points did not give 2 occupied voxels: $(cat "$out/two_ply.txt")"
for form in ascii binary compressed; do
  "$V" integrate --cloud "$out/two_$form.pcd" "${pose[@]}" --out "$out/two_$form.ot" > "$out/two_$form.txt"
  cmp -s "$out/two_ply.ot" "$out/two_$form.ot" || fail "the $form PCD gave another map than the PLY"
  grep -q "rays        3 points" "$out/two_$form.txt" || fail "the $form PCD did not read 3 points: $(cat "$out/two_$form.txt")"
  grep -q "nan points  0 pixels as misses along their rays, 1 skipped" "$out/two_$form.txt" ||
    fail "the $form PCD's NaN point was not skipped: $(cat "$out/two_$form.txt")"
done
# The VIEWPOINT as the sensor pose (no --sensor-pose, no --state).
"$V" integrate --cloud "$out/two_viewpoint.pcd" --out "$out/two_viewpoint.ot" > "$out/two_viewpoint.txt"
grep -q "pose        the cloud's VIEWPOINT" "$out/two_viewpoint.txt" || fail "the VIEWPOINT was not used: $(cat "$out/two_viewpoint.txt")"
cmp -s "$out/two_ply.ot" "$out/two_viewpoint.ot" || fail "the VIEWPOINT gave another map than --sensor-pose"
# --sensor-pose wins over the VIEWPOINT: the unturned pose puts the points outside W_box.
"$V" integrate --cloud "$out/two_viewpoint.pcd" --sensor-pose "0 -1 0.6 0 0 0 1" --out "$out/vp_over.ot" > "$out/vp_over.txt"
grep -q "occupied 0," "$out/vp_over.txt" || fail "--sensor-pose did not override the VIEWPOINT: $(cat "$out/vp_over.txt")"

# Organized: the NaN pixels clear along their pixel rays, as the same rays given as --misses.
r=(--set map.max_range=2 "${pose[@]}")
"$V" integrate --cloud "$out/organized.pcd" --intrinsics "8 8 1 0.5" "${r[@]}" --out "$out/org.ot" > "$out/org.txt"
grep -q "nan points  2 pixels as misses along their rays, 0 skipped" "$out/org.txt" || fail "organized: $(cat "$out/org.txt")"
"$V" integrate --cloud "$out/organized_returns.ply" --misses "$out/organized_misses.ply" "${r[@]}" --out "$out/org_ply.ot" > "$out/org_ply.txt"
"$V" integrate --cloud "$out/organized_returns.ply" "${r[@]}" --out "$out/org_hits.ot" > "$out/org_hits.txt"
free() { sed -n 's/.*free \([0-9]*\),.*/\1/p' "$1"; }
[ "$(free "$out/org.txt")" -gt "$(free "$out/org_hits.txt")" ] || fail "the NaN pixels cleared nothing: $(cat "$out/org.txt") vs $(cat "$out/org_hits.txt")"
cmp -s "$out/org.ot" "$out/org_ply.ot" || fail "the organized PCD's map differs from the returns plus the rays as --misses"
# The sensor preset's rays when WIDTH x HEIGHT is sensor.width x sensor.height.
s=(--set sensor.width=3 --set sensor.height=2 "${pose[@]}")
"$V" integrate "${s[@]}" --cloud "$out/organized.pcd" --out "$out/org_preset.ot" > "$out/org_preset.txt"
"$V" integrate "${s[@]}" --cloud "$out/organized.pcd" --intrinsics "$(cat "$out/preset_intrinsics.txt")" --out "$out/org_preset_k.ot" > /dev/null
"$V" integrate "${s[@]}" --cloud "$out/organized_returns.ply" --out "$out/org_preset_hits.ot" > "$out/org_preset_hits.txt"
grep -q "nan points  2 pixels as misses" "$out/org_preset.txt" || fail "preset: $(cat "$out/org_preset.txt")"
[ "$(free "$out/org_preset.txt")" -gt "$(free "$out/org_preset_hits.txt")" ] || fail "the preset's NaN pixels cleared nothing"
cmp -s "$out/org_preset.ot" "$out/org_preset_k.ot" || fail "the preset's pixel rays differ from sensorIntrinsics' worked out by hand"
expect_error 2 "^vantage: error: --cloud: an organized cloud of 2 x 3 pixels needs its intrinsics.*give --intrinsics" -- \
  "$V" integrate --cloud "$out/organized.pcd" "${pose[@]}" --out "$out/x.ot"

# Bad files: exit code 2 naming the option, the file and the field.
p=("${pose[@]}" --out "$out/x.ot")
expect_error 2 "^vantage: error: --cloud: '.*bad_points.pcd': POINTS: 3 is not WIDTH \* HEIGHT = 2 \* 1" -- "$V" integrate --cloud "$out/bad_points.pcd" "${p[@]}"
expect_error 2 "--cloud: '.*bad_type.pcd': TYPE: 'X' of field 'z'" -- "$V" integrate --cloud "$out/bad_type.pcd" "${p[@]}"
expect_error 2 "--cloud: '.*bad_viewpoint.pcd': VIEWPOINT: every value must be finite" -- "$V" integrate --cloud "$out/bad_viewpoint.pcd" "${p[@]}"
expect_error 2 "--cloud: '.*bad_compressed.pcd': DATA: binary_compressed: the compressed block of [0-9]+ bytes is longer" -- \
  "$V" integrate --cloud "$out/bad_compressed.pcd" "${p[@]}"
expect_error 2 "--cloud: '.*bad_stream.pcd': DATA binary_compressed: an LZF back-reference" -- "$V" integrate --cloud "$out/bad_stream.pcd" "${p[@]}"
expect_error 2 "--misses: '.*bad_points.pcd': POINTS" -- "$V" integrate --cloud "$out/two.ply" --misses "$out/bad_points.pcd" "${p[@]}"
expect_error 2 "exactly one of --sensor-pose .*or a --cloud .pcd whose VIEWPOINT is not the identity" -- \
  "$V" integrate --cloud "$out/identity.pcd" --out "$out/x.ot"
expect_error 2 "--cloud: point cloud '.*two_ply.txt': the extension must be .ply or .pcd" -- "$V" integrate --cloud "$out/two_ply.txt" "${p[@]}"
[ ! -e "$out/x.ot" ] || fail "a failed integrate wrote its --out"
echo "cli_pcd: all checks passed"

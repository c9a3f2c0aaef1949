#!/usr/bin/env python3
"""Records the scans of a run as a real robot's driver would hand them over: clouds plus poses.

For every scan of a `vantage reconstruct` run folder, the simulator scans again from that scan's
state (the same noise, drawn from recon.seed in the loop's order) and writes, under --out,

    NNN/cloud.ply    the returns within map.max_range, world frame (binary PLY, x y z float)
    NNN/misses.ply   the rays without a return (and returns beyond map.max_range), each as its
                     point at map.max_range, world frame
    NNN/state.txt    the robot's joint values ("q1 q2 ..."), for `vantage integrate --state`
    NNN/pose.txt     the sensor pose "x y z qx qy qz qw", for `vantage integrate --sensor-pose`

Replaying them through `vantage integrate --frame world` (docs/real-robot.md) rebuilds the run's
map voxel for voxel when the run had registration off (registration moves the loop's scans).

Run from the build tree with  PYTHONPATH=build/python /usr/bin/python3 examples/python/record_scans.py --run RUN --out SEQ
"""

import argparse
import json
import os
import sys

import numpy as np

import vantage


def write_ply(path, points):
    """Binary little-endian PLY with float x, y, z per vertex."""
    points = np.ascontiguousarray(points, dtype="<f4").reshape(-1, 3)
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n" % len(points))
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(points.tobytes())
    os.replace(tmp, path)


def quaternion(r):
    """(qx, qy, qz, qw) of a rotation matrix."""
    w = np.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return x, y, z, w


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True, help="a run folder of `vantage reconstruct` (config.yaml, run.json)")
    parser.add_argument("--out", required=True, help="folder for the recorded sequence")
    args = parser.parse_args(argv)

    cfg = vantage.Config.load(os.path.join(args.run, "config.yaml"))
    with open(os.path.join(args.run, "run.json")) as f:
        run = json.load(f)
    robot = vantage.Robot.load(cfg.get("robot.urdf"))
    sim = vantage.Simulator(cfg)
    for it in run["iterations"]:
        state = np.asarray(it["state"], dtype=float)
        scan = sim.scan(robot, state)
        hit = np.asarray(scan.hit, dtype=bool)
        folder = os.path.join(args.out, "%03d" % it["scan"])
        os.makedirs(folder, exist_ok=True)
        write_ply(os.path.join(folder, "cloud.ply"), scan.endpoints[hit])
        write_ply(os.path.join(folder, "misses.ply"), scan.endpoints[~hit])
        with open(os.path.join(folder, "state.txt"), "w") as f:
            f.write(" ".join(repr(float(v)) for v in state) + "\n")
        pose = np.asarray(scan.pose)
        with open(os.path.join(folder, "pose.txt"), "w") as f:
            f.write(" ".join(repr(float(v)) for v in list(pose[:3, 3]) + list(quaternion(pose[:3, :3]))) + "\n")
        print("%s: %d returns, %d misses" % (folder, int(hit.sum()), int((~hit).sum())))
    return 0


if __name__ == "__main__":
    sys.exit(main())

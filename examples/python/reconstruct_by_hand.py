#!/usr/bin/env python3
"""The whole reconstruction loop by hand, through Vantage's Python API.

The simulator stands in for a real robot and sensor: replace `sim.scan(...)` by your driver's
point cloud (world frame) and sensor origin, and `state = result.state` by driving the robot
along `result.path`. Everything else is what a real robot runs:

    scan -> integrate into the partial model -> plan the next best view/state -> move -> repeat

Run from the build tree with  PYTHONPATH=build/python /usr/bin/python3 examples/python/reconstruct_by_hand.py
"""

import argparse
import sys

import numpy as np

import vantage


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", help="YAML config (default: Vantage's defaults)")
    parser.add_argument("--robot", default=None, help="built-in robot name or URDF path (default: robot.urdf)")
    parser.add_argument("--scans", type=int, default=10, help="scans to take (default 10)")
    parser.add_argument("--vertices", type=int, default=None, help="tree size K (default: planner.vertices)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the planning calls (default 1)")
    parser.add_argument("--save", default=None, help="write the final partial model here (.ot or .bt)")
    args = parser.parse_args(argv)

    cfg = vantage.Config.load(args.config) if args.config else vantage.Config()
    if args.robot:
        cfg.set("robot.urdf", args.robot)
    if args.vertices:
        cfg.set("planner.vertices", args.vertices)
    robot = vantage.Robot.load(cfg.get("robot.urdf"))
    sim = vantage.Simulator(cfg)            # stands in for the real sensor
    planner = vantage.Planner(cfg, robot)   # owns the partial model M
    state = robot.initial_state
    cloud = np.empty((0, 3))                # the object's points so far (for the coverage figure)

    print(f"{'scan':>4} {'coverage':>9} {'occupied':>9} {'unknown':>8} {'utility':>9} {'path':>5}  status")
    for scan_index in range(1, args.scans + 1):
        scan = sim.scan(robot, state)       # a real robot: its cloud (world frame) and sensor origin
        planner.integrate(scan.endpoints, scan.origin, scan.hit)
        cloud = np.vstack([cloud, scan.object_points])
        counts = planner.map.counts()
        coverage = sim.coverage(cloud)
        if scan_index == args.scans:
            print(f"{scan_index:>4} {coverage:>9.4f} {counts['occupied']:>9} {counts['unknown']:>8}")
            break
        result = planner.plan(state, seed=args.seed * 1000 + scan_index)
        print(f"{scan_index:>4} {coverage:>9.4f} {counts['occupied']:>9} {counts['unknown']:>8} "
              f"{result.utility:>9.2f} {len(result.path):>5}  {result.status}")
        if not result.success:
            print(f"stopped: the planner found no next view ({result.status})")
            break
        for waypoint in result.path:        # a real robot drives through these states
            assert planner.is_valid(waypoint)
        state = result.state
    if args.save:
        planner.map.save(args.save)
        print(f"wrote {args.save}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

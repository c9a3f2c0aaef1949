# The sweep the executor tests run: 2 planners x 2 metrics x 10 seeds = 40 runs; --quick keeps
# 2 seeds (8 runs). Small trees and 3 scans, so that a run takes about a second.
name: slurm-sweep
description: executor check (local, Slurm, --list-runs + --run)
base:
  scene: {object: bunny}
  planner: {vertices: 300}
  recon: {max_scans: 3}
sweep:
  planner.planner: [ort, rs]
  utility.metric: [vuv, fig]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 300
  max_scans: 3

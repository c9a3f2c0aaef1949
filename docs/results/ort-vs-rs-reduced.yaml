# A reduced run of experiments/paper-ort-vs-rs.yaml (3 seeds, 15 scans instead of 10 and 25),
# made to have a first measured point within one working session on 2 cores.
name: ort-vs-rs-reduced
description: ORT vs RS at K = 20000, VUV, d = 1; 3 seeds, 15 scans (reduced from the paper's 10 seeds, 25 scans)
base:
  scene: {object: bunny}
  utility: {metric: vuv, distance: none}
  planner: {vertices: 20000}
  recon: {max_scans: 15}
sweep:
  planner.planner: [ort, rs]
seeds: {count: 3, first: 1}

# Robustness to positioning error (issue: registration that never hurts). The robot misses each
# planned sensor pose by N(0, sigma) per axis in translation and rotation; the first scan, taken
# where the robot starts, is exact. Registration on and off, on the bunny, the 18-part spider
# (thin legs) and the box (flat faces), 15 scans, 10 seeds; otherwise the default settings.
name: pose-error
description: coverage and cloud accuracy against positioning error, registration on and off
base_config: ../configs/paper.yaml   # measured with the paper's planner and utility (the defaults until issue 16)
base:
  recon: {max_scans: 15}
sweep:
  scene.object: [bunny, spider, box]
  robot.translation_error, robot.rotation_error: [[0, 0], [0.002, 0.002], [0.005, 0.005], [0.01, 0.01]]
  registration.enabled: [true, false]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

# Issue 16's targets were tuned on the bunny, the cylinder and the box (experiments/efficiency.yaml).
# This study checks the result on objects the tuning never saw: the paper's setup
# (configs/paper.yaml) against Vantage's defaults (configs/fast.yaml) and against the defaults
# without the unseen faces of thin parts (utility.unseen_faces: none, issue 16's combination) on a
# sphere, a torus (a hole; 0.15 m tall), the 18-part spider (thin legs) and the stick figure (limbs thinner than
# a voxel), 10 seeds each, 25 scans, the mobile manipulator. The same figures as efficiency.yaml:
# robot time to 90 % and 95 % coverage (milestones.csv), coverage at scans 10, 15 and 25.
name: efficiency-more-objects
description: robot time to coverage, the paper's setup against the defaults, on objects the tuning did not see
base_config: ../configs/paper.yaml
base:
  recon: {max_scans: 25}
sweep:
  # The torus is 3.5 times wider than tall: at 0.15 m tall (0.525 m wide) it fits the table.
  scene.object, scene.object_height: [[sphere, 0.3], [torus, 0.15], [spider, 0.3], [stick_figure, 0.3]]
  planner.shortcut, utility.distance, planner.adaptive, planner.view_bias, planner.adaptive_growth, utility.scan_time, recon.stall_scans, planner.min_vertices, planner.patience, planner.adaptive_gain, utility.near_factor, utility.unseen_faces:
    - [false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false, none]
    - [true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, thin]
    - [true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, none]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

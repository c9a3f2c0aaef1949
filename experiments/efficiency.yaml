# Issue 16, "Half the robot's time": the paper's configuration (configs/paper.yaml) against each
# addition alone and their combination, on three objects, 10 seeds each, 25 scans, the mobile
# manipulator. The figures that matter are in milestones.csv / milestones_summary.csv: robot
# time (planning + motion + update) to 90 % and 95 % surface coverage, coverage at scans 10, 15
# and 25, path length and planning time; the report plots coverage against robot time.
# The configurations (one linked axis): object, planner, shortcut, distance factor, adaptive size,
# view bias. On the bunny every addition alone and the combination; on the cylinder and the box the
# paper's setup, shortcutting alone and the combination (a full 7 x 3 x 10 did not fit the time the
# 2-core machine, shared with two other engineers, had left; see docs/results/efficiency).
#   paper      [ort, false, none, false, 0]
#   shortcut   [ort, true, none, false, 0]
#   ort_star   [ort_star, false, none, false, 0]      (rewire_factor 0.5)
#   time       [ort, false, time, false, 0]           (utility.scan_time 10 s)
#   adaptive   [ort, false, none, true, 0]            (min 1000, max 20000, patience 2000, gain 2 %)
#   view bias  [ort, false, none, false, 0.2]
#   combined   [ort, true, time, true, 0.2]
name: efficiency
description: robot time to coverage, the paper's ORT against shortcutting, ort_star, the time-aware utility, the adaptive tree size, the view-space bias and their combination
base_config: ../configs/paper.yaml
base:
  recon: {max_scans: 25}
  utility: {scan_time: 10}
  planner: {rewire_factor: 0.5}
sweep:
  scene.object, planner.planner, planner.shortcut, utility.distance, planner.adaptive, planner.view_bias:
    - [bunny, ort, false, none, false, 0]
    - [bunny, ort, true, none, false, 0]
    - [bunny, ort, true, time, true, 0.2]
    - [cylinder, ort, false, none, false, 0]
    - [cylinder, ort, true, time, true, 0.2]
    - [box, ort, false, none, false, 0]
    - [box, ort, true, time, true, 0.2]
    - [bunny, ort, false, time, false, 0]
    - [bunny, ort, false, none, true, 0]
    - [bunny, ort, false, none, false, 0.2]
    - [bunny, ort_star, false, none, false, 0]
    - [cylinder, ort, true, none, false, 0]
    - [box, ort, true, none, false, 0]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

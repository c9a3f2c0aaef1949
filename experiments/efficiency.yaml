# Issue 16, "Half the robot's time": the paper's configuration (configs/paper.yaml) against each
# addition alone and their combination, on three objects, 10 seeds each, 25 scans, the mobile
# manipulator. The figures that matter are in milestones.csv / milestones_summary.csv: robot
# time (planning + motion + update) to 90 % and 95 % surface coverage, coverage at scans 10, 15
# and 25, path length and planning time; the report plots coverage against robot time.
# The configurations (one linked axis): planner, shortcut, distance factor, adaptive size, view bias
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
  scene.object: [bunny, cylinder, box]
  planner.planner, planner.shortcut, utility.distance, planner.adaptive, planner.view_bias:
    - [ort, false, none, false, 0]
    - [ort, true, none, false, 0]
    - [ort_star, false, none, false, 0]
    - [ort, false, time, false, 0]
    - [ort, false, none, true, 0]
    - [ort, false, none, false, 0.2]
    - [ort, true, time, true, 0.2]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

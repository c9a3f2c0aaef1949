# Issue 16, "Half the robot's time": the paper's configuration (configs/paper.yaml) against the
# combination of its additions, on three objects, 10 seeds each, 25 scans, the mobile
# manipulator. The figures that matter are in milestones.csv / milestones_summary.csv: robot
# time (planning + motion + update) to 90 % and 95 % surface coverage, coverage at scans 10, 15
# and 25, path length and planning time; the report plots coverage against robot time.
# The configurations (one linked axis): object, planner, shortcut, distance factor, adaptive size,
# view bias, growth of the adaptive minimum, t_scan, stall scans. On each object the paper's setup,
# the first combination (adaptive size without growth, t_scan 10 s) and the combination of
# configs/fast.yaml. The single additions (shortcut, ort_star, time, adaptive, view bias alone)
# were measured in the earlier run of this study (docs/results/efficiency/README.md); add their
# rows back to measure them again:
#   paper      [ort, false, none, false, 0, 0, 10, 0]
#   shortcut   [ort, true, none, false, 0, 0, 10, 0]
#   ort_star   [ort_star, false, none, false, 0, 0, 10, 0]      (rewire_factor 0.5)
#   time       [ort, false, time, false, 0, 0, 10, 0]           (utility.scan_time 10 s)
#   adaptive   [ort, false, none, true, 0, 0, 10, 0]            (min 1000, max 20000, patience 2000, gain 2 %)
#   view bias  [ort, false, none, false, 0.2, 0, 10, 0]
#   first combination [ort, true, time, true, 0.2, 0, 10, 0]
#   combination (configs/fast.yaml) [ort, true, time, true, 0.2, 0.3, 10, 2]
name: efficiency
description: robot time to coverage, the paper's ORT against the combination of shortcutting, the time-aware utility, the adaptive tree size (with and without a growing minimum) and the view-space bias
base_config: ../configs/paper.yaml
base:
  recon: {max_scans: 25}
  planner: {rewire_factor: 0.5}
sweep:
  scene.object, planner.planner, planner.shortcut, utility.distance, planner.adaptive, planner.view_bias, planner.adaptive_growth, utility.scan_time, recon.stall_scans, planner.min_vertices, planner.patience, planner.adaptive_gain, utility.near_factor:
    - [bunny, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false]
    - [bunny, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true]
    - [cylinder, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false]
    - [cylinder, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true]
    - [box, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false]
    - [box, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true]
    - [bunny, ort, true, time, true, 0.2, 0.3, 10, 2, 1000, 2000, 0.02, false]
    - [cylinder, ort, true, time, true, 0.2, 0.3, 10, 2, 1000, 2000, 0.02, false]
    - [box, ort, true, time, true, 0.2, 0.3, 10, 2, 1000, 2000, 0.02, false]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

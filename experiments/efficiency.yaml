# Issue 16, "Half the robot's time": the paper's configuration (configs/paper.yaml) against the
# combination of its additions, on three objects, 10 seeds each, 25 scans, the mobile
# manipulator. The figures that matter are in milestones.csv / milestones_summary.csv: robot
# time (planning + motion + update) to 90 % and 95 % surface coverage, coverage at scans 10, 15
# and 25, path length and planning time; the report plots coverage against robot time.
# The configurations (one linked axis): object, planner, shortcut, distance factor, adaptive size,
# view bias, growth of the adaptive minimum, t_scan, stall scans, the adaptive size's minimum,
# patience and gain, near factor, unseen faces. On each object the paper's setup, the defaults
# (configs/fast.yaml: issue 16's combination with the unseen faces of thin parts, issue 15) and
# issue 16's combination without the unseen faces (utility.unseen_faces: none, the defaults of
# commit 50a4be6). The previous round's combination (smaller adaptive trees, no near factor) was
# [.., 4000 -> 1000, 5000 -> 2000, 0.01 -> 0.02, true -> false, none]. The single additions (shortcut, ort_star, time,
# adaptive, view bias alone) were measured in the first run of this study
# (docs/results/efficiency/README.md); add their rows back to measure them again (the last four
# values as in the paper row):
#   paper      [ort, false, none, false, 0, 0, 10, 0, ...]
#   shortcut   [ort, true, none, false, 0, 0, 10, 0, ...]
#   ort_star   [ort_star, false, none, false, 0, 0, 10, 0, ...]      (rewire_factor 0.5)
#   time       [ort, false, time, false, 0, 0, 10, 0, ...]           (utility.scan_time 10 s)
#   adaptive   [ort, false, none, true, 0, 0, 10, 0, ...]            (min 1000, max 20000, patience 2000, gain 2 %)
#   view bias  [ort, false, none, false, 0.2, 0, 10, 0, ...]
name: efficiency
description: robot time to coverage, the paper's ORT against the defaults (shortcutting, the time-aware utility, the near factor, the adaptive tree size with a growing minimum, the view-space bias, the stall escalation and the unseen faces of thin parts), and against the defaults without the unseen faces
base_config: ../configs/paper.yaml
base:
  recon: {max_scans: 25}
  planner: {rewire_factor: 0.5}
sweep:
  scene.object, planner.planner, planner.shortcut, utility.distance, planner.adaptive, planner.view_bias, planner.adaptive_growth, utility.scan_time, recon.stall_scans, planner.min_vertices, planner.patience, planner.adaptive_gain, utility.near_factor, utility.unseen_faces:
    - [bunny, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false, none]
    - [bunny, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, thin]
    - [cylinder, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false, none]
    - [cylinder, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, thin]
    - [box, ort, false, none, false, 0, 0, 10, 0, 1000, 2000, 0.02, false, none]
    - [box, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, thin]
    - [bunny, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, none]
    - [cylinder, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, none]
    - [box, ort, true, time, true, 0.2, 0.3, 10, 2, 4000, 5000, 0.01, true, none]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4

# The combination of issue 16 (docs/results/efficiency), Vantage's defaults since then, spelled
# out so that a run can pin it whatever the defaults become: the paper's ORT with path
# shortcutting, the time-aware utility (information per second of motion plus 10 s per scan),
# the near factor (rays that meet a surface nearer than the sensor's minimum range count for
# nothing), the adaptive tree size (4,000 - 20,000 vertices, until the best score stops growing
# by 1 % over 5,000, with a minimum that grows as (g_first / g)^0.3 once the best score g falls
# below the first plan's), the view-space bias (a fifth of the samples next to rarely seen views),
# and after two plans in a row worth under 2 % of the run's best (or one with no information), a
# second plan from the same state with twice the step and a fresh seed, the better one kept; and
# the far sides of parts thinner than a voxel count as left to see until a ray has looked at them
# (utility.unseen_faces: thin).
# configs/paper.yaml is the paper's setup.
planner:
  planner: ort
  shortcut: true
  adaptive: true
  min_vertices: 4000
  max_vertices: 20000
  patience: 5000
  adaptive_gain: 0.01
  adaptive_growth: 0.3
  view_bias: 0.2
utility:
  metric: fig
  distance: time
  scan_time: 10
  near_factor: true
  unseen_faces: thin
recon:
  stall_scans: 2

# The combination of issue 16 (docs/results/efficiency): the paper's ORT with path shortcutting,
# the time-aware utility (information per second of motion plus 10 s per scan), the adaptive
# tree size (1,000 - 20,000 vertices, until the best score stops growing by 2 % over 2,000, and
# a minimum that grows as (g_first / g)^0.3 once the best score g falls below the first plan's),
# the view-space bias (a fifth of the samples next to rarely seen views), and after two plans in
# a row worth under 2 % of the run's best (or one with no information), a second plan from the
# same state with twice the step and a fresh seed, the better one kept (recon.stall_*; with the
# adaptive size the second tree is sized by the same rule, recon.stall_vertices does not apply).
# Use it with `vantage reconstruct --config configs/fast.yaml`; configs/paper.yaml is the
# paper's setup.
planner:
  planner: ort
  shortcut: true
  adaptive: true
  min_vertices: 1000
  max_vertices: 20000
  patience: 2000
  adaptive_gain: 0.02
  adaptive_growth: 0.3
  view_bias: 0.2
utility:
  distance: time
  scan_time: 10
recon:
  stall_scans: 2
